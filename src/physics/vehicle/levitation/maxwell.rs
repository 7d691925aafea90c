//! A spring k_∞ in parallel with a Maxwell arm, a spring k_m in series with a damper c_m (the
//! standard linear solid): the stage with one internal state that shows the frame's state
//! layout carries a stage's own states (docs/model.md §13).
//!
//! With x = y + ū the stage's compression and z the arm's damper displacement, the arm's
//! spring carries k_m (x − z) = c_m ż, so
//!
//! F = −k_∞ x − k_m (x − z),   ż = (k_m/c_m)(x − z),
//!
//! and the complex stiffness is K(s) = k_∞ + k_m c_m s/(c_m s + k_m): k_∞ at rest, k_∞ + k_m
//! at high frequency, the arm's loss largest at ω = k_m/c_m.

use serde::{Deserialize, Serialize};

use super::{LinearStage, MAX_STAGE_STATES};
use crate::error::{Result, require_positive};

/// A spring in parallel with a spring and damper in series.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Maxwell {
    /// k_∞, the parallel spring that carries the static load, N/m.
    pub parallel_stiffness_n_per_m: f64,
    /// k_m, the arm's spring, N/m.
    pub series_stiffness_n_per_m: f64,
    /// c_m, the arm's damper, N·s/m.
    pub series_damping_ns_per_m: f64,
}

impl Maxwell {
    /// Checks every parameter > 0, naming the problem file's keys under `[vehicle.levitation]`.
    pub fn validate(&self) -> Result<()> {
        require_positive(
            "vehicle.levitation.parallel_stiffness_N_per_m",
            self.parallel_stiffness_n_per_m,
        )?;
        require_positive(
            "vehicle.levitation.series_stiffness_N_per_m",
            self.series_stiffness_n_per_m,
        )?;
        require_positive(
            "vehicle.levitation.series_damping_Ns_per_m",
            self.series_damping_ns_per_m,
        )
    }

    /// F = −(k_∞ + k_m) x + k_m z, ż = (k_m/c_m)(x − z), x = y + ū.
    pub fn linear(&self) -> LinearStage {
        let (kp, km, cm) = (
            self.parallel_stiffness_n_per_m,
            self.series_stiffness_n_per_m,
            self.series_damping_ns_per_m,
        );
        let r = km / cm;
        let mut l = LinearStage::spring_damper(kp + km, 0.0);
        l.states = 1;
        l.h = [km, 0.0];
        l.a = [[-r, 0.0], [0.0; MAX_STAGE_STATES]];
        l.b[0] = [r, 0.0, r, 0.0, 0.0];
        l
    }

    /// Its keys, as `[vehicle]`'s `levitation.<key>`.
    pub fn keys(&self) -> Vec<(&'static str, f64)> {
        vec![
            (
                "levitation.parallel_stiffness_N_per_m",
                self.parallel_stiffness_n_per_m,
            ),
            (
                "levitation.series_stiffness_N_per_m",
                self.series_stiffness_n_per_m,
            ),
            (
                "levitation.series_damping_Ns_per_m",
                self.series_damping_ns_per_m,
            ),
        ]
    }
}
