//! The gearbox between the spring and the end-effector (paper eqs. 1–4).
//!
//! The integrator's state holds the body (= end-effector) position x_out; the gearbox input x_in
//! follows from inverting eq. 4. For the SEA, x_in = x_out and Gr = 1.

use std::fmt;

use serde::{Deserialize, Serialize};

use crate::ParamError;

/// What sits between the spring and the end-effector.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Transmission {
    /// A continuously variable transmission, Gr(x_in) = G0 − R·x_in (paper eq. 2): the C-SEA.
    Cvt,
    /// No gearbox: x_in = x_out, Gr = 1 (the regular SEA).
    Sea,
}

impl Transmission {
    /// The name used on the command line, in sweep files and in result columns.
    pub fn name(self) -> &'static str {
        match self {
            Transmission::Cvt => "cvt",
            Transmission::Sea => "sea",
        }
    }

    /// Parses `cvt` or `sea`.
    pub fn parse(s: &str) -> Result<Self, ParamError> {
        match s {
            "cvt" => Ok(Transmission::Cvt),
            "sea" => Ok(Transmission::Sea),
            other => Err(ParamError::Invalid {
                name: "transmission",
                value: other.to_string(),
                allowed: "`cvt` or `sea`".to_string(),
            }),
        }
    }
}

impl fmt::Display for Transmission {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The gearbox at one output position: input displacement and gear ratio.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gearing {
    /// Gearbox input displacement x_in \[m\].
    pub x_in: f64,
    /// Gear ratio Gr = dx_out/dx_in \[-\] (eq. 2); the mechanical advantage is 1/Gr (eq. 3).
    pub gr: f64,
}

/// Input displacement and gear ratio at output displacement `x_out` \[m\].
///
/// CVT: eq. 4, x_out = G0·x_in − ½·R·x_in², inverted on its smaller root in the cancellation-free
/// form x_in = 2·x_out / (G0 + s) with s = sqrt(G0² − 2·R·x_out). This covers R = 0 (a constant
/// ratio G0, no division by R) and R < 0 (a ratio rising along the stroke). The gear ratio of
/// eq. 2 at that x_in, G0 − R·x_in, equals s exactly in real arithmetic; s is used because it has
/// no cancellation as Gr approaches zero near the critical slope.
///
/// Past the CVT's range (G0² < 2·R·x_out) the result is NaN: the caller keeps x_out inside it.
#[inline(always)]
pub fn gearing(transmission: Transmission, g0: f64, r: f64, x_out: f64) -> Gearing {
    match transmission {
        Transmission::Sea => Gearing { x_in: x_out, gr: 1.0 },
        Transmission::Cvt => {
            let s = (g0 * g0 - 2.0 * r * x_out).sqrt();
            Gearing { x_in: 2.0 * x_out / (g0 + s), gr: s }
        }
    }
}

/// Most knots of a piecewise-linear gear-ratio profile (`profile = "knots"`).
pub const MAX_KNOTS: usize = 8;

/// Segments of a profile: one fewer than its knots.
const SEGMENTS: usize = MAX_KNOTS - 1;

/// A piecewise-linear gear-ratio profile (`profile = "knots"`): gear ratios gr_0 … gr_{K−1} at the
/// input positions x_j = j·stroke/(K − 1), Gr(x_in) linear between knots and the last segment
/// continued past the last knot. Its output displacement is eq. 4 generalised,
/// x_out(x_in) = ∫₀^x_in Gr(s) ds, piecewise quadratic; on segment j (from input x_j, output X_j,
/// ratio gr_j and slope dGr/dx_in = −R_j) it is X_j + gr_j·u − ½·R_j·u² with u = x_in − x_j,
/// the paper's linear CVT (eq. 4) with G0 = gr_j and R = R_j, inverted the same way.
///
/// Each segment's constants are computed once, here; segments past the last one start at
/// X = +∞, so the segment holding x_out is found by comparing it with every start, the same
/// operations in the scalar and the batched kernel (branch-free there).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Knots {
    /// Output position X_j where segment j starts \[m\] (+∞ for unused segments).
    pub(crate) x_out: [f64; SEGMENTS],
    /// Input position x_j where segment j starts \[m\].
    pub(crate) x_in: [f64; SEGMENTS],
    /// Gear ratio at the segment's start, gr_j \[-\].
    pub(crate) g0: [f64; SEGMENTS],
    /// 2·R_j \[1/m\], R_j = −(gr_{j+1} − gr_j)/(x_{j+1} − x_j).
    pub(crate) two_r: [f64; SEGMENTS],
    /// R_j \[1/m\].
    pub(crate) r: [f64; SEGMENTS],
}

