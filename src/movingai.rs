//! MovingAI grid benchmarks (Sturtevant 2012): `.map` and `.map.scen` files, and a runner that
//! checks the planner against their optimal lengths.
//!
//! Map: `type octile`, `height H`, `width W`, `map`, then H rows of W symbols; `.`, `G` and `S`
//! are passable, everything else (`@`, `O`, `T`, `W`) is not. Row 0 is the *top* of the map;
//! stam's grid puts row 0 at the bottom, so MovingAI (x, y) is grid cell (x, H − 1 − y).
//! Scenario: `version 1`, then one problem a line: bucket, map, width, height, start x, start
//! y, goal x, goal y, optimal length (tab-separated). Lines may end in `\r\n`.

use crate::geom::Point2;
use crate::plan::{AStar, PlanRequest};
use crate::space::{AreaId, GridSpace, Occupancy, UnknownPolicy};
use rayon::prelude::*;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// An error in a MovingAI file, with its place.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}:{line}: {message}", file.display())]
pub struct MovingAiError {
    /// The file.
    pub file: PathBuf,
    /// 1-based line (0 when the file could not be read).
    pub line: usize,
    /// What was wrong and what was expected.
    pub message: String,
}

fn err(file: &Path, line: usize, message: impl Into<String>) -> MovingAiError {
    MovingAiError { file: file.to_path_buf(), line, message: message.into() }
}

fn read(path: &Path) -> Result<String, MovingAiError> {
    std::fs::read_to_string(path).map_err(|e| err(path, 0, format!("cannot read: {e}")))
}

/// Reads a `.map` file into a grid of 1 m cells with its lower-left corner at the origin.
pub fn read_map(path: &Path) -> Result<GridSpace, MovingAiError> {
    parse_map(&read(path)?, path)
}

/// Parses `.map` text; `path` only names the file in errors.
pub fn parse_map(text: &str, path: &Path) -> Result<GridSpace, MovingAiError> {
    let mut lines = text.lines().map(|l| l.trim_end_matches('\r')).enumerate();
    let mut header = |key: &str| -> Result<String, MovingAiError> {
        let (i, l) =
            lines.next().ok_or_else(|| err(path, 0, format!("file ends before the '{key}' line")))?;
        let mut it = l.split_whitespace();
        if it.next() != Some(key) {
            return Err(err(path, i + 1, format!("expected '{key} …', found '{l}'")));
        }
        Ok(it.collect::<Vec<_>>().join(" "))
    };
    let kind = header("type")?;
    if kind != "octile" {
        return Err(err(path, 1, format!("expected 'type octile', found type '{kind}'")));
    }
    let num = |s: String, line: usize, what: &str| {
        s.parse::<usize>()
            .ok()
            .filter(|&v| v > 0)
            .ok_or_else(|| err(path, line, format!("{what} must be a positive whole number, found '{s}'")))
    };
    let height = num(header("height")?, 2, "height")?;
    let width = num(header("width")?, 3, "width")?;
    header("map")?;
    // Every cell is a character of the file: a header larger than the file is refused before
    // anything is allocated.
    if width.checked_mul(height).is_none_or(|n| n > text.len()) {
        return Err(err(path, 2, format!("a {height} × {width} map needs more cells than the file holds")));
    }
    let mut cells = vec![Occupancy::Occupied; width * height];
    let mut rows = 0;
    for (i, l) in lines {
        if rows == height {
            if l.trim().is_empty() {
                continue;
            }
            return Err(err(path, i + 1, format!("more than the {height} rows the header gives")));
        }
        let n = l.chars().count();
        if n != width {
            return Err(err(
                path,
                i + 1,
                format!("row {rows} has {n} symbols, the header says width {width}"),
            ));
        }
        let j = height - 1 - rows;
        for (x, ch) in l.chars().enumerate() {
            cells[j * width + x] = match ch {
                '.' | 'G' | 'S' => Occupancy::Free,
                '@' | 'O' | 'T' | 'W' => Occupancy::Occupied,
                other => {
                    return Err(err(
                        path,
                        i + 1,
                        format!("column {}: unknown symbol '{other}' (expected one of . G S @ O T W)", x + 1),
                    ));
                }
            };
        }
        rows += 1;
    }
    if rows != height {
        return Err(err(path, 0, format!("{rows} rows, the header says height {height}")));
    }
    GridSpace::new(width, height, 1.0, Point2::default(), cells, UnknownPolicy::Lethal)
        .map_err(|e| err(path, 0, e.to_string()))
}

