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
//! They are stepped by the classical RK4 at ρ·Δt ≤ `max_omega_dt` for the fastest rate ρ
//! (highest mode, the car's suspension bound, the coupling, and the rates the magnets meet the
//! modes with). The unit's deflection is then the concatenation of the slots' histories over
//! the period (slot j is the same unit j periods later), continued freely until the last magnet
//! has left and travelled one more unit length.

use nalgebra::{DMatrix, DVector};

use super::Analysis;
use super::peaks::{ModalSeries, deflection_peaks, free_propagator};
use super::steady::SteadyState;
use crate::error::{Error, Result, invalid};
use crate::physics::System;
use crate::physics::crossing::{Coupling, MAX_SAMPLES_PER_UNIT};
use crate::physics::guideway::ModalBasis;
use crate::physics::response::{CabinRecord, History, Peaks, refined_abs_max, refined_max};
use crate::physics::vehicle::{CarDynamics, MaglevTrain};

/// The fewest RK4 steps over one unit.
const MIN_STEPS_PER_UNIT: usize = 200;

/// The train, the unit and the speed, arranged for stepping.
struct Coupled<'a> {
    basis: &'a ModalBasis,
    car: CarDynamics,
    /// Modes a slot, slots, frames a car, cars.
    n: usize,
    slots: usize,
    frames_per_car: usize,
    cars: usize,
    /// Each frame's magnet front edge behind the first magnet's, m.
    offsets_m: Vec<f64>,
    magnet_m: f64,
    /// Each frame's static load, N.
    weights_n: Vec<f64>,
    kp: f64,
    cp: f64,
    frame_mass_kg: f64,
    coupled: bool,
    unit_m: f64,
    v: f64,
}

/// ψ̄ and dψ̄/dx of every frame over every slot's modes at one instant: [frame][slot·n + k].
struct Shapes {
    mean: Vec<f64>,
    rate: Vec<f64>,
    scratch: Vec<f64>,
}

/// What the right-hand side also returns for recording: each frame's ū, ū̇ and force.
#[derive(Default)]
struct FrameOutputs {
    u: Vec<f64>,
    ud: Vec<f64>,
    force: Vec<f64>,
}

impl<'a> Coupled<'a> {
    fn new(basis: &'a ModalBasis, train: &MaglevTrain, v: f64, coupling: Coupling) -> Self {
        let unit_m = basis.unit_length_m();
        let loaded = train.loaded_length_m();
        Coupled {
            basis,
            car: train.car_dynamics(),
            n: basis.len(),
            slots: (loaded / unit_m).ceil() as usize + 1,
            frames_per_car: train.frames_per_car(),
            cars: train.cars,
            offsets_m: train.magnet_offsets_m(),
            magnet_m: train.magnet_length_m,
            weights_n: train.static_frame_loads_n(),
            kp: train.primary_stiffness_n_per_m,
            cp: train.primary_damping_ns_per_m,
            frame_mass_kg: train.frame_mass_kg,
            coupled: coupling == Coupling::Coupled,
            unit_m,
            v,
        }
    }

    fn frames(&self) -> usize {
        self.offsets_m.len()
    }
    /// Vehicle degrees of freedom.
    fn nd(&self) -> usize {
        self.cars * self.car.dofs
    }
    /// Guideway coordinates q over every slot.
    fn ng(&self) -> usize {
        self.n * self.slots
    }
    /// The full state's length.
    fn dim(&self) -> usize {
        2 * self.nd() + 2 * self.ng()
    }
    /// The entry state's length: the vehicle and slots 1..m−1.
    fn entry_dim(&self) -> usize {
        2 * self.nd() + 2 * self.n * (self.slots - 1)
    }
    /// The vehicle dof of frame f.
    fn frame_dof(&self, f: usize) -> usize {
        (f / self.frames_per_car) * self.car.dofs + f % self.frames_per_car
    }

