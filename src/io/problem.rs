//! Problem files (TOML): parse, check every key, validate every value, and build a `Study`.
//!
//! The format is documented key by key in docs/problem-format.md. Every error names the
//! file, the key, the value and what is allowed; TOML syntax errors give line and column.

use std::path::Path;

pub use super::reader::ProblemError;

use super::excitation::{check_regime_excitation, read_alignment, read_irregularity};
use super::reader::{Reader, parse_table, show};
use super::schema::{
    CHAIN_ONLY_KEYS, FORCE_KEYS, MAGLEV_ONLY_KEYS, MAX_LINE_LENGTH_M, MAX_SPEED_RATIO, MAX_SPEEDS,
    SINGLE_FORCE_KEYS, SPRUNG_KEYS, TWO_STAGE_KEYS, TWO_STAGE_MASS_KEYS, schema,
};
use crate::error::Error;
use crate::physics::System;
use crate::physics::crossing::{ContactVelocity, Coupling, Integrator, Resolution};
use crate::physics::guideway::{
    Beam, Guideway, Layout, MAX_CHAIN_SPANS, MAX_ELEMENTS_PER_SPAN, MAX_MODES, Rigid, SpanChain,
};
use crate::physics::regime::{Analysis, time_steps};
use crate::physics::vehicle::{
    Dimensionless, ForceTrain, MAX_CARS, MAX_FRAMES_PER_CAR, MaglevTrain, MovingForce, SprungMass,
    TwoStage, Vehicle,
};
use crate::study::{Regime, Study};
use crate::units::{G_M_S2, kmh_to_m_s, m_s_to_kmh};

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

/// The `[analysis]` keys other than the speeds.
struct AnalysisSettings {
    couplings: Vec<Coupling>,
    regime: Regime,
    contact_velocity: ContactVelocity,
    resolution: Resolution,
    time_histories: bool,
}

