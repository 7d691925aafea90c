//! `report.html` for a design problem: everything of the analysis report with the baseline and
//! the optimum overlaid, plus the design variables, the constraints with their multipliers,
//! the convergence of every start, and the verdict of the dense feasibility check.

use plotters::style::RGBColor;

use crate::design::Status;
use crate::design::runner::DesignOutcome;
use crate::design::status::{LIMIT_TOLERANCE, LimitVerdict};
use crate::io::design::DesignSpec;
use crate::io::output::{DesignSummary, Summary, coupling_name};
use crate::physics::crossing::Coupling;
use crate::physics::response::History;
use crate::study::{CaseResult, Quantity, Study};
use crate::units::{G_M_S2, m_s_to_kmh};

use super::ReportError;
use super::analysis::header;
use super::chart::{Chart, palette};
use super::figures::{Report, SpeedAxis, styled_peak_curves};
use super::html::{esc, num, page, table, text_table};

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
    fn design(&self) -> Result<&DesignSummary, ReportError> {
        self.summary
            .design
            .as_ref()
            .ok_or_else(|| ReportError::Plot("the summary has no design object".into()))
    }
}

/// Baseline grey, optimum green; uncoupled dashed.
fn sets<'a>(i: &DesignReportInput<'a>) -> [(&'static str, &'a [CaseResult], RGBColor); 2] {
    [
        ("baseline", i.baseline, palette::BASELINE),
        ("optimum", i.optimum, palette::OPTIMUM),
    ]
}

fn overlay(
    chart: Chart,
    i: &DesignReportInput<'_>,
    axis: &SpeedAxis,
    value: &dyn Fn(&CaseResult) -> Option<f64>,
) -> Chart {
    overlay_on(chart, i, axis, &|r, _| value(r))
}

/// `overlay` of a value that also depends on each design's own system (baseline or optimum).
fn overlay_on(
    mut chart: Chart,
    i: &DesignReportInput<'_>,
    axis: &SpeedAxis,
    value: &dyn Fn(&CaseResult, &crate::System) -> Option<f64>,
) -> Chart {
    let systems = [&i.study.system, i.optimum_system];
    for ((name, results, color), system) in sets(i).into_iter().zip(systems) {
        // Each design in its own colour; uncoupled dashed.
        let style = |c: Option<Coupling>| (color, c == Some(Coupling::Uncoupled));
        let value = |r: &CaseResult| value(r, system);
        chart = styled_peak_curves(chart, results, axis, name, &value, &style);
    }
    chart
}

fn limit_of(i: &DesignReportInput<'_>, quantity: Quantity) -> Option<f64> {
    i.spec
        .problem
        .statement
        .constraints
        .iter()
        .find(|c| c.quantity == quantity && c.case == 0)
        .map(|c| c.max)
}

#[allow(clippy::too_many_arguments)]
fn history_overlay(
    report: &mut Report,
    i: &DesignReportInput<'_>,
    file: &str,
    title: &str,
    unit: &str,
    get: &dyn Fn(&History) -> (&[f64], usize),
    scale: f64,
    limits: &[(String, f64)],
    caption: &str,
) -> Result<(), ReportError> {
    // Each design's histories in the load position over its own span (a span study's optimum
    // has another span than the baseline).
    let mut c = Chart::new(
        title,
        "load position ξ_v = vt/L, L each design's span",
        unit,
    )
    .signed();
    for (name, cases, color) in [
        ("baseline", i.baseline_histories, palette::BASELINE),
        ("optimum", i.optimum_histories, palette::OPTIMUM),
    ] {
        for case in cases
            .iter()
            .filter(|c| c.coupling != Some(Coupling::Uncoupled))
        {
            let Some(h) = &case.history else { continue };
            let (y, n) = get(h);
            let pts = h.xi_v[..n]
                .iter()
                .zip(&y[..n])
                .map(|(xi, v)| (*xi, v * scale))
                .collect();
            c = c.series(
                format!("{name}, {}", coupling_name(case.coupling)),
                pts,
                color,
                false,
            );
        }
    }
    if c.series.is_empty() {
        // No histories (the spectral regime has none): no chart.
        return Ok(());
    }
    for (label, v) in limits {
        c = c.limit(label.clone(), *v, palette::LIMIT);
    }
    report.add(file, &c, caption)
}

