//! The coupled equations of a maglev train over a set of units ("slots"), and their stepping
//! by Lawson's RK4: the modes' own motion exactly, the rest (the cars, the magnets' coupling
//! and loads) by RK4 on top (docs/model.md §12).

use crate::error::{Error, Result};
use crate::physics::crossing::{Coupling, MAX_SAMPLES_PER_UNIT};
use crate::physics::guideway::ModalBasis;
use crate::physics::regime::Analysis;
use crate::physics::regime::peaks::free_propagator;
use crate::physics::vehicle::{CarDynamics, MaglevTrain};

/// The fewest steps over one unit.
pub(super) const MIN_STEPS_PER_UNIT: usize = 200;

/// Which units the state carries.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Slots {
    /// The steady state's: slot 0 is the unit the first magnet's front is on, slot j the unit
    /// it entered j units earlier, as many as the train can load at once.
    Behind,
    /// A line of this many units from rest: slot j is unit j of the line, whose start the
    /// first magnet's front reaches j units of travel after t = 0.
    Line(usize),
}

/// The train, the unit and the speed, arranged for stepping.
pub(super) struct Coupled<'a> {
    pub(super) basis: &'a ModalBasis,
    pub(super) car: CarDynamics,
    /// Modes a slot, slots, frames a car, cars.
    pub(super) n: usize,
    pub(super) slots: usize,
    pub(super) frames_per_car: usize,
    pub(super) cars: usize,
    /// Where slot j starts, relative to slot 0, along the first magnet's travel, m: −jU for
    /// the steady state's slots behind, +jU along a line.
    slot_start_m: f64,
    /// Each frame's magnet front edge behind the first magnet's, m.
    offsets_m: Vec<f64>,
    magnet_m: f64,
    /// Each frame's static load, N.
    weights_n: Vec<f64>,
    kp: f64,
    cp: f64,
    frame_mass_kg: f64,
    coupled: bool,
    pub(super) unit_m: f64,
    pub(super) v: f64,
}

/// ψ̄ and dψ̄/dx of every frame over every slot's modes at one instant: [frame][slot·n + k],
/// set only on the slots each frame's magnet is on.
pub(super) struct Shapes {
    mean: Vec<f64>,
    rate: Vec<f64>,
    /// Each frame's slots with its magnet on them, [first, last + 1) (empty: none).
    on: Vec<(usize, usize)>,
    scratch: Vec<f64>,
}

/// What the right-hand side also returns for recording: each frame's ū, ū̇ and force.
#[derive(Default)]
pub(super) struct FrameOutputs {
    pub(super) u: Vec<f64>,
    pub(super) ud: Vec<f64>,
    pub(super) force: Vec<f64>,
}

