//! Vehicle models (report §2 and §3.1, Fig. 8) and the report's dimensionless groups
//! (Eqs. 31-32).
//!
//! Vehicle coordinates y_p, y_s are measured upward from static equilibrium on a rigid, level
//! guideway; the contact deflection u = w(vt, t) (beam deflection plus irregularity) is
//! positive downward. With these coordinates gravity drops out of the vehicle equations
//! (the report's Eqs. 18-19 carry the weight on the right-hand side instead; the two forms
//! differ by a constant offset of y_p, y_s and give identical accelerations and deflections).

use nalgebra::{Complex, DMatrix, DVector, SMatrix, SVector};
use serde::{Deserialize, Serialize};

mod dimensionless;
pub mod levitation;
mod maglev_train;
mod train;

pub use dimensionless::Dimensionless;
pub use levitation::{Levitation, LinearStage, MAX_STAGE_STATES, Maxwell, Passive, StageRatios};
pub use maglev_train::{CarDynamics, MAX_CARS, MAX_FRAMES_PER_CAR, MaglevTrain};
pub use train::{ForceTrain, MAX_TRAIN_LOADS};

use crate::error::{Result, invalid, require_in, require_positive};
use crate::units::G_M_S2;

/// The largest vehicle state (two-stage: y_p, ẏ_p, y_s, ẏ_s).
pub const VEHICLE_STATES: usize = 4;
/// A vehicle state, `VEHICLE_STATES` slots (unused ones stay 0).
pub type VehicleState = SVector<f64, VEHICLE_STATES>;

/// A force p(t) = p0 + p1 sin(Ω t) moving at constant speed (§2).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MovingForce {
    /// p0, N.
    pub force_n: f64,
    /// p1 / p0.
    pub pulsating_ratio: f64,
    /// Ω, rad/s.
    pub pulsating_frequency_rad_s: f64,
}

/// One mass on a spring and damper at the contact point: the standard vehicle-bridge
/// interaction benchmark vehicle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SprungMass {
    /// m, kg.
    pub mass_kg: f64,
    /// k, N/m.
    pub stiffness_n_per_m: f64,
    /// c, N·s/m.
    pub damping_ns_per_m: f64,
}

/// The two-stage vehicle of Fig. 8: primary mass m_p (magnets, bogies) on its levitation
/// stage to the guideway (the report's k_p, c_p); secondary mass m_s (cabin) on k_s, c_s above
/// it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TwoStage {
    /// m_p (magnets, levitation frames), kg.
    pub primary_mass_kg: f64,
    /// m_s (cabin), kg.
    pub secondary_mass_kg: f64,
    /// The primary stage between m_p and the guideway.
    pub primary: Levitation,
    /// k_s, N/m.
    pub secondary_stiffness_n_per_m: f64,
    /// c_s, N·s/m.
    pub secondary_damping_ns_per_m: f64,
}

/// The report's uncoupled suspension frequencies and damping ratios (Eq. 31).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SuspensionRatios {
    /// ω_p = √(k_p/(m_p+m_s)).
    pub primary_omega_rad_s: f64,
    /// ω_s = √(k_s/m_s).
    pub secondary_omega_rad_s: f64,
    /// ζ_p = c_p / (2 (m_p+m_s) ω_p).
    pub primary_damping_ratio: f64,
    /// ζ_s = c_s / (2 m_s ω_s).
    pub secondary_damping_ratio: f64,
}

impl TwoStage {
    /// The report's vehicle: masses, a passive primary k_p, c_p and the secondary k_s, c_s.
    pub fn passive(
        primary_mass_kg: f64,
        secondary_mass_kg: f64,
        [kp, cp]: [f64; 2],
        [ks, cs]: [f64; 2],
    ) -> Self {
        TwoStage {
            primary_mass_kg,
            secondary_mass_kg,
            primary: Levitation::Passive(Passive {
                stiffness_n_per_m: kp,
                damping_ns_per_m: cp,
            }),
            secondary_stiffness_n_per_m: ks,
            secondary_damping_ns_per_m: cs,
        }
    }

