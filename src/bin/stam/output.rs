//! What the command line writes beside the library's records: the animation and its frames,
//! the timeline chart and the progress bar.

use anyhow::Result;
use std::path::{Path, PathBuf};

/// Where `--out` puts a run's files (`<out>/<world>-play`), which ticks the animation draws
/// (every k-th), and the animation, when there is an `--out`.
pub(crate) fn animation(
    out: Option<&Path>,
    world: &str,
    built: &stam::world::Built,
    dt: f64,
    ticks: usize,
) -> Result<(Option<PathBuf>, usize, Option<stam::render::Animation>)> {
    if let Some(dir) = out {
        crate::out_dir(dir)?;
    }
    let stem = out.map(|d| d.join(format!("{world}-play")));
    let every = frame_every(ticks);
    let anim = match &stem {
        Some(s) => Some(stam::render::Animation::create(
            &s.with_extension("gif"),
            built,
            (1000.0 * dt * every as f64) as u32,
        )?),
        None => None,
    };
    Ok((stem, every, anim))
}

/// Draw every k-th tick, for at most about 150 frames.
fn frame_every(ticks: usize) -> usize {
    ticks.div_ceil(150).max(1)
}

/// The progress bar of a run of `ticks` ticks, on stderr (hidden when it is no terminal).
pub(crate) fn progress(ticks: usize, json: bool) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(ticks as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} ticks, {elapsed} ({eta} left)")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    if json {
        bar.set_draw_target(indicatif::ProgressDrawTarget::stderr());
    }
    bar
}

/// `<stem>.timeline.png`: tick times and goal switches over the run, from (t, ms, switches).
pub(crate) fn timeline_chart(stem: &Path, times: &[(f64, f64, f64)]) -> Result<()> {
    let chart = |title: &str, y: &str, pts: Vec<(f64, f64, f64)>| stam::render::Chart {
        title: title.into(),
        x_label: "t (s)".into(),
        y_label: y.into(),
        series: vec![stam::render::Series { label: title.into(), points: pts }],
    };
    stam::render::draw_charts(
        &stem.with_extension("timeline.png"),
        &[
            chart("tick time", "ms", times.iter().map(|&(t, ms, _)| (t, ms, 0.0)).collect()),
            chart("goal switches", "switches so far", times.iter().map(|&(t, _, n)| (t, n, 0.0)).collect()),
        ],
    )?;
    Ok(())
}

/// The social-navigation metrics of a run in one line (HuNavSim's, `stam::live::SocialFigures`).
pub(crate) fn social_line(f: &stam::live::SocialFigures) -> String {
    let closest =
        f.minimum_distance_to_people.map_or("nobody near".to_string(), |d| format!("closest {d:.2} m"));
    format!(
        "social (HuNavSim): intimate {:.1} %, personal {:.1} %, social {:.1} % of the ticks; {closest}, on average {:.2} m; stood {:.1} s; path {:.2} m, turned {:.2} rad",
        f.intimate_space_intrusions,
        f.personal_space_intrusions,
        f.social_space_intrusions,
        f.avg_closest_person,
        f.time_not_moving,
        f.path_length,
        f.cumulative_heading_changes
    )
}
