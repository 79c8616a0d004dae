//! Sweeps as SLURM job arrays: which shard a task computes (from the environment SLURM gives it)
//! and the batch scripts `csea slurm` writes. Pure: the caller reads the environment, writes the
//! files and runs `sbatch`.
//!
//! Layout of a cluster run directory `DIR` (see docs/sweeps.md, "Running on a cluster"):
//!
//! | path | what |
//! |---|---|
//! | `DIR/NAME.toml` | a copy of the sweep file, so that editing the original cannot split a run |
//! | `DIR/array.sbatch` | the job array: task I computes shard I of N into `DIR/shards/` |
//! | `DIR/merge.sbatch` | one task: `csea merge DIR/shards --out DIR/NAME.parquet` |
//! | `DIR/submit.sh` | submits both, the merge with `--dependency=afterok:<array job>` |
//! | `DIR/shards/` | `NAME.shard-IIIII-of-NNNNN.parquet`, one per task |
//! | `DIR/logs/` | `NAME-<job>_<task>.out`, `NAME-merge-<job>.out` |
//! | `DIR/NAME.parquet` | the merged results, byte for byte those of a one-machine run |

use std::path::Path;

use crate::error::SweepError;
use csea_results::Shard;

/// Which shard a SLURM array task computes.
///
/// `count`: the shard count fixed on the command line (`--shard slurm/N`), or `None` to take
/// `SLURM_ARRAY_TASK_COUNT` (`--shard slurm`). The index is `SLURM_ARRAY_TASK_ID`, so arrays
/// count from 0 (`--array=0-<N-1>`). With a fixed count a single task can be resubmitted on its
/// own (`sbatch --array=2 …`), where SLURM's own task count would be 1. `env` looks up a
/// variable.
pub fn slurm_shard(
    env: impl Fn(&str) -> Option<String>,
    count: Option<u64>,
) -> Result<Shard, SweepError> {
    let read = |name: &'static str| -> Result<u64, SweepError> {
        let text = env(name).ok_or(SweepError::SlurmUnset { name })?;
        text.trim().parse::<u64>().map_err(|_| SweepError::SlurmValue { name, value: text, min: 0 })
    };
    let index = read("SLURM_ARRAY_TASK_ID")?;
    let count = match count {
        Some(n) => n,
        None => read("SLURM_ARRAY_TASK_COUNT")?,
    };
    if count == 0 || index >= count {
        return Err(SweepError::SlurmTaskId { index, count });
    }
    Ok(Shard { index, count })
}

/// Threads for a SLURM task: `SLURM_CPUS_PER_TASK`, if set (`None` otherwise).
pub fn slurm_threads(env: impl Fn(&str) -> Option<String>) -> Result<Option<usize>, SweepError> {
    let Some(text) = env("SLURM_CPUS_PER_TASK") else { return Ok(None) };
    match text.trim().parse::<usize>() {
        Ok(n) if n >= 1 => Ok(Some(n)),
        _ => Err(SweepError::SlurmValue { name: "SLURM_CPUS_PER_TASK", value: text, min: 1 }),
    }
}

/// What `csea slurm` is asked for.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ArrayJob {
    /// The sweep's name (file names and job names).
    pub name: String,
    /// Array tasks = shards.
    pub tasks: u64,
    /// `--partition`, if any (otherwise the cluster's default).
    pub partition: Option<String>,
    /// `--time` in a SLURM time format, if any (otherwise the partition's default).
    pub time: Option<String>,
    /// CPUs per task (the threads each task runs).
    pub cpus_per_task: u64,
}

impl ArrayJob {
    /// Checks the job against a grid of `chunks` chunks: every task must get at least one chunk,
    /// and the partition and time must be something `sbatch` can take.
    pub fn validate(&self, chunks: u64) -> Result<(), SweepError> {
        let bad = |flag, value: String, allowed: String| {
            Err(SweepError::BadFlag { flag, value, allowed })
        };
        if self.tasks == 0 {
            return bad("tasks", "0".into(), "give at least 1".into());
        }
        if self.tasks > chunks {
            return bad(
                "tasks",
                self.tasks.to_string(),
                format!(
                    "the grid has {chunks} chunk(s) of {} designs, and a task computes whole \
                     chunks; give at most {chunks}",
                    csea_results::CHUNK_DESIGNS
                ),
            );
        }
        if self.cpus_per_task == 0 {
            return bad("cpus_per_task", "0".into(), "give at least 1".into());
        }
        if let Some(p) = &self.partition
            && (p.is_empty() || !p.chars().all(|c| c.is_ascii_alphanumeric() || "-_.,".contains(c)))
        {
            return bad(
                "partition",
                format!("{p:?}"),
                "a partition name is letters, digits, '-', '_', '.' (',' between several)".into(),
            );
        }
        if let Some(t) = &self.time
            && !valid_time(t)
        {
            return bad(
                "time",
                format!("{t:?}"),
                "use a SLURM time: MINUTES, MM:SS, HH:MM:SS, DAYS-HH, DAYS-HH:MM or DAYS-HH:MM:SS"
                    .into(),
            );
        }
        Ok(())
    }
}

