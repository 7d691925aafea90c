//! Why a design run failed.

/// A design run's failure.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DesignError {
    /// A design could not be evaluated (no steady state, an invalid system, ...).
    #[error(transparent)]
    Physics(#[from] crate::Error),
    /// The optimiser itself failed.
    #[error("the optimiser failed: {0}")]
    Optimiser(String),
}

impl DesignError {
    /// From an argmin error: the evaluation's own error where there was one.
    pub fn optimiser(e: argmin::core::Error) -> Self {
        match e.downcast::<crate::Error>() {
            Ok(physics) => DesignError::Physics(physics),
            Err(other) => DesignError::Optimiser(other.to_string()),
        }
    }
}
