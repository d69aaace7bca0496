//! A running simulation: the context and the pass pipeline built from the
//! scene, the state setters and the energies. The stepping loop is in
//! [`super::stepping`], checkpoint restarts in [`super::checkpoint`].

use crate::error::SimError;
use crate::numerics::kernel::Kernel;
use crate::numerics::neighbours::NeighbourLists;
use crate::particles::{Arrays, Particles, Vector, FLUID, WALL};
use crate::physics::eos::Tait;
use crate::physics::surface_tension::{
    calibration_factor, mean_field_strength, wall_ratio_for_angle, CsfParams, SurfaceFields, SurfaceTensionModel,
};
use crate::scene::SceneConfig;
use crate::step::diagnostics::Counters;
use crate::step::guards::{GuardCounters, GuardLimits, Warning};
use crate::step::integrator::{Integrator, StepStart};
use crate::step::pipeline::{Context, Matrix, Params, Pipeline, Rates, WallSlip};
use crate::step::scheme::{self, Switches};
use crate::step::time_step::{stable_time_step, TimeStep};

pub struct Simulation<const D: usize> {
    pub ctx: Context<D>,
    pub pipeline: Pipeline<D>,
    /// The scene's integrator (stateless; see `scheme::integrator`).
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
        let visc = ph.viscosity.is_some_and(|m| m > 0.0);
        let has_walls = nw > 0;
        let sigma = ph.surface_tension.filter(|&s| s > 0.0).unwrap_or(0.0);
        let model = (sigma > 0.0).then_some(ph.surface_tension_model);
        let mut start_warnings = Vec::new();
        let (s_ff, s_fw) = match model {
            Some(SurfaceTensionModel::IifPaper) => {
                let s0 = mean_field_strength(sigma, dx, h, D);
                let kappa = match calibration_factor(scene.kernel, D, scene.smoothing_ratio) {
                    Some(k) => k,
                    None => {
                        start_warnings.push(Warning {
                            hazard: "calibration",
                            step: 0,
                            message: format!(
                                "surface_tension_model 'iif_paper' has no calibration for kernel '{}', {}D,                                  h/dx = {}; using the mean-field strength (docs/calibration.md)",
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
        let params = Params {
            dx,
            gravity,
            viscosity: if visc { ph.viscosity.unwrap_or(0.0) } else { 0.0 },
            viscosity_model: ph.viscosity_model,
            wall_slip: ph.wall_slip,
            av_alpha: ph.artificial_viscosity,
            av_beta: ph.artificial_viscosity_beta,
            xsph: ph.xsph,
            s_ff,
            s_fw,
            surface_tension: sigma,
            cfl: ph.cfl,
            hydrostatic_balance: ph.hydrostatic_balance && gravity.norm() > 0.0,
            tensile_correction: ph.tensile_correction,
        };
        // Verlet skin of 15% of the support: lists are rebuilt every few steps
        let neighbours =
            NeighbourLists::with_skin(kernel.support(), 0.15 * kernel.support(), domain, particles.positions(), nf);
        let no_slip_velocity = visc && has_walls && ph.wall_slip == WallSlip::NoSlip;
        // what the wall floor lifts is taken back out where it is the
        // hydrostatic head above a free surface; with a pairwise surface
        // tension the floor is the relaxed drop's rest state (see
        // `WallStatePass::pressure_floor`) and stays the wall's state
        let floor_lift = has_walls && params.hydrostatic_balance && s_ff == 0.0;
        let xsph_force = ph.xsph > 0.0 && s_ff > 0.0 && ph.xsph_energy_consistent;
        let rates = Rates {
            drho: vec![0.0; nf],
            acc: vec![Vector::<D>::zeros(); nf],
            de: if ph.energy { vec![0.0; nf] } else { vec![] },
            xsph: if ph.xsph > 0.0 { vec![Vector::<D>::zeros(); nf] } else { vec![] },
            conservative: if xsph_force { vec![Vector::<D>::zeros(); nf] } else { vec![] },
        };

        let switches = Switches {
            walls: has_walls,
            viscosity: visc,
            no_slip_velocity,
            gravity: gravity.norm() > 0.0,
            iif: s_ff > 0.0,
            csf,
            xsph_force,
        };
        let pipeline = scheme::pipeline::<D>(ph, &switches)?;
        let integrator = scheme::integrator::<D>(ph.integrator);

        let ctx = Context {
            particles,
            neighbours,
            kernel,
            eos,
            params,
            rates,
            correction: if ph.gradient_correction { vec![Matrix::<D>::identity(); nf] } else { vec![] },
            surface: if csf.is_some() { SurfaceFields::new(nf) } else { SurfaceFields::default() },
            virial_pressure: if s_ff > 0.0 { vec![0.0; nf] } else { vec![] }.into_boxed_slice(),
            wall_velocity: if no_slip_velocity { vec![Vector::<D>::zeros(); nw] } else { vec![] },
            wall_floor_lift: if floor_lift { vec![0.0; nw] } else { vec![] },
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
            warnings: start_warnings,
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