impl Knots {
    /// The profile of gear ratios `gr` (2 ≤ K = gr.len() ≤ [`MAX_KNOTS`]) over a stroke of
    /// `stroke` \[m\].
    pub fn new(gr: &[f64], stroke: f64) -> Knots {
        let k = gr.len().clamp(2, MAX_KNOTS);
        let h = stroke / (k - 1) as f64;
        let mut p = Knots {
            x_out: [f64::INFINITY; SEGMENTS],
            x_in: [0.0; SEGMENTS],
            g0: [1.0; SEGMENTS],
            two_r: [0.0; SEGMENTS],
            r: [0.0; SEGMENTS],
        };
        let mut x_out = 0.0;
        for j in 0..k - 1 {
            let r = -(gr[j + 1] - gr[j]) / h;
            p.x_out[j] = x_out;
            p.x_in[j] = j as f64 * h;
            p.g0[j] = gr[j];
            p.two_r[j] = 2.0 * r;
            p.r[j] = r;
            // The output travel of the whole segment: eq. 4 over it (the trapezoid of Gr).
            x_out += 0.5 * (gr[j] + gr[j + 1]) * h;
        }
        p
    }

    /// The segment holding output position `x_out`: the last one that starts at or below it.
    #[inline(always)]
    pub(crate) fn segment(&self, x_out: f64) -> usize {
        let mut s = 0;
        for j in 1..SEGMENTS {
            if x_out >= self.x_out[j] {
                s = j;
            }
        }
        s
    }

    /// Input displacement, gear ratio and the slope R_j of the segment at output `x_out`: on the
    /// segment, d = x_out − X_j, sq = sqrt(gr_j² − 2·R_j·d), x_in = x_j + 2·d/(gr_j + sq) and
    /// Gr = sq (eq. 4 inverted as in [`gearing`]). NaN where Gr would not be real.
    #[inline(always)]
    pub fn gearing(&self, x_out: f64) -> (Gearing, f64) {
        let j = self.segment(x_out);
        let d = x_out - self.x_out[j];
        let s = (self.g0[j] * self.g0[j] - self.two_r[j] * d).sqrt();
        (Gearing { x_in: self.x_in[j] + 2.0 * d / (self.g0[j] + s), gr: s }, self.r[j])
    }

    /// Gear ratio Gr(x_in) and output displacement x_out(x_in) at input position `x_in` \[m\]
    /// (eqs. 2 and 4 on the segment holding x_in; the last one continued).
    pub fn at_input(&self, x_in: f64) -> (f64, f64) {
        let mut j = 0;
        for b in 1..SEGMENTS {
            if self.x_out[b].is_finite() && x_in >= self.x_in[b] {
                j = b;
            }
        }
        let u = x_in - self.x_in[j];
        (self.g0[j] - self.r[j] * u, self.x_out[j] + self.g0[j] * u - 0.5 * self.r[j] * u * u)
    }

    /// The output positions X_1 … where segments after the first start (+∞ for unused ones):
    /// where Gr's slope jumps (the adaptive integrator's knot events).
    pub fn breaks(&self) -> &[f64] {
        &self.x_out[1..]
    }
}

/// Where a piecewise-linear profile stops being a valid CVT: the gear ratio reaches zero at
/// input position `x_in` \[m\], before the output reaches `stroke`, on the segment that ends at
/// knot `knot` (the last knot for the segment continued past it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZeroRatio {
    pub knot: usize,
    pub x_in: f64,
}

/// Checks that the gear ratio of the profile `gr` over `stroke` stays positive at every input
/// position reached before the output reaches the stroke: walking the segments from x_in = 0,
/// each one's ratio is linear, so it reaches zero within the segment iff its end value is ≤ 0
/// (or, on the last segment, continued, iff it falls) and the output has not yet reached the stroke
/// at that point. For K = 2 this is exactly the linear CVT's rule R < G0²/(2·stroke).
pub fn knots_valid(gr: &[f64], stroke: f64) -> Result<(), ZeroRatio> {
    let k = gr.len();
    if gr[0] <= 0.0 {
        return Err(ZeroRatio { knot: 0, x_in: 0.0 });
    }
    let h = stroke / (k - 1) as f64;
    let mut x_out = 0.0;
    for j in 0..k - 1 {
        let (a, b) = (gr[j], gr[j + 1]);
        let last = j == k - 2;
        let slope = (b - a) / h;
        // Ratio zero at u0 = a/(−slope) into the segment (a > 0 here); the output then is
        // x_out + a·u0/2 (the triangle under Gr), its largest value on the segment.
        if slope < 0.0 {
            let u0 = a / -slope;
            if last || u0 <= h {
                if x_out + 0.5 * a * u0 <= stroke {
                    return Err(ZeroRatio { knot: j + 1, x_in: j as f64 * h + u0 });
                }
                return Ok(()); // the output reaches the stroke first
            }
        }
        x_out += 0.5 * (a + b) * h;
        if x_out >= stroke {
            return Ok(());
        }
    }
    Ok(())
}

/// Spring force F_in = k·(x_u − x_in) \[N\] (eq. 1).
#[inline(always)]
pub fn input_force(spring_k: f64, x_u: f64, x_in: f64) -> f64 {
    spring_k * (x_u - x_in)
}

/// Output displacement of the CVT, x_out = G0·x_in − ½·R·x_in² \[m\] (eq. 4).
#[inline]
pub fn cvt_output_displacement(g0: f64, r: f64, x_in: f64) -> f64 {
    g0 * x_in - 0.5 * r * x_in * x_in
}

/// Gear ratio of the CVT as a function of its input, Gr = G0 − R·x_in (eq. 2).
#[inline]
pub fn cvt_ratio(g0: f64, r: f64, x_in: f64) -> f64 {
    g0 - r * x_in
}
