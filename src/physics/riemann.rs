//! Pair fluxes: the acoustic Riemann solver of the paper (eqs. 3-4,
//! docs/theory.md §4 and 5.1) and the classical WCSPH central flux
//! (section 5.4).
//!
//! The flux is a type parameter of the fluid-rates pass: the pair loop is
//! written once and the compiler produces one specialised loop per flux, so
//! choosing "classic" carries no Riemann code and vice versa.

use crate::particles::Vector;

/// The state of one side of a pair, as seen by the flux.
#[derive(Clone, Copy, Debug)]
pub struct SideState<const D: usize> {
    pub v: Vector<D>,
    pub rho: f64,
    pub p: f64,
    pub c: f64,
    /// p / rho^2, computed once per particle per evaluation (the classic
    /// pressure term would otherwise divide twice per pair).
    pub p_rho2: f64,
}

impl<const D: usize> SideState<D> {
    /// A state with its derived p / rho^2.
    #[inline(always)]
    pub fn new(v: Vector<D>, rho: f64, p: f64, c: f64) -> Self {
        Self { v, rho, p, c, p_rho2: p / (rho * rho) }
    }
}

/// What a pair contributes to the rates of particle i.
#[derive(Clone, Copy, Debug)]
pub struct PairFlux<const D: usize> {
    /// Continuity: d rho_i/dt += m_j * cont . grad~W
    pub cont: Vector<D>,
    /// Momentum: d v_i/dt -= m_j * press * grad_bar W (without Pi_ij)
    pub press: f64,
    /// Energy: d e_i/dt += m_j * (press + Pi) * work . grad_bar W
    pub work: Vector<D>,
    /// Velocity difference used by XSPH, (v* - v_i) for Riemann and
    /// (v_j - v_i)/2 for the classical form, so both enter as 2 eps sum V_j (.) W.
    pub xsph: Vector<D>,
}

/// A numerical flux between particle i (left) and j (right).
pub trait Flux<const D: usize>: Copy + Send + Sync {
    const NAME: &'static str;
    /// `e_ij` is the unit vector from j to i. `dp_static` is the part of
    /// p_i - p_j that hydrostatic equilibrium explains (rho g . x_ij, or 0),
    /// which the Riemann flux must not diffuse.
    fn pair(&self, i: &SideState<D>, j: &SideState<D>, e_ij: &Vector<D>, dp_static: f64) -> PairFlux<D>;
    /// Whether [`Flux::wall_side_velocity`] reads the wall normal (the
    /// pair loop computes it only then).
    const MIRRORS_WALL_VELOCITY: bool;
    /// The velocity a fixed wall particle presents to fluid particle i;
    /// `n_wall` is the unit normal of the wall i sees (out of the wall),
    /// None where it is not defined.
    fn wall_side_velocity(&self, v_i: &Vector<D>, n_wall: Option<&Vector<D>>) -> Vector<D>;
    /// Only the `xsph` field of [`Flux::pair`] (the XSPH pass needs nothing
    /// else); fluxes override it to skip the rest of the pair state.
    #[inline(always)]
    fn xsph_velocity(&self, i: &SideState<D>, j: &SideState<D>, e_ij: &Vector<D>, dp_static: f64) -> Vector<D> {
        self.pair(i, j, e_ij, dp_static).xsph
    }
    /// The weight omega_ij of v_j in the velocity-linear part of `xsph`:
    /// `xsph` = omega_ij (v_j - v_i) + (terms without velocities).
    fn xsph_weight(&self, i: &SideState<D>, j: &SideState<D>) -> f64;
}

/// Classical WCSPH: continuity sum m_j v_ij . grad W and the symmetric
/// pressure term p_i/rho_i^2 + p_j/rho_j^2.
#[derive(Clone, Copy, Debug, Default)]
pub struct ClassicFlux;

