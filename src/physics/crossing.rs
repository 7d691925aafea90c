//! One vehicle crossing one guideway unit.
//!
//! The unit starts at rest (every unit is undisturbed when the vehicle reaches it) and the
//! vehicle enters with a given state. Because the equations are linear, a crossing maps the
//! entry state affinely to the exit state. Several *columns* are integrated together on
//! one time grid: the particular solution (gravity, irregularity, pulsating force; vehicle
//! entering at rest) and one homogeneous solution per vehicle state (unit entry state,
//! no forcing). Any crossing is a combination of them, which is how `steady` finds the
//! periodic state without marching span after span.
//!
//! Equations (derived in docs/model.md):
//! - contact displacement u = Σ ψ_n(vt) q_n + y0(vt)
//! - contact velocity u̇ = Σ ψ_n(vt) q̇_n + v Σ ψ_n'(vt) q_n + v y0'(vt)  (total derivative;
//!   `ContactVelocity::Report` drops the middle term as the printed Eq. 40 does)
//! - vehicle ż = A z + b_u u + b_ud u̇
//! - force on the beam f = W + p1 sin Ωt + c·z + d_u u + d_ud u̇ (coupled), f = W + p1 sin Ωt
//!   (uncoupled: the vehicle rides the deflection but does not load the beam dynamically)
//! - modes q̈_n + 2ζ ω_n q̇_n + ω_n² q_n = ψ_n(vt) f
//!
//! Two integrators share the time grid and the bookkeeping (`Integrator`): an exponential
//! Runge-Kutta scheme, the default, that advances the modes and the vehicle on a rigid guideway
//! by their exact propagators and integrates only the contact coupling; and classical RK4 on
//! the whole state, the reference.

use nalgebra::{Matrix2, SMatrix, Vector2};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::physics::beam::{ModalBasis, ModeTable};
use crate::physics::expint::etdrk4_weights;
use crate::physics::irregularity::Irregularity;
use crate::physics::vehicle::{VEHICLE_STATES, VehicleKind, VehicleState, VehicleStateSpace};

/// Whether the vehicle's dynamic force acts back on the guideway.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Coupling {
    /// Force on the beam is the weight plus the suspension's dynamic force.
    Coupled,
    /// The beam carries the constant weight; the vehicle rides the resulting deflection.
    Uncoupled,
}

/// How the contact velocity is formed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ContactVelocity {
    /// d/dt w(vt, t) = ∂w/∂t + v ∂w/∂x, and the velocity impulse of a step in the profile
    /// at a span joint. The default.
    Total,
    /// The report's printed form (Eq. 40): ∂y/∂t + v y0', no v ∂y/∂x, no joint impulse.
    Report,
}

/// The time integrator of a crossing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Integrator {
    /// Exponential Runge-Kutta of order 4 (Cox and Matthews' ETDRK4). The linear part, each
    /// mode's oscillator and the vehicle on a rigid guideway, is advanced exactly by its
    /// matrix exponential; the coupling through the contact point (u, u̇ into the vehicle,
    /// ψ_n f into the modes) is integrated to fourth order. The step follows the coupling
    /// and forcing rates, and a sampling bound on the highest mode, instead of a stability
    /// bound on it. The default.
    #[default]
    Exponential,
    /// Classical fourth-order Runge-Kutta on the whole state; the step follows the fastest
    /// rate, in practice the highest mode. The reference for the exponential scheme.
    RungeKutta4,
}

/// Time-step control. The step is chosen from the fastest rates the integrator has to
/// resolve and the crossing time.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Resolution {
    /// Largest ω·Δt allowed for the fastest rate ω the integrator approximates: for RK4 every
    /// rate (highest mode stiffened by the suspension, vehicle, forcing); for the exponential
    /// scheme the coupling and forcing rates.
    pub max_omega_dt: f64,
    /// Exponential scheme only: largest ω_N·Δt for the highest mode. The scheme is exact for
    /// the mode, but the peaks are read from samples at the steps, and a mode's ripple must be
    /// sampled finely enough for the peak interpolation.
    #[serde(default = "default_mode_omega_dt")]
    pub max_mode_omega_dt: f64,
    /// Fewest steps per span.
    pub min_steps_per_span: usize,
    /// Overrides the step count per unit when set.
    pub steps_per_unit: Option<usize>,
    #[serde(default)]
    pub integrator: Integrator,
}

fn default_mode_omega_dt() -> f64 {
    Resolution::default().max_mode_omega_dt
}

impl Default for Resolution {
    fn default() -> Self {
        Resolution {
            max_omega_dt: 0.45,
            max_mode_omega_dt: 0.8,
            min_steps_per_span: 20,
            steps_per_unit: None,
            integrator: Integrator::Exponential,
        }
    }
}

impl Resolution {
    /// A resolution `factor` times finer (for convergence checks and references).
    pub fn refined(&self, factor: f64) -> Self {
        Resolution {
            max_omega_dt: self.max_omega_dt / factor,
            max_mode_omega_dt: self.max_mode_omega_dt / factor,
            min_steps_per_span: (self.min_steps_per_span as f64 * factor).ceil() as usize,
            steps_per_unit: self
                .steps_per_unit
                .map(|s| (s as f64 * factor).ceil() as usize),
            integrator: self.integrator,
        }
    }

