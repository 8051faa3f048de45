//! From basins to rooms: small basins join a neighbour; each room gets its cells, outline,
//! centroid and anchor; doors are the openings where two rooms' free cells meet.

use super::watershed::Basins;
use super::{FoundDoor, FoundRoom, Frame, Params, Raster, Segmentation};
use crate::geom::Point2;
use std::cmp::Reverse;
use std::collections::{BTreeMap, BinaryHeap, HashMap};

/// Merges small basins, labels the free cells and measures rooms and doors.
pub fn finish(raster: &Raster, basins: Basins, frame: Frame, params: &Params) -> Segmentation {
    let (w, h) = (raster.width, raster.height);
    let res = frame.resolution;
    let n = basins.count;
    let b = &basins.basin;
    // Floor cells per basin, and the length of the border between each pair of basins.
    let mut area = vec![0u64; n];
    for &x in b.iter().filter(|&&x| x != u32::MAX) {
        area[x as usize] += 1;
    }
    let mut pairs: Vec<(u32, u32)> = Vec::new();
    super::runs::for_each_border(b, w, u32::MAX, |p, q| pairs.push((b[p].min(b[q]), b[p].max(b[q]))));
    pairs.sort_unstable();
    let mut border: Vec<HashMap<u32, u32>> = vec![HashMap::new(); n];
    for run in pairs.chunk_by(|p, q| p == q) {
        let (x, y) = run[0];
        border[x as usize].insert(y, run.len() as u32);
        border[y as usize].insert(x, run.len() as u32);
    }
    // Basins below the minimum floor join the neighbour they share most border with,
    // smallest first; a small basin with no neighbour is no room.
    let min_cells = (params.min_room_area / (res * res)).ceil() as u64;
    let mut parent: Vec<u32> = (0..n as u32).collect();
    let find = super::runs::find;
    let mut dropped = vec![false; n];
    let mut heap: BinaryHeap<Reverse<(u64, u32)>> = (0..n as u32)
        .filter(|&x| area[x as usize] < min_cells)
        .map(|x| Reverse((area[x as usize], x)))
        .collect();
    while let Some(Reverse((ar, x))) = heap.pop() {
        if find(&mut parent, x) != x || area[x as usize] != ar || dropped[x as usize] {
            continue;
        }
        let mut by_root: BTreeMap<u32, u64> = BTreeMap::new();
        for (&o, &len) in &border[x as usize] {
            let r = find(&mut parent, o);
            if r != x && !dropped[r as usize] {
                *by_root.entry(r).or_default() += len as u64;
            }
        }
        let Some((&best, _)) = by_root.iter().max_by_key(|&(&r, &len)| (len, Reverse(r))) else {
            dropped[x as usize] = true;
            continue;
        };
        parent[x as usize] = best;
        area[best as usize] += ar;
        let moved = std::mem::take(&mut border[x as usize]);
        for (o, len) in moved {
            *border[best as usize].entry(o).or_default() += len;
        }
        if area[best as usize] < min_cells {
            heap.push(Reverse((area[best as usize], best)));
        }
    }
    // Room ids in order of each room's first free cell.
    let mut id_of = vec![0u32; n];
    let mut next = 0u32;
    let mut labels = vec![0u32; w * h];
    for a in 0..w * h {
        if !raster.free[a] || b[a] == u32::MAX {
            continue;
        }
        let r = find(&mut parent, b[a]) as usize;
        if dropped[r] {
            continue;
        }
        if id_of[r] == 0 {
            next += 1;
            id_of[r] = next;
        }
        labels[a] = id_of[r];
    }
    let rooms = measure_rooms(&labels, w, h, next as usize, &basins, frame, min_cells.max(1) as usize);
    let doors = find_doors(&labels, w, h, frame, params);
    Segmentation { width: w, height: h, frame, labels, rooms, doors }
}

