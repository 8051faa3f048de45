//! The live ROS 2 node (feature `ros2`): one participant, the live loop between its inputs and
//! its outputs.
//!
//! | topic | type | QoS | what |
//! | --- | --- | --- | --- |
//! | `--map-topic` (`/map`) in | `nav_msgs/msg/OccupancyGrid` | reliable, transient local | the grid E (replaces the world's; cost map recomputed) |
//! | `--people-topic` (`/people`) in | `people_msgs/msg/People` | best effort (matches reliable publishers too) | people by name; absent after `person_timeout` |
//! | `/tf` in, `/tf_static` in | `tf2_msgs/msg/TFMessage` | best effort; reliable, transient local | the robot's pose: global frame → … → base frame |
//! | `/stam/tasks` in | `std_msgs/msg/String` | reliable | τ(t) in the world's RON syntax; a bad list is logged, the previous one kept |
//! | `/clock` in (`--use-sim-time`) | `rosgraph_msgs/msg/Clock` | best effort | the time |
//! | `/stam/<kind>_<target>/composed`, `…/gain` out | `nav_msgs/msg/OccupancyGrid` | reliable, transient local, depth 1 | A_E of the set and m, when they change |
//! | `/stam/<kind>_<target>/affordance/<layer>` out (`layers`) | `nav_msgs/msg/OccupancyGrid` | the same | each A_E^i, under its own task |
//! | `/stam/cost` out | `nav_msgs/msg/OccupancyGrid` | the same | the cost map, once per map |
//! | `/stam/keepout_mask` out | `nav_msgs/msg/OccupancyGrid` | the same | 100 where a constraint crops, 0 elsewhere |
//! | `/stam/costmap_filter_info` out | `nav2_msgs/msg/CostmapFilterInfo` | the same | type 0 (keepout), base 0, multiplier 1, naming the mask |
//! | `/stam/<kind>_<target>/goal` out | `geometry_msgs/msg/PoseStamped` | the same | β, when it changes |
//! | `/stam/<kind>_<target>/path` out | `nav_msgs/msg/Path` | the same | the path, its last pose facing as β |
//! | `--goal-topic` out (off) | `geometry_msgs/msg/PoseStamped` | reliable, volatile | β when it changes, for nav2's `bt_navigator` (`/goal_pose`) |
//!
//! A tick runs when people arrive (at most twice per `rate` period) and at `rate` otherwise;
//! between ticks the node sleeps in `poll`, so it costs nothing when nothing happens.

use super::{PeopleTracker, TfBuffer, grid_from_msg, path_poses, state_at, task_topic};
use crate::costmap::costmap;
use crate::formats::bag::topic_part;
use crate::formats::msg::{self, Clock, CostmapFilterInfo, OccupancyGrid, People, StringMsg, TfMessage};
use crate::live::{Live, LiveParams, Tick};
use crate::space::{GridSpace, Space};
use crate::state::Task;
use crate::tasks::TaskLayers;
use crate::timeline::TaskWindow;
use crate::world::{Built, World};
use ros2_client::dds::rustdds::mio1::{Events, Interest, Poll, Token};
use ros2_client::{
    Context, ContextOptions, MessageTypeName, Name, Node, NodeName, NodeOptions, Publisher, QosProfile,
    Subscription,
    qos::{Durability, History, WhenFull},
};
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant, SystemTime};

