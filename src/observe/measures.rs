//! The quantities an observer samples (docs/theory.md §10.3): a
//! Shepard-interpolated field at a fixed point, one particle's value, the
//! spread factor of a drop on a wall, the lowest fluid height and a
//! finiteness check. Each is a read-only function of the state; sums run
//! sequentially in particle order, so a sample is the same on any number
//! of threads.

use crate::particles::{Vector, FLUID, WALL};
use crate::step::simulation::Simulation;
use rayon::prelude::*;

/// Which field a point or particle measure reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Field {
    Pressure,
    Density,
}

impl Field {
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "pressure" => Some(Self::Pressure),
            "density" => Some(Self::Density),
            _ => None,
        }
    }

    fn values<const D: usize>(self, sim: &Simulation<D>) -> &[f64] {
        let p = &sim.ctx.particles;
        match self {
            Self::Pressure => p.pressures(),
            Self::Density => p.densities(),
        }
    }
}

/// The particle set a point probe interpolates over.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProbeSet {
    /// Fluid only (the paper's P1).
    Fluid,
    /// Fluid and wall (P2).
    All,
    /// Wall particles with fluid in their kernel (P3).
    Wall,
}

impl ProbeSet {
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "fluid" => Some(Self::Fluid),
            "all" => Some(Self::All),
            "wall" => Some(Self::Wall),
            _ => None,
        }
    }
}

/// A measure: how one number is read from the state.
#[derive(Clone, Debug)]
pub enum Measure<const D: usize> {
    /// sum q_j V_j W / sum V_j W at `point` over `set`; NaN where the fluid
    /// Shepard sum is below `min_support` (fluid and all), or where no wall
    /// particle has fluid in its kernel (wall: the core sets p_w = 0 there,
    /// a convention, not a value).
    Point { point: Vector<D>, field: Field, set: ProbeSet, min_support: f64 },
    /// The value of the particle with this id (a Lagrangian monitor);
    /// `index` caches where it was last found.
    Particle { id: u64, field: Field, index: usize },
    /// D* = D_c / D: the fluid within `band` dx above `wall_surface`,
    /// walked outwards from the impact axis while consecutive gaps stay
    /// within `max_gap` dx (detached droplets excluded); D_c is the
    /// extent plus one dx (2D: along x; 3D: twice the largest distance
    /// from the axis, plus dx). Zero for an empty band.
    Spread { wall_surface: f64, band: f64, max_gap: f64, centre: f64, dx: f64, diameter: f64 },
    /// min over the fluid of (height - wall_surface) / dx.
    Lowest { wall_surface: f64, dx: f64 },
    /// 1 when every fluid position is finite, else 0.
    Finite,
}

impl<const D: usize> Measure<D> {
    pub fn value(&mut self, sim: &Simulation<D>) -> f64 {
        match self {
            Self::Point { point, field, set, min_support } => point_value(sim, point, *field, *set, *min_support),
            Self::Particle { id, field, index } => {
                let ids = sim.ctx.particles.ids();
                if ids.get(*index) != Some(id) {
                    match ids.iter().position(|x| x == id) {
                        Some(i) => *index = i,
                        None => return f64::NAN,
                    }
                }
                field.values(sim)[*index]
            }
            Self::Spread { wall_surface, band, max_gap, centre, dx, diameter } => {
                spread_factor(sim, *wall_surface, *band, *max_gap, *centre, *dx, *diameter)
            }
            Self::Lowest { wall_surface, dx } => {
                let p = &sim.ctx.particles;
                let low = p.positions()[..p.n_fluid()].iter().map(|x| x[D - 1]).fold(f64::INFINITY, f64::min);
                (low - *wall_surface) / *dx
            }
            Self::Finite => {
                let p = &sim.ctx.particles;
                f64::from(u8::from(p.positions()[..p.n_fluid()].iter().all(|x| x.iter().all(|c| c.is_finite()))))
            }
        }
    }
}

