//! A conservative surface energy (docs/theory.md §7.7): the force is the
//! exact gradient of
//!
//! ```text
//! E = (sigma / l) sum_i V_i g(c_i, w_i, d_i),   V_i = m_i / rho0,
//! g = (s^2 - 2 alpha s w)(1 + 4 eps d),        s = c_ref - c
//! c_i = sum_{j fluid} V_j W_ij      (the smoothed colour, self included)
//! w_i = sum_{k wall}  V_k W_ik      (the wall's share of the colour)
//! d_i = sum_{j fluid, j != i} V_j G_ij,   G = W^5 / (5 W(dx)^4)
//! ```
//!
//! - s is the colour missing from particle i's support. It vanishes in the
//!   bulk (c_ref is the colour of a bulk particle of the flat lattice), so
//!   the bulk carries neither energy nor tension, and only the last rows
//!   within 2h of a free surface cost energy.
//! - l is the same sum per unit area of a flat lattice surface of the
//!   scene's kernel, h/dx and dimension ([`SurfaceEnergyParams::new`]), so a
//!   flat surface costs sigma per area: nothing is tuned by hand.
//! - alpha = (1 + cos theta)/2 makes a liquid-wall interface cost
//!   sigma (1 - 2 alpha) = -sigma cos theta per area (the wall lattice
//!   completes the colour, w = s), which is Young's law with a dry wall at
//!   zero energy.
//! - eps (the scene's `tensile_correction`) multiplies the energy by a
//!   short-range sum: grad G = (W/W(dx))^4 grad W, Monaghan's (2000)
//!   artificial-pressure shape. At the last row (s = 1/2) the repulsive
//!   pair coefficient is eps times the surface term's negative pressure,
//!   as in Monaghan's R = eps |p|; it is zero in the bulk (s = 0).
//!
//! The force on fluid particle k (V_k = m_k/rho0):
//!
//! ```text
//! F_k = -(sigma/l) V_k [ sum_j V_j (g_c,k + g_c,j) grad_k W_kj
//!                      + sum_j V_j (g_d,k + g_d,j) (W_kj/W(dx))^4 grad_k W_kj
//!                      + sum_w V_w g_w,k grad_k W_kw ]
//! ```
//!
//! with g_c, g_w, g_d the partial derivatives of g. The fluid-fluid part is
//! antisymmetric in k, j: momentum is conserved to round-off on a free drop.
//! Equivalently the surface term acts as a pressure p_s = (sigma/l) g_c
//! (negative at a free surface) in the symmetric SPH pressure sum.

use crate::error::SimError;
use crate::numerics::kernel::Kernel;
use crate::particles::Vector;
use crate::step::pipeline::{Access, Context, Fields, Pass};
use rayon::prelude::*;

/// The numbers of the surface-energy model, derived once from the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceEnergyParams {
    /// sigma in N/m.
    pub sigma: f64,
    /// Colour of a bulk particle of the flat lattice.
    pub c_ref: f64,
    /// l: sum_i V_i g_i per unit area of a flat lattice surface (m).
    pub l: f64,
    /// Wall adhesion alpha = (1 + cos theta)/2.
    pub alpha: f64,
    /// Short-range repulsion coefficient (0 = off).
    pub eps: f64,
    /// 1/W(dx) of the scene's kernel.
    pub inv_w_dx: f64,
}

/// The energy density g and its partial derivatives (g_c, g_w, g_d).
#[inline]
pub fn density(p: &SurfaceEnergyParams, c: f64, w: f64, d: f64) -> (f64, f64, f64, f64) {
    let s = p.c_ref - c;
    let base = s * s - 2.0 * p.alpha * s * w;
    let rep = 1.0 + 4.0 * p.eps * d;
    (base * rep, -(2.0 * s - 2.0 * p.alpha * w) * rep, -2.0 * p.alpha * s * rep, 4.0 * p.eps * base)
}

/// G(r) = W^5 / (5 W(dx)^4), whose gradient is (W/W(dx))^4 grad W.
#[inline]
fn short_range(w: f64, inv_w_dx: f64) -> f64 {
    let f = w * inv_w_dx;
    let f2 = f * f;
    0.2 * w * f2 * f2
}

