//! The scheme: which effects a scene's options switch on ([`Scheme`]),
//! which passes they put in the step, in which order, and with which
//! integrator.
//!
//! The order rules are not left to comments: every pass declares the
//! fields it reads, writes, adds to and overrides ([`Access`]), and
//! [`check_order`] refuses a list in which a pass reads a field no earlier
//! pass computes, overwrites a rate an earlier pass added to, or adds to a
//! rate after the far field has overridden it. The rates start at zero in
//! every evaluation and each term adds to them, so the order of the terms
//! is the order of the list.

use crate::error::SimError;
use crate::numerics::corrections::{GradientCorrectionPass, ShepardPass};
use crate::numerics::neighbours::NeighbourPass;
use crate::physics::damping::DampingPass;
use crate::physics::far_field;
use crate::physics::fluid_rates::{FluidRatesPass, IifSumPass, LaneFlux};
use crate::physics::gravity::GravityPass;
use crate::physics::riemann::{ClassicFlux, RiemannFlux, COMPRESSION_ONLY_ETA};
use crate::physics::shifting::ShiftingPass;
use crate::physics::surface_tension::{
    calibration_factor, mean_field_strength, wall_ratio_for_angle, CsfBandForcePass, CsfCurvatureForcePass,
    CsfNormalPass, CsfParams, SurfaceEnergyParams, SurfaceEnergyPass, SurfaceTensionModel,
};
use crate::physics::velocity_gradient::VelocityGradientPass;
use crate::physics::walls::WallStatePass;
use crate::physics::xsph::{XsphForcePass, XsphPass};
use crate::scene::{Formulation, IntegratorKind, PhysicsConfig, SceneConfig};
use crate::step::guards::Warning;
use crate::step::integrator::{Integrator, KickDriftKick, Midpoint, PredictEvaluateCorrect};
use crate::step::pipeline::{Access, Fields, Pass, Pipeline, WallSlip};

/// The effects a scene switches on, derived once from its options (the
/// simulation sizes its fields from the same switches).
#[derive(Clone, Copy, Debug)]
pub struct Switches {
    pub walls: bool,
    pub viscosity: bool,
    /// Viscosity with no-slip walls: the walls carry a velocity for it.
    pub no_slip_velocity: bool,
    pub gravity: bool,
    /// The IIF pair force (its strength s_ff is positive).
    pub iif: bool,
    pub csf: Option<CsfParams>,
    pub surface_energy: Option<SurfaceEnergyParams>,
    /// The energy-consistent XSPH force (XSPH with the IIF).
    pub xsph_force: bool,
    /// The wall floor's lift is taken back out by the fluid-wall pairs (the
    /// walls keep it per particle).
    pub floor_lift: bool,
}

/// What a scene's options make of the step: the effects they switch on and
/// the numbers that decide them, derived once (the simulation takes its
/// parameters and sizes its fields from the same values).
#[derive(Clone, Debug)]
pub struct Scheme {
    /// The options it was derived from.
    pub physics: PhysicsConfig,
    pub switches: Switches,
    /// Dynamic viscosity mu, 0 when the viscous term is off.
    pub viscosity: f64,
    /// Physical surface tension sigma, 0 when off.
    pub sigma: f64,
    /// IIF pair strengths, fluid-fluid and fluid-wall (0 without the IIF).
    pub s_ff: f64,
    pub s_fw: f64,
    /// The well-balanced Riemann diffusion acts: asked for, and gravity on.
    pub hydrostatic_balance: bool,
    /// What the scene runs with other than what it asked for (an IIF
    /// without a calibration for its kernel), for the caller to report.
    pub warnings: Vec<Warning>,
}

