//! Synthetic floor plans with a known answer.

use super::*;

const RES: f64 = 0.05;

/// A `w` × `h` m floor plan at 5 cm, free but for the rectangles `walls` (x0, y0, x1, y1 in
/// metres) and, with `frame`, a 0.1 m wall around it.
fn plan(w: f64, h: f64, frame: bool, walls: &[(f64, f64, f64, f64)]) -> Raster {
    let (cw, ch) = ((w / RES).round() as usize, (h / RES).round() as usize);
    let mut free = vec![true; cw * ch];
    let mut all: Vec<(f64, f64, f64, f64)> = walls.to_vec();
    if frame {
        all.extend([(0.0, 0.0, w, 0.1), (0.0, h - 0.1, w, h), (0.0, 0.0, 0.1, h), (w - 0.1, 0.0, w, h)]);
    }
    for j in 0..ch {
        for i in 0..cw {
            let (x, y) = ((i as f64 + 0.5) * RES, (j as f64 + 0.5) * RES);
            if all.iter().any(|&(x0, y0, x1, y1)| x >= x0 && x < x1 && y >= y0 && y < y1) {
                free[j * cw + i] = false;
            }
        }
    }
    Raster { width: cw, height: ch, free }
}

fn frame() -> Frame {
    Frame { origin: Point2::new(0.0, 0.0), resolution: RES, yaw: 0.0 }
}

fn run(r: &Raster) -> Segmentation {
    segment(r, frame(), &Params::default()).unwrap()
}

/// Two 5 m × 5 m rooms, a wall at x = 5 m with a 0.9 m door centred at y = 2.5 m.
fn two_rooms() -> Raster {
    plan(10.0, 5.0, true, &[(4.95, 0.0, 5.05, 2.05), (4.95, 2.95, 5.05, 5.0)])
}

#[test]
fn two_rooms_meet_at_their_door() {
    let r = two_rooms();
    let s = run(&r);
    assert_eq!(s.rooms.len(), 2, "{:?}", s.rooms);
    assert_eq!(s.doors.len(), 1, "{:?}", s.doors);
    let d = &s.doors[0];
    assert_eq!(d.rooms, (1, 2));
    assert!(d.position.dist(Point2::new(5.0, 2.5)) < 0.15, "door at {:?}", d.position);
    assert!((d.width - 0.9).abs() <= 0.15, "width {}", d.width);
    // Every free cell is in a room, and the rooms are the two halves.
    for (a, &f) in r.free.iter().enumerate() {
        assert_eq!(f, s.labels[a] != 0, "cell {a}");
    }
    let west = s.room_at(Point2::new(2.0, 2.0)).unwrap();
    let east = s.room_at(Point2::new(8.0, 4.0)).unwrap();
    assert_ne!(west, east);
    for room in &s.rooms {
        assert!((room.area - 23.0).abs() < 1.5, "area {}", room.area);
        // The outline encloses about the room's floor (it runs through boundary cell centres).
        let poly = crate::geom::polygon_area(&room.outline);
        assert!((poly - room.area).abs() / room.area < 0.1, "outline {poly} vs {}", room.area);
        assert!(crate::geom::point_in_polygon(room.centroid, &room.outline));
        assert_eq!(s.room_at(room.anchor), Some(room.id));
    }
}