/// Errors that end the node (bad input on the wire never does: it is logged and skipped).
#[derive(Debug, thiserror::Error)]
pub enum RosError {
    /// DDS could not be set up (participant, topic, reader or writer).
    #[error("ROS 2: {0}")]
    Dds(String),
    /// A parameter out of range, or a topic or node name ROS does not accept.
    #[error("{0}")]
    Parameter(String),
    /// The live loop failed.
    #[error(transparent)]
    Stam(#[from] crate::Error),
}

fn dds(e: impl std::fmt::Debug) -> RosError {
    RosError::Dds(format!("{e:?}"))
}

/// How the node runs.
#[derive(Debug, Clone)]
pub struct NodeParams {
    /// The node's name (`stam`).
    pub name: String,
    /// Ticks per second when no people arrive.
    pub rate: f64,
    /// The DDS domain (`ROS_DOMAIN_ID`).
    pub domain: u16,
    /// The map topic.
    pub map_topic: String,
    /// The people topic.
    pub people_topic: String,
    /// The frame of the map and of everything published.
    pub global_frame: String,
    /// The robot's frame.
    pub base_frame: String,
    /// Where β goes when it changes (`/goal_pose` for nav2), if anywhere.
    pub goal_topic: Option<String>,
    /// Stop after this long, seconds.
    pub duration: Option<f64>,
    /// Take the time from `/clock`.
    pub use_sim_time: bool,
    /// A person not reported for this long is absent, seconds.
    pub person_timeout: f64,
    /// Publish every A_E^i too (one grid per layer and tick it changes).
    pub layers: bool,
    /// The live loop's parameters.
    pub live: LiveParams,
}

impl Default for NodeParams {
    fn default() -> Self {
        Self {
            name: "stam".into(),
            rate: 10.0,
            domain: 0,
            map_topic: "/map".into(),
            people_topic: "/people".into(),
            global_frame: "map".into(),
            base_frame: "base_link".into(),
            goal_topic: None,
            duration: None,
            use_sim_time: false,
            person_timeout: 1.0,
            layers: false,
            live: LiveParams::default(),
        }
    }
}

/// Largest tick rate, Hz.
pub const MAX_RATE: f64 = 1000.0;
/// Longest `--duration`, seconds (a year).
pub const MAX_DURATION: f64 = 365.0 * 86_400.0;

impl NodeParams {
    /// Checks the numbers and the names.
    pub fn validate(&self) -> Result<(), RosError> {
        let bad = |m: String| Err(RosError::Parameter(m));
        if !(self.rate.is_finite() && self.rate > 0.0 && self.rate <= MAX_RATE) {
            return bad(format!("rate must be in (0, {MAX_RATE}] ticks per second, got {}", self.rate));
        }
        if let Some(d) = self.duration
            && !(d.is_finite() && (0.0..=MAX_DURATION).contains(&d))
        {
            return bad(format!("duration must be in [0, {MAX_DURATION}] seconds, got {d}"));
        }
        if !(self.person_timeout.is_finite() && self.person_timeout > 0.0) {
            return bad(format!(
                "person timeout must be finite and > 0 seconds, got {}",
                self.person_timeout
            ));
        }
        if self.domain > 232 {
            return bad(format!("ROS domain id must be in 0..=232, got {}", self.domain));
        }
        for t in
            [Some(&self.map_topic), Some(&self.people_topic), self.goal_topic.as_ref()].into_iter().flatten()
        {
            Name::parse(t).map_err(|e| RosError::Parameter(format!("topic '{t}': {e:?}")))?;
        }
        NodeName::new("/", &self.name)
            .map_err(|e| RosError::Parameter(format!("node name '{}': {e:?}", self.name)))?;
        self.live.validate().map_err(|e| RosError::Parameter(e.to_string()))
    }
}

/// What a run did.
#[derive(Debug, Clone, Copy, Default)]
pub struct Summary {
    /// Ticks run.
    pub ticks: usize,
    /// Ticks with a goal.
    pub goals: usize,
    /// Times β changed.
    pub goal_changes: usize,
    /// Messages skipped as bad (logged).
    pub skipped: usize,
    /// Maps received.
    pub maps: usize,
}

fn qos_latched() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::DEFAULT)
        .durability(Durability::TransientLocal)
        .history(History::KeepLast { depth: 1 })
}

fn qos_best_effort() -> QosProfile {
    QosProfile::subscription_default()
        .reliability_best_effort()
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 10 })
}

fn qos_reliable() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::DEFAULT)
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 10 })
}

/// Publishers created on first use, one per topic.
struct Outputs<T: serde::Serialize> {
    publishers: HashMap<String, Publisher<T>>,
    type_name: (&'static str, &'static str),
}

