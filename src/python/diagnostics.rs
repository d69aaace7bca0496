//! The engine's counters, diagnostics and guard limits as Python values.

use super::convert::scene_err;
use crate::step::guards::GuardLimits;
use crate::step::simulation::Simulation;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The float guard limits of `set_guard_limits`, in its argument order.
const GUARD_LIMIT_NAMES: [&str; 5] =
    ["penetration", "compression_warn", "compression_error", "pair_distance_warn", "pair_distance_error"];

/// Counters and current diagnostics.
pub fn diagnostics<'py, const D: usize>(py: Python<'py>, s: &Simulation<D>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let c = s.ctx.counters.snapshot();
    d.set_item("coincident_pairs", c[0])?;
    d.set_item("gradient_correction_blended", c[1])?;
    d.set_item("gradient_correction_blended_total", c[2])?;
    d.set_item("eos_clamps", c[3])?;
    d.set_item("dt_criterion", s.last_step.criterion.name())?;
    d.set_item("dt_acoustic", s.last_step.acoustic)?;
    d.set_item("fluid_fluid_pairs", s.ctx.neighbours.fluid_fluid.total())?;
    d.set_item("fluid_wall_pairs", s.ctx.neighbours.fluid_wall.total())?;
    d.set_item("active_walls", s.ctx.neighbours.active_walls.len())?;
    let r = s.scene.physics.far_field_radius.unwrap_or(f64::INFINITY);
    d.set_item("far_field_frozen", crate::physics::far_field::frozen_count(&s.ctx, r * r))?;
    d.set_item("pressure_noise", crate::step::diagnostics::pressure_noise(&s.ctx))?;
    let g = &s.guard_counters;
    d.set_item("max_compression", g.max_compression)?;
    d.set_item("min_pair_distance_dx", g.min_pair_distance)?;
    d.set_item("compression_warnings", g.compression_warnings)?;
    d.set_item("pair_distance_warnings", g.pair_distance_warnings)?;
    d.set_item("step_retries", s.step_retries)?;
    d.set_item("retried_steps", s.retried_steps)?;
    d.set_item("dt_retry_cap", s.dt_cap.is_finite().then_some(s.dt_cap))?;
    Ok(d)
}

/// The guard limits, by the names of `set_guard_limits`.
pub fn guard_limits<'py>(py: Python<'py>, l: &GuardLimits) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("penetration", l.penetration)?;
    d.set_item("compression_warn", l.compression_warn)?;
    d.set_item("compression_error", l.compression_error)?;
    d.set_item("pair_distance_warn", l.pair_distance_warn)?;
    d.set_item("pair_distance_error", l.pair_distance_error)?;
    d.set_item("max_retries", l.max_retries)?;
    Ok(d)
}

/// Check new guard limits before any is set (`limits` in the order of
/// `GUARD_LIMIT_NAMES`).
pub fn check_guard_limits(limits: [Option<f64>; 5], max_retries: Option<i64>) -> PyResult<()> {
    let limit = crate::step::guards::MAX_RETRIES_LIMIT;
    if let Some(n) = max_retries {
        if !(0..=limit as i64).contains(&n) {
            return Err(scene_err("max_retries", format!("must be a whole number in 0..={limit}, got {n}")));
        }
    }
    for (name, v) in GUARD_LIMIT_NAMES.into_iter().zip(limits) {
        if let Some(v) = v {
            if !(v.is_finite() && v >= 0.0) {
                return Err(scene_err(name, format!("must be a finite number >= 0, got {v}")));
            }
        }
    }
    Ok(())
}
