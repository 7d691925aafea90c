//! Problem files (TOML): parse, check every key, validate every value, and build a `Study`.
//!
//! The format is documented key by key in docs/problem-format.md. Every error names the
//! file, the key, the value and what is allowed; TOML syntax errors give line and column.

use std::path::Path;
use std::sync::Arc;

use thiserror::Error;
use toml::{Table, Value};

use crate::physics::System;
use crate::physics::beam::{G_M_S2, Guideway, Layout, MAX_MODES};
use crate::physics::crossing::{ContactVelocity, Coupling, Integrator, Resolution};
use crate::physics::irregularity::SineIrregularity;
use crate::physics::vehicle::{Dimensionless, MovingForce, SprungMass, TwoStage, Vehicle};
use crate::study::{Regime, Study};

/// Why a problem file was refused.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ProblemError {
    #[error("{file}: cannot read: {message}")]
    Read { file: String, message: String },
    #[error("{file}: not valid TOML: {message}")]
    Syntax { file: String, message: String },
    #[error("{file}: unknown key `{key}`{hint}")]
    UnknownKey {
        file: String,
        key: String,
        hint: String,
    },
    #[error("{file}: missing key `{key}`: {what}")]
    Missing {
        file: String,
        key: String,
        what: String,
    },
    #[error("{file}: key `{key}` = {value} is not allowed: {allowed}")]
    Invalid {
        file: String,
        key: String,
        value: String,
        allowed: String,
    },
    #[error("{file}: keys {keys} were given together: {why}")]
    Conflict {
        file: String,
        keys: String,
        why: String,
    },
}

/// The reference beam used to give absolute values to a `[dimensionless]` problem: one span
/// of 25 m, 4000 kg/m, first frequency 5 Hz. Ratio outputs do not depend on it.
pub fn dimensionless_reference_beam(layout: Layout, modes: usize) -> crate::Result<Guideway> {
    Guideway::from_first_frequency(layout, 25.0, 4000.0, 5.0, 0.02, modes)
}

/// Every key a table may hold.
pub(crate) fn schema(table: &str) -> Vec<&'static str> {
    let keys: &[&str] = match table {
        "" => &[
            "name",
            "guideway",
            "vehicle",
            "irregularity",
            "analysis",
            "dimensionless",
            "design",
        ],
        "design" => &[
            "objective",
            "speeds_kmh",
            "coupling",
            "method",
            "starts",
            "seed",
            "max_iterations",
            "variables",
            "constraints",
            "linear",
        ],
        "design.variables" => &["key", "min", "max"],
        "design.objective" => &["minimize", "maximize"],
        "design.constraints" => &["quantity", "max"],
        "design.linear" => &["terms", "max"],
        "guideway" => &[
            "layout",
            "span_m",
            "weight_kN_per_m",
            "mass_kg_per_m",
            "first_frequency_hz",
            "bending_stiffness_N_m2",
            "damping_ratio",
            "modes",
        ],
        // The union of the three models' keys (each model refuses the others').
        "vehicle" => return [&["model"][..], TWO_STAGE_KEYS, SPRUNG_KEYS, FORCE_KEYS].concat(),
        "irregularity" => &[
            "kind",
            "depth_m",
            "depth_ratio",
            "length_ratio",
            "wavenumber_k",
        ],
        "analysis" => &[
            "coupling",
            "regime",
            "units",
            "contact_velocity",
            "speeds_kmh",
            "speeds_m_s",
            "speed_ratios",
            "sweep",
            "time_histories",
            "max_omega_dt",
            "integrator",
        ],
        "analysis.sweep" => &["ratio_from", "ratio_to", "kmh_from", "kmh_to", "points"],
        "dimensionless" => &[
            "mass_ratio",
            "primary_secondary_mass_ratio",
            "frequency_ratio",
            "suspension_frequency_ratio",
            "primary_damping_ratio",
            "secondary_damping_ratio",
            "guideway_damping_ratio",
        ],
        _ => &[],
    };
    keys.to_vec()
}