impl<'a> Coupled<'a> {
    pub(super) fn new(
        basis: &'a ModalBasis,
        train: &MaglevTrain,
        v: f64,
        coupling: Coupling,
        slots: Slots,
    ) -> Self {
        let unit_m = basis.unit_length_m();
        let loaded = train.loaded_length_m();
        let (slots, slot_start_m) = match slots {
            Slots::Behind => ((loaded / unit_m).ceil() as usize + 1, -unit_m),
            Slots::Line(units) => (units, unit_m),
        };
        Coupled {
            basis,
            car: train.car_dynamics(),
            n: basis.len(),
            slots,
            slot_start_m,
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

    pub(super) fn frames(&self) -> usize {
        self.offsets_m.len()
    }
    /// Vehicle degrees of freedom.
    pub(super) fn nd(&self) -> usize {
        self.cars * self.car.dofs
    }
    /// Guideway coordinates q over every slot.
    pub(super) fn ng(&self) -> usize {
        self.n * self.slots
    }
    /// The full state's length.
    pub(super) fn dim(&self) -> usize {
        2 * self.nd() + 2 * self.ng()
    }
    /// The entry state's length: the vehicle and slots 1..m−1.
    pub(super) fn entry_dim(&self) -> usize {
        2 * self.nd() + 2 * self.n * (self.slots - 1)
    }
    /// The vehicle dof of frame f.
    pub(super) fn frame_dof(&self, f: usize) -> usize {
        (f / self.frames_per_car) * self.car.dofs + f % self.frames_per_car
    }

    pub(super) fn shapes(&self) -> Shapes {
        let w = self.frames() * self.ng();
        Shapes {
            mean: vec![0.0; w],
            rate: vec![0.0; w],
            on: vec![(0, 0); self.frames()],
            scratch: vec![0.0; 2 * self.n],
        }
    }

    /// ψ̄ and dψ̄/dx of every frame on every slot its magnet is on, with the first magnet's
    /// front `s_m` along its travel from slot 0's start.
    pub(super) fn shapes_at(&self, s_m: f64, sh: &mut Shapes) {
        let (n, ng) = (self.n, self.ng());
        let (lo, hi) = sh.scratch.split_at_mut(n);
        for (f, &a) in self.offsets_m.iter().enumerate() {
            let (mut first, mut last) = (usize::MAX, 0);
            for j in 0..self.slots {
                let front = s_m - j as f64 * self.slot_start_m - a;
                if !self.on_unit(front) {
                    continue;
                }
                let at = f * ng + j * n;
                self.basis.spread_shapes(
                    front,
                    self.magnet_m,
                    &mut sh.mean[at..at + n],
                    Some(&mut sh.rate[at..at + n]),
                    lo,
                    hi,
                );
                first = first.min(j);
                last = j + 1;
            }
            // The magnet's slots are contiguous (the fronts are monotone in j).
            sh.on[f] = if first == usize::MAX {
                (0, 0)
            } else {
                (first, last)
            };
        }
    }

    /// A sliver of travel, m: shapes taken this far after or before a joint are its right
    /// or left limit. A point magnet's ū̇ jumps there (ψ' ≠ 0 at the support), and the
    /// first magnet's front is on a joint at every sample that starts a unit; the sliver is
    /// far above the rounding of v·t and far below anything the shapes resolve.
    pub(super) fn joint_eps_m(&self) -> f64 {
        1e-9 * self.unit_m
    }

    /// Whether a magnet with its front `front_m` into a unit has any of its length on it
    /// (where `ModalBasis::spread_shapes` is not zero).
    fn on_unit(&self, front_m: f64) -> bool {
        if self.magnet_m == 0.0 {
            (0.0..=self.unit_m).contains(&front_m)
        } else {
            front_m > 0.0 && front_m - self.magnet_m < self.unit_m
        }
    }

    /// N(x), the part of ẋ = L x + N(x) that the modes' exact propagation L leaves, with the
    /// shapes of the instant, for a column whose static loads are scaled by `forcing` (1: the
    /// particular column; 0: a homogeneous one): the cars' own motion and what the magnets
    /// put on the cars and the modes. Its vehicle half is the whole of ẏ and ÿ.
    pub(super) fn rhs(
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
        // q̇ and the modes' own −2ζω q̇ − ω² q are L's.
        dq.fill(0.0);
        dqd.fill(0.0);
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
        // The magnets: what each frame meets of the guideway, and what it puts on it.
        let mut rec = rec;
        for f in 0..self.frames() {
            // Only the slots the magnet is on: elsewhere its ψ̄ is zero.
            let (j0, j1) = sh.on[f];
            let on = j0 * n..j1 * n;
            let (pm, pr) = (
                &sh.mean[f * ng..(f + 1) * ng][on.clone()],
                &sh.rate[f * ng..(f + 1) * ng][on.clone()],
            );
            let (q, qd) = (&q[on.clone()], &qd[on.clone()]);
            let (mut u, mut ud) = (0.0, 0.0);
            for i in 0..pm.len() {
                u += pm[i] * q[i];
                ud += pm[i] * qd[i] + self.v * pr[i] * q[i];
            }
            let dof = self.frame_dof(f);
            let input = -self.kp * u - self.cp * ud;
            dyd[dof] += input / self.frame_mass_kg;
            let dynamic = input - self.kp * y[dof] - self.cp * yd[dof];
            let force = forcing * self.weights_n[f] + if self.coupled { dynamic } else { 0.0 };
            if force != 0.0 {
                for (d, p) in dqd[on].iter_mut().zip(pm) {
                    *d += force * p;
                }
            }
            if let Some(r) = rec.as_deref_mut() {
                r.u[f] = u;
                r.ud[f] = ud;
                r.force[f] = forcing * self.weights_n[f] + dynamic;
            }
        }
    }

    /// The fastest rate RK4 meets in N, 1/s (an estimate from above): the car's own (a
    /// Gershgorin bound), the stiffening and damping the magnets add to the modes, and the
    /// rates the magnets meet the modes with. The modes' own frequencies are L's, exact.
    pub(super) fn explicit_rate(&self, train: &MaglevTrain) -> f64 {
        let lambda_n = self.basis.modes.last().map_or(0.0, |m| m.shape.lambda());
        let mut load = lambda_n / self.basis.span_m * self.v;
        if self.magnet_m > 0.0 {
            load = load.max(self.v / self.magnet_m);
        }
        // Coupled, the suspension stiffens and damps the modes by k_p G and c_p G, G = Σ_f
        // ψ̄_f ψ̄_fᵀ over every slot's modes; its largest eigenvalue is at most its trace.
        let coupling = if self.coupled {
            let g = self.coupling_trace();
            (self.kp * g).sqrt() + self.cp * g
        } else {
            0.0
        };
        (train.highest_rate() + coupling).max(load)
    }

    /// The largest trace Σ_f |ψ̄_f|² of the coupling over the first magnet's travel along one
    /// unit, sampled at `COUPLING_SAMPLES` positions (the traces vary on the scale of the
    /// highest mode's half wave, several samples apart).
    fn coupling_trace(&self) -> f64 {
        let mut sh = self.shapes();
        let ng = self.ng();
        (0..COUPLING_SAMPLES)
            .map(|k| {
                self.shapes_at(self.unit_m * k as f64 / COUPLING_SAMPLES as f64, &mut sh);
                (0..self.frames())
                    .map(|f| {
                        let (j0, j1) = sh.on[f];
                        sh.mean[f * ng + j0 * self.n..f * ng + j1 * self.n]
                            .iter()
                            .map(|p| p * p)
                            .sum::<f64>()
                    })
                    .sum::<f64>()
            })
            .fold(0.0, f64::max)
    }
}

/// Where `Coupled::coupling_trace` samples the first magnet's travel over one unit.
const COUPLING_SAMPLES: usize = 64;

/// Lawson's RK4 over every column at once (the shapes are shared by the columns): with E(τ)
/// the modes' exact free propagation over τ (`free_propagator`; the identity on the vehicle),
/// x(t + h) = E(h) x + h/6 [E(h) k1 + 2 E(h/2) (k2 + k3) + k4], each k_i = N at the stage
/// state the modes have been carried to (J. D. Lawson, SIAM J. Numer. Anal. 4, 1967, 372-380:
/// RK4's order, with the modes' frequencies no longer bounding the step).
pub(super) struct Rk4 {
    k: [Vec<f64>; 4],
    tmp: Vec<f64>,
    carried: Vec<f64>,
    /// E(h/2) of each mode, for the step `half_step_s` was built for.
    half: Vec<[f64; 4]>,
    half_step_s: f64,
    pub(super) sh: [Shapes; 3],
}

impl Rk4 {
    pub(super) fn new(cp: &Coupled<'_>) -> Self {
        let d = cp.dim();
        Rk4 {
            k: std::array::from_fn(|_| vec![0.0; d]),
            tmp: vec![0.0; d],
            carried: vec![0.0; d],
            half: Vec::new(),
            half_step_s: f64::NAN,
            sh: [cp.shapes(), cp.shapes(), cp.shapes()],
        }
    }

    /// x ← E(h/2) x: every slot's modes carried freely over half a step.
    fn carry(cp: &Coupled<'_>, half: &[[f64; 4]], x: &mut [f64]) {
        let (v0, ng, n) = (2 * cp.nd(), cp.ng(), cp.n);
        let (q, qd) = x[v0..].split_at_mut(ng);
        for (i, (a, b)) in q.iter_mut().zip(qd.iter_mut()).enumerate() {
            let p = &half[i % n];
            (*a, *b) = (p[0] * *a + p[1] * *b, p[2] * *a + p[3] * *b);
        }
    }

    /// Steps every column of `cols` (each `dim` long, with its forcing) from t to t + h; the
    /// shapes at t (their right limit) must be in `sh[0]`, and those at t + h (their left
    /// limit, `Coupled::joint_eps_m` before) are left there.
    pub(super) fn step(
        &mut self,
        cp: &Coupled<'_>,
        t: f64,
        h: f64,
        cols: &mut [f64],
        forcing: &[f64],
    ) {
        if self.half_step_s != h {
            self.half = cp
                .basis
                .modes
                .iter()
                .map(|m| free_propagator(m.omega_rad_s, m.damping_ratio, 0.5 * h))
                .collect();
            self.half_step_s = h;
        }
        let d = cp.dim();
        cp.shapes_at(cp.v * (t + 0.5 * h), &mut self.sh[1]);
        cp.shapes_at(cp.v * (t + h) - cp.joint_eps_m(), &mut self.sh[2]);
        let (tmp, ex, e) = (&mut self.tmp, &mut self.carried, &self.half);
        for (x, &fc) in cols.chunks_exact_mut(d).zip(forcing) {
            let [k1, k2, k3, k4] = &mut self.k;
            cp.rhs(&self.sh[0], x, fc, k1, None);
            // k2 at E(h/2)(x + h/2 k1).
            for i in 0..d {
                tmp[i] = x[i] + 0.5 * h * k1[i];
            }
            Self::carry(cp, e, tmp);
            cp.rhs(&self.sh[1], tmp, fc, k2, None);
            // k3 at E(h/2) x + h/2 k2.
            ex.copy_from_slice(x);
            Self::carry(cp, e, ex);
            for i in 0..d {
                tmp[i] = ex[i] + 0.5 * h * k2[i];
            }
            cp.rhs(&self.sh[1], tmp, fc, k3, None);
            // k4 at E(h/2)(E(h/2) x + h k3).
            for i in 0..d {
                tmp[i] = ex[i] + h * k3[i];
            }
            Self::carry(cp, e, tmp);
            cp.rhs(&self.sh[2], tmp, fc, k4, None);
            // x ← E(h/2)[E(h/2)(x + h/6 k1) + h/3 (k2 + k3)] + h/6 k4.
            for i in 0..d {
                x[i] += h / 6.0 * k1[i];
            }
            Self::carry(cp, e, x);
            for i in 0..d {
                x[i] += h / 3.0 * (k2[i] + k3[i]);
            }
            Self::carry(cp, e, x);
            for i in 0..d {
                x[i] += h / 6.0 * k4[i];
            }
        }
        self.sh.swap(0, 2);
    }
}

/// The steps over one unit: ρ·Δt ≤ `max_omega_dt` for the fastest rate of N, and the highest
/// mode sampled at ω_N·Δt ≤ `max_mode_omega_dt` for the peaks read from the samples, at least
/// `MIN_STEPS_PER_UNIT` (or the analysis's explicit count).
pub(super) fn time_grid(
    cp: &Coupled<'_>,
    train: &MaglevTrain,
    analysis: &Analysis,
) -> Result<(f64, usize)> {
    let t_unit = cp.unit_m / cp.v;
    let r = &analysis.resolution;
    let wn = cp.basis.modes.last().map_or(0.0, |m| m.omega_rad_s);
    let rate = cp
        .explicit_rate(train)
        .max(wn * r.max_omega_dt / r.max_mode_omega_dt);
    let steps = match r.steps_per_unit {
        Some(s) => s.max(1),
        None => ((rate * t_unit / r.max_omega_dt).ceil() as usize).max(MIN_STEPS_PER_UNIT),
    };
    let limit = MAX_SAMPLES_PER_UNIT / (cp.ng() + 1);
    if steps > limit {
        return Err(Error::TooManySteps {
            steps,
            limit,
            fastest_rate_rad_s: rate,
            crossing_s: t_unit,
        });
    }
    Ok((t_unit / steps as f64, steps))
}
