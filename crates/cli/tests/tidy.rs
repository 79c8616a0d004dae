//! The invariants ARCHITECTURE.md states, each a cheap check of the sources (rust-analyzer's
//! "tidy" tests): the binary stays glue; the pure crates do no IO; figures never open a path; one module puts files into
//! place and only it and the lock open files for writing; the batched kernel has two callers;
//! every library error answers `is_input`; no library text names a command-line flag; no test
//! asserts on wall-clock time; every snapshot file is a test's; no function is over 100 lines.
//! Code is placed by its job, not by a crate's line budget: no crate has one.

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

/// The physics and the pure libraries (the model, fits, samples, the optimisers, the figures) do
/// no IO: no file, no printing.
#[test]
fn the_pure_crates_do_no_io() {
    for c in ["dynamics", "fit", "sample", "optimize", "figures"] {
        for f in sources(&root().join("crates").join(c).join("src")) {
            let text = std::fs::read_to_string(&f).unwrap();
            for (i, line) in code_lines(&text) {
                let io = ["std::fs", "File::", "println!", "eprintln!", "stdout()", "stderr()"]
                    .iter()
                    .any(|w| line.contains(w));
                assert!(!io, "{}:{}: IO in a pure crate: {line}", f.display(), i + 1);
            }
        }
    }
}

/// Every `.snap` file is one a test asserts (a renamed or removed snapshot leaves none behind),
/// and each snapshot-testing file has at least one.
#[test]
fn every_snapshot_file_is_a_tests() {
    for (tests, dir) in [
        ("crates/cli/tests/snapshots.rs", "crates/cli/tests/snapshots"),
        ("crates/report/tests/paper.rs", "crates/report/tests/snapshots"),
    ] {
        let text = std::fs::read_to_string(root().join(tests)).unwrap();
        let stem = Path::new(tests).file_stem().unwrap().to_string_lossy().into_owned();
        let mut snaps = 0;
        for e in std::fs::read_dir(root().join(dir)).unwrap() {
            let path = e.unwrap().path();
            if path.extension().is_none_or(|e| e != "snap") {
                continue;
            }
            let name = path.file_stem().unwrap().to_string_lossy().into_owned();
            let name = name.strip_prefix(&format!("{stem}__")).unwrap_or(&name).to_string();
            assert!(
                text.contains(&format!("\"{name}\"")),
                "{}: no test asserts it",
                path.display()
            );
            snaps += 1;
        }
        assert!(snaps > 0, "{dir} holds no snapshot");
    }
}

/// The lines of `text` up to its test module (`#[cfg(test)]`), comment lines left out.
fn code_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines()
        .take_while(|l| l.trim() != "#[cfg(test)]")
        .enumerate()
        .filter(|(_, l)| !l.trim_start().starts_with("//"))
}

/// Files are put into place by `results/src/atomic.rs` alone (which also creates a run's journal,
/// appended in place), and the lock file by `results/src/lock.rs`: no other library or binary
/// source creates, truncates or writes a file. The one exception writes no file: `csea bench`
/// resets the kernel's peak-memory counter of its own process through `/proc/self/clear_refs`.
#[test]
fn only_the_atomic_writer_and_the_lock_open_files_for_writing() {
    let mut files = crate_sources();
    files.extend(sources(&root().join("python/src")));
    let allowed = ["crates/results/src/atomic.rs", "crates/results/src/lock.rs"];
    for f in files.iter().filter(|f| !allowed.iter().any(|a| f.ends_with(a))) {
        let text = std::fs::read_to_string(f).unwrap();
        for (i, line) in code_lines(&text) {
            let opens = ["File::create(", "OpenOptions", "fs::write(", ".create(true)"]
                .iter()
                .any(|w| line.match_indices(w).any(|(at, _)| word_start(line, at)));
            let clear_refs = line.contains("\"/proc/self/clear_refs\"");
            assert!(!opens || clear_refs, "{}:{}: opens a file for writing", f.display(), i + 1);
        }
    }
}

