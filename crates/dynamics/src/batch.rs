//! Many Euler strokes at once: the scheme of [`crate::stroke`] advanced in lockstep over a block of
//! designs held in SIMD lanes.
//!
//! Each lane carries one design: its constants and its state (x_u, v_u, x_b, v_b and the running
//! maxima). Every step applies, lane by lane, exactly the operations of the scalar kernel
//! ([`crate::simulate`]) in the same order — eqs. 1–4 and 11, the contact rule, the semi-implicit
//! update, the hard stop, the ground, the maxima — written without branches (selects), so the
//! compiler turns the loop over lanes into vector instructions. IEEE 754 makes each of those
//! operations (+, −, ×, ÷, √, min, max, compare) correctly rounded per lane, and Rust never fuses a
//! multiply and an add on its own, so every lane's numbers are bit for bit the scalar kernel's.
//!
//! A lane whose design lifts off (or runs out of steps) is written out and refilled with the next
//! design at once, so lanes never idle while the slowest design of a block runs on; only the last
//! few designs of a call share their block with idle lanes.
//!
//! The width is chosen at run time: 32 lanes of AVX-512 for linear C-SEA designs (four 8-wide
//! registers per quantity, enough independent work to keep the divider busy across the √ → ÷ → ÷
//! chain of one step), 16 lanes of AVX2 for them (four 4-wide registers, for the same reason), 8
//! SEA lanes of AVX2 (two registers; measured fastest on AMD Zen machines) and 4 `knots` lanes on
//! either (one register: with the energy budget's sums LLVM no longer vectorises a step of 8
//! `knots` lanes, whose segment constants fill the registers; unmeasured on an AVX-512 CPU;
//! `scripts/simd-asm.sh` counts the packed divisions), or 8 lanes of the
//! baseline (SSE2 on x86-64), each compiled from the same source with `#[target_feature]`. No
//! special build flags are needed; a machine without AVX2 runs the baseline. A C-SEA lane's
//! gearing for the next step is computed at the end of each step, so the divider works on one
//! lane's √ and ÷ while the next lanes' steps run (on this project's AMD Zen machine: C-SEA steps
//! 1.5× faster with SSE2, 1.3× with AVX2).

use crate::params::{Contact, Design, Profile, Transmission};
use crate::stroke::{Leave, Outcome, Peaks, Status, Sums, limit_force};
use crate::transmission::{Knots, MAX_KNOTS};

/// The instruction set a batched call runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SimdLevel {
    /// 8 lanes with the target's baseline vectors (SSE2 on x86-64, NEON on aarch64).
    Baseline,
    /// 16 lanes of AVX2 (4 f64 per register; SEA designs: 8, `knots` designs: 4).
    Avx2,
    /// 32 lanes of AVX-512F (8 f64 per register; SEA designs: 16, `knots` designs: 4).
    Avx512,
}

impl SimdLevel {
    /// The best level this CPU supports.
    pub fn detect() -> SimdLevel {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f") {
                return SimdLevel::Avx512;
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                return SimdLevel::Avx2;
            }
        }
        SimdLevel::Baseline
    }

    /// Whether this CPU can run the level.
    pub fn supported(self) -> bool {
        match self {
            SimdLevel::Baseline => true,
            #[cfg(target_arch = "x86_64")]
            SimdLevel::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(target_arch = "x86_64")]
            SimdLevel::Avx512 => std::arch::is_x86_feature_detected!("avx512f"),
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// Linear C-SEA designs advanced side by side (see [`SimdLevel`] for the other kinds).
    pub fn lanes(self) -> usize {
        match self {
            SimdLevel::Baseline => 8,
            SimdLevel::Avx2 => 16,
            SimdLevel::Avx512 => 32,
        }
    }

    /// `baseline`, `avx2` or `avx512`.
    pub fn as_str(self) -> &'static str {
        match self {
            SimdLevel::Baseline => "baseline",
            SimdLevel::Avx2 => "avx2",
            SimdLevel::Avx512 => "avx512",
        }
    }
}

