//! Runs, shards and merges: deterministic files, refusals that touch nothing, and an independent
//! parquet reader (arrow-rs `parquet`) that reads what polars writes.

use std::fs;
use std::path::{Path, PathBuf};

use csea_dynamics::{Params, Status, Transmission, simulate};
use csea_grid::Spec;
use csea_results::CHUNK_DESIGNS;
use csea_results::{Engine, ResultsError, Shard, merge};
use csea_sweep::checkpoint::Checkpoint;
use csea_sweep::{Kernel, NoProgress, RunOptions, SweepError, run};
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::record::Field;

/// 3 × 40 × 100 = 12,000 designs: two chunks, the second partial. dt = 5e-4 keeps it quick.
const MULTI_CHUNK: &str = r#"
name = "multi"
[base]
horizon = 0.2
dt = 5e-4
[axes]
transmission = { values = ["cvt", "sea", "cvt"] }
m2 = { spacing = "geometric", from = 0.001, to = 0.1, points = 40 }
km = { spacing = "linear", from = 0.0, to = 9.0, points = 100 }
"#;

fn engine() -> Engine {
    Engine { version: "test".into(), git_commit: Some("abc".into()) }
}

fn spec(text: &str) -> Spec {
    Spec::parse("multi.toml", text).unwrap()
}

fn opts(threads: usize) -> RunOptions {
    RunOptions { threads: Some(threads), ..RunOptions::default() }
}

