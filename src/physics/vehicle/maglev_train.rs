//! The distributed-magnet maglev train (`model = "maglev-train"`): `cars` rigid cabins, each
//! with bounce and pitch, standing on secondary springs and dampers, one on each of the car's
//! levitation frames; each frame a mass on its own primary suspension to the guideway, its
//! magnet force spread uniformly over `magnet_length_m` (docs/model.md §12).
//!
//! Coordinates are upward from static equilibrium on a rigid, level guideway, as for the
//! two-stage vehicle (gravity drops out); θ is the cabin's pitch, nose up, so a point e ahead
//! of the cabin's centre rises by y_c + e θ. Frame f's gap change is y_f + ū_f, with ū_f the
//! guideway's deflection averaged over its magnet, the work-conjugate of a force spread
//! uniformly over it. The cars are coupled to each other only through the guideway: the
//! inter-car joints carry no vertical force in this model.
//!
//! The frequency forms follow the two-stage model frame by frame (Eq. 31), against each
//! frame's share of the car: ω_p² = k_p / (m_f + m_c/F) per frame, and for the cabin's bounce
//! on its F supports ω_s² = F k_s / m_c (`MaglevTrain::ratios`). One car with one frame at its centre and a point
//! magnet is then exactly the two-stage vehicle with m_p = m_f, m_s = m_c.

use serde::{Deserialize, Serialize};

use super::{ForceTrain, Levitation, SuspensionRatios, spring_ratios};
use crate::error::{Result, invalid, require_positive};
use crate::units::G_M_S2;

/// The most cars a train may have.
pub const MAX_CARS: usize = 20;
/// The most levitation frames a car may have.
pub const MAX_FRAMES_PER_CAR: usize = 40;

/// A train of identical cars on levitation frames (docs/model.md §12).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MaglevTrain {
    /// Number of cars (sections), coupled only through the guideway.
    pub cars: usize,
    /// Each car's length, m; car k starts k car lengths behind the first car's nose.
    pub car_length_m: f64,
    /// Each frame's magnet centre, m behind its car's nose.
    pub frame_positions_m: Vec<f64>,
    /// Each frame's secondary support on the cabin, m behind the car's nose (the lever arm of
    /// the cabin's pitch), one a frame in the frames' order.
    pub secondary_positions_m: Vec<f64>,
    /// The length over which each frame's magnet force is spread, m (0: a point force).
    pub magnet_length_m: f64,
    /// m_f: one levitation frame with its magnets, kg.
    pub frame_mass_kg: f64,
    /// m_c: the cabin (car body), kg, with its centre of mass at the car's middle.
    pub cabin_mass_kg: f64,
    /// I_c: the cabin's pitch inertia about its centre of mass, kg·m².
    pub cabin_pitch_inertia_kg_m2: f64,
    /// Each frame's levitation stage (the report's k_p, c_p for a passive one).
    pub levitation: Levitation,
    /// k_s: one secondary support's stiffness, N/m.
    pub secondary_stiffness_n_per_m: f64,
    /// c_s: one secondary support's damping, N·s/m.
    pub secondary_damping_ns_per_m: f64,
}

/// One car's equations of motion about static equilibrium, M ÿ + C ẏ + K y = g, with the
/// degrees of freedom [y_f for each frame, y_c, θ (when the supports give the pitch a
/// stiffness)], stored as M⁻¹K and M⁻¹C (row-major, `dofs`²) and the inverse masses.
#[derive(Clone, Debug, PartialEq)]
pub struct CarDynamics {
    /// Degrees of freedom of one car: frames + bounce (+ pitch).
    pub dofs: usize,
    /// Whether θ is a degree of freedom.
    pub pitch: bool,
    /// M⁻¹K, row-major.
    pub minv_k: Vec<f64>,
    /// M⁻¹C, row-major.
    pub minv_c: Vec<f64>,
    /// Each support's lever arm e_i ahead of the cabin's centre, m.
    pub lever_m: Vec<f64>,
    /// Each frame's stage about its operating point: its own k_y, c_y are in K and C.
    pub stage: super::LinearStage,
}

