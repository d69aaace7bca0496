//! Compressed neighbour rows (CSR), filled in parallel chunk by chunk.

use rayon::prelude::*;

/// Rows of a chunked CSR: row q is `chunks[q / CSR_CHUNK][bounds[q].0..bounds[q].1]`.
const CSR_CHUNK: usize = 256;

/// Compressed rows, stored as one index buffer per chunk of `CSR_CHUNK`
/// rows. Performance and memory: each chunk is filled in parallel straight
/// into its own buffer, which is kept from one build to the next, so a
/// rebuild allocates nothing in steady state, and there is no serial
/// concatenation (which would copy every index once more, serially, and
/// hold both copies at the peak).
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