/// Whether `s` names a command-line flag: `--` then a lowercase letter, not inside a word.
fn flag(s: &str) -> bool {
    s.match_indices("--").any(|(i, _)| {
        s[i + 2..].chars().next().is_some_and(|c| c.is_ascii_lowercase())
            && (i == 0 || !s[..i].ends_with(|c: char| c.is_alphanumeric()))
    })
}

/// Whether `line[at..]` starts a word (the character before it is none of a name's).
fn word_start(line: &str, at: usize) -> bool {
    !line[..at].ends_with(|c: char| c.is_alphanumeric() || c == '_')
}

/// The batched Euler kernel (`simulate_batch`) is called by the executor (`sweep/src/execute.rs`,
/// through which every other grid run goes) and by the optimisers' screen
/// (`optimize/src/search.rs`, below the executor in the crate graph), nowhere else.
#[test]
fn the_batched_kernel_has_two_callers() {
    let allowed = [
        "crates/sweep/src/execute.rs",
        "crates/optimize/src/search.rs",
        "crates/dynamics/src/batch.rs",
        "crates/dynamics/src/lib.rs",
    ];
    let mut callers = Vec::new();
    for f in crate_sources() {
        let text = std::fs::read_to_string(&f).unwrap();
        if code_lines(&text).any(|(_, l)| l.contains("simulate_batch(")) {
            callers.push(f.clone());
            assert!(allowed.iter().any(|a| f.ends_with(a)), "{} runs the kernel", f.display());
        }
    }
    assert!(callers.len() >= 2, "{callers:?}");
}

/// Every error type of the libraries (`pub enum …Error` or `pub struct …Error`) has an
/// `is_input` in an `impl` of its own: whether it is the user's input (exit code 2) or not.
#[test]
fn every_library_error_answers_is_input() {
    let mut checked = 0;
    for c in std::fs::read_dir(root().join("crates")).unwrap() {
        let src = c.unwrap().path().join("src");
        if !src.is_dir() {
            continue;
        }
        let text: String =
            sources(&src).iter().map(|f| std::fs::read_to_string(f).unwrap()).collect();
        for line in text.lines() {
            let words: Vec<&str> = line.split_whitespace().collect();
            let Some(name) = (words.len() >= 3 && words[0] == "pub")
                .then(|| words[2].trim_end_matches(['{', '<']))
                .filter(|n| (words[1] == "enum" || words[1] == "struct") && n.ends_with("Error"))
            else {
                continue;
            };
            let answers = text.split(&format!("impl {name} {{")).skip(1).any(|body| {
                let end = body.find("\n}\n").unwrap_or(body.len());
                body[..end].contains("pub fn is_input(&self) -> bool")
            });
            assert!(answers, "{} has no is_input", name);
            checked += 1;
        }
    }
    assert!(checked >= 12, "{checked} error types");
}

/// No library text names a command-line flag: the CLI words a remedy as its flags, Python as
/// its keyword arguments (`csea_results::Remedy`). Allowed: the report and the shipped files'
/// purposes, which quote commands to run, the SLURM scripts, which are commands, and `csea bench`,
/// a command of its own.
#[test]
fn no_library_text_names_a_flag() {
    let allowed = [
        "crates/cli/",
        "crates/bench/",
        "crates/report/",
        "crates/grid/src/shipped.rs",
        "crates/sweep/src/cluster.rs",
    ];
    // The check itself: a flag is `--` then a letter, not inside a word.
    assert!(flag("run again with --force") && flag("--resume continues it"));
    assert!(!flag("a--b") && !flag("x -- y") && !flag("---"));
    for f in crate_sources().iter().chain(&sources(&root().join("python/src"))) {
        if allowed.iter().any(|a| f.to_string_lossy().contains(a)) {
            continue;
        }
        let text = std::fs::read_to_string(f).unwrap();
        for (i, line) in code_lines(&text) {
            // The string literals of the line.
            let literals = line.split('"').skip(1).step_by(2);
            if let Some(lit) = literals.into_iter().find(|l| flag(l)) {
                panic!("{}:{}: names a flag: {lit:?}", f.display(), i + 1);
            }
        }
    }
}

