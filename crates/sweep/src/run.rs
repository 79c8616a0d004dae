//! Running a sweep: designs in fixed chunks across a rayon pool, each chunk's row group appended
//! to the results stream as it is finished, with a checkpoint per chunk.
//!
//! Layout while running `OUT` (a file): the hidden directory `.OUT.partial/` beside it holds
//! `manifest.json` ([`Manifest`]: spec hash, engine version, chunk size, chunk range), the results
//! stream `results.tmp` (the file `OUT` will be: row groups in chunk order), and one
//! `chunk-NNNNNNNNNN.bin` ([`crate::checkpoint`]) per finished chunk of [`CHUNK_DESIGNS`] designs,
//! written atomically after its row group's bytes reached the stream: where those bytes are, and
//! their hash. A run killed at any moment leaves only whole checkpoints; `--resume` moves the old
//! stream aside (`previous.tmp`), copies the row groups whose checkpoints match it, computes the
//! missing chunks and renames the new stream into place as `OUT` (synced: a reader never sees a
//! half-written file). The chunk layout is a function of the grid alone, so thread count,
//! sharding and resume history change neither the values nor the row groups of the result.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use csea_dynamics::{Design, Integrated, Integrator, integrate, simulate_batch};
use rayon::prelude::*;

use crate::atomic::{self, AtomicFile};
use crate::checkpoint::{self, Checkpoint};
use crate::encode::RowGroup;
use crate::error::SweepError;
use crate::rowgroup::back_to_back;
use crate::spec::Spec;
use crate::table::{self, Engine, TableWriter, keys};

/// Designs per chunk: the unit of checkpointing and one row group of the results.
pub const CHUNK_DESIGNS: u64 = 8192;

/// Most designs per unit of parallel work (and per progress report): large enough that the batched
/// kernel's lanes idle only for the last few strokes of a block (about 1.5 % of its work).
const BLOCK: u64 = 1024;

/// Fewest designs per unit of parallel work, for small ranges split finer so every thread has
/// several blocks.
const MIN_BLOCK: u64 = 256;

/// Chunks a run holds in memory at once besides those being computed (about 0.5 MB each): the
/// channel to the writer holds twice this many.
pub(crate) const WINDOW_CHUNKS: usize = 4;

/// Which kernel computes a sweep's Euler designs. Both give the same results bit for bit; designs
/// with `integrator = "adaptive"` always run one at a time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Kernel {
    /// Many designs side by side in SIMD lanes ([`csea_dynamics::simulate_batch`]): the default.
    #[default]
    Batched,
    /// One design at a time ([`csea_dynamics::simulate`]), the reference.
    Scalar,
}

impl Kernel {
    /// `batched` or `scalar`.
    pub fn as_str(self) -> &'static str {
        match self {
            Kernel::Batched => "batched",
            Kernel::Scalar => "scalar",
        }
    }
}

/// Shard `index` of `count` (0-based): a contiguous run of whole chunks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

impl Shard {
    /// Parses `I/N` with 0 ≤ I < N.
    pub fn parse(text: &str) -> Result<Shard, SweepError> {
        text.parse()
    }

    /// The file name of this shard's results for sweep `name`.
    pub fn file_name(&self, name: &str) -> String {
        format!("{name}.shard-{:05}-of-{:05}.parquet", self.index, self.count)
    }
}

impl std::str::FromStr for Shard {
    type Err = SweepError;

    /// `I/N` with whole numbers 0 ≤ I < N: the form of `--shard` and of the `csea.shard` metadata.
    fn from_str(text: &str) -> Result<Shard, SweepError> {
        let bad = || SweepError::BadShard { text: text.to_string() };
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let (index, count) = (
            i.trim().parse::<u64>().map_err(|_| bad())?,
            n.trim().parse::<u64>().map_err(|_| bad())?,
        );
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// The designs a shard file holds: `FIRST+ROWS`, the form of the `csea.shard_range` metadata.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShardRange {
    /// The first design id.
    pub first: u64,
    /// The number of rows.
    pub rows: u64,
}

impl std::str::FromStr for ShardRange {
    type Err = ();

    fn from_str(text: &str) -> Result<ShardRange, ()> {
        let (first, rows) = text.split_once('+').ok_or(())?;
        Ok(ShardRange {
            first: first.parse().map_err(|_| ())?,
            rows: rows.parse().map_err(|_| ())?,
        })
    }
}

impl std::fmt::Display for ShardRange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}+{}", self.first, self.rows)
    }
}

