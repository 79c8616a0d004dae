//! `csea._csea`, the native module of the `csea` Python package: the project's crates behind
//! PyO3, no physics and no checks of its own. The Python layer (`python/csea/__init__.py`) gives
//! the public signatures and docstrings; here every call converts its arguments into the same
//! request the CLI builds (`csea_commands`), which checks them (so a bad parameter raises
//! `ValueError` with the CLI's message), runs it with the GIL released, and hands reports over as
//! dicts and tables as Arrow streams ([`arrow`]).

mod arrow;

mod analyses;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::Duration;

use csea_commands::fit::FitRequest;
use csea_commands::optimize::{ObjectiveKind, OptimizeRequest, Shape};
use csea_commands::stroke::StrokeRequest;
use csea_commands::sweep::SweepRequest;
use csea_commands::{DesignRequest, Error, Report};
use csea_cube::Cube;
use csea_dynamics::{Assignment, Sample};
use csea_grid::Spec;
use csea_optimize::SearchBox;
use csea_results::CHUNK_DESIGNS;
use csea_results::{ResultsError, table};
use csea_study::analysis::Compare;
use csea_sweep::{Kernel, SweepError};
use polars::prelude::DataFrame;
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyCapsule, PyDict};

pyo3::create_exception!(
    _csea,
    CorruptFileError,
    PyValueError,
    "A results file with a page whose bytes fail its CRC-32: refused, never read into a wrong \
     number. The message names the file, the row group, the column and the designs."
);

/// A library error as the Python exception the package documents: the user's input
/// `ValueError` (a corrupted results file its subclass `CorruptFileError`), the file system
/// `OSError` (with its errno, so a missing file is `FileNotFoundError`), anything else
/// `RuntimeError`; the message is the CLI's.
pub(crate) fn py_err(e: impl Into<Error>) -> PyErr {
    let e = e.into();
    // The remedy in Python's terms.
    let remedy = e.remedy().map(|r| format!("; {}", r.spelled("force=True", "resume=True")));
    let message = format!("{e}{}", remedy.unwrap_or_default());
    match &e {
        Error::Results(r) | Error::Sweep(SweepError::Results(r)) if r.is_corrupt() => {
            CorruptFileError::new_err(message)
        }
        Error::Results(ResultsError::Io { source, .. })
        | Error::Sweep(SweepError::Results(ResultsError::Io { source, .. })) => {
            match source.raw_os_error() {
                Some(errno) => PyOSError::new_err((errno, message)),
                None => PyOSError::new_err(message),
            }
        }
        e if e.is_input() => PyValueError::new_err(message),
        _ => PyRuntimeError::new_err(message),
    }
}

/// The design of `NAME=VALUE` assignments, applied in order to the model defaults (as `--set`
/// does).
fn design(assignments: &[String]) -> Result<DesignRequest, Error> {
    let set = assignments.iter().map(|a| a.parse::<Assignment>());
    Ok(DesignRequest { set: set.collect::<Result<_, _>>()? })
}

