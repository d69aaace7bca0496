//! The physics of a step: every term of the equations (docs/theory.md
//! §3-8, 10), each beside the pass that adds it to the rates.
//!
//! - [`eos`] Tait equation of state
//! - [`riemann`] acoustic Riemann solver and the classical flux
//! - [`fluid_rates`] the fused continuity/momentum/energy pair loop
//! - [`gravity`] the body force
//! - [`viscosity`] Morris and Monaghan viscous terms
//! - [`surface_tension`] CSF (default) and IIF surface tension
//! - [`walls`] Adami dummy-particle walls
//! - [`xsph`] XSPH position correction
//! - [`shifting`] particle shifting (optional, not in the paper)
//! - [`damping`] velocity damping (relaxation runs)
//! - [`far_field`] freezing of far-away splash particles

pub mod damping;
pub mod eos;
pub mod far_field;
pub mod fluid_rates;
pub mod gravity;
pub mod riemann;
pub mod shifting;
pub mod surface_tension;
pub mod velocity_gradient;
pub mod viscosity;
pub mod walls;
pub mod xsph;