/// Euler strokes of `designs` on the best SIMD level of this CPU: `simulate_batch(ds)[i] ==
/// simulate(&ds[i])` for every i, bit for bit. Like [`crate::simulate`], it ignores the
/// `integrator` parameter.
pub fn simulate_batch(designs: &[Design]) -> Vec<Outcome> {
    simulate_batch_on(SimdLevel::detect(), designs)
}

/// [`simulate_batch`] on a given level; a level this CPU lacks falls back to the baseline.
pub fn simulate_batch_on(level: SimdLevel, designs: &[Design]) -> Vec<Outcome> {
    let mut out = blank(designs.len());
    match level {
        #[cfg(target_arch = "x86_64")]
        SimdLevel::Avx512 if level.supported() => {
            // SAFETY: the CPU supports AVX-512F (checked just above).
            unsafe { run_avx512(designs, &mut out) }
        }
        #[cfg(target_arch = "x86_64")]
        SimdLevel::Avx2 | SimdLevel::Avx512 if SimdLevel::Avx2.supported() => {
            // SAFETY: the CPU supports AVX2 (checked just above).
            unsafe { run_avx2(designs, &mut out) }
        }
        _ => run_kinds::<8, 8, 4, false>(designs, &mut out),
    }
    out
}

/// `n` outcomes to be overwritten by a batched run.
fn blank(n: usize) -> Vec<Outcome> {
    vec![Outcome { status: Status::NoLiftOff, steps: 0, lift_off: None }; n]
}

/// The lane configurations of the AVX-512 and AVX2 builds (lane counts and form of the maxima)
/// compiled for the baseline instruction set, by name: they give the same results as those builds,
/// so a CPU without AVX-512 or AVX2 still tests their logic. For tests.
#[doc(hidden)]
pub fn simulate_batch_configurations(designs: &[Design]) -> Vec<(&'static str, Vec<Outcome>)> {
    let with = |f: fn(&[Design], &mut [Outcome])| {
        let mut out = blank(designs.len());
        f(designs, &mut out);
        out
    };
    vec![
        ("the avx512 lanes on the baseline", with(run_kinds::<32, 4, 16, false>)),
        ("the avx2 lanes on the baseline", with(run_kinds::<16, 4, 8, true>)),
    ]
}

/// [`run_kinds`] with the AVX-512 lane counts, each kind's loop compiled for AVX-512F.
///
/// # Safety
/// The CPU supports AVX-512F.
#[cfg(target_arch = "x86_64")]
unsafe fn run_avx512(designs: &[Design], out: &mut [Outcome]) {
    let [sea, linear, knots] = orders(designs);
    // SAFETY: the caller checked AVX-512F.
    unsafe {
        avx512_block::<16, SEA>(designs, &sea, out);
        avx512_block::<32, LINEAR>(designs, &linear, out);
        avx512_block::<4, KNOTS>(designs, &knots, out);
    }
}

/// [`run_kinds`] with the AVX2 lane counts, each kind's loop compiled for AVX2.
///
/// # Safety
/// The CPU supports AVX2.
#[cfg(target_arch = "x86_64")]
unsafe fn run_avx2(designs: &[Design], out: &mut [Outcome]) {
    let [sea, linear, knots] = orders(designs);
    // SAFETY: the caller checked AVX2.
    unsafe {
        avx2_block::<8, SEA>(designs, &sea, out);
        avx2_block::<16, LINEAR>(designs, &linear, out);
        avx2_block::<4, KNOTS>(designs, &knots, out);
    }
}

/// [`run`] compiled for AVX-512F, a function of its own for each lane count and kind.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline(never)]
unsafe fn avx512_block<const L: usize, const KIND: u8>(
    designs: &[Design],
    order: &[usize],
    out: &mut [Outcome],
) {
    run::<L, KIND, false>(designs, order, out)
}

/// [`run`] compiled for AVX2, a function of its own for each lane count and kind, so that each
/// loop's registers are allocated for it alone.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline(never)]
unsafe fn avx2_block<const L: usize, const KIND: u8>(
    designs: &[Design],
    order: &[usize],
    out: &mut [Outcome],
) {
    run::<L, KIND, true>(designs, order, out)
}

