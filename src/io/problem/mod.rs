//! Problem files (TOML): parse, check every key, validate every value, and build a `Study`.
//!
//! The format is documented key by key in docs/problem-format.md. Every error names the
//! file, the key, the value and what is allowed; TOML syntax errors give line and column.

use std::path::Path;

pub use super::reader::ProblemError;

mod analysis;
mod guideway;
mod vehicle;

use analysis::{
    check_speeds, check_time_grid, no_ratio, read_analysis, read_report_speed, read_speeds,
};
pub(crate) use analysis::{nearest_speed, read_regime};
use guideway::{read_beam, read_chain, read_rigid};
use vehicle::read_vehicle;

use super::excitation::{read_alignment, read_irregularity};
use super::reader::{Reader, parse_table};
use super::schema::schema;
use crate::error::Error;
use crate::physics::System;
use crate::physics::guideway::{Beam, Guideway, Layout, MAX_MODES};
use crate::physics::vehicle::{Dimensionless, Vehicle};
use crate::study::Study;

/// A problem file's text, with the names it is known by.
#[derive(Clone, Debug)]
pub struct ProblemFile {
    /// The path as given, for messages.
    pub file: String,
    /// The file's stem: the default name and output folder.
    pub stem: String,
    /// The TOML text.
    pub text: String,
}

impl ProblemFile {
    /// Reads a problem file.
    pub fn read(path: &Path) -> Result<Self, ProblemError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ProblemError::Read {
            file: file.clone(),
            message: e.to_string(),
        })?;
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        Ok(ProblemFile { file, stem, text })
    }

    /// The study it describes.
    pub fn study(&self) -> Result<Study, ProblemError> {
        parse(&self.text, &self.file, &self.stem)
    }
}

/// Reads, checks and builds the study of a problem file.
pub fn load(path: &Path) -> Result<Study, ProblemError> {
    ProblemFile::read(path)?.study()
}

/// Parses problem text; `file` names it in messages, `default_name` is used when it has no
/// `name`.
///
/// ```
/// use maglev_design::io::problem::parse;
///
/// // The report's TR06 on the Emsland concrete span, at two speeds (docs/problem-format.md).
/// let text = r#"
/// [guideway]
/// layout = "single-span"
/// span_m = 24.768
/// weight_kN_per_m = 36.8
/// first_frequency_hz = 6.5
/// damping_ratio = 0.02
/// [vehicle]
/// model = "two-stage"
/// primary_mass_kg = 32000.0
/// secondary_mass_kg = 29200.0
/// primary_frequency_hz = 7.0
/// primary_damping_ratio = 0.4
/// secondary_frequency_hz = 0.8
/// secondary_damping_ratio = 0.3
/// [analysis]
/// speeds_kmh = [200.0, 400.0]
/// "#;
/// let study = parse(text, "tr06.toml", "tr06")?;
/// assert_eq!(study.speeds_m_s.len(), 2);
/// // A key the format does not have is refused, named, with a suggestion.
/// let typo = text.replace("span_m", "spam_m");
/// let e = parse(&typo, "tr06.toml", "tr06").unwrap_err();
/// assert!(e.to_string().contains("guideway.spam_m"));
/// # Ok::<(), maglev_design::io::problem::ProblemError>(())
/// ```
pub fn parse(text: &str, file: &str, default_name: &str) -> Result<Study, ProblemError> {
    let table = parse_table(text, file)?;
    let root = Reader {
        file,
        path: String::new(),
        table: &table,
    };
    root.check_keys("")?;
    let name = root
        .string("name")?
        .unwrap_or_else(|| default_name.to_string());
    let (system, dimensionless_input) = read_system(&root)?;
    let a = root.sub("analysis")?.ok_or_else(|| {
        root.missing(
            "analysis",
            "the [analysis] table is required (speeds at least)",
        )
    })?;
    a.check_keys("analysis")?;
    let settings = read_analysis(&a, &system)?;
    let (speeds_m_s, speed_key) = read_speeds(&a, &system.guideway)?;
    let report_speed_m_s = read_report_speed(&a, &speeds_m_s)?;

    system.validate().map_err(|e| ProblemError::Invalid {
        file: file.to_string(),
        key: "(system)".into(),
        value: String::new(),
        allowed: e.to_string(),
    })?;
    check_speeds(&a, speed_key, &speeds_m_s, &system)?;
    let speed_ratio_axis = match a.choice("speed_axis", &["kmh", "ratio"])?.as_deref() {
        Some("kmh") => false,
        Some(_) if system.guideway.beam().is_none() => {
            return Err(no_ratio(&a, "speed_axis"));
        }
        Some(_) => true,
        None => dimensionless_input,
    };
    check_time_grid(&a, speed_key, &speeds_m_s, &system, &settings)?;

    Ok(Study {
        name,
        system,
        couplings: settings.couplings,
        regime: settings.regime,
        contact_velocity: settings.contact_velocity,
        resolution: settings.resolution,
        speeds_m_s,
        time_histories: settings.time_histories,
        report_speed_m_s,
        speed_ratio_axis,
    })
}

