//! Regimes: the periodic steady state over identical units (§3.1), found directly as the
//! fixed point of the unit-to-unit map, and the transient crossing of N units from rest.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result, invalid};
use crate::physics::System;
use crate::physics::beam::ModalBasis;
use crate::physics::crossing::{
    ColumnRecords, ColumnStart, ContactVelocity, Coupling, Crossing, Resolution, out,
    unit_vehicle_state,
};
use crate::physics::response::{History, Peaks, refined_abs_max, refined_max};
use crate::physics::vehicle::{VehicleKind, VehicleState};

/// How a case is analysed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Analysis {
    pub coupling: Coupling,
    pub contact_velocity: ContactVelocity,
    pub resolution: Resolution,
    /// Deflection stations per span for `deflection_max_m` (at least 2).
    pub stations_per_span: usize,
    /// Keep time histories.
    pub keep_history: bool,
}

impl Default for Analysis {
    fn default() -> Self {
        Analysis {
            coupling: Coupling::Coupled,
            contact_velocity: ContactVelocity::Total,
            resolution: Resolution::default(),
            stations_per_span: 20,
            keep_history: false,
        }
    }
}

impl Analysis {
    pub fn with_coupling(mut self, coupling: Coupling) -> Self {
        self.coupling = coupling;
        self
    }
    pub fn with_history(mut self) -> Self {
        self.keep_history = true;
        self
    }
    pub fn with_resolution(mut self, resolution: Resolution) -> Self {
        self.resolution = resolution;
        self
    }
    pub fn with_contact_velocity(mut self, cv: ContactVelocity) -> Self {
        self.contact_velocity = cv;
        self
    }
}

/// The periodic steady crossing.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SteadyState {
    pub peaks: Peaks,
    /// Vehicle state on entering every unit (before any profile step at the joint).
    pub entry_state: Vec<f64>,
    /// Spectral radius of the unit-to-unit map: the factor by which a disturbance of the
    /// entry state shrinks per unit crossed.
    pub contraction_factor: f64,
    /// Units a vehicle entering the first unit in static equilibrium needs before its entry
    /// state is within 1e-4 of the steady one (displacements in y_m, velocities in y_m ω_1).
    pub units_to_settle: usize,
    pub steps_per_unit: usize,
    pub time_step_s: f64,
    pub history: Option<History>,
}

/// The crossing of N units from rest.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FromRest {
    /// Peaks on each unit in turn.
    pub per_unit: Vec<Peaks>,
    /// Vehicle state entering each unit, and leaving the last (N + 1 entries).
    pub entry_states: Vec<Vec<f64>>,
    pub steps_per_unit: usize,
    pub time_step_s: f64,
    /// Histories on the last unit.
    pub history: Option<History>,
}

/// The scale of each vehicle state for convergence tests: y_m for displacements, y_m ω_1 for
/// velocities.
fn state_scales(system: &System) -> [f64; 4] {
    let ym = system.reference_deflection_m();
    let w1 = system.guideway.first_omega_rad_s();
    [ym, ym * w1, ym, ym * w1]
}

struct Prepared {
    basis: ModalBasis,
    ss: crate::physics::vehicle::VehicleStateSpace,
}

fn prepare(system: &System, speed_m_s: f64, analysis: &Analysis) -> Result<Prepared> {
    system.validate()?;
    if !(speed_m_s.is_finite() && speed_m_s > 0.0) {
        return Err(invalid("speed_m_s", speed_m_s, "a finite number > 0"));
    }
    if analysis.stations_per_span < 2 {
        return Err(invalid(
            "stations_per_span",
            analysis.stations_per_span,
            "at least 2",
        ));
    }
    Ok(Prepared {
        basis: system.guideway.modal_basis()?,
        ss: system.vehicle.state_space(),
    })
}

fn crossing<'a>(
    p: &'a Prepared,
    system: &System,
    speed: f64,
    a: &Analysis,
) -> Result<Crossing<'a>> {
    Crossing::new(
        &p.basis,
        &p.ss,
        system.irregularity.as_deref(),
        a.coupling,
        a.contact_velocity,
        speed,
        &a.resolution,
    )
}

