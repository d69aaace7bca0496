//! Cell-linked-list neighbour search (cell size = kernel support 2h).
//!
//! Particles are binned by integer cell coordinates packed into one sortable
//! key; each query scans the 3^D surrounding cells with one binary search per
//! row of three cells. The result is stored as compressed rows (CSR), one row
//! per query particle, in a fixed order (cell key, then particle index), so
//! every gather loop that walks it sums in the same order on any number of
//! threads. Fluid-fluid, fluid-wall and wall-fluid relations are separate
//! lists: the walls never move, so their grid is built once.

use crate::particles::Vector;
use crate::step::pipeline::{Access, Fields};
use rayon::prelude::*;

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

/// Rows of a chunked CSR: row q is `chunks[q / CSR_CHUNK][bounds[q].0..bounds[q].1]`.
const CSR_CHUNK: usize = 256;

/// Compressed rows, stored as one index buffer per chunk of `CSR_CHUNK`
/// rows. Performance and memory: each chunk is filled in parallel straight
/// into its own buffer, which is kept from one build to the next, so a
/// rebuild allocates nothing in steady state, has no serial concatenation
/// (it used to copy every index once more, serially, and to hold both
/// copies at the peak).
#[derive(Clone, Debug, Default)]
pub struct Csr {
    chunks: Vec<Vec<u32>>,
    bounds: Vec<(u32, u32)>,
}

impl Csr {
    /// Row q; a list that was never built (e.g. fluid-wall pairs in a
    /// scene without walls, which allocates nothing) has empty rows.
    #[inline]
    pub fn row(&self, q: usize) -> &[u32] {
        if self.bounds.is_empty() {
            return &[];
        }
        let (a, b) = self.bounds[q];
        &self.chunks[q / CSR_CHUNK][a as usize..b as usize]
    }
    pub fn rows(&self) -> usize {
        self.bounds.len()
    }
    pub fn total(&self) -> usize {
        self.chunks.iter().map(|c| c.len()).sum()
    }

    /// Fill the rows in parallel, chunk by chunk. `f(q, out)` appends row
    /// q's entries to `out`. Rows do not depend on how the work is split.
    pub fn build(&mut self, n_rows: usize, f: impl Fn(usize, &mut Vec<u32>) + Sync) {
        let n_chunks = n_rows.div_ceil(CSR_CHUNK);
        self.chunks.resize_with(n_chunks, Vec::new);
        self.bounds.clear();
        self.bounds.resize(n_rows, (0, 0));
        // one task per chunk of rows (the chunk is the grain already)
        self.chunks.par_iter_mut().zip(self.bounds.par_chunks_mut(CSR_CHUNK)).enumerate().for_each(|(c, (idx, b))| {
            idx.clear();
            let start = c * CSR_CHUNK;
            for (k, bq) in b.iter_mut().enumerate() {
                let before = idx.len() as u32;
                f(start + k, idx);
                *bq = (before, idx.len() as u32);
            }
            // the doubling growth of a first build can leave up to half a
            // buffer unused: give most of it back, keep some slack for the
            // next build
            if idx.capacity() > idx.len() + idx.len() / 2 {
                idx.shrink_to(idx.len() + idx.len() / 8);
            }
        });
    }
}

const KEY_BITS: u32 = 21;
const KEY_OFFSET: i64 = 1 << (KEY_BITS - 1);
const KEY_MASK: i64 = (1 << KEY_BITS) - 1;

/// A binned set of particles (a contiguous index range of the particle
/// arrays), sorted by cell key.
#[derive(Clone, Debug)]
pub struct CellGrid<const D: usize> {
    cell: f64,
    inv_cell: f64,
    origin: Vector<D>,
    /// Cells per axis along periodic axes (unused for open axes).
    n_cells: [i64; D],
    domain: Domain<D>,
    /// (cell key, particle index), sorted.
    entries: Vec<(u64, u32)>,
}

impl<const D: usize> CellGrid<D> {
    /// `cell` must be >= the search radius. On periodic axes the cell is
    /// stretched so that a whole number (>= 3) of cells fills the box.
    pub fn new(cell: f64, domain: Domain<D>) -> Self {
        let mut n_cells = [1i64; D];
        let mut c = cell;
        for a in 0..D {
            if domain.periodic[a] {
                let n = (domain.length[a] / cell).floor().max(1.0) as i64;
                n_cells[a] = n;
                // every periodic axis shares one cell size: the largest
                c = c.max(domain.length[a] / n as f64);
            }
        }
        Self { cell: c, inv_cell: 1.0 / c, origin: domain.lo, n_cells, domain, entries: Vec::new() }
    }

