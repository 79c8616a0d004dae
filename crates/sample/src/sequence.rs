//! Points of the unit cube [0, 1)^d, row by row, by one of five methods.
//!
//! - **Sobol'**: the Joe–Kuo direction numbers (`new-joe-kuo-6.21201`, the table scipy and SALib
//!   use) in Gray-code order, the first point 0. Unscrambled, point i is the one
//!   `scipy.stats.qmc.Sobol(d, scramble=False).random(n)[i]` gives. Scrambled: a random linear
//!   matrix scramble and a digital shift (Matoušek's LMS + shift, the kind scipy applies), drawn
//!   from the seed, applied to the direction numbers.
//! - **Halton**: the radical inverse of the point's index in the d-th prime base, the first point
//!   0; scrambled, each digit position of each base through a random permutation of the digits.
//! - **Latin hypercube**: each coordinate a random permutation of the n strata, at the centre of
//!   its stratum or (scrambled) uniform inside it.
//! - **Random**: independent uniform coordinates.
//! - **Saltelli**: the layout of Saltelli (2010) over a Sobol' sample of 2d coordinates (see
//!   [`crate::saltelli`]).
//!
//! Every method is deterministic by its seed (xoshiro256++); unscrambled Sobol' and Halton points
//! use none.

use rand::seq::SliceRandom;
use rand::{Rng, RngCore, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::Serialize;
use sobol_qmc::Sobol;
use sobol_qmc::params::JoeKuoD6;

pub use crate::saltelli::UnitSample;

/// How a sample's points are placed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    Sobol,
    Halton,
    Lhs,
    Random,
    Saltelli,
}

impl Method {
    pub const ALL: [Method; 5] =
        [Method::Sobol, Method::Halton, Method::Lhs, Method::Random, Method::Saltelli];

    pub fn as_str(self) -> &'static str {
        match self {
            Method::Sobol => "sobol",
            Method::Halton => "halton",
            Method::Lhs => "lhs",
            Method::Random => "random",
            Method::Saltelli => "saltelli",
        }
    }

    pub fn parse(text: &str) -> Option<Method> {
        Method::ALL.into_iter().find(|m| m.as_str() == text)
    }

    /// `"sobol", "halton", "lhs", "random" or "saltelli"`.
    pub fn choices() -> String {
        let quoted: Vec<String> =
            Method::ALL.iter().map(|m| format!("\"{}\"", m.as_str())).collect();
        format!("{} or {}", quoted[..4].join(", "), quoted[4])
    }
}

/// What to sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Plan {
    pub method: Method,
    /// Coordinates per point (the sampled parameters).
    pub dims: usize,
    /// Points; for Saltelli the base points N (the sample has N(d + 2) or N(2d + 2) rows).
    pub points: usize,
    pub seed: u64,
    pub scramble: bool,
    /// Saltelli only: also the B_A^(i) rows that second-order indices need.
    pub second_order: bool,
}

/// Why a sample cannot be drawn.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SampleError {
    #[error("{0} sampled parameters is not allowed: expected 1 to {max}", max = MAX_DIMS)]
    Dims(usize),
    #[error("{0} points is not allowed: expected 1 to {max}", max = MAX_ROWS)]
    Points(usize),
    #[error("{dims} coordinates are more than the {max} the Sobol' direction numbers cover")]
    SobolDims { dims: usize, max: usize },
    #[error("{rows} rows is more than the {max} a sample may have", max = MAX_ROWS)]
    Rows { rows: u128 },
}

impl SampleError {
    /// A sample that cannot be drawn is asked for by the user's sweep file (exit code 2).
    pub fn is_input(&self) -> bool {
        true
    }
}

/// Most sampled parameters.
pub const MAX_DIMS: usize = 1000;

/// Most rows of a sample (2^32: its coordinates stay in memory as f64).
pub const MAX_ROWS: usize = 1 << 32;

impl Plan {
    /// Rows the sample has.
    pub fn rows(&self) -> Result<usize, SampleError> {
        let per = match (self.method, self.second_order) {
            (Method::Saltelli, true) => 2 * self.dims as u128 + 2,
            (Method::Saltelli, false) => self.dims as u128 + 2,
            _ => 1,
        };
        let rows = per * self.points as u128;
        if rows > MAX_ROWS as u128 {
            return Err(SampleError::Rows { rows });
        }
        Ok(rows as usize)
    }

