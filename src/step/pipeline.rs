//! The step as a pipeline of passes, built once from the scene's switches
//! (by `super::scheme`).
//!
//! A pass reads and writes the shared [`Context`] and declares which of its
//! fields it reads and what it does to the others ([`Access`]); the
//! pipeline zeroes the rates and runs the rate passes in order for every
//! rate evaluation, each adding its terms, and times each one. An
//! effect that a scene leaves off is simply not in the list, and the fields
//! only it would use stay empty (zero-length vectors), so it costs neither
//! time nor memory. Each pass names the effects it computes, so `passes()`
//! tells a user exactly what runs, even where terms share a fused loop.

use crate::error::SimError;
use crate::numerics::kernel::Kernel;
use crate::numerics::neighbours::NeighbourLists;
use crate::particles::{Particles, Vector};
use crate::physics::eos::Tait;
use crate::step::diagnostics::Counters;
use nalgebra::SMatrix;
use rayon::prelude::*;
use std::time::Instant;

pub type Matrix<const D: usize> = SMatrix<f64, D, D>;

/// Wall boundary condition for the viscous term.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WallSlip {
    NoSlip,
    FreeSlip,
}

/// The velocity a fixed wall presents to the Riemann flux of a fluid-wall
/// pair (docs/theory.md §8).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WallMirror {
    /// The whole velocity reversed, v_R = -v_i.
    Full,
    /// Only its component along the wall normal reversed.
    Normal,
}

/// Physical numbers the passes read (derived from the scene once).
#[derive(Clone, Debug)]
pub struct Params<const D: usize> {
    pub dx: f64,
    pub gravity: Vector<D>,
    /// Dynamic viscosity mu (Pa s); 0 when viscosity is off.
    pub viscosity: f64,
    /// The discrete form of the viscous force (read only when viscosity is on).
    pub viscosity_model: crate::physics::viscosity::ViscosityModel,
    pub wall_slip: WallSlip,
    pub wall_mirror: WallMirror,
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

/// Per-particle rates of change. All but `conservative` are zeroed at the
/// start of every evaluation and summed by the rate passes.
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

impl<const D: usize> Rates<D> {
    /// Zero the rates the passes add to (the start of every evaluation).
    pub fn zero(&mut self) {
        let z = Vector::<D>::zeros();
        self.drho.par_iter_mut().with_min_len(crate::MIN_PAR_LEN_CHEAP).for_each(|r| *r = 0.0);
        self.acc.par_iter_mut().with_min_len(crate::MIN_PAR_LEN_CHEAP).for_each(|a| *a = z);
        self.de.par_iter_mut().with_min_len(crate::MIN_PAR_LEN_CHEAP).for_each(|r| *r = 0.0);
        self.xsph.par_iter_mut().with_min_len(crate::MIN_PAR_LEN_CHEAP).for_each(|a| *a = z);
    }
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
    /// Velocity gradients (fluid only); empty unless `riemann_reconstruction`.
    pub velocity_gradient: Vec<Matrix<D>>,
    /// CSF normals and curvatures (fluid only); empty unless CSF is on.
    pub surface: crate::physics::surface_tension::SurfaceFields<D>,
    /// Virial pressure of a pairwise surface-tension model (fluid only);
    /// empty unless one is on.
    /// Lent to numpy as a view, so its length is fixed.
    pub virial_pressure: Box<[f64]>,
    /// Wall velocity seen by the no-slip viscous term, 2 v_w - v^_w;
    /// empty unless viscosity is on with no-slip walls.
    pub wall_velocity: Vec<Vector<D>>,
    /// How far the wall pressure floor lifted each wall particle's
    /// extrapolated pressure (Pa, >= 0), which the fluid-wall pairs take
    /// back out (see `FluidRatesPass::particle`); empty unless the
    /// hydrostatic balance is on with walls and without a pairwise surface
    /// tension.
    pub wall_floor_lift: Vec<f64>,
    /// Each particle's pair-loop inputs packed together, refreshed at every
    /// evaluation (fluid and active walls) by the first pass that reads
    /// them (the gradient correction when it is on, else the fluid-rates
    /// pass) and read by the later passes of the same evaluation that need
    /// the same inputs (fluid rates, XSPH): one buffer instead of one per
    /// pass. Nothing reads it
    /// before it is refreshed, so between evaluations a post-step pass may
    /// use it as scratch (shifting).
    pub packed: Vec<crate::physics::fluid_rates::Packed<D>>,
    /// Pair sums the fluid-rates loop gathers for the XSPH and IIF passes
    /// (fluid only); empty unless one of them is on. Scratch: rewritten at
    /// every evaluation.
    pub pair_sums: Vec<crate::physics::fluid_rates::PairSums<D>>,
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
        self.particles.masses()[w] / self.eos.rest_density
    }
}

/// A set of the fields of the [`Context`] that passes read and write, so
/// that the scheme can check the order of a pass list
/// (`scheme::check_order`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Fields(u32);