    #[inline]
    fn coords(&self, x: &Vector<D>) -> [i64; D] {
        let mut c = [0i64; D];
        for a in 0..D {
            let v = ((x[a] - self.origin[a]) * self.inv_cell).floor() as i64;
            c[a] = if self.domain.periodic[a] {
                v.rem_euclid(self.n_cells[a])
            } else {
                v.clamp(-KEY_OFFSET + 2, KEY_OFFSET - 2)
            };
        }
        c
    }

    #[inline]
    fn key(c: &[i64; D]) -> u64 {
        let mut k: i64 = 0;
        for a in (0..D).rev() {
            k = (k << KEY_BITS) | ((c[a] + KEY_OFFSET) & KEY_MASK);
        }
        k as u64
    }

    /// Re-bin the particles `range` of `positions`.
    pub fn rebuild(&mut self, positions: &[Vector<D>], range: std::ops::Range<usize>) {
        let start = range.start;
        // into the kept buffer: no allocation per rebuild
        let mut entries = std::mem::take(&mut self.entries);
        entries.clear();
        let this = &*self;
        entries.par_extend(
            positions[range]
                .par_iter()
                .with_min_len(crate::MIN_PAR_LEN_CHEAP)
                .enumerate()
                .map(|(k, x)| (Self::key(&this.coords(x)), (start + k) as u32)),
        );
        entries.par_sort_unstable();
        self.entries = entries;
    }

