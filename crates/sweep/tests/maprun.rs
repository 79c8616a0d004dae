//! A checkpointed map (`csea optimize --sweep`'s executor): stopped after some chunks it keeps
//! them, and a resume computes only the rest, giving the rows of an uninterrupted run; a resume of
//! another run, a run over an interrupted one, and a damaged checkpoint are refused.

use std::sync::atomic::{AtomicUsize, Ordering};

use csea_dynamics::Params;
use csea_grid::Spec;
use csea_sweep::maprun::{MapRun, run_map};
use csea_sweep::{NoProgress, SweepError};

/// Sets the stop flag (as SIGINT would) once `after` designs are done.
struct StopAfter<'a> {
    stop: &'a AtomicUsize,
    done: AtomicUsize,
    after: usize,
}

impl csea_sweep::Progress for StopAfter<'_> {
    fn advance(&self, n: u64) {
        if self.done.fetch_add(n as usize, Ordering::Relaxed) + n as usize >= self.after {
            self.stop.store(2, Ordering::Relaxed);
        }
    }
}

fn grid() -> csea_grid::Grid {
    let text = "name = \"m\"\n[axes]\nm2 = { spacing = \"linear\", from = 0.001, to = 0.1, points = 7 }\n\
                km = { spacing = \"linear\", from = 0.0, to = 4.0, points = 9 }\n";
    Spec::parse("m.toml", text).unwrap().grid().clone()
}

/// A row of a design that a resume could get wrong: values from its parameters, an error for
/// some, a NaN and a negative zero kept to the bit.
type Row = (u64, f64, Result<f64, String>, Vec<Option<f64>>);

fn row(p: &Params) -> Row {
    let bits = (p.m2 * 1e3).to_bits() ^ p.km.to_bits();
    let r = if p.km > 3.0 { Err(format!("km = {} too large", p.km)) } else { Ok(p.m2.sqrt()) };
    (bits, -0.0 * p.km, r, vec![Some(f64::NAN), None, Some(p.m2 / 3.0)])
}

fn same(a: &[Row], b: &[Row]) -> bool {
    format!("{a:?}") == format!("{b:?}")
}

#[test]
fn a_stopped_map_resumes_to_the_rows_of_an_uninterrupted_one() {
    let dir = tempfile::tempdir().unwrap();
    let g = grid();
    let run = |resume: bool, force: bool| MapRun {
        out: dir.path().join("map.parquet"),
        identity: "test map 1".into(),
        chunk: 8,
        resume,
        force,
    };
    let f = |block: Vec<Params>| block.iter().map(row).collect::<Vec<Row>>();
    let never = AtomicUsize::new(0);
    let whole = run_map(&g, &run(false, false), Some(2), &never, &NoProgress, f).unwrap();
    assert_eq!(whole.len(), 63);
    run(false, false).finish().unwrap();

    // Stopped after its first chunks: they are kept, the rest is not computed.
    let stop = AtomicUsize::new(0);
    let p = StopAfter { stop: &stop, done: AtomicUsize::new(0), after: 20 };
    let e = run_map(&g, &run(false, false), Some(1), &stop, &p, f).unwrap_err();
    let SweepError::Stopped { done, total } = e else { panic!("{e}") };
    assert!((20..63).contains(&done) && done % 8 == 0 && total == 63, "{done} of {total}");
    let partial = run(false, false).partial();
    let chunks = std::fs::read_dir(&partial).unwrap().count() - 1; // and the manifest
    assert_eq!(chunks as u64, done / 8);

    // Neither resume nor force: refused, the checkpoints left alone.
    let e = run_map(&g, &run(false, false), Some(2), &never, &NoProgress, f).unwrap_err();
    assert!(matches!(e, SweepError::Interrupted { .. }), "{e}");
    // A resume of another run: refused, naming both.
    let other = MapRun { identity: "test map 2".into(), ..run(true, false) };
    let e = run_map(&g, &other, Some(2), &never, &NoProgress, f).unwrap_err();
    assert!(e.to_string().contains("test map 1") && e.to_string().contains("test map 2"), "{e}");

    // The resume computes only the missing chunks and gives every row of the uninterrupted run.
    let counted = std::sync::atomic::AtomicUsize::new(0);
    let g2 = |block: Vec<Params>| {
        counted.fetch_add(block.len(), Ordering::Relaxed);
        f(block)
    };
    let resumed = run_map(&g, &run(true, false), Some(2), &never, &NoProgress, g2).unwrap();
    assert!(same(&resumed, &whole));
    assert_eq!(counted.load(Ordering::Relaxed) as u64, 63 - done);

    // A damaged checkpoint is refused by its hash, and --force starts over.
    let first = partial.join("chunk-0000000000.bin");
    let mut bytes = std::fs::read(&first).unwrap();
    let last = bytes.len() - 1;
    bytes[last] ^= 1;
    std::fs::write(&first, bytes).unwrap();
    let e = run_map(&g, &run(true, false), Some(2), &never, &NoProgress, f).unwrap_err();
    assert!(e.to_string().contains("SHA-256"), "{e}");
    assert_eq!(e.remedy(), Some(csea_results::Remedy::Restart), "each edge words: start over");
    let again = run_map(&g, &run(false, true), Some(2), &never, &NoProgress, f).unwrap();
    assert!(same(&again, &whole));
    run(false, false).finish().unwrap();
    assert!(!partial.exists());
}