#[test]
fn files_are_identical_whatever_the_thread_count_or_sharding() {
    let s = spec(MULTI_CHUNK);
    assert!(s.grid().len() > CHUNK_DESIGNS, "the test needs more than one chunk");
    let dir = tempfile::tempdir().unwrap();
    let one = dir.path().join("one.parquet");
    let two = dir.path().join("two.parquet");
    run(&s, &one, &opts(1), &engine(), &NoProgress).unwrap();
    run(&s, &two, &opts(2), &engine(), &NoProgress).unwrap();
    let bytes = fs::read(&one).unwrap();
    assert_eq!(bytes, fs::read(&two).unwrap(), "1 vs 2 threads");
    // The scalar reference kernel writes the same file, byte for byte.
    let scalar = dir.path().join("scalar.parquet");
    let o = RunOptions { kernel: Kernel::Scalar, ..opts(2) };
    run(&s, &scalar, &o, &engine(), &NoProgress).unwrap();
    assert_eq!(bytes, fs::read(&scalar).unwrap(), "batched vs scalar kernel");

    for n in [2, 3, 5] {
        let shards = dir.path().join(format!("shards{n}"));
        for i in 0..n {
            let o = RunOptions { shard: Some(Shard { index: i, count: n }), ..opts(2) };
            run(&s, &shards, &o, &engine(), &NoProgress).unwrap();
        }
        let merged = dir.path().join(format!("merged{n}.parquet"));
        let m = merge(&shards, &merged, false).unwrap();
        assert_eq!(m.rows, s.grid().len());
        assert_eq!(bytes, fs::read(&merged).unwrap(), "merge of {n} shards");
    }
    // Nothing but the outputs is left behind (no checkpoint directories).
    let leftovers: Vec<_> = fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

fn field_f64(f: &Field) -> Option<f64> {
    match f {
        Field::Double(x) => Some(*x),
        Field::Null => None,
        other => panic!("not a double: {other:?}"),
    }
}

/// The rows, read back by arrow-rs' parquet crate, equal a direct `simulate` of each design.
#[test]
fn an_independent_reader_sees_every_row_and_the_provenance() {
    let s = spec(MULTI_CHUNK);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("r.parquet");
    run(&s, &path, &opts(2), &engine(), &NoProgress).unwrap();

    let reader = SerializedFileReader::new(fs::File::open(&path).unwrap()).unwrap();
    let meta = reader.metadata();
    assert_eq!(meta.file_metadata().num_rows() as u64, s.grid().len());
    assert_eq!(meta.num_row_groups() as u64, s.grid().len().div_ceil(CHUNK_DESIGNS));
    let kv = meta.file_metadata().key_value_metadata().unwrap();
    let get = |k: &str| kv.iter().find(|e| e.key == k).and_then(|e| e.value.clone());
    assert_eq!(get("csea.spec").as_deref(), Some(MULTI_CHUNK));
    assert_eq!(get("csea.spec_sha256"), Some(s.sha256.clone()));
    assert_eq!(get("csea.engine_version").as_deref(), Some("test"));
    assert_eq!(get("csea.git_commit").as_deref(), Some("abc"));

    let mut lifted = 0;
    let mut failed = 0;
    for (i, row) in reader.get_row_iter(None).unwrap().enumerate() {
        let row = row.unwrap();
        let cols: Vec<(&String, &Field)> = row.get_column_iter().collect();
        if i == 0 {
            let names: Vec<&str> = cols.iter().map(|(n, _)| n.as_str()).collect();
            assert_eq!(
                &names[..23],
                [
                    "design",
                    "transmission",
                    "m2",
                    "km",
                    "v_max",
                    "t_liftoff",
                    "height",
                    "peak_output_force",
                    "peak_actuator_velocity",
                    "v_liftoff",
                    "height_liftoff",
                    "x_liftoff",
                    "apex_height",
                    "motor_work",
                    "joule_heat",
                    "electrical_energy",
                    "cvt_loss",
                    "hard_stop_loss",
                    "spring_energy_liftoff",
                    "jump_efficiency",
                    "energy_residual",
                    "steps",
                    "status"
                ]
            );
            assert!(names.contains(&"horizon") && names.contains(&"r"), "non-axis parameters too");
        }
        let by = |name: &str| cols.iter().find(|(n, _)| n.as_str() == name).unwrap().1;
        assert_eq!(by("design"), &Field::ULong(i as u64));
        let p: Params = s.grid().params(i as u64);
        let t = match by("transmission") {
            Field::Str(t) => t.clone(),
            other => panic!("{other:?}"),
        };
        assert_eq!(t, p.transmission.name());
        assert_eq!(field_f64(by("m2")), Some(p.m2));
        assert_eq!(field_f64(by("km")), Some(p.km));
        let expect = simulate(&p.validate().unwrap());
        assert_eq!(by("steps"), &Field::ULong(expect.steps));
        assert_eq!(by("status"), &Field::Str(expect.status.as_str().to_string()));
        assert_eq!(field_f64(by("v_max")), expect.lift_off.map(|l| l.v_max));
        assert_eq!(
            field_f64(by("peak_output_force")),
            expect.lift_off.map(|l| l.peak_output_force)
        );
        match expect.status {
            Status::LiftOff => lifted += 1,
            _ => failed += 1,
        }
    }
    assert!(lifted > 0 && failed > 0, "the grid has both outcomes ({lifted}, {failed})");
    let _ = Transmission::Cvt;
}

#[test]
fn an_existing_output_is_never_replaced_without_force() {
    let s = spec(MULTI_CHUNK);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("r.parquet");
    fs::write(&path, b"precious").unwrap();
    let e = run(&s, &path, &opts(1), &engine(), &NoProgress).unwrap_err();
    assert!(
        matches!(e, SweepError::Results(ResultsError::OutputExists { .. })) && e.is_input(),
        "{e}"
    );
    assert_eq!(fs::read(&path).unwrap(), b"precious");
    // --resume of a file that is not these results is refused too.
    let o = RunOptions { resume: true, ..opts(1) };
    assert!(run(&s, &path, &o, &engine(), &NoProgress).is_err());
    assert_eq!(fs::read(&path).unwrap(), b"precious");
    let o = RunOptions { force: true, ..opts(2) };
    run(&s, &path, &o, &engine(), &NoProgress).unwrap();
    assert_ne!(fs::read(&path).unwrap(), b"precious");
    // A finished run resumed again is already complete, and untouched.
    let before = fs::read(&path).unwrap();
    let o = RunOptions { resume: true, ..opts(2) };
    let sum = run(&s, &path, &o, &engine(), &NoProgress).unwrap();
    assert!(sum.already_complete);
    assert_eq!(before, fs::read(&path).unwrap());
}

fn shards_of(s: &Spec, dir: &Path, n: u64, e: &Engine) {
    for i in 0..n {
        let o = RunOptions { shard: Some(Shard { index: i, count: n }), ..opts(2) };
        run(s, dir, &o, e, &NoProgress).unwrap();
    }
}

#[test]
fn merge_refuses_missing_duplicate_and_mismatched_shards() {
    let s = spec(MULTI_CHUNK);
    let dir = tempfile::tempdir().unwrap();
    let shards = dir.path().join("shards");
    shards_of(&s, &shards, 3, &engine());
    let out = dir.path().join("m.parquet");

    // Missing: named.
    let f1 = shards.join(Shard { index: 1, count: 3 }.file_name("multi"));
    let aside = dir.path().join("aside.parquet");
    fs::rename(&f1, &aside).unwrap();
    let e = merge(&shards, &out, false).unwrap_err().to_string();
    assert!(e.contains("missing shard(s) 1/3"), "{e}");
    assert!(!out.exists());

    // Duplicate: both files named.
    fs::copy(&aside, &f1).unwrap();
    fs::copy(&aside, shards.join("copy.parquet")).unwrap();
    let e = merge(&shards, &out, false).unwrap_err().to_string();
    assert!(e.contains("appears twice") && e.contains("copy.parquet"), "{e}");
    fs::remove_file(shards.join("copy.parquet")).unwrap();

    // A shard of another spec (different hash).
    let other = spec(&MULTI_CHUNK.replace("points = 100", "points = 99"));
    let odir = dir.path().join("other");
    shards_of(&other, &odir, 3, &engine());
    fs::copy(
        odir.join(Shard { index: 2, count: 3 }.file_name("multi")),
        shards.join(Shard { index: 2, count: 3 }.file_name("multi")),
    )
    .unwrap();
    let e = merge(&shards, &out, false).unwrap_err().to_string();
    assert!(e.contains("csea.spec_sha256"), "{e}");
    assert!(!out.exists());
    // Each refused merge left nothing beside the shards, not even its lock file.
    let left: Vec<_> = fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    let mut left: Vec<_> = left.iter().map(|n| n.to_string_lossy().into_owned()).collect();
    left.sort();
    assert_eq!(left, ["aside.parquet", "other", "shards"], "left behind");
}

#[test]
fn shard_arguments_are_checked() {
    assert_eq!(Shard::parse("0/4").unwrap(), Shard { index: 0, count: 4 });
    for bad in ["4/4", "1/0", "a/b", "3", "-1/4"] {
        let e = Shard::parse(bad).unwrap_err();
        assert!(e.is_input() && e.to_string().contains(bad), "{e}");
    }
}

/// The integrator is a parameter like any other: an axis here, recorded per row with its
/// tolerances and its right-hand-side evaluations.
#[test]
fn the_integrator_can_be_an_axis() {
    let s = Spec::parse(
        "integrators.toml",
        "name = \"i\"\n[base]\nrtol = 1e-9\n[axes]\nintegrator = { values = [\"euler\", \"adaptive\"] }\nkm = { values = [0.0, 2.0] }\n",
    )
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("i.parquet");
    run(&s, &path, &opts(1), &engine(), &NoProgress).unwrap();
    let reader = SerializedFileReader::new(fs::File::open(&path).unwrap()).unwrap();
    let rows: Vec<_> = reader.get_row_iter(None).unwrap().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), 4);
    let get = |r: &parquet::record::Row, name: &str| {
        r.get_column_iter().find(|(n, _)| n.as_str() == name).unwrap().1.clone()
    };
    for (i, r) in rows.iter().enumerate() {
        let adaptive = i >= 2;
        assert_eq!(
            get(r, "integrator"),
            Field::Str(if adaptive { "adaptive" } else { "euler" }.into())
        );
        assert_eq!(get(r, "rtol"), Field::Double(1e-9));
        let Field::ULong(evals) = get(r, "rhs_evals") else { panic!("rhs_evals is u64") };
        let Field::ULong(steps) = get(r, "steps") else { panic!("steps is u64") };
        if adaptive {
            assert!(
                evals > 6 * steps,
                "six new stages a step (the first is the last one's), plus event location"
            );
        } else {
            assert_eq!(evals, steps, "one evaluation per Euler step");
        }
    }
    // Euler at the paper's dt and the adaptive integrator agree to Euler's O(dt) error.
    for k in 0..2 {
        let (Field::Double(e), Field::Double(a)) =
            (get(&rows[k], "v_max"), get(&rows[k + 2], "v_max"))
        else {
            panic!("v_max")
        };
        assert!((e - a).abs() < 2e-3, "{e} vs {a}");
    }
}