#[test]
fn a_corridor_is_one_room_and_its_rooms_hang_off_it() {
    // A 2 m corridor along y = 0..2 and three 4 m × 4 m rooms above it, each with a 0.9 m
    // door in the corridor wall (at x = 1.5, 5.5 and 9.5 m).
    let mut walls = vec![(4.0, 2.0, 4.1, 6.0), (8.0, 2.0, 8.1, 6.0)];
    let mut x0 = 0.0;
    for gap in [1.5, 5.5, 9.5] {
        walls.push((x0, 2.0, gap, 2.1));
        x0 = gap + 0.9;
    }
    walls.push((x0, 2.0, 12.0, 2.1));
    let r = plan(12.0, 6.0, true, &walls);
    let s = run(&r);
    assert_eq!(s.rooms.len(), 4, "{:?}", s.rooms.iter().map(|r| r.area).collect::<Vec<_>>());
    assert_eq!(s.doors.len(), 3, "{:?}", s.doors);
    let corridor = s.room_at(Point2::new(6.0, 1.0)).unwrap();
    for x in [1.0, 11.0, 3.0, 9.0] {
        assert_eq!(s.room_at(Point2::new(x, 1.0)), Some(corridor), "corridor at x = {x}");
    }
    for d in &s.doors {
        assert!(d.rooms.0 == corridor || d.rooms.1 == corridor);
        assert!((d.position.y - 2.05).abs() < 0.2, "{d:?}");
    }
}

#[test]
fn an_l_shaped_room_stays_whole() {
    // An L: a 6 m × 6 m square minus its upper-right 4 m × 4 m quarter.
    let r = plan(6.0, 6.0, true, &[(2.0, 2.0, 6.0, 6.0)]);
    let s = run(&r);
    assert_eq!(s.rooms.len(), 1);
    assert!(s.doors.is_empty());
}

#[test]
fn furniture_does_not_split_a_room() {
    // A 6 m × 5 m room with a 1.6 m × 1 m table 0.5 m from the wall, and chairs.
    let r = plan(
        6.0,
        5.0,
        true,
        &[(0.6, 1.5, 2.2, 2.5), (3.0, 3.0, 3.3, 3.3), (4.0, 1.0, 4.3, 1.3), (2.4, 1.8, 2.7, 2.1)],
    );
    let s = run(&r);
    assert_eq!(s.rooms.len(), 1, "{:?}", s.rooms);
    // The table's cells are not floor: they stay unlabelled.
    let table = (1.9 / RES) as usize * r.width + (1.0 / RES) as usize;
    assert!(!r.free[table]);
    assert_eq!(s.labels[table], 0);
}

#[test]
fn a_free_standing_wall_is_not_clutter() {
    // Two rooms split by a free-standing 0.1 m wall with 0.9 m gaps at both ends.
    let r = plan(8.0, 5.0, true, &[(3.95, 1.0, 4.05, 4.0)]);
    let floor = clutter::floor_without_clutter(&r, RES, &Params::default()).floor;
    let wall = (2.5 / RES) as usize * r.width + (4.0 / RES) as usize;
    assert!(!floor[wall], "a long thin wall is kept");
    assert_eq!(run(&r).rooms.len(), 2);
}

#[test]
fn edge_cases_no_floor_one_room_the_border_and_unknown() {
    let none = Raster { width: 10, height: 8, free: vec![false; 80] };
    let s = run(&none);
    assert!(s.rooms.is_empty() && s.doors.is_empty() && s.labels.iter().all(|&l| l == 0));
    let empty = Raster { width: 0, height: 0, free: vec![] };
    assert!(run(&empty).rooms.is_empty());
    // No walls at all: the raster's border bounds the one room.
    let open = plan(4.0, 3.0, false, &[]);
    let s = run(&open);
    assert_eq!(s.rooms.len(), 1);
    assert_eq!(s.rooms[0].cells, open.free.len());
    // Two rooms that touch the border on three sides, split by a wall with a door.
    let s = run(&plan(10.0, 5.0, false, &[(4.95, 0.0, 5.05, 2.05), (4.95, 2.95, 5.05, 5.0)]));
    assert_eq!((s.rooms.len(), s.doors.len()), (2, 1));
    // Unknown cells of a grid are not floor.
    let rows: Vec<String> = (0..40).map(|j| if j < 20 { "?".repeat(60) } else { ".".repeat(60) }).collect();
    let refs: Vec<&str> = rows.iter().map(String::as_str).collect();
    let g = GridSpace::from_ascii(&refs, 0.1, Point2::new(0.0, 0.0), ".", "?").unwrap();
    let s = segment_grid(&g, &Params::default()).unwrap();
    assert_eq!(s.rooms.len(), 1);
    assert_eq!(s.rooms[0].cells, 20 * 60);
    assert!(s.room_at(Point2::new(3.0, 3.0)).is_none(), "unknown space (the top rows) is no room");
    assert!(s.room_at(Point2::new(3.0, 1.0)).is_some());
}