/// The report of a design study.
pub fn design_report(i: &DesignReportInput<'_>) -> Result<Report, ReportError> {
    let design = i.design()?;
    let speed = speed_section(i)?;
    let hist = history_section(i)?;
    let conv = convergence_section(design)?;
    let curves = curve_cases(i)?;
    let outcome = i.outcome;
    let statement = &i.spec.problem.statement;
    let speeds = statement
        .speeds(statement.objective_case)
        .iter()
        .map(|v| num(m_s_to_kmh(*v)))
        .collect::<Vec<_>>()
        .join(", ");
    let speeds = if statement.cases.len() > 1 {
        format!(
            "{speeds} km/h in load case \"{}\"",
            esc(&statement.cases[statement.objective_case].name)
        )
    } else {
        format!("{speeds} km/h")
    };
    let objective = design
        .objective
        .iter()
        .map(|(k, v)| format!("{k} {v}"))
        .collect::<Vec<_>>()
        .join(", ");
    let body = format!(
        "<h1>{}</h1>\n<p>maglev-design {} — design study on the models of ANL-92/19; see docs/model.md and docs/design-studies.md. Baseline grey, optimum green; uncoupled dashed.</p>\n\
         <h2>Design result</h2>\n{}<p>Objective: {} over {}. Method: {:?}, {} iterations, {} evaluations. Status: {}.</p>\n{}\n\
         <h2>Design variables</h2>\n{}\n<h2>Constraints</h2>\n<p>Each constraint holds at every speed of its load case; the value is the worst over them. The multiplier is the QP's, for the scaled row q/limit − 1; \"objective per limit\" is the objective's improvement per unit of relaxed limit.</p>\n{}\n{}{}{}\n\
         {}<h2>Against speed</h2>\n{}{}<h2>Convergence</h2>\n{}{}",
        esc(&i.summary.name),
        i.summary.version,
        baseline_text(design),
        esc(&objective),
        speeds,
        outcome.method,
        outcome.iterations,
        outcome.evaluations,
        status_text(&outcome.status),
        verdict(outcome),
        variables_table(i),
        constraints_table(design, i),
        cases_section(i, design),
        curves.figures(),
        sickness_text(i)?,
        header(i.summary),
        speed.figures(),
        if hist.svgs.is_empty() {
            String::new()
        } else {
            format!(
                "<h2>Time histories at {} km/h</h2>\n{}",
                num(m_s_to_kmh(i.study.report_speed_m_s)),
                hist.figures()
            )
        },
        starts_table(design),
        conv.figures()
    );
    let mut report = Report::new();
    report.svgs.extend(curves.svgs);
    report.svgs.extend(speed.svgs);
    report.svgs.extend(hist.svgs);
    report.svgs.extend(conv.svgs);
    report.html = page(&i.summary.name, &body);
    Ok(report)
}

