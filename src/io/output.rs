//! Machine-readable outputs: `summary.json` (stable keys, see docs/problem-format.md) and one
//! CSV of time histories per case, written into a folder that appears only when complete.

use std::fmt::Write as _;

use std::collections::BTreeMap;

use serde::Serialize;

use crate::design::problem::{CaseSpec, DesignProblem, WorstValue};
use crate::design::runner::{DesignOutcome, Method, Multiplier, Point};
use crate::design::status::LimitVerdict;
use crate::physics::crossing::Coupling;
use crate::physics::guideway::Guideway;
use crate::physics::response::History;
use crate::physics::vehicle::{Dimensionless, Vehicle};
use crate::study::{CaseResult, CaseView, PeakSummary, Quantity, Regime, Study};
use crate::units::m_s_to_kmh;

pub use super::output_dir::OutputDir;

/// The report's groups (Eqs. 31-32), with the derived ε_p and ε_s.
#[derive(Clone, Debug, Serialize)]
pub struct Groups {
    /// ε = (m_p + m_s)/(m L).
    pub mass_ratio: f64,
    /// ε_p = m_p/(m L).
    pub primary_mass_ratio: f64,
    /// ε_s = m_s/(m L).
    pub secondary_mass_ratio: f64,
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

impl From<Dimensionless> for Groups {
    fn from(d: Dimensionless) -> Self {
        Groups {
            mass_ratio: d.mass_ratio,
            primary_mass_ratio: d.primary_mass_ratio(),
            secondary_mass_ratio: d.secondary_mass_ratio(),
            primary_secondary_mass_ratio: d.primary_secondary_mass_ratio,
            frequency_ratio: d.frequency_ratio,
            suspension_frequency_ratio: d.suspension_frequency_ratio,
            primary_damping_ratio: d.primary_damping_ratio,
            secondary_damping_ratio: d.secondary_damping_ratio,
            guideway_damping_ratio: d.guideway_damping_ratio,
        }
    }
}

/// What the tool understood of a problem: the quantities `check` prints.
#[derive(Clone, Debug, Serialize)]
pub struct Derived {
    /// "single-span", "two-span", "spans" (a finite-element chain) or "rigid".
    pub layout: String,
    /// The vehicle model's key.
    pub model: String,
    /// One span's length L (for a rigid guideway, the joint pitch).
    pub span_m: f64,
    /// The repeating unit's length.
    pub unit_length_m: f64,
    /// The unit's spans, in order.
    pub spans_m: Vec<f64>,
    /// Modes kept (0 on a rigid guideway).
    pub modes: usize,
    /// The natural frequencies of the modes kept, Hz (empty on a rigid guideway).
    pub guideway_frequencies_hz: Vec<f64>,
    /// Beam mass per metre (a chain's first span); null on a rigid guideway.
    pub mass_kg_per_m: Option<f64>,
    /// EI (a chain's first span); null on a rigid guideway.
    #[serde(rename = "bending_stiffness_N_m2")]
    pub bending_stiffness_n_m2: Option<f64>,
    /// f_1; null on a rigid guideway.
    pub first_frequency_hz: Option<f64>,
    /// v_c = 2 f_1 L, m/s; null on a rigid guideway and on a span chain (whose spans need
    /// not be equal: its modes are in `guideway_frequencies_hz`).
    pub critical_speed_m_s: Option<f64>,
    /// v_c, km/h; null on a rigid guideway.
    pub critical_speed_kmh: Option<f64>,
    /// The static load: p0 or the vehicle's weight.
    #[serde(rename = "weight_N")]
    pub weight_n: f64,
    /// The reference of the deflection ratios: p0 L³/48EI (moving force) or y_m (Eq. 30);
    /// null on a rigid guideway, which does not deflect.
    pub reference_deflection_m: Option<f64>,
    /// y_m ω_1², the reference of the acceleration ratios; null on a rigid guideway.
    pub reference_acceleration_m_s2: Option<f64>,
    /// The report's groups, for a two-stage vehicle on a beam.
    pub dimensionless: Option<Groups>,
    /// A train of forces: how many (null for one vehicle or force).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub train_loads: Option<usize>,
    /// A train of forces: from its first load's front to its last load's rear, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub train_length_m: Option<f64>,
    /// The speeds, m/s.
    pub speeds_m_s: Vec<f64>,
    /// The speeds as v/v_c; null entries on a rigid guideway.
    pub speed_ratios: Vec<Option<f64>>,
}

/// What the tool understood of a study.
pub fn derived(study: &Study) -> Derived {
    let s = &study.system;
    let g = &s.guideway;
    let beam = g.beam();
    let basis = g.modal_basis().ok();
    let frequencies: Vec<f64> = basis.as_ref().map_or_else(Vec::new, |b| {
        b.modes
            .iter()
            .map(|m| m.omega_rad_s / (2.0 * std::f64::consts::PI))
            .collect()
    });
    let chain = g.chain();
    let train = match &s.vehicle {
        crate::Vehicle::ForceTrain(t) => Some(t),
        _ => None,
    };
    Derived {
        layout: layout_name(g).into(),
        model: model_name(&s.vehicle).into(),
        span_m: g.span_m(),
        unit_length_m: g.unit_length_m(),
        spans_m: basis.as_ref().map_or_else(Vec::new, |b| b.spans_m.clone()),
        modes: g.modes(),
        mass_kg_per_m: g.mass_kg_per_m().or(chain.map(|c| c.mass_kg_per_m[0])),
        bending_stiffness_n_m2: beam
            .map(|b| b.bending_stiffness_n_m2)
            .or(chain.map(|c| c.bending_stiffness_n_m2[0])),
        first_frequency_hz: g.first_frequency_hz().or(frequencies.first().copied()),
        guideway_frequencies_hz: frequencies,
        critical_speed_m_s: g.critical_speed_m_s(),
        critical_speed_kmh: g.critical_speed_m_s().map(m_s_to_kmh),
        weight_n: s.vehicle.weight_n(),
        reference_deflection_m: s.reference_deflection_m(),
        reference_acceleration_m_s2: s.reference_acceleration_m_s2(),
        dimensionless: s.dimensionless().map(Groups::from),
        train_loads: train.map(|t| t.forces_n.len()),
        train_length_m: train.map(|t| t.length_m()),
        speeds_m_s: study.speeds_m_s.clone(),
        speed_ratios: study.speeds_m_s.iter().map(|v| g.speed_ratio(*v)).collect(),
    }
}

/// The guideway layout's key in problem files and summaries.
pub fn layout_name(g: &Guideway) -> &'static str {
    match g {
        Guideway::Beam(b) => match b.layout {
            crate::Layout::SingleSpan => "single-span",
            crate::Layout::TwoSpan => "two-span",
        },
        Guideway::Rigid(_) => "rigid",
        Guideway::Chain(_) => "spans",
    }
}

