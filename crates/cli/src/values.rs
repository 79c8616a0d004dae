//! Typed values of flags (clap value parsers): parsed once, never looked at as strings again.

use csea_results::Shard;

/// `--shard`: `I/N`, or the shard of a SLURM array task (`slurm`, `slurm/N` with N fixed).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShardArg {
    Index(Shard),
    Slurm(Option<u64>),
}

impl std::str::FromStr for ShardArg {
    type Err = String;

    fn from_str(text: &str) -> Result<ShardArg, String> {
        match text.strip_prefix("slurm") {
            Some("") => Ok(ShardArg::Slurm(None)),
            Some(n) => match n.strip_prefix('/').map(|n| n.trim().parse::<u64>()) {
                Some(Ok(n)) if n >= 1 => Ok(ShardArg::Slurm(Some(n))),
                _ => Err("expected slurm/N with a whole number N >= 1".into()),
            },
            None => text
                .parse()
                .map(ShardArg::Index)
                .map_err(|e: csea_results::ResultsError| e.to_string()),
        }
    }
}

/// `--constraint`: `v_max>=V` (m/s), `equal-stroke` or (shapes) `full-travel`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Constraint {
    /// `v_liftoff>=V` \[m/s\]: the take-off velocity `min-peak-force` must keep.
    MinV(f64),
    /// `peak_output_force<=F` \[N\]: the structure's limit.
    MaxForce(f64),
    EqualStroke,
    FullTravel,
}

impl std::str::FromStr for Constraint {
    type Err = String;

    fn from_str(text: &str) -> Result<Constraint, String> {
        let t: String = text.chars().filter(|c| !c.is_whitespace()).collect();
        match t.as_str() {
            "equal-stroke" => return Ok(Constraint::EqualStroke),
            "full-travel" => return Ok(Constraint::FullTravel),
            _ => {}
        }
        let allowed = "allowed: `v_liftoff>=V` (m/s), `peak_output_force<=F` (N), `equal-stroke`, \
                       `full-travel`";
        if let Some(v) = t.strip_prefix("v_liftoff>=") {
            return v
                .parse()
                .map(Constraint::MinV)
                .map_err(|_| "expected v_liftoff>=V with V a number in m/s".into());
        }
        if let Some(f) = t.strip_prefix("peak_output_force<=") {
            return f
                .parse()
                .map(Constraint::MaxForce)
                .map_err(|_| "expected peak_output_force<=F with F a number in N".into());
        }
        if t.starts_with("v_max>=") {
            return Err(format!(
                "the velocity to keep is the take-off velocity: write v_liftoff>=V; {allowed}"
            ));
        }
        Err(format!("unknown; {allowed}"))
    }
}

/// A count of at least 1 (threads).
pub fn at_least_one() -> clap::builder::RangedU64ValueParser<usize> {
    clap::builder::RangedU64ValueParser::<usize>::new().range(1..)
}

/// The parameter table shown after `--help` of the commands that take design flags.
pub fn parameter_help() -> String {
    format!(
        "Parameters (--set NAME=VALUE, sweep files, result columns):\n{}",
        csea_dynamics::markdown_table()
    )
}
