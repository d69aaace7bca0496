//! A running simulation: the context, the pass pipeline built from the
//! scene, and the stepping loop with its guards and roll-back.

use crate::corrections::{GradientCorrectionPass, ShepardPass};
use crate::diagnostics::{Counters, FieldCheck};
use crate::eos::Tait;
use crate::equations::{FluidRatesPass, GravityPass};
use crate::error::{Retried, SimError};
use crate::guards::{GuardCounters, GuardLimits, Warning};
use crate::integrator::{advance_density, drift, kick, stable_time_step, StepStart, TimeStep};
use crate::kernel::Kernel;
use crate::neighbours::NeighbourLists;
use crate::particles::{Particles, Vector, FLUID, WALL};
use crate::pipeline::{Context, Matrix, Params, Pass, Pipeline, Rates, WallSlip};
use crate::riemann::{ClassicFlux, Flux, RiemannFlux};
use crate::scene::{Formulation, IntegratorKind, SceneConfig};
use crate::surface_tension::{
    calibration_factor, mean_field_strength, wall_ratio_for_angle, CsfCurvatureForcePass, CsfNormalPass, CsfParams,
    IifPass, SurfaceFields, SurfaceTensionModel,
};
use crate::walls::WallStatePass;
use crate::xsph::{XsphForcePass, XsphPass};
use std::time::Instant;

/// Neighbour search as a pass (first in every evaluation).
struct NeighbourPass;

impl<const D: usize> Pass<D> for NeighbourPass {
    fn name(&self) -> &'static str {
        "neighbours"
    }
    fn effects(&self) -> Vec<&'static str> {
        vec!["neighbour_search"]
    }
    fn run(&mut self, ctx: &mut Context<D>) -> Result<(), SimError> {
        let nf = ctx.particles.n_fluid;
        ctx.neighbours.update(&ctx.particles.positions, nf);
        Ok(())
    }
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

pub struct Simulation<const D: usize> {
    pub ctx: Context<D>,
    pub pipeline: Pipeline<D>,
    /// The scene's parameters; its particle arrays moved into `ctx.particles`.
    pub scene: SceneConfig<D>,
    start: StepStart<D>,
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
        let particles = Particles {
            n_fluid: nf,
            positions,
            velocities,
            densities,
            pressures,
            masses,
            kinds,
            ids: (0..n as u64).collect(),
            energies: if ph.energy { vec![0.0; n] } else { vec![] },
        };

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
            NeighbourLists::with_skin(kernel.support(), 0.15 * kernel.support(), domain, &particles.positions, nf);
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

