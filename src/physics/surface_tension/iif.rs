//! Inter-particle interaction force (IIF) surface tension, the paper's
//! eqs. 15-16 (docs/theory.md, "IIF").
//!
//! f_ij = s_ij F(r_ij/h) e_ij with F(R) = 1 - 57/48 R^2 + 45/96 R^3 on
//! R <= 2: repulsive below R = 4/3, attractive up to the cut-off 2h. The
//! strengths are chosen from the physical sigma and contact angle
//! (`strengths`), so a user never hand-tunes s.

use crate::error::SimError;
use crate::numerics::kernel::KernelKind;
use crate::particles::Vector;
use crate::step::pipeline::{Access, Context, Fields, Pass};
use rayon::prelude::*;

/// The force law F(R).
#[inline(always)]
pub fn force_law(r_over_h: f64) -> f64 {
    let q = r_over_h;
    if q > 2.0 {
        0.0
    } else {
        1.0 - (57.0 / 48.0) * q * q + (45.0 / 96.0) * q * q * q
    }
}

/// Pair potential phi(R) = int_R^2 F, so that u_ij = s h phi(R) and
/// f = -du/dr.
#[inline]
pub fn potential(r_over_h: f64) -> f64 {
    let q = r_over_h;
    if q >= 2.0 {
        0.0
    } else {
        17.0 / 24.0 - (q - (19.0 / 48.0) * q.powi(3) + (15.0 / 128.0) * q.powi(4))
    }
}

/// Mean-field first guess s0 for sigma (docs/theory.md §7.2).
pub fn mean_field_strength(sigma: f64, dx: f64, h: f64, dim: usize) -> f64 {
    let ratio = dx / h;
    if dim == 2 {
        31.5 * sigma * ratio.powi(4)
    } else {
        280.0 / (11.0 * std::f64::consts::PI) * sigma * dx * ratio.powi(5)
    }
}

/// Calibration factor kappa = s / s0 of a measured (kernel, dim, h/dx)
/// combination, or None if that combination was never measured; the
/// caller then warns and uses the mean field (kappa = 1). The factors come
/// from `scripts/calibrate_iif.py` (Laplace fit of static drops).
pub fn calibration_factor(kernel: KernelKind, dim: usize, h_over_dx: f64) -> Option<f64> {
    CALIBRATION
        .iter()
        .find(|&&(k, d, hr, _, _)| k == kernel && d == dim && (hr - h_over_dx).abs() < 1e-9)
        .map(|&(_, _, _, kappa, _)| kappa)
}

/// (kernel, dim, h/dx, kappa, measured Laplace slope / sigma at kappa = 1).
/// The measured slope of eq. 16 at h is negative in every combination, so
/// no kappa > 0 can calibrate it: the paper's model keeps the mean-field
/// strength (kappa = 1) and the measured slope is recorded beside it
/// (docs/calibration.md).
pub const CALIBRATION: &[(KernelKind, usize, f64, f64, f64)] = &[
    (KernelKind::CubicSpline, 2, 1.3, 1.0, -8.2),
    (KernelKind::WendlandC2, 2, 1.3, 1.0, -8.2),
    (KernelKind::CubicSpline, 3, 1.3, 1.0, -1.6),
    (KernelKind::WendlandC2, 3, 1.3, 1.0, -1.6),
];

/// Contact-angle calibration: measured (s_fw/s_ff, theta in degrees)
/// pairs from sessile drops (docs/theory.md §11.6), theta decreasing. Empty
/// means the mean-field law cos(theta) = 2 s_fw/s_ff - 1 is used.
pub const CONTACT_ANGLE_TABLE: &[(f64, f64)] = &[];

/// s_fw / s_ff for a requested equilibrium contact angle (degrees).
pub fn wall_ratio_for_angle(theta_deg: f64) -> f64 {
    let t = CONTACT_ANGLE_TABLE;
    if t.len() >= 2 {
        // piecewise-linear inverse of theta(ratio), clamped to the table
        for w in t.windows(2) {
            let ((r0, t0), (r1, t1)) = (w[0], w[1]);
            if (theta_deg <= t0 && theta_deg >= t1) || (theta_deg >= t0 && theta_deg <= t1) {
                let f = if (t1 - t0).abs() > 0.0 { (theta_deg - t0) / (t1 - t0) } else { 0.0 };
                return r0 + f * (r1 - r0);
            }
        }
        return if theta_deg > t[0].1 { t[0].0 } else { t[t.len() - 1].0 };
    }
    0.5 * (1.0 + theta_deg.to_radians().cos())
}

/// The IIF pass: adds sum_j f_ij / m_i to the acceleration, and writes
/// each fluid particle's virial pressure p_vir,i = sum_j x_ij . f_ij /
/// (2 D V_i), the bulk stress the pair force carries (positive when the
/// pairs push apart).
pub struct IifPass {
    /// It also writes the conservative force for the energy-consistent
    /// XSPH (only for `access`; `run` follows the field's allocation).
    pub conservative: bool,
}

