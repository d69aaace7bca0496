//! Checkpoint restarts: the checks and conversions of the arrays a
//! checkpoint gives back, for either dimension.

use super::convert::{scene_err, vectors};
use crate::step::simulation::Simulation;
use numpy::{PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;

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
