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
//! Modules, one per concept:
//! - [`kernel`] cubic spline and Wendland C2 kernels
//! - [`neighbours`] cell-linked-list search, periodic domains
//! - [`eos`] Tait equation of state
//! - [`riemann`] acoustic Riemann solver and the classical flux
//! - [`equations`] the fused continuity/momentum/energy pair loop, gravity
//! - [`viscosity`] Morris and Monaghan viscous terms
//! - [`corrections`] Shepard density and kernel-gradient correction
//! - [`surface_tension`] CSF (default) and IIF surface tension
//! - [`walls`] Adami dummy-particle walls
//! - [`xsph`] XSPH position correction
//! - [`shifting`] particle shifting (optional, not in the paper)
//! - [`integrator`] midpoint predictor-corrector and adaptive dt
//! - [`pipeline`] passes, the shared context, timings
//! - [`scene`] scene description and validation
//! - [`options`] the physics options: names, kinds, defaults, docs
//! - [`simulation`] the stepping loop, guards and roll-back
//! - [`diagnostics`] counters and finite-value checks
//! - [`guards`] run-time stability guards (penetration, compression, clumping)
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

pub mod corrections;
pub mod diagnostics;
pub mod eos;
pub mod equations;
pub mod error;
pub mod far_field;
pub mod guards;
pub mod integrator;
pub mod kernel;
pub mod neighbours;
pub mod options;
pub mod particles;
pub mod pipeline;
pub mod riemann;
pub mod scene;
pub mod shifting;
pub mod simulation;
pub mod surface_tension;
pub mod viscosity;
pub mod walls;
pub mod xsph;

#[cfg(feature = "python")]
mod python;