/// Stops its run as soon as any design is done (the run finishes the window of chunks in flight).
struct StopAtOnce(std::sync::Arc<std::sync::atomic::AtomicUsize>);
impl csea_sweep::Progress for StopAtOnce {
    fn advance(&self, _n: u64) {
        self.0.store(1, std::sync::atomic::Ordering::Relaxed);
    }
}

/// Sets the stop flag once `.1` designs are done.
struct StopAfter(std::sync::Arc<std::sync::atomic::AtomicUsize>, u64, std::sync::atomic::AtomicU64);
impl csea_sweep::Progress for StopAfter {
    fn advance(&self, n: u64) {
        use std::sync::atomic::Ordering::Relaxed;
        if self.2.fetch_add(n, Relaxed) + n >= self.1 {
            self.0.store(1, Relaxed);
        }
    }
}

#[test]
fn checkpoints_point_at_their_row_groups_in_the_results_stream_and_are_a_few_words() {
    // 6 chunks: the first window of 4 is checkpointed before the run stops.
    let s = spec(&MULTI_CHUNK.replace("points = 100", "points = 400"));
    assert!(s.grid().len() > 5 * CHUNK_DESIGNS);
    let dir = tempfile::tempdir().unwrap();
    let reference = dir.path().join("reference.parquet");
    run(&s, &reference, &opts(2), &engine(), &NoProgress).unwrap();
    let path = dir.path().join("stopped.parquet");
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
    let o = RunOptions { stop: Some(stop.clone()), ..opts(2) };
    let e = run(&s, &path, &o, &engine(), &StopAtOnce(stop)).unwrap_err();
    assert!(matches!(e, SweepError::Stopped { .. }), "{e}");
    let partial = dir.path().join(".stopped.parquet.partial");
    let log = fs::read(partial.join("checkpoints.log")).unwrap();
    let checkpoints = csea_sweep::checkpoint::records(&log);
    let whole: usize = checkpoints.iter().map(|r| r.encode().len()).sum();
    assert_eq!(whole, log.len(), "the journal is its records back to back, nothing else");
    let checkpoints: Vec<(u64, Vec<u8>)> =
        checkpoints.iter().map(|r| (r.first / CHUNK_DESIGNS, r.encode())).collect();
    assert!(checkpoints.windows(2).all(|w| w[0].0 < w[1].0), "records in chunk order");
    assert!((1..6).contains(&checkpoints.len()), "{} checkpoints", checkpoints.len());
    // The stopped run's results stream, kept for the resume: the finished row groups, in order.
    let stream = fs::read(partial.join("results.tmp")).unwrap();

    // Resumed, the file is the uninterrupted one; each checkpoint names its row group's column
    // chunks in the stream, which are the final file's bytes at the same offsets, and is a few
    // words (16 per column and 48), where the row group takes kilobytes.
    let resumed = RunOptions { resume: true, ..opts(2) };
    let sum = run(&s, &path, &resumed, &engine(), &NoProgress).unwrap();
    assert_eq!(sum.resumed, checkpoints.len() as u64 * CHUNK_DESIGNS);
    let bytes = fs::read(&path).unwrap();
    assert_eq!(bytes, fs::read(&reference).unwrap());
    assert!(!partial.exists(), "the checkpoint directory is gone after the run");
    let reader = SerializedFileReader::new(fs::File::open(&path).unwrap()).unwrap();
    let meta = reader.metadata();
    for (c, checkpoint) in &checkpoints {
        let first = c * CHUNK_DESIGNS;
        let rows = CHUNK_DESIGNS.min(s.grid().len() - first);
        let record = Checkpoint::decode(checkpoint, first, rows).unwrap();
        let group = meta.row_group(*c as usize);
        for ((column, &len), &at) in
            group.columns().iter().zip(&record.lengths).zip(&record.offsets)
        {
            assert_eq!(column.byte_range(), (at, len), "chunk {c}: the column chunk's place");
            let span = at as usize..(at + len) as usize;
            assert_eq!(&stream[span.clone()], &bytes[span], "chunk {c}: the stream's bytes");
        }
        let chunks = record.chunks(&mut std::io::Cursor::new(&bytes)).expect("the hash matches");
        assert_eq!(chunks.rows, rows);
        assert_eq!(checkpoint.len(), 8 * (6 + 2 * group.num_columns()));
        let span = chunks.bytes.len();
        assert!(checkpoint.len() * 100 < span, "chunk {c}: {} B for {span} B", checkpoint.len());
    }
}

