//! Continuum surface force (CSF) for a free surface with wetting
//! (docs/theory.md, "CSF"), after Brackbill, Kothe & Zemach 1992 and, for
//! single-phase free-surface SPH with walls, Breinlinger et al. 2013.
//!
//! Three passes, only in pipelines with `surface_tension_model = "csf"` (the
//! third only with `csf_band`):
//!
//! 1. [`CsfNormalPass`]: the colour gradient n_i = -sum_j V_j grad_i W_ij
//!    over fluid and wall neighbours (the wall counts as liquid, so a wetted
//!    wall is not a free surface). It points out of the liquid, has
//!    |n| ~ 1/h at the free surface and ~0 inside. Where |n| h > [`RELIABLE`]
//!    the unit normal n^ is kept, elsewhere it is zero. Within the support
//!    of a wall, n^ is turned to the contact angle theta:
//!    n^ = m^ cos(theta) + t^ sin(theta), with m^ the wall normal (out of
//!    the wall) and t^ the wall tangent that points away from the liquid,
//!    blended in by how far n^ already lies along the wall (`contact_line_weight`).
//! 2. [`CsfCurvatureForcePass`]: the curvature kappa_i = div n^ over
//!    neighbours with a reliable normal, by the renormalised divergence of
//!    Adami, Hu & Adams 2010 restricted to the surface's tangent plane:
//!    `kappa_i = (D-1) sum_j (n^_j - n^_i).grad_i W_ij V_j
//!    / sum_j V_j r_ij |grad_i W_ij| (1 - (e_ij.n^_i)^2)`.
//!    The neighbours with a reliable normal form a band a few rows thick
//!    along the surface, so Adami's isotropic denominator
//!    D sum_j V_j r_ij |grad W| overweights the tangential derivative by up
//!    to D/(D-1) (kappa R = 2.07 for a 2D disc at R/dx = 15, measured).
//!    Since n^ is a unit normal, div n^ is its tangential divergence alone,
//!    and normalising by the tangential moment makes it exact for a circle
//!    (1/R) and a sphere (2/R) whatever the band's thickness. The particles
//!    sit half a spacing inside the surface they represent (a drop of
//!    radius R has its last row at R - dx/2), so the curvature is carried
//!    out to the surface, kappa_s = kappa / (1 + kappa dx / (2 (D-1))); without
//!    this the Laplace pressure is high by dx/(2R) (+7% at R/dx = 8,
//!    measured). The curvature is bounded by (D-1)/h: a radius below h is
//!    not resolved, and without the bound the rim of a spreading lamella
//!    (kappa R = 8.7 at D/dx = 20) pairs its particles within t* = 0.4.
//!    Then the acceleration a_i += -2 sigma kappa_s (n_i . m^_i) m^_i / rho_i,
//!    where m^_i is the direction of the kernel-averaged unit normals of
//!    the reliable neighbours (untwisted by the contact angle). The raw
//!    colour gradient n_i leans away from its nearest neighbour, so a force
//!    along it pulls a convex surface's particles towards each other
//!    wherever the pressure does not yet balance sigma kappa (a lamella
//!    that clumped at t* = 0.68 of a We 483 impact runs past t* = 1 with the
//!    projection, measured). At rest the normal parts balance as before.
//! 3. [`CsfBandForcePass`]: the same force, along the particle's own colour
//!    gradient, on the particles beneath the surface rows, so that the pair
//!    terms of the colour gradient cancel across the band (see the pass).
//!
//! The factor 2: only the liquid carries particles, so across a free
//! surface the colour gradient integrates to 1/2 instead of 1 (the smoothed
//! colour falls from 1 to 1/2 at the last particle row). Equivalently, a
//! uniform interior pressure p pushes a surface particle outwards with
//! 2 p n_i / rho_i through the truncated pressure sum (p_i + p_j ~ 2p); the
//! force above balances it exactly when p = sigma kappa, Laplace's law,
//! particle by particle and independent of the lattice.

use crate::error::SimError;
use crate::particles::Vector;
use crate::step::pipeline::{Access, Context, Fields, Pass};
use rayon::prelude::*;