/// One scenario problem.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Problem {
    /// Line in the scenario file.
    pub line: usize,
    /// Bucket (⌊optimal / 4⌋).
    pub bucket: u32,
    /// Start (x, y), MovingAI coordinates (y down).
    pub start: (usize, usize),
    /// Goal (x, y).
    pub goal: (usize, usize),
    /// Optimal octile length.
    pub optimal: f64,
    /// How far a length may be from `optimal` by the precision it was printed with: half a
    /// unit of its last decimal, at least 10⁻⁴ (older benchmark files round to 2 decimals).
    pub tolerance: f64,
}

/// Half a unit of the last decimal printed in `field`, at least 10⁻⁴.
pub fn printed_tolerance(field: &str) -> f64 {
    let field = field.trim();
    let mantissa = field.split(['e', 'E']).next().unwrap_or(field);
    let exponent: i32 = field.split(['e', 'E']).nth(1).and_then(|e| e.parse().ok()).unwrap_or(0);
    let decimals = mantissa.split_once('.').map_or(0, |(_, d)| d.len()) as i32;
    (0.5 * 10f64.powi(exponent - decimals)).max(1e-4)
}

/// Reads a `.map.scen` file, checking every problem against the map's size.
pub fn read_scenarios(path: &Path, map: &GridSpace) -> Result<Vec<Problem>, MovingAiError> {
    parse_scenarios(&read(path)?, path, map)
}

/// Parses `.map.scen` text; `path` only names the file in errors.
pub fn parse_scenarios(text: &str, path: &Path, map: &GridSpace) -> Result<Vec<Problem>, MovingAiError> {
    let mut out = Vec::new();
    for (i, l) in text.lines().map(|l| l.trim_end_matches('\r')).enumerate() {
        let line = i + 1;
        if i == 0 {
            if !l.starts_with("version") {
                return Err(err(path, 1, format!("expected 'version 1', found '{l}'")));
            }
            continue;
        }
        if l.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> =
            if l.contains('\t') { l.split('\t').collect() } else { l.split_whitespace().collect() };
        if f.len() != 9 {
            return Err(err(
                path,
                line,
                format!("expected 9 fields (bucket map width height sx sy gx gy length), found {}", f.len()),
            ));
        }
        let int = |k: usize, what: &str| {
            f[k].trim().parse::<usize>().map_err(|_| {
                err(path, line, format!("field {} ({what}) must be a whole number, found '{}'", k + 1, f[k]))
            })
        };
        let (w, h) = (int(2, "width")?, int(3, "height")?);
        if (w, h) != (map.width(), map.height()) {
            return Err(err(
                path,
                line,
                format!("problem is for a {w}×{h} map, the map is {}×{}", map.width(), map.height()),
            ));
        }
        let start = (int(4, "start x")?, int(5, "start y")?);
        let goal = (int(6, "goal x")?, int(7, "goal y")?);
        for (what, (x, y)) in [("start", start), ("goal", goal)] {
            if x >= w || y >= h {
                return Err(err(path, line, format!("{what} ({x}, {y}) is off the {w}×{h} map")));
            }
        }
        let optimal: f64 =
            f[8].trim().parse().ok().filter(|v: &f64| v.is_finite() && *v >= 0.0).ok_or_else(|| {
                err(path, line, format!("field 9 (optimal length) must be a number ≥ 0, found '{}'", f[8]))
            })?;
        let bucket = int(0, "bucket")? as u32;
        out.push(Problem { line, bucket, start, goal, optimal, tolerance: printed_tolerance(f[8]) });
    }
    Ok(out)
}

/// The grid cell of MovingAI coordinates.
pub fn cell(map: &GridSpace, (x, y): (usize, usize)) -> AreaId {
    map.id(x, map.height() - 1 - y)
}

