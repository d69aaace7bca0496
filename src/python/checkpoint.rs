//! Checkpoint restarts: the engine's methods that save and restore the
//! state beyond the views, and the checks and conversions of the arrays a
//! checkpoint gives back, for either dimension.

use super::convert::{scene_err, vectors};
use super::engine::{with_sim, Engine, Inner};
use crate::step::simulation::Simulation;
use numpy::{PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The scalar part of a saved state.
pub struct State<'a> {
    pub rho: &'a [f64],
    pub p: &'a [f64],
    pub e: &'a [f64],
    pub time: f64,
    pub steps: u64,
    pub dt: f64,
    pub dt0_acoustic: f64,
    pub counters: [u64; 4],
}

/// Restore the cached rates (shapes of `acc` and `drho` checked by the caller).
pub fn restore_rates<const D: usize>(
    s: &mut Simulation<D>,
    acc: &PyReadonlyArray2<'_, f64>,
    drho: &[f64],
    de: &[f64],
    xsph: &PyReadonlyArray2<'_, f64>,
) -> PyResult<()> {
    let a = vectors::<D>("acc", acc)?;
    let x = if xsph.shape()[0] == 0 { Vec::new() } else { vectors::<D>("xsph", xsph)? };
    if (s.ctx.rates.de.len() != de.len()) || (s.ctx.rates.xsph.len() != x.len()) {
        return Err(scene_err("checkpoint", "cached rates do not match the physics switches"));
    }
    s.restore_rates(&a, drho, de, &x);
    Ok(())
}

/// Restore the dynamic state (array shapes checked by the caller).
pub fn restore_state<const D: usize>(
    s: &mut Simulation<D>,
    positions: &PyReadonlyArray2<'_, f64>,
    velocities: &PyReadonlyArray2<'_, f64>,
    st: State<'_>,
) -> PyResult<()> {
    let n = s.ctx.particles.len();
    if !st.e.is_empty() && st.e.len() != n {
        return Err(scene_err("checkpoint", "energies do not match"));
    }
    let (x, v) = (vectors::<D>("positions", positions)?, vectors::<D>("velocities", velocities)?);
    s.restore_state(&x, &v, st.rho, st.p, st.e, st.time, st.steps, st.dt, st.dt0_acoustic, st.counters);
    Ok(())
}

/// The state a checkpoint saves and restores beyond the views.
#[pymethods]
impl Engine {
    /// Internal: (dt0_acoustic, counters) for checkpoints.
    fn checkpoint_extras(&self) -> (f64, Vec<u64>) {
        with_sim!(&self.inner, s => (s.dt0_acoustic, s.ctx.counters.snapshot().to_vec()))
    }