    fn shapes(&self) -> Shapes {
        let w = self.frames() * self.ng();
        Shapes {
            mean: vec![0.0; w],
            rate: vec![0.0; w],
            scratch: vec![0.0; 2 * self.n],
        }
    }

    /// ψ̄ and dψ̄/dx of every frame on every slot with the first magnet's front `s_m` into
    /// slot 0.
    fn shapes_at(&self, s_m: f64, sh: &mut Shapes) {
        let (n, ng) = (self.n, self.ng());
        let (lo, hi) = sh.scratch.split_at_mut(n);
        for (f, &a) in self.offsets_m.iter().enumerate() {
            for j in 0..self.slots {
                let at = f * ng + j * n;
                let front = s_m + j as f64 * self.unit_m - a;
                self.basis.spread_shapes(
                    front,
                    self.magnet_m,
                    &mut sh.mean[at..at + n],
                    Some(&mut sh.rate[at..at + n]),
                    lo,
                    hi,
                );
            }
        }
    }

    /// ẋ = f(x) with the shapes of the instant, for a column whose static loads are scaled by
    /// `forcing` (1: the particular column; 0: a homogeneous one).
    fn rhs(
        &self,
        sh: &Shapes,
        x: &[f64],
        forcing: f64,
        dx: &mut [f64],
        rec: Option<&mut FrameOutputs>,
    ) {
        let (nd, ng, n) = (self.nd(), self.ng(), self.n);
        let (y, rest) = x.split_at(nd);
        let (yd, rest) = rest.split_at(nd);
        let (q, qd) = rest.split_at(ng);
        let (dy, drest) = dx.split_at_mut(nd);
        let (dyd, drest) = drest.split_at_mut(nd);
        let (dq, dqd) = drest.split_at_mut(ng);
        dy.copy_from_slice(yd);
        dq.copy_from_slice(qd);
        // The car's own terms, car by car.
        let d = self.car.dofs;
        for c in 0..self.cars {
            let (ys, yds) = (&y[c * d..(c + 1) * d], &yd[c * d..(c + 1) * d]);
            for a in 0..d {
                let (kr, cr) = (
                    &self.car.minv_k[a * d..(a + 1) * d],
                    &self.car.minv_c[a * d..(a + 1) * d],
                );
                let mut acc = 0.0;
                for b in 0..d {
                    acc -= kr[b] * ys[b] + cr[b] * yds[b];
                }
                dyd[c * d + a] = acc;
            }
        }
        // The guideway's own terms.
        for j in 0..self.slots {
            for (k, m) in self.basis.modes.iter().enumerate() {
                let i = j * n + k;
                dqd[i] = -2.0 * m.damping_ratio * m.omega_rad_s * qd[i]
                    - m.omega_rad_s * m.omega_rad_s * q[i];
            }
        }
        // The magnets: what each frame meets of the guideway, and what it puts on it.
        let mut rec = rec;
        for f in 0..self.frames() {
            let (pm, pr) = (
                &sh.mean[f * ng..(f + 1) * ng],
                &sh.rate[f * ng..(f + 1) * ng],
            );
            let (mut u, mut ud) = (0.0, 0.0);
            for i in 0..ng {
                u += pm[i] * q[i];
                ud += pm[i] * qd[i] + self.v * pr[i] * q[i];
            }
            let dof = self.frame_dof(f);
            let input = -self.kp * u - self.cp * ud;
            dyd[dof] += input / self.frame_mass_kg;
            let dynamic = input - self.kp * y[dof] - self.cp * yd[dof];
            let force = forcing * self.weights_n[f] + if self.coupled { dynamic } else { 0.0 };
            if force != 0.0 {
                for i in 0..ng {
                    dqd[i] += force * pm[i];
                }
            }
            if let Some(r) = rec.as_deref_mut() {
                r.u[f] = u;
                r.ud[f] = ud;
                r.force[f] = forcing * self.weights_n[f] + dynamic;
            }
        }
    }