/// A grid of 6 chunks, its uninterrupted results file (`reference.parquet`) and a run of it into
/// `r.parquet`, on one thread, stopped once `after` designs are done: the spec, the directory, the
/// reference and the stopped run's output.
fn stopped_after(after: u64) -> (Spec, tempfile::TempDir, PathBuf, PathBuf) {
    let s = spec(&MULTI_CHUNK.replace("points = 100", "points = 400"));
    let dir = tempfile::tempdir().unwrap();
    let reference = dir.path().join("reference.parquet");
    run(&s, &reference, &opts(1), &engine(), &NoProgress).unwrap();
    let path = dir.path().join("r.parquet");
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
    let o = RunOptions { stop: Some(stop.clone()), ..opts(1) };
    assert!(run(&s, &path, &o, &engine(), &StopAfter(stop, after, 0.into())).is_err());
    (s, dir, reference, path)
}

#[test]
fn a_checkpoint_whose_bytes_changed_in_the_stream_is_recomputed() {
    let (s, dir, reference, path) = stopped_after(0);
    let stream = dir.path().join(".r.parquet.partial").join("results.tmp");
    // Flip a byte inside the first row group (past the 4-byte magic): its checkpoint no longer
    // matches, and the resume recomputes that chunk rather than copying wrong bytes.
    let mut bytes = fs::read(&stream).unwrap();
    assert!(bytes.len() > 100);
    bytes[50] ^= 0xff;
    fs::write(&stream, &bytes).unwrap();
    let sum =
        run(&s, &path, &RunOptions { resume: true, ..opts(1) }, &engine(), &NoProgress).unwrap();
    assert!(sum.computed >= CHUNK_DESIGNS, "chunk 0 was recomputed ({} computed)", sum.computed);
    assert_eq!(fs::read(&path).unwrap(), fs::read(&reference).unwrap());
}

