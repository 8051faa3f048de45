//! Line charts of means with ± one standard deviation bars, side by side: the experiment's
//! error plots (the paper's Fig. 4).

use super::{RenderError, png};
use plotters::prelude::*;
use std::path::Path;

/// One line: points (x, mean, standard deviation).
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// (x, mean, std) in increasing x.
    pub points: Vec<(f64, f64, f64)>,
}

/// One chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    /// Caption.
    pub title: String,
    /// The x axis' description.
    pub x_label: String,
    /// The y axis' description.
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
}

const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// Draws the charts side by side into the PNG `path`, 700 × 500 pixels each. The x axis shows
/// integer ticks; the lines of a chart are shifted apart a little so their bars do not hide
/// each other; a bar is drawn only for a standard deviation above 0, and a marker per point
/// only for lines of at most 40 points (a time series is a line). The y axis starts a little
/// below 0, so that points at 0 stay above the axis, and the legend goes in the corner that
/// holds the fewest points. Non-finite points are left out.
pub fn draw_charts(path: &Path, charts: &[Chart]) -> Result<(), RenderError> {
    let n = charts.len().max(1);
    png(path, (700 * n as u32, 500), |root| {
        for (chart, area) in charts.iter().zip(root.split_evenly((1, n))) {
            draw_chart(&area, chart)?;
        }
        Ok(())
    })
}

fn draw_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    c: &Chart,
) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let finite = |p: &&(f64, f64, f64)| p.0.is_finite() && p.1.is_finite() && p.2.is_finite();
    let pts = || c.series.iter().flat_map(|s| s.points.iter().filter(finite));
    let (x_lo, x_hi) = pts().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.0), b.max(p.0)));
    let y_hi = pts().map(|p| p.1 + p.2).fold(0.0, f64::max);
    if !x_lo.is_finite() {
        return Err(format!("chart '{}' has no finite points", c.title));
    }
    let y_hi = if y_hi > 0.0 { 1.1 * y_hi } else { 1.0 };
    let (x_min, x_max, y_min) = (x_lo - 0.5, x_hi + 0.5, -0.03 * y_hi);
    let mut chart = ChartBuilder::on(area)
        .caption(&c.title, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x_min..x_max, y_min..y_hi)
        .map_err(|e| err(&e))?;
    let ticks = (x_hi - x_lo).round() as usize + 1;
    chart
        .configure_mesh()
        .x_labels(ticks.min(12) + 2)
        .x_label_formatter(&|x| if (x - x.round()).abs() < 1e-9 { format!("{x:.0}") } else { String::new() })
        .x_desc(c.x_label.as_str())
        .y_desc(c.y_label.as_str())
        .draw()
        .map_err(|e| err(&e))?;
    let k = c.series.len().max(1) as f64;
    for (i, s) in c.series.iter().enumerate() {
        let col = PALETTE[i % PALETTE.len()];
        let dx = 0.06 * (i as f64 - (k - 1.0) / 2.0);
        let p: Vec<(f64, f64, f64)> =
            s.points.iter().filter(finite).map(|&(x, m, sd)| (x + dx, m, sd)).collect();
        chart
            .draw_series(LineSeries::new(p.iter().map(|&(x, m, _)| (x, m)), col.stroke_width(2)))
            .map_err(|e| err(&e))?
            .label(s.label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2)));
        chart
            .draw_series(
                p.iter().filter(|p| p.2 > 0.0).map(|&(x, m, sd)| {
                    ErrorBar::new_vertical(x, (m - sd).max(0.0), m, m + sd, col.filled(), 8)
                }),
            )
            .map_err(|e| err(&e))?;
        if p.len() <= 40 {
            chart
                .draw_series(p.iter().map(|&(x, m, _)| Circle::new((x, m), 4, col.filled())))
                .map_err(|e| err(&e))?;
        }
    }
    let corner =
        legend_corner(&pts().copied().collect::<Vec<_>>(), c.series.len(), (x_min, x_max), (y_min, y_hi));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(corner)
        .draw()
        .map_err(|e| err(&e))?;
    Ok(())
}

/// The legend's corner: the one whose box (40 % of the width, 8 % of the height per line)
/// holds the fewest of the points and their bars' ends, upper right first on a tie.
fn legend_corner(
    points: &[(f64, f64, f64)],
    lines: usize,
    (x_min, x_max): (f64, f64),
    (y_min, y_max): (f64, f64),
) -> SeriesLabelPosition {
    let (w, h) = (x_max - x_min, y_max - y_min);
    let (bw, bh) = (0.4 * w, (0.08 * lines as f64 + 0.04) * h);
    let corners = [
        (SeriesLabelPosition::UpperRight, x_max - bw, y_max - bh),
        (SeriesLabelPosition::UpperLeft, x_min, y_max - bh),
        (SeriesLabelPosition::LowerRight, x_max - bw, y_min),
        (SeriesLabelPosition::LowerLeft, x_min, y_min),
    ];
    let covered = |x0: f64, y0: f64| {
        points
            .iter()
            .flat_map(|p| [(p.0, p.1), (p.0, p.1 + p.2), (p.0, (p.1 - p.2).max(0.0))])
            .filter(|&(x, y)| (x0..=x0 + bw).contains(&x) && (y0..=y0 + bh).contains(&y))
            .count()
    };
    corners
        .into_iter()
        .min_by_key(|(_, x0, y0)| covered(*x0, *y0))
        .map_or(SeriesLabelPosition::UpperRight, |c| c.0)
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_legend_goes_where_the_points_are_not() {
        use plotters::prelude::SeriesLabelPosition as P;
        let at = |pts: &[(f64, f64, f64)]| super::legend_corner(pts, 2, (0.0, 4.0), (0.0, 1.0));
        // Points high on the right (the n = 3 points of Fig. 4b): not the upper right.
        assert!(matches!(at(&[(3.5, 0.95, 0.0), (3.6, 0.9, 0.02)]), P::UpperLeft));
        // Points everywhere up: a lower corner.
        assert!(matches!(at(&[(0.2, 0.95, 0.0), (3.7, 0.95, 0.0)]), P::LowerRight));
        assert!(matches!(at(&[]), P::UpperRight));
    }

    use super::*;

    #[test]
    fn charts_are_written_and_empty_ones_refused() {
        let dir = std::env::temp_dir().join(format!("stam-chart-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("errors.png");
        let series = |label: &str, m: f64| Series {
            label: label.into(),
            points: (1..=3).map(|n| (n as f64, m / n as f64, 0.1)).collect(),
        };
        let chart = Chart {
            title: "distance error".into(),
            x_label: "demonstrations".into(),
            y_label: "m".into(),
            series: vec![series("a", 1.0), series("b", 0.5)],
        };
        draw_charts(&path, &[chart.clone(), chart]).unwrap();
        let png = std::fs::read(&path).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        let empty = Chart {
            series: vec![],
            ..Chart { title: "x".into(), x_label: String::new(), y_label: String::new(), series: vec![] }
        };
        let bad = dir.join("empty.png");
        assert!(draw_charts(&bad, &[empty]).is_err());
        assert!(!bad.exists(), "nothing half-written");
        std::fs::remove_dir_all(&dir).ok();
    }
}
