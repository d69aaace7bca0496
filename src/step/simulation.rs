//! A running simulation: the particles and the context built from the
//! scene, with the pipeline and integrator its scheme gives; the state
//! setters and the energies. The stepping loop is in
//! [`super::stepping`], checkpoint restarts in [`super::checkpoint`].

use crate::error::SimError;
use crate::numerics::kernel::Kernel;
use crate::numerics::neighbours::NeighbourLists;
use crate::particles::{Arrays, Particles, Vector, FLUID, WALL};
use crate::physics::eos::Tait;
use crate::physics::surface_tension::SurfaceFields;
use crate::scene::SceneConfig;
use crate::step::diagnostics::Counters;
use crate::step::guards::{GuardCounters, GuardLimits, Warning};
use crate::step::integrator::{Integrator, StepStart};
use crate::step::pipeline::{Context, Matrix, Params, Pipeline, Rates};
use crate::step::scheme::Scheme;
use crate::step::time_step::{stable_time_step, TimeStep};

pub struct Simulation<const D: usize> {
    pub ctx: Context<D>,
    pub pipeline: Pipeline<D>,
    /// The scene's integrator (stateless; see `Scheme::integrator`).
    pub integrator: &'static dyn Integrator<D>,
    /// The scene's parameters; its particle arrays moved into `ctx.particles`.
    pub scene: SceneConfig<D>,
    pub(super) start: StepStart<D>,
    /// The adaptive dt of the next step (`stable_time_step`).
    pub dt: f64,
    /// After a retried step, the largest dt the next steps may take; it
    /// doubles with every step that passes and is lifted (infinite) once it
    /// exceeds the adaptive dt (see `recover_dt`).
    pub dt_cap: f64,
    /// Attempts of a step repeated at half the dt after a failure, in total
    /// (including those of a step that failed in the end).
    pub step_retries: u64,
    /// Steps that completed only after one or more retries.
    pub retried_steps: u64,
    pub last_step: TimeStep,
    /// Acoustic dt at t = 0, the reference of the collapse guard.
    pub dt0_acoustic: f64,
    pub guard_limits: GuardLimits,
    pub guard_counters: GuardCounters,
    /// Guard warnings not yet collected by the caller.
    pub warnings: Vec<Warning>,
    /// The rates in `ctx.rates` belong to the current state (the
    /// kick-drift-kick integrator reuses them for its first kick).
    pub rates_valid: bool,
}

impl<const D: usize> Simulation<D> {
    pub fn new(mut scene: SceneConfig<D>) -> Result<Self, SimError> {
        scene.validate()?;
        let domain = scene.domain_geometry();
        let ph = &scene.physics;
        let dx = scene.dx;
        let h = scene.h();
        let kernel = Kernel::new(scene.kernel, h, D);
        let c0 = scene.sound_speed()?;
        let eos = Tait::new(scene.rest_density, c0, ph.background_pressure);
        let nf = scene.fluid_positions.len();
        let nw = scene.wall_positions.len();
        let n = nf + nw;
        // before the particle arrays move out of the scene
        let scheme = Scheme::new(&scene);

        // Memory: the particle arrays take the scene's buffers instead of
        // copying them (the scene keeps only its parameters afterwards).
        let mut positions = std::mem::take(&mut scene.fluid_positions);
        positions.reserve_exact(nw);
        positions.extend_from_slice(&scene.wall_positions);
        scene.wall_positions = Vec::new();
        let mut velocities = std::mem::take(&mut scene.fluid_velocities);
        velocities.reserve_exact(nw);
        velocities.resize(n, Vector::<D>::zeros());
        let mut densities = std::mem::take(&mut scene.fluid_densities);
        densities.reserve_exact(nw);
        densities.resize(n, scene.rest_density);
        let mut masses = std::mem::take(&mut scene.fluid_masses);
        masses.reserve_exact(nw);
        masses.resize(n, scene.rest_density * dx.powi(D as i32));
        let pressures: Vec<f64> = densities.iter().map(|&r| eos.pressure(r)).collect();
        let mut kinds = vec![FLUID; nf];
        kinds.resize(n, WALL);
        let particles = Particles::new(
            nf,
            Arrays {
                positions,
                velocities,
                densities,
                pressures,
                masses,
                kinds,
                ids: (0..n as u64).collect(),
                energies: if ph.energy { vec![0.0; n] } else { vec![] },
            },
        );

        let gravity = scene.gravity();
        let sw = scheme.switches;
        let params = Params {
            dx,
            gravity,
            viscosity: scheme.viscosity,
            viscosity_model: ph.viscosity_model,
            wall_slip: ph.wall_slip,
            wall_mirror: ph.wall_mirror,
            av_alpha: ph.artificial_viscosity,
            av_beta: ph.artificial_viscosity_beta,
            xsph: ph.xsph,
            s_ff: scheme.s_ff,
            s_fw: scheme.s_fw,
            surface_tension: scheme.sigma,
            cfl: ph.cfl,
            hydrostatic_balance: scheme.hydrostatic_balance,
            tensile_correction: ph.tensile_correction,
        };
        // Verlet skin of 15% of the support: lists are rebuilt every few steps
        let neighbours =
            NeighbourLists::with_skin(kernel.support(), 0.15 * kernel.support(), domain, particles.positions(), nf);
        let rates = Rates {
            drho: vec![0.0; nf],
            acc: vec![Vector::<D>::zeros(); nf],
            de: if ph.energy { vec![0.0; nf] } else { vec![] },
            xsph: if ph.xsph > 0.0 { vec![Vector::<D>::zeros(); nf] } else { vec![] },
            conservative: if sw.xsph_force { vec![Vector::<D>::zeros(); nf] } else { vec![] },
        };

        let pipeline = scheme.pipeline::<D>()?;
        let integrator = scheme.integrator::<D>();

        let ctx = Context {
            particles,
            neighbours,
            kernel,
            eos,
            params,
            rates,
            correction: if ph.gradient_correction { vec![Matrix::<D>::identity(); nf] } else { vec![] },
            velocity_gradient: if ph.riemann_reconstruction { vec![Matrix::<D>::zeros(); nf] } else { vec![] },
            surface: if sw.csf.is_some() { SurfaceFields::new(nf) } else { SurfaceFields::default() },
            virial_pressure: if sw.iif { vec![0.0; nf] } else { vec![] }.into_boxed_slice(),
            wall_velocity: if sw.no_slip_velocity { vec![Vector::<D>::zeros(); nw] } else { vec![] },
            wall_floor_lift: if sw.floor_lift { vec![0.0; nw] } else { vec![] },
            packed: Vec::new(),
            pair_sums: if ph.xsph > 0.0 || sw.iif { vec![Default::default(); nf] } else { vec![] },
            counters: Counters::default(),
            pair_stats: Default::default(),
            last_dt: 0.0,
            step: 0,
            time: 0.0,
        };
        let ts = stable_time_step(&ctx, false);
        let start = StepStart::new(&ctx);
        let mut sim = Self {
            ctx,
            pipeline,
            integrator,
            scene,
            start,
            dt: ts.dt,
            dt_cap: f64::INFINITY,
            step_retries: 0,
            retried_steps: 0,
            last_step: ts,
            dt0_acoustic: ts.acoustic,
            guard_limits: GuardLimits::default(),
            guard_counters: GuardCounters::default(),
            warnings: scheme.warnings,
            rates_valid: false,
        };
        // one evaluation so that wall pressures, rates and dt are meaningful at t = 0
        sim.pipeline.evaluate(&mut sim.ctx)?;
        sim.check_rates("initial evaluation")?;
        sim.rates_valid = true;
        let ts = stable_time_step(&sim.ctx, true);
        sim.dt = ts.dt;
        sim.last_step = ts;
        sim.pipeline.reset_timings();
        Ok(sim)
    }

