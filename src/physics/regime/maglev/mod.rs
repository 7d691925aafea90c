//! The periodic steady state of a distributed-magnet train (`Vehicle::MaglevTrain`) over
//! identical units, found directly as a fixed point (docs/model.md §12).
//!
//! A train longer than a unit loads several units at once, so the state that repeats from
//! unit to unit is the vehicle's together with the units still under the train. With the
//! first magnet's front entering "slot 0" (a unit at rest), slots 1..m−1 are the units behind
//! it, m = ⌈ℓ_train/U⌉ + 1 for a loaded length ℓ_train and a unit length U. Over one unit of
//! travel the linear map takes [vehicle; slots 1..m−1] at entry to [vehicle; slots 0..m−2] at
//! exit (slot m−1 is then behind the train and drops out: its free vibration no longer reaches
//! the train). Its columns are integrated once, all together, and (I − A) z* = b solved.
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
//! The equations and their stepping are in `coupled`; the recorded run, its signals and
//! peaks in `series`.

use nalgebra::{DMatrix, DVector};

use super::from_rest::FromRest;
use super::peaks::{ModalSeries, free_propagator};
use super::steady::SteadyState;
use super::{Analysis, check_speed};
use crate::error::{Result, invalid};
use crate::physics::System;
use crate::physics::excitation::ProfileIntegral;
use crate::physics::guideway::ModalBasis;
use crate::physics::response::CabinRecord;
use crate::physics::vehicle::MaglevTrain;

mod coupled;
mod series;
mod spectral;

use coupled::{Coupled, Lawson4, Slots, Surface, time_grid};
use series::{Run, VehicleSeries, record_run, summarise};

pub(super) use spectral::{maglev_rigid_spectral, maglev_spectral};

/// The most samples × guideway coordinates a run from rest may record (8 bytes each).
const MAX_LINE_RECORD: usize = 40_000_000;

/// The RK4 steps over one unit `maglev_steady` and `maglev_from_rest` take at `speed_m_s`.
pub fn maglev_time_steps(
    system: &System,
    train: &MaglevTrain,
    speed_m_s: f64,
    analysis: &Analysis,
) -> Result<usize> {
    let basis = system.guideway.modal_basis()?;
    let cp = coupled(&basis, system, train, speed_m_s, analysis, Slots::Behind);
    Ok(time_grid(&cp, train, analysis)?.1)
}

/// The steady passage of a maglev train at `speed_m_s`: its peaks, histories and the period's
/// cabin record.
pub fn maglev_steady(
    system: &System,
    train: &MaglevTrain,
    speed_m_s: f64,
    analysis: &Analysis,
) -> Result<SteadyState> {
    Ok(steady_with_points(system, train, speed_m_s, analysis)?.0)
}

/// `maglev_steady`, with the period's comfort record at every cabin point (each car's nose,
/// centre and tail, with the frame nearest each), not only at the worst.
fn steady_with_points(
    system: &System,
    train: &MaglevTrain,
    speed_m_s: f64,
    analysis: &Analysis,
) -> Result<(SteadyState, Vec<CabinRecord>)> {
    check_speed(system, speed_m_s)?;
    let basis = system.guideway.modal_basis()?;
    let cp = coupled(&basis, system, train, speed_m_s, analysis, Slots::Behind);
    let (dt, steps) = time_grid(&cp, train, analysis)?;

    // The unit map's columns: the particular one, then one a component of the entry state,
    // stored component-major (component i of column c at i·m + c, m = ne + 1).
    let (d, ne) = (cp.dim(), cp.entry_dim());
    let m = ne + 1;
    let mut cols = vec![0.0; d * m];
    let mut forcing = vec![0.0; m];
    forcing[0] = 1.0;
    for j in 0..ne {
        cols[embed_index(&cp, j) * m + j + 1] = 1.0;
    }
    let mut rk = Lawson4::new(&cp);
    rk.keep_shapes();
    cp.shapes_at(cp.joint_eps_m(), &mut rk.sh[0]);
    for k in 0..steps {
        rk.step(&cp, k as f64 * dt, dt, &mut cols, &forcing);
    }
    let exit = |c: usize| shift(&cp, &(0..d).map(|i| cols[i * m + c]).collect::<Vec<_>>());
    let mut a = DMatrix::zeros(ne, ne);
    for j in 0..ne {
        a.set_column(j, &DVector::from_vec(exit(j + 1)));
    }
    let b = DVector::from_vec(exit(0));
    let (z, rho) = super::steady::solve_unit_map(&a, &b)?;
    let start = entry_from_rest(&cp, &mut rk, dt, steps);
    let units_to_settle = cp.slots - 1 + units_to_settle(&cp, system, &a, &z, start);

    // The steady period itself, recorded.
    let mut x = vec![0.0; d];
    for (j, zj) in z.iter().enumerate() {
        x[embed_index(&cp, j)] = *zj;
    }
    rk.replay();
    let run = record_run(&cp, &mut rk, &mut x, dt, steps, steps);
    let modal = unit_history(&cp, train, &run, &x, dt, steps);
    let vs = VehicleSeries::new(&cp, train, &run, 0..steps + 1, dt);
    let s = summarise(&cp, &vs, &modal, vs.worst_cabin(), dt, true, analysis);
    let points = (0..vs.cabin_points())
        .map(|c| vs.record(&cp, c, dt, true))
        .collect();
    let steady = SteadyState {
        peaks: s.peaks,
        entry_state: z.iter().copied().collect(),
        contraction_factor: rho.value,
        contraction_factor_is_upper_bound: rho.upper_bound,
        units_to_settle,
        steps_per_unit: steps,
        time_step_s: dt,
        history: s.history,
        record: s.record,
    };
    Ok((steady, points))
}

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