/// The guideway, the vehicle (from physical keys or the report's groups) and the
/// irregularity; and whether the groups were given.
fn read_system(root: &Reader<'_>) -> Result<(System, bool), ProblemError> {
    let g = root
        .sub("guideway")?
        .ok_or_else(|| root.missing("guideway", "the [guideway] table is required"))?;
    g.check_keys("guideway")?;
    let v = root
        .sub("vehicle")?
        .ok_or_else(|| root.missing("vehicle", "the [vehicle] table is required"))?;
    v.check_keys("vehicle")?;
    let dimless = root.sub("dimensionless")?;
    if let Some(d) = &dimless {
        d.check_keys("dimensionless")?;
    }

    let layout_name = g
        .choice("layout", &["single-span", "two-span", "spans", "rigid"])?
        .ok_or_else(|| {
            g.missing(
                "layout",
                "\"single-span\", \"two-span\", \"spans\" or \"rigid\"",
            )
        })?;
    let layout = match layout_name.as_str() {
        "single-span" => Some(Layout::SingleSpan),
        "two-span" => Some(Layout::TwoSpan),
        _ => None,
    };
    let modes = g.integer("modes", 1, MAX_MODES as i64)?.unwrap_or(5);
    let model = v
        .choice(
            "model",
            &["two-stage", "sprung-mass", "moving-force", "maglev-train"],
        )?
        .ok_or_else(|| {
            v.missing(
                "model",
                "\"two-stage\", \"sprung-mass\", \"moving-force\" or \"maglev-train\"",
            )
        })?;

    let (guideway, vehicle) = match (&dimless, layout) {
        (Some(d), Some(layout)) => read_dimensionless(d, &g, &v, &model, layout, modes)?,
        (Some(_), None) => {
            return Err(g.invalid(
                "layout",
                format!("\"{layout_name}\""),
                "\"single-span\" or \"two-span\" with a [dimensionless] table (its groups \
                 are ratios to the analytic beam)",
            ));
        }
        (None, None) if layout_name == "spans" => {
            let gw = Guideway::Chain(read_chain(&g, modes)?);
            let veh = read_vehicle(&v, &model, &gw)?;
            (gw, veh)
        }
        (None, Some(layout)) => {
            let gw = Guideway::Beam(read_beam(&g, layout, modes)?);
            let veh = read_vehicle(&v, &model, &gw)?;
            (gw, veh)
        }
        (None, None) => {
            let gw = read_rigid(&g)?;
            let veh = read_vehicle(&v, &model, &gw)?;
            (gw, veh)
        }
    };

    check_mass_ratio(&v, &guideway, &vehicle)?;
    let mut system = System::new(guideway, vehicle);
    if let Some(irr) = root.sub("irregularity")? {
        irr.check_keys("irregularity")?;
        system = read_irregularity(&irr, system)?;
    }
    if let Some(al) = root.sub("alignment")? {
        if !system.vehicle.has_suspension() {
            return Err(al.invalid(
                "curve",
                "given",
                "no alignment with model \"moving-force\": a force has no suspension to follow it",
            ));
        }
        system = system.with_alignment(read_alignment(&al)?);
    }
    Ok((system, dimless.is_some()))
}

