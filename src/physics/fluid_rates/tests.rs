//! The AVX and generic builds of the pair loop against each other.

use super::*;
use crate::numerics::kernel::KernelKind;
use crate::particles::Vector;
use crate::physics::riemann::{ClassicFlux, RiemannFlux};
use crate::physics::riemann::{Flux, SideState};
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

fn rates_bits<F: LaneFlux<2>, const VISC: bool, const ENERGY: bool>(
    flux: F,
    simd: bool,
    sim: &mut Simulation<2>,
) -> Vec<u64> {
    let mut pass = FluidRatesPass::<2, F, VISC, ENERGY, false> {
        flux,
        wall_flux: flux,
        reconstruct: false,
        walls: true,
        tensile: true,
        wall_velocity: VISC,
        simd,
        lanes: true,
        xsph: false,
        iif: false,
        packs: true,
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
            s +=
                flux.xsph_velocity(&si, &sj, &(x_ij / r), dp_static) * (p.masses()[j] / p.densities()[j] * kernel.w(r));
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

/// Every output of the fluid-rates pass as bits: rates, pair sums, pair
/// statistics.
#[allow(clippy::too_many_arguments)]
fn pass_bits<const D: usize, F: LaneFlux<D>, const VISC: bool, const ENERGY: bool, const KGC: bool>(
    flux: F,
    simd: bool,
    lanes: bool,
    sim: &mut Simulation<D>,
) -> Vec<u64> {
    let (xsph, iif) = (!sim.ctx.pair_sums.is_empty() && sim.ctx.params.xsph > 0.0, sim.ctx.params.s_ff > 0.0);
    let mut pass = FluidRatesPass::<D, F, VISC, ENERGY, KGC> {
        flux,
        wall_flux: flux,
        reconstruct: false,
        walls: true,
        tensile: true,
        wall_velocity: VISC && !sim.ctx.wall_velocity.is_empty(),
        simd,
        lanes,
        xsph,
        iif,
        packs: true,
    };
    sim.ctx.rates.zero();
    pass.run(&mut sim.ctx).unwrap();
    let r = &sim.ctx.rates;
    let mut bits: Vec<u64> = r.drho.iter().map(|v| v.to_bits()).collect();
    bits.extend(r.acc.iter().flat_map(|a| a.iter().map(|v| v.to_bits()).collect::<Vec<_>>()));
    bits.extend(r.de.iter().map(|v| v.to_bits()));
    for q in &sim.ctx.pair_sums {
        bits.extend(q.xsph.iter().chain(q.force.iter()).map(|v| v.to_bits()));
        bits.push(q.virial.to_bits());
    }
    let st = sim.ctx.pair_stats;
    bits.extend([st.min_r2.to_bits(), st.pair.0 as u64, st.pair.1 as u64, st.max_wall_sum.to_bits()]);
    bits.extend([st.wall_particle as u64, st.coincident]);
    bits
}

/// The lane loop and the one-pair-at-a-time loop give bitwise the same
/// outputs, in the AVX and the generic builds, for each flux, viscous form,
/// energy and gradient-correction switch, with the XSPH and IIF sums.
#[test]
fn lane_and_scalar_pair_loops_agree_bitwise() {
    use crate::physics::surface_tension::SurfaceTensionModel;
    use crate::physics::viscosity::ViscosityModel;
    fn check<F: LaneFlux<2>, const VISC: bool, const ENERGY: bool, const KGC: bool>(
        flux: F,
        sim: &mut Simulation<2>,
        what: &str,
    ) {
        let reference = pass_bits::<2, F, VISC, ENERGY, KGC>(flux, false, false, sim);
        assert!(reference.iter().any(|&b| b != 0));
        for simd in [false, true] {
            assert_eq!(reference, pass_bits::<2, F, VISC, ENERGY, KGC>(flux, simd, true, sim), "{what}, simd {simd}");
        }
    }
    let classic = PhysicsConfig {
        formulation: Formulation::Classic,
        artificial_viscosity: 0.1,
        artificial_viscosity_beta: 0.05,
        gravity: vec![0.0, -9.81],
        sound_speed: Some(20.0),
        tensile_correction: 0.2,
        energy: true,
        ..PhysicsConfig::default()
    };
    for kernel in [KernelKind::CubicSpline, KernelKind::WendlandC2] {
        let mut sim = stepped_with(classic.clone(), kernel, 30);
        check::<_, false, true, false>(ClassicFlux, &mut sim, "classic, energy");
        check::<_, false, false, false>(ClassicFlux, &mut sim, "classic");
        let riemann = PhysicsConfig {
            formulation: Formulation::Riemann,
            viscosity: Some(1e-3),
            gradient_correction: true,
            xsph: 0.3,
            surface_tension: Some(0.0728),
            surface_tension_model: SurfaceTensionModel::IifPaper,
            gravity: vec![0.0, -9.81],
            sound_speed: Some(20.0),
            tensile_correction: 0.2,
            energy: true,
            ..PhysicsConfig::default()
        };
        let mut sim = stepped_with(riemann.clone(), kernel, 20);
        for eta in [Some(3.0), None] {
            let f = RiemannFlux { eta };
            check::<_, true, false, true>(f, &mut sim, "riemann, morris, kgc, xsph, iif");
            check::<_, true, true, true>(f, &mut sim, "riemann, morris, energy, kgc");
            check::<_, false, false, false>(f, &mut sim, "riemann");
        }
        let mc = PhysicsConfig {
            viscosity_model: ViscosityModel::MonaghanCleary,
            energy: true,
            hydrostatic_balance: false,
            ..riemann
        };
        let mut sim = stepped_with(mc, kernel, 20);
        check::<_, true, true, true>(RiemannFlux { eta: Some(3.0) }, &mut sim, "riemann, monaghan-cleary, energy");
    }
}

/// The same in 3D and across a periodic boundary.
#[test]
fn lane_and_scalar_pair_loops_agree_bitwise_in_3d_and_periodic() {
    // 3D: a jittered block of 6^3 particles on a floor of two layers
    let dx = 0.01;
    let mut seed = 3u64;
    let mut jitter = move || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.2 * dx
    };
    let mut fluid = Vec::new();
    for i in 0..6 {
        for j in 0..6 {
            for k in 0..6 {
                fluid.push(Vector::<3>::new(
                    (i as f64 + 0.5) * dx + jitter(),
                    (j as f64 + 0.5) * dx + jitter(),
                    (k as f64 + 0.5) * dx + jitter(),
                ));
            }
        }
    }
    let mut walls = Vec::new();
    for i in -3..9 {
        for j in -3..9 {
            for k in -3..0 {
                walls.push(Vector::<3>::new((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx, (k as f64 + 0.5) * dx));
            }
        }
    }
    let nf = fluid.len();
    let physics = PhysicsConfig {
        formulation: Formulation::Riemann,
        viscosity: Some(1e-3),
        gradient_correction: true,
        xsph: 0.3,
        gravity: vec![0.0, 0.0, -9.81],
        sound_speed: Some(20.0),
        tensile_correction: 0.2,
        ..PhysicsConfig::default()
    };
    let scene = SceneConfig {
        dx,
        smoothing_ratio: 1.3,
        kernel: KernelKind::CubicSpline,
        rest_density: 1000.0,
        fluid_velocities: vec![Vector::<3>::zeros(); nf],
        fluid_densities: vec![1000.0; nf],
        fluid_masses: vec![1000.0 * dx * dx * dx; nf],
        fluid_positions: fluid,
        wall_positions: walls,
        domain: None,
        periodic: [false; 3],
        physics,
    };
    let mut sim = Simulation::new(scene).unwrap();
    for _ in 0..15 {
        sim.step().unwrap();
    }
    let f = RiemannFlux { eta: Some(3.0) };
    let reference = pass_bits::<3, _, true, false, true>(f, false, false, &mut sim);
    for simd in [false, true] {
        assert_eq!(reference, pass_bits::<3, _, true, false, true>(f, simd, true, &mut sim), "3D, simd {simd}");
    }

    // periodic in x: a jittered 2D strip whose neighbours wrap around
    let mut fluid = Vec::new();
    let mut vel = Vec::new();
    for i in 0..16 {
        for j in 0..6 {
            fluid.push(Vector::<2>::new((i as f64 + 0.5) * dx + jitter(), (j as f64 + 0.5) * dx + jitter()));
            vel.push(Vector::<2>::new(0.3 * (j as f64 * 0.7).sin(), 0.2 * (i as f64 * 0.4).cos()));
        }
    }
    let nf = fluid.len();
    let physics = PhysicsConfig {
        formulation: Formulation::Riemann,
        viscosity: Some(1e-3),
        xsph: 0.3,
        gravity: vec![0.0, 0.0],
        sound_speed: Some(20.0),
        ..PhysicsConfig::default()
    };
    let scene = SceneConfig {
        dx,
        smoothing_ratio: 1.3,
        kernel: KernelKind::WendlandC2,
        rest_density: 1000.0,
        fluid_velocities: vel,
        fluid_densities: vec![1000.0; nf],
        fluid_masses: vec![1000.0 * dx * dx; nf],
        fluid_positions: fluid,
        wall_positions: vec![],
        domain: Some((Vector::<2>::new(0.0, -0.5), Vector::<2>::new(16.0 * dx, 0.5))),
        periodic: [true, false],
        physics,
    };
    let mut sim = Simulation::new(scene).unwrap();
    for _ in 0..10 {
        sim.step().unwrap();
    }
    let reference = pass_bits::<2, _, true, false, false>(f, false, false, &mut sim);
    for simd in [false, true] {
        assert_eq!(reference, pass_bits::<2, _, true, false, false>(f, simd, true, &mut sim), "periodic, simd {simd}");
    }
}

/// A pair just outside the support after rounding (r^2 >= (2h)^2) whose
/// r/h still rounds below 2, so that its IIF term F(r/h) is not zero: the
/// fused loop takes its term where `IifPass` does, in list order among the
/// pairs inside the support.
#[test]
fn iif_term_of_a_pair_at_the_support_edge_matches_the_separate_loop() {
    use crate::physics::surface_tension::{force_law, IifPass, SurfaceTensionModel};
    // a spacing and a distance just above 2h whose F(r/h) is not zero
    let mut found = None;
    'search: for k in 0..10_000 {
        let dx = 1e-4 * (1.0 + k as f64 * 1e-6);
        let h = 1.3 * dx;
        let kernel = crate::numerics::kernel::Kernel::new(KernelKind::CubicSpline, h, 2);
        let (support, inv_h) = (kernel.support(), 1.0 / h);
        let mut x = support;
        for _ in 0..8 {
            let r2 = x * x;
            if r2 >= support * support && force_law(r2.sqrt() * inv_h) != 0.0 {
                found = Some((dx, x));
                break 'search;
            }
            x = f64::from_bits(x.to_bits() + 1);
        }
    }
    let (dx, edge) = found.expect("a distance at the support edge with F != 0");
    // a jittered block, with particle 0 at the origin and particle 1 at the edge distance from it
    let mut fluid = vec![Vector::<2>::new(0.0, 0.0), Vector::<2>::new(edge, 0.0)];
    let mut seed = 17u64;
    let mut jitter = move || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.3 * dx
    };
    for i in -4..=4 {
        for j in -4..=4 {
            let p = Vector::<2>::new(i as f64 * dx + 0.5 * dx + jitter(), j as f64 * dx + 0.5 * dx + jitter());
            if fluid.iter().all(|q| (q - p).norm() > 0.5 * dx) {
                fluid.push(p);
            }
        }
    }
    let nf = fluid.len();
    let physics = PhysicsConfig {
        formulation: Formulation::Riemann,
        xsph: 0.3,
        surface_tension: Some(0.0728),
        surface_tension_model: SurfaceTensionModel::IifPaper,
        gravity: vec![0.0, 0.0],
        sound_speed: Some(20.0),
        ..PhysicsConfig::default()
    };
    let scene = SceneConfig {
        dx,
        smoothing_ratio: 1.3,
        kernel: KernelKind::CubicSpline,
        rest_density: 1000.0,
        fluid_velocities: vec![Vector::<2>::zeros(); nf],
        fluid_densities: vec![1000.0; nf],
        fluid_masses: vec![1000.0 * dx * dx; nf],
        fluid_positions: fluid,
        wall_positions: vec![],
        domain: None,
        periodic: [false; 2],
        physics,
    };
    let mut sim = Simulation::new(scene).unwrap();
    sim.pipeline.evaluate(&mut sim.ctx).unwrap();
    let row = sim.ctx.neighbours.fluid_fluid.row(0).to_vec();
    let at = row.iter().position(|&j| j == 1).expect("the edge pair is listed");
    assert!(at > 0 && at + 1 < row.len(), "the edge pair sits among other pairs: {row:?}");
    let fused = (bits(&sim.ctx.rates.acc), sim.ctx.virial_pressure.to_vec());
    sim.ctx.rates.zero();
    let mut iif = IifPass { conservative: false };
    for p in sim.pipeline.rate_passes.iter_mut() {
        match p.name() {
            "surface_tension" => Pass::<2>::run(&mut iif, &mut sim.ctx).unwrap(),
            _ => p.run(&mut sim.ctx).unwrap(),
        }
    }
    let separate = (bits(&sim.ctx.rates.acc), sim.ctx.virial_pressure.to_vec());
    assert_eq!(fused.0, separate.0);
    let vbits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(vbits(&fused.1), vbits(&separate.1));
}

