//! The design report's tables and prose: the variables, the constraints with their
//! multipliers, the linear rows, the load cases, the starts, the verdict and the status.

use crate::design::Status;
use crate::design::runner::DesignOutcome;
use crate::design::status::{LIMIT_TOLERANCE, LimitVerdict};
use crate::io::output::DesignSummary;
use crate::study::Quantity;
use crate::units::m_s_to_kmh;

use super::ReportError;
use super::design_input::{DesignReportInput, run_case_at};
use super::html::{esc, num, table, text_table};

/// Each variable: baseline, optimum, bounds and where in them the optimum lies.
pub(super) fn variables_table(i: &DesignReportInput<'_>) -> String {
    let rows: Vec<Vec<String>> = i
        .spec
        .problem
        .statement
        .variables
        .iter()
        .zip(&i.outcome.optimum.variables)
        .map(|(v, (_, x))| {
            let frac = ((x - v.min) / (v.max - v.min)).clamp(0.0, 1.0);
            let at = !(1e-4..=1.0 - 1e-4).contains(&frac);
            // Where a variable ends on a bound, what the bound stands for.
            let stands_for = match (&v.source, at) {
                (Some(s), _) => esc(s),
                (None, true) => {
                    "<b class=\"bad\">the problem file gives no reason for this bound</b>".into()
                }
                (None, false) => "–".into(),
            };
            let bar = format!(
                "<span class=\"bar\"><span class=\"{}\" style=\"left: {:.1}%\"></span></span>{}",
                if at { "at" } else { "" },
                97.0 * frac,
                if at {
                    " <b class=\"bad\">at bound</b>"
                } else {
                    ""
                }
            );
            vec![
                esc(&v.key),
                num(v.baseline),
                num(*x),
                format!("[{}, {}]", num(v.min), num(v.max)),
                bar,
                stands_for,
            ]
        })
        .collect();
    table(
        &[
            "variable",
            "baseline",
            "optimum",
            "bounds",
            "position",
            "what the bounds stand for",
        ],
        &rows,
    )
}

/// Each limit: its case, baseline, optimum, margin, what it costs and its source.
pub(super) fn constraints_table(design: &DesignSummary, i: &DesignReportInput<'_>) -> String {
    let statement = &i.spec.problem.statement;
    let rows: Vec<Vec<String>> = design
        .constraints
        .iter()
        .zip(&statement.constraints)
        .map(|(c, con)| {
            let value = |x: Option<f64>| x.map_or("–".to_string(), |v| shown(c.quantity, v));
            let margin = match c.verdict {
                Some(LimitVerdict::Active) => "active (at the limit)".to_string(),
                Some(LimitVerdict::Violated) => format!(
                    "<b class=\"bad\">violated by {}</b>",
                    c.margin.map_or("–".into(), |m| num(-m))
                ),
                _ => c.margin.map_or("–".into(), num),
            };
            let baseline = match c.baseline_verdict {
                Some(LimitVerdict::Violated) => {
                    format!("<b class=\"bad\">{}</b>", value(c.baseline))
                }
                _ => value(c.baseline),
            };
            vec![
                esc(c.quantity.name()),
                esc(&c.case),
                baseline,
                value(c.optimum),
                esc(&c.limit),
                margin,
                if c.active {
                    "<b>active</b>".into()
                } else {
                    "inactive".into()
                },
                num(c.multiplier),
                num(c.objective_per_limit),
                con.source
                    .as_deref()
                    .map_or_else(|| "<b class=\"bad\">no source given</b>".to_string(), esc),
            ]
        })
        .collect();
    let mut out = table(
        &[
            "quantity",
            "load case",
            "baseline",
            "optimum",
            "limit",
            "margin",
            "",
            "multiplier",
            "objective per limit",
            "source",
        ],
        &rows,
    );
    out.push_str(&linear_rows_text(i));
    out
}

/// The exact linear rows, with their sources and whether the optimum lies on them.
pub(super) fn linear_rows_text(i: &DesignReportInput<'_>) -> String {
    let statement = &i.spec.problem.statement;
    if statement.linear.is_empty() {
        return String::new();
    }
    let rows: Vec<Vec<String>> = statement
        .linear
        .iter()
        .enumerate()
        .map(|(k, row)| {
            let terms: Vec<String> = row
                .terms
                .iter()
                .map(|(j, c)| format!("{} · {}", num(*c), esc(&statement.variables[*j].key)))
                .collect();
            let active = i
                .outcome
                .active_constraints
                .iter()
                .any(|a| a == &format!("linear[{k}]"));
            vec![
                format!("{} ≤ {}", terms.join(" + "), num(row.max)),
                if active {
                    "<b>active</b>".into()
                } else {
                    "inactive".into()
                },
                row.source
                    .as_deref()
                    .map_or_else(|| "<b class=\"bad\">no source given</b>".to_string(), esc),
            ]
        })
        .collect();
    format!(
        "<p>Exact linear rows on the variables:</p>\n{}",
        table(&["row", "at the optimum", "source"], &rows)
    )
}

