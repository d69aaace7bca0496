//! Density and kernel-gradient corrections (paper eqs. 7-8 and 13-14,
//! docs/theory.md §6).
//!
//! * Shepard re-initialisation, rho_i <- sum m_j W_ij / sum V_j W_ij with the
//!   self term, every N steps (a post-step pass).
//! * The kernel-gradient correction matrix L_i = M_i^{-1},
//!   M_i = sum_j V_j grad_i W_ij (x) (x_j - x_i), with a guard that blends
//!   towards the identity where M is near-singular (free surface corners,
//!   splash tips, isolated particles).

use crate::numerics::kernel::Kernel;
use crate::numerics::neighbours::Domain;
use crate::particles::Vector;
use crate::physics::fluid_rates::lanes::{LaneKernel, F4, LANES};
use crate::physics::fluid_rates::{refresh_packed, Packed};
use crate::step::diagnostics::Counters;
use crate::step::pipeline::{Access, Context, Fields, Matrix, Pass};
use rayon::prelude::*;
use std::sync::atomic::Ordering;

/// Guard thresholds of docs/theory.md §6.2. The blend ends (L = I) at the
/// free surface, not only at corners: the momentum sum (p_i + p_j) L grad W
/// has no zeroth-order consistency where the support is truncated, and a
/// surface particle's full correction (about 2 along the normal) doubles the
/// pull of a negative surface pressure towards its inner neighbours, which
/// pairs the lamella tip of a drop impact and the surge toe of a dam break
/// (docs/validation.md). On a lattice a flat free-surface layer has
/// d_hat = 0.59-0.63 and the layer below it 0.86-0.95 (cubic spline and
/// Wendland C2, h = 1.3-1.6 dx), so 0.7 / 0.85 leaves the surface layer
/// uncorrected and corrects the second layer inwards in full.
const BLEND_LO: f64 = 0.7;
const BLEND_HI: f64 = 0.85;
const MAX_INVERSE_NORM: f64 = 6.0;

/// Minimum neighbour count for a trusted correction (2D: 6, 3D: 12).
pub fn min_neighbours(dim: usize) -> usize {
    if dim == 2 {
        6
    } else {
        12
    }
}

/// The guarded correction from the moment matrix M and the neighbour count.
/// Returns (L, weight w in [0, 1]).
pub fn guarded_inverse<const D: usize>(m: &Matrix<D>, n_neighbours: usize) -> (Matrix<D>, f64) {
    let id = Matrix::<D>::identity();
    if n_neighbours < min_neighbours(D) {
        return (id, 0.0);
    }
    let det = determinant(m);
    let d_hat = if det > 0.0 { det.powf(1.0 / D as f64) } else { 0.0 };
    let mut w = ((d_hat - BLEND_LO) / (BLEND_HI - BLEND_LO)).clamp(0.0, 1.0);
    if w == 0.0 {
        return (id, 0.0);
    }
    match inverse(m, det) {
        Some(inv) if inv.iter().all(|v| v.is_finite()) && inv.norm() <= MAX_INVERSE_NORM => {
            (inv * w + id * (1.0 - w), w)
        }
        _ => {
            w = 0.0;
            (id, w)
        }
    }
}

/// Closed-form determinant of a 2x2 or 3x3 matrix.
#[inline]
pub fn determinant<const D: usize>(m: &Matrix<D>) -> f64 {
    match D {
        2 => m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)],
        3 => {
            m[(0, 0)] * (m[(1, 1)] * m[(2, 2)] - m[(1, 2)] * m[(2, 1)])
                - m[(0, 1)] * (m[(1, 0)] * m[(2, 2)] - m[(1, 2)] * m[(2, 0)])
                + m[(0, 2)] * (m[(1, 0)] * m[(2, 1)] - m[(1, 1)] * m[(2, 0)])
        }
        _ => unreachable!("dimension 2 or 3"),
    }
}