/// The identity a run's checkpoints must match to be resumed: `manifest.json` in the checkpoint
/// directory.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Manifest {
    pub spec_sha256: String,
    pub engine_version: String,
    pub chunk_designs: u64,
    /// First and one-past-last chunk index of the run.
    pub chunks: [u64; 2],
}

/// What a run is asked to do.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Worker threads; `None` for rayon's default (all cores, or `RAYON_NUM_THREADS`).
    pub threads: Option<usize>,
    /// Continue an interrupted run of the same spec.
    pub resume: bool,
    /// Replace an existing output (and any checkpoints).
    pub force: bool,
    /// Compute only this shard.
    pub shard: Option<Shard>,
    /// The Euler kernel (results do not depend on it).
    pub kernel: Kernel,
    /// Set (to a signal number, say) to stop the run at the next chunk: finished chunks are kept
    /// as checkpoints and the run returns [`SweepError::Stopped`].
    pub stop: Option<std::sync::Arc<std::sync::atomic::AtomicUsize>>,
}

/// Told about progress; called from worker threads.
pub trait Progress: Sync {
    /// The run covers `total` designs, of which `done` come from checkpoints.
    fn begin(&self, _total: u64, _done: u64) {}
    /// `n` more designs computed.
    fn advance(&self, _n: u64) {}
    /// Assembling the results file.
    fn assembling(&self) {}
}

/// A progress sink that ignores everything.
pub struct NoProgress;
impl Progress for NoProgress {}

/// What a run did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Summary {
    /// The results file written.
    pub path: PathBuf,
    /// Designs (rows) in it.
    pub rows: u64,
    /// Designs computed by this run.
    pub computed: u64,
    /// Designs taken from checkpoints of an earlier run.
    pub resumed: u64,
    /// The output was already complete (a `--resume` after a finished run).
    pub already_complete: bool,
}

/// The range of chunk indices and design ids a run covers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Coverage {
    pub chunks: (u64, u64),
    pub designs: (u64, u64),
}

/// Which chunks and designs `shard` covers in a grid of `designs` designs.
pub fn coverage(designs: u64, shard: Option<Shard>) -> Coverage {
    let chunks = designs.div_ceil(CHUNK_DESIGNS);
    let (c0, c1) = match shard {
        None => (0, chunks),
        Some(s) => {
            let at = |i: u64| ((i as u128 * chunks as u128) / s.count as u128) as u64;
            (at(s.index), at(s.index + 1))
        }
    };
    Coverage {
        chunks: (c0, c1),
        designs: ((c0 * CHUNK_DESIGNS).min(designs), (c1 * CHUNK_DESIGNS).min(designs)),
    }
}

/// Where a run writes: `out` itself, or the shard's file inside the directory `out`.
pub fn output_path(spec: &Spec, out: &Path, shard: Option<Shard>) -> PathBuf {
    match shard {
        None => out.to_path_buf(),
        Some(s) => out.join(s.file_name(&spec.name)),
    }
}

fn partial_dir(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.partial"))
}

fn chunk_path(dir: &Path, chunk: u64) -> PathBuf {
    dir.join(format!("chunk-{chunk:010}.bin"))
}

fn manifest(spec: &Spec, engine: &Engine, cov: Coverage) -> Manifest {
    Manifest {
        spec_sha256: spec.sha256.clone(),
        engine_version: engine.version.clone(),
        chunk_designs: CHUNK_DESIGNS,
        chunks: [cov.chunks.0, cov.chunks.1],
    }
}

/// The file metadata of this run's results.
pub(crate) fn metadata(
    spec: &Spec,
    engine: &Engine,
    shard: Option<Shard>,
    cov: Coverage,
) -> Vec<(String, String)> {
    let mut kv = table::provenance(&spec.text, &spec.sha256, spec.grid(), engine, CHUNK_DESIGNS);
    if let Some(s) = shard {
        let range = ShardRange { first: cov.designs.0, rows: cov.designs.1 - cov.designs.0 };
        kv.push((keys::SHARD.into(), s.to_string()));
        kv.push((keys::SHARD_RANGE.into(), range.to_string()));
    }
    kv
}

