//! A point vehicle's step rule: the fastest rate its crossing's integrator must resolve, turned
//! into a unit's steps by the one rule (`physics::step_rule`).

use super::{Coupling, Integrator, Resolution};
use crate::error::Result;
use crate::physics::excitation::Irregularity;
use crate::physics::guideway::ModalBasis;
use crate::physics::step_rule::{StepRule, within_limit};
use crate::physics::vehicle::{VehicleKind, VehicleStateSpace};

/// The number of steps per unit crossing: from the fastest rate the integrator must resolve
/// and the crossing time (or the explicit count of `resolution`). A multiple of the spans, so
/// that every inner support of equal spans is a node.
pub(crate) fn steps_per_unit(
    basis: &ModalBasis,
    ss: &VehicleStateSpace,
    irregularity: Option<&dyn Irregularity>,
    line_wavenumber_rad_per_m: f64,
    coupling: Coupling,
    speed_m_s: f64,
    resolution: &Resolution,
) -> Result<usize> {
    let span = basis.span_m;
    let spans = basis.spans();
    let t_unit = basis.unit_length_m() / speed_m_s;
    let n = basis.len();

    // The rates: the highest mode stiffened by the suspension through Σψ², the vehicle's own
    // rates, the damping rate the suspension adds to the modes, and the forcing rates (passage
    // of the highest mode shape, irregularity, pulsation). RK4 resolves |λ| Δt ≲ 1 accurately
    // and is stable to |λ| Δt ≈ 2.8.
    let wn = basis.modes.last().map_or(0.0, |m| m.omega_rad_s);
    let coupling_on = coupling == Coupling::Coupled && ss.kind != VehicleKind::MovingForce;
    // The coupling's gain Σψ² at the contact: for RK4 the bound Σ max ψ_n² (Σ amplitude²),
    // for the exponential scheme the largest Σψ² the contact actually meets (tabulated once
    // per layout), which is tighter and sets its coupling-limited steps.
    let psi2 = match resolution.integrator {
        Integrator::RungeKutta4 => basis.modes.iter().map(|m| m.amplitude * m.amplitude).sum(),
        Integrator::Exponential => basis.max_psi_squared_sum(),
    };
    let (ku, cu) = if coupling_on {
        (ss.d_u.abs() * psi2, ss.d_ud.abs() * psi2)
    } else {
        (0.0, 0.0)
    };
    let lambda_n = basis.modes.last().map_or(0.0, |m| m.shape.lambda());
    let irr_rate = irregularity
        .map_or(0.0, |i| i.max_wavenumber_rad_per_m(span))
        .max(line_wavenumber_rad_per_m)
        * speed_m_s;
    let forcing_rate = lambda_n / span * speed_m_s + irr_rate + ss.pulsating_rad_s;
    let rate = match resolution.integrator {
        Integrator::RungeKutta4 => (wn * wn + ku)
            .sqrt()
            .max(cu)
            .max(ss.highest_rate)
            .max(forcing_rate),
        Integrator::Exponential => {
            // Only the coupling is integrated. Frozen at one position, it has rank ≤ 3 and its
            // non-zero eigenvalues solve λ² − d_ud S λ − S c·b_ud = 0 (S = Σψ²): the damping
            // loop, about c_p Σψ². Its stiffness terms act through the exact propagators: on
            // the modes as a shift √(k_p Σψ²), and around the loop beam → vehicle → beam as
            // (S |c·b_u|)^(1/4).
            let (loop_damping, loop_stiffness) = if coupling_on {
                let (d, k) = (cu, psi2 * ss.c.dot(&ss.b_ud).abs());
                (
                    0.5 * (d + (d * d + 4.0 * k).sqrt()),
                    (psi2 * ss.c.dot(&ss.b_u).abs()).sqrt().sqrt(),
                )
            } else {
                (0.0, 0.0)
            };
            let coupling_rate = loop_damping.max(ku.sqrt()).max(loop_stiffness);
            // The peaks are read from the samples at the steps: the highest mode's ripple
            // must be sampled finely enough for the interpolation (`max_mode_omega_dt`).
            let sampling = wn * resolution.max_omega_dt / resolution.max_mode_omega_dt;
            coupling_rate.max(forcing_rate).max(sampling)
        }
    };
    // Every inner support of equal spans must be a node.
    let steps = StepRule {
        rates: &[(rate, resolution.max_omega_dt)],
        floor: resolution.min_steps_per_span * spans,
        multiple_of: spans,
    }
    .steps(t_unit, resolution.steps_per_unit);
    within_limit(steps, max_steps_per_unit(n), rate, t_unit)
}

/// The most samples a unit crossing may record, steps × (modes + output channels): 4 million,
/// about 160 MB of records for the five columns of a steady state.
pub const MAX_SAMPLES_PER_UNIT: usize = 4_000_000;

/// The most time steps a unit crossing with `modes` modes may take (`MAX_SAMPLES_PER_UNIT`).
pub fn max_steps_per_unit(modes: usize) -> usize {
    MAX_SAMPLES_PER_UNIT / (modes + super::channel::COUNT)
}
