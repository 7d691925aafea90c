//! # maglev-design
//!
//! A design assistant for maglev vehicle/guideway dynamic interaction, built on the models of
//! Argonne report ANL-92/19 (Cai, Chen and Rote, 1992). See `docs/model.md` for the equations
//! as implemented and every departure from the printed report.
//!
//! Layers (dependencies point downward only):
//! - [`physics`]: beams, vehicles, irregularities, one crossing, steady state and from rest.

// The numerical kernels index several arrays in lockstep; index loops say that most plainly.
#![allow(clippy::needless_range_loop)]

pub mod design;
pub mod error;
pub mod physics;

pub use error::{Error, Result};
pub use physics::System;
pub use physics::beam::{G_M_S2, Guideway, Layout};
pub use physics::crossing::{ContactVelocity, Coupling, Integrator, Resolution};
pub use physics::irregularity::{Irregularity, SineIrregularity};
pub use physics::response::{History, Peaks};
pub use physics::steady::{
    Analysis, FromRest, SteadyState, from_rest, march_to_steady, steady_state, time_steps,
};
pub use physics::vehicle::{Dimensionless, MovingForce, SprungMass, TwoStage, Vehicle};

/// Changes whenever the computed numbers change (integrator, step rule, peak extraction), so
/// that caches of earlier evaluations (a design study's `evaluations.jsonl`) are not replayed.
pub const NUMERICS_REVISION: &str =
    "3: exponential Runge-Kutta, coupling gain max Σψ², envelope climb";

/// km/h to m/s.
pub fn kmh_to_m_s(kmh: f64) -> f64 {
    kmh / 3.6
}
pub mod io;
pub mod paper;
pub mod report;
pub mod study;