    /// The same time-step control with another integrator.
    pub fn with_integrator(mut self, integrator: Integrator) -> Self {
        self.integrator = integrator;
        self
    }
}

/// Per-sample outputs of one column (the vehicle side; beam deflections anywhere follow from
/// the recorded modal coordinates). Indices into `COUNT`-sized records.
pub(crate) mod out {
    pub const ACC_P: usize = 0;
    pub const ACC_S: usize = 1;
    pub const FORCE: usize = 2;
    pub const STROKE_P: usize = 3;
    pub const STROKE_S: usize = 4;
    pub const CONTACT: usize = 5;
    pub const CONTACT_VEL: usize = 6;
    pub const COUNT: usize = 7;
}

/// How one column starts.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ColumnStart {
    pub vehicle: VehicleState,
    /// 1 for the particular solution (weight, irregularity, pulsation), 0 for homogeneous.
    pub forcing: f64,
}

/// Everything about one unit crossing at one speed that does not depend on the columns.
#[derive(Debug)]
pub(crate) struct Crossing<'a> {
    pub basis: &'a ModalBasis,
    pub ss: &'a VehicleStateSpace,
    pub contact_velocity: ContactVelocity,
    pub speed_m_s: f64,
    pub steps: usize,
    pub dt_s: f64,
    /// Step indices at which the contact passes a span joint inside the unit.
    pub joints: Vec<usize>,
    table: ModeTable,
    /// (y0, y0') at half-step nodes, approached from the right (start of an interval).
    irr_right: Vec<(f64, f64)>,
    /// (y0, y0') at half-step nodes, approached from the left (end of an interval).
    irr_left: Vec<(f64, f64)>,
    /// Jump of y0 at a joint inside or at the start of the unit: y0(0+) − y0(L−).
    pub joint_jump_m: f64,
    /// 2 ζ_n ω_n and ω_n² per mode.
    damping: Vec<f64>,
    stiffness: Vec<f64>,
    /// Whether the vehicle's dynamic force loads the beam (coupled, and a vehicle with states).
    feedback: bool,
    /// The rows of the vehicle matrix A, as plain arrays for the stepping loop.
    vehicle_rows: [[f64; VEHICLE_STATES]; VEHICLE_STATES],
    /// The weights of the exponential scheme (None for RK4).
    exponential: Option<ExponentialWeights>,
}

/// The weights of ETDRK4 (Cox and Matthews 2002, Eq. 26) for a step h, with the linear part
/// L = blockdiag(A, the modal oscillators) and the coupling entering through B:
///   a = e^{Lh/2} y + P N(y),            P = (h/2) φ_1(Lh/2) B
///   b = e^{Lh/2} y + P N(a)
///   c = e^{Lh/2} a + P (2 N(b) − N(y))
///   y⁺ = e^{Lh} y + F_1 N(y) + 2 F_2 (N(a) + N(b)) + F_3 N(c),
///   F_1 = h(φ_1 − 3φ_2 + 4φ_3)B, F_2 = h(φ_2 − 2φ_3)B, F_3 = h(−φ_2 + 4φ_3)B at Lh.
/// N enters the vehicle as b_u u + b_ud u̇ and mode n as ψ_n f, so B has the columns b_u, b_ud
/// for the vehicle and e_2 (the velocity row) for each mode; only B's columns are stored.
#[derive(Debug)]
struct ExponentialWeights {
    /// Vehicle: e^{Ah/2}, e^{Ah} by rows.
    vehicle_half: [[f64; VEHICLE_STATES]; VEHICLE_STATES],
    vehicle_full: [[f64; VEHICLE_STATES]; VEHICLE_STATES],
    /// Vehicle weights [P, F_1, F_2, F_3], each for the input [u, u̇]: w[k][input][state].
    vehicle: [[[f64; VEHICLE_STATES]; 2]; 4],
    /// Per mode: e^{Lh/2}, e^{Lh} as [[m0, m1], [m2, m3]], and [P, F_1, F_2, F_3] e_2 as
    /// (q, q̇) pairs.
    mode_half: Vec<[f64; 4]>,
    mode_full: Vec<[f64; 4]>,
    mode: Vec<[[f64; 2]; 4]>,
}