/// The model's key in problem files and summaries.
pub fn model_name(v: &Vehicle) -> &'static str {
    match v {
        Vehicle::MovingForce(_) | Vehicle::ForceTrain(_) => "moving-force",
        Vehicle::SprungMass(_) => "sprung-mass",
        Vehicle::TwoStage(_) => "two-stage",
        Vehicle::MaglevTrain(_) => "maglev-train",
    }
}

/// The coupling's key ("none" for a moving force).
pub fn coupling_name(c: Option<Coupling>) -> &'static str {
    match c {
        None => "none",
        Some(Coupling::Coupled) => "coupled",
        Some(Coupling::Uncoupled) => "uncoupled",
    }
}

/// One case of `summary.json`.
#[derive(Clone, Debug, Serialize)]
pub struct CaseSummary {
    /// "coupled", "uncoupled" or "none".
    pub coupling: &'static str,
    /// "steady", "from-rest", "spectral" or "line".
    pub regime: &'static str,
    /// The spectral regime's route: "rigid-closed-form" or "floquet-lines".
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spectral_route: Option<&'static str>,
    /// A line run: the realisations averaged (plain keys are their mean, `_p95` keys their
    /// 95th percentile).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub realisations: Option<usize>,
    /// The ISO 2631-1 Annex C comfort reaction to `comfort_wk_rms_m_s2`, in words.
    pub comfort_band: Option<&'static str>,
    /// The speed, m/s.
    pub speed_m_s: f64,
    /// The speed, km/h.
    pub speed_kmh: f64,
    /// v/v_c; null on a rigid guideway.
    pub speed_ratio: Option<f64>,
    /// Every case-summary quantity (flattened into the case).
    #[serde(flatten)]
    pub peaks: PeakSummary,
    /// The largest downward deflection at each span's midspan, in the unit's order; null on a
    /// rigid guideway and where a case has no peaks (spectral).
    pub span_midspan_deflection_max_m: Option<Vec<f64>>,
    /// Steady state: spectral radius of the unit-to-unit map (a maglev train's on the map's
    /// coarse grid, docs/model.md §12).
    pub contraction_factor: Option<f64>,
    /// Steady state: true where `contraction_factor` is an upper bound of the radius
    /// (Gelfand's), not the radius itself.
    pub contraction_factor_is_upper_bound: Option<bool>,
    /// Steady state: units from rest until the entry state is within 1e-4 of the steady one.
    pub units_to_settle: Option<usize>,
    /// Time steps per unit crossing.
    pub steps_per_unit: usize,
    /// The time step, s.
    pub time_step_s: f64,
    /// From rest: the peaks on each unit crossed.
    pub per_unit: Option<Vec<PeakSummary>>,
    /// From rest: the unit (from 1) in which each headline peak occurred.
    pub peak_unit: Option<BTreeMap<Quantity, usize>>,
    /// The CSV of time histories, relative to the output folder, when written.
    pub history_csv: Option<String>,
}