impl MaglevTrain {
    /// Checks every field, naming its key.
    pub fn validate(&self) -> Result<()> {
        if self.cars == 0 || self.cars > MAX_CARS {
            return Err(invalid("cars", self.cars, &format!("1 to {MAX_CARS} cars")));
        }
        require_positive("car_length_m", self.car_length_m)?;
        let f = self.frame_positions_m.len();
        if f == 0 || f > MAX_FRAMES_PER_CAR {
            return Err(invalid(
                "frames_per_car",
                f,
                &format!("1 to {MAX_FRAMES_PER_CAR} frames a car"),
            ));
        }
        let within = |key: &str, xs: &[f64]| -> Result<()> {
            for &x in xs {
                if !(x.is_finite() && (0.0..=self.car_length_m).contains(&x)) {
                    return Err(invalid(
                        key,
                        x,
                        &format!(
                            "positions from 0 to car_length_m ({} m), m behind the car's nose",
                            self.car_length_m
                        ),
                    ));
                }
            }
            Ok(())
        };
        within("frame_positions_m", &self.frame_positions_m)?;
        if self.secondary_positions_m.len() != f {
            return Err(invalid(
                "secondary_positions_m",
                format!("{} positions", self.secondary_positions_m.len()),
                &format!("one support a frame ({f} here, as frames_per_car)"),
            ));
        }
        within("secondary_positions_m", &self.secondary_positions_m)?;
        for w in self.frame_positions_m.windows(2) {
            if w[1] < w[0] {
                return Err(invalid(
                    "frame_positions_m",
                    w[1],
                    "positions in order from the nose (each at least the one before)",
                ));
            }
        }
        if !(self.magnet_length_m.is_finite() && self.magnet_length_m >= 0.0) {
            return Err(invalid(
                "magnet_length_m",
                self.magnet_length_m,
                "a finite length >= 0 (0: point forces)",
            ));
        }
        require_positive("frame_mass_kg", self.frame_mass_kg)?;
        require_positive("cabin_mass_kg", self.cabin_mass_kg)?;
        require_positive("cabin_pitch_inertia_kg_m2", self.cabin_pitch_inertia_kg_m2)?;
        self.levitation.validate()?;
        require_positive(
            "secondary_stiffness_N_per_m",
            self.secondary_stiffness_n_per_m,
        )?;
        let cs = self.secondary_damping_ns_per_m;
        if !(cs.is_finite() && cs >= 0.0) {
            return Err(invalid(
                "secondary_damping_Ns_per_m",
                cs,
                "a finite number >= 0",
            ));
        }
        Ok(())
    }

    /// F, the frames of one car.
    pub fn frames_per_car(&self) -> usize {
        self.frame_positions_m.len()
    }

    /// All frames of the train.
    pub fn frames(&self) -> usize {
        self.cars * self.frames_per_car()
    }

    /// The mass one frame's stage carries: the frame and its share of the cabin,
    /// m_f + m_c/F, kg.
    pub fn frame_share_kg(&self) -> f64 {
        self.frame_mass_kg + self.cabin_mass_kg / self.frames_per_car() as f64
    }

    /// Eq. 31 frame by frame: the primary stage against m_f + m_c/F, each secondary support
    /// against the cabin's share of it, m_c/F (ω_s² = F k_s/m_c for the cabin's bounce).
    pub fn ratios(&self) -> SuspensionRatios {
        let p = self.levitation.ratios(self.frame_share_kg());
        let s = spring_ratios(
            self.secondary_stiffness_n_per_m,
            self.secondary_damping_ns_per_m,
            self.cabin_mass_kg / self.frames_per_car() as f64,
        );
        SuspensionRatios {
            primary_omega_rad_s: p.omega_rad_s,
            secondary_omega_rad_s: s.omega_rad_s,
            primary_damping_ratio: p.damping_ratio,
            secondary_damping_ratio: s.damping_ratio,
        }
    }

    /// The whole train's mass, kg.
    pub fn mass_kg(&self) -> f64 {
        self.cars as f64 * (self.cabin_mass_kg + self.frames_per_car() as f64 * self.frame_mass_kg)
    }

    /// The train's weight, N.
    pub fn weight_n(&self) -> f64 {
        self.mass_kg() * G_M_S2
    }

    /// Frames evenly spaced along a car: frame j's centre at (j + ½) L_car / F.
    pub fn evenly_spaced(car_length_m: f64, frames: usize) -> Vec<f64> {
        (0..frames)
            .map(|j| (j as f64 + 0.5) * car_length_m / frames as f64)
            .collect()
    }

    /// Each support's lever arm ahead of the cabin's centre, e_i = L_car/2 − x_i, m.
    pub fn lever_arms_m(&self) -> Vec<f64> {
        self.secondary_positions_m
            .iter()
            .map(|x| 0.5 * self.car_length_m - x)
            .collect()
    }

    /// Whether the supports give the cabin's pitch a stiffness (Σ e_i² > 0); with every
    /// support at the cabin's centre nothing can excite or restrain the pitch, and θ is left out.
    pub fn has_pitch(&self) -> bool {
        self.lever_arms_m().iter().map(|e| e * e).sum::<f64>() > 1e-12 * self.car_length_m.powi(2)
    }