/// A report as the dict (and lists) of its value.
pub(crate) fn dict(py: Python<'_>, report: Report) -> PyResult<Bound<'_, PyAny>> {
    pythonize::pythonize(py, &report.value)
        .map_err(|e| PyRuntimeError::new_err(format!("csea: a report as Python values: {e}")))
}

/// The engine that is running: this package's version and the commit it was built from (the
/// same provenance as the CLI's, so a sweep started here resumes there and back).
pub(crate) fn engine() -> csea_results::Engine {
    csea_results::Engine::of_build(option_env!("CSEA_GIT_COMMIT"))
}

/// Runs `work` on a thread of its own with the GIL released, while this thread checks Python's
/// signal handlers every 50 ms: on Ctrl-C (`KeyboardInterrupt`, or whatever a handler raises)
/// `stop` is set to SIGINT, the work ends at its next check, and the handler's exception is
/// returned.
pub(crate) fn interruptible<T: Send>(
    py: Python<'_>,
    stop: &AtomicUsize,
    work: impl FnOnce() -> T + Send,
) -> PyResult<T> {
    let mut raised: Option<PyErr> = None;
    let out = py.detach(|| {
        std::thread::scope(|s| {
            let (done, wait) = mpsc::channel();
            let worker = s.spawn(move || {
                let out = work();
                let _ = done.send(());
                out
            });
            while let Err(mpsc::RecvTimeoutError::Timeout) =
                wait.recv_timeout(Duration::from_millis(50))
            {
                if raised.is_none()
                    && let Err(e) = Python::attach(|py| py.check_signals())
                {
                    raised = Some(e);
                    stop.store(libc::SIGINT as usize, Ordering::Relaxed);
                }
            }
            worker.join()
        })
    });
    if let Some(e) = raised {
        return Err(e);
    }
    out.map_err(|_| PyRuntimeError::new_err("csea: the computation panicked"))
}

/// `csea.stroke`: the report of `csea stroke --json`, as a dict.
#[pyfunction]
fn stroke(py: Python<'_>, assignments: Vec<String>) -> PyResult<Bound<'_, PyAny>> {
    let req = StrokeRequest { design: design(&assignments).map_err(py_err)? };
    dict(py, py.detach(|| req.run()).map_err(py_err)?)
}

/// `csea.trace`: every Euler state of one stroke (columns [`Sample::COLUMNS`]).
#[pyfunction]
fn trace<'py>(py: Python<'py>, assignments: Vec<String>) -> PyResult<Bound<'py, PyCapsule>> {
    let d = design(&assignments).and_then(|d| d.design()).map_err(py_err)?;
    let df = py.detach(|| -> Result<DataFrame, Error> {
        let (_, samples) = csea_paper::paper::traced(&d)?;
        Ok(table::rows_frame(&samples, Sample::COLUMNS, "a trace")?)
    });
    arrow::export(py, vec![df.map_err(py_err)?])
}

/// The sweep of `text` (named `file` in messages), or of the sweep file at `file` (a file that
/// cannot be read is an `OSError`, as `FileNotFoundError` where it is missing).
fn spec_of(text: Option<&str>, file: &str) -> PyResult<Spec> {
    let read;
    let text = match text {
        Some(t) => t,
        None => {
            read = std::fs::read_to_string(file)
                .map_err(|e| py_err(Error::io("reading the sweep file", Path::new(file))(e)))?;
            &read
        }
    };
    Spec::parse(file, text).map_err(py_err)
}

/// `csea.sweep`: the results table of a sweep, computed in memory, or (with `out`) written to a
/// parquet file as `csea sweep` writes it (resumable from either) and read back.
#[pyfunction]
#[pyo3(signature = (text, file, threads=None, progress=false, out=None, resume=false, force=false, designs=None))]
#[allow(clippy::too_many_arguments)]
fn sweep<'py>(
    py: Python<'py>,
    text: Option<String>,
    file: Option<String>,
    threads: Option<usize>,
    progress: bool,
    out: Option<PathBuf>,
    resume: bool,
    force: bool,
    designs: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyCapsule>> {
    let spec = match designs {
        None => spec_of(text.as_deref(), file.as_deref().unwrap_or("<sweep text>"))?,
        Some(frame) => {
            let df = arrow::import(&frame)?;
            let table = csea_commands::designs::frame_table(&df, "<frame>").map_err(py_err)?;
            let spec = match (text, file) {
                (Some(t), f) => Some((f.unwrap_or_else(|| "<sweep text>".into()), t)),
                (None, Some(f)) => {
                    let t = std::fs::read_to_string(&f).map_err(|e| {
                        py_err(Error::io("reading the sweep file", Path::new(&f))(e))
                    })?;
                    Some((f, t))
                }
                (None, None) => None,
            };
            csea_commands::designs::frame_sweep(spec, table).map_err(py_err)?
        }
    };
    // Set to SIGINT by Ctrl-C; both runs check it between chunks (in memory: windows of them).
    let stop = Arc::new(AtomicUsize::new(0));
    let in_memory = out.is_none();
    let req = SweepRequest {
        spec,
        out,
        threads,
        resume,
        force,
        shard: None,
        kernel: Kernel::Batched,
        stop: Some(Arc::clone(&stop)),
    };
    req.options().map_err(py_err)?;
    let bar = csea_sweep::progress::progress("sweep", !progress);
    let frames = interruptible(py, &stop, || -> Result<Vec<DataFrame>, Error> {
        if in_memory {
            return req.compute(bar.as_ref());
        }
        let summary = req.run(&engine(), bar.as_ref())?;
        Ok(vec![table::read(&summary.path)?])
    })?;
    drop(bar);
    arrow::export(py, frames.map_err(py_err)?)
}

