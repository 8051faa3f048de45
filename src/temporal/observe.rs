//! Observation files.
//!
//! - `t state` or `t,state`, one observation per line (the L-CAS door files): one area;
//! - `t,area,state` (or whitespace-separated): many areas in one file;
//! - a column of numbers (the door benchmark's `test_times_k.txt` and `test_data_k.txt`);
//! - a location per sample (CASAS and STRANDS `location.min`) with a names file.
//!
//! Times are seconds; states are in [0, 1] (a fraction of time occupied is fine). Within an
//! area the times must increase. Blank lines and lines starting with `#` are skipped. Every
//! error names the file, the line and the column of the offending field.

use crate::formats::FormatError;
use std::collections::BTreeMap;
use std::path::Path;

/// The area name of observations read from a file without an area column.
pub const SINGLE_AREA: &str = "state";

fn read(path: &Path) -> Result<String, FormatError> {
    std::fs::read_to_string(path)
        .map_err(|e| FormatError::new(path.display().to_string(), format!("cannot read: {e}")))
}

/// The fields of a line, with their 1-based columns: split at commas when the line has one
/// (an empty field stays, and is then refused), else at whitespace.
fn fields(line: &str) -> Vec<(usize, &str)> {
    if line.contains(',') {
        let mut col = 1;
        return line
            .split(',')
            .map(|f| {
                let lead = f.len() - f.trim_start().len();
                let out = (col + lead, f.trim());
                col += f.chars().count() + 1;
                out
            })
            .collect();
    }
    let mut out = Vec::new();
    let mut start = None;
    for (i, c) in line.char_indices().chain(std::iter::once((line.len(), ','))) {
        let sep = c == ',' || c.is_whitespace();
        match (sep, start) {
            (true, Some(s)) => {
                out.push((s + 1, &line[s..i]));
                start = None;
            }
            (false, None) => start = Some(i),
            _ => {}
        }
    }
    out
}

fn skip(line: &str) -> bool {
    let l = line.trim();
    l.is_empty() || l.starts_with('#')
}

fn number(file: &str, line: usize, (column, text): (usize, &str), what: &str) -> Result<f64, FormatError> {
    let err = |message: String| FormatError { file: file.into(), line, column, message };
    let v: f64 = text.parse().map_err(|_| err(format!("expected {what} (a number), got '{text}'")))?;
    if !v.is_finite() {
        return Err(err(format!("{what} must be finite, got '{text}'")));
    }
    Ok(v)
}

fn state(file: &str, line: usize, field: (usize, &str)) -> Result<f64, FormatError> {
    let s = number(file, line, field, "a state")?;
    if !(0.0..=1.0).contains(&s) {
        return Err(FormatError {
            file: file.into(),
            line,
            column: field.0,
            message: format!("a state must be in [0, 1], got {s}"),
        });
    }
    Ok(s)
}

/// Reads an observation file; see [`parse_observations`].
pub fn read_observations(path: &Path) -> Result<BTreeMap<String, Vec<(f64, f64)>>, FormatError> {
    parse_observations(&read(path)?, &path.display().to_string())
}

/// Parses `t state` / `t,state` lines (area [`SINGLE_AREA`]) or `t,area,state` lines, all lines
/// of one kind. `file` names the text in errors.
pub fn parse_observations(text: &str, file: &str) -> Result<BTreeMap<String, Vec<(f64, f64)>>, FormatError> {
    let mut out: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
    let mut width = None;
    for (i, line) in text.lines().enumerate() {
        let n = i + 1;
        if skip(line) {
            continue;
        }
        let f = fields(line);
        let err = |column, message: String| FormatError { file: file.into(), line: n, column, message };
        if f.len() != 2 && f.len() != 3 {
            return Err(err(1, format!("expected `t state` or `t,area,state`, got {} fields", f.len())));
        }
        match width {
            None => width = Some(f.len()),
            Some(w) if w != f.len() => {
                return Err(err(1, format!("expected {w} fields like the lines before, got {}", f.len())));
            }
            _ => {}
        }
        if let Some(&(column, _)) = f.iter().find(|(_, text)| text.is_empty()) {
            return Err(err(column, "an empty field (expected `t state` or `t,area,state`)".into()));
        }
        let t = number(file, n, f[0], "a time in seconds")?;
        let (area, s) = if f.len() == 2 { (SINGLE_AREA, f[1]) } else { (f[1].1, f[2]) };
        if f.len() == 3 && area.parse::<f64>().is_ok() {
            return Err(err(
                f[1].0,
                format!(
                    "an area is named, not a number: got '{area}' (a `t state` line with one field too many?)"
                ),
            ));
        }
        let s = state(file, n, s)?;
        let series = out.entry(area.to_string()).or_default();
        if let Some(&(last, _)) = series.last()
            && t <= last
        {
            return Err(err(f[0].0, format!("times must increase (within an area), got {t} after {last}")));
        }
        series.push((t, s));
    }
    if out.is_empty() {
        return Err(FormatError::new(file, "no observation in the file"));
    }
    Ok(out)
}

