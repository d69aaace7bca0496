//! The AVX and generic builds of the pair loop against each other.

use super::*;
use crate::numerics::kernel::KernelKind;
use crate::particles::Vector;
use crate::physics::riemann::{ClassicFlux, RiemannFlux};
use crate::scene::{Formulation, PhysicsConfig, SceneConfig};
use crate::step::simulation::Simulation;

/// A small 2D dam break (column 12 x 24 particles in a tank with three
/// wall layers), stepped a little so that velocities are not zero.
fn stepped(formulation: Formulation, viscosity: Option<f64>) -> Simulation<2> {
    let dx = 0.01;
    let mut fluid = Vec::new();
    for i in 0..12 {
        for j in 0..24 {
            fluid.push(Vector::<2>::new((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx));
        }
    }
    let mut walls = Vec::new();
    for i in -3..43 {
        for j in -3..30 {
            if !(0..40).contains(&i) || j < 0 {
                walls.push(Vector::<2>::new((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx));
            }
        }
    }
    let nf = fluid.len();
    let physics = PhysicsConfig {
        formulation,
        artificial_viscosity: 0.1,
        viscosity,
        gravity: vec![0.0, -9.81],
        sound_speed: Some(20.0),
        tensile_correction: 0.2,
        ..PhysicsConfig::default()
    };
    let scene = SceneConfig {
        dx,
        smoothing_ratio: 1.3,
        kernel: KernelKind::WendlandC2,
        rest_density: 1000.0,
        fluid_velocities: vec![Vector::<2>::zeros(); nf],
        fluid_densities: vec![1000.0; nf],
        fluid_masses: vec![1000.0 * dx * dx; nf],
        fluid_positions: fluid,
        wall_positions: walls,
        domain: None,
        periodic: [false; 2],
        physics,
    };
    let mut sim = Simulation::new(scene).unwrap();
    for _ in 0..30 {
        sim.step().unwrap();
    }
    sim
}

fn rates_bits<F: Flux<2>, const VISC: bool, const ENERGY: bool>(
    flux: F,
    simd: bool,
    sim: &mut Simulation<2>,
) -> Vec<u64> {
    let mut pass =
        FluidRatesPass::<2, F, VISC, ENERGY, false> { flux, walls: true, tensile: true, wall_velocity: VISC, simd };
    sim.ctx.rates.zero();
    pass.run(&mut sim.ctx).unwrap();
    let r = &sim.ctx.rates;
    let mut bits: Vec<u64> = r.drho.iter().map(|v| v.to_bits()).collect();
    bits.extend(r.acc.iter().flat_map(|a| a.iter().map(|v| v.to_bits()).collect::<Vec<_>>()));
    bits.extend(r.de.iter().map(|v| v.to_bits()));
    bits
}

/// The AVX build of the pair loop (chosen at run time) gives bitwise the
/// rates of the generic x86-64 build.
#[test]
fn avx_and_generic_pair_loops_agree_bitwise() {
    let mut sim = stepped(Formulation::Classic, None);
    let generic = rates_bits::<_, false, false>(ClassicFlux, false, &mut sim);
    let fast = rates_bits::<_, false, false>(ClassicFlux, true, &mut sim);
    assert!(generic.iter().any(|&b| b != 0));
    assert_eq!(generic, fast, "classic");
    let mut sim = stepped(Formulation::Riemann, Some(1e-3));
    let riemann = RiemannFlux { eta: Some(3.0) };
    let generic = rates_bits::<_, true, false>(riemann, false, &mut sim);
    let fast = rates_bits::<_, true, false>(riemann, true, &mut sim);
    assert_eq!(generic, fast, "riemann with viscosity");
}