/// The SEA designs, the linear CVT designs and the `knots` CVT designs in blocks of their own: an
/// SEA lane needs no square root and no division (x_in = x_out and F_out = F_in/1 = F_in
/// exactly), so SEA blocks skip them, and only `knots` blocks search a profile's segments. `L` lanes
/// for linear CVT designs, whose steps wait on the divider; `K` for `knots` designs, whose segment
/// constants take registers of their own; `S` for SEA designs, whose steps are short (half as many
/// measured fastest on AVX-512, where more lanes only add bookkeeping; on AVX2 as many, two 4-wide
/// registers whose chains overlap: on an AMD Zen 3 machine (EPYC, family 25, model 1) SEA steps ran
/// 1.4× faster than with one register, `csea bench`'s SEA-only figure). On AVX2 a linear CVT block
/// has 16 lanes, four registers a pass: with two, one step's √ → ÷ → ÷ chain is longer than the
/// divider's work for both, and the divider waits (on that machine the whole `csea sweep` of
/// `python/bench/numba_grid.py`'s 180,000 designs took 0.93× the time, the median of 11 runs of
/// each taken in turn; 32 lanes gained nothing more, and 16 `knots` or SEA lanes ran slower).
/// [`run_avx512`] and [`run_avx2`] run the same blocks.
#[inline(always)]
fn run_kinds<const L: usize, const K: usize, const S: usize, const MAXNUM: bool>(
    designs: &[Design],
    out: &mut [Outcome],
) {
    let [sea, linear, knots] = orders(designs);
    run::<S, SEA, MAXNUM>(designs, &sea, out);
    run::<L, LINEAR, MAXNUM>(designs, &linear, out);
    run::<K, KNOTS, MAXNUM>(designs, &knots, out);
}

/// The indices of the SEA, the linear CVT and the `knots` CVT designs of `designs`, each in order.
fn orders(designs: &[Design]) -> [Vec<usize>; 3] {
    let mut of: [Vec<usize>; 3] = Default::default();
    for (i, d) in designs.iter().enumerate() {
        let p = d.params();
        let kind = match (p.transmission, p.profile) {
            (Transmission::Sea, _) => SEA,
            (Transmission::Cvt, Profile::Linear) => LINEAR,
            (Transmission::Cvt, Profile::Knots) => KNOTS,
        };
        of[usize::from(kind)].push(i);
    }
    of
}

/// The kinds of lane block: SEA designs, CVTs of the paper's linear profile, and CVTs of a
/// piecewise-linear (`knots`) profile.
const SEA: u8 = 0;
const LINEAR: u8 = 1;
const KNOTS: u8 = 2;

/// Segments of a `knots` profile ([`Knots`]).
const SEGMENTS: usize = MAX_KNOTS - 1;

/// A running maximum updated with `x`, equal to the scalar kernel's `f64::max(acc, x)` either way:
/// `MAXNUM` computes exactly that (`vmaxpd` plus a NaN fix-up, three instructions); otherwise one
/// compare-and-select (one `vmaxpd`), which agrees on every input a stroke produces: `acc` is never
/// NaN (it starts at 0 and only takes values that compared greater), a NaN `x` leaves `acc` (as
/// `f64::max` does), and a tie keeps `acc`, as x86's lowering of `f64::max` does. The bit-for-bit
/// tests check both. The select is what LLVM turns into a masked store of the maximum (the stored
/// value is the loaded one where the compare fails): one instruction with AVX-512, but on AVX2 a
/// `vmaskmovpd` store, which AMD's Zen cores run as a long microcoded sequence (on this project's
/// Zen machine it cost a third of the step), so the AVX2 build takes `MAXNUM`.
#[inline(always)]
fn running_max<const MAXNUM: bool>(acc: f64, x: f64) -> f64 {
    if MAXNUM {
        acc.max(x)
    } else if x > acc {
        x
    } else {
        acc
    }
}

/// `f64::max(x, floor)` for a constant `floor`, as one compare-and-select: a NaN `x` gives
/// `floor`, as `f64::max` does.
#[inline(always)]
fn at_least(x: f64, floor: f64) -> f64 {
    if x > floor { x } else { floor }
}

