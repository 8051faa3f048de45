//! Worlds defined in RON files: the environment (one or more representations), the robot, the
//! state s_E(t), the tasks, the a-module and the STAM configuration. `docs/world-format.md`
//! has a commented example.
//!
//! [`load`] parses with `deny_unknown_fields` everywhere, then checks every number and every
//! cross reference (a task's entity, a layer's signature, a derived space's grid, λ, radii).
//! Every error names the file and the line:column: RON's own position for syntax and type errors,
//! the first occurrence of the offending key or name for the checks that follow.

pub mod schema;

use crate::Error;
use crate::compose::Phi;
use crate::costmap::Inflation;
use crate::formats::FormatError;
use crate::geom::Pose2;
use crate::map::AreaMap;
use crate::pipeline::{Config, Layer};
use crate::space::{GridSpace, RoomSpace, Space, TopoSpace, rooms_from_grid, topo_from_grid};
use crate::state::{Entity, Task, WorldState};
use crate::tasks::{TaskLayer, TaskLayers};
use crate::timeline::{Actor, TaskWindow, Timeline, TimelineError, Track};
use schema::{SpaceSpec, WorldFile};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// One built representation.
#[derive(Debug, Clone)]
pub enum Built {
    /// An occupancy grid.
    Grid(Arc<GridSpace>),
    /// A topological graph.
    Topo(TopoSpace),
    /// Rooms.
    Rooms(RoomSpace),
}

impl Built {
    /// As a [`Space`].
    pub fn space(&self) -> &dyn Space {
        match self {
            Built::Grid(g) => &**g,
            Built::Topo(t) => t,
            Built::Rooms(r) => r,
        }
    }
}

/// A loaded, checked world.
#[derive(Clone)]
pub struct World {
    /// Name.
    pub name: String,
    /// The file it came from.
    pub path: PathBuf,
    /// The representations, in file order, with their names and cost maps.
    pub spaces: Vec<(String, Built, AreaMap)>,
    /// The robot's start pose.
    pub robot: Pose2,
    /// The robot's inflation (inscribed radius from the footprint).
    pub inflation: Inflation,
    /// The robot's footprint: from the world's polygon or radius, or from the URDF (the first
    /// robot's in a team).
    pub footprint: crate::footprint::Footprint,
    /// Every robot: the one robot, or the team of `robots` (its first is `robot`). With a
    /// team, `inflation` (and so every cost map) is the widest robot's.
    pub team: Vec<TeamRobot>,
    /// Tasks that a team serves with a named robot or more than one ([`crate::team::Duty`]).
    pub duties: Vec<crate::team::Duty>,
    /// s_E(t) at the world's `time`.
    pub state: WorldState,
    /// Every task of the file, active or not at `time` (their windows are in `timeline`).
    pub tasks: Vec<Task>,
    /// s_E(t) and τ(t) for every t: tracks and task windows.
    pub timeline: Timeline,
    /// The world's `time`, seconds.
    pub time: f64,
    /// The STAM configuration for the tasks active at `time` (see [`World::task_layers`] for
    /// any other set).
    pub config: Config,
    /// The layers of every task and how a set of them composes ([`crate::tasks`]).
    pub task_layers: TaskLayers,
    /// The file as parsed, its library loaded: what [`World::parse_tasks`] needs.
    file: WorldFile,
    /// Per space: the edge models of a topological space and its closing threshold.
    pub edge_models: Vec<Option<(Arc<crate::temporal::ModelSet>, f64)>>,
}

/// A robot of the world.
#[derive(Debug, Clone)]
pub struct TeamRobot {
    /// Its id ("robot" when the file gives none).
    pub id: String,
    /// Its start pose.
    pub pose: Pose2,
    /// Its footprint.
    pub footprint: crate::footprint::Footprint,
    /// Its inflation (inscribed radius from the footprint).
    pub inflation: Inflation,
    /// It is one of a team (errors name it).
    named: bool,
}

impl TeamRobot {
    /// How errors call it: "the robot", or "robot 'r1'".
    fn called(&self) -> String {
        if self.named { format!("robot '{}'", self.id) } else { "the robot".into() }
    }
    /// As a member of a [`crate::team::Team`].
    pub fn member(&self) -> crate::team::Member {
        crate::team::Member { id: self.id.clone(), radius: self.footprint.circumscribed_radius }
    }
}

