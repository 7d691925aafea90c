//! What the point vehicle's regimes (a moving force, a sprung mass, the two-stage vehicle: one
//! contact point, stepped by `physics::crossing`) need before they cross a unit: the modal
//! basis, the vehicle's state space and the crossing at the case's speed.

use super::analysis::{Analysis, check_speed, reference_scales};
use crate::error::{Result, invalid};
use crate::physics::System;
use crate::physics::crossing::Crossing;
use crate::physics::guideway::ModalBasis;
use crate::physics::vehicle::{VEHICLE_STATES, VehicleStateSpace};

/// The modal basis and the vehicle's state space of one case.
pub(super) struct Point {
    pub(super) basis: ModalBasis,
    pub(super) ss: VehicleStateSpace,
}

impl Point {
    /// The checks every point regime starts with, and its basis and state space.
    pub(super) fn prepare(system: &System, speed_m_s: f64, analysis: &Analysis) -> Result<Self> {
        check_speed(system, speed_m_s)?;
        if analysis.stations_per_span < 2 {
            return Err(invalid(
                "stations_per_span",
                analysis.stations_per_span,
                "at least 2",
            ));
        }
        Ok(Point {
            basis: system.guideway.modal_basis()?,
            ss: system.vehicle.state_space(),
        })
    }

    /// The crossing of one unit at `speed`, on the system's per-span irregularity.
    pub(super) fn crossing(
        &self,
        system: &System,
        speed: f64,
        a: &Analysis,
    ) -> Result<Crossing<'_>> {
        Crossing::new(
            &self.basis,
            &self.ss,
            system.irregularity.as_deref(),
            a.coupling,
            a.contact_velocity,
            speed,
            &a.resolution,
            system.line_wavenumber_rad_per_m(),
        )
    }

    /// The time steps per unit its crossing takes at `speed_m_s`.
    pub(super) fn time_steps(
        &self,
        system: &System,
        speed_m_s: f64,
        analysis: &Analysis,
    ) -> Result<usize> {
        crate::physics::crossing::steps_per_unit(
            &self.basis,
            &self.ss,
            system.irregularity.as_deref(),
            system.line_wavenumber_rad_per_m(),
            analysis.coupling,
            speed_m_s,
            &analysis.resolution,
        )
    }
}

/// The scale of each vehicle state for convergence tests: y_m for displacements, y_m ω_1 for
/// velocities (`reference_scales`).
pub(super) fn state_scales(system: &System) -> [f64; VEHICLE_STATES] {
    let (ym, w1) = reference_scales(system);
    std::array::from_fn(|i| if i % 2 == 0 { ym } else { ym * w1 })
}