fn read_analysis(a: &Reader<'_>, system: &System) -> Result<AnalysisSettings, ProblemError> {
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
const MAX_TRAIN_UNITS: i64 = 100;

/// The default line of a line run, m.
const DEFAULT_LINE_LENGTH_M: f64 = 2000.0;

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

/// A rigid guideway: no girder keys; `span_m`, optional, the joint pitch over which a
/// per-span profile repeats (and the unit of a steady state).
fn read_rigid(g: &Reader<'_>) -> Result<Guideway, ProblemError> {
    g.forbid(
        super::schema::GIRDER_KEYS,
        "not with layout = \"rigid\": a rigid guideway has no girder to describe",
    )?;
    Ok(Guideway::Rigid(Rigid {
        span_m: g.positive("span_m")?.unwrap_or(RIGID_JOINT_PITCH_M),
    }))
}

/// A rigid guideway's joint pitch when none is given: the standard Transrapid girder of
/// 24.768 m (../shared/notes/distributed-vehicles-and-ems.md §1.2).
pub const RIGID_JOINT_PITCH_M: f64 = 24.768;

/// A chain of spans by finite elements (`layout = "spans"`): `spans_m`, and per span (one
/// value for all, or a list as long as `spans_m`) EI and the mass or weight per metre.
fn read_chain(g: &Reader<'_>, modes: usize) -> Result<SpanChain, ProblemError> {
    g.forbid(
        CHAIN_FORBIDS,
        "not with layout = \"spans\": give spans_m (the chain's span lengths) and \
         bending_stiffness_N_m2 (per span or one for all)",
    )?;
    let spans_m = g
        .positive_list("spans_m")?
        .ok_or_else(|| g.missing("spans_m", "the chain's span lengths, m, in order"))?;
    if spans_m.len() > MAX_CHAIN_SPANS {
        return Err(g.invalid(
            "spans_m",
            format!("{} spans", spans_m.len()),
            &format!("a list of 1 to {MAX_CHAIN_SPANS} span lengths"),
        ));
    }
    let n = spans_m.len();
    let mass_kg_per_m = match g.exactly_one(
        &["weight_kN_per_m", "mass_kg_per_m"],
        true,
        "the girders' weight or mass per metre, one value or one per span",
    )? {
        Some(0) => per_span(g, "weight_kN_per_m", n)?
            .iter()
            .map(|w| w * 1e3 / G_M_S2)
            .collect(),
        _ => per_span(g, "mass_kg_per_m", n)?,
    };
    let bending_stiffness_n_m2 = per_span(g, "bending_stiffness_N_m2", n)?;
    let damping_ratio = g
        .ratio("damping_ratio", 0.0, 1.0, " (modal damping ratio ζ_n)")?
        .ok_or_else(|| g.missing("damping_ratio", "ζ_n, every mode"))?;
    let chain = SpanChain {
        spans_m,
        continuous: g.boolean("continuous")?.unwrap_or(true),
        bearing_stiffness_n_per_m: g.positive("bearing_stiffness_N_per_m")?,
        bending_stiffness_n_m2,
        mass_kg_per_m,
        damping_ratio,
        modes,
        elements_per_span: g
            .integer("elements_per_span", 0, MAX_ELEMENTS_PER_SPAN as i64)?
            .unwrap_or(0),
    };
    let dofs = chain
        .degrees_of_freedom()
        .map_err(|e| g.invalid("spans_m", show(&g.table["spans_m"]), &e.to_string()))?;
    if modes > dofs {
        return Err(g.invalid(
            "modes",
            modes,
            &format!(
                "at most {dofs}, the degrees of freedom of this chain at {:?} elements a span \
                 (raise elements_per_span)",
                chain.elements()
            ),
        ));
    }
    Ok(chain)
}

/// The keys a chain does not take: one span's length and the first-frequency form of EI
/// (a chain's frequencies follow from its spans; `guideway_frequencies_hz` reports them).
const CHAIN_FORBIDS: &[&str] = &["span_m", "first_frequency_hz"];

/// A per-span value: one number for every span, or a list with one per span.
fn per_span(g: &Reader<'_>, k: &str, spans: usize) -> Result<Vec<f64>, ProblemError> {
    match g.table.get(k) {
        Some(toml::Value::Array(_)) => {
            let list = g.positive_list(k)?.unwrap_or_default();
            if list.len() != spans {
                return Err(g.invalid(
                    k,
                    format!("a list of {} values", list.len()),
                    &format!(
                        "one value for every span, or a list of {spans} (one per span of spans_m)"
                    ),
                ));
            }
            Ok(list)
        }
        Some(_) => Ok(vec![g.positive(k)?.unwrap_or(0.0); spans]),
        None => Err(g.missing(k, "one value for every span, or a list with one per span")),
    }
}

fn read_beam(g: &Reader<'_>, layout: Layout, modes: usize) -> Result<Beam, ProblemError> {
    g.forbid(
        CHAIN_ONLY_KEYS,
        "only with layout = \"spans\" (a finite-element chain of spans)",
    )?;
    let span = g
        .positive("span_m")?
        .ok_or_else(|| g.missing("span_m", "one span's length L, m"))?;
    let mass = match g.exactly_one(
        &["weight_kN_per_m", "mass_kg_per_m"],
        true,
        "the beam's weight or mass per metre",
    )? {
        Some(0) => g.positive("weight_kN_per_m")?.unwrap_or(0.0) * 1e3 / G_M_S2,
        _ => g.positive("mass_kg_per_m")?.unwrap_or(0.0),
    };
    let zeta = g
        .ratio("damping_ratio", 0.0, 1.0, " (modal damping ratio ζ_n)")?
        .ok_or_else(|| g.missing("damping_ratio", "ζ_n, every mode"))?;
    let ei = match g.exactly_one(
        &["first_frequency_hz", "bending_stiffness_N_m2"],
        true,
        "the beam's stiffness",
    )? {
        Some(0) => {
            let f1 = g.positive("first_frequency_hz")?.unwrap_or(0.0);
            let c = 2.0 * std::f64::consts::PI * f1 * span * span
                / (std::f64::consts::PI * std::f64::consts::PI);
            mass * c * c
        }
        _ => g.positive("bending_stiffness_N_m2")?.unwrap_or(0.0),
    };
    Ok(Beam {
        layout,
        span_m: span,
        mass_kg_per_m: mass,
        bending_stiffness_n_m2: ei,
        damping_ratio: zeta,
        modes,
    })
}

fn read_vehicle(v: &Reader<'_>, model: &str, g: &Guideway) -> Result<Vehicle, ProblemError> {
    let other = |m: &str| format!("not a key of model \"{model}\" (it belongs to \"{m}\")");
    if model != "maglev-train" {
        v.forbid(MAGLEV_ONLY_KEYS, &other("maglev-train"))?;
    }
    match model {
        "two-stage" => {
            v.forbid(SPRUNG_KEYS, &other("sprung-mass"))?;
            v.forbid(FORCE_KEYS, &other("moving-force"))?;
            read_two_stage(v)
        }
        "sprung-mass" => {
            v.forbid(TWO_STAGE_KEYS, &other("two-stage"))?;
            v.forbid(FORCE_KEYS, &other("moving-force"))?;
            read_sprung_mass(v)
        }
        "maglev-train" => {
            v.forbid(SPRUNG_KEYS, &other("sprung-mass"))?;
            v.forbid(FORCE_KEYS, &other("moving-force"))?;
            v.forbid(
                TWO_STAGE_MASS_KEYS,
                "not a key of model \"maglev-train\": its masses are frame_mass_kg and \
                 cabin_mass_kg",
            )?;
            read_maglev_train(v)
        }
        _ => {
            v.forbid(TWO_STAGE_KEYS, &other("two-stage"))?;
            v.forbid(SPRUNG_KEYS, &other("sprung-mass"))?;
            read_moving_force(v, g)
        }
    }
}

fn read_two_stage(v: &Reader<'_>) -> Result<Vehicle, ProblemError> {
    let mp = v
        .positive("primary_mass_kg")?
        .ok_or_else(|| v.missing("primary_mass_kg", "m_p, kg"))?;
    let ms = v
        .positive("secondary_mass_kg")?
        .ok_or_else(|| v.missing("secondary_mass_kg", "m_s, kg"))?;
    let total = mp + ms;
    // Eq. 31: ω_p² = k_p/(m_p+m_s), ζ_p = c_p/(2(m_p+m_s)ω_p); ω_s² = k_s/m_s, ζ_s = c_s/(2 m_s ω_s).
    let (kp, wp) = stiffness(v, "primary", total)?;
    let cp = damping(v, "primary", total, wp)?;
    let (ks, ws) = stiffness(v, "secondary", ms)?;
    let cs = damping(v, "secondary", ms, ws)?;
    Ok(Vehicle::TwoStage(TwoStage {
        primary_mass_kg: mp,
        secondary_mass_kg: ms,
        primary_stiffness_n_per_m: kp,
        primary_damping_ns_per_m: cp,
        secondary_stiffness_n_per_m: ks,
        secondary_damping_ns_per_m: cs,
    }))
}

/// A distributed-magnet train (docs/problem-format.md): its cars, frames and magnets, and the
/// two suspensions in either form, per frame against its share of the car (primary) and per
/// support against the cabin's share (secondary), as the two-stage model defines them.
fn read_maglev_train(v: &Reader<'_>) -> Result<Vehicle, ProblemError> {
    let need = |k: &str, what: &str| v.missing(k, what);
    let cars = v
        .integer("cars", 1, MAX_CARS as i64)?
        .ok_or_else(|| need("cars", "the number of cars (sections)"))?;
    let car_length = v
        .positive("car_length_m")?
        .ok_or_else(|| need("car_length_m", "each car's length, m"))?;
    let frames = v
        .integer("frames_per_car", 1, MAX_FRAMES_PER_CAR as i64)?
        .ok_or_else(|| need("frames_per_car", "the levitation frames of one car"))?;
    let positions = |k: &str| -> Result<Vec<f64>, ProblemError> {
        match nonnegative_list(v, k)? {
            Some(xs) if xs.len() != frames => Err(v.invalid(
                k,
                format!("{} positions", xs.len()),
                &format!("one position a frame ({frames} here, as frames_per_car)"),
            )),
            Some(xs) => Ok(xs),
            None => Ok(MaglevTrain::evenly_spaced(car_length, frames)),
        }
    };
    let frame_positions_m = positions("frame_positions_m")?;
    let secondary_positions_m = if v.has("secondary_positions_m") {
        positions("secondary_positions_m")?
    } else {
        frame_positions_m.clone()
    };
    let magnet_length_m = match v.number("magnet_length_m")? {
        Some(x) if !(x.is_finite() && x >= 0.0) => {
            return Err(v.invalid("magnet_length_m", x, "a finite length >= 0 (0: a point)"));
        }
        Some(x) => x,
        None => {
            return Err(need(
                "magnet_length_m",
                "each frame's magnet length, m (0: a point force)",
            ));
        }
    };
    let mf = v
        .positive("frame_mass_kg")?
        .ok_or_else(|| need("frame_mass_kg", "one levitation frame with its magnets, kg"))?;
    let mc = v
        .positive("cabin_mass_kg")?
        .ok_or_else(|| need("cabin_mass_kg", "one car's cabin (body), kg"))?;
    let inertia = v.positive("cabin_pitch_inertia_kg_m2")?.ok_or_else(|| {
        need(
            "cabin_pitch_inertia_kg_m2",
            "the cabin's pitch inertia about its centre, kg·m²",
        )
    })?;
    // Eq. 31 frame by frame: the primary against the frame's share of the car, the secondary
    // against the cabin's share of one support.
    let share = mf + mc / frames as f64;
    let cabin_share = mc / frames as f64;
    let (kp, wp) = stiffness(v, "primary", share)?;
    let cp = damping(v, "primary", share, wp)?;
    let (ks, ws) = stiffness(v, "secondary", cabin_share)?;
    let cs = damping(v, "secondary", cabin_share, ws)?;
    let train = MaglevTrain {
        cars,
        car_length_m: car_length,
        frame_positions_m,
        secondary_positions_m,
        magnet_length_m,
        frame_mass_kg: mf,
        cabin_mass_kg: mc,
        cabin_pitch_inertia_kg_m2: inertia,
        primary_stiffness_n_per_m: kp,
        primary_damping_ns_per_m: cp,
        secondary_stiffness_n_per_m: ks,
        secondary_damping_ns_per_m: cs,
    };
    train
        .validate()
        .map_err(|e| as_key_error(v, e, "model", "\"maglev-train\""))?;
    Ok(Vehicle::MaglevTrain(train))
}

fn read_sprung_mass(v: &Reader<'_>) -> Result<Vehicle, ProblemError> {
    let m = v
        .positive("mass_kg")?
        .ok_or_else(|| v.missing("mass_kg", "the sprung mass, kg"))?;
    let k = match v.exactly_one(&["stiffness_N_per_m", "frequency_hz"], true, "the spring")? {
        Some(0) => v.positive("stiffness_N_per_m")?.unwrap_or(0.0),
        _ => m * (2.0 * std::f64::consts::PI * v.positive("frequency_hz")?.unwrap_or(0.0)).powi(2),
    };
    let c = match v.exactly_one(
        &["damping_Ns_per_m", "damping_ratio"],
        false,
        "the damper; none means undamped",
    )? {
        Some(0) => nonnegative(v, "damping_Ns_per_m")?,
        Some(_) => {
            2.0 * v
                .ratio("damping_ratio", 0.0, 1.0, " (ζ = c/(2 m ω))")?
                .unwrap_or(0.0)
                * (k * m).sqrt()
        }
        None => 0.0,
    };
    Ok(Vehicle::SprungMass(SprungMass {
        mass_kg: m,
        stiffness_n_per_m: k,
        damping_ns_per_m: c,
    }))
}

fn read_moving_force(v: &Reader<'_>, g: &Guideway) -> Result<Vehicle, ProblemError> {
    if v.exactly_one(
        &["force_N", "forces_N"],
        true,
        "one force, or a train of forces",
    )? == Some(1)
    {
        return read_force_train(v);
    }
    v.forbid(
        &["offsets_m", "load_length_m"],
        "only with forces_N (a train of forces)",
    )?;
    let p0 = v
        .positive("force_N")?
        .ok_or_else(|| v.missing("force_N", "p0, N"))?;
    let ratio = match v.number("pulsating_ratio")? {
        Some(x) if !(x.is_finite() && x >= 0.0) => {
            return Err(v.invalid("pulsating_ratio", x, "a finite number >= 0 (p1/p0)"));
        }
        Some(x) => x,
        None => 0.0,
    };
    let forms = [
        "pulsating_frequency_ratio",
        "pulsating_frequency_hz",
        "pulsating_frequency_rad_s",
    ];
    let given = v.exactly_one(&forms, false, "the pulsation frequency")?;
    let omega = match given {
        Some(0) => {
            let w1 = g.first_omega_rad_s().ok_or_else(|| {
                v.invalid(
                    forms[0],
                    "given",
                    "a beam's ω_1 to refer to: use pulsating_frequency_hz",
                )
            })?;
            nonnegative(v, forms[0])? * w1
        }
        Some(1) => nonnegative(v, forms[1])? * 2.0 * std::f64::consts::PI,
        Some(_) => nonnegative(v, forms[2])?,
        None => 0.0,
    };
    if ratio > 0.0 && given.is_none() {
        return Err(v.missing(
            "pulsating_frequency_ratio",
            "a pulsating force needs its frequency (or pulsating_frequency_hz)",
        ));
    }
    Ok(Vehicle::MovingForce(MovingForce {
        force_n: p0,
        pulsating_ratio: ratio,
        pulsating_frequency_rad_s: omega,
    }))
}

/// A train of forces: `forces_N` and `offsets_m` (behind the first, 0 first), and optionally
/// `load_length_m`, each force spread over that length behind its position.
fn read_force_train(v: &Reader<'_>) -> Result<Vehicle, ProblemError> {
    v.forbid(
        &SINGLE_FORCE_KEYS[1..],
        "not with forces_N: a train's forces are constant (a pulsating force is one force_N)",
    )?;
    let forces_n = v.positive_list("forces_N")?.unwrap_or_default();
    let offsets_m = nonnegative_list(v, "offsets_m")?.ok_or_else(|| {
        v.missing(
            "offsets_m",
            "each force's distance behind the first, m (0 first)",
        )
    })?;
    let train = ForceTrain {
        forces_n,
        offsets_m,
        load_length_m: match v.number("load_length_m")? {
            Some(x) if !(x.is_finite() && x >= 0.0) => {
                return Err(v.invalid(
                    "load_length_m",
                    x,
                    "a finite length >= 0 (0: point forces)",
                ));
            }
            Some(x) => x,
            None => 0.0,
        },
    };
    train
        .validate()
        .map_err(|e| as_key_error(v, e, "forces_N", "given"))?;
    Ok(Vehicle::ForceTrain(train))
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

/// A list of finite numbers ≥ 0 (each within the key's range).
fn nonnegative_list(v: &Reader<'_>, k: &str) -> Result<Option<Vec<f64>>, ProblemError> {
    let Some(value) = v.table.get(k) else {
        return Ok(None);
    };
    let toml::Value::Array(items) = value else {
        return Err(v.invalid(k, show(value), "a list of numbers"));
    };
    items
        .iter()
        .map(|item| {
            let x = match item {
                toml::Value::Float(x) => *x,
                toml::Value::Integer(i) => *i as f64,
                other => return Err(v.invalid(k, show(other), "a list of finite numbers >= 0")),
            };
            if !(x.is_finite() && x >= 0.0) {
                return Err(v.invalid(k, x, "a list of finite numbers >= 0"));
            }
            v.in_range(k, x)?;
            Ok(x)
        })
        .collect::<Result<Vec<f64>, _>>()
        .map(Some)
}

fn nonnegative(r: &Reader<'_>, k: &str) -> Result<f64, ProblemError> {
    match r.number(k)? {
        Some(x) if x.is_finite() && x >= 0.0 => Ok(x),
        Some(x) => Err(r.invalid(k, x, "a finite number >= 0")),
        None => Ok(0.0),
    }
}

/// A suspension stage's stiffness from `<stage>_stiffness_N_per_m` or `<stage>_frequency_hz`
/// (ω² = k / mass). Returns (k, ω).
fn stiffness(v: &Reader<'_>, stage: &str, mass: f64) -> Result<(f64, f64), ProblemError> {
    let keys = [
        format!("{stage}_stiffness_N_per_m"),
        format!("{stage}_frequency_hz"),
    ];
    let k = match v.exactly_one(&[&keys[0], &keys[1]], true, &format!("the {stage} spring"))? {
        Some(0) => v.positive(&keys[0])?.unwrap_or(0.0),
        _ => mass * (2.0 * std::f64::consts::PI * v.positive(&keys[1])?.unwrap_or(0.0)).powi(2),
    };
    Ok((k, (k / mass).sqrt()))
}

/// A suspension stage's damping from `<stage>_damping_Ns_per_m` or `<stage>_damping_ratio`
/// (ζ = c / (2 mass ω)).
fn damping(v: &Reader<'_>, stage: &str, mass: f64, omega: f64) -> Result<f64, ProblemError> {
    let keys = [
        format!("{stage}_damping_Ns_per_m"),
        format!("{stage}_damping_ratio"),
    ];
    match v.exactly_one(&[&keys[0], &keys[1]], true, &format!("the {stage} damper"))? {
        Some(0) => nonnegative(v, &keys[0]),
        _ => Ok(2.0
            * mass
            * omega
            * v.ratio(&keys[1], 0.0, 1.0, " (a damping ratio; 1 is critical)")?
                .unwrap_or(0.0)),
    }
}

/// `report_speed_kmh`: the speed of the report's peak table and histories, one of the speeds
/// (to 1e-6 km/h); the highest speed when not given.
fn read_report_speed(a: &Reader<'_>, speeds_m_s: &[f64]) -> Result<f64, ProblemError> {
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
fn check_speeds(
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
fn check_time_grid(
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
fn read_speeds(a: &Reader<'_>, g: &Guideway) -> Result<(Vec<f64>, &'static str), ProblemError> {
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
fn no_ratio(r: &Reader<'_>, k: &str) -> ProblemError {
    r.invalid(
        k,
        "given",
        "speeds in km/h or m/s: a rigid guideway has no critical speed v_c to refer to",
    )
}

/// The unit a sweep is spaced in.
#[derive(Clone, Copy, PartialEq, Eq)]
enum SweepUnit {
    /// v/v_c.
    SpeedRatio,
    /// km/h.
    Kmh,
}

/// `points` speeds evenly spaced in the sweep's own unit, then scaled to m/s by the unit's
/// factor (v_c, or 1 km/h in m/s).
fn read_sweep(s: &Reader<'_>, g: &Guideway) -> Result<Vec<f64>, ProblemError> {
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
