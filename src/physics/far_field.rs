//! Far-field freezing (docs/theory.md §10.2 and 12, "far-field particles are
//! frozen and counted"): a fluid particle farther than a given radius from
//! the origin is held at rest where it is.
//!
//! Why: splash particles that leave the drop fly on ballistically (or, in
//! a long run, fall for ever under gravity); they no longer take part in
//! the flow but would keep setting the time step through their speed and
//! keep stretching the neighbour grid. Held at rest, they cost nothing and
//! are counted in `diagnostics()["far_field_frozen"]`.
//!
//! The rule depends only on the current position, so it needs no state of
//! its own: checkpoints, roll-backs and restarts see the same frozen set.
//! Two passes: the last rate pass zeroes the rates of particles beyond the
//! radius (so the integrator leaves them where they are), and a post-step
//! pass stops the particles that crossed it during the step.

use crate::particles::Vector;
use crate::step::pipeline::{Access, Context, Fields, Pass};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// True when fluid particle position `x` lies beyond the far-field radius
/// (`r2` is its square).
#[inline]
pub fn beyond<const D: usize>(x: &Vector<D>, r2: f64) -> bool {
    x.norm_squared() > r2
}

/// Zeroes every rate of the fluid particles beyond the radius.
pub struct FarFieldRatesPass {
    pub radius2: f64,
    /// Set when some particle beyond the radius still moves, so that the
    /// hold pass is due (shared with it). Performance: a post-step pass
    /// that is due makes the one-evaluation integrators (kdk, pec)
    /// re-evaluate the rates, so the hold pass runs only when needed.
    pub moving: Arc<AtomicBool>,
}

/// The two far-field passes, sharing their flag.
pub fn passes(radius: f64) -> (FarFieldRatesPass, FarFieldHoldPass) {
    let moving = Arc::new(AtomicBool::new(false));
    let r2 = radius * radius;
    (FarFieldRatesPass { radius2: r2, moving: moving.clone() }, FarFieldHoldPass { radius2: r2, moving })
}

impl<const D: usize> Pass<D> for FarFieldRatesPass {
    fn name(&self) -> &'static str {
        "far_field"
    }
    fn effects(&self) -> Vec<&'static str> {
        vec!["far_field"]
    }
    fn access(&self) -> Access {
        Access { reads: Fields::FLUID_STATE, overrides: Fields::RATES, ..Access::default() }
    }
    fn run(&mut self, ctx: &mut Context<D>) -> Result<(), crate::error::SimError> {
        let nf = ctx.particles.n_fluid();
        let r2 = self.radius2;
        let x = &ctx.particles.positions();
        let r = &mut ctx.rates;
        r.acc[..nf].par_iter_mut().zip(&mut r.drho[..nf]).with_min_len(crate::MIN_PAR_LEN_CHEAP).enumerate().for_each(
            |(i, (a, d))| {
                if beyond(&x[i], r2) {
                    *a = Vector::<D>::zeros();
                    *d = 0.0;
                }
            },
        );
        for (i, de) in r.de.iter_mut().enumerate().take(nf) {
            if beyond(&x[i], r2) {
                *de = 0.0;
            }
        }
        for (i, s) in r.xsph.iter_mut().enumerate().take(nf) {
            if beyond(&x[i], r2) {
                *s = Vector::<D>::zeros();
            }
        }
        let v = &ctx.particles.velocities();
        let moving = (0..nf)
            .into_par_iter()
            .with_min_len(crate::MIN_PAR_LEN_CHEAP)
            .any(|i| beyond(&x[i], r2) && v[i] != Vector::<D>::zeros());
        self.moving.store(moving, Ordering::Relaxed);
        Ok(())
    }
}

/// Stops the fluid particles that are beyond the radius after the step.
pub struct FarFieldHoldPass {
    pub radius2: f64,
    pub moving: Arc<AtomicBool>,
}

impl<const D: usize> Pass<D> for FarFieldHoldPass {
    fn name(&self) -> &'static str {
        "far_field_hold"
    }
    fn due(&self, _step: u64) -> bool {
        self.moving.load(Ordering::Relaxed)
    }
    fn effects(&self) -> Vec<&'static str> {
        vec!["far_field"]
    }
    fn access(&self) -> Access {
        Access { reads: Fields::FLUID_STATE, writes: Fields::FLUID_STATE, ..Access::default() }
    }
    fn run(&mut self, ctx: &mut Context<D>) -> Result<(), crate::error::SimError> {
        let nf = ctx.particles.n_fluid();
        let r2 = self.radius2;
        let p = ctx.particles.arrays_mut();
        p.velocities[..nf].par_iter_mut().zip(&p.positions[..nf]).with_min_len(crate::MIN_PAR_LEN_CHEAP).for_each(
            |(v, x)| {
                if beyond(x, r2) {
                    *v = Vector::<D>::zeros();
                }
            },
        );
        Ok(())
    }
}

/// Number of fluid particles beyond the radius (`r2` = infinity: none).
pub fn frozen_count<const D: usize>(ctx: &Context<D>, r2: f64) -> usize {
    let nf = ctx.particles.n_fluid();
    if !r2.is_finite() {
        return 0;
    }
    ctx.particles.positions()[..nf].iter().filter(|x| beyond(*x, r2)).count()
}