/// A journal whose last record was torn (an OS crash in the middle of its write) keeps the
/// records before it: the resume copies their chunks and computes the rest.
#[test]
fn a_torn_last_record_costs_its_chunk_only() {
    let (s, dir, reference, path) = stopped_after(2 * CHUNK_DESIGNS);
    let journal = dir.path().join(".r.parquet.partial").join("checkpoints.log");
    let log = fs::read(&journal).unwrap();
    let n = csea_sweep::checkpoint::records(&log).len() as u64;
    assert!(n >= 2, "{n} records");
    fs::write(&journal, &log[..log.len() - 5]).unwrap();
    let sum =
        run(&s, &path, &RunOptions { resume: true, ..opts(1) }, &engine(), &NoProgress).unwrap();
    assert_eq!(sum.resumed, (n - 1) * CHUNK_DESIGNS, "every record but the torn one");
    assert_eq!(fs::read(&path).unwrap(), fs::read(&reference).unwrap());
}

/// Checkpoints of another build (another commit, or another results layout) are refused, not
/// mixed into one file with rows of this engine: the manifest names both.
#[test]
fn checkpoints_of_another_build_are_not_resumed() {
    let s = spec(&MULTI_CHUNK.replace("points = 100", "points = 400"));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("r.parquet");
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
    let o = RunOptions { stop: Some(stop.clone()), ..opts(1) };
    assert!(run(&s, &path, &o, &engine(), &StopAtOnce(stop)).is_err());
    let manifest = dir.path().join(".r.parquet.partial").join("manifest.json");
    let text = fs::read_to_string(&manifest).unwrap();
    let m: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(m["git_commit"], "abc");
    assert_eq!(m["schema_version"], csea_results::provenance::SCHEMA_VERSION);
    let resume = RunOptions { resume: true, ..opts(1) };
    let other = Engine { git_commit: Some("def".into()), ..engine() };
    let e = run(&s, &path, &resume, &other, &NoProgress).unwrap_err();
    assert!(matches!(e, SweepError::ResumeMismatch { .. }), "{e}");
    let older = text.replace(
        &format!("\"schema_version\":\"{}\"", csea_results::provenance::SCHEMA_VERSION),
        "\"schema_version\":\"3\"",
    );
    assert_ne!(older, text, "the manifest names the layout version");
    fs::write(&manifest, older).unwrap();
    let e = run(&s, &path, &resume, &engine(), &NoProgress).unwrap_err();
    assert!(matches!(e, SweepError::ResumeMismatch { .. }), "{e}");
    // A manifest of an engine that did not name them (no such fields) is another build's too.
    fs::write(
        &manifest,
        r#"{"spec_sha256":"x","engine_version":"test","chunk_designs":8192,"chunks":[0,2]}"#,
    )
    .unwrap();
    assert!(run(&s, &path, &resume, &engine(), &NoProgress).is_err());
    // Starting over is allowed.
    let force = RunOptions { force: true, ..opts(1) };
    run(&s, &path, &force, &engine(), &NoProgress).unwrap();
}

