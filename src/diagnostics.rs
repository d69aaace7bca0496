//! Run-time counters and the finite-value guard (PHYSICS.md section 12).

use crate::error::SimError;
use crate::particles::Vector;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};

/// Hazard counters. Atomic so that gather loops can count rare events
/// without changing any sum (the totals do not depend on the order).
#[derive(Debug, Default)]
pub struct Counters {
    /// Pairs closer than 1e-6 h, skipped (cumulative).
    pub coincident_pairs: AtomicU64,
    /// Particles whose gradient correction was blended towards identity,
    /// in the last rate evaluation.
    pub blended_last: AtomicU64,
    /// Cumulative blended-particle count over all evaluations.
    pub blended_total: AtomicU64,
    /// Inverse-EOS clamps (wall pressure below -0.9 B), cumulative.
    pub eos_clamps: AtomicU64,
}

impl Counters {
    pub fn add(c: &AtomicU64, n: u64) {
        if n > 0 {
            c.fetch_add(n, Ordering::Relaxed);
        }
    }
    pub fn get(c: &AtomicU64) -> u64 {
        c.load(Ordering::Relaxed)
    }
    pub fn snapshot(&self) -> [u64; 4] {
        [
            Self::get(&self.coincident_pairs),
            Self::get(&self.blended_last),
            Self::get(&self.blended_total),
            Self::get(&self.eos_clamps),
        ]
    }
    pub fn restore(&self, s: [u64; 4]) {
        self.coincident_pairs.store(s[0], Ordering::Relaxed);
        self.blended_last.store(s[1], Ordering::Relaxed);
        self.blended_total.store(s[2], Ordering::Relaxed);
        self.eos_clamps.store(s[3], Ordering::Relaxed);
    }
}

impl Clone for Counters {
    fn clone(&self) -> Self {
        let c = Counters::default();
        c.restore(self.snapshot());
        c
    }
}

/// x * 0 is 0 for finite x and NaN for NaN or +-inf, so one vectorisable
/// sum tells whether a whole array is finite (no overflow possible); the
/// index search runs only when it is not.
#[inline]
fn all_finite(values: impl Iterator<Item = f64>) -> bool {
    values.map(|v| v * 0.0).sum::<f64>() == 0.0
}

/// Index of the first non-finite scalar, if any.
pub fn first_non_finite(values: &[f64]) -> Option<usize> {
    if all_finite(values.iter().copied()) {
        return None;
    }
    values.par_iter().with_min_len(crate::MIN_PAR_LEN).position_first(|v| !v.is_finite())
}

/// Index of the first vector with a non-finite component, if any.
pub fn first_non_finite_vec<const D: usize>(values: &[Vector<D>]) -> Option<usize> {
    if all_finite(values.iter().flat_map(|v| v.iter().copied())) {
        return None;
    }
    values.par_iter().with_min_len(crate::MIN_PAR_LEN).position_first(|v| !v.iter().all(|c| c.is_finite()))
}

pub struct FieldCheck<'a, const D: usize> {
    pub step: u64,
    pub time: f64,
    pub ids: &'a [u64],
}

impl<const D: usize> FieldCheck<'_, D> {
    pub fn scalar(&self, name: &str, pass: &str, v: &[f64]) -> Result<(), SimError> {
        match first_non_finite(v) {
            None => Ok(()),
            Some(i) => Err(self.err(name, pass, i)),
        }
    }
    pub fn vector(&self, name: &str, pass: &str, v: &[Vector<D>]) -> Result<(), SimError> {
        match first_non_finite_vec(v) {
            None => Ok(()),
            Some(i) => Err(self.err(name, pass, i)),
        }
    }
    fn err(&self, name: &str, pass: &str, i: usize) -> SimError {
        SimError::Divergence {
            quantity: name.to_string(),
            particle: self.ids[i],
            step: self.step,
            pass: pass.to_string(),
            time: self.time,
        }
    }
}