/// The whole `summary.json`.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// The problem's name.
    pub name: String,
    /// "maglev-design".
    pub tool: &'static str,
    /// The tool's version.
    pub version: &'static str,
    /// What the tool understood of the problem.
    pub derived: Derived,
    /// One entry per (speed, coupling).
    pub cases: Vec<CaseSummary>,
    /// The design study, for a problem with `[design]`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub design: Option<DesignSummary>,
}

impl Summary {
    /// The text of `summary.json`: pretty JSON with every object's keys in alphabetical order.
    pub fn to_json(&self) -> String {
        let mut out = Vec::new();
        self.write_json(&mut out).expect("writing to memory");
        String::from_utf8(out).expect("JSON is UTF-8")
    }

    /// Writes `summary.json` case by case, so that a long sweep never holds its whole text (or
    /// a JSON tree of it) in memory: the same bytes as `to_json`.
    pub fn write_json(&self, w: &mut impl std::io::Write) -> std::io::Result<()> {
        let pretty = |v: &dyn erased::Json| -> String {
            let value = v.value();
            serde_json::to_string_pretty(&value).expect("a summary serialises")
        };
        // The rest of the summary, with an empty list of cases: "cases" comes first among
        // its alphabetically ordered keys, and the cases are written in its place.
        let shell = Summary {
            name: self.name.clone(),
            tool: self.tool,
            version: self.version,
            derived: self.derived.clone(),
            cases: Vec::new(),
            design: self.design.clone(),
        };
        let text = pretty(&shell);
        let (before, after) = text
            .split_once("\"cases\": []")
            .expect("the summary has its list of cases");
        w.write_all(before.as_bytes())?;
        w.write_all(b"\"cases\": [")?;
        for (i, c) in self.cases.iter().enumerate() {
            w.write_all(if i == 0 { b"\n" } else { b",\n" })?;
            for (k, line) in pretty(c).lines().enumerate() {
                if k > 0 {
                    w.write_all(b"\n")?;
                }
                w.write_all(b"    ")?;
                w.write_all(line.as_bytes())?;
            }
        }
        if !self.cases.is_empty() {
            w.write_all(b"\n  ")?;
        }
        w.write_all(b"]")?;
        w.write_all(after.as_bytes())
    }
}