/// One solved problem.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Solved {
    /// The problem's line.
    pub line: usize,
    /// Length found (NaN when no path was found).
    pub length: f64,
    /// The stored optimum.
    pub optimal: f64,
    /// The largest accepted |length − optimal| for this problem.
    pub tolerance: f64,
    /// Areas expanded.
    pub expanded: usize,
    /// Search time, microseconds (the fastest of the repeats, see [`run_repeated`]).
    pub micros: f64,
}

/// What `stam movingai` reports.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    /// Problems run.
    pub problems: usize,
    /// Problems whose length is within their tolerance of the optimum.
    pub matched: usize,
    /// The tolerance given for every problem; `None`: each problem's printed precision
    /// ([`Problem::tolerance`]).
    pub tolerance: Option<f64>,
    /// Largest |length − optimal|.
    pub max_abs_error: f64,
    /// Wall time of the whole run, ms (every repeat, on every thread).
    pub total_ms: f64,
    /// Times each problem was solved; its time is the fastest of them.
    pub repeats: usize,
    /// Median search time per problem, µs.
    pub median_us: f64,
    /// Sum of the problems' search times, ms: the single-thread (CPU) time of one pass, above
    /// `total_ms` when the problems ran on several threads. Named `search_cpu_ms` in JSON.
    #[serde(rename = "search_cpu_ms")]
    pub search_ms: f64,
    /// Total areas expanded.
    pub expanded: u64,
    /// The first problems that did not match (at most 10).
    pub mismatches: Vec<Solved>,
}

/// Solves every problem with the shortest-path A* and compares with the stored optima, each
/// within `tolerance` when given, else within the precision its optimum was printed with.
pub fn run(map: &GridSpace, problems: &[Problem], tolerance: Option<f64>) -> Report {
    run_repeated(map, problems, tolerance, 1)
}