/// Cofactor inverse given the determinant; None when det is 0.
#[inline]
pub fn inverse<const D: usize>(m: &Matrix<D>, det: f64) -> Option<Matrix<D>> {
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let mut inv = Matrix::<D>::zeros();
    let c = |r: usize, k: usize| m[(r, k)];
    match D {
        2 => {
            inv[(0, 0)] = c(1, 1);
            inv[(0, 1)] = -c(0, 1);
            inv[(1, 0)] = -c(1, 0);
            inv[(1, 1)] = c(0, 0);
        }
        3 => {
            for r in 0..3 {
                for k in 0..3 {
                    // inverse(r, k) = cofactor(k, r) / det
                    let (a0, a1) = ((k + 1) % 3, (k + 2) % 3);
                    let (b0, b1) = ((r + 1) % 3, (r + 2) % 3);
                    inv[(r, k)] = c(a0, b0) * c(a1, b1) - c(a0, b1) * c(a1, b0);
                }
            }
        }
        _ => unreachable!("dimension 2 or 3"),
    }
    Some(inv / det)
}

/// M_i for a particle at x_i from (x_j, V_j) neighbours.
#[inline]
pub fn moment_matrix<const D: usize>(
    kernel: &Kernel,
    dom: &Domain<D>,
    xi: &Vector<D>,
    neighbours: impl Iterator<Item = (Vector<D>, f64)>,
) -> (Matrix<D>, usize) {
    let mut m = Matrix::<D>::zeros();
    let mut n = 0;
    let support = kernel.support();
    // Performance: a pair with r^2 beyond this has r >= support after
    // rounding too (a margin of 1e-9 relative), so it is skipped before the
    // square root (the Verlet skin holds about a quarter of the entries)
    let beyond2 = support * support * (1.0 + 1e-9);
    let periodic = dom.any_periodic();
    for (xj, vj) in neighbours {
        let x_ij = if periodic { dom.displacement(xi, &xj) } else { xi - xj };
        let r2 = x_ij.norm_squared();
        if r2 >= beyond2 {
            continue;
        }
        let r = r2.sqrt();
        // lists may hold pairs out to support + skin
        if r < 1e-6 * kernel.h || r >= support {
            continue;
        }
        let grad = x_ij * kernel.dw_over_r(r);
        // (grad W) (x) (x_j - x_i): gradient index first (R6)
        m += grad * (-x_ij).transpose() * vj;
        n += 1;
    }
    (m, n)
}

/// Pairs per batch of [`moment_matrix_lanes`] (a multiple of the lanes).
const BATCH: usize = 64;

/// The neighbours of one particle as [`moment_matrix_lanes`] reads them:
/// fluid and wall rows of indices into the packed pair inputs.
pub struct MomentInputs<'a, const D: usize> {
    /// Position and, for the fluid, volume V_j = m_j / rho_j of every
    /// particle (`Packed::vol`, the same division); walls enter with V_w =
    /// m_w / rho0 from `Packed::m`.
    pub packed: &'a [Packed<D>],
    pub rest_density: f64,
    pub fluid: &'a [u32],
    pub walls: &'a [u32],
}

