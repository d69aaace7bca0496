//! Error types. Each variant maps onto one Python exception class
//! (`SceneError`, `DivergenceError`, `StabilityError`), carrying the fields a
//! physicist needs to find the cause.

use std::fmt;

#[derive(Clone, Debug, PartialEq)]
pub enum SimError {
    /// Bad input, found before any step runs. `field` names the scene or
    /// physics field at fault.
    Scene { field: String, message: String },
    /// A rate evaluation or update produced a non-finite value.
    Divergence { quantity: String, particle: u64, step: u64, pass: String, time: f64 },
    /// A stability guard fired (wall penetration, compression, pair
    /// distance, time-step collapse).
    Stability { hazard: String, step: u64, message: String },
}

impl SimError {
    pub fn scene(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Scene { field: field.into(), message: message.into() }
    }
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Scene { field, message } => write!(f, "{field}: {message}"),
            Self::Divergence { quantity, particle, step, pass, time } => write!(
                f,
                "non-finite {quantity} of particle id {particle} in pass '{pass}' during step {step} \
                 (t = {time:.6e} s); the arrays hold the last good state (step {}). \
                 Try a smaller cfl or check the scene's sound speed.",
                step.saturating_sub(1)
            ),
            Self::Stability { hazard, step, message } => {
                write!(f, "{hazard} at step {step}: {message}; the arrays hold the last good state")
            }
        }
    }
}

impl std::error::Error for SimError {}
