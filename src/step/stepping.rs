//! The stepping loop: one step of the scene's integrator, the post-step
//! passes and guards, and the roll-back and retry of a step that fails.

use crate::error::{Retried, SimError};
use crate::step::diagnostics::FieldCheck;
use crate::step::simulation::Simulation;
use crate::step::time_step::stable_time_step;
use std::time::Instant;

impl<const D: usize> Simulation<D> {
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
                let nf = self.ctx.particles.n_fluid();
                self.ctx.neighbours.rebuild_from(self.ctx.particles.positions(), nf);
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

    /// One attempt at a step of `dt`: the integrator's update, then the
    /// tail every integrator shares (post-step passes, guards, next dt). On
    /// error the caller rolls the state back.
    fn try_step(&mut self, dt: f64) -> Result<(), SimError> {
        let integrator = self.integrator;
        integrator.advance(self, dt)?;
        self.ctx.time += dt;
        self.ctx.step += 1;
        let r = self.finish_step(dt);
        if r.is_err() {
            self.ctx.time -= dt;
            self.ctx.step -= 1;
        } else if integrator.reuses_rates() {
            // the last evaluation's rates serve the next step, unless a
            // post-step pass (Shepard, say) changed the state after it
            self.rates_valid = !self.pipeline.post_step.iter().any(|p| p.due(self.ctx.step));
        }
        r
    }

    /// Run `f` on the context and time it as the integrator's update.
    pub(super) fn integrate(&mut self, f: impl FnOnce(&mut Self)) {
        let t0 = Instant::now();
        f(self);
        self.pipeline.record("integrate", t0.elapsed().as_secs_f64());
    }

    /// Evaluate the rates and check them for finite values (`when` names
    /// the evaluation in an error).
    pub(super) fn evaluate(&mut self, when: &str) -> Result<(), SimError> {
        self.pipeline.evaluate(&mut self.ctx)?;
        self.check_rates(when)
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
        crate::step::guards::check(&self.ctx, &self.guard_limits, &mut counters, &mut warnings)?;
        self.pipeline.record("guards", t0.elapsed().as_secs_f64());
        let t0 = Instant::now();
        let ts = stable_time_step(&self.ctx, true);
        self.pipeline.record("time_step", t0.elapsed().as_secs_f64());
        if ts.dt < 1e-3 * self.dt0_acoustic {
            let id = self.ctx.particles.ids().get(ts.particle).copied().unwrap_or(0);
            return Err(SimError::Stability {
                hazard: "time-step collapse".into(),
                retry: Default::default(),
                step: self.ctx.step,
                // six digits, so that a dt just under the threshold reads as under it
                message: format!(
                    "dt = {:.6e} s fell below {:.6e} s, 1e-3 of the initial acoustic dt {:.6e} s; limiting criterion: {} at particle id {id}",
                    ts.dt,
                    1e-3 * self.dt0_acoustic,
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

    pub(super) fn check_rates(&mut self, pass: &str) -> Result<(), SimError> {
        let t0 = Instant::now();
        let r = self.check_rates_inner(pass);
        self.pipeline.record("finite_checks", t0.elapsed().as_secs_f64());
        r
    }

    fn check_rates_inner(&self, pass: &str) -> Result<(), SimError> {
        let nf = self.ctx.particles.n_fluid();
        let chk = FieldCheck::<D> { step: self.ctx.step + 1, time: self.ctx.time, ids: self.ctx.particles.ids() };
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

    pub(super) fn check_state(&mut self, pass: &str) -> Result<(), SimError> {
        let t0 = Instant::now();
        let r = self.check_state_inner(pass);
        self.pipeline.record("finite_checks", t0.elapsed().as_secs_f64());
        r
    }

    fn check_state_inner(&self, pass: &str) -> Result<(), SimError> {
        let p = &self.ctx.particles;
        let chk = FieldCheck::<D> { step: self.ctx.step + 1, time: self.ctx.time, ids: p.ids() };
        let nf = p.n_fluid();
        // wall particles never move, and only the active ones change state
        // (the others keep the finite state of a wall without fluid support)
        let walls = &self.ctx.neighbours.active_walls;
        chk.vector("position", pass, &p.positions()[..nf])?;
        chk.vector("velocity", pass, &p.velocities()[..nf])?;
        chk.scalar("density", pass, &p.densities()[..nf])?;
        chk.scalar_subset("density", pass, p.densities(), nf, walls)?;
        chk.scalar("pressure", pass, &p.pressures()[..nf])?;
        chk.scalar_subset("pressure", pass, p.pressures(), nf, walls)?;
        Ok(())
    }
}