impl<T: serde::Serialize + std::fmt::Debug> Outputs<T> {
    fn new(package: &'static str, name: &'static str) -> Self {
        Self { publishers: HashMap::new(), type_name: (package, name) }
    }
    fn publish(&mut self, node: &mut Node, topic: &str, qos: &QosProfile, m: T) -> Result<(), String> {
        if !self.publishers.contains_key(topic) {
            let name = Name::parse(topic).map_err(|e| format!("topic '{topic}': {e:?}"))?;
            let t = node
                .create_topic(&name, MessageTypeName::new(self.type_name.0, self.type_name.1), qos)
                .map_err(|e| format!("topic '{topic}': {e:?}"))?;
            let p =
                node.create_publisher::<T>(&t, None).map_err(|e| format!("publisher '{topic}': {e:?}"))?;
            self.publishers.insert(topic.to_string(), p);
        }
        match self.publishers.get(topic) {
            Some(p) => p.publish(m).map_err(|e| format!("publish '{topic}': {e:?}")),
            None => Ok(()),
        }
    }
}

fn subscribe<T: 'static>(
    node: &mut Node,
    topic: &str,
    package: &str,
    name: &str,
    qos: &QosProfile,
) -> Result<Subscription<T>, RosError> {
    let n = Name::parse(topic).map_err(|e| RosError::Parameter(format!("topic '{topic}': {e:?}")))?;
    let t = node.create_topic(&n, MessageTypeName::new(package, name), qos).map_err(dds)?;
    node.create_subscription::<T>(&t, None).map_err(dds)
}

/// Everything the node received and keeps between ticks.
struct Received {
    tf: TfBuffer,
    people: PeopleTracker,
    windows: Vec<TaskWindow>,
    new_tasks: Option<TaskLayers>,
    new_map: Option<GridSpace>,
    clock: Option<f64>,
    people_arrived: bool,
}

/// The time: `/clock` with sim time, else the wall clock, seconds.
fn now(p: &NodeParams, r: &Received) -> f64 {
    if p.use_sim_time {
        r.clock.unwrap_or(0.0)
    } else {
        SystemTime::now().duration_since(SystemTime::UNIX_EPOCH).map(|d| d.as_secs_f64()).unwrap_or(0.0)
    }
}

