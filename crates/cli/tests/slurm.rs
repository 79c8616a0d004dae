//! `csea slurm` on a real one-node SLURM cluster started here: munged, slurmctld and slurmd (Debian's
//! `slurm-wlm` and `munge`, which `.ci/run` installs), on non-default ports, with all state in a
//! temporary directory, all run as root. A 4-task array and its merge job must write exactly the
//! table a one-process run writes; a lost shard is recomputed by resubmitting just its index.
//!
//! Skipped, with the reason printed, where the daemons are not installed or we are not root.
//! Every daemon started is stopped by its pid when the test ends, pass or fail.

use std::fs;
use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const CSEA: &str = env!("CARGO_BIN_EXE_csea");

/// 2 × 130 × 130 = 33,800 designs: 5 chunks of 8192, so 4 tasks get 1 or 2 chunks each.
const SPEC: &str = r#"
name = "cluster"
[base]
horizon = 0.2
dt = 1e-3
[axes]
transmission = { values = ["cvt", "sea"] }
m2 = { spacing = "geometric", from = 0.001, to = 0.1, points = 130 }
km = { spacing = "linear", from = 0.0, to = 5.0, points = 130 }
"#;

fn on_path(program: &str) -> bool {
    std::env::var_os("PATH")
        .is_some_and(|paths| std::env::split_paths(&paths).any(|p| p.join(program).is_file()))
}

fn why_skip() -> Option<String> {
    for p in ["munged", "slurmctld", "slurmd", "sbatch", "squeue", "sinfo"] {
        if !on_path(p) && !Path::new("/usr/sbin").join(p).is_file() {
            return Some(format!("{p} is not installed (apt-get install slurm-wlm munge)"));
        }
    }
    let uid = Command::new("id").arg("-u").output().ok()?;
    if String::from_utf8_lossy(&uid.stdout).trim() != "0" {
        return Some("the one-node cluster needs root (slurmd runs jobs as their users)".into());
    }
    None
}

fn program(name: &str) -> PathBuf {
    let sbin = Path::new("/usr/sbin").join(name);
    if sbin.is_file() { sbin } else { PathBuf::from(name) }
}

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

/// The daemons of the cluster; dropping it kills each one by its pid and waits for it.
struct Cluster {
    daemons: Vec<(String, Child)>,
    conf: PathBuf,
    dir: PathBuf,
}

impl Drop for Cluster {
    fn drop(&mut self) {
        for (name, child) in self.daemons.iter_mut().rev() {
            let _ = Command::new("kill").arg(child.id().to_string()).status();
            let t0 = Instant::now();
            while t0.elapsed() < Duration::from_secs(10) {
                if child.try_wait().ok().flatten().is_some() {
                    break;
                }
                std::thread::sleep(Duration::from_millis(100));
            }
            if child.try_wait().ok().flatten().is_none() {
                let _ = child.kill();
                let _ = child.wait();
                eprintln!("{name} (pid {}) needed SIGKILL", child.id());
            }
        }
    }
}

impl Cluster {
    fn command(&self, name: &str) -> Command {
        let mut c = Command::new(program(name));
        c.env("SLURM_CONF", &self.conf);
        c
    }

    fn spawn(&mut self, name: &str, args: &[&str]) {
        let log = fs::File::create(self.dir.join(format!("{name}.stderr"))).unwrap();
        let child = self
            .command(name)
            .args(args)
            .stdout(Stdio::null())
            .stderr(log)
            .spawn()
            .unwrap_or_else(|e| panic!("starting {name}: {e}"));
        self.daemons.push((name.to_string(), child));
    }

    /// Waits for `done`, failing with the daemons' logs after `secs`.
    fn wait_for(&self, what: &str, secs: u64, mut done: impl FnMut() -> bool) {
        let t0 = Instant::now();
        while !done() {
            if t0.elapsed() > Duration::from_secs(secs) {
                let mut logs = String::new();
                for f in ["munged.stderr", "slurmctld.log", "slurmd.log", "slurmctld.stderr"] {
                    let text = fs::read_to_string(self.dir.join(f)).unwrap_or_default();
                    let tail: Vec<&str> = text.lines().rev().take(15).collect();
                    logs.push_str(&format!(
                        "--- {f}\n{}\n",
                        tail.into_iter().rev().collect::<Vec<_>>().join("\n")
                    ));
                }
                panic!("timed out after {secs} s waiting for {what}\n{logs}");
            }
            std::thread::sleep(Duration::from_millis(250));
        }
    }