#[test]
fn small_spaces_join_their_neighbour() {
    // A 1 m × 1 m niche in a corner, behind a 0.5 m opening, is less than the minimum room.
    let r = plan(6.0, 5.0, true, &[(0.0, 3.8, 0.35, 3.9), (0.85, 3.8, 1.2, 3.9), (1.1, 3.8, 1.2, 5.0)]);
    let s = run(&r);
    assert_eq!(s.rooms.len(), 1, "{:?}", s.rooms.iter().map(|r| r.area).collect::<Vec<_>>());
    // Kept apart with a smaller minimum, and with no minimum floor for a narrowing off the
    // wall lines (the niche's walls are too short to carry one).
    let p = Params { min_room_area: 0.1, off_line_area: 0.0, ..Params::default() };
    assert_eq!(segment(&r, frame(), &p).unwrap().rooms.len(), 2);
    let p = Params { min_room_area: 0.1, ..Params::default() };
    assert_eq!(
        segment(&r, frame(), &p).unwrap().rooms.len(),
        1,
        "a 1 m² pocket off every line does not split"
    );
}

#[test]
fn narrow_openings_split_rooms_but_are_no_doors() {
    let r = plan(10.0, 5.0, true, &[(4.95, 0.0, 5.05, 2.3), (4.95, 2.7, 5.05, 5.0)]);
    let s = run(&r);
    assert_eq!(s.rooms.len(), 2);
    assert!(s.doors.is_empty(), "a 0.4 m gap is narrower than the narrowest door: {:?}", s.doors);
}

#[test]
fn segmentation_is_deterministic_and_follows_the_frame() {
    let r = two_rooms();
    assert_eq!(run(&r), run(&r));
    let moved = Frame { origin: Point2::new(10.0, -3.0), resolution: RES, yaw: std::f64::consts::FRAC_PI_2 };
    let s = segment(&r, moved, &Params::default()).unwrap();
    // Rotated by 90°: the door at (5, 2.5) in the raster is at (10 − 2.5, −3 + 5).
    assert!(s.doors[0].position.dist(Point2::new(7.5, 2.0)) < 0.15, "{:?}", s.doors[0]);
    assert!(s.room_at(Point2::new(8.0, -1.0)).is_some());
}

#[test]
fn parameters_out_of_range_are_errors() {
    let r = two_rooms();
    for p in [
        Params { min_room_area: -1.0, ..Params::default() },
        Params { door_width: (1.0, 0.5), ..Params::default() },
        Params { saddle_ratio: 0.0, ..Params::default() },
        Params { saddle_ratio: f64::NAN, ..Params::default() },
        Params { clutter_area: f64::INFINITY, ..Params::default() },
    ] {
        assert!(segment(&r, frame(), &p).is_err(), "{p:?}");
    }
    let bad = Frame { resolution: 0.0, ..frame() };
    let e = segment(&r, bad, &Params::default()).unwrap_err();
    assert_eq!(e.what, "resolution");
}

