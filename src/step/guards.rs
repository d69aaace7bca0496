//! Run-time stability guards (docs/theory.md §12), checked after every
//! completed step: wall penetration, excess compression and the minimum
//! pair distance. Each is one cheap pass over data the step already has
//! (the neighbour lists of the last evaluation); each either records a
//! warning or fails the step, which the simulation then rolls back.

use crate::error::SimError;
use crate::step::pipeline::Context;
use rayon::prelude::*;

/// Thresholds, relative to dx or rho0, and how often a failed step is
/// retried.
#[derive(Clone, Debug)]
pub struct GuardLimits {
    /// Fluid deeper than this many dx below the wall surface has penetrated.
    pub penetration: f64,
    pub compression_warn: f64,
    pub compression_error: f64,
    pub pair_distance_warn: f64,
    pub pair_distance_error: f64,
    /// How many times a failed step is retried from its start, each time
    /// with half the dt, before its error is raised (0: never retry).
    pub max_retries: u32,
}

/// The largest `max_retries` accepted: dt / 2^20 is far below the collapse
/// guard's 1e-3 of the initial acoustic dt, so more halvings add nothing.
pub const MAX_RETRIES_LIMIT: u32 = 20;

impl Default for GuardLimits {
    fn default() -> Self {
        Self {
            penetration: 0.5,
            compression_warn: 0.05,
            compression_error: 0.30,
            pair_distance_warn: 0.4,
            pair_distance_error: 0.1,
            max_retries: 3,
        }
    }
}

/// A warning raised by a guard (drained by the caller).
#[derive(Clone, Debug)]
pub struct Warning {
    pub hazard: &'static str,
    pub step: u64,
    pub message: String,
}

/// Per-hazard warning counts (cumulative).
#[derive(Clone, Debug, Default)]
pub struct GuardCounters {
    pub compression_warnings: u64,
    pub pair_distance_warnings: u64,
    pub min_pair_distance: f64,
    pub max_compression: f64,
}

const MAX_IDS: usize = 10;

impl<const D: usize> Context<D> {
    fn id_list(&self, idx: &[usize]) -> String {
        let s: Vec<String> = idx.iter().take(MAX_IDS).map(|&i| self.particles.ids()[i].to_string()).collect();
        if idx.len() > MAX_IDS {
            format!("{} ...", s.join(", "))
        } else {
            s.join(", ")
        }
    }
}

/// The smallest wall kernel sum sum_w V_w W over points `depth` dx below
/// the surface of a flat, thick wall on the dx lattice (over lateral offsets
/// of 0, 1/4 and 1/2 dx): the threshold of the penetration test.
pub fn flat_wall_sum<const D: usize>(kernel: &crate::numerics::kernel::Kernel, dx: f64, depth: f64) -> f64 {
    let n = (kernel.support() / dx).ceil() as i64 + 2;
    let vol = dx.powi(D as i32);
    let mut best = f64::INFINITY;
    for off in [0.0, 0.25, 0.5] {
        let mut s = 0.0;
        // wall particles at lateral (m + 1/2) dx, height -(k + 1/2) dx; the
        // point at lateral offset `off` dx and height -depth dx
        let lateral: Vec<f64> = (-n..n).map(|m| (m as f64 + 0.5 - off) * dx).collect();
        for k in 0..(2 * n) {
            let dy = (-(k as f64) - 0.5 + depth) * dx;
            if D == 2 {
                for &lx in &lateral {
                    s += kernel.w((lx * lx + dy * dy).sqrt()) * vol;
                }
            } else {
                for &lx in &lateral {
                    for &lz in &lateral {
                        s += kernel.w((lx * lx + lz * lz + dy * dy).sqrt()) * vol;
                    }
                }
            }
        }
        best = best.min(s);
    }
    best
}

/// `value` with as many decimals (at least `min_decimals`) as it takes to
/// differ visibly from `threshold`, so that a warning never reads
/// "0.400 dx apart (warning below 0.4 dx)".
pub fn past(value: f64, threshold: f64, min_decimals: usize) -> String {
    let mut d = min_decimals;
    while d < 12 && format!("{value:.d$}").parse::<f64>().ok() == format!("{threshold:.d$}").parse::<f64>().ok() {
        d += 1;
    }
    format!("{value:.d$}")
}

