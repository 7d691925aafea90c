//! What the time-domain regimes return, whatever the vehicle: the periodic steady crossing
//! and the crossing of N units from rest.

use serde::{Deserialize, Serialize};

use crate::physics::response::{CabinRecord, CabinSpectra, History, Peaks};

/// The periodic steady crossing.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SteadyState {
    /// Peaks of the steady crossing.
    pub peaks: Peaks,
    /// Vehicle state on entering every unit (before any profile step at the joint).
    pub entry_state: Vec<f64>,
    /// Spectral radius of the unit-to-unit map: the factor by which a disturbance of the
    /// entry state shrinks per unit crossed (an upper bound where
    /// `contraction_factor_is_upper_bound`). A maglev train's is the map's on its grid four
    /// times coarser than the recorded period's (docs/model.md §12), within 1e-4 of the
    /// recorded grid's own.
    pub contraction_factor: f64,
    /// True where no eigenvalue solver settled on the unit map and `contraction_factor` is
    /// Gelfand's upper bound ‖A^512‖^(1/512) instead of ρ(A) itself.
    #[serde(default)]
    pub contraction_factor_is_upper_bound: bool,
    /// Units a vehicle entering the first unit in static equilibrium needs before its entry
    /// state is within 1e-4 of the steady one (displacements in y_m, velocities in y_m ω_1).
    pub units_to_settle: usize,
    /// Time steps per unit crossing.
    pub steps_per_unit: usize,
    /// The time step, s.
    pub time_step_s: f64,
    /// Time histories of the steady crossing, when asked for.
    pub history: Option<History>,
    /// The vehicle's signals over one period (one unit crossing).
    pub record: CabinRecord,
}

/// The crossing of N units from rest.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FromRest {
    /// Peaks on each unit in turn.
    pub per_unit: Vec<Peaks>,
    /// Vehicle state entering each unit, and leaving the last (N + 1 entries).
    pub entry_states: Vec<Vec<f64>>,
    /// Time steps per unit crossing.
    pub steps_per_unit: usize,
    /// The time step, s.
    pub time_step_s: f64,
    /// Histories on the last unit.
    pub history: Option<History>,
    /// The vehicle's signals over the whole run.
    pub record: CabinRecord,
}

/// How a spectral case was computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SpectralRoute {
    /// The closed-form frequency response of the vehicle on a rigid guideway.
    RigidClosedForm,
    /// Floquet-Bloch lines of the periodic vehicle-guideway system, one crossing each.
    FloquetLines,
}

impl SpectralRoute {
    /// Its key in summaries.
    pub fn name(self) -> &'static str {
        match self {
            SpectralRoute::RigidClosedForm => "rigid-closed-form",
            SpectralRoute::FloquetLines => "floquet-lines",
        }
    }
}

/// The spectral solution of one case.
#[derive(Clone, Debug, PartialEq)]
pub struct Spectral {
    /// The vehicle's signals as mean-square lines: the random part plus the periodic one.
    pub spectra: CabinSpectra,
    /// The route taken.
    pub route: SpectralRoute,
    /// Ω quadrature nodes (spectral lines of the roughness) used.
    pub lines: usize,
    /// Time steps per unit crossing (flexible guideway; 0 on a rigid one).
    pub steps_per_unit: usize,
}
