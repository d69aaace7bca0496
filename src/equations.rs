//! The fused fluid pair loop: continuity, momentum (pressure flux,
//! artificial and physical viscosity) and, when asked, internal energy
//! (PHYSICS.md sections 5.1-5.4, paper eq. 3), plus the gravity pass.
//!
//! One gather loop per fluid particle walks its fluid and wall neighbours
//! in list order and writes only its own rates, so sums are identical on
//! any thread count. The flux (`F`) and the switches (`VISC`, `ENERGY`,
//! `KGC`) are compile-time parameters: an effect that is off is not in the
//! compiled loop at all.

use crate::diagnostics::Counters;
use crate::particles::Vector;
use crate::pipeline::{Context, Matrix, PairStats, Pass, WallSlip};
use crate::riemann::{Flux, SideState};
use crate::viscosity::{monaghan_pi, morris_factor};
use rayon::prelude::*;

pub struct FluidRatesPass<const D: usize, F, const VISC: bool, const ENERGY: bool, const KGC: bool> {
    pub flux: F,
    /// Scratch: each particle's pair-loop inputs packed together (one cache
    /// line in 2D), refreshed at the start of every evaluation, so a
    /// neighbour costs one memory fetch instead of five.
    pub packed: Vec<Packed<D>>,
    /// The scene has walls (only for `effects`: without walls the wall
    /// rows are empty and cost nothing).
    pub walls: bool,
    /// Monaghan artificial pressure is on (only for `effects`).
    pub tensile: bool,
}

/// Pair-loop inputs of one particle.
#[derive(Clone, Copy, Debug)]
#[repr(C)]
pub struct Packed<const D: usize> {
    pub x: Vector<D>,
    pub v: Vector<D>,
    pub rho: f64,
    pub p: f64,
    pub c: f64,
    pub m: f64,
}

struct Out<const D: usize> {
    drho: f64,
    acc: Vector<D>,
    de: f64,
    stats: PairStats,
}