/// `csea.read`: a results file (or any parquet table csea wrote) as a frame.
#[pyfunction]
fn read<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyCapsule>> {
    let df = py.detach(|| table::read(&path)).map_err(py_err)?;
    arrow::export(py, vec![df])
}

/// `csea.metadata`: the provenance a results file carries (its parquet key-value metadata).
#[pyfunction]
fn metadata<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let (kv, _) = table::read_metadata(&path).map_err(py_err)?;
    let d = PyDict::new(py);
    for (k, v) in kv {
        d.set_item(k, v)?;
    }
    Ok(d)
}

/// `csea.units`: each column's unit, as a results file's field metadata gives it.
#[pyfunction]
fn units<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in table::read_units(&path).map_err(py_err)? {
        d.set_item(k, v)?;
    }
    Ok(d)
}

/// `csea.fit`: the report of `csea fit --json` (a dict), of a results file or shard directory
/// (`path`) or of a whole results frame (`frame`, its `__arrow_c_stream__()` capsule); `compare`
/// is `(axis, A, B)` or `"AXIS=A,B"`.
#[pyfunction]
#[pyo3(signature = (path, frame, x, y, z, compare, model, exact))]
#[allow(clippy::too_many_arguments)]
fn fit<'py>(
    py: Python<'py>,
    path: Option<PathBuf>,
    frame: Option<Bound<'_, PyAny>>,
    x: String,
    y: String,
    z: String,
    compare: Bound<'_, PyAny>,
    model: String,
    exact: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let compare = match compare.extract::<(String, String, String)>() {
        Ok((axis, a, b)) => Compare { axis, a, b },
        Err(_) => csea_commands::fit::compare(&compare.extract::<String>()?).map_err(py_err)?,
    };
    let model = csea_commands::fit::model(&model).map_err(py_err)?;
    let req = FitRequest { x, y, z, compare, model, exact };
    let frame = frame.map(|f| arrow::import(&f)).transpose()?;
    let report = py.detach(|| match (&path, frame) {
        (Some(p), _) => req.run(p),
        (None, Some(df)) => req.run_cube(&Cube::from_frame(&df, "the frame")?),
        (None, None) => Err(Error::input("fit", "give a results path or a frame")),
    });
    dict(py, report.map_err(py_err)?)
}

/// `csea.optimize`: the report of `csea optimize --json` for one design (a dict); with `pareto`
/// the front's report (its files written at `out`, a path stem, if given); with `sweep` (a sweep
/// file) the map of every design written at `out` (resumable), its path returned.
#[pyfunction]
#[pyo3(signature = (assignments, objective, min_v, max_force, equal_stroke, full_travel, profile, knots, g0, r, gr, pareto, sweep, out, resume, force, threads))]
#[allow(clippy::too_many_arguments)]
fn optimize<'py>(
    py: Python<'py>,
    assignments: Vec<String>,
    objective: String,
    min_v: Option<f64>,
    max_force: Option<f64>,
    equal_stroke: bool,
    full_travel: bool,
    profile: String,
    knots: i64,
    g0: (f64, f64),
    r: (f64, Option<f64>),
    gr: (Option<f64>, Option<f64>),
    pareto: Option<usize>,
    sweep: Option<PathBuf>,
    out: Option<PathBuf>,
    resume: bool,
    force: bool,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    let req = OptimizeRequest {
        design: design(&assignments).map_err(py_err)?,
        objective: ObjectiveKind::parse(&objective).map_err(py_err)?,
        min_v,
        max_force,
        equal_stroke,
        full_travel,
        profile: Shape::parse(&profile).map_err(py_err)?,
        knots,
        gr,
        search: SearchBox { g0, r_min: r.0, r_max: r.1, ..SearchBox::default() },
    };
    match (pareto, sweep) {
        (Some(_), Some(_)) => Err(PyValueError::new_err("give pareto or sweep, not both")),
        (Some(n), None) => analyses::pareto(py, &req, n, threads, out, force),
        (None, Some(spec)) => {
            let req = analyses::MapOf::Cvt(&req);
            let path = analyses::optimize_map(py, req, &spec, threads, (out, resume, force))?;
            Ok(path.into_pyobject(py)?.into_any())
        }
        (None, None) => dict(py, py.detach(|| req.run()).map_err(py_err)?),
    }
}