/// A computed chunk: its index and its encoded row group.
type Done = (u64, RowGroup);

/// The results stream in the checkpoint directory, and an earlier run's, moved aside by a resume.
const STREAM: &str = "results.tmp";
const PREVIOUS: &str = "previous.tmp";

/// The results stream, and what the table writer wrote since the writer thread last moved it
/// there (one row group, or the footer), where the checkpoint finds the row group's column chunks.
struct Stream {
    file: AtomicFile,
    pending: Vec<u8>,
}

impl Stream {
    /// Appends the pending bytes to the file (leaving them in `pending`, for the checkpoint to
    /// read); returns the offset in the stream where they start.
    fn drain(&mut self, path: &Path) -> Result<u64, SweepError> {
        let at = self.file.written();
        self.file.write_unbuffered(&self.pending).map_err(SweepError::io("writing", path))?;
        Ok(at)
    }
}

/// The results stream as the table writer's sink: its writes are collected in the stream's
/// `pending` bytes, which the writer thread (the only one holding either) appends to the file
/// after each row group.
struct Shared(std::rc::Rc<std::cell::RefCell<Stream>>);

impl std::io::Write for Shared {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0.borrow_mut().pending.extend_from_slice(buf);
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// Runs (or resumes) a sweep and writes its results file. See the module docs for the layout.
pub fn run(
    spec: &Spec,
    out: &Path,
    opts: &RunOptions,
    engine: &Engine,
    progress: &dyn Progress,
) -> Result<Summary, SweepError> {
    let cov = coverage(spec.grid().len(), opts.shard);
    let path = output_path(spec, out, opts.shard);
    let partial = partial_dir(&path);
    let rows = cov.designs.1 - cov.designs.0;
    let kv = metadata(spec, engine, opts.shard, cov);
    // One writer per output, for the whole run (released when this returns, or the process ends).
    let lock = crate::lock::lock(&path)?;
    let stopped =
        || opts.stop.as_ref().is_some_and(|s| s.load(std::sync::atomic::Ordering::Relaxed) != 0);

    // Decide, before touching anything, whether this run may proceed.
    if path.exists() {
        if opts.resume && !opts.force {
            let (meta, n) = table::read_metadata(&path)?;
            let same = kv.iter().all(|(k, v)| meta.get(k) == Some(v)) && n == rows;
            if !same {
                return Err(SweepError::ResumeMismatch {
                    path: path.clone(),
                    reason: "it holds the finished results of a different spec, engine or shard; \
                             pass --force to replace it"
                        .into(),
                });
            }
            if partial.exists() {
                std::fs::remove_dir_all(&partial).map_err(SweepError::io("removing", &partial))?;
            }
            lock.release();
            return Ok(Summary { path, rows, computed: 0, resumed: rows, already_complete: true });
        }
        if !opts.force {
            return Err(SweepError::OutputExists {
                path,
                hint: " (or --resume to finish an interrupted run of the same spec)",
            });
        }
    }
    let want = manifest(spec, engine, cov);
    if partial.exists() {
        let found: Option<Manifest> = std::fs::read_to_string(partial.join("manifest.json"))
            .ok()
            .and_then(|text| serde_json::from_str(&text).ok());
        if opts.force && !opts.resume {
            std::fs::remove_dir_all(&partial).map_err(SweepError::io("removing", &partial))?;
        } else if !opts.resume {
            return Err(SweepError::Interrupted { path: partial });
        } else if found.as_ref() != Some(&want) {
            return Err(SweepError::ResumeMismatch {
                path: path.clone(),
                reason: format!(
                    "its checkpoints in {} come from a different spec, engine or shard (the spec \
                     file changed since the run started?); pass --force to start over",
                    partial.display()
                ),
            });
        }
    }
    // Room for what the run writes, checked before any work.
    let plan = crate::plan::space(spec, out, opts)?;
    if let Some(free) = plan.free_bytes
        && free < plan.needed_bytes()
    {
        return Err(SweepError::NoSpace { path: path.clone(), needed: plan.needed_bytes(), free });
    }
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(SweepError::io("creating directory", parent))?;
    }
    std::fs::create_dir_all(&partial).map_err(SweepError::io("creating directory", &partial))?;
    let text = serde_json::to_string(&want).expect("a manifest serialises");
    atomic::write(&partial.join("manifest.json"), text.as_bytes())?;

