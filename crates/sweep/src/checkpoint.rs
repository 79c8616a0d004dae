//! Checkpoint chunks: the outcomes of one chunk of designs in a small raw binary file, written
//! once (no parquet encoding: the results file is the only parquet a run encodes) and read back
//! only by a resumed run.
//!
//! Layout of `chunk-NNNNNNNNNN.bin`, all little-endian 64-bit words:
//!
//! | words | content |
//! |---|---|
//! | 1 | magic `CSEACK01` (ASCII) |
//! | 1 | id of the chunk's first design |
//! | 1 | rows n |
//! | 8·n | per design: v_max, t_liftoff, height, peak_output_force, peak_actuator_velocity (f64 bits; 0 unless lifted off), steps, rhs_evals, status (0 lift_off, 1 no_lift_off, 2 diverged) |
//! | 1 | FNV-1a hash of all words before it |
//!
//! A file of the wrong size, magic, range or hash is not a checkpoint: the chunk is recomputed.

use std::path::Path;

use csea_dynamics::{Integrated, LiftOff, Outcome, Status};

use crate::error::SweepError;

const MAGIC: u64 = u64::from_le_bytes(*b"CSEACK01");
const WORDS_PER_ROW: usize = 8;

fn hash(words: &[u64]) -> u64 {
    words.iter().fold(0xcbf2_9ce4_8422_2325, |h, &w| (h ^ w).wrapping_mul(0x0100_0000_01b3))
}

fn status_code(s: Status) -> u64 {
    match s {
        Status::LiftOff => 0,
        Status::NoLiftOff => 1,
        Status::Diverged => 2,
    }
}

/// The bytes of a checkpoint of designs `first..first + rows.len()`.
pub fn encode(first: u64, rows: &[Integrated]) -> Vec<u8> {
    let mut words = Vec::with_capacity(4 + WORDS_PER_ROW * rows.len());
    words.extend([MAGIC, first, rows.len() as u64]);
    for r in rows {
        let l = r.outcome.lift_off.unwrap_or(LiftOff {
            v_max: 0.0,
            t_liftoff: 0.0,
            height: 0.0,
            peak_output_force: 0.0,
            peak_actuator_velocity: 0.0,
        });
        words.extend([
            l.v_max.to_bits(),
            l.t_liftoff.to_bits(),
            l.height.to_bits(),
            l.peak_output_force.to_bits(),
            l.peak_actuator_velocity.to_bits(),
            r.outcome.steps,
            r.rhs_evals,
            status_code(r.outcome.status),
        ]);
    }
    words.push(hash(&words));
    words.iter().flat_map(|w| w.to_le_bytes()).collect()
}

/// The outcomes in checkpoint `bytes`, if it is a whole checkpoint of designs `first..first + rows`.
pub fn decode(bytes: &[u8], first: u64, rows: u64) -> Option<Vec<Integrated>> {
    let n = usize::try_from(rows).ok()?;
    if bytes.len() != 8 * (4 + WORDS_PER_ROW * n) {
        return None;
    }
    let words: Vec<u64> =
        bytes.chunks_exact(8).map(|b| u64::from_le_bytes(b.try_into().expect("8 bytes"))).collect();
    let (body, tail) = words.split_at(words.len() - 1);
    if body[..3] != [MAGIC, first, rows] || hash(body) != tail[0] {
        return None;
    }
    body[3..]
        .chunks_exact(WORDS_PER_ROW)
        .map(|w| {
            let status = match w[7] {
                0 => Status::LiftOff,
                1 => Status::NoLiftOff,
                2 => Status::Diverged,
                _ => return None,
            };
            let lift_off = (status == Status::LiftOff).then(|| LiftOff {
                v_max: f64::from_bits(w[0]),
                t_liftoff: f64::from_bits(w[1]),
                height: f64::from_bits(w[2]),
                peak_output_force: f64::from_bits(w[3]),
                peak_actuator_velocity: f64::from_bits(w[4]),
            });
            Some(Integrated { outcome: Outcome { status, steps: w[5], lift_off }, rhs_evals: w[6] })
        })
        .collect()
}

/// Writes a checkpoint atomically against a killed process (temporary file, then rename), not
/// synced to disk: a resume checks every chunk's size and hash and recomputes one that did not
/// survive an OS crash.
pub fn write(path: &Path, first: u64, rows: &[Integrated]) -> Result<(), SweepError> {
    crate::atomic::write_unsynced(path, &encode(first, rows))
}

/// Reads a checkpoint of designs `first..first + rows`; `None` if the file is missing or not a
/// whole checkpoint of exactly those designs.
pub fn read(path: &Path, first: u64, rows: u64) -> Option<Vec<Integrated>> {
    decode(&std::fs::read(path).ok()?, first, rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rows() -> Vec<Integrated> {
        let lifted = Outcome {
            status: Status::LiftOff,
            steps: 1234,
            lift_off: Some(LiftOff {
                v_max: 3.9,
                t_liftoff: 0.1234,
                height: 0.77,
                peak_output_force: -0.0,
                peak_actuator_velocity: 1e-300,
            }),
        };
        let failed = Outcome { status: Status::NoLiftOff, steps: 2000, lift_off: None };
        let diverged = Outcome { status: Status::Diverged, steps: 7, lift_off: None };
        vec![
            Integrated { outcome: lifted, rhs_evals: 1234 },
            Integrated { outcome: failed, rhs_evals: 2000 },
            Integrated { outcome: diverged, rhs_evals: 99 },
        ]
    }

    #[test]
    fn round_trips_bit_for_bit() {
        let bytes = encode(8192, &rows());
        let back = decode(&bytes, 8192, 3).unwrap();
        assert_eq!(back, rows());
        let l = back[0].outcome.lift_off.unwrap();
        assert_eq!(l.peak_output_force.to_bits(), (-0.0f64).to_bits());
    }

    #[test]
    fn anything_but_a_whole_matching_checkpoint_is_refused() {
        let bytes = encode(8192, &rows());
        assert!(decode(&bytes, 0, 3).is_none(), "another chunk's range");
        assert!(decode(&bytes, 8192, 2).is_none(), "another row count");
        assert!(decode(&bytes[..bytes.len() - 8], 8192, 3).is_none(), "truncated");
        for at in [0, 30, 100, bytes.len() - 1] {
            let mut bad = bytes.clone();
            bad[at] ^= 0x10;
            assert!(decode(&bad, 8192, 3).is_none(), "byte {at} flipped");
        }
        assert!(decode(&[], 8192, 0).is_none());
    }
}
