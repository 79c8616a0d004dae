//! `csea slurm`: a sweep as a SLURM job array plus a dependent merge job (layout in
//! `csea_sweep::cluster`).

use std::path::{Path, PathBuf};
use std::process::Command;

use csea_results::CHUNK_DESIGNS;
use csea_study::Error;
use csea_sweep::cluster::{ArrayJob, scripts};

use crate::args::SlurmArgs;
use crate::output::{Result, write};

fn io(action: &'static str, path: &Path) -> impl FnOnce(std::io::Error) -> Error {
    Error::io(action, path)
}

pub fn slurm(args: &SlurmArgs) -> Result<()> {
    let spec = csea_commands::designs::read_spec(&args.spec)?;
    let job = ArrayJob {
        name: spec.name.clone(),
        tasks: args.tasks,
        partition: args.partition.clone(),
        time: args.time.clone(),
        cpus_per_task: args.cpus_per_task,
    };
    job.validate(spec.grid().len().div_ceil(CHUNK_DESIGNS))?;
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("results").join(format!("{}.slurm", spec.name)));
    let array_path = dir.join("array.sbatch");
    if array_path.exists() && !args.force {
        return Err(Error::input(
            format!("{} exists", array_path.display()),
            format!(
                "pass --force to rewrite the scripts (shards already in {} are kept)",
                dir.join("shards").display()
            ),
        ));
    }
    if args.submit {
        which("sbatch")?;
    }
    for d in [dir.clone(), dir.join("shards"), dir.join("logs")] {
        std::fs::create_dir_all(&d).map_err(io("creating", &d))?;
    }
    let dir = dir.canonicalize().map_err(io("resolving", &dir))?;
    let csea = std::env::current_exe().map_err(io("finding the csea binary", Path::new("csea")))?;
    let (array, merge, submit) = scripts(&job, &csea, &dir, env!("CARGO_PKG_VERSION"));
    write(&dir.join(format!("{}.toml", spec.name)), spec.text.as_bytes())?;
    write(&dir.join("array.sbatch"), array.as_bytes())?;
    write(&dir.join("merge.sbatch"), merge.as_bytes())?;
    write(&dir.join("submit.sh"), submit.as_bytes())?;
    executable(&dir.join("submit.sh"))?;
    eprintln!(
        "wrote {}/{{array.sbatch, merge.sbatch, submit.sh, {}.toml}}: {} tasks over {} designs",
        dir.display(),
        spec.name,
        job.tasks,
        spec.grid().len()
    );
    if !args.submit {
        eprintln!("submit with: bash {}", dir.join("submit.sh").display());
        return Ok(());
    }
    let array_id = sbatch(&[], &dir.join("array.sbatch"))?;
    let merge_id =
        sbatch(&[format!("--dependency=afterok:{array_id}")], &dir.join("merge.sbatch"))?;
    println!("array job {array_id} ({} tasks), merge job {merge_id}", job.tasks);
    eprintln!(
        "results: {} once the merge job finishes; logs in {}",
        dir.join(format!("{}.parquet", spec.name)).display(),
        dir.join("logs").display()
    );
    Ok(())
}

/// Fails with a clear message when `program` is not on PATH.
fn which(program: &str) -> Result<()> {
    let found = std::env::var_os("PATH")
        .is_some_and(|paths| std::env::split_paths(&paths).any(|p| p.join(program).is_file()));
    if found {
        Ok(())
    } else {
        Err(Error::input(
            format!("--submit: {program} is not on PATH"),
            "run this on a SLURM login node, or leave out --submit and submit the scripts yourself",
        ))
    }
}

/// `sbatch --parsable [extra] script`: the job id.
fn sbatch(extra: &[String], script: &Path) -> Result<String> {
    let out = Command::new("sbatch")
        .arg("--parsable")
        .args(extra)
        .arg(script)
        .output()
        .map_err(io("running sbatch on", script))?;
    let failed = |what: String| io("submitting", script)(std::io::Error::other(what));
    if !out.status.success() {
        let stderr = String::from_utf8_lossy(&out.stderr).trim().to_string();
        return Err(failed(format!("sbatch failed ({}): {stderr}", out.status)));
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let id = text.trim().split(';').next().unwrap_or("").to_string();
    if id.is_empty() || !id.chars().all(|c| c.is_ascii_digit()) {
        return Err(failed(format!("sbatch printed {:?}, not a job id", text.trim())));
    }
    Ok(id)
}

#[cfg(unix)]
fn executable(path: &Path) -> Result<()> {
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o755))
        .map_err(io("making executable", path))
}

#[cfg(not(unix))]
fn executable(_path: &Path) -> Result<()> {
    Ok(())
}
