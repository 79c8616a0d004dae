//! The git commit of the source tree, for the provenance of the files a sweep writes: the CLI's
//! build script, shared.

include!("../crates/cli/build.rs");