/// The peaks against speed, baseline and optimum, with the limits.
fn speed_section(i: &DesignReportInput<'_>) -> Result<Report, ReportError> {
    let axis = SpeedAxis::of(i.study);
    let ride_limit = 0.05 * G_M_S2;
    let mut speed = Report::new();
    let acc_limit = acc_limit(i);
    let has_peaks = i.baseline.iter().any(|r| r.peaks.is_some());
    if has_peaks {
        let c = overlay(
            Chart::new(
                "Peak secondary (cabin) acceleration",
                axis.label,
                "max |acceleration| (m/s²)",
            ),
            i,
            &axis,
            &|r| r.peaks.as_ref().and_then(|p| p.secondary_acc_max_m_s2),
        )
        .limit(
            format!("limit {:.3} m/s²", acc_limit),
            acc_limit,
            palette::LIMIT,
        );
        speed.add("secondary_acc_vs_speed.svg", &c, "Peak secondary acceleration against speed, baseline and optimum; the dotted line is the ride limit.")?;
        if i.baseline.iter().any(|r| {
            r.peaks
                .as_ref()
                .and_then(|p| p.primary_acc_max_m_s2)
                .is_some()
        }) {
            let c = overlay(
                Chart::new(
                    "Peak primary acceleration",
                    axis.label,
                    "max |acceleration| (m/s²)",
                ),
                i,
                &axis,
                &|r| r.peaks.as_ref().and_then(|p| p.primary_acc_max_m_s2),
            )
            .limit("0.05 g", ride_limit, palette::LIMIT);
            speed.add(
                "primary_acc_vs_speed.svg",
                &c,
                "Peak primary acceleration against speed.",
            )?;
        }
    }
    comfort_overlays(&mut speed, i, &axis)?;
    if !has_peaks {
        return Ok(speed);
    }
    if i.study.system.guideway.is_flexible() {
        speed.add(
            "midspan_deflection_vs_speed.svg",
            &deflection_chart(i, &axis),
            "Largest midspan deflection against speed, baseline and optimum.",
        )?;
    }
    // Each design's peak contact force over its own static load (a mass variable moves it):
    // the weight for a single vehicle, the largest static frame load for a maglev train (a
    // train of forces has none).
    let vehicle = &i.study.system.vehicle;
    if Quantity::DynamicLoadFactor.available(&i.study.system) {
        let c = overlay_on(
            Chart::new(
                "Dynamic load factor",
                axis.label,
                super::analysis::dlf_axis(vehicle),
            ),
            i,
            &axis,
            &|r, system| Quantity::DynamicLoadFactor.value(&r.view(system)),
        );
        speed.add(
            "dynamic_load_factor_vs_speed.svg",
            &c,
            super::analysis::dlf_caption(vehicle),
        )?;
    }
    if let Some(limit) = limit_of(i, Quantity::PrimaryStrokeMax) {
        let c = overlay(
            Chart::new("Gap variation", axis.label, "max |y_p + u| (mm)"),
            i,
            &axis,
            &|r| {
                r.peaks
                    .as_ref()
                    .and_then(|p| p.primary_stroke_max_m)
                    .map(|s| s * 1e3)
            },
        )
        .limit(
            format!("limit {:.1} mm", limit * 1e3),
            limit * 1e3,
            palette::LIMIT,
        );
        speed.add(
            "gap_vs_speed.svg",
            &c,
            "Largest change of the magnet gap (primary stroke) against speed.",
        )?;
    }
    Ok(speed)
}

/// a_w and Wz against speed, baseline and optimum, on their scales (the design's own case).
fn comfort_overlays(
    speed: &mut Report,
    i: &DesignReportInput<'_>,
    axis: &SpeedAxis,
) -> Result<(), ReportError> {
    let sys = &i.study.system;
    let value = |q: Quantity| move |r: &CaseResult| q.value(&r.view(sys));
    if !i
        .baseline
        .iter()
        .any(|r| value(Quantity::ComfortWkRms)(r).is_some())
    {
        return Ok(());
    }
    let c = overlay(
        Chart::new(
            "Ride comfort: a_w (ISO 2631-1, Wk)",
            axis.label,
            "a_w (m/s²)",
        ),
        i,
        axis,
        &value(Quantity::ComfortWkRms),
    );
    speed.add("comfort_wk_vs_speed.svg", &c, "The Wk-weighted r.m.s. cabin acceleration a_w against speed, baseline and optimum, in the design's own operating case.")?;
    let c = overlay(
        Chart::new("Sperling ride index Wz", axis.label, "Wz"),
        i,
        axis,
        &value(Quantity::SperlingWz),
    )
    .limit(
        "Wz 2.5: more pronounced, not unpleasant",
        2.5,
        palette::FAMILY[3],
    )
    .limit(
        "Wz 3: strong, irregular, still tolerable",
        3.0,
        palette::LIMIT,
    );
    speed.add(
        "sperling_vs_speed.svg",
        &c,
        "Sperling's Wz against speed, baseline and optimum.",
    )
}

/// Load case `c` of the baseline (`optimum` false) or the optimum at `v`, as the pipeline ran
/// it for this report (`CaseInTime`).
fn run_case_at<'a>(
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

