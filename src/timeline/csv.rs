//! Tracks from a CSV of tracked people: one observation per row, `t,id,x,y[,heading]`, the
//! layout people trackers log and public pedestrian data sets take once converted. A first row
//! whose first field is not a number is a header. Rows may come in any order of ids; each id's
//! times must increase strictly.

use super::{Keyframe, Track};
use crate::formats::FormatError;
use std::collections::BTreeMap;
use std::path::Path;

/// Reads the file: a track per id, in order of first appearance. Errors name the file and the
/// line (and the column of the offending field).
pub fn read_tracks_csv(path: &Path) -> Result<Vec<(String, Track)>, FormatError> {
    let file = path.display().to_string();
    let text = crate::formats::read_text(path, "a CSV of tracks")?;
    parse(&text, &file)
}

/// [`read_tracks_csv`] from text; `file` names it in errors.
pub fn parse(text: &str, file: &str) -> Result<Vec<(String, Track)>, FormatError> {
    let at = |line: usize, column: usize, message: String| FormatError {
        file: file.to_string(),
        line,
        column,
        message,
    };
    let mut order: Vec<String> = Vec::new();
    let mut keys: BTreeMap<String, (Vec<Keyframe>, Vec<usize>)> = BTreeMap::new();
    // A UTF-8 byte order mark is not part of the first field.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut first = true;
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        let row = raw.trim();
        if row.is_empty() || row.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = row.split(',').map(str::trim).collect();
        // Only the first row may be the header, and only the header `t,id,x,y[,heading]`.
        let header = ["t", "id", "x", "y", "heading"];
        let is_header = fields.len() >= 4
            && fields.len() <= 5
            && fields.iter().zip(header).all(|(f, h)| f.eq_ignore_ascii_case(h));
        if std::mem::replace(&mut first, false) && is_header {
            continue;
        }
        if !(4..=5).contains(&fields.len()) {
            return Err(at(line, 1, format!("expected t,id,x,y[,heading], got {} fields", fields.len())));
        }
        let column = |i: usize| fields[..i].iter().map(|f| f.len() + 1).sum::<usize>() + 1;
        let number = |i: usize, what: &str| -> Result<f64, FormatError> {
            fields[i].parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| {
                at(line, column(i), format!("{what} must be a finite number, got '{}'", fields[i]))
            })
        };
        let t = number(0, "t")?;
        if t.abs() > super::MAX_TIME {
            return Err(at(line, 1, format!("t must be within ±1e12 s, got {t}")));
        }
        let id = fields[1];
        if id.is_empty() {
            return Err(at(line, column(1), "the id is empty".into()));
        }
        let (x, y) = (number(2, "x")?, number(3, "y")?);
        for (i, v) in [(2, x), (3, y)] {
            if v.abs() > super::MAX_COORDINATE {
                return Err(at(line, column(i), format!("a position must be within ±1e7 m, got {v}")));
            }
        }
        let heading =
            if fields.len() == 5 && !fields[4].is_empty() { Some(number(4, "heading")?) } else { None };
        let entry = keys.entry(id.to_string()).or_insert_with(|| {
            order.push(id.to_string());
            (Vec::new(), Vec::new())
        });
        if let Some(last) = entry.0.last()
            && t <= last.t
        {
            return Err(at(
                line,
                column(0),
                format!("'{id}' at t = {t} does not come after its previous observation (t = {})", last.t),
            ));
        }
        entry.0.push(Keyframe { t, x, y, heading });
        entry.1.push(line);
    }
    if order.is_empty() {
        return Err(at(0, 0, "no observation (expected rows t,id,x,y[,heading])".into()));
    }
    order
        .into_iter()
        .map(|id| {
            let (k, _) = keys.remove(&id).unwrap_or_default();
            let track = Track::new(&id, k, false).map_err(|e| at(0, 0, e.to_string()))?;
            Ok((id, track))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_become_tracks() {
        let t = parse("t,id,x,y,heading\n0,a,0,0\n0,b,5,5,1.0\n1,a,1,0\n2,b,6,5,\n", "p.csv").unwrap();
        assert_eq!(t.len(), 2);
        assert_eq!(t[0].0, "a");
        assert_eq!(t[1].1.keyframes()[0].heading, Some(1.0));
        assert_eq!(t[1].1.keyframes()[1].heading, None);
    }

    #[test]
    fn errors_name_the_line_and_column() {
        let e = parse("0,a,0,0\n1,a,x,0\n", "p.csv").unwrap_err();
        assert_eq!((e.line, e.column), (2, 5));
        assert!(e.to_string().contains("p.csv:2:5"), "{e}");
        let e = parse("0,a,0,0\n0,a,1,0\n", "p.csv").unwrap_err();
        assert_eq!(e.line, 2);
        assert!(e.message.contains("does not come after"), "{e}");
        assert!(parse("0,a,0\n", "p.csv").is_err());
        assert!(parse("0,a,nan,0\n", "p.csv").is_err());
        assert!(parse("t,id,x,y\n", "p.csv").is_err(), "no rows");
        // A byte order mark keeps the first row; only the header is skipped, and only first.
        assert_eq!(parse("\u{feff}0,a,0,0\n1,a,1,0\n", "p.csv").unwrap()[0].1.keyframes().len(), 2);
        let e = parse("5x,bob,1,2\n6,bob,1,2\n", "p.csv").unwrap_err();
        assert_eq!((e.line, e.column), (1, 1), "{e}");
        let e = parse("t,id,x,y\ngarbage,,,\n0,a,0,0\n", "p.csv").unwrap_err();
        assert_eq!(e.line, 2, "{e}");
        let e = parse("5,bob,1e308,6\n", "p.csv").unwrap_err();
        assert!(e.to_string().starts_with("p.csv:1:"), "{e}");
        let e = parse("1e308,bob,1,6\n", "p.csv").unwrap_err();
        assert!(e.message.contains("±1e12"), "{e}");
    }
}
