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
    Divergence { quantity: String, particle: u64, step: u64, pass: String, time: f64, retry: Retried },
    /// A stability guard fired (wall penetration, compression, pair
    /// distance, time-step collapse).
    Stability { hazard: String, step: u64, message: String, retry: Retried },
}

/// How often a failed step was retried at a smaller dt before its error
/// was raised (docs/theory.md §12); all zero when it ran at its adaptive dt
/// and was not retried.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Retried {
    pub retries: u32,
    /// The dt of the last attempt, s.
    pub dt: f64,
    /// The dt the step would have taken without retries (the adaptive dt,
    /// or the shortened last step of a run), s.
    pub dt_base: f64,
}

impl SimError {
    pub fn scene(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Scene { field: field.into(), message: message.into() }
    }

    /// The same error, noting the retries that preceded it.
    pub fn with_retries(mut self, note: Retried) -> Self {
        match &mut self {
            Self::Divergence { retry, .. } | Self::Stability { retry, .. } => *retry = note,
            Self::Scene { .. } => {}
        }
        self
    }

    /// Whether a smaller dt may avoid the error: every guard and every
    /// non-finite value; never bad input.
    pub fn is_retryable(&self) -> bool {
        !matches!(self, Self::Scene { .. })
    }
}

impl Retried {
    /// Whether the step ran below its adaptive dt: retried, or held down by
    /// the recovery cap of earlier retried steps.
    pub fn applies(&self) -> bool {
        self.retries > 0 || self.dt < self.dt_base
    }
}

impl fmt::Display for Retried {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if !self.applies() {
            return Ok(());
        }
        let plural = if self.retries == 1 { "retry" } else { "retries" };
        write!(
            f,
            "; the step failed after {} {plural} with dt down to {:.3e} s ({:.4} of the step's full dt {:.3e} s{})",
            self.retries,
            self.dt,
            self.dt / self.dt_base,
            self.dt_base,
            // the cap after earlier retried steps had used up the halvings
            if self.dt < self.dt_base && self.retries == 0 { ", held down after earlier retried steps" } else { "" }
        )
    }
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Scene { field, message } => write!(f, "{field}: {message}"),
            Self::Divergence { quantity, particle, step, pass, time, retry } => write!(
                f,
                "non-finite {quantity} of particle id {particle} in pass '{pass}' during step {step} \
                 (t = {time:.6e} s){retry}; the arrays hold the last good state (step {}). \
                 Try a smaller cfl or check the scene's sound speed.",
                step.saturating_sub(1)
            ),
            Self::Stability { hazard, step, message, retry } => {
                write!(f, "{hazard} at step {step}: {message}{retry}; the arrays hold the last good state")
            }
        }
    }
}

impl std::error::Error for SimError {}
