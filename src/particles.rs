//! Particle storage: one structure of arrays, sized once per simulation.
//!
//! Fluid particles occupy indices `0..n_fluid`, wall (dummy) particles
//! `n_fluid..n`. The Python layer lends the buffers to numpy as zero-copy
//! views, so a buffer must never move or change its length while the
//! simulation lives: the arrays are fixed-size boxed slices behind private
//! fields, and code outside this module reaches them only through slices
//! (`positions()`, `positions_mut()`, `arrays_mut()`), which can change
//! values in place but never reallocate or replace a buffer.

use nalgebra::SVector;

pub type Vector<const D: usize> = SVector<f64, D>;

/// `kinds` values.
pub const FLUID: u8 = 0;
pub const WALL: u8 = 1;

/// The particle arrays. Outside this module a buffer can be changed in
/// place but neither grown nor replaced:
///
/// ```compile_fail
/// fn grow(p: &mut dropsph::particles::Particles<2>) {
///     p.positions_mut().push(dropsph::particles::Vector::<2>::zeros());
/// }
/// ```
///
/// ```compile_fail
/// fn replace(p: &mut dropsph::particles::Particles<2>) {
///     p.densities = vec![1000.0; 3].into_boxed_slice();
/// }
/// ```
#[derive(Clone, Debug)]
pub struct Particles<const D: usize> {
    n_fluid: usize,
    positions: Box<[Vector<D>]>,
    velocities: Box<[Vector<D>]>,
    densities: Box<[f64]>,
    pressures: Box<[f64]>,
    masses: Box<[f64]>,
    kinds: Box<[u8]>,
    /// Stable particle identifiers (the index in the scene as given).
    ids: Box<[u64]>,
    /// Specific internal energy; empty unless the energy equation is on.
    energies: Box<[f64]>,
}

/// The arrays borrowed together, the dynamic state writable, for loops
/// that update one array while reading others.
pub struct ArraysMut<'a, const D: usize> {
    pub positions: &'a mut [Vector<D>],
    pub velocities: &'a mut [Vector<D>],
    pub densities: &'a mut [f64],
    pub pressures: &'a mut [f64],
    pub energies: &'a mut [f64],
    pub masses: &'a [f64],
}

/// The per-particle arrays that `Particles::new` takes over.
pub struct Arrays<const D: usize> {
    pub positions: Vec<Vector<D>>,
    pub velocities: Vec<Vector<D>>,
    pub densities: Vec<f64>,
    pub pressures: Vec<f64>,
    pub masses: Vec<f64>,
    pub kinds: Vec<u8>,
    pub ids: Vec<u64>,
    /// Empty, or one per particle.
    pub energies: Vec<f64>,
}

macro_rules! accessors {
    ($($name:ident, $name_mut:ident: $t:ty;)*) => {$(
        pub fn $name(&self) -> &[$t] {
            &self.$name
        }
        pub fn $name_mut(&mut self) -> &mut [$t] {
            &mut self.$name
        }
    )*};
}

impl<const D: usize> Particles<D> {
    /// Take over the arrays (one entry per particle, fluid first). Panics if
    /// the lengths differ: the caller builds them together.
    pub fn new(n_fluid: usize, a: Arrays<D>) -> Self {
        let n = a.positions.len();
        let lengths = [a.velocities.len(), a.densities.len(), a.pressures.len(), a.masses.len(), a.kinds.len()];
        assert!(
            lengths.iter().all(|&l| l == n) && a.ids.len() == n && n_fluid <= n,
            "particle arrays differ in length"
        );
        assert!(a.energies.is_empty() || a.energies.len() == n, "energies differ in length");
        Self {
            n_fluid,
            positions: a.positions.into_boxed_slice(),
            velocities: a.velocities.into_boxed_slice(),
            densities: a.densities.into_boxed_slice(),
            pressures: a.pressures.into_boxed_slice(),
            masses: a.masses.into_boxed_slice(),
            kinds: a.kinds.into_boxed_slice(),
            ids: a.ids.into_boxed_slice(),
            energies: a.energies.into_boxed_slice(),
        }
    }

    pub fn len(&self) -> usize {
        self.positions.len()
    }
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }
    pub fn n_fluid(&self) -> usize {
        self.n_fluid
    }
    pub fn n_wall(&self) -> usize {
        self.len() - self.n_fluid
    }
    pub fn fluid_range(&self) -> std::ops::Range<usize> {
        0..self.n_fluid
    }

    accessors! {
        positions, positions_mut: Vector<D>;
        velocities, velocities_mut: Vector<D>;
        densities, densities_mut: f64;
        pressures, pressures_mut: f64;
        energies, energies_mut: f64;
    }

    pub fn masses(&self) -> &[f64] {
        &self.masses
    }
    pub fn kinds(&self) -> &[u8] {
        &self.kinds
    }
    pub fn ids(&self) -> &[u64] {
        &self.ids
    }

    pub fn arrays_mut(&mut self) -> ArraysMut<'_, D> {
        ArraysMut {
            positions: &mut self.positions,
            velocities: &mut self.velocities,
            densities: &mut self.densities,
            pressures: &mut self.pressures,
            energies: &mut self.energies,
            masses: &self.masses,
        }
    }
}