    // What earlier runs finished: checkpoints that read back whole, for the expected designs,
    // whose row groups the earlier run's results stream (moved aside) holds with their hash
    // (temporary files, and a chunk an OS crash may have left unwritten, are recomputed).
    let stream_path = partial.join(STREAM);
    let previous_path = partial.join(PREVIOUS);
    if stream_path.exists() {
        atomic::move_aside(&stream_path, &previous_path)?;
    }
    let mut previous = std::fs::File::open(&previous_path).ok().map(std::io::BufReader::new);
    let chunk_range =
        |c: u64| (c * CHUNK_DESIGNS, ((c + 1) * CHUNK_DESIGNS).min(spec.grid().len()));
    let mut done = BTreeMap::new();
    for entry in std::fs::read_dir(&partial).map_err(SweepError::io("listing", &partial))? {
        let entry = entry.map_err(SweepError::io("listing", &partial))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let chunk = name
            .strip_prefix("chunk-")
            .and_then(|s| s.strip_suffix(".bin"))
            .and_then(|c| c.parse::<u64>().ok())
            .filter(|c| (cov.chunks.0..cov.chunks.1).contains(c));
        let whole = chunk.and_then(|c| {
            let (start, end) = chunk_range(c);
            let bytes = std::fs::read(entry.path()).ok()?;
            let record = Checkpoint::decode(&bytes, start, end - start)?;
            record.chunks(previous.as_mut()?).map(|_| record)
        });
        match (chunk, whole) {
            (Some(c), Some(record)) => {
                done.insert(c, record);
            }
            _ if !["manifest.json", PREVIOUS].contains(&name.as_str()) => {
                let _ = std::fs::remove_file(entry.path());
            }
            _ => {}
        }
    }
    let resumed: u64 = done.keys().map(|&c| chunk_range(c).1 - chunk_range(c).0).sum();

    let pool = pool(opts.threads)?;
    progress.begin(rows, resumed);
    let schema = table::frame(spec.grid(), 0, &[])
        .map_err(SweepError::parquet("building the schema of", &path))?
        .schema()
        .clone();

