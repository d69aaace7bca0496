//! The pair-loop inputs of each particle, packed together once per
//! evaluation so that a neighbour costs one or two cache lines instead of
//! five arrays.

use crate::particles::Vector;
use crate::physics::riemann::SideState;
use crate::step::pipeline::Context;
use rayon::prelude::*;

/// Pair-loop inputs of one particle. Besides the state it carries the
/// per-particle factors of the pair terms (sound speed, p/rho^2, the
/// artificial-pressure coefficient), computed once per particle per
/// evaluation instead of once per pair (per pair, the classic pressure term
/// and the artificial pressure cost four divisions).
#[derive(Clone, Copy, Debug)]
#[repr(C)]
pub struct Packed<const D: usize> {
    pub x: Vector<D>,
    /// Volume m / rho (the XSPH weight and the fluid volume of the
    /// gradient-correction moments). Next to `x`, so that the moments'
    /// scan reads one cache line per neighbour.
    pub vol: f64,
    pub v: Vector<D>,
    pub rho: f64,
    pub p: f64,
    pub c: f64,
    pub m: f64,
    /// p / rho^2.
    pub p_rho2: f64,
    /// Monaghan 2000 artificial-pressure coefficient R (0 when off):
    /// -eps p/rho^2 for p < 0, 0.01 p/rho^2 otherwise.
    pub tens: f64,
}

impl<const D: usize> Packed<D> {
    pub fn zero() -> Self {
        let z = Vector::<D>::zeros();
        Self { x: z, v: z, rho: 0.0, p: 0.0, c: 0.0, m: 0.0, vol: 0.0, p_rho2: 0.0, tens: 0.0 }
    }

    /// `n` entries of [`Packed::zero`], from zeroed memory. Memory: only
    /// the fluid and the active walls are ever written, and the allocator
    /// hands out zeroed memory without touching it, so the pages of the
    /// other wall entries (most of the wall in 3D) never become resident,
    /// where filling them with zeros would.
    pub fn zeroed(n: usize) -> Vec<Self> {
        if n == 0 || std::mem::size_of::<Self>() == 0 {
            return Vec::new();
        }
        let layout = std::alloc::Layout::array::<Self>(n).expect("packed buffer size overflows");
        // SAFETY: `Packed` is `repr(C)` and made of f64 only, for which all
        // zero bits are 0.0, so zeroed memory holds `n` valid
        // `Packed::zero()`; the pointer comes from the global allocator with
        // the layout of `n` elements, so length and capacity are `n`.
        unsafe {
            let ptr = std::alloc::alloc_zeroed(layout) as *mut Self;
            if ptr.is_null() {
                std::alloc::handle_alloc_error(layout);
            }
            Vec::from_raw_parts(ptr, n, n)
        }
    }

    #[inline(always)]
    pub(super) fn side(&self) -> SideState<D> {
        SideState { v: self.v, rho: self.rho, p: self.p, c: self.c, p_rho2: self.p_rho2 }
    }
}

/// Refresh `packed` for the state in `ctx`: every fluid particle and the
/// active walls. Only the active walls can be a fluid particle's
/// neighbour; the other wall entries are never read. The first pass of an
/// evaluation that reads the packed inputs refreshes them (the gradient
/// correction when it is on, else the fluid-rates pass); it reads the wall
/// state, so it comes after the wall-state pass.
pub fn refresh<const D: usize>(packed: &mut Vec<Packed<D>>, ctx: &Context<D>) {
    let nf = ctx.particles.n_fluid();
    let n = ctx.particles.len();
    if packed.len() != n {
        *packed = Packed::zeroed(n);
    }
    let prm = &ctx.params;
    let tensile = prm.tensile_correction > 0.0;
    let (p, eos) = (&ctx.particles, &ctx.eos);
    let eps = prm.tensile_correction;
    let pack = |k: usize| {
        let rho = p.densities()[k];
        let pr = p.pressures()[k];
        let p_rho2 = pr / (rho * rho);
        let tens = if !tensile {
            0.0
        } else if pr < 0.0 {
            -eps * p_rho2
        } else {
            0.01 * p_rho2
        };
        Packed {
            x: p.positions()[k],
            vol: p.masses()[k] / rho,
            v: p.velocities()[k],
            rho,
            p: pr,
            c: eos.sound(rho),
            m: p.masses()[k],
            p_rho2,
            tens,
        }
    };
    packed[..nf].par_iter_mut().with_min_len(crate::MIN_PAR_LEN_CHEAP).enumerate().for_each(|(k, q)| {
        *q = pack(k);
    });
    for &w in &ctx.neighbours.active_walls {
        let k = nf + w as usize;
        packed[k] = pack(k);
    }
}

#[cfg(test)]
mod tests {
    use super::Packed;

    /// Zeroed memory is `Packed::zero()`, bit for bit.
    #[test]
    fn zeroed_buffer_holds_zero_entries() {
        fn bits<const D: usize>(q: &Packed<D>) -> Vec<u64> {
            let mut b: Vec<u64> = q.x.iter().chain(q.v.iter()).map(|v| v.to_bits()).collect();
            b.extend([q.rho, q.p, q.c, q.m, q.p_rho2, q.tens].map(f64::to_bits));
            b
        }
        let z2 = bits(&Packed::<2>::zero());
        assert!(Packed::<2>::zeroed(1000).iter().all(|q| bits(q) == z2));
        let z3 = bits(&Packed::<3>::zero());
        assert!(Packed::<3>::zeroed(7).iter().all(|q| bits(q) == z3));
        assert!(Packed::<2>::zeroed(0).is_empty());
    }
}