/// |n| h above which a normal counts as reliable (Morris 2000 uses 0.01 to
/// 0.1 of 1/h), and above which it has full weight in the curvature. On a
/// relaxed drop the last particle row has |n| h of 0.6 to 0.8, the next
/// one 0.05 to 0.1. A particle that the flow exposes crosses the band
/// gradually, so its still-noisy normal enters the curvature of its
/// neighbours gradually (a hard cut made the curvature of the surface row
/// jump and drove the surface into disorder, measured).
pub const RELIABLE: f64 = 0.1;
pub const FULL_WEIGHT: f64 = 0.3;

/// How much of the contact-angle normal a particle near a wall takes,
/// from the share |t| of its free-surface normal that lies along the wall.
/// The contact line is where the free surface meets the wall at an angle;
/// a free surface parallel to the wall (the top of a film thinner than 2h)
/// has |t| ~ 0 and a tangent of random direction, which turned to the
/// contact angle would give a curvature of random sign (measured: a We 10
/// film on a 90 deg wall then spread to D* = 5.35 without recoil).
#[inline]
fn contact_line_weight(t_norm: f64) -> f64 {
    let s = ((t_norm - 0.1) / 0.3).clamp(0.0, 1.0);
    s * s * (3.0 - 2.0 * s)
}

/// Weight of a normal of strength |n| h in the curvature sums.
#[inline]
pub fn normal_weight(n_h: f64) -> f64 {
    let s = ((n_h - RELIABLE) / (FULL_WEIGHT - RELIABLE)).clamp(0.0, 1.0);
    s * s * (3.0 - 2.0 * s)
}

/// Per-particle surface fields of the CSF model (fluid particles only;
/// empty unless CSF is on). The normals and curvatures are lent to numpy
/// as views, so the buffers are sized once and private to this module:
/// elsewhere they are read-only slices.
#[derive(Clone, Debug, Default)]
pub struct SurfaceFields<const D: usize> {
    /// Colour gradient n_i (1/m), pointing out of the liquid.
    normal: Box<[Vector<D>]>,
    /// Unit normal used for the curvature, turned to the contact angle near
    /// a wall; zero where the normal is not reliable.
    unit_normal: Box<[Vector<D>]>,
    /// Curvature kappa_s of the surface at particle i (1/m), positive on a
    /// convex drop; zero where the normal is not reliable.
    curvature: Box<[f64]>,
    /// Weight of the normal in the curvature sums, in [0, 1] ([`normal_weight`]).
    weight: Box<[f64]>,
    /// How far the particle is from any wall, in [0, 1]: 1 beyond the
    /// kernel's reach of every wall particle ([`wall_fade`]).
    off_wall: Box<[f64]>,
}

impl<const D: usize> SurfaceFields<D> {
    pub fn new(n_fluid: usize) -> Self {
        Self {
            normal: vec![Vector::<D>::zeros(); n_fluid].into_boxed_slice(),
            unit_normal: vec![Vector::<D>::zeros(); n_fluid].into_boxed_slice(),
            curvature: vec![0.0; n_fluid].into_boxed_slice(),
            weight: vec![0.0; n_fluid].into_boxed_slice(),
            off_wall: vec![1.0; n_fluid].into_boxed_slice(),
        }
    }
    pub fn normal(&self) -> &[Vector<D>] {
        &self.normal
    }
    pub fn unit_normal(&self) -> &[Vector<D>] {
        &self.unit_normal
    }
    pub fn curvature(&self) -> &[f64] {
        &self.curvature
    }
    pub fn weight(&self) -> &[f64] {
        &self.weight
    }
}

/// The physical numbers of the CSF model.
#[derive(Clone, Copy, Debug)]
pub struct CsfParams {
    /// sigma in N/m.
    pub sigma: f64,
    /// cos and sin of the equilibrium contact angle.
    pub cos_theta: f64,
    pub sin_theta: f64,
}

