//! The `[design]` table: variables, objective, constraints and the optimiser's settings,
//! turned into a `DesignProblem` whose systems are built from the problem file itself.
//!
//! A candidate design is the baseline problem with the variables' keys set to new values and
//! parsed again, so any physical key can be a variable and every candidate is validated like a
//! problem file. Where a variable's key is one of two forms of a quantity (a frequency or a
//! stiffness, a damping ratio or a coefficient), the baseline is rewritten in that form first.
//! When `guideway.span_m` varies, the girder section is held fixed: the baseline's EI and
//! mass per metre are kept (a `first_frequency_hz` baseline is rewritten as its EI).

use toml::{Table, Value};

use super::load_case::{ReadCase, case_index, read_cases};
use super::problem::{ProblemError, nearest_speed, parse};
use super::reader::{Reader, parse_table, show, suggestion};
use super::schema::{MAX_DESIGN_SPEEDS, schema};
use crate::design::problem::{
    Constraint, DesignProblem, Evaluator, LinearRow, LoadCase, Objective, Record, Statement,
    SystemFactory, Variable,
};
use crate::design::runner::{DesignSettings, Method};
use crate::physics::System;
use crate::physics::crossing::Coupling;
use crate::physics::vehicle::Vehicle;
use crate::study::{Quantity, Study};
use crate::units::G_M_S2;

/// A parsed design study.
pub struct DesignSpec {
    /// The design problem (statement, evaluator, log).
    pub problem: DesignProblem,
    /// The optimiser's settings.
    pub settings: DesignSettings,
    /// The problem file without `[design]`, in the forms the variables use.
    pub baseline_table: Table,
    /// The baseline study (the file's `[analysis]`, or the design's speeds and coupling).
    pub baseline: Study,
}

/// The two forms of a quantity: setting one removes the other.
fn alternative(key: &str) -> Option<&'static str> {
    Some(match key {
        "guideway.weight_kN_per_m" => "guideway.mass_kg_per_m",
        "guideway.mass_kg_per_m" => "guideway.weight_kN_per_m",
        "guideway.first_frequency_hz" => "guideway.bending_stiffness_N_m2",
        "guideway.bending_stiffness_N_m2" => "guideway.first_frequency_hz",
        "vehicle.primary_frequency_hz" => "vehicle.primary_stiffness_N_per_m",
        "vehicle.primary_stiffness_N_per_m" => "vehicle.primary_frequency_hz",
        "vehicle.primary_damping_ratio" => "vehicle.primary_damping_Ns_per_m",
        "vehicle.primary_damping_Ns_per_m" => "vehicle.primary_damping_ratio",
        "vehicle.secondary_frequency_hz" => "vehicle.secondary_stiffness_N_per_m",
        "vehicle.secondary_stiffness_N_per_m" => "vehicle.secondary_frequency_hz",
        "vehicle.secondary_damping_ratio" => "vehicle.secondary_damping_Ns_per_m",
        "vehicle.secondary_damping_Ns_per_m" => "vehicle.secondary_damping_ratio",
        "vehicle.stiffness_N_per_m" => "vehicle.frequency_hz",
        "vehicle.frequency_hz" => "vehicle.stiffness_N_per_m",
        "vehicle.damping_Ns_per_m" => "vehicle.damping_ratio",
        "vehicle.damping_ratio" => "vehicle.damping_Ns_per_m",
        _ => return None,
    })
}

/// Keys that may be design variables.
fn variable_keys() -> Vec<String> {
    let mut v: Vec<String> = schema("guideway")
        .iter()
        .filter(|k| !matches!(**k, "layout" | "modes"))
        .map(|k| format!("guideway.{k}"))
        .collect();
    v.extend(
        schema("vehicle")
            .iter()
            .filter(|k| !matches!(**k, "model" | "levitation"))
            .map(|k| format!("vehicle.{k}")),
    );
    v.extend(
        schema("vehicle.levitation")
            .iter()
            .filter(|k| **k != "model")
            .map(|k| format!("vehicle.levitation.{k}")),
    );
    v
}