impl Scheme {
    pub fn new<const D: usize>(scene: &SceneConfig<D>) -> Self {
        let ph = &scene.physics;
        let gravity = scene.gravity();
        let visc = ph.viscosity.is_some_and(|m| m > 0.0);
        let has_walls = !scene.wall_positions.is_empty();
        let sigma = ph.surface_tension.filter(|&s| s > 0.0).unwrap_or(0.0);
        let model = (sigma > 0.0).then_some(ph.surface_tension_model);
        let mut warnings = Vec::new();
        let (s_ff, s_fw) = match model {
            Some(SurfaceTensionModel::IifPaper) => {
                let s0 = mean_field_strength(sigma, scene.dx, scene.h(), D);
                let kappa = match calibration_factor(scene.kernel, D, scene.smoothing_ratio) {
                    Some(k) => k,
                    None => {
                        warnings.push(Warning {
                            hazard: "calibration",
                            step: 0,
                            message: format!(
                                "surface_tension_model 'iif_paper' has no calibration for kernel '{}', {}D, h/dx = {}; using the mean-field strength (docs/calibration.md)",
                                scene.kernel.name(),
                                D,
                                scene.smoothing_ratio
                            ),
                        });
                        1.0
                    }
                };
                let s_ff = s0 * kappa;
                (s_ff, s_ff * wall_ratio_for_angle(ph.contact_angle))
            }
            _ => (0.0, 0.0),
        };
        let csf = (model == Some(SurfaceTensionModel::Csf)).then(|| CsfParams::new(sigma, ph.contact_angle));
        let surface_energy = (model == Some(SurfaceTensionModel::SurfaceEnergy)).then(|| {
            let kernel = crate::numerics::kernel::Kernel::new(scene.kernel, scene.h(), D);
            SurfaceEnergyParams::new(sigma, ph.contact_angle, ph.tensile_correction, &kernel, scene.dx, D)
        });
        let hydrostatic_balance = ph.hydrostatic_balance && gravity.norm() > 0.0;
        let no_slip_velocity = visc && has_walls && ph.wall_slip == WallSlip::NoSlip;
        // what the wall floor lifts is taken back out where it is the
        // hydrostatic head above a free surface; with a pairwise surface
        // tension the floor is the relaxed drop's rest state (see
        // `WallStatePass::pressure_floor`) and stays the wall's state
        let floor_lift = has_walls && hydrostatic_balance && s_ff == 0.0;
        let xsph_force = ph.xsph > 0.0 && s_ff > 0.0 && ph.xsph_energy_consistent;
        let switches = Switches {
            walls: has_walls,
            viscosity: visc,
            no_slip_velocity,
            gravity: gravity.norm() > 0.0,
            iif: s_ff > 0.0,
            csf,
            surface_energy,
            xsph_force,
            floor_lift,
        };
        Self {
            physics: ph.clone(),
            switches,
            viscosity: if visc { ph.viscosity.unwrap_or(0.0) } else { 0.0 },
            sigma,
            s_ff,
            s_fw,
            hydrostatic_balance,
            warnings,
        }
    }

    /// The scene's pipeline (see [`pipeline`]).
    pub fn pipeline<const D: usize>(&self) -> Result<Pipeline<D>, SimError> {
        pipeline(&self.physics, &self.switches)
    }

    /// The scene's integrator.
    pub fn integrator<const D: usize>(&self) -> &'static dyn Integrator<D> {
        integrator(self.physics.integrator)
    }
}

/// The fluid-rates loop monomorphised for the switches.
fn fluid_rates_pass<const D: usize, F: LaneFlux<D> + 'static>(
    fluxes: Fluxes<F>,
    ph: &PhysicsConfig,
    sw: &Switches,
) -> Box<dyn Pass<D>> {
    macro_rules! pass {
        ($visc:literal, $energy:literal, $kgc:literal) => {
            Box::new(FluidRatesPass::<D, F, $visc, $energy, $kgc> {
                flux: fluxes.fluid,
                wall_flux: fluxes.wall,
                reconstruct: fluxes.reconstruct,
                walls: sw.walls,
                tensile: ph.tensile_correction > 0.0,
                wall_velocity: sw.no_slip_velocity,
                simd: true,
                lanes: <F as LaneFlux<D>>::LANES_PAY,
                xsph: ph.xsph > 0.0,
                iif: sw.iif,
                // the gradient correction or the velocity gradient, before
                // it, packs them
                packs: !ph.gradient_correction && !fluxes.reconstruct,
            })
        };
    }
    match (sw.viscosity, ph.energy, ph.gradient_correction) {
        (false, false, false) => pass!(false, false, false),
        (false, false, true) => pass!(false, false, true),
        (false, true, false) => pass!(false, true, false),
        (false, true, true) => pass!(false, true, true),
        (true, false, false) => pass!(true, false, false),
        (true, false, true) => pass!(true, false, true),
        (true, true, false) => pass!(true, true, false),
        (true, true, true) => pass!(true, true, true),
    }
}

/// The fluxes of a scene's pairs.
#[derive(Clone, Copy)]
struct Fluxes<F> {
    fluid: F,
    wall: F,
    /// The fluid pairs' states are reconstructed at their midpoints.
    reconstruct: bool,
}

impl<F: Copy> Fluxes<F> {
    fn same(flux: F) -> Self {
        Self { fluid: flux, wall: flux, reconstruct: false }
    }
}