    pub fn time(&self) -> f64 {
        self.ctx.time
    }
    pub fn steps(&self) -> u64 {
        self.ctx.step
    }

    /// Switch the active wall set off (every wall particle is extrapolated
    /// and packed at every evaluation, the reference computation) or back
    /// on. The lists are rebuilt from the same reference positions, so the
    /// summation order does not change.
    pub fn set_active_wall_set(&mut self, on: bool) {
        self.ctx.neighbours.all_walls_active = !on;
        let reference = self.ctx.neighbours.reference().to_vec();
        if !reference.is_empty() {
            let nf = self.ctx.particles.n_fluid();
            self.ctx.neighbours.rebuild_from(&reference, nf);
        }
    }

    /// Copy new velocities into the fluid (validated by the caller).
    pub fn set_fluid_velocities(&mut self, v: &[Vector<D>]) {
        self.rates_valid = false;
        let nf = self.ctx.particles.n_fluid();
        self.ctx.particles.velocities_mut()[..nf].copy_from_slice(v);
    }

    pub fn kinetic_energy(&self) -> f64 {
        let p = &self.ctx.particles;
        (0..p.n_fluid()).map(|i| 0.5 * p.masses()[i] * p.velocities()[i].norm_squared()).sum()
    }

    /// Kinetic + internal + gravitational + IIF pair potential (J, or J/m in 2D).
    pub fn total_energy(&self) -> f64 {
        let p = &self.ctx.particles;
        let g = self.ctx.params.gravity;
        let mut e = 0.0;
        for i in 0..p.n_fluid() {
            let internal = if p.energies().is_empty() { 0.0 } else { p.energies()[i] };
            e += p.masses()[i] * (internal + 0.5 * p.velocities()[i].norm_squared() - g.dot(&p.positions()[i]));
        }
        e + self.surface_energy()
    }

    /// sum over pairs i<j of s_ij h phi(r_ij/h) with fresh neighbour lists.
    pub fn surface_energy(&self) -> f64 {
        let prm = &self.ctx.params;
        if prm.s_ff == 0.0 {
            return 0.0;
        }
        let mut nl = self.ctx.neighbours.clone();
        let p = &self.ctx.particles;
        nl.update(p.positions(), p.n_fluid());
        let h = self.ctx.kernel.h;
        let mut e = 0.0;
        for i in 0..p.n_fluid() {
            for &j in nl.fluid_fluid.row(i) {
                if (j as usize) > i {
                    let r = nl.domain.displacement(&p.positions()[i], &p.positions()[j as usize]).norm();
                    e += prm.s_ff * h * crate::physics::surface_tension::potential(r / h);
                }
            }
            for &w in nl.fluid_wall.row(i) {
                let r = nl.domain.displacement(&p.positions()[i], &p.positions()[w as usize]).norm();
                e += prm.s_fw * h * crate::physics::surface_tension::potential(r / h);
            }
        }
        e
    }
}