    /// The static force each support carries, N: with equal supports the cabin sinks by d and
    /// pitches by φ, s_i = k (d + e_i φ), with Σ s_i = m_c g and Σ e_i s_i = 0, which gives
    /// s_i = m_c g (1 − e_i ē/ē₂) / (F − F ē²/ē₂) for ē = Σe/F, ē₂ = Σe²/F (m_c g / F on
    /// supports symmetric about the centre).
    pub fn static_support_loads_n(&self) -> Vec<f64> {
        let e = self.lever_arms_m();
        let f = e.len() as f64;
        let w = self.cabin_mass_kg * G_M_S2;
        if !self.has_pitch() {
            return vec![w / f; e.len()];
        }
        let (s1, s2) = (e.iter().sum::<f64>(), e.iter().map(|x| x * x).sum::<f64>());
        let d = w / (f - s1 * s1 / s2);
        e.iter().map(|ei| d * (1.0 - ei * s1 / s2)).collect()
    }

    /// Each frame's static force on the guideway, m_f g + its support's load, N, car by car.
    pub fn static_frame_loads_n(&self) -> Vec<f64> {
        let support = self.static_support_loads_n();
        let one: Vec<f64> = support
            .iter()
            .map(|s| self.frame_mass_kg * G_M_S2 + s)
            .collect();
        (0..self.cars).flat_map(|_| one.iter().copied()).collect()
    }

    /// Each frame's magnet front edge behind the first magnet's front edge, m, car by car: the
    /// train's loads are positioned by the distance its first magnet's front has travelled.
    pub fn magnet_offsets_m(&self) -> Vec<f64> {
        let lead = self.frame_positions_m[0];
        (0..self.cars)
            .flat_map(|c| {
                self.frame_positions_m
                    .iter()
                    .map(move |x| c as f64 * self.car_length_m + x - lead)
            })
            .collect()
    }

    /// The train's static loads as a train of constant forces: each frame's static load at its
    /// magnet, spread over the magnet (the uncoupled limit of the train).
    pub fn static_force_train(&self) -> ForceTrain {
        ForceTrain {
            forces_n: self.static_frame_loads_n(),
            offsets_m: self.magnet_offsets_m(),
            load_length_m: self.magnet_length_m,
        }
    }

    /// From the first magnet's front to the last magnet's rear, m.
    pub fn loaded_length_m(&self) -> f64 {
        self.magnet_offsets_m().last().copied().unwrap_or(0.0) + self.magnet_length_m
    }

    /// One car's equations of motion (each car alike).
    ///
    /// Frame f: m_f ÿ_f = F_f + k_s δ_f + c_s δ̇_f, with the stage's force F_f = −(k_y y_f +
    /// c_y ẏ_f) − (k_u ū_f + c_u ū̇_f) + h·z_f (`LinearStage`; −k_p (y_f + ū_f) − c_p (ẏ_f +
    /// ū̇_f) for the report's spring); cabin: m_c ÿ_c = −Σ (k_s δ_i + c_s δ̇_i),
    /// I_c θ̈ = −Σ e_i (k_s δ_i + c_s δ̇_i), with δ_i = y_c + e_i θ − y_f(i) the support's
    /// compression. The stage's guideway terms and its states are the input; K and C below
    /// hold the rest (the stage's own k_y, c_y on the frames' rows).
    pub fn car_dynamics(&self) -> CarDynamics {
        let f = self.frames_per_car();
        let pitch = self.has_pitch();
        let dofs = f + 1 + usize::from(pitch);
        let lever = self.lever_arms_m();
        let stage = self.levitation.linear();
        let (kp, cp) = (stage.frame_stiffness_n_per_m, stage.frame_damping_ns_per_m);
        let (ks, cs) = (
            self.secondary_stiffness_n_per_m,
            self.secondary_damping_ns_per_m,
        );
        let mut k = vec![0.0; dofs * dofs];
        let mut c = vec![0.0; dofs * dofs];
        let (yc, th) = (f, f + 1);
        for (i, &e) in lever.iter().enumerate() {
            // δ_i = y_c + e θ − y_i: its gradient g over the dofs; the support adds k g gᵀ.
            let mut g = vec![(i, -1.0), (yc, 1.0)];
            if pitch {
                g.push((th, e));
            }
            for &(a, ga) in &g {
                for &(b, gb) in &g {
                    k[a * dofs + b] += ks * ga * gb;
                    c[a * dofs + b] += cs * ga * gb;
                }
            }
            k[i * dofs + i] += kp;
            c[i * dofs + i] += cp;
        }
        let mut inv_mass = vec![1.0 / self.frame_mass_kg; f];
        inv_mass.push(1.0 / self.cabin_mass_kg);
        if pitch {
            inv_mass.push(1.0 / self.cabin_pitch_inertia_kg_m2);
        }
        for a in 0..dofs {
            for b in 0..dofs {
                k[a * dofs + b] *= inv_mass[a];
                c[a * dofs + b] *= inv_mass[a];
            }
        }
        CarDynamics {
            dofs,
            pitch,
            minv_k: k,
            minv_c: c,
            lever_m: lever,
            stage,
        }
    }