impl Fields {
    pub const NONE: Self = Self(0);
    /// The integrated state of the fluid particles (positions, velocities,
    /// densities, pressures, energies); the integrator writes it, so every
    /// rate pass finds it ready.
    pub const FLUID_STATE: Self = Self(1 << 0);
    /// The neighbour lists.
    pub const NEIGHBOURS: Self = Self(1 << 1);
    /// The extrapolated densities and pressures of the wall particles.
    pub const WALL_STATE: Self = Self(1 << 2);
    /// The wall velocity of the no-slip viscous term.
    pub const WALL_VELOCITY: Self = Self(1 << 3);
    /// The kernel-gradient correction matrices.
    pub const CORRECTION: Self = Self(1 << 4);
    /// The CSF normals, unit normals and their weights.
    pub const SURFACE_NORMAL: Self = Self(1 << 5);
    /// The CSF curvature.
    pub const CURVATURE: Self = Self(1 << 6);
    /// The virial pressure of a pairwise surface-tension model.
    pub const VIRIAL_PRESSURE: Self = Self(1 << 7);
    /// The pair statistics of the fluid pair loop.
    pub const PAIR_STATS: Self = Self(1 << 8);
    /// The rates: d rho/dt, acceleration, d e/dt, XSPH velocity.
    pub const DRHO: Self = Self(1 << 9);
    pub const ACC: Self = Self(1 << 10);
    pub const DE: Self = Self(1 << 11);
    pub const XSPH: Self = Self(1 << 12);
    /// The conservative force the energy-consistent XSPH smooths.
    pub const CONSERVATIVE: Self = Self(1 << 13);
    /// The packed pair inputs of the fluid pair loop (`Context::packed`).
    pub const PACKED: Self = Self(1 << 14);
    /// The XSPH and IIF pair sums the fluid-rates loop gathers.
    pub const PAIR_SUMS: Self = Self(1 << 15);
    /// The velocity gradients of the fluid particles.
    pub const VELOCITY_GRADIENT: Self = Self(1 << 16);
    /// The rates [`Pipeline::evaluate`] zeroes before the passes add to them.
    pub const RATES: Self = Self(Self::DRHO.0 | Self::ACC.0 | Self::DE.0 | Self::XSPH.0);

    const NAMES: [&'static str; 17] = [
        "fluid state",
        "neighbour lists",
        "wall state",
        "wall velocity",
        "gradient correction",
        "surface normals",
        "curvature",
        "virial pressure",
        "pair statistics",
        "density rate",
        "acceleration",
        "energy rate",
        "XSPH velocity",
        "conservative force",
        "packed pair inputs",
        "pair sums",
        "velocity gradients",
    ];

    pub const fn or(self, other: Self) -> Self {
        Self(self.0 | other.0)
    }
    /// `self` if `on`, else nothing (for fields a pass uses only with a switch).
    pub const fn when(self, on: bool) -> Self {
        if on {
            self
        } else {
            Self::NONE
        }
    }
    pub const fn and(self, other: Self) -> Self {
        Self(self.0 & other.0)
    }
    pub const fn without(self, other: Self) -> Self {
        Self(self.0 & !other.0)
    }
    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }
    /// The names of the fields in the set, for error messages.
    pub fn names(self) -> Vec<&'static str> {
        (0..Self::NAMES.len()).filter(|b| self.0 & (1 << b) != 0).map(|b| Self::NAMES[b]).collect()
    }
}

impl std::ops::BitOr for Fields {
    type Output = Self;
    fn bitor(self, other: Self) -> Self {
        self.or(other)
    }
}

/// What a pass does to the fields of the context.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Access {
    /// Fields it reads: a pass that computes one of them must come before.
    pub reads: Fields,
    /// Fields it sets in full, whatever they held.
    pub writes: Fields,
    /// Rates it adds its term to.
    pub adds: Fields,
    /// Rates it overrides for some particles after every term is in (the
    /// far field's frozen particles): no term may be added after it.
    pub overrides: Fields,
}

/// One stage of a rate evaluation (or of the post-step work).
pub trait Pass<const D: usize>: Send + Sync {
    /// Short, stable name (a key of `timings()`).
    fn name(&self) -> &'static str;
    /// The physical effects this pass computes, in words.
    fn effects(&self) -> Vec<&'static str>;
    /// The fields it reads and what it does to the others (checked by the
    /// scheme; it must match what `run` does).
    fn access(&self) -> Access;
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

    /// One rate evaluation: the rates are zeroed, then every pass adds to
    /// them (the scheme checks that no pass overwrites what another added).
    pub fn evaluate(&mut self, ctx: &mut Context<D>) -> Result<(), SimError> {
        ctx.rates.zero();
        Self::run_list(&mut self.rate_passes, &mut self.timings, ctx, false)
    }

    pub fn after_step(&mut self, ctx: &mut Context<D>) -> Result<(), SimError> {
        Self::run_list(&mut self.post_step, &mut self.timings, ctx, true)
    }
}
