//! The report's dimensionless groups (Eqs. 31-32), and the two-stage vehicle they describe on
//! a reference beam.

use serde::{Deserialize, Serialize};

use super::{TwoStage, spring_of_omega};
use crate::error::{Result, require_in, require_positive};
use crate::physics::guideway::Beam;

/// The report's dimensionless groups (Eq. 32) with the damping ratios.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Dimensionless {
    /// ε = (m_p + m_s)/(m L).
    pub mass_ratio: f64,
    /// γ_m = m_p/m_s.
    pub primary_secondary_mass_ratio: f64,
    /// Ω = ω_1/ω_p.
    pub frequency_ratio: f64,
    /// γ_f = ω_s/ω_p.
    pub suspension_frequency_ratio: f64,
    /// ζ_p.
    pub primary_damping_ratio: f64,
    /// ζ_s.
    pub secondary_damping_ratio: f64,
    /// ζ_n.
    pub guideway_damping_ratio: f64,
}

impl Dimensionless {
    /// ε_p = m_p/(m L).
    pub fn primary_mass_ratio(&self) -> f64 {
        self.mass_ratio * self.primary_secondary_mass_ratio
            / (1.0 + self.primary_secondary_mass_ratio)
    }

    /// ε_s = m_s/(m L).
    pub fn secondary_mass_ratio(&self) -> f64 {
        self.mass_ratio / (1.0 + self.primary_secondary_mass_ratio)
    }

    /// The groups of a two-stage vehicle on a guideway (Eqs. 31-32).
    pub fn of(guideway: &Beam, v: &TwoStage) -> Self {
        let r = v.ratios();
        Dimensionless {
            mass_ratio: v.total_mass_kg() / (guideway.mass_kg_per_m * guideway.span_m),
            primary_secondary_mass_ratio: v.primary_mass_kg / v.secondary_mass_kg,
            frequency_ratio: guideway.first_omega_rad_s() / r.primary_omega_rad_s,
            suspension_frequency_ratio: r.secondary_omega_rad_s / r.primary_omega_rad_s,
            primary_damping_ratio: r.primary_damping_ratio,
            secondary_damping_ratio: r.secondary_damping_ratio,
            guideway_damping_ratio: guideway.damping_ratio,
        }
    }

    /// Checks every group against its range.
    pub fn validate(&self) -> Result<()> {
        require_positive("mass_ratio", self.mass_ratio)?;
        require_positive(
            "primary_secondary_mass_ratio",
            self.primary_secondary_mass_ratio,
        )?;
        require_positive("frequency_ratio", self.frequency_ratio)?;
        require_positive(
            "suspension_frequency_ratio",
            self.suspension_frequency_ratio,
        )?;
        require_in(
            "primary_damping_ratio",
            self.primary_damping_ratio,
            0.0,
            1.0,
        )?;
        require_in(
            "secondary_damping_ratio",
            self.secondary_damping_ratio,
            0.0,
            1.0,
        )?;
        require_in(
            "guideway_damping_ratio",
            self.guideway_damping_ratio,
            0.0,
            1.0,
        )
    }

    /// The physical two-stage vehicle with these groups on a reference beam (its L, m and
    /// EI). The beam's damping is set to ζ_n. Dimensionless results do not depend on the
    /// reference beam chosen.
    pub fn realise(&self, reference: &Beam) -> Result<(Beam, TwoStage)> {
        self.validate()?;
        let mut g = reference.clone();
        g.damping_ratio = self.guideway_damping_ratio;
        g.validate()?;
        let total = self.mass_ratio * g.mass_kg_per_m * g.span_m;
        let ms = total / (1.0 + self.primary_secondary_mass_ratio);
        let mp = total - ms;
        let wp = g.first_omega_rad_s() / self.frequency_ratio;
        let ws = self.suspension_frequency_ratio * wp;
        // Eq. 31 from the circular frequencies the groups give.
        let v = TwoStage::passive(
            mp,
            ms,
            spring_of_omega(total, wp, self.primary_damping_ratio),
            spring_of_omega(ms, ws, self.secondary_damping_ratio),
        );
        v.validate()?;
        Ok((g, v))
    }

    /// The report's baseline parametric case (§3.2, Figs. 9-10): ε 0.5, γ_m 0.1, Ω 3,
    /// γ_f 0.25, ζ_n 2 %, ζ_p 10 %, ζ_s 25 %.
    pub fn report_baseline() -> Self {
        Dimensionless {
            mass_ratio: 0.5,
            primary_secondary_mass_ratio: 0.1,
            frequency_ratio: 3.0,
            suspension_frequency_ratio: 0.25,
            primary_damping_ratio: 0.10,
            secondary_damping_ratio: 0.25,
            guideway_damping_ratio: 0.02,
        }
    }
}
