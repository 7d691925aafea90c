//! Regimes: how a case is run. The periodic steady state over identical units (§3.1), found
//! directly as the fixed point of the unit-to-unit map; the transient crossing of N units from
//! rest, over identical units or along a line; the stationary ride over random roughness.
//!
//! This file is the hallway: every regime's entry point dispatches on the vehicle here, once
//! (`route`), to the rooms that know it:
//! - `steady`, `from_rest`, `spectral` (with `point`): a point vehicle on a spring-and-damper
//!   stage, stepped by `physics::crossing`;
//! - `train`: a train of constant forces, whose passage over one unit is its steady state;
//! - `maglev`: the distributed-magnet train, whose state carries the units under it and its
//!   stages' own states (a two-stage vehicle on any other stage runs here as one frame);
//!
//! and below them what they share: `analysis` (how a case is analysed), `outcome` (what the
//! regimes return), `fixed_point` (the unit map's fixed point and spectral radius), `bloch`
//! (the spectral routes' quadrature and Bloch lines) and `peaks` (a crossing's peaks and
//! histories).

mod analysis;
mod bloch;
mod fixed_point;
mod from_rest;
mod maglev;
mod outcome;
mod peaks;
mod point;
mod spectral;
mod steady;
mod train;

pub use analysis::Analysis;
pub use bloch::{FLOQUET_PANELS, RIGID_PANELS};
pub use fixed_point::Radius;
pub use outcome::{FromRest, Spectral, SpectralRoute, SteadyState};
pub use peaks::free_propagator;

use crate::error::{Result, invalid};
use crate::physics::System;
use crate::physics::excitation::Roughness;
use crate::physics::response::Peaks;
use crate::physics::vehicle::{ForceTrain, MaglevTrain, Vehicle};

/// Which room runs a system's vehicle.
enum Route<'a> {
    /// One contact point, by `physics::crossing`.
    Point,
    /// A train of constant forces.
    ForceTrain(&'a ForceTrain),
    /// A distributed-magnet train, on this system: the system itself, or a two-stage vehicle
    /// whose primary stage is more than a spring and a damper, as a train's one-frame car
    /// (`TwoStage::one_frame_car`), whose state carries the stage's own.
    Maglev(Box<System>, MaglevTrain),
}

/// The room for `system`'s vehicle: the one place that dispatches on it.
fn route(system: &System) -> Route<'_> {
    match &system.vehicle {
        Vehicle::ForceTrain(t) => Route::ForceTrain(t),
        Vehicle::MaglevTrain(t) => Route::Maglev(Box::new(system.clone()), t.clone()),
        Vehicle::TwoStage(t) if !t.primary.is_spring_damper() => {
            let car = t.one_frame_car();
            let mut s = system.clone();
            s.vehicle = Vehicle::MaglevTrain(car.clone());
            Route::Maglev(Box::new(s), car)
        }
        _ => Route::Point,
    }
}

/// The periodic steady crossing at `speed_m_s`, found directly as the fixed point of the
/// unit-to-unit map (a train of forces: its passage over one unit, which is its steady state).
///
/// ```
/// use maglev_design::physics::tr06::{EmslandBeam, tr06_system};
/// use maglev_design::{Analysis, kmh_to_m_s, steady_state};
///
/// // The report's TR06 over the Emsland concrete span at 400 km/h (§4).
/// let system = tr06_system(EmslandBeam::Concrete)?;
/// let steady = steady_state(&system, kmh_to_m_s(400.0), &Analysis::default())?;
/// // A disturbance of the entry state dies out from unit to unit.
/// assert!(steady.contraction_factor < 1.0);
/// let cabin_g = steady.peaks.secondary_acc_max_m_s2.unwrap() / maglev_design::G_M_S2;
/// assert!(cabin_g > 0.0 && cabin_g < 0.5);
/// # Ok::<(), maglev_design::Error>(())
/// ```
pub fn steady_state(system: &System, speed_m_s: f64, analysis: &Analysis) -> Result<SteadyState> {
    match route(system) {
        Route::ForceTrain(t) => train::train_passage(system, t, speed_m_s, analysis),
        Route::Maglev(s, t) => maglev::maglev_steady(&s, &t, speed_m_s, analysis),
        Route::Point => steady::point_steady(system, speed_m_s, analysis),
    }
}

