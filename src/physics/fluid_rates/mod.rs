//! The fused fluid pair loop: continuity, momentum (pressure flux,
//! artificial and physical viscosity) and, when asked, internal energy
//! (docs/theory.md §5.1-5.4, paper eq. 3).
//!
//! One gather loop per fluid particle walks its fluid and wall neighbours
//! in list order and writes only its own rates, so sums are identical on
//! any thread count. The flux (`F`) and the switches (`VISC`, `ENERGY`,
//! `KGC`) are compile-time parameters: an effect that is off is not in the
//! compiled loop at all.

use crate::particles::Vector;
use crate::physics::riemann::{Flux, SideState};
use crate::physics::viscosity::{monaghan_cleary_factor, monaghan_pi, morris_factor, ViscosityModel};
use crate::step::diagnostics::Counters;
use crate::step::pipeline::{Access, Context, Fields, Matrix, PairStats, Pass, WallSlip};
use rayon::prelude::*;

pub struct FluidRatesPass<const D: usize, F, const VISC: bool, const ENERGY: bool, const KGC: bool> {
    pub flux: F,
    /// Scratch: each particle's pair-loop inputs packed together, refreshed
    /// at the start of every evaluation (and reused, never reallocated, from
    /// one evaluation to the next), so a neighbour costs one or two cache
    /// lines instead of five arrays.
    pub packed: Vec<Packed<D>>,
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

/// Pair-loop inputs of one particle. Besides the state it carries the
/// per-particle factors of the pair terms (sound speed, p/rho^2, the
/// artificial-pressure coefficient), computed once per particle per
/// evaluation instead of once per pair: the classic pressure term and the
/// artificial pressure used to cost four divisions per pair.
#[derive(Clone, Copy, Debug)]
#[repr(C)]
pub struct Packed<const D: usize> {
    pub x: Vector<D>,
    pub v: Vector<D>,
    pub rho: f64,
    pub p: f64,
    pub c: f64,
    pub m: f64,
    /// p / rho^2.
    pub p_rho2: f64,
    /// Monaghan 2000 artificial-pressure coefficient R (0 when off):
    /// -eps p/rho^2 for p < 0, 0.01 p/rho^2 otherwise.
    pub tens: f64,
}

impl<const D: usize> Packed<D> {
    fn zero() -> Self {
        let z = Vector::<D>::zeros();
        Self { x: z, v: z, rho: 0.0, p: 0.0, c: 0.0, m: 0.0, p_rho2: 0.0, tens: 0.0 }
    }

    #[inline(always)]
    fn side(&self) -> SideState<D> {
        SideState { v: self.v, rho: self.rho, p: self.p, c: self.c, p_rho2: self.p_rho2 }
    }
}

struct Out<const D: usize> {
    drho: f64,
    acc: Vector<D>,
    de: f64,
    stats: PairStats,
}

/// Numbers every particle of one evaluation shares, derived once per
/// evaluation (they used to be recomputed per particle, including a kernel
/// evaluation W(dx) for the artificial pressure).
#[derive(Clone, Copy)]
struct Consts {
    h: f64,
    min_r2: f64,
    max_r2: f64,
    av: bool,
    mu2: f64,
    /// Monaghan-Cleary viscous form instead of Morris (chooses the
    /// compiled loop, see `particle_dispatch`).
    mc: bool,
    tensile: bool,
    inv_w_dx: f64,
}

impl<const D: usize, F, const VISC: bool, const ENERGY: bool, const KGC: bool> FluidRatesPass<D, F, VISC, ENERGY, KGC> {
    /// The pair loop compiled with AVX enabled, chosen at run time, so the
    /// wheel still runs on generic x86-64. Performance: the loop keeps more
    /// values live than SSE2's 16 registers hold; the VEX three-operand
    /// encoding removes most of the register copies around the spills.
    /// AVX only, no FMA: every operation rounds as in the generic build, so
    /// results are bitwise identical on any machine (tested).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    fn particle_avx<const MC: bool>(&self, ctx: &Context<D>, k: &Consts, pk: &[Packed<D>], i: usize) -> Out<D>
    where
        F: Flux<D>,
    {
        self.particle::<MC>(ctx, k, pk, i)
    }