        // the pipeline: only what the scene switches on
        let mut passes: Vec<Box<dyn Pass<D>>> = vec![Box::new(NeighbourPass)];
        if has_walls {
            // the IIF's rest state is under tension, so its wall is not
            // bounded; every other scene's wall never pulls on the fluid
            let pressure_floor = match (ph.wall_pressure_floor, s_ff > 0.0) {
                (Some(f), _) => f,
                (None, true) => f64::NEG_INFINITY,
                (None, false) => ph.background_pressure,
            };
            passes.push(Box::new(WallStatePass { no_slip_velocity, pressure_floor, states: Vec::new() }));
        }
        if ph.gradient_correction {
            passes.push(Box::new(GradientCorrectionPass));
        }
        let riemann = RiemannFlux { eta: ph.riemann_limiter.then_some(ph.limiter_eta) };
        match ph.formulation {
            Formulation::Classic => passes.push(fluid_rates_pass::<D, _>(
                ClassicFlux,
                has_walls,
                ph.tensile_correction > 0.0,
                visc,
                ph.energy,
                ph.gradient_correction,
            )),
            Formulation::Riemann => passes.push(fluid_rates_pass::<D, _>(
                riemann,
                has_walls,
                ph.tensile_correction > 0.0,
                visc,
                ph.energy,
                ph.gradient_correction,
            )),
        }
        if gravity.norm() > 0.0 {
            passes.push(Box::new(GravityPass));
        }
        if s_ff > 0.0 {
            passes.push(Box::new(IifPass));
        }
        if let Some(params) = csf {
            passes.push(Box::new(CsfNormalPass { params }));
            passes.push(Box::new(CsfCurvatureForcePass { params }));
        }
        if ph.xsph > 0.0 {
            match ph.formulation {
                Formulation::Classic => passes.push(Box::new(XsphPass::new(ClassicFlux))),
                Formulation::Riemann => passes.push(Box::new(XsphPass::new(riemann))),
            }
        }
        if xsph_force {
            let far_field_r2 = ph.far_field_radius.map_or(f64::INFINITY, |r| r * r);
            match ph.formulation {
                Formulation::Classic => passes.push(Box::new(XsphForcePass { flux: ClassicFlux, far_field_r2 })),
                Formulation::Riemann => passes.push(Box::new(XsphForcePass { flux: riemann, far_field_r2 })),
            }
        }
        let far_field = ph.far_field_radius.map(crate::far_field::passes);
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
            post.push(Box::new(crate::integrator::DampingPass { fraction: ph.damping }));
        }
        if ph.shifting > 0.0 {
            post.push(Box::new(crate::shifting::ShiftingPass { coefficient: ph.shifting, shift: Vec::new() }));
        }
        if ph.shepard_every > 0 {
            post.push(Box::new(ShepardPass { every: ph.shepard_every }));
        }
        if let Some(pass) = far_hold {
            post.push(Box::new(pass));
        }
        let pipeline = Pipeline::new(passes, post);

        let ctx = Context {
            particles,
            neighbours,
            kernel,
            eos,
            params,
            rates,
            correction: if ph.gradient_correction { vec![Matrix::<D>::identity(); nf] } else { vec![] },
            surface: if csf.is_some() { SurfaceFields::new(nf) } else { SurfaceFields::default() },
            virial_pressure: if s_ff > 0.0 { vec![0.0; nf] } else { vec![] },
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

    fn check_rates(&mut self, pass: &str) -> Result<(), SimError> {
        let t0 = Instant::now();
        let r = self.check_rates_inner(pass);
        self.pipeline.record("finite_checks", t0.elapsed().as_secs_f64());
        r
    }

    fn check_rates_inner(&self, pass: &str) -> Result<(), SimError> {
        let nf = self.ctx.particles.n_fluid;
        let chk = FieldCheck::<D> { step: self.ctx.step + 1, time: self.ctx.time, ids: &self.ctx.particles.ids };
        let r = &self.ctx.rates;
        chk.vector("acceleration", pass, &r.acc[..nf])?;
        chk.scalar("density rate", pass, &r.drho[..nf])?;
        if !r.de.is_empty() {
            chk.scalar("energy rate", pass, &r.de[..nf])?;
        }
        if !r.xsph.is_empty() {
            chk.vector("XSPH velocity", pass, &r.xsph[..nf])?;
        }
        Ok(())
    }

    fn check_state(&mut self, pass: &str) -> Result<(), SimError> {
        let t0 = Instant::now();
        let r = self.check_state_inner(pass);
        self.pipeline.record("finite_checks", t0.elapsed().as_secs_f64());
        r
    }

    fn check_state_inner(&self, pass: &str) -> Result<(), SimError> {
        let p = &self.ctx.particles;
        let chk = FieldCheck::<D> { step: self.ctx.step + 1, time: self.ctx.time, ids: &p.ids };
        let nf = p.n_fluid;
        // wall particles never move, and only the active ones change state
        // (the others keep the finite state of a wall without fluid support)
        let walls = &self.ctx.neighbours.active_walls;
        chk.vector("position", pass, &p.positions[..nf])?;
        chk.vector("velocity", pass, &p.velocities[..nf])?;
        chk.scalar("density", pass, &p.densities[..nf])?;
        chk.scalar_subset("density", pass, &p.densities, nf, walls)?;
        chk.scalar("pressure", pass, &p.pressures[..nf])?;
        chk.scalar_subset("pressure", pass, &p.pressures, nf, walls)?;
        Ok(())
    }

    /// The dt the next step starts with: the adaptive dt, held below the
    /// cap while the run recovers from a retried step.
    pub fn next_dt(&self) -> f64 {
        self.dt.min(self.dt_cap)
    }

    /// One step of the scene's integrator. A step that fails (a guard or a
    /// non-finite value) is rolled back to its start and retried with half
    /// the dt, down to `dt / 2^max_retries`; if the last attempt fails too,
    /// the state is that of the start of the step and its error, noting the
    /// retries, is returned.
    pub fn step(&mut self) -> Result<(), SimError> {
        self.step_from(self.dt)
    }

    /// One step whose dt without retries is `base` (the adaptive dt, or
    /// the shortened last step of `run_until`). The halvings are counted
    /// from `base`, not from the recovery cap, so a run never steps below
    /// `base / 2^max_retries` however often it is retried.
    fn step_from(&mut self, base: f64) -> Result<(), SimError> {
        let counters = self.ctx.counters.snapshot();
        let t0 = Instant::now();
        self.start.save(&self.ctx);
        self.pipeline.record("save_state", t0.elapsed().as_secs_f64());
        // exact: scaling by a power of two
        let floor = base * 0.5f64.powi(self.guard_limits.max_retries as i32);
        let mut dt = base.min(self.dt_cap);
        let mut retries = 0u32;
        loop {
            let builds = self.ctx.neighbours.builds;
            let err = match self.try_step(dt) {
                Ok(()) => {
                    if retries > 0 {
                        self.retried_steps += 1;
                    }
                    self.recover_dt(dt, retries > 0);
                    return Ok(());
                }
                Err(e) => e,
            };
            self.start.restore(&mut self.ctx);
            self.ctx.counters.restore(counters);
            // ctx.rates now hold the failed attempt's rates: the next kdk or
            // pec step (a retry included) must evaluate them at the start
            self.rates_valid = false;
            if self.ctx.neighbours.builds != builds {
                // the attempt rebuilt the lists at its own positions, which
                // a diverging attempt may have left non-finite, and then the
                // displacement test cannot see that the lists are stale:
                // rebuild at the restored state (only on failure, so a run
                // without failures sums exactly as before)
                let nf = self.ctx.particles.n_fluid;
                self.ctx.neighbours.rebuild_from(&self.ctx.particles.positions, nf);
            }
            // The decision reads only the error and dt, both independent
            // of the thread count (the guards reduce with index
            // tie-breaks), so 1 and 2 threads retry the same steps.
            let half = 0.5 * dt;
            if !err.is_retryable() || half < floor {
                return Err(err.with_retries(Retried { retries, dt, dt_base: base }));
            }
            dt = half;
            retries += 1;
            self.step_retries += 1;
        }
    }

    /// The dt after a step of `used` s. After a retried step the next step
    /// takes no more than `used`, and the cap then doubles with every step
    /// that passes, until the adaptive dt is below it. Why gradual: the
    /// hazard that failed the step (the first contact of an impact, a
    /// pressure wave at a wall) lasts a few acoustic times, so jumping
    /// straight back to the adaptive dt would mostly fail the very next
    /// step and pay for a wasted attempt again; doubling undoes one halving
    /// per step, so after a transient the run is back at its adaptive dt
    /// within as many steps as it needed halvings, and a hazard that
    /// persists costs one failed attempt at the larger dt, which sets the
    /// cap again.
    fn recover_dt(&mut self, used: f64, retried: bool) {
        if retried {
            self.dt_cap = used;
        } else if self.dt_cap.is_finite() {
            self.dt_cap *= 2.0;
        }
        if self.dt_cap >= self.dt {
            self.dt_cap = f64::INFINITY;
        }
    }

    fn try_step(&mut self, dt: f64) -> Result<(), SimError> {
        if self.scene.physics.integrator == IntegratorKind::KickDriftKick {
            return self.try_step_kdk(dt);
        }
        let pec = self.scene.physics.integrator == IntegratorKind::PredictEvaluateCorrect;
        if !(pec && self.rates_valid) {
            self.pipeline.evaluate(&mut self.ctx)?;
            self.check_rates("rates at t_n")?;
        }
        self.rates_valid = false;
        let t0 = Instant::now();
        self.start.advance(&mut self.ctx, 0.5 * dt);
        self.pipeline.record("integrate", t0.elapsed().as_secs_f64());
        self.pipeline.evaluate(&mut self.ctx)?;
        self.check_rates("rates at t_n+1/2")?;
        let t0 = Instant::now();
        self.start.advance(&mut self.ctx, dt);
        self.pipeline.record("integrate", t0.elapsed().as_secs_f64());
        self.check_state("midpoint update")?;
        self.ctx.time += dt;
        self.ctx.step += 1;
        let r = self.finish_step(dt);
        if r.is_err() {
            self.ctx.time -= dt;
            self.ctx.step -= 1;
        } else if pec {
            // the mid-point rates serve the next predictor, unless a
            // post-step pass changed the state
            self.rates_valid = !self.pipeline.post_step.iter().any(|p| p.due(self.ctx.step));
        }
        r
    }

    /// Kick-drift-kick: v^{n+1/2} = v^n + dt/2 a^n; x^{n+1} = x^n + dt v^{n+1/2}
    /// and rho^{n+1} = rho^n + dt D rho^n (density moves with the positions:
    /// kicking it with the velocity, in two halves, was measured unstable at
    /// cfl 0.25 in the dam break); one evaluation at (x, v, rho)^{n+1/2..1};
    /// v^{n+1} = v^{n+1/2} + dt/2 a^{n+1}. The rates of the evaluation are
    /// reused by the next step.
    fn try_step_kdk(&mut self, dt: f64) -> Result<(), SimError> {
        if !self.rates_valid {
            self.pipeline.evaluate(&mut self.ctx)?;
            self.check_rates("rates at t_n")?;
            self.rates_valid = true;
        }
        let t0 = Instant::now();
        kick(&mut self.ctx, 0.5 * dt);
        drift(&mut self.ctx, dt);
        advance_density(&mut self.ctx, dt);
        self.pipeline.record("integrate", t0.elapsed().as_secs_f64());
        self.rates_valid = false;
        self.pipeline.evaluate(&mut self.ctx)?;
        self.check_rates("rates at t_n+1")?;
        let t0 = Instant::now();
        kick(&mut self.ctx, 0.5 * dt);
        self.pipeline.record("integrate", t0.elapsed().as_secs_f64());
        self.check_state("kick-drift-kick update")?;
        self.ctx.time += dt;
        self.ctx.step += 1;
        let r = self.finish_step(dt);
        if r.is_err() {
            self.ctx.time -= dt;
            self.ctx.step -= 1;
        } else {
            // Shepard changes rho after the evaluation: the rates no longer
            // belong to the state, so re-evaluate at the next step
            self.rates_valid = !self.pipeline.post_step.iter().any(|p| p.due(self.ctx.step));
        }
        r
    }

    /// Post-step passes, guards and the next dt after a step of `dt`; the
    /// step counters are already advanced (the caller undoes them on error).
    fn finish_step(&mut self, dt: f64) -> Result<(), SimError> {
        self.ctx.last_dt = dt;
        // the state was checked after the update; check it again only if a
        // post-step pass changed it (each check reads the whole state)
        if self.pipeline.post_step.iter().any(|p| p.due(self.ctx.step)) {
            self.pipeline.after_step(&mut self.ctx)?;
            self.check_state("post-step")?;
        }
        let t0 = Instant::now();
        let mut warnings = Vec::new();
        let mut counters = self.guard_counters.clone();
        crate::guards::check(&self.ctx, &self.guard_limits, &mut counters, &mut warnings)?;
        self.pipeline.record("guards", t0.elapsed().as_secs_f64());
        let t0 = Instant::now();
        let ts = stable_time_step(&self.ctx, true);
        self.pipeline.record("time_step", t0.elapsed().as_secs_f64());
        if ts.dt < 1e-3 * self.dt0_acoustic {
            let id = self.ctx.particles.ids.get(ts.particle).copied().unwrap_or(0);
            return Err(SimError::Stability {
                hazard: "time-step collapse".into(),
                retry: Default::default(),
                step: self.ctx.step,
                message: format!(
                    "dt = {:.3e} s fell below 1e-3 of the initial acoustic dt {:.3e} s; limiting criterion: {} at particle id {id}",
                    ts.dt,
                    self.dt0_acoustic,
                    ts.criterion.name()
                ),
            });
        }
        self.guard_counters = counters;
        self.warnings.extend(warnings);
        self.dt = ts.dt;
        self.last_step = ts;
        Ok(())
    }

    /// Step until `time >= t_end` (the last step is shortened to land on it)
    /// or `max_steps` steps, whichever comes first. `should_stop` is polled
    /// between steps (Ctrl-C).
    pub fn run_until(&mut self, t_end: f64, max_steps: u64) -> Result<u64, SimError> {
        let mut n = 0;
        while self.ctx.time < t_end * (1.0 - 1e-12) && n < max_steps {
            let remaining = t_end - self.ctx.time;
            self.step_from(if remaining < self.dt { remaining } else { self.dt })?;
            n += 1;
        }
        Ok(n)
    }

    /// Overwrite the dynamic state (restart from a checkpoint). Lengths are
    /// checked by the caller; buffers are written in place.
    #[allow(clippy::too_many_arguments)]
    pub fn restore_state(
        &mut self,
        positions: &[Vector<D>],
        velocities: &[Vector<D>],
        densities: &[f64],
        pressures: &[f64],
        energies: &[f64],
        time: f64,
        steps: u64,
        dt: f64,
        dt0_acoustic: f64,
        counters: [u64; 4],
    ) {
        let p = &mut self.ctx.particles;
        p.positions.copy_from_slice(positions);
        p.velocities.copy_from_slice(velocities);
        p.densities.copy_from_slice(densities);
        p.pressures.copy_from_slice(pressures);
        if !p.energies.is_empty() {
            p.energies.copy_from_slice(energies);
        }
        self.ctx.time = time;
        self.ctx.step = steps;
        self.dt = dt;
        // a checkpoint taken during a recovery restores its cap afterwards
        // (`restore_retry_state`)
        self.dt_cap = f64::INFINITY;
        self.dt0_acoustic = dt0_acoustic;
        self.ctx.counters.restore(counters);
        self.rates_valid = false;
    }

    /// The retry state of a checkpoint: the adaptive dt (the restored `dt`
    /// is the capped one), the recovery cap and the retry counters.
    pub fn restore_retry_state(&mut self, dt: f64, dt_cap: f64, step_retries: u64, retried_steps: u64) {
        self.dt = dt;
        self.dt_cap = dt_cap;
        self.step_retries = step_retries;
        self.retried_steps = retried_steps;
    }

    /// Overwrite the cached rates (checkpoint restart of the kick-drift-kick
    /// integrator, which reuses them).
    pub fn restore_rates(&mut self, acc: &[Vector<D>], drho: &[f64], de: &[f64], xsph: &[Vector<D>]) {
        let r = &mut self.ctx.rates;
        r.acc.copy_from_slice(acc);
        r.drho.copy_from_slice(drho);
        if !r.de.is_empty() {
            r.de.copy_from_slice(de);
        }
        if !r.xsph.is_empty() {
            r.xsph.copy_from_slice(xsph);
        }
        self.rates_valid = true;
    }

    /// Rebuild the neighbour lists from the reference positions of a
    /// checkpoint, so the restarted run sums in the same order.
    pub fn restore_neighbour_reference(&mut self, reference: &[Vector<D>]) {
        let nf = self.ctx.particles.n_fluid;
        self.ctx.neighbours.rebuild_from(reference, nf);
    }

    /// Switch the active wall set off (every wall particle is extrapolated
    /// and packed at every evaluation, the reference computation) or back
    /// on. The lists are rebuilt from the same reference positions, so the
    /// summation order does not change.
    pub fn set_active_wall_set(&mut self, on: bool) {
        self.ctx.neighbours.all_walls_active = !on;
        let reference = self.ctx.neighbours.reference().to_vec();
        if !reference.is_empty() {
            let nf = self.ctx.particles.n_fluid;
            self.ctx.neighbours.rebuild_from(&reference, nf);
        }
    }

    /// Copy new velocities into the fluid (validated by the caller).
    pub fn set_fluid_velocities(&mut self, v: &[Vector<D>]) {
        self.rates_valid = false;
        let nf = self.ctx.particles.n_fluid;
        self.ctx.particles.velocities[..nf].copy_from_slice(v);
    }

    pub fn kinetic_energy(&self) -> f64 {
        let p = &self.ctx.particles;
        (0..p.n_fluid).map(|i| 0.5 * p.masses[i] * p.velocities[i].norm_squared()).sum()
    }

    /// Kinetic + internal + gravitational + IIF pair potential (J, or J/m in 2D).
    pub fn total_energy(&self) -> f64 {
        let p = &self.ctx.particles;
        let g = self.ctx.params.gravity;
        let mut e = 0.0;
        for i in 0..p.n_fluid {
            let internal = if p.energies.is_empty() { 0.0 } else { p.energies[i] };
            e += p.masses[i] * (internal + 0.5 * p.velocities[i].norm_squared() - g.dot(&p.positions[i]));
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
        nl.update(&p.positions, p.n_fluid);
        let h = self.ctx.kernel.h;
        let mut e = 0.0;
        for i in 0..p.n_fluid {
            for &j in nl.fluid_fluid.row(i) {
                if (j as usize) > i {
                    let r = nl.domain.displacement(&p.positions[i], &p.positions[j as usize]).norm();
                    e += prm.s_ff * h * crate::surface_tension::potential(r / h);
                }
            }
            for &w in nl.fluid_wall.row(i) {
                let r = nl.domain.displacement(&p.positions[i], &p.positions[w as usize]).norm();
                e += prm.s_fw * h * crate::surface_tension::potential(r / h);
            }
        }
        e
    }
}
