//! XSPH position correction, paper eq. 3d as reconstructed (R4, docs/theory.md
//! §5.1 eq. 5.4): dx_i/dt = v_i + 2 eps sum_{j in fluid} V_j (v*_ij - v_i) W_ij
//! (Riemann) or Monaghan's eps sum V_j (v_j - v_i) W_ij (classic). Walls are
//! excluded.

use crate::particles::Vector;
use crate::physics::riemann::{Flux, SideState};
use crate::step::pipeline::{Access, Context, Fields, Pass};
use rayon::prelude::*;

/// The pairs an XSPH sum takes: inside the kernel support (the Verlet lists
/// keep a 15% skin beyond it) and not coincident (r >= 1e-6 h, docs/theory.md
/// §12). One rule for the XSPH sum (taken in the fluid-rates loop, which
/// skips exactly these pairs) and `XsphForcePass`, whose exact transpose
/// needs both to take the same pairs. `r2` is the squared distance.
#[derive(Clone, Copy)]
struct PairRange {
    min_r2: f64,
    max_r2: f64,
}

impl PairRange {
    fn new(kernel: &crate::numerics::kernel::Kernel) -> Self {
        let min_r = 1e-6 * kernel.h;
        Self { min_r2: min_r * min_r, max_r2: kernel.support() * kernel.support() }
    }
    #[inline(always)]
    fn takes(&self, r2: f64) -> bool {
        r2 < self.max_r2 && r2 >= self.min_r2
    }
}

/// The XSPH velocity 2 eps sum_j ... from the pair sum the fluid-rates loop
/// gathers over the fluid neighbours (`fluid_rates::PairSums::xsph`: the
/// pairs of [`PairRange`], V_j W_ij times the flux's `xsph` velocity).
/// Performance: it was a pair loop of its own that recomputed the distance,
/// W and the star velocity the fluid-rates loop already has.
pub struct XsphPass;

impl<const D: usize> Pass<D> for XsphPass {
    fn name(&self) -> &'static str {
        "xsph"
    }
    fn effects(&self) -> Vec<&'static str> {
        vec!["xsph"]
    }
    fn access(&self) -> Access {
        Access { reads: Fields::FLUID_STATE | Fields::PAIR_SUMS, adds: Fields::XSPH, ..Access::default() }
    }
    fn run(&mut self, ctx: &mut Context<D>) -> Result<(), crate::error::SimError> {
        let nf = ctx.particles.n_fluid();
        let eps2 = 2.0 * ctx.params.xsph;
        let sums = &ctx.pair_sums[..nf];
        ctx.rates.xsph[..nf]
            .par_iter_mut()
            .with_min_len(crate::MIN_PAR_LEN_CHEAP)
            .zip(sums)
            .for_each(|(out, s)| *out += s.xsph * eps2);
        Ok(())
    }
}

/// Energy-consistent XSPH: the transpose of the XSPH velocity map applied to
/// the position-dependent conservative forces (IIF and gravity).
///
/// Why: XSPH moves particle i with x'_i = v_i + d_i, d_i = sum_j A_ij (v_j -
/// v_i), while the forces change the velocities. A potential Phi(x) (the IIF
/// pair potential, gravity) then changes by -sum_i F_i . (v_i + d_i) but the
/// kinetic energy only by sum_i F_i . v_i: XSPH creates (or destroys) energy
/// at the rate -sum_i F_i . d_i. In a relaxed IIF drop the pair forces are
/// large even at rest. Adding G_j = sum_i A_ij F_i - (sum_k A_jk) F_j to the
/// force on j makes sum_j v_j . G_j = sum_i F_i . d_i exactly (G is the
/// transpose of the map v -> d), so kinetic + potential energy is conserved
/// for the velocity-linear part of XSPH; sum_j G_j = 0, so momentum stays
/// exact. G is the XSPH smoothing of the conservative force field, seen from
/// the neighbours' side. For the classical form (A_ij = eps V_j W_ij) this is
/// exact up to the time-integration error; the Riemann form's pressure term
/// of v* (a drift from high to low pressure, independent of velocity) has no
/// transpose and stays. Opt-in: the smoothing also weakens the IIF core's
/// pair repulsion, and a spinning detached droplet still gains energy (see
/// the measurements in docs/validation.md).
pub struct XsphForcePass<F> {
    pub flux: F,
    /// Square of the far-field radius (infinity when off): particles
    /// beyond it are frozen and their XSPH term is zeroed by the far-field
    /// pass, so their rows of A are zero here too.
    pub far_field_r2: f64,
}

