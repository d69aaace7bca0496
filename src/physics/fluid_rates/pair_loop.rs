//! The pair loop of one fluid particle: its fluid neighbours, then its
//! wall neighbours, in list order; and the choice of its compiled variant
//! (viscous form, instruction set).

use super::packed::Packed;
use super::{FluidRatesPass, PairSums};
use crate::particles::Vector;
use crate::physics::riemann::{Flux, SideState};
use crate::physics::surface_tension::force_law;
use crate::physics::viscosity::{monaghan_cleary_factor, monaghan_pi, morris_factor, ViscosityModel};
use crate::step::pipeline::{Context, Matrix, PairStats, WallSlip};

pub(super) struct Out<const D: usize> {
    pub(super) drho: f64,
    pub(super) acc: Vector<D>,
    pub(super) de: f64,
    pub(super) stats: PairStats,
    pub(super) sums: PairSums<D>,
}

/// The IIF term of one pair with the operations of `IifPass` (which takes
/// every listed pair with r > 1e-6 h; F vanishes beyond 2h, where its terms
/// are exact zeros that leave the sums unchanged).
#[inline(always)]
fn iif_pair<const D: usize>(sums: &mut PairSums<D>, k: &Consts, s_pair: f64, x_ij: &Vector<D>, r: f64) {
    if r > k.min_r {
        let s = s_pair * force_law(r * k.inv_h);
        sums.force += x_ij * (s / r);
        sums.virial += s * r;
    }
}

/// Numbers every particle of one evaluation shares, derived once per
/// evaluation rather than per particle (they include a kernel evaluation
/// W(dx) for the artificial pressure).
#[derive(Clone, Copy)]
pub(super) struct Consts {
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
    /// Gather the XSPH sum.
    xsph: bool,
    /// Gather the IIF sums, with the pair strengths (the wall pairs only
    /// when s_fw != 0, as `IifPass`).
    iif: bool,
    s_ff: f64,
    s_fw: f64,
    min_r: f64,
    inv_h: f64,
    /// Beyond this squared distance F(r/h) is exactly zero (r/h > 2 after
    /// rounding, with a margin of 1e-9 relative): the IIF term is computed
    /// for the pairs between max_r2 and it, which the rest of the loop skips.
    iif_band2: f64,
}

impl Consts {
    pub(super) fn new<const D: usize>(ctx: &Context<D>, xsph: bool, iif: bool) -> Self {
        let prm = &ctx.params;
        let tensile = prm.tensile_correction > 0.0;
        let support = ctx.kernel.support();
        let max_r2 = support * support;
        Self {
            h: ctx.kernel.h,
            min_r2: (1e-6 * ctx.kernel.h) * (1e-6 * ctx.kernel.h),
            max_r2,
            av: prm.av_alpha > 0.0 || prm.av_beta > 0.0,
            mu2: 2.0 * prm.viscosity,
            mc: prm.viscosity_model == ViscosityModel::MonaghanCleary,
            tensile,
            inv_w_dx: if tensile { 1.0 / ctx.kernel.w(prm.dx) } else { 0.0 },
            xsph,
            iif,
            s_ff: prm.s_ff,
            s_fw: prm.s_fw,
            min_r: 1e-6 * ctx.kernel.h,
            inv_h: 1.0 / ctx.kernel.h,
            iif_band2: max_r2 * (1.0 + 1e-9),
        }
    }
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
    pub(super) fn particle_dispatch(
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
        let mut out = Out {
            drho: 0.0,
            acc: Vector::<D>::zeros(),
            de: 0.0,
            stats: PairStats::default(),
            sums: PairSums::default(),
        };
        let (xsph, iif, s_ff) = (k.xsph, k.iif, k.s_ff);
        let iif_wall = iif && k.s_fw != 0.0;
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
                if iif && r2 < k.iif_band2 {
                    iif_pair(&mut out.sums, k, s_ff, &x_ij, r2.sqrt());
                }
                continue;
            }
            if r2 < min_r2 {
                out.stats.coincident += 1;
                if iif {
                    iif_pair(&mut out.sums, k, s_ff, &x_ij, r2.sqrt());
                }
                continue;
            }
            let r = r2.sqrt();
            if iif {
                iif_pair(&mut out.sums, k, s_ff, &x_ij, r);
            }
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
            if xsph {
                out.sums.xsph += fl.xsph * (q.vol * w);
            }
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
                if iif_wall && r2 < k.iif_band2 {
                    iif_pair(&mut out.sums, k, k.s_fw, &x_ij, r2.sqrt());
                }
                continue;
            }
            if r2 < min_r2 {
                out.stats.coincident += 1;
                if iif_wall {
                    iif_pair(&mut out.sums, k, k.s_fw, &x_ij, r2.sqrt());
                }
                continue;
            }
            let r = r2.sqrt();
            if iif_wall {
                iif_pair(&mut out.sums, k, k.s_fw, &x_ij, r);
            }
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
