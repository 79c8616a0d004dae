//! `csea reproduce`: runs the paper study (`csea_paper::paper`) and writes what it returns.

use std::path::Path;
use std::time::Instant;

use csea_grid::Spec;
use csea_paper::paper::{Inputs, STAGES, reproduce as study};
use csea_study::Error;

use crate::output::{Result, engine, write, write_all};
use csea_sweep::progress::progress;

/// A sweep file the study needs: the file, or where a shipped file's path is given and no such
/// file is here, the copy compiled into the binary (so `csea reproduce` runs from anywhere).
fn read(path: &Path, flag: &str, default: &str) -> Result<Spec> {
    let shipped = path.to_str().and_then(csea_grid::shipped::find);
    if let (false, Some(s)) = (path.exists(), shipped) {
        return Ok(Spec::parse(s.path, s.text)?);
    }
    Spec::read(path).map_err(|source| Error::StudySpec {
        source,
        hint: format!("pass {flag} FILE (the default is the shipped {default})"),
    })
}

pub fn reproduce(
    out: &Path,
    spec_path: &Path,
    optimize_path: &Path,
    families: &[std::path::PathBuf],
    sensitivity_path: &Path,
) -> Result<()> {
    let start = Instant::now();
    let stage = |n: usize, what: &str| {
        eprintln!("[{n}/{STAGES} {:>5.1} s] {what}", start.elapsed().as_secs_f64());
    };
    let bar = progress("optimize", false);
    let inputs = Inputs {
        out_label: out.display().to_string(),
        spec: read(spec_path, "--spec", "sweeps/fig5.toml")?,
        spec_label: spec_path.display().to_string(),
        optimize_spec: read(optimize_path, "--optimize-spec", "sweeps/fig5_optimize.toml")?,
        optimize_label: optimize_path.display().to_string(),
        families: families
            .iter()
            .map(|p| {
                Ok((
                    read(p, "--families", "sweeps/crossover_spring.toml")?,
                    p.display().to_string(),
                ))
            })
            .collect::<Result<_>>()?,
        sensitivity: (
            read(sensitivity_path, "--sensitivity-spec", "sweeps/sensitivity.toml")?,
            sensitivity_path.display().to_string(),
        ),
        engine: engine(),
        stage: &stage,
        progress: bar.as_ref(),
    };
    let done = study(&inputs)?;
    drop(bar);
    write_all(out, &done.artefacts)?;
    write(&out.join("REPORT.md"), csea_report::render(&done.sections).as_bytes())?;
    eprintln!(
        "done in {:.1} s: {}",
        start.elapsed().as_secs_f64(),
        out.join("REPORT.md").display()
    );
    Ok(())
}
