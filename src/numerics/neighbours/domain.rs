//! The rectangular domain of a scene and its periodic axes: the
//! minimum-image displacement every pair loop uses, and the wrap back into
//! the box after a drift.

use crate::particles::Vector;

/// Periodic wrapping of a rectangular domain, axis by axis.
#[derive(Clone, Copy, Debug)]
pub struct Domain<const D: usize> {
    pub lo: Vector<D>,
    pub length: Vector<D>,
    pub periodic: [bool; D],
}

impl<const D: usize> Domain<D> {
    pub fn open(lo: Vector<D>) -> Self {
        Self { lo, length: Vector::<D>::repeat(f64::INFINITY), periodic: [false; D] }
    }

    pub fn any_periodic(&self) -> bool {
        self.periodic.iter().any(|&p| p)
    }

    /// x_i - x_j under the minimum-image convention.
    #[inline]
    pub fn displacement(&self, xi: &Vector<D>, xj: &Vector<D>) -> Vector<D> {
        let mut d = xi - xj;
        for a in 0..D {
            if self.periodic[a] {
                let l = self.length[a];
                d[a] -= l * (d[a] / l).round();
            }
        }
        d
    }

    /// Map a position back into the periodic box.
    #[inline]
    pub fn wrap(&self, x: &mut Vector<D>) {
        for a in 0..D {
            if self.periodic[a] {
                let l = self.length[a];
                x[a] = self.lo[a] + (x[a] - self.lo[a]).rem_euclid(l);
            }
        }
    }
}
