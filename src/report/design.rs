//! `report.html` for a design problem: everything of the analysis report with the baseline and
//! the optimum overlaid, plus the design variables, the constraints with their multipliers,
//! the convergence of every start, and the verdict of the dense feasibility check.

use plotters::style::RGBColor;

use crate::io::output::{DesignSummary, coupling_name};
use crate::physics::crossing::Coupling;
use crate::physics::response::History;
use crate::study::{CaseResult, Quantity};
use crate::units::{G_M_S2, m_s_to_kmh};

use super::ReportError;
use super::analysis::header;
use super::chart::{Chart, palette};
pub use super::design_input::{CaseInTime, DesignReportInput, in_time_cases};
use super::design_input::{limit_of, run_case_at};
use super::design_text::{
    baseline_text, cases_section, constraints_table, sickness_text, starts_table, status_text,
    variables_table, verdict,
};
use super::figures::{Report, SpeedAxis, styled_peak_curves};
use super::html::{esc, num, page};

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
