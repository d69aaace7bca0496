//! Particle shifting (Lind et al. 2012, JCP 231:1499; Skillen et al. 2013,
//! CMAME 265:163): after each step every particle moves a little down the
//! gradient of the particle concentration, which keeps the distribution
//! uniform where flow stretches it (stagnation points, Taylor-Green
//! vortices) or packs it (pairing). Not in the paper; off unless asked.
//!
//! dr_i = -A h |v_i| dt sum_j V_j (1 + 0.2 (W_ij / W(dx))^4) grad_i W_ij,
//! limited to 0.05 dx per step. At the free surface (kernel sum below 0.9)
//! the component along the concentration gradient is removed, so surface
//! particles only slide along the surface.

use crate::particles::Vector;
use crate::physics::fluid_rates::Packed;
use crate::step::pipeline::{Access, Context, Fields, Pass};
use rayon::prelude::*;

/// The shifts of all fluid particles are computed before any is applied
/// (each reads its neighbours' positions). Memory: they are kept in the
/// `x` of the fluid-rates pass's packed inputs (`Context::packed`), which
/// every evaluation refreshes in full before reading them, so between
/// evaluations (this is a post-step pass) that buffer holds nothing else;
/// a scratch of its own would cost 16 bytes per fluid particle in 2D.
pub struct ShiftingPass {
    /// The coefficient A (2 is the usual choice).
    pub coefficient: f64,
}

impl<const D: usize> Pass<D> for ShiftingPass {
    fn name(&self) -> &'static str {
        "shifting"
    }
    fn effects(&self) -> Vec<&'static str> {
        vec!["shifting"]
    }
    fn access(&self) -> Access {
        Access {
            reads: Fields::FLUID_STATE,
            writes: Fields::FLUID_STATE | Fields::NEIGHBOURS | Fields::PACKED,
            ..Access::default()
        }
    }
    fn run(&mut self, ctx: &mut Context<D>) -> Result<(), crate::error::SimError> {
        let nf = ctx.particles.n_fluid();
        ctx.neighbours.update(ctx.particles.positions(), nf);
        let kernel = ctx.kernel;
        let h = kernel.h;
        let dx = ctx.params.dx;
        let dt = ctx.last_dt;
        let inv_w_dx = 1.0 / kernel.w(dx);
        let rho0 = ctx.eos.rest_density;
        let a = self.coefficient;
        let p = &ctx.particles;
        let nl = &ctx.neighbours;
        let mut shift = std::mem::take(&mut ctx.packed);
        if shift.len() < nf {
            shift.resize(nf, Packed::zero());
        }
        shift[..nf].par_iter_mut().with_min_len(crate::MIN_PAR_LEN).enumerate().for_each(|(i, out)| {
            let xi = p.positions()[i];
            let mut grad = Vector::<D>::zeros();
            let mut grad_c = Vector::<D>::zeros();
            let mut c = p.masses()[i] / p.densities()[i] * kernel.w(0.0);
            let mut add = |xj: &Vector<D>, vj: f64| {
                let x_ij = nl.domain.displacement(&xi, xj);
                let r = x_ij.norm();
                if r >= kernel.support() || r < 1e-6 * h {
                    return;
                }
                let w = kernel.w(r);
                let g = x_ij * (kernel.dw_over_r(r) * vj);
                let f = w * inv_w_dx;
                grad += g * (1.0 + 0.2 * f * f * f * f);
                grad_c += g;
                c += vj * w;
            };
            for &j in nl.fluid_fluid.row(i) {
                let j = j as usize;
                add(&p.positions()[j], p.masses()[j] / p.densities()[j]);
            }
            for &w in nl.fluid_wall.row(i) {
                let w = w as usize;
                add(&p.positions()[w], p.masses()[w] / rho0);
            }
            let mut dr = grad * (-a * h * p.velocities()[i].norm() * dt);
            if c < 0.9 {
                // free surface: keep only the tangential part
                let n2 = grad_c.norm_squared();
                if n2 > 0.0 {
                    dr -= grad_c * (dr.dot(&grad_c) / n2);
                }
            }
            let len = dr.norm();
            let cap = 0.05 * dx;
            if len > cap {
                dr *= cap / len;
            }
            out.x = dr;
        });
        let dom = ctx.neighbours.domain;
        let periodic = dom.any_periodic();
        ctx.particles.positions_mut()[..nf].par_iter_mut().with_min_len(crate::MIN_PAR_LEN_CHEAP).enumerate().for_each(
            |(i, x)| {
                for k in 0..D {
                    x[k] += shift[i].x[k];
                }
                if periodic {
                    dom.wrap(x);
                }
            },
        );
        ctx.packed = shift;
        Ok(())
    }
}