/// The train's equations over `slots` on `basis`, with the system's irregularity.
fn coupled<'a>(
    basis: &'a ModalBasis,
    system: &'a System,
    train: &MaglevTrain,
    speed_m_s: f64,
    analysis: &Analysis,
    slots: Slots,
) -> Coupled<'a> {
    let surface = match system.irregularity.as_deref() {
        Some(irr) => Surface::Spans(irr),
        None => Surface::Level,
    };
    Coupled::new(basis, train, speed_m_s, analysis.coupling, slots, surface)
}

/// The equations on the line profile `line`, if there is one.
fn on_line<'a>(cp: Coupled<'a>, line: Option<&'a ProfileIntegral>) -> Coupled<'a> {
    match line {
        Some(p) => cp.on_surface(Surface::Along(p)),
        None => cp,
    }
}

/// Slot j's q over the run's samples `range`, n a sample.
fn slot_series(cp: &Coupled<'_>, run: &Run, j: usize, range: std::ops::Range<usize>) -> Vec<f64> {
    let (n, ng) = (cp.n, cp.ng());
    let mut q = Vec::with_capacity(range.len() * n);
    for k in range {
        q.extend_from_slice(&run.q[k * ng + j * n..][..n]);
    }
    q
}
/// Where entry component j sits in the full state: the vehicle first, then slots 1..m−1's q,
/// then their q̇ (slot 0 enters at rest).
fn embed_index(cp: &Coupled<'_>, j: usize) -> usize {
    let (v, g) = (2 * cp.nd(), cp.n * (cp.slots - 1));
    if j < v {
        j
    } else if j < v + g {
        v + cp.n + (j - v)
    } else {
        v + cp.ng() + cp.n + (j - v - g)
    }
}

/// The exit state as the next entry: the vehicle, and slots 0..m−2 become 1..m−1.
fn shift(cp: &Coupled<'_>, x: &[f64]) -> Vec<f64> {
    let (v, g) = (2 * cp.nd(), cp.n * (cp.slots - 1));
    let mut e = Vec::with_capacity(cp.entry_dim());
    e.extend_from_slice(&x[..v]);
    e.extend_from_slice(&x[v..v + g]);
    e.extend_from_slice(&x[v + cp.ng()..v + cp.ng() + g]);
    e
}

