//! A maglev train's recorded run, its vehicle signals and their peaks, shared by the steady
//! state and the run from rest (docs/model.md §12).

use std::ops::Range;

use super::coupled::{Coupled, FrameOutputs, Lawson4};
use crate::physics::regime::Analysis;
use crate::physics::regime::peaks::{ModalSeries, deflection_peaks};
use crate::physics::response::{CabinRecord, History, Peaks, refined_abs_max, refined_max};
use crate::physics::vehicle::MaglevTrain;

/// A run's samples k = 0..=steps.
pub(super) struct Run {
    /// The vehicle's state [y, ẏ] at every sample, 2·nd each.
    pub(super) vehicle: Vec<f64>,
    /// ÿ at every sample, nd each.
    acc: Vec<f64>,
    /// Every slot's q at every sample, ng each.
    pub(super) q: Vec<f64>,
    /// Each frame's ū, ū̇ and force at every sample, frames each.
    u: Vec<f64>,
    ud: Vec<f64>,
    force: Vec<f64>,
    /// At every joint sample (a multiple of the steps a unit), the right limits of ÿ, ū, ū̇
    /// and the force, which the window starting there begins with (the main arrays hold the
    /// left limits, which end the window before).
    joint_steps: usize,
    joint: Vec<(Vec<f64>, FrameOutputs)>,
}

/// Steps `x` over `steps` steps of `dt` from t = 0 (forcing 1) and records every sample, with
/// both limits at every `per_unit`-th (where the first magnet's front is on a joint).
pub(super) fn record_run(
    cp: &Coupled<'_>,
    rk: &mut Lawson4,
    x: &mut [f64],
    dt: f64,
    steps: usize,
    per_unit: usize,
) -> Run {
    let (d, nd, ng, nf) = (cp.dim(), cp.nd(), cp.ng(), cp.frames());
    let samples = steps + 1;
    let mut p = Run {
        vehicle: Vec::with_capacity(samples * 2 * nd),
        acc: Vec::with_capacity(samples * nd),
        q: Vec::with_capacity(samples * ng),
        u: Vec::with_capacity(samples * nf),
        ud: Vec::with_capacity(samples * nf),
        force: Vec::with_capacity(samples * nf),
        joint_steps: per_unit,
        joint: Vec::new(),
    };
    let outputs = || FrameOutputs {
        u: vec![0.0; nf],
        ud: vec![0.0; nf],
        force: vec![0.0; nf],
    };
    let mut out = outputs();
    let mut dx = vec![0.0; d];
    let eps = cp.joint_eps_m();
    for k in 0..=steps {
        let s = cp.v * k as f64 * dt;
        if k == 0 {
            cp.shapes_at(eps, &mut rk.sh[0]);
        }
        // The left limit (at k = 0 there is none: the right one stands for it).
        cp.rhs(&rk.sh[0], x, &[1.0], &mut dx, &mut rk.work, Some(&mut out));
        if k % per_unit == 0 {
            if k > 0 {
                cp.shapes_at(s + eps, &mut rk.sh[0]);
            }
            let mut right = outputs();
            let mut rdx = vec![0.0; d];
            cp.rhs(
                &rk.sh[0],
                x,
                &[1.0],
                &mut rdx,
                &mut rk.work,
                Some(&mut right),
            );
            p.joint.push((rdx[nd..2 * nd].to_vec(), right));
        }
        p.vehicle.extend_from_slice(&x[..2 * nd]);
        p.acc.extend_from_slice(&dx[nd..2 * nd]);
        p.q.extend_from_slice(&x[2 * nd..2 * nd + ng]);
        p.u.extend_from_slice(&out.u);
        p.ud.extend_from_slice(&out.ud);
        p.force.extend_from_slice(&out.force);
        if k < steps {
            rk.step(cp, k as f64 * dt, dt, x, &[1.0]);
        }
    }
    p
}

