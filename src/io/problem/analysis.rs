//! The `[analysis]` table: the regime, the coupling, the speeds (a list, ratios or a sweep)
//! and the time grid (docs/problem-format.md).

use crate::error::Error;
use crate::io::excitation::check_regime_excitation;
use crate::io::reader::{ProblemError, Reader, show};
use crate::io::schema::{MAX_LINE_LENGTH_M, MAX_SPEED_RATIO, MAX_SPEEDS};
use crate::physics::System;
use crate::physics::crossing::{ContactVelocity, Coupling, Integrator, Resolution};
use crate::physics::guideway::Guideway;
use crate::physics::regime::{Analysis, time_steps};
use crate::physics::vehicle::Vehicle;
use crate::study::Regime;
use crate::units::{kmh_to_m_s, m_s_to_kmh};

/// The `[analysis]` keys other than the speeds.
pub(super) struct AnalysisSettings {
    pub(super) couplings: Vec<Coupling>,
    pub(super) regime: Regime,
    pub(super) contact_velocity: ContactVelocity,
    pub(super) resolution: Resolution,
    pub(super) time_histories: bool,
}

pub(super) fn read_analysis(
    a: &Reader<'_>,
    system: &System,
) -> Result<AnalysisSettings, ProblemError> {
    let choice = a.choice("coupling", &["coupled", "uncoupled", "both"])?;
    if choice.is_some() && !system.guideway.is_flexible() {
        return Err(a.invalid(
            "coupling",
            show(&a.table["coupling"]),
            "no coupling on a rigid guideway: it does not deflect, so the vehicle and the \
             guideway have nothing to exchange; remove the key",
        ));
    }
    let couplings = match choice.as_deref() {
        None | Some("coupled") => vec![Coupling::Coupled],
        Some("uncoupled") => vec![Coupling::Uncoupled],
        Some(_) => vec![Coupling::Coupled, Coupling::Uncoupled],
    };
    let regime = read_regime(a, system)?;
    let contact_velocity = match a
        .choice("contact_velocity", &["total", "report"])?
        .as_deref()
    {
        None | Some("total") => ContactVelocity::Total,
        Some(_) => ContactVelocity::Report,
    };
    // A maglev train has one form and one integrator: its ū̇ is always the total derivative
    // (v dψ̄/dx in it), and it is stepped by Lawson's RK4 (docs/model.md §12), so the keys
    // that choose otherwise would be ignored.
    if matches!(system.vehicle, Vehicle::MaglevTrain(_)) {
        if contact_velocity == ContactVelocity::Report {
            return Err(a.invalid(
                "contact_velocity",
                "\"report\"",
                "\"total\" (or none) with model \"maglev-train\": its frames meet the \
                 guideway's total rate, v dψ̄/dx included; the printed form is the two-stage \
                 vehicle's",
            ));
        }
        if a.has("integrator") {
            return Err(a.invalid(
                "integrator",
                show(&a.table["integrator"]),
                "none with model \"maglev-train\": it is stepped by Lawson's RK4 (the modes \
                 exactly) always; max_omega_dt and max_mode_omega_dt set its step",
            ));
        }
    }
    let mut resolution = Resolution::default();
    if let Some(x) = a.positive("max_omega_dt")? {
        if x > 2.0 {
            return Err(a.invalid(
                "max_omega_dt",
                x,
                "a number in (0, 2]: fourth-order explicit stages are unstable beyond about 2.8",
            ));
        }
        resolution.max_omega_dt = x;
    }
    resolution.integrator = match a.choice("integrator", &["exponential", "rk4"])?.as_deref() {
        None | Some("exponential") => Integrator::Exponential,
        Some(_) => Integrator::RungeKutta4,
    };
    Ok(AnalysisSettings {
        couplings,
        regime,
        contact_velocity,
        resolution,
        time_histories: a.boolean("time_histories")?.unwrap_or(false),
    })
}

/// The most units of a maglev train's run from rest or along a line (its state holds them all,
/// and its record every unit's modes at every step).
pub(super) const MAX_TRAIN_UNITS: i64 = 100;

/// The default line of a line run, m.
pub(super) const DEFAULT_LINE_LENGTH_M: f64 = 2000.0;

