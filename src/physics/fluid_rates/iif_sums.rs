//! The IIF surface tension from the pair sums of the fluid-rates loop.

use crate::error::SimError;
use crate::step::pipeline::{Access, Context, Fields, Pass};
use rayon::prelude::*;

/// The IIF pass of the paper's surface tension (eqs. 15-16; the force law
/// and strengths are `surface_tension::iif`): adds sum_j f_ij / m_i to the
/// acceleration and writes each fluid particle's virial pressure p_vir,i =
/// sum_j x_ij . f_ij / (2 D V_i), from the pair sums the fluid-rates loop
/// gathered ([`super::PairSums`]). Bitwise what `surface_tension::IifPass`
/// computes with its own pair loop (tested), which is the reference.
pub struct IifSumPass {
    /// It also writes the conservative force for the energy-consistent
    /// XSPH (only for `access`; `run` follows the field's allocation).
    pub conservative: bool,
}

impl<const D: usize> Pass<D> for IifSumPass {
    fn name(&self) -> &'static str {
        "surface_tension"
    }
    fn effects(&self) -> Vec<&'static str> {
        vec!["surface_tension", "virial_pressure"]
    }
    fn access(&self) -> Access {
        Access {
            reads: Fields::FLUID_STATE | Fields::PAIR_SUMS,
            writes: Fields::VIRIAL_PRESSURE | Fields::CONSERVATIVE.when(self.conservative),
            adds: Fields::ACC,
            overrides: Fields::NONE,
        }
    }
    fn run(&mut self, ctx: &mut Context<D>) -> Result<(), SimError> {
        let nf = ctx.particles.n_fluid();
        let p = &ctx.particles;
        let sums = &ctx.pair_sums[..nf];
        let virial_scale = 1.0 / (2.0 * D as f64);
        let rates = &mut ctx.rates;
        let virial = &mut ctx.virial_pressure;
        if rates.conservative.is_empty() {
            rates.acc[..nf]
                .par_iter_mut()
                .zip(&mut virial[..nf])
                .with_min_len(crate::MIN_PAR_LEN_CHEAP)
                .enumerate()
                .for_each(|(i, (a, pv))| {
                    let (f, v) = (sums[i].force, sums[i].virial);
                    *a += f / p.masses()[i];
                    *pv = v * virial_scale * p.densities()[i] / p.masses()[i];
                });
        } else {
            // the energy-consistent XSPH pass needs the conservative force
            // F_i = f_i + m_i g on its own
            let g = ctx.params.gravity;
            rates.acc[..nf]
                .par_iter_mut()
                .zip(&mut rates.conservative[..nf])
                .zip(&mut virial[..nf])
                .with_min_len(crate::MIN_PAR_LEN_CHEAP)
                .enumerate()
                .for_each(|(i, ((a, c), pv))| {
                    let (f, v) = (sums[i].force, sums[i].virial);
                    *a += f / p.masses()[i];
                    *c = f + g * p.masses()[i];
                    *pv = v * virial_scale * p.densities()[i] / p.masses()[i];
                });
        }
        Ok(())
    }
}