    fn queue_empty(&self) -> bool {
        let out = self.command("squeue").args(["-h", "-o", "%i %T %r"]).output().unwrap();
        out.status.success() && String::from_utf8_lossy(&out.stdout).trim().is_empty()
    }

    fn start(dir: &Path) -> Cluster {
        use std::os::unix::fs::PermissionsExt;
        fs::create_dir_all(dir).unwrap();
        fs::set_permissions(dir, fs::Permissions::from_mode(0o755)).unwrap();
        for d in ["munge", "state", "spool"] {
            fs::create_dir_all(dir.join(d)).unwrap();
            fs::set_permissions(dir.join(d), fs::Permissions::from_mode(0o755)).unwrap();
        }
        // A key for this cluster only.
        let key: Vec<u8> =
            (0..128u32).map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8).collect();
        let key_path = dir.join("munge/munge.key");
        fs::write(&key_path, key).unwrap();
        fs::set_permissions(&key_path, fs::Permissions::from_mode(0o600)).unwrap();
        let socket = dir.join("munge/munge.socket");
        let host = String::from_utf8(Command::new("hostname").arg("-s").output().unwrap().stdout)
            .unwrap()
            .trim()
            .to_string();
        let (ctld_port, slurmd_port) = (free_port(), free_port());
        let d = dir.display();
        let conf = format!(
            "ClusterName=cseatest\nSlurmctldHost={host}(127.0.0.1)\nSlurmctldPort={ctld_port}\n\
             SlurmdPort={slurmd_port}\nAuthType=auth/munge\nAuthInfo=socket={socket}\n\
             CredType=cred/munge\nSlurmUser=root\nSlurmdUser=root\nStateSaveLocation={d}/state\n\
             SlurmdSpoolDir={d}/spool\nSlurmctldPidFile={d}/slurmctld.pid\n\
             SlurmdPidFile={d}/slurmd.pid\nSlurmctldLogFile={d}/slurmctld.log\n\
             SlurmdLogFile={d}/slurmd.log\nProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\n\
             SwitchType=switch/none\nMpiDefault=none\nReturnToService=2\n\
             SchedulerType=sched/builtin\nSelectType=select/cons_tres\n\
             SelectTypeParameters=CR_Core\nJobCompType=jobcomp/none\n\
             AccountingStorageType=accounting_storage/none\nJobAcctGatherType=jobacct_gather/none\n\
             MinJobAge=2\n\
             NodeName={host} NodeAddr=127.0.0.1 CPUs=2 RealMemory=500 State=UNKNOWN\n\
             PartitionName=debug Nodes={host} Default=YES MaxTime=INFINITE State=UP\n",
            socket = socket.display()
        );
        let conf_path = dir.join("slurm.conf");
        fs::write(&conf_path, conf).unwrap();
        let mut c =
            Cluster { daemons: Vec::new(), conf: conf_path.clone(), dir: dir.to_path_buf() };
        let s = |p: &Path| p.display().to_string();
        c.spawn(
            "munged",
            &[
                "-F",
                "-f",
                &format!("--socket={}", s(&socket)),
                &format!("--key-file={}", s(&key_path)),
                &format!("--log-file={}", s(&dir.join("munged.log"))),
                &format!("--pid-file={}", s(&dir.join("munge/munged.pid"))),
                &format!("--seed-file={}", s(&dir.join("munge/seed"))),
            ],
        );
        c.wait_for("the munge socket", 20, || socket.exists());
        c.spawn("slurmctld", &["-D", "-f", &s(&conf_path)]);
        c.spawn("slurmd", &["-D", "-f", &s(&conf_path), "-N", &host]);
        c.wait_for("the node to be idle", 60, || {
            let out = c.command("sinfo").args(["-h", "-o", "%t"]).output();
            out.is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "idle")
        });
        c
    }
}

