//! The physics of ANL-92/19: guideways, vehicles, excitations, one crossing, and the regimes.
//! Nothing here knows about files, plots or optimisers.
//!
//! - `guideway`: the beam's modal basis (one span, two continuous spans);
//! - `vehicle`: moving force, sprung mass, two-stage vehicle, as linear state spaces;
//! - `excitation`: what the running surface adds (the report's sine irregularity);
//! - `crossing`: one unit crossed, by an exponential Runge-Kutta scheme or RK4;
//! - `regime`: the periodic steady state and the march from rest;
//! - `moving_force`: the closed-form (Duhamel) solution, the reference for the crossing;
//! - `response`: peaks and histories; `tr06`: the report's vehicle and guideways;
//! - `step_rule`: the one rule that turns a model's rates into a unit's time steps.

pub mod crossing;
pub mod excitation;
pub mod expint;
pub mod guideway;
pub mod moving_force;
pub mod regime;
pub mod response;
pub mod step_rule;
pub mod tr06;
pub mod vehicle;

use std::sync::Arc;

use crate::error::{Result, invalid};
use excitation::{Alignment, Irregularity, MeasuredProfile, Profile, Roughness, SumProfile};
use guideway::Guideway;
use vehicle::{Dimensionless, Vehicle};

/// Why a point magnet may not ride a profile that steps at the joints (the train's reader and
/// `System::validate` say it alike).
pub const POINT_MAGNET_ON_A_STEP: &str = "a whole number of half-waves a span (length_ratio) \
    under point magnets: a sine with a fractional one steps at every support, where a point \
    magnet would take an impulse that the train's step does not apply; or give the magnets a \
    length (magnet_length_m > 0: a spread magnet meets the step as a ramp)";

/// A guideway, the vehicle that crosses it, and the surface profile.
#[derive(Clone, Debug)]
pub struct System {
    /// The guideway.
    pub guideway: Guideway,
    /// What crosses it.
    pub vehicle: Vehicle,
    /// The running surface's profile that repeats with every span (none: level).
    pub irregularity: Option<Arc<dyn Irregularity>>,
    /// Random roughness along the line (the spectral and line regimes).
    pub roughness: Option<Roughness>,
    /// A measured profile along the line (the line regime).
    pub measured: Option<Arc<MeasuredProfile>>,
    /// The vertical curves (the line regime).
    pub alignment: Option<Alignment>,
}

impl System {
    /// A system on a level guideway (a `Beam` or a `Rigid` surface converts into one).
    pub fn new(guideway: impl Into<Guideway>, vehicle: Vehicle) -> Self {
        System {
            guideway: guideway.into(),
            vehicle,
            irregularity: None,
            roughness: None,
            measured: None,
            alignment: None,
        }
    }

    /// The same system with a surface profile.
    pub fn with_irregularity(mut self, irregularity: Arc<dyn Irregularity>) -> Self {
        self.irregularity = Some(irregularity);
        self
    }

    /// The same system with random roughness along the line.
    pub fn with_roughness(mut self, roughness: Roughness) -> Self {
        self.roughness = Some(roughness);
        self
    }

    /// The same system with vertical curves.
    pub fn with_alignment(mut self, alignment: Alignment) -> Self {
        self.alignment = Some(alignment);
        self
    }

    /// Whether anything runs along the line rather than repeating with each span.
    pub fn has_line_excitation(&self) -> bool {
        self.roughness.is_some() || self.measured.is_some() || self.alignment.is_some()
    }

    /// The fastest wavenumber of the line's profiles, rad/m (0 for none).
    pub fn line_wavenumber_rad_per_m(&self) -> f64 {
        let rough = self.roughness.map_or(0.0, |r| r.band_rad_m().1);
        let measured = self
            .measured
            .as_ref()
            .map_or(0.0, |m| m.max_wavenumber_rad_per_m());
        rough.max(measured)
    }

    /// The line's profile for realisation `k` of its roughness over `length_m`: roughness,
    /// measured profile and alignment summed (None if the line has none of them).
    pub fn line_profile(&self, length_m: f64, k: usize) -> Result<Option<SumProfile>> {
        let mut parts: Vec<Arc<dyn Profile>> = Vec::new();
        if let Some(r) = &self.roughness {
            parts.push(Arc::new(r.realise(length_m, k)?));
        }
        if let Some(m) = &self.measured {
            parts.push(m.clone());
        }
        if let Some(a) = &self.alignment {
            parts.push(Arc::new(a.clone()));
        }
        Ok((!parts.is_empty()).then_some(SumProfile { parts }))
    }

