//! Storing an option's value in the config: the kind's checks, then the
//! one match from an option's name to its field.

use super::schema::OptionKind::{Bool, Choice, Float, SignedFloat, Steps, Vector};
use super::schema::Value;
use super::{find, unknown};
use crate::error::SimError;
use crate::physics::surface_tension::SurfaceTensionModel;
use crate::physics::viscosity::ViscosityModel;
use crate::scene::{Formulation, IntegratorKind, PhysicsConfig};
use crate::step::pipeline::{WallMirror, WallSlip};

/// "'a', 'b' or 'c'", as the messages list the choices.
pub(super) fn quoted_list(choices: &[&str]) -> String {
    let q: Vec<String> = choices.iter().map(|c| format!("'{c}'")).collect();
    match q.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} or {last}", rest.join(", ")),
        _ => q.concat(),
    }
}

/// Check `value` against option `name`'s kind and store it in `p`.
///
/// `Value::None` on an optional option stores None where the config has an
/// `Option` and keeps the core's default where it has not (the Python layer
/// fills those in first). The match below is the only code that maps an
/// option's name to a field.
pub fn set(p: &mut PhysicsConfig, name: &str, value: Value<'_>) -> Result<(), SimError> {
    let Some(o) = find(name) else {
        return Err(unknown(name));
    };
    let bad_kind = || SimError::scene(name, format!("expected a {} value, got {value:?}", o.kind.name()));
    // the kind's own checks; everything after this matches on well-formed values
    match (o.kind, value) {
        (_, Value::None) if o.optional => {}
        (Bool, Value::Bool(_)) | (Float | SignedFloat, Value::Float(_)) | (Vector, Value::Vector(_)) => {}
        (Steps, Value::Steps(n)) if n < 0 => {
            return Err(SimError::scene(name, format!("must be >= 0 steps, got {n}")));
        }
        (Steps, Value::Steps(_)) => {}
        (Choice(choices), Value::Choice(c)) if !choices.contains(&c) => {
            return Err(SimError::scene(name, format!("must be {}, got '{c}'", quoted_list(choices))));
        }
        (Choice(_), Value::Choice(_)) => {}
        _ => return Err(bad_kind()),
    }
    let float = |v: Value<'_>| if let Value::Float(x) = v { Some(x) } else { None };
    let flag = |v: Value<'_>| matches!(v, Value::Bool(true));
    // None on a field without an Option keeps its value
    let keep_or = |current: f64, v: Value<'_>| float(v).unwrap_or(current);
    match (name, value) {
        ("formulation", Value::Choice(c)) => {
            p.formulation = match c {
                "classic" => Formulation::Classic,
                _ => Formulation::Riemann,
            }
        }
        ("riemann_limiter", v) => p.riemann_limiter = flag(v),
        ("limiter_eta", v) => p.limiter_eta = keep_or(p.limiter_eta, v),
        ("artificial_viscosity", v) => p.artificial_viscosity = keep_or(p.artificial_viscosity, v),
        ("artificial_viscosity_beta", v) => p.artificial_viscosity_beta = keep_or(p.artificial_viscosity_beta, v),
        ("viscosity", v) => p.viscosity = float(v),
        ("viscosity_model", Value::Choice(c)) => {
            p.viscosity_model = ViscosityModel::parse(c).ok_or_else(bad_kind)?;
        }
        ("wall_slip", Value::Choice(c)) => {
            p.wall_slip = match c {
                "free-slip" => WallSlip::FreeSlip,
                _ => WallSlip::NoSlip,
            }
        }
        ("wall_mirror", Value::Choice(c)) => {
            p.wall_mirror = match c {
                "normal" => WallMirror::Normal,
                _ => WallMirror::Full,
            }
        }
        ("shepard_every", Value::Steps(n)) => p.shepard_every = n as u64,
        ("gradient_correction", v) => p.gradient_correction = flag(v),
        ("csf_band", v) => p.csf_band = flag(v),
        ("riemann_reconstruction", v) => p.riemann_reconstruction = flag(v),
        ("energy", v) => p.energy = flag(v),
        ("xsph", v) => p.xsph = keep_or(p.xsph, v),
        ("gravity", Value::Vector(g)) => p.gravity = g.to_vec(),
        ("gravity", _) => {}
        ("sound_speed", v) => p.sound_speed = float(v),
        ("cfl", v) => p.cfl = keep_or(p.cfl, v),
        ("surface_tension", v) => p.surface_tension = float(v),
        ("surface_tension_model", Value::Choice(c)) => {
            p.surface_tension_model = SurfaceTensionModel::parse(c).ok_or_else(bad_kind)?;
        }
        ("contact_angle", v) => p.contact_angle = keep_or(p.contact_angle, v),
        ("reference_speed", v) => p.reference_speed = float(v),
        ("wall_pressure_floor", v) => p.wall_pressure_floor = float(v),
        ("background_pressure", v) => p.background_pressure = keep_or(p.background_pressure, v),
        ("integrator", Value::Choice(c)) => {
            p.integrator = match c {
                "kdk" => IntegratorKind::KickDriftKick,
                "pec" => IntegratorKind::PredictEvaluateCorrect,
                _ => IntegratorKind::Midpoint,
            }
        }
        ("hydrostatic_balance", v) => p.hydrostatic_balance = flag(v),
        ("xsph_energy_consistent", v) => p.xsph_energy_consistent = flag(v),
        ("far_field_radius", v) => p.far_field_radius = float(v),
        ("tensile_correction", v) => p.tensile_correction = keep_or(p.tensile_correction, v),
        ("shifting", v) => p.shifting = keep_or(p.shifting, v),
        ("damping", v) => p.damping = keep_or(p.damping, v),
        // a row in the table without an arm here: the tests catch it
        _ => return Err(SimError::scene(name, "option in the schema but not stored by options::set")),
    }
    Ok(())
}