/// The value of a physical key for a system, in that key's units.
fn physical_value(system: &System, key: &str) -> Option<f64> {
    if key.starts_with("guideway.") {
        // Only a beam has girder keys.
        let g = system.guideway.beam()?;
        return Some(match key {
            "guideway.span_m" => g.span_m,
            "guideway.weight_kN_per_m" => g.mass_kg_per_m * G_M_S2 / 1e3,
            "guideway.mass_kg_per_m" => g.mass_kg_per_m,
            "guideway.first_frequency_hz" => g.first_frequency_hz(),
            "guideway.bending_stiffness_N_m2" => g.bending_stiffness_n_m2,
            "guideway.damping_ratio" => g.damping_ratio,
            _ => return None,
        });
    }
    let two_pi = 2.0 * std::f64::consts::PI;
    // A stage's own keys and its f/ζ forms against the mass it carries come from the stage
    // (`Levitation::value_of`); the secondary's from Eq. 31's `spring_ratios`, as the reader
    // defines them (a train's per frame against its share of the car, per support against the
    // cabin's share). The counts and the position lists are not continuous variables.
    let stage_key = key.strip_prefix("vehicle.")?;
    Some(match &system.vehicle {
        Vehicle::TwoStage(t) => {
            let r = t.ratios();
            match key {
                "vehicle.primary_mass_kg" => t.primary_mass_kg,
                "vehicle.secondary_mass_kg" => t.secondary_mass_kg,
                "vehicle.secondary_frequency_hz" => r.secondary_omega_rad_s / two_pi,
                "vehicle.secondary_stiffness_N_per_m" => t.secondary_stiffness_n_per_m,
                "vehicle.secondary_damping_ratio" => r.secondary_damping_ratio,
                "vehicle.secondary_damping_Ns_per_m" => t.secondary_damping_ns_per_m,
                _ => t.primary.value_of(stage_key, t.total_mass_kg())?,
            }
        }
        Vehicle::SprungMass(s) => {
            let r = s.ratios();
            match key {
                "vehicle.mass_kg" => s.mass_kg,
                "vehicle.stiffness_N_per_m" => s.stiffness_n_per_m,
                "vehicle.frequency_hz" => r.omega_rad_s / two_pi,
                "vehicle.damping_Ns_per_m" => s.damping_ns_per_m,
                "vehicle.damping_ratio" => r.damping_ratio,
                _ => return None,
            }
        }
        Vehicle::MaglevTrain(t) => {
            let r = t.ratios();
            match key {
                "vehicle.magnet_length_m" => t.magnet_length_m,
                "vehicle.frame_mass_kg" => t.frame_mass_kg,
                "vehicle.cabin_mass_kg" => t.cabin_mass_kg,
                "vehicle.cabin_pitch_inertia_kg_m2" => t.cabin_pitch_inertia_kg_m2,
                "vehicle.secondary_frequency_hz" => r.secondary_omega_rad_s / two_pi,
                "vehicle.secondary_stiffness_N_per_m" => t.secondary_stiffness_n_per_m,
                "vehicle.secondary_damping_ratio" => r.secondary_damping_ratio,
                "vehicle.secondary_damping_Ns_per_m" => t.secondary_damping_ns_per_m,
                _ => t.levitation.value_of(stage_key, t.frame_share_kg())?,
            }
        }
        Vehicle::MovingForce(_) | Vehicle::ForceTrain(_) => return None,
    })
}

fn split(key: &str) -> (&str, &str) {
    key.rsplit_once('.').unwrap_or(("", key))
}

/// The table a dotted key's last part sits in (`vehicle.levitation.gap_gain_A_per_m`: the
/// `[vehicle.levitation]` table), if the file has it.
fn table_of<'t>(table: &'t mut Table, key: &str) -> Option<&'t mut Table> {
    let (path, _) = split(key);
    path.split('.')
        .try_fold(table, |t, part| match t.get_mut(part) {
            Some(Value::Table(sub)) => Some(sub),
            _ => None,
        })
}

fn set(table: &mut Table, key: &str, value: f64) {
    let k = split(key).1.to_string();
    if let Some(sub) = table_of(table, key) {
        sub.insert(k, Value::Float(value));
    }
}

fn remove(table: &mut Table, key: &str) {
    let k = split(key).1.to_string();
    if let Some(sub) = table_of(table, key) {
        sub.remove(&k);
    }
}

fn has(table: &Table, key: &str) -> bool {
    let (path, k) = split(key);
    let sub = path
        .split('.')
        .try_fold(table, |t, part| match t.get(part) {
            Some(Value::Table(sub)) => Some(sub),
            _ => None,
        });
    sub.is_some_and(|t| t.contains_key(k))
}