/// A robot entry of a world file, checked: its footprint (from a polygon, a radius or a URDF)
/// and its inflation. `named`: one of a team, so errors name it.
fn robot_of(r: &schema::RobotSpec, dir: &Path, named: bool, at: &At) -> Result<TeamRobot, FormatError> {
    let id = r.id.clone().unwrap_or_else(|| "robot".into());
    let who = if named { format!("robot '{id}'") } else { "robot".into() };
    let the = if named { format!("robot '{id}'") } else { "the robot".into() };
    let here = if named { format!("\"{id}\"") } else { "robot".into() };
    if !r.pose.is_finite() {
        return Err(at(&here, format!("{who} pose must be finite")));
    }
    let footprint = match (&r.footprint, &r.urdf, r.radius) {
        (Some(_), _, Some(_)) => {
            return Err(at("footprint", format!("give {the} a `footprint` or a `radius`, not both")));
        }
        (Some(poly), ..) => crate::footprint::Footprint::from_polygon(poly.clone(), vec!["world".into()])
            .map_err(|e| at("footprint", format!("{who} footprint: {e}")))?,
        (None, _, Some(radius)) => {
            if !(radius.is_finite() && radius >= 0.0) {
                return Err(at(
                    "radius",
                    format!("{who} radius must be a finite number ≥ 0 of metres, got {radius}"),
                ));
            }
            crate::footprint::Footprint::circle(radius)
        }
        (None, Some(urdf), None) => crate::formats::urdf::read_footprint(&dir.join(urdf), r.link.as_deref())
            .map_err(|e| at(&format!("\"{urdf}\""), format!("{who} URDF: {e}")))?,
        (None, None, None) => {
            return Err(at(&here, format!("{the} needs a `urdf`, a `radius` or a `footprint`")));
        }
    };
    let inscribed = footprint.inscribed_radius;
    let inflation = Inflation::new(inscribed, r.inflation_radius.max(inscribed), r.cost_scaling_factor)
        .map_err(|e| at("cost_scaling_factor", e.to_string()))?;
    Ok(TeamRobot { id, pose: r.pose, footprint, inflation, named })
}

/// The duties of a team's tasks: a named robot must be one of the world's, and no task may ask
/// for more robots than the world has.
fn duties_of(w: &WorldFile, team: &[TeamRobot], at: &At) -> Result<Vec<crate::team::Duty>, FormatError> {
    let mut duties = Vec::new();
    for t in &w.tasks {
        if t.robot.is_none() && t.robots.is_none() {
            continue;
        }
        let task = window_of(t).task;
        let needle = format!("target: \"{}\"", t.target);
        let robots = t.robots.unwrap_or(1);
        if task.kind == crate::state::TaskKind::Avoid {
            return Err(at(
                &needle,
                format!(
                    "task '{}' is an avoid task: every robot of a team keeps away, so it takes no `robot` or `robots`",
                    task.id()
                ),
            ));
        }
        if robots == 0 || robots > team.len() {
            return Err(at(
                &needle,
                format!(
                    "task '{}' asks for {robots} robots; the world has {} (`robots` must be in 1..={})",
                    task.id(),
                    team.len(),
                    team.len()
                ),
            ));
        }
        if let Some(r) = &t.robot {
            if !team.iter().any(|m| &m.id == r) {
                let ids: Vec<&str> = team.iter().map(|m| m.id.as_str()).collect();
                return Err(at(
                    &needle,
                    format!(
                        "task '{}' names robot '{r}'; the world's robots are {}",
                        task.id(),
                        ids.join(", ")
                    ),
                ));
            }
            if robots > 1 {
                return Err(at(
                    &needle,
                    format!(
                        "task '{}' names one robot and asks for {robots}: give one or the other",
                        task.id()
                    ),
                ));
            }
        }
        duties.push(crate::team::Duty { task, robot: t.robot.clone(), robots });
    }
    Ok(duties)
}

/// The 1-based line and column of the first occurrence of `needle` in `text` outside `//`
/// comments, or (0, 0).
fn find(text: &str, needle: &str) -> (usize, usize) {
    for (i, line) in text.lines().enumerate() {
        // Cut a `//` comment that starts outside a string literal.
        let mut in_str = false;
        let mut code_end = line.len();
        let b = line.as_bytes();
        for k in 0..b.len() {
            match b[k] {
                b'"' if k == 0 || b[k - 1] != b'\\' => in_str = !in_str,
                b'/' if !in_str && b.get(k + 1) == Some(&b'/') => {
                    code_end = k;
                    break;
                }
                _ => {}
            }
        }
        if let Some(c) = line[..code_end].find(needle) {
            return (i + 1, line[..c].chars().count() + 1);
        }
    }
    (0, 0)
}

/// RON text of a world (or of its parts) as `T`: `pose: (x: …)` for an optional pose as well as
/// `Some(…)`; errors at RON's line and column in `file`.
fn from_ron<T: serde::de::DeserializeOwned>(text: &str, file: &str) -> Result<T, FormatError> {
    let options = ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
    options.from_str(text).map_err(|e| FormatError {
        file: file.into(),
        line: e.position.line,
        column: e.position.col,
        message: e.code.to_string(),
    })
}

/// The task and window a task entry of a world file says.
fn window_of(t: &schema::TaskSpec) -> TaskWindow {
    TaskWindow {
        task: Task { primary: t.primary, ..Task::new(t.kind, t.target.clone()) },
        from: t.from,
        to: t.to,
    }
}

