//! Smoothing kernels with support 2h (docs/theory.md §2).
//!
//! Both kernels are written in terms of q = r/h with the dimension-dependent
//! normalisation alpha_D folded in once at construction, so the hot loops only
//! evaluate a polynomial.

/// Which kernel function a scene uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KernelKind {
    /// Cubic B-spline (Monaghan & Lattanzio 1985), the default.
    CubicSpline,
    /// Wendland C2, more robust against pairing.
    WendlandC2,
}

impl KernelKind {
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "cubic" | "cubic_spline" => Some(Self::CubicSpline),
            "wendland" | "wendland_c2" => Some(Self::WendlandC2),
            _ => None,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Self::CubicSpline => "cubic",
            Self::WendlandC2 => "wendland",
        }
    }
}

/// A kernel of fixed smoothing length `h` in dimension `dim`.
#[derive(Clone, Copy, Debug)]
pub struct Kernel {
    pub kind: KernelKind,
    pub h: f64,
    inv_h: f64,
    /// alpha_D, the normalisation including 1/h^D.
    alpha: f64,
    /// alpha_D / h^2 times the constant of (dW/dr)/r where it is a
    /// polynomial (Wendland: -5; cubic spline inner branch: 1), so the pair
    /// loops get the gradient factor without dividing by r.
    grad_coef: f64,
}

impl Kernel {
    pub fn new(kind: KernelKind, h: f64, dim: usize) -> Self {
        use std::f64::consts::PI;
        let alpha = match (kind, dim) {
            (KernelKind::CubicSpline, 2) => 10.0 / (7.0 * PI * h * h),
            (KernelKind::CubicSpline, 3) => 1.0 / (PI * h * h * h),
            (KernelKind::WendlandC2, 2) => 7.0 / (4.0 * PI * h * h),
            (KernelKind::WendlandC2, 3) => 21.0 / (16.0 * PI * h * h * h),
            _ => panic!("kernels exist for dimension 2 and 3 only, not {dim}"),
        };
        let inv_h = 1.0 / h;
        let grad_coef = match kind {
            KernelKind::WendlandC2 => -5.0 * alpha * inv_h * inv_h,
            KernelKind::CubicSpline => alpha * inv_h * inv_h,
        };
        Self { kind, h, inv_h, alpha, grad_coef }
    }

    /// Support radius 2h.
    #[inline]
    pub fn support(&self) -> f64 {
        2.0 * self.h
    }

    /// W(r).
    #[inline]
    pub fn w(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        match self.kind {
            KernelKind::CubicSpline => {
                if q < 1.0 {
                    self.alpha * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
                } else if q < 2.0 {
                    let t = 2.0 - q;
                    self.alpha * 0.25 * t * t * t
                } else {
                    0.0
                }
            }
            KernelKind::WendlandC2 => {
                if q < 2.0 {
                    let t = 1.0 - 0.5 * q;
                    let t2 = t * t;
                    self.alpha * t2 * t2 * (2.0 * q + 1.0)
                } else {
                    0.0
                }
            }
        }
    }

    /// dW/dr (<= 0).
    #[inline]
    pub fn dw(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        let a = self.alpha * self.inv_h;
        match self.kind {
            KernelKind::CubicSpline => {
                if q < 1.0 {
                    a * (-3.0 * q + 2.25 * q * q)
                } else if q < 2.0 {
                    let t = 2.0 - q;
                    -a * 0.75 * t * t
                } else {
                    0.0
                }
            }
            KernelKind::WendlandC2 => {
                if q < 2.0 {
                    let t = 1.0 - 0.5 * q;
                    a * (-5.0 * q) * t * t * t
                } else {
                    0.0
                }
            }
        }
    }

    /// dW/dr divided by r, finite at r = 0 (both kernels have dW/dr ~ -c q).
    /// The gradient is then grad_i W_ij = x_ij * dw_over_r.
    #[inline]
    pub fn dw_over_r(&self, r: f64) -> f64 {
        self.w_dw_over_r(r).1
    }

