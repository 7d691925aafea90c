//! Runs a design study: the optimiser (multi-start SQP, or a global method polished by SQP),
//! the multipliers in engineering terms, and the independent dense-grid feasibility check.

use serde::Serialize;

use super::error::DesignError;
use super::global::{ProgressFn, Run, best, multistart, nelder_mead, particle_swarm, sqp};
use super::nlp::Nlp;
use super::problem::{DesignProblem, FeasibilityCheck};
use super::sqp::SqpSettings;
use super::status::{LIMIT_TOLERANCE, Status};
use crate::study::Quantity;
use crate::units::m_s_to_kmh;

/// The optimiser of a study.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Multi-start SQP from the baseline and a Latin hypercube.
    Sqp,
    /// argmin's particle swarm on a penalty function, polished by SQP.
    ParticleSwarm,
    /// argmin's Nelder-Mead on a penalty function, polished by SQP.
    NelderMead,
}

/// A design point: variables, its objective and the worst value of each quantity over the
/// speeds of each load case.
#[derive(Clone, Debug, Serialize)]
pub struct Point {
    /// (key, value) of each variable, physical units.
    pub variables: Vec<(String, f64)>,
    /// The physical objective.
    pub objective: f64,
    /// (case, quantity, largest value over the case's speeds).
    pub quantities: Vec<(usize, Quantity, f64)>,
}

impl Point {
    /// The worst value of `q` in `case` over its speeds, if the study computes it.
    pub fn quantity(&self, case: usize, q: Quantity) -> Option<f64> {
        self.quantities
            .iter()
            .find(|(c, k, _)| *c == case && *k == q)
            .map(|x| x.2)
    }

    /// The value of a variable by its key.
    pub fn variable(&self, key: &str) -> Option<f64> {
        self.variables.iter().find(|(k, _)| k == key).map(|x| x.1)
    }
}

/// What a constraint costs at the optimum, at one speed.
#[derive(Clone, Debug, Serialize)]
pub struct Multiplier {
    /// The constrained quantity.
    pub constraint: Quantity,
    /// Its load case.
    pub case: usize,
    /// The operating speed, km/h.
    pub speed_kmh: f64,
    /// The QP's multiplier of the scaled row.
    pub value: f64,
    /// d(objective)/d(limit): how much the objective improves per unit of relaxed limit.
    pub objective_per_limit: f64,
    /// Whether the row is active (within 1e-4 of its limit, or with a multiplier above 1e-6).
    pub active: bool,
}

/// The result of a design study.
#[derive(Clone, Debug, Serialize)]
pub struct DesignOutcome {
    /// How the chosen run ended: converged, stalled or at the iteration limit; infeasible if
    /// even the best run violates a constraint.
    pub status: Status,
    /// The optimiser.
    pub method: Method,
    /// The baseline design.
    pub baseline: Point,
    /// The chosen design.
    pub optimum: Point,
    /// Optimum variables in physical units.
    pub optimum_values: Vec<f64>,
    /// The constraints active at the optimum (and `linear[k]` for active linear rows).
    pub active_constraints: Vec<String>,
    /// Per (constraint, speed).
    pub multipliers: Vec<Multiplier>,
    /// Iterations over all runs.
    pub iterations: u64,
    /// Evaluations over all runs.
    pub evaluations: usize,
    /// Per run: whether it ended feasible within `AT_BEST` of the chosen run's (scaled)
    /// objective.
    pub at_best: Vec<bool>,
    /// Every run.
    pub runs: Vec<Run>,
    /// The dense re-check of the optimum.
    pub feasibility: FeasibilityCheck,
}

/// A run has reached the best point when its scaled objective is within this of the chosen
/// run's (relative to 1 + |f|): the finite differences resolve the objective to about 1e-6.
pub const AT_BEST: f64 = 1e-6;