/// Loads and checks a world file.
pub fn load(path: &Path) -> Result<World, FormatError> {
    let text = crate::formats::read_text(path, "a world file (RON)")?;
    parse(&text, path)
}

/// [`load`] from text; `path` names the file and anchors relative paths.
pub fn parse(text: &str, path: &Path) -> Result<World, FormatError> {
    let file = path.display().to_string();
    let w: WorldFile = from_ron(text, &file)?;
    // An error at the first occurrence of `needle`.
    let at = |needle: &str, message: String| {
        let (line, column) = find(text, needle);
        FormatError { file: file.clone(), line, column, message }
    };
    let dir = path.parent().unwrap_or(Path::new("."));
    if w.spaces.is_empty() {
        return Err(at("spaces", "a world needs at least one space".into()));
    }
    // The robot, or the team.
    let specs: Vec<&schema::RobotSpec> = match (&w.robot, w.robots.as_slice()) {
        (Some(_), [_, ..]) => {
            return Err(at("robots", "give the world a `robot` or `robots`, not both".into()));
        }
        (Some(r), []) => vec![r],
        (None, []) => {
            return Err(at("robot", "the world needs a `robot` (or a team: `robots: [...]`)".into()));
        }
        (None, list) => list.iter().collect(),
    };
    let mut team: Vec<TeamRobot> = Vec::new();
    for spec in &specs {
        let robot = robot_of(spec, dir, specs.len() > 1, &at)?;
        if team.iter().any(|o| o.id == robot.id) {
            return Err(at(&format!("\"{}\"", robot.id), format!("two robots are '{}'", robot.id)));
        }
        team.push(robot);
    }
    let r = specs[0];
    // The cost maps are the widest robot's: conservative for every robot of a team.
    let inflation = team
        .iter()
        .map(|m| m.inflation)
        .max_by(|a, b| a.inscribed_radius.total_cmp(&b.inscribed_radius))
        .unwrap_or(team[0].inflation);
    let footprint = team[0].footprint.clone();
    // The spaces, in order (derived spaces refer to earlier grids).
    let mut spaces: Vec<(String, Built, AreaMap)> = Vec::new();
    let mut edge_models = Vec::new();
    // The edge models of the space being built, if it has any.
    let mut models_here = None;
    // Segmentations already made, by grid and parameters: `RoomsFromGrid` and `RoomGraph` on
    // the same grid segment it once.
    let mut found: Vec<(String, crate::segment::Params, std::sync::Arc<crate::segment::Segmentation>)> =
        Vec::new();
    for spec in &w.spaces {
        let name = spec.name().to_string();
        if spaces.iter().any(|(n, ..)| *n == name) {
            return Err(at(&format!("\"{name}\""), format!("two spaces are named '{name}'")));
        }
        let here = |m: String| at(&format!("\"{name}\""), format!("space '{name}': {m}"));
        let grid_named = |g: &str| {
            spaces.iter().find_map(|(n, b, _)| match b {
                Built::Grid(grid) if n == g => Some(grid.clone()),
                _ => None,
            })
        };
        // The rooms found in a grid, and their labels given by pointing.
        let mut segment_for =
            |grid: &str, g: &GridSpace, labels: &[schema::PointLabel], params: crate::segment::Params| {
                let seg = match found.iter().find(|(n, p, _)| n == grid && *p == params) {
                    Some((.., s)) => s.clone(),
                    None => {
                        let s = std::sync::Arc::new(
                            crate::segment::segment_grid(g, &params).map_err(|e| here(e.to_string()))?,
                        );
                        found.push((grid.to_string(), params, s.clone()));
                        s
                    }
                };
                if seg.rooms.is_empty() {
                    return Err(here("no room found in the grid (is it all walls or unknown?)".into()));
                }
                let points: Vec<_> = labels.iter().map(|l| (l.at, l.label.clone())).collect();
                let names = crate::segment::export::labels_at(&seg, &points).map_err(&here)?;
                Ok((seg, names))
            };
        let built = match spec {
            SpaceSpec::Grid { resolution, origin, rows, free, unknown, labels, .. } => {
                let refs: Vec<&str> = rows.iter().map(String::as_str).collect();
                if refs.is_empty() {
                    return Err(here("the grid has no rows".into()));
                }
                let mut g = GridSpace::from_ascii(&refs, *resolution, *origin, free, unknown)
                    .map_err(|e| here(e.to_string()))?;
                let cells = g.cells().to_vec();
                g = GridSpace::new(g.width(), g.height(), g.resolution(), g.origin(), cells, r.unknown)
                    .map_err(|e| here(e.to_string()))?;
                for l in labels {
                    g.label_polygon(&l.polygon, &l.label).map_err(|e| here(e.to_string()))?;
                }
                Built::Grid(Arc::new(g))
            }
            SpaceSpec::RosMap { yaml, labels, .. } => {
                let mut m = crate::formats::rosmap::read(&dir.join(yaml), r.unknown)
                    .map_err(|e| at(&format!("\"{yaml}\""), format!("space '{name}': {e}")))?;
                for l in labels {
                    m.grid.label_polygon(&l.polygon, &l.label).map_err(|e| here(e.to_string()))?;
                }
                Built::Grid(Arc::new(m.grid))
            }
            SpaceSpec::Topological { places, edges, edge_models: models, block_below, .. } => {
                let mut t = TopoSpace::new();
                for p in places {
                    t.add_place(p.clone())
                        .map_err(|e| at(&format!("\"{}\"", p.name), format!("space '{name}': {e}")))?;
                }
                for e in edges {
                    let add = |t: &mut TopoSpace, a: &str, b: &str| {
                        t.add_link(a, b, e.link.clone())
                            .map_err(|err| at(&format!("\"{}\"", e.to), format!("space '{name}': {err}")))
                    };
                    add(&mut t, &e.from, &e.to)?;
                    if e.both_ways {
                        add(&mut t, &e.to, &e.from)?;
                    }
                }
                if t.is_empty() {
                    return Err(here("the graph has no places".into()));
                }
                if let Some(f) = models {
                    let set = crate::temporal::ModelSet::load(&dir.join(f))
                        .map_err(|e| at(&format!("\"{f}\""), format!("space '{name}': {e}")))?;
                    t.apply_edge_models(&set, w.time, *block_below).map_err(|e| here(e.to_string()))?;
                    models_here = Some((Arc::new(set), *block_below));
                }
                Built::Topo(t)
            }
            SpaceSpec::Rooms { rooms, doors, .. } => {
                Built::Rooms(RoomSpace::new(rooms.clone(), doors.clone()).map_err(|e| here(e.to_string()))?)
            }
            SpaceSpec::Tmap2 { file: f, obstacles, .. }
            | SpaceSpec::RouteGraph { file: f, obstacles, .. } => {
                let p = dir.join(f);
                let read = if matches!(spec, SpaceSpec::Tmap2 { .. }) {
                    crate::formats::tmap::read_tmap2(&p).map(|(_, t)| t)
                } else {
                    crate::formats::geojson::read_route_graph(&p)
                };
                let mut t = read.map_err(|e| at(&format!("\"{f}\""), format!("space '{name}': {e}")))?;
                if let Some(g) = obstacles {
                    t = t.with_obstacles(
                        grid_named(g).ok_or_else(|| here(format!("no grid named '{g}' before it")))?,
                    );
                }
                Built::Topo(t)
            }
            SpaceSpec::GraphFromGrid { grid, spacing, .. } => {
                let g = grid_named(grid).ok_or_else(|| here(format!("no grid named '{grid}' before it")))?;
                let cost = crate::costmap::costmap(&*g, &inflation);
                Built::Topo(topo_from_grid(g, *spacing, Some(&cost)).map_err(|e| here(e.to_string()))?)
            }
            SpaceSpec::RoomsFromGrid { grid, rooms, min_door_width, labels, segmentation, .. } => {
                let g = grid_named(grid).ok_or_else(|| here(format!("no grid named '{grid}' before it")))?;
                if rooms.is_empty() {
                    let (seg, names) = segment_for(grid, &g, labels, segmentation.params(*min_door_width))?;
                    Built::Rooms(
                        crate::segment::export::room_space(&seg, &names).map_err(|e| here(e.to_string()))?,
                    )
                } else {
                    if !labels.is_empty() {
                        return Err(here(
                            "`labels` are for found rooms; outlines carry their own label".into(),
                        ));
                    }
                    Built::Rooms(
                        rooms_from_grid(&g, rooms, *min_door_width).map_err(|e| here(e.to_string()))?,
                    )
                }
            }
            SpaceSpec::RoomGraph { grid, min_door_width, labels, segmentation, .. } => {
                let g = grid_named(grid).ok_or_else(|| here(format!("no grid named '{grid}' before it")))?;
                let (seg, names) = segment_for(grid, &g, labels, segmentation.params(*min_door_width))?;
                Built::Topo(
                    crate::segment::graph::room_graph(&seg, &names, Some(g))
                        .map_err(|e| here(e.to_string()))?,
                )
            }
        };
        edge_models.push(models_here.take());
        let cost = crate::costmap::costmap(built.space(), &inflation);
        spaces.push((name, built, cost));
    }
    // The entities, their tracks and the tasks' windows.
    let mut actors = Vec::new();
    for e in &w.entities {
        let here = |m: String| at(&format!("\"{}\"", e.id), format!("entity '{}': {m}", e.id));
        let (pose, track) = match (&e.track, e.pose) {
            (Some(_), Some(_)) => {
                return Err(here(
                    "give a `pose` or a `track`, not both (a track gives the pose at every time)".into(),
                ));
            }
            (Some(t), None) => {
                let track =
                    Track::new(&e.id, t.keyframes.clone(), t.hold).map_err(|err| here(err.to_string()))?;
                let (first, _) = track.span();
                (track.at(first).map(|(p, _)| p).unwrap_or_default(), Some(track))
            }
            (None, Some(p)) => (p, None),
            (None, None) => return Err(here("needs a `pose` or a `track`".into())),
        };
        let mut entity = Entity::new(e.id.clone(), e.kind, pose).moving(e.velocity);
        entity.tags = e.tags.clone();
        if !entity.pose.is_finite() {
            return Err(here("pose must be finite".into()));
        }
        if !entity.velocity.is_finite() {
            return Err(here("velocity must be finite".into()));
        }
        actors.push(Actor { entity, track });
    }
    for f in &w.track_files {
        let tracks = crate::timeline::read_tracks_csv(&dir.join(f))?;
        for (id, track) in tracks {
            if actors.iter().any(|a| a.entity.id == id) {
                return Err(at(
                    &format!("\"{f}\""),
                    format!("track file '{f}': id '{id}' is already an entity"),
                ));
            }
            let (first, _) = track.span();
            let pose = track.at(first).map(|(p, _)| p).unwrap_or_default();
            actors.push(Actor {
                entity: Entity::new(id, crate::state::EntityKind::Person, pose),
                track: Some(track),
            });
        }
    }
    if w.tasks.is_empty() {
        return Err(at("tasks", "a world needs at least one task".into()));
    }
    let windows: Vec<TaskWindow> = w.tasks.iter().map(window_of).collect();
    let timeline = Timeline::new(actors, windows).map_err(|e| {
        let needle = match &e {
            TimelineError::TargetAbsent { target, .. }
            | TimelineError::BadWindow { target, .. }
            | TimelineError::State(crate::state::StateError::UnknownEntity { target, .. }) => {
                format!("target: \"{target}\"")
            }
            TimelineError::State(crate::state::StateError::DuplicateId(id)) => format!("\"{id}\""),
            _ => "entities".into(),
        };
        at(&needle, e.to_string())
    })?;
    for (i, s) in w.sensors.iter().enumerate() {
        s.validate().map_err(|m| at(&format!("\"{}\"", s.id), m))?;
        if w.sensors[..i].iter().any(|o| o.id == s.id) {
            return Err(at(&format!("\"{}\"", s.id), format!("two sensors are '{}'", s.id)));
        }
    }
    let timeline = timeline.with_sensors(w.sensors.clone());
    let state = timeline.at(w.time).map_err(|e| at("entities", e.to_string()))?;
    // The library (reading the temporal signatures' model files) and the layers.
    let mut library = w.library.clone();
    for (n, s) in library.iter_mut() {
        if let crate::library::Signature::File(f) = s {
            *s = f
                .resolve(dir)
                .map_err(|e| at(&format!("\"{}\"", f.path), format!("signature '{n}': {e}")))?;
        }
        if let crate::library::Signature::Temporal(t) = s {
            t.load(dir).map_err(|e| at(&format!("\"{}\"", t.models), format!("signature '{n}': {e}")))?;
        }
    }
    for (n, s) in &library {
        s.validate().map_err(|e| at(&format!("\"{n}\""), format!("signature '{n}': {e}")))?;
    }
    let task_layers = task_layers(&w, &library, timeline.tasks(), &at)?;
    let config = task_layers.config_for(state.tasks()).map_err(|e| at("tasks", e.to_string()))?;
    let duties = duties_of(&w, &team, &at)?;
    // Every robot must start on every representation, and on a grid in a cell it may be in.
    for (n, b, _) in &spaces {
        for m in &team {
            let (pose, who) = (m.pose, m.called());
            let needle = if m.named { format!("\"{}\"", m.id) } else { "pose".to_string() };
            let Some(a) = b.space().locate(pose.position()) else {
                return Err(at(&needle, format!("{who} at ({}, {}) is outside space '{n}'", pose.x, pose.y)));
            };
            if let Built::Grid(g) = b
                && !g.passable(a)
            {
                let what = match g.cells()[a] {
                    crate::space::Occupancy::Unknown => {
                        "unknown space (the robot's `unknown` policy is Lethal)"
                    }
                    _ => "an occupied cell",
                };
                return Err(at(
                    &needle,
                    format!(
                        "{who} at ({}, {}) starts in {what} of space '{n}': no path can leave it; move its `pose`",
                        pose.x, pose.y
                    ),
                ));
            }
        }
    }
    Ok(World {
        name: w.name.clone(),
        path: path.to_path_buf(),
        spaces,
        robot: r.pose,
        inflation,
        footprint,
        team,
        duties,
        state,
        tasks: timeline.tasks().iter().map(|t| t.task.clone()).collect(),
        timeline,
        time: w.time,
        config,
        task_layers,
        file: WorldFile { library, ..w },
        edge_models,
    })
}