/// For each load case with vertical curves: the strokes along the line at its top speed, the
/// baseline's and the optimum's, with the case's travel limit.
fn curve_cases(i: &DesignReportInput<'_>) -> Result<Report, ReportError> {
    let mut out = Report::new();
    let p = &i.spec.problem;
    for (c, (spec, case)) in p
        .statement
        .cases
        .iter()
        .zip(p.evaluator.cases())
        .enumerate()
    {
        let curved = case
            .excitation
            .as_ref()
            .is_some_and(|e| e.alignment.is_some());
        if !curved {
            continue;
        }
        let v = spec.speeds_m_s.iter().copied().fold(0.0, f64::max);
        let limit = p
            .statement
            .constraints
            .iter()
            .find(|k| k.case == c && k.quantity == Quantity::SecondaryStrokeMax)
            .map(|k| k.max);
        let mut chart = Chart::new(
            format!(
                "Secondary stroke along the line, load case \"{}\", at {} km/h",
                spec.name,
                num(m_s_to_kmh(v))
            ),
            "position along the line (m)",
            "y_s − y_p (mm)",
        )
        .signed();
        for (name, optimum, color) in [
            ("baseline", false, palette::BASELINE),
            ("optimum", true, palette::OPTIMUM),
        ] {
            let (_, r) = run_case_at(i, c, optimum, v)?;
            if let Some(rec) = &r.record {
                let pts: Vec<(f64, f64)> = rec
                    .secondary_stroke_m
                    .iter()
                    .enumerate()
                    .map(|(k, s)| (v * k as f64 * rec.dt_s, s * 1e3))
                    .collect();
                chart = chart.series(name, pts, color, false);
            }
        }
        if let Some(l) = limit {
            chart = chart.travel_limit(l * 1e3);
        }
        out.add(
            &format!("case_{}_strokes.svg", spec.name.replace(|ch: char| !ch.is_ascii_alphanumeric(), "_")),
            &chart,
            "The secondary (cabin suspension) stroke along the line of this load case, baseline and optimum, with the travel limit the case sets: the curve's entry makes it overshoot its settled value m_s v²/(R k_s).",
        )?;
    }
    Ok(out)
}

/// The cabin acceleration limit of the study, m/s² (the report's 0.05 g if it sets none).
fn acc_limit(i: &DesignReportInput<'_>) -> f64 {
    limit_of(i, Quantity::SecondaryAccMaxG)
        .map(|g| g * G_M_S2)
        .or(limit_of(i, Quantity::SecondaryAccMax))
        .unwrap_or(0.05 * G_M_S2)
}

/// The midspan deflection against speed with the deflection limits: a ratio of each design's
/// own span is drawn for both if they differ.
fn deflection_chart(i: &DesignReportInput<'_>, axis: &SpeedAxis) -> Chart {
    let mut c = overlay(
        Chart::new("Peak midspan deflection", axis.label, "deflection (mm)"),
        i,
        axis,
        &|r| r.peaks.as_ref().map(|p| p.midspan_deflection_max_m * 1e3),
    );
    if let Some(ratio) = limit_of(i, Quantity::DeflectionOverSpan) {
        let lb = ratio * i.study.system.guideway.span_m() * 1e3;
        c = c.limit(
            format!("deflection limit (baseline span): {lb:.2} mm"),
            lb,
            palette::LIMIT,
        );
        if let Some(so) = i.outcome.optimum.variable("guideway.span_m") {
            c = c.limit(
                format!(
                    "deflection limit (optimum span): {:.2} mm",
                    ratio * so * 1e3
                ),
                ratio * so * 1e3,
                palette::OPTIMUM,
            );
        }
    }
    if let Some(m) =
        limit_of(i, Quantity::MidspanDeflectionMax).or(limit_of(i, Quantity::DeflectionMax))
    {
        c = c.limit(
            format!("deflection limit {:.2} mm", m * 1e3),
            m * 1e3,
            palette::LIMIT,
        );
    }
    c
}

/// The histories at the report (design) speed, baseline and optimum.
fn history_section(i: &DesignReportInput<'_>) -> Result<Report, ReportError> {
    let mut hist = Report::new();
    let over = super::figures::crossing_phrase(i.study.regime);
    let acc_limit = acc_limit(i);
    let acc_lims = vec![
        ("+limit".to_string(), acc_limit),
        ("−limit".to_string(), -acc_limit),
    ];
    history_overlay(
        &mut hist,
        i,
        "history_secondary_acc.svg",
        "Secondary acceleration at the design speed",
        "acceleration (m/s²)",
        &|h| (&h.secondary_acc_m_s2, h.crossing_samples),
        1.0,
        &acc_lims,
        &format!("Secondary acceleration over {over} (coupled), baseline and optimum."),
    )?;
    history_overlay(
        &mut hist,
        i,
        "history_primary_acc.svg",
        "Primary acceleration at the design speed",
        "acceleration (m/s²)",
        &|h| (&h.primary_acc_m_s2, h.crossing_samples),
        1.0,
        &[],
        &format!("Primary acceleration over {over}."),
    )?;
    if i.study.system.guideway.is_flexible() {
        history_overlay(
            &mut hist,
            i,
            "history_deflection.svg",
            "Midspan deflection at the design speed",
            "deflection (mm)",
            &|h| (&h.midspan_deflection_m, h.t_s.len()),
            1e3,
            &[],
            &format!(
                "Deflection at x = L/2 {}.",
                super::analysis::deflection_window(&i.study.system.vehicle)
            ),
        )?;
    }
    history_overlay(
        &mut hist,
        i,
        "history_contact_force.svg",
        "Contact force at the design speed",
        "force (kN)",
        &|h| (&h.contact_force_n, h.crossing_samples),
        1e-3,
        &[],
        &format!("Force on the guideway over {over}."),
    )?;
    history_overlay(
        &mut hist,
        i,
        "history_gap.svg",
        "Gap variation at the design speed",
        "y_p + u (mm)",
        &|h| (&h.primary_stroke_m, h.crossing_samples),
        1e3,
        &[],
        &format!("Primary suspension stroke over {over}."),
    )?;
    Ok(hist)
}