    /// The points.
    pub fn draw(&self) -> Result<UnitSample, SampleError> {
        if self.dims == 0 || self.dims > MAX_DIMS {
            return Err(SampleError::Dims(self.dims));
        }
        if self.points == 0 || self.points > MAX_ROWS {
            return Err(SampleError::Points(self.points));
        }
        self.rows()?;
        let (d, n) = (self.dims, self.points);
        let seed = self.seed;
        let values = match self.method {
            Method::Sobol => sobol(d, n, self.scramble.then_some(seed))?,
            Method::Halton => halton(d, n, self.scramble.then_some(seed)),
            Method::Lhs => latin_hypercube(d, n, seed, self.scramble),
            Method::Random => random(d, n, seed),
            Method::Saltelli => {
                let base = sobol(2 * d, n, self.scramble.then_some(seed))?;
                return Ok(crate::saltelli::layout(&base, d, self.second_order));
            }
        };
        Ok(UnitSample { dims: d, values })
    }
}

/// A coordinate's top 53 bits as a number in [0, 1) (exact).
fn unit(x: u64) -> f64 {
    (x >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// `n` Sobol' points of `d` coordinates, row-major; scrambled by `seed` if given.
pub fn sobol(d: usize, n: usize, scramble: Option<u64>) -> Result<Vec<f64>, SampleError> {
    let params = JoeKuoD6::STANDARD;
    if d > params.max_dims {
        return Err(SampleError::SobolDims { dims: d, max: params.max_dims });
    }
    // directions[j][k]: direction number k (bit k of the Gray code) of coordinate j, 64 bits.
    let mut directions = Sobol::<u64>::init_direction_vals::<u32, JoeKuoD6>(d, 64, &params);
    let mut x = vec![0u64; d];
    if let Some(seed) = scramble {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        for j in 0..d {
            // Lower-triangular with a unit diagonal, most significant digit first: output digit
            // i is digit i of the input plus a random combination of the digits above it.
            let rows: Vec<u64> = (0..64)
                .map(|i| {
                    let own = 1u64 << (63 - i);
                    let above = if i == 0 { 0 } else { !((own << 1).wrapping_sub(1)) };
                    (rng.next_u64() & above) | own
                })
                .collect();
            for dir in directions[j].iter_mut() {
                *dir = scrambled(&rows, *dir);
            }
            x[j] = rng.next_u64();
        }
    }
    let mut out = Vec::with_capacity(n * d);
    for i in 0..n {
        if i > 0 {
            let c = i.trailing_zeros() as usize;
            for (xj, v) in x.iter_mut().zip(&directions) {
                *xj ^= v[c];
            }
        }
        out.extend(x.iter().map(|&v| unit(v)));
    }
    Ok(out)
}

/// The digits of `x` through the binary matrix whose row i (output digit i, most significant
/// first) is `rows[i]`.
fn scrambled(rows: &[u64], x: u64) -> u64 {
    rows.iter()
        .enumerate()
        .fold(0, |out, (i, r)| out | (((r & x).count_ones() as u64 & 1) << (63 - i)))
}

/// The first `d` primes.
fn primes(d: usize) -> Vec<u64> {
    let mut ps: Vec<u64> = Vec::with_capacity(d);
    let mut k = 2u64;
    while ps.len() < d {
        if ps.iter().take_while(|&&p| p * p <= k).all(|&p| !k.is_multiple_of(p)) {
            ps.push(k);
        }
        k += 1;
    }
    ps
}

/// `n` Halton points of `d` coordinates (index 0 first), row-major; each digit position of each
/// base through a random permutation drawn from `seed` if given.
pub fn halton(d: usize, n: usize, scramble: Option<u64>) -> Vec<f64> {
    let bases = primes(d);
    // Digits enough for f64's precision in every base: the permutation moves every one of them,
    // the leading zeros of small indices included.
    let digits: Vec<usize> =
        bases.iter().map(|&b| (53.0 / (b as f64).log2()).ceil() as usize).collect();
    let perms: Option<Vec<Vec<Vec<u64>>>> = scramble.map(|seed| {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        bases
            .iter()
            .zip(&digits)
            .map(|(&b, &k)| {
                (0..k)
                    .map(|_| {
                        let mut p: Vec<u64> = (0..b).collect();
                        p.shuffle(&mut rng);
                        p
                    })
                    .collect()
            })
            .collect()
    });
    let mut out = Vec::with_capacity(n * d);
    for i in 0..n as u64 {
        for (j, &b) in bases.iter().enumerate() {
            let (mut rest, mut scale, mut x) = (i, 1.0 / b as f64, 0.0);
            let mut k = 0;
            loop {
                let digit = rest % b;
                let digit = match &perms {
                    Some(p) if k < digits[j] => p[j][k][digit as usize],
                    _ => digit,
                };
                x += digit as f64 * scale;
                rest /= b;
                k += 1;
                let more = match &perms {
                    Some(_) => k < digits[j],
                    None => rest > 0,
                };
                if !more {
                    break;
                }
                scale /= b as f64;
            }
            out.push(x.min(1.0 - f64::EPSILON / 2.0));
        }
    }
    out
}

/// `n` Latin-hypercube points of `d` coordinates, row-major: coordinate j of point i in stratum
/// `perm_j[i]` of n, at its centre or (`scramble`) uniform inside it.
pub fn latin_hypercube(d: usize, n: usize, seed: u64, scramble: bool) -> Vec<f64> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut out = vec![0.0; n * d];
    let mut perm: Vec<usize> = (0..n).collect();
    for j in 0..d {
        perm.shuffle(&mut rng);
        for (i, &s) in perm.iter().enumerate() {
            let within = if scramble { rng.random::<f64>() } else { 0.5 };
            out[i * d + j] = (s as f64 + within) / n as f64;
        }
    }
    out
}

/// `n` points of `d` independent uniform coordinates, row-major.
pub fn random(d: usize, n: usize, seed: u64) -> Vec<f64> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    (0..n * d).map(|_| rng.random::<f64>()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The first points of the unscrambled sequence, as scipy 1.x prints them
    /// (`qmc.Sobol(3, scramble=False).random(4)`): 0, 1/2, then (3/4, 1/4, 1/4), (1/4, 3/4, 3/4).
    #[test]
    fn unscrambled_sobol_starts_as_scipy() {
        let p = sobol(3, 4, None).unwrap();
        assert_eq!(p, vec![0.0, 0.0, 0.0, 0.5, 0.5, 0.5, 0.75, 0.25, 0.25, 0.25, 0.75, 0.75]);
    }

    /// Every prefix of 2^m points of a (scrambled) Sobol' sequence puts one point in each of the
    /// 2^m intervals of each coordinate (a (0, m, 1)-net in each coordinate), as LMS + shift keeps.
    #[test]
    fn sobol_points_stratify_each_coordinate() {
        for scramble in [None, Some(7)] {
            let p = sobol(5, 256, scramble).unwrap();
            for j in 0..5 {
                let mut seen = [false; 256];
                for i in 0..256 {
                    let x = p[i * 5 + j];
                    assert!((0.0..1.0).contains(&x));
                    seen[(x * 256.0) as usize] = true;
                }
                assert!(seen.iter().all(|&s| s), "coordinate {j}, {scramble:?}");
            }
        }
        assert_ne!(sobol(2, 8, Some(1)).unwrap(), sobol(2, 8, Some(2)).unwrap());
        assert_eq!(sobol(2, 8, Some(1)).unwrap(), sobol(2, 8, Some(1)).unwrap());
    }

    /// Halton in bases 2 and 3: 0, (1/2, 1/3), (1/4, 2/3), (3/4, 1/9).
    #[test]
    fn halton_is_the_radical_inverse() {
        let p = halton(2, 4, None);
        let want = [0.0, 0.0, 0.5, 1.0 / 3.0, 0.25, 2.0 / 3.0, 0.75, 1.0 / 9.0];
        for (a, b) in p.iter().zip(want) {
            assert!((a - b).abs() < 1e-15, "{p:?}");
        }
        let s = halton(3, 100, Some(3));
        assert!(s.iter().all(|x| (0.0..1.0).contains(x)));
    }

    /// One point per stratum in each coordinate.
    #[test]
    fn latin_hypercube_fills_each_stratum_once() {
        for scramble in [false, true] {
            let (d, n) = (4, 50);
            let p = latin_hypercube(d, n, 11, scramble);
            for j in 0..d {
                let mut strata: Vec<usize> =
                    (0..n).map(|i| (p[i * d + j] * n as f64) as usize).collect();
                strata.sort();
                assert_eq!(strata, (0..n).collect::<Vec<_>>());
            }
        }
    }

    #[test]
    fn plans_check_their_sizes() {
        let plan = Plan {
            method: Method::Saltelli,
            dims: 4,
            points: 8,
            seed: 0,
            scramble: false,
            second_order: true,
        };
        assert_eq!(plan.rows().unwrap(), 80);
        assert_eq!(plan.draw().unwrap().rows(), 80);
        assert_eq!(Plan { dims: 0, ..plan }.draw(), Err(SampleError::Dims(0)));
        assert_eq!(Plan { points: 0, ..plan }.draw(), Err(SampleError::Points(0)));
        let r = random(3, 10, 5);
        assert_eq!(r, random(3, 10, 5));
        assert!(r.iter().all(|x| (0.0..1.0).contains(x)));
    }
}