/// Levenshtein distance, for "did you mean".
fn edit_distance(a: &str, b: &str) -> usize {
    let (a, b): (Vec<char>, Vec<char>) = (
        a.to_lowercase().chars().collect(),
        b.to_lowercase().chars().collect(),
    );
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for i in 1..=a.len() {
        let mut cur = vec![i; b.len() + 1];
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            cur[j] = (prev[j] + 1).min(cur[j - 1] + 1).min(prev[j - 1] + cost);
        }
        prev = cur;
    }
    prev[b.len()]
}

pub(crate) fn suggestion(key: &str, allowed: &[&str]) -> String {
    let best = allowed.iter().map(|k| (edit_distance(key, k), *k)).min();
    match best {
        Some((d, k)) if d <= 3.max(key.len() / 3) => format!(" (did you mean `{k}`?)"),
        _ => format!(" (allowed here: {})", allowed.join(", ")),
    }
}

/// Reads typed values from one table, with errors that name the key path.
pub(crate) struct Reader<'a> {
    pub(crate) file: &'a str,
    pub(crate) path: String,
    pub(crate) table: &'a Table,
}

impl<'a> Reader<'a> {
    pub(crate) fn key(&self, k: &str) -> String {
        if self.path.is_empty() {
            k.to_string()
        } else {
            format!("{}.{k}", self.path)
        }
    }

    pub(crate) fn invalid(
        &self,
        k: &str,
        value: impl std::fmt::Display,
        allowed: &str,
    ) -> ProblemError {
        ProblemError::Invalid {
            file: self.file.to_string(),
            key: self.key(k),
            value: value.to_string(),
            allowed: allowed.to_string(),
        }
    }

    pub(crate) fn missing(&self, k: &str, what: &str) -> ProblemError {
        ProblemError::Missing {
            file: self.file.to_string(),
            key: self.key(k),
            what: what.to_string(),
        }
    }

    pub(crate) fn check_keys(&self, schema_name: &str) -> Result<(), ProblemError> {
        let allowed = schema(schema_name);
        for k in self.table.keys() {
            if !allowed.contains(&k.as_str()) {
                return Err(ProblemError::UnknownKey {
                    file: self.file.to_string(),
                    key: self.key(k),
                    hint: suggestion(k, &allowed),
                });
            }
        }
        Ok(())
    }

    pub(crate) fn has(&self, k: &str) -> bool {
        self.table.contains_key(k)
    }