    /// Append every binned particle j != `exclude` with |x - x_j| < radius.
    pub fn query(&self, positions: &[Vector<D>], x: &Vector<D>, radius: f64, exclude: u32, out: &mut Vec<u32>) {
        debug_assert!(radius <= self.cell * (1.0 + 1e-12));
        let r2 = radius * radius;
        let c = self.coords(x);
        // iterate over the 3^(D-1) rows perpendicular to axis 0
        let rows = 3usize.pow((D - 1) as u32);
        for row in 0..rows {
            let mut cc = c;
            let mut code = row;
            for a in 1..D {
                let off = (code % 3) as i64 - 1;
                code /= 3;
                let v = c[a] + off;
                // scenes guarantee >= 3 cells on a periodic axis, so the three
                // wrapped cells are distinct
                cc[a] = if self.domain.periodic[a] { v.rem_euclid(self.n_cells[a]) } else { v };
            }
            if self.domain.periodic[0] {
                for off in -1i64..=1 {
                    let mut c1 = cc;
                    c1[0] = (c[0] + off).rem_euclid(self.n_cells[0]);
                    let k = Self::key(&c1);
                    self.scan(positions, x, r2, exclude, k, k, out);
                }
            } else {
                let mut lo = cc;
                lo[0] = c[0] - 1;
                let mut hi = cc;
                hi[0] = c[0] + 1;
                self.scan(positions, x, r2, exclude, Self::key(&lo), Self::key(&hi), out);
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn scan(
        &self,
        positions: &[Vector<D>],
        x: &Vector<D>,
        r2: f64,
        exclude: u32,
        klo: u64,
        khi: u64,
        out: &mut Vec<u32>,
    ) {
        let a = self.entries.partition_point(|e| e.0 < klo);
        let b = a + self.entries[a..].partition_point(|e| e.0 <= khi);
        for &(_, j) in &self.entries[a..b] {
            if j == exclude {
                continue;
            }
            let d = self.domain.displacement(x, &positions[j as usize]);
            if d.norm_squared() < r2 {
                out.push(j);
            }
        }
    }
}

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
            self.fluid_fluid.build(n_fluid, |i, out| fg.query(positions, &positions[i], r, i as u32, out));
            if n_wall > 0 {
                self.fluid_wall.build(n_fluid, |i, out| wg.query(positions, &positions[i], r, u32::MAX, out));
            }
        }
        if n_wall > 0 {
            self.select_active_walls(n_fluid, n_wall);
            let (positions, fg, active) = (&self.reference, &self.fluid_grid, &self.active_walls);
            // the relation is symmetric, so these rows are the full wall's
            // rows of the active walls, in the same order
            self.wall_fluid.build(active.len(), |k, out| {
                fg.query(positions, &positions[n_fluid + active[k] as usize], r, u32::MAX, out)
            });
        }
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

    pub fn fluid_grid(&self) -> &CellGrid<D> {
        &self.fluid_grid
    }
}

/// Neighbour search as a pass (first in every evaluation).
pub struct NeighbourPass;

impl<const D: usize> crate::step::pipeline::Pass<D> for NeighbourPass {
    fn name(&self) -> &'static str {
        "neighbours"
    }
    fn effects(&self) -> Vec<&'static str> {
        vec!["neighbour_search"]
    }
    fn access(&self) -> Access {
        Access { reads: Fields::FLUID_STATE, writes: Fields::NEIGHBOURS, ..Access::default() }
    }
    fn run(&mut self, ctx: &mut crate::step::pipeline::Context<D>) -> Result<(), crate::error::SimError> {
        let nf = ctx.particles.n_fluid();
        ctx.neighbours.update(ctx.particles.positions(), nf);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn brute<const D: usize>(
        pos: &[Vector<D>],
        dom: &Domain<D>,
        i: usize,
        range: std::ops::Range<usize>,
        r: f64,
    ) -> Vec<u32> {
        let mut v: Vec<u32> =
            range.filter(|&j| j != i && dom.displacement(&pos[i], &pos[j]).norm() < r).map(|j| j as u32).collect();
        v.sort();
        v
    }

    fn check<const D: usize>(pos: Vec<Vector<D>>, n_fluid: usize, dom: Domain<D>, r: f64) {
        let mut nl = NeighbourLists::new(r, dom, &pos, n_fluid);
        nl.update(&pos, n_fluid);
        for i in 0..n_fluid {
            let mut got = nl.fluid_fluid.row(i).to_vec();
            got.sort();
            assert_eq!(got, brute(&pos, &dom, i, 0..n_fluid, r), "fluid-fluid row {i}");
            let mut got = nl.fluid_wall.row(i).to_vec();
            got.sort();
            assert_eq!(got, brute(&pos, &dom, i, n_fluid..pos.len(), r), "fluid-wall row {i}");
        }
        // the active walls' rows are the full wall's; every other wall
        // particle has no fluid within reach
        let mut k = 0;
        for w in 0..pos.len() - n_fluid {
            let want = brute(&pos, &dom, n_fluid + w, 0..n_fluid, r);
            if nl.active_walls.get(k) == Some(&(w as u32)) {
                let mut got = nl.wall_fluid.row(k).to_vec();
                got.sort();
                assert_eq!(got, want, "wall-fluid row {w}");
                k += 1;
            } else {
                assert!(want.is_empty(), "wall {w} has fluid within reach but is not active");
            }
        }
        assert_eq!(k, nl.active_walls.len());
    }

    fn cloud<const D: usize>(coords: &[f64], snap: bool, cell: f64) -> Vec<Vector<D>> {
        coords
            .chunks(D)
            .filter(|c| c.len() == D)
            .map(|c| {
                // snapping puts many particles exactly on cell edges
                Vector::<D>::from_iterator(c.iter().map(|&v| if snap { (v / cell).round() * cell } else { v }))
            })
            .collect()
    }

    /// With a skin, every pair closer than the radius stays listed while no
    /// particle has moved more than skin/2, and the lists rebuild after.
    #[test]
    fn verlet_lists_keep_every_close_pair() {
        let mut s = 17u64;
        let mut rnd = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s % 1_000_000) as f64 / 1_000_000.0 - 0.5
        };
        let mut pos: Vec<Vector<2>> = (0..400).map(|_| Vector::<2>::new(rnd(), rnd())).collect();
        let (r, skin) = (0.1, 0.02);
        let dom = Domain::open(Vector::<2>::repeat(-1.0));
        let mut nl = NeighbourLists::with_skin(r, skin, dom, &pos, 300);
        assert!(nl.update(&pos, 300));
        for step in 0..40 {
            for x in pos.iter_mut().take(300) {
                *x += Vector::<2>::new(rnd(), rnd()) * 0.004;
            }
            let rebuilt = nl.update(&pos, 300);
            let _ = (step, rebuilt);
            for i in 0..300 {
                let want = brute(&pos, &dom, i, 0..300, r);
                let got = nl.fluid_fluid.row(i);
                assert!(want.iter().all(|j| got.contains(j)), "missing pair at step {step}");
                let want = brute(&pos, &dom, i, 300..400, r);
                assert!(want.iter().all(|j| nl.fluid_wall.row(i).contains(j)));
            }
        }
        assert!(nl.builds > 1 && nl.builds < 40, "builds {}", nl.builds);
    }

    /// The active wall set follows the fluid: a wall particle enters it
    /// when a fluid particle comes within radius + skin, and is released
    /// when none is left there; the first build releases every wall
    /// particle outside it, and with `all_walls_active` every wall is in it.
    #[test]
    fn active_walls_follow_the_fluid() {
        let (r, skin) = (1.0, 0.2);
        // wall particles at x = 0, 1, ..., 9 on y = 0; one fluid particle above x = 0
        let mut pos = vec![Vector::<2>::new(0.0, 0.5)];
        pos.extend((0..10).map(|k| Vector::<2>::new(k as f64, 0.0)));
        let dom = Domain::open(Vector::<2>::repeat(-5.0));
        let mut nl = NeighbourLists::with_skin(r, skin, dom, &pos, 1);
        nl.update(&pos, 1);
        assert_eq!(nl.active_walls, vec![0, 1]);
        assert_eq!(nl.released_walls, (2..10).collect::<Vec<u32>>());
        assert_eq!(nl.wall_fluid.rows(), 2);
        nl.released_walls.clear(); // as the wall-state pass does
        pos[0] = Vector::<2>::new(5.0, 0.5);
        assert!(nl.update(&pos, 1));
        assert_eq!(nl.active_walls, vec![4, 5, 6]);
        assert_eq!(nl.released_walls, vec![0, 1]);
        // releases accumulate until the wall-state pass takes them
        pos[0] = Vector::<2>::new(8.0, 0.5);
        assert!(nl.update(&pos, 1));
        assert_eq!(nl.active_walls, vec![7, 8, 9]);
        assert_eq!(nl.released_walls, vec![0, 1, 4, 5, 6]);
        nl.all_walls_active = true;
        nl.rebuild_from(&pos, 1);
        assert_eq!(nl.active_walls, (0..10).collect::<Vec<u32>>());
        assert!(nl.released_walls.is_empty());
        assert!(nl.wall_fluid.row(5).is_empty() && nl.wall_fluid.row(8) == [0]);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn matches_brute_force_2d(coords in prop::collection::vec(-1.0f64..1.0, 2..400),
                                   nf in 1usize..150, snap in any::<bool>()) {
            let r = 0.23;
            let pos = cloud::<2>(&coords, snap, r / 2.0);
            let nf = nf.min(pos.len());
            check(pos, nf, Domain::open(Vector::<2>::repeat(-1.0)), r);
        }

        #[test]
        fn matches_brute_force_3d(coords in prop::collection::vec(-1.0f64..1.0, 3..600),
                                   nf in 1usize..150, snap in any::<bool>()) {
            let r = 0.37;
            let pos = cloud::<3>(&coords, snap, r / 2.0);
            let nf = nf.min(pos.len());
            check(pos, nf, Domain::open(Vector::<3>::repeat(-1.0)), r);
        }

        #[test]
        fn matches_brute_force_periodic_2d(coords in prop::collection::vec(0.0f64..1.0, 2..400),
                                            nf in 1usize..150) {
            let r = 0.3;
            let pos = cloud::<2>(&coords, false, 1.0);
            let nf = nf.min(pos.len());
            let dom = Domain { lo: Vector::<2>::zeros(), length: Vector::<2>::repeat(1.0), periodic: [true, true] };
            check(pos, nf, dom, r);
        }

        #[test]
        fn matches_brute_force_periodic_x_3d(coords in prop::collection::vec(0.0f64..1.0, 3..600),
                                              nf in 1usize..150) {
            let r = 0.3;
            let pos = cloud::<3>(&coords, false, 1.0);
            let nf = nf.min(pos.len());
            let dom = Domain { lo: Vector::<3>::zeros(), length: Vector::<3>::new(1.0, 1.0, f64::INFINITY), periodic: [true, true, false] };
            check(pos, nf, dom, r);
        }
    }
}
