//! Maps: one value per area drawn over a grid, rooms or a graph, with an overlay.
//!
//! A map is coloured with viridis (0 dark blue, 1 yellow) over its representation: grid cells
//! (averaged into blocks of at most 400 × 400 for big maps; obstacles dark grey, unknown space
//! light grey; a grid is cropped to its known cells), room polygons, or graph places (discs)
//! with their edges. On top: the path (white, edged in black), the people (red, with a heading
//! tick), the robot (blue) and the goal (green cross, facing its heading), each labelled on a
//! white halo; on the right a colour bar saying what its values mean, and a key to the marks;
//! axes in metres.

use super::{RenderError, png};
use crate::geom::{Point2, Pose2};
use crate::space::{Space, is_lethal};
use crate::state::{EntityKind, WorldState};
use crate::world::Built;
use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;
use std::path::Path;

/// What to draw over the map.
#[derive(Debug, Clone, Default)]
pub struct Overlay<'a> {
    /// People, robots, objects.
    pub state: Option<&'a WorldState>,
    /// The robot.
    pub robot: Option<Pose2>,
    /// The goal β.
    pub goal: Option<Pose2>,
    /// The path's areas.
    pub path: &'a [usize],
    /// The robots of a team, each in its own colour (instead of `robot`, `goal` and `path`).
    pub team: &'a [TeamMark<'a>],
}

/// One robot of a team on a map: where it is, its β and its path.
#[derive(Debug, Clone, Copy)]
pub struct TeamMark<'a> {
    /// Its id, written beside it.
    pub id: &'a str,
    /// Its pose.
    pub robot: Pose2,
    /// Its goal β.
    pub goal: Option<Pose2>,
    /// Its path's areas.
    pub path: &'a [usize],
}

/// The colour of the k-th robot of a team: distinct on viridis and on white.
pub fn team_colour(k: usize) -> RGBColor {
    const PALETTE: [RGBColor; 6] = [
        RGBColor(20, 90, 255),
        RGBColor(255, 120, 0),
        RGBColor(230, 0, 200),
        RGBColor(0, 200, 230),
        RGBColor(140, 60, 0),
        RGBColor(120, 120, 120),
    ];
    PALETTE[k % PALETTE.len()]
}

/// One panel: a map of one representation.
#[derive(Clone, Copy)]
pub struct Panel<'a> {
    /// Caption.
    pub title: &'a str,
    /// The representation.
    pub built: &'a Built,
    /// One value per area, in [0, 1].
    pub values: &'a [f32],
    /// The cost map, to mark obstacles on grids.
    pub cost: Option<&'a [f32]>,
    /// What to draw on top.
    pub overlay: &'a Overlay<'a>,
    /// What the colours measure, written along the colour bar ("A_E (1: affords the task)").
    pub legend: &'a str,
}

/// Draws `values` (one per area, in [0, 1]) over `built` into the PNG `path`, `cost` marking
/// obstacles on grids.
#[allow(clippy::too_many_arguments)]
pub fn draw_map(
    path: &Path,
    title: &str,
    legend: &str,
    built: &Built,
    values: &[f32],
    cost: Option<&[f32]>,
    overlay: &Overlay,
) -> Result<(), RenderError> {
    draw_panels(path, &[Panel { title, built, values, cost, overlay, legend }])
}

/// Draws the panels side by side into the PNG `path`, each 990 pixels wide.
pub fn draw_panels(path: &Path, panels: &[Panel]) -> Result<(), RenderError> {
    draw_panel_rows(path, panels, panels.len())
}