/// Parses the `[design]` table of a problem file, if it has one.
pub fn parse_design(
    text: &str,
    file: &str,
    default_name: &str,
) -> Result<Option<DesignSpec>, ProblemError> {
    parse_design_replaying(text, file, default_name, Vec::new())
}

/// As `parse_design`, with the problem's log seeded from an earlier run's evaluations before
/// the baseline is evaluated (`DesignProblem::replaying`).
pub fn parse_design_replaying(
    text: &str,
    file: &str,
    default_name: &str,
    records: Vec<Record>,
) -> Result<Option<DesignSpec>, ProblemError> {
    match read_design(text, file, default_name)? {
        Some(draft) => draft.build_replaying(records).map(Some),
        None => Ok(None),
    }
}

/// A design study read and checked, key by key, before anything is computed: what
/// `parse_design` builds its problem from. (Building fixes the time grids from the corners of
/// the box and evaluates the baseline.)
pub struct DesignDraft {
    /// The file, for messages.
    pub file: String,
    /// Its stem.
    pub stem: String,
    /// The statement.
    pub statement: Statement,
    /// What each of its load cases runs.
    pub load_cases: Vec<LoadCase>,
    /// The optimiser's settings.
    pub settings: DesignSettings,
    /// The design's coupling.
    pub coupling: Coupling,
    /// The baseline file without `[design]`, in the forms the variables use.
    pub baseline_table: Table,
    /// The baseline study.
    pub baseline: Study,
}

/// Reads and checks a problem file's `[design]` table, if it has one, without computing.
pub fn read_design(
    text: &str,
    file: &str,
    default_name: &str,
) -> Result<Option<DesignDraft>, ProblemError> {
    let mut table = parse_table(text, file)?;
    let Some(design_value) = table.remove("design") else {
        return Ok(None);
    };
    let Value::Table(design) = design_value else {
        return Err(ProblemError::Invalid {
            file: file.into(),
            key: "design".into(),
            value: show(&design_value),
            allowed: "a table".into(),
        });
    };
    let d = Reader {
        file,
        path: "design".into(),
        table: &design,
    };
    d.check_keys("design")?;
    if table.contains_key("dimensionless") {
        return Err(d.invalid(
            "variables",
            "given",
            "physical guideway and vehicle keys: a [dimensionless] problem cannot be designed",
        ));
    }

    let speeds_kmh = d.positive_list("speeds_kmh")?.ok_or_else(|| {
        d.missing(
            "speeds_kmh",
            "the operating speeds, km/h: every constraint holds at each",
        )
    })?;
    if speeds_kmh.len() > MAX_DESIGN_SPEEDS {
        return Err(d.invalid(
            "speeds_kmh",
            format!("a list of {} speeds", speeds_kmh.len()),
            &format!(
                "at most {MAX_DESIGN_SPEEDS} operating speeds (every evaluation of a design runs each; \
                 the dense re-check covers the range between them)"
            ),
        ));
    }
    let coupling = match d.choice("coupling", &["coupled", "uncoupled"])?.as_deref() {
        None | Some("coupled") => Coupling::Coupled,
        Some(_) => Coupling::Uncoupled,
    };
    let baseline = read_baseline(&d, &mut table, &speeds_kmh, coupling, file, default_name)?;
    let variables = read_variables(&d, &baseline.system)?;
    rewrite_in_variable_forms(&mut table, &variables, &baseline.system);
    let cases = read_cases(&d, &baseline, &speeds_kmh)?;
    let (objective, objective_case) = read_objective(&d, &variables, &cases)?;
    let constraints = read_constraints(&d, &cases)?;
    let linear = read_linear(&d, &variables)?;
    let settings = read_settings(&d)?;

    let statement = Statement {
        variables,
        objective,
        objective_case,
        constraints,
        linear,
        cases: cases.iter().map(|c| c.spec.clone()).collect(),
    };
    let load_cases = cases.into_iter().map(|c| c.case).collect();
    Ok(Some(DesignDraft {
        file: file.to_string(),
        stem: default_name.to_string(),
        statement,
        load_cases,
        settings,
        coupling,
        baseline_table: table,
        baseline,
    }))
}

impl DesignDraft {
    /// The design problem: its system factory, time grids and baseline evaluation.
    pub fn build(self) -> Result<DesignSpec, ProblemError> {
        self.build_replaying(Vec::new())
    }

