//! The fused fluid pair loop: continuity, momentum (pressure flux,
//! artificial and physical viscosity) and, when asked, internal energy
//! (docs/theory.md §5.1-5.4, paper eq. 3).
//!
//! One gather loop per fluid particle walks its fluid and wall neighbours
//! in list order and writes only its own rates, so sums are identical on
//! any thread count. The flux (`F`) and the switches (`VISC`, `ENERGY`,
//! `KGC`) are compile-time parameters: an effect that is off is not in the
//! compiled loop at all.
//!
//! The pass refreshes each particle's packed inputs ([`Packed`], kept in
//! `Context::packed` and reused, never reallocated, from one evaluation to
//! the next, so a neighbour costs one or two cache lines instead of five
//! arrays), unless the gradient correction, which runs before it and reads
//! them too, already has, and then runs the pair loop of `pair_loop` once
//! per fluid particle.
//!
//! The same loop gathers the pair sums of XSPH and of the IIF surface
//! tension ([`PairSums`]) when they are on, which the XSPH and IIF passes
//! then scale and add to their rates (`xsph::XsphPass`, [`IifSumPass`]).
//! Performance: each of them walked the lists again and recomputed what
//! the loop has at hand (the distance, W, the star velocity); the sums run
//! over the same pairs in the same order with the same operations, so the
//! results are bitwise those of the separate loops.

mod iif_sums;
#[doc(hidden)]
pub mod lanes;
mod packed;
mod pair_loop;

pub use iif_sums::IifSumPass;
pub use lanes::LaneFlux;
pub use packed::{refresh as refresh_packed, Packed};

use crate::particles::Vector;
use crate::step::diagnostics::Counters;
use crate::step::pipeline::{Access, Context, Fields, PairStats, Pass};
use pair_loop::Consts;
use rayon::prelude::*;

/// The pair sums of one fluid particle that the fluid-rates loop gathers
/// for other passes.
#[derive(Clone, Copy, Debug)]
pub struct PairSums<const D: usize> {
    /// sum_j V_j W_ij (v*_ij - v_i) over the fluid neighbours (Riemann; the
    /// classic flux: (v_j - v_i)/2), the XSPH velocity before its factor
    /// 2 eps (zero unless XSPH is on).
    pub xsph: Vector<D>,
    /// sum_j f_ij, the IIF pair force on the particle (fluid and wall
    /// neighbours), and sum_j s_ij F r_ij, its virial (zero unless the IIF
    /// is on).
    pub force: Vector<D>,
    pub virial: f64,
}

impl<const D: usize> Default for PairSums<D> {
    fn default() -> Self {
        Self { xsph: Vector::<D>::zeros(), force: Vector::<D>::zeros(), virial: 0.0 }
    }
}

pub struct FluidRatesPass<const D: usize, F, const VISC: bool, const ENERGY: bool, const KGC: bool> {
    /// The flux of the fluid pairs.
    pub flux: F,
    /// The flux of the fluid-wall pairs (the same as `flux` unless the
    /// fluid pairs are reconstructed: the walls keep the limiter).
    pub wall_flux: F,
    /// Reconstruct the velocities of each fluid pair at its midpoint from
    /// `Context::velocity_gradient` (`riemann_reconstruction`).
    pub reconstruct: bool,
    /// The scene has walls (only for `effects`: without walls the wall
    /// rows are empty and cost nothing).
    pub walls: bool,
    /// Monaghan artificial pressure is on (only for `effects`).
    pub tensile: bool,
    /// The viscous term reads the no-slip wall velocity (only for `access`).
    pub wall_velocity: bool,
    /// Use the AVX build of the pair loop when the CPU has AVX (see
    /// `particle_avx`); false forces the generic x86-64 code (tests).
    pub simd: bool,
    /// Compute the fluid pairs four at a time (`lanes`); false: one at a
    /// time (the reference, tests).
    pub lanes: bool,
    /// Gather the XSPH pair sum (`PairSums::xsph`) for `xsph::XsphPass`.
    pub xsph: bool,
    /// Gather the IIF pair force and virial for [`IifSumPass`].
    pub iif: bool,
    /// Refresh the packed inputs (`Context::packed`) first; false when an
    /// earlier pass of the evaluation refreshed them for the same state
    /// (the gradient correction, which reads them too).
    pub packs: bool,
}