    /// Checks the guideway, the vehicle and their combination.
    pub fn validate(&self) -> Result<()> {
        self.guideway.validate()?;
        self.vehicle.validate()?;
        if let Some(r) = &self.roughness {
            r.validate()?;
        }
        if let Some(a) = &self.alignment {
            a.validate()?;
        }
        if !self.vehicle.has_suspension()
            && (self.irregularity.is_some() || self.has_line_excitation())
        {
            return Err(invalid(
                "irregularity",
                "given",
                "none for a moving force (it has no suspension to excite)",
            ));
        }
        if let (Vehicle::MaglevTrain(t), Some(irr)) = (&self.vehicle, &self.irregularity)
            && t.magnet_length_m == 0.0
            && irr.steps_at_joints(self.guideway.unit_length_m() / self.guideway.spans() as f64)
        {
            return Err(invalid(
                "length_ratio",
                "fractional",
                POINT_MAGNET_ON_A_STEP,
            ));
        }
        if let Some(c) = self.guideway.chain()
            && self.irregularity.is_some()
            && c.spans_m.iter().any(|l| *l != c.spans_m[0])
        {
            return Err(invalid(
                "irregularity",
                "a per-span irregularity on spans of different lengths",
                "equal spans for a per-span irregularity (it restarts at every support, which \
                 the time grid then meets at a node); a line profile (kind = \"psd\" or \
                 \"profile\") runs on any chain",
            ));
        }
        Ok(())
    }

    /// The report's reference deflection for ratios: p0 L³/48EI for a moving force (u), and
    /// y_m = 2W/(m L ω_1²) (Eq. 30) for the vehicle models (Y). None on a rigid guideway.
    pub fn reference_deflection_m(&self) -> Option<f64> {
        let w = self.vehicle.weight_n();
        match self.vehicle {
            Vehicle::MovingForce(_) | Vehicle::ForceTrain(_) => {
                self.guideway.static_midspan_deflection_m(w)
            }
            _ => self.guideway.report_reference_deflection_m(w),
        }
    }

    /// y_m ω_1², the reference of the acceleration ratios. None on a rigid guideway.
    pub fn reference_acceleration_m_s2(&self) -> Option<f64> {
        let ym = self
            .guideway
            .report_reference_deflection_m(self.vehicle.weight_n())?;
        Some(ym * self.guideway.first_omega_rad_s()?.powi(2))
    }

    /// The largest static deflection at `x_m` as the weight stands anywhere on the unit, from
    /// the modal basis (the v → 0 limit of the deflection peaks; for a single span at
    /// midspan, W L³/48EI up to the modal truncation). A train stands at every position of
    /// its passage, its loads as they are (spread or at points).
    pub fn static_deflection_max_m(&self, x_m: f64) -> Result<f64> {
        let basis = self.guideway.modal_basis()?;
        let unit = basis.unit_length_m();
        if let Vehicle::ForceTrain(t) = &self.vehicle {
            let n = basis.len();
            let (mut q, mut psi) = (vec![0.0; n], vec![0.0; n]);
            let mut scratch = vec![0.0; 3 * n];
            basis.shapes_at(x_m, &mut psi);
            let travel = unit + t.length_m();
            return Ok((0..=1600)
                .map(|i| {
                    let s = travel * i as f64 / 1600.0;
                    t.generalized_forces(&basis, s, &mut q, &mut scratch);
                    basis
                        .modes
                        .iter()
                        .zip(&q)
                        .zip(&psi)
                        .map(|((m, qn), p)| p * qn / (m.omega_rad_s * m.omega_rad_s))
                        .sum::<f64>()
                })
                .fold(f64::NEG_INFINITY, f64::max));
        }
        let w = self.vehicle.weight_n();
        Ok((0..=800)
            .map(|i| basis.static_influence(x_m, unit * i as f64 / 800.0) * w)
            .fold(f64::NEG_INFINITY, f64::max))
    }

    /// The report's groups, for a two-stage vehicle on a beam.
    pub fn dimensionless(&self) -> Option<Dimensionless> {
        match (&self.vehicle, self.guideway.beam()) {
            (Vehicle::TwoStage(t), Some(beam)) => Some(Dimensionless::of(beam, t)),
            _ => None,
        }
    }
}
