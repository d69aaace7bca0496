//! Gravity: the body force g on every fluid particle.

use crate::step::pipeline::{Access, Context, Fields, Pass};
use rayon::prelude::*;

/// Adds the body force g to every fluid particle.
pub struct GravityPass;

impl<const D: usize> Pass<D> for GravityPass {
    fn name(&self) -> &'static str {
        "gravity"
    }
    fn effects(&self) -> Vec<&'static str> {
        vec!["gravity"]
    }
    fn access(&self) -> Access {
        Access { adds: Fields::ACC, ..Access::default() }
    }
    fn run(&mut self, ctx: &mut Context<D>) -> Result<(), crate::error::SimError> {
        let g = ctx.params.gravity;
        let nf = ctx.particles.n_fluid();
        ctx.rates.acc[..nf].par_iter_mut().with_min_len(crate::MIN_PAR_LEN_CHEAP).for_each(|a| *a += g);
        Ok(())
    }
}
