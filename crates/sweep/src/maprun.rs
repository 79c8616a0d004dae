//! A grid run other than a sweep (the optimisers' maps, `csea optimize --sweep`) in chunks with
//! checkpoints, as a sweep runs: chunks of [`MapRun::chunk`] designs handed out in order across
//! the pool, each chunk's rows (one per design) kept as a checkpoint when it is done; a stop
//! request (SIGINT, SIGTERM) ends the run at the next chunk with the done ones kept, and
//! `--resume` computes only the chunks that are missing. The rows are the same however the run
//! was cut: every design's row is a function of the design alone.
//!
//! Layout while running `OUT`: the hidden directory `.OUT.partial/` beside it holds
//! `manifest.json` (what the run is: its identity, designs and chunk size) and one
//! `chunk-NNNNNNNNNN.bin` per finished chunk: the SHA-256 of its payload, then the payload, the
//! chunk's rows as MessagePack (every f64 kept to the bit). Each file is written atomically. The
//! caller writes `OUT` from the rows and then calls [`MapRun::finish`], which removes the
//! directory.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use csea_dynamics::Params;
use csea_grid::Grid;
use csea_results::{Remedy, ResultsError, atomic};
use serde::Serialize;
use serde::de::DeserializeOwned;
use sha2::{Digest, Sha256};

use crate::error::SweepError;
use crate::execute::{Progress, chunks_in_order, map_range, pool};

/// Designs per chunk of a map by default: at a few milliseconds of search each, a chunk is a
/// second or so of work on two cores, so a stop comes soon and a checkpoint costs nothing.
pub const MAP_CHUNK: u64 = 128;

/// How a checkpointed map runs.
#[derive(Debug, Clone)]
pub struct MapRun {
    /// The output file; the checkpoints live beside it in `.NAME.partial/`.
    pub out: PathBuf,
    /// What the run is (the sweep file's hash, the search, the engine): a resume must match it.
    pub identity: String,
    /// Designs per chunk.
    pub chunk: u64,
    /// Continue an interrupted run from its checkpoints.
    pub resume: bool,
    /// Start over: remove any checkpoints first.
    pub force: bool,
}

#[derive(Debug, Serialize, serde::Deserialize, PartialEq)]
struct Manifest {
    identity: String,
    designs: u64,
    chunk: u64,
}

impl MapRun {
    /// The directory of the checkpoints.
    pub fn partial(&self) -> PathBuf {
        let name = self.out.file_name().map(|n| n.to_string_lossy().into_owned());
        let dir = self.out.parent().unwrap_or(Path::new(""));
        dir.join(format!(".{}.partial", name.unwrap_or_default()))
    }

    /// The chunks of a grid of `designs` designs: how many, and how many are done already.
    pub fn chunks(&self, designs: u64) -> (u64, u64) {
        let n = designs.div_ceil(self.chunk.max(1));
        let dir = self.partial();
        let done = (0..n).filter(|&c| chunk_path(&dir, c).exists()).count() as u64;
        (n, if self.resume { done } else { 0 })
    }

    /// Removes the checkpoints of a finished run (after its output is written).
    pub fn finish(&self) -> Result<(), SweepError> {
        let dir = self.partial();
        match std::fs::remove_dir_all(&dir) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                Err(ResultsError::io("removing", &dir)(e).into())
            }
            _ => Ok(()),
        }
    }
}

fn chunk_path(dir: &Path, c: u64) -> PathBuf {
    dir.join(format!("chunk-{c:010}.bin"))
}