/// The largest vehicle mass over one span's mass, ε = M/(m L): the report studies up to 2 and
/// TR06 on the steel girders is 1.56; a vehicle ten spans heavy rides no real guideway (the
/// coupled system has no steady state long before).
const MAX_MASS_RATIO: f64 = 10.0;

fn check_mass_ratio(v: &Reader<'_>, g: &Guideway, vehicle: &Vehicle) -> Result<(), ProblemError> {
    let Some(g) = g.beam() else {
        return Ok(());
    };
    let mass = match vehicle {
        // A train spreads its mass over many spans.
        Vehicle::MovingForce(_) | Vehicle::ForceTrain(_) | Vehicle::MaglevTrain(_) => {
            return Ok(());
        }
        Vehicle::SprungMass(s) => s.mass_kg,
        Vehicle::TwoStage(t) => t.total_mass_kg(),
    };
    let eps = mass / (g.mass_kg_per_m * g.span_m);
    if eps > MAX_MASS_RATIO {
        return Err(v.invalid(
            "model",
            format!("a vehicle of {mass:.0} kg, ε = M/(m L) = {eps:.3}"),
            &format!(
                "a vehicle at most {MAX_MASS_RATIO} times one span's mass ({:.0} kg here): check \
                 the masses and the guideway's weight per metre",
                MAX_MASS_RATIO * g.mass_kg_per_m * g.span_m
            ),
        ));
    }
    Ok(())
}

/// A problem stated by the report's groups (Eqs. 31-32): the two-stage vehicle on the
/// reference beam, which replaces every physical key of the guideway and vehicle.
fn read_dimensionless(
    d: &Reader<'_>,
    g: &Reader<'_>,
    v: &Reader<'_>,
    model: &str,
    layout: Layout,
    modes: usize,
) -> Result<(Guideway, Vehicle), ProblemError> {
    if model != "two-stage" {
        return Err(v.invalid("model", format!("\"{model}\""), "\"two-stage\" with a [dimensionless] table (its groups describe the two-stage vehicle)"));
    }
    let physical_g: Vec<&str> = schema("guideway")
        .iter()
        .copied()
        .filter(|k| *k != "layout" && *k != "modes")
        .collect();
    g.forbid(&physical_g, "not with [dimensionless]: the table replaces the guideway's physical keys (layout and modes stay)")?;
    let physical_v: Vec<&str> = schema("vehicle")
        .iter()
        .copied()
        .filter(|k| *k != "model")
        .collect();
    v.forbid(
        &physical_v,
        "not with [dimensionless]: the table replaces the vehicle's physical keys (model stays)",
    )?;
    let need = |k: &str| {
        d.positive(k).and_then(|x| {
            x.ok_or_else(|| d.missing(k, "every group of [dimensionless] is required"))
        })
    };
    let damping = |k: &str| {
        d.ratio(k, 0.0, 1.0, " (a damping ratio)").and_then(|x| {
            x.ok_or_else(|| d.missing(k, "every group of [dimensionless] is required"))
        })
    };
    let groups = Dimensionless {
        mass_ratio: need("mass_ratio")?,
        primary_secondary_mass_ratio: need("primary_secondary_mass_ratio")?,
        frequency_ratio: need("frequency_ratio")?,
        suspension_frequency_ratio: need("suspension_frequency_ratio")?,
        primary_damping_ratio: damping("primary_damping_ratio")?,
        secondary_damping_ratio: damping("secondary_damping_ratio")?,
        guideway_damping_ratio: damping("guideway_damping_ratio")?,
    };
    let reference = Beam::dimensionless_reference(layout, modes)
        .map_err(|e| g.invalid("modes", modes, &e.to_string()))?;
    let (gw, ts) = groups
        .realise(&reference)
        .map_err(|e| d.invalid("mass_ratio", groups.mass_ratio, &e.to_string()))?;
    Ok((Guideway::Beam(gw), Vehicle::TwoStage(ts)))
}

/// A model's own check as the table's key error: its parameter's name is the key; any other
/// error is put on `key` = `shown`.
fn as_key_error(v: &Reader<'_>, e: Error, key: &str, shown: &str) -> ProblemError {
    match e {
        Error::InvalidParameter {
            name,
            value,
            allowed,
        } => v.invalid(&name, value, &allowed),
        other => v.invalid(key, shown, &other.to_string()),
    }
}