impl CsfParams {
    pub fn new(sigma: f64, contact_angle_deg: f64) -> Self {
        let t = contact_angle_deg.to_radians();
        Self { sigma, cos_theta: t.cos(), sin_theta: t.sin() }
    }
}

/// Pass 1: colour-gradient normals, reliability, contact angle.
pub struct CsfNormalPass {
    pub params: CsfParams,
}

impl<const D: usize> Pass<D> for CsfNormalPass {
    fn name(&self) -> &'static str {
        "surface_normal"
    }
    fn effects(&self) -> Vec<&'static str> {
        vec!["surface_tension", "surface_normal", "contact_angle"]
    }
    fn access(&self) -> Access {
        Access { reads: Fields::FLUID_STATE | Fields::NEIGHBOURS, writes: Fields::SURFACE_NORMAL, ..Access::default() }
    }
    fn run(&mut self, ctx: &mut Context<D>) -> Result<(), SimError> {
        let nf = ctx.particles.n_fluid();
        let p = &ctx.particles;
        let nl = &ctx.neighbours;
        let kernel = &ctx.kernel;
        let h = kernel.h;
        let support2 = kernel.support() * kernel.support();
        let min_r = 1e-6 * h;
        let rest = ctx.eos.rest_density;
        let (cos_t, sin_t) = (self.params.cos_theta, self.params.sin_theta);
        let fields = &mut ctx.surface;
        fields.normal[..nf]
            .par_iter_mut()
            .zip(&mut fields.unit_normal[..nf])
            .zip(&mut fields.weight[..nf])
            .zip(&mut fields.off_wall[..nf])
            .with_min_len(crate::MIN_PAR_LEN)
            .enumerate()
            .for_each(|(i, (((n_out, u_out), w_out), off_wall_out))| {
                let xi = p.positions()[i];
                let mut n = Vector::<D>::zeros();
                for &j in nl.fluid_fluid.row(i) {
                    let j = j as usize;
                    let x_ij = nl.domain.displacement(&xi, &p.positions()[j]);
                    let r2 = x_ij.norm_squared();
                    if r2 < support2 && r2 > min_r * min_r {
                        n -= x_ij * (kernel.dw_over_r(r2.sqrt()) * p.masses()[j] / p.densities()[j]);
                    }
                }
                // -sum_w V_w grad_i W_iw points from the wall into the fluid
                let mut wall = Vector::<D>::zeros();
                let mut wall_sum = 0.0;
                for &w in nl.fluid_wall.row(i) {
                    let w = w as usize;
                    let x_iw = nl.domain.displacement(&xi, &p.positions()[w]);
                    let r2 = x_iw.norm_squared();
                    if r2 < support2 && r2 > min_r * min_r {
                        let (w_iw, dw_r) = kernel.w_dw_over_r(r2.sqrt());
                        wall -= x_iw * (dw_r * p.masses()[w] / rest);
                        wall_sum += w_iw * p.masses()[w] / rest;
                    }
                }
                *off_wall_out = wall_fade(wall_sum);
                n += wall;
                *n_out = n;
                let norm = n.norm();
                *w_out = normal_weight(norm * h);
                *u_out = if norm * h > RELIABLE {
                    let mut u = n / norm;
                    let wall_norm = wall.norm();
                    if wall_norm * h > RELIABLE {
                        let m = wall / wall_norm;
                        let t = u - m * u.dot(&m);
                        let t_norm = t.norm();
                        let beta = contact_line_weight(t_norm);
                        if beta > 0.0 {
                            let turned = m * cos_t + t * (sin_t / t_norm);
                            u = (u * (1.0 - beta) + turned * beta).normalize();
                        }
                    }
                    u
                } else {
                    Vector::<D>::zeros()
                };
            });
        Ok(())
    }
}

/// Pass 2: curvature and the surface force.
pub struct CsfCurvatureForcePass {
    pub params: CsfParams,
}