/// An error at the first occurrence of a needle.
type At<'a> = dyn Fn(&str, String) -> FormatError + 'a;

/// The layers of every task and φ, λ and the selection: unbound `layers` are the primary
/// task's, bound ones (and a task's own `layers`) that task's; every task active together with
/// another over an interval needs exactly one primary among them.
fn task_layers(
    w: &WorldFile,
    library: &std::collections::BTreeMap<String, crate::library::Signature>,
    windows: &[TaskWindow],
    at: &At,
) -> Result<TaskLayers, FormatError> {
    let known: Vec<&str> = library.keys().map(String::as_str).collect();
    let signature = |l: &schema::LayerSpec| {
        library.get(&l.signature).cloned().ok_or_else(|| {
            at(
                &format!("signature: \"{}\"", l.signature),
                format!(
                    "layer names unknown signature '{}' (the library has: {})",
                    l.signature,
                    if known.is_empty() { "nothing".to_string() } else { known.join(", ") }
                ),
            )
        })
    };
    let ids: Vec<String> = windows.iter().map(|t| t.task.id()).collect();
    for (i, id) in ids.iter().enumerate() {
        if ids[..i].contains(id) {
            return Err(at(
                &format!("target: \"{}\"", windows[i].task.target),
                format!("two tasks are '{id}'"),
            ));
        }
    }
    // Unbound world layers: the one-task form, weighted by `phi` or by their own weights.
    let unbound: Vec<&schema::LayerSpec> = w.layers.iter().filter(|l| l.task.is_none()).collect();
    let phi = w.phi.clone().unwrap_or(if unbound.is_empty() {
        Phi::WeightedGeometricMean(Vec::new())
    } else {
        Phi::Product
    });
    let phi_weights = matches!(&phi, Phi::WeightedSum(v) | Phi::WeightedGeometricMean(v) if !v.is_empty());
    let mut weights = Vec::new();
    let mut layers = Vec::new();
    for l in &unbound {
        if phi_weights && l.weight.is_some() {
            return Err(at(
                "weight",
                format!("layer '{}': give weights in `phi` or on the layers, not both", l.signature),
            ));
        }
        let mut layer = Layer::new(l.signature.clone(), signature(l)?);
        layer.crop_below = l.crop_below;
        layers.push(layer);
        weights.push(l.weight.unwrap_or(1.0));
    }
    let phi = if phi_weights { phi } else { phi.reweighted(weights) };
    let base =
        Config { layers, phi, unknown: 0.0, lambda: w.lambda, select: w.select, gain_weight: w.gain_weight };
    base.validate().map_err(|e: Error| {
        let needle = match &e {
            Error::Gain(_) => "lambda",
            Error::Compose(_) => "phi",
            Error::Param(p) if p.of == "selection" => "select",
            _ => "layers",
        };
        at(needle, e.to_string())
    })?;
    let task_layer = |l: &schema::LayerSpec| -> Result<TaskLayer, FormatError> {
        let weight = l.weight.unwrap_or(1.0);
        if !(weight.is_finite() && weight >= 0.0) {
            return Err(at(
                "weight",
                format!("layer '{}': weight must be finite and ≥ 0, got {weight}", l.signature),
            ));
        }
        Ok(TaskLayer {
            name: l.signature.clone(),
            signature: signature(l)?,
            weight,
            crop_below: l.crop_below,
        })
    };
    let mut own: Vec<(Task, Vec<TaskLayer>)> = Vec::new();
    for (spec, window) in w.tasks.iter().zip(windows) {
        if let Some(list) = &spec.layers {
            if list.is_empty() {
                return Err(at(
                    "layers",
                    format!(
                        "task '{}' has no layers (leave `layers` out for its kind's defaults)",
                        window.task.id()
                    ),
                ));
            }
            if let Some(l) = list.iter().find(|l| l.task.is_some()) {
                return Err(at(
                    "task:",
                    format!("layer '{}' is inside a task already: leave out its `task`", l.signature),
                ));
            }
            own.push((window.task.clone(), list.iter().map(task_layer).collect::<Result<_, _>>()?));
        }
    }
    for l in w.layers.iter().filter(|l| l.task.is_some()) {
        let id = l.task.as_deref().unwrap_or_default();
        let Some(window) = windows.iter().find(|t| t.task.id() == id) else {
            return Err(at(
                &format!("\"{id}\""),
                format!(
                    "layer '{}' is bound to task '{id}', which the world does not have (its tasks: {})",
                    l.signature,
                    ids.join(", ")
                ),
            ));
        };
        let layer = task_layer(l)?;
        match own.iter_mut().find(|(t, _)| t.same(&window.task)) {
            Some((_, list)) => list.push(layer),
            None => own.push((window.task.clone(), vec![layer])),
        }
    }
    let primaries = check_primaries(windows, at)?;
    // An avoid task that takes the shared layers must not be made of a distance band, which
    // scores only areas near its target: it would go to the person it should avoid.
    for window in windows.iter().filter(|w| w.task.kind == crate::state::TaskKind::Avoid) {
        let t = &window.task;
        let mine: Vec<&schema::LayerSpec> = match own.iter().find(|(o, _)| o.same(t)) {
            Some(_) => w
                .tasks
                .iter()
                .zip(windows)
                .filter(|(_, win)| win.task.same(t))
                .flat_map(|(spec, _)| spec.layers.iter().flatten())
                .chain(w.layers.iter().filter(|l| l.task.as_deref() == Some(t.id().as_str())))
                .collect(),
            None if primaries.iter().any(|p| p.same(t)) => unbound.clone(),
            None => Vec::new(),
        };
        if let Some(l) = mine
            .iter()
            .find(|l| matches!(library.get(&l.signature), Some(crate::library::Signature::DistanceBand(_))))
        {
            return Err(at(
                &format!("target: \"{}\"", t.target),
                format!(
                    "task '{}' would take layer '{}', a DistanceBand that scores only areas near '{}': an avoid \
                     task made of it goes to the person; give the task `layers` of its own (e.g. a KeepAway), \
                     or leave out the world's `layers` for the defaults of Avoid",
                    t.id(),
                    l.signature,
                    t.target
                ),
            ));
        }
    }
    Ok(TaskLayers { base, own })
}

