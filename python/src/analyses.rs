//! The analyses of a results file and the optimiser's maps from Python: `csea sensitivity`,
//! `csea map`, `csea optimize --pareto` and `csea optimize --sweep`, each the CLI's request run
//! the same way (the same defaults, reports and files).

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicUsize;

use csea_commands::Error;
use csea_commands::optimize::OptimizeRequest;
use pyo3::prelude::*;

use crate::{dict, engine, py_err};

/// Writes `files` into `dir`, each atomically, refusing to replace one without `force`: the
/// names written.
fn write_all(
    dir: &Path,
    files: &[csea_study::Artefact],
    force: bool,
) -> Result<Vec<String>, Error> {
    for f in files {
        let path = dir.join(&f.path);
        if path.exists() && !force {
            return Err(Error::input(
                format!("{} exists", path.display()),
                "pass force=True to overwrite it",
            ));
        }
    }
    for f in files {
        csea_results::atomic::write(&dir.join(&f.path), &f.bytes)?;
    }
    Ok(files.iter().map(|f| dir.join(&f.path).display().to_string()).collect())
}

/// `csea.sensitivity`: the report of `csea sensitivity --json` (a dict); with `out`, the chart
/// `sensitivity.{png,svg}` written there too.
#[pyfunction]
#[pyo3(signature = (path, z, compare, bootstrap, level, seed, no_lift_off, layout, out, force))]
#[allow(clippy::too_many_arguments)]
pub fn sensitivity<'py>(
    py: Python<'py>,
    path: PathBuf,
    z: String,
    compare: Option<String>,
    bootstrap: usize,
    level: f64,
    seed: u64,
    no_lift_off: String,
    layout: Option<(usize, Vec<String>, bool)>,
    out: Option<PathBuf>,
    force: bool,
) -> PyResult<Bound<'py, PyAny>> {
    use csea_commands::sensitivity::{Bootstrap, NoLiftOff, SensitivityRequest, StatedLayout};
    let compare = compare.map(|c| csea_commands::fit::compare(&c)).transpose().map_err(py_err)?;
    let req = SensitivityRequest {
        z,
        compare,
        bootstrap: Bootstrap { resamples: bootstrap, level, seed },
        no_lift_off: NoLiftOff::parse(&no_lift_off).map_err(py_err)?,
        layout: layout.map(|(base, params, second_order)| StatedLayout {
            base,
            params,
            second_order,
        }),
    };
    let report = py
        .detach(|| -> Result<_, Error> {
            let report = req.run(&path)?;
            if let Some(dir) = &out {
                write_all(dir, &req.chart(&report)?, force)?;
            }
            Ok(report)
        })
        .map_err(py_err)?;
    dict(py, report)
}

/// `csea.map`: the figures of `csea map` written into `out`; the paths written.
#[pyfunction]
#[pyo3(signature = (path, x, y, z, compare, by, at, scale, out, force))]
#[allow(clippy::too_many_arguments)]
pub fn map(
    py: Python<'_>,
    path: PathBuf,
    x: String,
    y: String,
    z: String,
    compare: Option<String>,
    by: Option<String>,
    at: Vec<String>,
    scale: String,
    out: PathBuf,
    force: bool,
) -> PyResult<Vec<String>> {
    use csea_commands::map::MapRequest;
    let compare = compare.map(|c| csea_commands::fit::compare(&c)).transpose().map_err(py_err)?;
    let scale = match scale.as_str() {
        "shared" => csea_study::map::Scale::Shared,
        "per-panel" => csea_study::map::Scale::PerPanel,
        other => {
            let e = Error::input(format!("scale = {other:?}"), "\"shared\" or \"per-panel\"");
            return Err(py_err(e));
        }
    };
    let req = MapRequest { x, y, z, compare, by, at, scale };
    py.detach(|| write_all(&out, &csea_commands::map::run(&path, &req)?, force)).map_err(py_err)
}

/// `csea.optimize(pareto=N)`: the front's report (a dict); with `out` (a path stem), its CSV and
/// figure written as `STEM.csv`, `STEM.png`, `STEM.svg`.
pub fn pareto<'py>(
    py: Python<'py>,
    req: &OptimizeRequest,
    points: usize,
    threads: Option<usize>,
    out: Option<PathBuf>,
    force: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let report = py
        .detach(|| -> Result<_, Error> {
            let name =
                out.as_ref().and_then(|o| o.file_name()).map(|n| n.to_string_lossy().into_owned());
            let front = req.pareto(points, threads, name.as_deref().unwrap_or("pareto"))?;
            if let Some(stem) = &out {
                let dir = stem.parent().map(PathBuf::from).unwrap_or_default();
                write_all(&dir, &front.files, force)?;
            }
            Ok(front.report)
        })
        .map_err(py_err)?;
    dict(py, report)
}

/// What a map of a sweep file finds per design: the best CVT, or a co-design.
pub enum MapOf<'a> {
    Cvt(&'a OptimizeRequest),
    CoDesign(&'a csea_commands::codesign::CoDesignRequest),
}

/// `csea.optimize(sweep=...)` and `csea.codesign(sweep=...)`: the map of the best CVT (or the
/// co-design) of every design of a sweep file (a path, or a shipped file's name), written to
/// `out` (default `results/NAME.optimize.parquet`, as the CLI) with its checkpoints, resumable;
/// the path written.
pub fn optimize_map(
    py: Python<'_>,
    req: MapOf,
    spec: &std::path::Path,
    threads: Option<usize>,
    (out, resume, force): (Option<PathBuf>, bool, bool),
) -> PyResult<String> {
    let stop = AtomicUsize::new(0);
    let run = || -> Result<String, Error> {
        // A file here, else a shipped file by name (its compiled copy, from any directory).
        let shipped = spec.to_str().and_then(crate::shipped_file).filter(|_| !spec.exists());
        let spec = match shipped {
            Some(s) => csea_grid::Spec::parse(s.path, s.text)?,
            None => csea_commands::designs::read_spec(spec)?,
        };
        let out = out.unwrap_or_else(|| {
            PathBuf::from("results").join(format!("{}.optimize.parquet", spec.name))
        });
        if out.exists() && !(force || resume) {
            return Err(Error::input(
                format!("{} exists", out.display()),
                "pass force=True to overwrite it (or resume=True to finish an interrupted run)",
            ));
        }
        let job = csea_commands::optimize::MapJob {
            out: &out,
            resume,
            force: force && !resume,
            stop: &stop,
        };
        let label = spec.file.clone();
        let quiet = &csea_sweep::NoProgress;
        let map = match req {
            MapOf::Cvt(r) => r.map(&spec, &label, threads, quiet, &engine(), &job)?,
            MapOf::CoDesign(r) => r.map(&spec, &label, threads, quiet, &engine(), &job)?,
        };
        csea_results::atomic::write(&out, &map.bytes)?;
        map.written()?;
        Ok(out.display().to_string())
    };
    crate::interruptible(py, &stop, run)?.map_err(py_err)
}