/// A sweep file shipped with the engine (`fig5`, `fig5.toml` or `sweeps/fig5.toml`): its path and
/// text, as compiled into the package.
#[pyfunction]
fn shipped(name: &str) -> Option<(&'static str, &'static str)> {
    shipped_file(name).map(|s| (s.path, s.text))
}

/// The shipped sweep file of a name (`fig5`, `fig5.toml` or `sweeps/fig5.toml`).
pub(crate) fn shipped_file(name: &str) -> Option<&'static csea_grid::shipped::Shipped> {
    let bare = name.trim_start_matches("sweeps/").trim_end_matches(".toml");
    csea_grid::shipped::find(&format!("sweeps/{bare}.toml"))
}

/// A map's job from Python: the sweep file, the output (None: the default), resume, force and the
/// threads.
type MapArgs = (PathBuf, Option<PathBuf>, bool, bool, Option<usize>);

/// `csea.codesign`: the report of `csea optimize --vary … --json` (a dict): `vary` the parameters
/// and their boxes (None: the default box), `objective` the outcome (minimised with `minimize`),
/// `bounds` as (outcome, "<=" or ">=", value); with `map`, every design of a sweep file
/// co-designed (`--vary … --sweep`), the path written.
#[pyfunction]
fn codesign<'py>(
    py: Python<'py>,
    assignments: Vec<String>,
    vary: Vec<(String, Option<(f64, f64)>)>,
    objective: String,
    minimize: bool,
    bounds: Vec<(String, String, f64)>,
    map: Option<MapArgs>,
) -> PyResult<Bound<'py, PyAny>> {
    use csea_commands::codesign::{BoundRequest, CoDesignRequest, VaryRequest};
    use csea_optimize::codesign::Sense;
    let vary = vary
        .into_iter()
        .map(|(name, range)| {
            let p = csea_dynamics::ParamName::parse(&name)
                .map_err(|e| PyValueError::new_err(format!("vary {name:?}: {e}")))?;
            Ok(VaryRequest { name: p, range })
        })
        .collect::<PyResult<Vec<_>>>()?;
    let bounds = bounds
        .into_iter()
        .map(|(outcome, op, value)| match op.as_str() {
            "<=" | ">=" => Ok(BoundRequest { outcome, at_most: op == "<=", value }),
            other => Err(PyValueError::new_err(format!(
                "bound on {outcome}: {other:?} is not allowed: expected \"<=\" or \">=\""
            ))),
        })
        .collect::<PyResult<Vec<_>>>()?;
    let req = CoDesignRequest {
        design: design(&assignments).map_err(py_err)?,
        vary,
        objective,
        sense: if minimize { Sense::Minimize } else { Sense::Maximize },
        bounds,
    };
    if let Some((spec, out, resume, force, threads)) = map {
        let map = analyses::MapOf::CoDesign(&req);
        let path = analyses::optimize_map(py, map, &spec, threads, (out, resume, force))?;
        return Ok(path.into_pyobject(py)?.into_any());
    }
    dict(py, py.detach(|| req.run()).map_err(py_err)?)
}