/// Draws the panels in rows of `columns` (left to right, then top to bottom) into the PNG
/// `path`, each 990 pixels wide.
pub fn draw_panel_rows(path: &Path, panels: &[Panel], columns: usize) -> Result<(), RenderError> {
    let h = panels.iter().map(|p| panel_height(p.built)).max().unwrap_or(400);
    let cols = columns.clamp(1, panels.len().max(1));
    let rows = panels.len().div_ceil(cols).max(1);
    png(path, (990 * cols as u32, h * rows as u32), |root| {
        for (panel, area) in panels.iter().zip(root.split_evenly((rows, cols))) {
            draw_into(&area, panel)?;
        }
        Ok(())
    })
}

/// Whether `values` are a peaked density (half of the areas scoring above 0.001 score below
/// 0.1): such a map is coloured by √v, else it reads as almost uniformly dark.
fn peaked(values: &[f32]) -> bool {
    let step = (values.len() / 200_000).max(1);
    let mut positive: Vec<f32> =
        values.iter().step_by(step).copied().filter(|v| v.is_finite() && *v > 1e-3).collect();
    if positive.len() < 20 {
        return false;
    }
    let mid = positive.len() / 2;
    let (_, median, _) = positive.select_nth_unstable_by(mid, f32::total_cmp);
    *median < 0.1
}

fn colour(v: f32) -> RGBColor {
    if v.is_nan() { RGBColor(200, 200, 200) } else { ViridisRGB::get_color(v.clamp(0.0, 1.0)) }
}

/// The cells of a grid worth drawing: the box (lowest column and row, highest column and row)
/// of its known cells and a margin, or the whole grid when that box is most of it.
fn grid_view(g: &crate::space::GridSpace) -> (usize, usize, usize, usize) {
    let (w, h) = (g.width(), g.height());
    let (mut lo, mut hi) = ((usize::MAX, usize::MAX), (0, 0));
    for (a, c) in g.cells().iter().enumerate() {
        if *c != crate::space::Occupancy::Unknown {
            let (i, j) = (a % w, a / w);
            lo = (lo.0.min(i), lo.1.min(j));
            hi = (hi.0.max(i), hi.1.max(j));
        }
    }
    if lo.0 > hi.0 {
        return (0, 0, w - 1, h - 1);
    }
    let pad = ((hi.0 - lo.0).max(hi.1 - lo.1) / 20).max(2);
    let view = (
        lo.0.saturating_sub(pad),
        lo.1.saturating_sub(pad),
        (hi.0 + pad).min(w - 1),
        (hi.1 + pad).min(h - 1),
    );
    let shown = (view.2 - view.0 + 1) * (view.3 - view.1 + 1);
    if shown * 10 > w * h * 8 { (0, 0, w - 1, h - 1) } else { view }
}

/// The world-space bounds of a picture of `built`.
fn picture_bounds(built: &Built) -> (Point2, Point2) {
    if let Built::Grid(g) = built {
        let (i0, j0, i1, j1) = grid_view(g);
        let corners = [(i0, j0), (i1 + 1, j0), (i1 + 1, j1 + 1), (i0, j1 + 1)]
            .map(|(i, j)| g.at_cells(i as f64, j as f64));
        let lo = corners
            .iter()
            .fold(Point2::new(f64::INFINITY, f64::INFINITY), |m, p| Point2::new(m.x.min(p.x), m.y.min(p.y)));
        let hi = corners.iter().fold(Point2::new(f64::NEG_INFINITY, f64::NEG_INFINITY), |m, p| {
            Point2::new(m.x.max(p.x), m.y.max(p.y))
        });
        return (lo, hi);
    }
    let (mut lo, mut hi) = built.space().bounds();
    if let Built::Topo(_) | Built::Rooms(_) = built {
        // Centres only: leave room for the discs and polygons.
        let pad = 1.5;
        lo = Point2::new(lo.x - pad, lo.y - pad);
        hi = Point2::new(hi.x + pad, hi.y + pad);
    }
    if let Built::Rooms(r) = built {
        for room in r.rooms() {
            for p in &room.polygon {
                lo = Point2::new(lo.x.min(p.x), lo.y.min(p.y));
                hi = Point2::new(hi.x.max(p.x), hi.y.max(p.y));
            }
        }
    }
    (lo, hi)
}