/// Tasks active together need exactly one primary among them. Windows are half open
/// ([`TaskWindow::active`]), so the sets change only at window bounds: the midpoints between
/// bounds, and a time before and after them all, see every set.
/// Returns the tasks that are primary in some set.
fn check_primaries(windows: &[TaskWindow], at: &At) -> Result<Vec<Task>, FormatError> {
    let mut bounds: Vec<f64> = windows.iter().flat_map(|w| w.from.into_iter().chain(w.to)).collect();
    bounds.sort_by(f64::total_cmp);
    bounds.dedup();
    let mut probes: Vec<f64> = bounds.windows(2).map(|b| b[0] + (b[1] - b[0]) / 2.0).collect();
    match (bounds.first(), bounds.last()) {
        (Some(&a), Some(&b)) => probes.extend([a - 1.0, b + 1.0]),
        _ => probes.push(0.0),
    }
    let mut ever = Vec::new();
    for t in probes {
        let active: Vec<&Task> = windows.iter().filter(|w| w.active(t)).map(|w| &w.task).collect();
        let primaries = active.iter().filter(|t| t.primary).count();
        if active.len() < 2 || primaries == 1 {
            if let Some(p) = active.iter().find(|t| t.primary).or(active.first()) {
                ever.push((*p).clone());
            }
            continue;
        }
        let names: Vec<String> = active.iter().map(|t| format!("'{}'", t.id())).collect();
        let when = if t.is_finite() { format!(" (at t = {t} s, for one)") } else { String::new() };
        return Err(if primaries == 0 {
            at(
                "tasks",
                format!(
                    "tasks {} are active together{when} but none is marked `primary: true`: mark the one the goal is for",
                    names.join(", ")
                ),
            )
        } else {
            at(
                "primary",
                format!("tasks {} are active together{when} and more than one is primary", names.join(", ")),
            )
        });
    }
    Ok(ever)
}