    /// Builds the vehicle from masses and the report's Eq. 31 frequencies and ratios.
    pub fn from_frequencies(
        primary_mass_kg: f64,
        secondary_mass_kg: f64,
        primary_frequency_hz: f64,
        primary_damping_ratio: f64,
        secondary_frequency_hz: f64,
        secondary_damping_ratio: f64,
    ) -> Result<Self> {
        require_positive("primary_frequency_hz", primary_frequency_hz)?;
        require_positive("secondary_frequency_hz", secondary_frequency_hz)?;
        require_in("primary_damping_ratio", primary_damping_ratio, 0.0, 1.0)?;
        require_in("secondary_damping_ratio", secondary_damping_ratio, 0.0, 1.0)?;
        let total = primary_mass_kg + secondary_mass_kg;
        let two_pi = 2.0 * std::f64::consts::PI;
        let v = TwoStage::passive(
            primary_mass_kg,
            secondary_mass_kg,
            spring_of_omega(total, two_pi * primary_frequency_hz, primary_damping_ratio),
            spring_of_omega(
                secondary_mass_kg,
                two_pi * secondary_frequency_hz,
                secondary_damping_ratio,
            ),
        );
        v.validate()?;
        Ok(v)
    }

    /// Checks every field against its range.
    pub fn validate(&self) -> Result<()> {
        require_positive("primary_mass_kg", self.primary_mass_kg)?;
        require_positive("secondary_mass_kg", self.secondary_mass_kg)?;
        self.primary.validate()?;
        require_positive(
            "secondary_stiffness_N_per_m",
            self.secondary_stiffness_n_per_m,
        )?;
        require_nonnegative(
            "secondary_damping_Ns_per_m",
            self.secondary_damping_ns_per_m,
        )?;
        Ok(())
    }

    /// The same vehicle as a train's one car on one central frame with a point magnet: m_p the
    /// frame, m_s the cabin (no pitch, since its one support is at the centre), the primary the
    /// frame's stage. The train's equations then are the two-stage vehicle's (Eqs. 18-21);
    /// they carry a stage's internal states, which the point vehicle's crossing does not.
    pub fn one_frame_car(&self) -> MaglevTrain {
        MaglevTrain {
            cars: 1,
            car_length_m: 1.0,
            frame_positions_m: vec![0.5],
            secondary_positions_m: vec![0.5],
            magnet_length_m: 0.0,
            frame_mass_kg: self.primary_mass_kg,
            cabin_mass_kg: self.secondary_mass_kg,
            // No pitch: the inertia is never used.
            cabin_pitch_inertia_kg_m2: 1.0,
            levitation: self.primary.clone(),
            secondary_stiffness_n_per_m: self.secondary_stiffness_n_per_m,
            secondary_damping_ns_per_m: self.secondary_damping_ns_per_m,
        }
    }

    /// m_p + m_s.
    pub fn total_mass_kg(&self) -> f64 {
        self.primary_mass_kg + self.secondary_mass_kg
    }

    /// Eq. 31: the primary stage against m_p + m_s, the secondary against m_s.
    pub fn ratios(&self) -> SuspensionRatios {
        let p = self.primary.ratios(self.total_mass_kg());
        let s = spring_ratios(
            self.secondary_stiffness_n_per_m,
            self.secondary_damping_ns_per_m,
            self.secondary_mass_kg,
        );
        SuspensionRatios {
            primary_omega_rad_s: p.omega_rad_s,
            secondary_omega_rad_s: s.omega_rad_s,
            primary_damping_ratio: p.damping_ratio,
            secondary_damping_ratio: s.damping_ratio,
        }
    }
}

impl SprungMass {
    /// Eq. 31's forms of its spring: ω = √(k/m), ζ = c/(2 m ω).
    pub fn ratios(&self) -> StageRatios {
        spring_ratios(self.stiffness_n_per_m, self.damping_ns_per_m, self.mass_kg)
    }

    /// Checks every field against its range.
    pub fn validate(&self) -> Result<()> {
        require_positive("mass_kg", self.mass_kg)?;
        require_positive("stiffness_N_per_m", self.stiffness_n_per_m)?;
        require_nonnegative("damping_Ns_per_m", self.damping_ns_per_m)
    }
}

impl MovingForce {
    /// Checks every field against its range.
    pub fn validate(&self) -> Result<()> {
        require_positive("force_N", self.force_n)?;
        if !self.pulsating_ratio.is_finite() || self.pulsating_ratio < 0.0 {
            return Err(invalid(
                "pulsating_ratio",
                self.pulsating_ratio,
                "a finite number >= 0",
            ));
        }
        require_nonnegative("pulsating_frequency_rad_s", self.pulsating_frequency_rad_s)
    }
}

