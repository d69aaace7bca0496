//! The checks of a scene before its first step: each error names the
//! field at fault (and the first offending particle).

use super::SceneConfig;
use crate::error::SimError;
use crate::numerics::neighbours::CellGrid;
use crate::particles::Vector;

fn e(field: &str, message: impl Into<String>) -> SimError {
    SimError::scene(field, message)
}

impl<const D: usize> SceneConfig<D> {
    /// Check every field; the first problem found is returned.
    pub fn validate(&self) -> Result<(), SimError> {
        let finite_pos = |x: f64| x.is_finite() && x > 0.0;
        if !finite_pos(self.dx) {
            return Err(e("dx", format!("must be a positive finite length in m, got {}", self.dx)));
        }
        if !(1e-9..=1e3).contains(&self.dx) {
            return Err(e("dx", format!("{} m is outside the supported range [1e-9, 1e3] m", self.dx)));
        }
        if !(self.smoothing_ratio.is_finite() && self.smoothing_ratio >= 0.9 && self.smoothing_ratio <= 3.0) {
            return Err(e(
                "smoothing_ratio",
                format!("h/dx must lie in [0.9, 3.0] (1.2-1.5 recommended), got {}", self.smoothing_ratio),
            ));
        }
        if !finite_pos(self.rest_density) {
            return Err(e("rest_density", format!("must be positive and finite, got {}", self.rest_density)));
        }
        let nf = self.fluid_positions.len();
        if nf == 0 {
            return Err(e("fluid_positions", "the scene has no fluid particles"));
        }
        if nf + self.wall_positions.len() >= u32::MAX as usize {
            return Err(e("fluid_positions", "too many particles (limit 2^32 - 1)"));
        }
        for (name, len) in [
            ("fluid_velocities", self.fluid_velocities.len()),
            ("fluid_densities", self.fluid_densities.len()),
            ("fluid_masses", self.fluid_masses.len()),
        ] {
            if len != nf {
                return Err(e(name, format!("has {len} rows but there are {nf} fluid particles")));
            }
        }
        let bad_vec = |v: &[Vector<D>]| v.iter().position(|x| !x.iter().all(|c| c.is_finite()));
        if let Some(i) = bad_vec(&self.fluid_positions) {
            return Err(e(
                "fluid_positions",
                format!("particle {i} is not finite: {:?}", self.fluid_positions[i].as_slice()),
            ));
        }
        if let Some(i) = bad_vec(&self.fluid_velocities) {
            return Err(e("fluid_velocities", format!("particle {i} is not finite")));
        }
        if let Some(i) = bad_vec(&self.wall_positions) {
            return Err(e("wall_positions", format!("wall particle {i} is not finite")));
        }
        if let Some(i) = self.fluid_densities.iter().position(|&r| !finite_pos(r)) {
            return Err(e(
                "fluid_densities",
                format!("particle {i} has density {} (must be > 0)", self.fluid_densities[i]),
            ));
        }
        if let Some(i) = self.fluid_masses.iter().position(|&m| !finite_pos(m)) {
            return Err(e("fluid_masses", format!("particle {i} has mass {} (must be > 0)", self.fluid_masses[i])));
        }
        self.validate_physics()?;
        self.validate_domain()?;
        self.validate_walls()?;
        self.sound_speed()?;
        Ok(())
    }