/// Whether an assertion on time is a deadline for something to happen (at least 10 s, so that
/// only a hang trips it), not a claim about speed.
fn deadline(statement: &str) -> bool {
    statement.split("Duration::from_secs(").skip(1).any(|rest| {
        let n: String = rest.chars().take_while(char::is_ascii_digit).collect();
        n.parse::<u64>().is_ok_and(|n| n >= 10)
    })
}

/// No test asserts on wall-clock time (speed is measured by `csea bench`, not asserted): a test
/// may wait with a deadline for something to appear, never compare how long a run took.
#[test]
fn no_test_asserts_on_wall_clock_time() {
    let mut files = Vec::new();
    for c in std::fs::read_dir(root().join("crates")).unwrap() {
        let tests = c.unwrap().path().join("tests");
        if tests.is_dir() {
            files.extend(sources(&tests));
        }
    }
    // The check itself: a deadline of at least 10 s is one, a time of 2 s is a claim of speed.
    assert!(deadline("assert!(t0.elapsed() < Duration::from_secs(120), \"no checkpoint\""));
    assert!(!deadline("assert!(took < Duration::from_secs(2)") && !deadline("assert!(s < 0.5"));
    // This file names the words it looks for.
    for f in files.iter().filter(|f| !f.ends_with("crates/cli/tests/tidy.rs")) {
        let text = std::fs::read_to_string(f).unwrap();
        let asserts = ["assert!(", "assert_eq!(", "assert_ne!("];
        let starts = asserts.iter().flat_map(|a| text.match_indices(a).map(|(at, _)| at));
        for at in starts {
            let statement = &text[at..text[at..].find(");").map_or(text.len(), |e| at + e)];
            let timed = ["elapsed", "Duration::", "as_secs", "Instant", "took <", "took >"]
                .iter()
                .any(|w| statement.match_indices(w).any(|(k, _)| word_start(statement, k)));
            let line = text[..at].lines().count();
            assert!(
                !timed || deadline(statement),
                "{}:{line}: asserts on time: {statement}",
                f.display()
            );
        }
    }
    for f in std::fs::read_dir(root().join("python/tests")).unwrap() {
        let f = f.unwrap().path();
        if f.extension().is_some_and(|e| e == "py") {
            let text = std::fs::read_to_string(&f).unwrap();
            for (i, line) in text.lines().enumerate() {
                let timed = line.contains("perf_counter") || line.contains("stopped <");
                assert!(!(timed && line.contains("assert")), "{}:{}", f.display(), i + 1);
            }
        }
    }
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

/// ARCHITECTURE.md is at most 120 lines, its code map names every crate, and every file and test
/// its invariants name exists (a test named in backticks is a `fn` of some test file).
#[test]
fn architecture_names_what_exists() {
    let text = std::fs::read_to_string(root().join("ARCHITECTURE.md")).unwrap();
    assert!(text.lines().count() <= 120, "ARCHITECTURE.md: {} lines", text.lines().count());
    for c in std::fs::read_dir(root().join("crates")).unwrap() {
        let name = c.unwrap().file_name().to_string_lossy().into_owned();
        assert!(text.contains(&format!("**{name}**")), "the code map has no crate {name}");
    }
    let mut tests = String::new();
    for c in std::fs::read_dir(root().join("crates")).unwrap() {
        let dir = c.unwrap().path().join("tests");
        if dir.is_dir() {
            tests.extend(sources(&dir).iter().map(|f| std::fs::read_to_string(f).unwrap()));
        }
    }
    let section = text.split("## Invariants").nth(1).unwrap().split("\n## ").next().unwrap();
    let mut named = 0;
    for token in section.split('`').skip(1).step_by(2) {
        let path = token.trim_end_matches('/');
        if path.ends_with(".rs") || path.ends_with(".py") || token.ends_with('/') {
            let found = [root().join("crates").join(path), root().join(path)];
            assert!(found.iter().any(|p| p.exists()), "ARCHITECTURE.md names {token}");
            named += 1;
        } else if token.contains('_') && token.chars().all(|c| c.is_lowercase() || c == '_') {
            assert!(tests.contains(&format!("fn {token}(")), "ARCHITECTURE.md names {token}");
            named += 1;
        }
    }
    assert!(named >= 20, "{named} files and tests named");
}
