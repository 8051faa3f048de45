//! LCAS `topological_navigation` maps (`.tmap2` YAML) into a [`TopoSpace`].
//!
//! Each node becomes a place: its pose (yaw from the quaternion), its influence polygon
//! (`verts`, relative to the node, as stam's [`Influence::Polygon`]), and its properties
//! (`xy_goal_tolerance`, `yaw_goal_tolerance`, `restrictions_planning`, `restrictions_runtime`,
//! `parent_frame`) kept as text. Each edge becomes a directed link with its action, and
//! `edge_id`, `action_type` and the restrictions kept as properties. Anchors and aliases are
//! resolved by the YAML reader.

use super::{FormatError, from_yaml};
use crate::geom::{Point2, Pose2};
use crate::space::{Influence, Link, Place, TopoSpace};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

#[derive(Deserialize)]
struct File {
    #[serde(default)]
    name: Option<String>,
    nodes: Vec<Item>,
}

#[derive(Deserialize)]
struct Item {
    node: Node,
}

#[derive(Deserialize)]
struct Node {
    name: String,
    pose: NodePose,
    #[serde(default)]
    parent_frame: Option<String>,
    #[serde(default)]
    properties: Option<Props>,
    #[serde(default)]
    restrictions_planning: Option<String>,
    #[serde(default)]
    restrictions_runtime: Option<String>,
    #[serde(default)]
    verts: Vec<Xy>,
    #[serde(default)]
    edges: Vec<Edge>,
}

#[derive(Deserialize)]
struct NodePose {
    position: Xyz,
    orientation: Quat,
}

#[derive(Deserialize)]
struct Xyz {
    x: f64,
    y: f64,
}

#[derive(Deserialize)]
struct Quat {
    x: f64,
    y: f64,
    z: f64,
    w: f64,
}

#[derive(Deserialize)]
struct Xy {
    x: f64,
    y: f64,
}

#[derive(Deserialize)]
struct Props {
    #[serde(default)]
    xy_goal_tolerance: Option<f64>,
    #[serde(default)]
    yaw_goal_tolerance: Option<f64>,
}

#[derive(Deserialize)]
struct Edge {
    edge_id: String,
    node: String,
    #[serde(default)]
    action: Option<String>,
    #[serde(default)]
    action_type: Option<String>,
    #[serde(default)]
    restrictions_planning: Option<String>,
    #[serde(default)]
    restrictions_runtime: Option<String>,
}

/// The map's name and its graph.
pub fn read_tmap2(path: &Path) -> Result<(Option<String>, TopoSpace), FormatError> {
    let file = path.display().to_string();
    let text = super::read_text(path, "a tmap2 YAML")?;
    parse_tmap2(&text, &file)
}

/// [`read_tmap2`] from text; `file` names it in errors.
pub fn parse_tmap2(text: &str, file: &str) -> Result<(Option<String>, TopoSpace), FormatError> {
    let f: File = from_yaml(text, file)?;
    let bad = |m: String| FormatError::new(file, m);
    let mut topo = TopoSpace::new();
    for Item { node: n } in &f.nodes {
        let q = &n.pose.orientation;
        let yaw = (2.0 * (q.w * q.z + q.x * q.y)).atan2(1.0 - 2.0 * (q.y * q.y + q.z * q.z));
        let tol = n.properties.as_ref().and_then(|p| p.xy_goal_tolerance);
        let mut place = Place::new(
            &n.name,
            Pose2::new(n.pose.position.x, n.pose.position.y, yaw),
            tol.unwrap_or(0.5).max(1e-3),
        );
        if n.verts.len() >= 3 {
            place.influence = Influence::Polygon(n.verts.iter().map(|v| Point2::new(v.x, v.y)).collect());
        }
        let mut keep = |k: &str, v: Option<String>| {
            if let Some(v) = v {
                place.properties.insert(k.to_string(), v);
            }
        };
        keep("parent_frame", n.parent_frame.clone());
        keep("restrictions_planning", n.restrictions_planning.clone());
        keep("restrictions_runtime", n.restrictions_runtime.clone());
        if let Some(p) = &n.properties {
            keep("xy_goal_tolerance", p.xy_goal_tolerance.map(|v| v.to_string()));
            keep("yaw_goal_tolerance", p.yaw_goal_tolerance.map(|v| v.to_string()));
        }
        topo.add_place(place).map_err(|e| bad(e.to_string()))?;
    }
    for Item { node: n } in &f.nodes {
        for e in &n.edges {
            let mut properties = BTreeMap::new();
            properties.insert("edge_id".to_string(), e.edge_id.clone());
            for (k, v) in [
                ("action_type", &e.action_type),
                ("restrictions_planning", &e.restrictions_planning),
                ("restrictions_runtime", &e.restrictions_runtime),
            ] {
                if let Some(v) = v {
                    properties.insert(k.to_string(), v.clone());
                }
            }
            let link = Link { action: e.action.clone(), properties, ..Default::default() };
            topo.add_link(&n.name, &e.node, link).map_err(|err| bad(format!("edge {}: {err}", e.edge_id)))?;
        }
    }
    Ok((f.name, topo))
}