    /// The fastest rate of the coupled system, 1/s (an upper estimate).
    fn highest_rate(&self, train: &MaglevTrain) -> f64 {
        let wn = self.basis.modes.last().map_or(0.0, |m| m.omega_rad_s);
        let lambda_n = self.basis.modes.last().map_or(0.0, |m| m.shape.lambda());
        let mut load = lambda_n / self.basis.span_m * self.v;
        if self.magnet_m > 0.0 {
            load = load.max(self.v / self.magnet_m);
        }
        // Coupled, the suspension stiffens and damps the modes by at most k_p Σ_f ψ̄² and
        // c_p Σ_f ψ̄², over the frames that can be on one unit at once.
        let coupling = if self.coupled {
            let reach = self.unit_m + self.magnet_m;
            let on_unit = self
                .offsets_m
                .iter()
                .map(|a| {
                    self.offsets_m
                        .iter()
                        .filter(|b| (*b - a).abs() <= reach)
                        .count()
                })
                .max()
                .unwrap_or(0);
            let g = on_unit as f64 * self.basis.max_psi_squared_sum();
            (self.kp * g).sqrt() + self.cp * g
        } else {
            0.0
        };
        wn + coupling + train.highest_rate() + load
    }
}

/// Classical RK4 over every column at once (the shapes are shared by the columns).
struct Rk4 {
    k: [Vec<f64>; 4],
    tmp: Vec<f64>,
    sh: [Shapes; 3],
}

impl Rk4 {
    fn new(cp: &Coupled<'_>) -> Self {
        let d = cp.dim();
        Rk4 {
            k: std::array::from_fn(|_| vec![0.0; d]),
            tmp: vec![0.0; d],
            sh: [cp.shapes(), cp.shapes(), cp.shapes()],
        }
    }