/// Finds the periodic steady state directly: integrate the particular and the homogeneous
/// columns once, solve (I − A) z* = b for the entry state, and combine the columns.
pub fn steady_state(system: &System, speed_m_s: f64, analysis: &Analysis) -> Result<SteadyState> {
    let p = prepare(system, speed_m_s, analysis)?;
    let cr = crossing(&p, system, speed_m_s, analysis)?;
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
    let (z_star, rho) = if nz == 0 {
        (DVector::zeros(0), 0.0)
    } else {
        let b = DVector::from_fn(nz, |i, _| rec.exit_vehicle[0][i]);
        let rho = a
            .clone()
            .complex_eigenvalues()
            .iter()
            .map(|e| e.norm())
            .fold(0.0, f64::max);
        if !rho.is_finite() {
            return Err(Error::Numerical(
                "the unit-to-unit map is not finite".into(),
            ));
        }
        if rho >= 1.0 - 1e-9 {
            return Err(Error::NoSteadyState {
                spectral_radius: rho,
            });
        }
        let i_minus_a = DMatrix::identity(nz, nz) - &a;
        let z = i_minus_a
            .lu()
            .solve(&b)
            .ok_or_else(|| Error::Numerical("I − A is singular".into()))?;
        (z, rho)
    };
    let mut coef = vec![1.0];
    coef.extend(z_star.iter().copied());

    // Units from rest until the entry state is within 1e-4 (scaled) of z*: e_{k+1} = A e_k.
    let units_to_settle = if nz == 0 {
        0
    } else {
        let scales = state_scales(system);
        let mut e = -z_star.clone();
        let mut k = 0;
        while (0..nz)
            .map(|i| (e[i] / scales[i]).abs())
            .fold(0.0, f64::max)
            > 1e-4
            && k < 1_000_000
        {
            e = &a * e;
            k += 1;
        }
        k
    };

    let (peaks, history) = summarise(&p.basis, &cr, &rec, &coef, analysis);
    Ok(SteadyState {
        peaks,
        entry_state: z_star.iter().copied().collect(),
        contraction_factor: rho,
        units_to_settle,
        steps_per_unit: cr.steps,
        time_step_s: cr.dt_s,
        history,
    })
}

/// The vehicle enters the first unit in static equilibrium on a level approach and crosses
/// `units` identical units, each at rest when reached.
pub fn from_rest(
    system: &System,
    speed_m_s: f64,
    units: usize,
    analysis: &Analysis,
) -> Result<FromRest> {
    if units == 0 || units > 100_000 {
        return Err(invalid("units", units, "a whole number from 1 to 100000"));
    }
    let p = prepare(system, speed_m_s, analysis)?;
    let cr = crossing(&p, system, speed_m_s, analysis)?;
    let mut z = VehicleState::zeros();
    let mut per_unit = Vec::with_capacity(units);
    let mut entry_states = vec![z.as_slice()[..p.ss.states].to_vec()];
    let mut rec = ColumnRecords::default();
    let mut history = None;
    for unit in 0..units {
        march_crossing(&cr, system, unit, z, &mut rec);
        let last = unit + 1 == units;
        let a = Analysis {
            keep_history: analysis.keep_history && last,
            ..analysis.clone()
        };
        let (peaks, h) = summarise(&p.basis, &cr, &rec, &[1.0], &a);
        per_unit.push(peaks);
        if last {
            history = h;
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
    })
}

/// Crossing number `unit` (from 0) of a march from rest: the vehicle meets the profile's first
/// step from a level approach, and the joint step of the previous unit thereafter.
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
            .map_or(0.0, |i| i.at(0.0, system.guideway.span_m).0)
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