impl<const D: usize> Pass<D> for CsfCurvatureForcePass {
    fn name(&self) -> &'static str {
        "surface_force"
    }
    fn effects(&self) -> Vec<&'static str> {
        vec!["surface_tension", "curvature"]
    }
    fn access(&self) -> Access {
        Access {
            reads: Fields::FLUID_STATE | Fields::NEIGHBOURS | Fields::SURFACE_NORMAL,
            writes: Fields::CURVATURE,
            adds: Fields::ACC,
            overrides: Fields::NONE,
        }
    }
    fn run(&mut self, ctx: &mut Context<D>) -> Result<(), SimError> {
        let nf = ctx.particles.n_fluid();
        let p = &ctx.particles;
        let nl = &ctx.neighbours;
        let kernel = &ctx.kernel;
        let h = kernel.h;
        let support2 = kernel.support() * kernel.support();
        let min_r = 1e-6 * h;
        let kappa_max = (D - 1) as f64 / h;
        let two_sigma = 2.0 * self.params.sigma;
        let half_dx_per_direction = 0.5 * ctx.params.dx / (D - 1) as f64;
        let w0 = kernel.w(0.0);
        let unit = &ctx.surface.unit_normal;
        let normal = &ctx.surface.normal;
        let weight = &ctx.surface.weight;
        ctx.rates.acc[..nf]
            .par_iter_mut()
            .zip(&mut ctx.surface.curvature[..nf])
            .with_min_len(crate::MIN_PAR_LEN)
            .enumerate()
            .for_each(|(i, (a, k_out))| {
                let ui = unit[i];
                if ui == Vector::<D>::zeros() {
                    *k_out = 0.0;
                    return;
                }
                let xi = p.positions()[i];
                let (mut num, mut den) = (0.0, 0.0);
                // the force's direction: the untwisted normals, smoothed
                let mut smooth = normal[i] * (weight[i] * w0 * p.masses()[i] / (p.densities()[i] * normal[i].norm()));
                for &j in nl.fluid_fluid.row(i) {
                    let j = j as usize;
                    if weight[j] == 0.0 {
                        continue;
                    }
                    let x_ij = nl.domain.displacement(&xi, &p.positions()[j]);
                    let r2 = x_ij.norm_squared();
                    if r2 < support2 && r2 > min_r * min_r {
                        let r = r2.sqrt();
                        let (w, dw_r) = kernel.w_dw_over_r(r);
                        let v_j = weight[j] * p.masses()[j] / p.densities()[j];
                        // grad_i W_ij = x_ij dW/dr / r; the tangential
                        // share of r_ij |grad_i W_ij| in the denominator
                        let cos = x_ij.dot(&ui);
                        num += (unit[j] - ui).dot(&x_ij) * dw_r * v_j;
                        den -= (r2 - cos * cos) * dw_r * v_j;
                        smooth += normal[j] * (w * v_j / normal[j].norm());
                    }
                }
                let kappa_here =
                    if den > 0.0 { ((D - 1) as f64 * num / den).clamp(-kappa_max, kappa_max) } else { 0.0 };
                // the surface lies half a spacing beyond the last particle row
                let kappa = kappa_here / (1.0 + kappa_here * half_dx_per_direction);
                *k_out = kappa;
                let m = smooth.normalize();
                *a -= m * (two_sigma * kappa * normal[i].dot(&m) / p.densities()[i]);
            });
        Ok(())
    }
}

/// The wall's kernel sum (its share of the Shepard sum, 1/2 at a wall's
/// surface) at which the band force of [`CsfBandForcePass`] has faded out.
pub const BAND_WALL_FADE: f64 = 0.05;

/// 1 beyond the reach of every wall particle, falling smoothly to 0 as the
/// wall's kernel sum rises to [`BAND_WALL_FADE`].
#[inline]
fn wall_fade(wall_sum: f64) -> f64 {
    let s = (wall_sum / BAND_WALL_FADE).min(1.0);
    1.0 - s * s * (3.0 - 2.0 * s)
}