impl<const D: usize> Pass<D> for IifPass {
    fn name(&self) -> &'static str {
        "surface_tension"
    }
    fn effects(&self) -> Vec<&'static str> {
        vec!["surface_tension", "virial_pressure"]
    }
    fn access(&self) -> Access {
        Access {
            reads: Fields::FLUID_STATE | Fields::NEIGHBOURS,
            writes: Fields::VIRIAL_PRESSURE | Fields::CONSERVATIVE.when(self.conservative),
            adds: Fields::ACC,
            overrides: Fields::NONE,
        }
    }
    fn run(&mut self, ctx: &mut Context<D>) -> Result<(), SimError> {
        let nf = ctx.particles.n_fluid();
        let p = &ctx.particles;
        let nl = &ctx.neighbours;
        let inv_h = 1.0 / ctx.kernel.h;
        let (s_ff, s_fw) = (ctx.params.s_ff, ctx.params.s_fw);
        let min_r = 1e-6 * ctx.kernel.h;
        let force_on = |i: usize| {
            let xi = p.positions()[i];
            let mut f = Vector::<D>::zeros();
            let mut virial = 0.0;
            for &j in nl.fluid_fluid.row(i) {
                let x_ij = nl.domain.displacement(&xi, &p.positions()[j as usize]);
                let r = x_ij.norm();
                if r > min_r {
                    let s = s_ff * force_law(r * inv_h);
                    f += x_ij * (s / r);
                    virial += s * r;
                }
            }
            if s_fw != 0.0 {
                for &w in nl.fluid_wall.row(i) {
                    let x_ij = nl.domain.displacement(&xi, &p.positions()[w as usize]);
                    let r = x_ij.norm();
                    if r > min_r {
                        let s = s_fw * force_law(r * inv_h);
                        f += x_ij * (s / r);
                        virial += s * r;
                    }
                }
            }
            (f, virial)
        };
        let virial_scale = 1.0 / (2.0 * D as f64);
        let rates = &mut ctx.rates;
        let virial = &mut ctx.virial_pressure;
        if rates.conservative.is_empty() {
            rates.acc[..nf]
                .par_iter_mut()
                .zip(&mut virial[..nf])
                .with_min_len(crate::MIN_PAR_LEN)
                .enumerate()
                .for_each(|(i, (a, pv))| {
                    let (f, v) = force_on(i);
                    *a += f / p.masses()[i];
                    *pv = v * virial_scale * p.densities()[i] / p.masses()[i];
                });
        } else {
            // the energy-consistent XSPH pass needs the conservative force
            // F_i = f_i + m_i g on its own
            let g = ctx.params.gravity;
            rates.acc[..nf]
                .par_iter_mut()
                .zip(&mut rates.conservative[..nf])
                .zip(&mut virial[..nf])
                .with_min_len(crate::MIN_PAR_LEN)
                .enumerate()
                .for_each(|(i, ((a, c), pv))| {
                    let (f, v) = force_on(i);
                    *a += f / p.masses()[i];
                    *c = f + g * p.masses()[i];
                    *pv = v * virial_scale * p.densities()[i] / p.masses()[i];
                });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn force_law_shape() {
        assert!((force_law(0.0) - 1.0).abs() < 1e-15);
        assert!(force_law(4.0 / 3.0).abs() < 1e-14, "zero crossing at 4/3");
        assert!(force_law(1.3) > 0.0 && force_law(1.4) < 0.0);
        assert!(force_law(2.0).abs() < 1e-14, "zero at the cut-off");
        assert_eq!(force_law(2.0001), 0.0);
        // minimum at R = 76/45 with F = -0.12905
        let rmin = 76.0 / 45.0;
        let fmin = force_law(rmin);
        assert!((fmin + 0.12905).abs() < 1e-5, "{fmin}");
        for d in [-1e-3, 1e-3] {
            assert!(force_law(rmin + d) > fmin);
        }
        // potential: -d phi/dR = F
        for k in 1..40 {
            let q = k as f64 * 0.05;
            let e = 1e-6;
            let dphi = (potential(q + e) - potential(q - e)) / (2.0 * e);
            assert!((dphi + force_law(q)).abs() < 1e-8);
        }
        assert!(potential(2.0).abs() < 1e-14);
    }

    #[test]
    fn pair_force_is_antisymmetric() {
        let xi = Vector::<2>::new(0.3, 0.1);
        let xj = Vector::<2>::new(0.1, 0.25);
        let h = 0.2;
        let f = |a: Vector<2>, b: Vector<2>| {
            let d = a - b;
            let r = d.norm();
            d * (force_law(r / h) / r)
        };
        assert!((f(xi, xj) + f(xj, xi)).norm() < 1e-15);
    }

    #[test]
    fn mean_field_strength_matches_spec() {
        // 2D, h = 1.3 dx: s = 11.03 sigma
        let s = mean_field_strength(1.0, 1e-4, 1.3e-4, 2);
        assert!((s - 11.03).abs() < 0.01, "{s}");
        // 3D: s = 2.182 sigma dx
        let s3 = mean_field_strength(1.0, 1.0, 1.3, 3);
        assert!((s3 - 2.182).abs() < 0.001, "{s3}");
        assert!((wall_ratio_for_angle(90.0) - 0.5).abs() < 1e-12);
    }
}