/// The load cases, and each one's values at the baseline and the optimum.
pub(super) fn cases_section(i: &DesignReportInput<'_>, design: &DesignSummary) -> String {
    let p = &i.spec.problem;
    if p.statement.cases.len() < 2 {
        return String::new();
    }
    let mut rows = Vec::new();
    for (k, (spec, case)) in p
        .statement
        .cases
        .iter()
        .zip(p.evaluator.cases())
        .enumerate()
    {
        let speeds: Vec<String> = spec
            .speeds_m_s
            .iter()
            .map(|v| num(m_s_to_kmh(*v)))
            .collect();
        let excitation = match &case.excitation {
            None => "the problem's own".to_string(),
            Some(e) => {
                let mut parts = Vec::new();
                if let Some(r) = &e.roughness {
                    parts.push(r.describe());
                }
                if let Some(a) = &e.alignment {
                    parts.push(a.describe());
                }
                if let Some(m) = &e.measured {
                    parts.push(m.describe());
                }
                if e.irregularity.is_some() {
                    parts.push("a per-span irregularity".into());
                }
                if parts.is_empty() {
                    "none (a level, smooth line)".into()
                } else {
                    parts.join("; ")
                }
            }
        };
        let values = |pt: &crate::io::output::PointSummary| -> String {
            let map = if k == 0 {
                Some(&pt.quantities)
            } else {
                pt.cases.get(&spec.name)
            };
            map.map(|m| {
                m.iter()
                    .map(|(q, v)| format!("{} {}", esc(q.name()), shown(*q, *v)))
                    .collect::<Vec<_>>()
                    .join("; ")
            })
            .unwrap_or_else(|| "–".into())
        };
        rows.push(vec![
            esc(&spec.name),
            case.regime.name().to_string(),
            speeds.join(", "),
            esc(&excitation),
            values(&design.baseline),
            values(&design.optimum),
        ]);
    }
    format!(
        "<h2>Load cases</h2>\n<p>Each constraint and the objective hold in the load case they name; \"baseline\" is the design's own operating case. Values are the worst over each case's speeds.</p>\n{}",
        text_table(
            &[
                "case",
                "regime",
                "speeds (km/h)",
                "excitation",
                "baseline",
                "optimum"
            ],
            &rows
        )
    )
}

/// The share of the cabin's mean-square acceleration in 0.1-0.5 Hz above which the report says
/// that a design moves the cabin into the band where people get sick.
pub(super) const SICKNESS_SHARE: f64 = 0.01;

/// Says so when the optimum moves the cabin's energy towards the 0.1-0.5 Hz band where
/// people get motion sick (ISO 2631-1 Annex D): when its Wf-weighted r.m.s. and its share of
/// the mean square in that band both exceed the baseline's, in the objective's load case at
/// its top speed.
pub(super) fn sickness_text(i: &DesignReportInput<'_>) -> Result<String, ReportError> {
    let s = &i.spec.problem.statement;
    let c = s.objective_case;
    let v = s.speeds(c).iter().copied().fold(0.0, f64::max);
    let at = |optimum: bool| -> Result<Option<(f64, f64)>, ReportError> {
        let (system, r) = run_case_at(i, c, optimum, v)?;
        let wf = Quantity::MotionSicknessWfRms.value(&r.view(system));
        let share = r.ride.as_ref().map(|r| r.sickness_band_fraction);
        Ok(wf.zip(share))
    };
    let (Some((wf_b, share_b)), Some((wf_o, share_o))) = (at(false)?, at(true)?) else {
        return Ok(String::new());
    };
    let case = esc(&s.cases[c].name);
    let v = num(m_s_to_kmh(v));
    // Wf's band share says whether the energy really moved: a larger Wf r.m.s. with the band
    // still under 1 % of the mean square is more vibration overall, not a softer cabin.
    let dose = |wf: f64| (num(wf * 60.0), num(wf * 60.0 / 3.0));
    Ok(
        if wf_o > wf_b && share_o > share_b && share_o >= SICKNESS_SHARE {
            format!(
                "<p class=\"bad\">Motion sickness: the optimum moves the cabin's motion towards 0.1-0.5 Hz, where people get sick (ISO 2631-1 Annex D): in load case \"{case}\" at {v} km/h its Wf-weighted r.m.s. is {} m/s² against the baseline's {} ({} % of the cabin's mean-square acceleration in 0.1-0.5 Hz against {} %). Over an hour that is a dose of {} m/s^1.5 (K_m = 1/3: about {} % of unadapted adults may vomit).</p>",
                num(wf_o),
                num(wf_b),
                num(100.0 * share_o),
                num(100.0 * share_b),
                dose(wf_o).0,
                dose(wf_o).1
            )
        } else if wf_o > wf_b {
            let (d, p) = dose(wf_o);
            format!(
                "<p>Motion sickness: in load case \"{case}\" at {v} km/h the optimum's Wf-weighted r.m.s. is {} m/s² against the baseline's {}, but 0.1-0.5 Hz holds only {} % of the cabin's mean-square acceleration (baseline {} %): the cabin is not moved into the band where people get sick (ISO 2631-1 Annex D). Over an hour the dose is {d} m/s^1.5 (K_m = 1/3: about {p} % of unadapted adults may vomit).</p>",
                num(wf_o),
                num(wf_b),
                num(100.0 * share_o),
                num(100.0 * share_b),
            )
        } else {
            format!(
                "<p>Motion sickness: in load case \"{case}\" at {v} km/h the optimum's Wf-weighted r.m.s. is {} m/s² against the baseline's {}: it moves no energy into 0.1-0.5 Hz (ISO 2631-1 Annex D).</p>",
                num(wf_o),
                num(wf_b)
            )
        },
    )
}

