//! Particle storage: one structure of arrays, sized once per simulation.
//!
//! Fluid particles occupy indices `0..n_fluid`, wall (dummy) particles
//! `n_fluid..n`. The buffers are never reallocated after construction: the
//! Python layer lends them to numpy as zero-copy views, and a reallocation
//! would leave those views dangling. Everything that changes the state
//! (integration, roll-back, setters) writes in place.

use nalgebra::SVector;

pub type Vector<const D: usize> = SVector<f64, D>;

/// `kinds` values.
pub const FLUID: u8 = 0;
pub const WALL: u8 = 1;

#[derive(Clone, Debug)]
pub struct Particles<const D: usize> {
    pub n_fluid: usize,
    pub positions: Vec<Vector<D>>,
    pub velocities: Vec<Vector<D>>,
    pub densities: Vec<f64>,
    pub pressures: Vec<f64>,
    pub masses: Vec<f64>,
    pub kinds: Vec<u8>,
    /// Stable particle identifiers (the index in the scene as given).
    pub ids: Vec<u64>,
    /// Specific internal energy; empty unless the energy equation is on.
    pub energies: Vec<f64>,
}

impl<const D: usize> Particles<D> {
    pub fn len(&self) -> usize {
        self.positions.len()
    }
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }
    pub fn n_wall(&self) -> usize {
        self.len() - self.n_fluid
    }
    pub fn fluid_range(&self) -> std::ops::Range<usize> {
        0..self.n_fluid
    }
}
