//! The Verlet lists of a rate evaluation (fluid-fluid, fluid-wall,
//! wall-fluid) and the active wall set they select.

use super::{CellGrid, Csr, Domain};
use crate::particles::Vector;
use rayon::prelude::*;

/// The three neighbour relations a rate evaluation needs, as Verlet lists:
/// built with radius `radius + skin` and reused until some fluid particle
/// has moved more than skin/2 since the build, so every pair closer than
/// `radius` is always listed. Pair loops must still test r < radius (the
/// kernels and the IIF vanish there anyway).
#[derive(Clone, Debug)]
pub struct NeighbourLists<const D: usize> {
    /// Interaction radius (the kernel support 2h).
    pub radius: f64,
    pub skin: f64,
    pub domain: Domain<D>,
    fluid_grid: CellGrid<D>,
    wall_grid: CellGrid<D>,
    /// Positions at the last build (all particles); empty before the first.
    reference: Vec<Vector<D>>,
    /// Number of list builds so far.
    pub builds: u64,
    /// fluid i -> fluid j (j != i)
    pub fluid_fluid: Csr,
    /// fluid i -> wall w (absolute particle indices)
    pub fluid_wall: Csr,
    /// Active wall k -> fluid f: row k belongs to wall particle
    /// `n_fluid + active_walls[k]`.
    pub wall_fluid: Csr,
    /// The active wall set: wall particles (numbered from 0 in the wall
    /// range, ascending) that some fluid particle lists, i.e. that lie
    /// within radius + skin of a fluid particle at the last build. Until the
    /// next build no fluid particle moves more than skin/2, so every wall
    /// particle that can enter a fluid sum within the kernel support is in
    /// it, and the wall passes skip the rest of the wall (in 3D, most of it).
    pub active_walls: Vec<u32>,
    /// Wall particles whose state may differ from that of a wall without
    /// fluid support and that a build since the last wall-state pass left
    /// out of the active set: that pass returns them to that state and
    /// empties the list. (Builds accumulate here: a post-step Shepard
    /// rebuild can come before the next evaluation's own rebuild.)
    pub released_walls: Vec<u32>,
    /// Every wall particle counts as active: the full-wall computation the
    /// active set must reproduce (a switch for tests).
    pub all_walls_active: bool,
    /// The state of the walls outside the active set is not known (no build
    /// yet, or the lists were rebuilt from a restored state): the next build
    /// releases every wall particle outside its active set.
    walls_unknown: bool,
    /// Scratch flags, one per wall particle.
    wall_listed: Vec<bool>,
}

impl<const D: usize> NeighbourLists<D> {
    /// Exact lists (no skin): rebuilt at every update.
    pub fn new(radius: f64, domain: Domain<D>, positions: &[Vector<D>], n_fluid: usize) -> Self {
        Self::with_skin(radius, 0.0, domain, positions, n_fluid)
    }

    pub fn with_skin(radius: f64, skin: f64, domain: Domain<D>, positions: &[Vector<D>], n_fluid: usize) -> Self {
        let list_radius = radius + skin;
        let mut wall_grid = CellGrid::new(list_radius, domain);
        wall_grid.rebuild(positions, n_fluid..positions.len());
        Self {
            radius,
            skin,
            domain,
            fluid_grid: CellGrid::new(list_radius, domain),
            wall_grid,
            reference: Vec::new(),
            builds: 0,
            fluid_fluid: Csr::default(),
            fluid_wall: Csr::default(),
            wall_fluid: Csr::default(),
            active_walls: Vec::new(),
            released_walls: Vec::new(),
            all_walls_active: false,
            walls_unknown: true,
            wall_listed: Vec::new(),
        }
    }

    /// Largest fluid displacement since the last build.
    fn max_displacement(&self, positions: &[Vector<D>], n_fluid: usize) -> f64 {
        let (dom, r) = (&self.domain, &self.reference);
        positions[..n_fluid]
            .par_iter()
            .with_min_len(crate::MIN_PAR_LEN_CHEAP)
            .zip(&r[..n_fluid])
            .map(|(x, x0)| dom.displacement(x, x0).norm_squared())
            .reduce(|| 0.0, f64::max)
            .sqrt()
    }