impl<const D: usize> Flux<D> for ClassicFlux {
    const NAME: &'static str = "classic";
    const MIRRORS_WALL_VELOCITY: bool = false;
    #[inline(always)]
    fn pair(&self, i: &SideState<D>, j: &SideState<D>, _e_ij: &Vector<D>, _dp_static: f64) -> PairFlux<D> {
        let v_ij = i.v - j.v;
        PairFlux { cont: v_ij, press: i.p_rho2 + j.p_rho2, work: v_ij * 0.5, xsph: v_ij * -0.5 }
    }
    #[inline(always)]
    fn wall_side_velocity(&self, _v_i: &Vector<D>, _n_wall: Option<&Vector<D>>) -> Vector<D> {
        // the wall's own velocity (fixed walls: zero)
        Vector::<D>::zeros()
    }
    #[inline(always)]
    fn xsph_weight(&self, _i: &SideState<D>, _j: &SideState<D>) -> f64 {
        0.5
    }
}

/// The star state of the linearised acoustic Riemann problem (section 4).
#[derive(Clone, Copy, Debug)]
pub struct StarState<const D: usize> {
    pub u_star: f64,
    pub p_star: f64,
    pub v_star: Vector<D>,
}

/// Solve the acoustic Riemann problem along e_hat = -e_ij (from i to j).
/// `eta` = None is the full solver (phi = 1); Some(eta) the low-dissipation
/// limiter.
#[inline(always)]
pub fn star_state<const D: usize>(
    i: &SideState<D>,
    j: &SideState<D>,
    e_ij: &Vector<D>,
    eta: Option<f64>,
) -> StarState<D> {
    star_state_balanced(i, j, e_ij, eta, 0.0)
}

/// As [`star_state`], with the hydrostatic part `dp_static` of p_i - p_j
/// removed from the pressure-driven terms of U* and v* (the star velocity's
/// density-diffusion part). Without this, the diffusion term of eq. 5.1 acts
/// on the hydrostatic pressure gradient wherever the kernel support is
/// truncated and the free surface of still water creeps upwards; with it
/// still water is an exact steady state of the scheme ("well-balanced").
/// Departure from the paper, described in docs/theory.md §4.
#[inline(always)]
pub fn star_state_balanced<const D: usize>(
    i: &SideState<D>,
    j: &SideState<D>,
    e_ij: &Vector<D>,
    eta: Option<f64>,
    dp_static: f64,
) -> StarState<D> {
    let e_hat = -e_ij;
    let (zi, zj) = (i.rho * i.c, j.rho * j.c);
    let inv_z = 1.0 / (zi + zj);
    let u_l = i.v.dot(&e_hat);
    let u_r = j.v.dot(&e_hat);
    let dp = i.p - j.p - dp_static;
    let u_star = (zi * u_l + zj * u_r + dp) * inv_z;
    let phi = match eta {
        None => 1.0,
        // ZHA 2017: dissipation only in compression (U_L > U_R)
        Some(eta) => (eta * (u_l - u_r).max(0.0) / (0.5 * (i.c + j.c))).min(1.0),
    };
    let p_star = (zj * i.p + zi * j.p) * inv_z + phi * zi * zj * (u_l - u_r) * inv_z;
    let v_bar = (i.v * zi + j.v * zj) * inv_z;
    let v_star = v_bar + e_hat * (dp * inv_z);
    StarState { u_star, p_star, v_star }
}

/// The limiter's eta for the full solver's dissipation in compression and
/// none in expansion: with it phi = min(eta max(U_L - U_R, 0) / c, 1) is 1
/// for every compressive pair and 0 otherwise (`riemann_reconstruction`).
pub const COMPRESSION_ONLY_ETA: f64 = f64::MAX;

/// Riemann-SPH flux (eqs. 5.1-5.4), full (`eta = None`) or limited.
#[derive(Clone, Copy, Debug)]
pub struct RiemannFlux {
    pub eta: Option<f64>,
}

