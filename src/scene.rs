//! Scene description: particles, kernel, physics switches, and the numbers
//! derived from them (h, gravity, the domain, the automatic sound speed).
//!
//! Everything is checked before the first step (`SceneConfig::validate`, in
//! validate.rs), and each error names the field at fault (and the first
//! offending particle). The scheme (`step::scheme`) then turns the switches
//! into the pass pipeline: only what the scene asks for is in it
//! (docs/theory.md §13 gives the defaults the Python layer fills in).

use crate::error::SimError;
use crate::numerics::kernel::KernelKind;
use crate::numerics::neighbours::Domain;
use crate::particles::Vector;
use crate::physics::surface_tension::SurfaceTensionModel;
use crate::physics::viscosity::ViscosityModel;
use crate::step::pipeline::{WallMirror, WallSlip};

mod validate;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Formulation {
    Classic,
    Riemann,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IntegratorKind {
    /// Explicit midpoint predictor-corrector, two evaluations per step.
    Midpoint,
    /// Kick-drift-kick (velocity Verlet), one evaluation per step.
    KickDriftKick,
    /// Predict-evaluate-correct as in PySPH: the midpoint scheme whose
    /// predictor reuses the rates of the previous step's mid-point
    /// evaluation, so one evaluation per step.
    PredictEvaluateCorrect,
}

/// The physics switches and numbers of a scene. Units SI. Each field is an
/// option of `options::PHYSICS_OPTIONS`, which holds its name, default, unit
/// and doc for the bindings and the Python layer.
#[derive(Clone, Debug, PartialEq)]
pub struct PhysicsConfig {
    pub formulation: Formulation,
    pub riemann_limiter: bool,
    pub limiter_eta: f64,
    /// Monaghan alpha and beta (0 = off).
    pub artificial_viscosity: f64,
    pub artificial_viscosity_beta: f64,
    /// Dynamic viscosity mu in Pa s; None = off.
    pub viscosity: Option<f64>,
    /// The discrete form of the laminar viscous force.
    pub viscosity_model: ViscosityModel,
    pub wall_slip: WallSlip,
    /// What the Riemann flux of a wall pair mirrors.
    pub wall_mirror: WallMirror,
    /// Shepard re-initialisation every N steps; 0 = off.
    pub shepard_every: u64,
    pub gradient_correction: bool,
    pub energy: bool,
    /// XSPH epsilon; 0 = off.
    pub xsph: f64,
    /// Gravity vector (length = dim). All zero = no gravity pass.
    pub gravity: Vec<f64>,
    /// c0 in m/s; None = chosen from the scene (docs/theory.md §3).
    pub sound_speed: Option<f64>,
    pub cfl: f64,
    /// sigma in N/m; None = no surface tension pass.
    pub surface_tension: Option<f64>,
    /// The surface-tension model (used only when sigma is set).
    pub surface_tension_model: SurfaceTensionModel,
    /// CSF: the force also on the particles beneath the surface rows.
    pub csf_band: bool,
    /// Riemann dissipation on the reconstructed velocity jump of fluid pairs.
    pub riemann_reconstruction: bool,
    /// Equilibrium contact angle in degrees.
    pub contact_angle: f64,
    /// Expected peak speed, used only by the automatic sound speed.
    pub reference_speed: Option<f64>,
    /// Lower bound of the wall pressure in Pa (None: p(rho0) without IIF,
    /// no bound with IIF; see walls.rs).
    pub wall_pressure_floor: Option<f64>,
    /// Added to every pressure (Taylor-Green only).
    pub background_pressure: f64,
    pub integrator: IntegratorKind,
    /// Well-balanced Riemann diffusion under gravity (default on).
    pub hydrostatic_balance: bool,
    /// Energy-consistent XSPH: apply the transpose of the XSPH velocity map
    /// to the IIF and gravity forces (see `xsph::XsphForcePass`); only acts
    /// when XSPH and surface tension are both on. Default off (opt-in): it
    /// weakens the IIF core's pair repulsion.
    pub xsph_energy_consistent: bool,
    /// Fluid particles farther than this from the origin (m) are frozen
    /// (see `far_field`); None = off.
    pub far_field_radius: Option<f64>,
    /// Monaghan 2000 artificial pressure coefficient (0 = off, 0.2 typical).
    pub tensile_correction: f64,
    /// Particle-shifting coefficient A (0 = off, 2 typical).
    pub shifting: f64,
    /// Fraction of the velocity removed after each step (0 = off).
    pub damping: f64,
}

impl Default for PhysicsConfig {
    fn default() -> Self {
        Self {
            formulation: Formulation::Riemann,
            riemann_limiter: true,
            limiter_eta: 3.0,
            artificial_viscosity: 0.0,
            artificial_viscosity_beta: 0.0,
            viscosity: None,
            viscosity_model: ViscosityModel::Morris,
            wall_slip: WallSlip::NoSlip,
            wall_mirror: WallMirror::Full,
            shepard_every: 0,
            gradient_correction: false,
            energy: false,
            xsph: 0.0,
            gravity: vec![],
            sound_speed: None,
            cfl: 0.25,
            surface_tension: None,
            surface_tension_model: SurfaceTensionModel::Csf,
            csf_band: true,
            riemann_reconstruction: false,
            contact_angle: 90.0,
            reference_speed: None,
            wall_pressure_floor: None,
            background_pressure: 0.0,
            integrator: IntegratorKind::PredictEvaluateCorrect,
            hydrostatic_balance: true,
            xsph_energy_consistent: false,
            far_field_radius: None,
            tensile_correction: 0.0,
            shifting: 0.0,
            damping: 0.0,
        }
    }
}

/// A complete scene in dimension D.
#[derive(Clone, Debug)]
pub struct SceneConfig<const D: usize> {
    pub dx: f64,
    /// h / dx.
    pub smoothing_ratio: f64,
    pub kernel: KernelKind,
    pub rest_density: f64,
    pub fluid_positions: Vec<Vector<D>>,
    pub fluid_velocities: Vec<Vector<D>>,
    pub fluid_densities: Vec<f64>,
    pub fluid_masses: Vec<f64>,
    pub wall_positions: Vec<Vector<D>>,
    /// Optional box [lo, hi]; required on periodic axes.
    pub domain: Option<(Vector<D>, Vector<D>)>,
    pub periodic: [bool; D],
    pub physics: PhysicsConfig,
}

impl<const D: usize> SceneConfig<D> {
    pub fn h(&self) -> f64 {
        self.smoothing_ratio * self.dx
    }