/// Runs the node until `stop` is set or the duration ends. `on_tick` sees every tick (for
/// `--json`); `log` every line the node has to say (stderr in the CLI).
pub fn run(
    world: &World,
    p: &NodeParams,
    stop: &AtomicBool,
    on_tick: &mut dyn FnMut(&Tick, &[Task]),
    log: &mut dyn FnMut(&str),
) -> Result<Summary, RosError> {
    p.validate()?;
    let ctx = Context::with_options(ContextOptions::new().domain_id(p.domain)).map_err(dds)?;
    let name = NodeName::new("/", &p.name).map_err(|e| RosError::Parameter(format!("{e:?}")))?;
    let mut node = ctx.new_node(name, NodeOptions::new().enable_rosout(false)).map_err(dds)?;
    let mut inputs = Inputs {
        map: subscribe(&mut node, &p.map_topic, "nav_msgs", "OccupancyGrid", &qos_latched())?,
        people: subscribe(&mut node, &p.people_topic, "people_msgs", "People", &qos_best_effort())?,
        tf: subscribe(&mut node, "/tf", "tf2_msgs", "TFMessage", &qos_best_effort())?,
        tf_static: subscribe(
            &mut node,
            "/tf_static",
            "tf2_msgs",
            "TFMessage",
            &qos_latched().history(History::KeepLast { depth: 100 }),
        )?,
        tasks: subscribe(&mut node, "/stam/tasks", "std_msgs", "String", &qos_reliable())?,
        clock: subscribe(&mut node, "/clock", "rosgraph_msgs", "Clock", &qos_best_effort())?,
    };
    let mut poll = Poll::new().map_err(dds)?;
    inputs.register(&poll)?;
    let mut grids: Outputs<OccupancyGrid> = Outputs::new("nav_msgs", "OccupancyGrid");
    let mut poses: Outputs<msg::PoseStamped> = Outputs::new("geometry_msgs", "PoseStamped");
    let mut paths: Outputs<msg::Path> = Outputs::new("nav_msgs", "Path");
    let mut infos: Outputs<CostmapFilterInfo> = Outputs::new("nav2_msgs", "CostmapFilterInfo");
    let mut received = Received {
        tf: TfBuffer::new(),
        people: PeopleTracker::new(p.person_timeout),
        windows: world.timeline.tasks().to_vec(),
        new_tasks: None,
        new_map: None,
        clock: None,
        people_arrived: false,
    };
    let still: Vec<_> = world.state.entities().to_vec();
    let mut summary = Summary::default();
    let started = Instant::now();
    let period = Duration::from_secs_f64(1.0 / p.rate);
    let mut current: Option<(GridSpace, Vec<f32>)> = match &world.spaces[0].1 {
        Built::Grid(g) => Some(((**g).clone(), world.spaces[0].2.to_vec())),
        _ => {
            log(&format!(
                "world's first space '{}' is not a grid: waiting for {}",
                world.spaces[0].0, p.map_topic
            ));
            None
        }
    };
    let mut task_layers = world.task_layers.clone();
    let mut events = Events::with_capacity(16);
    let mut robot = world.robot;
    let mut warned: HashMap<String, Instant> = HashMap::new();
    // A line at most every 5 s per kind of trouble.
    let mut warn = |key: &str, text: String, log: &mut dyn FnMut(&str)| {
        if warned.get(key).is_none_or(|t| t.elapsed() > Duration::from_secs(5)) {
            warned.insert(key.to_string(), Instant::now());
            log(&text);
        }
    };
    let over = |started: &Instant| p.duration.is_some_and(|d| started.elapsed().as_secs_f64() >= d);
    'maps: loop {
        // Wait for a grid if the world has none.
        while current.is_none() {
            if stop.load(Ordering::Relaxed) || over(&started) {
                return Ok(summary);
            }
            poll.poll(&mut events, Some(Duration::from_millis(100))).map_err(dds)?;
            inputs.drain(world, p, &mut received, &mut summary, log);
            if let Some(g) = received.new_map.take() {
                let cost = costmap(&g, &world.inflation).to_vec();
                current = Some((g, cost));
            }
        }
        let Some((grid, cost)) = current.as_ref() else { continue };
        let t = now(p, &received);
        let stamp = |t: f64| t;
        if let Err(e) = grids.publish(
            &mut node,
            "/stam/cost",
            &qos_latched(),
            msg::occupancy_grid(grid, cost, stamp(t), &p.global_frame),
        ) {
            log(&e);
        }
        let info = CostmapFilterInfo {
            header: msg::Header { stamp: msg::Time::from_seconds(t), frame_id: p.global_frame.clone() },
            filter_type: 0,
            filter_mask_topic: "/stam/keepout_mask".into(),
            base: 0.0,
            multiplier: 1.0,
        };
        if let Err(e) = infos.publish(&mut node, "/stam/costmap_filter_info", &qos_latched(), info) {
            log(&e);
        }
        let mut live = Live::with_tasks(grid, cost, task_layers.clone(), p.live)?;
        let mut first = true;
        let mut last_tick: Option<Instant> = None;
        loop {
            if stop.load(Ordering::Relaxed) || over(&started) {
                return Ok(summary);
            }
            // Sleep until the next tick is due, or something arrives.
            let due = last_tick.map_or(Duration::ZERO, |l| period.saturating_sub(l.elapsed()));
            poll.poll(&mut events, Some(due.min(Duration::from_millis(100)))).map_err(dds)?;
            inputs.drain(world, p, &mut received, &mut summary, log);
            if let Some(g) = received.new_map.take() {
                let cost = costmap(&g, &world.inflation).to_vec();
                current = Some((g, cost));
                continue 'maps;
            }
            if let Some(tl) = received.new_tasks.take() {
                task_layers = tl.clone();
                live.set_tasks(tl)?;
            }
            let elapsed = last_tick.map_or(Duration::MAX, |l| l.elapsed());
            let people_now = received.people_arrived && elapsed >= period / 2;
            if !(people_now || elapsed >= period) {
                continue;
            }
            received.people_arrived = false;
            last_tick = Some(Instant::now());
            let t = now(p, &received);
            match received.tf.lookup(&p.global_frame, &p.base_frame) {
                Ok(pose) => robot = pose,
                Err(e) => warn("tf", format!("robot pose: {e}; using ({:.2}, {:.2})", robot.x, robot.y), log),
            }
            let state = match state_at(&still, &received.people, &received.windows, t) {
                Ok(s) => s,
                Err(e) => {
                    warn("state", format!("world state at t = {t:.3}: {e}"), log);
                    continue;
                }
            };
            if grid.locate(robot.position()).is_none() {
                warn("off-map", format!("robot at ({:.2}, {:.2}) is off the map", robot.x, robot.y), log);
            }
            // β goes out the moment it is chosen; the path and the maps follow the tick.
            let mut sent = false;
            let tick = live.tick_with(&state, robot, &mut |goal, changed| {
                if let (Ok(g), Some(task)) = (goal, state.primary())
                    && (changed || first)
                {
                    publish_goal(&mut node, p, &mut poses, task, g.pose, t, log);
                    sent = true;
                }
            })?;
            summary.ticks += 1;
            summary.goals += usize::from(tick.goal.is_ok());
            summary.goal_changes += usize::from(tick.goal_changed && tick.goal.is_ok());
            on_tick(&tick, state.tasks());
            if !sent && let (Ok(g), Some(task), true) = (&tick.goal, &tick.task, tick.goal_changed || first) {
                publish_goal(&mut node, p, &mut poses, task, g.pose, t, log);
            }
            publish_tick(&mut node, p, grid, &live, &tick, t, first, &mut grids, &mut paths, log);
            first = false;
        }
    }
}

