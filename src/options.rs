//! The physics options, described once.
//!
//! [`PHYSICS_OPTIONS`] is the single table of every option of
//! [`PhysicsConfig`](crate::scene::PhysicsConfig): its name, kind, default,
//! unit, choices and doc. The Python bindings loop over it to read an option
//! dictionary, the Python layer builds `Physics` (defaults, type checks,
//! docstring) from it, and the typed stub is generated from it. [`set`]
//! (store.rs) is the one place that stores a value in the config; the types
//! a row is made of are in schema.rs. Adding an option: a field in
//! `PhysicsConfig` (and its `Default`), a row here and an arm in [`set`]; the
//! tests below fail until the three agree.
//!
//! Kinds check the type and sign of a value; ranges that are physics (cfl in
//! (0, 1], a contact angle in (0, 180) degrees) stay in
//! `SceneConfig::validate`, which sees the whole scene.

mod schema;
mod store;

pub use schema::{NoneMeans, OptionKind, OptionSpec, Value};
pub use store::set;

use crate::error::SimError;
use schema::spec;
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
    spec("riemann_reconstruction", Bool, Value::Bool(false), "")
        .doc("Riemann formulation: dissipate, in compression, the part of each fluid pair's velocity jump that a linear reconstruction leaves (MUSCL).")
        .details(
            "Each particle's velocity gradient (an extra pass, exact for linear fields also where the \
             support is truncated) reconstructs the two states at the pair's midpoint; the full solver's \
             dissipation then acts on their jump in compression, instead of the limiter's share of the raw \
             jump. A smooth flow keeps almost no jump, a particle-scale mode all of it: still water stays \
             still on its lattice (docs/validation.md §5). Wall pairs keep the limiter.",
        ),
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
    spec("wall_mirror", Choice(&["full", "normal"]), Value::Choice("full"), "")
        .doc("The velocity a wall presents to the Riemann flux: the whole velocity reversed, or its normal part.")
        .details(
            "``\"full\"`` (the spec's v_R = -v_i) also reverses the velocity along the wall, which the solver \
             dissipates as a wall friction of order rho c0 |v_t| that lifts a fast film off the wall; \
             ``\"normal\"`` reverses only the normal velocity, so a flow along a free-slip wall keeps its \
             momentum (docs/theory.md §8).",
        ),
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
    spec("surface_tension_model", Choice(&["csf", "iif_paper", "surface_energy"]), Value::Choice("csf"), "")
        .doc("How sigma acts: continuum surface force (default), the paper's pairwise force, or a trial surface energy.")
        .details(
            "``\"csf\"``: continuum surface force for a free surface (colour-gradient normal, \
             reproducing-divergence curvature, force -sigma kappa n, contact angle imposed on the normal \
             at the wall); it obeys Laplace's law and oscillates at Rayleigh's period. ``\"iif_paper\"``: \
             the paper's pairwise force (eq. 16) at range 2h with its mean-field strength, kept to \
             reproduce the paper; its drops behave as a crystal (negative Laplace slope, no oscillation; \
             docs/calibration.md). ``\"surface_energy\"``: the exact gradient of a colour-deficit \
             surface energy whose flat-surface cost is measured on the scene's own lattice and kernel, with \
             ``tensile_correction`` as its short-range repulsion (docs/theory.md §7.7; a trial model, \
             docs/calibration.md §7.2).",
        ),
    spec("csf_band", Bool, Value::Bool(true), "")
        .doc("CSF: the surface force is carried by the whole surface band, not only the reliable normals.")
        .details(
            "Every fluid particle beneath the surface rows takes -2 sigma kappa n_i / rho_i with its own \
             colour gradient and the curvature of its reliable neighbours, so the pair terms of the colour \
             gradient cancel across the band and the force no longer feeds an oscillation (the mode-2 drop's \
             decay, docs/theory.md §7.0). It fades out within two kernel supports of a wall; the wall builders \
             turn it off, because near a contact line it lets the contact-line particles pair \
             (docs/calibration.md §7.3).",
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
    spec("integrator", Choice(&["midpoint", "kdk", "pec"]), Value::Choice("pec"), "")
        .doc("Time integrator: predict-evaluate-correct (one evaluation per step), midpoint predictor-corrector or kick-drift-kick.")
        .details(
            "``\"pec\"`` (default): PySPH-style predict-evaluate-correct, the midpoint scheme whose \
             predictor reuses the previous mid-point rates (one evaluation per step; the midpoint's error \
             on every accuracy case, stable to about half its cfl); ``\"midpoint\"``: explicit midpoint \
             predictor-corrector (two rate evaluations per step, docs/theory.md §9); ``\"kdk\"``: \
             kick-drift-kick velocity Verlet (one evaluation per step; unstable with the classic \
             formulation at cfl 0.25, measured).",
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

#[cfg(test)]
mod tests {
    use super::store::quoted_list;
    use super::*;
    use crate::scene::PhysicsConfig;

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