    pub(crate) fn sub(&self, k: &str) -> Result<Option<Reader<'a>>, ProblemError> {
        match self.table.get(k) {
            None => Ok(None),
            Some(Value::Table(t)) => Ok(Some(Reader {
                file: self.file,
                path: self.key(k),
                table: t,
            })),
            Some(v) => Err(self.invalid(k, show(v), "a table")),
        }
    }

    pub(crate) fn number(&self, k: &str) -> Result<Option<f64>, ProblemError> {
        match self.table.get(k) {
            None => Ok(None),
            Some(Value::Float(x)) => Ok(Some(*x)),
            Some(Value::Integer(i)) => Ok(Some(*i as f64)),
            Some(v) => Err(self.invalid(k, show(v), "a number")),
        }
    }

    /// A number that must be finite and > 0.
    pub(crate) fn positive(&self, k: &str) -> Result<Option<f64>, ProblemError> {
        match self.number(k)? {
            Some(x) if !(x.is_finite() && x > 0.0) => {
                Err(self.invalid(k, x, "a finite number > 0"))
            }
            other => Ok(other),
        }
    }

    /// A number in [lo, hi).
    pub(crate) fn ratio(
        &self,
        k: &str,
        lo: f64,
        hi: f64,
        why: &str,
    ) -> Result<Option<f64>, ProblemError> {
        match self.number(k)? {
            Some(x) if !(x.is_finite() && x >= lo && x < hi) => Err(self.invalid(
                k,
                x,
                &format!("a number from {lo} up to (not including) {hi}{why}"),
            )),
            other => Ok(other),
        }
    }

    pub(crate) fn integer(&self, k: &str, lo: i64, hi: i64) -> Result<Option<usize>, ProblemError> {
        match self.table.get(k) {
            None => Ok(None),
            Some(Value::Integer(i)) if (lo..=hi).contains(i) => Ok(Some(*i as usize)),
            Some(v) => Err(self.invalid(k, show(v), &format!("a whole number from {lo} to {hi}"))),
        }
    }

    pub(crate) fn boolean(&self, k: &str) -> Result<Option<bool>, ProblemError> {
        match self.table.get(k) {
            None => Ok(None),
            Some(Value::Boolean(b)) => Ok(Some(*b)),
            Some(v) => Err(self.invalid(k, show(v), "true or false")),
        }
    }

    pub(crate) fn choice(&self, k: &str, options: &[&str]) -> Result<Option<String>, ProblemError> {
        match self.table.get(k) {
            None => Ok(None),
            Some(Value::String(s)) if options.contains(&s.as_str()) => Ok(Some(s.clone())),
            Some(v) => Err(self.invalid(
                k,
                show(v),
                &format!(
                    "one of {}",
                    options
                        .iter()
                        .map(|o| format!("\"{o}\""))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )),
        }
    }

    pub(crate) fn string(&self, k: &str) -> Result<Option<String>, ProblemError> {
        match self.table.get(k) {
            None => Ok(None),
            Some(Value::String(s)) => Ok(Some(s.clone())),
            Some(v) => Err(self.invalid(k, show(v), "a string")),
        }
    }

    pub(crate) fn positive_list(&self, k: &str) -> Result<Option<Vec<f64>>, ProblemError> {
        match self.table.get(k) {
            None => Ok(None),
            Some(Value::Array(a)) => {
                if a.is_empty() {
                    return Err(self.invalid(k, "[]", "a non-empty list of numbers > 0"));
                }
                a.iter()
                    .map(|v| match v {
                        Value::Float(x) if x.is_finite() && *x > 0.0 => Ok(*x),
                        Value::Integer(i) if *i > 0 => Ok(*i as f64),
                        other => Err(self.invalid(k, show(other), "a list of finite numbers > 0")),
                    })
                    .collect::<Result<Vec<_>, _>>()
                    .map(Some)
            }
            Some(v) => Err(self.invalid(k, show(v), "a list of numbers")),
        }
    }

    /// Which one of `keys` is given (its index); an error if several are, or if none is and
    /// one is `required`.
    pub(crate) fn exactly_one(
        &self,
        keys: &[&str],
        required: bool,
        what: &str,
    ) -> Result<Option<usize>, ProblemError> {
        let given: Vec<usize> = (0..keys.len()).filter(|&i| self.has(keys[i])).collect();
        match given.len() {
            0 if required => Err(self.missing(
                keys[0],
                &format!(
                    "give exactly one of {} ({what})",
                    list_keys(&self.path, keys)
                ),
            )),
            0 => Ok(None),
            1 => Ok(Some(given[0])),
            _ => Err(ProblemError::Conflict {
                file: self.file.to_string(),
                keys: list_keys(
                    &self.path,
                    &given.iter().map(|&i| keys[i]).collect::<Vec<_>>(),
                ),
                why: format!("give only one of them ({what})"),
            }),
        }
    }

    /// Keys that must not appear (they belong to another model or form).
    pub(crate) fn forbid(&self, keys: &[&str], why: &str) -> Result<(), ProblemError> {
        for k in keys {
            if self.has(k) {
                return Err(self.invalid(k, show(&self.table[*k]), why));
            }
        }
        Ok(())
    }
}

