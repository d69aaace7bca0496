//! The cell grid: particles binned by integer cell coordinates packed
//! into one sortable key. A query scans the 3^D surrounding cells, a row
//! of three cells at a time, found in a dense table of the cells (or, for
//! a sparse box, by binary search).

use super::Domain;
use crate::particles::Vector;
use rayon::prelude::*;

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
    /// The binned positions in entry order. Performance: a query reads its
    /// candidates' positions in sequence instead of from the particle
    /// arrays in index order (most candidates are not neighbours, and in
    /// 3D a query has some 700 of them).
    xs: Vec<Vector<D>>,
    /// Dense table of the cells of the binned particles' bounding box (see
    /// [`CellTable`]); `None` when it would hold too many cells for the
    /// entries (a few particles far from the rest), and the query then
    /// searches the entries.
    table: Option<CellTable<D>>,
}

/// Where each cell's entries start, for every cell of a box of cells, in
/// key order (axis 0 fastest, as in the key), so that the entries of a row
/// of adjacent cells are found with two loads. Performance: the two binary
/// searches per row were most of the list build (their branches are
/// unpredictable).
#[derive(Clone, Debug)]
struct CellTable<const D: usize> {
    lo: [i64; D],
    dims: [i64; D],
    /// starts[c] is the first entry of dense cell c; one more than cells.
    starts: Vec<u32>,
}

impl<const D: usize> CellTable<D> {
    /// Dense index of the cell with coordinates `c` (inside the box).
    #[inline]
    fn index(&self, c: &[i64; D]) -> usize {
        let mut k = 0i64;
        for a in (0..D).rev() {
            k = k * self.dims[a] + (c[a] - self.lo[a]);
        }
        k as usize
    }

    /// The entries of the cells (x0..=x1, c[1..]) as an index range.
    #[inline]
    fn range(&self, c: &[i64; D], x0: i64, x1: i64) -> (usize, usize) {
        for a in 1..D {
            if c[a] < self.lo[a] || c[a] >= self.lo[a] + self.dims[a] {
                return (0, 0);
            }
        }
        let x0 = x0.max(self.lo[0]);
        let x1 = x1.min(self.lo[0] + self.dims[0] - 1);
        if x0 > x1 {
            return (0, 0);
        }
        let mut c0 = *c;
        c0[0] = x0;
        let a = self.starts[self.index(&c0)] as usize;
        c0[0] = x1;
        let b = self.starts[self.index(&c0) + 1] as usize;
        (a, b)
    }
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
        Self {
            cell: c,
            inv_cell: 1.0 / c,
            origin: domain.lo,
            n_cells,
            domain,
            entries: Vec::new(),
            xs: Vec::new(),
            table: None,
        }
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
        // into the kept buffer, if `release` did not free it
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
        let mut xs = std::mem::take(&mut self.xs);
        xs.clear();
        xs.par_extend(entries.par_iter().with_min_len(crate::MIN_PAR_LEN_CHEAP).map(|&(_, j)| positions[j as usize]));
        self.entries = entries;
        self.xs = xs;
        self.table = self.cell_table();
    }

    /// Cell coordinates of a key.
    #[inline]
    fn coords_of(key: u64) -> [i64; D] {
        std::array::from_fn(|a| ((key >> (KEY_BITS * a as u32)) as i64 & KEY_MASK) - KEY_OFFSET)
    }

    /// The dense table of the sorted entries, if their box holds at most a
    /// few cells per entry.
    fn cell_table(&self) -> Option<CellTable<D>> {
        let first = self.entries.first()?;
        let (mut lo, mut hi) = (Self::coords_of(first.0), Self::coords_of(first.0));
        let mut last = first.0;
        for &(k, _) in &self.entries {
            if k != last {
                let c = Self::coords_of(k);
                for a in 0..D {
                    lo[a] = lo[a].min(c[a]);
                    hi[a] = hi[a].max(c[a]);
                }
                last = k;
            }
        }
        let dims: [i64; D] = std::array::from_fn(|a| hi[a] - lo[a] + 1);
        let cells = dims.iter().try_fold(1i64, |n, &d| n.checked_mul(d))?;
        if cells > 4 * self.entries.len() as i64 + 4096 {
            return None;
        }
        let mut table = CellTable { lo, dims, starts: vec![0u32; cells as usize + 1] };
        for &(k, _) in &self.entries {
            let c = table.index(&Self::coords_of(k));
            table.starts[c + 1] += 1;
        }
        for c in 0..cells as usize {
            table.starts[c + 1] += table.starts[c];
        }
        Some(table)
    }

    /// Free the binned entries: a grid that is rebuilt before every use
    /// need not hold them in between (16 bytes per particle). Queries
    /// find nothing until the next `rebuild`.
    pub fn release(&mut self) {
        self.entries = Vec::new();
        self.xs = Vec::new();
        self.table = None;
    }

    /// Heap bytes held, for the memory accounting.
    pub fn heap_bytes(&self) -> usize {
        self.entries.capacity() * std::mem::size_of::<(u64, u32)>()
            + self.xs.capacity() * std::mem::size_of::<Vector<D>>()
            + self.table.as_ref().map_or(0, |t| t.starts.capacity() * 4)
    }

    /// Append every binned particle j != `exclude` with |x - x_j| < radius,
    /// in entry order (cell key, then particle index), from the positions
    /// the grid was built with.
    pub fn query(&self, x: &Vector<D>, radius: f64, exclude: u32, out: &mut Vec<u32>) {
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
                    self.scan(x, r2, exclude, &c1, c1[0], c1[0], out);
                }
            } else {
                self.scan(x, r2, exclude, &cc, c[0] - 1, c[0] + 1, out);
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn scan(&self, x: &Vector<D>, r2: f64, exclude: u32, row: &[i64; D], x0: i64, x1: i64, out: &mut Vec<u32>) {
        // the cells (x0..=x1, row[1..]): consecutive keys
        let (a, b) = match &self.table {
            Some(t) => t.range(row, x0, x1),
            None => {
                let (mut lo, mut hi) = (*row, *row);
                lo[0] = x0;
                hi[0] = x1;
                let (klo, khi) = (Self::key(&lo), Self::key(&hi));
                let a = self.entries.partition_point(|e| e.0 < klo);
                (a, a + self.entries[a..].partition_point(|e| e.0 <= khi))
            }
        };
        // Performance: every candidate is written and kept only if it is a
        // neighbour, without a branch on the distance (a third to a half
        // of the candidates of the 3^D cells are, in no predictable order)
        let start = out.len();
        out.resize(start + (b - a), 0);
        let slots = &mut out[start..];
        let mut n = 0;
        for (&(_, j), xj) in self.entries[a..b].iter().zip(&self.xs[a..b]) {
            let d = self.domain.displacement(x, xj);
            slots[n] = j;
            n += ((d.norm_squared() < r2) & (j != exclude)) as usize;
        }
        out.truncate(start + n);
    }
}