/// A limited quantity's value as its limit is stated: a deflection ratio as L/N.
pub(super) fn shown(q: Quantity, v: f64) -> String {
    if q == Quantity::DeflectionOverSpan && v > 0.0 {
        format!("L/{:.0}", 1.0 / v)
    } else {
        num(v)
    }
}

/// Whether the baseline meets the limits, said first: a study whose baseline is infeasible
/// moves away from it (a "longest span" study can return a shorter span), and the reader
/// must know why.
pub(super) fn baseline_text(design: &DesignSummary) -> String {
    let violated: Vec<String> = design
        .constraints
        .iter()
        .filter(|c| c.baseline_verdict == Some(LimitVerdict::Violated))
        .map(|c| {
            format!(
                "{} reaches {} against its limit {}",
                esc(c.quantity.name()),
                c.baseline.map_or("–".into(), |v| shown(c.quantity, v)),
                esc(&c.limit)
            )
        })
        .collect();
    if violated.is_empty() {
        "<p class=\"ok\">The baseline meets every limit at every operating speed.</p>".into()
    } else {
        format!(
            "<p class=\"bad\">The baseline does not meet the limits: {}. The optimum moves away from it for that reason first.</p>",
            violated.join("; ")
        )
    }
}

/// The dense re-check's verdict: only the limits actually violated (beyond the tolerance).
pub(super) fn verdict(outcome: &DesignOutcome) -> String {
    let f = &outcome.feasibility;
    let (lo, hi) = (
        num(f.speeds_kmh.iter().copied().fold(f64::INFINITY, f64::min)),
        num(f.speeds_kmh.iter().copied().fold(0.0, f64::max)),
    );
    if f.feasible {
        format!(
            "<p class=\"ok\">Feasible on the dense re-evaluation: every constraint holds (to {} of its limit) at all {} speeds from {lo} to {hi} km/h (default adaptive time grid, independent of the optimisation's grid).</p>",
            tolerance_text(),
            f.speeds_kmh.len(),
        )
    } else {
        format!(
            "<p class=\"bad\">NOT feasible on the dense re-evaluation ({} speeds from {lo} to {hi} km/h, tolerance {} of each limit): {}.</p>",
            f.speeds_kmh.len(),
            tolerance_text(),
            f.worst
                .iter()
                .filter(|w| w.verdict == LimitVerdict::Violated)
                .map(|w| format!(
                    "{} reaches {} at {} km/h, {} % above its limit",
                    esc(w.quantity.name()),
                    shown(w.quantity, w.value),
                    num(w.speed_kmh),
                    num(100.0 * (w.value / w.limit - 1.0))
                ))
                .collect::<Vec<_>>()
                .join("; ")
        )
    }
}

pub(super) fn tolerance_text() -> String {
    format!("{} %", 100.0 * LIMIT_TOLERANCE)
}

/// The status in words, with its reason.
pub(super) fn status_text(status: &Status) -> String {
    match status {
        Status::Converged => "<span class=\"ok\">converged</span> (KKT conditions met)".into(),
        Status::Infeasible { reason } => format!(
            "<span class=\"bad\">infeasible</span>: no design found within the bounds meets every constraint ({}); shown is the least-violating point",
            esc(reason)
        ),
        Status::Stalled { reason } => format!(
            "<span class=\"bad\">stalled</span> before meeting the KKT conditions: {}",
            esc(reason)
        ),
        Status::IterationLimit { iterations } => format!(
            "<span class=\"bad\">stopped at the iteration limit</span> ({iterations} iterations without meeting the KKT conditions)"
        ),
    }
}

/// Each start: how it ended, where, and whether it reached the chosen optimum.
pub(super) fn starts_table(design: &DesignSummary) -> String {
    let rows: Vec<Vec<String>> = design
        .runs
        .iter()
        .enumerate()
        .map(|(k, r)| {
            vec![
                format!("{}{}", k + 1, if k == 0 { " (baseline)" } else { "" }),
                esc(r.status),
                num(r.objective),
                num(r.violation),
                r.iterations.to_string(),
                if r.at_best { "yes".into() } else { "no".into() },
                esc(r.reason.as_deref().unwrap_or("")),
            ]
        })
        .collect();
    format!(
        "<p>{} of {} starts ended on a KKT point; {} reached the chosen optimum (feasible, objective within 1e-6 of it, scaled).</p>\n{}",
        design.starts_converged,
        design.starts,
        design.starts_at_best,
        text_table(
            &[
                "start",
                "status",
                "objective",
                "worst violation (scaled)",
                "iterations",
                "at the optimum",
                "why it stopped",
            ],
            &rows,
        )
    )
}
