//! Velocity damping, a post-step pass that relaxes a scene to rest before
//! the run proper (docs/theory.md §10.2).

use crate::step::pipeline::{Access, Context, Fields};
use rayon::prelude::*;

/// Velocity damping v <- (1 - d) v after every step: relaxes a scene to
/// rest before the run proper (docs/theory.md §10.2 uses d = 0.02).
pub struct DampingPass {
    pub fraction: f64,
}

impl<const D: usize> crate::step::pipeline::Pass<D> for DampingPass {
    fn name(&self) -> &'static str {
        "damping"
    }
    fn effects(&self) -> Vec<&'static str> {
        vec!["damping"]
    }
    fn access(&self) -> Access {
        Access { reads: Fields::FLUID_STATE, writes: Fields::FLUID_STATE, ..Access::default() }
    }
    fn run(&mut self, ctx: &mut Context<D>) -> Result<(), crate::error::SimError> {
        let nf = ctx.particles.n_fluid();
        let keep = 1.0 - self.fraction;
        ctx.particles.velocities_mut()[..nf]
            .par_iter_mut()
            .with_min_len(crate::MIN_PAR_LEN_CHEAP)
            .for_each(|v| *v *= keep);
        Ok(())
    }
}
