//! Four pairs at a time: the arithmetic of the fluid pair loop on lanes of
//! four f64, so that its divisions and square roots (about eight per pair)
//! run as packed instructions.
//!
//! Performance: the pair loop was bound by its divisions (the divider
//! takes one scalar division every four cycles; a packed AVX division of
//! four lanes every eight). Every lane runs exactly the operations of the
//! scalar code in the same order (IEEE-754 rounds each packed operation as
//! the scalar one; no FMA is ever formed), and the terms are then added to
//! the particle's sums one pair after the other in list order, so the
//! results are bitwise those of the scalar loop (tested here against the
//! scalar kernel, fluxes and viscous terms, and in `super::tests` against
//! the scalar pair loop).
//!
//! The kernel, flux and viscous formulas below are lane transcriptions of
//! `numerics::kernel`, `physics::riemann` and `physics::viscosity`, which
//! stay the definitions: a change there must be made here too, and the
//! bitwise tests of this module fail until it is.

use crate::numerics::kernel::{Kernel, KernelKind};
use crate::physics::riemann::{ClassicFlux, Flux, RiemannFlux};
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Lanes per batch.
pub const LANES: usize = 4;

/// Four f64 lanes. The operations are written lane by lane; in the AVX
/// build of the pair loop LLVM turns each into one packed instruction.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(32))]
pub struct F4(pub [f64; LANES]);

/// Four lane conditions.
#[derive(Clone, Copy, Debug)]
pub struct M4([bool; LANES]);

macro_rules! lanewise {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for F4 {
            type Output = F4;
            #[inline(always)]
            fn $f(self, o: F4) -> F4 {
                let (a, b) = (self.0, o.0);
                F4([a[0] $op b[0], a[1] $op b[1], a[2] $op b[2], a[3] $op b[3]])
            }
        }
    };
}
lanewise!(Add, add, +);
lanewise!(Sub, sub, -);
lanewise!(Mul, mul, *);
lanewise!(Div, div, /);

impl Neg for F4 {
    type Output = F4;
    #[inline(always)]
    fn neg(self) -> F4 {
        let a = self.0;
        F4([-a[0], -a[1], -a[2], -a[3]])
    }
}

impl F4 {
    #[inline(always)]
    pub fn splat(v: f64) -> Self {
        F4([v; LANES])
    }
    #[inline(always)]
    pub fn sqrt(self) -> Self {
        let a = self.0;
        F4([a[0].sqrt(), a[1].sqrt(), a[2].sqrt(), a[3].sqrt()])
    }
    /// `f64::max` lane by lane.
    #[inline(always)]
    pub fn max(self, o: F4) -> Self {
        let (a, b) = (self.0, o.0);
        F4([a[0].max(b[0]), a[1].max(b[1]), a[2].max(b[2]), a[3].max(b[3])])
    }
    /// `f64::min` lane by lane.
    #[inline(always)]
    pub fn min(self, o: F4) -> Self {
        let (a, b) = (self.0, o.0);
        F4([a[0].min(b[0]), a[1].min(b[1]), a[2].min(b[2]), a[3].min(b[3])])
    }
    #[inline(always)]
    pub fn lt(self, o: F4) -> M4 {
        let (a, b) = (self.0, o.0);
        M4([a[0] < b[0], a[1] < b[1], a[2] < b[2], a[3] < b[3]])
    }
    #[inline(always)]
    pub fn gt(self, o: F4) -> M4 {
        let (a, b) = (self.0, o.0);
        M4([a[0] > b[0], a[1] > b[1], a[2] > b[2], a[3] > b[3]])
    }
    #[inline(always)]
    pub fn ge(self, o: F4) -> M4 {
        let (a, b) = (self.0, o.0);
        M4([a[0] >= b[0], a[1] >= b[1], a[2] >= b[2], a[3] >= b[3]])
    }
}

impl M4 {
    #[inline(always)]
    pub fn get(self, l: usize) -> bool {
        self.0[l]
    }

