//! The step as a pipeline of passes, built once from the scene's switches.
//!
//! A pass reads and writes the shared [`Context`]; the pipeline runs the
//! rate passes in order for every rate evaluation and times each one. An
//! effect that a scene leaves off is simply not in the list, and the fields
//! only it would use stay empty (zero-length vectors), so it costs neither
//! time nor memory. Each pass names the effects it computes, so `passes()`
//! tells a user exactly what runs, even where terms share a fused loop.

use crate::diagnostics::Counters;
use crate::eos::Tait;
use crate::error::SimError;
use crate::kernel::Kernel;
use crate::neighbours::NeighbourLists;
use crate::particles::{Particles, Vector};
use nalgebra::SMatrix;
use std::time::Instant;

pub type Matrix<const D: usize> = SMatrix<f64, D, D>;

/// Wall boundary condition for the viscous term.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WallSlip {
    NoSlip,
    FreeSlip,
}

/// Physical numbers the passes read (derived from the scene once).
#[derive(Clone, Debug)]
pub struct Params<const D: usize> {
    pub dx: f64,
    pub gravity: Vector<D>,
    /// Dynamic viscosity mu (Pa s); 0 when viscosity is off.
    pub viscosity: f64,
    /// The discrete form of the viscous force (read only when viscosity is on).
    pub viscosity_model: crate::viscosity::ViscosityModel,
    pub wall_slip: WallSlip,
    /// Monaghan artificial viscosity alpha and beta.
    pub av_alpha: f64,
    pub av_beta: f64,
    pub xsph: f64,
    /// IIF strengths (0 unless the IIF model is on).
    pub s_ff: f64,
    pub s_fw: f64,
    /// Physical surface tension sigma (N/m), for the capillary time step.
    pub surface_tension: f64,
    pub cfl: f64,
    /// Remove the hydrostatic part of p_i - p_j from the Riemann diffusion
    /// (see `riemann::star_state_balanced`).
    pub hydrostatic_balance: bool,
    /// Monaghan 2000 artificial-pressure coefficient for negative
    /// pressures (0 = off).
    pub tensile_correction: f64,
}

/// Per-particle rates of change written by the rate passes.
#[derive(Clone, Debug, Default)]
pub struct Rates<const D: usize> {
    pub drho: Vec<f64>,
    pub acc: Vec<Vector<D>>,
    /// d e/dt; empty unless the energy equation is on.
    pub de: Vec<f64>,
    /// XSPH position-rate correction; empty unless XSPH is on.
    pub xsph: Vec<Vector<D>>,
    /// The position-dependent conservative force on each fluid particle,
    /// F_i = f_i^IIF + m_i g, which the energy-consistent XSPH pass smooths
    /// (see `xsph::XsphForcePass`); empty unless XSPH and IIF are both on
    /// with `xsph_energy_consistent`.
    pub conservative: Vec<Vector<D>>,
}

/// Pair statistics gathered for free by the fluid-rates loop (it already
/// has every pair distance), read by the stability guards.
#[derive(Clone, Copy, Debug)]
pub struct PairStats {
    /// Smallest fluid-fluid pair distance squared, and the pair.
    pub min_r2: f64,
    pub pair: (u32, u32),
    /// Largest wall kernel sum sum_w W_iw (times V_w gives the wall fraction)
    /// and its fluid particle.
    pub max_wall_sum: f64,
    pub wall_particle: u32,
    pub coincident: u64,
}

impl Default for PairStats {
    fn default() -> Self {
        Self {
            min_r2: f64::INFINITY,
            pair: (u32::MAX, u32::MAX),
            max_wall_sum: 0.0,
            wall_particle: u32::MAX,
            coincident: 0,
        }
    }
}

impl PairStats {
    /// Order-independent combination (ties go to the lower index), so the
    /// result does not depend on how rayon splits the work.
    pub fn combine(a: Self, b: Self) -> Self {
        let (min_r2, pair) = if b.min_r2 < a.min_r2 || (b.min_r2 == a.min_r2 && b.pair < a.pair) {
            (b.min_r2, b.pair)
        } else {
            (a.min_r2, a.pair)
        };
        let (max_wall_sum, wall_particle) = if b.max_wall_sum > a.max_wall_sum
            || (b.max_wall_sum == a.max_wall_sum && b.wall_particle < a.wall_particle)
        {
            (b.max_wall_sum, b.wall_particle)
        } else {
            (a.max_wall_sum, a.wall_particle)
        };
        Self { min_r2, pair, max_wall_sum, wall_particle, coincident: a.coincident + b.coincident }
    }
}

