//! Typed errors of the library. The binary turns them into messages and exit codes.

use thiserror::Error;

/// Everything the library can refuse or fail at.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// A physical or numerical parameter is outside its allowed range.
    #[error("parameter `{name}` = {value} is not allowed: {allowed}")]
    InvalidParameter {
        /// The parameter's name.
        name: String,
        /// The value refused.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// The span-to-span map has no attracting fixed point, so no steady state exists.
    #[error(
        "no steady state: the span-to-span map has spectral radius {spectral_radius:.6} (must be < 1); \
         the vehicle is not damped enough for its motion to settle"
    )]
    NoSteadyState {
        /// ρ of the unit map.
        spectral_radius: f64,
    },
    /// The time grid would be too fine to compute: the case asks for more steps per unit than
    /// the tool takes. An input's consequence (a very slow speed, a very fine resolution, many
    /// modes), not a failure of the numerics.
    #[error(
        "the time grid would need {steps} steps per unit crossing (at most {limit} are taken): \
         the fastest rate to resolve is {fastest_rate_rad_s:.3e} rad/s over a crossing of \
         {crossing_s:.3e} s; choose a faster speed, fewer modes or a coarser max_omega_dt"
    )]
    TooManySteps {
        /// Steps the case would need.
        steps: usize,
        /// Steps allowed.
        limit: usize,
        /// The rate that sets the step, rad/s.
        fastest_rate_rad_s: f64,
        /// The crossing time, s.
        crossing_s: f64,
    },
    /// A numerical procedure failed (singular matrix, non-finite result).
    #[error("numerical failure: {0}")]
    Numerical(String),
}

/// The library's result type.
pub type Result<T> = std::result::Result<T, Error>;

/// Builds an `InvalidParameter` error.
pub(crate) fn invalid(name: &str, value: impl std::fmt::Display, allowed: &str) -> Error {
    Error::InvalidParameter {
        name: name.to_string(),
        value: value.to_string(),
        allowed: allowed.to_string(),
    }
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn require_positive(name: &str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(invalid(name, value, "a finite number > 0"))
    }
}

/// Checks that `value` is finite and in `[lo, hi)`.
pub(crate) fn require_in(name: &str, value: f64, lo: f64, hi: f64) -> Result<()> {
    if value.is_finite() && value >= lo && value < hi {
        Ok(())
    } else {
        Err(invalid(
            name,
            value,
            &format!("a finite number in [{lo}, {hi})"),
        ))
    }
}