/// Timing of the pair loop, lanes against one pair at a time (not a check:
/// `cargo test --release --lib pair_loop_timing -- --ignored --nocapture`).
#[test]
#[ignore]
fn pair_loop_timing() {
    use crate::physics::surface_tension::SurfaceTensionModel;
    use std::time::Instant;
    fn column(physics: PhysicsConfig, kernel: KernelKind) -> Simulation<2> {
        let dx = 0.01;
        let (nx, ny) = (100, 200);
        let mut fluid = Vec::new();
        for i in 0..nx {
            for j in 0..ny {
                fluid.push(Vector::<2>::new((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx));
            }
        }
        let mut walls = Vec::new();
        for i in -3..(2 * nx + 3) {
            for j in -3..(ny + 6) {
                if !(0..2 * nx).contains(&i) || j < 0 {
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
        for _ in 0..20 {
            sim.step().unwrap();
        }
        sim
    }
    fn time<F: LaneFlux<2>, const VISC: bool, const KGC: bool>(flux: F, sim: &mut Simulation<2>, what: &str) {
        let (xsph, iif) = (!sim.ctx.pair_sums.is_empty() && sim.ctx.params.xsph > 0.0, sim.ctx.params.s_ff > 0.0);
        for lanes in [false, true] {
            let mut pass = FluidRatesPass::<2, F, VISC, false, KGC> {
                flux,
                wall_flux: flux,
                reconstruct: false,
                walls: true,
                tensile: true,
                wall_velocity: VISC && !sim.ctx.wall_velocity.is_empty(),
                simd: true,
                lanes,
                xsph,
                iif,
                packs: true,
            };
            let mut best = f64::INFINITY;
            for _ in 0..5 {
                let t0 = Instant::now();
                for _ in 0..10 {
                    sim.ctx.rates.zero();
                    rayon::ThreadPoolBuilder::new()
                        .num_threads(1)
                        .build()
                        .unwrap()
                        .install(|| pass.run(&mut sim.ctx))
                        .unwrap();
                }
                best = best.min(t0.elapsed().as_secs_f64() / 10.0);
            }
            let n = sim.ctx.particles.n_fluid();
            println!("{what:40} lanes={lanes:5}: {:.3} ms ({:.1} ns/particle)", best * 1e3, best * 1e9 / n as f64);
        }
    }
    let classic = PhysicsConfig {
        formulation: Formulation::Classic,
        artificial_viscosity: 0.1,
        gravity: vec![0.0, -9.81],
        sound_speed: Some(20.0),
        tensile_correction: 0.2,
        ..PhysicsConfig::default()
    };
    let mut sim = column(classic.clone(), KernelKind::WendlandC2);
    time::<_, false, false>(ClassicFlux, &mut sim, "classic wendland av tensile");
    let classic_iif = PhysicsConfig {
        viscosity: Some(1e-3),
        gradient_correction: true,
        xsph: 0.3,
        surface_tension: Some(0.0728),
        surface_tension_model: SurfaceTensionModel::IifPaper,
        ..classic
    };
    let mut sim = column(classic_iif, KernelKind::CubicSpline);
    time::<_, true, true>(ClassicFlux, &mut sim, "classic cubic visc kgc xsph iif");
    let paper = PhysicsConfig {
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
    let mut sim = column(paper, KernelKind::CubicSpline);
    time::<_, true, true>(RiemannFlux { eta: Some(3.0) }, &mut sim, "riemann cubic visc kgc xsph iif");
    let riemann = PhysicsConfig {
        formulation: Formulation::Riemann,
        viscosity: Some(1e-3),
        gradient_correction: true,
        gravity: vec![0.0, -9.81],
        sound_speed: Some(20.0),
        ..PhysicsConfig::default()
    };
    let mut sim = column(riemann, KernelKind::CubicSpline);
    time::<_, true, true>(RiemannFlux { eta: Some(3.0) }, &mut sim, "riemann cubic visc kgc");
}