fn list_keys(path: &str, keys: &[&str]) -> String {
    keys.iter()
        .map(|k| {
            if path.is_empty() {
                format!("`{k}`")
            } else {
                format!("`{path}.{k}`")
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

pub(crate) fn show(v: &Value) -> String {
    match v {
        Value::String(s) => format!("\"{s}\""),
        Value::Table(_) => "a table".into(),
        Value::Array(a) if a.len() > 6 => format!("a list of {} values", a.len()),
        other => other.to_string(),
    }
}

/// Reads, checks and builds the study of a problem file.
pub fn load(path: &Path) -> Result<Study, ProblemError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| ProblemError::Read {
        file: file.clone(),
        message: e.to_string(),
    })?;
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    parse(&text, &file, &stem)
}

/// Parses problem text; `file` names it in messages, `default_name` is used when it has no
/// `name`.
pub fn parse(text: &str, file: &str, default_name: &str) -> Result<Study, ProblemError> {
    let table: Table = text.parse::<Table>().map_err(|e| ProblemError::Syntax {
        file: file.to_string(),
        message: e.to_string().trim_end().to_string(),
    })?;
    let root = Reader {
        file,
        path: String::new(),
        table: &table,
    };
    root.check_keys("")?;
    let name = root
        .string("name")?
        .unwrap_or_else(|| default_name.to_string());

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

    let layout = match g.choice("layout", &["single-span", "two-span"])?.as_deref() {
        Some("single-span") => Layout::SingleSpan,
        Some(_) => Layout::TwoSpan,
        None => return Err(g.missing("layout", "\"single-span\" or \"two-span\"")),
    };
    let modes = g.integer("modes", 1, MAX_MODES as i64)?.unwrap_or(5);
    let model = v
        .choice("model", &["two-stage", "sprung-mass", "moving-force"])?
        .ok_or_else(|| {
            v.missing(
                "model",
                "\"two-stage\", \"sprung-mass\" or \"moving-force\"",
            )
        })?;

    let (guideway, vehicle) = if let Some(d) = &dimless {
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
        v.forbid(&physical_v, "not with [dimensionless]: the table replaces the vehicle's physical keys (model stays)")?;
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
        let reference = dimensionless_reference_beam(layout, modes)
            .map_err(|e| g.invalid("modes", modes, &e.to_string()))?;
        let (gw, ts) = groups
            .realise(&reference)
            .map_err(|e| d.invalid("mass_ratio", groups.mass_ratio, &e.to_string()))?;
        (gw, Vehicle::TwoStage(ts))
    } else {
        let gw = read_guideway(&g, layout, modes)?;
        let veh = read_vehicle(&v, &model, &gw)?;
        (gw, veh)
    };

    let mut system = System::new(guideway, vehicle);
    if let Some(irr) = root.sub("irregularity")? {
        irr.check_keys("irregularity")?;
        system = read_irregularity(&irr, system)?;
    }

    let a = root.sub("analysis")?.ok_or_else(|| {
        root.missing(
            "analysis",
            "the [analysis] table is required (speeds at least)",
        )
    })?;
    a.check_keys("analysis")?;
    let couplings = match a
        .choice("coupling", &["coupled", "uncoupled", "both"])?
        .as_deref()
    {
        None | Some("coupled") => vec![Coupling::Coupled],
        Some("uncoupled") => vec![Coupling::Uncoupled],
        Some(_) => vec![Coupling::Coupled, Coupling::Uncoupled],
    };
    let regime = match a.choice("regime", &["steady", "from-rest"])?.as_deref() {
        None | Some("steady") => {
            if a.has("units") {
                return Err(a.invalid(
                    "units",
                    show(&a.table["units"]),
                    "only with regime = \"from-rest\"",
                ));
            }
            Regime::Steady
        }
        Some(_) => Regime::FromRest {
            units: a.integer("units", 1, 10_000)?.unwrap_or(1),
        },
    };
    let contact_velocity = match a
        .choice("contact_velocity", &["total", "report"])?
        .as_deref()
    {
        None | Some("total") => ContactVelocity::Total,
        Some(_) => ContactVelocity::Report,
    };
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
    let speeds_m_s = read_speeds(&a, &system.guideway)?;
    let time_histories = a.boolean("time_histories")?.unwrap_or(false);

    system.validate().map_err(|e| ProblemError::Invalid {
        file: file.to_string(),
        key: "(system)".into(),
        value: String::new(),
        allowed: e.to_string(),
    })?;

    Ok(Study {
        name,
        system,
        couplings,
        regime,
        contact_velocity,
        resolution,
        speeds_m_s,
        time_histories,
        dimensionless_input: dimless.is_some(),
    })
}

fn read_guideway(g: &Reader<'_>, layout: Layout, modes: usize) -> Result<Guideway, ProblemError> {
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
    Ok(Guideway {
        layout,
        span_m: span,
        mass_kg_per_m: mass,
        bending_stiffness_n_m2: ei,
        damping_ratio: zeta,
        modes,
    })
}

const TWO_STAGE_KEYS: &[&str] = &[
    "primary_mass_kg",
    "secondary_mass_kg",
    "primary_frequency_hz",
    "primary_stiffness_N_per_m",
    "primary_damping_ratio",
    "primary_damping_Ns_per_m",
    "secondary_frequency_hz",
    "secondary_stiffness_N_per_m",
    "secondary_damping_ratio",
    "secondary_damping_Ns_per_m",
];
const SPRUNG_KEYS: &[&str] = &[
    "mass_kg",
    "stiffness_N_per_m",
    "frequency_hz",
    "damping_Ns_per_m",
    "damping_ratio",
];
const FORCE_KEYS: &[&str] = &[
    "force_N",
    "pulsating_ratio",
    "pulsating_frequency_ratio",
    "pulsating_frequency_hz",
];

fn read_vehicle(v: &Reader<'_>, model: &str, g: &Guideway) -> Result<Vehicle, ProblemError> {
    let other = |m: &str| format!("not a key of model \"{model}\" (it belongs to \"{m}\")");
    match model {
        "two-stage" => {
            v.forbid(SPRUNG_KEYS, &other("sprung-mass"))?;
            v.forbid(FORCE_KEYS, &other("moving-force"))?;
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
        "sprung-mass" => {
            v.forbid(TWO_STAGE_KEYS, &other("two-stage"))?;
            v.forbid(FORCE_KEYS, &other("moving-force"))?;
            let m = v
                .positive("mass_kg")?
                .ok_or_else(|| v.missing("mass_kg", "the sprung mass, kg"))?;
            let k =
                match v.exactly_one(&["stiffness_N_per_m", "frequency_hz"], true, "the spring")? {
                    Some(0) => v.positive("stiffness_N_per_m")?.unwrap_or(0.0),
                    _ => {
                        m * (2.0
                            * std::f64::consts::PI
                            * v.positive("frequency_hz")?.unwrap_or(0.0))
                        .powi(2)
                    }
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
        _ => {
            v.forbid(TWO_STAGE_KEYS, &other("two-stage"))?;
            v.forbid(SPRUNG_KEYS, &other("sprung-mass"))?;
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
            let omega = match v.exactly_one(
                &["pulsating_frequency_ratio", "pulsating_frequency_hz"],
                false,
                "the pulsation frequency",
            )? {
                Some(0) => nonnegative(v, "pulsating_frequency_ratio")? * g.first_omega_rad_s(),
                Some(_) => nonnegative(v, "pulsating_frequency_hz")? * 2.0 * std::f64::consts::PI,
                None => 0.0,
            };
            if ratio > 0.0
                && omega == 0.0
                && !v.has("pulsating_frequency_ratio")
                && !v.has("pulsating_frequency_hz")
            {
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
    }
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

fn read_irregularity(r: &Reader<'_>, system: System) -> Result<System, ProblemError> {
    if r.choice("kind", &["sine"])?.is_none() {
        return Err(r.missing("kind", "\"sine\""));
    }
    if let Vehicle::MovingForce(_) = system.vehicle {
        return Err(r.invalid("kind", "\"sine\"", "no irregularity with model \"moving-force\": a force has no suspension for it to excite"));
    }
    let ym = system.reference_deflection_m();
    let depth = match r.exactly_one(
        &["depth_m", "depth_ratio"],
        true,
        "the depth d, or r_d = d/y_m (Eq. 43)",
    )? {
        Some(0) => finite(r, "depth_m")?,
        _ => finite(r, "depth_ratio")? * ym,
    };
    let rl = match r.exactly_one(
        &["length_ratio", "wavenumber_k"],
        true,
        "r_l, or k with kΩ = π r_l (Eq. 45)",
    )? {
        Some(0) => r.positive("length_ratio")?.unwrap_or(0.0),
        _ => {
            let k = r.positive("wavenumber_k")?.unwrap_or(0.0);
            // Ω = ω_1/ω_p, the vehicle's frequency ratio (for the sprung mass, ω = √(k/m)).
            let omega_v = match &system.vehicle {
                Vehicle::TwoStage(t) => t.ratios().primary_omega_rad_s,
                Vehicle::SprungMass(s) => (s.stiffness_n_per_m / s.mass_kg).sqrt(),
                Vehicle::MovingForce(_) => unreachable!(),
            };
            SineIrregularity::length_ratio_from_k(k, system.guideway.first_omega_rad_s() / omega_v)
        }
    };
    Ok(system.with_irregularity(Arc::new(SineIrregularity {
        depth_m: depth,
        length_ratio: rl,
    })))
}

fn finite(r: &Reader<'_>, k: &str) -> Result<f64, ProblemError> {
    match r.number(k)? {
        Some(x) if x.is_finite() => Ok(x),
        Some(x) => Err(r.invalid(k, x, "a finite number")),
        None => Ok(0.0),
    }
}

fn read_speeds(a: &Reader<'_>, g: &Guideway) -> Result<Vec<f64>, ProblemError> {
    let which = a.exactly_one(
        &["speeds_kmh", "speeds_m_s", "speed_ratios", "sweep"],
        true,
        "the speeds",
    )?;
    let speeds = match which {
        Some(0) => a
            .positive_list("speeds_kmh")?
            .unwrap_or_default()
            .iter()
            .map(|x| x / 3.6)
            .collect(),
        Some(1) => a.positive_list("speeds_m_s")?.unwrap_or_default(),
        Some(2) => a
            .positive_list("speed_ratios")?
            .unwrap_or_default()
            .iter()
            .map(|r| g.speed_from_ratio(*r))
            .collect(),
        _ => {
            let s = a.sub("sweep")?.expect("present");
            s.check_keys("analysis.sweep")?;
            let points = s
                .integer("points", 1, 100_000)?
                .ok_or_else(|| s.missing("points", "how many speeds, 1 to 100000"))?;
            let (from, to, scale) =
                match s.exactly_one(&["ratio_from", "kmh_from"], true, "where the sweep starts")? {
                    Some(0) => {
                        s.forbid(
                            &["kmh_from", "kmh_to"],
                            "not with ratio_from (use ratio_to)",
                        )?;
                        let to = s
                            .positive("ratio_to")?
                            .ok_or_else(|| s.missing("ratio_to", "the last speed ratio"))?;
                        (
                            s.positive("ratio_from")?.unwrap_or(0.0),
                            to,
                            g.critical_speed_m_s(),
                        )
                    }
                    _ => {
                        s.forbid(&["ratio_to"], "not with kmh_from (use kmh_to)")?;
                        let to = s
                            .positive("kmh_to")?
                            .ok_or_else(|| s.missing("kmh_to", "the last speed, km/h"))?;
                        (s.positive("kmh_from")?.unwrap_or(0.0), to, 1.0 / 3.6)
                    }
                };
            if to < from {
                return Err(s.invalid(
                    if scale == 1.0 / 3.6 {
                        "kmh_to"
                    } else {
                        "ratio_to"
                    },
                    to,
                    &format!("at least the start, {from}"),
                ));
            }
            if points == 1 && to != from {
                return Err(s.invalid("points", 1, "at least 2 when the sweep's ends differ"));
            }
            (0..points)
                .map(|i| {
                    let f = if points == 1 {
                        0.0
                    } else {
                        i as f64 / (points - 1) as f64
                    };
                    (from + (to - from) * f) * scale
                })
                .collect()
        }
    };
    Ok(speeds)
}
