//! A maglev train's recorded run, its vehicle signals and their peaks, shared by the steady
//! state and the run from rest (docs/model.md §12).

use std::ops::Range;

use super::coupled::{Coupled, FrameOutputs};
use super::stepper::Lawson4;
use crate::physics::regime::analysis::Analysis;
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
    joint: Vec<Side>,
    /// The run's corners (`Coupled::corners_between`) in time order, each between two
    /// samples or on the later one.
    corners: Vec<Corner>,
}

/// One limit of the vehicle's signals at an instant: ÿ (nd) and the frames' outputs.
type Side = (Vec<f64>, FrameOutputs);

/// The vehicle at a corner of one frame's signals: the time, and both limits of ÿ (nd) and
/// of the frames' outputs, the left first.
struct Corner {
    /// The sample it follows.
    after: usize,
    t_s: f64,
    /// The frame whose magnet end is on the support.
    frame: usize,
    /// The vehicle's displacements y there (continuous).
    y: Vec<f64>,
    sides: [Side; 2],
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
    let (d, nd, ng, nf, nv) = (cp.dim(), cp.nd(), cp.ng(), cp.frames(), cp.nv());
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
        corners: Vec::new(),
    };
    let outputs = || FrameOutputs {
        u: vec![0.0; nf],
        ud: vec![0.0; nf],
        force: vec![0.0; nf],
    };
    let mut out = outputs();
    let mut dx = vec![0.0; d];
    let eps = cp.joint_eps_m();
    let mut corner = CornerStepper {
        rk: Lawson4::new(cp),
        at: Vec::new(),
        x: Vec::new(),
    };
    for k in 0..=steps {
        let s = cp.v * k as f64 * dt;
        if k == 0 {
            cp.shapes_at(eps, rk.start_shapes_mut());
        }
        // The left limit (at k = 0 there is none: the right one stands for it): the step's
        // own first stage where the step starts from it, else a right-hand side of its own.
        let joint = k % per_unit == 0;
        let from_step = k < steps && !(joint && k > 0);
        if !from_step {
            rk.rhs_at_start(cp, x, &mut dx, &mut out);
        }
        if joint {
            if k > 0 {
                cp.shapes_at(s + eps, rk.start_shapes_mut());
            }
            let mut right = outputs();
            let mut rdx = vec![0.0; d];
            rk.rhs_at_start(cp, x, &mut rdx, &mut right);
            p.joint.push((rdx[nd..2 * nd].to_vec(), right));
        }
        p.vehicle.extend_from_slice(&x[..2 * nd]);
        p.q.extend_from_slice(&x[nv..nv + ng]);
        if k < steps {
            corners_in_step(cp, &mut corner, x, (k, dt), &mut p.corners);
            let rec = from_step.then_some(&mut out);
            rk.step_recording(cp, k as f64 * dt, dt, x, &[1.0], rec);
        }
        let acc = if from_step {
            &rk.start_derivative()[nd..2 * nd]
        } else {
            &dx[nd..2 * nd]
        };
        p.acc.extend_from_slice(acc);
        p.u.extend_from_slice(&out.u);
        p.ud.extend_from_slice(&out.ud);
        p.force.extend_from_slice(&out.force);
    }
    p
}

/// A corner stepper: its own Lawson4 (whose shape tape stays off) and scratch.
struct CornerStepper {
    rk: Lawson4,
    at: Vec<(f64, usize)>,
    x: Vec<f64>,
}

