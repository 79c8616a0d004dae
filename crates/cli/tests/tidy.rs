//! Architecture invariants that are cheap to check (rust-analyzer's "tidy" tests): the binary
//! stays glue, figures never open a path, one module renames files into place, the
//! human-readable outputs are pinned by snapshots.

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
    let mut total = 0;
    for f in &files {
        let lines = std::fs::read_to_string(f).unwrap().lines().count();
        assert!(lines <= 300, "{} has {lines} lines (at most 300)", f.display());
        total += lines;
    }
    assert!(total <= 1500, "crates/cli/src holds {total} lines (at most 1,500)");
}

#[test]
fn one_module_renames_files_into_place_and_no_figure_opens_a_path() {
    for f in crate_sources() {
        let text = std::fs::read_to_string(&f).unwrap();
        if !f.ends_with("crates/sweep/src/atomic.rs") {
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
    for dir in ["crates/cli/tests/snapshots", "crates/study/tests/snapshots"] {
        for e in std::fs::read_dir(root().join(dir)).unwrap() {
            snaps += usize::from(e.unwrap().path().extension().is_some_and(|e| e == "snap"));
        }
    }
    assert!(snaps >= 3, "{snaps} snapshot files");
}