/// The rate passes of a scene whose formulation has the flux `F`.
fn rate_passes<const D: usize, F: LaneFlux<D> + 'static>(
    fluxes: Fluxes<F>,
    ph: &PhysicsConfig,
    sw: &Switches,
) -> Vec<Box<dyn Pass<D>>> {
    let flux = fluxes.fluid;
    let mut passes: Vec<Box<dyn Pass<D>>> = vec![Box::new(NeighbourPass)];
    if sw.walls {
        // the IIF's rest state is under tension, so its wall is not
        // bounded; every other scene's wall never pulls on the fluid
        let pressure_floor = match (ph.wall_pressure_floor, sw.iif) {
            (Some(f), _) => f,
            (None, true) => f64::NEG_INFINITY,
            (None, false) => ph.background_pressure,
        };
        passes.push(Box::new(WallStatePass {
            no_slip_velocity: sw.no_slip_velocity,
            pressure_floor,
            states: Vec::new(),
        }));
    }
    if ph.gradient_correction {
        passes.push(Box::new(GradientCorrectionPass { walls: sw.walls }));
    }
    if fluxes.reconstruct {
        passes.push(Box::new(VelocityGradientPass { packs: !ph.gradient_correction, walls: sw.walls }));
    }
    passes.push(fluid_rates_pass::<D, F>(fluxes, ph, sw));
    if sw.gravity {
        passes.push(Box::new(GravityPass));
    }
    if sw.iif {
        // the pair sums are gathered by the fluid-rates loop
        passes.push(Box::new(IifSumPass { conservative: sw.xsph_force }));
    }
    if let Some(params) = sw.csf {
        passes.push(Box::new(CsfNormalPass { params }));
        passes.push(Box::new(CsfCurvatureForcePass { params }));
        if ph.csf_band {
            passes.push(Box::new(CsfBandForcePass { params }));
        }
    }
    if let Some(params) = sw.surface_energy {
        passes.push(Box::new(SurfaceEnergyPass::new(params)));
    }
    if ph.xsph > 0.0 {
        passes.push(Box::new(XsphPass));
    }
    if sw.xsph_force {
        let far_field_r2 = ph.far_field_radius.map_or(f64::INFINITY, |r| r * r);
        passes.push(Box::new(XsphForcePass { flux, far_field_r2 }));
    }
    passes
}

/// The pipeline of a scene: only what it switches on, in an order
/// [`check_order`] accepts.
pub fn pipeline<const D: usize>(ph: &PhysicsConfig, sw: &Switches) -> Result<Pipeline<D>, SimError> {
    let mut passes = match ph.formulation {
        Formulation::Classic => rate_passes::<D, _>(Fluxes::same(ClassicFlux), ph, sw),
        Formulation::Riemann => {
            let limited = RiemannFlux { eta: ph.riemann_limiter.then_some(ph.limiter_eta) };
            let fluxes = if ph.riemann_reconstruction {
                // the full solver's dissipation in compression only (the
                // limiter at eta -> inf) on the reconstructed jump
                let fluid = RiemannFlux { eta: Some(COMPRESSION_ONLY_ETA) };
                Fluxes { fluid, wall: limited, reconstruct: true }
            } else {
                Fluxes::same(limited)
            };
            rate_passes::<D, _>(fluxes, ph, sw)
        }
    };
    let far_field = ph.far_field_radius.map(far_field::passes);
    let (far_rates, far_hold) = match far_field {
        Some((a, b)) => (Some(a), Some(b)),
        None => (None, None),
    };
    if let Some(pass) = far_rates {
        passes.push(Box::new(pass));
    }
    let mut post: Vec<Box<dyn Pass<D>>> = Vec::new();
    if ph.damping > 0.0 {
        post.push(Box::new(DampingPass { fraction: ph.damping }));
    }
    if ph.shifting > 0.0 {
        post.push(Box::new(ShiftingPass { coefficient: ph.shifting }));
    }
    if ph.shepard_every > 0 {
        post.push(Box::new(ShepardPass { every: ph.shepard_every }));
    }
    if let Some(pass) = far_hold {
        post.push(Box::new(pass));
    }
    check_order(&passes)?;
    Ok(Pipeline::new(passes, post))
}

/// The integrator of a scene.
pub fn integrator<const D: usize>(kind: IntegratorKind) -> &'static dyn Integrator<D> {
    match kind {
        IntegratorKind::Midpoint => &Midpoint,
        IntegratorKind::PredictEvaluateCorrect => &PredictEvaluateCorrect,
        IntegratorKind::KickDriftKick => &KickDriftKick,
    }
}