impl World {
    /// Moves the world to time `t`: s_E(t) and τ(t) from the timeline, and the traversability
    /// of modelled edges. Temporal signatures read the time from the state.
    pub fn set_time(&mut self, t: f64) -> Result<(), Error> {
        if !t.is_finite() {
            return Err(Error::Parameter(format!("the world time must be finite, got {t}")));
        }
        self.state = self.timeline.at(t).map_err(|e| Error::Parameter(e.to_string()))?;
        self.config = self.task_layers.config_for(self.state.tasks())?;
        for ((_, built, _), models) in self.spaces.iter_mut().zip(&self.edge_models) {
            if let (Built::Topo(topo), Some((set, block))) = (built, models) {
                topo.apply_edge_models(set, t, *block).map_err(|e| Error::Parameter(e.to_string()))?;
            }
        }
        self.time = t;
        Ok(())
    }

    /// A new set of tasks from RON text in the syntax of the world's `tasks`
    /// (`[(kind: Follow, target: "alice", primary: true), (kind: Avoid, target: "bob")]`),
    /// composed with the world's library, layers, φ, λ and selection: their windows and their
    /// layers. Targets are not checked against the world's entities (a tracker may report them
    /// later); everything else is checked as [`load`] checks it. `name` names the text in errors.
    pub fn parse_tasks(&self, text: &str, name: &str) -> Result<(Vec<TaskWindow>, TaskLayers), FormatError> {
        let tasks: Vec<schema::TaskSpec> = from_ron(text, name)?;
        let at = |needle: &str, message: String| {
            let (line, column) = find(text, needle);
            FormatError { file: name.into(), line, column, message }
        };
        let mut windows = Vec::with_capacity(tasks.len());
        for (index, t) in tasks.iter().enumerate() {
            let (from, to) = (t.from.unwrap_or(f64::NEG_INFINITY), t.to.unwrap_or(f64::INFINITY));
            if t.from.is_some_and(|v| !v.is_finite()) || t.to.is_some_and(|v| !v.is_finite()) || from > to {
                let e =
                    crate::timeline::TimelineError::BadWindow { index, target: t.target.clone(), from, to };
                return Err(at(&format!("target: \"{}\"", t.target), e.to_string()));
            }
            windows.push(window_of(t));
        }
        let file = WorldFile { tasks, ..self.file.clone() };
        let layers = task_layers(&file, &file.library, &windows, &at)?;
        Ok((windows, layers))
    }

