//! The physics options, described once.
//!
//! [`PHYSICS_OPTIONS`] is the single table of every option of
//! [`PhysicsConfig`]: its name, kind, default, unit, choices and doc. The
//! Python bindings loop over it to read an option dictionary, the Python
//! layer builds `Physics` (defaults, type checks, docstring) from it, and the
//! typed stub is generated from it. [`set`] is the one place that stores a
//! value in the config. Adding an option: a field in `PhysicsConfig` (and its
//! `Default`), a row here and an arm in [`set`]; the tests below fail until
//! the three agree.
//!
//! Kinds check the type and sign of a value; ranges that are physics (cfl in
//! (0, 1], a contact angle in (0, 180) degrees) stay in
//! `SceneConfig::validate`, which sees the whole scene.

use crate::error::SimError;
use crate::physics::surface_tension::SurfaceTensionModel;
use crate::physics::viscosity::ViscosityModel;
use crate::scene::{Formulation, IntegratorKind, PhysicsConfig};
use crate::step::pipeline::WallSlip;

/// What values an option takes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OptionKind {
    Bool,
    /// A finite number >= 0.
    Float,
    /// A finite number of either sign (pressures).
    SignedFloat,
    /// A whole number of steps >= 0.
    Steps,
    /// One of these strings.
    Choice(&'static [&'static str]),
    /// One finite component per axis (2 or 3).
    Vector,
}

impl OptionKind {
    /// The name the Python layer dispatches on.
    pub fn name(self) -> &'static str {
        match self {
            Self::Bool => "bool",
            Self::Float => "float",
            Self::SignedFloat => "signed_float",
            Self::Steps => "steps",
            Self::Choice(_) => "choice",
            Self::Vector => "vector",
        }
    }

    pub fn choices(self) -> &'static [&'static str] {
        match self {
            Self::Choice(c) => c,
            _ => &[],
        }
    }
}