#[test]
fn a_segmentation_becomes_rooms_a_room_graph_and_a_world_block() {
    use crate::space::Space;
    let s = run(&two_rooms());
    let labels = export::labels_at(&s, &[(Point2::new(8.0, 2.0), "kitchen".into())]).unwrap();
    assert_eq!(labels, vec!["room".to_string(), "kitchen".to_string()]);
    assert!(export::labels_at(&s, &[(Point2::new(50.0, 2.0), "x".into())]).is_err());
    let rooms = export::room_space(&s, &labels).unwrap();
    assert_eq!(rooms.len(), 2);
    let k = rooms.locate(Point2::new(8.0, 2.0)).unwrap();
    assert_eq!(rooms.label(k), Some("kitchen"));
    assert!(rooms.line_of_sight(Point2::new(2.0, 2.5), Point2::new(8.0, 2.5)), "through the door");
    assert!(!rooms.line_of_sight(Point2::new(2.0, 4.5), Point2::new(8.0, 4.5)), "through the wall");
    let g = graph::room_graph(&s, &labels, None).unwrap();
    assert_eq!(g.len(), 3, "two rooms and a door");
    let mut out = Vec::new();
    g.neighbours(0, &mut out);
    assert_eq!(out.len(), 1);
    // The walk from a room's anchor to the door is at least the straight line, and about it in
    // an empty square room.
    let straight = s.rooms[0].anchor.dist(s.doors[0].position);
    assert!(
        out[0].length >= straight - 1e-9 && out[0].length < straight * 1.15 + 0.1,
        "{out:?} vs {straight}"
    );
    let (a, b) = s.door_distances()[0];
    assert!(a.is_finite() && b.is_finite());
    let block = export::rooms_block(&s, "found", &labels).unwrap();
    assert!(block.starts_with("Rooms("), "{block}");
    let back: crate::world::schema::SpaceSpec = ron::from_str(&block).unwrap();
    assert_eq!(back.name(), "found");
}

mod random {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        /// Any raster: labels only on free cells, dense room ids with the counts they claim,
        /// doors between two existing rooms, outlines and anchors inside the raster.
        #[test]
        fn any_raster_gives_a_consistent_segmentation(
            w in 1usize..60,
            h in 1usize..60,
            density in 0.0f64..0.6,
            seed in any::<u64>(),
        ) {
            use rand::{Rng, SeedableRng};
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let free: Vec<bool> = (0..w * h).map(|_| rng.random::<f64>() >= density).collect();
            let r = Raster { width: w, height: h, free };
            let p = Params { min_room_area: 0.02, ..Params::default() };
            let s = segment(&r, frame(), &p).unwrap();
            for (a, &l) in s.labels.iter().enumerate() {
                prop_assert!(l == 0 || r.free[a]);
                prop_assert!(l as usize <= s.rooms.len());
            }
            for (k, room) in s.rooms.iter().enumerate() {
                prop_assert_eq!(room.id as usize, k + 1);
                prop_assert_eq!(room.cells, s.labels.iter().filter(|&&l| l == room.id).count());
                prop_assert_eq!(s.room_at(room.anchor), Some(room.id));
            }
            for d in &s.doors {
                prop_assert!(d.rooms.0 < d.rooms.1 && d.rooms.1 as usize <= s.rooms.len());
                prop_assert_eq!(s.labels[d.cells.0], d.rooms.0);
                prop_assert_eq!(s.labels[d.cells.1], d.rooms.1);
            }
            prop_assert_eq!(segment(&r, frame(), &p).unwrap(), s);
        }
    }
}