    /// The viscous form is a const parameter of the loop, chosen here once
    /// per particle: as a run-time test inside the pair loop it cost 7 % of
    /// the viscous Riemann dam break's step time (measured), the loop
    /// being short of registers. Only the viscous variants get a second copy.
    #[inline(always)]
    fn particle_dispatch(&self, avx: bool, ctx: &Context<D>, k: &Consts, pk: &[Packed<D>], i: usize) -> Out<D>
    where
        F: Flux<D>,
    {
        if VISC && k.mc {
            self.particle_isa::<true>(avx, ctx, k, pk, i)
        } else {
            self.particle_isa::<false>(avx, ctx, k, pk, i)
        }
    }

    #[inline(always)]
    fn particle_isa<const MC: bool>(
        &self,
        avx: bool,
        ctx: &Context<D>,
        k: &Consts,
        pk: &[Packed<D>],
        i: usize,
    ) -> Out<D>
    where
        F: Flux<D>,
    {
        #[cfg(target_arch = "x86_64")]
        if avx {
            // SAFETY: `avx` is true only when the CPU reports AVX (see `run`)
            return unsafe { self.particle_avx::<MC>(ctx, k, pk, i) };
        }
        let _ = avx;
        self.particle::<MC>(ctx, k, pk, i)
    }

