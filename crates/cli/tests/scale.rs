//! Reliability at scale, 10^7 designs (in a test binary of its own, so no other test shares its
//! memory): `csea merge` of two shards gives the one-process file byte for byte, and `csea info`
//! reads the 10^7-row file in at most 256 MiB. The times are printed, not asserted: the merge's
//! share of the shards' time is measured by `csea bench` (`shards.merge_over_shards`).

use std::path::Path;
use std::process::{Command as Process, Stdio};
use std::time::Instant;

use assert_cmd::cargo::cargo_bin;

/// 2 × 2,000 × 2,500 = 10^7 designs of the paper's model (its dt and horizon).
const TEN_MILLION: &str = r#"name = "big"
[axes]
transmission = { values = ["cvt", "sea"] }
m2 = { spacing = "geometric", from = 0.001, to = 0.1, points = 2000 }
km = { spacing = "geometric", from = 0.01, to = 5.0, points = 2500 }
"#;

/// Runs `csea ARGS…` to its end: its wall-clock seconds and its peak resident memory in KiB
/// (`wait4`'s rusage of this one child).
fn measured(args: &[&std::ffi::OsStr]) -> (f64, i64) {
    let (wall, kib, _) = measured_cpu(args);
    (wall, kib)
}

/// [`measured`], and the child's user CPU seconds.
fn measured_cpu(args: &[&std::ffi::OsStr]) -> (f64, i64, f64) {
    let t0 = Instant::now();
    // Reaped by wait4 below (std's wait would not report the child's rusage).
    #[allow(clippy::zombie_processes)]
    let child = Process::new(cargo_bin("csea")).args(args).stdout(Stdio::null()).spawn().unwrap();
    let mut status = 0;
    // SAFETY: an all-zero rusage is a valid value of the plain C struct wait4 fills in.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: wait4 on our own child's pid, with pointers to live locals.
    let pid = unsafe { libc::wait4(child.id() as i32, &mut status, 0, &mut usage) };
    assert_eq!(pid, child.id() as i32);
    assert!(libc::WIFEXITED(status) && libc::WEXITSTATUS(status) == 0, "csea {args:?}: {status}");
    let user = usage.ru_utime.tv_sec as f64 + usage.ru_utime.tv_usec as f64 * 1e-6;
    (t0.elapsed().as_secs_f64(), usage.ru_maxrss, user)
}

#[test]
fn ten_million_designs_info_in_bounded_memory_and_merged_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("big.toml");
    std::fs::write(&spec, TEN_MILLION).unwrap();
    let (shards, one) = (dir.path().join("shards"), dir.path().join("one.parquet"));
    let os = |s: &'static str| std::ffi::OsStr::new(s);
    let (mut compute, mut compute_user) = (0.0, 0.0);
    for shard in ["0/2", "1/2"] {
        let args = [os("sweep"), spec.as_os_str(), os("--out"), shards.as_os_str()];
        let (wall, _, user) =
            measured_cpu(&[&args[..], &[os("--shard"), os(shard), os("--quiet")]].concat());
        (compute, compute_user) = (compute + wall, compute_user + user);
    }
    // The shards' bytes reach the disk before the merge is timed: their write-back is their cost
    // (on this project's VM it otherwise lands in the merge's sync, doubling or tripling it).
    // SAFETY: sync(2) takes no arguments and cannot fail.
    unsafe { libc::sync() };
    let merged = dir.path().join("merged.parquet");
    let (merge, _, merge_user) =
        measured_cpu(&[os("merge"), shards.as_os_str(), os("--out"), merged.as_os_str()]);
    eprintln!(
        "shards {compute:.2} s, merge {merge:.2} s ({:.1}%); user CPU: shards {compute_user:.2} s, \
         merge {merge_user:.2} s ({:.1}%)",
        100.0 * merge / compute,
        100.0 * merge_user / compute_user
    );
    // Before this process reads anything large: a child's peak memory starts from its parent's.
    let (_, kib) = measured(&[os("info"), merged.as_os_str()]);
    eprintln!("csea info: {} MiB peak", kib / 1024);
    assert!(kib <= 256 * 1024, "csea info of 10^7 rows peaked at {} MiB", kib / 1024);
    measured(&[os("sweep"), spec.as_os_str(), os("--out"), one.as_os_str(), os("--quiet")]);
    assert!(same_bytes(&merged, &one), "the merged file differs from the one-process file");
}

/// Whether two files hold the same bytes (read a MiB at a time).
fn same_bytes(a: &Path, b: &Path) -> bool {
    use std::io::Read;
    let open = |p: &Path| std::io::BufReader::new(std::fs::File::open(p).unwrap());
    let (mut a, mut b) = (open(a), open(b));
    let (mut x, mut y) = (vec![0u8; 1 << 20], vec![0u8; 1 << 20]);
    loop {
        let n = a.read(&mut x).unwrap();
        if n == 0 {
            return b.read(&mut y).unwrap() == 0;
        }
        if b.read_exact(&mut y[..n]).is_err() || x[..n] != y[..n] {
            return false;
        }
    }
}