/// Appends the corners in (t_k, t_k + dt] to `corners`: the state stepped there from `x` (at t)
/// by a step of its own, and both limits of ÿ and the frames' outputs.
fn corners_in_step(
    cp: &Coupled<'_>,
    c: &mut CornerStepper,
    x: &[f64],
    (k, dt): (usize, f64),
    corners: &mut Vec<Corner>,
) {
    let (nd, nf, eps) = (cp.nd(), cp.frames(), cp.joint_eps_m());
    let (t, h) = (k as f64 * dt, dt);
    cp.corners_between(cp.v * t, cp.v * (t + h), &mut c.at);
    // `rhs` sets every component of dx.
    let mut dx = vec![0.0; x.len()];
    for &(s, frame) in &c.at {
        let tc = (s / cp.v).clamp(t, t + h);
        c.x.clear();
        c.x.extend_from_slice(x);
        cp.shapes_at(cp.v * t + eps, c.rk.start_shapes_mut());
        c.rk.step(cp, t, tc - t, &mut c.x, &[1.0]);
        let sides = [s - eps, s + eps].map(|at| {
            let mut out = FrameOutputs {
                u: vec![0.0; nf],
                ud: vec![0.0; nf],
                force: vec![0.0; nf],
            };
            cp.shapes_at(at, c.rk.start_shapes_mut());
            c.rk.rhs_at_start(cp, &c.x, &mut dx, &mut out);
            (dx[nd..2 * nd].to_vec(), out)
        });
        corners.push(Corner {
            after: k,
            t_s: tc,
            frame,
            y: c.x[..nd].to_vec(),
            sides,
        });
    }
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
    /// Each frame's corners within the window (`Corner`): their times from the window's
    /// start, and the frame's acceleration, force and gap there (both limits of each; the gap
    /// turns a corner only under a point magnet, and is smooth under a spread one).
    corner_t: Vec<Vec<f64>>,
    corner_acc: Vec<Vec<f64>>,
    corner_force: Vec<Vec<f64>>,
    corner_gap: Vec<Vec<f64>>,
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
        let corners: Vec<&Corner> = run
            .corners
            .iter()
            .filter(|c| window.start <= c.after && c.after + 1 < window.end)
            .collect();
        // Frame f's own corners, with both limits of each; but a corner on the window's end
        // (a joint, where the next window starts) only with its left limit, and one on its
        // start only with its right, as the joint samples are taken.
        let (t0, t1) = (window.start as f64 * dt, (window.end - 1) as f64 * dt);
        let tol = cp.joint_eps_m() / cp.v;
        fn sides(c: &Corner, t0: f64, t1: f64, tol: f64) -> &[Side] {
            match c.t_s {
                t if t >= t1 - tol => &c.sides[..1],
                t if t <= t0 + tol => &c.sides[1..],
                _ => &c.sides,
            }
        }
        let at_corners = |f: usize, get: &dyn Fn(&Corner, &Side) -> f64| -> Vec<f64> {
            corners
                .iter()
                .filter(|c| c.frame == f)
                .flat_map(|c| sides(c, t0, t1, tol).iter().map(|side| get(c, side)))
                .collect()
        };
        let spread = cp.magnet_length_m() > 0.0;
        VehicleSeries {
            corner_t: (0..nf)
                .map(|f| {
                    corners
                        .iter()
                        .filter(|c| c.frame == f)
                        .map(|c| c.t_s - window.start as f64 * dt)
                        .collect()
                })
                .collect(),
            corner_acc: (0..nf)
                .map(|f| at_corners(f, &|_, (a, _)| a[cp.frame_dof(f)]))
                .collect(),
            corner_force: (0..nf)
                .map(|f| at_corners(f, &|_, (_, o)| o.force[f]))
                .collect(),
            corner_gap: (0..nf)
                .map(|f| match spread {
                    true => Vec::new(),
                    false => at_corners(f, &|c, (_, o)| c.y[cp.frame_dof(f)] + o.u[f]),
                })
                .collect(),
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
        let neg = |xs: &[f64]| xs.iter().map(|x| -x).collect::<Vec<_>>();
        // Frame f's signal s with its corner values c: its corners are frame f's, unless it
        // has no corner values (a spread magnet's gap is smooth on them).
        let max = |f: usize, s: &[f64], c: &[f64]| {
            let at: &[f64] = if c.is_empty() { &[] } else { &self.corner_t[f] };
            max_with_corners(t, s, at, c)
        };
        // The largest and the smallest over every frame.
        let extremes = |xs: &[Vec<f64>], cs: &[Vec<f64>]| {
            xs.iter().zip(cs).enumerate().fold(
                (f64::NEG_INFINITY, f64::INFINITY),
                |(hi, lo), (f, (s, c))| (hi.max(max(f, s, c)), lo.min(-max(f, &neg(s), &neg(c)))),
            )
        };
        let (f_max, f_min) = extremes(&self.force, &self.corner_force);
        let abs_max_with_corners = |xs: &[Vec<f64>], cs: &[Vec<f64>]| {
            let (hi, lo) = extremes(xs, cs);
            hi.max(-lo).max(0.0)
        };
        let cabin: Vec<Vec<f64>> = self.cabin.iter().map(|c| c.2.clone()).collect();
        Peaks {
            primary_acc_max_m_s2: Some(abs_max_with_corners(&self.frame_acc, &self.corner_acc)),
            secondary_acc_max_m_s2: Some(abs_max(&cabin)),
            primary_stroke_max_m: Some(abs_max_with_corners(&self.gap, &self.corner_gap)),
            secondary_stroke_max_m: Some(abs_max(&self.stroke)),
            ..dp.to_peaks(cp.v, cp.basis.span_m, f_max, f_min)
        }
    }

    /// The cabin points followed (each car's nose, centre and tail).
    pub(super) fn cabin_points(&self) -> usize {
        self.cabin.len()
    }

    /// The comfort record of cabin point `cabin`, with the frame nearest to it, over the
    /// window but its last sample (the next window's first).
    pub(super) fn record(
        &self,
        cp: &Coupled<'_>,
        cabin: usize,
        dt: f64,
        periodic: bool,
    ) -> CabinRecord {
        let frame = self.frame_under(cp, cabin);
        let n = self.t.len() - 1;
        CabinRecord {
            dt_s: dt,
            periodic,
            secondary_acc_m_s2: self.cabin[cabin].2[..n].to_vec(),
            primary_acc_m_s2: self.frame_acc[frame][..n].to_vec(),
            secondary_stroke_m: self.stroke[frame][..n].to_vec(),
            primary_stroke_m: self.gap[frame][..n].to_vec(),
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

/// The largest value of a signal sampled at `t`, whose slope may jump at the times
/// `corner_t`, where it takes the values `corner_v` (any number of them, each an exact
/// value of the signal there). The samples' quartic refinement (`refined_max`) assumes a
/// smooth signal over the five samples it fits: it is taken only where no corner lies
/// strictly inside them, the largest sample otherwise. The corners' values then stand for
/// a peak on a corner, which no sample need be near.
fn max_with_corners(t: &[f64], y: &[f64], corner_t: &[f64], corner_v: &[f64]) -> f64 {
    let Some((i, &b)) = y.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1)) else {
        return corner_v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    };
    let (lo, hi) = (t[i.saturating_sub(2)], t[(i + 2).min(t.len() - 1)]);
    let peak = if corner_t.iter().any(|&c| c > lo && c < hi) {
        b
    } else {
        refined_max(t, y).0
    };
    corner_v.iter().copied().fold(peak, f64::max)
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
    let record = vs.record(cp, cabin, dt, periodic);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_peak_on_a_corner_between_samples_is_its_corners_value() {
        // A tent 1 − |t − c| − (t − c)²: its peak, 1 at c, is a corner that falls between
        // samples 0.05 apart. The quartic through the samples around it misses it by more
        // than 1 % (1.2 to 1.8 % at these c); with the corner's value the peak is exact, and
        // the refinement is not used across it. A smooth signal's peak is refined as before.
        let h = 0.05;
        let t: Vec<f64> = (0..=40).map(|k| k as f64 * h).collect();
        for c in [0.9137, 0.93, 0.975, 1.0201] {
            let y: Vec<f64> = t
                .iter()
                .map(|&t| 1.0 - (t - c).abs() - (t - c).powi(2))
                .collect();
            let sampled = refined_max(&t, &y).0;
            assert!((sampled - 1.0).abs() > 1e-2, "c = {c}: {sampled}");
            let peak = max_with_corners(&t, &y, &[c], &[1.0, 1.0]);
            assert_eq!(peak, 1.0, "c = {c}");
        }
        let y: Vec<f64> = t.iter().map(|&t| (3.0 * t).sin()).collect();
        assert_eq!(max_with_corners(&t, &y, &[], &[]), refined_max(&t, &y).0);
        // A corner far from the largest sample leaves its refinement alone, and its value
        // counts only where it is larger.
        assert_eq!(
            max_with_corners(&t, &y, &[1.9], &[0.2]),
            refined_max(&t, &y).0
        );
    }
}