/// The vehicle's signals over a window of samples: per frame, its acceleration, gap change,
/// force, ū and ū̇; per support, its stroke; the cabin floor at each car's nose, centre and
/// tail (bounce plus pitch).
pub(super) struct VehicleSeries {
    t: Vec<f64>,
    frame_acc: Vec<Vec<f64>>,
    gap: Vec<Vec<f64>>,
    force: Vec<Vec<f64>>,
    stroke: Vec<Vec<f64>>,
    u: Vec<Vec<f64>>,
    ud: Vec<Vec<f64>>,
    /// (car, lever arm m, acceleration).
    cabin: Vec<(usize, f64, Vec<f64>)>,
}

impl VehicleSeries {
    /// The signals over samples `window` of `run` (each sample dt apart).
    pub(super) fn new(
        cp: &Coupled<'_>,
        train: &MaglevTrain,
        run: &Run,
        window: Range<usize>,
        dt: f64,
    ) -> Self {
        let (nd, nf, dofs) = (cp.nd(), cp.frames(), cp.car.dofs);
        // A window that starts on a joint starts with its right limits.
        let (k0, j0) = (window.start, window.start / run.joint_steps);
        let joint = (k0 % run.joint_steps == 0).then(|| &run.joint[j0]);
        let frame =
            |k: usize, f: usize, pick: fn(&FrameOutputs) -> &Vec<f64>, all: &[f64]| match joint {
                Some((_, o)) if k == k0 => pick(o)[f],
                _ => all[k * nf + f],
            };
        let u = |k: usize, f: usize| frame(k, f, |o| &o.u, &run.u);
        let at = |k: usize, i: usize| run.vehicle[k * 2 * nd + i];
        let acc = |k: usize, i: usize| match joint {
            Some((a, _)) if k == k0 => a[i],
            _ => run.acc[k * nd + i],
        };
        let series = |f: &dyn Fn(usize) -> f64| window.clone().map(f).collect::<Vec<f64>>();
        let per_frame = |f: &dyn Fn(usize, usize) -> f64| -> Vec<Vec<f64>> {
            (0..nf).map(|i| series(&|k| f(i, k))).collect()
        };
        let cabin_at = |c: usize, e: f64, k: usize, get: &dyn Fn(usize, usize) -> f64| {
            let base = c * dofs + cp.frames_per_car;
            get(k, base)
                + if cp.car.pitch {
                    e * get(k, base + 1)
                } else {
                    0.0
                }
        };
        let half = 0.5 * train.car_length_m;
        VehicleSeries {
            t: series(&|k| (k - window.start) as f64 * dt),
            frame_acc: per_frame(&|f, k| acc(k, cp.frame_dof(f))),
            gap: per_frame(&|f, k| at(k, cp.frame_dof(f)) + u(k, f)),
            force: per_frame(&|f, k| frame(k, f, |o| &o.force, &run.force)),
            u: per_frame(&|f, k| u(k, f)),
            ud: per_frame(&|f, k| frame(k, f, |o| &o.ud, &run.ud)),
            stroke: per_frame(&|f, k| {
                let (c, i) = (f / cp.frames_per_car, f % cp.frames_per_car);
                cabin_at(c, cp.car.lever_m[i], k, &at) - at(k, cp.frame_dof(f))
            }),
            cabin: (0..cp.cars)
                .flat_map(|c| [half, 0.0, -half].map(|e| (c, e)))
                .map(|(c, e)| (c, e, series(&|k| cabin_at(c, e, k, &acc))))
                .collect(),
        }
    }

    /// The cabin point of the largest r.m.s. acceleration over the window (less its last
    /// sample, which a periodic record repeats).
    pub(super) fn worst_cabin(&self) -> usize {
        let rms = |s: &[f64]| s[..s.len() - 1].iter().map(|x| x * x).sum::<f64>();
        (0..self.cabin.len())
            .max_by(|&a, &b| rms(&self.cabin[a].2).total_cmp(&rms(&self.cabin[b].2)))
            .unwrap_or(0)
    }

