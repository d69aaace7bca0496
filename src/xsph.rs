//! XSPH position correction, paper eq. 3d as reconstructed (R4, PHYSICS.md
//! 5.1 eq. 5.4): dx_i/dt = v_i + 2 eps sum_{j in fluid} V_j (v*_ij - v_i) W_ij
//! (Riemann) or Monaghan's eps sum V_j (v_j - v_i) W_ij (classic). Walls are
//! excluded.

use crate::particles::Vector;
use crate::pipeline::{Context, Pass};
use crate::riemann::{Flux, SideState};
use rayon::prelude::*;

pub struct XsphPass<F> {
    pub flux: F,
}

impl<const D: usize, F: Flux<D>> Pass<D> for XsphPass<F> {
    fn name(&self) -> &'static str {
        "xsph"
    }
    fn effects(&self) -> Vec<&'static str> {
        vec!["xsph"]
    }
    fn run(&mut self, ctx: &mut Context<D>) -> Result<(), crate::error::SimError> {
        let nf = ctx.particles.n_fluid;
        let p = &ctx.particles;
        let nl = &ctx.neighbours;
        let kernel = ctx.kernel;
        let eos = ctx.eos;
        let eps2 = 2.0 * ctx.params.xsph;
        let flux = self.flux;
        let min_r = 1e-6 * kernel.h;
        let (balance, g) = (ctx.params.hydrostatic_balance, ctx.params.gravity);
        let state =
            |k: usize| SideState::new(p.velocities[k], p.densities[k], p.pressures[k], eos.sound(p.densities[k]));
        ctx.rates.xsph[..nf].par_iter_mut().with_min_len(crate::MIN_PAR_LEN).enumerate().for_each(|(i, out)| {
            let si = state(i);
            let mut s = Vector::<D>::zeros();
            for &j in nl.fluid_fluid.row(i) {
                let j = j as usize;
                let x_ij = nl.domain.displacement(&p.positions[i], &p.positions[j]);
                let r = x_ij.norm();
                if r < min_r {
                    continue;
                }
                let sj = state(j);
                let dp_static = if balance { 0.5 * (si.rho + sj.rho) * g.dot(&x_ij) } else { 0.0 };
                let fl = flux.pair(&si, &sj, &(x_ij / r), dp_static);
                s += fl.xsph * (p.masses[j] / p.densities[j] * kernel.w(r));
            }
            *out = s * eps2;
        });
        Ok(())
    }
}
