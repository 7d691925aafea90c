//! How a case is analysed (`Analysis`), and the checks and scales every regime starts from.

use serde::{Deserialize, Serialize};

use crate::error::{Result, invalid};
use crate::physics::System;
use crate::physics::crossing::{ContactVelocity, Coupling, Resolution};

/// How a case is analysed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Analysis {
    /// Whether the vehicle's dynamic force loads the guideway.
    pub coupling: Coupling,
    /// How the contact velocity is formed.
    pub contact_velocity: ContactVelocity,
    /// Time-step control.
    pub resolution: Resolution,
    /// Deflection stations per span for `deflection_max_m` (at least 2).
    pub stations_per_span: usize,
    /// Keep time histories.
    pub keep_history: bool,
}

impl Default for Analysis {
    fn default() -> Self {
        Analysis {
            coupling: Coupling::Coupled,
            contact_velocity: ContactVelocity::Total,
            resolution: Resolution::default(),
            stations_per_span: 20,
            keep_history: false,
        }
    }
}

impl Analysis {
    /// The same analysis with another coupling.
    pub fn with_coupling(mut self, coupling: Coupling) -> Self {
        self.coupling = coupling;
        self
    }
    /// The same analysis, keeping time histories.
    pub fn with_history(mut self) -> Self {
        self.keep_history = true;
        self
    }
    /// The same analysis with another time-step control.
    pub fn with_resolution(mut self, resolution: Resolution) -> Self {
        self.resolution = resolution;
        self
    }
    /// The same analysis with another contact-velocity form.
    pub fn with_contact_velocity(mut self, cv: ContactVelocity) -> Self {
        self.contact_velocity = cv;
        self
    }
}

/// The checks every regime starts with: a valid system at a finite speed above zero.
pub(super) fn check_speed(system: &System, speed_m_s: f64) -> Result<()> {
    system.validate()?;
    if !(speed_m_s.is_finite() && speed_m_s > 0.0) {
        return Err(invalid("speed_m_s", speed_m_s, "a finite number > 0"));
    }
    Ok(())
}

/// The reference deflection y_m and the first circular frequency ω_1 the convergence tests
/// scale by (on a rigid guideway, which has neither, 1 mm and 2π·1 Hz).
pub(super) fn reference_scales(system: &System) -> (f64, f64) {
    let ym = system.reference_deflection_m().unwrap_or(1e-3);
    let w1 = system
        .guideway
        .first_omega_rad_s()
        .unwrap_or(2.0 * std::f64::consts::PI);
    (ym, w1)
}
