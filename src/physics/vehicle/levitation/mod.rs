//! The levitation stage: what carries a frame (the two-stage vehicle's primary mass, each of a
//! train's levitation frames) on the guideway, and pulls the guideway down by as much
//! (docs/model.md §13).
//!
//! Coordinates as the vehicles': y the frame's upward displacement from static equilibrium,
//! ū the guideway's downward displacement under the magnet (its deflection and the running
//! surface, averaged over the magnet), so the gap opens by g − g0 = −(y + ū). A stage's force F
//! on the frame (upward, beyond the static load) is the force on the guideway (downward). Each
//! kind owns its parameters, its internal states, its force law and what follows from it:
//! - its law about the operating point (`LinearStage`): the superposable form the unit map's
//!   many columns and every frequency-domain regime use;
//! - its full law, possibly nonlinear, for one column at a time (`Levitation::force_full`);
//! - its k/c and f/ζ forms (`Levitation::ratios`, `Levitation::from_ratios`).
//!
//! No other file reads a stage's stiffness or damping: they go through this type.

mod maxwell;
mod passive;

pub use maxwell::Maxwell;
pub use passive::Passive;

use nalgebra::Complex;
use serde::{Deserialize, Serialize};

use crate::error::Result;

/// The most internal states a stage may have (a controlled magnet's coil current and its
/// integrator).
pub const MAX_STAGE_STATES: usize = 2;

/// A levitation stage.
#[non_exhaustive]
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Levitation {
    /// The report's primary spring and damper (Fig. 8): a stand-in for the gap control.
    Passive(Passive),
    /// A spring in parallel with a Maxwell arm (a spring in series with a damper): one internal
    /// state, the arm's damper displacement.
    Maxwell(Maxwell),
}

/// A stage's frequency and damping ratio against the mass it carries (Eq. 31's forms).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StageRatios {
    /// ω = √(k/m) for the stage's stiffness k and the mass m it carries, rad/s.
    pub omega_rad_s: f64,
    /// ζ = c/(2 m ω).
    pub damping_ratio: f64,
}

/// The inputs a stage's law reads, one frame: [y, ẏ, ū, ū̇, ÿ].
pub type StageInputs = [f64; 5];

/// A stage's law about its operating point, one frame (every coefficient per frame):
///
/// F = −(k_y y + c_y ẏ) − (k_u ū + c_u ū̇) + h·z,
/// ż = A z + B [y, ẏ, ū, ū̇, ÿ],
///
/// with z its `states` internal states. The frame's own part k_y y + c_y ẏ goes with the car's
/// terms (`MaglevTrain::car_dynamics`), the guideway's part and h·z are the input the frame
/// meets; a passive spring has k_y = k_u, c_y = c_u and no states.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearStage {
    /// k_y, N/m.
    pub frame_stiffness_n_per_m: f64,
    /// c_y, N·s/m.
    pub frame_damping_ns_per_m: f64,
    /// k_u, N/m.
    pub guideway_stiffness_n_per_m: f64,
    /// c_u, N·s/m.
    pub guideway_damping_ns_per_m: f64,
    /// The internal states, at most `MAX_STAGE_STATES`.
    pub states: usize,
    /// h, N per unit of each state.
    pub h: [f64; MAX_STAGE_STATES],
    /// A, row by row.
    pub a: [[f64; MAX_STAGE_STATES]; MAX_STAGE_STATES],
    /// B, row by row, its columns the inputs [y, ẏ, ū, ū̇, ÿ].
    pub b: [StageInputs; MAX_STAGE_STATES],
}

impl LinearStage {
    /// A spring k and damper c between the frame and the guideway.
    pub fn spring_damper(k: f64, c: f64) -> Self {
        LinearStage {
            frame_stiffness_n_per_m: k,
            frame_damping_ns_per_m: c,
            guideway_stiffness_n_per_m: k,
            guideway_damping_ns_per_m: c,
            states: 0,
            h: [0.0; MAX_STAGE_STATES],
            a: [[0.0; MAX_STAGE_STATES]; MAX_STAGE_STATES],
            b: [[0.0; 5]; MAX_STAGE_STATES],
        }
    }

    /// The frame's own part k_y y + c_y ẏ (which the frame's force subtracts).
    #[inline(always)]
    pub fn restoring(&self, y: f64, yd: f64) -> f64 {
        self.frame_stiffness_n_per_m * y + self.frame_damping_ns_per_m * yd
    }

    /// The guideway's part −k_u ū − c_u ū̇.
    #[inline(always)]
    pub fn input(&self, u: f64, ud: f64) -> f64 {
        -self.guideway_stiffness_n_per_m * u - self.guideway_damping_ns_per_m * ud
    }