/// The objective and the worst violation at each accepted iterate, one line per start.
fn convergence_section(design: &DesignSummary) -> Result<Report, ReportError> {
    let mut conv = Report::new();
    let mut c_obj = Chart::new("Convergence: objective", "iteration", "objective").signed();
    let mut c_vio = Chart::new(
        "Convergence: worst violation",
        "iteration",
        "worst scaled violation",
    )
    .signed();
    for (k, r) in design.runs.iter().enumerate() {
        if r.history.is_empty() {
            continue;
        }
        let color = palette::FAMILY[k % palette::FAMILY.len()];
        let finite = |v: f64| v.is_finite().then_some(v);
        let obj: Vec<(f64, f64)> = r
            .history
            .iter()
            .enumerate()
            .filter_map(|(j, p)| finite(p.objective).map(|v| (j as f64, v)))
            .collect();
        let vio: Vec<(f64, f64)> = r
            .history
            .iter()
            .enumerate()
            .filter_map(|(j, p)| finite(p.violation).map(|v| (j as f64, v)))
            .collect();
        c_obj = c_obj.series(format!("start {}", k + 1), obj, color, false);
        c_vio = c_vio.series(format!("start {}", k + 1), vio, color, false);
    }
    if !c_obj.series.is_empty() {
        conv.add("convergence_objective.svg", &c_obj, "Objective at each accepted SQP iterate, one line per start (the first start is the baseline).")?;
        conv.add(
            "convergence_violation.svg",
            &c_vio,
            "Worst constraint violation (scaled by each limit) at each iterate.",
        )?;
    }
    Ok(conv)
}

/// Each variable: baseline, optimum, bounds and where in them the optimum lies.
fn variables_table(i: &DesignReportInput<'_>) -> String {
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
fn constraints_table(design: &DesignSummary, i: &DesignReportInput<'_>) -> String {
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
fn linear_rows_text(i: &DesignReportInput<'_>) -> String {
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
fn cases_section(i: &DesignReportInput<'_>, design: &DesignSummary) -> String {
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
const SICKNESS_SHARE: f64 = 0.01;

/// Says so when the optimum moves the cabin's energy towards the 0.1-0.5 Hz band where
/// people get motion sick (ISO 2631-1 Annex D): when its Wf-weighted r.m.s. and its share of
/// the mean square in that band both exceed the baseline's, in the objective's load case at
/// its top speed.
fn sickness_text(i: &DesignReportInput<'_>) -> Result<String, ReportError> {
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
fn shown(q: Quantity, v: f64) -> String {
    if q == Quantity::DeflectionOverSpan && v > 0.0 {
        format!("L/{:.0}", 1.0 / v)
    } else {
        num(v)
    }
}

/// Whether the baseline meets the limits, said first: a study whose baseline is infeasible
/// moves away from it (a "longest span" study can return a shorter span), and the reader
/// must know why.
fn baseline_text(design: &DesignSummary) -> String {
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
fn verdict(outcome: &DesignOutcome) -> String {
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

fn tolerance_text() -> String {
    format!("{} %", 100.0 * LIMIT_TOLERANCE)
}

/// The status in words, with its reason.
fn status_text(status: &Status) -> String {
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
fn starts_table(design: &DesignSummary) -> String {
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