impl SurfaceEnergyParams {
    /// c_ref and l from a flat square (cubic) lattice of spacing dx with the
    /// scene's kernel: particles of volume dx^D in the half space below a
    /// surface, whose rows lie at depths (k + 1/2) dx as the last rows of the
    /// scene builders' drops do.
    pub fn new(sigma: f64, contact_angle_deg: f64, eps: f64, kernel: &Kernel, dx: f64, dim: usize) -> Self {
        let inv_w_dx = 1.0 / kernel.w(dx);
        let vol = dx.powi(dim as i32);
        let reach = (kernel.support() / dx).ceil() as i64 + 1;
        let lateral: Vec<[i64; 2]> = if dim == 2 {
            (-reach..=reach).map(|i| [i, 0]).collect()
        } else {
            (-reach..=reach).flat_map(|i| (-reach..=reach).map(move |j| [i, j])).collect()
        };
        // colour and short-range sum of a particle at row k0 of the half
        // space of rows k >= 0 (all rows when `full`)
        let sums = |k0: i64, full: bool| {
            let (mut c, mut d) = (0.0, 0.0);
            for dk in -reach..=reach {
                if !full && k0 + dk < 0 {
                    continue;
                }
                for ij in &lateral {
                    let r2 = ((ij[0] * ij[0] + ij[1] * ij[1] + dk * dk) as f64) * dx * dx;
                    let w = kernel.w(r2.sqrt());
                    c += vol * w;
                    if r2 > 0.0 {
                        d += vol * short_range(w, inv_w_dx);
                    }
                }
            }
            (c, d)
        };
        let c_ref = sums(reach, true).0;
        let mut p = Self { sigma, c_ref, l: 1.0, alpha: 0.0, eps, inv_w_dx };
        let mut per_area = 0.0;
        for k0 in 0..=reach {
            let (c, d) = sums(k0, false);
            per_area += dx * density(&p, c, 0.0, d).0;
        }
        p.l = per_area;
        p.alpha = 0.5 * (1.0 + contact_angle_deg.to_radians().cos());
        p
    }
}

/// The energy of a configuration, summed over all pairs (no neighbour
/// lists): the reference the pass's force is checked against.
pub fn total_energy<const D: usize>(
    p: &SurfaceEnergyParams,
    kernel: &Kernel,
    rest_density: f64,
    fluid: &[Vector<D>],
    fluid_masses: &[f64],
    walls: &[Vector<D>],
    wall_masses: &[f64],
) -> f64 {
    let support2 = kernel.support() * kernel.support();
    let mut e = 0.0;
    for (i, xi) in fluid.iter().enumerate() {
        let (mut c, mut w, mut d) = (0.0, 0.0, 0.0);
        for (j, xj) in fluid.iter().enumerate() {
            let r2 = (xi - xj).norm_squared();
            if r2 < support2 {
                let wij = kernel.w(r2.sqrt());
                c += fluid_masses[j] / rest_density * wij;
                if j != i {
                    d += fluid_masses[j] / rest_density * short_range(wij, p.inv_w_dx);
                }
            }
        }
        for (k, xk) in walls.iter().enumerate() {
            let r2 = (xi - xk).norm_squared();
            if r2 < support2 {
                w += wall_masses[k] / rest_density * kernel.w(r2.sqrt());
            }
        }
        e += fluid_masses[i] / rest_density * density(p, c, w, d).0;
    }
    p.sigma / p.l * e
}

/// The surface-energy force, one pass: the per-particle sums c, w, d and
/// the derivatives of g, then the pair force.
pub struct SurfaceEnergyPass {
    pub params: SurfaceEnergyParams,
    /// (g_c, g_d, g_w) of each fluid particle, sized on the first run.
    derivatives: Vec<[f64; 3]>,
}

impl SurfaceEnergyPass {
    pub fn new(params: SurfaceEnergyParams) -> Self {
        Self { params, derivatives: Vec::new() }
    }
}

