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
//! arrays) and then runs the pair loop of `pair_loop` once per fluid
//! particle.

mod packed;
mod pair_loop;

pub use packed::Packed;

use crate::physics::riemann::Flux;
use crate::step::diagnostics::Counters;
use crate::step::pipeline::{Access, Context, Fields, PairStats, Pass};
use pair_loop::Consts;
use rayon::prelude::*;

pub struct FluidRatesPass<const D: usize, F, const VISC: bool, const ENERGY: bool, const KGC: bool> {
    pub flux: F,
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
}

impl<const D: usize, F: Flux<D>, const VISC: bool, const ENERGY: bool, const KGC: bool> Pass<D>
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
        e
    }
    fn access(&self) -> Access {
        Access {
            reads: Fields::FLUID_STATE
                | Fields::NEIGHBOURS
                | Fields::WALL_STATE.when(self.walls)
                | Fields::CORRECTION.when(KGC)
                | Fields::WALL_VELOCITY.when(VISC && self.wall_velocity),
            writes: Fields::PAIR_STATS | Fields::PACKED,
            adds: Fields::DRHO | Fields::ACC | Fields::DE.when(ENERGY),
            overrides: Fields::NONE,
        }
    }
    fn run(&mut self, ctx: &mut Context<D>) -> Result<(), crate::error::SimError> {
        let nf = ctx.particles.n_fluid();
        let mut packed = std::mem::take(&mut ctx.packed);
        packed::refresh(&mut packed, ctx);
        let k = Consts::new(ctx);
        #[cfg(target_arch = "x86_64")]
        let avx = self.simd && std::arch::is_x86_feature_detected!("avx");
        #[cfg(not(target_arch = "x86_64"))]
        let avx = false;
        let mut rates = std::mem::take(&mut ctx.rates);
        let this = &*self;
        let c = &*ctx;
        let pk = &packed[..];
        let stats: PairStats = if ENERGY {
            (&mut rates.drho[..nf], &mut rates.acc[..nf], &mut rates.de[..nf])
                .into_par_iter()
                .with_min_len(crate::MIN_PAR_LEN)
                .enumerate()
                .map(|(i, (dr, a, de))| {
                    let o = this.particle_dispatch(avx, c, &k, pk, i);
                    *dr += o.drho;
                    *a += o.acc;
                    *de += o.de;
                    o.stats
                })
                .reduce(PairStats::default, PairStats::combine)
        } else {
            (&mut rates.drho[..nf], &mut rates.acc[..nf])
                .into_par_iter()
                .with_min_len(crate::MIN_PAR_LEN)
                .enumerate()
                .map(|(i, (dr, a))| {
                    let o = this.particle_dispatch(avx, c, &k, pk, i);
                    *dr += o.drho;
                    *a += o.acc;
                    o.stats
                })
                .reduce(PairStats::default, PairStats::combine)
        };
        ctx.rates = rates;
        ctx.packed = packed;
        Counters::add(&ctx.counters.coincident_pairs, stats.coincident);
        ctx.pair_stats = stats;
        Ok(())
    }
}

#[cfg(test)]
mod tests;
