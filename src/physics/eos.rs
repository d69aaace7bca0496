//! Tait (Cole) equation of state with gamma = 7 and no background pressure
//! (docs/theory.md §3).

/// p(rho) = B[(rho/rho0)^7 - 1], B = rho0 c0^2 / 7.
#[derive(Clone, Copy, Debug)]
pub struct Tait {
    pub rest_density: f64,
    pub sound_speed: f64,
    /// Stiffness B.
    pub b: f64,
    /// Pressure added to every p(rho), used only by the Taylor-Green case
    /// (docs/theory.md §11.4) to keep its pressure positive; 0 everywhere else.
    pub background_pressure: f64,
}

pub const GAMMA: f64 = 7.0;

impl Tait {
    pub fn new(rest_density: f64, sound_speed: f64, background_pressure: f64) -> Self {
        Self { rest_density, sound_speed, b: rest_density * sound_speed * sound_speed / GAMMA, background_pressure }
    }

    #[inline]
    pub fn pressure(&self, rho: f64) -> f64 {
        let r = rho / self.rest_density;
        let r2 = r * r;
        let r7 = r2 * r2 * r2 * r;
        self.b * (r7 - 1.0) + self.background_pressure
    }

    /// c(rho) = c0 (rho/rho0)^3.
    #[inline]
    pub fn sound(&self, rho: f64) -> f64 {
        let r = rho / self.rest_density;
        self.sound_speed * r * r * r
    }

    /// Inverse EOS rho(p); p is clamped at -0.9 B (returned flag true when
    /// the clamp acted, so callers can count it, docs/theory.md §12).
    #[inline]
    pub fn density(&self, p: f64) -> (f64, bool) {
        let pe = p - self.background_pressure;
        let floor = -0.9 * self.b;
        let (pc, clamped) = if pe < floor { (floor, true) } else { (pe, false) };
        (self.rest_density * (1.0 + pc / self.b).powf(1.0 / GAMMA), clamped)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tait_round_trip_and_sound_speed() {
        let eos = Tait::new(1000.0, 20.0, 0.0);
        for rho in [950.0, 1000.0, 1010.0, 1050.0] {
            let p = eos.pressure(rho);
            let (back, clamped) = eos.density(p);
            assert!(!clamped);
            assert!((back - rho).abs() < 1e-9 * rho);
            // c^2 = dp/drho by central differences
            let d = 1e-4;
            let dpdrho = (eos.pressure(rho + d) - eos.pressure(rho - d)) / (2.0 * d);
            assert!((dpdrho.sqrt() - eos.sound(rho)).abs() < 1e-6 * eos.sound(rho));
        }
        assert_eq!(eos.pressure(1000.0), 0.0);
        let (_, clamped) = eos.density(-eos.b);
        assert!(clamped);
    }
}
