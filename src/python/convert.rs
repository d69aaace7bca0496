//! Conversions between Python objects and the core's types.

use super::{DivergenceError, SceneError, StabilityError};
use crate::error::SimError;
use crate::particles::Vector;
use crate::pipeline::WallSlip;
use crate::scene::{Formulation, IntegratorKind, PhysicsConfig};
use crate::surface_tension::SurfaceTensionModel;
use numpy::PyReadonlyArray2;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

pub fn to_pyerr(py: Python<'_>, e: SimError) -> PyErr {
    let msg = e.to_string();
    match e {
        SimError::Scene { field, .. } => {
            let err = SceneError::new_err(msg);
            let _ = err.value(py).setattr("field", field);
            err
        }
        SimError::Divergence { quantity, particle, step, pass, time } => {
            let err = DivergenceError::new_err(msg);
            let v = err.value(py);
            let _ = v.setattr("quantity", quantity);
            let _ = v.setattr("particle", particle);
            let _ = v.setattr("step", step);
            let _ = v.setattr("pass_name", pass);
            let _ = v.setattr("time", time);
            err
        }
        SimError::Stability { hazard, step, .. } => {
            let err = StabilityError::new_err(msg);
            let _ = err.value(py).setattr("hazard", hazard);
            let _ = err.value(py).setattr("step", step);
            err
        }
    }
}

pub fn scene_err(field: &str, msg: impl Into<String>) -> PyErr {
    SceneError::new_err(format!("{field}: {}", msg.into()))
}

/// An (N, D) float64 array into vectors; shape errors name the field.
pub fn vectors<const D: usize>(field: &str, a: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<Vector<D>>> {
    let v = a.as_array();
    if v.ncols() != D {
        return Err(scene_err(field, format!("must have shape (N, {D}), got {:?}", v.shape())));
    }
    Ok(v.rows().into_iter().map(|r| Vector::<D>::from_iterator(r.iter().copied())).collect())
}

fn get<'py, T: FromPyObjectOwned<'py>>(d: &Bound<'py, PyDict>, key: &str) -> PyResult<Option<T>> {
    match d.get_item(key)? {
        None => Ok(None),
        Some(v) if v.is_none() => Ok(None),
        Some(v) => v.extract::<T>().map(Some).map_err(|_| {
            PyTypeError::new_err(format!(
                "physics option '{key}': wrong type {}",
                v.get_type().name().map(|n| n.to_string()).unwrap_or_default()
            ))
        }),
    }
}

pub const PHYSICS_KEYS: &[&str] = &[
    "formulation",
    "riemann_limiter",
    "limiter_eta",
    "artificial_viscosity",
    "artificial_viscosity_beta",
    "viscosity",
    "wall_slip",
    "shepard_every",
    "gradient_correction",
    "energy",
    "xsph",
    "gravity",
    "sound_speed",
    "cfl",
    "surface_tension",
    "surface_tension_model",
    "contact_angle",
    "reference_speed",
    "wall_pressure_floor",
    "background_pressure",
    "integrator",
    "hydrostatic_balance",
    "xsph_energy_consistent",
    "far_field_radius",
    "tensile_correction",
    "shifting",
    "damping",
];

pub fn physics(d: &Bound<'_, PyDict>) -> PyResult<PhysicsConfig> {
    for k in d.keys() {
        let k: String = k.extract()?;
        if !PHYSICS_KEYS.contains(&k.as_str()) {
            return Err(scene_err(&k, format!("unknown physics option; known options: {}", PHYSICS_KEYS.join(", "))));
        }
    }
    let mut p = PhysicsConfig::default();
    if let Some(f) = get::<String>(d, "formulation")? {
        p.formulation = match f.as_str() {
            "riemann" => Formulation::Riemann,
            "classic" => Formulation::Classic,
            _ => return Err(scene_err("formulation", format!("must be 'riemann' or 'classic', got '{f}'"))),
        };
    }
    if let Some(v) = get(d, "riemann_limiter")? {
        p.riemann_limiter = v;
    }
    if let Some(v) = get(d, "limiter_eta")? {
        p.limiter_eta = v;
    }
    if let Some(v) = get(d, "artificial_viscosity")? {
        p.artificial_viscosity = v;
    }
    if let Some(v) = get(d, "artificial_viscosity_beta")? {
        p.artificial_viscosity_beta = v;
    }
    p.viscosity = get(d, "viscosity")?;
    if let Some(s) = get::<String>(d, "wall_slip")? {
        p.wall_slip = match s.as_str() {
            "no-slip" => WallSlip::NoSlip,
            "free-slip" => WallSlip::FreeSlip,
            _ => return Err(scene_err("wall_slip", format!("must be 'no-slip' or 'free-slip', got '{s}'"))),
        };
    }
    if let Some(v) = get::<i64>(d, "shepard_every")? {
        if v < 0 {
            return Err(scene_err("shepard_every", format!("must be >= 0 steps, got {v}")));
        }
        p.shepard_every = v as u64;
    }
    if let Some(v) = get(d, "gradient_correction")? {
        p.gradient_correction = v;
    }
    if let Some(v) = get(d, "damping")? {
        p.damping = v;
    }
    if let Some(v) = get(d, "shifting")? {
        p.shifting = v;
    }
    if let Some(v) = get(d, "tensile_correction")? {
        p.tensile_correction = v;
    }
    if let Some(v) = get(d, "hydrostatic_balance")? {
        p.hydrostatic_balance = v;
    }
    if let Some(v) = get(d, "xsph_energy_consistent")? {
        p.xsph_energy_consistent = v;
    }
    p.far_field_radius = get(d, "far_field_radius")?;
    if let Some(v) = get(d, "energy")? {
        p.energy = v;
    }
    if let Some(v) = get(d, "xsph")? {
        p.xsph = v;
    }
    if let Some(v) = get::<Vec<f64>>(d, "gravity")? {
        p.gravity = v;
    }
    p.sound_speed = get(d, "sound_speed")?;
    if let Some(v) = get(d, "cfl")? {
        p.cfl = v;
    }
    p.surface_tension = get(d, "surface_tension")?;
    if let Some(m) = get::<String>(d, "surface_tension_model")? {
        p.surface_tension_model = SurfaceTensionModel::parse(&m).ok_or_else(|| {
            scene_err("surface_tension_model", format!("must be 'csf' or 'iif_paper', got '{m}'"))
        })?;
    }
    if let Some(v) = get(d, "contact_angle")? {
        p.contact_angle = v;
    }
    p.reference_speed = get(d, "reference_speed")?;
    p.wall_pressure_floor = get(d, "wall_pressure_floor")?;
    if let Some(v) = get(d, "background_pressure")? {
        p.background_pressure = v;
    }
    if let Some(s) = get::<String>(d, "integrator")? {
        p.integrator = match s.as_str() {
            "midpoint" => IntegratorKind::Midpoint,
            "kdk" => IntegratorKind::KickDriftKick,
            "pec" => IntegratorKind::PredictEvaluateCorrect,
            _ => return Err(scene_err("integrator", format!("must be 'midpoint', 'kdk' or 'pec', got '{s}'"))),
        };
    }
    Ok(p)
}
