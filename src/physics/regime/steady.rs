//! The periodic steady state of a point vehicle (a moving force, a sprung mass, the two-stage
//! vehicle) over identical units, found directly: integrate the particular and the
//! homogeneous columns once, solve (I − A) z* = b for the entry state, and combine the
//! columns (docs/model.md §5).

use nalgebra::{DMatrix, DVector};

use super::analysis::Analysis;
use super::fixed_point::{Radius, solve_unit_map, units_to_settle};
use super::outcome::SteadyState;
use super::peaks::summarise;
use super::point::{Point, state_scales};
use crate::error::Result;
use crate::physics::System;
use crate::physics::crossing::{ColumnRecords, ColumnStart, unit_vehicle_state};
use crate::physics::vehicle::VehicleState;

/// The most units `units_to_settle` counts for a point vehicle.
const MAX_SETTLE_UNITS: usize = 1_000_000;

/// A point vehicle's periodic steady crossing at `speed_m_s`.
pub(super) fn point_steady(
    system: &System,
    speed_m_s: f64,
    analysis: &Analysis,
) -> Result<SteadyState> {
    let p = Point::prepare(system, speed_m_s, analysis)?;
    let cr = p.crossing(system, speed_m_s, analysis)?;
    let nz = p.ss.states;
    let mut starts = vec![ColumnStart {
        vehicle: VehicleState::zeros(),
        forcing: 1.0,
    }];
    starts.extend((0..nz).map(|j| ColumnStart {
        vehicle: unit_vehicle_state(j),
        forcing: 0.0,
    }));
    let mut rec = ColumnRecords::default();
    // Every unit is entered over the joint with the previous one.
    cr.run(&starts, cr.joint_jump_m, &mut rec);

    // The unit-to-unit map z ↦ A z + b: A from the homogeneous columns, b the particular one.
    let a = DMatrix::from_fn(nz, nz, |i, j| rec.exit_vehicle[1 + j][i]);
    let (z_star, rho) = fixed_point(&a, &rec, nz)?;
    let mut coef = vec![1.0];
    coef.extend(z_star.iter().copied());
    // From static equilibrium, e = 0 − z*, each state on its scale.
    let units_to_settle = if nz == 0 {
        0
    } else {
        let scales = state_scales(system);
        units_to_settle(
            &a,
            &z_star,
            DVector::zeros(nz),
            &scales[..nz],
            MAX_SETTLE_UNITS,
        )
    };

    let s = summarise(&p.basis, &cr, &rec, &coef, analysis);
    let mut record = s.record;
    record.periodic = true;
    Ok(SteadyState {
        peaks: s.peaks,
        entry_state: z_star.iter().copied().collect(),
        contraction_factor: rho.value,
        contraction_factor_is_upper_bound: rho.upper_bound,
        units_to_settle,
        steps_per_unit: cr.steps,
        time_step_s: cr.dt_s,
        history: s.history,
        record,
    })
}

/// The fixed point z* = (I − A)⁻¹ b of the unit map and its spectral radius ρ(A); no steady
/// state when ρ ≥ 1.
fn fixed_point(a: &DMatrix<f64>, rec: &ColumnRecords, nz: usize) -> Result<(DVector<f64>, Radius)> {
    if nz == 0 {
        return Ok((DVector::zeros(0), Radius::exact(0.0)));
    }
    let b = DVector::from_fn(nz, |i, _| rec.exit_vehicle[0][i]);
    solve_unit_map(a, &b)
}
