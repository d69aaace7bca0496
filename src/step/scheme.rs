//! The scheme: which passes a scene's options put in the step, and in
//! which order.

use crate::numerics::corrections::{GradientCorrectionPass, ShepardPass};
use crate::numerics::neighbours::NeighbourPass;
use crate::physics::damping::DampingPass;
use crate::physics::far_field;
use crate::physics::fluid_rates::FluidRatesPass;
use crate::physics::gravity::GravityPass;
use crate::physics::riemann::{ClassicFlux, Flux, RiemannFlux};
use crate::physics::shifting::ShiftingPass;
use crate::physics::surface_tension::{CsfCurvatureForcePass, CsfNormalPass, CsfParams, IifPass};
use crate::physics::walls::WallStatePass;
use crate::physics::xsph::{XsphForcePass, XsphPass};
use crate::scene::{Formulation, PhysicsConfig};
use crate::step::pipeline::{Pass, Pipeline};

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
    /// The energy-consistent XSPH force (XSPH with the IIF).
    pub xsph_force: bool,
}

/// Pick the monomorphised fluid-rates loop for the switches.
fn fluid_rates_pass<const D: usize, F: Flux<D> + 'static>(
    flux: F,
    walls: bool,
    tensile: bool,
    visc: bool,
    energy: bool,
    kgc: bool,
) -> Box<dyn Pass<D>> {
    match (visc, energy, kgc) {
        (false, false, false) => Box::new(FluidRatesPass::<D, F, false, false, false> {
            flux,
            walls,
            tensile,
            simd: true,
            packed: Vec::new(),
        }),
        (false, false, true) => Box::new(FluidRatesPass::<D, F, false, false, true> {
            flux,
            walls,
            tensile,
            simd: true,
            packed: Vec::new(),
        }),
        (false, true, false) => Box::new(FluidRatesPass::<D, F, false, true, false> {
            flux,
            walls,
            tensile,
            simd: true,
            packed: Vec::new(),
        }),
        (false, true, true) => {
            Box::new(FluidRatesPass::<D, F, false, true, true> { flux, walls, tensile, simd: true, packed: Vec::new() })
        }
        (true, false, false) => Box::new(FluidRatesPass::<D, F, true, false, false> {
            flux,
            walls,
            tensile,
            simd: true,
            packed: Vec::new(),
        }),
        (true, false, true) => {
            Box::new(FluidRatesPass::<D, F, true, false, true> { flux, walls, tensile, simd: true, packed: Vec::new() })
        }
        (true, true, false) => {
            Box::new(FluidRatesPass::<D, F, true, true, false> { flux, walls, tensile, simd: true, packed: Vec::new() })
        }
        (true, true, true) => {
            Box::new(FluidRatesPass::<D, F, true, true, true> { flux, walls, tensile, simd: true, packed: Vec::new() })
        }
    }
}

/// The pipeline of a scene: only what it switches on.
pub fn pipeline<const D: usize>(ph: &PhysicsConfig, sw: &Switches) -> Pipeline<D> {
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
        passes.push(Box::new(GradientCorrectionPass));
    }
    let riemann = RiemannFlux { eta: ph.riemann_limiter.then_some(ph.limiter_eta) };
    match ph.formulation {
        Formulation::Classic => passes.push(fluid_rates_pass::<D, _>(
            ClassicFlux,
            sw.walls,
            ph.tensile_correction > 0.0,
            sw.viscosity,
            ph.energy,
            ph.gradient_correction,
        )),
        Formulation::Riemann => passes.push(fluid_rates_pass::<D, _>(
            riemann,
            sw.walls,
            ph.tensile_correction > 0.0,
            sw.viscosity,
            ph.energy,
            ph.gradient_correction,
        )),
    }
    if sw.gravity {
        passes.push(Box::new(GravityPass));
    }
    if sw.iif {
        passes.push(Box::new(IifPass));
    }
    if let Some(params) = sw.csf {
        passes.push(Box::new(CsfNormalPass { params }));
        passes.push(Box::new(CsfCurvatureForcePass { params }));
    }
    if ph.xsph > 0.0 {
        match ph.formulation {
            Formulation::Classic => passes.push(Box::new(XsphPass::new(ClassicFlux))),
            Formulation::Riemann => passes.push(Box::new(XsphPass::new(riemann))),
        }
    }
    if sw.xsph_force {
        let far_field_r2 = ph.far_field_radius.map_or(f64::INFINITY, |r| r * r);
        match ph.formulation {
            Formulation::Classic => passes.push(Box::new(XsphForcePass { flux: ClassicFlux, far_field_r2 })),
            Formulation::Riemann => passes.push(Box::new(XsphForcePass { flux: riemann, far_field_r2 })),
        }
    }
    let far_field = ph.far_field_radius.map(far_field::passes);
    let (far_rates, far_hold) = match far_field {
        Some((a, b)) => (Some(a), Some(b)),
        None => (None, None),
    };
    if let Some(pass) = far_rates {
        // last, so that it overrides every rate of a frozen particle
        passes.push(Box::new(pass));
    }
    let mut post: Vec<Box<dyn Pass<D>>> = Vec::new();
    if ph.damping > 0.0 {
        post.push(Box::new(DampingPass { fraction: ph.damping }));
    }
    if ph.shifting > 0.0 {
        post.push(Box::new(ShiftingPass { coefficient: ph.shifting, shift: Vec::new() }));
    }
    if ph.shepard_every > 0 {
        post.push(Box::new(ShepardPass { every: ph.shepard_every }));
    }
    if let Some(pass) = far_hold {
        post.push(Box::new(pass));
    }
    Pipeline::new(passes, post)
}