impl ExponentialWeights {
    fn new(basis: &ModalBasis, ss: &VehicleStateSpace, h: f64) -> Self {
        let b = SMatrix::<f64, VEHICLE_STATES, 2>::from_columns(&[ss.b_u, ss.b_ud]);
        let vehicle = etdrk4_weights(&(ss.a * h), &b, h);
        let rows = |m: &SMatrix<f64, VEHICLE_STATES, VEHICLE_STATES>| {
            std::array::from_fn(|i| std::array::from_fn(|k| m[(i, k)]))
        };
        let e2 = Vector2::new(0.0, 1.0);
        let flat = |e: &Matrix2<f64>| [e[(0, 0)], e[(0, 1)], e[(1, 0)], e[(1, 1)]];
        let modes: Vec<_> = basis
            .modes
            .iter()
            .map(|m| {
                let w = m.omega_rad_s;
                let l = Matrix2::new(0.0, 1.0, -w * w, -2.0 * m.damping_ratio * w);
                etdrk4_weights(&(l * h), &e2, h)
            })
            .collect();
        ExponentialWeights {
            vehicle_half: rows(&vehicle.half),
            vehicle_full: rows(&vehicle.full),
            vehicle: vehicle
                .weights
                .map(|m| std::array::from_fn(|j| std::array::from_fn(|i| m[(i, j)]))),
            mode_half: modes.iter().map(|m| flat(&m.half)).collect(),
            mode_full: modes.iter().map(|m| flat(&m.full)).collect(),
            mode: modes
                .iter()
                .map(|m| m.weights.map(|v| [v[0], v[1]]))
                .collect(),
        }
    }
}

/// The contact quantities of a batch of columns at one instant.
struct Contact<const C: usize> {
    /// u, u̇.
    u: [f64; C],
    ud: [f64; C],
    /// The suspension's dynamic force c·z + d_u u + d_ud u̇.
    f_dyn: [f64; C],
    /// Weight and pulsation (times the column's forcing).
    static_force: [f64; C],
    /// The force on the beam: static, plus dynamic when coupled.
    f_beam: [f64; C],
}

/// What a crossing returns for all columns: samples in time and the exit states.
#[derive(Debug, Default)]
pub(crate) struct ColumnRecords {
    pub columns: usize,
    pub modes: usize,
    /// Sample times from entry, s (a joint appears twice: before and after its jump).
    pub t_s: Vec<f64>,
    /// outputs[(sample * columns + col) * out::COUNT + k]
    pub outputs: Vec<f64>,
    /// q_n per sample: q[(sample * columns + col) * modes + n]
    pub q: Vec<f64>,
    /// Exit vehicle states per column.
    pub exit_vehicle: Vec<VehicleState>,
    /// Exit beam state per column: [q_1..q_n, q̇_1..q̇_n].
    pub exit_beam: Vec<Vec<f64>>,
}

impl<'a> Crossing<'a> {
    pub fn new(
        basis: &'a ModalBasis,
        ss: &'a VehicleStateSpace,
        irregularity: Option<&dyn Irregularity>,
        coupling: Coupling,
        contact_velocity: ContactVelocity,
        speed_m_s: f64,
        resolution: &Resolution,
    ) -> Result<Self> {
        if !(speed_m_s.is_finite() && speed_m_s > 0.0) {
            return Err(crate::error::invalid(
                "speed_m_s",
                speed_m_s,
                "a finite number > 0",
            ));
        }
        for (key, value) in [
            ("max_omega_dt", resolution.max_omega_dt),
            ("max_mode_omega_dt", resolution.max_mode_omega_dt),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(crate::error::invalid(key, value, "a finite number > 0"));
            }
        }
        let span = basis.span_m;
        let spans = basis.layout.spans();
        let unit = basis.unit_length_m();
        let t_unit = unit / speed_m_s;
        let steps = steps_per_unit(basis, ss, irregularity, coupling, speed_m_s, resolution)?;
        let dt = t_unit / steps as f64;

        let mut table = ModeTable::default();
        let nodes = 2 * steps + 1;
        let dx = unit / (2 * steps) as f64;
        table.fill(basis, dx, nodes);

        let (mut irr_right, mut irr_left) = (vec![(0.0, 0.0); nodes], vec![(0.0, 0.0); nodes]);
        let mut joint_jump_m = 0.0;
        if let Some(irr) = irregularity {
            // Integer bookkeeping keeps the joint node exactly on the support.
            let per_span = (2 * steps) / spans;
            for i in 0..nodes {
                let span_index = (i / per_span).min(spans - 1);
                let local = (i - span_index * per_span) as f64 * dx;
                irr_right[i] = irr.at(local, span);
                irr_left[i] = if i > 0 && i % per_span == 0 {
                    irr.at(span, span)
                } else {
                    irr_right[i]
                };
            }
            joint_jump_m = irr.at(0.0, span).0 - irr.at(span, span).0;
        }

        // A joint inside the unit needs its own (duplicated) sample only if the profile steps
        // there; otherwise the signals are smooth across it.
        let joints = if spans == 2 && joint_jump_m != 0.0 {
            vec![steps / 2]
        } else {
            vec![]
        };