/// As [`run`], solving each problem `repeats` times in a row (at least once) and keeping the
/// fastest time: on a shared machine the minimum is the least disturbed figure, the one to
/// compare against a baseline timed the same way.
pub fn run_repeated(map: &GridSpace, problems: &[Problem], tolerance: Option<f64>, repeats: usize) -> Report {
    let repeats = repeats.max(1);
    let t0 = Instant::now();
    let solved: Vec<Solved> = problems
        .par_iter()
        .map_init(AStar::new, |astar, p| {
            let req = PlanRequest::shortest(cell(map, p.start), cell(map, p.goal));
            let mut micros = f64::INFINITY;
            let mut found = None;
            for _ in 0..repeats {
                let t = Instant::now();
                found = astar.plan(map, &req).ok().flatten();
                micros = micros.min(t.elapsed().as_secs_f64() * 1e6);
            }
            Solved {
                line: p.line,
                length: found.as_ref().map_or(f64::NAN, |f| f.length),
                optimal: p.optimal,
                tolerance: tolerance.unwrap_or(p.tolerance),
                expanded: found.as_ref().map_or(0, |f| f.expanded),
                micros,
            }
        })
        .collect();
    let total_ms = t0.elapsed().as_secs_f64() * 1e3;
    let err = |s: &Solved| (s.length - s.optimal).abs();
    let ok = |s: &Solved| err(s) <= s.tolerance;
    let mut times: Vec<f64> = solved.iter().map(|s| s.micros).collect();
    times.sort_by(f64::total_cmp);
    Report {
        problems: solved.len(),
        matched: solved.iter().filter(|s| ok(s)).count(),
        tolerance,
        max_abs_error: solved
            .iter()
            .map(|s| if s.length.is_nan() { f64::INFINITY } else { err(s) })
            .fold(0.0, f64::max),
        total_ms,
        repeats,
        median_us: times.get(times.len() / 2).copied().unwrap_or(0.0),
        search_ms: times.iter().sum::<f64>() / 1e3,
        expanded: solved.iter().map(|s| s.expanded as u64).sum(),
        mismatches: solved.into_iter().filter(|s| !ok(s)).take(10).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::space::Space;

    const MAP: &str = "type octile\r\nheight 3\r\nwidth 4\r\nmap\r\n....\r\n.@@.\r\n....\r\n";

    #[test]
    fn tolerance_follows_the_printed_precision() {
        assert_eq!(printed_tolerance("12.34"), 0.005);
        assert_eq!(printed_tolerance("7"), 0.5);
        assert_eq!(printed_tolerance("1.41421356"), 1e-4, "at least 1e-4");
        assert!((printed_tolerance("1.5e1") - 0.5).abs() < 1e-12);
        // An old file: `version 1.0`, spaces, lengths to 2 decimals (the true one is 1 + √2).
        let open = "type octile\nheight 3\nwidth 4\nmap\n....\n....\n....\n";
        let g = parse_map(open, Path::new("t.map")).unwrap();
        let scen = "version 1.0\n0 t.map 4 3 0 0 2 1 2.41\n";
        let p = parse_scenarios(scen, Path::new("t.scen"), &g).unwrap();
        assert_eq!(p[0].tolerance, 0.005);
        let r = run(&g, &p, None);
        assert_eq!((r.problems, r.matched), (1, 1), "{r:?}");
        assert_eq!(run(&g, &p, Some(1e-4)).matched, 0, "--tolerance overrides");
    }

    #[test]
    fn parses_crlf_and_flips_rows() {
        let g = parse_map(MAP, Path::new("t.map")).unwrap();
        assert_eq!((g.width(), g.height()), (4, 3));
        assert!(!g.passable(cell(&g, (1, 1))));
        assert!(g.passable(cell(&g, (0, 0))));
        // MovingAI (0, 0) is the top-left: grid row 2.
        assert_eq!(g.cell(cell(&g, (0, 0))), (0, 2));
        let scen = "version 1\n0\tt.map\t4\t3\t0\t1\t3\t1\t5\n";
        let p = parse_scenarios(scen, Path::new("t.scen"), &g).unwrap();
        let r = run(&g, &p, Some(1e-4));
        assert_eq!((r.problems, r.matched), (1, 1), "{r:?}");
        assert_eq!(r.repeats, 1);
    }

    #[test]
    fn repeats_keep_the_answers_and_the_fastest_time() {
        let g = parse_map(MAP, Path::new("t.map")).unwrap();
        let scen = "version 1\n0\tt.map\t4\t3\t0\t1\t3\t1\t5\n0\tt.map\t4\t3\t0\t0\t3\t2\t5\n";
        let p = parse_scenarios(scen, Path::new("t.scen"), &g).unwrap();
        let once = run(&g, &p, Some(1e-4));
        let thrice = run_repeated(&g, &p, Some(1e-4), 3);
        assert_eq!((thrice.problems, thrice.matched, thrice.repeats), (2, 2, 3), "{thrice:?}");
        assert_eq!((thrice.expanded, thrice.max_abs_error), (once.expanded, once.max_abs_error));
        // The sum of two problems' times lies between the larger of them and twice it.
        assert!(thrice.search_ms * 1e3 >= thrice.median_us && thrice.median_us > 0.0, "{thrice:?}");
        assert!(thrice.search_ms * 1e3 <= 2.0 * thrice.median_us, "{thrice:?}");
        assert_eq!(run_repeated(&g, &p, Some(1e-4), 0).repeats, 1, "at least once");
    }

    #[test]
    fn errors_name_the_line() {
        let e = parse_map("type octile\nheight 2\nwidth 3\nmap\n...\n.x.\n", Path::new("m.map")).unwrap_err();
        assert_eq!(e.line, 6);
        assert!(e.to_string().starts_with("m.map:6: column 2: unknown symbol 'x'"), "{e}");
        let e = parse_map("type octile\nheight 2\nwidth 3\nmap\n...\n", Path::new("m.map")).unwrap_err();
        assert!(e.message.contains("1 rows"), "{e}");
        let e = parse_map("type tile\n", Path::new("m.map")).unwrap_err();
        assert_eq!(e.line, 1);
        let g = parse_map(MAP, Path::new("t.map")).unwrap();
        let e =
            parse_scenarios("version 1\n0\tt.map\t4\t3\t0\t9\t3\t1\t3\n", Path::new("s"), &g).unwrap_err();
        assert_eq!(e.line, 2);
        assert!(e.message.contains("off the 4×3 map"), "{e}");
        let e = parse_scenarios("version 1\n0\tt.map\t4\t3\t0\t1\n", Path::new("s"), &g).unwrap_err();
        assert!(e.message.contains("expected 9 fields"), "{e}");
        assert!(g.len() == 12);
    }
}