    /// Make the lists valid for `positions`: rebuild only if needed.
    /// Returns whether a rebuild happened.
    pub fn update(&mut self, positions: &[Vector<D>], n_fluid: usize) -> bool {
        if self.skin > 0.0
            && self.reference.len() == positions.len()
            && self.max_displacement(positions, n_fluid) <= 0.5 * self.skin
        {
            return false;
        }
        self.reference.clear();
        self.reference.extend_from_slice(positions);
        self.build(n_fluid);
        true
    }

    /// The positions of the last build (for checkpoints).
    pub fn reference(&self) -> &[Vector<D>] {
        &self.reference
    }

    /// Rebuild from given reference positions (restart from a checkpoint:
    /// the lists, and so every summation order, come out as in the
    /// uninterrupted run).
    pub fn rebuild_from(&mut self, reference: &[Vector<D>], n_fluid: usize) {
        // the wall states are those of another build (a restored state)
        self.walls_unknown = true;
        self.reference.clear();
        self.reference.extend_from_slice(reference);
        self.build(n_fluid);
    }

    fn build(&mut self, n_fluid: usize) {
        self.builds += 1;
        self.fluid_grid.rebuild(&self.reference, 0..n_fluid);
        let r = self.radius + self.skin;
        let n_wall = self.reference.len() - n_fluid;
        {
            let (positions, fg, wg) = (&self.reference, &self.fluid_grid, &self.wall_grid);
            self.fluid_fluid.build(n_fluid, |i, out| fg.query(&positions[i], r, i as u32, out));
            if n_wall > 0 {
                self.fluid_wall.build(n_fluid, |i, out| wg.query(&positions[i], r, u32::MAX, out));
            }
        }
        if n_wall > 0 {
            self.select_active_walls(n_fluid, n_wall);
            let (positions, fg, active) = (&self.reference, &self.fluid_grid, &self.active_walls);
            // the relation is symmetric, so these rows are the full wall's
            // rows of the active walls, in the same order
            self.wall_fluid
                .build(active.len(), |k, out| fg.query(&positions[n_fluid + active[k] as usize], r, u32::MAX, out));
        }
        // Memory: the fluid grid is rebuilt at every build and read only
        // by it, so its entries are not kept between builds (the wall grid,
        // built once for walls that never move, is)
        self.fluid_grid.release();
    }

    /// Heap bytes held by the lists, the grids, the reference positions
    /// and the wall sets, for the memory accounting.
    pub fn heap_bytes(&self) -> usize {
        self.fluid_fluid.heap_bytes()
            + self.fluid_wall.heap_bytes()
            + self.wall_fluid.heap_bytes()
            + self.fluid_grid.heap_bytes()
            + self.wall_grid.heap_bytes()
            + self.reference.capacity() * std::mem::size_of::<Vector<D>>()
            + (self.active_walls.capacity() + self.released_walls.capacity()) * 4
            + self.wall_listed.capacity()
    }

    /// The active wall set of the fluid-wall lists just built, and the wall
    /// particles it releases.
    fn select_active_walls(&mut self, n_fluid: usize, n_wall: usize) {
        let listed = &mut self.wall_listed;
        listed.clear();
        listed.resize(n_wall, self.all_walls_active);
        for q in 0..self.fluid_wall.rows() {
            for &w in self.fluid_wall.row(q) {
                listed[w as usize - n_fluid] = true;
            }
        }
        let old = std::mem::take(&mut self.active_walls);
        self.active_walls = (0..n_wall as u32).filter(|&w| listed[w as usize]).collect();
        if self.walls_unknown {
            self.released_walls.clear();
            self.released_walls.extend((0..n_wall as u32).filter(|&w| !listed[w as usize]));
            self.walls_unknown = false;
        } else {
            self.released_walls.extend(old.into_iter().filter(|&w| !listed[w as usize]));
        }
    }
}