/// Cells, area, centroid, anchor and outline of each room.
fn measure_rooms(
    labels: &[u32],
    w: usize,
    h: usize,
    count: usize,
    basins: &Basins,
    frame: Frame,
    min_hole: usize,
) -> Vec<FoundRoom> {
    let res = frame.resolution;
    let mut cells = vec![0usize; count];
    let mut sum = vec![(0.0f64, 0.0f64); count];
    let mut anchor = vec![(0u32, usize::MAX); count];
    let mut bbox = vec![(usize::MAX, 0usize, usize::MAX, 0usize); count];
    for j in 0..h {
        for (i, &l) in labels[j * w..(j + 1) * w].iter().enumerate() {
            if l == 0 {
                continue;
            }
            let k = l as usize - 1;
            cells[k] += 1;
            let b = &mut bbox[k];
            *b = (b.0.min(i), b.1.max(i), b.2.min(j), b.3.max(j));
            sum[k].0 += i as f64 + 0.5;
            sum[k].1 += j as f64 + 0.5;
            let c = basins.clearance2(i, j);
            if c > anchor[k].0 || anchor[k].1 == usize::MAX {
                anchor[k] = (c, j * w + i);
            }
        }
    }
    let starts = largest_piece_starts(labels, w, h, count);
    (0..count)
        .map(|k| {
            let c = cells[k] as f64;
            let (ai, aj) = (anchor[k].1 % w, anchor[k].1 / w);
            FoundRoom {
                id: k as u32 + 1,
                cells: cells[k],
                area: c * res * res,
                centroid: frame.at(sum[k].0 / c, sum[k].1 / c),
                anchor: frame.at(ai as f64 + 0.5, aj as f64 + 0.5),
                outline: outline(labels, w, h, starts[k], frame),
                holes: holes(labels, w, k as u32 + 1, bbox[k], min_hole, frame),
            }
        })
        .collect()
}

/// Per room, the first cell (in raster order) of its largest 8-connected piece.
fn largest_piece_starts(labels: &[u32], w: usize, h: usize, count: usize) -> Vec<usize> {
    let mut best = vec![(0usize, 0usize); count];
    for p in super::runs::pieces(w, h, |a| labels[a]).pieces {
        let k = p.class as usize - 1;
        if p.cells > best[k].0 {
            best[k] = (p.cells, p.first);
        }
    }
    best.into_iter().map(|(_, s)| s).collect()
}

/// The outer boundary of the 8-connected piece of `labels[start]` that holds `start` (its first
/// cell in raster order), along the cells' edges (crack following, the piece on the left), so
/// that neighbouring rooms share their borders; simplified by Douglas–Peucker to within half a
/// cell, counter-clockwise.
fn outline(labels: &[u32], w: usize, h: usize, start: usize, frame: Frame) -> Vec<Point2> {
    let l = labels[start];
    let inside = |i: isize, j: isize| {
        i >= 0 && j >= 0 && (i as usize) < w && (j as usize) < h && labels[j as usize * w + i as usize] == l
    };
    // Directions E, N, W, S; a left turn is +1.
    const DIR: [(isize, isize); 4] = [(1, 0), (0, 1), (-1, 0), (0, -1)];
    // The cells ahead-left and ahead-right of a corner (x, y) heading in each direction.
    let ahead = |x: isize, y: isize, d: usize| match d {
        0 => ((x, y), (x, y - 1)),
        1 => ((x - 1, y), (x, y)),
        2 => ((x - 1, y - 1), (x - 1, y)),
        _ => ((x, y - 1), (x - 1, y - 1)),
    };
    let s = ((start % w) as isize, (start / w) as isize);
    // `start` is the piece's lowest-leftmost cell: its bottom edge is on the outer boundary.
    let (mut v, mut d) = (s, 0usize);
    let mut ring: Vec<(f64, f64)> = Vec::new();
    for _ in 0..4 * labels.len() + 4 {
        v = (v.0 + DIR[d].0, v.1 + DIR[d].1);
        let (fl, fr) = ahead(v.0, v.1, d);
        let nd = if inside(fr.0, fr.1) {
            (d + 3) % 4
        } else if inside(fl.0, fl.1) {
            d
        } else {
            (d + 1) % 4
        };
        if nd != d {
            ring.push((v.0 as f64, v.1 as f64));
        }
        d = nd;
        if v == s && d == 0 {
            break;
        }
    }
    let mut simple = simplify_ring(&ring, 0.5);
    if signed_area(&simple) < 0.0 {
        simple.reverse();
    }
    simple.into_iter().map(|(x, y)| frame.at(x, y)).collect()
}

