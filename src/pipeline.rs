//! A problem file from start to finish: the design study (if any), the analyses of the
//! baseline (and of the optimum), the summary and the report, and the files they are written
//! to. The binary and the Python bindings both run this; they add only the progress display.

use std::path::{Path, PathBuf};

use crate::design::global::ProgressFn;
use crate::design::problem::DesignProblem;
use crate::design::runner::{DesignOutcome, run_design};
use crate::io::design::{DesignSpec, design_toml, parse_design_replaying};
use crate::io::output::{
    DesignSummary, OutputDir, Summary, history_csv, history_file_name, peaks_csv, summary,
};
use crate::io::problem::{ProblemError, ProblemFile};
use crate::io::replay::{evaluations_jsonl, fingerprint, read_evaluations};
use crate::report::Report;
use crate::report::analysis::analysis_report;
use crate::report::design::{CaseInTime, DesignReportInput, design_report, in_time_cases};
use crate::study::{CaseResult, Study};

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunError {
    /// The problem file was refused.
    #[error(transparent)]
    Input(#[from] ProblemError),
    /// A computation failed (no steady state, a non-finite result, ...).
    #[error("{file}: {message}")]
    Numerical {
        /// The problem file.
        file: String,
        /// What failed.
        message: String,
    },
}

/// Called with (study name, cases done, cases in all) as cases finish.
pub type CaseDone<'a> = dyn Fn(&str, usize, usize) + Sync + 'a;

/// One SQP iteration of a design study, in the objective's own unit.
#[derive(Clone, Debug)]
pub struct DesignProgress {
    /// The iteration (of one start; the starts run in parallel).
    pub iteration: u64,
    /// The objective at the iterate, in `unit`.
    pub objective: f64,
    /// The objective's name.
    pub name: String,
    /// Its unit.
    pub unit: &'static str,
    /// The largest violation of a limit at the iterate, relative to the limit.
    pub worst_violation: f64,
}

/// Called at each SQP iteration of a design study.
pub type DesignIteration = dyn Fn(&DesignProgress) + Send + Sync;

/// Callbacks for progress: one per finished case, one per design iteration.
#[derive(Default)]
pub struct Hooks<'a> {
    /// Called as cases finish.
    pub case_done: Option<&'a CaseDone<'a>>,
    /// Called at each SQP iteration of a design study.
    pub design_iteration: Option<std::sync::Arc<DesignIteration>>,
}

/// The optimiser's progress callback for a design: the scaled objective of the iterate turned
/// into the objective's own unit.
fn design_progress(p: &DesignProblem, hook: &std::sync::Arc<DesignIteration>) -> ProgressFn {
    let statement = p.statement.clone();
    let scale = p.objective_scale;
    let (_, name) = statement.objective_key();
    let unit = statement.objective_unit_name();
    let hook = hook.clone();
    std::sync::Arc::new(move |iteration: u64, kv: &argmin::core::KV| {
        let get = |k: &str| kv.get(k).and_then(|v| v.get_float()).unwrap_or(f64::NAN);
        // A start's closing call carries no iterate (its KV is empty): nothing to report.
        let Some(objective) = kv.get("objective").and_then(|v| v.get_float()) else {
            return;
        };
        hook(&DesignProgress {
            iteration,
            objective: statement.objective_from_scaled(objective, scale),
            name: name.clone(),
            unit,
            worst_violation: get("max_violation"),
        });
    })
}

/// A design study's results.
pub struct DesignRun {
    /// The parsed study.
    pub spec: DesignSpec,
    /// What the optimiser found.
    pub outcome: DesignOutcome,
    /// The optimum's analysis, case by case.
    pub optimum: Vec<CaseResult>,
    /// The optimum's cases at the report speed, with histories.
    pub optimum_histories: Vec<CaseResult>,
}

/// Everything a problem file's run computed.
pub struct Run {
    /// The problem file.
    pub problem: ProblemFile,
    /// The baseline study.
    pub study: Study,
    /// Its cases.
    pub results: Vec<CaseResult>,
    /// Its cases at the report speed, with histories.
    pub histories: Vec<CaseResult>,
    /// The design study, for a problem with `[design]`.
    pub design: Option<DesignRun>,
    /// `summary.json`.
    pub summary: Summary,
    /// The report (HTML and its SVG files).
    pub report: Report,
}

