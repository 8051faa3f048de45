//! Numeric CSV tables (a header row, then one sample a line, comma-separated, no quoting), as
//! `stam simulate` writes demonstrations and `stam learn fit` reads them. Errors name the file,
//! the line and the column.

use super::LearnError;
use std::path::Path;

/// A numeric table.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Column names, from the header.
    pub columns: Vec<String>,
    /// Values, row-major.
    pub values: Vec<f64>,
}

impl Table {
    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.values.len() / self.columns.len().max(1)
    }
    /// The table restricted to the named columns, in that order. `file` names the source in
    /// errors.
    pub fn select(&self, names: &[String], file: &str) -> Result<Table, LearnError> {
        let idx: Vec<usize> = names
            .iter()
            .map(|n| {
                self.columns.iter().position(|c| c == n).ok_or_else(|| LearnError::Csv {
                    file: file.into(),
                    line: 1,
                    column: 1,
                    message: format!("no column '{n}' in the header (it has: {})", self.columns.join(", ")),
                })
            })
            .collect::<Result<_, _>>()?;
        let w = self.columns.len();
        let values = (0..self.rows())
            .flat_map(|r| idx.iter().map(move |&c| (r, c)))
            .map(|(r, c)| self.values[r * w + c])
            .collect();
        Ok(Table { columns: names.to_vec(), values })
    }
}

/// Reads a CSV file.
pub fn read_csv(path: &Path) -> Result<Table, LearnError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| LearnError::Io { file: file.clone(), message: format!("cannot read: {e}") })?;
    read_csv_str(&text, &file)
}

/// Parses CSV text; `file` names it in errors.
pub fn read_csv_str(text: &str, file: &str) -> Result<Table, LearnError> {
    let err = |line: usize, column: usize, message: String| LearnError::Csv {
        file: file.into(),
        line,
        column,
        message,
    };
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
    let (_, header) =
        lines.next().ok_or_else(|| err(1, 1, "the file is empty; expected a header row".into()))?;
    let columns: Vec<String> = header.split(',').map(|c| c.trim().to_string()).collect();
    for (j, c) in columns.iter().enumerate() {
        if c.is_empty() || c.parse::<f64>().is_ok() {
            return Err(err(1, j + 1, format!("expected a column name in the header, found '{c}'")));
        }
    }
    let mut values = Vec::new();
    for (i, l) in lines {
        let fields: Vec<&str> = l.trim_end_matches('\r').split(',').collect();
        if fields.len() != columns.len() {
            return Err(err(
                i + 1,
                fields.len().min(columns.len()) + 1,
                format!("expected {} fields, found {}", columns.len(), fields.len()),
            ));
        }
        for (j, f) in fields.iter().enumerate() {
            let v: f64 = f.trim().parse().map_err(|_| {
                err(i + 1, j + 1, format!("expected a number for '{}', found '{}'", columns[j], f.trim()))
            })?;
            if !v.is_finite() {
                return Err(err(i + 1, j + 1, format!("'{}' is {v}: values must be finite", columns[j])));
            }
            values.push(v);
        }
    }
    if values.is_empty() {
        return Err(err(2, 1, "no data rows after the header".into()));
    }
    Ok(Table { columns, values })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_names_bad_places() {
        let t = read_csv_str("a,b\n1,2\n3,4.5\n", "d.csv").unwrap();
        assert_eq!((t.rows(), t.values[3]), (2, 4.5));
        assert_eq!(t.select(&["b".into()], "d.csv").unwrap().values, vec![2.0, 4.5]);
        let e = read_csv_str("a,b\n1,2\n3,x\n", "d.csv").unwrap_err();
        assert_eq!(e.to_string(), "d.csv:3:2: expected a number for 'b', found 'x'");
        let e = read_csv_str("a,b\n1,2,3\n", "d.csv").unwrap_err();
        assert!(e.to_string().starts_with("d.csv:2:"), "{e}");
        assert!(read_csv_str("a,b\n1,nan\n", "d.csv").is_err());
        assert!(read_csv_str("1,2\n", "d.csv").is_err());
        assert!(t.select(&["c".into()], "d.csv").unwrap_err().to_string().contains("no column 'c'"));
    }
}