impl DesignOutcome {
    /// Whether the design meets every limit: the optimiser found it feasible and the dense
    /// re-check confirms it (both to `LIMIT_TOLERANCE`).
    pub fn is_feasible(&self) -> bool {
        !matches!(self.status, Status::Infeasible { .. }) && self.feasibility.feasible
    }

    /// The name of the design's problem file: `optimum.toml`, or `least_violating.toml` for
    /// an infeasible design, so that nobody runs it as an optimum unawares.
    pub fn file_name(&self) -> &'static str {
        if self.is_feasible() {
            "optimum.toml"
        } else {
            "least_violating.toml"
        }
    }
}

/// Settings of a design run.
#[derive(Clone, Debug)]
pub struct DesignSettings {
    /// The optimiser.
    pub method: Method,
    /// SQP starts (the baseline and a Latin hypercube).
    pub starts: usize,
    /// Seed of the start points.
    pub seed: u64,
    /// Iteration limit per run.
    pub max_iterations: u64,
    /// The SQP's settings.
    pub sqp: SqpSettings,
    /// Dense check: this many times the operating speeds (at least 4).
    pub dense_factor: usize,
}

impl Default for DesignSettings {
    fn default() -> Self {
        DesignSettings {
            method: Method::Sqp,
            starts: 8,
            seed: 1,
            max_iterations: 150,
            sqp: design_sqp_settings(),
            dense_factor: 4,
        }
    }
}

/// The SQP's settings for maglev designs. The responses come from a time integration: smooth
/// on the fixed grid to about 1e-9, so central differences of 1e-5 of each range are accurate
/// to ~1e-6, and the stationarity test cannot ask for more.
fn design_sqp_settings() -> SqpSettings {
    let s = || -> Result<SqpSettings, super::sqp::SettingsError> {
        SqpSettings::default()
            .with_fd_step(1e-5)?
            .with_kkt_tolerance(1e-6)?
            .with_feasibility_tolerance(1e-7)?
            .with_radii(0.2, 1.0)?
            .with_elastic_weight(100.0)
    };
    s().expect("the design settings are in range")
}

/// A design point from its record.
pub fn point(p: &DesignProblem, x: &[f64]) -> crate::Result<Point> {
    let r = p.record(x)?;
    let quantities: Vec<(usize, Quantity, f64)> = r
        .cases
        .iter()
        .enumerate()
        .flat_map(|(c, values)| values.keys().map(move |&q| (c, q)))
        .map(|(c, q)| (c, q, r.worst(c, q)))
        .collect();
    Ok(Point {
        variables: p
            .statement
            .variables
            .iter()
            .zip(x)
            .map(|(v, x)| (v.key.clone(), *x))
            .collect(),
        objective: p.statement.objective_value(x, &r),
        quantities,
    })
}

/// The scaled start for the baseline (with the epigraph variable just feasible).
fn baseline_start(p: &DesignProblem) -> crate::Result<Vec<f64>> {
    let mut u = p.statement.scaled(&p.statement.baseline());
    if p.statement.has_epigraph() {
        u.push(0.0);
    }
    p.complete_start(u)
}

/// The runs of the chosen method.
fn optimise(
    p: &DesignProblem,
    settings: &DesignSettings,
    progress: Option<&ProgressFn>,
) -> Result<Vec<Run>, DesignError> {
    let start = baseline_start(p)?;
    Ok(match settings.method {
        Method::Sqp => multistart(
            p,
            &start,
            settings.starts.max(1),
            settings.seed,
            &settings.sqp,
            settings.max_iterations,
            progress,
        )?,
        Method::ParticleSwarm => {
            let g = particle_swarm(p, 12 * p.dim(), 40, 1e3, settings.seed)?;
            let polish = sqp(p, &g.x, &settings.sqp, settings.max_iterations, progress)?;
            vec![g, polish]
        }
        Method::NelderMead => {
            let g = nelder_mead(p, &start, 400, 1e3)?;
            let polish = sqp(p, &g.x, &settings.sqp, settings.max_iterations, progress)?;
            vec![g, polish]
        }
    })
}