    /// W(r) and (dW/dr)/r together. Performance: the fused pair loop needs
    /// both (artificial pressure, wall sums); they share the factor t^2 of
    /// the polynomial, and (dW/dr)/r is written out analytically (q/r = 1/h)
    /// so the pair costs no division. W is bitwise the value of [`Self::w`];
    /// (dW/dr)/r differs from dw(r)/r by rounding only.
    #[inline(always)]
    pub fn w_dw_over_r(&self, r: f64) -> (f64, f64) {
        let q = r * self.inv_h;
        match self.kind {
            KernelKind::CubicSpline => {
                if q < 1.0 {
                    (self.alpha * (1.0 - 1.5 * q * q + 0.75 * q * q * q), self.grad_coef * (-3.0 + 2.25 * q))
                } else if q < 2.0 {
                    let t = 2.0 - q;
                    (self.alpha * 0.25 * t * t * t, -self.alpha * self.inv_h * 0.75 * t * t / r)
                } else {
                    (0.0, 0.0)
                }
            }
            KernelKind::WendlandC2 => {
                if q < 2.0 {
                    let t = 1.0 - 0.5 * q;
                    let t2 = t * t;
                    (self.alpha * t2 * t2 * (2.0 * q + 1.0), self.grad_coef * (t2 * t))
                } else {
                    (0.0, 0.0)
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Integral of W over a fine lattice (spacing h/20) must be 1: the lattice
    /// sum of a smooth compact function converges far faster than 1e-3.
    fn lattice_integral(kind: KernelKind, dim: usize) -> f64 {
        let h = 1.0;
        let k = Kernel::new(kind, h, dim);
        let d = h / 20.0;
        let n = (2.0 * h / d).ceil() as i64 + 1;
        let mut s = 0.0;
        for i in -n..=n {
            for j in -n..=n {
                if dim == 2 {
                    let r = ((i * i + j * j) as f64).sqrt() * d;
                    s += k.w(r) * d * d;
                } else {
                    for l in -n..=n {
                        let r = ((i * i + j * j + l * l) as f64).sqrt() * d;
                        s += k.w(r) * d * d * d;
                    }
                }
            }
        }
        s
    }

    #[test]
    fn kernels_integrate_to_one_in_2d_and_3d() {
        for kind in [KernelKind::CubicSpline, KernelKind::WendlandC2] {
            for dim in [2, 3] {
                let s = lattice_integral(kind, dim);
                assert!((s - 1.0).abs() < 1e-3, "{kind:?} {dim}D integral {s}");
            }
        }
    }

    #[test]
    fn kernel_gradient_matches_finite_differences() {
        for kind in [KernelKind::CubicSpline, KernelKind::WendlandC2] {
            for dim in [2, 3] {
                let k = Kernel::new(kind, 0.7, dim);
                let eps = 1e-6;
                for step in 1..200 {
                    let r = step as f64 * 0.0071;
                    let fd = (k.w(r + eps) - k.w(r - eps)) / (2.0 * eps);
                    let scale = k.w(0.0) / k.h;
                    assert!((fd - k.dw(r)).abs() < 1e-6 * scale, "{kind:?} {dim}D r={r}: fd {fd} vs {}", k.dw(r));
                }
                for step in 1..290 {
                    let r = step as f64 * 0.0048;
                    let (w, g) = k.w_dw_over_r(r);
                    assert_eq!(w, k.w(r));
                    let want = k.dw(r) / r;
                    assert!(
                        (g - want).abs() <= 1e-12 * (k.w(0.0) / (k.h * k.h)),
                        "{kind:?} {dim}D r={r}: {g} vs {want}"
                    );
                }
                assert_eq!(k.w(2.0 * k.h), 0.0);
                assert_eq!(k.dw(2.0 * k.h + 1e-9), 0.0);
            }
        }
    }
}
