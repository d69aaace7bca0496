//! Throughput of one full step of the 2D dam break (classic WCSPH and the
//! paper's Riemann SPH) at about 1e4, 1e5 and 1e6 particles, on 1 and 2
//! threads. Criterion reports time per step; `Throughput::Elements` turns
//! it into particle-steps per second.
//!
//!     cargo bench --bench step            # all sizes
//!     DROPSPH_BENCH_MAX=100000 cargo bench --bench step   # skip 1e6

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use dropsph::numerics::kernel::KernelKind;
use dropsph::particles::Vector;
use dropsph::scene::{Formulation, PhysicsConfig, SceneConfig};
use dropsph::step::simulation::Simulation;
use std::time::Duration;

/// Water column a x 2a in a tank of length 4a, wall 3 layers, dx chosen
/// for about `n` fluid particles.
fn dam_break(n: usize, formulation: Formulation) -> SceneConfig<2> {
    let a = 1.0;
    let dx = (2.0 * a * a / n as f64).sqrt();
    let (nx, ny) = ((a / dx).round() as i64, (2.0 * a / dx).round() as i64);
    let mut fluid = Vec::new();
    for i in 0..nx {
        for j in 0..ny {
            fluid.push(Vector::<2>::new((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx));
        }
    }
    let (lx, ly) = ((4.0 * a / dx).round() as i64, (2.5 * a / dx).round() as i64);
    let mut walls = Vec::new();
    for i in -3..lx + 3 {
        for j in -3..ly {
            let inside = i >= 0 && i < lx && j >= 0;
            if !inside {
                walls.push(Vector::<2>::new((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx));
            }
        }
    }
    let nf = fluid.len();
    let rho0 = 1000.0;
    let c0 = 10.0 * (2.0 * 9.81 * 2.0 * a).sqrt();
    let physics = PhysicsConfig {
        formulation,
        artificial_viscosity: if formulation == Formulation::Classic { 0.1 } else { 0.0 },
        gravity: vec![0.0, -9.81],
        sound_speed: Some(c0),
        ..PhysicsConfig::default()
    };
    SceneConfig {
        dx,
        smoothing_ratio: 1.3,
        kernel: KernelKind::WendlandC2,
        rest_density: rho0,
        fluid_velocities: vec![Vector::<2>::zeros(); nf],
        fluid_densities: vec![rho0; nf],
        fluid_masses: vec![rho0 * dx * dx; nf],
        fluid_positions: fluid,
        wall_positions: walls,
        domain: None,
        periodic: [false; 2],
        physics,
    }
}

fn bench_step(c: &mut Criterion) {
    let max: usize = std::env::var("DROPSPH_BENCH_MAX").ok().and_then(|v| v.parse().ok()).unwrap_or(1_000_000);
    let mut group = c.benchmark_group("dam_break_2d_step");
    group.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(4));
    for &n in [10_000usize, 100_000, 1_000_000].iter().filter(|&&n| n <= max) {
        for (name, form) in [("classic", Formulation::Classic), ("riemann", Formulation::Riemann)] {
            for threads in [1usize, 2] {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
                let mut sim = pool.install(|| Simulation::new(dam_break(n, form)).unwrap());
                group.throughput(Throughput::Elements(sim.ctx.particles.n_fluid() as u64));
                group.bench_function(BenchmarkId::new(format!("{name}/{threads}t"), n), |b| {
                    b.iter(|| pool.install(|| sim.step().unwrap()))
                });
            }
        }
    }
    group.finish();
}

criterion_group!(benches, bench_step);
criterion_main!(benches);