/// `f64::min(x, ceiling)` for a constant `ceiling`, as one compare-and-select: a NaN `x` gives
/// `ceiling`, as `f64::min` does.
#[inline(always)]
fn at_most(x: f64, ceiling: f64) -> f64 {
    if x < ceiling { x } else { ceiling }
}

/// No design: the slot of an idle lane.
const IDLE: usize = usize::MAX;

/// `L` designs side by side, structure of arrays: lane j of every field belongs to one design.
struct Lanes<const L: usize> {
    // Constants of each lane's design (as the scalar kernel's `Model` holds them).
    g0: [f64; L],
    g0_sq: [f64; L],
    two_r: [f64; L],
    k: [f64; L],
    f0: [f64; L],
    km: [f64; L],
    /// The driver's force limit F_lim (+∞: none).
    f_lim: [f64; L],
    /// CVT lanes: the efficiency η.
    eta: [f64; L],
    m2_g: [f64; L],
    inv_m2: [f64; L],
    inv_m: [f64; L],
    g: [f64; L],
    dt: [f64; L],
    x_max: [f64; L],
    n: [u64; L],
    /// The take-off rule as a threshold: a stroke ends by ground force at a state with x_b > 0 and
    /// F_out ≤ `f_floor` (0 for `unilateral`; NaN for `bilateral`, which no comparison passes).
    f_floor: [f64; L],
    // State.
    x_u: [f64; L],
    v_u: [f64; L],
    x_b: [f64; L],
    v_b: [f64; L],
    v_max: [f64; L],
    peak_force: [f64; L],
    peak_vu: [f64; L],
    steps: [u64; L],
    /// The budget's sums ([`Sums`]): W, Σ F_act², Σ F_in·Δx_in (CVT lanes), Σ v_u² at the stop.
    work: [f64; L],
    f_act_sq: [f64; L],
    flow: [f64; L],
    stop_sq: [f64; L],
    /// CVT lanes: F_in, F_out and x_in at the current state, computed at the end of the previous
    /// step.
    f_in: [f64; L],
    f_out: [f64; L],
    x_in: [f64; L],
    /// `knots` lanes: each segment's constants ([`Knots`]), segment by segment, lane by lane.
    seg_x_out: [[f64; L]; SEGMENTS],
    seg_x_in: [[f64; L]; SEGMENTS],
    seg_g0: [[f64; L]; SEGMENTS],
    seg_two_r: [[f64; L]; SEGMENTS],
    /// Index of the design in lane j, or [`IDLE`].
    slot: [usize; L],
}

impl<const L: usize> Lanes<L> {
    fn new(template: &Design) -> Self {
        let mut lanes = Lanes {
            g0: [0.0; L],
            g0_sq: [0.0; L],
            two_r: [0.0; L],
            k: [0.0; L],
            f0: [0.0; L],
            km: [0.0; L],
            f_lim: [f64::INFINITY; L],
            eta: [1.0; L],
            m2_g: [0.0; L],
            inv_m2: [0.0; L],
            inv_m: [0.0; L],
            g: [0.0; L],
            dt: [0.0; L],
            x_max: [0.0; L],
            n: [0; L],
            f_floor: [f64::NAN; L],
            x_u: [0.0; L],
            v_u: [0.0; L],
            x_b: [0.0; L],
            v_b: [0.0; L],
            v_max: [0.0; L],
            peak_force: [0.0; L],
            peak_vu: [0.0; L],
            steps: [0; L],
            work: [0.0; L],
            f_act_sq: [0.0; L],
            flow: [0.0; L],
            stop_sq: [0.0; L],
            f_in: [0.0; L],
            f_out: [0.0; L],
            x_in: [0.0; L],
            seg_x_out: [[f64::INFINITY; L]; SEGMENTS],
            seg_x_in: [[0.0; L]; SEGMENTS],
            seg_g0: [[1.0; L]; SEGMENTS],
            seg_two_r: [[0.0; L]; SEGMENTS],
            slot: [IDLE; L],
        };
        for j in 0..L {
            lanes.load(j, template, IDLE);
        }
        lanes
    }