/// M_i as [`moment_matrix`] computes it from the fluid neighbours (V_j =
/// m_j / rho_j) and then the wall neighbours (V_w = m_w / rho0), bitwise,
/// four pairs at a time (`fluid_rates::lanes`): the pairs inside the
/// support band are collected in list order, their distance, kernel
/// gradient and the products of the moment are computed on lanes, and the
/// products are added pair after pair in list order. Performance: the
/// scalar loop was bound by its square root and two divisions per pair;
/// the scan reads one packed entry per neighbour (position and volume in
/// one cache line) and has no test of which row an entry comes from.
#[inline(always)]
pub fn moment_matrix_lanes<const D: usize>(
    kernel: &Kernel,
    lk: &LaneKernel,
    dom: &Domain<D>,
    xi: &Vector<D>,
    nb: &MomentInputs<'_, D>,
) -> (Matrix<D>, usize) {
    let mut m = Matrix::<D>::zeros();
    let mut n = 0;
    let support = kernel.support();
    let min_r = 1e-6 * kernel.h;
    let beyond2 = support * support * (1.0 + 1e-9);
    let periodic = dom.any_periodic();
    let mut bx = [[0.0f64; BATCH]; D];
    let mut br2 = [0.0f64; BATCH];
    let mut bv = [0.0f64; BATCH];
    let s = F4::splat;
    let pk = nb.packed;
    let (mut fluid, mut walls) = (nb.fluid.iter(), nb.walls.iter());
    // Performance: the scan and the lane loop are separate loops
    loop {
        // the entries inside the support band, in list order (fluid, then
        // walls); each is written and kept only if inside, without a branch
        let mut len = 0;
        let mut push = |q: &Packed<D>, vol: f64, len: &mut usize| {
            let x_ij = if periodic { dom.displacement(xi, &q.x) } else { xi - q.x };
            let r2 = x_ij.norm_squared();
            for a in 0..D {
                bx[a][*len] = x_ij[a];
            }
            br2[*len] = r2;
            bv[*len] = vol;
            *len += (r2 < beyond2) as usize;
        };
        while len < BATCH {
            let Some(&j) = fluid.next() else { break };
            let q = &pk[j as usize];
            push(q, q.vol, &mut len);
        }
        while len < BATCH {
            let Some(&w) = walls.next() else { break };
            let q = &pk[w as usize];
            push(q, q.m / nb.rest_density, &mut len);
        }
        if len == 0 {
            break;
        }
        // pad the last group with copies of the last pair (never added)
        let end = len.div_ceil(LANES) * LANES;
        for k in len..end {
            for a in 0..D {
                bx[a][k] = bx[a][len - 1];
            }
            br2[k] = br2[len - 1];
            bv[k] = bv[len - 1];
        }
        let mut g0 = 0;
        while g0 < len {
            let x: [F4; D] = std::array::from_fn(|a| F4(std::array::from_fn(|l| bx[a][g0 + l])));
            let r2 = F4(std::array::from_fn(|l| br2[g0 + l]));
            let r = r2.sqrt();
            // r < 1e-6 h || r >= support: left out
            let out_lo = r.lt(s(min_r));
            let out_hi = r.ge(s(support));
            let (_, dw_r) = lk.w_dw_over_r(r);
            let vj = F4(std::array::from_fn(|l| bv[g0 + l]));
            let grad: [F4; D] = std::array::from_fn(|a| x[a] * dw_r);
            let term: [[F4; D]; D] = std::array::from_fn(|a| std::array::from_fn(|b| grad[a] * -x[b] * vj));
            for l in 0..LANES.min(len - g0) {
                if out_lo.get(l) || out_hi.get(l) {
                    continue;
                }
                for a in 0..D {
                    for b in 0..D {
                        m[(a, b)] += term[a][b].0[l];
                    }
                }
                n += 1;
            }
            g0 += LANES;
        }
    }
    (m, n)
}

/// L_i of one fluid particle and whether it was blended.
#[inline(always)]
fn correction_of<const D: usize>(
    kernel: &Kernel,
    lk: &LaneKernel,
    dom: &Domain<D>,
    xi: &Vector<D>,
    nb: &MomentInputs<'_, D>,
) -> (Matrix<D>, f64) {
    let (m, n) = moment_matrix_lanes(kernel, lk, dom, xi, nb);
    guarded_inverse(&m, n)
}

/// [`correction_of`] compiled with AVX, chosen at run time (no FMA, so
/// bitwise the generic build).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn correction_of_avx<const D: usize>(
    kernel: &Kernel,
    lk: &LaneKernel,
    dom: &Domain<D>,
    xi: &Vector<D>,
    nb: &MomentInputs<'_, D>,
) -> (Matrix<D>, f64) {
    correction_of(kernel, lk, dom, xi, nb)
}

/// The kernel-gradient correction matrices of the fluid. It is the first
/// pass of the evaluation that reads the fluid-rates pass's packed inputs,
/// so it refreshes them (`fluid_rates::refresh_packed`) and the fluid-rates
/// pass reuses them.
pub struct GradientCorrectionPass {
    /// The scene has walls: the packed inputs read their state.
    pub walls: bool,
}