/// Everything the passes share.
pub struct Context<const D: usize> {
    pub particles: Particles<D>,
    pub neighbours: NeighbourLists<D>,
    pub kernel: Kernel,
    pub eos: Tait,
    pub params: Params<D>,
    pub rates: Rates<D>,
    /// Kernel-gradient correction matrices L_i (fluid only); empty if off.
    pub correction: Vec<Matrix<D>>,
    /// CSF normals and curvatures (fluid only); empty unless CSF is on.
    pub surface: crate::surface_tension::SurfaceFields<D>,
    /// Virial pressure of a pairwise surface-tension model (fluid only);
    /// empty unless one is on.
    pub virial_pressure: Vec<f64>,
    /// Wall velocity seen by the no-slip viscous term, 2 v_w - v^_w;
    /// empty unless viscosity is on with no-slip walls.
    pub wall_velocity: Vec<Vector<D>>,
    /// How far the wall pressure floor lifted each wall particle's
    /// extrapolated pressure (Pa, >= 0), which the fluid-wall pairs take
    /// back out (see `FluidRatesPass::particle`); empty unless the
    /// hydrostatic balance is on with walls and without a pairwise surface
    /// tension.
    pub wall_floor_lift: Vec<f64>,
    pub counters: Counters,
    /// From the last fluid-rates evaluation.
    pub pair_stats: PairStats,
    /// The time step of the last completed step (post-step passes).
    pub last_dt: f64,
    pub step: u64,
    pub time: f64,
}

impl<const D: usize> Context<D> {
    /// Volume of wall particle w at rest (m_w / rho0), used by the
    /// correction and Shepard sums (docs/theory.md §6.1, 6.2).
    #[inline]
    pub fn wall_volume(&self, w: usize) -> f64 {
        self.particles.masses[w] / self.eos.rest_density
    }
}

/// One stage of a rate evaluation (or of the post-step work).
pub trait Pass<const D: usize>: Send + Sync {
    /// Short, stable name (a key of `timings()`).
    fn name(&self) -> &'static str;
    /// The physical effects this pass computes, in words.
    fn effects(&self) -> Vec<&'static str>;
    fn run(&mut self, ctx: &mut Context<D>) -> Result<(), SimError>;
    /// Post-step passes can decide per step whether they are due.
    fn due(&self, _step: u64) -> bool {
        true
    }
}

/// Wall-clock seconds and call count of one pass.
#[derive(Clone, Debug, Default)]
pub struct Timing {
    pub seconds: f64,
    pub calls: u64,
}

/// The ordered passes of a scene.
pub struct Pipeline<const D: usize> {
    pub rate_passes: Vec<Box<dyn Pass<D>>>,
    pub post_step: Vec<Box<dyn Pass<D>>>,
    /// Timings of the rate and post-step passes, then of named
    /// integrator stages, in a stable order.
    timings: Vec<(&'static str, Timing)>,
}

impl<const D: usize> Pipeline<D> {
    pub fn new(rate_passes: Vec<Box<dyn Pass<D>>>, post_step: Vec<Box<dyn Pass<D>>>) -> Self {
        let mut timings: Vec<(&'static str, Timing)> = Vec::new();
        for p in rate_passes.iter().chain(post_step.iter()) {
            if !timings.iter().any(|(n, _)| *n == p.name()) {
                timings.push((p.name(), Timing::default()));
            }
        }
        Self { rate_passes, post_step, timings }
    }

    pub fn record(&mut self, name: &'static str, seconds: f64) {
        match self.timings.iter_mut().find(|(n, _)| *n == name) {
            Some((_, t)) => {
                t.seconds += seconds;
                t.calls += 1;
            }
            None => self.timings.push((name, Timing { seconds, calls: 1 })),
        }
    }

    pub fn timings(&self) -> &[(&'static str, Timing)] {
        &self.timings
    }

    pub fn reset_timings(&mut self) {
        for (_, t) in &mut self.timings {
            *t = Timing::default();
        }
    }

    /// Names and effects of every pass, in execution order.
    pub fn describe(&self) -> Vec<(&'static str, Vec<&'static str>)> {
        self.rate_passes.iter().chain(self.post_step.iter()).map(|p| (p.name(), p.effects())).collect()
    }

    fn run_list(
        list: &mut [Box<dyn Pass<D>>],
        timings: &mut Vec<(&'static str, Timing)>,
        ctx: &mut Context<D>,
        check_due: bool,
    ) -> Result<(), SimError> {
        for p in list.iter_mut() {
            if check_due && !p.due(ctx.step) {
                continue;
            }
            let t0 = Instant::now();
            let r = p.run(ctx);
            let dt = t0.elapsed().as_secs_f64();
            if let Some((_, t)) = timings.iter_mut().find(|(n, _)| *n == p.name()) {
                t.seconds += dt;
                t.calls += 1;
            }
            r?;
        }
        Ok(())
    }

    /// One rate evaluation: the rates are zeroed, then every pass adds to them.
    pub fn evaluate(&mut self, ctx: &mut Context<D>) -> Result<(), SimError> {
        Self::run_list(&mut self.rate_passes, &mut self.timings, ctx, false)
    }

    pub fn after_step(&mut self, ctx: &mut Context<D>) -> Result<(), SimError> {
        Self::run_list(&mut self.post_step, &mut self.timings, ctx, true)
    }
}