    /// Puts design `d` (index `slot`, or [`IDLE`] to keep the lane busy on a copy that is never
    /// written out) into lane j, at rest on the ground.
    #[inline]
    fn load(&mut self, j: usize, d: &Design, slot: usize) {
        let p = d.params();
        self.g0[j] = p.g0;
        // The scalar kernel computes g0·g0, 2·r and m2·g each step from the same operands: the
        // same correctly rounded products, computed once here.
        self.g0_sq[j] = p.g0 * p.g0;
        self.two_r[j] = 2.0 * p.r;
        self.k[j] = p.spring_k;
        self.f0[j] = p.stall_force;
        self.km[j] = p.km;
        self.f_lim[j] = p.force_limit;
        self.eta[j] = p.cvt_efficiency;
        self.m2_g[j] = p.m2 * p.gravity;
        self.inv_m2[j] = 1.0 / p.m2;
        self.inv_m[j] = 1.0 / p.body_mass;
        self.g[j] = p.gravity;
        self.dt[j] = p.dt;
        self.x_max[j] = p.stroke;
        self.n[j] = if slot == IDLE { u64::MAX } else { d.max_steps() };
        self.f_floor[j] = match p.contact {
            Contact::Unilateral => 0.0,
            Contact::Bilateral => f64::NAN,
        };
        self.x_u[j] = 0.0;
        self.v_u[j] = 0.0;
        self.x_b[j] = 0.0;
        self.v_b[j] = 0.0;
        self.v_max[j] = 0.0;
        self.peak_force[j] = 0.0;
        self.peak_vu[j] = 0.0;
        self.steps[j] = 0;
        self.work[j] = 0.0;
        self.f_act_sq[j] = 0.0;
        self.flow[j] = 0.0;
        self.stop_sq[j] = 0.0;
        if let Some(k) = p.knots_profile() {
            self.load_knots(j, &k);
        }
        let (f_in, f_out, x_in) = if p.profile == Profile::Knots {
            self.gearing::<KNOTS>(j, 0.0, 0.0)
        } else {
            self.gearing::<LINEAR>(j, 0.0, 0.0)
        };
        self.f_in[j] = f_in;
        self.f_out[j] = f_out;
        self.x_in[j] = x_in;
        self.slot[j] = slot;
    }

    /// The segment constants of a `knots` profile into lane j.
    fn load_knots(&mut self, j: usize, k: &Knots) {
        for b in 0..SEGMENTS {
            self.seg_x_out[b][j] = k.x_out[b];
            self.seg_x_in[b][j] = k.x_in[b];
            self.seg_g0[b][j] = k.g0[b];
            self.seg_two_r[b][j] = k.two_r[b];
        }
    }

    /// One Euler step of every lane (the numbered steps of [`crate::stroke`]); true if some lane
    /// lifted off or took its last step. `CVT`: whether the lanes hold CVT designs (all of them) or
    /// SEA designs (all of them).
    ///
    /// With 8 lanes or more, each pass of the loop steps lane j of both halves of the block: the
    /// compiler vectorises over j, so every pass carries two independent vectors whose long
    /// √ → ÷ → ÷ chains sit side by side in the instruction stream, and the core overlaps them
    /// without needing a window over two passes (on this project's AMD Zen machine: C-SEA steps
    /// 1.1× faster with AVX2, 1.3× with SSE2).
    #[inline(always)]
    fn step<const KIND: u8, const MAXNUM: bool>(&mut self) -> bool {
        let mut any = false;
        let halves = if L >= 8 { 2 } else { 1 };
        let h = L / halves;
        for j in 0..h {
            for k in 0..halves {
                any |= self.lane::<KIND, MAXNUM>(j + k * h);
            }
        }
        any
    }

