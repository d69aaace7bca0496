//! The time integrators (docs/theory.md §9): one trait, with the explicit
//! midpoint, predict-evaluate-correct and kick-drift-kick schemes; the
//! step start that the midpoint update starts from and a failed step rolls
//! back to; and the kick, drift and density updates.
//!
//! An integrator only advances the state by one dt; the tail every step
//! shares (post-step passes, guards, the next dt, roll-back and retries) is
//! written once, in `super::stepping`.

use crate::error::SimError;
use crate::particles::Vector;
use crate::step::pipeline::Context;
use crate::step::simulation::Simulation;
use rayon::prelude::*;

/// One scheme of time integration.
pub trait Integrator<const D: usize>: Sync {
    /// Advance the state from t_n by `dt`: the rate evaluations and
    /// updates, each checked for finite values. The step start is saved.
    fn advance(&self, sim: &mut Simulation<D>, dt: f64) -> Result<(), SimError>;
    /// The rates of the step's last evaluation belong to the state at its
    /// end, so the next step starts from them instead of evaluating again.
    fn reuses_rates(&self) -> bool;
}

/// Explicit midpoint: S^{n+1/2} = S^n + dt/2 R(S^n), S^{n+1} = S^n + dt
/// R(S^{n+1/2}); two evaluations per step.
pub struct Midpoint;

/// Predict-evaluate-correct: the midpoint update whose first evaluation is
/// the previous step's midpoint evaluation, one evaluation per step.
pub struct PredictEvaluateCorrect;

/// Kick-drift-kick: v^{n+1/2} = v^n + dt/2 a^n; x^{n+1} = x^n + dt v^{n+1/2}
/// and rho^{n+1} = rho^n + dt D rho^n (density moves with the positions:
/// kicking it with the velocity, in two halves, was measured unstable at
/// cfl 0.25 in the dam break); one evaluation at (x, v, rho)^{n+1/2..1};
/// v^{n+1} = v^{n+1/2} + dt/2 a^{n+1}. The rates of the evaluation are
/// reused by the next step.
pub struct KickDriftKick;

/// The midpoint update, with the rates at t_n evaluated unless `reuse` and
/// they are still valid.
fn midpoint<const D: usize>(sim: &mut Simulation<D>, dt: f64, reuse: bool) -> Result<(), SimError> {
    if !(reuse && sim.rates_valid) {
        sim.evaluate("rates at t_n")?;
    }
    sim.rates_valid = false;
    sim.integrate(|s| s.start.advance(&mut s.ctx, 0.5 * dt));
    sim.evaluate("rates at t_n+1/2")?;
    sim.integrate(|s| s.start.advance(&mut s.ctx, dt));
    sim.check_state("midpoint update")
}

impl<const D: usize> Integrator<D> for Midpoint {
    fn advance(&self, sim: &mut Simulation<D>, dt: f64) -> Result<(), SimError> {
        midpoint(sim, dt, false)
    }
    fn reuses_rates(&self) -> bool {
        false
    }
}

impl<const D: usize> Integrator<D> for PredictEvaluateCorrect {
    fn advance(&self, sim: &mut Simulation<D>, dt: f64) -> Result<(), SimError> {
        midpoint(sim, dt, true)
    }
    fn reuses_rates(&self) -> bool {
        true
    }
}

impl<const D: usize> Integrator<D> for KickDriftKick {
    fn advance(&self, sim: &mut Simulation<D>, dt: f64) -> Result<(), SimError> {
        if !sim.rates_valid {
            sim.evaluate("rates at t_n")?;
            sim.rates_valid = true;
        }
        sim.integrate(|s| {
            kick(&mut s.ctx, 0.5 * dt);
            drift(&mut s.ctx, dt);
            advance_density(&mut s.ctx, dt);
        });
        sim.rates_valid = false;
        sim.evaluate("rates at t_n+1")?;
        sim.integrate(|s| kick(&mut s.ctx, 0.5 * dt));
        sim.check_state("kick-drift-kick update")
    }
    fn reuses_rates(&self) -> bool {
        true
    }
}

/// The state at the start of a step: the base of the midpoint update and
/// the roll-back point when a step fails.
///
/// Memory: only what a step changes and cannot recompute exactly is kept:
/// the fluid positions and velocities, every density, the energies, and
/// the wall pressures (extrapolated, not a function of the density). A
/// fluid particle's pressure is always `eos.pressure` of its density
/// (every update that changes a density sets it so), so the roll-back
/// recomputes it, bitwise as it was.
#[derive(Clone, Debug, Default)]
pub struct StepStart<const D: usize> {
    pub positions: Vec<Vector<D>>,
    pub velocities: Vec<Vector<D>>,
    pub densities: Vec<f64>,
    /// Wall particles only.
    pub wall_pressures: Vec<f64>,
    pub energies: Vec<f64>,
}

impl<const D: usize> StepStart<D> {
    pub fn new(ctx: &Context<D>) -> Self {
        let p = &ctx.particles;
        let nf = p.n_fluid();
        Self {
            positions: p.positions()[..nf].to_vec(),
            velocities: p.velocities()[..nf].to_vec(),
            densities: p.densities().to_vec(),
            wall_pressures: p.pressures()[nf..].to_vec(),
            energies: p.energies().to_vec(),
        }
    }

    pub fn save(&mut self, ctx: &Context<D>) {
        let p = &ctx.particles;
        let nf = p.n_fluid();
        par_copy(&mut self.positions, &p.positions()[..nf]);
        par_copy(&mut self.velocities, &p.velocities()[..nf]);
        par_copy(&mut self.densities, p.densities());
        par_copy(&mut self.wall_pressures, &p.pressures()[nf..]);
        par_copy(&mut self.energies, p.energies());
    }

