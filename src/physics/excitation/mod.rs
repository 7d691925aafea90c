//! Guideway surface irregularities (report §3.4, Eqs. 41-46), random roughness and the
//! vertical alignment.
//!
//! An irregularity y0 is a geometric offset of the running surface, positive downward like
//! the deflection (Eq. 17: w = y0 + y). It enters the vehicle through the contact
//! displacement and loads the beam only through the suspension force.
//!
//! Two kinds: an [`Irregularity`] repeats with every span (the report's sine), so a steady
//! state exists; a [`Profile`] runs along the whole line (a roughness realisation, a measured
//! profile, the vertical curves), for the line regime.

mod alignment;
mod profile;
mod roughness;
mod sine;

pub use alignment::{Alignment, CurveKind, VerticalCurve};
pub use profile::{MeasuredProfile, Profile, ProfileIntegral, SampledProfile, SumProfile};
pub use roughness::{
    GERMAN_HIGH_A, GERMAN_LOW_A, GERMAN_OMEGA_C, GERMAN_OMEGA_R, Roughness, Spectrum,
    log_quadrature,
};
pub use sine::SineIrregularity;

/// A surface profile that repeats with every span. Measured or random profiles implement
/// [`Profile`] instead; a steady state needs the profile to repeat with the guideway unit.
pub trait Irregularity: Send + Sync + std::fmt::Debug {
    /// Elevation y0 (m, downward positive) and slope dy0/dx at `x_m`, measured from the start
    /// of the span the contact is on (0 ≤ x_m ≤ L).
    fn at(&self, x_m: f64, span_m: f64) -> (f64, f64);

    /// ∫ y0 dx from `x0_m` to `x1_m`, m², both measured from the start of one span
    /// (0 ≤ x0 ≤ x1 ≤ L): a spread magnet's mean of the profile is this over its length. By
    /// default three-point Gauss–Legendre on 64 panels (exact for quintics on each; a
    /// profile with a closed form gives it instead, as the sine does).
    fn integral(&self, x0_m: f64, x1_m: f64, span_m: f64) -> f64 {
        const PANELS: usize = 64;
        let (nodes, weights) = ([-(0.6f64.sqrt()), 0.0, 0.6f64.sqrt()], [5.0, 8.0, 5.0]);
        let h = (x1_m - x0_m) / PANELS as f64;
        (0..PANELS)
            .map(|i| {
                let mid = x0_m + (i as f64 + 0.5) * h;
                nodes
                    .iter()
                    .zip(weights)
                    .map(|(t, w)| w * self.at(mid + 0.5 * h * t, span_m).0)
                    .sum::<f64>()
            })
            .sum::<f64>()
            * h
            / 18.0
    }

    /// Whether the profile steps in value where one span meets the next (y0(0+) ≠ y0(L−)).
    fn steps_at_joints(&self, span_m: f64) -> bool {
        self.at(0.0, span_m).0 != self.at(span_m, span_m).0
    }

    /// The fastest spatial wavenumber in the profile, rad/m; sets the time step.
    fn max_wavenumber_rad_per_m(&self, span_m: f64) -> f64;

    /// The report's sine, if this is one (for writing a problem file back).
    fn as_sine(&self) -> Option<&SineIrregularity> {
        None
    }

    /// What the profile is, in words with its numbers, for `check`.
    fn describe(&self, span_m: f64) -> String {
        let _ = span_m;
        format!("{self:?}")
    }
}