    /// One Euler step of lane j; true if it lifted off (at x_max, or by ground force at the state
    /// it reached) or took its last step.
    #[inline(always)]
    fn lane<const KIND: u8, const MAXNUM: bool>(&mut self, j: usize) -> bool {
        let (x_u, v_u, x_b, v_b) = (self.x_u[j], self.v_u[j], self.x_b[j], self.v_b[j]);
        // 1. Gearing (eq. 4 inverted, see `transmission::gearing`; SEA: x_in = x_out, Gr = 1),
        //    spring force (eq. 1), output force (eq. 4), actuator force (eq. 11), accelerations.
        //    A CVT lane's forces were computed from this state at the end of the previous step
        //    (or by `load`): the same operations on the same operands as the scalar kernel's at
        //    the start of this one, moved so that their √ → ÷ → ÷ chain overlaps the work of
        //    the lanes after it instead of stalling its own lane's step.
        let (f_in, f_out) = if KIND != SEA {
            (self.f_in[j], self.f_out[j])
        } else {
            let f_in = self.k[j] * (x_u - x_b);
            (f_in, f_in)
        };
        let f_act = limit_force(self.f0[j] - self.km[j] * v_u, self.f_lim[j]);
        let a_u = (f_act - f_in - self.m2_g[j]) * self.inv_m2[j];
        let a_body = f_out * self.inv_m[j] - self.g[j];
        // Ground contact: resting on the ground and pushed into it.
        let rest = (x_b <= 0.0) & (v_b <= 0.0) & (a_body < 0.0);
        let a_body = if rest { 0.0 } else { a_body };
        let v_b = if rest { 0.0 } else { v_b };
        let peak_force = running_max::<MAXNUM>(self.peak_force[j], f_out);
        // 2. Semi-implicit Euler.
        let dt = self.dt[j];
        let v_u = v_u + a_u * dt;
        let x_u = x_u + v_u * dt;
        let v_b = v_b + a_body * dt;
        let x_b = x_b + v_b * dt;
        // 3. Hard stop (v_u² into the budget where it takes a v_u > 0: adding 0 otherwise leaves
        //    the sum's bits as the scalar kernel's skipped addition does).
        let x_max = self.x_max[j];
        let hit = x_u >= x_max;
        let x_u_before = self.x_u[j];
        let x_u = if hit { x_max } else { x_u };
        let v_stopped = if hit { at_most(v_u, 0.0) } else { v_u };
        // The stop's loss as a difference, v_u² − v_u'², not an add under the `hit` mask (LLVM
        // makes that a masked load and store, `vmaskmovpd`, microcoded on AMD Zen): v_u² where
        // the stop takes a v_u > 0, else exactly 0, as the scalar kernel adds v_u² for v_u > 0
        // only (a non-finite v_u differs, but such a stroke diverges and has no budget).
        self.stop_sq[j] += v_u * v_u - v_stopped * v_stopped;
        let v_u = v_stopped;
        // 4. Ground.
        let x_b = at_least(x_b, 0.0);
        // The budget's work and Σ F_act² (step 5 of the scalar kernel).
        self.work[j] += f_act * (x_u - x_u_before);
        self.f_act_sq[j] += f_act * f_act;
        // 5. Maxima; 6. lift-off.
        self.v_max[j] = running_max::<MAXNUM>(self.v_max[j], v_b);
        self.peak_vu[j] = running_max::<MAXNUM>(self.peak_vu[j], v_u);
        self.peak_force[j] = peak_force;
        self.x_u[j] = x_u;
        self.v_u[j] = v_u;
        self.x_b[j] = x_b;
        self.v_b[j] = v_b;
        // The output force at the state reached: the next step's (CVT lanes keep it for then),
        // for the take-off check the scalar kernel makes at that step's start.
        let f_out = if KIND != SEA {
            let (f_in_after, f_out, x_in) = self.gearing::<KIND>(j, x_u, x_b);
            self.flow[j] += f_in * (x_in - self.x_in[j]);
            self.f_in[j] = f_in_after;
            self.f_out[j] = f_out;
            self.x_in[j] = x_in;
            f_out
        } else {
            self.k[j] * (x_u - x_b)
        };
        let steps = self.steps[j] + 1;
        self.steps[j] = steps;
        let off = (x_b > 0.0) & (f_out <= self.f_floor[j]);
        (x_b >= x_max) | (steps == self.n[j]) | off
    }

