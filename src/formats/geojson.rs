//! nav2 route-server graphs (GeoJSON) into a [`TopoSpace`].
//!
//! `Point` features are nodes (`properties.id`), `LineString` features directed edges
//! (`properties.id`, `startid`, `endid`) whose length is the length of their polyline. Every other
//! property is kept as text. Coordinates are taken as metres in the map frame, as nav2 does,
//! whatever the file's `crs` says. Nodes get a 0.5 m influence radius (the graph gives none).

use super::FormatError;
use crate::geom::{Point2, Pose2};
use crate::space::{Link, Place, TopoSpace};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::Path;

/// Influence radius given to route-graph nodes, metres.
pub const NODE_RADIUS: f64 = 0.5;

/// Reads a route graph.
pub fn read_route_graph(path: &Path) -> Result<TopoSpace, FormatError> {
    let file = path.display().to_string();
    let text = super::read_text(path, "a GeoJSON route graph")?;
    parse_route_graph(&text, &file)
}

fn props(v: &Value, skip: &[&str]) -> BTreeMap<String, String> {
    v.as_object()
        .into_iter()
        .flatten()
        .filter(|(k, _)| !skip.contains(&k.as_str()))
        .map(|(k, v)| (k.clone(), v.as_str().map_or_else(|| v.to_string(), str::to_string)))
        .collect()
}

fn id(v: &Value) -> Option<String> {
    match v {
        Value::Number(n) => Some(n.to_string()),
        Value::String(s) => Some(s.clone()),
        _ => None,
    }
}

/// [`read_route_graph`] from text; `file` names it in errors.
pub fn parse_route_graph(text: &str, file: &str) -> Result<TopoSpace, FormatError> {
    let v: Value = serde_json::from_str(text).map_err(|e| FormatError {
        file: file.into(),
        line: e.line(),
        column: e.column(),
        message: e.to_string(),
    })?;
    let bad = |m: String| FormatError::new(file, m);
    let features =
        v["features"].as_array().ok_or_else(|| bad("expected a FeatureCollection with `features`".into()))?;
    let point = |c: &Value| -> Option<Point2> { Some(Point2::new(c.get(0)?.as_f64()?, c.get(1)?.as_f64()?)) };
    let mut topo = TopoSpace::new();
    for (k, f) in features.iter().enumerate() {
        if f["geometry"]["type"] != "Point" {
            continue;
        }
        let name = id(&f["properties"]["id"])
            .ok_or_else(|| bad(format!("feature {k}: a Point needs properties.id")))?;
        let p = point(&f["geometry"]["coordinates"])
            .ok_or_else(|| bad(format!("feature {k} (node {name}): coordinates must be [x, y]")))?;
        let mut place = Place::new(name, Pose2::new(p.x, p.y, 0.0), NODE_RADIUS);
        place.properties = props(&f["properties"], &["id"]);
        topo.add_place(place).map_err(|e| bad(format!("feature {k}: {e}")))?;
    }
    for (k, f) in features.iter().enumerate() {
        if f["geometry"]["type"] != "LineString" {
            continue;
        }
        let pr = &f["properties"];
        let (Some(a), Some(b)) = (id(&pr["startid"]), id(&pr["endid"])) else {
            return Err(bad(format!("feature {k}: a LineString needs properties.startid and endid")));
        };
        let pts: Option<Vec<Point2>> =
            f["geometry"]["coordinates"].as_array().map(|c| c.iter().filter_map(point).collect());
        let length = pts.filter(|p| p.len() >= 2).map(|p| p.windows(2).map(|w| w[0].dist(w[1])).sum::<f64>());
        let mut properties = props(pr, &["startid", "endid"]);
        if let Some(i) = properties.remove("id") {
            properties.insert("edge_id".into(), i);
        }
        let link = Link { length: length.filter(|l| *l > 0.0), properties, ..Default::default() };
        topo.add_link(&a, &b, link).map_err(|e| bad(format!("feature {k}: {e}")))?;
    }
    Ok(topo)
}