    /// As `build`, with the log seeded from `records` first.
    pub fn build_replaying(self, records: Vec<Record>) -> Result<DesignSpec, ProblemError> {
        let DesignDraft {
            file,
            stem,
            statement,
            load_cases,
            settings,
            coupling,
            baseline_table: table,
            baseline,
        } = self;
        let factory = system_factory(&table, &statement.variables, &file, &stem);
        let corners = |e: crate::Error| ProblemError::Invalid {
            file: file.clone(),
            key: "design.variables".into(),
            value: "the bounds".into(),
            allowed: format!("every corner of the box must be a valid system: {e}"),
        };
        let evaluator = Evaluator::new(
            factory,
            &statement.variables,
            load_cases,
            coupling,
            baseline.contact_velocity,
        )
        .map_err(corners)?;
        let problem = DesignProblem::replaying(statement, evaluator, records).map_err(corners)?;
        Ok(DesignSpec {
            problem,
            settings,
            baseline_table: table,
            baseline,
        })
    }
}

/// The baseline study: the file without `[design]`; without an `[analysis]` table the
/// design's speeds and coupling describe it.
fn read_baseline(
    d: &Reader<'_>,
    table: &mut Table,
    speeds_kmh: &[f64],
    coupling: Coupling,
    file: &str,
    default_name: &str,
) -> Result<Study, ProblemError> {
    if !table.contains_key("analysis") {
        let mut a = Table::new();
        a.insert(
            "speeds_kmh".into(),
            Value::Array(speeds_kmh.iter().map(|v| Value::Float(*v)).collect()),
        );
        let rigid = matches!(table.get("guideway"), Some(Value::Table(g))
            if g.get("layout").and_then(|l| l.as_str()) == Some("rigid"));
        if !rigid {
            a.insert(
                "coupling".into(),
                Value::String(
                    if coupling == Coupling::Coupled {
                        "coupled"
                    } else {
                        "uncoupled"
                    }
                    .into(),
                ),
            );
        }
        table.insert("analysis".into(), Value::Table(a));
    }
    let baseline_text = toml::to_string(&*table).expect("a table serialises");
    let mut baseline = parse(&baseline_text, file, default_name)?;
    // The report shows the design speed, the top of the operating range, unless the
    // analysis names another.
    let named = matches!(table.get("analysis"), Some(Value::Table(a)) if a.contains_key("report_speed_kmh"));
    let top = speeds_kmh.iter().copied().fold(0.0, f64::max);
    if !named && let Some(v) = nearest_speed(&baseline.speeds_m_s, top) {
        baseline.report_speed_m_s = v;
    }
    if !baseline.system.vehicle.has_suspension() {
        return Err(d.invalid(
            "variables",
            "given",
            "a vehicle with a suspension (a moving force has nothing to design)",
        ));
    }
    Ok(baseline)
}