/// A threshold given as a fraction, in percent with the digits it was set
/// with (0.06 -> "6", 0.0649 -> "6.49"), not rounded to a whole percent.
fn percent(fraction: f64) -> String {
    format!("{}", (100.0 * fraction * 1e9).round() / 1e9)
}

/// Run all guards on the state after a step.
pub fn check<const D: usize>(
    ctx: &Context<D>,
    limits: &GuardLimits,
    counters: &mut GuardCounters,
    warnings: &mut Vec<Warning>,
) -> Result<(), SimError> {
    let nf = ctx.particles.n_fluid();
    let p = &ctx.particles;
    let nl = &ctx.neighbours;
    let dx = ctx.params.dx;
    let step = ctx.step;

    // The pair statistics come from the last fluid-rates evaluation (the
    // loop has every distance already), so the guards cost no extra pass.
    let stats = ctx.pair_stats;

    // wall penetration: the wall's kernel sum at the particle exceeds that
    // of a point `penetration` dx below a flat wall surface. The wall sum
    // depends only on where the particle is relative to the fixed wall
    // lattice, so this is a depth test that also holds at corners.
    if p.n_wall() > 0 && stats.wall_particle != u32::MAX {
        let critical = flat_wall_sum::<D>(&ctx.kernel, dx, limits.penetration);
        let vol = dx.powi(D as i32);
        if stats.max_wall_sum * vol > critical {
            // rare path: collect every offender for the message
            let kernel = ctx.kernel;
            let bad: Vec<usize> = (0..nf)
                .into_par_iter()
                .with_min_len(crate::MIN_PAR_LEN)
                .filter(|&i| {
                    let s: f64 = nl
                        .fluid_wall
                        .row(i)
                        .iter()
                        .map(|&w| {
                            kernel.w(nl.domain.displacement(&p.positions()[i], &p.positions()[w as usize]).norm())
                        })
                        .sum();
                    s * vol > critical
                })
                .collect();
            let worst = stats.wall_particle as usize;
            return Err(SimError::Stability {
                hazard: "wall penetration".into(),
                retry: Default::default(),
                step,
                message: format!(
                    "{} fluid particle(s) are more than {} dx below the wall surface (ids {}; deepest id {} at {:?}); \
                     likely causes: dt too large (lower cfl), sound speed too low for the impact speed, \
                     or too few wall layers",
                    bad.len().max(1),
                    limits.penetration,
                    ctx.id_list(&bad),
                    p.ids()[worst],
                    p.positions()[worst].as_slice()
                ),
            });
        }
    }

    // compression |rho/rho0 - 1|
    let rho0 = ctx.eos.rest_density;
    let (imax, cmax) = p.densities()[..nf]
        .par_iter()
        .with_min_len(crate::MIN_PAR_LEN_CHEAP)
        .enumerate()
        .map(|(i, &r)| (i, (r / rho0 - 1.0).abs()))
        .reduce(
            || (0, 0.0),
            |a, b| {
                if b.1 > a.1 || (b.1 == a.1 && b.0 < a.0) {
                    b
                } else {
                    a
                }
            },
        );
    counters.max_compression = counters.max_compression.max(cmax);
    if cmax > limits.compression_error {
        return Err(SimError::Stability {
            hazard: "excess compression".into(),
            retry: Default::default(),
            step,
            message: format!(
                "density of particle id {} deviates {}% from rest (limit {}%); the weakly \
                 compressible assumption fails: raise the sound speed",
                p.ids()[imax],
                past(100.0 * cmax, 100.0 * limits.compression_error, 1),
                percent(limits.compression_error)
            ),
        });
    }
    if cmax > limits.compression_warn {
        counters.compression_warnings += 1;
        warnings.push(Warning {
            hazard: "compression",
            step,
            message: format!(
                "density of particle id {} deviates {}% from rest (warning above {}%)",
                p.ids()[imax],
                past(100.0 * cmax, 100.0 * limits.compression_warn, 1),
                percent(limits.compression_warn)
            ),
        });
    }

    // coincident pairs (r < 1e-6 h): the rate loop skipped them (no 1/r
    // blow-up) and counted them; say so (docs/theory.md §12). With the default
    // limits the pair-distance error below fires for them as well.
    if stats.coincident > 0 {
        // the count covers fluid-fluid and fluid-wall pairs; the closest
        // pair is tracked among fluid-fluid pairs only (and is absent when
        // no fluid particle has a fluid neighbour)
        let closest = if stats.pair.0 != u32::MAX && stats.pair.1 != u32::MAX {
            format!(
                "; closest fluid pair: ids {} and {}",
                p.ids()[stats.pair.0 as usize],
                p.ids()[stats.pair.1 as usize]
            )
        } else {
            String::new()
        };
        warnings.push(Warning {
            hazard: "coincident pairs",
            step,
            message: format!(
                "{} particle pair(s) (fluid-fluid or fluid-wall) closer than 1e-6 h were skipped in the \
                 last rate evaluation{closest}",
                stats.coincident
            ),
        });
    }

    // minimum fluid pair distance
    let rmin = stats.min_r2.sqrt();
    let pair = (stats.pair.0 as usize, stats.pair.1 as usize);
    if rmin.is_finite() {
        let rel = rmin / dx;
        counters.min_pair_distance =
            if counters.min_pair_distance == 0.0 { rel } else { counters.min_pair_distance.min(rel) };
        let ids = format!("{} and {}", p.ids()[pair.0], p.ids()[pair.1]);
        if rel < limits.pair_distance_error {
            let shown = past(rel, limits.pair_distance_error, 3);
            return Err(SimError::Stability {
                hazard: "particle clumping".into(),
                retry: Default::default(),
                step,
                message: format!(
                    "particles {ids} are {shown} dx apart (error below {} dx): tensile instability \
                     or pairing; try the Wendland kernel, the Riemann formulation or a higher sound speed",
                    limits.pair_distance_error
                ),
            });
        }
        if rel < limits.pair_distance_warn {
            counters.pair_distance_warnings += 1;
            warnings.push(Warning {
                hazard: "pair distance",
                step,
                message: format!(
                    "particles {ids} are {} dx apart (warning below {} dx)",
                    past(rel, limits.pair_distance_warn, 3),
                    limits.pair_distance_warn
                ),
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::kernel::{Kernel, KernelKind};

    /// Thresholds are printed as they were set, not rounded to a percent.
    #[test]
    fn thresholds_print_as_set() {
        assert_eq!(percent(0.06), "6");
        assert_eq!(percent(0.07), "7");
        assert_eq!(percent(0.0649), "6.49");
    }

    /// Warning values are printed with enough digits to differ from the
    /// threshold they crossed.
    #[test]
    fn past_shows_enough_digits() {
        assert_eq!(past(0.39991, 0.4, 3), "0.3999");
        assert_eq!(past(0.0999, 0.1, 3), "0.0999");
        assert_eq!(past(0.25, 0.4, 3), "0.250");
        assert_eq!(past(5.04, 5.0, 1), "5.04");
        assert_eq!(past(30.7, 30.0, 1), "30.7");
    }

    /// The penetration threshold separates a particle in its normal place
    /// (dx/2 above the surface), and one in a 90-degree corner, from one
    /// dx/2 below the surface.
    #[test]
    fn flat_wall_sum_orders_depths() {
        for kind in [KernelKind::CubicSpline, KernelKind::WendlandC2] {
            let k = Kernel::new(kind, 1.3, 2);
            let below = flat_wall_sum::<2>(&k, 1.0, 0.5);
            let surface = flat_wall_sum::<2>(&k, 1.0, 0.0);
            let normal = flat_wall_sum::<2>(&k, 1.0, -0.5);
            assert!(normal < surface && surface < below, "{normal} {surface} {below}");
            // corner: floor and side wall sums add up, still below threshold
            assert!(2.0 * normal < below, "corner {} vs {below}", 2.0 * normal);
        }
    }
}