/// Indices of the particles closer than `radius` to `x`, in index order.
fn within<const D: usize>(positions: &[Vector<D>], x: &Vector<D>, radius: f64) -> Vec<usize> {
    let r2 = radius * radius;
    (0..positions.len())
        .into_par_iter()
        .with_min_len(crate::MIN_PAR_LEN_CHEAP)
        .filter(|&j| (positions[j] - x).norm_squared() < r2)
        .collect()
}

fn point_value<const D: usize>(
    sim: &Simulation<D>,
    point: &Vector<D>,
    field: Field,
    set: ProbeSet,
    min_support: f64,
) -> f64 {
    let p = &sim.ctx.particles;
    let kernel = &sim.ctx.kernel;
    let (x, m, rho, kinds) = (p.positions(), p.masses(), p.densities(), p.kinds());
    let near = within(x, point, kernel.support());
    let vw = |j: usize| m[j] / rho[j] * kernel.w((x[j] - point).norm());
    let fluid_support: f64 = near.iter().filter(|&&j| kinds[j] == FLUID).map(|&j| vw(j)).sum();
    let selected: Vec<usize> = match set {
        ProbeSet::Fluid | ProbeSet::All if fluid_support < min_support => return f64::NAN,
        ProbeSet::Fluid => near.iter().copied().filter(|&j| kinds[j] == FLUID).collect(),
        ProbeSet::All => near,
        ProbeSet::Wall => {
            // fluid that can reach a wall particle within the support of the point
            let fluid: Vec<usize> =
                within(x, point, 2.0 * kernel.support()).into_iter().filter(|&j| kinds[j] == FLUID).collect();
            let floor = 1e-12 * kernel.w(0.0);
            near.iter()
                .copied()
                .filter(|&w| kinds[w] == WALL)
                .filter(|&w| fluid.iter().map(|&f| kernel.w((x[w] - x[f]).norm())).sum::<f64>() > floor)
                .collect()
        }
    };
    if selected.is_empty() {
        return f64::NAN;
    }
    let q = field.values(sim);
    let (num, den) = selected.iter().fold((0.0, 0.0), |(a, b), &j| {
        let v = vw(j);
        (a + q[j] * v, b + v)
    });
    if den <= 1e-300 {
        return f64::NAN;
    }
    num / den
}

fn spread_factor<const D: usize>(
    sim: &Simulation<D>,
    wall_surface: f64,
    band: f64,
    max_gap: f64,
    centre: f64,
    dx: f64,
    diameter: f64,
) -> f64 {
    let p = &sim.ctx.particles;
    let fluid = &p.positions()[..p.n_fluid()];
    let gap = max_gap * dx * (1.0 + 1e-9);
    let in_band = fluid.iter().filter(|x| x[D - 1] - wall_surface < band * dx);
    if D == 2 {
        let mut xs: Vec<f64> = in_band.map(|x| x[0]).collect();
        if xs.is_empty() {
            return 0.0;
        }
        xs.sort_by(f64::total_cmp);
        // the first particle nearest the axis, then outwards until a gap
        let mut i0 = 0;
        for (i, &v) in xs.iter().enumerate() {
            if (v - centre).abs() < (xs[i0] - centre).abs() {
                i0 = i;
            }
        }
        let mut lo = i0;
        while lo > 0 && xs[lo] - xs[lo - 1] <= gap {
            lo -= 1;
        }
        let mut hi = i0;
        while hi + 1 < xs.len() && xs[hi + 1] - xs[hi] <= gap {
            hi += 1;
        }
        (xs[hi] - xs[lo] + dx) / diameter
    } else {
        let mut r: Vec<f64> = in_band.map(|x| ((x[0] - centre).powi(2) + (x[1] - centre).powi(2)).sqrt()).collect();
        if r.is_empty() {
            return 0.0;
        }
        r.sort_by(f64::total_cmp);
        let mut hi = 0;
        while hi + 1 < r.len() && r[hi + 1] - r[hi] <= gap {
            hi += 1;
        }
        (2.0 * r[hi] + dx) / diameter
    }
}