/// Eq. 31's forms of a spring k and damper c carrying the mass m: ω = √(k/m), ζ = c/(2 m ω).
pub fn spring_ratios(k: f64, c: f64, m: f64) -> StageRatios {
    let omega_rad_s = (k / m).sqrt();
    StageRatios {
        omega_rad_s,
        damping_ratio: c / (2.0 * m * omega_rad_s),
    }
}

/// Eq. 31's spring and damper [k, c] = [m ω², 2 ζ m ω] of the circular frequency ω and the
/// damping ratio ζ for the mass m (where ω is known: the report's groups, a frequency given in
/// code).
pub fn spring_of_omega(m: f64, omega_rad_s: f64, damping_ratio: f64) -> [f64; 2] {
    [
        m * omega_rad_s * omega_rad_s,
        2.0 * damping_ratio * m * omega_rad_s,
    ]
}

/// Eq. 31's stiffness of a spring that carries the mass m at `frequency_hz`: k = m (2πf)²,
/// N/m: a problem file's frequency form (whose damping may then be a ratio to this k or be
/// given, so `spring_damping` takes k, not f).
pub fn spring_stiffness(m: f64, frequency_hz: f64) -> f64 {
    m * (2.0 * std::f64::consts::PI * frequency_hz).powi(2)
}

/// Eq. 31's damping of a spring k that carries the mass m at the damping ratio ζ:
/// c = 2 m ω ζ, ω = √(k/m), N·s/m.
pub fn spring_damping(k: f64, m: f64, damping_ratio: f64) -> f64 {
    2.0 * m * (k / m).sqrt() * damping_ratio
}

fn require_nonnegative(name: &str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(invalid(name, v, "a finite number >= 0"))
    }
}

/// A vehicle: what crosses the guideway.
#[non_exhaustive]
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Vehicle {
    /// A force, no suspension.
    MovingForce(MovingForce),
    /// One mass on a spring and damper.
    SprungMass(SprungMass),
    /// The report's two-stage vehicle.
    TwoStage(TwoStage),
    /// A train of constant forces at fixed offsets, no suspension.
    ForceTrain(ForceTrain),
    /// A distributed-magnet train: cabins with bounce and pitch on levitation frames.
    MaglevTrain(MaglevTrain),
}

impl Vehicle {
    /// Checks the model's fields.
    pub fn validate(&self) -> Result<()> {
        match self {
            Vehicle::MovingForce(v) => v.validate(),
            Vehicle::SprungMass(v) => v.validate(),
            Vehicle::TwoStage(v) => v.validate(),
            Vehicle::ForceTrain(v) => v.validate(),
            Vehicle::MaglevTrain(v) => v.validate(),
        }
    }

    /// Its levitation stage (the two-stage vehicle's primary, a train's frames'), if it has one.
    pub fn levitation(&self) -> Option<&Levitation> {
        match self {
            Vehicle::TwoStage(t) => Some(&t.primary),
            Vehicle::MaglevTrain(t) => Some(&t.levitation),
            _ => None,
        }
    }

    /// Eq. 31's frequencies and damping ratios of its two stages (the two-stage vehicle's,
    /// a train's frame by frame), where it has two.
    pub fn suspension_ratios(&self) -> Option<SuspensionRatios> {
        match self {
            Vehicle::TwoStage(t) => Some(t.ratios()),
            Vehicle::MaglevTrain(t) => Some(t.ratios()),
            _ => None,
        }
    }

    /// The circular frequency ω of the stage that meets the guideway (the primary; the sprung
    /// mass's own), rad/s, where it has a suspension: the Ω = ω_1/ω of Eq. 45's k.
    pub fn primary_omega_rad_s(&self) -> Option<f64> {
        match self {
            Vehicle::SprungMass(s) => Some(s.ratios().omega_rad_s),
            _ => Some(self.suspension_ratios()?.primary_omega_rad_s),
        }
    }

    /// Whether it has a suspension (a mass on springs); forces and trains of forces have none.
    pub fn has_suspension(&self) -> bool {
        matches!(
            self,
            Vehicle::SprungMass(_) | Vehicle::TwoStage(_) | Vehicle::MaglevTrain(_)
        )
    }

