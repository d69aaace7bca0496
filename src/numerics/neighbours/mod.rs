//! Cell-linked-list neighbour search (cell size = kernel support 2h).
//!
//! Particles are binned by integer cell coordinates packed into one sortable
//! key; each query scans the 3^D surrounding cells with one binary search per
//! row of three cells. The result is stored as compressed rows (CSR), one row
//! per query particle, in a fixed order (cell key, then particle index), so
//! every gather loop that walks it sums in the same order on any number of
//! threads. Fluid-fluid, fluid-wall and wall-fluid relations are separate
//! lists: the walls never move, so their grid is built once.
//!
//! - [`Domain`] the box and its periodic axes (minimum-image displacement)
//! - [`CellGrid`] the binned particles and the query around a point
//! - [`Csr`] the compressed rows the lists are stored in
//! - [`NeighbourLists`] the Verlet lists with their skin and the active
//!   wall set

mod cell_grid;
mod csr;
mod domain;
mod verlet;

pub use cell_grid::CellGrid;
pub use csr::Csr;
pub use domain::Domain;
pub use verlet::NeighbourLists;

use crate::step::pipeline::{Access, Fields};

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
mod tests;
