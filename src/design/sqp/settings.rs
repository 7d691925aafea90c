//! The SQP's settings, checked when they are set (as argmin's `with_*` setters do): a solver
//! never starts with a tolerance it cannot meet or a radius it cannot use.

use serde::{Deserialize, Serialize};

/// A setting outside its allowed range.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("SQP setting `{name}` = {value} is not allowed: {allowed}")]
pub struct SettingsError {
    /// The setting.
    pub name: &'static str,
    /// The value refused.
    pub value: f64,
    /// What is allowed.
    pub allowed: &'static str,
}

/// Settings of the SQP. Built from `default()` and the `with_*` setters, which refuse values
/// outside their ranges; deserialized settings go through the same setters
/// (`TryFrom<RawSettings>`), so no route builds settings the setters would refuse.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawSettings")]
pub struct SqpSettings {
    fd_step: f64,
    kkt_tolerance: f64,
    feasibility_tolerance: f64,
    initial_radius: f64,
    max_radius: f64,
    elastic_weight: f64,
}

impl Default for SqpSettings {
    fn default() -> Self {
        SqpSettings {
            fd_step: 1e-6,
            kkt_tolerance: 1e-8,
            feasibility_tolerance: 1e-8,
            initial_radius: 0.3,
            max_radius: 10.0,
            elastic_weight: 1e3,
        }
    }
}

fn check(
    name: &'static str,
    value: f64,
    ok: bool,
    allowed: &'static str,
) -> Result<f64, SettingsError> {
    if value.is_finite() && ok {
        Ok(value)
    } else {
        Err(SettingsError {
            name,
            value,
            allowed,
        })
    }
}

/// `SqpSettings` as they are written, before the setters' checks.
#[derive(Deserialize)]
struct RawSettings {
    fd_step: f64,
    kkt_tolerance: f64,
    feasibility_tolerance: f64,
    initial_radius: f64,
    max_radius: f64,
    elastic_weight: f64,
}

impl TryFrom<RawSettings> for SqpSettings {
    type Error = SettingsError;
    fn try_from(r: RawSettings) -> Result<Self, SettingsError> {
        SqpSettings::default()
            .with_fd_step(r.fd_step)?
            .with_kkt_tolerance(r.kkt_tolerance)?
            .with_feasibility_tolerance(r.feasibility_tolerance)?
            .with_radii(r.initial_radius, r.max_radius)?
            .with_elastic_weight(r.elastic_weight)
    }
}

impl SqpSettings {
    /// Finite-difference step in scaled variables, in (0, 0.1].
    pub fn with_fd_step(mut self, h: f64) -> Result<Self, SettingsError> {
        self.fd_step = check("fd_step", h, h > 0.0 && h <= 0.1, "a number in (0, 0.1]")?;
        Ok(self)
    }

    /// Stationarity tolerance, relative to 1 + ‖∇f‖∞, in (0, 1).
    pub fn with_kkt_tolerance(mut self, tol: f64) -> Result<Self, SettingsError> {
        self.kkt_tolerance = check(
            "kkt_tolerance",
            tol,
            tol > 0.0 && tol < 1.0,
            "a number in (0, 1)",
        )?;
        Ok(self)
    }

    /// Feasibility tolerance on the scaled constraints, in (0, 1).
    pub fn with_feasibility_tolerance(mut self, tol: f64) -> Result<Self, SettingsError> {
        self.feasibility_tolerance = check(
            "feasibility_tolerance",
            tol,
            tol > 0.0 && tol < 1.0,
            "a number in (0, 1)",
        )?;
        Ok(self)
    }

    /// The trust region's first and largest radii (scaled variables), 0 < initial ≤ max.
    pub fn with_radii(mut self, initial: f64, max: f64) -> Result<Self, SettingsError> {
        self.max_radius = check("max_radius", max, max > 0.0, "a number > 0")?;
        self.initial_radius = check(
            "initial_radius",
            initial,
            initial > 0.0 && initial <= max,
            "a number in (0, max_radius]",
        )?;
        Ok(self)
    }

    /// ρ, the weight of the slacks in elastic mode, > 0.
    pub fn with_elastic_weight(mut self, rho: f64) -> Result<Self, SettingsError> {
        self.elastic_weight = check("elastic_weight", rho, rho > 0.0, "a number > 0")?;
        Ok(self)
    }

    /// Finite-difference step in scaled variables.
    pub fn fd_step(&self) -> f64 {
        self.fd_step
    }
    /// Stationarity tolerance, relative to 1 + ‖∇f‖∞.
    pub fn kkt_tolerance(&self) -> f64 {
        self.kkt_tolerance
    }
    /// Feasibility tolerance on c (the design layer scales constraints to O(1)).
    pub fn feasibility_tolerance(&self) -> f64 {
        self.feasibility_tolerance
    }
    /// The trust region's first radius.
    pub fn initial_radius(&self) -> f64 {
        self.initial_radius
    }
    /// The trust region's largest radius.
    pub fn max_radius(&self) -> f64 {
        self.max_radius
    }
    /// ρ, the weight of the slacks in elastic mode.
    pub fn elastic_weight(&self) -> f64 {
        self.elastic_weight
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn setters_refuse_values_out_of_range_and_name_the_setting() {
        let s = SqpSettings::default();
        assert_eq!(s.clone().with_fd_step(0.0).unwrap_err().name, "fd_step");
        assert_eq!(
            s.clone().with_fd_step(f64::NAN).unwrap_err().name,
            "fd_step"
        );
        assert_eq!(
            s.clone().with_kkt_tolerance(-1e-6).unwrap_err().name,
            "kkt_tolerance"
        );
        assert_eq!(
            s.clone().with_radii(2.0, 1.0).unwrap_err().name,
            "initial_radius"
        );
        assert_eq!(
            s.clone().with_elastic_weight(0.0).unwrap_err().name,
            "elastic_weight"
        );
        let ok = s.with_fd_step(1e-5).unwrap().with_radii(0.2, 1.0).unwrap();
        assert_eq!(
            (ok.fd_step(), ok.initial_radius(), ok.max_radius()),
            (1e-5, 0.2, 1.0)
        );
    }

    #[test]
    fn deserialized_settings_pass_the_setters_checks() {
        // Written and read back: the same settings.
        let s = SqpSettings::default().with_radii(0.2, 1.0).unwrap();
        let text = serde_json::to_string(&s).unwrap();
        assert_eq!(serde_json::from_str::<SqpSettings>(&text).unwrap(), s);
        // A value the setter refuses is refused on the way in, naming the setting.
        let bad = text.replace("\"initial_radius\":0.2", "\"initial_radius\":2.0");
        assert_ne!(bad, text, "the written form holds the radius");
        let e = serde_json::from_str::<SqpSettings>(&bad).unwrap_err();
        assert!(e.to_string().contains("initial_radius"), "{e}");
        let nan = text.replace("\"fd_step\":1e-6", "\"fd_step\":-1.0");
        assert_ne!(nan, text);
        assert!(serde_json::from_str::<SqpSettings>(&nan).is_err());
    }
}