    fn validate_physics(&self) -> Result<(), SimError> {
        let ph = &self.physics;
        if !(ph.cfl.is_finite() && ph.cfl > 0.0 && ph.cfl <= 1.0) {
            return Err(e("cfl", format!("must lie in (0, 1], got {}", ph.cfl)));
        }
        if let Some(c) = ph.sound_speed {
            if !(c.is_finite() && c > 0.0) {
                return Err(e("sound_speed", format!("must be positive in m/s, got {c}")));
            }
        }
        if let Some(r) = ph.far_field_radius {
            if !(r.is_finite() && r > 0.0) {
                return Err(e("far_field_radius", format!("must be a positive distance in m, got {r}")));
            }
        }
        if let Some(mu) = ph.viscosity {
            if !(mu.is_finite() && mu >= 0.0) {
                return Err(e("viscosity", format!("dynamic viscosity must be >= 0 Pa s, got {mu}")));
            }
        }
        for (name, v) in [
            ("artificial_viscosity", ph.artificial_viscosity),
            ("artificial_viscosity_beta", ph.artificial_viscosity_beta),
            ("limiter_eta", ph.limiter_eta),
            ("tensile_correction", ph.tensile_correction),
            ("shifting", ph.shifting),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(e(name, format!("must be >= 0, got {v}")));
            }
        }
        if ph.riemann_reconstruction && ph.formulation != crate::scene::Formulation::Riemann {
            return Err(e(
                "riemann_reconstruction",
                "reconstructs the states of the Riemann flux: it needs formulation=\"riemann\"",
            ));
        }
        if !(ph.xsph.is_finite() && (0.0..=1.0).contains(&ph.xsph)) {
            return Err(e("xsph", format!("epsilon must lie in [0, 1], got {}", ph.xsph)));
        }
        if ph.gravity.len() != D || !ph.gravity.iter().all(|g| g.is_finite()) {
            return Err(e("gravity", format!("must be {D} finite components, got {:?}", ph.gravity)));
        }
        if let Some(s) = ph.surface_tension {
            if !(s.is_finite() && s >= 0.0) {
                return Err(e("surface_tension", format!("sigma must be >= 0 N/m, got {s}")));
            }
        }
        if !(ph.contact_angle.is_finite() && ph.contact_angle > 0.0 && ph.contact_angle < 180.0) {
            return Err(e("contact_angle", format!("must lie in (0, 180) degrees, got {}", ph.contact_angle)));
        }
        if !(ph.damping.is_finite() && (0.0..1.0).contains(&ph.damping)) {
            return Err(e("damping", format!("must lie in [0, 1), got {}", ph.damping)));
        }
        if let Some(f) = ph.wall_pressure_floor {
            if !f.is_finite() {
                return Err(e("wall_pressure_floor", format!("must be finite in Pa, got {f}")));
            }
        }
        if !ph.background_pressure.is_finite() {
            return Err(e("background_pressure", "must be finite"));
        }
        if let Some(u) = ph.reference_speed {
            if !(u.is_finite() && u >= 0.0) {
                return Err(e("reference_speed", format!("must be >= 0 m/s, got {u}")));
            }
        }
        Ok(())
    }

    fn validate_domain(&self) -> Result<(), SimError> {
        if self.periodic.iter().any(|&p| p) && self.domain.is_none() {
            return Err(e("periodic", "periodic axes need a domain box"));
        }
        if let Some((lo, hi)) = self.domain {
            for a in 0..D {
                if !(lo[a].is_finite() && hi[a].is_finite() && hi[a] > lo[a]) {
                    return Err(e("domain", format!("axis {a}: need finite lo < hi, got [{}, {}]", lo[a], hi[a])));
                }
                if self.periodic[a] && hi[a] - lo[a] < 3.0 * 2.3 * self.h() {
                    return Err(e(
                        "periodic",
                        format!("axis {a}: the periodic length must be at least 3 neighbour cells (6.9 h)"),
                    ));
                }
            }
            let inside = |x: &Vector<D>| (0..D).all(|a| x[a] >= lo[a] && x[a] <= hi[a]);
            if let Some(i) = self.fluid_positions.iter().position(|x| !inside(x)) {
                return Err(e(
                    "fluid_positions",
                    format!("particle {i} at {:?} is outside the domain", self.fluid_positions[i].as_slice()),
                ));
            }
            if let Some(i) = self.wall_positions.iter().position(|x| !inside(x)) {
                return Err(e("wall_positions", format!("wall particle {i} is outside the domain")));
            }
        }
        Ok(())
    }

    /// Fluid must not start inside a wall, and a wall must be at least
    /// ceil(2h/dx) layers thick wherever it has a surface.
    fn validate_walls(&self) -> Result<(), SimError> {
        if self.wall_positions.is_empty() {
            return Ok(());
        }
        let dx = self.dx;
        let dom = self.domain_geometry();
        let mut all = self.wall_positions.clone();
        let nw = all.len();
        all.extend_from_slice(&self.fluid_positions);
        // fluid inside or below a wall: its wall kernel sum exceeds that of a
        // point 0.1 dx below a flat wall surface (the depth test of the
        // penetration guard, which also holds between lattice sites)
        let mut grid = CellGrid::new(2.0 * self.h(), dom);
        grid.rebuild(&all, 0..nw);
        let kernel = crate::numerics::kernel::Kernel::new(self.kernel, self.h(), D);
        let critical = crate::step::guards::flat_wall_sum::<D>(&kernel, dx, 0.1);
        let vol = dx.powi(D as i32);
        let mut out = Vec::new();
        for (i, x) in self.fluid_positions.iter().enumerate() {
            out.clear();
            grid.query(x, 2.0 * self.h(), u32::MAX, &mut out);
            let s: f64 = out.iter().map(|&w| kernel.w(dom.displacement(x, &all[w as usize]).norm())).sum::<f64>() * vol;
            let touching = out.iter().any(|&w| dom.displacement(x, &all[w as usize]).norm() < 0.5 * dx * (1.0 - 1e-9));
            if s > critical || touching {
                return Err(SimError::scene(
                    "fluid_positions",
                    format!("fluid particle {i} at {:?} lies inside or below a wall", x.as_slice()),
                ));
            }
        }
        let mut grid = CellGrid::new(dx, dom);
        grid.rebuild(&all, 0..nw);
        // thickness along each lattice axis, from every exposed wall face
        let need = self.required_wall_layers();
        let has_wall_at = |p: &Vector<D>, out: &mut Vec<u32>| {
            out.clear();
            grid.query(p, 0.3 * dx, u32::MAX, out);
            !out.is_empty()
        };
        for w in 0..nw {
            let xw = all[w];
            for a in 0..D {
                for sign in [1.0, -1.0] {
                    let mut step = Vector::<D>::zeros();
                    step[a] = sign * dx;
                    if has_wall_at(&(xw + step), &mut out) {
                        continue;
                    }
                    // exposed face: count layers inwards
                    let mut layers = 1;
                    while layers < need && has_wall_at(&(xw - step * layers as f64), &mut out) {
                        layers += 1;
                    }
                    if layers < need {
                        return Err(SimError::scene(
                            "wall_positions",
                            format!(
                                "the wall is only {layers} layer(s) thick at wall particle {w} (axis {a}); \
                                 the kernel support 2h = {:.3} dx needs at least {need} layers",
                                2.0 * self.smoothing_ratio
                            ),
                        ));
                    }
                }
            }
        }
        Ok(())
    }
}