    /// `if m { a } else { b }` lane by lane (both sides are computed).
    #[inline(always)]
    pub fn select(self, a: F4, b: F4) -> F4 {
        let (m, a, b) = (self.0, a.0, b.0);
        F4([
            if m[0] { a[0] } else { b[0] },
            if m[1] { a[1] } else { b[1] },
            if m[2] { a[2] } else { b[2] },
            if m[3] { a[3] } else { b[3] },
        ])
    }
}

/// A vector of D components, each on four lanes.
pub type V4<const D: usize> = [F4; D];

#[inline(always)]
pub fn vsplat<const D: usize>(v: &crate::particles::Vector<D>) -> V4<D> {
    std::array::from_fn(|a| F4::splat(v[a]))
}
#[inline(always)]
pub fn vadd<const D: usize>(a: &V4<D>, b: &V4<D>) -> V4<D> {
    std::array::from_fn(|k| a[k] + b[k])
}
#[inline(always)]
pub fn vsub<const D: usize>(a: &V4<D>, b: &V4<D>) -> V4<D> {
    std::array::from_fn(|k| a[k] - b[k])
}
#[inline(always)]
pub fn vscale<const D: usize>(a: &V4<D>, s: F4) -> V4<D> {
    std::array::from_fn(|k| a[k] * s)
}
#[inline(always)]
pub fn vdiv<const D: usize>(a: &V4<D>, s: F4) -> V4<D> {
    std::array::from_fn(|k| a[k] / s)
}
#[inline(always)]
pub fn vneg<const D: usize>(a: &V4<D>) -> V4<D> {
    std::array::from_fn(|k| -a[k])
}
/// The dot product in nalgebra's order: (a0 b0 + a1 b1) + a2 b2.
#[inline(always)]
pub fn dot<const D: usize>(a: &V4<D>, b: &V4<D>) -> F4 {
    let mut s = a[0] * b[0];
    for k in 1..D {
        s = s + a[k] * b[k];
    }
    s
}
/// A D x D matrix of lanes, `m[r][c]`.
pub type M4x<const D: usize> = [[F4; D]; D];

/// The matrix-vector product in nalgebra's order (column by column:
/// y_r = (m_r0 x_0 + m_r1 x_1) + m_r2 x_2).
#[inline(always)]
pub fn matvec<const D: usize>(m: &M4x<D>, x: &V4<D>) -> V4<D> {
    std::array::from_fn(|r| {
        let mut s = m[r][0] * x[0];
        for c in 1..D {
            s = s + m[r][c] * x[c];
        }
        s
    })
}

/// The kernel on lanes: `Kernel::w_dw_over_r` with the same constants
/// (recovered exactly from the kernel: alpha = W(0), 1/h as `Kernel::new`
/// computes it) and both branches computed and selected.
#[derive(Clone, Copy)]
pub struct LaneKernel {
    kind: KernelKind,
    alpha: f64,
    inv_h: f64,
    grad_coef: f64,
}

impl LaneKernel {
    pub fn new(k: &Kernel) -> Self {
        let alpha = k.w(0.0);
        let inv_h = 1.0 / k.h;
        let grad_coef = match k.kind {
            KernelKind::WendlandC2 => -5.0 * alpha * inv_h * inv_h,
            KernelKind::CubicSpline => alpha * inv_h * inv_h,
        };
        Self { kind: k.kind, alpha, inv_h, grad_coef }
    }

