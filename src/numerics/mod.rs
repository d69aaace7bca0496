//! The SPH discretisation the physics is written in: kernels, the
//! neighbour search, and the corrections of the kernel sums
//! (docs/theory.md §4, 6).
//!
//! - [`kernel`] cubic spline and Wendland C2 kernels
//! - [`neighbours`] cell-linked-list search, periodic domains
//! - [`corrections`] Shepard density and kernel-gradient correction

pub mod corrections;
pub mod kernel;
pub mod neighbours;
