//! Run-time counters and the finite-value guard (docs/theory.md §12).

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

/// x * 0 is 0 for finite x and NaN for NaN or +-inf, so a sum of x * 0
/// tells whether a whole array is finite (no overflow possible); the index
/// search runs only when it is not. The sum is exactly 0 or NaN whatever
/// the order, so it is split freely: Performance: `LANES` independent
/// accumulators let the compiler vectorise and break the chain of dependent
/// additions (a plain iterator sum is one add latency per value: 3% of a
/// step), and large arrays are split over the threads (serial work here
/// capped the 2-thread speed-up).
const LANES: usize = 8;
const CHECK_CHUNK: usize = 1 << 14;

#[inline]
fn chunk_finite(values: &[f64]) -> bool {
    let mut acc = [0.0f64; LANES];
    let mut it = values.chunks_exact(LANES);
    for c in &mut it {
        for k in 0..LANES {
            acc[k] += c[k] * 0.0;
        }
    }
    for (k, v) in it.remainder().iter().enumerate() {
        acc[k] += v * 0.0;
    }
    acc.iter().sum::<f64>() == 0.0
}

#[inline]
fn all_finite(values: &[f64]) -> bool {
    if values.len() <= CHECK_CHUNK {
        return chunk_finite(values);
    }
    values.par_chunks(CHECK_CHUNK).all(chunk_finite)
}

#[inline]
fn chunk_finite_vec<const D: usize>(values: &[Vector<D>]) -> bool {
    let mut acc = [[0.0f64; D]; LANES];
    let mut it = values.chunks_exact(LANES);
    for c in &mut it {
        for k in 0..LANES {
            for a in 0..D {
                acc[k][a] += c[k][a] * 0.0;
            }
        }
    }
    let mut s = 0.0;
    for v in it.remainder() {
        for a in 0..D {
            s += v[a] * 0.0;
        }
    }
    acc.iter().flatten().sum::<f64>() + s == 0.0
}

fn all_finite_vec<const D: usize>(values: &[Vector<D>]) -> bool {
    let chunk = CHECK_CHUNK / D;
    if values.len() <= chunk {
        return chunk_finite_vec(values);
    }
    values.par_chunks(chunk).all(chunk_finite_vec)
}

/// Index of the first non-finite scalar, if any.
pub fn first_non_finite(values: &[f64]) -> Option<usize> {
    if all_finite(values) {
        return None;
    }
    values.par_iter().with_min_len(crate::MIN_PAR_LEN).position_first(|v| !v.is_finite())
}

/// Index of the first vector with a non-finite component, if any.
pub fn first_non_finite_vec<const D: usize>(values: &[Vector<D>]) -> Option<usize> {
    if all_finite_vec(values) {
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
    /// Check `v[offset + k]` for every k of `subset` (ascending), so the
    /// first bad particle is the one a check of the whole array would name.
    pub fn scalar_subset(
        &self,
        name: &str,
        pass: &str,
        v: &[f64],
        offset: usize,
        subset: &[u32],
    ) -> Result<(), SimError> {
        let finite =
            subset.par_iter().with_min_len(crate::MIN_PAR_LEN_CHEAP).all(|&k| v[offset + k as usize].is_finite());
        if finite {
            return Ok(());
        }
        let k = subset.iter().find(|&&k| !v[offset + k as usize].is_finite()).copied().unwrap_or(0);
        Err(self.err(name, pass, offset + k as usize))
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
            retry: Default::default(),
        }
    }
}

/// Pressure noise (docs/theory.md §12, "pressure noise / checkerboard"): the
/// standard deviation over the fluid of p_i - p~_i, where p~_i is the
/// Shepard-smoothed pressure sum_j V_j p_j W_ij / sum_j V_j W_ij over the
/// fluid neighbours and i itself (V = m / rho). A smooth field (hydrostatic,
/// uniform) gives almost nothing; particle-scale oscillations such as a
/// checkerboard show in full. In Pa; 0 without fluid.
///
/// Computed on demand (for `diagnostics()`), never inside a step. The sum
/// over particles is sequential in particle order, so the number does not
/// depend on the thread count.
pub fn pressure_noise<const D: usize>(ctx: &crate::step::pipeline::Context<D>) -> f64 {
    let p = &ctx.particles;
    let nl = &ctx.neighbours;
    let kernel = ctx.kernel;
    let nf = p.n_fluid();
    if nf == 0 {
        return 0.0;
    }
    let w0 = kernel.w(0.0);
    let residual: Vec<f64> = (0..nf)
        .into_par_iter()
        .with_min_len(crate::MIN_PAR_LEN)
        .map(|i| {
            let vi = p.masses()[i] / p.densities()[i];
            let (mut num, mut den) = (vi * p.pressures()[i] * w0, vi * w0);
            for &j in nl.fluid_fluid.row(i) {
                let j = j as usize;
                let w = kernel.w(nl.domain.displacement(&p.positions()[i], &p.positions()[j]).norm());
                let vj = p.masses()[j] / p.densities()[j];
                num += vj * p.pressures()[j] * w;
                den += vj * w;
            }
            p.pressures()[i] - num / den
        })
        .collect();
    let mean = residual.iter().sum::<f64>() / nf as f64;
    (residual.iter().map(|r| (r - mean) * (r - mean)).sum::<f64>() / nf as f64).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finite_checks_find_the_first_bad_value_at_any_position_and_size() {
        for n in [0usize, 1, 7, 8, 9, 100, CHECK_CHUNK + 3, 3 * CHECK_CHUNK + 5] {
            let mut v = vec![1.5f64; n];
            assert_eq!(first_non_finite(&v), None);
            let mut w = vec![Vector::<3>::repeat(-2.0); n];
            assert_eq!(first_non_finite_vec(&w), None);
            for &bad in &[0usize, n / 2, n.saturating_sub(1)] {
                if n == 0 {
                    continue;
                }
                for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                    v[bad] = x;
                    assert_eq!(first_non_finite(&v), Some(bad));
                    v[bad] = 1.5;
                    w[bad][2] = x;
                    assert_eq!(first_non_finite_vec(&w), Some(bad));
                    w[bad][2] = -2.0;
                }
            }
        }
    }
}