const PLOT_W: u32 = 800;
/// Obstacles, and space the map does not know (as in `rooms.png`).
const WALL: RGBColor = RGBColor(60, 60, 60);
const UNKNOWN: RGBColor = RGBColor(190, 190, 190);

/// The kinds of mark a key lists.
#[derive(Clone, Copy, PartialEq)]
enum Mark {
    Disc(RGBColor),
    Cross(RGBColor),
    Line(RGBColor),
}

/// The marks `overlay` draws, each with its name, in drawing order.
fn key_entries(overlay: &Overlay) -> Vec<(Mark, String)> {
    let mut out = Vec::new();
    let entities = overlay.state.map(|s| s.entities()).unwrap_or_default();
    for (kind, mark, name) in [
        (EntityKind::Person, Mark::Disc(RGBColor(220, 30, 30)), "person"),
        (EntityKind::Robot, Mark::Disc(RGBColor(30, 30, 220)), "other robot"),
        (EntityKind::Object, Mark::Disc(RGBColor(120, 80, 40)), "object"),
    ] {
        if entities.iter().any(|e| e.kind == kind) {
            out.push((mark, name.to_string()));
        }
    }
    if overlay.robot.is_some() {
        out.push((Mark::Disc(RGBColor(20, 90, 255)), "robot".into()));
    }
    if overlay.goal.is_some() {
        out.push((Mark::Cross(RGBColor(0, 200, 70)), "goal β".into()));
    }
    if overlay.path.len() >= 2 {
        out.push((Mark::Line(WHITE), "path".into()));
    }
    // A team: each robot in its colour, then its β and path in the same colour.
    for (k, m) in overlay.team.iter().enumerate() {
        out.push((Mark::Disc(team_colour(k)), m.id.to_string()));
    }
    if !overlay.team.is_empty() {
        let grey = RGBColor(90, 90, 90);
        out.push((Mark::Cross(grey), "its β".into()));
        out.push((Mark::Line(grey), "its path".into()));
    }
    out
}

/// Draws the key to the marks, one per line.
fn draw_key<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    entries: &[(Mark, String)],
) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| e.to_string();
    for (k, (mark, name)) in entries.iter().enumerate() {
        let y = 12 + 22 * k as i32;
        match *mark {
            Mark::Disc(c) => area.draw(&Circle::new((10, y), 6, c.filled())).map_err(|e| err(&e))?,
            Mark::Cross(c) => area.draw(&Cross::new((10, y), 6, c.stroke_width(3))).map_err(|e| err(&e))?,
            Mark::Line(c) => {
                area.draw(&PathElement::new(vec![(2, y), (18, y)], BLACK.stroke_width(5)))
                    .map_err(|e| err(&e))?;
                area.draw(&PathElement::new(vec![(2, y), (18, y)], c.stroke_width(3)))
                    .map_err(|e| err(&e))?;
            }
        }
        area.draw(&Text::new(name.clone(), (22, y - 7), ("sans-serif", 13))).map_err(|e| err(&e))?;
    }
    Ok(())
}

/// Draws `label` at `at` (data coordinates) moved by `offset` pixels, in black on a white halo,
/// so that it reads on every colour of the map.
fn halo_label<DB: DrawingBackend>(
    chart: &mut ChartContext<
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    label: &str,
    at: (f64, f64),
    offset: (i32, i32),
    size: u32,
) -> Result<(), String> {
    let halo = ("sans-serif", size).into_font().color(&WHITE);
    let text = ("sans-serif", size).into_font().color(&BLACK);
    let rings = [(-2, 0), (2, 0), (0, -2), (0, 2), (-1, -1), (1, 1), (-1, 1), (1, -1)];
    let mut parts: Vec<_> = rings
        .iter()
        .map(|&(dx, dy)| {
            EmptyElement::at(at) + Text::new(label.to_string(), (offset.0 + dx, offset.1 + dy), halo.clone())
        })
        .collect();
    parts.push(EmptyElement::at(at) + Text::new(label.to_string(), offset, text));
    chart.draw_series(parts).map_err(|e| e.to_string())?;
    Ok(())
}

