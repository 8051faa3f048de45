//! Topological backend: a directed graph of places (petgraph).
//!
//! A place is an area: it has a pose, an optional semantic label, an influence zone (a radius
//! or a polygon around it, as a tmap2 node's `verts`), a cost and free properties. Edges are
//! directed moves with a metric length, an optional cost and an optional action name.
//!
//! A graph by itself knows nothing of walls: give it an obstacle layer
//! ([`TopoSpace::with_obstacles`], as [`topo_from_grid`](super::topo_from_grid) does) and line
//! of sight, and so [`Space::locate`] outside every influence zone, use it.

use super::{AreaId, GridSpace, Space, SpaceError, Step};
use crate::geom::{Point2, Pose2, point_in_polygon, polygon_area};
use petgraph::graph::{DiGraph, NodeIndex};
use petgraph::visit::EdgeRef;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};
use std::sync::Arc;

/// The zone of the plane a place stands for.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Influence {
    /// A disc of this radius (metres) around the place.
    Radius(f64),
    /// A polygon, vertices relative to the place's position (as tmap2 `verts`).
    Polygon(Vec<Point2>),
}

/// A node of the graph.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Place {
    /// Unique name.
    pub name: String,
    /// Pose of the place (the heading is the goal heading of a tmap2 node).
    pub pose: Pose2,
    /// Semantic label.
    #[serde(default)]
    pub label: Option<String>,
    /// Influence zone.
    pub influence: Influence,
    /// Static normalised cost in [0, 1].
    #[serde(default)]
    pub cost: f32,
    /// Free properties kept from the source file.
    #[serde(default)]
    pub properties: BTreeMap<String, String>,
}

impl Place {
    /// A place with a disc influence zone and no label.
    pub fn new(name: impl Into<String>, pose: Pose2, radius: f64) -> Self {
        Self {
            name: name.into(),
            pose,
            label: None,
            influence: Influence::Radius(radius),
            cost: 0.0,
            properties: BTreeMap::new(),
        }
    }

    /// Whether `p` falls in this place's influence zone.
    pub fn contains(&self, p: Point2) -> bool {
        match &self.influence {
            Influence::Radius(r) => self.pose.position().dist2(p) <= r * r,
            Influence::Polygon(v) => point_in_polygon(p.sub(self.pose.position()), v),
        }
    }
}

/// A directed edge.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Link {
    /// Length in metres; `None` takes the distance between the places.
    #[serde(default)]
    pub length: Option<f64>,
    /// Normalised traversal cost in [0, 1].
    #[serde(default)]
    pub cost: f32,
    /// Action that traverses the edge (tmap2 `action`).
    #[serde(default)]
    pub action: Option<String>,
    /// Free properties kept from the source file.
    #[serde(default)]
    pub properties: BTreeMap<String, String>,
    /// Name of a temporal model of the edge's traversability (p(t) = P(open), a door), applied
    /// by [`TopoSpace::apply_edge_models`].
    #[serde(default)]
    pub open: Option<String>,
}

/// A topological map.
#[derive(Debug, Clone, Default)]
pub struct TopoSpace {
    graph: DiGraph<Place, (f64, Link)>,
    by_name: HashMap<String, AreaId>,
    obstacles: Option<Arc<GridSpace>>,
    /// min over edges of length / straight distance (≤ 1): keeps the heuristic admissible.
    heuristic_scale: f64,
    /// P(open) per edge index at the last applied time; empty: every edge open.
    open: Vec<f32>,
    /// Edges whose P(open) is below this are left out of the neighbours.
    block_below: f32,
}

impl TopoSpace {
    /// An empty graph.
    pub fn new() -> Self {
        Self { heuristic_scale: 1.0, ..Default::default() }
    }

    /// Adds a place and returns its area id.
    pub fn add_place(&mut self, place: Place) -> Result<AreaId, SpaceError> {
        let what = || format!("place '{}'", place.name);
        super::finite(|| format!("{} x", what()), place.pose.x)?;
        super::finite(|| format!("{} y", what()), place.pose.y)?;
        super::finite(|| format!("{} heading", what()), place.pose.heading)?;
        match &place.influence {
            Influence::Radius(r) if !(r.is_finite() && *r > 0.0) => {
                return Err(SpaceError::OutOfRange {
                    what: format!("influence radius of {}", what()),
                    expected: "a positive finite number of metres",
                    value: *r,
                });
            }
            Influence::Polygon(v) => super::check_polygon(&what(), v)?,
            _ => {}
        }
        check_cost(&what(), place.cost)?;
        if self.by_name.contains_key(&place.name) {
            return Err(SpaceError::DuplicateName { kind: "place", name: place.name });
        }
        let name = place.name.clone();
        let id = self.graph.add_node(place).index();
        self.by_name.insert(name, id);
        Ok(id)
    }

