//! A maglev train's run from rest and its line run: the train approaches on rigid ground in
//! static equilibrium, and one column is stepped over the line's units (docs/model.md §12).

use super::layout::{coupled, on_line, slot_series};
use super::series::{VehicleSeries, record_run, summarise};
use super::shapes::Slots;
use super::stepper::{Lawson4, time_grid};
use crate::error::{Result, invalid};
use crate::physics::System;
use crate::physics::excitation::ProfileIntegral;
use crate::physics::regime::analysis::{Analysis, check_speed};
use crate::physics::regime::outcome::FromRest;
use crate::physics::regime::peaks::ModalSeries;
use crate::physics::response::CabinRecord;
use crate::physics::vehicle::MaglevTrain;

/// The most samples × guideway coordinates a run from rest may record (8 bytes each).
const MAX_LINE_RECORD: usize = 40_000_000;

/// A maglev train's run over `units` units from rest: it approaches on rigid ground in static
/// equilibrium, its first magnet's front reaches the first unit at t = 0, and every unit is
/// at rest when reached. Unit j's vehicle peaks are over the front's travel along it; its
/// deflection from the front's arrival until the last magnet has left it and travelled one
/// more unit length.
pub fn maglev_from_rest(
    system: &System,
    train: &MaglevTrain,
    speed_m_s: f64,
    units: usize,
    analysis: &Analysis,
) -> Result<FromRest> {
    from_rest_on(system, train, speed_m_s, units, None, analysis)
}

/// A maglev train's line run: as `maglev_from_rest`, over `units` units of the line's profile
/// (realisation `k` of its roughness, its measured profile and its vertical curves, from the
/// first unit's start on), each frame meeting the profile's mean over its magnet; the approach
/// is level.
pub fn maglev_line(
    system: &System,
    train: &MaglevTrain,
    speed_m_s: f64,
    units: usize,
    k: usize,
    analysis: &Analysis,
) -> Result<FromRest> {
    if system.irregularity.is_some() {
        return Err(invalid(
            "irregularity",
            "a per-span profile",
            "a line profile alone under a maglev train (a per-span sine with it is not built)",
        ));
    }
    let unit = system.guideway.unit_length_m();
    let length = units as f64 * unit;
    // The train runs on beyond the last unit, over rigid ground that carries the profile on
    // (a realisation level at its end value), until its last magnet has travelled one more
    // unit length: the integral covers that too.
    let reach = length + train.loaded_length_m() + 2.0 * unit;
    let profile = system
        .line_profile(length, k)?
        .map(|p| ProfileIntegral::new(&p, reach));
    from_rest_on(system, train, speed_m_s, units, profile.as_ref(), analysis)
}

/// `maglev_from_rest` on the system's per-span surface, or on a line profile.
fn from_rest_on(
    system: &System,
    train: &MaglevTrain,
    speed_m_s: f64,
    units: usize,
    line: Option<&ProfileIntegral>,
    analysis: &Analysis,
) -> Result<FromRest> {
    check_speed(system, speed_m_s)?;
    let basis = system.guideway.modal_basis()?;
    // The steady state's step: its rate with the whole train on the units (over the line's
    // first unit, which sets the line's own bound, only the train's front is on), and its
    // grid's limit, not one scaled by the line's units (the record's is checked below).
    let behind = on_line(
        coupled(&basis, system, train, speed_m_s, analysis, Slots::Behind),
        line,
    );
    let (dt, steps) = time_grid(&behind, train, analysis)?;
    let cp = on_line(
        coupled(
            &basis,
            system,
            train,
            speed_m_s,
            analysis,
            Slots::Line(units),
        ),
        line,
    );
    // After the front has left the last unit: the rest of the train, and one unit more.
    let after = ((train.loaded_length_m() + cp.unit_m) / (cp.v * dt)).ceil() as usize;
    let total = units * steps + after;
    // The record holds every unit's q at every sample: (u·steps + after)·u·n numbers.
    let (qa, qb) = ((steps * cp.n) as f64, (after * cp.n) as f64);
    let most = ((-qb + (qb * qb + 4.0 * qa * MAX_LINE_RECORD as f64).sqrt()) / (2.0 * qa)).floor();
    let most = (most as usize).clamp(1, 100_000);
    if units == 0 || units > most {
        return Err(invalid(
            "units",
            units,
            &format!(
                "a whole number from 1 to {most} for this train, guideway and time step (the \
                 run records every unit's modes at every step)"
            ),
        ));
    }
    let mut rk = Lawson4::new(&cp);
    let mut x = vec![0.0; cp.dim()];
    let run = record_run(&cp, &mut rk, &mut x, dt, total, steps);

    // One cabin point is followed through the whole run: the worst over the front's travel.
    let worst = VehicleSeries::new(&cp, train, &run, 0..units * steps + 1, dt).worst_cabin();
    let window = steps + after;
    let nd = cp.nd();
    let mut out = FromRest {
        per_unit: Vec::with_capacity(units),
        entry_states: Vec::with_capacity(units + 1),
        steps_per_unit: steps,
        time_step_s: dt,
        history: None,
        record: CabinRecord::default(),
    };
    for j in 0..units {
        let k0 = j * steps;
        let last = j + 1 == units;
        let a = Analysis {
            keep_history: analysis.keep_history && last,
            ..analysis.clone()
        };
        let q = slot_series(&cp, &run, j, k0..k0 + window + 1);
        let t_s = (0..=window).map(|k| k as f64 * dt).collect();
        let modal = ModalSeries::new(cp.basis, q, t_s);
        let vs = VehicleSeries::new(&cp, train, &run, k0..k0 + steps + 1, dt);
        let s = summarise(&cp, &vs, &modal, worst, dt, false, &a);
        out.per_unit.push(s.peaks);
        out.record.extend(&s.record);
        out.entry_states
            .push(run.vehicle[k0 * 2 * nd..(k0 + 1) * 2 * nd].to_vec());
        if last {
            out.history = s.history;
        }
    }
    let k = units * steps;
    out.entry_states
        .push(run.vehicle[k * 2 * nd..(k + 1) * 2 * nd].to_vec());
    Ok(out)
}