impl<const D: usize> Pass<D> for GradientCorrectionPass {
    fn name(&self) -> &'static str {
        "gradient_correction"
    }
    fn effects(&self) -> Vec<&'static str> {
        vec!["gradient_correction"]
    }
    fn access(&self) -> Access {
        Access {
            reads: Fields::FLUID_STATE | Fields::NEIGHBOURS | Fields::WALL_STATE.when(self.walls),
            writes: Fields::CORRECTION | Fields::PACKED,
            ..Access::default()
        }
    }
    fn run(&mut self, ctx: &mut Context<D>) -> Result<(), crate::error::SimError> {
        let nf = ctx.particles.n_fluid();
        let mut packed = std::mem::take(&mut ctx.packed);
        refresh_packed(&mut packed, ctx);
        let nl = &ctx.neighbours;
        let kernel = ctx.kernel;
        let rho0 = ctx.eos.rest_density;
        let lk = LaneKernel::new(&kernel);
        let pk = &packed[..];
        #[cfg(target_arch = "x86_64")]
        let avx = std::arch::is_x86_feature_detected!("avx");
        let blended: u64 = ctx.correction[..nf]
            .par_iter_mut()
            .with_min_len(crate::MIN_PAR_LEN)
            .enumerate()
            .map(|(i, l)| {
                let nb = MomentInputs {
                    packed: pk,
                    rest_density: rho0,
                    fluid: nl.fluid_fluid.row(i),
                    walls: nl.fluid_wall.row(i),
                };
                let xi = &pk[i].x;
                #[cfg(target_arch = "x86_64")]
                let (li, w) = if avx {
                    // SAFETY: the CPU reports AVX
                    unsafe { correction_of_avx(&kernel, &lk, &nl.domain, xi, &nb) }
                } else {
                    correction_of(&kernel, &lk, &nl.domain, xi, &nb)
                };
                #[cfg(not(target_arch = "x86_64"))]
                let (li, w) = correction_of(&kernel, &lk, &nl.domain, xi, &nb);
                *l = li;
                (w < 1.0) as u64
            })
            .sum();
        ctx.packed = packed;
        ctx.counters.blended_last.store(blended, Ordering::Relaxed);
        Counters::add(&ctx.counters.blended_total, blended);
        Ok(())
    }
}

/// Shepard density re-initialisation every `every` steps (post-step). It
/// rebuilds the neighbour lists first, because the last lists belong to the
/// mid-step state.
pub struct ShepardPass {
    pub every: u64,
}