/// SLURM's time formats: `M`, `M:S`, `H:M:S`, `D-H`, `D-H:M`, `D-H:M:S` (whole numbers).
fn valid_time(t: &str) -> bool {
    let num = |s: &str| !s.is_empty() && s.chars().all(|c| c.is_ascii_digit());
    let (days, rest) = match t.split_once('-') {
        Some((d, r)) => (Some(d), r),
        None => (None, t),
    };
    let parts: Vec<&str> = rest.split(':').collect();
    days.is_none_or(num) && parts.iter().all(|p| num(p)) && (1..=3).contains(&parts.len())
}

/// A path as one shell word (single-quoted unless it is plain).
fn sh(path: &Path) -> String {
    let s = path.to_string_lossy();
    if !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || "/._-+=:,@".contains(c)) {
        s.into_owned()
    } else {
        format!("'{}'", s.replace('\'', r"'\''"))
    }
}

/// The scripts of a cluster run in `dir` (absolute): `(array.sbatch, merge.sbatch, submit.sh)`.
/// `csea` is the absolute path of the binary the tasks run (on a file system the nodes share).
pub fn scripts(job: &ArrayJob, csea: &Path, dir: &Path, version: &str) -> (String, String, String) {
    let name = &job.name;
    let spec = dir.join(format!("{name}.toml"));
    let shards = dir.join("shards");
    let logs = dir.join("logs");
    let out = dir.join(format!("{name}.parquet"));
    let mut common = String::new();
    if let Some(p) = &job.partition {
        common.push_str(&format!("#SBATCH --partition={p}\n"));
    }
    if let Some(t) = &job.time {
        common.push_str(&format!("#SBATCH --time={t}\n"));
    }
    let n = job.tasks;
    let array = format!(
        "#!/bin/bash
# csea sweep \"{name}\" as a SLURM job array of {n} tasks (written by `csea slurm`, csea {version}).
# Task I computes shard I of {n} (whole chunks of designs) into {shards_d}/.
# A task that failed is rerun on its own, resuming its checkpoints:
#     sbatch --array=I {array_path}
# then the merge is submitted again:  sbatch {merge_path}
#SBATCH --job-name=csea-{name}
#SBATCH --array=0-{last}
#SBATCH --cpus-per-task={cpus}
#SBATCH --output={logs_d}/{name}-%A_%a.out
{common}set -euo pipefail
exec {csea} sweep {spec} --shard slurm/{n} --out {shards} --resume --quiet
",
        shards_d = shards.display(),
        array_path = sh(&dir.join("array.sbatch")),
        merge_path = sh(&dir.join("merge.sbatch")),
        last = n - 1,
        cpus = job.cpus_per_task,
        logs_d = logs.display(),
        csea = sh(csea),
        spec = sh(&spec),
        shards = sh(&shards),
    );
    let merge = format!(
        "#!/bin/bash
# Merges the {n} shards of csea sweep \"{name}\" into one results file (written by `csea slurm`,
# csea {version}). Submitted with --dependency=afterok:<array job>, it runs once every task has
# succeeded; `csea merge` names any shard that is missing.
#SBATCH --job-name=csea-{name}-merge
#SBATCH --cpus-per-task=1
#SBATCH --output={logs_d}/{name}-merge-%j.out
{common}set -euo pipefail
exec {csea} merge {shards} --out {out}
",
        logs_d = logs.display(),
        csea = sh(csea),
        shards = sh(&shards),
        out = sh(&out),
    );
    let submit = format!(
        "#!/bin/bash
# Submits the job array and the merge that waits for it (what `csea slurm --submit` does).
set -euo pipefail
array=$(sbatch --parsable {array})
array=${{array%%;*}}
merge=$(sbatch --parsable --dependency=afterok:$array {merge})
echo \"array job $array, merge job ${{merge%%;*}}\"
",
        array = sh(&dir.join("array.sbatch")),
        merge = sh(&dir.join("merge.sbatch")),
    );
    (array, merge, submit)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env<'a>(vars: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |k| vars.iter().find(|(n, _)| *n == k).map(|(_, v)| v.to_string())
    }

    #[test]
    fn the_task_id_and_count_name_the_shard() {
        let e = [("SLURM_ARRAY_TASK_ID", "2"), ("SLURM_ARRAY_TASK_COUNT", "4")];
        assert_eq!(slurm_shard(env(&e), None).unwrap(), Shard { index: 2, count: 4 });
        // A resubmitted single task: SLURM says 1 task, the fixed count says 4.
        let e = [("SLURM_ARRAY_TASK_ID", "2"), ("SLURM_ARRAY_TASK_COUNT", "1")];
        assert_eq!(slurm_shard(env(&e), Some(4)).unwrap(), Shard { index: 2, count: 4 });
        assert!(slurm_shard(env(&e), None).unwrap_err().to_string().contains("slurm/N"));
    }

    #[test]
    fn missing_or_bad_variables_are_named() {
        let err = slurm_shard(env(&[]), None).unwrap_err().to_string();
        assert!(err.contains("SLURM_ARRAY_TASK_ID is not set"), "{err}");
        let e = [("SLURM_ARRAY_TASK_ID", "1")];
        let err = slurm_shard(env(&e), None).unwrap_err().to_string();
        assert!(err.contains("SLURM_ARRAY_TASK_COUNT is not set"), "{err}");
        let e = [("SLURM_ARRAY_TASK_ID", "x"), ("SLURM_ARRAY_TASK_COUNT", "4")];
        assert!(slurm_shard(env(&e), None).unwrap_err().to_string().contains("\"x\""));
        assert_eq!(slurm_threads(env(&[("SLURM_CPUS_PER_TASK", "3")])).unwrap(), Some(3));
        assert_eq!(slurm_threads(env(&[])).unwrap(), None);
        assert!(slurm_threads(env(&[("SLURM_CPUS_PER_TASK", "0")])).is_err());
    }

    #[test]
    fn jobs_are_checked_before_anything_is_written() {
        let job = ArrayJob {
            name: "s".into(),
            tasks: 4,
            partition: Some("debug".into()),
            time: Some("1-02:00:00".into()),
            cpus_per_task: 2,
        };
        assert!(job.validate(4).is_ok());
        assert!(job.validate(3).unwrap_err().to_string().contains("at most 3"));
        for t in ["10", "10:00", "1:00:00", "2-3", "2-3:00", "2-3:00:00"] {
            assert!(ArrayJob { time: Some(t.into()), ..job.clone() }.validate(4).is_ok(), "{t}");
        }
        for t in ["", "1h", "1:2:3:4", "-1", "a-1"] {
            assert!(ArrayJob { time: Some(t.into()), ..job.clone() }.validate(4).is_err(), "{t}");
        }
        assert!(ArrayJob { partition: Some("a b".into()), ..job.clone() }.validate(4).is_err());
        assert!(ArrayJob { tasks: 0, ..job.clone() }.validate(4).is_err());
    }

    #[test]
    fn scripts_name_every_path_and_option() {
        let job = ArrayJob {
            name: "fig5".into(),
            tasks: 4,
            partition: Some("short".into()),
            time: Some("30".into()),
            cpus_per_task: 8,
        };
        let (array, merge, submit) =
            scripts(&job, Path::new("/opt/csea"), Path::new("/work/my run"), "0.1.0");
        assert!(array.contains("#SBATCH --array=0-3\n"));
        assert!(array.contains("#SBATCH --cpus-per-task=8\n"));
        assert!(array.contains("#SBATCH --partition=short\n#SBATCH --time=30\n"));
        assert!(array.contains(
            "exec /opt/csea sweep '/work/my run/fig5.toml' --shard slurm/4 --out '/work/my run/shards' --resume --quiet"
        ));
        assert!(merge.contains(
            "exec /opt/csea merge '/work/my run/shards' --out '/work/my run/fig5.parquet'"
        ));
        assert!(submit.contains("--dependency=afterok:$array '/work/my run/merge.sbatch'"));
    }
}