/// `design.variables`: each a physical key of this problem's model, with finite bounds.
fn read_variables(d: &Reader<'_>, baseline: &System) -> Result<Vec<Variable>, ProblemError> {
    let file = d.file;
    let allowed = variable_keys();
    let allowed_ref: Vec<&str> = allowed.iter().map(|s| s.as_str()).collect();
    let list = match d.table.get("variables") {
        Some(Value::Array(a)) if !a.is_empty() => a,
        Some(Value::Array(_)) => {
            return Err(d.invalid("variables", "[]", "a non-empty list of { key, min, max }"));
        }
        Some(v) => return Err(d.invalid("variables", show(v), "a list of { key, min, max }")),
        None => return Err(d.missing("variables", "a list of { key, min, max }")),
    };
    let mut variables = Vec::new();
    for (i, v) in list.iter().enumerate() {
        let Value::Table(t) = v else {
            return Err(d.invalid(&format!("variables[{i}]"), show(v), "{ key, min, max }"));
        };
        let r = Reader {
            file,
            path: format!("design.variables[{i}]"),
            table: t,
        };
        r.check_keys("design.variables")?;
        let key = r.string("key")?.ok_or_else(|| {
            r.missing(
                "key",
                "the physical key, e.g. \"vehicle.secondary_frequency_hz\"",
            )
        })?;
        if !allowed.contains(&key) {
            return Err(ProblemError::UnknownKey {
                file: file.into(),
                key: format!("design.variables[{i}].key = \"{key}\""),
                hint: suggestion(&key, &allowed_ref),
            });
        }
        let min = r
            .number("min")?
            .ok_or_else(|| r.missing("min", "the lower bound"))?;
        let max = r
            .number("max")?
            .ok_or_else(|| r.missing("max", "the upper bound"))?;
        if !(min.is_finite() && max.is_finite() && min < max) {
            return Err(r.invalid("max", max, &format!("a finite number above min = {min}")));
        }
        // The bounds lie in the key's own physical range.
        let own = Reader {
            file,
            path: split(&key).0.to_string(),
            table: r.table,
        };
        for bound in [min, max] {
            own.in_range(split(&key).1, bound).map_err(|e| match e {
                ProblemError::Invalid { allowed, .. } => r.invalid(
                    if bound == min { "min" } else { "max" },
                    bound,
                    &format!("a bound within {key}'s range: {allowed}"),
                ),
                other => other,
            })?;
        }
        if variables.iter().any(|x: &Variable| x.key == key) {
            return Err(r.invalid("key", format!("\"{key}\""), "each key once"));
        }
        let Some(baseline_value) = physical_value(baseline, &key) else {
            let allowed = if key.starts_with("guideway.") {
                "a girder key of a beam layout (\"single-span\" or \"two-span\"): a rigid \
                 guideway has none, and a span chain's are not design variables yet"
            } else {
                "a continuous key of this problem's vehicle model (not a count, the car's length \
                 or a list of positions, which set a train's geometry)"
            };
            return Err(r.invalid("key", format!("\"{key}\""), allowed));
        };
        variables.push(Variable {
            key,
            min,
            max,
            baseline: baseline_value,
            source: r.string("source")?,
        });
    }
    Ok(variables)
}

/// Rewrites the baseline in the forms the variables use. When the span varies and the girder
/// is given by its first frequency, the section (EI) is held instead.
fn rewrite_in_variable_forms(table: &mut Table, variables: &[Variable], baseline: &System) {
    for v in variables {
        if !has(table, &v.key) {
            if let Some(alt) = alternative(&v.key) {
                remove(table, alt);
            }
            set(table, &v.key, v.baseline);
        }
    }
    // Only a beam has girder keys (the variables' reader refuses them on a rigid guideway).
    let Some(beam) = baseline.guideway.beam() else {
        return;
    };
    if variables.iter().any(|v| v.key == "guideway.span_m")
        && has(table, "guideway.first_frequency_hz")
        && !variables
            .iter()
            .any(|v| v.key == "guideway.first_frequency_hz")
    {
        remove(table, "guideway.first_frequency_hz");
        set(
            table,
            "guideway.bending_stiffness_N_m2",
            beam.bending_stiffness_n_m2,
        );
    }
}

/// `design.objective`: minimise a quantity or a variable, or maximise a variable.
fn read_objective(
    d: &Reader<'_>,
    variables: &[Variable],
    cases: &[ReadCase],
) -> Result<(Objective, usize), ProblemError> {
    let o = match d.table.get("objective") {
        Some(Value::Table(o)) => o,
        Some(v) => {
            return Err(d.invalid(
                "objective",
                show(v),
                "{ minimize = \"...\" } or { maximize = \"...\" }",
            ));
        }
        None => {
            return Err(d.missing(
                "objective",
                "{ minimize = \"<quantity or variable>\" } or { maximize = \"<variable>\" }",
            ));
        }
    };
    let r = Reader {
        file: d.file,
        path: "design.objective".into(),
        table: o,
    };
    r.check_keys("design.objective")?;
    let case = case_index(&r, cases)?;
    let variable_only = |o: Objective| -> Result<(Objective, usize), ProblemError> {
        if r.has("case") {
            return Err(r.invalid(
                "case",
                "given",
                "only with a quantity objective: a variable is the same in every case",
            ));
        }
        Ok((o, 0))
    };
    match r.exactly_one(&["minimize", "maximize"], true, "the objective")? {
        Some(0) => {
            let q = r.string("minimize")?.unwrap_or_default();
            if let Some(j) = variables.iter().position(|v| v.key == q) {
                variable_only(Objective::MinimizeVariable(j))
            } else if let Ok(quantity) = q.parse::<Quantity>() {
                require_available(&r, "minimize", quantity, &cases[case])?;
                Ok((Objective::MinimizeQuantity(quantity), case))
            } else {
                let all: Vec<&str> = Quantity::names()
                    .into_iter()
                    .chain(variables.iter().map(|v| v.key.as_str()))
                    .collect();
                Err(ProblemError::UnknownKey {
                    file: d.file.into(),
                    key: format!("design.objective.minimize = \"{q}\""),
                    hint: suggestion(&q, &all),
                })
            }
        }
        _ => {
            let q = r.string("maximize")?.unwrap_or_default();
            match variables.iter().position(|v| v.key == q) {
                Some(j) => variable_only(Objective::MaximizeVariable(j)),
                None => Err(r.invalid(
                    "maximize",
                    format!("\"{q}\""),
                    "the key of one of the design variables",
                )),
            }
        }
    }
}