impl<const D: usize, F, const VISC: bool, const ENERGY: bool, const KGC: bool> FluidRatesPass<D, F, VISC, ENERGY, KGC> {
    #[inline(always)]
    fn particle(&self, ctx: &Context<D>, pk: &[Packed<D>], i: usize) -> Out<D>
    where
        F: Flux<D>,
    {
        let p = &ctx.particles;
        let nl = &ctx.neighbours;
        let kernel = &ctx.kernel;
        let eos = &ctx.eos;
        let prm = &ctx.params;
        let h = kernel.h;
        let min_r2 = (1e-6 * h) * (1e-6 * h);
        let max_r2 = kernel.support() * kernel.support();
        let av = prm.av_alpha > 0.0 || prm.av_beta > 0.0;
        let mu2 = 2.0 * prm.viscosity;
        let tensile = prm.tensile_correction > 0.0;
        let inv_w_dx = if tensile { 1.0 / kernel.w(prm.dx) } else { 0.0 };

        let xi = p.positions[i];
        let si = SideState { v: p.velocities[i], rho: p.densities[i], p: p.pressures[i], c: eos.sound(p.densities[i]) };
        let li: Matrix<D> = if KGC { ctx.correction[i] } else { Matrix::<D>::identity() };
        let mut out = Out { drho: 0.0, acc: Vector::<D>::zeros(), de: 0.0, stats: PairStats::default() };
        let mut wall_sum = 0.0;

        // fluid neighbours
        for &j in nl.fluid_fluid.row(i) {
            let j = j as usize;
            let q = &pk[j];
            let x_ij = nl.domain.displacement(&xi, &q.x);
            let r2 = x_ij.norm_squared();
            if r2 < out.stats.min_r2 {
                out.stats.min_r2 = r2;
                out.stats.pair = (i as u32, j as u32);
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
            let grad = x_ij * kernel.dw_over_r(r);
            let rho_j = q.rho;
            let sj = SideState { v: q.v, rho: rho_j, p: q.p, c: q.c };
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
                let ri = if si.p < 0.0 {
                    -prm.tensile_correction * si.p / (si.rho * si.rho)
                } else {
                    0.01 * si.p / (si.rho * si.rho)
                };
                let rj = if sj.p < 0.0 {
                    -prm.tensile_correction * sj.p / (rho_j * rho_j)
                } else {
                    0.01 * sj.p / (rho_j * rho_j)
                };
                let f = kernel.w(r) * inv_w_dx;
                let f2 = f * f;
                (ri + rj) * f2 * f2
            } else {
                0.0
            };
            out.drho += m_j * fl.cont.dot(&g_tilde);
            out.acc -= g_bar * (m_j * (fl.press + pi + tc));
            if ENERGY {
                out.de += m_j * (fl.press + pi) * fl.work.dot(&g_bar);
            }
            if VISC {
                let k = morris_factor(mu2, &x_ij, &grad, si.rho, rho_j, r2, h);
                out.acc += v_ij * (m_j * k);
                if ENERGY {
                    out.de -= 0.5 * m_j * k * v_ij.norm_squared();
                }
            }
        }

        // wall neighbours: Adami state, flux-specific wall velocity, L_w = L_i
        let nf = p.n_fluid;
        for &w in nl.fluid_wall.row(i) {
            let w = w as usize;
            let q = &pk[w];
            let x_ij = nl.domain.displacement(&xi, &q.x);
            let r2 = x_ij.norm_squared();
            if r2 >= max_r2 {
                continue;
            }
            if r2 < min_r2 {
                out.stats.coincident += 1;
                continue;
            }
            let r = r2.sqrt();
            wall_sum += kernel.w(r);
            let e_ij = x_ij / r;
            let grad = x_ij * kernel.dw_over_r(r);
            let rho_w = q.rho;
            let sw = SideState { v: self.flux.wall_side_velocity(&si.v), rho: rho_w, p: q.p, c: q.c };
            let g = if KGC { li * grad } else { grad };
            let dp_static = if prm.hydrostatic_balance { 0.5 * (si.rho + rho_w) * prm.gravity.dot(&x_ij) } else { 0.0 };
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
                let k = morris_factor(mu2, &x_ij, &grad, si.rho, rho_w, r2, h);
                out.acc += v_iw * (m_w * k);
                if ENERGY {
                    out.de -= 0.5 * m_w * k * v_iw.norm_squared();
                }
            }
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
    fn run(&mut self, ctx: &mut Context<D>) -> Result<(), crate::error::SimError> {
        let nf = ctx.particles.n_fluid;
        let n = ctx.particles.len();
        let mut packed = std::mem::take(&mut self.packed);
        if packed.len() != n {
            packed =
                vec![Packed { x: Vector::<D>::zeros(), v: Vector::<D>::zeros(), rho: 0.0, p: 0.0, c: 0.0, m: 0.0 }; n];
        }
        {
            let (p, eos) = (&ctx.particles, &ctx.eos);
            packed.par_iter_mut().with_min_len(crate::MIN_PAR_LEN).enumerate().for_each(|(k, q)| {
                let rho = p.densities[k];
                *q = Packed {
                    x: p.positions[k],
                    v: p.velocities[k],
                    rho,
                    p: p.pressures[k],
                    c: eos.sound(rho),
                    m: p.masses[k],
                };
            });
        }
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
                    let o = this.particle(c, pk, i);
                    *dr = o.drho;
                    *a = o.acc;
                    *de = o.de;
                    o.stats
                })
                .reduce(PairStats::default, PairStats::combine)
        } else {
            (&mut rates.drho[..nf], &mut rates.acc[..nf])
                .into_par_iter()
                .with_min_len(crate::MIN_PAR_LEN)
                .enumerate()
                .map(|(i, (dr, a))| {
                    let o = this.particle(c, pk, i);
                    *dr = o.drho;
                    *a = o.acc;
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

/// Adds the body force g to every fluid particle.
pub struct GravityPass;

impl<const D: usize> Pass<D> for GravityPass {
    fn name(&self) -> &'static str {
        "gravity"
    }
    fn effects(&self) -> Vec<&'static str> {
        vec!["gravity"]
    }
    fn run(&mut self, ctx: &mut Context<D>) -> Result<(), crate::error::SimError> {
        let g = ctx.params.gravity;
        let nf = ctx.particles.n_fluid;
        ctx.rates.acc[..nf].par_iter_mut().with_min_len(crate::MIN_PAR_LEN).for_each(|a| *a += g);
        Ok(())
    }
}