    /// The vehicle peaks over the window, the largest over all cars and frames, with the
    /// deflection peaks of the unit's `modal` history.
    fn peaks(&self, cp: &Coupled<'_>, dp: &super::super::peaks::DeflectionPeaks) -> Peaks {
        let t = &self.t;
        let abs_max =
            |xs: &[Vec<f64>]| xs.iter().map(|s| refined_abs_max(t, s)).fold(0.0, f64::max);
        let f_max = self
            .force
            .iter()
            .map(|s| refined_max(t, s).0)
            .fold(f64::NEG_INFINITY, f64::max);
        let f_min = self
            .force
            .iter()
            .map(|s| -refined_max(t, &s.iter().map(|x| -x).collect::<Vec<_>>()).0)
            .fold(f64::INFINITY, f64::min);
        let cabin: Vec<Vec<f64>> = self.cabin.iter().map(|c| c.2.clone()).collect();
        Peaks {
            primary_acc_max_m_s2: Some(abs_max(&self.frame_acc)),
            secondary_acc_max_m_s2: Some(abs_max(&cabin)),
            primary_stroke_max_m: Some(abs_max(&self.gap)),
            secondary_stroke_max_m: Some(abs_max(&self.stroke)),
            ..dp.to_peaks(cp.v, cp.basis.span_m, f_max, f_min)
        }
    }

    /// The frame of cabin point `c`'s car nearest to it.
    fn frame_under(&self, cp: &Coupled<'_>, c: usize) -> usize {
        let (car, e, _) = self.cabin[c];
        car * cp.frames_per_car
            + (0..cp.frames_per_car)
                .min_by(|&a, &b| {
                    let da = (cp.car.lever_m[a] - e).abs();
                    let db = (cp.car.lever_m[b] - e).abs();
                    da.total_cmp(&db)
                })
                .unwrap_or(0)
    }
}

/// What one unit's window gives: its peaks, the cabin record and (if kept) the histories.
pub(super) struct UnitSummary {
    pub(super) peaks: Peaks,
    pub(super) record: CabinRecord,
    pub(super) history: Option<History>,
}

/// Peaks, cabin record and histories of one unit: the vehicle over `vs` (its last sample is
/// the next window's first, and the record leaves it out), the unit's deflection over
/// `modal`. The record and histories follow cabin point `cabin` (`VehicleSeries::worst_cabin`)
/// and the frame nearest to it.
pub(super) fn summarise(
    cp: &Coupled<'_>,
    vs: &VehicleSeries,
    modal: &ModalSeries<'_>,
    cabin: usize,
    dt: f64,
    periodic: bool,
    analysis: &Analysis,
) -> UnitSummary {
    let dp = deflection_peaks(modal, analysis.stations_per_span);
    let peaks = vs.peaks(cp, &dp);
    let frame = vs.frame_under(cp, cabin);
    let cabin_acc = &vs.cabin[cabin].2;
    let n = cabin_acc.len() - 1;
    let record = CabinRecord {
        dt_s: dt,
        periodic,
        secondary_acc_m_s2: cabin_acc[..n].to_vec(),
        primary_acc_m_s2: vs.frame_acc[frame][..n].to_vec(),
        secondary_stroke_m: vs.stroke[frame][..n].to_vec(),
        primary_stroke_m: vs.gap[frame][..n].to_vec(),
    };
    let history = analysis.keep_history.then(|| {
        let t_s = modal.times().to_vec();
        History {
            envelope: modal.envelope(analysis.stations_per_span),
            xi_v: t_s.iter().map(|t| cp.v * t / cp.basis.span_m).collect(),
            t_s,
            midspan_deflection_m: dp.mid1.clone(),
            second_midspan_deflection_m: dp.mid2.clone(),
            crossing_samples: n + 1,
            contact_deflection_m: vs.u[frame].clone(),
            contact_velocity_m_s: vs.ud[frame].clone(),
            primary_acc_m_s2: vs.frame_acc[frame].clone(),
            secondary_acc_m_s2: cabin_acc.clone(),
            contact_force_n: vs.force[frame].clone(),
            primary_stroke_m: vs.gap[frame].clone(),
            secondary_stroke_m: vs.stroke[frame].clone(),
        }
    });
    UnitSummary {
        peaks,
        record,
        history,
    }
}