/// The vehicle enters the first unit in static equilibrium on a level approach and crosses
/// `units` identical units, each at rest when reached.
pub fn from_rest(
    system: &System,
    speed_m_s: f64,
    units: usize,
    analysis: &Analysis,
) -> Result<FromRest> {
    match route(system) {
        Route::ForceTrain(_) => refuse_force_train(system, speed_m_s),
        Route::Maglev(s, t) => maglev::maglev_from_rest(&s, &t, speed_m_s, units, analysis),
        Route::Point => from_rest::point_from_rest(system, speed_m_s, units, analysis),
    }
}

/// A line run: the vehicle enters in static equilibrium on a level approach and crosses
/// `units` units, each at rest when reached, on the line's profile (realisation `k` of its
/// roughness, its measured profile and its vertical curves, continuous along the line) on top
/// of any per-span irregularity.
pub fn line(
    system: &System,
    speed_m_s: f64,
    units: usize,
    k: usize,
    analysis: &Analysis,
) -> Result<FromRest> {
    match route(system) {
        Route::ForceTrain(_) => refuse_force_train(system, speed_m_s),
        Route::Maglev(s, t) => maglev::maglev_line(&s, &t, speed_m_s, units, k, analysis),
        Route::Point => from_rest::point_line(system, speed_m_s, units, k, analysis),
    }
}

/// The stationary spectra of the vehicle's signals over `roughness` at `speed_m_s`.
pub fn spectral(
    system: &System,
    roughness: &Roughness,
    speed_m_s: f64,
    analysis: &Analysis,
) -> Result<Spectral> {
    roughness.validate()?;
    if system.measured.is_some() || system.alignment.is_some() {
        return Err(invalid(
            "regime",
            "spectral",
            "a random profile alone: a measured profile or a vertical curve needs the line regime",
        ));
    }
    match route(system) {
        Route::ForceTrain(_) => refuse_force_train(system, speed_m_s),
        Route::Maglev(s, t) => maglev::maglev_spectral_case(&s, &t, roughness, speed_m_s, analysis),
        Route::Point => spectral::point_spectral(system, roughness, speed_m_s, analysis),
    }
}

/// The time steps per unit `steady_state` and `from_rest` would use for this case.
pub fn time_steps(system: &System, speed_m_s: f64, analysis: &Analysis) -> Result<usize> {
    match route(system) {
        Route::ForceTrain(t) => {
            Ok(train::train_passage(system, t, speed_m_s, analysis)?.steps_per_unit)
        }
        Route::Maglev(s, t) => maglev::maglev_time_steps(&s, &t, speed_m_s, analysis),
        Route::Point => point::Point::prepare(system, speed_m_s, analysis)?
            .time_steps(system, speed_m_s, analysis),
    }
}

/// The report's method (§3.1) for a point vehicle: cross units from rest, integrating the
/// state only, until the entry state repeats to `tolerance` (displacements in y_m, velocities
/// in y_m ω_1), then take the peaks of one more crossing. Returns the steady peaks and the
/// units crossed. An independent route to the steady state, and the baseline the direct
/// fixed point is benchmarked against.
pub fn march_to_steady(
    system: &System,
    speed_m_s: f64,
    tolerance: f64,
    max_units: usize,
    analysis: &Analysis,
) -> Result<(Peaks, usize)> {
    match route(system) {
        Route::Point => {
            from_rest::march_to_steady(system, speed_m_s, tolerance, max_units, analysis)
        }
        _ => refuse_march(system, speed_m_s),
    }
}

/// A train of forces runs the steady regime alone: its passage over one unit is the whole
/// answer.
fn refuse_force_train<T>(system: &System, speed_m_s: f64) -> Result<T> {
    refuse_train(system, speed_m_s)
}

/// The crossing's regimes carry one contact point: a train's are its own.
fn refuse_train<T>(system: &System, speed_m_s: f64) -> Result<T> {
    analysis::check_speed(system, speed_m_s)?;
    Err(invalid(
        "regime",
        "a train",
        "\"steady\" for a train: a train of forces' passage over one unit is the whole \
         answer; a maglev train's line runs are not built yet (docs/model.md §12)",
    ))
}

/// The report's march is the point vehicle's: a train, and a two-stage vehicle on a stage
/// with states of its own, take the fixed point instead.
fn refuse_march<T>(system: &System, speed_m_s: f64) -> Result<T> {
    analysis::check_speed(system, speed_m_s)?;
    Err(invalid(
        "vehicle",
        "a train, or a stage with internal states",
        "a point vehicle on a spring-and-damper stage for the report's march to the steady \
         state; steady_state finds the others' directly",
    ))
}