/// `regime`, with `units` (from rest; a line run on a beam) or `line_length_m` (a line run on
/// a rigid guideway, covered by whole joint pitches).
pub(crate) fn read_regime(a: &Reader<'_>, system: &System) -> Result<Regime, ProblemError> {
    let name = a
        .choice("regime", &["steady", "from-rest", "spectral", "line"])?
        .unwrap_or_else(|| "steady".into());
    let rigid = !system.guideway.is_flexible();
    let only = |k: &str, why: &str| -> Result<(), ProblemError> {
        match a.table.get(k) {
            Some(v) => Err(a.invalid(k, show(v), why)),
            None => Ok(()),
        }
    };
    let maglev = matches!(system.vehicle, Vehicle::MaglevTrain(_));
    if system.vehicle.is_train() && !(name == "steady" || maglev) {
        let why = "\"steady\" for a train of forces: every unit is at rest when the train \
                   arrives and responds alike, so its passage over one unit is the whole answer";
        return Err(a.invalid("regime", format!("\"{name}\""), why));
    }
    if maglev && rigid && name != "spectral" {
        return Err(a.invalid(
            "regime",
            format!("\"{name}\""),
            "\"spectral\" for a maglev train on a rigid guideway: there it stands still in \
             static equilibrium but for random roughness (give a flexible guideway for the \
             other regimes)",
        ));
    }
    let unit = system.guideway.unit_length_m();
    let max_units = ((MAX_LINE_LENGTH_M / unit).floor() as i64).max(1);
    let regime = match name.as_str() {
        "steady" | "spectral" => {
            only("units", "only with regime = \"from-rest\" or \"line\"")?;
            only(
                "line_length_m",
                "only with regime = \"line\" on a rigid guideway",
            )?;
            if name == "steady" {
                Regime::Steady
            } else {
                Regime::Spectral
            }
        }
        "from-rest" => {
            only(
                "line_length_m",
                "only with regime = \"line\" on a rigid guideway",
            )?;
            // A maglev train's run carries every unit of the line in its state.
            let most = if maglev { MAX_TRAIN_UNITS } else { 10_000 };
            Regime::FromRest {
                units: a.integer("units", 1, most)?.unwrap_or(1),
            }
        }
        _ if rigid => {
            only(
                "units",
                "line_length_m on a rigid guideway: it has no spans to count",
            )?;
            let length = a
                .positive("line_length_m")?
                .unwrap_or(DEFAULT_LINE_LENGTH_M);
            // Whole pitches covering the length; a length that is a whole number of pitches
            // to rounding (as the writer gives it back) is that number.
            Regime::Line {
                units: (length / unit - 1e-9).ceil().max(1.0) as usize,
            }
        }
        _ => {
            only(
                "line_length_m",
                "units on a beam: the line is a whole number of spans",
            )?;
            let default = (DEFAULT_LINE_LENGTH_M / unit).ceil() as usize;
            // A maglev train's run carries every unit of the line in its state.
            let most = if maglev {
                max_units.min(MAX_TRAIN_UNITS)
            } else {
                max_units
            };
            Regime::Line {
                units: a
                    .integer("units", 1, most)?
                    .unwrap_or(default.min(most as usize)),
            }
        }
    };
    check_regime_excitation(a, &regime, system)?;
    Ok(regime)
}

/// `report_speed_kmh`: the speed of the report's peak table and histories, one of the speeds
/// (to 1e-6 km/h); the highest speed when not given.
pub(super) fn read_report_speed(a: &Reader<'_>, speeds_m_s: &[f64]) -> Result<f64, ProblemError> {
    let highest = speeds_m_s.iter().copied().fold(0.0, f64::max);
    let Some(kmh) = a.positive("report_speed_kmh")? else {
        return Ok(highest);
    };
    nearest_speed(speeds_m_s, kmh).ok_or_else(|| {
        a.invalid(
            "report_speed_kmh",
            kmh,
            "one of the analysis speeds (the report shows a computed case)",
        )
    })
}

/// The speed of the list within 1e-6 km/h of `kmh`.
pub(crate) fn nearest_speed(speeds_m_s: &[f64], kmh: f64) -> Option<f64> {
    speeds_m_s
        .iter()
        .copied()
        .find(|v| (m_s_to_kmh(*v) - kmh).abs() <= 1e-6)
}

/// Refuses a speed above `MAX_SPEED_RATIO` times the critical speed.
pub(super) fn check_speeds(
    a: &Reader<'_>,
    key: &str,
    speeds_m_s: &[f64],
    system: &System,
) -> Result<(), ProblemError> {
    // A rigid guideway has no critical speed; the absolute range applies.
    let Some(vc) = system.guideway.critical_speed_m_s() else {
        return Ok(());
    };
    match speeds_m_s.iter().find(|v| **v > MAX_SPEED_RATIO * vc) {
        Some(v) => Err(a.invalid(
            key,
            format!("{:.1} km/h", m_s_to_kmh(*v)),
            &format!(
                "speeds up to {MAX_SPEED_RATIO} times the critical speed v_c = 2 f1 L = {:.1} km/h \
                 ({:.1} km/h): beyond it the beam hardly moves under the load and the model no \
                 longer describes a real line",
                m_s_to_kmh(vc),
                m_s_to_kmh(MAX_SPEED_RATIO * vc)
            ),
        )),
        None => Ok(()),
    }
}

