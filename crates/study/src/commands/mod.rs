//! The commands' compositions above the analyses: what `csea fit` computes and prints
//! ([`fit`]), for the CLI and the Python package alike.

pub mod fit;