impl<const D: usize, F: LaneFlux<D>, const VISC: bool, const ENERGY: bool, const KGC: bool> Pass<D>
    for FluidRatesPass<D, F, VISC, ENERGY, KGC>
{
    fn name(&self) -> &'static str {
        "fluid_rates"
    }
    fn effects(&self) -> Vec<&'static str> {
        let mut e = vec!["continuity", "momentum", F::NAME];
        if VISC {
            e.push("viscosity");
        }
        if ENERGY {
            e.push("energy");
        }
        if KGC {
            e.push("gradient_correction");
        }
        if self.walls {
            e.push("walls");
        }
        if self.tensile {
            e.push("tensile_correction");
        }
        if self.reconstruct {
            e.push("riemann_reconstruction");
        }
        e
    }
    fn access(&self) -> Access {
        Access {
            reads: Fields::FLUID_STATE
                | Fields::NEIGHBOURS
                | Fields::WALL_STATE.when(self.walls)
                | Fields::CORRECTION.when(KGC)
                | Fields::VELOCITY_GRADIENT.when(self.reconstruct)
                | Fields::WALL_VELOCITY.when(VISC && self.wall_velocity)
                | Fields::PACKED.when(!self.packs),
            writes: Fields::PAIR_STATS
                | Fields::PACKED.when(self.packs)
                | Fields::PAIR_SUMS.when(self.xsph || self.iif),
            adds: Fields::DRHO | Fields::ACC | Fields::DE.when(ENERGY),
            overrides: Fields::NONE,
        }
    }
    fn run(&mut self, ctx: &mut Context<D>) -> Result<(), crate::error::SimError> {
        let nf = ctx.particles.n_fluid();
        let mut packed = std::mem::take(&mut ctx.packed);
        if self.packs {
            packed::refresh(&mut packed, ctx);
        }
        let k = Consts::new(ctx, self.xsph, self.iif);
        #[cfg(target_arch = "x86_64")]
        let avx = self.simd && std::arch::is_x86_feature_detected!("avx");
        #[cfg(not(target_arch = "x86_64"))]
        let avx = false;
        let mut rates = std::mem::take(&mut ctx.rates);
        let mut sums = std::mem::take(&mut ctx.pair_sums);
        let this = &*self;
        let c = &*ctx;
        let pk = &packed[..];
        let min_len = crate::MIN_PAR_LEN;
        let stats: PairStats = match (ENERGY, sums.is_empty()) {
            (true, true) => (&mut rates.drho[..nf], &mut rates.acc[..nf], &mut rates.de[..nf])
                .into_par_iter()
                .with_min_len(min_len)
                .enumerate()
                .map(|(i, (dr, a, de))| {
                    let o = this.particle_dispatch(avx, c, &k, pk, i);
                    *dr += o.drho;
                    *a += o.acc;
                    *de += o.de;
                    o.stats
                })
                .reduce(PairStats::default, PairStats::combine),
            (false, true) => (&mut rates.drho[..nf], &mut rates.acc[..nf])
                .into_par_iter()
                .with_min_len(min_len)
                .enumerate()
                .map(|(i, (dr, a))| {
                    let o = this.particle_dispatch(avx, c, &k, pk, i);
                    *dr += o.drho;
                    *a += o.acc;
                    o.stats
                })
                .reduce(PairStats::default, PairStats::combine),
            (true, false) => (&mut rates.drho[..nf], &mut rates.acc[..nf], &mut rates.de[..nf], &mut sums[..nf])
                .into_par_iter()
                .with_min_len(min_len)
                .enumerate()
                .map(|(i, (dr, a, de, s))| {
                    let o = this.particle_dispatch(avx, c, &k, pk, i);
                    *dr += o.drho;
                    *a += o.acc;
                    *de += o.de;
                    *s = o.sums;
                    o.stats
                })
                .reduce(PairStats::default, PairStats::combine),
            (false, false) => (&mut rates.drho[..nf], &mut rates.acc[..nf], &mut sums[..nf])
                .into_par_iter()
                .with_min_len(min_len)
                .enumerate()
                .map(|(i, (dr, a, s))| {
                    let o = this.particle_dispatch(avx, c, &k, pk, i);
                    *dr += o.drho;
                    *a += o.acc;
                    *s = o.sums;
                    o.stats
                })
                .reduce(PairStats::default, PairStats::combine),
        };
        ctx.rates = rates;
        ctx.pair_sums = sums;
        ctx.packed = packed;
        Counters::add(&ctx.counters.coincident_pairs, stats.coincident);
        ctx.pair_stats = stats;
        Ok(())
    }
}

#[cfg(test)]
mod tests;
