//! Viscous pair terms: Morris, Fox & Zhu 1997 laminar viscosity and
//! Monaghan 1992 artificial viscosity (docs/theory.md §5.1).

use crate::particles::Vector;

/// Morris factor K_ij such that a_i += m_j K_ij v_ij and
/// de_i -= 1/2 m_j K_ij |v_ij|^2. `mu_sum` = mu_i + mu_j.
#[inline(always)]
pub fn morris_factor<const D: usize>(
    mu_sum: f64,
    x_ij: &Vector<D>,
    grad_w: &Vector<D>,
    rho_i: f64,
    rho_j: f64,
    r2: f64,
    h: f64,
) -> f64 {
    mu_sum * x_ij.dot(grad_w) / (rho_i * rho_j * (r2 + 0.01 * h * h))
}

/// Monaghan Pi_ij, nonzero only for approaching pairs.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn monaghan_pi<const D: usize>(
    alpha: f64,
    beta: f64,
    v_ij: &Vector<D>,
    x_ij: &Vector<D>,
    r2: f64,
    h: f64,
    c_mean: f64,
    rho_mean: f64,
) -> f64 {
    let vx = v_ij.dot(x_ij);
    if vx >= 0.0 {
        return 0.0;
    }
    let mu = h * vx / (r2 + 0.01 * h * h);
    (-alpha * c_mean * mu + beta * mu * mu) / rho_mean
}