    /// Whether lane j's state ends its stroke by ground force (`unilateral`): the body has left
    /// rest and F_out ≤ 0 there (the check at step 1 of [`crate::stroke`]).
    #[inline(always)]
    fn pushed_off<const KIND: u8>(&self, j: usize) -> bool {
        let f_out =
            if KIND != SEA { self.f_out[j] } else { self.k[j] * (self.x_u[j] - self.x_b[j]) };
        (self.x_b[j] > 0.0) & (f_out <= self.f_floor[j])
    }

    /// Whether lane j's stroke is over: lifted off at x_max, out of steps, or (before its last
    /// step) taken off by ground force.
    #[inline(always)]
    fn finished<const KIND: u8>(&self, j: usize) -> bool {
        self.lifted(j) | (self.steps[j] == self.n[j]) | self.pushed_off::<KIND>(j)
    }

    /// [`Lanes::finished`] of every lane, as bit j of the mask (without a branch per lane).
    #[inline(always)]
    fn ended<const KIND: u8>(&self) -> u64 {
        const { assert!(L <= 64, "a bit per lane") };
        (0..L).fold(0, |m, j| m | (u64::from(self.finished::<KIND>(j)) << j))
    }

    /// Spring force F_in (eq. 1), output force F_out = η·F_in/Gr (eq. 4) and input position x_in
    /// of a CVT lane at (x_u, x_b): eq. 4
    /// inverted for x_in as in `transmission::gearing` (`LINEAR`), or on the segment of the
    /// profile that holds x_b as in `Knots::gearing` (`KNOTS`): the segment's constants picked by
    /// a compare and select per segment start, the scalar search's choice without a branch.
    #[inline(always)]
    fn gearing<const KIND: u8>(&self, j: usize, x_u: f64, x_b: f64) -> (f64, f64, f64) {
        let (s, x_in) = if KIND == KNOTS {
            let (mut x0, mut i0) = (self.seg_x_out[0][j], self.seg_x_in[0][j]);
            let (mut g0, mut two_r) = (self.seg_g0[0][j], self.seg_two_r[0][j]);
            for b in 1..SEGMENTS {
                let c = x_b >= self.seg_x_out[b][j];
                x0 = if c { self.seg_x_out[b][j] } else { x0 };
                i0 = if c { self.seg_x_in[b][j] } else { i0 };
                g0 = if c { self.seg_g0[b][j] } else { g0 };
                two_r = if c { self.seg_two_r[b][j] } else { two_r };
            }
            let d = x_b - x0;
            let s = (g0 * g0 - two_r * d).sqrt();
            (s, i0 + 2.0 * d / (g0 + s))
        } else {
            let s = (self.g0_sq[j] - self.two_r[j] * x_b).sqrt();
            (s, 2.0 * x_b / (self.g0[j] + s))
        };
        let f_in = self.k[j] * (x_u - x_in);
        (f_in, self.eta[j] * f_in / s, x_in)
    }

    /// Whether lane j lifted off: the body reached the stroke's end (step 6 of [`crate::stroke`]).
    #[inline(always)]
    fn lifted(&self, j: usize) -> bool {
        self.x_b[j] >= self.x_max[j]
    }

    /// The outcome of lane j, finished: as the scalar kernel builds it. Lift-off at x_max is
    /// judged first (step 6 ends the step that reached it); a state reached by the last step is
    /// not checked for take-off by ground force (no step 1 is taken from it).
    fn outcome<const KIND: u8>(&self, j: usize, design: &Design) -> Outcome {
        let steps = self.steps[j];
        if self.lifted(j) || (steps != self.n[j] && self.pushed_off::<KIND>(j)) {
            let t = steps as f64 * self.dt[j];
            let (x_u, x_b) = (self.x_u[j], self.x_b[j]);
            let f_in = if KIND != SEA { self.f_in[j] } else { self.k[j] * (x_u - x_b) };
            let at = Leave { x_b, v_b: self.v_b[j], x_u, v_u: self.v_u[j], f_in };
            let peaks =
                Peaks { v_max: self.v_max[j], force: self.peak_force[j], v_u: self.peak_vu[j] };
            let sums = Sums {
                work: self.work[j],
                f_act_sq: self.f_act_sq[j],
                flow: self.flow[j],
                stop_sq: self.stop_sq[j],
            };
            return Outcome::lifted(
                steps,
                t,
                at,
                peaks,
                sums.budget(design.params()),
                design.params(),
            );
        }
        Outcome::ended(steps, &[self.x_u[j], self.v_u[j], self.x_b[j], self.v_b[j]])
    }
}

