//! A train of constant forces passing one unit (`Vehicle::ForceTrain`): the passage is the
//! steady state. The forces do not depend on the guideway's motion, and every unit is at rest
//! when the train's front reaches it (units are supported at their ends and do not share
//! modes), so every unit of the line responds alike and nothing carries from one to the next.
//!
//! Each mode obeys q̈ + 2ζω q̇ + ω² q = Q(t), Q = Σ_k F_k ψ̄_k(vt − a_k) (`ForceTrain::
//! generalized_forces`), integrated exactly for a load linear over each step (the
//! first-order hold): the particular response to g0 + s τ is (g0 − 2ζ s/ω)/ω² + s τ/ω², and the
//! rest is the free response (`free_propagator`) from the remaining state. Its error is that of
//! the load's linear interpolation, about (ρ Δt)²/8 of the load at the fastest rate ρ it varies
//! with; ρΔt ≤ 0.05 keeps it near 3e-4 (tests/force_train.rs measures it against the closed
//! form). The modes need no such bound (their propagation is exact), only sampling for the
//! peaks, as in the crossing. The peaks run from the front's arrival until the last load has left and travelled one
//! more unit length.

use super::analysis::{Analysis, check_speed};
use super::outcome::SteadyState;
use super::peaks::{ModalSeries, deflection_peaks, free_propagator};
use crate::error::Result;
use crate::physics::System;
use crate::physics::crossing::MAX_SAMPLES_PER_UNIT;
use crate::physics::response::{CabinRecord, History};
use crate::physics::step_rule::{StepRule, within_limit};
use crate::physics::vehicle::ForceTrain;

/// The largest (fastest rate × Δt) of the train's steps.
const TRAIN_RATE_DT: f64 = 0.05;
/// The fewest steps over one unit length of travel.
const MIN_STEPS_PER_UNIT: usize = 400;

/// The passage of a force train over one unit at `speed_m_s`: its peaks and histories.
pub(super) fn train_passage(
    system: &System,
    train: &ForceTrain,
    speed_m_s: f64,
    analysis: &Analysis,
) -> Result<SteadyState> {
    check_speed(system, speed_m_s)?;
    let basis = system.guideway.modal_basis()?;
    let (n, v) = (basis.len(), speed_m_s);
    let unit = basis.unit_length_m();
    let travel = 2.0 * unit + train.length_m();
    let (dt, steps) = time_grid(&basis, train, v, travel, analysis)?;

    let props: Vec<[f64; 4]> = basis
        .modes
        .iter()
        .map(|m| free_propagator(m.omega_rad_s, m.damping_ratio, dt))
        .collect();
    let mut q = Vec::with_capacity((steps + 1) * n);
    let mut state = vec![0.0; 2 * n];
    let (mut g0, mut g1) = (vec![0.0; n], vec![0.0; n]);
    let mut scratch = vec![0.0; 3 * n];
    train.generalized_forces(&basis, 0.0, &mut g0, &mut scratch);
    q.extend_from_slice(&state[..n]);
    for k in 1..=steps {
        train.generalized_forces(&basis, v * dt * k as f64, &mut g1, &mut scratch);
        for (j, m) in basis.modes.iter().enumerate() {
            let w2 = m.omega_rad_s * m.omega_rad_s;
            let slope = (g1[j] - g0[j]) / dt;
            // The particular response to g0 + slope·τ: a + b τ.
            let b = slope / w2;
            let a = (g0[j] - 2.0 * m.damping_ratio * m.omega_rad_s * b) / w2;
            let (x, xd) = (state[j] - a, state[n + j] - b);
            let p = props[j];
            state[j] = p[0] * x + p[1] * xd + a + b * dt;
            state[n + j] = p[2] * x + p[3] * xd + b;
        }
        q.extend_from_slice(&state[..n]);
        std::mem::swap(&mut g0, &mut g1);
    }
    let t_s: Vec<f64> = (0..=steps).map(|k| k as f64 * dt).collect();
    let modal = ModalSeries::new(&basis, q, t_s);
    let dp = deflection_peaks(&modal, analysis.stations_per_span);
    let (f_max, f_min) = train
        .forces_n
        .iter()
        .fold((f64::NEG_INFINITY, f64::INFINITY), |(a, b), &f| {
            (a.max(f), b.min(f))
        });
    let peaks = dp.to_peaks(v, basis.span_m, f_max, f_min);
    let t_s = modal.times().to_vec();
    let history = analysis.keep_history.then(|| History {
        envelope: modal.envelope(analysis.stations_per_span),
        xi_v: t_s.iter().map(|t| v * t / basis.span_m).collect(),
        t_s,
        midspan_deflection_m: dp.mid1,
        second_midspan_deflection_m: dp.mid2,
        // No vehicle: no vehicle series.
        ..History::default()
    });
    Ok(SteadyState {
        peaks,
        entry_state: Vec::new(),
        contraction_factor: 0.0,
        contraction_factor_is_upper_bound: false,
        units_to_settle: 0,
        steps_per_unit: (steps as f64 * unit / travel).round() as usize,
        time_step_s: dt,
        history,
        record: CabinRecord {
            dt_s: dt,
            periodic: false,
            ..CabinRecord::default()
        },
    })
}

/// The step and the step count over the travel: the fastest rate the load varies with (the
/// passage of the highest mode's shape, λ_N v/L, and a spread load's v/ℓ) at `TRAIN_RATE_DT`
/// or the analysis's finer max ω·Δt; the highest mode sampled at the analysis's
/// `max_mode_omega_dt` for the peaks' interpolation; at least `MIN_STEPS_PER_UNIT` a unit (or
/// the analysis's explicit steps).
fn time_grid(
    basis: &crate::physics::guideway::ModalBasis,
    train: &ForceTrain,
    v: f64,
    travel: f64,
    analysis: &Analysis,
) -> Result<(f64, usize)> {
    let unit = basis.unit_length_m();
    // The load's rates set the hold's error; the modes themselves are propagated exactly and
    // need only be sampled finely enough for the peaks' interpolation.
    let wn = basis.modes.last().map_or(0.0, |m| m.omega_rad_s);
    let lambda_n = basis.modes.last().map_or(0.0, |m| m.shape.lambda());
    let mut load_rate = lambda_n / basis.span_m * v;
    if train.load_length_m > 0.0 {
        load_rate = load_rate.max(v / train.load_length_m);
    }
    let r = &analysis.resolution;
    let per_unit = StepRule {
        rates: &[
            (load_rate, r.max_omega_dt.min(TRAIN_RATE_DT)),
            (wn, r.max_mode_omega_dt),
        ],
        floor: MIN_STEPS_PER_UNIT,
        multiple_of: 1,
    }
    .steps(unit / v, r.steps_per_unit);
    let steps = (per_unit as f64 * travel / unit).ceil() as usize;
    let limit = MAX_SAMPLES_PER_UNIT / (basis.len() + 1);
    let steps = within_limit(steps, limit, per_unit as f64 * v / unit, travel / v)?;
    Ok((travel / v / steps as f64, steps))
}
