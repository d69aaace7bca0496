//! The velocity gradient of every fluid particle, for the reconstructed
//! Riemann states of `riemann_reconstruction` (docs/theory.md §4).
//!
//! G_i = A_i C_i^-1 with A_i = sum_j V_j (v_j - v_i) (x) grad_i W_ij and
//! C_i = sum_j V_j (x_j - x_i) (x) grad_i W_ij over the fluid neighbours:
//! exact for a linear velocity field whatever neighbours are missing (a free
//! surface, a wall), because C_i is the same moment of the positions. Where
//! C_i is far from the identity (a corner, a splash of a few particles) A_i alone is
//! used: it underestimates the gradient, so the reconstruction explains less
//! of the jump and the pair is dissipated more, the safe side.

use crate::numerics::corrections::{determinant, inverse};
use crate::particles::Vector;
use crate::physics::fluid_rates::refresh_packed;
use crate::step::pipeline::{Access, Context, Fields, Matrix, Pass};
use rayon::prelude::*;

/// Below this det(C_i)^(1/D) the moment is not inverted: a full support
/// gives 1, a plane free surface or wall about 0.6 (2D) and 0.62 (3D), a
/// corner or a splash of a few particles less.
const MIN_MOMENT_SCALE: f64 = 0.5;

/// Reads the fluid-rates pass's packed inputs (`Context::packed`): their
/// positions, volumes and velocities sit side by side, one cache line per
/// neighbour.
pub struct VelocityGradientPass {
    /// Refresh the packed inputs first (false when the gradient correction,
    /// before it, refreshed them for the same state).
    pub packs: bool,
    /// The scene has walls (the packed inputs hold their state).
    pub walls: bool,
}

impl<const D: usize> Pass<D> for VelocityGradientPass {
    fn name(&self) -> &'static str {
        "velocity_gradient"
    }
    fn effects(&self) -> Vec<&'static str> {
        vec!["riemann_reconstruction"]
    }
    fn access(&self) -> Access {
        Access {
            reads: Fields::FLUID_STATE
                | Fields::NEIGHBOURS
                | Fields::WALL_STATE.when(self.packs && self.walls)
                | Fields::PACKED.when(!self.packs),
            writes: Fields::VELOCITY_GRADIENT | Fields::PACKED.when(self.packs),
            ..Access::default()
        }
    }
    fn run(&mut self, ctx: &mut Context<D>) -> Result<(), crate::error::SimError> {
        let nf = ctx.particles.n_fluid();
        // sized once by the simulation, so the step allocates nothing
        let mut out = std::mem::take(&mut ctx.velocity_gradient);
        debug_assert_eq!(out.len(), nf);
        let mut packed = std::mem::take(&mut ctx.packed);
        if self.packs {
            refresh_packed(&mut packed, ctx);
        }
        let pk = &packed[..];
        let nl = &ctx.neighbours;
        let kernel = ctx.kernel;
        out.par_iter_mut().with_min_len(crate::MIN_PAR_LEN).enumerate().for_each(|(i, gi)| {
            let (xi, vi) = (pk[i].x, pk[i].v);
            let neighbours = nl.fluid_fluid.row(i).iter().map(|&j| {
                let q = &pk[j as usize];
                (nl.domain.displacement(&q.x, &xi), q.v - vi, q.vol)
            });
            *gi = velocity_gradient(&kernel, neighbours);
        });
        ctx.packed = packed;
        ctx.velocity_gradient = out;
        Ok(())
    }
}

/// The gradient of the velocity at a particle from its neighbours'
/// (x_j - x_i, v_j - v_i, V_j), as the module documentation describes.
pub fn velocity_gradient<const D: usize>(
    kernel: &crate::numerics::kernel::Kernel,
    neighbours: impl Iterator<Item = (Vector<D>, Vector<D>, f64)>,
) -> Matrix<D> {
    let (mut a, mut c) = (Matrix::<D>::zeros(), Matrix::<D>::zeros());
    let support = kernel.support();
    let min_r = 1e-6 * kernel.h;
    for (x_ji, v_ji, vol) in neighbours {
        let r = x_ji.norm();
        if r >= support || r < min_r {
            continue;
        }
        // grad_i W_ij = (x_i - x_j) W'(r) / r
        let grad = x_ji * (-kernel.dw_over_r(r) * vol);
        a += v_ji * grad.transpose();
        c += x_ji * grad.transpose();
    }
    let det = determinant(&c);
    let scale = if det > 0.0 { det.powf(1.0 / D as f64) } else { 0.0 };
    match inverse(&c, det) {
        Some(ci) if scale > MIN_MOMENT_SCALE => a * ci,
        _ => a,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::kernel::{Kernel, KernelKind};

    fn cloud(dx: f64, half_only: bool) -> Vec<Vector<2>> {
        let mut pts = Vec::new();
        for a in -4i32..=4 {
            for b in -4i32..=4 {
                if half_only && b > 0 {
                    continue; // a free surface just above the particle
                }
                if a == 0 && b == 0 {
                    continue;
                }
                // a slightly disordered lattice
                let jitter = 0.07 * dx * (((a * 7 + b * 13) % 5) as f64 - 2.0) / 2.0;
                pts.push(Vector::<2>::new(a as f64 * dx + jitter, b as f64 * dx - 0.5 * jitter));
            }
        }
        pts
    }

    #[test]
    fn a_linear_field_is_reproduced_also_at_a_free_surface() {
        let dx = 1e-3;
        let kernel = Kernel::new(KernelKind::CubicSpline, 1.3 * dx, 2);
        let g = Matrix::<2>::new(0.3, -1.2, 2.5, 0.7);
        for half in [false, true] {
            let pts = cloud(dx, half);
            let got = velocity_gradient(&kernel, pts.iter().map(|x| (*x, g * x, dx * dx)));
            assert!((got - g).norm() < 1e-9 * g.norm(), "half support {half}: {got} against {g}");
        }
    }

    #[test]
    fn a_linear_field_is_reproduced_in_3d_beside_a_wall() {
        let dx = 1e-3;
        let kernel = Kernel::new(KernelKind::WendlandC2, 1.6 * dx, 3);
        let g = Matrix::<3>::new(0.3, -1.2, 2.5, 0.7, 0.1, -0.4, 1.1, 0.0, -0.9);
        let mut pts = Vec::new();
        for a in -4i32..=4 {
            for b in -4i32..=4 {
                for c in -1i32..=4 {
                    // the particle is in the first row above a wall: no neighbours below it
                    if (a, b, c) != (0, 0, 0) && c >= 0 || c > 0 {
                        let jitter = 0.05 * dx * (((a * 7 + b * 13 + c * 3) % 5) as f64 - 2.0) / 2.0;
                        pts.push(Vector::<3>::new(a as f64 * dx + jitter, b as f64 * dx, c as f64 * dx - jitter));
                    }
                }
            }
        }
        let got = velocity_gradient(&kernel, pts.iter().map(|x| (*x, g * x, dx * dx * dx)));
        assert!((got - g).norm() < 1e-9 * g.norm(), "{got} against {g}");
    }

    #[test]
    fn a_lone_particle_has_no_gradient() {
        let kernel = Kernel::new(KernelKind::CubicSpline, 1.3e-3, 2);
        let got = velocity_gradient::<2>(&kernel, std::iter::empty());
        assert_eq!(got, Matrix::<2>::zeros());
    }
}