    /// Adds a directed edge between two named places.
    pub fn add_link(&mut self, from: &str, to: &str, link: Link) -> Result<(), SpaceError> {
        let what = || format!("edge {from} → {to}");
        let a = self.id_of(from).ok_or_else(|| SpaceError::UnknownArea {
            what: what(),
            kind: "place",
            name: from.into(),
        })?;
        let b = self.id_of(to).ok_or_else(|| SpaceError::UnknownArea {
            what: what(),
            kind: "place",
            name: to.into(),
        })?;
        check_cost(&what(), link.cost)?;
        let straight = self.centre(a).dist(self.centre(b));
        let length = match link.length {
            Some(l) if !(l.is_finite() && l > 0.0) => {
                return Err(SpaceError::OutOfRange {
                    what: format!("length of {}", what()),
                    expected: "a positive finite number of metres",
                    value: l,
                });
            }
            Some(l) => l,
            None => straight.max(1e-9),
        };
        if straight > 1e-12 {
            self.heuristic_scale = self.heuristic_scale.min(length / straight);
        }
        self.graph.add_edge(NodeIndex::new(a), NodeIndex::new(b), (length, link));
        Ok(())
    }

    /// Adds edges both ways.
    pub fn add_corridor(&mut self, a: &str, b: &str, link: Link) -> Result<(), SpaceError> {
        self.add_link(a, b, link.clone())?;
        self.add_link(b, a, link)
    }

    /// Uses `grid` for line of sight (and so for locating points outside every zone).
    pub fn with_obstacles(mut self, grid: Arc<GridSpace>) -> Self {
        self.obstacles = Some(grid);
        self
    }

    /// The place with this name.
    pub fn id_of(&self, name: &str) -> Option<AreaId> {
        self.by_name.get(name).copied()
    }

    /// The place of an area id.
    pub fn place(&self, a: AreaId) -> &Place {
        &self.graph[NodeIndex::new(a)]
    }

    /// Number of directed edges.
    pub fn edge_count(&self) -> usize {
        self.graph.edge_count()
    }

    /// The directed edges as (from, to, length, link).
    pub fn links(&self) -> impl Iterator<Item = (AreaId, AreaId, f64, &Link)> {
        self.graph
            .edge_references()
            .map(|e| (e.source().index(), e.target().index(), e.weight().0, &e.weight().1))
    }

    /// Applies temporal models of edge traversability at time `t` (seconds): every link whose
    /// [`Link::open`] names a model of `models` gets p = P(open at t). An edge with p below
    /// `block_below` is closed (left out of the neighbours, so the planner goes around); an open
    /// one costs 1 − (1 − cost)·p, so a door that is often shut is avoided when there is a
    /// choice. FreMEn never predicts 0, so with `block_below` = 0 no edge is ever closed.
    /// Returns the number of edges with a model; a link naming a model that `models` lacks is
    /// an error.
    pub fn apply_edge_models(
        &mut self,
        models: &crate::temporal::ModelSet,
        t: f64,
        block_below: f64,
    ) -> Result<usize, SpaceError> {
        if !(0.0..=1.0).contains(&block_below) {
            return Err(SpaceError::OutOfRange {
                what: "block_below".into(),
                expected: "in [0, 1]",
                value: block_below,
            });
        }
        let mut open = vec![1.0; self.graph.edge_count()];
        let mut modelled = 0;
        for e in self.graph.edge_references() {
            if let Some(name) = &e.weight().1.open {
                let m = models.models.get(name).ok_or_else(|| SpaceError::UnknownArea {
                    what: format!(
                        "edge {} → {}",
                        self.place(e.source().index()).name,
                        self.place(e.target().index()).name
                    ),
                    kind: "temporal model",
                    name: name.clone(),
                })?;
                open[e.id().index()] = m.predict(t) as f32;
                modelled += 1;
            }
        }
        self.open = open;
        self.block_below = block_below as f32;
        Ok(modelled)
    }