    /// The settled strokes of one car in a vertical curve of curvature κ = y0'' (1/m, downward
    /// positive: −1/R in a sag, +1/R on a crest) at `speed_m_s`: the largest support stroke
    /// |δ_i| and the largest gap change |y_f + ū_f|, m. Every frame meets r_f = κ (vt + e_f)²/2
    /// (e_f its magnet centre's lever arm ahead of the cabin's centre; a magnet's spread adds
    /// the same κa²/24 to every frame, which moves no stroke), and the car's particular
    /// solution for that quadratic input is y = α t² + β t + γ: M⁻¹K α = F₂, M⁻¹K β = F₁ −
    /// 2 M⁻¹C α, M⁻¹K γ = F₀ − M⁻¹C β − 2α (α and β move the car rigidly with the curve;
    /// γ carries the strokes: the load m v²/R on every mass and the curve's sagitta across the
    /// car). None if the car's stiffness is singular.
    pub fn curve_quasi_static_m(&self, curvature_per_m: f64, speed_m_s: f64) -> Option<[f64; 2]> {
        let d = self.car_dynamics();
        let (n, nf) = (d.dofs, self.frames_per_car());
        let stage = self.levitation.linear();
        // A stage's internal states make the car a first-order system this particular
        // solution does not cover.
        if stage.states > 0 {
            return None;
        }
        let (kp, cp, mf) = (
            stage.guideway_stiffness_n_per_m,
            stage.guideway_damping_ns_per_m,
            self.frame_mass_kg,
        );
        let (k, v) = (curvature_per_m, speed_m_s);
        let e: Vec<f64> = self
            .frame_positions_m
            .iter()
            .map(|x| 0.5 * self.car_length_m - x)
            .collect();
        // r_f = κ/2 (v² t² + 2 v e t + e²) and ṙ_f = κ (v² t + v e) in −(k_p r + c_p ṙ)/m_f.
        let f2 = |i: usize| {
            if i < nf {
                -kp * k * v * v / 2.0 / mf
            } else {
                0.0
            }
        };
        let f1 = |i: usize| {
            if i < nf {
                -(kp * k * v * e[i] + cp * k * v * v) / mf
            } else {
                0.0
            }
        };
        let f0 = |i: usize| {
            if i < nf {
                -(kp * k * e[i] * e[i] / 2.0 + cp * k * v * e[i]) / mf
            } else {
                0.0
            }
        };
        let kmat = nalgebra::DMatrix::from_row_slice(n, n, &d.minv_k).lu();
        let cmat = nalgebra::DMatrix::from_row_slice(n, n, &d.minv_c);
        let alpha = kmat.solve(&nalgebra::DVector::from_fn(n, |i, _| f2(i)))?;
        let beta =
            kmat.solve(&(nalgebra::DVector::from_fn(n, |i, _| f1(i)) - 2.0 * &cmat * &alpha))?;
        let gamma = kmat
            .solve(&(nalgebra::DVector::from_fn(n, |i, _| f0(i)) - &cmat * &beta - 2.0 * &alpha))?;
        let (yc, th) = (gamma[nf], if d.pitch { gamma[nf + 1] } else { 0.0 });
        let stroke = (0..nf)
            .map(|i| (yc + d.lever_m[i] * th - gamma[i]).abs())
            .fold(0.0, f64::max);
        let gap = (0..nf)
            .map(|i| (gamma[i] + k * e[i] * e[i] / 2.0).abs())
            .fold(0.0, f64::max);
        Some([stroke, gap])
    }

    /// An upper estimate of the fastest rate in one car alone, 1/s: Gershgorin's bound on
    /// M⁻¹K's eigenvalues, square-rooted, plus the largest row sum of M⁻¹C, or the stage's
    /// own internal rate where that is faster.
    pub fn highest_rate(&self) -> f64 {
        let d = self.car_dynamics();
        let row = |m: &[f64], a: usize| (0..d.dofs).map(|b| m[a * d.dofs + b].abs()).sum::<f64>();
        (0..d.dofs)
            .map(|a| row(&d.minv_k, a).sqrt() + row(&d.minv_c, a))
            .fold(0.0, f64::max)
            .max(self.levitation.linear().own_rate())
    }
}