/// Check the order of the rate passes of one evaluation from what each
/// declares ([`Pass::access`]). The fluid state is ready before the first
/// pass and the rates are zero.
pub fn check_order<const D: usize>(passes: &[Box<dyn Pass<D>>]) -> Result<(), SimError> {
    let mut computed = Fields::FLUID_STATE | Fields::RATES;
    // which pass added to / overrode each field, for the messages
    let mut added: Vec<(&'static str, Fields)> = Vec::new();
    let mut overridden: Vec<(&'static str, Fields)> = Vec::new();
    let refuse =
        |pass: &str, what: String| Err(SimError::scene("scheme", format!("pass '{pass}' is out of order: {what}")));
    for p in passes {
        let Access { reads, writes, adds, overrides } = p.access();
        let missing = reads.without(computed);
        if !missing.is_empty() {
            return refuse(p.name(), format!("it reads {:?}, which no earlier pass computes", missing.names()));
        }
        for &(by, fields) in &added {
            let lost = writes.and(fields);
            if !lost.is_empty() {
                return refuse(p.name(), format!("it overwrites {:?}, which '{by}' added to", lost.names()));
            }
        }
        for &(by, fields) in &overridden {
            let late = writes.or(adds).and(fields);
            if !late.is_empty() {
                return refuse(p.name(), format!("it changes {:?} after '{by}' overrode them", late.names()));
            }
        }
        computed = computed | writes | adds | overrides;
        added.push((p.name(), adds));
        overridden.push((p.name(), overrides));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::step::pipeline::Context;

    /// A pass that only declares what it does.
    struct Declared(&'static str, Access);

    impl<const D: usize> Pass<D> for Declared {
        fn name(&self) -> &'static str {
            self.0
        }
        fn effects(&self) -> Vec<&'static str> {
            vec![]
        }
        fn access(&self) -> Access {
            self.1
        }
        fn run(&mut self, _ctx: &mut Context<D>) -> Result<(), SimError> {
            Ok(())
        }
    }

    fn list(passes: Vec<Declared>) -> Vec<Box<dyn Pass<2>>> {
        passes.into_iter().map(|p| Box::new(p) as Box<dyn Pass<2>>).collect()
    }

    fn scene_switches() -> (PhysicsConfig, Switches) {
        let ph = PhysicsConfig {
            xsph: 0.3,
            xsph_energy_consistent: true,
            gradient_correction: true,
            far_field_radius: Some(1.0),
            ..PhysicsConfig::default()
        };
        let sw = Switches {
            walls: true,
            viscosity: true,
            no_slip_velocity: true,
            gravity: true,
            iif: true,
            csf: Some(CsfParams::new(0.07, 90.0)),
            surface_energy: None,
            xsph_force: true,
            floor_lift: true,
        };
        (ph, sw)
    }

    #[test]
    fn every_switch_on_gives_an_accepted_order() {
        let (ph, sw) = scene_switches();
        for formulation in [Formulation::Classic, Formulation::Riemann] {
            let ph = PhysicsConfig { formulation, ..ph.clone() };
            let p = pipeline::<2>(&ph, &sw).unwrap();
            let names: Vec<_> = p.rate_passes.iter().map(|p| p.name()).collect();
            assert_eq!(names.first(), Some(&"neighbours"));
            assert_eq!(names.last(), Some(&"far_field"));
        }
    }

    #[test]
    fn a_reader_before_its_writer_is_refused() {
        let (ph, sw) = scene_switches();
        let mut passes = rate_passes::<2, _>(Fluxes::same(ClassicFlux), &ph, &sw);
        let normal = passes.iter().position(|p| p.name() == "surface_normal").unwrap();
        let force = passes.remove(normal + 1);
        assert_eq!(force.name(), "surface_force");
        passes.insert(normal, force);
        let err = check_order(&passes).unwrap_err().to_string();
        assert!(err.contains("surface_force") && err.contains("surface normals"), "{err}");
    }

    #[test]
    fn an_overwrite_after_an_add_is_refused() {
        let add = Access { adds: Fields::ACC, ..Access::default() };
        let set = Access { writes: Fields::ACC, ..Access::default() };
        let err = check_order(&list(vec![Declared("gravity", add), Declared("setter", set)])).unwrap_err();
        assert!(err.to_string().contains("overwrites [\"acceleration\"], which 'gravity' added to"), "{err}");
        // the other way round the added term is kept
        check_order(&list(vec![Declared("setter", set), Declared("gravity", add)])).unwrap();
    }

    #[test]
    fn a_term_after_the_override_is_refused() {
        let (ph, sw) = scene_switches();
        let mut passes = pipeline::<2>(&ph, &sw).unwrap().rate_passes;
        let far = passes.pop().unwrap();
        passes.insert(passes.len() - 1, far);
        let err = check_order(&passes).unwrap_err().to_string();
        assert!(err.contains("after 'far_field' overrode"), "{err}");
    }
}