/// Combines the columns with `coef`, continues the unit's free vibration for one more unit
/// length of load travel, and extracts peaks (and histories).
fn summarise(
    basis: &ModalBasis,
    cr: &Crossing<'_>,
    rec: &ColumnRecords,
    coef: &[f64],
    analysis: &Analysis,
) -> (Peaks, Option<History>) {
    let cols = rec.columns;
    let n = rec.modes;
    let samples = rec.t_s.len();
    // The outputs combined in one pass over the records: combined[s * COUNT + k].
    let mut combined = vec![0.0; samples * out::COUNT];
    for (dst, src) in combined
        .chunks_exact_mut(out::COUNT)
        .zip(rec.outputs.chunks_exact(cols * out::COUNT))
    {
        for (col, &a) in src.chunks_exact(out::COUNT).zip(coef) {
            for k in 0..out::COUNT {
                dst[k] += a * col[k];
            }
        }
    }
    let series = |k: usize| -> Vec<f64> {
        combined
            .chunks_exact(out::COUNT)
            .map(|row| row[k])
            .collect()
    };

    // Modal coordinates along the crossing, combined.
    let mut q = vec![0.0; samples * n];
    for s in 0..samples {
        for c in 0..cols {
            let src = &rec.q[(s * cols + c) * n..][..n];
            for j in 0..n {
                q[s * n + j] += coef[c] * src[j];
            }
        }
    }
    // Free vibration after exit: exact modal propagator over the same step.
    let mut state: Vec<f64> = vec![0.0; 2 * n];
    for c in 0..cols {
        for (i, v) in rec.exit_beam[c].iter().enumerate() {
            state[i] += coef[c] * v;
        }
    }
    let dt = cr.dt_s;
    let prop: Vec<[f64; 4]> = basis
        .modes
        .iter()
        .map(|m| free_propagator(m.omega_rad_s, m.damping_ratio, dt))
        .collect();
    let t_exit = *rec.t_s.last().unwrap_or(&0.0);
    let free_steps = cr.steps;
    let mut t_all = rec.t_s.clone();
    t_all.reserve(free_steps);
    for k in 1..=free_steps {
        for j in 0..n {
            let (x, v) = (state[j], state[n + j]);
            let p = prop[j];
            state[j] = p[0] * x + p[1] * v;
            state[n + j] = p[2] * x + p[3] * v;
        }
        q.extend_from_slice(&state[..n]);
        t_all.push(t_exit + k as f64 * dt);
    }
    let total = t_all.len();

    // Midspan deflections on every sample.
    let span = basis.span_m;
    let spans = basis.layout.spans();
    // ψ(x) at the two midspans and at the scan stations, evaluated once.
    let st = analysis.stations_per_span;
    let stations: Vec<f64> = (0..spans)
        .flat_map(|sp| (1..st).map(move |j| (sp as f64 + j as f64 / st as f64) * span))
        .collect();
    let shapes_at = |x: f64| {
        let mut psi = vec![0.0; n];
        basis.shapes_at(x, &mut psi);
        psi
    };
    let dot = |psi: &[f64], s: usize| -> f64 {
        let qs = &q[s * n..(s + 1) * n];
        let mut w = 0.0;
        for j in 0..n {
            w += psi[j] * qs[j];
        }
        w
    };
    let series_at = |x: f64| -> Vec<f64> {
        let psi = shapes_at(x);
        (0..total).map(|s| dot(&psi, s)).collect()
    };
    let mid1 = series_at(0.5 * span);
    let mid2 = if spans == 2 {
        series_at(1.5 * span)
    } else {
        Vec::new()
    };
    let v = cr.speed_m_s;
    let (m1, t1) = refined_max(&t_all, &mid1);
    let second = (spans == 2).then(|| refined_max(&t_all, &mid2));

    // The largest deflection anywhere: first the best (station, sample) over stations every
    // L/st on every 4th sample.
    let station_shapes: Vec<Vec<f64>> = stations.iter().map(|&x| shapes_at(x)).collect();
    let coarse = 4;
    let (mut best_k, mut best_s, mut best_w) = (0, 0, f64::NEG_INFINITY);
    for s in (0..total).step_by(coarse) {
        for (k, psi) in station_shapes.iter().enumerate() {
            let w = dot(psi, s);
            if w > best_w {
                (best_k, best_s, best_w) = (k, s, w);
            }
        }
    }
    // From the best (station, sample): the spatial maximum E(t) = max_x w(x, t) at a sample,
    // by Newton on ∂w/∂x = 0 with the analytic ψ', ψ'' (kept within the span), then a climb
    // along the samples to the largest E and the quartic through E around it. The climb is
    // needed because the spatial maximum moves with the load: E peaks away from the time at
    // which the best station does, by more samples the finer the grid.
    let span_of = (stations[best_k] / span).floor();
    let envelope_at = |s: usize, xi0: f64| -> (f64, f64) {
        let qs = &q[s * n..(s + 1) * n];
        let shape_sum = |xi: f64| -> (f64, f64, f64) {
            basis
                .modes
                .iter()
                .zip(qs)
                .fold((0.0, 0.0, 0.0), |acc, (m, qn)| {
                    let (p, dp, ddp) = m.shape.eval(xi);
                    let a = m.amplitude * qn;
                    (acc.0 + a * p, acc.1 + a * dp, acc.2 + a * ddp)
                })
        };
        let mut xi = xi0;
        for _ in 0..8 {
            let (_, d1, d2) = shape_sum(xi);
            if d2 >= 0.0 {
                break;
            }
            let next = (xi - d1 / d2).clamp(span_of, span_of + 1.0);
            let done = (next - xi).abs() < 1e-12;
            xi = next;
            if done {
                break;
            }
        }
        let (w, w0) = (shape_sum(xi).0, shape_sum(xi0).0);
        if w >= w0 { (w, xi) } else { (w0, xi0) }
    };
    let (mut peak_s, (mut peak_e, mut peak_xi)) =
        (best_s, envelope_at(best_s, stations[best_k] / span));
    for dir in [1isize, -1] {
        let (mut s, mut xi) = (peak_s, peak_xi);
        loop {
            let next = s as isize + dir;
            if next < 0 || next as usize >= total {
                break;
            }
            let (e, x) = envelope_at(next as usize, xi);
            if e <= peak_e {
                break;
            }
            (s, xi) = (next as usize, x);
            (peak_s, peak_e, peak_xi) = (s, e, x);
        }
    }
    let lo = peak_s.saturating_sub(2);
    let hi = (peak_s + 3).min(total);
    let envelope: Vec<f64> = (lo..hi).map(|s| envelope_at(s, peak_xi).0).collect();
    let deflection_max = refined_max(&t_all[lo..hi], &envelope)
        .0
        .max(m1)
        .max(second.map_or(f64::NEG_INFINITY, |s| s.0));

    let kind = cr.ss.kind;
    let force = series(out::FORCE);
    let acc_p = series(out::ACC_P);
    let acc_s = series(out::ACC_S);
    let stroke_p = series(out::STROKE_P);
    let stroke_s = series(out::STROKE_S);
    let t = &rec.t_s;
    let (f_max, _) = refined_max(t, &force);
    let neg_force: Vec<f64> = force.iter().map(|f| -f).collect();
    let f_min = -refined_max(t, &neg_force).0;
    let two_stage = kind == VehicleKind::TwoStage;
    let has_vehicle = kind != VehicleKind::MovingForce;

    let peaks = Peaks {
        midspan_deflection_max_m: m1,
        t_at_midspan_max_s: t1,
        xi_at_midspan_max: v * t1 / span,
        second_midspan_deflection_max_m: second.map(|s| s.0),
        t_at_second_midspan_max_s: second.map(|s| s.1),
        xi_at_second_midspan_max: second.map(|s| v * s.1 / span),
        deflection_max_m: deflection_max,
        primary_acc_max_m_s2: two_stage.then(|| refined_abs_max(t, &acc_p)),
        secondary_acc_max_m_s2: has_vehicle.then(|| refined_abs_max(t, &acc_s)),
        contact_force_max_n: f_max,
        contact_force_min_n: f_min,
        primary_stroke_max_m: has_vehicle.then(|| refined_abs_max(t, &stroke_p)),
        secondary_stroke_max_m: two_stage.then(|| refined_abs_max(t, &stroke_s)),
    };
    let history = analysis.keep_history.then(|| History {
        xi_v: t_all.iter().map(|t| v * t / span).collect(),
        t_s: t_all.clone(),
        midspan_deflection_m: mid1,
        second_midspan_deflection_m: mid2,
        crossing_samples: samples,
        contact_deflection_m: series(out::CONTACT),
        contact_velocity_m_s: series(out::CONTACT_VEL),
        primary_acc_m_s2: acc_p,
        secondary_acc_m_s2: acc_s,
        contact_force_n: force,
        primary_stroke_m: stroke_p,
        secondary_stroke_m: stroke_s,
    });
    (peaks, history)
}