/// A ring corridor 2 m wide around a 6 m × 4 m room with one door: the corridor's outline has
/// a hole where the room is, the room space locates points of the inner room in it and the
/// corridor's floor excludes it, and the RON `Rooms` block carries the hole.
#[test]
fn a_ring_corridor_has_a_hole_that_holds_the_inner_room() {
    // Inner walls: a box from (2, 2) to (8, 6), 0.1 m thick, with a 0.9 m door in its south
    // wall at x = 5.
    let walls = [
        (1.95, 1.95, 4.55, 2.05),
        (5.45, 1.95, 8.05, 2.05),
        (1.95, 5.95, 8.05, 6.05),
        (1.95, 1.95, 2.05, 6.05),
        (7.95, 1.95, 8.05, 6.05),
    ];
    let seg = run(&plan(10.0, 8.0, true, &walls));
    let inner = seg.room_at(Point2::new(5.0, 4.0)).expect("the inner room");
    let ring = seg.room_at(Point2::new(1.0, 4.0)).expect("the corridor");
    assert_ne!(inner, ring);
    assert_eq!(seg.room_at(Point2::new(9.0, 7.0)), Some(ring), "one corridor all round");
    let corridor = &seg.rooms[ring as usize - 1];
    assert_eq!(corridor.holes.len(), 1, "{:?}", corridor.holes);
    let hole = &corridor.holes[0];
    // The hole spans the inner box (its walls included).
    let (xs, ys): (Vec<f64>, Vec<f64>) = hole.iter().map(|p| (p.x, p.y)).unzip();
    let (x0, x1) = (xs.iter().copied().fold(f64::INFINITY, f64::min), xs.iter().copied().fold(0.0, f64::max));
    let (y0, y1) = (ys.iter().copied().fold(f64::INFINITY, f64::min), ys.iter().copied().fold(0.0, f64::max));
    assert!((x0 - 1.95).abs() < 0.15 && (x1 - 8.05).abs() < 0.15, "{x0} {x1}");
    assert!((y0 - 1.95).abs() < 0.15 && (y1 - 6.05).abs() < 0.15, "{y0} {y1}");
    assert!(seg.rooms[inner as usize - 1].holes.is_empty());
    // The room space: points in the inner room are in it, whatever the order of the rooms.
    let labels = vec!["room".to_string(); seg.rooms.len()];
    let (mut rooms, doors) = export::rooms_and_doors(&seg, &labels);
    rooms.reverse();
    let space = crate::space::RoomSpace::new(rooms, doors).expect("rooms");
    use crate::space::Space;
    let name = |p: Point2| space.locate(p).map(|a| space.rooms()[a].name.clone());
    assert_eq!(name(Point2::new(5.0, 4.0)), Some(room_name(inner)));
    assert_eq!(name(Point2::new(1.0, 4.0)), Some(room_name(ring)));
    // The corridor's floor: 10 × 8 less the 6.1 × 4.1 box and the outer wall, about 50 m².
    let a = space.id_of(&room_name(ring)).expect("corridor");
    let floor = space.extent(a);
    assert!((floor - corridor.area).abs() < 2.5, "{floor} m² against {} m² of cells", corridor.area);
    assert!(floor < 60.0, "{floor}: the inner room is not the corridor's");
    // Through the door, in sight; through the inner room's wall, not.
    assert!(space.line_of_sight(Point2::new(5.0, 1.0), Point2::new(5.0, 4.0)));
    assert!(!space.line_of_sight(Point2::new(1.0, 4.0), Point2::new(5.0, 4.0)));
    // The RON block carries the hole.
    let ron = export::rooms_block(&seg, "rooms", &labels).expect("ron");
    assert!(ron.contains("holes"), "{ron}");
}

/// A corridor along the bottom (2 m) and three rooms above it, each 4.3 m deep: A and C open
/// onto the corridor by 0.9 m doors, B (2.5 m wide) by a 1.9 m opening, about as wide as B.
fn open_room() -> Raster {
    plan(
        10.0,
        6.6,
        true,
        &[
            // the corridor's wall, with door A (1.5–2.4), opening B (4.4–6.3), door C (7.5–8.4)
            (0.0, 2.1, 1.5, 2.2),
            (2.4, 2.1, 4.4, 2.2),
            (6.3, 2.1, 7.5, 2.2),
            (8.4, 2.1, 10.0, 2.2),
            // the partitions
            (4.0, 2.2, 4.1, 6.6),
            (6.6, 2.2, 6.7, 6.6),
        ],
    )
}

