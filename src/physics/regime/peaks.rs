//! From a crossing's columns to peaks and histories: combine the columns with their
//! coefficients, continue the unit's free vibration after the load has left, and read the
//! peaks off the samples (refined by interpolation, `response::refined_max`).

use crate::physics::crossing::{ColumnRecords, Crossing, channel};
use crate::physics::guideway::ModalBasis;
use crate::physics::response::{
    CabinRecord, DeflectionEnvelope, History, Peaks, refined_abs_max, refined_max,
};
use crate::physics::vehicle::VehicleKind;

use super::analysis::Analysis;

/// The combined modal coordinates q[s * n + j] over the crossing and the free vibration after
/// it, with their sample times.
pub(super) struct ModalSeries<'a> {
    basis: &'a ModalBasis,
    n: usize,
    q: Vec<f64>,
    t_s: Vec<f64>,
}

impl<'a> ModalSeries<'a> {
    /// From modal coordinates q[s * n + j] at times t_s.
    pub(super) fn new(basis: &'a ModalBasis, q: Vec<f64>, t_s: Vec<f64>) -> Self {
        ModalSeries {
            n: basis.len(),
            basis,
            q,
            t_s,
        }
    }

    /// The sample times.
    pub(super) fn times(&self) -> &[f64] {
        &self.t_s
    }

    fn samples(&self) -> usize {
        self.t_s.len()
    }

    /// ψ(x) for every mode.
    fn shapes_at(&self, x: f64) -> Vec<f64> {
        let mut psi = vec![0.0; self.n];
        self.basis.shapes_at(x, &mut psi);
        psi
    }

    /// w(x, t_s) = Σ ψ_j(x) q_j(t_s) for shapes ψ evaluated at x.
    fn deflection(&self, psi: &[f64], s: usize) -> f64 {
        let qs = &self.q[s * self.n..(s + 1) * self.n];
        let mut w = 0.0;
        for j in 0..self.n {
            w += psi[j] * qs[j];
        }
        w
    }

    /// The envelope over every sample at stations every L_k/`stations_per_span` of each
    /// span, both ends included.
    pub(super) fn envelope(&self, stations_per_span: usize) -> DeflectionEnvelope {
        let bounds = self.basis.span_bounds_m();
        let st = stations_per_span.max(1);
        let x_m: Vec<f64> = std::iter::once(0.0)
            .chain(
                bounds
                    .iter()
                    .flat_map(|&(a, b)| (1..=st).map(move |j| a + (b - a) * j as f64 / st as f64)),
            )
            .collect();
        let (mut max_m, mut min_m) = (Vec::with_capacity(x_m.len()), Vec::new());
        for &x in &x_m {
            let psi = self.shapes_at(x);
            let (lo, hi) = (0..self.samples())
                .map(|s| self.deflection(&psi, s))
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), w| {
                    (lo.min(w), hi.max(w))
                });
            max_m.push(hi);
            min_m.push(lo);
        }
        DeflectionEnvelope { x_m, max_m, min_m }
    }

    /// The deflection at x on every sample.
    fn series_at(&self, x: f64) -> Vec<f64> {
        let psi = self.shapes_at(x);
        (0..self.samples())
            .map(|s| self.deflection(&psi, s))
            .collect()
    }
}

/// The deflection peaks of a modal series: each midspan's largest (value, time), the largest
/// anywhere, and the first two midspans' histories.
pub(super) struct DeflectionPeaks {
    pub at_mid: Vec<(f64, f64)>,
    pub deflection_max: f64,
    pub mid1: Vec<f64>,
    pub mid2: Vec<f64>,
}

impl DeflectionPeaks {
    /// The deflection half of `Peaks` for a load front moving at `v_m_s` over spans whose first
    /// is `span_m` long (positions ξ_v = vt/L), with the contact forces given; the vehicle's
    /// fields are left empty for the caller.
    pub(super) fn to_peaks(
        &self,
        v_m_s: f64,
        span_m: f64,
        force_max_n: f64,
        force_min_n: f64,
    ) -> Peaks {
        let (m1, t1) = self.at_mid[0];
        let second = self.at_mid.get(1).copied();
        Peaks {
            midspan_deflection_max_m: m1,
            t_at_midspan_max_s: t1,
            xi_at_midspan_max: v_m_s * t1 / span_m,
            second_midspan_deflection_max_m: second.map(|s| s.0),
            t_at_second_midspan_max_s: second.map(|s| s.1),
            xi_at_second_midspan_max: second.map(|s| v_m_s * s.1 / span_m),
            deflection_max_m: self.deflection_max,
            span_midspan_deflection_max_m: self.at_mid.iter().map(|m| m.0).collect(),
            primary_acc_max_m_s2: None,
            secondary_acc_max_m_s2: None,
            contact_force_max_n: force_max_n,
            contact_force_min_n: force_min_n,
            primary_stroke_max_m: None,
            secondary_stroke_max_m: None,
        }
    }
}