/// `design.constraints`: { quantity, max, case }, each at every speed of its case.
fn read_constraints(d: &Reader<'_>, cases: &[ReadCase]) -> Result<Vec<Constraint>, ProblemError> {
    let mut constraints = Vec::new();
    let names = Quantity::names();
    let Some(list) = d.table.get("constraints") else {
        return Ok(constraints);
    };
    let Value::Array(a) = list else {
        return Err(d.invalid("constraints", show(list), "a list of { quantity, max }"));
    };
    for (i, c) in a.iter().enumerate() {
        let Value::Table(t) = c else {
            return Err(d.invalid(&format!("constraints[{i}]"), show(c), "{ quantity, max }"));
        };
        let r = Reader {
            file: d.file,
            path: format!("design.constraints[{i}]"),
            table: t,
        };
        r.check_keys("design.constraints")?;
        let q = r
            .string("quantity")?
            .ok_or_else(|| r.missing("quantity", "an output key, e.g. \"secondary_acc_max_g\""))?;
        let Ok(quantity) = q.parse::<Quantity>() else {
            return Err(ProblemError::UnknownKey {
                file: d.file.into(),
                key: format!("design.constraints[{i}].quantity = \"{q}\""),
                hint: suggestion(&q, &names),
            });
        };
        let case = case_index(&r, cases)?;
        require_available(&r, "quantity", quantity, &cases[case])?;
        let (max, shown_as) = read_limit(&r, quantity)?;
        constraints.push(Constraint {
            quantity,
            case,
            max,
            shown_as,
            source: r.string("source")?,
        });
    }
    Ok(constraints)
}

/// A constraint's `max`: a number > 0 in the quantity's unit, or for a deflection-to-span ratio
/// "L/N" as codes state it (N > 0). Returns the limit and how to show it.
fn read_limit(r: &Reader<'_>, quantity: Quantity) -> Result<(f64, String), ProblemError> {
    if let Some(Value::String(text)) = r.table.get("max") {
        let n = text
            .strip_prefix("L/")
            .and_then(|n| n.trim().parse::<f64>().ok())
            .filter(|n| n.is_finite() && *n > 0.0);
        return match n {
            Some(n) if quantity == Quantity::DeflectionOverSpan => Ok((1.0 / n, format!("L/{n}"))),
            _ => Err(r.invalid(
                "max",
                format!("\"{text}\""),
                "a number > 0 in the quantity's unit, or \"L/N\" for deflection_over_span",
            )),
        };
    }
    let max = r
        .positive("max")?
        .ok_or_else(|| r.missing("max", "the limit, > 0, in the quantity's unit"))?;
    let shown = if quantity == Quantity::DeflectionOverSpan {
        // A ratio given as a number is shown as L/N when it is one (to 1e-6).
        let n = 1.0 / max;
        if (n - n.round()).abs() <= 1e-6 * n {
            format!("L/{}", n.round())
        } else {
            format!("{max}")
        }
    } else {
        format!("{max}")
    };
    Ok((max, shown))
}

/// Refuses a quantity the case's model and regime cannot produce, listing those they can.
fn require_available(
    r: &Reader<'_>,
    key: &str,
    q: Quantity,
    case: &ReadCase,
) -> Result<(), ProblemError> {
    let regime = &case.case.regime;
    if q.available_in(&case.system, regime) {
        return Ok(());
    }
    let can: Vec<&str> = Quantity::available_in_regime(&case.system, regime)
        .into_iter()
        .map(|q| q.name())
        .collect();
    Err(r.invalid(
        key,
        format!("\"{q}\""),
        &format!(
            "a quantity the model produces in load case \"{}\" ({} regime): {}",
            case.spec.name,
            regime.name(),
            can.join(", ")
        ),
    ))
}