/// The load cases the design report shows in time (`in_time_cases`), baseline and optimum,
/// on the baseline study's grid and contact velocity.
fn cases_in_time(
    spec: &DesignSpec,
    outcome: &crate::design::runner::DesignOutcome,
    study: &Study,
) -> crate::Result<Vec<CaseInTime>> {
    let e = &spec.problem.evaluator;
    let grid = (study.contact_velocity, study.resolution);
    in_time_cases(spec)
        .into_iter()
        .map(|(case, v)| {
            Ok(CaseInTime {
                case,
                speed_m_s: v,
                baseline: e.case_in_time(&spec.problem.statement.baseline(), case, v, grid)?,
                optimum: e.case_in_time(&outcome.optimum_values, case, v, grid)?,
            })
        })
        .collect()
}

fn numerical(file: String) -> impl Fn(String) -> RunError {
    move |message| RunError::Numerical {
        file: file.clone(),
        message,
    }
}

/// Runs a problem file. A design study replays the evaluations recorded in `replay_dir` by an
/// earlier run of the same problem with the same numerics.
///
/// ```
/// use maglev_design::io::problem::ProblemFile;
/// use maglev_design::pipeline::{Hooks, run};
///
/// // A design study: TR06's cabin suspension on a rigid guideway, for the least ISO 2631
/// // comfort value a_w over German low-level roughness at 400 km/h.
/// let text = r#"
/// [guideway]
/// layout = "rigid"
/// span_m = 24.768
/// [vehicle]
/// model = "two-stage"
/// primary_mass_kg = 32000.0
/// secondary_mass_kg = 29200.0
/// primary_frequency_hz = 7.0
/// primary_damping_ratio = 0.4
/// secondary_frequency_hz = 0.8
/// secondary_damping_ratio = 0.3
/// [irregularity]
/// kind = "psd"
/// spectrum = "german-low"
/// wavelength_min_m = 1.0
/// wavelength_max_m = 150.0
/// [analysis]
/// regime = "spectral"
/// speeds_kmh = [400.0]
/// [design]
/// objective = { minimize = "comfort_wk_rms_m_s2" }
/// speeds_kmh = [400.0]
/// starts = 2
/// variables = [
///   { key = "vehicle.secondary_frequency_hz", min = 0.4, max = 1.5 },
///   { key = "vehicle.secondary_damping_ratio", min = 0.1, max = 0.75 },
/// ]
/// constraints = [{ quantity = "secondary_stroke_rms_m", max = 0.01 }]
/// "#;
/// let problem = ProblemFile {
///     file: "ride.toml".into(),
///     stem: "ride".into(),
///     text: text.into(),
/// };
/// let run = run(problem, None, &Hooks::default())?;
/// let design = run.design.expect("a [design] table");
/// // The optimum rides better than the baseline, and says why it stopped.
/// let summary = run.summary.design.expect("the design's summary");
/// assert!(summary.optimum.objective <= summary.baseline.objective);
/// println!("{:?}: {:?}", design.outcome.status, design.outcome.optimum_values);
/// # Ok::<(), maglev_design::pipeline::RunError>(())
/// ```
pub fn run(
    problem: ProblemFile,
    replay_dir: Option<&Path>,
    hooks: &Hooks<'_>,
) -> Result<Run, RunError> {
    // The record is read before the design is built, so that the baseline's evaluation for
    // the objective's scale is replayed too rather than computed.
    let records = replay_dir
        .and_then(|d| read_evaluations(&d.join("evaluations.jsonl"), fingerprint(&problem.text)))
        .unwrap_or_default();
    let spec = parse_design_replaying(&problem.text, &problem.file, &problem.stem, records)?;
    let study = match &spec {
        Some(s) => s.baseline.clone(),
        None => problem.study()?,
    };
    run_parsed(problem, study, spec, hooks)
}

