//! The AVX and generic builds of the pair loop against each other.

use super::*;
use crate::numerics::kernel::KernelKind;
use crate::particles::Vector;
use crate::physics::riemann::{ClassicFlux, RiemannFlux};
use crate::physics::riemann::SideState;
use crate::scene::{Formulation, PhysicsConfig, SceneConfig};
use crate::step::pipeline::{Context, Pass};
use crate::step::simulation::Simulation;

/// A small 2D dam break (column 12 x 24 particles in a tank with three
/// wall layers), stepped a little so that velocities are not zero.
fn stepped(formulation: Formulation, viscosity: Option<f64>) -> Simulation<2> {
    let physics = PhysicsConfig {
        formulation,
        artificial_viscosity: 0.1,
        viscosity,
        gravity: vec![0.0, -9.81],
        sound_speed: Some(20.0),
        tensile_correction: 0.2,
        ..PhysicsConfig::default()
    };
    stepped_with(physics, KernelKind::WendlandC2, 30)
}

fn stepped_with(physics: PhysicsConfig, kernel: KernelKind, steps: usize) -> Simulation<2> {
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
    let scene = SceneConfig {
        dx,
        smoothing_ratio: 1.3,
        kernel,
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
    for _ in 0..steps {
        sim.step().unwrap();
    }
    sim
}

fn rates_bits<F: Flux<2>, const VISC: bool, const ENERGY: bool>(
    flux: F,
    simd: bool,
    sim: &mut Simulation<2>,
) -> Vec<u64> {
    let mut pass = FluidRatesPass::<2, F, VISC, ENERGY, false> {
        flux,
        packed: Vec::new(),
        walls: true,
        tensile: true,
        wall_velocity: VISC,
        simd,
        xsph: false,
        iif: false,
    };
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

/// The XSPH pair loop the fluid-rates loop replaced (the reference of the
/// XSPH sum): 2 eps sum_j V_j W_ij xsph_ij over the fluid pairs in range.
fn reference_xsph<F: Flux<2>>(flux: F, ctx: &mut Context<2>) {
    let nf = ctx.particles.n_fluid();
    let p = &ctx.particles;
    let (nl, kernel, eos) = (&ctx.neighbours, ctx.kernel, ctx.eos);
    let eps2 = 2.0 * ctx.params.xsph;
    let (min_r, max_r2) = (1e-6 * kernel.h, kernel.support() * kernel.support());
    let (balance, g) = (ctx.params.hydrostatic_balance, ctx.params.gravity);
    let state = |k: usize| {
        let rho = p.densities()[k];
        SideState { v: p.velocities()[k], rho, p: p.pressures()[k], c: eos.sound(rho), p_rho2: 0.0 }
    };
    for i in 0..nf {
        let xi = p.positions()[i];
        let si = state(i);
        let mut s = Vector::<2>::zeros();
        for &j in nl.fluid_fluid.row(i) {
            let j = j as usize;
            let x_ij = xi - p.positions()[j];
            let r2 = x_ij.norm_squared();
            if !(r2 < max_r2 && r2 >= min_r * min_r) {
                continue;
            }
            let r = r2.sqrt();
            let sj = state(j);
            let dp_static = if balance { 0.5 * (si.rho + sj.rho) * g.dot(&x_ij) } else { 0.0 };
            s += flux.xsph_velocity(&si, &sj, &(x_ij / r), dp_static) * (p.masses()[j] / p.densities()[j] * kernel.w(r));
        }
        ctx.rates.xsph[i] += s * eps2;
    }
}

fn bits(v: &[Vector<2>]) -> Vec<u64> {
    v.iter().flat_map(|a| [a.x.to_bits(), a.y.to_bits()]).collect()
}

/// The XSPH and IIF sums gathered by the fluid-rates loop give bitwise the
/// rates of the separate loops: `surface_tension::IifPass` (kept as the
/// reference) and the XSPH pair loop above, in a scene with the paper's
/// switches (Riemann, XSPH, IIF with wall pairs, gradient correction,
/// viscosity) after the drop has touched the wall.
#[test]
fn fused_xsph_and_iif_sums_match_the_separate_loops_bitwise() {
    use crate::physics::surface_tension::{IifPass, SurfaceTensionModel};
    for kernel in [KernelKind::CubicSpline, KernelKind::WendlandC2] {
        let physics = PhysicsConfig {
            formulation: Formulation::Riemann,
            viscosity: Some(1e-3),
            gradient_correction: true,
            xsph: 0.3,
            surface_tension: Some(0.0728),
            surface_tension_model: SurfaceTensionModel::IifPaper,
            gravity: vec![0.0, -9.81],
            sound_speed: Some(20.0),
            tensile_correction: 0.2,
            ..PhysicsConfig::default()
        };
        let mut sim = stepped_with(physics, kernel, 20);
        assert!(sim.ctx.params.s_fw > 0.0 && sim.ctx.neighbours.fluid_wall.total() > 0);
        let riemann = RiemannFlux { eta: Some(3.0) };
        sim.pipeline.evaluate(&mut sim.ctx).unwrap();
        let fused = (bits(&sim.ctx.rates.acc), bits(&sim.ctx.rates.xsph), sim.ctx.virial_pressure.to_vec());
        assert!(sim.ctx.rates.xsph.iter().any(|v| v.norm() > 0.0));
        // the same evaluation with the separate loops in place of the two passes
        sim.ctx.rates.zero();
        let mut iif = IifPass { conservative: false };
        for p in sim.pipeline.rate_passes.iter_mut() {
            match p.name() {
                "surface_tension" => Pass::<2>::run(&mut iif, &mut sim.ctx).unwrap(),
                "xsph" => reference_xsph(riemann, &mut sim.ctx),
                _ => p.run(&mut sim.ctx).unwrap(),
            }
        }
        let separate = (bits(&sim.ctx.rates.acc), bits(&sim.ctx.rates.xsph), sim.ctx.virial_pressure.to_vec());
        assert_eq!(fused.0, separate.0, "acceleration, {kernel:?}");
        assert_eq!(fused.1, separate.1, "XSPH velocity, {kernel:?}");
        let vbits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(vbits(&fused.2), vbits(&separate.2), "virial pressure, {kernel:?}");
    }
}