/// Serialisation through a JSON value (which orders every object's keys alphabetically).
mod erased {
    /// A value that becomes JSON.
    pub trait Json {
        /// The JSON value.
        fn value(&self) -> serde_json::Value;
    }
    impl<T: serde::Serialize> Json for T {
        fn value(&self) -> serde_json::Value {
            serde_json::to_value(self).expect("a summary serialises")
        }
    }
}

/// The summary of a study's results.
pub fn summary(study: &Study, results: &[CaseResult]) -> Summary {
    let g = &study.system.guideway;
    let cases = results
        .iter()
        .enumerate()
        .map(|(i, r)| CaseSummary {
            coupling: coupling_name(r.coupling),
            regime: r.regime.name(),
            spectral_route: r.spectral_route.map(|s| s.name()),
            realisations: r
                .spread
                .as_ref()
                .map(|_| r.regime.realisations(&study.system)),
            comfort_band: Quantity::ComfortWkRms
                .value(&r.view(&study.system))
                .map(crate::signal::weighting::iso_comfort_band),
            speed_m_s: r.speed_m_s,
            speed_kmh: m_s_to_kmh(r.speed_m_s),
            speed_ratio: g.speed_ratio(r.speed_m_s),
            peaks: PeakSummary::new(&r.view(&study.system), &r.regime),
            span_midspan_deflection_max_m: r
                .peaks
                .as_ref()
                .filter(|_| g.is_flexible())
                .map(|p| p.span_midspan_deflection_max_m.clone()),
            contraction_factor: r.contraction_factor,
            contraction_factor_is_upper_bound: r.contraction_factor_is_upper_bound,
            units_to_settle: r.units_to_settle,
            steps_per_unit: r.steps_per_unit,
            time_step_s: r.time_step_s,
            per_unit: r.per_unit.as_ref().map(|u| {
                u.iter()
                    .map(|p| {
                        PeakSummary::new(
                            &CaseView {
                                system: &study.system,
                                speed_m_s: r.speed_m_s,
                                peaks: Some(p),
                                ride: None,
                                spread: None,
                            },
                            // A unit's peaks alone: as in a steady state, no run statistics.
                            &Regime::Steady,
                        )
                    })
                    .collect()
            }),
            peak_unit: r.peak_units.as_ref().map(|u| {
                Quantity::ALL
                    .iter()
                    .filter(|q| q.in_case_summary() && q.available(&study.system))
                    .filter_map(|&q| q.unit_of(u).map(|k| (q, k + 1)))
                    .collect()
            }),
            history_csv: r.history.as_ref().map(|_| history_file_name(i, r)),
        })
        .collect();
    Summary {
        name: study.name.clone(),
        tool: "maglev-design",
        version: env!("CARGO_PKG_VERSION"),
        derived: derived(study),
        cases,
        design: None,
    }
}

/// The CSV name of case `index`.
pub fn history_file_name(index: usize, r: &CaseResult) -> String {
    format!(
        "case_{:03}_{}_{:.1}kmh.csv",
        index + 1,
        coupling_name(r.coupling),
        m_s_to_kmh(r.speed_m_s)
    )
}

/// `peaks.csv`, for spreadsheets: one row per case (speed and coupling; for a design, of the
/// baseline and of the optimum), every case-summary quantity the model produces a column.
pub fn peaks_csv(summary: &Summary) -> String {
    let first = summary.cases.first();
    let quantities: Vec<Quantity> = first
        .map(|c| {
            c.peaks
                .iter()
                .filter(|(_, v)| v.is_some())
                .map(|(q, _)| q)
                .collect()
        })
        .unwrap_or_default();
    let mut s = String::from("design,coupling,regime,speed_kmh,speed_m_s,speed_ratio");
    for q in &quantities {
        s.push(',');
        s.push_str(q.name());
    }
    s.push('\n');
    let optimum = summary.design.as_ref().map(|d| d.optimum_cases.as_slice());
    let sets = [
        ("baseline", summary.cases.as_slice()),
        ("optimum", optimum.unwrap_or(&[])),
    ];
    for (design, cases) in sets {
        for c in cases {
            let _ = write!(
                s,
                "{design},{},{},{:.6},{:.9e},{}",
                c.coupling,
                c.regime,
                c.speed_kmh,
                c.speed_m_s,
                c.speed_ratio
                    .map(|r| format!("{r:.9e}"))
                    .unwrap_or_default()
            );
            for q in &quantities {
                match c.peaks.get(*q) {
                    Some(v) => {
                        let _ = write!(s, ",{v:.9e}");
                    }
                    None => s.push(','),
                }
            }
            s.push('\n');
        }
    }
    s
}