        Ok(Crossing {
            basis,
            ss,
            contact_velocity,
            speed_m_s,
            steps,
            dt_s: dt,
            joints,
            table,
            irr_right,
            irr_left,
            joint_jump_m,
            damping: basis
                .modes
                .iter()
                .map(|m| 2.0 * m.damping_ratio * m.omega_rad_s)
                .collect(),
            stiffness: basis
                .modes
                .iter()
                .map(|m| m.omega_rad_s * m.omega_rad_s)
                .collect(),
            feedback: coupling == Coupling::Coupled && ss.kind != VehicleKind::MovingForce,
            vehicle_rows: std::array::from_fn(|i| std::array::from_fn(|k| ss.a[(i, k)])),
            exponential: (resolution.integrator == Integrator::Exponential)
                .then(|| ExponentialWeights::new(basis, ss, dt)),
        })
    }

    /// Column state: [z (always `VEHICLE_STATES` slots, unused ones stay 0) | q | q̇].
    fn state_len(&self) -> usize {
        VEHICLE_STATES + 2 * self.basis.len()
    }

    /// u, u̇ and the forces for a batch of C columns at half-step node `node` (irregularity
    /// from the given side). `y[i][c]` is state entry i of column c: [z (4 slots) | q | q̇].
    #[inline(always)]
    fn contact<const C: usize>(
        &self,
        node: usize,
        left: bool,
        t: f64,
        forcing: &[f64; C],
        y: &[[f64; C]],
    ) -> Contact<C> {
        let ss = self.ss;
        let n = self.basis.len();
        let nv = VEHICLE_STATES;
        let psi = self.table.psi_at(node);
        let (y0, y0s) = if left {
            self.irr_left[node]
        } else {
            self.irr_right[node]
        };
        let v = self.speed_m_s;
        let (z, rest) = y.split_at(nv);
        let (q, qd) = rest[..2 * n].split_at(n);

        let mut u = [0.0; C];
        let mut ud = [0.0; C];
        for c in 0..C {
            u[c] = forcing[c] * y0;
            ud[c] = forcing[c] * v * y0s;
        }
        for ((p, q_j), qd_j) in psi.iter().zip(q).zip(qd) {
            for c in 0..C {
                u[c] += p * q_j[c];
                ud[c] += p * qd_j[c];
            }
        }
        if self.contact_velocity == ContactVelocity::Total {
            let dpsi = self.table.dpsi_at(node);
            for (dp, q_j) in dpsi.iter().zip(q) {
                let p = v * dp;
                for c in 0..C {
                    ud[c] += p * q_j[c];
                }
            }
        }
        let mut f_dyn = [0.0; C];
        for c in 0..C {
            f_dyn[c] = ss.d_u * u[c] + ss.d_ud * ud[c];
        }
        for i in 0..nv {
            for c in 0..C {
                f_dyn[c] += ss.c[i] * z[i][c];
            }
        }
        let pulsation = if ss.pulsating_n != 0.0 {
            ss.pulsating_n * (ss.pulsating_rad_s * t).sin()
        } else {
            0.0
        };
        let mut static_force = [0.0; C];
        let mut f_beam = [0.0; C];
        for c in 0..C {
            static_force[c] = forcing[c] * (ss.weight_n + pulsation);
            f_beam[c] = static_force[c] + if self.feedback { f_dyn[c] } else { 0.0 };
        }
        Contact {
            u,
            ud,
            f_dyn,
            static_force,
            f_beam,
        }
    }

    /// ż = A z + b_u u + b_ud u̇ for a batch of columns.
    #[inline(always)]
    fn vehicle_rate<const C: usize>(
        &self,
        contact: &Contact<C>,
        z: &[[f64; C]],
        dz: &mut [[f64; C]],
    ) {
        let ss = self.ss;
        for i in 0..VEHICLE_STATES {
            let mut acc = [0.0; C];
            for c in 0..C {
                acc[c] = ss.b_u[i] * contact.u[c] + ss.b_ud[i] * contact.ud[c];
            }
            for (a, zk) in self.vehicle_rows[i].iter().zip(z) {
                for c in 0..C {
                    acc[c] += a * zk[c];
                }
            }
            dz[i] = acc;
        }
    }

    /// The recorded outputs of a batch of columns from the state and its contact quantities.
    #[inline(always)]
    fn write_outputs<const C: usize>(
        &self,
        contact: &Contact<C>,
        z: &[[f64; C]],
        dz: &[[f64; C]],
        o: &mut [[f64; C]; out::COUNT],
    ) {
        for c in 0..C {
            o[out::FORCE][c] = match self.ss.kind {
                VehicleKind::MovingForce => contact.static_force[c],
                _ => contact.static_force[c] + contact.f_dyn[c],
            };
            o[out::CONTACT][c] = contact.u[c];
            o[out::CONTACT_VEL][c] = contact.ud[c];
            let u = contact.u[c];
            let (acc_p, acc_s, stroke_p, stroke_s) = match self.ss.kind {
                VehicleKind::MovingForce => (0.0, 0.0, 0.0, 0.0),
                VehicleKind::SprungMass => (0.0, dz[1][c], z[0][c] + u, 0.0),
                VehicleKind::TwoStage => (dz[1][c], dz[3][c], z[0][c] + u, z[2][c] - z[0][c]),
            };
            o[out::ACC_P][c] = acc_p;
            o[out::ACC_S][c] = acc_s;
            o[out::STROKE_P][c] = stroke_p;
            o[out::STROKE_S][c] = stroke_s;
        }
    }

    /// dy/dt for a batch of C columns at half-step node `node` (the RK4 right-hand side).
    /// Writes each column's outputs when asked.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn derivative<const C: usize>(
        &self,
        node: usize,
        left: bool,
        t: f64,
        forcing: &[f64; C],
        y: &[[f64; C]],
        dy: &mut [[f64; C]],
        outputs: Option<&mut [[f64; C]; out::COUNT]>,
    ) {
        let n = self.basis.len();
        let nv = VEHICLE_STATES;
        let contact = self.contact(node, left, t, forcing, y);
        let (z, rest) = y.split_at(nv);
        let (q, qd) = rest[..2 * n].split_at(n);
        let (dz, drest) = dy.split_at_mut(nv);
        self.vehicle_rate(&contact, z, dz);
        let psi = self.table.psi_at(node);
        let (dq, dqd) = drest[..2 * n].split_at_mut(n);
        dq.copy_from_slice(qd);
        let coefficients = self.damping.iter().zip(&self.stiffness).zip(psi);
        for (((out, qd_j), q_j), ((d, k), p)) in dqd.iter_mut().zip(qd).zip(q).zip(coefficients) {
            for c in 0..C {
                out[c] = -d * qd_j[c] - k * q_j[c] + p * contact.f_beam[c];
            }
        }
        if let Some(o) = outputs {
            self.write_outputs(&contact, z, dz, o);
        }
    }

    /// Integrates every column across the unit. `entry_jump` is the profile step the vehicle
    /// meets on entering (y0(0+) minus the elevation it comes from).
    pub fn run(&self, starts: &[ColumnStart], entry_jump: f64, rec: &mut ColumnRecords) {
        // Columns are integrated in batches of a fixed width; unused lanes stay at zero.
        match starts.len() {
            0 | 1 => self.run_batch::<1>(starts, entry_jump, rec),
            2 | 3 => self.run_batch::<3>(starts, entry_jump, rec),
            4 | 5 => self.run_batch::<5>(starts, entry_jump, rec),
            _ => unreachable!("at most 1 + VEHICLE_STATES columns"),
        }
    }

    fn run_batch<const C: usize>(
        &self,
        starts: &[ColumnStart],
        entry_jump: f64,
        rec: &mut ColumnRecords,
    ) {
        let len = self.state_len();
        let mut forcing = [0.0; C];
        let mut y = vec![[0.0; C]; len];
        for (c, s) in starts.iter().enumerate() {
            forcing[c] = s.forcing;
            for i in 0..VEHICLE_STATES {
                y[i][c] = s.vehicle[i];
            }
        }
        self.apply_jump_batch(&mut y, &forcing, entry_jump);
        match &self.exponential {
            Some(weights) => {
                let mut s = ExponentialStepper::new(len);
                self.cross(starts.len(), &forcing, y, rec, |step, y, o| {
                    self.step_exponential(weights, &mut s, step, &forcing, y, o)
                })
            }
            None => {
                let mut s = RungeKutta4Stepper::new(len);
                self.cross(starts.len(), &forcing, y, rec, |step, y, o| {
                    self.step_rk4(&mut s, step, &forcing, y, o)
                })
            }
        }
    }

    /// Steps the columns across the unit with `step` (which advances the state by one step
    /// and writes the outputs of the state it started from) and records every sample.
    fn cross<const C: usize>(
        &self,
        cols: usize,
        forcing: &[f64; C],
        mut y: Vec<[f64; C]>,
        rec: &mut ColumnRecords,
        mut step: impl FnMut(usize, &mut Vec<[f64; C]>, &mut [[f64; C]; out::COUNT]),
    ) {
        let n = self.basis.len();
        let nv = VEHICLE_STATES;
        let samples = self.steps + 1 + self.joints.len();
        rec.columns = cols;
        rec.modes = n;
        rec.t_s.clear();
        rec.t_s.reserve(samples);
        // Samples are appended in order; the buffers keep their capacity between crossings.
        rec.outputs.clear();
        rec.outputs.reserve(samples * cols * out::COUNT);
        rec.q.clear();
        rec.q.reserve(samples * cols * n);

        let record_q = |rec: &mut ColumnRecords, y: &[[f64; C]]| {
            for c in 0..cols {
                rec.q.extend(y[nv..nv + n].iter().map(|qj| qj[c]));
            }
        };
        let record_outputs = |rec: &mut ColumnRecords, o: &[[f64; C]; out::COUNT]| {
            for c in 0..cols {
                rec.outputs.extend(o.iter().map(|ok| ok[c]));
            }
        };

        let mut o = [[0.0; C]; out::COUNT];
        let dt = self.dt_s;
        let mut next_joint = self.joints.iter().copied().peekable();
        for s in 0..self.steps {
            let t = s as f64 * dt;
            if next_joint.peek() == Some(&s) {
                next_joint.next();
                // Record the state arriving at the joint, then apply its jump.
                rec.t_s.push(t);
                self.sample_outputs(2 * s, true, t, forcing, &y, &mut o);
                record_q(rec, &y);
                record_outputs(rec, &o);
                self.apply_jump_batch(&mut y, forcing, self.joint_jump_m);
            }
            rec.t_s.push(t);
            record_q(rec, &y);
            step(s, &mut y, &mut o);
            record_outputs(rec, &o);
        }
        // The exit sample, seen from inside the unit.
        let t_end = self.steps as f64 * dt;
        rec.t_s.push(t_end);
        self.sample_outputs(2 * self.steps, true, t_end, forcing, &y, &mut o);
        record_q(rec, &y);
        record_outputs(rec, &o);
        debug_assert_eq!(rec.t_s.len(), samples);
        debug_assert_eq!(rec.q.len(), samples * cols * n);

        rec.exit_vehicle.clear();
        rec.exit_beam.clear();
        for c in 0..cols {
            rec.exit_vehicle.push(VehicleState::from_fn(|i, _| y[i][c]));
            rec.exit_beam.push((nv..y.len()).map(|i| y[i][c]).collect());
        }
    }

    /// The outputs of a batch of columns at one node; returns the contact quantities.
    #[inline(always)]
    fn sample_outputs<const C: usize>(
        &self,
        node: usize,
        left: bool,
        t: f64,
        forcing: &[f64; C],
        y: &[[f64; C]],
        o: &mut [[f64; C]; out::COUNT],
    ) -> Contact<C> {
        let contact = self.contact(node, left, t, forcing, y);
        let mut dz = [[0.0; C]; VEHICLE_STATES];
        self.vehicle_rate(&contact, &y[..VEHICLE_STATES], &mut dz);
        self.write_outputs(&contact, &y[..VEHICLE_STATES], &dz, o);
        contact
    }

    /// One classical RK4 step from step index `step`.
    #[inline(always)]
    fn step_rk4<const C: usize>(
        &self,
        s: &mut RungeKutta4Stepper<C>,
        step: usize,
        forcing: &[f64; C],
        y: &mut [[f64; C]],
        o: &mut [[f64; C]; out::COUNT],
    ) {
        let dt = self.dt_s;
        let t = step as f64 * dt;
        let node = 2 * step;
        // On the flattened lanes, so that the loops vectorise.
        let axpy = |out: &mut [[f64; C]], y: &[[f64; C]], h: f64, k: &[[f64; C]]| {
            for ((o, a), b) in out
                .as_flattened_mut()
                .iter_mut()
                .zip(y.as_flattened())
                .zip(k.as_flattened())
            {
                *o = a + h * b;
            }
        };
        let RungeKutta4Stepper {
            k1,
            k2,
            k3,
            k4,
            tmp,
        } = s;
        self.derivative(node, false, t, forcing, y, k1, Some(o));
        axpy(tmp, y, 0.5 * dt, k1);
        self.derivative(node + 1, false, t + 0.5 * dt, forcing, tmp, k2, None);
        axpy(tmp, y, 0.5 * dt, k2);
        self.derivative(node + 1, false, t + 0.5 * dt, forcing, tmp, k3, None);
        axpy(tmp, y, dt, k3);
        self.derivative(node + 2, true, t + dt, forcing, tmp, k4, None);
        let h6 = dt / 6.0;
        let ks = k1
            .as_flattened()
            .iter()
            .zip(k2.as_flattened())
            .zip(k3.as_flattened())
            .zip(k4.as_flattened());
        for (yi, (((a, b), c), d)) in y.as_flattened_mut().iter_mut().zip(ks) {
            *yi += h6 * (a + 2.0 * (b + c) + d);
        }
    }

    /// One ETDRK4 step from step index `step` (the stages are those of `ExponentialWeights`).
    #[inline(always)]
    fn step_exponential<const C: usize>(
        &self,
        w: &ExponentialWeights,
        s: &mut ExponentialStepper<C>,
        step: usize,
        forcing: &[f64; C],
        y: &mut Vec<[f64; C]>,
        o: &mut [[f64; C]; out::COUNT],
    ) {
        let n = self.basis.len();
        let nv = VEHICLE_STATES;
        let dt = self.dt_s;
        let t = step as f64 * dt;
        let node = 2 * step;
        let (psi0, psi_mid, psi1) = (
            self.table.psi_at(node),
            self.table.psi_at(node + 1),
            self.table.psi_at(node + 2),
        );
        let [p, f1, f2, f3] = &w.vehicle;

        // N(y): the contact at the start of the step, which also gives the outputs.
        let cy = self.sample_outputs(node, false, t, forcing, y, o);

        let ExponentialStepper { half, a, tmp, next } = s;
        // e^{Lh/2} y, shared by stages a and b.
        propagate(&w.vehicle_half, &w.mode_half, n, y, half);
        // a = e^{Lh/2} y + P N(y)
        add_input(a, half, p, &w.mode, n, &cy.u, &cy.ud, |j, c| {
            psi0[j] * cy.f_beam[c]
        });
        let ca = self.contact(node + 1, false, t + 0.5 * dt, forcing, a);
        // b = e^{Lh/2} y + P N(a)
        add_input(tmp, half, p, &w.mode, n, &ca.u, &ca.ud, |j, c| {
            psi_mid[j] * ca.f_beam[c]
        });
        let cb = self.contact(node + 1, false, t + 0.5 * dt, forcing, tmp);
        // c = e^{Lh/2} a + P (2 N(b) − N(y))
        propagate(&w.vehicle_half, &w.mode_half, n, a, half);
        let mut u = [0.0; C];
        let mut ud = [0.0; C];
        for c in 0..C {
            u[c] = 2.0 * cb.u[c] - cy.u[c];
            ud[c] = 2.0 * cb.ud[c] - cy.ud[c];
        }
        add_input(tmp, half, p, &w.mode, n, &u, &ud, |j, c| {
            2.0 * psi_mid[j] * cb.f_beam[c] - psi0[j] * cy.f_beam[c]
        });
        let cc = self.contact(node + 2, true, t + dt, forcing, tmp);

        // y⁺ = e^{Lh} y + F_1 N(y) + 2 F_2 (N(a) + N(b)) + F_3 N(c)
        propagate(&w.vehicle_full, &w.mode_full, n, y, next);
        for i in 0..nv {
            for c in 0..C {
                next[i][c] += f1[0][i] * cy.u[c]
                    + f1[1][i] * cy.ud[c]
                    + 2.0 * (f2[0][i] * (ca.u[c] + cb.u[c]) + f2[1][i] * (ca.ud[c] + cb.ud[c]))
                    + f3[0][i] * cc.u[c]
                    + f3[1][i] * cc.ud[c];
            }
        }
        for j in 0..n {
            let [_, [aq, av], [bq, bv], [cq, cv]] = w.mode[j];
            let (p0, pm, p1) = (psi0[j], 2.0 * psi_mid[j], psi1[j]);
            for c in 0..C {
                let gy = p0 * cy.f_beam[c];
                let gab = pm * (ca.f_beam[c] + cb.f_beam[c]);
                let gc = p1 * cc.f_beam[c];
                next[nv + j][c] += aq * gy + bq * gab + cq * gc;
                next[nv + n + j][c] += av * gy + bv * gab + cv * gc;
            }
        }
        std::mem::swap(y, next);
    }

    /// The velocity impulse of a profile step, for a batch of columns.
    fn apply_jump_batch<const C: usize>(&self, y: &mut [[f64; C]], forcing: &[f64; C], jump: f64) {
        if self.contact_velocity == ContactVelocity::Total && jump != 0.0 {
            for (yi, b) in y.iter_mut().zip(self.ss.b_ud.iter()) {
                for c in 0..C {
                    yi[c] += b * forcing[c] * jump;
                }
            }
        }
    }
}