    /// The whole force F from the guideway's part `input` (with h·z) and the frame's motion.
    #[inline(always)]
    pub fn dynamic(&self, input: f64, y: f64, yd: f64) -> f64 {
        input - self.frame_stiffness_n_per_m * y - self.frame_damping_ns_per_m * yd
    }

    /// h·z.
    #[inline(always)]
    pub fn state_force(&self, z: &[f64]) -> f64 {
        (0..self.states).map(|i| self.h[i] * z[i]).sum()
    }

    /// ż = A z + B [y, ẏ, ū, ū̇, ÿ] into `dz`.
    #[inline(always)]
    pub fn state_rates(&self, z: &[f64], inputs: StageInputs, dz: &mut [f64]) {
        for i in 0..self.states {
            let mut r = 0.0;
            for j in 0..self.states {
                r += self.a[i][j] * z[j];
            }
            for (b, x) in self.b[i].iter().zip(inputs) {
                r += b * x;
            }
            dz[i] = r;
        }
    }

    /// The dynamic stiffnesses at the Laplace variable s, the internal states eliminated:
    /// F = −K_y(s) y − K_u(s) ū, [K_y, K_u].
    pub fn dynamic_stiffness(&self, s: Complex<f64>) -> [Complex<f64>; 2] {
        let mut ky =
            Complex::new(self.frame_stiffness_n_per_m, 0.0) + s * self.frame_damping_ns_per_m;
        let mut ku =
            Complex::new(self.guideway_stiffness_n_per_m, 0.0) + s * self.guideway_damping_ns_per_m;
        if self.states > 0 {
            // z = (sI − A)⁻¹ B [y, s y, ū, s ū, s² y] and F gains h·z.
            let force = |z: Vec<Complex<f64>>| -> Complex<f64> {
                (0..z.len()).map(|i| z[i] * self.h[i]).sum()
            };
            ky -= force(self.response(s, &|b| b[0] + s * b[1] + s * s * b[4]));
            ku -= force(self.response(s, &|b| b[2] + s * b[3]));
        }
        [ky, ku]
    }

    /// The states' harmonic response z = (sI − A)⁻¹ r at the Laplace variable s to the input
    /// whose i-th row is `row(B_i)` (zero where sI − A is singular).
    fn response(
        &self,
        s: Complex<f64>,
        row: &dyn Fn(&StageInputs) -> Complex<f64>,
    ) -> Vec<Complex<f64>> {
        let n = self.states;
        let m = nalgebra::DMatrix::from_fn(n, n, |i, j| {
            let d = if i == j { s } else { Complex::new(0.0, 0.0) };
            d - self.a[i][j]
        });
        let rhs = nalgebra::DVector::from_fn(n, |i, _| row(&self.b[i]));
        m.lu().solve(&rhs).map_or_else(
            || vec![Complex::new(0.0, 0.0); n],
            |z| z.iter().copied().collect(),
        )
    }

    /// Each internal state's size when the frame moves by `y_m` at ω (with the guideway still;
    /// where a state does not follow the frame, when the guideway moves so), the scale a
    /// convergence test measures it on: |(iω I − A)⁻¹ B [1, iω, 0, 0, −ω²]| y_m.
    pub fn state_scales(&self, y_m: f64, omega_rad_s: f64) -> [f64; MAX_STAGE_STATES] {
        let n = self.states;
        let mut out = [y_m; MAX_STAGE_STATES];
        if n == 0 {
            return out;
        }
        let s = Complex::new(0.0, omega_rad_s);
        let frame = self.response(s, &|b| b[0] + s * b[1] - omega_rad_s * omega_rad_s * b[4]);
        let guideway = self.response(s, &|b| b[2] + s * b[3]);
        for i in 0..n {
            let (f, g) = (frame[i].norm() * y_m, guideway[i].norm() * y_m);
            let size = if f > 0.0 { f } else { g };
            if size.is_finite() && size > 0.0 {
                out[i] = size;
            }
        }
        out
    }

    /// An upper estimate of the rates the stage adds where it couples the frame to modes of
    /// coupling gain `g` (Σ ψ̄², 1/kg): √(|k_u| g) + |c_u| g.
    pub fn coupling_rate(&self, g: f64) -> f64 {
        (self.guideway_stiffness_n_per_m.abs() * g).sqrt()
            + self.guideway_damping_ns_per_m.abs() * g
    }

    /// An upper estimate of the internal states' own fastest rate, 1/s (Gershgorin on A).
    pub fn own_rate(&self) -> f64 {
        (0..self.states)
            .map(|i| (0..self.states).map(|j| self.a[i][j].abs()).sum::<f64>())
            .fold(0.0, f64::max)
    }
}