/// `csea.breakeven`: the report of `csea breakeven --json` (a dict).
#[pyfunction]
fn breakeven<'py>(
    py: Python<'py>,
    assignments: Vec<String>,
    param: String,
    range: (f64, f64),
    compare: (String, String, String),
    z: String,
    tol: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    use csea_commands::breakeven::BreakevenRequest;
    let req = BreakevenRequest {
        design: design(&assignments).map_err(py_err)?,
        param,
        range,
        compare,
        z,
        tol,
    };
    dict(py, py.detach(|| req.run()).map_err(py_err)?)
}

/// `csea.verify`: the report of `csea verify --json` (a dict); `resimulate` is a number of
/// designs or `"all"`.
#[pyfunction]
fn verify<'py>(py: Python<'py>, path: PathBuf, resimulate: String) -> PyResult<Bound<'py, PyAny>> {
    use csea_commands::verify::{Resimulate, VerifyRequest};
    let req = VerifyRequest { path, resimulate: Resimulate::parse(&resimulate).map_err(py_err)? };
    let report = py.detach(|| req.run(&engine())).map_err(py_err)?;
    pythonize::pythonize(py, &report)
        .map_err(|e| PyRuntimeError::new_err(format!("csea: a report as Python values: {e}")))
}

/// `csea.outcomes`: every outcome column of a stroke (`csea_dynamics::OUTCOMES`, then the counts)
/// as (name, unit, meaning).
#[pyfunction]
fn outcomes() -> Vec<(&'static str, &'static str, &'static str)> {
    csea_dynamics::OUTCOMES
        .iter()
        .map(|c| (c.name, c.unit, c.meaning))
        .chain(csea_dynamics::COUNTS)
        .collect()
}

/// `csea.parameters`: every parameter as (name, unit, meaning, default, allowed).
#[pyfunction]
fn parameters() -> Vec<(&'static str, &'static str, &'static str, String, &'static str)> {
    csea_dynamics::ParamName::ALL
        .iter()
        .map(|n| (n.as_str(), n.unit(), n.meaning(), n.default_text(), n.allowed()))
        .collect()
}

/// A sweep given as a dict (sent as JSON) as the TOML text of a sweep file.
#[pyfunction]
fn toml_of_json(json: &str) -> PyResult<String> {
    let bad = |e: String| PyValueError::new_err(format!("spec (a dict): {e}"));
    let value: serde_json::Value = serde_json::from_str(json).map_err(|e| bad(e.to_string()))?;
    toml::to_string(&value).map_err(|e| bad(e.to_string()))
}

#[pymodule]
fn _csea(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("CHUNK_DESIGNS", CHUNK_DESIGNS)?;
    m.add("GR_BOX", csea_optimize::GR_BOX)?;
    m.add("CorruptFileError", m.py().get_type::<CorruptFileError>())?;
    m.add_function(wrap_pyfunction!(toml_of_json, m)?)?;
    m.add_function(wrap_pyfunction!(stroke, m)?)?;
    m.add_function(wrap_pyfunction!(trace, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(read, m)?)?;
    m.add_function(wrap_pyfunction!(metadata, m)?)?;
    m.add_function(wrap_pyfunction!(units, m)?)?;
    m.add_function(wrap_pyfunction!(fit, m)?)?;
    m.add_function(wrap_pyfunction!(optimize, m)?)?;
    m.add_function(wrap_pyfunction!(codesign, m)?)?;
    m.add_function(wrap_pyfunction!(breakeven, m)?)?;
    m.add_function(wrap_pyfunction!(verify, m)?)?;
    m.add_function(wrap_pyfunction!(parameters, m)?)?;
    m.add_function(wrap_pyfunction!(outcomes, m)?)?;
    m.add_function(wrap_pyfunction!(shipped, m)?)?;
    m.add_function(wrap_pyfunction!(analyses::sensitivity, m)?)?;
    m.add_function(wrap_pyfunction!(analyses::map, m)?)?;
    Ok(())
}