    /// The world on another map: its entities, tasks, robot and layers over `grid` (named
    /// `name`) as its one space, with the cost map of the world's inflation. The spaces of the
    /// file are dropped, those made from its grid as well. The robot must start in a passable
    /// cell of the new grid.
    pub fn with_grid(&self, name: &str, grid: GridSpace) -> Result<World, Error> {
        let Some(start) = grid.locate(self.robot.position()) else {
            return Err(Error::Parameter(format!(
                "the robot at ({}, {}) is outside the grid",
                self.robot.x, self.robot.y
            )));
        };
        if !grid.passable(start) {
            return Err(Error::Parameter(format!(
                "the robot at ({}, {}) starts in a cell of the grid that is not passable (occupied, or unknown with the Lethal policy)",
                self.robot.x, self.robot.y
            )));
        }
        let cost = crate::costmap::costmap(&grid, &self.inflation);
        Ok(World {
            spaces: vec![(name.to_string(), Built::Grid(Arc::new(grid)), cost)],
            edge_models: vec![None],
            ..self.clone()
        })
    }

    /// The team of the world's robots over space `index` ([`crate::team::Team`]): each robot a
    /// member (its footprint's circumscribed radius keeps goals apart), the tasks' duties, the
    /// space's cost map (the widest robot's).
    pub fn team(
        &self,
        index: usize,
        params: crate::team::TeamParams,
    ) -> Result<crate::team::Team<'_>, Error> {
        let (_, built, cost) = self.space_at(index)?;
        crate::team::Team::new(
            built.space(),
            cost,
            self.task_layers.clone(),
            self.team.iter().map(TeamRobot::member).collect(),
            self.duties.clone(),
            params,
        )
    }

    /// The player of the world's robot on space `index` ([`crate::live::Player`]): the loop over
    /// the world's timeline with its tasks and layers, the robot at its start pose, driving
    /// `dt` seconds between steps when it drives.
    pub fn player(
        &self,
        index: usize,
        options: &crate::live::PlayOptions,
        dt: f64,
    ) -> Result<crate::live::Player<'_>, Error> {
        let (_, built, cost) = self.space_at(index)?;
        crate::live::Player::new(
            built.space(),
            cost,
            self.task_layers.clone(),
            self.timeline.clone(),
            options,
            dt,
            self.robot,
        )
        .map(|p| p.with_robot_radius(self.footprint.circumscribed_radius))
    }

    /// The player of the world's team on space `index` ([`crate::team::TeamPlayer`]).
    pub fn team_player(
        &self,
        index: usize,
        options: &crate::live::PlayOptions,
        dt: f64,
    ) -> Result<crate::team::TeamPlayer<'_>, Error> {
        let team = self.team(index, crate::team::TeamPlayer::params(options)?)?;
        let ids = self.team.iter().map(|m| m.id.clone()).collect();
        crate::team::TeamPlayer::new(
            team,
            self.space_at(index)?.1.space(),
            self.timeline.clone(),
            ids,
            self.robot_poses(),
            options,
            dt,
        )
    }

    /// Space `index`, or an error naming how many there are.
    fn space_at(&self, index: usize) -> Result<&(String, Built, AreaMap), Error> {
        self.spaces.get(index).ok_or_else(|| {
            Error::Parameter(format!("the world has {} spaces, not {}", self.spaces.len(), index + 1))
        })
    }

    /// The start poses of the world's robots, in order.
    pub fn robot_poses(&self) -> Vec<Pose2> {
        self.team.iter().map(|m| m.pose).collect()
    }

    /// One tick of the STAM over space `index` for the tasks active at the world's time: one
    /// A_E for the whole set, β for its primary task.
    pub fn tick(&self, index: usize) -> Result<crate::pipeline::Outcome, Error> {
        let (_, built, cost) = self.spaces.get(index).ok_or_else(|| {
            Error::Parameter(format!("the world has {} spaces, not {}", self.spaces.len(), index + 1))
        })?;
        let task = self
            .state
            .primary()
            .ok_or_else(|| Error::Parameter(format!("no task is active at t = {} s", self.time)))?;
        let mut stam = crate::pipeline::Stam::new(self.config.clone())?;
        stam.tick(built.space(), cost, &self.state, task, self.robot)
    }
}