    /// Wall layers needed by the kernel support: ceil(2h/dx).
    pub fn required_wall_layers(&self) -> usize {
        (2.0 * self.smoothing_ratio - 1e-9).ceil() as usize
    }

    pub fn gravity(&self) -> Vector<D> {
        let g = &self.physics.gravity;
        Vector::<D>::from_iterator((0..D).map(|a| g.get(a).copied().unwrap_or(0.0)))
    }

    pub fn domain_geometry(&self) -> Domain<D> {
        match self.domain {
            Some((lo, hi)) => Domain { lo, length: hi - lo, periodic: self.periodic },
            None => {
                let mut lo = Vector::<D>::repeat(f64::INFINITY);
                for x in self.fluid_positions.iter().chain(self.wall_positions.iter()) {
                    lo = lo.inf(x);
                }
                Domain::open(lo - Vector::<D>::repeat(self.h()))
            }
        }
    }

    /// The automatic sound speed of docs/theory.md §3 with delta = 0.01.
    pub fn sound_speed(&self) -> Result<f64, SimError> {
        if let Some(c) = self.physics.sound_speed {
            return Ok(c);
        }
        let delta = 0.01;
        let g = self.gravity().norm();
        let v_max = self.fluid_velocities.iter().map(|v| v.norm()).fold(0.0, f64::max);
        let mut u = v_max.max(self.physics.reference_speed.unwrap_or(0.0));
        let mut c = 0.0f64;
        if g > 0.0 {
            let gdir = self.gravity() / g;
            let heights = self.fluid_positions.iter().map(|x| -x.dot(&gdir));
            let (lo, hi) = heights.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| (a.min(y), b.max(y)));
            let depth = (hi - lo).max(self.dx);
            u = u.max((2.0 * g * depth).sqrt());
            c = c.max((g * depth / delta).sqrt());
        }
        c = c.max(10.0 * u);
        if let Some(sigma) = self.physics.surface_tension {
            let h = self.h();
            if self.physics.surface_tension_model == SurfaceTensionModel::IifPaper {
                // the IIF's bulk virial pressure (docs/theory.md, "IIF")
                let p_iif = if D == 2 { 3.3 * sigma / h } else { 1.62 * sigma / h };
                c = c.max((p_iif / (self.rest_density * delta)).sqrt());
            }
            c = c.max((sigma / (self.rest_density * 2.0 * h * delta)).sqrt());
        }
        if c > 0.0 && c.is_finite() {
            Ok(c)
        } else {
            Err(SimError::scene(
                "sound_speed",
                "cannot be chosen automatically: the scene has no gravity, motion or surface \
                 tension; set Physics(sound_speed=...) in m/s",
            ))
        }
    }
}