    // The pool computes chunk after chunk and encodes each one's row group on the worker that
    // computed it; a writer thread appends each row group, in chunk order, to the results stream
    // (the results file being written, in the checkpoint directory, renamed into place at the
    // end) and then writes the chunk's checkpoint: where its row group sits in the stream, and the
    // hash of its bytes. Writing overlaps with computing, every byte is written once, and no chunk
    // is read back unless an earlier run computed it.
    let file = AtomicFile::create_kept(&path, stream_path.clone())?;
    let mut computed = 0;
    let encoder = table::encoder(&schema, &path)?;
    let layout = encoder.layout();
    // A chunk's row group, encoded on the worker that computed it.
    let encode = |start: u64, outcomes: &[Integrated]| -> Result<RowGroup, SweepError> {
        encoder
            .encode_chunk(spec.grid(), start, outcomes)
            .map_err(SweepError::parquet("encoding rows for", &path))
    };
    let file = std::thread::scope(|scope| -> Result<Option<AtomicFile>, SweepError> {
        // A worker hands its chunk over as soon as it is encoded (waiting here if the writer is
        // this far behind), and the writer puts the chunks back in order.
        let (tx, rx) = std::sync::mpsc::sync_channel::<Done>(2 * WINDOW_CHUNKS);
        let (partial, done, encode, schema) = (&partial, &done, &encode, &schema);
        let (previous_path, stream_path, path) = (&previous_path, &stream_path, &path);
        // The stream and the table writer live on the writer thread; it hands the finished
        // stream back (`None`: the computing side stopped early).
        let writer = scope.spawn(move || -> Result<Option<AtomicFile>, SweepError> {
            let stream =
                std::rc::Rc::new(std::cell::RefCell::new(Stream { file, pending: Vec::new() }));
            let mut out = TableWriter::new(Shared(std::rc::Rc::clone(&stream)), path, schema, kv)?;
            let mut early = BTreeMap::new();
            for c in cov.chunks.0..cov.chunks.1 {
                let (start, end) = chunk_range(c);
                let group = if let Some(record) = done.get(&c) {
                    // An earlier run's row group, its pages appended as they are.
                    let changed = || SweepError::Io {
                        action: "reading the checkpointed row groups of",
                        path: previous_path.clone(),
                        source: std::io::Error::other("it changed since the run started"),
                    };
                    let chunks =
                        previous.as_mut().and_then(|p| record.chunks(p)).ok_or_else(changed)?;
                    let buffer = polars_buffer::Buffer::from(chunks.bytes.clone());
                    layout
                        .row_group(buffer, &back_to_back(&chunks.lengths), chunks.rows)
                        .map_err(|_| changed())?
                } else {
                    // Chunks are taken in order but finish in any order; the few that finish
                    // before an earlier one wait here.
                    loop {
                        if let Some(chunk) = early.remove(&c) {
                            break chunk;
                        }
                        let Ok((got, group)) = rx.recv() else {
                            return Ok(None); // the computing side stopped early; it reports why
                        };
                        early.insert(got, group);
                    }
                };
                out.append(&group)?;
                // The row group's bytes reach the file before the checkpoint that points at them.
                let record = {
                    let mut s = stream.borrow_mut();
                    let at = s.drain(stream_path)?;
                    let record = Checkpoint::locate(start, &group, &s.pending, at);
                    s.pending.clear();
                    record
                };
                if let Some(record) = record {
                    debug_assert_eq!(record.rows, end - start);
                    checkpoint::write(&chunk_path(partial, c), &record.encode())?;
                }
            }
            out.finish()?;
            let mut s =
                std::rc::Rc::into_inner(stream).expect("the table writer is gone").into_inner();
            s.drain(stream_path)?;
            Ok(Some(s.file))
        });
        // The chunks handed out in order, each computed, encoded and handed to the writer by the
        // worker that took it, with no barrier between them (see `chunks_in_order`).
        let todo: Vec<u64> =
            (cov.chunks.0..cov.chunks.1).filter(|c| !done.contains_key(c)).collect();
        let sent = std::sync::atomic::AtomicU64::new(0);
        let halted = chunks_in_order(&pool, &todo, |c| {
            if stopped() {
                return Err(Halt::Stopped);
            }
            let (start, end) = chunk_range(c);
            let outcomes = compute_on_pool(spec, start, end, opts.kernel, progress);
            let group = encode(start, &outcomes).map_err(Halt::Failed)?;
            let rows = group.rows();
            tx.send((c, group)).map_err(|_| Halt::WriterGone)?;
            sent.fetch_add(rows, std::sync::atomic::Ordering::Relaxed);
            Ok(())
        });
        computed = sent.into_inner();
        let failed = match halted {
            Ok(()) => None,
            Err(Halt::Stopped) => {
                Some(SweepError::Stopped { done: resumed + computed, total: rows })
            }
            Err(Halt::Failed(e)) => Some(e),
            // The writer is gone: its error is returned below.
            Err(Halt::WriterGone) => None,
        };
        drop(tx);
        let written = writer.join().unwrap_or_else(|_| {
            Err(SweepError::Io {
                action: "writing",
                path: path.clone(),
                source: std::io::Error::other("the writer thread panicked"),
            })
        });
        match (failed, written) {
            (Some(e), _) | (None, Err(e)) => Err(e),
            (None, Ok(file)) => Ok(file),
        }
    })?;

    progress.assembling();
    let file = file.ok_or_else(|| SweepError::Io {
        action: "writing",
        path: path.clone(),
        source: std::io::Error::other("the writer thread stopped before the last chunk"),
    })?;
    file.commit()?;
    std::fs::remove_dir_all(&partial).map_err(SweepError::io("removing", &partial))?;
    lock.release();
    Ok(Summary { path, rows, computed, resumed, already_complete: false })
}

/// The results file of `spec` from outcomes computed elsewhere (e.g. by [`compute_all`]), as
/// bytes: the same bytes [`run`] writes for the same spec and engine.
pub fn results_bytes(
    spec: &Spec,
    engine: &Engine,
    outcomes: &[Integrated],
) -> Result<Vec<u8>, SweepError> {
    let grid = spec.grid();
    let what = PathBuf::from(format!("{}.parquet", spec.name));
    let cov = coverage(grid.len(), None);
    let schema = table::frame(grid, 0, &[])
        .map_err(SweepError::parquet("building the schema of", &what))?
        .schema()
        .clone();
    let mut bytes = Vec::new();
    let mut w = TableWriter::new(&mut bytes, &what, &schema, metadata(spec, engine, None, cov))?;
    for c in cov.chunks.0..cov.chunks.1 {
        let (start, end) = (c * CHUNK_DESIGNS, ((c + 1) * CHUNK_DESIGNS).min(grid.len()));
        let rows = &outcomes[start as usize..end as usize];
        let group = w.encoder().encode_chunk(grid, start, rows);
        w.append(&group.map_err(SweepError::parquet("encoding rows for", &what))?)?;
    }
    w.finish()?;
    Ok(bytes)
}

