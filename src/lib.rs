//! dropsph: Riemann-solver SPH with surface tension (continuum surface force
//! by default, the paper's inter-particle interaction force as an option),
//! for drops hitting walls and other free-surface flows.
//!
//! Reproduces Su, Ma, Liu & Chang, Acta Phys. Sin. 62, 064702 (2013). The
//! physics follows docs/theory.md (the paper's equations, reconstructed); each
//! module names the section and equations it implements. One source serves
//! 2D and 3D through `const D: usize`. Nothing here depends on Python; the
//! bindings live in `python/` behind the `python` feature.
//!
//! Modules, grouped by the part of the method they belong to:
//! - [`physics`] the terms of the equations, each with its pass: equation
//!   of state, fluxes, the fluid pair loop, gravity, viscosity, surface
//!   tension, walls, XSPH, shifting, damping, far field
//! - [`numerics`] kernels, neighbour search, kernel-sum corrections
//! - [`step`] the pass pipeline, integrators, time step, the stepping loop
//!   with its guards and roll-back, checkpoints, diagnostics
//! - [`observe`] probes and time series sampled on the core's clocks
//! - [`scene`] scene description and validation
//! - [`options`] the physics options: names, kinds, defaults, docs
//! - [`particles`] the particle arrays
//! - [`error`] error types

// Index loops over the D axes read more clearly than iterator chains here.
#![allow(clippy::needless_range_loop)]

/// Smallest number of particles a rayon task takes: below it the split
/// overhead (a few microseconds) costs more than the work, which matters for
/// drop-sized scenes of a few thousand particles. Gather loops give the
/// same result for any split, so this only changes speed.
pub const MIN_PAR_LEN: usize = 128;

/// The same for loops that do O(1) work per particle (integration, the
/// time step, gravity, packing, reductions). Performance: on a 2-core
/// machine waking the other thread costs some 20-30 us, more than such a
/// loop over a drop-sized scene (~1000 particles) takes on one thread; the
/// per-pass profile of the paper's case showed gravity alone at 29 us per
/// call. Larger scenes still split into many tasks. Results do not depend
/// on the split.
pub const MIN_PAR_LEN_CHEAP: usize = 4096;

pub mod error;
pub mod numerics;
pub mod observe;
pub mod options;
pub mod particles;
pub mod physics;
pub mod scene;
pub mod step;

#[cfg(feature = "python")]
mod python;
