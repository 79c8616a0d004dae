//! The sweep files shipped in `sweeps/`, compiled into the binary: `csea reproduce` finds its
//! defaults anywhere, and this is the one list of them, with what each is for (the README's list
//! is tested against it; the files stay the readable copies, tested equal).

/// One shipped sweep file: its path in the repository, its text and what it is for.
#[derive(Debug, Clone, Copy)]
pub struct Shipped {
    pub path: &'static str,
    pub text: &'static str,
    pub purpose: &'static str,
}

macro_rules! shipped {
    ($($file:literal: $purpose:literal;)*) => {
        /// Every shipped sweep file, in the README's order.
        pub const SWEEPS: &[Shipped] = &[$(Shipped {
            path: concat!("sweeps/", $file),
            text: include_str!(concat!("../../../sweeps/", $file)),
            purpose: $purpose,
        },)*];
    };
}

shipped! {
    "table1.toml": "the paper's four strokes: Table I and Simulation 2, C-SEA and SEA";
    "fig5.toml": "the paper's Fig. 5 grid (50 × 50 motors, both transmissions; a 0.2 s horizon, this engine's choice, makes the km = 5 edge fail): `csea reproduce`'s sweep";
    "fig5_fine.toml": "Fig. 5 at 500 × 500 (500,000 designs): the cluster example";
    "fig5_optimize.toml": "25 × 25 motors of the Fig. 5 ranges: the best CVT and the best shape per motor (`csea optimize --sweep`, `csea reproduce`)";
    "fig5_fair.toml": "the same 25 × 25 motors as C-SEA and SEA: a fair comparison, each design's own parameters tuned (`csea optimize --vary … --sweep`)";
    "crossover_spring.toml": "Fig. 5's grid at five spring constants: how the crossover moves with k (`csea reproduce`)";
    "crossover_body_mass.toml": "Fig. 5's grid at five body masses: how the crossover moves with M (`csea reproduce`)";
    "crossover_stroke.toml": "Fig. 5's grid at three strokes, the paper's design criteria derived per design (`[derived]`; `csea reproduce`)";
    "crossover_efficiency.toml": "Fig. 5's grid at six CVT efficiencies (1 to 0.85): how the crossover moves with the CVT's losses (`csea reproduce`)";
    "crossover_force_limit.toml": "Fig. 5's grid with no force limit and at 0.9, 0.75, 0.6 × F0: how the crossover moves with a current limit (`csea reproduce`)";
    "sensitivity.toml": "a Saltelli sample of six parameters around the paper's design and a real actuator's CVT efficiency and force limit, C-SEA and SEA: what matters for the jump (`[sample]`; `csea sensitivity`, `csea reproduce`)";
    "cvt_slope.toml": "the CVT slope R from −10 to 9.9 over the motors: how bending the ratio changes v_max";
    "cvt_knots.toml": "a 4-knot CVT profile with its third knot as an axis (docs/profiles.md)";
    "motors.toml": "motors given by datasheet values (`[variables]` read from the illustrative table `sweeps/motors.csv`, docs/motors.md), C-SEA and SEA";
}

/// The shipped file at `path` (as the defaults name them, e.g. `sweeps/fig5.toml`).
pub fn find(path: &str) -> Option<&'static Shipped> {
    SWEEPS.iter().find(|s| s.path == path)
}

/// The README's list of the shipped sweep files.
pub fn markdown_list() -> String {
    SWEEPS.iter().map(|s| format!("- `{}`: {}\n", s.path, s.purpose)).collect()
}