/// Every span's midspan peak (refined by interpolation) and the largest deflection anywhere
/// (`beam_wide_maximum`, never below a midspan's).
pub(super) fn deflection_peaks(
    modal: &ModalSeries<'_>,
    stations_per_span: usize,
) -> DeflectionPeaks {
    let mid: Vec<Vec<f64>> = modal
        .basis
        .midspans_m()
        .iter()
        .map(|&x| modal.series_at(x))
        .collect();
    let at_mid: Vec<(f64, f64)> = mid.iter().map(|w| refined_max(&modal.t_s, w)).collect();
    let deflection_max = at_mid
        .iter()
        .fold(beam_wide_maximum(modal, stations_per_span), |a, m| {
            a.max(m.0)
        });
    let mut mid = mid.into_iter();
    DeflectionPeaks {
        at_mid,
        deflection_max,
        mid1: mid.next().unwrap_or_default(),
        mid2: mid.next().unwrap_or_default(),
    }
}

/// What one crossing's columns, combined, come to.
pub(super) struct Summary {
    /// Its peaks.
    pub peaks: Peaks,
    /// Its histories, if asked for.
    pub history: Option<History>,
    /// The vehicle's signals on the crossing's time grid.
    pub record: CabinRecord,
}

/// Combines the columns with `coef`, continues the unit's free vibration for one more unit
/// length of load travel, and extracts peaks (and histories).
pub(super) fn summarise(
    basis: &ModalBasis,
    cr: &Crossing<'_>,
    rec: &ColumnRecords,
    coef: &[f64],
    analysis: &Analysis,
) -> Summary {
    let samples = rec.t_s.len();
    let combined = combine_outputs(rec, coef);
    let series = |k: usize| -> Vec<f64> {
        combined
            .chunks_exact(channel::COUNT)
            .map(|row| row[k])
            .collect()
    };
    let modal = modal_series(basis, cr, rec, coef);

    let span = basis.span_m;
    let v = cr.speed_m_s;
    let dp = deflection_peaks(&modal, analysis.stations_per_span);

    let kind = cr.ss.kind;
    let force = series(channel::FORCE);
    let acc_p = series(channel::ACC_P);
    let acc_s = series(channel::ACC_S);
    let stroke_p = series(channel::STROKE_P);
    let stroke_s = series(channel::STROKE_S);
    let t = &rec.t_s;
    let (f_max, _) = refined_max(t, &force);
    let neg_force: Vec<f64> = force.iter().map(|f| -f).collect();
    let f_min = -refined_max(t, &neg_force).0;
    let two_stage = kind == VehicleKind::TwoStage;
    let has_vehicle = kind != VehicleKind::MovingForce;

    let peaks = Peaks {
        primary_acc_max_m_s2: two_stage.then(|| refined_abs_max(t, &acc_p)),
        secondary_acc_max_m_s2: has_vehicle.then(|| refined_abs_max(t, &acc_s)),
        primary_stroke_max_m: has_vehicle.then(|| refined_abs_max(t, &stroke_p)),
        secondary_stroke_max_m: two_stage.then(|| refined_abs_max(t, &stroke_s)),
        ..dp.to_peaks(v, span, f_max, f_min)
    };
    let record = cabin_record(t, cr.dt_s, [&acc_s, &acc_p, &stroke_s, &stroke_p]);
    let history = analysis.keep_history.then(|| History {
        xi_v: modal.t_s.iter().map(|t| v * t / span).collect(),
        t_s: modal.t_s.clone(),
        midspan_deflection_m: dp.mid1,
        second_midspan_deflection_m: dp.mid2,
        crossing_samples: samples,
        contact_deflection_m: series(channel::CONTACT),
        contact_velocity_m_s: series(channel::CONTACT_VEL),
        primary_acc_m_s2: acc_p,
        secondary_acc_m_s2: acc_s,
        contact_force_n: force,
        primary_stroke_m: stroke_p,
        secondary_stroke_m: stroke_s,
        envelope: modal.envelope(analysis.stations_per_span),
    });
    Summary {
        peaks,
        history,
        record,
    }
}

