//! Observers: quantities sampled while the core steps, on clocks the core
//! keeps, so that a run with probes never returns to the caller per step.
//!
//! A [`Recorder`] is one clock (start, interval, optional end) with the
//! [`Measure`]s sampled on it; [`Observers`] holds a simulation's recorders
//! and [`Observed`] is the stepping loop that calls them. A sample is taken at
//! the first completed step on or after each tick `start + k interval`; the
//! step sizes are never shortened to land on a tick, so recording does not
//! change the run. A recorder whose first tick is the current time is
//! sampled before the next step. A step that fails leaves no sample: the
//! series end at the last good state.

pub mod measures;

pub use measures::Measure;

use crate::error::SimError;
use crate::step::simulation::Simulation;

/// Relative slack of a tick, in intervals: a step that lands within it of
/// a tick counts as on it (absorbs the rounding of t = sum of dt).
const TICK_SLACK: f64 = 1e-9;

/// A clock: ticks at `start + k interval` for k = 0, 1, ... up to `until`.
#[derive(Clone, Debug)]
pub struct Schedule {
    pub start: f64,
    pub interval: f64,
    pub until: Option<f64>,
    /// The next tick not yet sampled.
    pub next: u64,
}

impl Schedule {
    pub fn new(start: f64, interval: f64, until: Option<f64>) -> Self {
        Self { start, interval, until, next: 0 }
    }

    fn tick(&self, k: u64) -> f64 {
        self.start + k as f64 * self.interval
    }

    fn within_end(&self, k: u64) -> bool {
        self.until.is_none_or(|u| self.tick(k) <= u + TICK_SLACK * self.interval)
    }

    /// Is a sample due at time `t`?
    pub fn due(&self, t: f64) -> bool {
        self.within_end(self.next) && t >= self.tick(self.next) - TICK_SLACK * self.interval
    }

    /// Skip every tick up to and including `t` (one sample covers them).
    fn advance_past(&mut self, t: f64) {
        let slack = TICK_SLACK * self.interval;
        let k = ((t - self.start + slack) / self.interval).floor();
        self.next = self.next.max(if k >= 0.0 { k as u64 + 1 } else { 0 });
        while t >= self.tick(self.next) - slack {
            self.next += 1;
        }
    }
}

/// One named measure and its samples.
pub struct Series<const D: usize> {
    pub name: String,
    pub measure: Measure<D>,
    pub times: Vec<f64>,
    pub values: Vec<f64>,
}

/// A clock and the measures sampled on it.
pub struct Recorder<const D: usize> {
    pub name: String,
    pub schedule: Schedule,
    pub series: Vec<Series<D>>,
}

impl<const D: usize> Recorder<D> {
    fn sample(&mut self, sim: &Simulation<D>) {
        let t = sim.time();
        for s in &mut self.series {
            s.times.push(t);
            s.values.push(s.measure.value(sim));
        }
        self.schedule.advance_past(t);
    }
}

/// A simulation's recorders, with the time spent sampling.
#[derive(Default)]
pub struct Observers<const D: usize> {
    pub recorders: Vec<Recorder<D>>,
    pub seconds: f64,
    pub samples: u64,
}

impl<const D: usize> Observers<D> {
    pub fn is_empty(&self) -> bool {
        self.recorders.is_empty()
    }

    pub fn recorder(&self, name: &str) -> Option<&Recorder<D>> {
        self.recorders.iter().find(|r| r.name == name)
    }

    pub fn recorder_mut(&mut self, name: &str) -> Option<&mut Recorder<D>> {
        self.recorders.iter_mut().find(|r| r.name == name)
    }

    /// Sample every recorder whose clock is due at the simulation's time.
    pub fn sample_due(&mut self, sim: &Simulation<D>) {
        let t = sim.time();
        if !self.recorders.iter().any(|r| r.schedule.due(t) && !r.series.is_empty()) {
            return;
        }
        let t0 = std::time::Instant::now();
        for r in &mut self.recorders {
            if r.schedule.due(t) && !r.series.is_empty() {
                r.sample(sim);
                self.samples += 1;
            }
        }
        self.seconds += t0.elapsed().as_secs_f64();
    }
}

/// A simulation with its observers: the stepping loop that samples them.
/// It dereferences to the simulation for everything else.
pub struct Observed<const D: usize> {
    pub sim: Simulation<D>,
    pub observers: Observers<D>,
}

impl<const D: usize> Observed<D> {
    pub fn new(sim: Simulation<D>) -> Self {
        Self { sim, observers: Observers::default() }
    }

    /// One step, with the samples due before and after it.
    pub fn step(&mut self) -> Result<(), SimError> {
        self.observers.sample_due(&self.sim);
        self.sim.step()?;
        self.observers.sample_due(&self.sim);
        Ok(())
    }

    /// Step until `time >= t_stop` or `max_steps` steps, sampling after
    /// every step. No step passes `limit`: the one that would is shortened
    /// to end on it. With `limit = Some(t_stop)` the run ends exactly on
    /// `t_stop`; with a later limit or none it stops at the first step on
    /// or after `t_stop`, with the adaptive step sizes unchanged.
    pub fn run(&mut self, t_stop: f64, max_steps: u64, limit: Option<f64>) -> Result<u64, SimError> {
        // a recorder added since the last step may be due now
        self.observers.sample_due(&self.sim);
        let mut n = 0;
        while self.sim.time() < t_stop * (1.0 - 1e-12) && n < max_steps {
            match limit {
                Some(l) => self.sim.run_until(l, 1)?,
                None => {
                    self.sim.step()?;
                    1
                }
            };
            n += 1;
            self.observers.sample_due(&self.sim);
        }
        Ok(n)
    }
}

impl<const D: usize> Observed<D> {
    /// Sample the recorders that are due now, without stepping.
    pub fn sample_due(&mut self) {
        self.observers.sample_due(&self.sim);
    }
}

impl<const D: usize> std::ops::Deref for Observed<D> {
    type Target = Simulation<D>;
    fn deref(&self) -> &Simulation<D> {
        &self.sim
    }
}

impl<const D: usize> std::ops::DerefMut for Observed<D> {
    fn deref_mut(&mut self) -> &mut Simulation<D> {
        &mut self.sim
    }
}

#[cfg(test)]
mod tests {
    use super::Schedule;

    #[test]
    fn a_schedule_samples_once_per_tick_and_skips_the_ticks_a_long_step_jumps() {
        let mut s = Schedule::new(1.0, 0.5, Some(2.0));
        assert!(!s.due(0.9));
        assert!(s.due(1.0));
        s.advance_past(1.0);
        assert!(!s.due(1.2) && s.due(1.5 - 1e-12));
        s.advance_past(1.5);
        // a step from 1.5 to 2.6 jumps the tick at 2.0 ...
        s.advance_past(2.6);
        // ... and the clock has ended (2.5 > until)
        assert!(!s.due(3.0));
        assert_eq!(s.next, 4);
    }
}