/// Exact state transition over h of x'' + 2ζω x' + ω² x = 0 (0 ≤ ζ < 1):
/// [x, v](t+h) = [[p0, p1], [p2, p3]] [x, v](t).
pub fn free_propagator(omega: f64, zeta: f64, h: f64) -> [f64; 4] {
    let wd = omega * (1.0 - zeta * zeta).sqrt();
    let e = (-zeta * omega * h).exp();
    let (s, c) = (wd * h).sin_cos();
    let zw = zeta * omega;
    [
        e * (c + zw / wd * s),
        e * s / wd,
        -e * omega * omega / wd * s,
        e * (c - zw / wd * s),
    ]
}

/// The time steps per unit `steady_state` and `from_rest` would use for this case.
pub fn time_steps(system: &System, speed_m_s: f64, analysis: &Analysis) -> Result<usize> {
    let p = prepare(system, speed_m_s, analysis)?;
    crate::physics::crossing::steps_per_unit(
        &p.basis,
        &p.ss,
        system.irregularity.as_deref(),
        analysis.coupling,
        speed_m_s,
        &analysis.resolution,
    )
}

/// The report's method (§3.1): cross units from rest, integrating the state only, until the
/// entry state repeats to `tolerance` (displacements in y_m, velocities in y_m ω_1), then take
/// the peaks of one more crossing. Returns the steady peaks and the units crossed. An
/// independent route to the steady state, and the baseline the direct fixed point is
/// benchmarked against.
pub fn march_to_steady(
    system: &System,
    speed_m_s: f64,
    tolerance: f64,
    max_units: usize,
    analysis: &Analysis,
) -> Result<(Peaks, usize)> {
    let p = prepare(system, speed_m_s, analysis)?;
    let cr = crossing(&p, system, speed_m_s, analysis)?;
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
            let (peaks, _) = summarise(&p.basis, &cr, &rec, &[1.0], analysis);
            return Ok((peaks, unit + 2));
        }
    }
    Err(Error::NoSteadyState {
        spectral_radius: f64::NAN,
    })
}