    /// Put the saved state back, in place (numpy views stay valid).
    pub fn restore(&self, ctx: &mut Context<D>) {
        let nf = ctx.particles.n_fluid();
        let eos = ctx.eos;
        let p = ctx.particles.arrays_mut();
        par_copy(&mut p.positions[..nf], &self.positions);
        par_copy(&mut p.velocities[..nf], &self.velocities);
        par_copy(p.densities, &self.densities);
        p.pressures[..nf]
            .par_iter_mut()
            .with_min_len(crate::MIN_PAR_LEN_CHEAP)
            .zip(&self.densities[..nf])
            .for_each(|(pr, &rho)| *pr = eos.pressure(rho));
        par_copy(&mut p.pressures[nf..], &self.wall_pressures);
        par_copy(p.energies, &self.energies);
    }

    /// S = S^n + tau R(current), then p = p(rho). The position rate uses
    /// the current velocity (v^n in the predictor, v^{n+1/2} in the
    /// corrector) plus the XSPH correction.
    pub fn advance(&self, ctx: &mut Context<D>, tau: f64) {
        let nf = ctx.particles.n_fluid();
        let eos = ctx.eos;
        let dom = ctx.neighbours.domain;
        let periodic = dom.any_periodic();
        let rates = &ctx.rates;
        let p = ctx.particles.arrays_mut();
        (&mut p.positions[..nf], &mut p.velocities[..nf])
            .into_par_iter()
            .with_min_len(crate::MIN_PAR_LEN_CHEAP)
            .enumerate()
            .for_each(|(i, (x, v))| {
                *x = self.positions[i] + position_rate(v, &rates.xsph, i) * tau;
                if periodic {
                    dom.wrap(x);
                }
                *v = self.velocities[i] + rates.acc[i] * tau;
            });
        (&mut p.densities[..nf], &mut p.pressures[..nf])
            .into_par_iter()
            .with_min_len(crate::MIN_PAR_LEN_CHEAP)
            .enumerate()
            .for_each(|(i, (rho, pr))| {
                *rho = self.densities[i] + rates.drho[i] * tau;
                *pr = eos.pressure(*rho);
            });
        if !p.energies.is_empty() {
            p.energies[..nf]
                .par_iter_mut()
                .with_min_len(crate::MIN_PAR_LEN_CHEAP)
                .enumerate()
                .for_each(|(i, e)| *e = self.energies[i] + rates.de[i] * tau);
        }
    }
}

/// `dst.copy_from_slice(src)`, split over the threads for large arrays.
/// Performance: the state save at every step was a serial memcpy of the
/// whole state, which limits the 2-thread speed-up (Amdahl).
fn par_copy<T: Copy + Send + Sync>(dst: &mut [T], src: &[T]) {
    const CHUNK: usize = 1 << 14;
    if src.len() <= CHUNK {
        dst.copy_from_slice(src);
    } else {
        dst.par_chunks_mut(CHUNK).zip(src.par_chunks(CHUNK)).for_each(|(d, s)| d.copy_from_slice(s));
    }
}

/// Kick: v += tau a.
pub fn kick<const D: usize>(ctx: &mut Context<D>, tau: f64) {
    let nf = ctx.particles.n_fluid();
    let rates = &ctx.rates;
    let p = ctx.particles.arrays_mut();
    p.velocities[..nf]
        .par_iter_mut()
        .with_min_len(crate::MIN_PAR_LEN_CHEAP)
        .zip(&rates.acc[..nf])
        .for_each(|(v, a)| *v += a * tau);
}

/// rho += tau d rho/dt (and e += tau de/dt), then p = p(rho).
pub fn advance_density<const D: usize>(ctx: &mut Context<D>, tau: f64) {
    let nf = ctx.particles.n_fluid();
    let eos = ctx.eos;
    let rates = &ctx.rates;
    let p = ctx.particles.arrays_mut();
    (&mut p.densities[..nf], &mut p.pressures[..nf])
        .into_par_iter()
        .with_min_len(crate::MIN_PAR_LEN_CHEAP)
        .zip(&rates.drho[..nf])
        .for_each(|((rho, pr), dr)| {
            *rho += dr * tau;
            *pr = eos.pressure(*rho);
        });
    if !p.energies.is_empty() {
        p.energies[..nf]
            .par_iter_mut()
            .with_min_len(crate::MIN_PAR_LEN_CHEAP)
            .zip(&rates.de[..nf])
            .for_each(|(e, de)| *e += de * tau);
    }
}

/// dx/dt of fluid particle i: its velocity plus the XSPH correction, which
/// is an empty array when XSPH is off.
#[inline]
fn position_rate<const D: usize>(v: &Vector<D>, xsph: &[Vector<D>], i: usize) -> Vector<D> {
    if xsph.is_empty() {
        *v
    } else {
        v + xsph[i]
    }
}

/// Drift: x += dt (v + XSPH correction), wrapped into a periodic box.
pub fn drift<const D: usize>(ctx: &mut Context<D>, dt: f64) {
    let nf = ctx.particles.n_fluid();
    let dom = ctx.neighbours.domain;
    let periodic = dom.any_periodic();
    let rates = &ctx.rates;
    let p = ctx.particles.arrays_mut();
    (&mut p.positions[..nf], &p.velocities[..nf])
        .into_par_iter()
        .with_min_len(crate::MIN_PAR_LEN_CHEAP)
        .enumerate()
        .for_each(|(i, (x, v))| {
            *x += position_rate(v, &rates.xsph, i) * dt;
            if periodic {
                dom.wrap(x);
            }
        });
}
