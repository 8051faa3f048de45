//! The layers of ARCHITECTURE.md, held: every import of the library runs down its table (or
//! within a layer), no units import each other round a circle, and every unit has its layer.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The unit of a file under `src/`: its top-level module, or `formats::<file>` for a file of
/// `formats/` other than its root (`mod.rs`, `yaml.rs`).
fn unit_of(rel: &Path) -> Option<String> {
    let parts: Vec<String> = rel.iter().map(|p| p.to_string_lossy().into_owned()).collect();
    let top = parts.first()?.trim_end_matches(".rs").to_string();
    if top == "lib" || top == "bin" {
        return None;
    }
    if top == "formats" && parts.len() > 1 {
        let file = parts[1].trim_end_matches(".rs");
        return Some(if file == "mod" || file == "yaml" {
            "formats".into()
        } else {
            format!("formats::{file}")
        });
    }
    Some(top)
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The code of a file that the table holds: before its first `#[cfg(test)]`, without `//`
/// comments; nothing for a `tests.rs` file.
fn code(path: &Path) -> String {
    if path.file_name().is_some_and(|n| n == "tests.rs") {
        return String::new();
    }
    let text = std::fs::read_to_string(path).expect("a source file");
    let text = text.split("#[cfg(test)]").next().unwrap_or_default();
    text.lines().map(|l| l.split("//").next().unwrap_or_default()).collect::<Vec<_>>().join("\n")
}

/// The identifiers after each `prefix` in `code` (`crate::a::b` gives `a` and `b`).
fn paths_after(code: &str, prefix: &str) -> Vec<(String, String)> {
    let ident =
        |s: &str| s.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect::<String>();
    code.match_indices(prefix)
        .filter(|(i, _)| !code[..*i].ends_with(|c: char| c.is_ascii_alphanumeric() || c == '_'))
        .map(|(i, _)| {
            let rest = &code[i + prefix.len()..];
            let first = ident(rest);
            let second = rest[first.len()..].strip_prefix("::").map(ident).unwrap_or_default();
            (first, second)
        })
        .collect()
}

/// The layer table: unit → layer.
fn table(root: &Path) -> BTreeMap<String, usize> {
    let text = std::fs::read_to_string(root.join("ARCHITECTURE.md")).expect("ARCHITECTURE.md");
    let mut layers = BTreeMap::new();
    for line in text.lines() {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        let Some(layer) = cells.get(1).and_then(|c| c.parse::<usize>().ok()) else { continue };
        let units = cells.get(cells.len().saturating_sub(2)).copied().unwrap_or_default();
        for u in units.split('`').skip(1).step_by(2) {
            assert!(layers.insert(u.to_string(), layer).is_none(), "{u} is in the table twice");
        }
    }
    layers
}

/// Every import between units of the library: unit → the units it uses.
fn imports(root: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let src = root.join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let units: BTreeSet<String> =
        files.iter().filter_map(|f| unit_of(f.strip_prefix(&src).expect("under src"))).collect();
    let mut edges: BTreeMap<String, BTreeSet<String>> =
        units.iter().map(|u| (u.clone(), BTreeSet::new())).collect();
    for f in &files {
        let Some(unit) = unit_of(f.strip_prefix(&src).expect("under src")) else { continue };
        // The crate's error type names every unit's error: the one exception of the table.
        if unit == "error" {
            continue;
        }
        let code = code(f);
        let mut used = Vec::new();
        for (a, b) in paths_after(&code, "crate::") {
            let sub = format!("{a}::{b}");
            if a == "formats" && units.contains(&sub) {
                used.push(sub);
            } else if units.contains(&a) {
                used.push(a);
            }
        }
        // A file of formats/ names its siblings and its root as `super::`.
        if unit.starts_with("formats::") {
            for (a, _) in paths_after(&code, "super::") {
                let sub = format!("formats::{a}");
                used.push(if units.contains(&sub) { sub } else { "formats".into() });
            }
        }
        let e = edges.entry(unit.clone()).or_default();
        e.extend(used.into_iter().filter(|u| *u != unit && u != "error"));
    }
    edges
}

#[test]
fn every_import_runs_down_the_layers_of_architecture_md() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let layers = table(&root);
    let edges = imports(&root);
    let mut wrong = Vec::new();
    for (unit, used) in &edges {
        let Some(&l) = layers.get(unit) else {
            wrong.push(format!("{unit} has no layer in ARCHITECTURE.md"));
            continue;
        };
        for u in used {
            match layers.get(u) {
                Some(&m) if m <= l => {}
                Some(&m) => wrong.push(format!("{unit} (layer {l}) imports {u} (layer {m})")),
                None => wrong.push(format!("{u} has no layer in ARCHITECTURE.md")),
            }
        }
    }
    for u in layers.keys().filter(|u| !edges.contains_key(*u)) {
        wrong.push(format!("ARCHITECTURE.md places {u}, which is no unit of src/"));
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    // The table must see imports at all: the loop uses the STAM, the node the loop.
    assert!(edges["live"].contains("pipeline") && edges["team"].contains("live"), "{edges:?}");
}

#[test]
fn no_two_units_import_each_other_round_a_circle() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let edges = imports(&root);
    // Depth-first search; a unit met again on the current path closes a circle.
    fn visit(
        u: &str,
        edges: &BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(k) = path.iter().position(|p| p == u) {
            let mut circle = path[k..].to_vec();
            circle.push(u.to_string());
            return Some(circle);
        }
        if done.contains(u) {
            return None;
        }
        path.push(u.to_string());
        for v in edges.get(u).into_iter().flatten() {
            if let Some(c) = visit(v, edges, path, done) {
                return Some(c);
            }
        }
        path.pop();
        done.insert(u.to_string());
        None
    }
    let mut done = BTreeSet::new();
    for u in edges.keys() {
        if let Some(c) = visit(u, &edges, &mut Vec::new(), &mut done) {
            panic!("an import circle: {}", c.join(" → "));
        }
    }
}

/// The command line's modules import each other one way: no circle among `src/bin/stam`.
#[test]
fn the_command_lines_modules_import_no_circle() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src/bin/stam");
    let mut files = Vec::new();
    rust_files(&dir, &mut files);
    let name = |p: &Path| p.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let names: BTreeSet<String> = files.iter().map(|f| name(f)).filter(|n| n != "main").collect();
    let edges: BTreeMap<String, BTreeSet<String>> = files
        .iter()
        .filter(|f| name(f) != "main")
        .map(|f| {
            let code = code(f);
            let used = paths_after(&code, "crate::")
                .into_iter()
                .map(|(a, _)| a)
                .filter(|a| names.contains(a) && *a != name(f))
                .collect();
            (name(f), used)
        })
        .collect();
    for (a, used) in &edges {
        for b in used {
            assert!(!edges.get(b).is_some_and(|u| u.contains(a)), "{a} and {b} import each other");
        }
    }
    assert!(edges["play"].contains("team"), "the check sees the command line's imports: {edges:?}");
}