#[test]
fn a_job_array_and_its_merge_write_the_one_process_table() {
    if let Some(reason) = why_skip() {
        eprintln!("SKIPPED a_job_array_and_its_merge_write_the_one_process_table: {reason}");
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let cluster = Cluster::start(&dir.join("cluster"));
    let spec = dir.join("cluster.toml");
    fs::write(&spec, SPEC).unwrap();
    let run = dir.join("run");

    let out = cluster
        .command(CSEA)
        .arg("slurm")
        .arg(&spec)
        .args(["--tasks", "4", "--cpus-per-task", "1", "--time", "10", "--submit", "--out"])
        .arg(&run)
        .output()
        .unwrap();
    assert!(out.status.success(), "csea slurm: {}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.starts_with("array job "), "{stdout}");
    let merged = run.join("cluster.parquet");
    cluster.wait_for("the merged table", 180, || merged.exists() && cluster.queue_empty());

    // The one-process run of the same sweep file.
    let one = dir.join("one.parquet");
    let status = Command::new(CSEA)
        .arg("sweep")
        .arg(&spec)
        .arg("--out")
        .arg(&one)
        .arg("--quiet")
        .status()
        .unwrap();
    assert!(status.success());
    let reference = fs::read(&one).unwrap();
    assert_eq!(fs::read(&merged).unwrap(), reference, "merged array = one-process table");
    let logs: Vec<_> = fs::read_dir(run.join("logs")).unwrap().collect();
    assert_eq!(logs.len(), 5, "one log per array task and one for the merge");

    // A lost shard: merge names it; resubmitting just that index recomputes it.
    let lost = run.join("shards/cluster.shard-00002-of-00004.parquet");
    fs::remove_file(&lost).unwrap();
    fs::remove_file(&merged).unwrap();
    let out = Command::new(CSEA)
        .arg("merge")
        .arg(run.join("shards"))
        .arg("--out")
        .arg(&merged)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("missing shard(s) 2/4 of 4"), "{err}");
    let status = cluster
        .command("sbatch")
        .args(["--array=2"])
        .arg(run.join("array.sbatch"))
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert!(status.success());
    cluster.wait_for("the resubmitted task", 120, || lost.exists() && cluster.queue_empty());
    let status = cluster
        .command("sbatch")
        .arg(run.join("merge.sbatch"))
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert!(status.success());
    cluster.wait_for("the second merge", 120, || merged.exists() && cluster.queue_empty());
    assert_eq!(fs::read(&merged).unwrap(), reference, "after the rerun of shard 2");
    drop(cluster);
}

#[test]
fn shard_slurm_outside_a_job_array_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("cluster.toml");
    fs::write(&spec, SPEC).unwrap();
    let out = Command::new(CSEA)
        .arg("sweep")
        .arg(&spec)
        .args(["--shard", "slurm", "--out"])
        .arg(tmp.path().join("shards"))
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("SLURM_ARRAY_TASK_COUNT")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("SLURM_ARRAY_TASK_ID is not set"), "{err}");
    assert!(!tmp.path().join("shards").exists(), "nothing written");

    // Inside an array task, exactly what --shard I/N writes.
    let run = |shard: &str, env: &[(&str, &str)], out: &Path| {
        let mut c = Command::new(CSEA);
        c.arg("sweep").arg(&spec).args(["--shard", shard, "--quiet", "--out"]).arg(out);
        for (k, v) in env {
            c.env(k, v);
        }
        assert!(c.status().unwrap().success());
    };
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    run(
        "slurm",
        &[
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
            ("SLURM_CPUS_PER_TASK", "1"),
        ],
        &a,
    );
    run("3/4", &[], &b);
    let name = "cluster.shard-00003-of-00004.parquet";
    assert_eq!(fs::read(a.join(name)).unwrap(), fs::read(b.join(name)).unwrap());
}

#[test]
fn slurm_scripts_are_written_and_bad_jobs_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("cluster.toml");
    fs::write(&spec, SPEC).unwrap();
    let run = tmp.path().join("run");
    let csea = |args: &[&str]| {
        Command::new(CSEA)
            .arg("slurm")
            .arg(&spec)
            .args(args)
            .arg("--out")
            .arg(&run)
            .output()
            .unwrap()
    };
    for (args, says) in [
        (&["--tasks", "6"][..], "give at most 5"),
        (&["--tasks", "2", "--time", "1h"][..], "time = \"1h\""),
        (&["--tasks", "2", "--cpus-per-task", "0"][..], "cpus_per_task = 0"),
    ] {
        let out = csea(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(String::from_utf8_lossy(&out.stderr).contains(says), "{args:?}");
        assert!(!run.exists(), "nothing written for {args:?}");
    }
    let out = csea(&["--tasks", "3", "--partition", "short", "--cpus-per-task", "2"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let array = fs::read_to_string(run.join("array.sbatch")).unwrap();
    assert!(
        array.contains("#SBATCH --array=0-2\n") && array.contains("#SBATCH --partition=short\n")
    );
    assert!(array.contains("--shard slurm/3"));
    assert_eq!(fs::read_to_string(run.join("cluster.toml")).unwrap(), SPEC, "the spec is copied");
    assert!(run.join("merge.sbatch").is_file() && run.join("submit.sh").is_file());
    // An existing run directory's scripts are not rewritten without --force.
    let again = csea(&["--tasks", "3"]);
    assert_eq!(again.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&again.stderr).contains("--force"));
}