pub(super) fn panel_height(built: &Built) -> u32 {
    let (lo, hi) = picture_bounds(built);
    let (wm, hm) = ((hi.x - lo.x).max(1e-6), (hi.y - lo.y).max(1e-6));
    ((PLOT_W as f64 * hm / wm) as u32).clamp(200, 1000) + 90
}

pub(super) fn draw_into<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    p: &Panel,
) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let (title, built, values, cost, overlay) = (p.title, p.built, p.values, p.cost, p.overlay);
    let space = built.space();
    if values.len() != space.len() {
        return Err(format!("{} values for {} areas", values.len(), space.len()));
    }
    let (lo, hi) = picture_bounds(built);
    let (wm, hm) = ((hi.x - lo.x).max(1e-6), (hi.y - lo.y).max(1e-6));
    let plot_w = PLOT_W;
    let sqrt = peaked(values);
    let shade = |v: f32| colour(if sqrt { v.max(0.0).sqrt() } else { v });
    let (left, right) = root.split_horizontally(plot_w + 100);
    let mut chart = ChartBuilder::on(&left)
        .caption(title, ("sans-serif", 20))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(50)
        .build_cartesian_2d(lo.x..hi.x, lo.y..hi.y)
        .map_err(|e| err(&e))?;
    chart.configure_mesh().disable_mesh().x_desc("x (m)").y_desc("y (m)").draw().map_err(|e| err(&e))?;
    match built {
        Built::Grid(g) => {
            let (vi0, vj0, vi1, vj1) = grid_view(g);
            let k = ((vi1 - vi0 + 1).max(vj1 - vj0 + 1) as f64 / 400.0).ceil().max(1.0) as usize;
            let mut cells = Vec::new();
            let mut turned = Vec::new();
            for bj in (vj0..=vj1).step_by(k) {
                for bi in (vi0..=vi1).step_by(k) {
                    let (mut sum, mut n, mut wall, mut unknown) = (0.0f32, 0usize, false, 0usize);
                    for j in bj..(bj + k).min(vj1 + 1) {
                        for i in bi..(bi + k).min(vi1 + 1) {
                            let a = g.id(i, j);
                            let lethal = cost.is_some_and(|c| is_lethal(c[a]) && c[a] >= 1.0);
                            if !g.passable(a) && g.cells()[a] == crate::space::Occupancy::Unknown {
                                unknown += 1;
                            } else {
                                wall |= !g.passable(a) || lethal;
                            }
                            sum += values[a];
                            n += 1;
                        }
                    }
                    let c = if wall {
                        WALL
                    } else if unknown == n {
                        UNKNOWN
                    } else {
                        shade(sum / n as f32)
                    };
                    let (i0, j0) = (bi as f64, bj as f64);
                    let (i1, j1) = (i0 + k as f64, j0 + k as f64);
                    if g.yaw() == 0.0 {
                        let (a, b) = (g.at_cells(i0, j0), g.at_cells(i1, j1));
                        cells.push(Rectangle::new([(a.x, a.y), (b.x, b.y)], c.filled()));
                    } else {
                        // A rotated grid (map_server origin yaw): each block as its quadrilateral.
                        let pts: Vec<(f64, f64)> = [(i0, j0), (i1, j0), (i1, j1), (i0, j1)]
                            .iter()
                            .map(|&(i, j)| {
                                let p = g.at_cells(i, j);
                                (p.x, p.y)
                            })
                            .collect();
                        turned.push(Polygon::new(pts, c.filled()));
                    }
                }
            }
            chart.draw_series(cells).map_err(|e| err(&e))?;
            chart.draw_series(turned).map_err(|e| err(&e))?;
        }
        Built::Rooms(r) => {
            // Largest first, each with its holes cut out in white, so that the rooms inside a
            // ring corridor are drawn over its hole.
            let mut order: Vec<usize> = (0..r.rooms().len()).collect();
            order.sort_by(|&a, &b| space.extent(b).total_cmp(&space.extent(a)));
            for &a in &order {
                let room = &r.rooms()[a];
                let pts: Vec<(f64, f64)> = room.polygon.iter().map(|p| (p.x, p.y)).collect();
                chart
                    .draw_series(std::iter::once(Polygon::new(pts.clone(), shade(values[a]).filled())))
                    .map_err(|e| err(&e))?;
                for hole in &room.holes {
                    let h: Vec<(f64, f64)> = hole.iter().map(|p| (p.x, p.y)).collect();
                    chart
                        .draw_series(std::iter::once(Polygon::new(h, WHITE.filled())))
                        .map_err(|e| err(&e))?;
                }
                for ring in std::iter::once(&room.polygon).chain(&room.holes) {
                    let mut ring: Vec<(f64, f64)> = ring.iter().map(|p| (p.x, p.y)).collect();
                    ring.push(ring[0]);
                    chart
                        .draw_series(std::iter::once(PathElement::new(ring, BLACK.stroke_width(2))))
                        .map_err(|e| err(&e))?;
                }
            }
            for (a, room) in r.rooms().iter().enumerate() {
                let c = space.centre(a);
                halo_label(&mut chart, &room.name, (c.x, c.y), (0, 0), 14)?;
            }
            for d in r.doors() {
                chart
                    .draw_series(std::iter::once(Circle::new(
                        (d.position.x, d.position.y),
                        5,
                        RGBColor(230, 120, 30).filled(),
                    )))
                    .map_err(|e| err(&e))?;
            }
        }
        Built::Topo(t) => {
            let edges = t.links().map(|(a, b, _, _)| {
                let (p, q) = (t.centre(a), t.centre(b));
                PathElement::new(vec![(p.x, p.y), (q.x, q.y)], RGBColor(170, 170, 170).stroke_width(1))
            });
            chart.draw_series(edges).map_err(|e| err(&e))?;
            // Discs a little under half the closest spacing of two places, so that none
            // overlaps another (at least 3 pixels, at most 12).
            let px_per_m = plot_w as f64 / wm;
            let mut closest = f64::INFINITY;
            if t.len() <= 4000 {
                for a in 0..t.len() {
                    for b in a + 1..t.len() {
                        closest = closest.min(t.centre(a).dist(t.centre(b)));
                    }
                }
            } else {
                closest =
                    t.links().map(|(a, b, _, _)| t.centre(a).dist(t.centre(b))).fold(f64::INFINITY, f64::min);
            }
            let spacing = if closest.is_finite() && closest > 0.0 { closest } else { 1.0 };
            let r = ((0.45 * spacing * px_per_m) as i32).clamp(3, 12);
            chart
                .draw_series((0..t.len()).map(|a| {
                    let c = t.centre(a);
                    Circle::new((c.x, c.y), r, shade(values[a]).filled())
                }))
                .map_err(|e| err(&e))?;
        }
    }
    // The paths: the robot's white, a team's each in its robot's colour, inside a black edge
    // (visible on the colour map and on a white background).
    let paths = std::iter::once((overlay.path, WHITE))
        .chain(overlay.team.iter().enumerate().map(|(k, m)| (m.path, team_colour(k))));
    for (path, col) in paths.filter(|(p, _)| p.len() >= 2) {
        let pts: Vec<(f64, f64)> = path.iter().map(|&a| space.centre(a)).map(|c| (c.x, c.y)).collect();
        chart
            .draw_series(std::iter::once(PathElement::new(pts.clone(), BLACK.stroke_width(5))))
            .map_err(|e| err(&e))?;
        chart
            .draw_series(std::iter::once(PathElement::new(pts, col.stroke_width(3))))
            .map_err(|e| err(&e))?;
    }
    let tick = 0.05 * wm.max(hm).min(20.0);
    let arrow =
        |p: Pose2, len: f64| vec![(p.x, p.y), (p.x + len * p.heading.cos(), p.y + len * p.heading.sin())];
    // People, robots, objects, then the robot and the goal: a marker, a heading tick, a label.
    // (pose, colour, label, cross instead of a disc, disc radius, label offset in ticks)
    let mut marks: Vec<(Pose2, RGBColor, String, bool, i32, f64)> = Vec::new();
    for e in overlay.state.map(|s| s.entities()).unwrap_or_default() {
        let col = match e.kind {
            EntityKind::Person => RGBColor(220, 30, 30),
            EntityKind::Robot => RGBColor(30, 30, 220),
            EntityKind::Object => RGBColor(120, 80, 40),
        };
        marks.push((e.pose, col, e.id.clone(), false, 7, 0.3));
    }
    if let Some(r) = overlay.robot {
        marks.push((r, RGBColor(20, 90, 255), "robot".into(), false, 8, -0.6));
    }
    if let Some(g) = overlay.goal {
        marks.push((g, RGBColor(0, 200, 70), "goal".into(), true, 9, 0.3));
    }
    for (k, m) in overlay.team.iter().enumerate() {
        marks.push((m.robot, team_colour(k), m.id.to_string(), false, 8, -0.6));
        if let Some(g) = m.goal {
            marks.push((g, team_colour(k), format!("β {}", m.id), true, 9, 0.3));
        }
    }
    for (p, col, label, cross, size, dy) in marks {
        if cross {
            chart
                .draw_series(std::iter::once(Cross::new((p.x, p.y), size, col.stroke_width(4))))
                .map_err(|e| err(&e))?;
        } else {
            chart
                .draw_series(std::iter::once(Circle::new((p.x, p.y), size, col.filled())))
                .map_err(|e| err(&e))?;
        }
        chart
            .draw_series(std::iter::once(PathElement::new(arrow(p, tick), col.stroke_width(3))))
            .map_err(|e| err(&e))?;
        halo_label(&mut chart, &label, (p.x, p.y), (size + 4, if dy < 0.0 { 6 } else { -18 }), 14)?;
    }
    // The colour bar, labelled 0 to 1.
    // The key to the marks under the bar, when the panel is tall enough for both.
    let present = key_entries(overlay);
    let key_h = 22 * present.len() as u32 + 20;
    let (right, key) = if right.dim_in_pixel().1 >= 300 + key_h && !present.is_empty() {
        let h = right.dim_in_pixel().1;
        let (bar, key) = right.split_vertically(h - key_h);
        (bar, Some(key))
    } else {
        (right, None)
    };
    if let Some(key) = key {
        draw_key(&key, &present)?;
    }
    let mut bar = ChartBuilder::on(&right)
        .margin_top(40)
        .margin_bottom(45)
        .margin_right(10)
        .build_cartesian_2d(0.0..3.0, 0.0..1.0)
        .map_err(|e| err(&e))?;
    bar.draw_series((0..100).map(|i| {
        let v = i as f64 / 100.0;
        Rectangle::new([(0.0, v), (0.8, v + 0.01)], colour(v as f32).filled())
    }))
    .map_err(|e| err(&e))?;
    // The bar runs in colour units; on a √ scale its labels give the values themselves.
    bar.draw_series((0..=5).map(|k| {
        let v = k as f64 / 5.0;
        let label = if sqrt { format!("{:.2}", v * v) } else { format!("{v:.1}") };
        Text::new(label, (0.95, v + 0.01), ("sans-serif", 14))
    }))
    .map_err(|e| err(&e))?;
    // What the colours measure, along the bar, reading upwards.
    let style = ("sans-serif", 15).into_font().transform(FontTransform::Rotate270).color(&BLACK);
    let legend = if sqrt { format!("{} (√ scale)", p.legend) } else { p.legend.to_string() };
    bar.draw_series(std::iter::once(Text::new(legend, (2.55, 0.02), style))).map_err(|e| err(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::space::{GridSpace, Occupancy, UnknownPolicy};
    use crate::state::{Entity, Task, TaskKind};

    /// A 100 × 80 grid, unknown but for a known block of columns 40..60 and rows 30..45.
    fn island() -> GridSpace {
        let cells = (0..100 * 80)
            .map(|a| {
                let (i, j) = (a % 100, a / 100);
                if (40..60).contains(&i) && (30..45).contains(&j) {
                    Occupancy::Free
                } else {
                    Occupancy::Unknown
                }
            })
            .collect();
        GridSpace::new(100, 80, 0.05, Point2::default(), cells, UnknownPolicy::Lethal).unwrap()
    }

    #[test]
    fn a_grid_is_cropped_to_its_known_cells_and_a_known_grid_is_not() {
        let (i0, j0, i1, j1) = grid_view(&island());
        // The block and a margin of 2 cells (a twentieth of 20 is 1, at least 2).
        assert_eq!((i0, j0, i1, j1), (38, 28, 61, 46));
        let known =
            GridSpace::new(30, 20, 0.1, Point2::default(), vec![Occupancy::Free; 600], UnknownPolicy::Lethal)
                .unwrap();
        assert_eq!(grid_view(&known), (0, 0, 29, 19));
        let (lo, hi) = picture_bounds(&Built::Grid(std::sync::Arc::new(island())));
        assert!((lo.x - 1.9).abs() < 1e-9 && (hi.y - 2.35).abs() < 1e-9, "{lo:?} {hi:?}");
    }

    #[test]
    fn a_peaked_density_is_coloured_by_its_square_root_and_a_band_is_not() {
        // A Gaussian bump over a 100 × 100 grid, normalised to its peak.
        let bump: Vec<f32> = (0..10_000)
            .map(|a| {
                let (x, y) = ((a % 100) as f32 - 50.0, (a / 100) as f32 - 50.0);
                (-(x * x + y * y) / (2.0 * 12.0f32.powi(2))).exp()
            })
            .collect();
        assert!(peaked(&bump));
        // A band: a plateau of ones with soft edges, zeros elsewhere (NaN where not evaluated).
        let band: Vec<f32> = (0..10_000)
            .map(|a| match a % 100 {
                0..=9 => f32::NAN,
                40..=60 => 1.0,
                38 | 39 | 61 | 62 => 0.5,
                _ => 0.0,
            })
            .collect();
        assert!(!peaked(&band));
        assert!(!peaked(&[0.0; 100]));
    }

    #[test]
    fn the_key_lists_what_the_overlay_draws() {
        let people = vec![Entity::new("alice", EntityKind::Person, Pose2::default())];
        let state = WorldState::new(0.0, people, vec![Task::new(TaskKind::Follow, "alice")]).unwrap();
        let overlay = Overlay {
            state: Some(&state),
            robot: Some(Pose2::default()),
            goal: None,
            path: &[1, 2],
            team: &[],
        };
        let names: Vec<String> = key_entries(&overlay).into_iter().map(|(_, n)| n).collect();
        assert_eq!(names, ["person", "robot", "path"]);
        let team = [TeamMark { id: "r1", robot: Pose2::default(), goal: None, path: &[] }];
        let overlay = Overlay { team: &team, ..Overlay::default() };
        let names: Vec<String> = key_entries(&overlay).into_iter().map(|(_, n)| n).collect();
        assert_eq!(names, ["r1", "its β", "its path"]);
    }
}