/// Work arrays of the RK4 stepping.
struct RungeKutta4Stepper<const C: usize> {
    k1: Vec<[f64; C]>,
    k2: Vec<[f64; C]>,
    k3: Vec<[f64; C]>,
    k4: Vec<[f64; C]>,
    tmp: Vec<[f64; C]>,
}

impl<const C: usize> RungeKutta4Stepper<C> {
    fn new(len: usize) -> Self {
        let v = || vec![[0.0; C]; len];
        RungeKutta4Stepper {
            k1: v(),
            k2: v(),
            k3: v(),
            k4: v(),
            tmp: v(),
        }
    }
}

/// Work arrays of the exponential stepping: e^{Lh/2} of a state, stage a, stages b and c,
/// and the next state.
struct ExponentialStepper<const C: usize> {
    half: Vec<[f64; C]>,
    a: Vec<[f64; C]>,
    tmp: Vec<[f64; C]>,
    next: Vec<[f64; C]>,
}

impl<const C: usize> ExponentialStepper<C> {
    fn new(len: usize) -> Self {
        let v = || vec![[0.0; C]; len];
        ExponentialStepper {
            half: v(),
            a: v(),
            tmp: v(),
            next: v(),
        }
    }
}

/// out = e^{L τ} y for the block-diagonal L: the vehicle block by rows, each mode's 2×2 block.
#[inline(always)]
fn propagate<const C: usize>(
    vehicle: &[[f64; VEHICLE_STATES]; VEHICLE_STATES],
    modes: &[[f64; 4]],
    n: usize,
    y: &[[f64; C]],
    out: &mut [[f64; C]],
) {
    let nv = VEHICLE_STATES;
    for i in 0..nv {
        let mut acc = [0.0; C];
        for (e, yk) in vehicle[i].iter().zip(y) {
            for c in 0..C {
                acc[c] += e * yk[c];
            }
        }
        out[i] = acc;
    }
    let (yq, yv) = y[nv..nv + 2 * n].split_at(n);
    let (oq, ov) = out[nv..nv + 2 * n].split_at_mut(n);
    for ((((m, q), v), oq), ov) in modes.iter().zip(yq).zip(yv).zip(oq).zip(ov) {
        for c in 0..C {
            oq[c] = m[0] * q[c] + m[1] * v[c];
            ov[c] = m[2] * q[c] + m[3] * v[c];
        }
    }
}