    /// (W(r), (dW/dr)/r) for r > 0.
    #[inline(always)]
    pub fn w_dw_over_r(&self, r: F4) -> (F4, F4) {
        let s = F4::splat;
        let q = r * s(self.inv_h);
        let zero = s(0.0);
        match self.kind {
            KernelKind::CubicSpline => {
                let w_in = s(self.alpha) * (s(1.0) - s(1.5) * q * q + s(0.75) * q * q * q);
                let g_in = s(self.grad_coef) * (s(-3.0) + s(2.25) * q);
                let t = s(2.0) - q;
                let w_out = s(self.alpha) * s(0.25) * t * t * t;
                let g_out = s(-self.alpha) * s(self.inv_h) * s(0.75) * t * t / r;
                let inner = q.lt(s(1.0));
                let outer = q.lt(s(2.0));
                (inner.select(w_in, outer.select(w_out, zero)), inner.select(g_in, outer.select(g_out, zero)))
            }
            KernelKind::WendlandC2 => {
                let t = s(1.0) - s(0.5) * q;
                let t2 = t * t;
                let w = s(self.alpha) * t2 * t2 * (s(2.0) * q + s(1.0));
                let g = s(self.grad_coef) * (t2 * t);
                let inside = q.lt(s(2.0));
                (inside.select(w, zero), inside.select(g, zero))
            }
        }
    }
}

/// The IIF force law F(R) on lanes (`surface_tension::force_law`).
#[inline(always)]
pub fn force_law(q: F4) -> F4 {
    let s = F4::splat;
    let f = s(1.0) - s(57.0 / 48.0) * q * q + s(45.0 / 96.0) * q * q * q;
    q.gt(s(2.0)).select(s(0.0), f)
}

/// One side of four pairs (`riemann::SideState` on lanes).
#[derive(Clone, Copy)]
pub struct SideLanes<const D: usize> {
    pub v: V4<D>,
    pub rho: F4,
    pub p: F4,
    pub c: F4,
    pub p_rho2: F4,
}

/// `riemann::PairFlux` on lanes.
pub struct PairFluxLanes<const D: usize> {
    pub cont: V4<D>,
    pub press: F4,
    pub work: V4<D>,
    pub xsph: V4<D>,
}

/// The flux of four fluid pairs at once, bitwise `Flux::pair` lane by lane.
pub trait LaneFlux<const D: usize>: Flux<D> {
    /// The fluid-rates loop runs on lanes with this flux. Measured
    /// (`fluid_rates::tests::pair_loop_timing`, 2D columns of 20 000
    /// particles, one thread): the Riemann pair, with its four to six
    /// divisions, takes 13-16% less time on lanes; the classic pair is
    /// too cheap for the batching to pay (27% more time with artificial
    /// viscosity alone, the same with every effect on).
    const LANES_PAY: bool;
    fn pair_lanes(&self, i: &SideLanes<D>, j: &SideLanes<D>, e_ij: &V4<D>, dp_static: F4) -> PairFluxLanes<D>;
}

impl<const D: usize> LaneFlux<D> for ClassicFlux {
    const LANES_PAY: bool = false;
    #[inline(always)]
    fn pair_lanes(&self, i: &SideLanes<D>, j: &SideLanes<D>, _e_ij: &V4<D>, _dp_static: F4) -> PairFluxLanes<D> {
        let v_ij = vsub(&i.v, &j.v);
        PairFluxLanes {
            cont: v_ij,
            press: i.p_rho2 + j.p_rho2,
            work: vscale(&v_ij, F4::splat(0.5)),
            xsph: vscale(&v_ij, F4::splat(-0.5)),
        }
    }
}

impl<const D: usize> LaneFlux<D> for RiemannFlux {
    const LANES_PAY: bool = true;
    /// `riemann::star_state_balanced` and `RiemannFlux::pair`.
    #[inline(always)]
    fn pair_lanes(&self, i: &SideLanes<D>, j: &SideLanes<D>, e_ij: &V4<D>, dp_static: F4) -> PairFluxLanes<D> {
        let s = F4::splat;
        let e_hat = vneg(e_ij);
        let (zi, zj) = (i.rho * i.c, j.rho * j.c);
        let inv_z = s(1.0) / (zi + zj);
        let u_l = dot(&i.v, &e_hat);
        let u_r = dot(&j.v, &e_hat);
        let dp = i.p - j.p - dp_static;
        let phi = match self.eta {
            None => s(1.0),
            Some(eta) => (s(eta) * (u_l - u_r).max(s(0.0)) / (s(0.5) * (i.c + j.c))).min(s(1.0)),
        };
        let p_star = (zj * i.p + zi * j.p) * inv_z + phi * zi * zj * (u_l - u_r) * inv_z;
        let v_bar: V4<D> = std::array::from_fn(|a| (i.v[a] * zi + j.v[a] * zj) * inv_z);
        let v_star = vadd(&v_bar, &vscale(&e_hat, dp * inv_z));
        let dv = vsub(&i.v, &v_star);
        PairFluxLanes { cont: vscale(&dv, s(2.0)), press: s(2.0) * p_star / (i.rho * j.rho), work: dv, xsph: vneg(&dv) }
    }
}