    /// Whether it is a train of several loads (of forces, or of levitation frames).
    pub fn is_train(&self) -> bool {
        matches!(self, Vehicle::ForceTrain(_) | Vehicle::MaglevTrain(_))
    }

    /// The static load that the contact-force peaks are a dynamic amplification of: the
    /// vehicle's weight, or for the maglev train the largest static load of one frame (its
    /// contact forces are per frame). None for a train of given forces, which has no dynamic
    /// force.
    pub fn contact_static_load_n(&self) -> Option<f64> {
        match self {
            Vehicle::ForceTrain(_) => None,
            Vehicle::MaglevTrain(t) => Some(
                t.static_frame_loads_n()
                    .into_iter()
                    .fold(f64::NEG_INFINITY, f64::max),
            ),
            _ => Some(self.weight_n()),
        }
    }

    /// The static load on the guideway: p0, the weight (m_p + m_s) g, or a train's sum of
    /// forces or its whole weight.
    pub fn weight_n(&self) -> f64 {
        match self {
            Vehicle::MovingForce(f) => f.force_n,
            Vehicle::SprungMass(s) => s.mass_kg * G_M_S2,
            Vehicle::TwoStage(t) => t.total_mass_kg() * G_M_S2,
            Vehicle::ForceTrain(t) => t.weight_n(),
            Vehicle::MaglevTrain(t) => t.weight_n(),
        }
    }

    /// The linear state-space form used by the time stepping.
    pub fn state_space(&self) -> VehicleStateSpace {
        let mut ss = VehicleStateSpace {
            states: 0,
            a: SMatrix::zeros(),
            b_u: SVector::zeros(),
            b_ud: SVector::zeros(),
            c: SVector::zeros(),
            d_u: 0.0,
            d_ud: 0.0,
            weight_n: self.weight_n(),
            pulsating_n: 0.0,
            pulsating_rad_s: 0.0,
            kind: VehicleKind::MovingForce,
            highest_rate: 0.0,
        };
        match self {
            Vehicle::MovingForce(f) => {
                ss.pulsating_n = f.force_n * f.pulsating_ratio;
                ss.pulsating_rad_s = f.pulsating_frequency_rad_s;
                ss.highest_rate = f.pulsating_frequency_rad_s;
            }
            // A train is not stepped by the crossing (`regime::train`, `regime::maglev`).
            Vehicle::ForceTrain(_) | Vehicle::MaglevTrain(_) => {}
            Vehicle::SprungMass(s) => {
                // m ÿ = −k (y + u) − c (ẏ + u̇);  f = W − k (y + u) − c (ẏ + u̇).
                let (k, c, m) = (s.stiffness_n_per_m, s.damping_ns_per_m, s.mass_kg);
                ss.states = 2;
                ss.kind = VehicleKind::SprungMass;
                ss.a[(0, 1)] = 1.0;
                ss.a[(1, 0)] = -k / m;
                ss.a[(1, 1)] = -c / m;
                ss.b_u[1] = -k / m;
                ss.b_ud[1] = -c / m;
                ss.c[0] = -k;
                ss.c[1] = -c;
                ss.d_u = -k;
                ss.d_ud = -c;
                ss.highest_rate = (k / m).sqrt() + c / m;
            }
            Vehicle::TwoStage(t) => {
                // Eqs. 18-19 about static equilibrium, z = [y_p, ẏ_p, y_s, ẏ_s]:
                // m_p ÿ_p = −k_p (y_p + u) − c_p (ẏ_p + u̇) + k_s (y_s − y_p) + c_s (ẏ_s − ẏ_p)
                // m_s ÿ_s = −k_s (y_s − y_p) − c_s (ẏ_s − ẏ_p)
                // The force on the beam, Eq. 21, f = W + m_p ÿ_p + m_s ÿ_s, is by the sum of
                // the two equations f = W − k_p (y_p + u) − c_p (ẏ_p + u̇): the primary
                // suspension force. Using it avoids the mass coupling of the printed Eq. 40.
                // The primary's own part (k_y, c_y) and the guideway's (k_u, c_u): the same k_p,
                // c_p for the report's spring. A stage with internal states runs as a train's
                // one-frame car instead (`regime`'s hallway).
                let l = t.primary.linear();
                debug_assert_eq!(l.states, 0, "a stage with states has no point state space");
                let (mp, ms) = (t.primary_mass_kg, t.secondary_mass_kg);
                let (kp, cp) = (l.frame_stiffness_n_per_m, l.frame_damping_ns_per_m);
                let (ku, cu) = (l.guideway_stiffness_n_per_m, l.guideway_damping_ns_per_m);
                let (ks, cs) = (t.secondary_stiffness_n_per_m, t.secondary_damping_ns_per_m);
                ss.states = 4;
                ss.kind = VehicleKind::TwoStage;
                ss.a[(0, 1)] = 1.0;
                ss.a[(1, 0)] = -(kp + ks) / mp;
                ss.a[(1, 1)] = -(cp + cs) / mp;
                ss.a[(1, 2)] = ks / mp;
                ss.a[(1, 3)] = cs / mp;
                ss.a[(2, 3)] = 1.0;
                ss.a[(3, 0)] = ks / ms;
                ss.a[(3, 1)] = cs / ms;
                ss.a[(3, 2)] = -ks / ms;
                ss.a[(3, 3)] = -cs / ms;
                ss.b_u[1] = -ku / mp;
                ss.b_ud[1] = -cu / mp;
                ss.c[0] = -kp;
                ss.c[1] = -cp;
                ss.d_u = -ku;
                ss.d_ud = -cu;
                ss.highest_rate = ((kp.abs() + ks) / mp).sqrt()
                    + (ks / ms).sqrt()
                    + (cp.abs() + cs) / mp
                    + cs / ms;
            }
        }
        ss
    }
}

