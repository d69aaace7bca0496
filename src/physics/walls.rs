//! Solid walls: fixed dummy particles with the pressure extrapolation of
//! Adami, Hu & Adams 2012 (docs/theory.md §8).
//!
//! Each rate evaluation gives every wall particle a pressure extrapolated
//! from its fluid neighbours, including the hydrostatic head, and the
//! matching density through the inverse EOS. With viscosity and no-slip
//! walls it also stores the velocity 2 v_w - v^_w that the viscous term sees.
//!
//! Only the active wall set (`NeighbourLists::active_walls`, the wall
//! particles within reach of the fluid until the next list build) is
//! extrapolated; every other wall particle keeps the state of a wall without
//! fluid support, which is what the extrapolation would give it.

use crate::step::diagnostics::Counters;
use crate::step::pipeline::{Access, Context, Fields, Pass};
use rayon::prelude::*;

pub struct WallStatePass<const D: usize> {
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
    /// Scratch: the states of the active walls, in active-set order.
    pub states: Vec<WallState<D>>,
}

impl<const D: usize> Pass<D> for WallStatePass<D> {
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
    fn access(&self) -> Access {
        Access {
            reads: Fields::FLUID_STATE | Fields::NEIGHBOURS,
            writes: Fields::WALL_STATE | Fields::WALL_VELOCITY.when(self.no_slip_velocity),
            ..Access::default()
        }
    }
    fn run(&mut self, ctx: &mut Context<D>) -> Result<(), crate::error::SimError> {
        let nf = ctx.particles.n_fluid();
        let kernel = ctx.kernel;
        let eos = ctx.eos;
        let g = ctx.params.gravity;
        let do_vel = self.no_slip_velocity;
        // a wall particle that no fluid particle can reach has the state of
        // a wall without fluid support (below); one that has left the
        // active set is returned to it once
        let p = &mut ctx.particles;
        for &w in &ctx.neighbours.released_walls {
            let k = nf + w as usize;
            p.pressures_mut()[k] = 0.0;
            p.densities_mut()[k] = eos.rest_density;
            if do_vel {
                ctx.wall_velocity[w as usize] = crate::particles::Vector::<D>::zeros();
            }
            if let Some(l) = ctx.wall_floor_lift.get_mut(w as usize) {
                *l = 0.0;
            }
        }
        ctx.neighbours.released_walls.clear();
        let nl = &ctx.neighbours;
        let dom = nl.domain;
        let (pos, vel) = (&p.positions(), &p.velocities());
        let (rho_f, p_f) = (&p.densities()[..nf], &p.pressures()[..nf]);
        let w0 = kernel.w(0.0);
        let floor = self.pressure_floor;
        // the state of active wall k (wall particle nf + active[k])
        let active = &nl.active_walls;
        let list = &nl.wall_fluid;
        let state = |k: usize| {
            let xw = pos[nf + active[k] as usize];
            let (mut sw, mut sp) = (0.0, 0.0);
            let mut srx = crate::particles::Vector::<D>::zeros();
            let mut sv = crate::particles::Vector::<D>::zeros();
            for &f in list.row(k) {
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
                return WallState {
                    p: 0.0,
                    rho: eos.rest_density,
                    v: crate::particles::Vector::<D>::zeros(),
                    lift: 0.0,
                    clamped: false,
                };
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
            // `lift` is what the floor added: the fluid-rates pass takes it
            // back out pair by pair (bounded so that no pair pulls, and
            // entirely for the density diffusion), because above a free
            // surface the floored pressure is not the hydrostatic
            // continuation of the fluid (see `FluidRatesPass::particle`).
            let raw = (sp + g.dot(&srx)) / sw;
            let pw = raw.max(floor);
            let (rw, clamped) = eos.density(pw);
            let pw = if clamped { eos.pressure(rw) } else { pw };
            // 2 v_w - v^_w with v_w = 0
            WallState { p: pw, rho: rw, v: -sv / sw, lift: pw - raw, clamped }
        };
        let mut states = std::mem::take(&mut self.states);
        (0..active.len()).into_par_iter().with_min_len(crate::MIN_PAR_LEN).map(state).collect_into_vec(&mut states);
        // the active walls are scattered over the wall range: the states
        // are gathered in parallel above and written back here in one pass
        let mut clamps = 0u64;
        for (&w, st) in active.iter().zip(&states) {
            let k = nf + w as usize;
            p.pressures_mut()[k] = st.p;
            p.densities_mut()[k] = st.rho;
            if do_vel {
                ctx.wall_velocity[w as usize] = st.v;
            }
            if let Some(l) = ctx.wall_floor_lift.get_mut(w as usize) {
                *l = st.lift;
            }
            clamps += st.clamped as u64;
        }
        self.states = states;
        Counters::add(&ctx.counters.eos_clamps, clamps);
        Ok(())
    }
}

/// The extrapolated state of one wall particle.
#[derive(Clone, Copy, Debug)]
pub struct WallState<const D: usize> {
    p: f64,
    rho: f64,
    /// Velocity seen by the no-slip viscous term, 2 v_w - v^_w.
    v: crate::particles::Vector<D>,
    /// p minus the unfloored extrapolation (>= 0 unless the EOS clamped).
    lift: f64,
    /// The inverse EOS clamped the density.
    clamped: bool,
}
