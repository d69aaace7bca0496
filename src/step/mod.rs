//! The time step: which passes run in which order, how the state is
//! advanced, and what guards it (docs/theory.md §9, 12).
//!
//! - [`pipeline`] the pass trait, the shared context, timings
//! - [`integrator`] the state updates of the integrators and the step start
//! - [`scheme`] the effects a scene's options switch on, the pass list and
//!   integrator they make, and the check of the pass order
//! - [`time_step`] the adaptive dt and its four constraints
//! - [`simulation`] a running simulation: construction and energies
//! - [`stepping`] the stepping loop with retries and roll-back
//! - [`checkpoint`] restoring a saved state in place
//! - [`guards`] run-time stability guards (penetration, compression, clumping)
//! - [`diagnostics`] counters and finite-value checks

pub mod checkpoint;
pub mod diagnostics;
pub mod guards;
pub mod integrator;
pub mod pipeline;
pub mod scheme;
pub mod simulation;
pub mod stepping;
pub mod time_step;