/// The entry state on reaching unit m − 1 from rest: the train approaches on rigid ground in
/// static equilibrium and its front reaches unit 0 at t = 0 (as `maglev_from_rest`). Unit m − 1
/// is the first whose entry has the whole train on the line, so from there on the unit map
/// holds; before, the train's rear is on rigid ground, which the map (flexible units at rest
/// under it) does not describe. On unit k the slots beyond k are that rigid approach; one
/// column is stepped over each of the m − 1 units on the map's grid, with its kept shapes.
fn entry_from_rest(cp: &Coupled<'_>, rk: &mut Lawson4, dt: f64, steps: usize) -> Vec<f64> {
    let mut x = vec![0.0; cp.dim()];
    // A train within one unit (a point frame) is on the line from its first entry: at rest.
    let mut entry = vec![0.0; cp.entry_dim()];
    for k in 0..cp.slots - 1 {
        rk.rigid_from(Some(k + 1));
        rk.replay();
        cp.shapes_at(cp.joint_eps_m(), &mut rk.sh[0]);
        rk.sh[0].keep_slots_below(k + 1);
        for s in 0..steps {
            rk.step(cp, s as f64 * dt, dt, &mut x, &[1.0]);
        }
        // The exit as the next entry: slot j becomes slot j + 1, and slot 0 a unit at rest.
        entry = shift(cp, &x);
        x.fill(0.0);
        for (j, e) in entry.iter().enumerate() {
            x[embed_index(cp, j)] = *e;
        }
    }
    rk.rigid_from(None);
    entry
}

/// Units from the entry state `start` until the entry state is within 1e-4 of z*, each
/// component scaled: vehicle displacements by y_m, velocities by y_m ω_1; a mode's q by
/// y_m/ψ_max (y_m √M_n) and q̇ by that times ω_1.
fn units_to_settle(
    cp: &Coupled<'_>,
    system: &System,
    a: &DMatrix<f64>,
    z: &DVector<f64>,
    start: Vec<f64>,
) -> usize {
    let ym = system.reference_deflection_m().unwrap_or(1e-3);
    let w1 = system
        .guideway
        .first_omega_rad_s()
        .unwrap_or(2.0 * std::f64::consts::PI);
    let nd = cp.nd();
    let mode_scale = |k: usize| ym / cp.basis.modes[k].amplitude;
    let scales: Vec<f64> = (0..z.len())
        .map(|j| {
            let v = 2 * nd;
            let g = cp.n * (cp.slots - 1);
            if j < nd {
                ym
            } else if j < v {
                ym * w1
            } else if j < v + g {
                mode_scale((j - v) % cp.n)
            } else {
                mode_scale((j - v - g) % cp.n) * w1
            }
        })
        .collect();
    let mut e = DVector::from_vec(start) - z;
    let mut k = 0;
    while e
        .iter()
        .zip(&scales)
        .map(|(x, s)| (x / s).abs())
        .fold(0.0, f64::max)
        > 1e-4
        && k < 20_000
    {
        e = a * e;
        k += 1;
    }
    k
}

/// One unit's modal coordinates from the train's arrival: slot j's over the period is the
/// unit's j periods later; then the unit vibrates freely from the period's end state `x_end`
/// until the last magnet has left and travelled one more unit length.
fn unit_history<'b>(
    cp: &Coupled<'b>,
    train: &MaglevTrain,
    run: &Run,
    x_end: &[f64],
    dt: f64,
    steps: usize,
) -> ModalSeries<'b> {
    let (n, v0) = (cp.n, 2 * cp.nd());
    let mut q = Vec::with_capacity((cp.slots * steps + 1) * n);
    for j in 0..cp.slots {
        let last = if j + 1 == cp.slots { steps } else { steps - 1 };
        q.extend(slot_series(cp, run, j, 0..last + 1));
    }
    let j = cp.slots - 1;
    let mut state: Vec<f64> = x_end[v0 + j * n..][..n].to_vec();
    state.extend_from_slice(&x_end[v0 + cp.ng() + j * n..][..n]);
    let t_end = (2.0 * cp.unit_m + train.loaded_length_m()) / cp.v;
    let done = cp.slots * steps;
    let tail = ((t_end / dt).ceil() as usize).saturating_sub(done);
    let props: Vec<[f64; 4]> = cp
        .basis
        .modes
        .iter()
        .map(|m| free_propagator(m.omega_rad_s, m.damping_ratio, dt))
        .collect();
    for _ in 0..tail {
        for (k, pr) in props.iter().enumerate() {
            let (x, xd) = (state[k], state[n + k]);
            state[k] = pr[0] * x + pr[1] * xd;
            state[n + k] = pr[2] * x + pr[3] * xd;
        }
        q.extend_from_slice(&state[..n]);
    }
    let t_s: Vec<f64> = (0..q.len() / n.max(1)).map(|k| k as f64 * dt).collect();
    ModalSeries::new(cp.basis, q, t_s)
}