/// An option's value. Borrowed, so the table's defaults are constants and a
/// parsed value needs no copy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value<'a> {
    None,
    Bool(bool),
    Float(f64),
    Steps(i64),
    Choice(&'a str),
    Vector(&'a [f64]),
}

/// What `None` stands for. The core never sees the filled-in defaults'
/// `None`: the Python layer replaces it before building the engine, because
/// the value depends on the dimension or on another option.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum NoneMeans {
    /// None reaches the core as is: the effect is off, or the core chooses
    /// the value from the scene.
    Itself,
    /// The value follows the choice made for another option:
    /// `(choice, value)` for each of its choices.
    ByChoice { option: &'static str, values: &'static [(&'static str, f64)] },
    /// Standard gravity of this magnitude (m/s^2), along -y in 2D and -z in 3D.
    StandardGravity(f64),
}

/// One physics option.
#[derive(Clone, Copy, Debug)]
pub struct OptionSpec {
    pub name: &'static str,
    pub kind: OptionKind,
    /// Whether `None` is a valid value (see `none_means`).
    pub optional: bool,
    /// The default of `dropsph.Physics()`.
    pub default: Value<'static>,
    pub none_means: NoneMeans,
    /// SI unit, "" for dimensionless numbers, switches and choices.
    pub unit: &'static str,
    /// One line, for tables.
    pub doc: &'static str,
    /// Further sentences for the `Physics` docstring ("" if none).
    pub details: &'static str,
}

const fn spec(name: &'static str, kind: OptionKind, default: Value<'static>, unit: &'static str) -> OptionSpec {
    OptionSpec { name, kind, optional: false, default, none_means: NoneMeans::Itself, unit, doc: "", details: "" }
}

impl OptionSpec {
    /// An option whose default is None.
    const fn optional(mut self) -> Self {
        self.optional = true;
        self.default = Value::None;
        self
    }
    const fn none_means(mut self, n: NoneMeans) -> Self {
        self.none_means = n;
        self
    }
    const fn doc(mut self, doc: &'static str) -> Self {
        self.doc = doc;
        self
    }
    const fn details(mut self, details: &'static str) -> Self {
        self.details = details;
        self
    }

    /// The value the core's `PhysicsConfig::default()` holds, where the
    /// `Physics()` default is a None that the Python layer fills in from
    /// another option's default. None when the fill-in needs the scene
    /// (gravity: the core has no default, the Python layer always sends it).
    pub fn core_default(&self) -> Value<'static> {
        match (self.default, self.none_means) {
            (Value::None, NoneMeans::ByChoice { option, values }) => {
                let chosen = find(option).map(|o| o.default);
                values
                    .iter()
                    .find(|(c, _)| Some(Value::Choice(c)) == chosen)
                    .map(|&(_, v)| Value::Float(v))
                    .unwrap_or(Value::None)
            }
            (v, _) => v,
        }
    }
}

use OptionKind::{Bool, Choice, Float, SignedFloat, Steps, Vector};

/// Standard gravity in m/s^2.
pub const STANDARD_GRAVITY: f64 = 9.81;

/// Every physics option, in the order `Physics` lists them.
pub const PHYSICS_OPTIONS: &[OptionSpec] = &[
    spec("formulation", Choice(&["riemann", "classic"]), Value::Choice("riemann"), "")
        .doc("Riemann-solver SPH (paper eqs. 3-4) or classical WCSPH."),
    spec("riemann_limiter", Bool, Value::Bool(true), "")
        .doc("Low-dissipation limiter of Zhang, Hu & Adams 2017 (True) or the paper's full acoustic solver (False)."),
    spec("limiter_eta", Float, Value::Float(3.0), "").doc("Limiter coefficient eta."),
    spec("artificial_viscosity", Float, Value::None, "")
        .optional()
        .none_means(NoneMeans::ByChoice { option: "formulation", values: &[("riemann", 0.0), ("classic", 0.1)] })
        .doc("Monaghan alpha; None = 0 (Riemann) or 0.1 (classic).")
        .details(
            "The Riemann formulation's own dissipation plays the role of alpha; 0.1 for the classic one \
             is PySPH's choice (docs/theory.md §5.1).",
        ),
    spec("artificial_viscosity_beta", Float, Value::Float(0.0), "").doc("Monaghan beta."),
    spec("viscosity", Float, Value::None, "Pa s")
        .optional()
        .doc("Dynamic viscosity mu (laminar term, see viscosity_model); None = off."),
    spec("viscosity_model", Choice(&["morris", "monaghan_cleary"]), Value::Choice("morris"), "")
        .doc("Discrete form of the laminar viscous force: Morris et al. 1997 or Monaghan-Cleary.")
        .details(
            "``\"morris\"``: Morris, Fox & Zhu 1997, the pair force along v_ij; it approximates mu lap(u), \
             so it dissipates only mu |grad u|^2, half the physical 2 mu e:e of a pure strain, and a \
             free-surface potential flow (a drop's oscillation) is damped too little. \
             ``\"monaghan_cleary\"``: Monaghan 2005 / Cleary 1998 / Español & Revenga 2003, the pair force \
             along x_ij proportional to v_ij . x_ij; it dissipates 2 mu e:e (docs/theory.md §5.1).",
        ),
    spec("wall_slip", Choice(&["no-slip", "free-slip"]), Value::Choice("no-slip"), "").doc("Viscous wall condition."),
    spec("shepard_every", Steps, Value::Steps(0), "").doc("Shepard density re-initialisation every N steps; 0 = off."),
    spec("gradient_correction", Bool, Value::Bool(false), "").doc("Kernel-gradient correction (paper eqs. 13-14)."),
    spec("energy", Bool, Value::Bool(false), "").doc("Integrate the internal energy equation (diagnostic only)."),
    spec("xsph", Float, Value::Float(0.0), "").doc("XSPH epsilon; 0 = off."),
    spec("gravity", Vector, Value::None, "m/s^2")
        .optional()
        .none_means(NoneMeans::StandardGravity(STANDARD_GRAVITY))
        .doc("Gravity vector; None = standard gravity along -y (2D) or -z (3D).")
        .details("A zero vector switches the gravity pass off."),
    spec("sound_speed", Float, Value::None, "m/s")
        .optional()
        .doc("Artificial sound speed c0; None = chosen from the scene."),
    spec("cfl", Float, Value::Float(0.25), "").doc("Courant number of the acoustic time-step limit."),
    spec("surface_tension", Float, Value::None, "N/m")
        .optional()
        .doc("Physical surface tension sigma; None = off (no surface pass, no surface fields)."),
    spec("surface_tension_model", Choice(&["csf", "iif_paper"]), Value::Choice("csf"), "")
        .doc("How sigma acts: continuum surface force (default) or the paper's pairwise force.")
        .details(
            "``\"csf\"``: continuum surface force for a free surface (colour-gradient normal, \
             reproducing-divergence curvature, force -sigma kappa n, contact angle imposed on the normal \
             at the wall); it obeys Laplace's law and oscillates at Rayleigh's period. ``\"iif_paper\"``: \
             the paper's pairwise force (eq. 16) at range 2h with its mean-field strength, kept to \
             reproduce the paper; its drops behave as a crystal (negative Laplace slope, no oscillation; \
             docs/calibration.md).",
        ),
    spec("contact_angle", Float, Value::Float(90.0), "degree").doc("Equilibrium contact angle."),
    spec("reference_speed", Float, Value::None, "m/s")
        .optional()
        .doc("Expected peak flow speed, used by the automatic sound speed."),
    spec("wall_pressure_floor", SignedFloat, Value::None, "Pa")
        .optional()
        .doc("Lower bound of the extrapolated wall pressure (docs/theory.md §8).")
        .details(
            "None: the rest-state pressure p(rho0), so a wall never pulls on the fluid (unbounded, the \
             wall beside a free surface sucks the fluid in); no bound with the ``\"iif_paper\"`` model, \
             whose rest state is under tension.",
        ),
    spec("background_pressure", SignedFloat, Value::Float(0.0), "Pa")
        .doc("Pressure added to the EOS (Taylor-Green only)."),
    spec("integrator", Choice(&["midpoint", "kdk", "pec"]), Value::Choice("midpoint"), "")
        .doc("Time integrator: midpoint predictor-corrector, kick-drift-kick or predict-evaluate-correct.")
        .details(
            "``\"midpoint\"``: explicit midpoint predictor-corrector (two rate evaluations per step, \
             docs/theory.md §9); ``\"kdk\"``: kick-drift-kick velocity Verlet (one evaluation per step; \
             unstable with the classic formulation at cfl 0.25, measured); ``\"pec\"``: PySPH-style \
             predict-evaluate-correct (the midpoint scheme whose predictor reuses the previous mid-point \
             rates: one evaluation per step).",
        ),
    spec("hydrostatic_balance", Bool, Value::Bool(true), "").doc(
        "Keep the Riemann density diffusion from acting on the hydrostatic pressure gradient \
         (well-balanced; only with gravity).",
    ),
    spec("xsph_energy_consistent", Bool, Value::Bool(false), "")
        .doc("With XSPH and surface tension both on, also smooth the IIF and gravity forces with the XSPH map.")
        .details(
            "The transpose of the XSPH map, as an extra pass ``xsph_force``, so XSPH no longer creates \
             energy from the IIF pair potential. Off by default: it holds the energy of most fast impacts \
             to 0.2%, but a spinning detached droplet still gains energy and the smoothed force weakens the \
             IIF core's pair repulsion (measurements in the README's known issues). Not in the paper.",
        ),
    spec("far_field_radius", Float, Value::None, "m")
        .optional()
        .doc("Fluid particles farther than this from the origin are held at rest; None = off.")
        .details(
            "They are counted in ``diagnostics()[\"far_field_frozen\"]`` (docs/theory.md §10.2: 20 D for the \
             drop impact, whose builder sets it).",
        ),
    spec("tensile_correction", Float, Value::Float(0.0), "").doc(
        "Monaghan 2000 artificial-pressure coefficient against clumping at negative pressure \
         (0 = off, 0.2 typical).",
    ),
    spec("shifting", Float, Value::Float(0.0), "")
        .doc("Particle-shifting coefficient A (Lind 2012 / Skillen 2013; 0 = off, 2 typical).")
        .details("Keeps the particle distribution uniform; not in the paper."),
    spec("damping", Float, Value::Float(0.0), "")
        .doc("Fraction of every fluid velocity removed after each step, in [0, 1); 0 = off.")
        .details("0.02 relaxes a drop before impact (docs/theory.md §10.2)."),
];

/// The option called `name`.
pub fn find(name: &str) -> Option<&'static OptionSpec> {
    PHYSICS_OPTIONS.iter().find(|o| o.name == name)
}

/// The error for a name that is not an option.
pub fn unknown(name: &str) -> SimError {
    let known: Vec<&str> = PHYSICS_OPTIONS.iter().map(|o| o.name).collect();
    SimError::scene(name, format!("unknown physics option; known options: {}", known.join(", ")))
}

/// "'a', 'b' or 'c'", as the messages list the choices.
fn quoted_list(choices: &[&str]) -> String {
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
        ("shepard_every", Value::Steps(n)) => p.shepard_every = n as u64,
        ("gradient_correction", v) => p.gradient_correction = flag(v),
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A valid value other than the default, per option.
    fn other_value(o: &OptionSpec) -> Value<'static> {
        match (o.kind, o.default) {
            (Bool, Value::Bool(b)) => Value::Bool(!b),
            (Float | SignedFloat, Value::Float(x)) => Value::Float(x + 0.125),
            (Float | SignedFloat, _) => Value::Float(0.5),
            (Steps, _) => Value::Steps(7),
            (Choice(c), _) => Value::Choice(c.iter().find(|&&c| Value::Choice(c) != o.default).unwrap()),
            (Vector, _) => Value::Vector(&[0.0, -1.0]),
            (Bool, _) => Value::Bool(true),
        }
    }

    #[test]
    fn the_core_default_agrees_with_the_schema() {
        // storing every option's default must leave the default config as it is
        let mut p = PhysicsConfig::default();
        for o in PHYSICS_OPTIONS {
            set(&mut p, o.name, o.core_default()).unwrap_or_else(|e| panic!("{}: {e}", o.name));
        }
        assert_eq!(p, PhysicsConfig::default());
    }

    #[test]
    fn every_option_reaches_its_own_field() {
        // a non-default value changes the config, in a field no other option sets
        let base = format!("{:#?}", PhysicsConfig::default());
        let mut changed = std::collections::HashSet::new();
        for o in PHYSICS_OPTIONS {
            let mut p = PhysicsConfig::default();
            set(&mut p, o.name, other_value(o)).unwrap_or_else(|e| panic!("{}: {e}", o.name));
            let after = format!("{p:#?}");
            let diff: Vec<_> =
                base.lines().zip(after.lines()).filter(|(a, b)| a != b).map(|(a, _)| a.to_string()).collect();
            assert!(!diff.is_empty(), "{}: no field changed", o.name);
            let field = diff.first().map(|l| l.trim().split(':').next().unwrap().to_string()).unwrap_or_default();
            assert!(changed.insert(field.clone()), "{}: field {field} already set by another option", o.name);
        }
        // and every field of the config has an option (top-level fields are
        // the lines indented by exactly four spaces in the pretty Debug form)
        let fields = base.lines().filter(|l| l.starts_with("    ") && !l.starts_with("     ")).count();
        assert_eq!(fields, PHYSICS_OPTIONS.len(), "PhysicsConfig fields without an option in PHYSICS_OPTIONS");
    }

    #[test]
    fn every_choice_is_stored_and_others_are_rejected() {
        for o in PHYSICS_OPTIONS {
            for &c in o.kind.choices() {
                let mut p = PhysicsConfig::default();
                set(&mut p, o.name, Value::Choice(c)).unwrap();
            }
            if let Choice(choices) = o.kind {
                let e = set(&mut PhysicsConfig::default(), o.name, Value::Choice("nope")).unwrap_err();
                assert_eq!(e.to_string(), format!("{}: must be {}, got 'nope'", o.name, quoted_list(choices)));
            }
        }
        assert_eq!(quoted_list(&["a", "b"]), "'a' or 'b'");
        assert_eq!(quoted_list(&["a", "b", "c"]), "'a', 'b' or 'c'");
    }

    #[test]
    fn the_table_is_well_formed() {
        let mut names = std::collections::HashSet::new();
        for o in PHYSICS_OPTIONS {
            assert!(names.insert(o.name), "{} twice", o.name);
            assert!(!o.doc.is_empty() && !o.doc.contains('\n'), "{}: needs a one-line doc", o.name);
            assert_eq!(o.optional, o.default == Value::None, "{}: None default iff optional", o.name);
            let fits = match (o.kind, o.default) {
                (_, Value::None) => true,
                (Bool, Value::Bool(_)) | (Float | SignedFloat, Value::Float(_)) | (Steps, Value::Steps(_)) => true,
                (Choice(c), Value::Choice(d)) => c.contains(&d),
                _ => false,
            };
            assert!(fits, "{}: default {:?} is not a {} value", o.name, o.default, o.kind.name());
            if let NoneMeans::ByChoice { option, values } = o.none_means {
                let other = find(option).expect("ByChoice names an option");
                let keys: Vec<&str> = values.iter().map(|v| v.0).collect();
                assert_eq!(keys, other.kind.choices(), "{}: a value for each choice of {option}", o.name);
            }
            assert!(o.none_means == NoneMeans::Itself || o.optional, "{}: none_means without None", o.name);
        }
    }

    #[test]
    fn kinds_reject_wrong_values() {
        let mut p = PhysicsConfig::default();
        assert_eq!(
            set(&mut p, "shepard_every", Value::Steps(-1)).unwrap_err().to_string(),
            "shepard_every: must be >= 0 steps, got -1"
        );
        assert!(set(&mut p, "cfl", Value::None).is_err()); // not optional
        assert!(set(&mut p, "cfl", Value::Bool(true)).is_err());
        assert!(set(&mut p, "bogus", Value::Float(1.0)).unwrap_err().to_string().contains("unknown physics option"));
        set(&mut p, "viscosity", Value::Float(1e-3)).unwrap();
        set(&mut p, "viscosity", Value::None).unwrap();
        assert_eq!(p.viscosity, None);
    }
}
