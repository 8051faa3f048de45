//! The room graph: one place per room (at its anchor) and one per door, edges through the
//! doors with metric lengths, as a [`TopoSpace`] so the topological backend's STA functions,
//! φ, selection and planner run over it.

use super::{Segmentation, room_name};
use crate::space::{GridSpace, Link, Place, Space, SpaceError, TopoSpace};
use std::sync::Arc;

/// The room graph of a segmentation. Room places are named `room-<id>` and labelled with
/// `labels[id - 1]` when given (empty strings mean no label); door places are `door-<k>`,
/// labelled "door". Edges go both ways, room → door → room, each as long as the shortest walk
/// inside the room from its anchor to the door ([`Segmentation::door_distances`]; the straight
/// line where the room is in pieces). With `grid`, the graph keeps it for line of sight.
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
    let lengths = seg.door_distances();
    for (k, (d, len)) in seg.doors.iter().zip(lengths).enumerate() {
        let name = format!("door-{k}");
        let mut p =
            Place::new(name.clone(), crate::geom::Pose2::new(d.position.x, d.position.y, 0.0), 0.5 * d.width);
        p.label = Some("door".into());
        p.properties.insert("width_m".into(), format!("{:.3}", d.width));
        topo.add_place(p)?;
        for (r, l) in [(d.rooms.0, len.0), (d.rooms.1, len.1)] {
            // The walk inside the room, never shorter than the straight line (the cells'
            // centres are up to half a cell from the places).
            let straight = seg.rooms[r as usize - 1].anchor.dist(d.position);
            let length = if l.is_finite() { Some(l.max(straight)) } else { None };
            topo.add_corridor(&room_name(r), &name, Link { length, ..Link::default() })?;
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