/// `design.linear`: exact rows Σ coefficient · variable ≤ max.
fn read_linear(d: &Reader<'_>, variables: &[Variable]) -> Result<Vec<LinearRow>, ProblemError> {
    let mut linear = Vec::new();
    let Some(list) = d.table.get("linear") else {
        return Ok(linear);
    };
    let Value::Array(a) = list else {
        return Err(d.invalid(
            "linear",
            show(list),
            "a list of { terms = { key = coefficient }, max }",
        ));
    };
    for (i, l) in a.iter().enumerate() {
        let Value::Table(t) = l else {
            return Err(d.invalid(&format!("linear[{i}]"), show(l), "{ terms, max }"));
        };
        let r = Reader {
            file: d.file,
            path: format!("design.linear[{i}]"),
            table: t,
        };
        r.check_keys("design.linear")?;
        let max = r
            .number("max")?
            .filter(|x| x.is_finite())
            .ok_or_else(|| r.missing("max", "a finite right-hand side"))?;
        let Some(terms) = r.sub("terms")? else {
            return Err(r.missing("terms", "{ \"<variable key>\" = coefficient, ... }"));
        };
        let mut row = Vec::new();
        for (k, _) in terms.table.iter() {
            let j = variables.iter().position(|v| &v.key == k).ok_or_else(|| {
                terms.invalid(k, "a term", "the key of one of the design variables")
            })?;
            let c = terms
                .number(k)?
                .filter(|x| x.is_finite())
                .ok_or_else(|| terms.invalid(k, show(&terms.table[k]), "a finite coefficient"))?;
            row.push((j, c));
        }
        if row.is_empty() {
            return Err(r.invalid("terms", "{}", "at least one term"));
        }
        linear.push(LinearRow {
            terms: row,
            max,
            source: r.string("source")?,
        });
    }
    Ok(linear)
}

/// The optimiser's keys: method, starts, seed, iteration limit.
fn read_settings(d: &Reader<'_>) -> Result<DesignSettings, ProblemError> {
    let method = match d
        .choice("method", &["sqp", "particle-swarm", "nelder-mead"])?
        .as_deref()
    {
        None | Some("sqp") => Method::Sqp,
        Some("particle-swarm") => Method::ParticleSwarm,
        Some(_) => Method::NelderMead,
    };
    let mut settings = DesignSettings {
        method,
        ..DesignSettings::default()
    };
    if let Some(s) = d.integer("starts", 1, 64)? {
        settings.starts = s;
    }
    if let Some(s) = d.integer("seed", 0, i64::MAX)? {
        settings.seed = s as u64;
    }
    if let Some(s) = d.integer("max_iterations", 1, 10_000)? {
        settings.max_iterations = s as u64;
    }
    Ok(settings)
}

/// A candidate design is the baseline file with the variables' keys set, parsed again: any
/// physical key can be a variable, and every candidate is validated as a user's file is.
fn system_factory(
    table: &Table,
    variables: &[Variable],
    file: &str,
    default_name: &str,
) -> SystemFactory {
    let build_table = table.clone();
    let keys: Vec<String> = variables.iter().map(|v| v.key.clone()).collect();
    let file_name = file.to_string();
    let stem = default_name.to_string();
    Box::new(move |x: &[f64]| -> crate::Result<System> {
        let mut t = build_table.clone();
        for (k, v) in keys.iter().zip(x) {
            set(&mut t, k, *v);
        }
        let text = toml::to_string(&t).expect("a table serialises");
        parse(&text, &file_name, &stem)
            .map(|s| s.system)
            .map_err(|e| crate::Error::InvalidParameter {
                name: "design".into(),
                value: format!("{x:?}"),
                allowed: e.to_string(),
            })
    })
}

/// The problem file of a design: the baseline with the variables set (runnable as it is).
pub fn design_toml(spec: &DesignSpec, x: &[f64], header: &str) -> String {
    let mut t = spec.baseline_table.clone();
    for (v, value) in spec.problem.statement.variables.iter().zip(x) {
        set(&mut t, &v.key, *value);
    }
    format!(
        "{header}{}",
        toml::to_string(&t).expect("a table serialises")
    )
}