/// Time histories as CSV. Vehicle columns are empty after the crossing (the deflections go on
/// while the unit vibrates freely).
pub fn history_csv(h: &History) -> String {
    let mut s = String::from(
        "t_s,xi_v,midspan_deflection_m,second_midspan_deflection_m,contact_deflection_m,contact_velocity_m_s,\
         primary_acc_m_s2,secondary_acc_m_s2,contact_force_N,primary_stroke_m,secondary_stroke_m\n",
    );
    for i in 0..h.t_s.len() {
        let second = h
            .second_midspan_deflection_m
            .get(i)
            .map_or(String::new(), |w| format!("{w:.9e}"));
        let _ = write!(
            s,
            "{:.9e},{:.6},{:.9e},{second}",
            h.t_s[i], h.xi_v[i], h.midspan_deflection_m[i]
        );
        if i < h.crossing_samples {
            let _ = write!(
                s,
                ",{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e}",
                h.contact_deflection_m[i],
                h.contact_velocity_m_s[i],
                h.primary_acc_m_s2[i],
                h.secondary_acc_m_s2[i],
                h.contact_force_n[i],
                h.primary_stroke_m[i],
                h.secondary_stroke_m[i]
            );
        } else {
            s.push_str(",,,,,,,");
        }
        s.push('\n');
    }
    s
}

/// A design point in `summary.json`: variables and objective in physical units, and each
/// quantity's worst value over the speeds of its load case.
#[derive(Clone, Debug, Serialize)]
pub struct PointSummary {
    /// key → value.
    pub variables: BTreeMap<String, f64>,
    /// The physical objective.
    pub objective: f64,
    /// quantity → its largest value over the design's own operating speeds (case
    /// "baseline").
    pub quantities: BTreeMap<Quantity, f64>,
    /// The other load cases: case name → quantity → its largest value over the case's speeds.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub cases: BTreeMap<String, BTreeMap<Quantity, f64>>,
}

impl PointSummary {
    /// The summary of a point, naming its load cases.
    pub fn new(p: &Point, cases: &[CaseSpec]) -> Self {
        let mut out = PointSummary {
            variables: p.variables.iter().cloned().collect(),
            objective: p.objective,
            quantities: BTreeMap::new(),
            cases: BTreeMap::new(),
        };
        for &(c, q, v) in &p.quantities {
            if c == 0 {
                out.quantities.insert(q, v);
            } else {
                out.cases
                    .entry(cases[c].name.clone())
                    .or_default()
                    .insert(q, v);
            }
        }
        out
    }
}

/// A load case of a design in `summary.json`.
#[derive(Clone, Debug, Serialize)]
pub struct CaseSpecSummary {
    /// Its name.
    pub name: String,
    /// Its regime.
    pub regime: &'static str,
    /// Its speeds, km/h.
    pub speeds_kmh: Vec<f64>,
}

/// One limit of a design: its values at the baseline and the optimum and what it costs.
#[derive(Clone, Debug, Serialize)]
pub struct ConstraintSummary {
    /// The limited quantity.
    pub quantity: Quantity,
    /// The load case it holds in.
    pub case: String,
    /// The limit.
    pub max: f64,
    /// The limit as the problem file gives it (`L/3800` for a deflection ratio).
    pub limit: String,
    /// The baseline's worst value over the speeds.
    pub baseline: Option<f64>,
    /// How the baseline stands against the limit (with `LIMIT_TOLERANCE`).
    pub baseline_verdict: Option<LimitVerdict>,
    /// The optimum's worst value over the speeds.
    pub optimum: Option<f64>,
    /// How the optimum stands against the limit.
    pub verdict: Option<LimitVerdict>,
    /// limit − optimum.
    pub margin: Option<f64>,
    /// Whether it is active at some speed.
    pub active: bool,
    /// The largest multiplier over the speeds.
    pub multiplier: f64,
    /// The largest objective improvement per unit of relaxed limit over the speeds.
    pub objective_per_limit: f64,
    /// Where the limit comes from, as the problem file states it (`source`).
    pub source: Option<String>,
}