/// `viscosity::morris_factor` on lanes.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn morris_factor<const D: usize>(
    mu_sum: f64,
    x_ij: &V4<D>,
    grad_w: &V4<D>,
    rho_i: F4,
    rho_j: F4,
    r2: F4,
    h: f64,
) -> F4 {
    let s = F4::splat;
    s(mu_sum) * dot(x_ij, grad_w) / (rho_i * rho_j * (r2 + s(0.01 * h * h)))
}

/// `viscosity::monaghan_cleary_factor` on lanes.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn monaghan_cleary_factor<const D: usize>(
    mu_sum: f64,
    v_ij: &V4<D>,
    x_ij: &V4<D>,
    rho_i: F4,
    rho_j: F4,
    r2: F4,
    h: f64,
) -> F4 {
    let s = F4::splat;
    s(D as f64 + 2.0) * s(mu_sum) * dot(v_ij, x_ij) / (rho_i * rho_j * (r2 + s(0.01 * h * h)))
}

/// `viscosity::monaghan_pi` on lanes.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn monaghan_pi<const D: usize>(
    alpha: f64,
    beta: f64,
    v_ij: &V4<D>,
    x_ij: &V4<D>,
    r2: F4,
    h: f64,
    c_mean: F4,
    rho_mean: F4,
) -> F4 {
    let s = F4::splat;
    let vx = dot(v_ij, x_ij);
    let mu = s(h) * vx / (r2 + s(0.01 * h * h));
    let pi = (s(-alpha) * c_mean * mu + s(beta) * mu * mu) / rho_mean;
    vx.ge(s(0.0)).select(s(0.0), pi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::particles::Vector;
    use crate::physics::riemann::SideState;
    use crate::physics::viscosity;

    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> f64 {
            self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
        fn range(&mut self, a: f64, b: f64) -> f64 {
            a + (b - a) * self.next()
        }
    }

    fn lane<const D: usize>(v: &[Vector<D>; LANES]) -> V4<D> {
        std::array::from_fn(|a| F4(std::array::from_fn(|l| v[l][a])))
    }
    fn f4(v: [f64; LANES]) -> F4 {
        F4(v)
    }
    fn same(a: f64, b: f64) -> bool {
        a.to_bits() == b.to_bits()
    }

    #[test]
    fn lane_kernel_is_bitwise_the_kernel() {
        for kind in [KernelKind::CubicSpline, KernelKind::WendlandC2] {
            for dim in [2, 3] {
                for h in [1.3e-4, 0.0123, 0.7] {
                    let k = Kernel::new(kind, h, dim);
                    let lk = LaneKernel::new(&k);
                    let mut rng = Rng(11);
                    for step in 0..4000 {
                        // a dense sweep through and around both branches and the support
                        let r: [f64; LANES] = std::array::from_fn(|l| {
                            if step % 2 == 0 {
                                (step * LANES + l) as f64 / (4000 * LANES) as f64 * 2.2 * h
                            } else {
                                rng.range(1e-9, 2.05) * h
                            }
                        });
                        let (w, g) = lk.w_dw_over_r(f4(r));
                        for l in 0..LANES {
                            let (ws, gs) = k.w_dw_over_r(r[l]);
                            assert!(same(w.0[l], ws) && same(g.0[l], gs), "{kind:?} {dim}D h={h} r={}", r[l]);
                        }
                    }
                    // exactly at 1 h and 2 h
                    let r = [h, 2.0 * h, 2.0 * h * (1.0 - 1e-16), h * (1.0 + 1e-16)];
                    let (w, g) = lk.w_dw_over_r(f4(r));
                    for l in 0..LANES {
                        let (ws, gs) = k.w_dw_over_r(r[l]);
                        assert!(same(w.0[l], ws) && same(g.0[l], gs));
                    }
                }
            }
        }
    }

    #[test]
    fn lane_force_law_is_bitwise_the_force_law() {
        let mut rng = Rng(5);
        for _ in 0..20000 {
            let q: [f64; LANES] = std::array::from_fn(|_| rng.range(0.0, 2.3));
            let f = force_law(f4(q));
            for l in 0..LANES {
                assert!(same(f.0[l], crate::physics::surface_tension::force_law(q[l])));
            }
        }
        let q = [2.0, 2.0 * (1.0 + f64::EPSILON), 4.0 / 3.0, 0.0];
        let f = force_law(f4(q));
        for l in 0..LANES {
            assert!(same(f.0[l], crate::physics::surface_tension::force_law(q[l])));
        }
    }

    fn sides<const D: usize>(rng: &mut Rng) -> ([SideState<D>; LANES], [SideState<D>; LANES], [Vector<D>; LANES]) {
        let st = |rng: &mut Rng| {
            let v = Vector::<D>::from_fn(|_, _| rng.range(-3.0, 3.0));
            let rho = rng.range(950.0, 1060.0);
            let c = rng.range(20.0, 90.0);
            let p = rng.range(-3e3, 3e4);
            SideState::new(v, rho, p, c)
        };
        let a: [SideState<D>; LANES] = std::array::from_fn(|_| st(rng));
        let b: [SideState<D>; LANES] = std::array::from_fn(|_| st(rng));
        let e: [Vector<D>; LANES] = std::array::from_fn(|_| {
            let x = Vector::<D>::from_fn(|_, _| rng.range(-1.0, 1.0));
            let r = x.norm_squared().sqrt();
            x / r
        });
        (a, b, e)
    }

    fn side_lanes<const D: usize>(s: &[SideState<D>; LANES]) -> SideLanes<D> {
        SideLanes {
            v: lane(&std::array::from_fn(|l| s[l].v)),
            rho: F4(std::array::from_fn(|l| s[l].rho)),
            p: F4(std::array::from_fn(|l| s[l].p)),
            c: F4(std::array::from_fn(|l| s[l].c)),
            p_rho2: F4(std::array::from_fn(|l| s[l].p_rho2)),
        }
    }

    fn check_flux<const D: usize, F: LaneFlux<D>>(flux: F, seed: u64) {
        let mut rng = Rng(seed);
        for n in 0..3000 {
            let (a, b, e) = sides::<D>(&mut rng);
            // equal velocities along e on some lanes (the limiter's max(0) at 0)
            let mut b = b;
            if n % 5 == 0 {
                b[0].v = a[0].v;
            }
            let dps: [f64; LANES] = std::array::from_fn(|l| if l == 1 { 0.0 } else { rng.range(-50.0, 50.0) });
            let fl = flux.pair_lanes(&side_lanes(&a), &side_lanes(&b), &lane(&e), F4(dps));
            for l in 0..LANES {
                let want = flux.pair(&a[l], &b[l], &e[l], dps[l]);
                assert!(same(fl.press.0[l], want.press), "press");
                for k in 0..D {
                    assert!(same(fl.cont[k].0[l], want.cont[k]), "cont");
                    assert!(same(fl.work[k].0[l], want.work[k]), "work");
                    assert!(same(fl.xsph[k].0[l], want.xsph[k]), "xsph");
                }
            }
        }
    }

    #[test]
    fn lane_fluxes_are_bitwise_the_fluxes() {
        check_flux::<2, _>(ClassicFlux, 1);
        check_flux::<3, _>(ClassicFlux, 2);
        for eta in [None, Some(3.0), Some(0.2)] {
            check_flux::<2, _>(RiemannFlux { eta }, 3);
            check_flux::<3, _>(RiemannFlux { eta }, 4);
        }
    }

    fn check_viscosity<const D: usize>(seed: u64) {
        let mut rng = Rng(seed);
        let h = 1.3e-4;
        for n in 0..3000 {
            let x: [Vector<D>; LANES] =
                std::array::from_fn(|_| Vector::<D>::from_fn(|_, _| rng.range(-2.6e-4, 2.6e-4)));
            let mut v: [Vector<D>; LANES] = std::array::from_fn(|_| Vector::<D>::from_fn(|_, _| rng.range(-3.0, 3.0)));
            if n % 7 == 0 {
                v[2] = Vector::<D>::zeros();
            }
            let g: [Vector<D>; LANES] = std::array::from_fn(|_| Vector::<D>::from_fn(|_, _| rng.range(-1e8, 1e8)));
            let r2: [f64; LANES] = std::array::from_fn(|l| x[l].norm_squared());
            let rho_i: [f64; LANES] = std::array::from_fn(|_| rng.range(950.0, 1060.0));
            let rho_j: [f64; LANES] = std::array::from_fn(|_| rng.range(950.0, 1060.0));
            let cm: [f64; LANES] = std::array::from_fn(|_| rng.range(10.0, 90.0));
            let (mu2, alpha, beta) = (2e-3, 0.1, 0.05);
            let m = morris_factor(mu2, &lane(&x), &lane(&g), F4(rho_i), F4(rho_j), F4(r2), h);
            let c = monaghan_cleary_factor(mu2, &lane(&v), &lane(&x), F4(rho_i), F4(rho_j), F4(r2), h);
            let p = monaghan_pi(alpha, beta, &lane(&v), &lane(&x), F4(r2), h, F4(cm), F4(rho_i));
            for l in 0..LANES {
                assert!(same(m.0[l], viscosity::morris_factor(mu2, &x[l], &g[l], rho_i[l], rho_j[l], r2[l], h)));
                assert!(same(
                    c.0[l],
                    viscosity::monaghan_cleary_factor(mu2, &v[l], &x[l], rho_i[l], rho_j[l], r2[l], h)
                ));
                assert!(same(p.0[l], viscosity::monaghan_pi(alpha, beta, &v[l], &x[l], r2[l], h, cm[l], rho_i[l])));
            }
        }
    }

    #[test]
    fn lane_viscous_terms_are_bitwise_the_viscous_terms() {
        check_viscosity::<2>(7);
        check_viscosity::<3>(8);
    }

    #[test]
    fn lane_products_follow_nalgebras_order() {
        let mut rng = Rng(9);
        for _ in 0..2000 {
            let m3 = crate::step::pipeline::Matrix::<3>::from_fn(|_, _| rng.range(-2.0, 2.0));
            let x3: [Vector<3>; LANES] = std::array::from_fn(|_| Vector::<3>::from_fn(|_, _| rng.range(-1e4, 1e4)));
            let m4: M4x<3> = std::array::from_fn(|r| std::array::from_fn(|c| F4::splat(m3[(r, c)])));
            let y = matvec(&m4, &lane(&x3));
            let d = dot(&lane(&x3), &lane(&x3));
            for l in 0..LANES {
                let want = m3 * x3[l];
                for k in 0..3 {
                    assert!(same(y[k].0[l], want[k]));
                }
                assert!(same(d.0[l], x3[l].norm_squared()));
            }
            let m2 = crate::step::pipeline::Matrix::<2>::from_fn(|_, _| rng.range(-2.0, 2.0));
            let x2: [Vector<2>; LANES] = std::array::from_fn(|_| Vector::<2>::from_fn(|_, _| rng.range(-1e4, 1e4)));
            let m4: M4x<2> = std::array::from_fn(|r| std::array::from_fn(|c| F4::splat(m2[(r, c)])));
            let y = matvec(&m4, &lane(&x2));
            for l in 0..LANES {
                let want = m2 * x2[l];
                for k in 0..2 {
                    assert!(same(y[k].0[l], want[k]));
                }
            }
        }
    }
}