/// The holes of room `l`: the 4-connected pieces of other cells inside the bounding box
/// `(i0, i1, j0, j1)` of its cells that do not reach the box's edge, of at least `min_cells`
/// cells, each traced as [`outline`] traces a piece, clockwise.
#[allow(clippy::too_many_arguments)]
fn holes(
    labels: &[u32],
    w: usize,
    l: u32,
    (i0, i1, j0, j1): (usize, usize, usize, usize),
    min_cells: usize,
    frame: Frame,
) -> Vec<Vec<Point2>> {
    let piece = |a: usize| labels[a] == l;
    let (bw, bh) = (i1 - i0 + 1, j1 - j0 + 1);
    if bw < 3 || bh < 3 {
        return Vec::new();
    }
    // The other cells of the box, in 4-connected pieces; those that touch the box's edge are
    // outside the room.
    let others = super::runs::pieces4(bw, bh, |b| u32::from(!piece((j0 + b / bw) * w + i0 + b % bw)));
    let mut out = Vec::new();
    for (k, p) in others.pieces.iter().enumerate() {
        if p.border || p.cells < min_cells {
            continue;
        }
        let mut mask = vec![0u32; bw * bh];
        for (y, row) in others.runs.iter().enumerate().take(p.j1 + 1).skip(p.j0) {
            for &(s, e, id) in row {
                if id as usize == k {
                    mask[y * bw + s as usize..y * bw + e as usize].fill(1);
                }
            }
        }
        let box_frame = Frame { origin: frame.at(i0 as f64, j0 as f64), ..frame };
        let mut ring = outline(&mask, bw, bh, p.first, box_frame);
        ring.reverse();
        out.push(ring);
    }
    out
}

fn signed_area(p: &[(f64, f64)]) -> f64 {
    (0..p.len())
        .map(|i| {
            let (a, b) = (p[i], p[(i + 1) % p.len()]);
            a.0 * b.1 - b.0 * a.1
        })
        .sum::<f64>()
        * 0.5
}

/// Douglas–Peucker on a closed ring: split at the first point and the point farthest from it.
fn simplify_ring(p: &[(f64, f64)], tol: f64) -> Vec<(f64, f64)> {
    if p.len() <= 3 {
        return p.to_vec();
    }
    let d2 = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).powi(2) + (a.1 - b.1).powi(2);
    let far = (1..p.len()).max_by(|&a, &b| d2(p[0], p[a]).total_cmp(&d2(p[0], p[b]))).unwrap_or(1);
    let mut keep = vec![false; p.len()];
    keep[0] = true;
    keep[far] = true;
    let mut closed: Vec<(f64, f64)> = p.to_vec();
    closed.push(p[0]);
    let mut keep_c = keep.clone();
    keep_c.push(true);
    let mut stack = vec![(0usize, far), (far, p.len())];
    while let Some((a, b)) = stack.pop() {
        if b <= a + 1 {
            continue;
        }
        let (pa, pb) = (closed[a], closed[b]);
        let (dx, dy) = (pb.0 - pa.0, pb.1 - pa.1);
        let len = dx.hypot(dy);
        let dist = |q: (f64, f64)| {
            if len < 1e-12 { d2(q, pa).sqrt() } else { ((q.0 - pa.0) * dy - (q.1 - pa.1) * dx).abs() / len }
        };
        let (k, dk) =
            (a + 1..b).map(|k| (k, dist(closed[k]))).fold((a, -1.0), |m, x| if x.1 > m.1 { x } else { m });
        if dk > tol {
            keep_c[k] = true;
            stack.push((a, k));
            stack.push((k, b));
        }
    }
    (0..p.len()).filter(|&k| keep_c[k]).map(|k| p[k]).collect()
}

