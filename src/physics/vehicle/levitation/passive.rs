//! The report's primary suspension (Fig. 8): a spring and a damper between the frame and the
//! guideway, F = −k (y + ū) − c (ẏ + ū̇). It stands in for the gap control (§4).

use serde::{Deserialize, Serialize};

use super::LinearStage;
use crate::error::{Result, invalid, require_positive};

/// A spring k and a damper c between the frame and the guideway.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Passive {
    /// k_p, N/m.
    pub stiffness_n_per_m: f64,
    /// c_p, N·s/m.
    pub damping_ns_per_m: f64,
}

impl Passive {
    /// Checks k > 0 and c ≥ 0, naming the problem file's keys.
    pub fn validate(&self) -> Result<()> {
        require_positive("primary_stiffness_N_per_m", self.stiffness_n_per_m)?;
        if !(self.damping_ns_per_m.is_finite() && self.damping_ns_per_m >= 0.0) {
            return Err(invalid(
                "primary_damping_Ns_per_m",
                self.damping_ns_per_m,
                "a finite number >= 0",
            ));
        }
        Ok(())
    }

    /// Its law, already linear: k and c on the frame's and the guideway's motion alike.
    pub fn linear(&self) -> LinearStage {
        LinearStage::spring_damper(self.stiffness_n_per_m, self.damping_ns_per_m)
    }

    /// `primary_stiffness_N_per_m` and `primary_damping_Ns_per_m`.
    pub fn keys(&self) -> Vec<(&'static str, f64)> {
        vec![
            ("primary_stiffness_N_per_m", self.stiffness_n_per_m),
            ("primary_damping_Ns_per_m", self.damping_ns_per_m),
        ]
    }
}