/// Every design's outcome, in id order, computed in memory on `threads` threads (no files).
pub fn compute_all(spec: &Spec, threads: Option<usize>) -> Result<Vec<Integrated>, SweepError> {
    let pool = pool(threads)?;
    Ok(pool.install(|| compute_on_pool(spec, 0, spec.grid().len(), Kernel::Batched, &NoProgress)))
}

/// [`compute_all`] with progress, in windows of two chunks per thread: when `stop` is set (to a
/// signal number, say) the run ends after the current window with [`SweepError::Stopped`].
pub fn compute_all_until(
    spec: &Spec,
    threads: Option<usize>,
    stop: &std::sync::atomic::AtomicUsize,
    progress: &dyn Progress,
) -> Result<Vec<Integrated>, SweepError> {
    let pool = pool(threads)?;
    let total = spec.grid().len();
    let window = 2 * CHUNK_DESIGNS * pool.current_num_threads() as u64;
    progress.begin(total, 0);
    let mut out = Vec::with_capacity(total as usize);
    let mut lo = 0;
    while lo < total {
        if stop.load(std::sync::atomic::Ordering::Relaxed) != 0 {
            return Err(SweepError::Stopped { done: lo, total });
        }
        let hi = (lo + window).min(total);
        out.extend(pool.install(|| compute_on_pool(spec, lo, hi, Kernel::Batched, progress)));
        lo = hi;
    }
    progress.assembling();
    Ok(out)
}

/// A pool of `threads` workers (`None`: rayon's default, all cores or `RAYON_NUM_THREADS`).
pub fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool, SweepError> {
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        builder = builder.num_threads(t);
    }
    builder
        .build()
        .map_err(|e| SweepError::Threads { threads: threads.unwrap_or(0), reason: e.to_string() })
}

/// Why the computing side of a run stopped before its last chunk.
enum Halt {
    /// The stop flag was set.
    Stopped,
    /// A chunk could not be encoded.
    Failed(SweepError),
    /// The writer thread is gone (it returns its own error).
    WriterGone,
}

/// Runs `work` on each of `chunks` across `pool`, handing them out in order, one at a time, to
/// whichever worker is free (so they finish nearly in order and few wait for the writer), with no
/// barrier between them: a worker that finishes its chunk takes the next at once, and once none
/// is left the idle workers share the blocks of the last ones. The first error stops the hand-out
/// (chunks already taken finish) and is returned.
pub(crate) fn chunks_in_order<E: Send>(
    pool: &rayon::ThreadPool,
    chunks: &[u64],
    work: impl Fn(u64) -> Result<(), E> + Sync,
) -> Result<(), E> {
    use rayon::iter::ParallelBridge;
    pool.install(|| chunks.iter().par_bridge().try_for_each(|&c| work(c)))
}

/// The executor of every grid run: designs `start..end` in blocks across the current rayon pool,
/// `work(lo, hi)` giving the results of designs `lo..hi`, progress told after each block; the
/// results in id order.
pub fn execute<T: Send>(
    start: u64,
    end: u64,
    progress: &dyn Progress,
    work: impl Fn(u64, u64) -> Vec<T> + Sync,
) -> Vec<T> {
    let threads = rayon::current_num_threads() as u64;
    let block = ((end - start) / (8 * threads)).clamp(MIN_BLOCK, BLOCK);
    let blocks = (end - start).div_ceil(block);
    let parts: Vec<Vec<T>> = (0..blocks)
        .into_par_iter()
        .map(|b| {
            let lo = start + b * block;
            let hi = (lo + block).min(end);
            let v = work(lo, hi);
            progress.advance(hi - lo);
            v
        })
        .collect();
    parts.into_iter().flatten().collect()
}