/// The plan's estimate of the results file (what the free-space check and `--dry-run` use) is
/// not below the file the run then writes and at most 1.4 times it, for a grid of two chunks and
/// for one of many chunks whose fastest axis has hundreds of values (each chunk's dictionary of it
/// must not be counted per row: that once made the estimate 1.8 times the file).
#[test]
fn the_plan_estimates_the_results_size() {
    let many = r#"
name = "many"
[base]
horizon = 0.2
dt = 5e-4
[axes]
transmission = { values = ["cvt", "sea"] }
m2 = { spacing = "geometric", from = 0.001, to = 0.1, points = 60 }
km = { spacing = "geometric", from = 0.01, to = 5.0, points = 499, include_zero = true }
"#;
    let dir = tempfile::tempdir().unwrap();
    for (name, text) in [("multi", MULTI_CHUNK), ("many", many)] {
        let s = spec(text);
        let out = dir.path().join(format!("{name}.parquet"));
        let plan = csea_sweep::plan::plan(&s, &out, &opts(2)).unwrap();
        run(&s, &out, &opts(2), &engine(), &NoProgress).unwrap();
        let actual = fs::metadata(&out).unwrap().len() as f64;
        let ratio = plan.results_bytes as f64 / actual;
        assert!(
            (0.95..1.4).contains(&ratio),
            "{name}: {} bytes estimated, {actual} written",
            plan.results_bytes
        );
        // The bound a run's free-space check compares first is above both.
        let kv = csea_results::provenance::of_run(&s, &engine(), None);
        let bound = csea_sweep::size::bound(s.grid(), &kv, s.grid().len());
        assert!(
            bound as f64 >= actual && bound >= plan.results_bytes,
            "{name}: bound {bound} B, {actual} B written, {} B estimated",
            plan.results_bytes
        );
    }
}