/// Runs a parsed problem: the study and, for a design, its spec (whose problem may have been
/// built in code rather than read; an earlier run's evaluations are replayed where it is
/// built, `parse_design_replaying`).
pub fn run_parsed(
    problem: ProblemFile,
    study: Study,
    spec: Option<DesignSpec>,
    hooks: &Hooks<'_>,
) -> Result<Run, RunError> {
    let fail = numerical(problem.file.clone());
    // A design study first, so that the analyses below can show baseline and optimum.
    let outcome = match &spec {
        Some(spec) => {
            let p = &spec.problem;
            let progress = hooks
                .design_iteration
                .as_ref()
                .map(|h| design_progress(p, h));
            Some(
                run_design(p, &spec.settings, progress.as_ref())
                    .map_err(|e| fail(e.to_string()))?,
            )
        }
        None => None,
    };
    let results = run_study(&study, hooks).map_err(&fail)?;
    let histories = study
        .report_speed_histories()
        .map_err(|e| fail(e.to_string()))?;
    let mut s = summary(&study, &results);
    let (design, report) = match (spec, outcome) {
        (Some(spec), Some(outcome)) => {
            let optimum_system = spec
                .problem
                .system(&outcome.optimum_values)
                .map_err(|e| fail(e.to_string()))?;
            let optimum_study = Study {
                system: optimum_system.clone(),
                name: format!("{} (optimum)", study.name),
                ..study.clone()
            };
            let optimum = run_study(&optimum_study, hooks).map_err(&fail)?;
            let optimum_histories = optimum_study
                .report_speed_histories()
                .map_err(|e| fail(e.to_string()))?;
            let optimum_cases = summary(&optimum_study, &optimum).cases;
            s.design = Some(DesignSummary::new(&spec.problem, &outcome, optimum_cases));
            let in_time =
                cases_in_time(&spec, &outcome, &study).map_err(|e| fail(e.to_string()))?;
            let d = DesignRun {
                spec,
                outcome,
                optimum,
                optimum_histories,
            };
            let report = design_report(&DesignReportInput {
                study: &study,
                baseline: &results,
                baseline_histories: &histories,
                optimum_system: &optimum_system,
                optimum: &d.optimum,
                optimum_histories: &d.optimum_histories,
                summary: &s,
                outcome: &d.outcome,
                spec: &d.spec,
                in_time: &in_time,
            })
            .map_err(|e| fail(e.to_string()))?;
            (Some(d), report)
        }
        _ => {
            let report = analysis_report(&study, &results, &histories, &s)
                .map_err(|e| fail(e.to_string()))?;
            (None, report)
        }
    };
    Ok(Run {
        problem,
        study,
        results,
        histories,
        design,
        summary: s,
        report,
    })
}

/// Runs every case of a study, reporting each finished case.
fn run_study(s: &Study, hooks: &Hooks<'_>) -> Result<Vec<CaseResult>, String> {
    let total = s.cases().len();
    let done = std::sync::atomic::AtomicUsize::new(0);
    s.run(&|| {
        let k = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        if let Some(f) = hooks.case_done {
            f(&s.name, k, total);
        }
    })
    .map_err(|e| e.to_string())
}

impl Run {
    /// Writes every output into `target`, which appears only when complete (an older result
    /// there is replaced; on failure it is left as it was): `summary.json`, `report.html`, the
    /// SVGs, the CSV histories asked for, and for a design `optimum.toml` and
    /// `evaluations.jsonl`.
    pub fn write(&self, target: &Path) -> std::io::Result<PathBuf> {
        let dir = OutputDir::create(target)?;
        self.write_into(&dir)?;
        dir.commit()
    }

    /// Writes every output into an output folder in the making (the caller commits it).
    pub fn write_into(&self, dir: &OutputDir) -> std::io::Result<()> {
        for (i, r) in self.results.iter().enumerate() {
            if let Some(h) = &r.history {
                dir.write(&history_file_name(i, r), history_csv(h).as_bytes())?;
            }
        }
        if let Some(d) = &self.design {
            let header = if d.outcome.is_feasible() {
                format!(
                    "# The optimum of {} (maglev-design {}), status {}.\n# Generated: run it with `maglev-design run` like any problem file.\n",
                    self.problem.file,
                    env!("CARGO_PKG_VERSION"),
                    d.outcome.status.key()
                )
            } else {
                format!(
                    "# NOT FEASIBLE: the least-violating design found for {} (maglev-design {}), status {}.\n# It violates a limit (see summary.json design.dense_check); it is not an optimum.\n",
                    self.problem.file,
                    env!("CARGO_PKG_VERSION"),
                    d.outcome.status.key()
                )
            };
            dir.write(
                d.outcome.file_name(),
                design_toml(&d.spec, &d.outcome.optimum_values, &header).as_bytes(),
            )?;
            let p = &d.spec.problem;
            let fp = fingerprint(&self.problem.text);
            dir.write(
                "evaluations.jsonl",
                evaluations_jsonl(&p.log, &p.statement.cases, fp).as_bytes(),
            )?;
        }
        {
            use std::io::Write;
            let mut f = dir.create_file("summary.json")?;
            self.summary.write_json(&mut f)?;
            f.flush()?;
        }
        dir.write("peaks.csv", peaks_csv(&self.summary).as_bytes())?;
        for (name, svg, _) in &self.report.svgs {
            dir.write(name, svg.as_bytes())?;
        }
        dir.write("report.html", self.report.html.as_bytes())
    }
}