impl<const D: usize> Flux<D> for RiemannFlux {
    const NAME: &'static str = "riemann";
    const MIRRORS_WALL_VELOCITY: bool = true;
    #[inline(always)]
    fn pair(&self, i: &SideState<D>, j: &SideState<D>, e_ij: &Vector<D>, dp_static: f64) -> PairFlux<D> {
        let s = star_state_balanced(i, j, e_ij, self.eta, dp_static);
        let dv = i.v - s.v_star;
        PairFlux { cont: dv * 2.0, press: 2.0 * s.p_star / (i.rho * j.rho), work: dv, xsph: -dv }
    }
    #[inline(always)]
    fn wall_side_velocity(&self, v_i: &Vector<D>, n_wall: Option<&Vector<D>>) -> Vector<D> {
        // The mirror state of a fixed wall reverses the velocity along the
        // wall normal only (v_R = v_i - 2 (v_i . n) n, docs/theory.md §8):
        // the Riemann problem of a pair then sees no jump in the velocity
        // along the wall. Reversing all of v_i would make a flow along the
        // wall a jump that the solver dissipates at rho c0 |v|: a wall
        // friction that grows with c0 and, under the limiter (which keeps
        // only the compressive pairs ahead), a lift off the wall. Without a
        // normal (`wall_mirror="full"`, or i between two facing walls) the
        // whole velocity is mirrored.
        match n_wall {
            Some(n) => v_i - n * (2.0 * v_i.dot(n)),
            None => -v_i,
        }
    }
    #[inline(always)]
    fn xsph_velocity(&self, i: &SideState<D>, j: &SideState<D>, e_ij: &Vector<D>, dp_static: f64) -> Vector<D> {
        // v* - v_i with the operations of `star_state_balanced`, so the
        // result is bitwise that of `pair(..).xsph`, without P*, U* and
        // the limiter
        let e_hat = -e_ij;
        let (zi, zj) = (i.rho * i.c, j.rho * j.c);
        let inv_z = 1.0 / (zi + zj);
        let dp = i.p - j.p - dp_static;
        let v_bar = (i.v * zi + j.v * zj) * inv_z;
        let v_star = v_bar + e_hat * (dp * inv_z);
        -(i.v - v_star)
    }
    #[inline(always)]
    fn xsph_weight(&self, i: &SideState<D>, j: &SideState<D>) -> f64 {
        // v* - v_i = Z_j (v_j - v_i)/(Z_i + Z_j) + (pressure term along e)
        let (zi, zj) = (i.rho * i.c, j.rho * j.c);
        zj / (zi + zj)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    type V = Vector<2>;

    fn st(v: V, rho: f64, p: f64, c: f64) -> SideState<2> {
        SideState::new(v, rho, p, c)
    }

    /// The XSPH pass's shortcut gives bitwise the `xsph` field of the full
    /// pair flux (the pass relies on it to keep its results unchanged).
    #[test]
    fn xsph_velocity_is_bitwise_the_pair_fluxs_xsph() {
        let a = st(V::new(0.3, -0.2), 1000.0, 250.0, 20.0);
        let b = st(V::new(-0.1, 0.5), 1010.3, 900.7, 21.1);
        let e = V::new(0.6, 0.8);
        for eta in [None, Some(3.0)] {
            let f = RiemannFlux { eta };
            for dp_static in [0.0, 17.25] {
                let full = Flux::<2>::pair(&f, &a, &b, &e, dp_static).xsph;
                let fast = Flux::<2>::xsph_velocity(&f, &a, &b, &e, dp_static);
                assert_eq!([full.x.to_bits(), full.y.to_bits()], [fast.x.to_bits(), fast.y.to_bits()]);
            }
        }
        let full = Flux::<2>::pair(&ClassicFlux, &a, &b, &e, 0.0).xsph;
        assert_eq!(full, Flux::<2>::xsph_velocity(&ClassicFlux, &a, &b, &e, 0.0));
    }

    #[test]
    fn equal_states_give_the_state_itself() {
        let a = st(V::new(0.3, -0.2), 1000.0, 250.0, 20.0);
        let e = V::new(0.6, 0.8);
        for eta in [None, Some(3.0)] {
            let s = star_state(&a, &a, &e, eta);
            assert!((s.u_star - a.v.dot(&-e)).abs() < 1e-14);
            assert!((s.p_star - a.p).abs() < 1e-10);
            assert!((s.v_star - a.v).norm() < 1e-14);
        }
    }

    #[test]
    fn swapping_sides_leaves_the_star_state_unchanged() {
        let a = st(V::new(0.3, -0.2), 1000.0, 250.0, 20.0);
        let b = st(V::new(-0.1, 0.5), 1010.0, 900.0, 21.0);
        let e = V::new(0.6, 0.8);
        for eta in [None, Some(3.0)] {
            let s1 = star_state(&a, &b, &e, eta);
            let s2 = star_state(&b, &a, &-e, eta);
            // U* is a component along e_hat, which flips: its sign flips.
            assert!((s1.u_star + s2.u_star).abs() < 1e-13);
            assert!((s1.p_star - s2.p_star).abs() < 1e-9);
            assert!((s1.v_star - s2.v_star).norm() < 1e-13);
        }
    }

    #[test]
    fn equal_pressure_and_impedance_give_mean_velocity() {
        let a = st(V::new(1.0, 0.0), 1000.0, 50.0, 20.0);
        let b = st(V::new(-0.5, 0.2), 1000.0, 50.0, 20.0);
        let e = V::new(-1.0, 0.0);
        let s = star_state(&a, &b, &e, None);
        let e_hat = -e;
        assert!((s.u_star - 0.5 * (a.v + b.v).dot(&e_hat)).abs() < 1e-14);
        assert!((s.v_star - 0.5 * (a.v + b.v)).norm() < 1e-14);
    }

    #[test]
    fn limiter_vanishes_in_expansion_and_is_one_in_strong_compression() {
        // i at x=0, j at x=1: e_hat = +x. Expansion: U_L < U_R.
        let e = V::new(-1.0, 0.0);
        let i = st(V::new(-0.1, 0.0), 1000.0, 0.0, 20.0);
        let j = st(V::new(0.1, 0.0), 1000.0, 0.0, 20.0);
        let s = star_state(&i, &j, &e, Some(3.0));
        assert_eq!(s.p_star, 0.0);
        let full = star_state(&i, &j, &e, None);
        assert!(full.p_star < 0.0, "full solver is dissipative in expansion too");
        // compression: U_L - U_R = 20 m/s = c, eta*1 > 1 => phi = 1
        let i = st(V::new(10.0, 0.0), 1000.0, 0.0, 20.0);
        let j = st(V::new(-10.0, 0.0), 1000.0, 0.0, 20.0);
        let lim = star_state(&i, &j, &e, Some(3.0));
        let full = star_state(&i, &j, &e, None);
        assert!((lim.p_star - full.p_star).abs() < 1e-9 && lim.p_star > 0.0);
    }

    /// The wall mirror reverses the normal velocity only: a particle sliding
    /// along the wall meets no velocity jump (its pair with a wall particle
    /// ahead adds no dissipative pressure under either solver), one moving
    /// into the wall meets the full jump, and without a normal the whole
    /// velocity is mirrored.
    #[test]
    fn wall_mirror_reverses_the_normal_velocity_only() {
        let f = RiemannFlux { eta: Some(3.0) };
        let n = V::new(0.0, 1.0);
        let slide = V::new(2.0, 0.0);
        assert_eq!(f.wall_side_velocity(&slide, Some(&n)), slide);
        let into = V::new(0.5, -1.0);
        assert_eq!(f.wall_side_velocity(&into, Some(&n)), V::new(0.5, 1.0));
        assert_eq!(f.wall_side_velocity(&into, None), -into);
        // a wall particle ahead and below: e_ij points from it to i
        let e = V::new(-0.6, 0.8);
        let i = st(slide, 1000.0, 0.0, 20.0);
        for eta in [None, Some(3.0)] {
            let fl = RiemannFlux { eta };
            let w = st(fl.wall_side_velocity(&slide, Some(&n)), 1000.0, 0.0, 20.0);
            assert!(star_state(&i, &w, &e, eta).p_star.abs() < 1e-12);
            let full = st(-slide, 1000.0, 0.0, 20.0);
            assert!(star_state(&i, &full, &e, eta).p_star > 1e3);
        }
    }
}