/// Which vehicle a state space came from; selects the outputs.
#[non_exhaustive]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VehicleKind {
    /// A moving force.
    MovingForce,
    /// A sprung mass.
    SprungMass,
    /// The two-stage vehicle.
    TwoStage,
}

/// ż = A z + b_u u + b_ud u̇ ;  f = W + p1 sin(Ωt) + c·z + d_u u + d_ud u̇.
#[derive(Clone, Debug, PartialEq)]
pub struct VehicleStateSpace {
    /// Active states (0, 2 or 4).
    pub states: usize,
    /// A.
    pub a: SMatrix<f64, VEHICLE_STATES, VEHICLE_STATES>,
    /// b_u.
    pub b_u: VehicleState,
    /// b_ud.
    pub b_ud: VehicleState,
    /// c.
    pub c: VehicleState,
    /// d_u.
    pub d_u: f64,
    /// d_ud.
    pub d_ud: f64,
    /// W, N.
    pub weight_n: f64,
    /// p1, N.
    pub pulsating_n: f64,
    /// Ω, rad/s.
    pub pulsating_rad_s: f64,
    /// The model it came from.
    pub kind: VehicleKind,
    /// An upper estimate of the fastest rate (rad/s or 1/s) in the vehicle alone.
    pub highest_rate: f64,
}

impl VehicleStateSpace {
    /// The vehicle's harmonic response to a contact displacement u = e^{iωt} (u̇ = iω u: a
    /// rigid running surface, or a profile met at speed): [ÿ_s, ÿ_p, y_s − y_p, y_p + u] per
    /// metre of u, in the channels of `CabinRecord`. From z = (iωI − A)⁻¹ (b_u + iω b_ud),
    /// whose unused slots stay zero; the one-mass models' primary channels are zero, as in
    /// the time stepping.
    pub fn cabin_response(&self, omega_rad_s: f64) -> [Complex<f64>; 4] {
        let iw = Complex::new(0.0, omega_rad_s);
        let n = self.states;
        let zero = Complex::new(0.0, 0.0);
        if n == 0 {
            return [zero; 4];
        }
        let m = DMatrix::from_fn(n, n, |i, j| {
            let d = if i == j { iw } else { zero };
            d - Complex::from(self.a[(i, j)])
        });
        let rhs = DVector::from_fn(n, |i, _| Complex::from(self.b_u[i]) + iw * self.b_ud[i]);
        let Some(z) = m.lu().solve(&rhs) else {
            return [Complex::new(f64::NAN, f64::NAN); 4];
        };
        let one = Complex::new(1.0, 0.0);
        match self.kind {
            VehicleKind::MovingForce => [zero; 4],
            VehicleKind::SprungMass => [iw * z[1], zero, zero, z[0] + one],
            VehicleKind::TwoStage => [iw * z[3], iw * z[1], z[2] - z[0], z[0] + one],
        }
    }
}