impl<const D: usize> Pass<D> for ShepardPass {
    fn name(&self) -> &'static str {
        "shepard"
    }
    fn effects(&self) -> Vec<&'static str> {
        vec!["shepard"]
    }
    fn access(&self) -> Access {
        Access { reads: Fields::FLUID_STATE, writes: Fields::FLUID_STATE | Fields::NEIGHBOURS, ..Access::default() }
    }
    fn due(&self, step: u64) -> bool {
        // `step` counts completed steps; run after every `every`-th
        step > 0 && step % self.every == 0
    }
    fn run(&mut self, ctx: &mut Context<D>) -> Result<(), crate::error::SimError> {
        let nf = ctx.particles.n_fluid();
        ctx.neighbours.update(ctx.particles.positions(), nf);
        let kernel = ctx.kernel;
        let eos = ctx.eos;
        let nl = &ctx.neighbours;
        let p = &mut ctx.particles;
        let w0 = kernel.w(0.0);
        let (pos, mass, rho_all) = (&p.positions(), &p.masses(), &p.densities());
        let new_rho: Vec<f64> = (0..nf)
            .into_par_iter()
            .with_min_len(crate::MIN_PAR_LEN)
            .map(|i| {
                // self term first (R7)
                let mut num = mass[i] * w0;
                let mut den = mass[i] / rho_all[i] * w0;
                for &j in nl.fluid_fluid.row(i) {
                    let j = j as usize;
                    let w = kernel.w(nl.domain.displacement(&pos[i], &pos[j]).norm());
                    num += mass[j] * w;
                    den += mass[j] / rho_all[j] * w;
                }
                for &wi in nl.fluid_wall.row(i) {
                    let wi = wi as usize;
                    let w = kernel.w(nl.domain.displacement(&pos[i], &pos[wi]).norm());
                    // walls enter with V_w = m_w / rho0 and their Adami density
                    let vw = mass[wi] / eos.rest_density;
                    num += rho_all[wi] * vw * w;
                    den += vw * w;
                }
                num / den
            })
            .collect();
        let a = p.arrays_mut();
        a.densities[..nf].copy_from_slice(&new_rho);
        a.pressures[..nf]
            .par_iter_mut()
            .with_min_len(crate::MIN_PAR_LEN)
            .zip(&a.densities[..nf])
            .for_each(|(pr, &r)| *pr = eos.pressure(r));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::kernel::KernelKind;

    fn lattice_2d(n: i64, dx: f64, jitter: f64, seed: u64) -> Vec<Vector<2>> {
        let mut s = seed;
        let mut rnd = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s % 1_000_000) as f64 / 1_000_000.0 - 0.5
        };
        let mut v = Vec::new();
        for i in -n..=n {
            for j in -n..=n {
                v.push(Vector::<2>::new(i as f64 * dx + jitter * dx * rnd(), j as f64 * dx + jitter * dx * rnd()));
            }
        }
        v
    }

    fn lattice_3d(n: i64, dx: f64, jitter: f64) -> Vec<Vector<3>> {
        let mut s = 7u64;
        let mut rnd = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s % 1_000_000) as f64 / 1_000_000.0 - 0.5
        };
        let mut v = Vec::new();
        for i in -n..=n {
            for j in -n..=n {
                for k in -n..=n {
                    v.push(Vector::<3>::new(
                        i as f64 * dx + jitter * dx * rnd(),
                        j as f64 * dx + jitter * dx * rnd(),
                        k as f64 * dx + jitter * dx * rnd(),
                    ));
                }
            }
        }
        v
    }

    /// The corrected gradient of a linear field f = a + b.x is exact:
    /// sum_j V_j (f_j - f_i) L_i grad W = b, to round-off.
    fn check_linear<const D: usize>(pts: &[Vector<D>], dx: f64) {
        let kernel = Kernel::new(KernelKind::CubicSpline, 1.3 * dx, D);
        let dom = Domain::open(Vector::<D>::zeros());
        let vol = dx.powi(D as i32);
        let b = Vector::<D>::from_iterator((0..D).map(|a| 0.7 - 1.3 * a as f64));
        let f = |x: &Vector<D>| 2.0 + b.dot(x);
        let i = pts.len() / 2; // the central particle
        let xi = pts[i];
        let nb: Vec<_> = pts
            .iter()
            .enumerate()
            .filter(|(j, x)| *j != i && (xi - *x).norm() < 2.0 * kernel.h)
            .map(|(_, x)| (*x, vol))
            .collect();
        let (m, n) = moment_matrix(&kernel, &dom, &xi, nb.iter().cloned());
        let (l, w) = guarded_inverse(&m, n);
        assert_eq!(w, 1.0);
        let mut g = Vector::<D>::zeros();
        for (xj, vj) in &nb {
            let x_ij = xi - xj;
            let grad = x_ij * kernel.dw_over_r(x_ij.norm());
            g += (l * grad) * ((f(xj) - f(&xi)) * vj);
        }
        assert!((g - b).norm() < 1e-10 * b.norm(), "corrected gradient {g:?} vs {b:?}");
    }

    /// The lane sum gives bitwise the moment matrix and count of the
    /// scalar one, fluid and wall neighbours, on jittered clouds with pairs
    /// inside and outside the support.
    #[test]
    fn lane_moment_matrix_is_bitwise_the_scalar_one() {
        fn check<const D: usize>(pts: &[Vector<D>], dx: f64) {
            for kind in [KernelKind::CubicSpline, KernelKind::WendlandC2] {
                let kernel = Kernel::new(kind, 1.3 * dx, D);
                let lk = LaneKernel::new(&kernel);
                let dom = Domain::open(Vector::<D>::zeros());
                let n = pts.len();
                let masses: Vec<f64> = (0..n).map(|k| 1000.0 * dx.powi(D as i32) * (1.0 + 1e-3 * k as f64)).collect();
                let densities: Vec<f64> = (0..n).map(|k| 1000.0 + (k % 7) as f64).collect();
                for i in (0..n).step_by(3) {
                    // every other particle counts as wall, in index order
                    let near: Vec<u32> = (0..n as u32)
                        .filter(|&j| j as usize != i && (pts[i] - pts[j as usize]).norm() < 2.99 * dx)
                        .collect();
                    let fluid: Vec<u32> = near.iter().copied().filter(|j| j % 2 == 0).collect();
                    let walls: Vec<u32> = near.iter().copied().filter(|j| j % 2 == 1).collect();
                    let packed: Vec<Packed<D>> = (0..n)
                        .map(|k| Packed {
                            x: pts[k],
                            m: masses[k],
                            vol: masses[k] / densities[k],
                            rho: densities[k],
                            ..Packed::zero()
                        })
                        .collect();
                    let nb = MomentInputs { packed: &packed, rest_density: 1000.0, fluid: &fluid, walls: &walls };
                    let it = fluid
                        .iter()
                        .map(|&j| (pts[j as usize], masses[j as usize] / densities[j as usize]))
                        .chain(walls.iter().map(|&w| (pts[w as usize], masses[w as usize] / 1000.0)));
                    let (m0, n0) = moment_matrix(&kernel, &dom, &pts[i], it);
                    let (m1, n1) = moment_matrix_lanes(&kernel, &lk, &dom, &pts[i], &nb);
                    assert_eq!(n0, n1);
                    assert!(m0.iter().zip(m1.iter()).all(|(a, b)| a.to_bits() == b.to_bits()), "{m0:?} {m1:?}");
                    #[cfg(target_arch = "x86_64")]
                    if std::arch::is_x86_feature_detected!("avx") {
                        let a = unsafe { correction_of_avx(&kernel, &lk, &dom, &pts[i], &nb) };
                        let b = guarded_inverse(&m0, n0);
                        assert!(a.0.iter().zip(b.0.iter()).all(|(x, y)| x.to_bits() == y.to_bits()));
                        assert_eq!(a.1.to_bits(), b.1.to_bits());
                    }
                }
            }
        }
        check(&lattice_2d(6, 0.1, 0.4, 77), 0.1);
        check(&lattice_3d(3, 0.1, 0.35), 0.1);
    }

    #[test]
    fn correction_reproduces_linear_gradients_on_perturbed_clouds() {
        check_linear(&lattice_2d(4, 0.1, 0.4, 12345), 0.1);
        check_linear(&lattice_2d(4, 0.1, 0.2, 999), 0.1);
        check_linear(&lattice_3d(3, 0.1, 0.3), 0.1);
    }

    #[test]
    fn near_singular_configurations_blend_to_identity() {
        let id2 = Matrix::<2>::identity();
        // single particle, a pair, a collinear line: no neighbours / rank deficient
        let (l, w) = guarded_inverse(&Matrix::<2>::zeros(), 0);
        assert_eq!((l, w), (id2, 0.0));
        let kernel = Kernel::new(KernelKind::CubicSpline, 1.3, 2);
        let dom = Domain::open(Vector::<2>::zeros());
        let line: Vec<_> = (-3..=3).filter(|&k| k != 0).map(|k| (Vector::<2>::new(k as f64, 0.0), 1.0)).collect();
        let (m, n) = moment_matrix(&kernel, &dom, &Vector::<2>::zeros(), line.into_iter());
        let (l, w) = guarded_inverse(&m, n);
        assert!(l.iter().all(|v| v.is_finite()));
        assert_eq!(w, 0.0);
        assert_eq!(l, id2);
        // a 90-degree corner of a lattice quadrant (d_hat ~ 0.19): blended to I
        let corner: Vec<_> = (0..4)
            .flat_map(|a| (0..4).map(move |b| (a, b)))
            .filter(|&(a, b)| (a, b) != (0, 0))
            .map(|(a, b)| (Vector::<2>::new(a as f64, b as f64), 1.0))
            .collect();
        let (m, n) = moment_matrix(&kernel, &dom, &Vector::<2>::zeros(), corner.into_iter());
        let (l, w) = guarded_inverse(&m, n);
        assert!(w < 1.0, "corner weight {w}");
        assert!(l.iter().all(|v| v.is_finite()) && (l - id2).norm() < 5.0);
        // 3D single pair
        let (l3, w3) = guarded_inverse(&Matrix::<3>::zeros(), 1);
        assert_eq!((l3, w3), (Matrix::<3>::identity(), 0.0));
    }

    #[test]
    fn closed_form_inverse_is_exact() {
        let m3 = Matrix::<3>::new(2.0, 0.3, -0.1, 0.2, 1.5, 0.4, -0.3, 0.1, 0.9);
        let inv = inverse(&m3, determinant(&m3)).unwrap();
        assert!((inv * m3 - Matrix::<3>::identity()).norm() < 1e-14);
        let m2 = Matrix::<2>::new(1.2, -0.4, 0.3, 0.8);
        let inv = inverse(&m2, determinant(&m2)).unwrap();
        assert!((inv * m2 - Matrix::<2>::identity()).norm() < 1e-14);
    }

    #[test]
    fn perfect_lattice_gives_identity_moment() {
        let pts = lattice_2d(5, 1.0, 0.0, 1);
        let kernel = Kernel::new(KernelKind::CubicSpline, 1.3, 2);
        let dom = Domain::open(Vector::<2>::zeros());
        let i = pts.len() / 2;
        let nb = pts.iter().enumerate().filter(|(j, _)| *j != i).map(|(_, x)| (*x, 1.0));
        let (m, _) = moment_matrix(&kernel, &dom, &pts[i], nb);
        assert!((m - Matrix::<2>::identity()).norm() < 0.02, "{m:?}");
    }
}