/// The lane loop over the designs `order` (all of one `KIND`): fill L lanes, step,
/// write out and refill finished lanes, until all are idle.
#[inline(always)]
fn run<const L: usize, const KIND: u8, const MAXNUM: bool>(
    designs: &[Design],
    order: &[usize],
    out: &mut [Outcome],
) {
    let Some(&first) = order.first() else { return };
    let mut lanes = Lanes::<L>::new(&designs[first]);
    let mut next = 0;
    let mut active = 0;
    for j in 0..L {
        if let Some(i) = take(designs, order, out, &mut next) {
            lanes.load(j, &designs[i], i);
            active += 1;
        }
    }
    while active > 0 {
        if !lanes.step::<KIND, MAXNUM>() {
            continue;
        }
        // The lanes whose stroke ended, a bit each, taken in order: as many visits as lanes
        // ended (a sample's lanes end one at a time, a grid's together).
        let mut ended = lanes.ended::<KIND>();
        while ended != 0 {
            let j = ended.trailing_zeros() as usize;
            ended &= ended - 1;
            let slot = lanes.slot[j];
            if slot == IDLE {
                lanes.load(j, &designs[first], IDLE); // an idle copy lifted off: restart it
                continue;
            }
            out[slot] = lanes.outcome::<KIND>(j, &designs[slot]);
            match take(designs, order, out, &mut next) {
                Some(i) => lanes.load(j, &designs[i], i),
                None => {
                    lanes.load(j, &designs[slot], IDLE);
                    active -= 1;
                }
            }
        }
    }
}

/// The next design to load, from `*next` on; designs with no steps at all (N = 0) are finished on
/// the way, at rest, as the scalar kernel's empty loop leaves them.
fn take(
    designs: &[Design],
    order: &[usize],
    out: &mut [Outcome],
    next: &mut usize,
) -> Option<usize> {
    while *next < order.len() {
        let i = order[*next];
        *next += 1;
        if designs[i].max_steps() == 0 {
            out[i] = crate::simulate(&designs[i]);
        } else {
            return Some(i);
        }
    }
    None
}

/// Lanes of the divider probe: enough independent chains to keep the divider busy at any width.
const PROBE_LANES: usize = 64;

/// The divider work of `iters` Euler steps of [`PROBE_LANES`] designs with nothing else: per lane
/// and iteration one square root and two divisions (what a CVT step needs), in independent
/// chains, on `level`. Timing it gives the divider-bound floor of the batched kernel in ns per
/// design-step. Returns a checksum so the work cannot be optimised away.
pub fn divider_probe(level: SimdLevel, iters: u64) -> (f64, usize) {
    match level {
        #[cfg(target_arch = "x86_64")]
        SimdLevel::Avx512 if level.supported() => {
            // SAFETY: the CPU supports AVX-512F (checked just above).
            (unsafe { probe_avx512(iters) }, PROBE_LANES)
        }
        #[cfg(target_arch = "x86_64")]
        SimdLevel::Avx2 | SimdLevel::Avx512 if SimdLevel::Avx2.supported() => {
            // SAFETY: the CPU supports AVX2 (checked just above).
            (unsafe { probe_avx2(iters) }, PROBE_LANES)
        }
        _ => (probe(iters), PROBE_LANES),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn probe_avx512(iters: u64) -> f64 {
    probe(iters)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn probe_avx2(iters: u64) -> f64 {
    probe(iters)
}

#[inline(always)]
fn probe(iters: u64) -> f64 {
    let mut x = [1.0f64; PROBE_LANES];
    for (j, v) in x.iter_mut().enumerate() {
        *v += j as f64 * 1e-3;
    }
    for _ in 0..iters {
        for v in x.iter_mut() {
            let s = (*v + 1.0).sqrt();
            let q = 2.0 / (s + 1.0);
            *v = (q + 1.0) / s;
        }
    }
    x.iter().sum()
}