/// The rows of every design of `grid`, in id order: `f` gives a block's rows (one per design),
/// chunks run as the module docs say, `stop` (set to a signal number) ending the run at the next
/// chunk with [`SweepError::Stopped`].
pub fn run_map<T: Serialize + DeserializeOwned + Send>(
    grid: &Grid,
    run: &MapRun,
    threads: Option<usize>,
    stop: &AtomicUsize,
    progress: &dyn Progress,
    f: impl Fn(Vec<Params>) -> Vec<T> + Sync,
) -> Result<Vec<T>, SweepError> {
    let designs = grid.len();
    let chunk = run.chunk.max(1);
    let dir = run.partial();
    let manifest = Manifest { identity: run.identity.clone(), designs, chunk };
    prepare(run, &dir, &manifest)?;
    let n = designs.div_ceil(chunk);
    let range = |c: u64| (c * chunk, ((c + 1) * chunk).min(designs));
    let mut rows: Vec<Option<Vec<T>>> = (0..n).map(|_| None).collect();
    for (c, slot) in rows.iter_mut().enumerate() {
        let path = chunk_path(&dir, c as u64);
        if path.exists() {
            let (lo, hi) = range(c as u64);
            *slot = Some(read_chunk(&path, (hi - lo) as usize)?);
        }
    }
    let done: u64 =
        (0..n).filter(|&c| rows[c as usize].is_some()).map(|c| range(c).1 - range(c).0).sum();
    progress.begin(designs, done);
    let todo: Vec<u64> = (0..n).filter(|&c| rows[c as usize].is_none()).collect();
    let pool = pool(threads)?;
    let computed = std::sync::Mutex::new(Vec::new());
    let halted = chunks_in_order(&pool, &todo, |c| {
        if stop.load(Ordering::Relaxed) != 0 {
            return Err(None);
        }
        let (lo, hi) = range(c);
        let out = map_range(grid, lo, hi, progress, &f);
        write_chunk(&chunk_path(&dir, c), &out).map_err(Some)?;
        computed.lock().unwrap_or_else(|e| e.into_inner()).push((c, out));
        Ok(())
    });
    let computed = computed.into_inner().unwrap_or_else(|e| e.into_inner());
    let finished = computed.iter().map(|(c, _)| range(*c).1 - range(*c).0).sum::<u64>();
    match halted {
        Err(Some(e)) => return Err(e),
        Err(None) => return Err(SweepError::Stopped { done: done + finished, total: designs }),
        Ok(()) => {}
    }
    for (c, out) in computed {
        rows[c as usize] = Some(out);
    }
    progress.assembling();
    Ok(rows.into_iter().flat_map(|r| r.expect("every chunk done")).collect())
}

/// The checkpoint directory as the run may use it: made (with its manifest) for a new run,
/// cleared by `force`, refused if it holds an interrupted run and neither `resume` nor `force`
/// was asked for, and its manifest checked against this run's on a resume.
fn prepare(run: &MapRun, dir: &Path, manifest: &Manifest) -> Result<(), SweepError> {
    let path = dir.join("manifest.json");
    if run.force || !run.resume && !dir.exists() {
        run.finish()?;
    } else if !run.resume {
        return Err(SweepError::Interrupted { path: dir.to_path_buf() });
    } else if path.exists() {
        let text = std::fs::read_to_string(&path).map_err(ResultsError::io("reading", &path))?;
        let earlier: Manifest = serde_json::from_str(&text).map_err(|e| mismatch(dir, e))?;
        if earlier != *manifest {
            let reason =
                match (earlier.identity == manifest.identity, earlier.chunk == manifest.chunk) {
                    (false, _) => format!(
                        "its checkpoints are of another run ({}; this one is {})",
                        earlier.identity, manifest.identity
                    ),
                    (true, false) => format!(
                        "its chunks are of {} designs, not {}",
                        earlier.chunk, manifest.chunk
                    ),
                    (true, true) => {
                        format!("it has {} designs, not {}", earlier.designs, manifest.designs)
                    }
                };
            return Err(SweepError::ResumeMismatch {
                path: dir.to_path_buf(),
                reason,
                remedy: Remedy::Restart,
            });
        }
        return Ok(());
    }
    std::fs::create_dir_all(dir).map_err(ResultsError::io("creating", dir))?;
    let text = serde_json::to_string_pretty(manifest).expect("a manifest serialises");
    atomic::write(&path, text.as_bytes())?;
    Ok(())
}

fn mismatch(dir: &Path, e: impl std::fmt::Display) -> SweepError {
    SweepError::ResumeMismatch {
        path: dir.to_path_buf(),
        reason: format!("its manifest cannot be read ({e})"),
        remedy: Remedy::Restart,
    }
}

fn write_chunk<T: Serialize>(path: &Path, rows: &[T]) -> Result<(), SweepError> {
    let payload = rmp_serde::to_vec(rows).map_err(|e| ResultsError::NotResults {
        path: path.to_path_buf(),
        reason: format!("encoding a checkpoint: {e}"),
    })?;
    let mut bytes = Sha256::digest(&payload).to_vec();
    bytes.extend_from_slice(&payload);
    Ok(atomic::write_unsynced(path, &bytes)?)
}

fn read_chunk<T: DeserializeOwned>(path: &Path, rows: usize) -> Result<Vec<T>, SweepError> {
    let bytes = std::fs::read(path).map_err(ResultsError::io("reading", path))?;
    let bad = |reason: String| -> SweepError {
        SweepError::ResumeMismatch {
            path: path.to_path_buf(),
            reason: format!("a damaged checkpoint ({reason})"),
            remedy: csea_results::Remedy::Restart,
        }
    };
    if bytes.len() < 32 || Sha256::digest(&bytes[32..]).as_slice() != &bytes[..32] {
        return Err(bad("its SHA-256 does not match its bytes".into()));
    }
    let out: Vec<T> = rmp_serde::from_slice(&bytes[32..]).map_err(|e| bad(e.to_string()))?;
    if out.len() != rows {
        return Err(bad(format!("{} rows where its chunk has {rows}", out.len())));
    }
    Ok(out)
}