/// The dense re-check in `summary.json`.
#[derive(Clone, Debug, Serialize)]
pub struct DenseCheckSummary {
    /// The speeds of the re-check, km/h.
    pub speeds_kmh: Vec<f64>,
    /// Per limit, its worst value and its verdict.
    pub worst: Vec<WorstValue>,
}

/// One accepted iterate, physical objective and scaled violation.
#[derive(Clone, Debug, Serialize)]
pub struct IterateSummary {
    /// The physical objective.
    pub objective: f64,
    /// The largest scaled violation.
    pub violation: f64,
}

/// One optimiser run.
#[derive(Clone, Debug, Serialize)]
pub struct RunSummary {
    /// How it ended: "converged", "stalled", "iteration-limit" or "infeasible".
    pub status: &'static str,
    /// Why, unless it converged.
    pub reason: Option<String>,
    /// Whether it ended feasible at the chosen optimum (within `AT_BEST`).
    pub at_best: bool,
    /// The physical objective it reached.
    pub objective: f64,
    /// Its largest scaled violation.
    pub violation: f64,
    /// Iterations.
    pub iterations: u64,
    /// Evaluations.
    pub evaluations: usize,
    /// Every accepted iterate.
    pub history: Vec<IterateSummary>,
}

/// The `design` object of `summary.json`, read by the HTML report as it is.
#[derive(Clone, Debug, Serialize)]
pub struct DesignSummary {
    /// How the study ended: "converged", "stalled", "iteration-limit" or "infeasible".
    pub status: &'static str,
    /// Why, unless it converged.
    pub status_reason: Option<String>,
    /// Starts run.
    pub starts: usize,
    /// Starts that ended on a KKT point.
    pub starts_converged: usize,
    /// Starts that ended feasible at the chosen optimum.
    pub starts_at_best: usize,
    /// Whether the baseline meets every limit at every operating speed.
    pub baseline_feasible: bool,
    /// The relative tolerance of every verdict on a limit (`LIMIT_TOLERANCE`).
    pub limit_tolerance: f64,
    /// The optimiser.
    pub method: Method,
    /// { "minimize" | "maximize": name }.
    pub objective: BTreeMap<&'static str, String>,
    /// The operating speeds, km/h.
    pub speeds_kmh: Vec<f64>,
    /// The load cases (the design's own operating case "baseline" first).
    pub cases: Vec<CaseSpecSummary>,
    /// key → [min, max].
    pub bounds: BTreeMap<String, [f64; 2]>,
    /// key → what its bounds stand for, as the problem file states it (`source`; null where
    /// none is given).
    pub bound_sources: BTreeMap<String, Option<String>>,
    /// The baseline design.
    pub baseline: PointSummary,
    /// The chosen design.
    pub optimum: PointSummary,
    /// Every limit.
    pub constraints: Vec<ConstraintSummary>,
    /// The active constraints' names.
    pub active_constraints: Vec<String>,
    /// Per (constraint, speed).
    pub multipliers: Vec<Multiplier>,
    /// Iterations over all runs.
    pub iterations: u64,
    /// Evaluations over all runs.
    pub evaluations: usize,
    /// Evaluations this run computed.
    pub evaluations_computed: usize,
    /// Evaluations replayed from an earlier run's record.
    pub evaluations_replayed: usize,
    /// The dense re-check's verdict.
    pub feasible_on_dense_grid: bool,
    /// The dense re-check.
    pub dense_check: DenseCheckSummary,
    /// Every optimiser run.
    pub runs: Vec<RunSummary>,
    /// The optimum's analysis cases, as the baseline's `cases`.
    pub optimum_cases: Vec<CaseSummary>,
}

