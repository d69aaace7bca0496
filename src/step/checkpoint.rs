//! Restarting from a checkpoint: the saved state, retry state, cached rates
//! and neighbour-list reference are written into the existing buffers, so
//! the numpy views of the particle arrays stay valid.

use crate::particles::Vector;
use crate::step::simulation::Simulation;

impl<const D: usize> Simulation<D> {
    /// Overwrite the dynamic state (restart from a checkpoint). Lengths are
    /// checked by the caller; buffers are written in place.
    #[allow(clippy::too_many_arguments)]
    pub fn restore_state(
        &mut self,
        positions: &[Vector<D>],
        velocities: &[Vector<D>],
        densities: &[f64],
        pressures: &[f64],
        energies: &[f64],
        time: f64,
        steps: u64,
        dt: f64,
        dt0_acoustic: f64,
        counters: [u64; 4],
    ) {
        let p = self.ctx.particles.arrays_mut();
        p.positions.copy_from_slice(positions);
        p.velocities.copy_from_slice(velocities);
        p.densities.copy_from_slice(densities);
        p.pressures.copy_from_slice(pressures);
        if !p.energies.is_empty() {
            p.energies.copy_from_slice(energies);
        }
        self.ctx.time = time;
        self.ctx.step = steps;
        self.dt = dt;
        // a checkpoint taken during a recovery restores its cap afterwards
        // (`restore_retry_state`)
        self.dt_cap = f64::INFINITY;
        self.dt0_acoustic = dt0_acoustic;
        self.ctx.counters.restore(counters);
        self.rates_valid = false;
    }

    /// The retry state of a checkpoint: the adaptive dt (the restored `dt`
    /// is the capped one), the recovery cap and the retry counters.
    pub fn restore_retry_state(&mut self, dt: f64, dt_cap: f64, step_retries: u64, retried_steps: u64) {
        self.dt = dt;
        self.dt_cap = dt_cap;
        self.step_retries = step_retries;
        self.retried_steps = retried_steps;
    }

    /// Overwrite the cached rates (checkpoint restart of the kick-drift-kick
    /// integrator, which reuses them).
    pub fn restore_rates(&mut self, acc: &[Vector<D>], drho: &[f64], de: &[f64], xsph: &[Vector<D>]) {
        let r = &mut self.ctx.rates;
        r.acc.copy_from_slice(acc);
        r.drho.copy_from_slice(drho);
        if !r.de.is_empty() {
            r.de.copy_from_slice(de);
        }
        if !r.xsph.is_empty() {
            r.xsph.copy_from_slice(xsph);
        }
        self.rates_valid = true;
    }

    /// Rebuild the neighbour lists from the reference positions of a
    /// checkpoint, so the restarted run sums in the same order.
    pub fn restore_neighbour_reference(&mut self, reference: &[Vector<D>]) {
        let nf = self.ctx.particles.n_fluid();
        self.ctx.neighbours.rebuild_from(reference, nf);
    }
}