/// Runs the study.
pub fn run_design(
    p: &DesignProblem,
    settings: &DesignSettings,
    progress: Option<&ProgressFn>,
) -> Result<DesignOutcome, DesignError> {
    let tol = LIMIT_TOLERANCE;
    let mut runs = optimise(p, settings, progress)?;
    // Epigraph runs: a run's f is t, which is only an upper bound; compare runs on the
    // objective they reach.
    for r in &mut runs {
        if p.statement.has_epigraph() {
            let nv = p.statement.variables.len();
            let x = p.statement.physical(&r.x[..nv]);
            if let Ok(rec) = p.record(&x) {
                r.f = p.statement.objective_value(&x, &rec) / p.objective_scale;
            }
        }
    }
    let chosen = best(&runs, tol)
        .cloned()
        .ok_or_else(|| DesignError::Optimiser("no run finished".into()))?;
    let nv = p.statement.variables.len();
    let x_opt = p.statement.physical(&chosen.x[..nv]);
    let status = if chosen.violation > tol {
        Status::Infeasible {
            reason: format!(
                "the best run still exceeds a limit by {:.3} % of it",
                100.0 * chosen.violation
            ),
        }
    } else {
        chosen.status.clone()
    };
    let at_best: Vec<bool> = runs
        .iter()
        .map(|r| r.violation <= tol && (r.f - chosen.f).abs() <= AT_BEST * (1.0 + chosen.f.abs()))
        .collect();
    let (multipliers, active_constraints) = multipliers(p, &chosen)?;
    let nspeeds = p.statement.speeds(0).len().max(1);
    let feasibility = p.dense_check(&x_opt, settings.dense_factor.max(4) * nspeeds)?;
    Ok(DesignOutcome {
        status,
        method: settings.method,
        baseline: point(p, &p.statement.baseline())?,
        optimum: point(p, &x_opt)?,
        optimum_values: x_opt,
        active_constraints,
        multipliers,
        iterations: runs.iter().map(|r| r.iterations).sum(),
        evaluations: runs.iter().map(|r| r.evaluations).sum(),
        at_best,
        runs,
        feasibility,
    })
}

/// Multipliers per (constraint, speed), and what they mean in the objective's units: the row
/// is q/limit − 1, so relaxing the limit by δ moves it by −δ/limit and the scaled objective by
/// −λ·δ/limit. Also the names of the active constraints.
fn multipliers(p: &DesignProblem, chosen: &Run) -> crate::Result<(Vec<Multiplier>, Vec<String>)> {
    let s = &p.statement;
    let e = p.evaluate(&chosen.x)?;
    let objective_unit = s.objective_unit(p.objective_scale);
    let mut multipliers = Vec::new();
    let mut active_constraints = Vec::new();
    for (j, con) in s.constraints.iter().enumerate() {
        let mut any = false;
        for (i, v) in s.speeds(con.case).iter().enumerate() {
            let row = s.row(j, i);
            let lambda = chosen.lambda.get(row).copied().unwrap_or(0.0);
            let active = e.c[row] > -1e-4 || lambda > 1e-6;
            any |= active;
            multipliers.push(Multiplier {
                constraint: con.quantity,
                case: con.case,
                speed_kmh: m_s_to_kmh(*v),
                value: lambda,
                objective_per_limit: lambda * objective_unit / con.max,
                active,
            });
        }
        if any {
            active_constraints.push(if con.case == 0 {
                con.quantity.name().to_string()
            } else {
                format!("{} ({})", con.quantity.name(), s.cases[con.case].name)
            });
        }
    }
    for (k, m) in chosen.linear_multipliers.iter().enumerate() {
        if *m > 1e-6 {
            active_constraints.push(format!("linear[{k}]"));
        }
    }
    Ok((multipliers, active_constraints))
}
