//! Regimes: the periodic steady state over identical units (§3.1), found directly as the
//! fixed point of the unit-to-unit map, and the transient crossing of N units from rest.
//!
//! - `steady`: the fixed point of the unit map and what it says about settling;
//! - `from_rest`: N units from rest, and the report's own march to the steady state;
//! - `peaks`: combining a crossing's columns into peaks and histories.

mod from_rest;
mod maglev;
mod peaks;
mod spectral;
mod steady;
mod train;

pub use from_rest::{FromRest, from_rest, line, march_to_steady};
pub use maglev::{maglev_from_rest, maglev_line, maglev_steady};
pub use peaks::free_propagator;
pub use spectral::{FLOQUET_PANELS, RIGID_PANELS, Spectral, SpectralRoute, spectral};
pub use steady::{SteadyState, steady_state};
pub use train::train_passage;

use serde::{Deserialize, Serialize};

use crate::error::{Result, invalid};
use crate::physics::System;
use crate::physics::crossing::{ContactVelocity, Coupling, Crossing, Resolution};
use crate::physics::guideway::ModalBasis;
use crate::physics::vehicle::VehicleStateSpace;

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

/// The scale of each vehicle state for convergence tests: y_m for displacements, y_m ω_1 for
/// velocities (on a rigid guideway, which has neither, 1 mm and 1 mm · 2π·1 Hz).
fn state_scales(system: &System) -> [f64; 4] {
    let ym = system.reference_deflection_m().unwrap_or(1e-3);
    let w1 = system
        .guideway
        .first_omega_rad_s()
        .unwrap_or(2.0 * std::f64::consts::PI);
    [ym, ym * w1, ym, ym * w1]
}

/// What every regime needs before it crosses a unit: the modal basis and the vehicle's state
/// space.
struct Prepared {
    basis: ModalBasis,
    ss: VehicleStateSpace,
}

/// The checks every regime starts with: a valid system at a finite speed above zero.
fn check_speed(system: &System, speed_m_s: f64) -> Result<()> {
    system.validate()?;
    if !(speed_m_s.is_finite() && speed_m_s > 0.0) {
        return Err(invalid("speed_m_s", speed_m_s, "a finite number > 0"));
    }
    Ok(())
}

fn prepare(system: &System, speed_m_s: f64, analysis: &Analysis) -> Result<Prepared> {
    check_speed(system, speed_m_s)?;
    // The crossing carries one contact point; a train's steady state is `train_passage` or
    // `maglev_steady`, a maglev train's run from rest `maglev_from_rest`.
    if system.vehicle.is_train() {
        return Err(invalid(
            "regime",
            "a train",
            "\"steady\" for a train: a train of forces' passage over one unit is the whole \
             answer; a maglev train's line runs are not built yet (docs/model.md §12)",
        ));
    }
    if analysis.stations_per_span < 2 {
        return Err(invalid(
            "stations_per_span",
            analysis.stations_per_span,
            "at least 2",
        ));
    }
    Ok(Prepared {
        basis: system.guideway.modal_basis()?,
        ss: system.vehicle.state_space(),
    })
}

fn crossing<'a>(
    p: &'a Prepared,
    system: &System,
    speed: f64,
    a: &Analysis,
) -> Result<Crossing<'a>> {
    Crossing::new(
        &p.basis,
        &p.ss,
        system.irregularity.as_deref(),
        a.coupling,
        a.contact_velocity,
        speed,
        &a.resolution,
        system.line_wavenumber_rad_per_m(),
    )
}

/// The time steps per unit `steady_state` and `from_rest` would use for this case.
pub fn time_steps(system: &System, speed_m_s: f64, analysis: &Analysis) -> Result<usize> {
    if let crate::physics::vehicle::Vehicle::ForceTrain(t) = &system.vehicle {
        return Ok(train_passage(system, t, speed_m_s, analysis)?.steps_per_unit);
    }
    if let crate::physics::vehicle::Vehicle::MaglevTrain(t) = &system.vehicle {
        return maglev::maglev_time_steps(system, t, speed_m_s, analysis);
    }
    let p = prepare(system, speed_m_s, analysis)?;
    crate::physics::crossing::steps_per_unit(
        &p.basis,
        &p.ss,
        system.irregularity.as_deref(),
        system.line_wavenumber_rad_per_m(),
        analysis.coupling,
        speed_m_s,
        &analysis.resolution,
    )
}