/// The node's subscriptions.
struct Inputs {
    map: Subscription<OccupancyGrid>,
    people: Subscription<People>,
    tf: Subscription<TfMessage>,
    tf_static: Subscription<TfMessage>,
    tasks: Subscription<StringMsg>,
    clock: Subscription<Clock>,
}

impl Inputs {
    /// Every subscription wakes `poll`.
    fn register(&mut self, poll: &Poll) -> Result<(), RosError> {
        use ros2_client::dds::rustdds::mio1::event::Source;
        let sources: [&mut dyn Source; 6] = [
            &mut self.map,
            &mut self.people,
            &mut self.tf,
            &mut self.tf_static,
            &mut self.tasks,
            &mut self.clock,
        ];
        for (k, s) in sources.into_iter().enumerate() {
            poll.registry().register(s, Token(k), Interest::READABLE).map_err(dds)?;
        }
        Ok(())
    }

    /// Drains every subscription (edge-triggered polling: all that arrived).
    fn drain(
        &self,
        world: &World,
        p: &NodeParams,
        r: &mut Received,
        summary: &mut Summary,
        log: &mut dyn FnMut(&str),
    ) {
        let Inputs { map, people, tf, tf_static, tasks, clock } = self;
        fn skip(summary: &mut Summary, log: &mut dyn FnMut(&str), text: String) {
            summary.skipped += 1;
            log(&text);
        }
        loop {
            match map.take() {
                Ok(Some((m, _))) => match grid_from_msg(&m, world_unknown(world)) {
                    Ok(g) => {
                        summary.maps += 1;
                        log(&format!(
                            "map {} × {} at {} m from {}",
                            g.width(),
                            g.height(),
                            g.resolution(),
                            p.map_topic
                        ));
                        r.new_map = Some(g);
                    }
                    Err(e) => skip(summary, log, format!("{}: {e}; map skipped", p.map_topic)),
                },
                Ok(None) => break,
                Err(e) => {
                    skip(summary, log, format!("{}: {e:?}", p.map_topic));
                    break;
                }
            }
        }
        for sub in [tf_static, tf] {
            loop {
                match sub.take() {
                    Ok(Some((m, _))) => {
                        for f in r.tf.insert(&m) {
                            skip(
                                summary,
                                log,
                                format!("tf: transform of '{f}' skipped (not finite, or its own parent)"),
                            );
                        }
                    }
                    Ok(None) => break,
                    Err(e) => {
                        skip(summary, log, format!("tf: {e:?}"));
                        break;
                    }
                }
            }
        }
        loop {
            match clock.take() {
                Ok(Some((m, _))) => r.clock = Some(m.clock.seconds()),
                Ok(None) => break,
                Err(e) => {
                    skip(summary, log, format!("/clock: {e:?}"));
                    break;
                }
            }
        }
        loop {
            match people.take() {
                Ok(Some((m, _))) => {
                    let t = now(p, r);
                    for why in r.people.update(&m, &r.tf, &p.global_frame, t) {
                        skip(summary, log, format!("{}: {why}", p.people_topic));
                    }
                    r.people_arrived = true;
                }
                Ok(None) => break,
                Err(e) => {
                    skip(summary, log, format!("{}: {e:?}", p.people_topic));
                    break;
                }
            }
        }
        loop {
            match tasks.take() {
                Ok(Some((m, _))) => match world.parse_tasks(&m.data, "/stam/tasks") {
                    Ok((windows, layers)) => {
                        let ids: Vec<String> = windows.iter().map(|w| w.task.id()).collect();
                        log(&format!(
                            "/stam/tasks: now {}",
                            if ids.is_empty() { "none".into() } else { ids.join(", ") }
                        ));
                        r.windows = windows;
                        r.new_tasks = Some(layers);
                    }
                    Err(e) => skip(summary, log, format!("{e}; the previous tasks stay")),
                },
                Ok(None) => break,
                Err(e) => {
                    skip(summary, log, format!("/stam/tasks: {e:?}"));
                    break;
                }
            }
        }
    }
}