    /// P(open) of each directed edge, in the order of [`TopoSpace::links`], at the time last
    /// applied (1 for edges without a model).
    pub fn edge_open(&self) -> Vec<f32> {
        (0..self.graph.edge_count()).map(|i| self.open.get(i).copied().unwrap_or(1.0)).collect()
    }

    /// The underlying petgraph graph (node weights: places; edge weights: (length, link)).
    pub fn graph(&self) -> &DiGraph<Place, (f64, Link)> {
        &self.graph
    }
}

fn check_cost(what: &str, c: f32) -> Result<(), SpaceError> {
    if (0.0..=1.0).contains(&c) {
        Ok(())
    } else {
        Err(SpaceError::OutOfRange {
            what: format!("cost of {what}"),
            expected: "in [0, 1]",
            value: c as f64,
        })
    }
}

impl Space for TopoSpace {
    fn len(&self) -> usize {
        self.graph.node_count()
    }
    fn centre(&self, a: AreaId) -> Point2 {
        self.place(a).pose.position()
    }
    fn extent(&self, a: AreaId) -> f64 {
        match &self.place(a).influence {
            Influence::Radius(r) => std::f64::consts::PI * r * r,
            Influence::Polygon(v) => polygon_area(v),
        }
    }
    fn label(&self, a: AreaId) -> Option<&str> {
        self.place(a).label.as_deref()
    }
    fn name(&self, a: AreaId) -> Option<&str> {
        Some(self.place(a).name.as_str())
    }
    fn static_cost(&self, a: AreaId) -> f32 {
        self.place(a).cost
    }
    fn neighbours(&self, a: AreaId, out: &mut Vec<Step>) {
        out.clear();
        out.extend(self.graph.edges(NodeIndex::new(a)).filter_map(|e| {
            let cost = e.weight().1.cost;
            let (p, cost) = match self.open.get(e.id().index()) {
                Some(&p) => (p, 1.0 - (1.0 - cost) * p),
                None => (1.0, cost),
            };
            (p >= self.block_below).then_some(Step { to: e.target().index(), length: e.weight().0, cost })
        }));
    }
    /// The place whose influence zone holds `p` (the nearest such if zones overlap);
    /// otherwise the nearest place in line of sight of `p`.
    fn locate(&self, p: Point2) -> Option<AreaId> {
        let nearest = |filter: &dyn Fn(AreaId) -> bool| {
            (0..self.len())
                .filter(|&a| filter(a))
                .min_by(|&a, &b| self.centre(a).dist2(p).total_cmp(&self.centre(b).dist2(p)))
        };
        nearest(&|a| self.place(a).contains(p))
            .or_else(|| nearest(&|a| self.line_of_sight(p, self.centre(a))))
    }
    fn line_of_sight(&self, from: Point2, to: Point2) -> bool {
        self.obstacles.as_ref().is_none_or(|g| g.line_of_sight(from, to))
    }
    fn kind(&self) -> &'static str {
        "topological"
    }
    fn heuristic(&self, a: AreaId, b: AreaId) -> f64 {
        self.heuristic_scale * self.centre(a).dist(self.centre(b))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn corridor() -> TopoSpace {
        let mut t = TopoSpace::new();
        for (i, x) in [0.0, 2.0, 4.0].iter().enumerate() {
            t.add_place(Place::new(format!("p{i}"), Pose2::new(*x, 0.0, 0.0), 0.8)).unwrap();
        }
        t.add_corridor("p0", "p1", Link::default()).unwrap();
        t.add_link("p1", "p2", Link { length: Some(3.0), ..Default::default() }).unwrap();
        t
    }

    #[test]
    fn neighbours_follow_directed_edges() {
        let t = corridor();
        let mut out = Vec::new();
        t.neighbours(1, &mut out);
        let mut to: Vec<_> = out.iter().map(|s| (s.to, s.length)).collect();
        to.sort_by_key(|a| a.0);
        assert_eq!(to, vec![(0, 2.0), (2, 3.0)]);
        t.neighbours(2, &mut out);
        assert!(out.is_empty(), "p2 → p1 was never added");
    }

    #[test]
    fn locate_prefers_zone_then_line_of_sight() {
        let t = corridor();
        assert_eq!(t.locate(Point2::new(2.3, 0.1)), Some(1));
        // Outside every zone, without obstacles: the nearest place.
        assert_eq!(t.locate(Point2::new(4.0, 3.0)), Some(2));
        // With a wall between the point and the nearest place, the visible one wins.
        // Cell (4, 2) (x 3.5..4.5, y 0.5..1.5) is a wall right above p2 at (4, 0).
        let rows = ["......", "......", "....#.", "......", "......"];
        let grid = GridSpace::from_ascii(&rows, 1.0, Point2::new(-0.5, -1.5), ".", "").unwrap();
        let t = t.with_obstacles(Arc::new(grid));
        let p = Point2::new(4.0, 2.4);
        assert!(!t.line_of_sight(p, t.centre(2)));
        assert_eq!(t.locate(p), Some(1));
    }

    #[test]
    fn bad_places_and_edges_are_errors() {
        let mut t = corridor();
        let e = t.add_place(Place::new("p0", Pose2::new(9.0, 0.0, 0.0), 1.0));
        assert!(matches!(e, Err(SpaceError::DuplicateName { .. })));
        let e = t.add_place(Place::new("nan", Pose2::new(f64::NAN, 0.0, 0.0), 1.0));
        assert!(matches!(e, Err(SpaceError::NotFinite { .. })));
        let e = t.add_link("p0", "nowhere", Link::default());
        assert!(matches!(e, Err(SpaceError::UnknownArea { .. })));
        let mut poly = Place::new("tri", Pose2::default(), 1.0);
        poly.influence = Influence::Polygon(vec![Point2::new(0.0, 0.0), Point2::new(1.0, 0.0)]);
        assert!(matches!(t.add_place(poly), Err(SpaceError::PolygonTooSmall { got: 2, .. })));
    }

    #[test]
    fn heuristic_stays_admissible_with_short_edges() {
        let mut t = corridor();
        t.add_link("p2", "p0", Link { length: Some(1.0), ..Default::default() }).unwrap();
        assert!(t.heuristic(2, 0) <= 1.0 + 1e-12);
    }
}

