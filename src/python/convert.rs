//! Conversions between Python objects and the core's types.

use super::{DivergenceError, SceneError, StabilityError};
use crate::error::SimError;
use crate::numerics::kernel::KernelKind;
use crate::options::{self, NoneMeans, OptionKind, Value, PHYSICS_OPTIONS};
use crate::particles::Vector;
use crate::scene::{PhysicsConfig, SceneConfig};
use numpy::{PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

pub fn to_pyerr(py: Python<'_>, e: SimError) -> PyErr {
    let msg = e.to_string();
    match e {
        SimError::Scene { field, .. } => {
            let err = SceneError::new_err(msg);
            let _ = err.value(py).setattr("field", field);
            err
        }
        SimError::Divergence { quantity, particle, step, pass, time, retry } => {
            let err = DivergenceError::new_err(msg);
            let v = err.value(py);
            let _ = v.setattr("quantity", quantity);
            let _ = v.setattr("particle", particle);
            let _ = v.setattr("step", step);
            let _ = v.setattr("pass_name", pass);
            let _ = v.setattr("time", time);
            set_retry(v, retry);
            err
        }
        SimError::Stability { hazard, step, retry, .. } => {
            let err = StabilityError::new_err(msg);
            let v = err.value(py);
            let _ = v.setattr("hazard", hazard);
            let _ = v.setattr("step", step);
            set_retry(v, retry);
            err
        }
    }
}

/// `retries` (how often the step was retried at half the dt) and `dt` (the
/// dt of its last attempt, s; None when it ran at its adaptive dt) on a
/// stopped step's exception.
fn set_retry(v: &Bound<'_, pyo3::exceptions::PyBaseException>, retry: crate::error::Retried) {
    let _ = v.setattr("retries", retry.retries);
    let _ = v.setattr("dt", retry.applies().then_some(retry.dt));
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

/// The option dictionary of `Physics.resolved` into a config: one loop over
/// the schema, extracting the Python type each option's kind needs. A
/// missing key or None keeps the core's default (which is None for every
/// `Option` field).
pub fn physics(d: &Bound<'_, PyDict>) -> PyResult<PhysicsConfig> {
    let py = d.py();
    for k in d.keys() {
        let k: String = k.extract()?;
        if options::find(&k).is_none() {
            return Err(to_pyerr(py, options::unknown(&k)));
        }
    }
    let mut p = PhysicsConfig::default();
    for o in PHYSICS_OPTIONS {
        let name = o.name;
        let stored = match o.kind {
            OptionKind::Bool => get::<bool>(d, name)?.map(|v| options::set(&mut p, name, Value::Bool(v))),
            OptionKind::Float | OptionKind::SignedFloat => {
                get::<f64>(d, name)?.map(|v| options::set(&mut p, name, Value::Float(v)))
            }
            OptionKind::Steps => get::<i64>(d, name)?.map(|v| options::set(&mut p, name, Value::Steps(v))),
            OptionKind::Choice(_) => get::<String>(d, name)?.map(|v| options::set(&mut p, name, Value::Choice(&v))),
            OptionKind::Vector => get::<Vec<f64>>(d, name)?.map(|v| options::set(&mut p, name, Value::Vector(&v))),
        };
        stored.transpose().map_err(|e| to_pyerr(py, e))?;
    }
    Ok(p)
}

fn value_to_py<'py>(py: Python<'py>, v: Value<'_>) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::None => py.None().into_bound(py),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Float(x) => x.into_pyobject(py)?.into_any(),
        Value::Steps(n) => n.into_pyobject(py)?.into_any(),
        Value::Choice(c) => c.into_pyobject(py)?.into_any(),
        Value::Vector(g) => PyTuple::new(py, g)?.into_any(),
    })
}

/// `options::PHYSICS_OPTIONS` as a list of plain dicts (see `_core.pyi`).
#[pyfunction]
pub fn physics_options(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
    let out = PyList::empty(py);
    for o in PHYSICS_OPTIONS {
        let d = PyDict::new(py);
        d.set_item("name", o.name)?;
        d.set_item("kind", o.kind.name())?;
        d.set_item("optional", o.optional)?;
        d.set_item("default", value_to_py(py, o.default)?)?;
        d.set_item("choices", PyTuple::new(py, o.kind.choices())?)?;
        d.set_item("unit", o.unit)?;
        d.set_item("doc", o.doc)?;
        d.set_item("details", o.details)?;
        let none_means = PyDict::new(py);
        match o.none_means {
            NoneMeans::Itself => none_means.set_item("rule", "itself")?,
            NoneMeans::ByChoice { option, values } => {
                none_means.set_item("rule", "by_choice")?;
                none_means.set_item("option", option)?;
                let m = PyDict::new(py);
                for &(c, v) in values {
                    m.set_item(c, v)?;
                }
                none_means.set_item("values", m)?;
            }
            NoneMeans::StandardGravity(g) => {
                none_means.set_item("rule", "standard_gravity")?;
                none_means.set_item("magnitude", g)?;
            }
        }
        d.set_item("none_means", none_means)?;
        out.append(d)?;
    }
    Ok(out)
}

/// The scene of an engine, from the arrays and options it is given.
#[allow(clippy::too_many_arguments)]
pub fn scene<const D: usize>(
    dx: f64,
    smoothing_ratio: f64,
    kernel: KernelKind,
    rest_density: f64,
    fluid_positions: &PyReadonlyArray2<'_, f64>,
    fluid_velocities: &PyReadonlyArray2<'_, f64>,
    fluid_densities: &PyReadonlyArray1<'_, f64>,
    fluid_masses: &PyReadonlyArray1<'_, f64>,
    wall_positions: &PyReadonlyArray2<'_, f64>,
    domain: Option<(Vec<f64>, Vec<f64>)>,
    periodic: Vec<bool>,
    phys: crate::scene::PhysicsConfig,
) -> PyResult<SceneConfig<D>> {
    let domain = match domain {
        None => None,
        Some((lo, hi)) => {
            if lo.len() != D || hi.len() != D {
                return Err(scene_err("domain", format!("lo and hi need {D} components")));
            }
            Some((Vector::<D>::from_column_slice(&lo), Vector::<D>::from_column_slice(&hi)))
        }
    };
    if periodic.len() != D {
        return Err(scene_err("periodic", format!("needs {D} flags, got {}", periodic.len())));
    }
    let mut per = [false; D];
    per.copy_from_slice(&periodic);
    Ok(SceneConfig {
        dx,
        smoothing_ratio,
        kernel,
        rest_density,
        fluid_positions: vectors::<D>("fluid_positions", fluid_positions)?,
        fluid_velocities: vectors::<D>("fluid_velocities", fluid_velocities)?,
        fluid_densities: fluid_densities.as_array().to_vec(),
        fluid_masses: fluid_masses.as_array().to_vec(),
        wall_positions: vectors::<D>("wall_positions", wall_positions)?,
        domain,
        periodic: per,
        physics: phys,
    })
}