impl Levitation {
    /// Checks every parameter, naming its key.
    pub fn validate(&self) -> Result<()> {
        match self {
            Levitation::Passive(p) => p.validate(),
            Levitation::Maxwell(m) => m.validate(),
        }
    }

    /// The passive spring and damper, if it is one.
    pub fn passive(&self) -> Option<&Passive> {
        match self {
            Levitation::Passive(p) => Some(p),
            _ => None,
        }
    }

    /// Its law about the operating point.
    pub fn linear(&self) -> LinearStage {
        match self {
            Levitation::Passive(p) => p.linear(),
            Levitation::Maxwell(m) => m.linear(),
        }
    }

    /// Its internal states a frame.
    pub fn states(&self) -> usize {
        self.linear().states
    }

    /// Whether it is a spring and a damper alone (no internal state, a linear law): what the
    /// point vehicle's crossing integrates (`physics::crossing`).
    pub fn is_spring_damper(&self) -> bool {
        matches!(self, Levitation::Passive(_))
    }

    /// The stiffness and damping it stands for, [k, c]: a spring and damper's own; with
    /// internal states, the dynamic stiffness K_y(iω) = k + iωc at the natural frequency
    /// ω = √(k/m) of the mass m it carries (found by fixed-point iteration).
    pub fn equivalent(&self, carried_kg: f64) -> [f64; 2] {
        let l = self.linear();
        if l.states == 0 {
            return [l.frame_stiffness_n_per_m, l.frame_damping_ns_per_m];
        }
        let mut k = l.frame_stiffness_n_per_m;
        let mut c = l.frame_damping_ns_per_m;
        for _ in 0..50 {
            let w = (k.max(0.0) / carried_kg).sqrt();
            if w == 0.0 {
                break;
            }
            let [ky, _] = l.dynamic_stiffness(Complex::new(0.0, w));
            let (k1, c1) = (ky.re, ky.im / w);
            let done = (k1 - k).abs() <= 1e-12 * k.abs();
            (k, c) = (k1, c1);
            if done {
                break;
            }
        }
        [k, c]
    }

    /// The stiffness that carries a settled load, N/m: K_y(0), the frame's dynamic stiffness
    /// at rest (a spring and damper's k; infinite where an integrator removes a steady gap
    /// change).
    pub fn static_stiffness(&self) -> f64 {
        let l = self.linear();
        if l.states == 0 {
            return l.frame_stiffness_n_per_m;
        }
        let k = l.dynamic_stiffness(Complex::new(0.0, 0.0))[0].re;
        if k.is_finite() { k } else { f64::INFINITY }
    }

    /// Eq. 31's forms against the mass it carries: ω = √(k/m), ζ = c/(2 m ω) for its
    /// equivalent k and c (`equivalent`).
    pub fn ratios(&self, carried_kg: f64) -> StageRatios {
        let [k, c] = self.equivalent(carried_kg);
        let omega_rad_s = (k / carried_kg).sqrt();
        StageRatios {
            omega_rad_s,
            damping_ratio: c / (2.0 * carried_kg * omega_rad_s),
        }
    }

    /// A passive stage from Eq. 31's frequency and damping ratio against the mass it carries.
    pub fn from_ratios(carried_kg: f64, frequency_hz: f64, damping_ratio: f64) -> Self {
        let w = 2.0 * std::f64::consts::PI * frequency_hz;
        let [k, c] = super::spring_of_omega(carried_kg, w, damping_ratio);
        Levitation::Passive(Passive {
            stiffness_n_per_m: k,
            damping_ns_per_m: c,
        })
    }

    /// Its `[vehicle.levitation]` model name.
    pub fn model_name(&self) -> &'static str {
        match self {
            Levitation::Passive(_) => "passive",
            Levitation::Maxwell(_) => "maxwell",
        }
    }

    /// Its parameters as problem-file keys under `[vehicle]` and their values, in the order
    /// a file lists them (what `io::writer` writes back).
    pub fn keys(&self) -> Vec<(&'static str, f64)> {
        match self {
            Levitation::Passive(p) => p.keys(),
            Levitation::Maxwell(m) => m.keys(),
        }
    }

    /// The value of one of its design keys (`vehicle.<key>`), where it has it: its own keys,
    /// and its frequency and damping ratio against the mass it carries.
    pub fn value_of(&self, key: &str, carried_kg: f64) -> Option<f64> {
        if let Some((_, v)) = self.keys().into_iter().find(|(k, _)| *k == key) {
            return Some(v);
        }
        let r = self.ratios(carried_kg);
        match key {
            "primary_frequency_hz" => Some(r.omega_rad_s / (2.0 * std::f64::consts::PI)),
            "primary_damping_ratio" => Some(r.damping_ratio),
            _ => None,
        }
    }
}