#[cfg(test)]
mod edge_model_tests {
    use super::*;
    use crate::plan::{AStar, PlanRequest};
    use crate::temporal::{ModelSet, Order, PeriodGrid, TemporalModel};

    /// a —door— b straight (2 m), or a → c → b around (6 m); the door is open 09:00–17:00.
    #[test]
    fn a_door_closed_at_night_sends_the_planner_around() {
        let mut t = TopoSpace::new();
        for (name, x, y) in [("a", 0.0, 0.0), ("b", 2.0, 0.0), ("c", 1.0, 2.8)] {
            t.add_place(Place::new(name, Pose2::new(x, y, 0.0), 0.5)).unwrap();
        }
        let door = Link { open: Some("door".into()), ..Default::default() };
        t.add_corridor("a", "b", door).unwrap();
        t.add_corridor("a", "c", Link::default()).unwrap();
        t.add_corridor("c", "b", Link::default()).unwrap();
        let obs: Vec<(f64, f64)> = (0..14 * 144)
            .map(|i| {
                let s = i as f64 * 600.0;
                (s, f64::from(u8::from((9.0..17.0).contains(&((s % 86_400.0) / 3600.0)))))
            })
            .collect();
        let m = TemporalModel::fit(PeriodGrid::default(), Order::Fixed(4), &obs).unwrap();
        let models = ModelSet::new("test", [("door".to_string(), m)].into());
        let route = |t: &TopoSpace| {
            let req = PlanRequest::shortest(0, 1);
            AStar::new().plan(t, &req).unwrap().map(|p| p.areas)
        };
        let day = 86_400.0 * 15.0;
        assert_eq!(t.apply_edge_models(&models, day + 12.0 * 3600.0, 0.5).unwrap(), 2);
        assert_eq!(route(&t), Some(vec![0, 1]), "open at noon");
        assert!(t.edge_open()[0] > 0.5);
        t.apply_edge_models(&models, day + 2.0 * 3600.0, 0.5).unwrap();
        assert_eq!(route(&t), Some(vec![0, 2, 1]), "closed at 02:00");
        assert!(t.edge_open()[0] < 0.5 && t.edge_open()[0] >= crate::temporal::P_MIN as f32);
        // With no threshold the door is never closed; only its cost says it is likely shut.
        t.apply_edge_models(&models, day + 2.0 * 3600.0, 0.0).unwrap();
        let mut out = Vec::new();
        t.neighbours(0, &mut out);
        let through = out.iter().find(|s| s.to == 1).unwrap();
        assert!(through.cost > 0.5);
        let bad = Link { open: Some("gate".into()), ..Default::default() };
        t.add_link("b", "c", bad).unwrap();
        assert!(t.apply_edge_models(&models, day, 0.5).is_err());
    }
}