/// Refuses a case whose time grid would be too fine to compute (`Error::TooManySteps`),
/// naming the key that makes it so: `max_omega_dt` if the default would do, the speeds
/// otherwise (the slowest speed crosses for the longest time).
pub(super) fn check_time_grid(
    a: &Reader<'_>,
    speed_key: &str,
    speeds_m_s: &[f64],
    system: &System,
    settings: &AnalysisSettings,
) -> Result<(), ProblemError> {
    let slowest = speeds_m_s.iter().copied().fold(f64::INFINITY, f64::min);
    let steps = |resolution: Resolution| -> crate::Result<()> {
        for &coupling in &settings.couplings {
            let analysis = Analysis {
                coupling,
                contact_velocity: settings.contact_velocity,
                resolution,
                ..Analysis::default()
            };
            time_steps(system, slowest, &analysis)?;
        }
        Ok(())
    };
    match steps(settings.resolution) {
        Err(e @ Error::TooManySteps { .. }) => {
            let default = Resolution {
                integrator: settings.resolution.integrator,
                ..Resolution::default()
            };
            let key = if a.has("max_omega_dt") && steps(default).is_ok() {
                "max_omega_dt"
            } else {
                speed_key
            };
            let value = if key == "max_omega_dt" {
                settings.resolution.max_omega_dt.to_string()
            } else {
                format!("{:.4} km/h (the slowest)", m_s_to_kmh(slowest))
            };
            Err(a.invalid(key, value, &e.to_string()))
        }
        _ => Ok(()),
    }
}

/// The speeds, m/s, and the key they were given by.
pub(super) fn read_speeds(
    a: &Reader<'_>,
    g: &Guideway,
) -> Result<(Vec<f64>, &'static str), ProblemError> {
    let keys = ["speeds_kmh", "speeds_m_s", "speed_ratios", "sweep"];
    let which = a.exactly_one(&keys, true, "the speeds")?;
    let speeds = match which {
        Some(0) => a
            .positive_list("speeds_kmh")?
            .unwrap_or_default()
            .iter()
            .map(|x| kmh_to_m_s(*x))
            .collect(),
        Some(1) => a.positive_list("speeds_m_s")?.unwrap_or_default(),
        Some(2) => {
            let vc = g
                .critical_speed_m_s()
                .ok_or_else(|| no_ratio(a, "speed_ratios"))?;
            a.positive_list("speed_ratios")?
                .unwrap_or_default()
                .iter()
                .map(|r| r * vc)
                .collect()
        }
        _ => {
            let s = a.sub("sweep")?.expect("present");
            s.check_keys("analysis.sweep")?;
            read_sweep(&s, g)?
        }
    };
    Ok((speeds, keys[which.unwrap_or(3)]))
}

/// Speed ratios need a beam's critical speed.
pub(super) fn no_ratio(r: &Reader<'_>, k: &str) -> ProblemError {
    r.invalid(
        k,
        "given",
        "speeds in km/h or m/s: a rigid guideway has no critical speed v_c to refer to",
    )
}

/// The unit a sweep is spaced in.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum SweepUnit {
    /// v/v_c.
    SpeedRatio,
    /// km/h.
    Kmh,
}

/// `points` speeds evenly spaced in the sweep's own unit, then scaled to m/s by the unit's
/// factor (v_c, or 1 km/h in m/s).
pub(super) fn read_sweep(s: &Reader<'_>, g: &Guideway) -> Result<Vec<f64>, ProblemError> {
    let points = s
        .integer("points", 1, MAX_SPEEDS as i64)?
        .ok_or_else(|| s.missing("points", "how many speeds, 1 to 10000"))?;
    let unit = match s.exactly_one(&["ratio_from", "kmh_from"], true, "where the sweep starts")? {
        Some(0) => {
            s.forbid(
                &["kmh_from", "kmh_to"],
                "not with ratio_from (use ratio_to)",
            )?;
            SweepUnit::SpeedRatio
        }
        _ => {
            s.forbid(&["ratio_to"], "not with kmh_from (use kmh_to)")?;
            SweepUnit::Kmh
        }
    };
    let (from_key, to_key, what, scale) = match unit {
        SweepUnit::SpeedRatio => (
            "ratio_from",
            "ratio_to",
            "the last speed ratio",
            g.critical_speed_m_s()
                .ok_or_else(|| no_ratio(s, "ratio_from"))?,
        ),
        SweepUnit::Kmh => (
            "kmh_from",
            "kmh_to",
            "the last speed, km/h",
            kmh_to_m_s(1.0),
        ),
    };
    let to = s.positive(to_key)?.ok_or_else(|| s.missing(to_key, what))?;
    let from = s.positive(from_key)?.unwrap_or(0.0);
    if to < from {
        return Err(s.invalid(to_key, to, &format!("at least the start, {from}")));
    }
    if points == 1 && to != from {
        return Err(s.invalid("points", 1, "at least 2 when the sweep's ends differ"));
    }
    Ok((0..points)
        .map(|i| {
            let f = if points == 1 {
                0.0
            } else {
                i as f64 / (points - 1) as f64
            };
            (from + (to - from) * f) * scale
        })
        .collect())
}