/// `f` of every design of `grid`, in id order, on `threads` threads (`None`: all cores), with
/// progress: how grid runs other than sweeps (e.g. the best CVT per motor) use the executor.
pub fn map_grid<T: Send>(
    grid: &crate::Grid,
    threads: Option<usize>,
    progress: &dyn Progress,
    f: impl Fn(csea_dynamics::Params) -> T + Sync,
) -> Result<Vec<T>, SweepError> {
    let pool = pool(threads)?;
    progress.begin(grid.len(), 0);
    let out = pool.install(|| {
        execute(0, grid.len(), progress, |lo, hi| grid.params_range(lo, hi).map(&f).collect())
    });
    progress.assembling();
    Ok(out)
}

/// Outcomes of designs `start..end`, in id order, computed in parallel on the current pool: the one
/// place where a sweep picks its kernel.
pub(crate) fn compute_on_pool(
    spec: &Spec,
    start: u64,
    end: u64,
    kernel: Kernel,
    progress: &dyn Progress,
) -> Vec<Integrated> {
    execute(start, end, progress, |lo, hi| {
        // Every design was validated when the spec was parsed.
        let designs: Vec<Design> = spec
            .grid()
            .params_range(lo, hi)
            .map(|p| p.validate().expect("validated in Spec::parse"))
            .collect();
        compute_block(&designs, kernel)
    })
}

/// One block of designs by `kernel`: the Euler designs batched, any adaptive ones one by one.
pub fn compute_block(designs: &[Design], kernel: Kernel) -> Vec<Integrated> {
    let euler = |d: &Design| d.params().integrator == Integrator::Euler;
    if kernel == Kernel::Scalar || !designs.iter().any(euler) {
        return designs.iter().map(integrate).collect();
    }
    // The usual block is all Euler: batch it in place, copying only for a mixed block.
    let batch: std::borrow::Cow<[Design]> = if designs.iter().all(euler) {
        designs.into()
    } else {
        designs.iter().copied().filter(euler).collect::<Vec<_>>().into()
    };
    let mut batched = simulate_batch(&batch).into_iter();
    designs
        .iter()
        .map(|d| match euler(d) {
            true => {
                let outcome = batched.next().expect("one outcome per Euler design");
                Integrated { outcome, rhs_evals: outcome.steps }
            }
            false => integrate(d),
        })
        .collect()
}

/// How many times the horizon a [`horizon_check`] gives the strokes that did not lift off.
pub const HORIZON_FACTOR: f64 = 5.0;

/// Most designs a [`horizon_check`] simulates again (spread evenly over those given).
pub const HORIZON_SAMPLE: usize = 2000;

/// Whether a grid's verdicts depend on its horizon: the designs `ids` (those that did not lift
/// off) simulated again with [`HORIZON_FACTOR`] times their horizon.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct HorizonCheck {
    /// Designs that did not lift off.
    pub no_lift_off: usize,
    /// Of them, the ones simulated again (all, or an even sample of [`HORIZON_SAMPLE`]).
    pub checked: usize,
    /// Of those, the ones that lift off with the longer horizon: their verdict is the horizon's.
    pub lift_off_later: usize,
}

impl HorizonCheck {
    /// Whether some answer of the grid was decided by its horizon.
    pub fn depends(&self) -> bool {
        self.lift_off_later > 0
    }
}

/// Simulates the designs `ids` of `grid` (those that did not lift off) again with
/// [`HORIZON_FACTOR`] times their horizon, on the batched kernel (at most [`HORIZON_SAMPLE`] of
/// them, evenly spread).
pub fn horizon_check(grid: &crate::Grid, ids: &[u64]) -> HorizonCheck {
    let step = ids.len().div_ceil(HORIZON_SAMPLE).max(1);
    let longer: Vec<Design> = ids
        .iter()
        .step_by(step)
        .filter_map(|&id| {
            let p = grid.params(id);
            csea_dynamics::Params { horizon: p.horizon * HORIZON_FACTOR, ..p }.validate().ok()
        })
        .collect();
    let lifted = longer
        .par_chunks(256)
        .map(|c| {
            compute_block(c, Kernel::Batched)
                .iter()
                .filter(|o| o.outcome.lift_off.is_some())
                .count()
        })
        .sum();
    HorizonCheck { no_lift_off: ids.len(), checked: longer.len(), lift_off_later: lifted }
}