/// Openings between rooms: 4-neighbour pairs of free cells in two rooms, grouped per pair of
/// rooms into 8-connected runs (the cells on the lower id's side).
fn find_doors(labels: &[u32], w: usize, h: usize, frame: Frame, params: &Params) -> Vec<FoundDoor> {
    let mut sides: BTreeMap<(u32, u32), Vec<usize>> = BTreeMap::new();
    super::runs::for_each_border(labels, w, 0, |a, q| {
        let (x, y) = (labels[a], labels[q]);
        let (lo, hi, cell) = if x < y { (x, y, a) } else { (y, x, q) };
        sides.entry((lo, hi)).or_default().push(cell);
    });
    let res = frame.resolution;
    let mut doors = Vec::new();
    for ((lo, hi), mut cells) in sides {
        cells.sort_unstable();
        cells.dedup();
        // 8-connected runs of the sorted cells: neighbours found by binary search.
        let mut seen = vec![false; cells.len()];
        let wi = w as isize;
        for s in 0..cells.len() {
            if seen[s] {
                continue;
            }
            seen[s] = true;
            let mut run = vec![s];
            let mut k = 0;
            while k < run.len() {
                let c = cells[run[k]] as isize;
                let (ci, cj) = (c % wi, c / wi);
                for (di, dj) in [(-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)] {
                    let (ni, nj) = (ci + di, cj + dj);
                    if ni < 0 || nj < 0 || ni >= wi || nj as usize >= h {
                        continue;
                    }
                    if let Ok(t) = cells.binary_search(&((nj * wi + ni) as usize))
                        && !seen[t]
                    {
                        seen[t] = true;
                        run.push(t);
                    }
                }
                k += 1;
            }
            let (mut i0, mut i1, mut j0, mut j1) = (usize::MAX, 0, usize::MAX, 0);
            let (mut sx, mut sy) = (0.0, 0.0);
            for &t in &run {
                let (i, j) = (cells[t] % w, cells[t] / w);
                (i0, i1, j0, j1) = (i0.min(i), i1.max(i), j0.min(j), j1.max(j));
                sx += i as f64 + 0.5;
                sy += j as f64 + 0.5;
            }
            let width = (((i1 - i0) as f64).hypot((j1 - j0) as f64) + 1.0) * res;
            if width + 1e-9 < params.door_width.0 {
                continue;
            }
            let m = run.len() as f64;
            let (cx, cy) = (sx / m, sy / m);
            // The run's cell nearest the centre, and its neighbour across the border.
            let near = run
                .iter()
                .map(|&t| cells[t])
                .min_by(|&a, &b| {
                    let d =
                        |c: usize| ((c % w) as f64 + 0.5 - cx).powi(2) + ((c / w) as f64 + 0.5 - cy).powi(2);
                    d(a).total_cmp(&d(b)).then(a.cmp(&b))
                })
                .unwrap_or(cells[run[0]]);
            let (i, j) = (near % w, near / w);
            let across = [
                (i + 1 < w).then(|| near + 1),
                (j + 1 < h).then(|| near + w),
                i.checked_sub(1).map(|_| near - 1),
                j.checked_sub(1).map(|_| near - w),
            ]
            .into_iter()
            .flatten()
            .find(|&q| labels[q] == hi)
            .unwrap_or(near);
            doors.push(FoundDoor {
                position: frame.at(cx, cy),
                width,
                rooms: (lo, hi),
                cells: (near, across),
            });
        }
    }
    doors
}

/// See [`Segmentation::door_distances`]: one Dijkstra per room from its anchor over its cells.
pub fn door_distances(seg: &super::Segmentation) -> Vec<(f64, f64)> {
    use std::collections::BinaryHeap;
    let (w, h) = (seg.width, seg.height);
    let res = seg.frame.resolution;
    let mut dist = vec![f64::INFINITY; w * h];
    let mut heap: BinaryHeap<(Reverse<u64>, usize)> = BinaryHeap::new();
    for room in &seg.rooms {
        let Some(a) = seg.cell_at(room.anchor).filter(|&a| seg.labels[a] == room.id) else { continue };
        dist[a] = 0.0;
        heap.push((Reverse(0), a));
        while let Some((Reverse(dk), a)) = heap.pop() {
            let d = f64::from_bits(dk);
            if d > dist[a] {
                continue;
            }
            let (i, j) = ((a % w) as isize, (a / w) as isize);
            for (di, dj) in [(-1, 0), (1, 0), (0, -1), (0, 1), (-1, -1), (1, -1), (-1, 1), (1, 1)] {
                let (ni, nj) = (i + di, j + dj);
                if ni < 0 || nj < 0 || ni as usize >= w || nj as usize >= h {
                    continue;
                }
                let q = nj as usize * w + ni as usize;
                if seg.labels[q] != room.id {
                    continue;
                }
                let nd = d + if di != 0 && dj != 0 { std::f64::consts::SQRT_2 } else { 1.0 };
                if nd < dist[q] {
                    dist[q] = nd;
                    // Non-negative floats order as their bit patterns.
                    heap.push((Reverse(nd.to_bits()), q));
                }
            }
        }
    }
    seg.doors.iter().map(|d| (dist[d.cells.0] * res, dist[d.cells.1] * res)).collect()
}