fn world_unknown(world: &World) -> crate::space::UnknownPolicy {
    match &world.spaces[0].1 {
        Built::Grid(g) => g.unknown_policy(),
        _ => crate::space::UnknownPolicy::default(),
    }
}

/// β on `--goal-topic` (for nav2) and on the task's own topic.
fn publish_goal(
    node: &mut Node,
    p: &NodeParams,
    poses: &mut Outputs<msg::PoseStamped>,
    task: &Task,
    goal: crate::geom::Pose2,
    t: f64,
    log: &mut dyn FnMut(&str),
) {
    let frame = &p.global_frame;
    if let Some(topic) = &p.goal_topic
        && let Err(e) = poses.publish(node, topic, &qos_reliable(), msg::pose_stamped(goal, t, frame))
    {
        log(&e);
    }
    if let Err(e) = poses.publish(
        node,
        &format!("{}/goal", task_topic(task)),
        &qos_latched(),
        msg::pose_stamped(goal, t, frame),
    ) {
        log(&e);
    }
}

/// The path, then the maps that changed (β went out before, [`publish_goal`]).
#[allow(clippy::too_many_arguments)]
fn publish_tick(
    node: &mut Node,
    p: &NodeParams,
    grid: &GridSpace,
    live: &Live,
    tick: &Tick,
    t: f64,
    first: bool,
    grids: &mut Outputs<OccupancyGrid>,
    paths: &mut Outputs<msg::Path>,
    log: &mut dyn FnMut(&str),
) {
    let Some(task) = &tick.task else { return };
    let root = task_topic(task);
    let frame = &p.global_frame;
    let mut report = |r: Result<(), String>| {
        if let Err(e) = r {
            log(&e);
        }
    };
    if let (Some(path), true) = (&tick.path, tick.replanned || tick.goal_changed || first) {
        let heading = tick.goal.as_ref().ok().map(|g| g.pose.heading);
        let pts = path_poses(grid, &path.areas, heading);
        report(paths.publish(node, &format!("{root}/path"), &qos_latched(), msg::path(&pts, t, frame)));
    }
    if tick.stats.recomposed > 0 || first {
        let maps = live.maps();
        report(grids.publish(
            node,
            &format!("{root}/composed"),
            &qos_latched(),
            msg::occupancy_grid(grid, maps.composed(), t, frame),
        ));
        report(grids.publish(
            node,
            &format!("{root}/gain"),
            &qos_latched(),
            msg::occupancy_grid(grid, maps.gain(), t, frame),
        ));
        let mask: Vec<f32> = maps.blocked().iter().map(|&b| if b { 1.0 } else { 0.0 }).collect();
        report(grids.publish(
            node,
            "/stam/keepout_mask",
            &qos_latched(),
            msg::occupancy_grid(grid, &mask, t, frame),
        ));
    }
    if p.layers && (tick.stats.layers_changed > 0 || first) {
        for (i, layer) in live.config().layers.iter().enumerate() {
            let lt = layer.task_or(task);
            let name = layer.name.strip_prefix(&format!("{}/", lt.id())).unwrap_or(&layer.name);
            if let Some(m) = live.maps().layer(i) {
                let topic = format!("{}/affordance/{}", task_topic(lt), topic_part(name));
                report(grids.publish(node, &topic, &qos_latched(), msg::occupancy_grid(grid, &m, t, frame)));
            }
        }
    }
}
