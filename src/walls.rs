//! Solid walls: fixed dummy particles with the pressure extrapolation of
//! Adami, Hu & Adams 2012 (docs/theory.md §8).
//!
//! Each rate evaluation gives every wall particle a pressure extrapolated
//! from its fluid neighbours, including the hydrostatic head, and the
//! matching density through the inverse EOS. With viscosity and no-slip
//! walls it also stores the velocity 2 v_w - v^_w that the viscous term sees.

use crate::diagnostics::Counters;
use crate::pipeline::{Context, Pass};
use rayon::prelude::*;

pub struct WallStatePass {
    /// Compute the no-slip wall velocity (viscosity on, no-slip walls).
    pub no_slip_velocity: bool,
    /// Lower bound of the wall pressure (Pa). Without IIF: p(rho0), so the
    /// wall never pulls (see `run`). With IIF the fluid's rest state is
    /// under tension (the EOS balances the IIF's bulk virial, about
    /// -3 sigma/h in 2D, docs/theory.md §7.3), and a wall that did not mirror it
    /// would push the drop away: no bound (-inf), or the relaxed drop's
    /// interior pressure, so the wall mirrors the rest state's tension but
    /// not the extra suction of a receding contact line.
    pub pressure_floor: f64,
}

impl<const D: usize> Pass<D> for WallStatePass {
    fn name(&self) -> &'static str {
        "wall_state"
    }
    fn effects(&self) -> Vec<&'static str> {
        if self.no_slip_velocity {
            vec!["walls", "viscosity"]
        } else {
            vec!["walls"]
        }
    }
    fn run(&mut self, ctx: &mut Context<D>) -> Result<(), crate::error::SimError> {
        let nf = ctx.particles.n_fluid;
        let kernel = ctx.kernel;
        let eos = ctx.eos;
        let g = ctx.params.gravity;
        let dom = ctx.neighbours.domain;
        let list = &ctx.neighbours.wall_fluid;
        let p = &mut ctx.particles;
        let (pos, vel) = (&p.positions, &p.velocities);
        let (rho_all, p_all) = (&mut p.densities, &mut p.pressures);
        let (rho_f, rho_w) = rho_all.split_at_mut(nf);
        let (p_f, p_w) = p_all.split_at_mut(nf);
        let (rho_f, p_f) = (&*rho_f, &*p_f);
        let w0 = kernel.w(0.0);
        let do_vel = self.no_slip_velocity;
        let floor = self.pressure_floor;
        // (p_w, rho_w, v_tilde, clamped) of wall particle w
        let state = |w: usize| {
            let xw = pos[nf + w];
            let (mut sw, mut sp) = (0.0, 0.0);
            let mut srx = crate::particles::Vector::<D>::zeros();
            let mut sv = crate::particles::Vector::<D>::zeros();
            for &f in list.row(w) {
                let f = f as usize;
                let x_wf = dom.displacement(&xw, &pos[f]);
                let wgt = kernel.w(x_wf.norm());
                sw += wgt;
                sp += p_f[f] * wgt;
                srx += x_wf * (rho_f[f] * wgt);
                if do_vel {
                    sv += vel[f] * wgt;
                }
            }
            if sw < 1e-12 * w0 {
                // no fluid support: p = 0, rho = rho0 (section 12)
                return (0.0, eos.rest_density, crate::particles::Vector::<D>::zeros(), false);
            }
            // the wall does not accelerate: a_w = 0. Without IIF the wall
            // never pulls on the fluid: the extrapolation is floored at the
            // rest-state pressure p(rho0), as DualSPHysics floors its
            // boundary density at rho0. Unfloored, wall particles beside and
            // above a free surface get p_f - rho g dz < 0 (and the
            // near-surface fluid's slight tension is mirrored), which sucks
            // the fluid next to the wall into it (measured: the dam break's
            // top particle 0.30-0.43 dx inside the left wall by T = 3, the
            // peer case's leak). With IIF the rest state is under tension
            // (see `pressure_floor`); adhesion itself is the fluid-wall
            // IIF's job (s_fw).
            let pw = ((sp + g.dot(&srx)) / sw).max(floor);
            let (rw, clamped) = eos.density(pw);
            let pw = if clamped { eos.pressure(rw) } else { pw };
            // 2 v_w - v^_w with v_w = 0
            (pw, rw, -sv / sw, clamped)
        };
        // Performance: each wall particle writes its own state in place in
        // the parallel loop (it used to collect into a fresh vector every
        // evaluation and copy it back serially).
        let clamps: u64 = if do_vel {
            (p_w, rho_w, &mut ctx.wall_velocity[..])
                .into_par_iter()
                .with_min_len(crate::MIN_PAR_LEN)
                .enumerate()
                .map(|(w, (pw, rw, vw))| {
                    let (a, b, v, c) = state(w);
                    (*pw, *rw, *vw) = (a, b, v);
                    c as u64
                })
                .sum()
        } else {
            (p_w, rho_w)
                .into_par_iter()
                .with_min_len(crate::MIN_PAR_LEN)
                .enumerate()
                .map(|(w, (pw, rw))| {
                    let (a, b, _, c) = state(w);
                    (*pw, *rw) = (a, b);
                    c as u64
                })
                .sum()
        };
        Counters::add(&ctx.counters.eos_clamps, clamps);
        Ok(())
    }
}