    /// Internal: the guard limits, by the names of `set_guard_limits`
    /// (checkpoints).
    fn guard_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        with_sim!(&self.inner, s => super::diagnostics::guard_limits(py, &s.guard_limits))
    }

    /// Internal: (adaptive dt, recovery cap or None, step retries, retried
    /// steps) for checkpoints.
    fn retry_state(&self) -> (f64, Option<f64>, u64, u64) {
        with_sim!(&self.inner, s => (s.dt, s.dt_cap.is_finite().then_some(s.dt_cap), s.step_retries, s.retried_steps))
    }

    /// Internal: restore `retry_state` from a checkpoint (after `restore_state`).
    fn restore_retry_state(
        &mut self,
        dt: f64,
        dt_cap: Option<f64>,
        step_retries: u64,
        retried_steps: u64,
    ) -> PyResult<()> {
        let cap = dt_cap.unwrap_or(f64::INFINITY);
        if !(dt.is_finite() && dt > 0.0 && cap > 0.0) {
            return Err(scene_err("checkpoint", format!("bad retry state: dt {dt}, cap {cap}")));
        }
        with_sim!(&mut self.inner, s => s.restore_retry_state(dt, cap, step_retries, retried_steps));
        Ok(())
    }

    /// Internal: (acc, drho, de, xsph, valid) cached rates (checkpoints).
    #[allow(clippy::type_complexity)]
    fn cached_rates(&self) -> (Vec<Vec<f64>>, Vec<f64>, Vec<f64>, Vec<Vec<f64>>, bool) {
        with_sim!(&self.inner, s => {
            let r = &s.ctx.rates;
            (
                r.acc.iter().map(|v| v.iter().copied().collect()).collect(),
                r.drho.clone(),
                r.de.clone(),
                r.xsph.iter().map(|v| v.iter().copied().collect()).collect(),
                s.rates_valid,
            )
        })
    }

    /// Internal: restore cached rates from a checkpoint.
    fn restore_rates(
        &mut self,
        acc: PyReadonlyArray2<'_, f64>,
        drho: PyReadonlyArray1<'_, f64>,
        de: PyReadonlyArray1<'_, f64>,
        xsph: PyReadonlyArray2<'_, f64>,
    ) -> PyResult<()> {
        let nf = self.n_fluid();
        let dim = self.dim();
        if acc.shape() != [nf, dim] || drho.len() != nf {
            return Err(scene_err("checkpoint", "cached rates do not match the scene"));
        }
        let (dr, e) = (drho.as_array().to_vec(), de.as_array().to_vec());
        with_sim!(&mut self.inner, s => super::checkpoint::restore_rates(s, &acc, &dr, &e, &xsph))
    }

    /// Internal: positions at the last neighbour-list build (checkpoints).
    fn neighbour_reference<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let rows: Vec<Vec<f64>> = with_sim!(&self.inner, s => s.ctx.neighbours.reference().iter().map(|v| v.iter().copied().collect()).collect());
        PyArray2::from_vec2(py, &rows).unwrap_or_else(|_| PyArray2::zeros(py, [0, self.dim()], false))
    }

    /// Internal: rebuild the neighbour lists from checkpointed reference positions.
    fn restore_neighbour_reference(&mut self, reference: PyReadonlyArray2<'_, f64>) -> PyResult<()> {
        let n = self.n_particles();
        if reference.shape() != [n, self.dim()] {
            return Err(scene_err("checkpoint", "neighbour reference positions do not match the scene"));
        }
        match &mut self.inner {
            Inner::D2(s) => s.restore_neighbour_reference(&vectors::<2>("reference", &reference)?),
            Inner::D3(s) => s.restore_neighbour_reference(&vectors::<3>("reference", &reference)?),
        }
        Ok(())
    }

    /// Internal: overwrite the dynamic state from a checkpoint.
    #[allow(clippy::too_many_arguments)]
    fn restore_state(
        &mut self,
        positions: PyReadonlyArray2<'_, f64>,
        velocities: PyReadonlyArray2<'_, f64>,
        densities: PyReadonlyArray1<'_, f64>,
        pressures: PyReadonlyArray1<'_, f64>,
        energies: PyReadonlyArray1<'_, f64>,
        time: f64,
        steps: u64,
        dt: f64,
        dt0_acoustic: f64,
        counters: Vec<u64>,
    ) -> PyResult<()> {
        let n = self.n_particles();
        let dim = self.dim();
        if positions.shape() != [n, dim] || velocities.shape() != [n, dim] {
            return Err(scene_err(
                "checkpoint",
                format!("particle arrays do not match the scene ({n} particles, {dim}D)"),
            ));
        }
        if densities.len() != n || pressures.len() != n || counters.len() != 4 {
            return Err(scene_err("checkpoint", "scalar arrays do not match the scene"));
        }
        let c = [counters[0], counters[1], counters[2], counters[3]];
        let (rho, p, e) = (densities.as_array().to_vec(), pressures.as_array().to_vec(), energies.as_array().to_vec());
        let state = super::checkpoint::State { rho: &rho, p: &p, e: &e, time, steps, dt, dt0_acoustic, counters: c };
        with_sim!(&mut self.inner, s => super::checkpoint::restore_state(s, &positions, &velocities, state))
    }
}
