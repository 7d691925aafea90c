//! The periodic steady state of a distributed-magnet train (`Vehicle::MaglevTrain`) over
//! identical units, found directly as a fixed point (docs/model.md §12).
//!
//! A train longer than a unit loads several units at once, so the state that repeats from
//! unit to unit is the vehicle's together with the units still under the train. With the
//! first magnet's front entering "slot 0" (a unit at rest), slots 1..m−1 are the units behind
//! it, m = ⌈ℓ_train/U⌉ + 1 for a loaded length ℓ_train and a unit length U. Over one unit of
//! travel the linear map takes [vehicle; slots 1..m−1] at entry to [vehicle; slots 0..m−2] at
//! exit (slot m−1 is then behind the train and drops out: its free vibration no longer reaches
//! the train). Its columns are integrated once, all together, on a grid four times coarser
//! than the recorded period's, and the recorded grid's own fixed point found from them by the
//! chord iteration, one column a correction (`steady_entry`).
//!
//! The coupled equations (state [y, ẏ, q, q̇] over every slot's modes):
//! - frame f: the car's M ÿ + C ẏ + K y = −k_p ū_f − c_p ū̇_f on the frame's row
//!   (`MaglevTrain::car_dynamics`), with ū_f = Σ_slots Σ_n ψ̄_n q_n its magnet's mean
//!   deflection and ū̇_f = Σ ψ̄_n q̇_n + v Σ (dψ̄_n/dx) q_n its total rate;
//! - mode n of a slot: q̈ + 2ζω q̇ + ω² q = Σ_f F_f ψ̄_n,f, F_f = W_f − k_p (y_f + ū_f) −
//!   c_p (ẏ_f + ū̇_f), or F_f = W_f alone uncoupled (Eq. 21's primary form, as the two-stage
//!   vehicle's).
//!
//! They are stepped by Lawson's RK4, the modes' own motion exactly and the rest by RK4 at
//! ρ·Δt ≤ `max_omega_dt` for its fastest rate ρ (the car's suspension bound with the coupling,
//! or the rates the magnets meet the modes with). The unit's deflection is then the concatenation of the slots' histories over
//! the period (slot j is the same unit j periods later), continued freely until the last magnet
//! has left and travelled one more unit length.
//!
//! From rest (`maglev_from_rest`), the slots are the line's units themselves: the train
//! approaches on rigid ground in static equilibrium (y = 0, every magnet off the units) and
//! its first magnet's front reaches unit 0 at t = 0; one column is stepped until the last
//! magnet has left the last unit and travelled one more unit length.
//!
//! The equations are in `coupled` (the cars' own terms in `supports`), their stepping and the
//! time grid in `stepper`; the layout over the slots in `layout`; the recorded run, its
//! signals and peaks in `series`; the regimes in `steady`, `from_rest` and `spectral`.

mod coupled;
#[cfg(test)]
mod fixtures;
mod from_rest;
mod layout;
mod series;
mod shapes;
mod spectral;
mod steady;
mod stepper;
mod supports;

pub(super) use from_rest::{maglev_from_rest, maglev_line};
pub(super) use spectral::maglev_spectral_case;
pub(super) use steady::{maglev_steady, maglev_time_steps};
