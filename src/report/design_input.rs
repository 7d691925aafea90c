//! What a design report draws from: the baseline's and the optimum's studies and cases, the
//! summary and the outcome, and the load cases the pipeline ran in time for it.

use crate::design::runner::DesignOutcome;
use crate::io::design::DesignSpec;
use crate::io::output::{DesignSummary, Summary};
use crate::study::{CaseResult, Quantity, Study};

use super::ReportError;

/// What the design report draws: the baseline and optimum analyses, the summary (with its
/// `design` object) and the outcome.
pub struct DesignReportInput<'a> {
    /// The baseline study.
    pub study: &'a Study,
    /// The baseline's cases.
    pub baseline: &'a [CaseResult],
    /// The baseline's cases at the report speed, with histories.
    pub baseline_histories: &'a [CaseResult],
    /// The optimum's system (the baseline's with the optimum's design values).
    pub optimum_system: &'a crate::System,
    /// The optimum's cases.
    pub optimum: &'a [CaseResult],
    /// The optimum's cases at the report speed, with histories.
    pub optimum_histories: &'a [CaseResult],
    /// `summary.json`, with its `design` object.
    pub summary: &'a Summary,
    /// The study's result.
    pub outcome: &'a DesignOutcome,
    /// The parsed study.
    pub spec: &'a DesignSpec,
    /// The load cases it shows in time (`in_time_cases`), run by the pipeline.
    pub in_time: &'a [CaseInTime],
}

impl DesignReportInput<'_> {
    pub(super) fn design(&self) -> Result<&DesignSummary, ReportError> {
        self.summary
            .design
            .as_ref()
            .ok_or_else(|| ReportError::Plot("the summary has no design object".into()))
    }
}

pub(super) fn limit_of(i: &DesignReportInput<'_>, quantity: Quantity) -> Option<f64> {
    i.spec
        .problem
        .statement
        .constraints
        .iter()
        .find(|c| c.quantity == quantity && c.case == 0)
        .map(|c| c.max)
}

/// Load case `c` of the baseline (`optimum` false) or the optimum at `v`, as the pipeline ran
/// it for this report (`CaseInTime`).
pub(super) fn run_case_at<'a>(
    i: &DesignReportInput<'a>,
    c: usize,
    optimum: bool,
    v: f64,
) -> Result<&'a (crate::physics::System, CaseResult), ReportError> {
    i.in_time
        .iter()
        .find(|r| r.case == c && r.speed_m_s == v)
        .map(|r| if optimum { &r.optimum } else { &r.baseline })
        .ok_or_else(|| {
            ReportError::Plot(format!(
                "load case {c} at {v} m/s was not run for the report (`in_time_cases`)"
            ))
        })
}

/// The load cases a design report shows in time, each at its top speed: every case with
/// vertical curves (its strokes along the line) and the objective's (its motion-sickness
/// text). The pipeline runs them (`CaseInTime`); the report draws them.
pub fn in_time_cases(spec: &DesignSpec) -> Vec<(usize, f64)> {
    let p = &spec.problem;
    let top = |c: usize| p.statement.speeds(c).iter().copied().fold(0.0, f64::max);
    let mut out: Vec<(usize, f64)> = p
        .evaluator
        .cases()
        .iter()
        .enumerate()
        .filter(|(_, case)| {
            case.excitation
                .as_ref()
                .is_some_and(|e| e.alignment.is_some())
        })
        .map(|(c, _)| (c, top(c)))
        .collect();
    let objective = p.statement.objective_case;
    if !out.iter().any(|&(c, _)| c == objective) {
        out.push((objective, top(objective)));
    }
    out
}

/// A load case of the baseline and of the optimum at one speed, with its records, as a design
/// report shows it in time.
pub struct CaseInTime {
    /// The load case.
    pub case: usize,
    /// The speed, m/s.
    pub speed_m_s: f64,
    /// The baseline's system and case.
    pub baseline: (crate::physics::System, CaseResult),
    /// The optimum's.
    pub optimum: (crate::physics::System, CaseResult),
}