/// The crossing's vehicle signals on its uniform grid t = k dt, k = 0..steps: a joint's
/// sample arriving before its step (the first of two at the same time) and the exit sample
/// (the next crossing's first) are left out.
fn cabin_record(t: &[f64], dt_s: f64, series: [&[f64]; 4]) -> CabinRecord {
    let n = t.len();
    let keep: Vec<usize> = (0..n.saturating_sub(1))
        .filter(|&i| t[i + 1] != t[i])
        .collect();
    let pick = |x: &[f64]| keep.iter().map(|&i| x[i]).collect::<Vec<f64>>();
    CabinRecord {
        dt_s,
        periodic: false,
        secondary_acc_m_s2: pick(series[0]),
        primary_acc_m_s2: pick(series[1]),
        secondary_stroke_m: pick(series[2]),
        primary_stroke_m: pick(series[3]),
    }
}

/// The vehicle-side outputs combined in one pass over the records: combined[s * COUNT + k].
fn combine_outputs(rec: &ColumnRecords, coef: &[f64]) -> Vec<f64> {
    let cols = rec.columns;
    let mut combined = vec![0.0; rec.t_s.len() * channel::COUNT];
    for (dst, src) in combined
        .chunks_exact_mut(channel::COUNT)
        .zip(rec.outputs.chunks_exact(cols * channel::COUNT))
    {
        for (col, &a) in src.chunks_exact(channel::COUNT).zip(coef) {
            for k in 0..channel::COUNT {
                dst[k] += a * col[k];
            }
        }
    }
    combined
}

/// The modal coordinates along the crossing, combined, then the free vibration after the exit
/// for as many steps again (exact modal propagator over the same step).
fn modal_series<'a>(
    basis: &'a ModalBasis,
    cr: &Crossing<'_>,
    rec: &ColumnRecords,
    coef: &[f64],
) -> ModalSeries<'a> {
    let cols = rec.columns;
    let n = rec.modes;
    let samples = rec.t_s.len();
    let mut q = vec![0.0; samples * n];
    for s in 0..samples {
        for c in 0..cols {
            let src = &rec.q[(s * cols + c) * n..][..n];
            for j in 0..n {
                q[s * n + j] += coef[c] * src[j];
            }
        }
    }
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
    ModalSeries {
        basis,
        n,
        q,
        t_s: t_all,
    }
}

/// The largest deflection anywhere on the unit over the samples.
///
/// First the best (station, sample) over stations every L/`stations_per_span` on every 4th
/// sample. From there, the spatial maximum E(t) = max_x w(x, t) at a sample, by Newton on
/// ∂w/∂x = 0 with the analytic ψ', ψ'' (kept within the span), then a climb along the samples
/// to the largest E and the quartic through E around it. The climb is needed because the
/// spatial maximum moves with the load: E peaks away from the time at which the best station
/// does, by more samples the finer the grid.
fn beam_wide_maximum(modal: &ModalSeries<'_>, stations_per_span: usize) -> f64 {
    let basis = modal.basis;
    let n = modal.n;
    let span = basis.span_m;
    let total = modal.samples();
    let st = stations_per_span;
    // Stations every L_k/st on each span k, in ξ = x/L; each remembers its span's bounds.
    let bounds: Vec<(f64, f64)> = basis
        .span_bounds_m()
        .iter()
        .map(|(a, b)| (a / span, b / span))
        .collect();
    let (stations, station_span): (Vec<f64>, Vec<usize>) = bounds
        .iter()
        .enumerate()
        .flat_map(|(k, &(a, b))| {
            (1..st).map(move |j| ((a + (b - a) * j as f64 / st as f64) * span, k))
        })
        .unzip();
    let station_shapes: Vec<Vec<f64>> = stations.iter().map(|&x| modal.shapes_at(x)).collect();
    let coarse = 4;
    let (mut best_k, mut best_s, mut best_w) = (0, 0, f64::NEG_INFINITY);
    for s in (0..total).step_by(coarse) {
        for (k, psi) in station_shapes.iter().enumerate() {
            let w = modal.deflection(psi, s);
            if w > best_w {
                (best_k, best_s, best_w) = (k, s, w);
            }
        }
    }
    let (span_lo, span_hi) = bounds[station_span[best_k]];
    let envelope_at = |s: usize, xi0: f64| -> (f64, f64) {
        let qs = &modal.q[s * n..(s + 1) * n];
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
            let next = (xi - d1 / d2).clamp(span_lo, span_hi);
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
    refined_max(&modal.t_s[lo..hi], &envelope).0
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
