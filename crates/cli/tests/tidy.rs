//! Architecture invariants that are cheap to check (rust-analyzer's "tidy" tests): the binary
//! stays glue, figures never open a path, one module renames files into place, the
//! human-readable outputs are pinned by snapshots and no function is over 100 lines. Code is placed
//! by its job, not by a crate's line budget: no crate has one.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Every `.rs` file below `dir`.
fn sources(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            out.extend(sources(&path));
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
    out
}

/// The library and binary sources of every crate (`crates/*/src`), not tests or benchmarks.
fn crate_sources() -> Vec<PathBuf> {
    let crates = root().join("crates");
    let mut out = Vec::new();
    for c in std::fs::read_dir(crates).unwrap() {
        let src = c.unwrap().path().join("src");
        if src.is_dir() {
            out.extend(sources(&src));
        }
    }
    out
}

#[test]
fn the_binary_is_glue() {
    let files = sources(&root().join("crates/cli/src"));
    for f in &files {
        let lines = std::fs::read_to_string(f).unwrap().lines().count();
        assert!(lines <= 300, "{} has {lines} lines (at most 300)", f.display());
    }
}

#[test]
fn one_module_renames_files_into_place_and_no_figure_opens_a_path() {
    for f in crate_sources() {
        let text = std::fs::read_to_string(&f).unwrap();
        if !f.ends_with("crates/results/src/atomic.rs") {
            assert!(!text.contains("fs::rename"), "{} renames a file", f.display());
        }
        for backend in ["BitMapBackend::new(", "SVGBackend::new("] {
            assert!(!text.contains(backend), "{} draws into a path", f.display());
        }
    }
}

#[test]
fn human_readable_outputs_are_pinned_by_snapshots() {
    let mut snaps = 0;
    for dir in ["crates/cli/tests/snapshots", "crates/report/tests/snapshots"] {
        for e in std::fs::read_dir(root().join(dir)).unwrap() {
            snaps += usize::from(e.unwrap().path().extension().is_some_and(|e| e == "snap"));
        }
    }
    assert!(snaps >= 4, "{snaps} snapshot files");
}

/// The lines of each function of `text` (its signature to its closing brace), by name, up to the
/// file's test module (`#[cfg(test)]`). Braces inside strings and comments are not told apart:
/// a count that errs is on the long side.
fn function_lengths(text: &str) -> Vec<(String, usize)> {
    let lines: Vec<&str> = text.lines().take_while(|l| l.trim() != "#[cfg(test)]").collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        let words: Vec<&str> = lines[i].split_whitespace().collect();
        let at = words.iter().position(|w| *w == "fn");
        let is_item = at.is_some_and(|k| {
            words[..k].iter().all(|w| ["pub", "pub(crate)", "const", "unsafe", "async"].contains(w))
        });
        let Some(k) = at.filter(|_| is_item) else {
            i += 1;
            continue;
        };
        let name = words.get(k + 1).map_or("?", |w| w.split(['(', '<']).next().unwrap_or("?"));
        let (mut depth, mut started, mut j) = (0i64, false, i);
        while j < lines.len() {
            for c in lines[j].chars() {
                match c {
                    '{' => (depth, started) = (depth + 1, true),
                    '}' => depth -= 1,
                    _ => {}
                }
            }
            if (started && depth == 0) || (!started && lines[j].trim_end().ends_with(';')) {
                break;
            }
            j += 1;
        }
        out.push((name.to_string(), j - i + 1));
        i = j + 1;
    }
    out
}

#[test]
fn no_function_is_over_100_lines() {
    let mut files = crate_sources();
    files.extend(sources(&root().join("python/src")));
    let mut long = Vec::new();
    for f in files {
        for (name, n) in function_lengths(&std::fs::read_to_string(&f).unwrap()) {
            if n > 100 {
                long.push(format!("{} {name}: {n} lines", f.display()));
            }
        }
    }
    assert!(long.is_empty(), "functions over 100 lines:\n{}", long.join("\n"));
    // The counter itself: a function of 2 lines, and one of 103.
    let body = "    let x = 1;\n".repeat(100);
    let text = format!("fn a() {{\n}}\n\npub fn b(\n) {{\n{body}}}\n");
    assert_eq!(function_lengths(&text), [("a".to_string(), 2), ("b".to_string(), 103)]);
}