/// out = base + P N: the vehicle input P [u, u̇] and, for mode j, P_j e_2 g(j, c), where
/// g(j, c) is the modal force ψ_j f of column c.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn add_input<const C: usize>(
    out: &mut [[f64; C]],
    base: &[[f64; C]],
    p: &[[f64; VEHICLE_STATES]; 2],
    modes: &[[[f64; 2]; 4]],
    n: usize,
    u: &[f64; C],
    ud: &[f64; C],
    g: impl Fn(usize, usize) -> f64,
) {
    let nv = VEHICLE_STATES;
    for i in 0..nv {
        for c in 0..C {
            out[i][c] = base[i][c] + p[0][i] * u[c] + p[1][i] * ud[c];
        }
    }
    for j in 0..n {
        let [pq, pv] = modes[j][0];
        for c in 0..C {
            let gj = g(j, c);
            out[nv + j][c] = base[nv + j][c] + pq * gj;
            out[nv + n + j][c] = base[nv + n + j][c] + pv * gj;
        }
    }
}

/// The number of steps per unit crossing: from the fastest rate the integrator must resolve
/// and the crossing time (or the explicit count of `resolution`). Even for two spans, so that
/// the middle support is a node.
pub(crate) fn steps_per_unit(
    basis: &ModalBasis,
    ss: &VehicleStateSpace,
    irregularity: Option<&dyn Irregularity>,
    coupling: Coupling,
    speed_m_s: f64,
    resolution: &Resolution,
) -> Result<usize> {
    let span = basis.span_m;
    let spans = basis.layout.spans();
    let t_unit = basis.unit_length_m() / speed_m_s;
    let n = basis.len();

    // The rates: the highest mode stiffened by the suspension through Σψ², the vehicle's own
    // rates, the damping rate the suspension adds to the modes, and the forcing rates (passage
    // of the highest mode shape, irregularity, pulsation). RK4 resolves |λ| Δt ≲ 1 accurately
    // and is stable to |λ| Δt ≈ 2.8.
    let wn = basis.modes.last().map_or(0.0, |m| m.omega_rad_s);
    let coupling_on = coupling == Coupling::Coupled && ss.kind != VehicleKind::MovingForce;
    // The coupling's gain Σψ² at the contact: for RK4 the bound Σ max ψ_n² (Σ amplitude²),
    // for the exponential scheme the largest Σψ² the contact actually meets (tabulated once
    // per layout), which is tighter and sets its coupling-limited steps.
    let psi2 = match resolution.integrator {
        Integrator::RungeKutta4 => basis.modes.iter().map(|m| m.amplitude * m.amplitude).sum(),
        Integrator::Exponential => basis.max_psi_squared_sum(),
    };
    let (ku, cu) = if coupling_on {
        (ss.d_u.abs() * psi2, ss.d_ud.abs() * psi2)
    } else {
        (0.0, 0.0)
    };
    let lambda_n = basis.modes.last().map_or(0.0, |m| m.shape.lambda());
    let irr_rate = irregularity.map_or(0.0, |i| i.max_wavenumber_rad_per_m(span) * speed_m_s);
    let forcing_rate = lambda_n / span * speed_m_s + irr_rate + ss.pulsating_rad_s;
    let rate = match resolution.integrator {
        Integrator::RungeKutta4 => (wn * wn + ku)
            .sqrt()
            .max(cu)
            .max(ss.highest_rate)
            .max(forcing_rate),
        Integrator::Exponential => {
            // Only the coupling is integrated. Frozen at one position, it has rank ≤ 3 and its
            // non-zero eigenvalues solve λ² − d_ud S λ − S c·b_ud = 0 (S = Σψ²): the damping
            // loop, about c_p Σψ². Its stiffness terms act through the exact propagators: on
            // the modes as a shift √(k_p Σψ²), and around the loop beam → vehicle → beam as
            // (S |c·b_u|)^(1/4).
            let (loop_damping, loop_stiffness) = if coupling_on {
                let (d, k) = (cu, psi2 * ss.c.dot(&ss.b_ud).abs());
                (
                    0.5 * (d + (d * d + 4.0 * k).sqrt()),
                    (psi2 * ss.c.dot(&ss.b_u).abs()).sqrt().sqrt(),
                )
            } else {
                (0.0, 0.0)
            };
            let coupling_rate = loop_damping.max(ku.sqrt()).max(loop_stiffness);
            // The peaks are read from the samples at the steps: the highest mode's ripple
            // must be sampled finely enough for the interpolation (`max_mode_omega_dt`).
            let sampling = wn * resolution.max_omega_dt / resolution.max_mode_omega_dt;
            coupling_rate.max(forcing_rate).max(sampling)
        }
    };
    let mut steps = match resolution.steps_per_unit {
        Some(s) => s.max(1),
        None => {
            let by_rate = (rate * t_unit / resolution.max_omega_dt).ceil() as usize;
            by_rate.max(resolution.min_steps_per_span * spans)
        }
    };
    if spans == 2 && steps % 2 == 1 {
        steps += 1; // the middle support must be a node
    }
    if steps > 50_000_000 / n.max(1) {
        return Err(Error::Numerical(format!(
            "the time grid would need {steps} steps per unit: the fastest rate in the system \
             is {rate:.3e} rad/s (highest mode {wn:.3e}, forcing {forcing_rate:.3e}) over a \
             crossing of {t_unit:.3e} s; keep fewer modes, a faster speed or a coarser \
             irregularity"
        )));
    }
    Ok(steps)
}

/// The state of `VEHICLE_STATES` used by a state space, as a unit vector.
pub(crate) fn unit_vehicle_state(j: usize) -> VehicleState {
    let mut z = VehicleState::zeros();
    if j < VEHICLE_STATES {
        z[j] = 1.0;
    }
    z
}
