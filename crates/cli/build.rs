// Records the git commit of the source tree, for the provenance of every results file. The
// Python package's native module includes this same script (`python/build.rs`).

use std::process::Command;

/// What `git ARGS` prints, trimmed, where git runs and answers.
fn git(args: &[&str]) -> Option<String> {
    Command::new("git")
        .args(args)
        .output()
        .ok()
        .filter(|o| o.status.success())
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
}

fn main() {
    if let Some(c) = git(&["rev-parse", "HEAD"]) {
        println!("cargo:rustc-env=CSEA_GIT_COMMIT={c}");
    }
    // Rebuild when the checked-out commit moves.
    if let Some(dir) = git(&["rev-parse", "--absolute-git-dir"]) {
        for path in ["HEAD", "refs/heads", "packed-refs"] {
            println!("cargo:rerun-if-changed={dir}/{path}");
        }
    }
}