    /// `MC`: the Monaghan-Cleary viscous form instead of Morris (only read
    /// when `VISC`).
    #[inline(always)]
    fn particle<const MC: bool>(&self, ctx: &Context<D>, k: &Consts, pk: &[Packed<D>], i: usize) -> Out<D>
    where
        F: Flux<D>,
    {
        let nl = &ctx.neighbours;
        let kernel = &ctx.kernel;
        let prm = &ctx.params;
        let (h, min_r2, max_r2, av, mu2, tensile, inv_w_dx) =
            (k.h, k.min_r2, k.max_r2, k.av, k.mu2, k.tensile, k.inv_w_dx);

        let qi = &pk[i];
        let xi = qi.x;
        let si = qi.side();
        let li: Matrix<D> = if KGC { ctx.correction[i] } else { Matrix::<D>::identity() };
        let mut out = Out { drho: 0.0, acc: Vector::<D>::zeros(), de: 0.0, stats: PairStats::default() };
        let mut wall_sum = 0.0;
        // Performance: one test per pair instead of one per axis (most
        // scenes have no periodic axis).
        let periodic = nl.domain.any_periodic();
        let disp = |xj: &Vector<D>| if periodic { nl.domain.displacement(&xi, xj) } else { xi - xj };
        // the closest pair, kept in locals (fewer live struct fields in the loop)
        let (mut best_r2, mut best_j) = (f64::INFINITY, u32::MAX);

        // fluid neighbours
        for &j in nl.fluid_fluid.row(i) {
            let jj = j;
            let j = j as usize;
            let q = &pk[j];
            let x_ij = disp(&q.x);
            let r2 = x_ij.norm_squared();
            if r2 < best_r2 {
                best_r2 = r2;
                best_j = jj;
            }
            if r2 >= max_r2 {
                continue;
            }
            if r2 < min_r2 {
                out.stats.coincident += 1;
                continue;
            }
            let r = r2.sqrt();
            let e_ij = x_ij / r;
            // W and its gradient once per pair, sharing the polynomial
            let (w, dw_r) = kernel.w_dw_over_r(r);
            let grad = x_ij * dw_r;
            let rho_j = q.rho;
            let sj = q.side();
            let (g_tilde, g_bar) = if KGC { (li * grad, (li + ctx.correction[j]) * grad * 0.5) } else { (grad, grad) };
            let dp_static = if prm.hydrostatic_balance { 0.5 * (si.rho + rho_j) * prm.gravity.dot(&x_ij) } else { 0.0 };
            let fl = self.flux.pair(&si, &sj, &e_ij, dp_static);
            let m_j = q.m;
            let v_ij = si.v - sj.v;
            let pi = if av {
                monaghan_pi(prm.av_alpha, prm.av_beta, &v_ij, &x_ij, r2, h, 0.5 * (si.c + sj.c), 0.5 * (si.rho + rho_j))
            } else {
                0.0
            };
            // Monaghan 2000 artificial pressure against clumping (off: 0)
            let tc = if tensile {
                let f = w * inv_w_dx;
                let f2 = f * f;
                (qi.tens + q.tens) * f2 * f2
            } else {
                0.0
            };
            out.drho += m_j * fl.cont.dot(&g_tilde);
            out.acc -= g_bar * (m_j * (fl.press + pi + tc));
            if ENERGY {
                // the artificial pressure is a pair force like the pressure:
                // its work is exchanged with e too (left out, it was the
                // energy a drop impact gained: +1% of the impact kinetic
                // energy by t* = 1, +9% with the gradient correction)
                out.de += m_j * (fl.press + pi + tc) * fl.work.dot(&g_bar);
            }
            if VISC {
                if MC {
                    // force along x_ij: also damps irrotational strain
                    let c = monaghan_cleary_factor(mu2, &v_ij, &x_ij, si.rho, rho_j, r2, h);
                    out.acc += grad * (m_j * c);
                    if ENERGY {
                        out.de -= 0.5 * m_j * c * v_ij.dot(&grad);
                    }
                } else {
                    let k = morris_factor(mu2, &x_ij, &grad, si.rho, rho_j, r2, h);
                    out.acc += v_ij * (m_j * k);
                    if ENERGY {
                        out.de -= 0.5 * m_j * k * v_ij.norm_squared();
                    }
                }
            }
        }

        // wall neighbours: Adami state, flux-specific wall velocity, L_w = L_i
        let nf = ctx.particles.n_fluid();
        for &w in nl.fluid_wall.row(i) {
            let w = w as usize;
            let q = &pk[w];
            let x_ij = disp(&q.x);
            let r2 = x_ij.norm_squared();
            if r2 >= max_r2 {
                continue;
            }
            if r2 < min_r2 {
                out.stats.coincident += 1;
                continue;
            }
            let r = r2.sqrt();
            let (wk, dw_r) = kernel.w_dw_over_r(r);
            wall_sum += wk;
            let e_ij = x_ij / r;
            let grad = x_ij * dw_r;
            let rho_w = q.rho;
            let sw = SideState { v: self.flux.wall_side_velocity(&si.v), ..q.side() };
            let g = if KGC { li * grad } else { grad };
            // Where the floor lifted the wall pressure (wall particles beside
            // and above a free surface, whose hydrostatic extrapolation is
            // negative) the pair sees the extrapolation itself, bounded below
            // by -p_i: the pair force P* ~ (p_i + p_w)/2 is then never
            // attractive (what the floor is for) but also no stronger than
            // the hydrostatic continuation of the fluid. With the floored
            // p_w the wall particles above the surface pushed the fluid in
            // the top corners down and inwards (still water: a shear band
            // from each top corner, peak speed 4.5e-3 m/s at H/10 and the
            // closest pair 0.79 dx by t = 5 sqrt(H/g)). The density diffusion sees
            // the extrapolation unbounded: the rest of the difference counts
            // as static, or it pumps mass into the fluid there at a steady
            // rate (+55 kg/m^3/s in each top-corner particle at rest).
            let (sw, static_lift) = match ctx.wall_floor_lift.get(w - nf) {
                Some(&lift) if lift > 0.0 => {
                    let raw = q.p - lift;
                    let pw = raw.max(q.p.min(-si.p));
                    (SideState { p: pw, p_rho2: pw / (rho_w * rho_w), ..sw }, pw - raw)
                }
                _ => (sw, 0.0),
            };
            let dp_static = if prm.hydrostatic_balance {
                0.5 * (si.rho + rho_w) * prm.gravity.dot(&x_ij) - static_lift
            } else {
                0.0
            };
            let fl = self.flux.pair(&si, &sw, &e_ij, dp_static);
            let m_w = q.m;
            let pi = if av {
                // the wall's own velocity for the artificial viscosity
                let v_iw = si.v - q.v;
                monaghan_pi(prm.av_alpha, prm.av_beta, &v_iw, &x_ij, r2, h, 0.5 * (si.c + sw.c), 0.5 * (si.rho + rho_w))
            } else {
                0.0
            };
            out.drho += m_w * fl.cont.dot(&g);
            out.acc -= g * (m_w * (fl.press + pi));
            if ENERGY {
                out.de += m_w * (fl.press + pi) * fl.work.dot(&g);
            }
            if VISC && prm.wall_slip == WallSlip::NoSlip {
                let v_iw = si.v - ctx.wall_velocity[w - nf];
                if MC {
                    let c = monaghan_cleary_factor(mu2, &v_iw, &x_ij, si.rho, rho_w, r2, h);
                    out.acc += grad * (m_w * c);
                    if ENERGY {
                        out.de -= 0.5 * m_w * c * v_iw.dot(&grad);
                    }
                } else {
                    let k = morris_factor(mu2, &x_ij, &grad, si.rho, rho_w, r2, h);
                    out.acc += v_iw * (m_w * k);
                    if ENERGY {
                        out.de -= 0.5 * m_w * k * v_iw.norm_squared();
                    }
                }
            }
        }
        if best_j != u32::MAX {
            out.stats.min_r2 = best_r2;
            out.stats.pair = (i as u32, best_j);
        }
        out.stats.max_wall_sum = wall_sum;
        out.stats.wall_particle = i as u32;
        out
    }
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
            writes: Fields::PAIR_STATS,
            adds: Fields::DRHO | Fields::ACC | Fields::DE.when(ENERGY),
            overrides: Fields::NONE,
        }
    }
    fn run(&mut self, ctx: &mut Context<D>) -> Result<(), crate::error::SimError> {
        let nf = ctx.particles.n_fluid();
        let n = ctx.particles.len();
        let mut packed = std::mem::take(&mut self.packed);
        if packed.len() != n {
            packed = vec![Packed::zero(); n];
        }
        let prm = &ctx.params;
        let tensile = prm.tensile_correction > 0.0;
        let support = ctx.kernel.support();
        let k = Consts {
            h: ctx.kernel.h,
            min_r2: (1e-6 * ctx.kernel.h) * (1e-6 * ctx.kernel.h),
            max_r2: support * support,
            av: prm.av_alpha > 0.0 || prm.av_beta > 0.0,
            mu2: 2.0 * prm.viscosity,
            mc: prm.viscosity_model == ViscosityModel::MonaghanCleary,
            tensile,
            inv_w_dx: if tensile { 1.0 / ctx.kernel.w(prm.dx) } else { 0.0 },
        };
        {
            let (p, eos) = (&ctx.particles, &ctx.eos);
            let eps = prm.tensile_correction;
            let pack = |k: usize| {
                let rho = p.densities()[k];
                let pr = p.pressures()[k];
                let p_rho2 = pr / (rho * rho);
                let tens = if !tensile {
                    0.0
                } else if pr < 0.0 {
                    -eps * p_rho2
                } else {
                    0.01 * p_rho2
                };
                Packed {
                    x: p.positions()[k],
                    v: p.velocities()[k],
                    rho,
                    p: pr,
                    c: eos.sound(rho),
                    m: p.masses()[k],
                    p_rho2,
                    tens,
                }
            };
            packed[..nf].par_iter_mut().with_min_len(crate::MIN_PAR_LEN_CHEAP).enumerate().for_each(|(k, q)| {
                *q = pack(k);
            });
            // only the active walls can be a fluid particle's neighbour; the
            // other wall entries are never read
            for &w in &ctx.neighbours.active_walls {
                let k = nf + w as usize;
                packed[k] = pack(k);
            }
        }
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
        self.packed = packed;
        Counters::add(&ctx.counters.coincident_pairs, stats.coincident);
        ctx.pair_stats = stats;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::kernel::KernelKind;
    use crate::physics::riemann::{ClassicFlux, RiemannFlux};
    use crate::scene::{Formulation, PhysicsConfig, SceneConfig};
    use crate::step::simulation::Simulation;

    /// A small 2D dam break (column 12 x 24 particles in a tank with three
    /// wall layers), stepped a little so that velocities are not zero.
    fn stepped(formulation: Formulation, viscosity: Option<f64>) -> Simulation<2> {
        let dx = 0.01;
        let mut fluid = Vec::new();
        for i in 0..12 {
            for j in 0..24 {
                fluid.push(Vector::<2>::new((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx));
            }
        }
        let mut walls = Vec::new();
        for i in -3..43 {
            for j in -3..30 {
                if !(0..40).contains(&i) || j < 0 {
                    walls.push(Vector::<2>::new((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx));
                }
            }
        }
        let nf = fluid.len();
        let physics = PhysicsConfig {
            formulation,
            artificial_viscosity: 0.1,
            viscosity,
            gravity: vec![0.0, -9.81],
            sound_speed: Some(20.0),
            tensile_correction: 0.2,
            ..PhysicsConfig::default()
        };
        let scene = SceneConfig {
            dx,
            smoothing_ratio: 1.3,
            kernel: KernelKind::WendlandC2,
            rest_density: 1000.0,
            fluid_velocities: vec![Vector::<2>::zeros(); nf],
            fluid_densities: vec![1000.0; nf],
            fluid_masses: vec![1000.0 * dx * dx; nf],
            fluid_positions: fluid,
            wall_positions: walls,
            domain: None,
            periodic: [false; 2],
            physics,
        };
        let mut sim = Simulation::new(scene).unwrap();
        for _ in 0..30 {
            sim.step().unwrap();
        }
        sim
    }

    fn rates_bits<F: Flux<2>, const VISC: bool, const ENERGY: bool>(
        flux: F,
        simd: bool,
        sim: &mut Simulation<2>,
    ) -> Vec<u64> {
        let mut pass = FluidRatesPass::<2, F, VISC, ENERGY, false> {
            flux,
            packed: Vec::new(),
            walls: true,
            tensile: true,
            wall_velocity: VISC,
            simd,
        };
        sim.ctx.rates.zero();
        pass.run(&mut sim.ctx).unwrap();
        let r = &sim.ctx.rates;
        let mut bits: Vec<u64> = r.drho.iter().map(|v| v.to_bits()).collect();
        bits.extend(r.acc.iter().flat_map(|a| a.iter().map(|v| v.to_bits()).collect::<Vec<_>>()));
        bits.extend(r.de.iter().map(|v| v.to_bits()));
        bits
    }

    /// The AVX build of the pair loop (chosen at run time) gives bitwise the
    /// rates of the generic x86-64 build.
    #[test]
    fn avx_and_generic_pair_loops_agree_bitwise() {
        let mut sim = stepped(Formulation::Classic, None);
        let generic = rates_bits::<_, false, false>(ClassicFlux, false, &mut sim);
        let fast = rates_bits::<_, false, false>(ClassicFlux, true, &mut sim);
        assert!(generic.iter().any(|&b| b != 0));
        assert_eq!(generic, fast, "classic");
        let mut sim = stepped(Formulation::Riemann, Some(1e-3));
        let riemann = RiemannFlux { eta: Some(3.0) };
        let generic = rates_bits::<_, true, false>(riemann, false, &mut sim);
        let fast = rates_bits::<_, true, false>(riemann, true, &mut sim);
        assert_eq!(generic, fast, "riemann with viscosity");
    }
}
