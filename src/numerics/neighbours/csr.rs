//! Compressed neighbour rows (CSR), filled in parallel chunk by chunk.

use rayon::prelude::*;

/// Rows per chunk: row q lives in `chunks[q / CSR_CHUNK]`.
const CSR_CHUNK: usize = 256;

/// Compressed rows, stored as one index buffer per chunk of `CSR_CHUNK`
/// rows. Performance and memory: the chunks are filled in parallel, each
/// into its own buffer, which is kept from one build to the next while it
/// fits, so a rebuild seldom allocates, and there is no serial
/// concatenation (which would copy every index once more, serially, and
/// hold both copies at the peak).
///
/// Memory: a row is stored as its end only (4 bytes; it starts where the
/// previous row of its chunk ends, or at 0), and a chunk's buffer has at
/// most 1/16 unused capacity, because the lists are the largest item of a
/// simulation and the doubling growth of a `Vec` would leave up to half of
/// a buffer unused.
#[derive(Clone, Debug, Default)]
pub struct Csr {
    chunks: Vec<Vec<u32>>,
    /// End of row q in its chunk's buffer.
    ends: Vec<u32>,
}

impl Csr {
    /// Row q; a list that was never built (e.g. fluid-wall pairs in a
    /// scene without walls, which allocates nothing) has empty rows.
    #[inline]
    pub fn row(&self, q: usize) -> &[u32] {
        if self.ends.is_empty() {
            return &[];
        }
        let a = if q % CSR_CHUNK == 0 { 0 } else { self.ends[q - 1] };
        let b = self.ends[q];
        &self.chunks[q / CSR_CHUNK][a as usize..b as usize]
    }
    pub fn rows(&self) -> usize {
        self.ends.len()
    }
    /// Entries over all rows.
    pub fn total(&self) -> usize {
        self.chunks.iter().map(|c| c.len()).sum()
    }
    /// Heap bytes held (index buffers at their capacity, row ends, chunk
    /// table), for the memory accounting.
    pub fn heap_bytes(&self) -> usize {
        self.chunks.iter().map(|c| c.capacity() * 4).sum::<usize>()
            + self.ends.capacity() * 4
            + self.chunks.capacity() * std::mem::size_of::<Vec<u32>>()
    }

    /// Fill the rows in parallel, chunk by chunk. `f(q, out)` appends row
    /// q's entries to `out`. Rows do not depend on how the work is split.
    pub fn build(&mut self, n_rows: usize, f: impl Fn(usize, &mut Vec<u32>) + Sync) {
        let n_chunks = n_rows.div_ceil(CSR_CHUNK);
        self.chunks.resize_with(n_chunks, Vec::new);
        self.ends.clear();
        self.ends.resize(n_rows, 0);
        // one task per chunk of rows (the chunk is the grain already); each
        // worker fills a scratch buffer of its own, which is then copied into
        // a chunk buffer of (nearly) the exact size: a buffer grown in place
        // by doubling and shrunk afterwards would give its tail back to the
        // allocator, but those pages would stay resident
        self.chunks.par_iter_mut().zip(self.ends.par_chunks_mut(CSR_CHUNK)).enumerate().for_each_init(
            Vec::new,
            |scratch, (c, (idx, e))| {
                scratch.clear();
                let start = c * CSR_CHUNK;
                for (k, eq) in e.iter_mut().enumerate() {
                    f(start + k, scratch);
                    *eq = scratch.len() as u32;
                }
                // keep the buffer of the last build if it fits without much
                // waste, else allocate one with a little slack for the next
                let len = scratch.len();
                if idx.capacity() < len || idx.capacity() > len + len / 16 {
                    *idx = Vec::with_capacity(len + len / 64);
                }
                idx.clear();
                idx.extend_from_slice(scratch);
            },
        );
    }
}
