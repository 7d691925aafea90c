//! # maglev-design
//!
//! A design assistant for maglev vehicle/guideway dynamic interaction, built on the models of
//! Argonne report ANL-92/19 (Cai, Chen and Rote, 1992). See `docs/model.md` for the equations
//! as implemented and every departure from the printed report, and `docs/architecture.md` for
//! the layers.
//!
//! Layers (dependencies point downward only):
//! - [`physics`]: guideways, vehicles, excitations, one crossing, the regimes;
//! - [`study`]: a system analysed at several speeds, and the typed result vocabulary
//!   ([`Quantity`]);
//! - [`design`]: nonlinear programs, the SQP optimiser and the maglev design problem;
//! - [`io`]: problem files in, summaries and histories out;
//! - [`report`] and [`paper`]: charts and HTML reports;
//! - [`pipeline`]: a problem file from start to finish, as the binary runs it.

// The numerical kernels index several arrays in lockstep; index loops say that most plainly.
#![allow(clippy::needless_range_loop)]
#![warn(missing_docs)]

pub mod design;
pub mod error;
pub mod io;
pub mod paper;
pub mod physics;
pub mod pipeline;
pub mod report;
pub mod signal;
pub mod study;
pub mod units;

pub use error::{Error, Result};
pub use physics::System;
pub use physics::crossing::{ContactVelocity, Coupling, Integrator, Resolution};
pub use physics::excitation::{Irregularity, SineIrregularity};
pub use physics::guideway::{Beam, Guideway, Layout, Rigid};
pub use physics::regime::{
    Analysis, FromRest, SteadyState, from_rest, march_to_steady, steady_state, time_steps,
};
pub use physics::response::{History, Peaks};
pub use physics::vehicle::{
    Dimensionless, Levitation, MaglevTrain, MovingForce, Passive, SprungMass, TwoStage, Vehicle,
};
pub use units::{G_M_S2, kmh_to_m_s, m_s_to_kmh};

/// Changes whenever the computed numbers change (integrator, step rule, peak extraction), so
/// that caches of earlier evaluations (a design study's `evaluations.jsonl`) are not replayed.
pub const NUMERICS_REVISION: &str = "8: exponential Runge-Kutta, coupling gain max Σψ², envelope climb; maglev train by Lawson RK4 with joint limits and its peaks at the magnets' corners, its steady entry by the chord iteration on a unit map four times coarser, that map on the recorded grid's shapes, the cars' own terms support by support";