/// Pass 3: the surface force on the rest of the surface band.
///
/// The colour gradient of a particle in the last rows is a sum of pair
/// terms, -V_j grad_i W_ij, and particle j's own gradient holds the same
/// term with the opposite sign. If only the particles with a reliable
/// normal carry the force, a pair that joins a surface particle to one
/// beneath changes the surface force as the gap between them changes,
/// while the particle beneath feels nothing back: the force is not a
/// gradient, and with the interior lagging the surface rows by a few
/// degrees (the free-surface viscous layer) it feeds an oscillation
/// (docs/calibration.md §7.1). Giving the particles beneath their own
/// -2 sigma kappa n_j / rho_j, with the curvature of the surface above them
/// (the weighted kernel average of their reliable neighbours'), makes the
/// pair terms cancel across the band wherever the curvature is uniform, as
/// the continuum's integral of |grad c| across a surface is 1 whatever the
/// spacing of the rows. Deep inside, n_j ~ 0 and no surface is in reach,
/// so nothing is added (the mode-2 drop's decay: 14.3 -> 23 1/s at R/dx =
/// 12, measured). Within reach of a wall the band carries no force: there
/// the colour gradient holds the wall's share, whose pair terms have no
/// partner, and the reliable neighbours include the contact line, whose
/// turned normals give a curvature up to 1/h. So the force fades out as the
/// wall's kernel sum sum_w V_w W_iw, of the particle or of any neighbour,
/// rises from 0 to [`BAND_WALL_FADE`]. Even so a contact line pairs more
/// readily with the band on, which is why the wall builders turn it off
/// (docs/calibration.md §7.3).
pub struct CsfBandForcePass {
    pub params: CsfParams,
}

impl<const D: usize> Pass<D> for CsfBandForcePass {
    fn name(&self) -> &'static str {
        "surface_band"
    }
    fn effects(&self) -> Vec<&'static str> {
        vec!["surface_tension"]
    }
    fn access(&self) -> Access {
        Access {
            reads: Fields::FLUID_STATE | Fields::NEIGHBOURS | Fields::SURFACE_NORMAL | Fields::CURVATURE,
            writes: Fields::NONE,
            adds: Fields::ACC,
            overrides: Fields::NONE,
        }
    }
    fn run(&mut self, ctx: &mut Context<D>) -> Result<(), SimError> {
        let nf = ctx.particles.n_fluid();
        let p = &ctx.particles;
        let nl = &ctx.neighbours;
        let kernel = &ctx.kernel;
        let support2 = kernel.support() * kernel.support();
        let min_r = 1e-6 * kernel.h;
        let two_sigma = 2.0 * self.params.sigma;
        let off_wall = &ctx.surface.off_wall;
        let unit = &ctx.surface.unit_normal;
        let normal = &ctx.surface.normal;
        let weight = &ctx.surface.weight;
        let curvature = &ctx.surface.curvature;
        ctx.rates.acc[..nf].par_iter_mut().with_min_len(crate::MIN_PAR_LEN).enumerate().for_each(|(i, a)| {
            if unit[i] != Vector::<D>::zeros() {
                return;
            }
            // the band force fades out within reach of a wall, and so does
            // that of a particle whose neighbours are: their curvature
            // holds the contact line's turned normals
            let mut fade = off_wall[i];
            if fade == 0.0 {
                return;
            }
            let xi = p.positions()[i];
            let (mut num, mut den) = (0.0, 0.0);
            for &j in nl.fluid_fluid.row(i) {
                let j = j as usize;
                // most neighbours of an interior particle neither carry a
                // curvature nor lie near a wall: nothing to read from them
                if weight[j] == 0.0 && off_wall[j] == 1.0 {
                    continue;
                }
                let r2 = nl.domain.displacement(&xi, &p.positions()[j]).norm_squared();
                if r2 >= support2 {
                    continue;
                }
                fade = fade.min(off_wall[j]);
                if fade == 0.0 {
                    return;
                }
                if weight[j] > 0.0 && r2 > min_r * min_r {
                    let wv = kernel.w(r2.sqrt()) * weight[j] * p.masses()[j] / p.densities()[j];
                    num += curvature[j] * wv;
                    den += wv;
                }
            }
            if den > 0.0 {
                *a -= normal[i] * (fade * two_sigma * (num / den) / p.densities()[i]);
            }
        });
        Ok(())
    }
}