impl<const D: usize, F: Flux<D>> Pass<D> for XsphForcePass<F> {
    fn name(&self) -> &'static str {
        "xsph_force"
    }
    fn effects(&self) -> Vec<&'static str> {
        vec!["xsph", "surface_tension"]
    }
    fn access(&self) -> Access {
        Access {
            reads: Fields::FLUID_STATE | Fields::NEIGHBOURS | Fields::CONSERVATIVE,
            adds: Fields::ACC,
            ..Access::default()
        }
    }
    fn run(&mut self, ctx: &mut Context<D>) -> Result<(), crate::error::SimError> {
        let nf = ctx.particles.n_fluid();
        let p = &ctx.particles;
        let nl = &ctx.neighbours;
        let kernel = ctx.kernel;
        let eos = ctx.eos;
        let eps2 = 2.0 * ctx.params.xsph;
        let flux = self.flux;
        let range = PairRange::new(&kernel);
        let force = &ctx.rates.conservative;
        let far2 = self.far_field_r2;
        // the same pair tests as `XsphPass`, so both skip the same pairs
        let state = |k: usize| {
            SideState::new(p.velocities()[k], p.densities()[k], p.pressures()[k], eos.sound(p.densities()[k]))
        };
        ctx.rates.acc[..nf].par_iter_mut().with_min_len(crate::MIN_PAR_LEN).enumerate().for_each(|(j, acc)| {
            let sj = state(j);
            // sum_i A_ij F_i (A_ij: the weight of j in i's XSPH sum) and the
            // row sum sum_k A_jk of j's own XSPH sum; a frozen far-field
            // particle has no XSPH term (zeroed by the far-field pass), so
            // its row of A is zero
            let mut gather = Vector::<D>::zeros();
            let mut row = 0.0;
            let v_j = p.masses()[j] / p.densities()[j];
            for &i in nl.fluid_fluid.row(j) {
                let i = i as usize;
                let r2 = nl.domain.displacement(&p.positions()[i], &p.positions()[j]).norm_squared();
                if !range.takes(r2) {
                    continue;
                }
                let si = state(i);
                let w = kernel.w(r2.sqrt());
                if !crate::physics::far_field::beyond(&p.positions()[i], far2) {
                    gather += force[i] * (eps2 * v_j * w * flux.xsph_weight(&si, &sj));
                }
                row += eps2 * (p.masses()[i] / p.densities()[i]) * w * flux.xsph_weight(&sj, &si);
            }
            if crate::physics::far_field::beyond(&p.positions()[j], far2) {
                row = 0.0;
            }
            *acc += (gather - force[j] * row) / p.masses()[j];
        });
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::kernel::KernelKind;
    use crate::scene::{Formulation, PhysicsConfig, SceneConfig};
    use crate::step::simulation::Simulation;

    fn uniform(seed: &mut u64) -> f64 {
        *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A disordered IIF blob with random velocities and densities 2% apart
    /// (so the Riemann weights Z_j/(Z_i + Z_j) differ from 1/2 by up to 4%),
    /// its rates evaluated once.
    fn evaluated(consistent: bool, still: bool) -> Simulation<2> {
        let dx = 1e-4;
        let mut seed = 7u64;
        let (mut x, mut v, mut rho) = (Vec::new(), Vec::new(), Vec::new());
        for i in 0..14 {
            for j in 0..14 {
                let jitter = |s: &mut u64| 0.3 * (uniform(s) - 0.5);
                x.push(Vector::<2>::new((i as f64 + jitter(&mut seed)) * dx, (j as f64 + jitter(&mut seed)) * dx));
                v.push(Vector::<2>::new(uniform(&mut seed) - 0.5, uniform(&mut seed) - 0.5));
                rho.push(1000.0 * (1.0 + 0.04 * (uniform(&mut seed) - 0.5)));
            }
        }
        if still {
            v.iter_mut().for_each(|v| *v = Vector::<2>::zeros());
        }
        let n = x.len();
        let physics = PhysicsConfig {
            formulation: Formulation::Riemann,
            xsph: 0.3,
            surface_tension: Some(0.07),
            surface_tension_model: crate::physics::surface_tension::SurfaceTensionModel::IifPaper,
            xsph_energy_consistent: consistent,
            gravity: vec![0.0, -9.81],
            sound_speed: Some(20.0),
            ..PhysicsConfig::default()
        };
        let scene = SceneConfig {
            dx,
            smoothing_ratio: 1.3,
            kernel: KernelKind::CubicSpline,
            rest_density: 1000.0,
            fluid_velocities: v,
            fluid_densities: rho,
            fluid_masses: vec![1000.0 * dx * dx; n],
            fluid_positions: x,
            wall_positions: vec![],
            domain: None,
            periodic: [false; 2],
            physics,
        };
        let mut sim = Simulation::new(scene).unwrap();
        sim.pipeline.evaluate(&mut sim.ctx).unwrap();
        sim
    }

    /// The force term G of the energy-consistent XSPH is the transpose of
    /// the velocity-linear part of the XSPH map: sum_j v_j . G_j equals
    /// sum_i F_i . d_i(lin) (d(lin) = d(v) - d(0)), and sum_j G_j = 0. With
    /// the Riemann weights swapped (A_ij for A_ji) the two sums differ by
    /// half of sum F . d(lin) here (checked), far above the tolerance.
    #[test]
    fn xsph_force_is_the_transpose_of_the_xsph_map() {
        let on = evaluated(true, false);
        let off = evaluated(false, false);
        let rest = evaluated(false, true);
        let p = &on.ctx.particles;
        let (mut vg, mut fd, mut scale) = (0.0, 0.0, 0.0);
        let mut g_sum = Vector::<2>::zeros();
        let mut g_abs = 0.0;
        for j in 0..p.n_fluid() {
            let g = (on.ctx.rates.acc[j] - off.ctx.rates.acc[j]) * p.masses()[j];
            let d_lin = on.ctx.rates.xsph[j] - rest.ctx.rates.xsph[j];
            let f = on.ctx.rates.conservative[j];
            vg += p.velocities()[j].dot(&g);
            fd += f.dot(&d_lin);
            scale += p.velocities()[j].norm() * g.norm();
            g_sum += g;
            g_abs += g.norm();
        }
        assert!(scale > 0.0 && fd.abs() > 1e-3 * scale, "the test needs a non-trivial XSPH work ({fd} vs {scale})");
        assert!((vg - fd).abs() < 1e-9 * scale, "sum v.G = {vg}, sum F.d_lin = {fd} (scale {scale})");
        assert!(g_sum.norm() < 1e-12 * g_abs, "sum G = {g_sum:?} (sum |G| = {g_abs})");
    }
}