#[test]
fn a_room_open_along_its_side_is_cut_off_the_corridor_by_its_wall_line() {
    let r = open_room();
    let (b, corridor) = (Point2::new(5.35, 4.5), Point2::new(5.35, 1.0));
    // Clearance alone sees no door: B's opening is nearly as wide as B.
    let bare = segment(&r, frame(), &Params { wall_gap: 0.0, ..Params::default() }).unwrap();
    assert_eq!(bare.room_at(b), bare.room_at(corridor), "without wall lines B joins the corridor");
    // The corridor's wall line runs across the opening.
    let s = run(&r);
    let (rb, rc) = (s.room_at(b).unwrap(), s.room_at(corridor).unwrap());
    assert_ne!(rb, rc, "B is a room of its own");
    let area = s.rooms[rb as usize - 1].area;
    assert!((area - 2.5 * 4.3).abs() < 0.6, "B's area {area}");
    // The virtual wall's cells are labelled like any free cell.
    for (a, &f) in r.free.iter().enumerate() {
        assert_eq!(f, s.labels[a] != 0, "cell {a}");
    }
    // Their door is the opening.
    let door = s
        .doors
        .iter()
        .find(|d| d.rooms == (rb.min(rc), rb.max(rc)))
        .expect("a door between B and the corridor");
    assert!((door.width - 1.9).abs() < 0.25, "opening {}", door.width);
}

#[test]
fn rooms_facing_each_other_across_a_corridor_do_not_cut_it() {
    // A 1.8 m corridor between two rows of 4 m offices whose partitions line up across it:
    // the partitions' lines meet across the corridor, but beside that gap both sides cross
    // the corridor's walls, so no virtual wall is drawn there.
    let mut walls = vec![(0.0, 4.0, 12.0, 4.1), (0.0, 5.9, 12.0, 6.0)];
    for x in [4.0, 8.0] {
        walls.extend([(x - 0.05, 0.0, x + 0.05, 4.0), (x - 0.05, 6.0, x + 0.05, 10.0)]);
    }
    // Cut a 0.9 m door into each office, at its middle.
    let r = {
        let mut r = plan(12.0, 10.0, true, &walls);
        for cx in [2.0, 6.0, 10.0] {
            for (y0, y1) in [(4.0, 4.1), (5.9, 6.0)] {
                for j in (y0 / RES) as usize..(y1 / RES).ceil() as usize {
                    for i in ((cx - 0.45) / RES) as usize..((cx + 0.45) / RES) as usize {
                        r.free[j * r.width + i] = true;
                    }
                }
            }
        }
        r
    };
    let s = run(&r);
    let corridor: Vec<u32> =
        [0.5, 3.0, 4.0, 6.0, 8.0, 11.5].iter().map(|&x| s.room_at(Point2::new(x, 5.0)).unwrap()).collect();
    assert!(corridor.iter().all(|&c| c == corridor[0]), "the corridor is one room: {corridor:?}");
    assert_eq!(s.rooms.len(), 7, "six offices and the corridor");
    // The line across the corridor was read: the partitions carry it.
    let st = {
        let mut floor = clutter::floor_without_clutter(&r, RES, &Params::default());
        walls::close_openings(&mut floor.floor, &floor.walls, r.width, r.height, RES, 2.0)
    };
    assert!(
        st.angle.abs() < 1e-9 || (st.angle - std::f64::consts::FRAC_PI_2).abs() < 1e-9,
        "angle {}",
        st.angle
    );
    let at = |x: f64, y: f64| st.lines[(y / RES) as usize * r.width + (x / RES) as usize];
    assert!(at(4.0, 2.0) || at(3.95, 2.0) || at(4.05, 2.0), "the partition's line");
}

#[test]
fn parameters_are_set_by_name() {
    let mut p = Params::default();
    for (k, name) in Params::NAMES.iter().enumerate() {
        assert!(p.set(name, 0.01 * (k + 1) as f64), "{name}");
    }
    assert_eq!(p.min_room_area, 0.01);
    assert_eq!(p.door_width, (0.02, 0.03));
    assert_eq!(p.off_line_ratio, 0.08);
    assert_eq!(p.off_line_area, 0.09);
    let before = p;
    assert!(!p.set("min_roomarea", 1.0));
    assert_eq!(p, before, "an unknown name sets nothing");
}