/// Reads a file of one number per line (times or states); `what` names them in errors.
/// States (`what` = "state") must be in [0, 1]; times must increase.
pub fn read_column(path: &Path, what: &str) -> Result<Vec<f64>, FormatError> {
    let file = path.display().to_string();
    let text = read(path)?;
    let mut out: Vec<f64> = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if skip(line) {
            continue;
        }
        let f = fields(line);
        let err = |column, message: String| FormatError { file: file.clone(), line: i + 1, column, message };
        if f.len() != 1 {
            return Err(err(1, format!("expected one {what} per line, got {} fields", f.len())));
        }
        let v = if what == "state" { state(&file, i + 1, f[0])? } else { number(&file, i + 1, f[0], what)? };
        if what == "time"
            && let Some(&last) = out.last()
            && v <= last
        {
            return Err(err(f[0].0, format!("times must increase, got {v} after {last}")));
        }
        out.push(v);
    }
    if out.is_empty() {
        return Err(FormatError::new(file, format!("no {what} in the file")));
    }
    Ok(out)
}

/// Per-area presence from a location-per-sample file (one integer per line, value v naming the
/// area on line v of `names`, as in the CASAS Aruba and STRANDS Witham sets): for every name,
/// state 1 at the samples where the location is that area, else 0. Sample i is at time
/// `i · seconds_per_sample` (the files record no start time). Names never visited still get a
/// series (all zeros), so that their model says so.
pub fn read_locations(
    locations: &Path,
    names: &Path,
    seconds_per_sample: f64,
) -> Result<BTreeMap<String, Vec<(f64, f64)>>, FormatError> {
    let nfile = names.display().to_string();
    if !(seconds_per_sample.is_finite() && seconds_per_sample > 0.0) {
        return Err(FormatError::new(
            &nfile,
            format!("the sample period must be a positive number of seconds, got {seconds_per_sample}"),
        ));
    }
    let names: Vec<String> =
        read(names)?.lines().map(|l| l.trim().to_string()).filter(|l| !l.is_empty()).collect();
    if names.is_empty() {
        return Err(FormatError::new(&nfile, "no area name in the file"));
    }
    let lfile = locations.display().to_string();
    let text = read(locations)?;
    let mut at = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if skip(line) {
            continue;
        }
        let f = fields(line);
        let err = |column, message: String| FormatError { file: lfile.clone(), line: i + 1, column, message };
        if f.len() != 1 {
            return Err(err(1, format!("expected one location per line, got {} fields", f.len())));
        }
        let v: usize = f[0].1.parse().ok().filter(|v| (1..=names.len()).contains(v)).ok_or_else(|| {
            err(f[0].0, format!("expected a location in 1..={}, got '{}'", names.len(), f[0].1))
        })?;
        at.push(v - 1);
    }
    if at.is_empty() {
        return Err(FormatError::new(&lfile, "no location in the file"));
    }
    Ok(names
        .iter()
        .enumerate()
        .map(|(k, name)| {
            let series = at
                .iter()
                .enumerate()
                .map(|(i, &v)| (i as f64 * seconds_per_sample, f64::from(u8::from(v == k))));
            (name.clone(), series.collect())
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_both_layouts() {
        let one = parse_observations("# door\n0 0\n60,1\n120 0.5\n", "d.txt").unwrap();
        assert_eq!(one[SINGLE_AREA], vec![(0.0, 0.0), (60.0, 1.0), (120.0, 0.5)]);
        let many = parse_observations("0,kitchen,1\n0,hall,0\n60,kitchen,0\n", "m.txt").unwrap();
        assert_eq!(many["kitchen"], vec![(0.0, 1.0), (60.0, 0.0)]);
        assert_eq!(many["hall"], vec![(0.0, 0.0)]);
    }

    #[test]
    fn bad_lines_name_the_place() {
        let e = |text: &str| parse_observations(text, "o.txt").unwrap_err();
        let err = e("0 0\n60 x\n");
        assert_eq!((err.line, err.column), (2, 4), "{err}");
        assert!(err.to_string().starts_with("o.txt:2:4:"), "{err}");
        let err = e("0 0\n60 1.5\n");
        assert!(err.message.contains("[0, 1]"), "{err}");
        let err = e("0 0\n0 1\n");
        assert!(err.message.contains("increase"), "{err}");
        let err = e("0 0\n60,a,1\n");
        assert!(err.message.contains("fields"), "{err}");
        let err = e("\n# nothing\n");
        assert!(err.message.contains("no observation"), "{err}");
        let err = e("nan 0\n");
        assert!(err.message.contains("number") || err.message.contains("finite"), "{err}");
        // `t 0 1` is not an area named "0"; `t,,state` is not area "state".
        let err = e("0 0 1\n");
        assert_eq!((err.line, err.column), (1, 3), "{err}");
        assert!(err.message.contains("not a number"), "{err}");
        let err = e("60,,1\n");
        assert_eq!((err.line, err.column), (1, 4), "{err}");
        assert!(err.message.contains("empty field"), "{err}");
        assert_eq!(parse_observations("0, door ,1\n60,door,0\n", "o.txt").unwrap()["door"].len(), 2);
    }

    #[test]
    fn locations_become_presence_series() {
        let dir = std::env::temp_dir().join(format!("stam-loc-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("l.min"), "1\n2\n2\n").unwrap();
        std::fs::write(dir.join("l.names"), "Bedroom\nKitchen\nOutside\n").unwrap();
        let m = read_locations(&dir.join("l.min"), &dir.join("l.names"), 60.0).unwrap();
        assert_eq!(m["Kitchen"], vec![(0.0, 0.0), (60.0, 1.0), (120.0, 1.0)]);
        assert_eq!(m["Outside"].iter().map(|o| o.1).sum::<f64>(), 0.0);
        std::fs::write(dir.join("bad.min"), "1\n4\n").unwrap();
        let e = read_locations(&dir.join("bad.min"), &dir.join("l.names"), 60.0).unwrap_err();
        assert_eq!(e.line, 2, "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
