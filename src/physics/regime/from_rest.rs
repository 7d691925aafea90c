//! The transient crossing of N units from rest, over identical units or along a line whose
//! profile differs from span to span (roughness, a measured profile, vertical curves), and the
//! report's own route to the steady state (§3.1): march unit after unit until the entry state
//! repeats.

use super::analysis::Analysis;
use super::outcome::FromRest;
use super::peaks::summarise;
use super::point::{Point, state_scales};
use crate::error::{Error, Result, invalid};
use crate::physics::System;
use crate::physics::crossing::{ColumnRecords, ColumnStart, Crossing};
use crate::physics::excitation::Profile;
use crate::physics::response::{CabinRecord, Peaks};
use crate::physics::vehicle::VehicleState;

/// The vehicle enters the first unit in static equilibrium on a level approach and crosses
/// `units` identical units, each at rest when reached.
pub(super) fn point_from_rest(
    system: &System,
    speed_m_s: f64,
    units: usize,
    analysis: &Analysis,
) -> Result<FromRest> {
    march(system, speed_m_s, units, None, analysis)
}

/// A line run: the vehicle enters in static equilibrium on a level approach and crosses
/// `units` units, each at rest when reached, on the line's profile (realisation `k` of its
/// roughness, its measured profile and its vertical curves, continuous along the line) on top
/// of any per-span irregularity.
pub(super) fn point_line(
    system: &System,
    speed_m_s: f64,
    units: usize,
    k: usize,
    analysis: &Analysis,
) -> Result<FromRest> {
    let length = units as f64 * system.guideway.unit_length_m();
    let profile = system.line_profile(length, k)?;
    march(
        system,
        speed_m_s,
        units,
        profile.as_ref().map(|p| p as &dyn Profile),
        analysis,
    )
}

/// Crosses `units` units from rest, each with the line profile from its own start.
fn march(
    system: &System,
    speed_m_s: f64,
    units: usize,
    profile: Option<&dyn Profile>,
    analysis: &Analysis,
) -> Result<FromRest> {
    if units == 0 || units > 100_000 {
        return Err(invalid("units", units, "a whole number from 1 to 100000"));
    }
    let p = Point::prepare(system, speed_m_s, analysis)?;
    let mut cr = p.crossing(system, speed_m_s, analysis)?;
    let unit_length = system.guideway.unit_length_m();
    let mut z = VehicleState::zeros();
    let mut per_unit = Vec::with_capacity(units);
    let mut entry_states = vec![z.as_slice()[..p.ss.states].to_vec()];
    let mut rec = ColumnRecords::default();
    let mut history = None;
    let mut record = CabinRecord::default();
    for unit in 0..units {
        if let Some(line) = profile {
            cr.set_profile(
                system.irregularity.as_deref(),
                Some((line, unit as f64 * unit_length)),
            );
        }
        march_crossing(&cr, system, unit, z, &mut rec);
        let last = unit + 1 == units;
        let a = Analysis {
            keep_history: analysis.keep_history && last,
            ..analysis.clone()
        };
        let s = summarise(&p.basis, &cr, &rec, &[1.0], &a);
        per_unit.push(s.peaks);
        record.extend(&s.record);
        if last {
            history = s.history;
        }
        z = rec.exit_vehicle[0];
        entry_states.push(z.as_slice()[..p.ss.states].to_vec());
    }
    Ok(FromRest {
        per_unit,
        entry_states,
        steps_per_unit: cr.steps,
        time_step_s: cr.dt_s,
        history,
        record,
    })
}

/// Crossing number `unit` (from 0) of a march from rest: the vehicle meets the profile's first
/// step from a level approach, and the joint step of the previous unit thereafter (a line
/// profile is continuous, and starts at zero).
fn march_crossing(
    cr: &Crossing<'_>,
    system: &System,
    unit: usize,
    z: VehicleState,
    rec: &mut ColumnRecords,
) {
    let jump = if unit == 0 {
        system
            .irregularity
            .as_deref()
            .map_or(0.0, |i| i.at(0.0, system.guideway.span_m()).0)
    } else {
        cr.joint_jump_m
    };
    cr.run(
        &[ColumnStart {
            vehicle: z,
            forcing: 1.0,
        }],
        jump,
        rec,
    );
}

/// The report's method (§3.1): cross units from rest, integrating the state only, until the
/// entry state repeats to `tolerance` (displacements in y_m, velocities in y_m ω_1), then take
/// the peaks of one more crossing. Returns the steady peaks and the units crossed. An
/// independent route to the steady state, and the baseline the direct fixed point is
/// benchmarked against.
pub(super) fn march_to_steady(
    system: &System,
    speed_m_s: f64,
    tolerance: f64,
    max_units: usize,
    analysis: &Analysis,
) -> Result<(Peaks, usize)> {
    let p = Point::prepare(system, speed_m_s, analysis)?;
    let cr = p.crossing(system, speed_m_s, analysis)?;
    let scales = state_scales(system);
    let nz = p.ss.states;
    let mut z = VehicleState::zeros();
    let mut rec = ColumnRecords::default();
    for unit in 0..max_units {
        march_crossing(&cr, system, unit, z, &mut rec);
        let next = rec.exit_vehicle[0];
        let change = (0..nz)
            .map(|i| ((next[i] - z[i]) / scales[i]).abs())
            .fold(0.0, f64::max);
        z = next;
        if change < tolerance {
            cr.run(
                &[ColumnStart {
                    vehicle: z,
                    forcing: 1.0,
                }],
                cr.joint_jump_m,
                &mut rec,
            );
            let peaks = summarise(&p.basis, &cr, &rec, &[1.0], analysis).peaks;
            return Ok((peaks, unit + 2));
        }
    }
    Err(Error::NoSteadyState {
        spectral_radius: f64::NAN,
    })
}