impl<const D: usize> Pass<D> for SurfaceEnergyPass {
    fn name(&self) -> &'static str {
        "surface_energy"
    }
    fn effects(&self) -> Vec<&'static str> {
        vec!["surface_tension", "contact_angle"]
    }
    fn access(&self) -> Access {
        Access { reads: Fields::FLUID_STATE | Fields::NEIGHBOURS, adds: Fields::ACC, ..Access::default() }
    }
    fn run(&mut self, ctx: &mut Context<D>) -> Result<(), SimError> {
        let nf = ctx.particles.n_fluid();
        let p = &ctx.particles;
        let nl = &ctx.neighbours;
        let kernel = &ctx.kernel;
        let support2 = kernel.support() * kernel.support();
        let min_r2 = (1e-6 * kernel.h).powi(2);
        let rest = ctx.eos.rest_density;
        let prm = self.params;
        let w0 = kernel.w(0.0);
        self.derivatives.resize(nf, [0.0; 3]);
        self.derivatives.par_iter_mut().with_min_len(crate::MIN_PAR_LEN).enumerate().for_each(|(i, out)| {
            let xi = p.positions()[i];
            let mut c = p.masses()[i] / rest * w0;
            let mut d = 0.0;
            for &j in nl.fluid_fluid.row(i) {
                let j = j as usize;
                let r2 = nl.domain.displacement(&xi, &p.positions()[j]).norm_squared();
                if r2 < support2 {
                    let w = kernel.w(r2.sqrt());
                    let v = p.masses()[j] / rest;
                    c += v * w;
                    d += v * short_range(w, prm.inv_w_dx);
                }
            }
            let mut wall = 0.0;
            for &k in nl.fluid_wall.row(i) {
                let k = k as usize;
                let r2 = nl.domain.displacement(&xi, &p.positions()[k]).norm_squared();
                if r2 < support2 {
                    wall += p.masses()[k] / rest * kernel.w(r2.sqrt());
                }
            }
            let (_, g_c, g_w, g_d) = density(&prm, c, wall, d);
            *out = [g_c, g_d, g_w];
        });
        let der = &self.derivatives;
        let scale = prm.sigma / (prm.l * rest);
        ctx.rates.acc[..nf].par_iter_mut().with_min_len(crate::MIN_PAR_LEN).enumerate().for_each(|(i, a)| {
            let xi = p.positions()[i];
            let [gc_i, gd_i, gw_i] = der[i];
            let mut sum = Vector::<D>::zeros();
            for &j in nl.fluid_fluid.row(i) {
                let j = j as usize;
                let x_ij = nl.domain.displacement(&xi, &p.positions()[j]);
                let r2 = x_ij.norm_squared();
                if r2 < support2 && r2 > min_r2 {
                    let (w, dw_r) = kernel.w_dw_over_r(r2.sqrt());
                    let f = w * prm.inv_w_dx;
                    let f2 = f * f;
                    let [gc_j, gd_j, _] = der[j];
                    let coef = (gc_i + gc_j) + (gd_i + gd_j) * f2 * f2;
                    sum += x_ij * (coef * dw_r * p.masses()[j] / rest);
                }
            }
            if gw_i != 0.0 {
                for &k in nl.fluid_wall.row(i) {
                    let k = k as usize;
                    let x_ik = nl.domain.displacement(&xi, &p.positions()[k]);
                    let r2 = x_ik.norm_squared();
                    if r2 < support2 && r2 > min_r2 {
                        sum += x_ik * (gw_i * kernel.dw_over_r(r2.sqrt()) * p.masses()[k] / rest);
                    }
                }
            }
            *a -= sum * scale;
        });
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::kernel::KernelKind;
    use crate::physics::surface_tension::SurfaceTensionModel;
    use crate::scene::{PhysicsConfig, SceneConfig};
    use crate::step::simulation::Simulation;

    /// A disc of rings (as `scenes.static_drop` builds it), jittered so
    /// that no symmetry hides an error, optionally on a wall.
    fn scene(eps: f64, with_wall: bool) -> SceneConfig<2> {
        let dx = 1e-4;
        let n = 5;
        let mut fluid = Vec::new();
        let mut seed = 12345u64;
        let mut rand = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let y0 = if with_wall { n as f64 * dx + 0.3 * dx } else { 0.0 };
        fluid.push(Vector::<2>::new(0.1 * dx * rand(), y0 + 0.1 * dx * rand()));
        for k in 1..n {
            let r = k as f64 * dx;
            let m = (2.0 * std::f64::consts::PI * r / dx).round() as usize;
            for q in 0..m {
                let t = 2.0 * std::f64::consts::PI * q as f64 / m as f64;
                fluid.push(Vector::<2>::new(r * t.cos() + 0.15 * dx * rand(), y0 + r * t.sin() + 0.15 * dx * rand()));
            }
        }
        let mut walls = Vec::new();
        if with_wall {
            for i in -12..12 {
                for j in 0..4 {
                    walls.push(Vector::<2>::new((i as f64 + 0.5) * dx, -(j as f64 + 0.5) * dx));
                }
            }
        }
        let nf = fluid.len();
        let physics = PhysicsConfig {
            surface_tension: Some(0.0728),
            surface_tension_model: SurfaceTensionModel::SurfaceEnergy,
            contact_angle: 60.0,
            tensile_correction: eps,
            sound_speed: Some(10.0),
            gravity: vec![0.0, 0.0],
            ..PhysicsConfig::default()
        };
        SceneConfig {
            dx,
            smoothing_ratio: 1.6,
            kernel: KernelKind::WendlandC2,
            rest_density: 1000.0,
            fluid_velocities: vec![Vector::<2>::zeros(); nf],
            fluid_densities: vec![1000.0; nf],
            fluid_masses: (0..nf).map(|i| 1000.0 * dx * dx * (1.0 + 0.05 * (i % 3) as f64)).collect(),
            fluid_positions: fluid,
            wall_positions: walls,
            domain: None,
            periodic: [false; 2],
            physics,
        }
    }

    fn pass_force(sim: &mut Simulation<2>, params: SurfaceEnergyParams) -> Vec<Vector<2>> {
        let nf = sim.ctx.particles.n_fluid();
        let mut pass = SurfaceEnergyPass::new(params);
        crate::numerics::neighbours::NeighbourPass.run(&mut sim.ctx).unwrap();
        sim.ctx.rates.zero();
        pass.run(&mut sim.ctx).unwrap();
        (0..nf).map(|i| sim.ctx.rates.acc[i] * sim.ctx.particles.masses()[i]).collect()
    }

    fn check_gradient(eps: f64, with_wall: bool) {
        let sc = scene(eps, with_wall);
        let kernel = Kernel::new(sc.kernel, sc.h(), 2);
        let params = SurfaceEnergyParams::new(0.0728, 60.0, eps, &kernel, sc.dx, 2);
        let fluid = sc.fluid_positions.clone();
        let masses = sc.fluid_masses.clone();
        let walls = sc.wall_positions.clone();
        let wall_masses = vec![1000.0 * sc.dx * sc.dx; walls.len()];
        let mut sim = Simulation::new(sc).unwrap();
        let force = pass_force(&mut sim, params);
        let energy = |x: &[Vector<2>]| total_energy(&params, &kernel, 1000.0, x, &masses, &walls, &wall_masses);
        let step = 1e-5 * 1e-4;
        let scale = force.iter().map(|f| f.norm()).fold(0.0, f64::max);
        assert!(scale > 0.0);
        let mut worst: f64 = 0.0;
        for i in 0..fluid.len() {
            for a in 0..2 {
                let mut xp = fluid.clone();
                let mut xm = fluid.clone();
                xp[i][a] += step;
                xm[i][a] -= step;
                let fd = -(energy(&xp) - energy(&xm)) / (2.0 * step);
                worst = worst.max((fd - force[i][a]).abs() / scale);
            }
        }
        assert!(worst < 1e-6, "largest deviation from -dE/dx: {worst:e} of the largest force");
    }

    #[test]
    fn force_is_minus_the_energy_gradient() {
        check_gradient(0.0, false);
    }

    #[test]
    fn force_with_repulsion_is_minus_the_energy_gradient() {
        check_gradient(0.3, false);
    }

    #[test]
    fn force_near_a_wall_is_minus_the_energy_gradient() {
        check_gradient(0.3, true);
    }

    #[test]
    fn free_drop_force_sums_to_zero() {
        let sc = scene(0.3, false);
        let kernel = Kernel::new(sc.kernel, sc.h(), 2);
        let params = SurfaceEnergyParams::new(0.0728, 60.0, 0.3, &kernel, sc.dx, 2);
        let mut sim = Simulation::new(sc).unwrap();
        let force = pass_force(&mut sim, params);
        let net: Vector<2> = force.iter().sum();
        let scale: f64 = force.iter().map(|f| f.norm()).sum();
        assert!(net.norm() < 1e-13 * scale, "net {net:?} of {scale}");
    }

    #[test]
    fn a_flat_lattice_surface_costs_sigma() {
        // l is the flat lattice's own sum, so recomputing the energy of a
        // periodic slab's two surfaces by brute force gives 2 sigma per length
        for (kind, ratio) in [(KernelKind::WendlandC2, 1.6), (KernelKind::CubicSpline, 1.3)] {
            let dx = 1e-4;
            let kernel = Kernel::new(kind, ratio * dx, 2);
            let params = SurfaceEnergyParams::new(0.0728, 90.0, 0.2, &kernel, dx, 2);
            assert!(params.l > 0.0 && (params.c_ref - 1.0).abs() < 0.05, "{params:?}");
            // a slab 12 rows thick and 40 columns wide; the middle 20 columns
            // see the slab as infinite
            let mut x = Vec::new();
            for i in 0..40 {
                for k in 0..12 {
                    x.push(Vector::<2>::new((i as f64 + 0.5) * dx, (k as f64 + 0.5) * dx));
                }
            }
            let masses = vec![1000.0 * dx * dx; x.len()];
            let support2 = kernel.support().powi(2);
            let mut e = 0.0;
            for (i, xi) in x.iter().enumerate() {
                if !(10.0 * dx..30.0 * dx).contains(&xi[0]) {
                    continue;
                }
                let (mut c, mut d) = (0.0, 0.0);
                for (j, xj) in x.iter().enumerate() {
                    let r2 = (xi - xj).norm_squared();
                    if r2 < support2 {
                        let w = kernel.w(r2.sqrt());
                        c += dx * dx * w;
                        if i != j {
                            d += dx * dx * short_range(w, params.inv_w_dx);
                        }
                    }
                }
                e += masses[i] / 1000.0 * density(&params, c, 0.0, d).0;
            }
            let per_length = params.sigma / params.l * e / (20.0 * dx);
            assert!((per_length / (2.0 * params.sigma) - 1.0).abs() < 1e-12, "{kind:?}: {per_length}");
        }
    }
}
