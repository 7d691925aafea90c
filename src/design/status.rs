//! One status vocabulary, from the SQP iteration to the report: how a run (or a whole design
//! study) ended, and why.

use serde::{Deserialize, Serialize};

/// One stated tolerance on every limit, relative to the limit: a design meets `q ≤ limit` when
/// q ≤ limit·(1 + 1e-4). The peaks themselves are accurate to about 5e-5 (relative; the default
/// time grid against one 16 times finer, docs/model.md §4), so the optimiser's fixed grid and
/// the dense re-check's adaptive grid may differ by that much on the same design; a verdict
/// finer than the numbers it judges would be noise. Used by the SQP's verdict, the dense
/// re-check, the CLI and the report alike.
pub const LIMIT_TOLERANCE: f64 = 1e-4;

/// How a value stands against its limit, with `LIMIT_TOLERANCE`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LimitVerdict {
    /// Below the limit by more than the tolerance.
    Met,
    /// Within the tolerance of the limit, on either side: the limit binds.
    Active,
    /// Above the limit by more than the tolerance.
    Violated,
}

impl LimitVerdict {
    /// The verdict on `value ≤ limit` (a NaN value is violated).
    pub fn of(value: f64, limit: f64) -> Self {
        let tol = LIMIT_TOLERANCE * limit.abs();
        if value.is_nan() || value > limit + tol {
            LimitVerdict::Violated
        } else if value >= limit - tol {
            LimitVerdict::Active
        } else {
            LimitVerdict::Met
        }
    }

    /// Whether the limit holds (met or active).
    pub fn holds(self) -> bool {
        self != LimitVerdict::Violated
    }
}

/// How an optimisation run ended.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum Status {
    /// The KKT conditions hold at a feasible point, to the solver's tolerances.
    Converged,
    /// The solver could make no further progress before meeting the KKT conditions (the trust
    /// region collapsed, or every QP failed); the point is the last accepted iterate.
    Stalled {
        /// What stopped it.
        reason: String,
    },
    /// The iteration limit was reached before the KKT conditions were met.
    IterationLimit {
        /// The limit.
        iterations: u64,
    },
    /// No feasible point was found: the elastic QP's step vanished with the constraints still
    /// violated, a (locally) least-violating point.
    Infeasible {
        /// What the solver saw.
        reason: String,
    },
}

impl Status {
    /// The status's key in `summary.json` and the CLI.
    pub fn key(&self) -> &'static str {
        match self {
            Status::Converged => "converged",
            Status::Stalled { .. } => "stalled",
            Status::IterationLimit { .. } => "iteration-limit",
            Status::Infeasible { .. } => "infeasible",
        }
    }

    /// Why the run ended, in words (`None` for a converged run).
    pub fn reason(&self) -> Option<String> {
        match self {
            Status::Converged => None,
            Status::Stalled { reason } | Status::Infeasible { reason } => Some(reason.clone()),
            Status::IterationLimit { iterations } => Some(format!(
                "{iterations} iterations without meeting the KKT conditions"
            )),
        }
    }

    /// Whether the run ended on a KKT point.
    pub fn is_converged(&self) -> bool {
        matches!(self, Status::Converged)
    }

    /// The status in a few words, with its reason: what the CLI and the report print.
    pub fn describe(&self) -> String {
        match self.reason() {
            None => "converged (KKT conditions met)".to_string(),
            Some(r) => format!("{}: {r}", self.key()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_value_within_the_tolerance_of_its_limit_is_active_on_either_side() {
        assert_eq!(
            LimitVerdict::of(0.05 * (1.0 + 2e-6), 0.05),
            LimitVerdict::Active
        );
        assert_eq!(
            LimitVerdict::of(0.05 * (1.0 - 2e-6), 0.05),
            LimitVerdict::Active
        );
        assert_eq!(
            LimitVerdict::of(0.05 * (1.0 + 2e-4), 0.05),
            LimitVerdict::Violated
        );
        assert_eq!(LimitVerdict::of(0.04, 0.05), LimitVerdict::Met);
        assert_eq!(LimitVerdict::of(f64::NAN, 0.05), LimitVerdict::Violated);
        assert!(LimitVerdict::Active.holds() && !LimitVerdict::Violated.holds());
    }
}
