//! Viscous pair terms: the laminar viscosity in the form of Morris, Fox &
//! Zhu 1997 or of Monaghan 2005 / Cleary 1998 / Español & Revenga 2003, and
//! Monaghan 1992 artificial viscosity (docs/theory.md §5.1).

use crate::particles::Vector;

/// Which discrete form of the laminar viscous force a scene uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ViscosityModel {
    /// Morris, Fox & Zhu 1997: approximates mu lap(u) pair by pair along
    /// v_ij. It dissipates mu |grad u|_F^2, which for a pure strain is half of
    /// the physical 2 mu e:e, and vanishes for a potential flow: a drop's
    /// irrotational oscillation is damped far too little.
    Morris,
    /// Monaghan 2005 / Cleary 1998 / Español & Revenga 2003: the pair force
    /// along x_ij, proportional to v_ij . x_ij. It dissipates 2 mu e:e (plus a
    /// bulk term in div u), so a potential flow is damped as in the
    /// Navier-Stokes equations.
    MonaghanCleary,
}

impl ViscosityModel {
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "morris" => Some(Self::Morris),
            "monaghan_cleary" => Some(Self::MonaghanCleary),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::Morris => "morris",
            Self::MonaghanCleary => "monaghan_cleary",
        }
    }
}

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

/// Monaghan-Cleary factor C_ij such that a_i += m_j C_ij grad_i W_ij and
/// de_i -= 1/2 m_j C_ij (v_ij . grad_i W_ij) (>= 0: C_ij has the sign of
/// v_ij . x_ij and grad_i W_ij = x_ij dW/dr / r points against x_ij).
/// `mu_sum` = mu_i + mu_j. C_ij = C_ji and grad_i W_ij = -grad_j W_ji, so
/// the pair force is antisymmetric and momentum is conserved exactly.
///
/// The factor D + 2 makes the second moment of the pair sum the viscous
/// operator: for a smooth field, 2 (D + 2) nu sum_j V_j (v_ij . x_ij) /
/// r^2 grad_i W_ij = nu (lap u + 2 grad div u) + O(h^2), i.e. nu lap u in
/// incompressible flow (docs/theory.md §5.1).
#[inline(always)]
pub fn monaghan_cleary_factor<const D: usize>(
    mu_sum: f64,
    v_ij: &Vector<D>,
    x_ij: &Vector<D>,
    rho_i: f64,
    rho_j: f64,
    r2: f64,
    h: f64,
) -> f64 {
    (D as f64 + 2.0) * mu_sum * v_ij.dot(x_ij) / (rho_i * rho_j * (r2 + 0.01 * h * h))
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
