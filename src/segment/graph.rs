//! The room graph: one place per room (at its anchor) and one per door, edges through the
//! doors with metric lengths, as a [`TopoSpace`] so the topological backend's STA functions,
//! φ, selection and planner run over it.

use super::{Segmentation, room_name};
use crate::space::{GridSpace, Link, Place, Space, SpaceError, TopoSpace};
use std::sync::Arc;

/// The room graph of a segmentation. Room places are named `room-<id>` and labelled with
/// `labels[id - 1]` when given (empty strings mean no label); door places are `door-<k>`,
/// labelled "door". Edges go both ways, room → door → room, each as long as the straight line
/// between its places. With `grid`, the graph keeps it for line of sight.
pub fn room_graph(
    seg: &Segmentation,
    labels: &[String],
    grid: Option<Arc<GridSpace>>,
) -> Result<TopoSpace, SpaceError> {
    let mut topo = TopoSpace::new();
    for r in &seg.rooms {
        let mut p = Place::new(room_name(r.id), crate::geom::Pose2::new(r.anchor.x, r.anchor.y, 0.0), 0.0);
        p.influence = crate::space::Influence::Polygon(r.outline.iter().map(|q| q.sub(r.anchor)).collect());
        p.label = labels.get(r.id as usize - 1).filter(|l| !l.is_empty()).cloned();
        p.properties.insert("area_m2".into(), format!("{:.3}", r.area));
        topo.add_place(p)?;
    }
    for (k, d) in seg.doors.iter().enumerate() {
        let name = format!("door-{k}");
        let mut p =
            Place::new(name.clone(), crate::geom::Pose2::new(d.position.x, d.position.y, 0.0), 0.5 * d.width);
        p.label = Some("door".into());
        p.properties.insert("width_m".into(), format!("{:.3}", d.width));
        topo.add_place(p)?;
        for r in [d.rooms.0, d.rooms.1] {
            topo.add_corridor(&room_name(r), &name, Link::default())?;
        }
    }
    if topo.is_empty() {
        return Err(SpaceError::Empty("room graph"));
    }
    Ok(match grid {
        Some(g) => topo.with_obstacles(g),
        None => topo,
    })
}
