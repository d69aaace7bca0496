//! The adaptive time step and its four constraints (docs/theory.md §9).

use crate::step::pipeline::Context;
use rayon::prelude::*;

/// Which constraint set the time step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DtCriterion {
    Acoustic,
    Viscous,
    Force,
    Capillary,
}

impl DtCriterion {
    pub fn name(self) -> &'static str {
        match self {
            Self::Acoustic => "acoustic (CFL)",
            Self::Viscous => "viscous",
            Self::Force => "force (acceleration)",
            Self::Capillary => "capillary",
        }
    }
}

#[derive(Clone, Copy, Debug)]
pub struct TimeStep {
    pub dt: f64,
    pub criterion: DtCriterion,
    /// Index of the particle that set the acoustic or force limit.
    pub particle: usize,
    pub acoustic: f64,
}

/// dt = min(C h/(c + |v|)_min, 0.125 h^2/nu, 0.25 sqrt(h/|a|)_min,
/// 0.25 sqrt(rho0 h^3 / (2 pi sigma))).
pub fn stable_time_step<const D: usize>(ctx: &Context<D>, use_acc: bool) -> TimeStep {
    let nf = ctx.particles.n_fluid();
    let h = ctx.kernel.h;
    let eos = &ctx.eos;
    let p = &ctx.particles;
    let (ac_idx, ac_dt) = (0..nf)
        .into_par_iter()
        .with_min_len(crate::MIN_PAR_LEN_CHEAP)
        .map(|i| (i, ctx.params.cfl * h / (eos.sound(p.densities()[i]) + p.velocities()[i].norm())))
        .reduce(
            || (usize::MAX, f64::INFINITY),
            |a, b| {
                if b.1 < a.1 || (b.1 == a.1 && b.0 < a.0) {
                    b
                } else {
                    a
                }
            },
        );
    let mut best = TimeStep { dt: ac_dt, criterion: DtCriterion::Acoustic, particle: ac_idx, acoustic: ac_dt };
    if ctx.params.viscosity > 0.0 {
        let nu = ctx.params.viscosity / eos.rest_density;
        let dt = 0.125 * h * h / nu;
        if dt < best.dt {
            best = TimeStep { dt, criterion: DtCriterion::Viscous, particle: 0, ..best };
        }
    }
    if use_acc && !ctx.rates.acc.is_empty() {
        let (i, a_max) = ctx.rates.acc[..nf]
            .par_iter()
            .with_min_len(crate::MIN_PAR_LEN_CHEAP)
            .enumerate()
            .map(|(i, a)| (i, a.norm()))
            .reduce(
                || (usize::MAX, 0.0),
                |a, b| {
                    if b.1 > a.1 || (b.1 == a.1 && b.0 < a.0) {
                        b
                    } else {
                        a
                    }
                },
            );
        if a_max > 0.0 {
            let dt = 0.25 * (h / a_max).sqrt();
            if dt < best.dt {
                best = TimeStep { dt, criterion: DtCriterion::Force, particle: i, ..best };
            }
        }
    } else {
        let g = ctx.params.gravity.norm();
        if g > 0.0 {
            let dt = 0.25 * (h / g).sqrt();
            if dt < best.dt {
                best = TimeStep { dt, criterion: DtCriterion::Force, particle: 0, ..best };
            }
        }
    }
    if ctx.params.surface_tension > 0.0 {
        let dt =
            0.25 * (eos.rest_density * h * h * h / (2.0 * std::f64::consts::PI * ctx.params.surface_tension)).sqrt();
        if dt < best.dt {
            best = TimeStep { dt, criterion: DtCriterion::Capillary, particle: 0, ..best };
        }
    }
    best
}