    /// Steps every column of `cols` (each `dim` long, with its forcing) from t to t + h; the
    /// shapes at t must be in `sh[0]`, and those at t + h are left there.
    fn step(&mut self, cp: &Coupled<'_>, t: f64, h: f64, cols: &mut [f64], forcing: &[f64]) {
        let d = cp.dim();
        cp.shapes_at(cp.v * (t + 0.5 * h), &mut self.sh[1]);
        cp.shapes_at(cp.v * (t + h), &mut self.sh[2]);
        for (x, &fc) in cols.chunks_exact_mut(d).zip(forcing) {
            let [k1, k2, k3, k4] = &mut self.k;
            cp.rhs(&self.sh[0], x, fc, k1, None);
            for i in 0..d {
                self.tmp[i] = x[i] + 0.5 * h * k1[i];
            }
            cp.rhs(&self.sh[1], &self.tmp, fc, k2, None);
            for i in 0..d {
                self.tmp[i] = x[i] + 0.5 * h * k2[i];
            }
            cp.rhs(&self.sh[1], &self.tmp, fc, k3, None);
            for i in 0..d {
                self.tmp[i] = x[i] + h * k3[i];
            }
            cp.rhs(&self.sh[2], &self.tmp, fc, k4, None);
            for i in 0..d {
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        self.sh.swap(0, 2);
    }
}

/// The RK4 steps over one unit `maglev_steady` would take at `speed_m_s`.
pub fn maglev_time_steps(
    system: &System,
    train: &MaglevTrain,
    speed_m_s: f64,
    analysis: &Analysis,
) -> Result<usize> {
    let basis = system.guideway.modal_basis()?;
    let cp = Coupled::new(&basis, train, speed_m_s, analysis.coupling);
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
    system.validate()?;
    if !(speed_m_s.is_finite() && speed_m_s > 0.0) {
        return Err(invalid("speed_m_s", speed_m_s, "a finite number > 0"));
    }
    let basis = system.guideway.modal_basis()?;
    let cp = Coupled::new(&basis, train, speed_m_s, analysis.coupling);
    let (dt, steps) = time_grid(&cp, train, analysis)?;

    // The unit map's columns: the particular one, then one a component of the entry state.
    let (d, ne) = (cp.dim(), cp.entry_dim());
    let mut cols = vec![0.0; d * (ne + 1)];
    let mut forcing = vec![0.0; ne + 1];
    forcing[0] = 1.0;
    for j in 0..ne {
        cols[(j + 1) * d + embed_index(&cp, j)] = 1.0;
    }
    let mut rk = Rk4::new(&cp);
    cp.shapes_at(0.0, &mut rk.sh[0]);
    for k in 0..steps {
        rk.step(&cp, k as f64 * dt, dt, &mut cols, &forcing);
    }
    let exit = |c: usize| shift(&cp, &cols[c * d..(c + 1) * d]);
    let a = DMatrix::from_fn(ne, ne, |i, j| exit(j + 1)[i]);
    let b = DVector::from_vec(exit(0));
    let (z, rho) = super::steady::solve_unit_map(&a, &b)?;
    let units_to_settle = units_to_settle(&cp, system, &a, &z);

    // The steady period itself, recorded.
    let mut x = vec![0.0; d];
    for (j, zj) in z.iter().enumerate() {
        x[embed_index(&cp, j)] = *zj;
    }
    let run = record_period(&cp, &mut rk, &mut x, dt, steps);
    let mut s = summarise(&cp, train, &run, dt, steps, analysis);
    s.entry_state = z.iter().copied().collect();
    s.contraction_factor = rho;
    s.units_to_settle = units_to_settle;
    Ok(s)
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

/// Units from static equilibrium on rigid ground (entry state 0) until the entry state is
/// within 1e-4 of z*, each component scaled: vehicle displacements by y_m, velocities by
/// y_m ω_1; a mode's q by y_m/ψ_max (y_m √M_n) and q̇ by that times ω_1.
fn units_to_settle(cp: &Coupled<'_>, system: &System, a: &DMatrix<f64>, z: &DVector<f64>) -> usize {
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
    let mut e = -z.clone();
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

/// The steps over one unit: ρ·Δt ≤ `max_omega_dt` for the fastest rate, at least
/// `MIN_STEPS_PER_UNIT` (or the analysis's explicit count).
fn time_grid(cp: &Coupled<'_>, train: &MaglevTrain, analysis: &Analysis) -> Result<(f64, usize)> {
    let t_unit = cp.unit_m / cp.v;
    let steps = match analysis.resolution.steps_per_unit {
        Some(s) => s.max(1),
        None => {
            let by_rate = cp.highest_rate(train) * t_unit / analysis.resolution.max_omega_dt;
            (by_rate.ceil() as usize).max(MIN_STEPS_PER_UNIT)
        }
    };
    let limit = MAX_SAMPLES_PER_UNIT / (cp.ng() + 1);
    if steps > limit {
        return Err(Error::TooManySteps {
            steps,
            limit,
            fastest_rate_rad_s: steps as f64 / t_unit,
            crossing_s: t_unit,
        });
    }
    Ok((t_unit / steps as f64, steps))
}

/// One steady period's samples k = 0..=steps.
struct Period {
    /// x at every sample, `dim` each.
    x: Vec<f64>,
    /// ẋ at every sample.
    dx: Vec<f64>,
    /// Each frame's ū, ū̇ and force at every sample, frames each.
    u: Vec<f64>,
    ud: Vec<f64>,
    force: Vec<f64>,
}

fn record_period(cp: &Coupled<'_>, rk: &mut Rk4, x: &mut [f64], dt: f64, steps: usize) -> Period {
    let (d, nf) = (cp.dim(), cp.frames());
    let mut p = Period {
        x: Vec::with_capacity((steps + 1) * d),
        dx: Vec::with_capacity((steps + 1) * d),
        u: Vec::with_capacity((steps + 1) * nf),
        ud: Vec::with_capacity((steps + 1) * nf),
        force: Vec::with_capacity((steps + 1) * nf),
    };
    let mut out = FrameOutputs {
        u: vec![0.0; nf],
        ud: vec![0.0; nf],
        force: vec![0.0; nf],
    };
    let mut dx = vec![0.0; d];
    cp.shapes_at(0.0, &mut rk.sh[0]);
    for k in 0..=steps {
        cp.rhs(&rk.sh[0], x, 1.0, &mut dx, Some(&mut out));
        p.x.extend_from_slice(x);
        p.dx.extend_from_slice(&dx);
        p.u.extend_from_slice(&out.u);
        p.ud.extend_from_slice(&out.ud);
        p.force.extend_from_slice(&out.force);
        if k < steps {
            rk.step(cp, k as f64 * dt, dt, x, &[1.0]);
        }
    }
    p
}

/// Peaks, histories and the cabin record of the steady period.
fn summarise(
    cp: &Coupled<'_>,
    train: &MaglevTrain,
    p: &Period,
    dt: f64,
    steps: usize,
    analysis: &Analysis,
) -> SteadyState {
    let modal = unit_history(cp, train, p, dt, steps);
    let dp = deflection_peaks(&modal, analysis.stations_per_span);
    let t: Vec<f64> = (0..=steps).map(|k| k as f64 * dt).collect();
    let (d, nd, nf) = (cp.dim(), cp.nd(), cp.frames());
    let at = |k: usize, i: usize| p.x[k * d + i];
    let acc = |k: usize, i: usize| p.dx[k * d + nd + i];
    let series = |f: &dyn Fn(usize) -> f64| (0..=steps).map(f).collect::<Vec<f64>>();
    let dofs = cp.car.dofs;

    // Per frame: its acceleration, gap change, force; per support: its stroke.
    let frame_acc: Vec<Vec<f64>> = (0..nf)
        .map(|f| series(&|k| acc(k, cp.frame_dof(f))))
        .collect();
    let gap: Vec<Vec<f64>> = (0..nf)
        .map(|f| series(&|k| at(k, cp.frame_dof(f)) + p.u[k * nf + f]))
        .collect();
    let force: Vec<Vec<f64>> = (0..nf).map(|f| series(&|k| p.force[k * nf + f])).collect();
    let cabin_at = |c: usize, e: f64, k: usize, get: &dyn Fn(usize, usize) -> f64| {
        let base = c * dofs + cp.frames_per_car;
        get(k, base)
            + if cp.car.pitch {
                e * get(k, base + 1)
            } else {
                0.0
            }
    };
    let stroke: Vec<Vec<f64>> = (0..nf)
        .map(|f| {
            let (c, i) = (f / cp.frames_per_car, f % cp.frames_per_car);
            let e = cp.car.lever_m[i];
            series(&|k| cabin_at(c, e, k, &at) - at(k, cp.frame_dof(f)))
        })
        .collect();
    // The cabin's floor at its nose, centre and tail (bounce plus pitch).
    let half = 0.5 * train.car_length_m;
    let points = [half, 0.0, -half];
    let cabin: Vec<(usize, f64, Vec<f64>)> = (0..cp.cars)
        .flat_map(|c| points.iter().map(move |&e| (c, e)))
        .map(|(c, e)| (c, e, series(&|k| cabin_at(c, e, k, &acc))))
        .collect();

    let abs_max = |xs: &[Vec<f64>]| {
        xs.iter()
            .map(|s| refined_abs_max(&t, s))
            .fold(0.0, f64::max)
    };
    let f_max = force
        .iter()
        .map(|s| refined_max(&t, s).0)
        .fold(f64::NEG_INFINITY, f64::max);
    let f_min = force
        .iter()
        .map(|s| -refined_max(&t, &s.iter().map(|x| -x).collect::<Vec<_>>()).0)
        .fold(f64::INFINITY, f64::min);
    let cabin_series: Vec<Vec<f64>> = cabin.iter().map(|c| c.2.clone()).collect();
    let peaks = Peaks {
        primary_acc_max_m_s2: Some(abs_max(&frame_acc)),
        secondary_acc_max_m_s2: Some(abs_max(&cabin_series)),
        primary_stroke_max_m: Some(abs_max(&gap)),
        secondary_stroke_max_m: Some(abs_max(&stroke)),
        ..dp.to_peaks(cp.v, cp.basis.span_m, f_max, f_min)
    };

    // The record and the vehicle histories follow the cabin point of the largest r.m.s.
    // acceleration, with the frame of that car nearest to it.
    let rms = |s: &[f64]| s[..steps].iter().map(|x| x * x).sum::<f64>();
    let worst = (0..cabin.len())
        .max_by(|&a, &b| rms(&cabin[a].2).total_cmp(&rms(&cabin[b].2)))
        .unwrap_or(0);
    let (car, e, ref cabin_acc) = cabin[worst];
    let frame = car * cp.frames_per_car
        + (0..cp.frames_per_car)
            .min_by(|&a, &b| {
                let da = (cp.car.lever_m[a] - e).abs();
                let db = (cp.car.lever_m[b] - e).abs();
                da.total_cmp(&db)
            })
            .unwrap_or(0);
    let record = CabinRecord {
        dt_s: dt,
        periodic: true,
        secondary_acc_m_s2: cabin_acc[..steps].to_vec(),
        primary_acc_m_s2: frame_acc[frame][..steps].to_vec(),
        secondary_stroke_m: stroke[frame][..steps].to_vec(),
        primary_stroke_m: gap[frame][..steps].to_vec(),
    };
    let history = analysis.keep_history.then(|| {
        let t_s = modal.times().to_vec();
        History {
            envelope: modal.envelope(analysis.stations_per_span),
            xi_v: t_s.iter().map(|t| cp.v * t / cp.basis.span_m).collect(),
            t_s,
            midspan_deflection_m: dp.mid1.clone(),
            second_midspan_deflection_m: dp.mid2.clone(),
            crossing_samples: steps + 1,
            contact_deflection_m: series(&|k| p.u[k * nf + frame]),
            contact_velocity_m_s: series(&|k| p.ud[k * nf + frame]),
            primary_acc_m_s2: frame_acc[frame].clone(),
            secondary_acc_m_s2: cabin_acc.clone(),
            contact_force_n: force[frame].clone(),
            primary_stroke_m: gap[frame].clone(),
            secondary_stroke_m: stroke[frame].clone(),
        }
    });
    SteadyState {
        peaks,
        entry_state: Vec::new(),
        contraction_factor: 0.0,
        units_to_settle: 0,
        steps_per_unit: steps,
        time_step_s: dt,
        history,
        record,
    }
}

/// One unit's modal coordinates from the train's arrival: slot j's over the period is the
/// unit's j periods later; then the unit vibrates freely until the last magnet has left and
/// travelled one more unit length.
fn unit_history<'b>(
    cp: &Coupled<'b>,
    train: &MaglevTrain,
    p: &Period,
    dt: f64,
    steps: usize,
) -> ModalSeries<'b> {
    let (n, d, v0) = (cp.n, cp.dim(), 2 * cp.nd());
    let mut q = Vec::with_capacity((cp.slots * steps + 1) * n);
    for j in 0..cp.slots {
        let last = if j + 1 == cp.slots { steps } else { steps - 1 };
        for k in 0..=last {
            q.extend_from_slice(&p.x[k * d + v0 + j * n..][..n]);
        }
    }
    let end = steps * d;
    let j = cp.slots - 1;
    let mut state: Vec<f64> = p.x[end + v0 + j * n..][..n].to_vec();
    state.extend_from_slice(&p.x[end + v0 + cp.ng() + j * n..][..n]);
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