impl DesignSummary {
    /// The summary of a finished study.
    pub fn new(
        p: &DesignProblem,
        outcome: &DesignOutcome,
        optimum_cases: Vec<CaseSummary>,
    ) -> Self {
        let s = &p.statement;
        let obj = |x: f64| s.objective_from_scaled(x, p.objective_scale);
        let constraints = s
            .constraints
            .iter()
            .map(|c| {
                let value = outcome.optimum.quantity(c.case, c.quantity);
                let own = || {
                    outcome
                        .multipliers
                        .iter()
                        .filter(|m| m.constraint == c.quantity && m.case == c.case)
                };
                let baseline = outcome.baseline.quantity(c.case, c.quantity);
                ConstraintSummary {
                    quantity: c.quantity,
                    case: s.cases[c.case].name.clone(),
                    max: c.max,
                    limit: c.shown_as.clone(),
                    baseline,
                    baseline_verdict: baseline.map(|b| LimitVerdict::of(b, c.max)),
                    optimum: value,
                    verdict: value.map(|v| LimitVerdict::of(v, c.max)),
                    margin: value.map(|v| c.max - v),
                    active: own().any(|m| m.active),
                    multiplier: own().map(|m| m.value).fold(0.0, f64::max),
                    objective_per_limit: own().map(|m| m.objective_per_limit).fold(0.0, f64::max),
                    source: c.source.clone(),
                }
            })
            .collect();
        let (direction, name) = s.objective_key();
        DesignSummary {
            status: outcome.status.key(),
            status_reason: outcome.status.reason(),
            starts: outcome.runs.len(),
            starts_converged: outcome
                .runs
                .iter()
                .filter(|r| r.status.is_converged())
                .count(),
            starts_at_best: outcome.at_best.iter().filter(|b| **b).count(),
            baseline_feasible: s.constraints.iter().all(|c| {
                outcome
                    .baseline
                    .quantity(c.case, c.quantity)
                    .is_some_and(|b| LimitVerdict::of(b, c.max).holds())
            }),
            limit_tolerance: crate::design::status::LIMIT_TOLERANCE,
            method: outcome.method,
            objective: BTreeMap::from([(direction, name)]),
            speeds_kmh: s.speeds(0).iter().map(|v| m_s_to_kmh(*v)).collect(),
            cases: s
                .cases
                .iter()
                .zip(p.evaluator.cases())
                .map(|(spec, case)| CaseSpecSummary {
                    name: spec.name.clone(),
                    regime: case.regime.name(),
                    speeds_kmh: spec.speeds_m_s.iter().map(|v| m_s_to_kmh(*v)).collect(),
                })
                .collect(),
            bounds: s
                .variables
                .iter()
                .map(|v| (v.key.clone(), [v.min, v.max]))
                .collect(),
            bound_sources: s
                .variables
                .iter()
                .map(|v| (v.key.clone(), v.source.clone()))
                .collect(),
            baseline: PointSummary::new(&outcome.baseline, &s.cases),
            optimum: PointSummary::new(&outcome.optimum, &s.cases),
            constraints,
            active_constraints: outcome.active_constraints.clone(),
            multipliers: outcome.multipliers.clone(),
            iterations: outcome.iterations,
            evaluations: outcome.evaluations,
            evaluations_computed: p.log.computed(),
            evaluations_replayed: p.log.replayed(),
            feasible_on_dense_grid: outcome.feasibility.feasible,
            dense_check: DenseCheckSummary {
                speeds_kmh: outcome.feasibility.speeds_kmh.clone(),
                worst: outcome.feasibility.worst.clone(),
            },
            runs: outcome
                .runs
                .iter()
                .zip(&outcome.at_best)
                .map(|(r, at_best)| RunSummary {
                    status: r.status.key(),
                    reason: r.status.reason(),
                    at_best: *at_best,
                    objective: obj(r.f),
                    violation: r.violation,
                    iterations: r.iterations,
                    evaluations: r.evaluations,
                    history: r
                        .history
                        .iter()
                        .map(|h| IterateSummary {
                            objective: obj(h.objective),
                            violation: h.violation,
                        })
                        .collect(),
                })
                .collect(),
            optimum_cases,
        }
    }
}
