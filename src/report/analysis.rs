//! `report.html` for an analysis problem: derived quantities, peaks against speed, and the
//! time histories at the report speed.

use crate::G_M_S2;
use crate::io::output::{Summary, coupling_name};
use crate::physics::response::History;
use crate::study::{CaseResult, Quantity, Regime, Study};
use crate::units::m_s_to_kmh;

use super::ReportError;
use super::chart::{Chart, palette};
use super::figures::{Report, SpeedAxis, crossing_phrase, peak_curves, style};
use super::html::{esc, num, opt, page, table};

/// The charts against speed that every analysis report has.
pub fn speed_charts(
    report: &mut Report,
    study: &Study,
    results: &[CaseResult],
    prefix: &str,
) -> Result<(), ReportError> {
    let axis = SpeedAxis::of(study);
    let ride_limit = 0.05 * G_M_S2;
    let has_vehicle = results.iter().any(|r| {
        Quantity::SecondaryAccMax
            .value(&r.view(&study.system))
            .is_some()
    });
    if has_vehicle {
        let c = peak_curves(
            Chart::new(
                "Peak secondary (cabin) acceleration",
                axis.label,
                "max |acceleration| (m/s²)",
            ),
            results,
            &axis,
            "secondary",
            |r| Quantity::SecondaryAccMax.value(&r.view(&study.system)),
        )
        .limit("0.05 g ride limit", ride_limit, palette::LIMIT);
        report.add(&format!("{prefix}secondary_acc_vs_speed.svg"), &c, &format!("Peak secondary acceleration over {} against speed; the dotted line is the report's 0.05 g ride criterion.", crossing_phrase(study.regime)))?;
    }
    if results.iter().any(|r| {
        Quantity::PrimaryAccMax
            .value(&r.view(&study.system))
            .is_some()
    }) {
        let c = peak_curves(
            Chart::new(
                "Peak primary (magnet, bogie) acceleration",
                axis.label,
                "max |acceleration| (m/s²)",
            ),
            results,
            &axis,
            "primary",
            |r| Quantity::PrimaryAccMax.value(&r.view(&study.system)),
        )
        .limit("0.05 g", ride_limit, palette::LIMIT);
        report.add(&format!("{prefix}primary_acc_vs_speed.svg"), &c, "Peak primary acceleration against speed (0.05 g shown for scale; the ride criterion applies to the cabin).")?;
    }
    // The spectral regime gives no peaks (its charts are the ride's): no empty peak charts.
    if matches!(study.regime, crate::study::Regime::Spectral) {
        return Ok(());
    }
    if study.system.guideway.is_flexible() {
        deflection_chart(report, study, results, &axis, prefix)?;
    }
    if !Quantity::DynamicLoadFactor.available(&study.system) {
        return Ok(());
    }
    let c = peak_curves(
        Chart::new(
            "Dynamic load factor",
            axis.label,
            dlf_axis(&study.system.vehicle),
        ),
        results,
        &axis,
        "DLF",
        |r| Quantity::DynamicLoadFactor.value(&r.view(&study.system)),
    );
    report.add(
        &format!("{prefix}dynamic_load_factor_vs_speed.svg"),
        &c,
        dlf_caption(&study.system.vehicle),
    )?;
    Ok(())
}

/// Peak midspan deflections against speed, with the static deflection (a beam's only).
fn deflection_chart(
    report: &mut Report,
    study: &Study,
    results: &[CaseResult],
    axis: &SpeedAxis,
    prefix: &str,
) -> Result<(), ReportError> {
    let mut c = peak_curves(
        Chart::new("Peak midspan deflection", axis.label, "deflection (mm)"),
        results,
        axis,
        "x = L/2",
        |r| {
            Quantity::MidspanDeflectionMax
                .value(&r.view(&study.system))
                .map(|w| w * 1e3)
        },
    );
    if results.iter().any(|r| {
        Quantity::SecondMidspanDeflectionMax
            .value(&r.view(&study.system))
            .is_some()
    }) {
        c = peak_curves(c, results, axis, "x = 1.5 L", |r| {
            Quantity::SecondMidspanDeflectionMax
                .value(&r.view(&study.system))
                .map(|w| w * 1e3)
        });
        // Distinguish the second midspan by colour.
        let n = c.series.len();
        for s in c.series[n / 2..].iter_mut() {
            s.color = if s.dashed {
                palette::FAMILY[3]
            } else {
                palette::FAMILY[2]
            };
        }
    }
    // The v → 0 limit on this layout (continuous spans deflect less than W L³/48EI).
    let stat = study
        .system
        .static_deflection_max_m(0.5 * study.system.guideway.span_m())?
        * 1e3;
    c = c.limit(
        format!("static, x = L/2: {stat:.2} mm"),
        stat,
        palette::BASELINE,
    );
    let window = if study.system.vehicle.is_train() {
        "from the train's arrival until its last load has left and travelled one more unit length"
    } else {
        "from entry until the load has travelled two unit lengths"
    };
    report.add(
        &format!("{prefix}midspan_deflection_vs_speed.svg"),
        &c,
        &format!("Largest midspan deflection {window}, against speed."),
    )
}

/// The midspans' deflection histories (the second midspan on two spans), over two unit
/// lengths of load travel.
fn deflection_history_chart(
    hist: &[(&CaseResult, &History)],
    title: String,
    x_label: &str,
    xi: &dyn Fn(&History, usize) -> Vec<f64>,
) -> Chart {
    let mut c = Chart::new(title, x_label, "deflection (mm)").signed();
    for (case, h) in hist {
        let (color, dashed) = style(case.coupling);
        let x = xi(h, h.t_s.len());
        c = c.series(
            format!("x = L/2, {}", coupling_name(case.coupling)),
            x.iter()
                .copied()
                .zip(h.midspan_deflection_m.iter().map(|w| w * 1e3))
                .collect(),
            color,
            dashed,
        );
        if !h.second_midspan_deflection_m.is_empty() {
            let color = if dashed {
                palette::FAMILY[3]
            } else {
                palette::FAMILY[2]
            };
            c = c.series(
                format!("x = 1.5 L, {}", coupling_name(case.coupling)),
                x.iter()
                    .copied()
                    .zip(h.second_midspan_deflection_m.iter().map(|w| w * 1e3))
                    .collect(),
                color,
                dashed,
            );
        }
    }
    c
}

/// Time-history charts of the cases given (one per coupling, same speed).
pub fn history_charts(
    report: &mut Report,
    study: &Study,
    cases: &[CaseResult],
    prefix: &str,
) -> Result<(), ReportError> {
    let Some(first) = cases.first() else {
        return Ok(());
    };
    let v_kmh = m_s_to_kmh(first.speed_m_s);
    let regime = match first.regime {
        Regime::Steady => "steady state".to_string(),
        Regime::FromRest { units } => format!("from rest, unit {units} of {units}"),
        Regime::Line { units } => format!("line run, realisation 0, unit {units} of {units}"),
        Regime::Spectral => "spectral: no time history".to_string(),
    };
    let title = |what: &str| format!("{what} at {v_kmh:.0} km/h ({regime})");
    let span = study.system.guideway.span_m();
    let hist: Vec<(&CaseResult, &History)> = cases
        .iter()
        .filter_map(|c| c.history.as_ref().map(|h| (c, h)))
        .collect();
    if hist.is_empty() {
        return Ok(());
    }
    let xi = |h: &History, n: usize| -> Vec<f64> {
        h.t_s[..n]
            .iter()
            .map(|t| first.speed_m_s * t / span)
            .collect()
    };
    let x_label = HISTORY_X_LABEL;

    // A rigid guideway does not deflect: no deflection chart.
    if study.system.guideway.is_flexible() {
        deflection_histories(report, study, &hist, &title, &xi, prefix)?;
    }

    let series_chart =
        |name: &str, unit: &str, scale: f64, get: &dyn Fn(&History) -> &Vec<f64>| -> Chart {
            let mut c = Chart::new(title(name), x_label, unit).signed();
            for (case, h) in &hist {
                let (color, dashed) = style(case.coupling);
                let n = h.crossing_samples;
                let x = xi(h, n);
                c = c.series(
                    coupling_name(case.coupling),
                    x.into_iter()
                        .zip(get(h)[..n].iter().map(|v| v * scale))
                        .collect(),
                    color,
                    dashed,
                );
            }
            c
        };
    let two_stage = matches!(
        study.system.vehicle,
        crate::Vehicle::TwoStage(_) | crate::Vehicle::MaglevTrain(_)
    );
    let suspended = study.system.vehicle.has_suspension();
    if suspended {
        let g = 0.05 * G_M_S2;
        let c = series_chart(
            "Secondary acceleration",
            "acceleration (m/s²)",
            1.0,
            &|h| &h.secondary_acc_m_s2,
        )
        .limit("+0.05 g", g, palette::LIMIT)
        .limit("−0.05 g", -g, palette::LIMIT);
        report.add(
            &format!("{prefix}history_secondary_acc.svg"),
            &c,
            &format!("Secondary (cabin) acceleration over the crossing ({regime}), with ±0.05 g."),
        )?;
    }
    if two_stage {
        let c = series_chart("Primary acceleration", "acceleration (m/s²)", 1.0, &|h| {
            &h.primary_acc_m_s2
        });
        report.add(
            &format!("{prefix}history_primary_acc.svg"),
            &c,
            &format!("Primary acceleration over the crossing ({regime})."),
        )?;
    }
    // A train's forces are given; it has no contact series.
    if hist.iter().any(|(_, h)| h.crossing_samples > 0) {
        let c = series_chart("Contact force", "force on the guideway (kN)", 1e-3, &|h| {
            &h.contact_force_n
        });
        report.add(
            &format!("{prefix}history_contact_force.svg"),
            &c,
            &format!("Force on the guideway over the crossing ({regime})."),
        )?;
    }
    if suspended {
        let c = series_chart("Gap variation", "y_p + u (mm)", 1e3, &|h| {
            &h.primary_stroke_m
        });
        report.add(&format!("{prefix}history_gap.svg"), &c, "Change of the gap between the primary mass and the guideway (primary suspension stroke).")?;
    }
    Ok(())
}

/// The dynamic load factor's axis: a maglev train's is per frame.
pub(super) fn dlf_axis(vehicle: &crate::Vehicle) -> &'static str {
    if matches!(vehicle, crate::Vehicle::MaglevTrain(_)) {
        "max frame force / static frame load"
    } else {
        "max contact force / weight"
    }
}

/// What the dynamic load factor divides by, as a caption: a maglev train's is per frame.
pub(super) fn dlf_caption(vehicle: &crate::Vehicle) -> &'static str {
    if matches!(vehicle, crate::Vehicle::MaglevTrain(_)) {
        "Peak force of any levitation frame on the guideway over the largest static frame load, \
         against speed."
    } else {
        "Peak force on the guideway over the vehicle's weight, against speed."
    }
}

/// The time a deflection history covers, for its caption.
pub(super) fn deflection_window(vehicle: &crate::Vehicle) -> &'static str {
    if vehicle.is_train() {
        "while the train passes the unit and for one more unit length of travel after its last \
         load has left"
    } else {
        "while the load crosses the unit and while the unit vibrates freely after it has left \
         (two unit lengths of travel)"
    }
}

/// The x axis of the history charts.
const HISTORY_X_LABEL: &str = "load position ξ_v = vt/L";

/// The midspan deflections over time and the deflection envelope along the unit.
fn deflection_histories(
    report: &mut Report,
    study: &Study,
    hist: &[(&CaseResult, &History)],
    title: &dyn Fn(&str) -> String,
    xi: &dyn Fn(&History, usize) -> Vec<f64>,
    prefix: &str,
) -> Result<(), ReportError> {
    let c = deflection_history_chart(hist, title("Midspan deflection"), HISTORY_X_LABEL, xi);
    report.add(
        &format!("{prefix}history_deflection.svg"),
        &c,
        &format!(
            "Deflection at the midspans {}.",
            deflection_window(&study.system.vehicle)
        ),
    )?;
    super::guideway::envelope_chart(report, study, hist, title("Deflection envelope"), prefix)
}

/// The header: problem name, derived quantities, speeds.
pub fn header(summary: &Summary) -> String {
    let d = &summary.derived;
    let mut rows = vec![
        vec!["layout".into(), esc(&d.layout)],
        vec!["vehicle model".into(), esc(&d.model)],
        vec!["span L (m)".into(), num(d.span_m)],
        vec!["modes".into(), d.modes.to_string()],
    ];
    if d.spans_m.len() > 1 {
        let spans: Vec<String> = d.spans_m.iter().map(|l| num(*l)).collect();
        rows.push(vec!["spans (m)".into(), spans.join(", ")]);
    }
    if !d.guideway_frequencies_hz.is_empty() {
        let f: Vec<String> = d.guideway_frequencies_hz.iter().map(|f| num(*f)).collect();
        rows.push(vec!["guideway modes (Hz)".into(), f.join(", ")]);
    }
    if let (Some(n), Some(len)) = (d.train_loads, d.train_length_m) {
        rows.push(vec![
            "train".into(),
            format!("{n} forces over {} m", num(len)),
        ]);
    }
    let reference = if d.model == "moving-force" {
        "reference deflection W L³/48EI (mm)"
    } else {
        "reference deflection y_m (mm)"
    };
    let optional = |label: &str, v: Option<f64>| v.map(|v| vec![label.to_string(), num(v)]);
    rows.extend(
        [
            optional("beam mass m (kg/m)", d.mass_kg_per_m),
            optional("EI (N·m²)", d.bending_stiffness_n_m2),
            optional("f₁ (Hz)", d.first_frequency_hz),
            optional("v_c = 2 f₁ L (km/h)", d.critical_speed_kmh),
            Some(vec!["weight (kN)".into(), num(d.weight_n / 1e3)]),
            optional(reference, d.reference_deflection_m.map(|y| y * 1e3)),
            optional("y_m ω₁² (m/s²)", d.reference_acceleration_m_s2),
        ]
        .into_iter()
        .flatten(),
    );
    if let Some(g) = &d.dimensionless {
        rows.extend([
            vec![
                "ε (ε_p, ε_s)".into(),
                format!(
                    "{} ({}, {})",
                    num(g.mass_ratio),
                    num(g.primary_mass_ratio),
                    num(g.secondary_mass_ratio)
                ),
            ],
            vec!["γ_m".into(), num(g.primary_secondary_mass_ratio)],
            vec!["Ω = ω₁/ω_p".into(), num(g.frequency_ratio)],
            vec!["γ_f = ω_s/ω_p".into(), num(g.suspension_frequency_ratio)],
            vec![
                "ζ_p, ζ_s, ζ_n".into(),
                format!(
                    "{}, {}, {}",
                    num(g.primary_damping_ratio),
                    num(g.secondary_damping_ratio),
                    num(g.guideway_damping_ratio)
                ),
            ],
        ]);
    }
    let (lo, hi) = d
        .speeds_m_s
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(*v), b.max(*v)));
    rows.push(vec![
        "speeds".into(),
        format!(
            "{} from {} to {} km/h{}",
            d.speeds_m_s.len(),
            num(m_s_to_kmh(lo)),
            num(m_s_to_kmh(hi)),
            d.critical_speed_m_s
                .map(|v_c| format!(" (v_r {} to {})", num(lo / v_c), num(hi / v_c)))
                .unwrap_or_default()
        ),
    ]);
    format!(
        "<h2>What was analysed</h2>\n{}",
        table(&["quantity", "value"], &rows)
    )
}

/// The peak table at the report speed.
pub fn peaks_table(summary: &Summary, report_speed_m_s: f64) -> String {
    let vmax = report_speed_m_s;
    let rows: Vec<Vec<String>> = summary
        .cases
        .iter()
        .filter(|c| c.speed_m_s == vmax)
        .map(|c| {
            let p = |q: Quantity| c.peaks.get(q);
            let mm = |q: Quantity| p(q).map(|w| w * 1e3);
            vec![
                c.coupling.to_string(),
                opt(mm(Quantity::MidspanDeflectionMax)),
                opt(mm(Quantity::SecondMidspanDeflectionMax)),
                opt(p(Quantity::PrimaryAccMax)),
                opt(p(Quantity::SecondaryAccMax)),
                opt(p(Quantity::SecondaryAccMaxG)),
                opt(p(Quantity::DynamicLoadFactor)),
                opt(mm(Quantity::PrimaryStrokeMax)),
            ]
        })
        .collect();
    format!(
        "<h2>Peaks at {} km/h</h2>\n{}",
        num(m_s_to_kmh(vmax)),
        table(
            &[
                "coupling",
                "midspan (mm)",
                "1.5 L (mm)",
                "primary (m/s²)",
                "secondary (m/s²)",
                "secondary (g)",
                "DLF",
                "gap (mm)"
            ],
            &rows
        )
    )
}

/// Says so, first, where the force on the guideway falls below zero. An EMS magnet only
/// attracts: the linear model's contact holds at any force, so in such a case the magnet
/// would have to push, and the case lies outside the model's validity.
fn lift_off_text(summary: &Summary) -> String {
    let below: Vec<(f64, f64, &str)> = summary
        .cases
        .iter()
        .filter_map(|c| {
            let f = c.peaks.get(Quantity::ContactForceMin)?;
            (f < 0.0).then_some((c.speed_kmh, f, c.coupling))
        })
        .collect();
    let Some(first) = below.iter().map(|b| b.0).reduce(f64::min) else {
        return String::new();
    };
    let worst = below
        .iter()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .expect("not empty");
    format!(
        "<p class=\"bad\">Outside the model's validity: the force on the guideway falls below zero in {} case(s), from {} km/h (down to {} kN at {} km/h, {}). An attractive magnet cannot push, so the magnet would leave the guideway's control there; the linear contact of the model does not represent that, and those cases' peaks are indications only.</p>\n",
        below.len(),
        num(first),
        num(worst.1 / 1e3),
        num(worst.0),
        worst.2
    )
}

/// The whole analysis report. `histories` are the cases at the report speed, with histories.
pub fn analysis_report(
    study: &Study,
    results: &[CaseResult],
    histories: &[CaseResult],
    summary: &Summary,
) -> Result<Report, ReportError> {
    let mut report = Report::new();
    speed_charts(&mut report, study, results, "")?;
    let mut ride = Report::new();
    super::comfort::comfort_charts(&mut ride, study, results, "")?;
    super::comfort::spectrum_charts(&mut ride, histories, "")?;
    super::comfort::peak_distribution_chart(&mut ride, study, results, "")?;
    super::comfort::curve_stroke_chart(&mut ride, study, histories, None, "")?;
    let mut units = Report::new();
    per_unit_charts(&mut units, study, results, "")?;
    let mut later = Report::new();
    history_charts(&mut later, study, histories, "")?;
    let mut unit_figures = Report::new();
    super::guideway::guideway_charts(&mut unit_figures, study, "")?;
    let unit_section = if unit_figures.svgs.is_empty() {
        String::new()
    } else {
        format!("<h2>The unit</h2>\n{}", unit_figures.figures())
    };
    let per_unit = if units.svgs.is_empty() {
        String::new()
    } else {
        format!("<h2>Unit by unit, from rest</h2>\n{}", units.figures())
    };
    let ride_section = if ride.svgs.is_empty() {
        String::new()
    } else {
        format!("<h2>Ride comfort</h2>\n{}", ride.figures())
    };
    let has_peaks = results
        .iter()
        .any(|r| r.peaks.is_some() || r.spread.is_some());
    let peaks = if has_peaks {
        peaks_table(summary, study.report_speed_m_s)
    } else {
        "<p>The spectral regime gives the stationary r.m.s. values exactly and no peaks: a \
         random signal's largest value depends on how long it is watched (the line regime \
         gives peaks per realisation).</p>\n"
            .to_string()
    };
    let histories_section = if later.svgs.is_empty() {
        String::new()
    } else {
        format!(
            "<h2>Time histories at {} km/h</h2>\n{}",
            num(m_s_to_kmh(study.report_speed_m_s)),
            later.figures()
        )
    };
    let body = format!(
        "<h1>{}</h1>\n<p>maglev-design {} — the models of ANL-92/19 (Cai, Chen and Rote, 1992); see docs/model.md. Coupled results solid, uncoupled dashed.</p>\n{}{}{unit_section}{}{}<h2>Against speed</h2>\n{}{ride_section}{per_unit}{histories_section}",
        esc(&summary.name),
        summary.version,
        lift_off_text(summary),
        header(summary),
        peaks,
        super::comfort::comfort_table(study, results),
        report.figures(),
    );
    report.svgs.extend(unit_figures.svgs);
    report.svgs.extend(ride.svgs);
    report.svgs.extend(units.svgs);
    report.svgs.extend(later.svgs);
    report.html = page(&summary.name, &body);
    Ok(report)
}

/// From rest: each unit's peaks against the unit crossed, at the report speed, so that the
/// transient (and where its largest peak is) can be seen.
pub fn per_unit_charts(
    report: &mut Report,
    study: &Study,
    results: &[CaseResult],
    prefix: &str,
) -> Result<(), ReportError> {
    let at_speed: Vec<(&CaseResult, &Vec<crate::physics::response::Peaks>)> = results
        .iter()
        .filter(|r| r.speed_m_s == study.report_speed_m_s)
        .filter_map(|r| r.per_unit.as_ref().map(|u| (r, u)))
        .collect();
    if at_speed.is_empty() {
        return Ok(());
    }
    let v = num(m_s_to_kmh(study.report_speed_m_s));
    type Get = fn(&crate::physics::response::Peaks) -> Option<f64>;
    let charts: [(&str, &str, &str, f64, Get); 3] = [
        (
            "per_unit_secondary_acc.svg",
            "Peak secondary acceleration, unit by unit",
            "max |acceleration| (m/s²)",
            1.0,
            |p| p.secondary_acc_max_m_s2,
        ),
        (
            "per_unit_primary_acc.svg",
            "Peak primary acceleration, unit by unit",
            "max |acceleration| (m/s²)",
            1.0,
            |p| p.primary_acc_max_m_s2,
        ),
        (
            "per_unit_midspan_deflection.svg",
            "Peak midspan deflection, unit by unit",
            "deflection (mm)",
            1e3,
            |p| Some(p.midspan_deflection_max_m),
        ),
    ];
    for (file, title, unit, scale, get) in charts {
        let mut c = Chart::new(format!("{title} at {v} km/h"), "unit crossed", unit);
        for (r, units) in &at_speed {
            let pts: Vec<(f64, f64)> = units
                .iter()
                .enumerate()
                .filter_map(|(k, p)| get(p).map(|y| ((k + 1) as f64, y * scale)))
                .collect();
            if !pts.is_empty() {
                let (color, dashed) = style(r.coupling);
                c = c.series(coupling_name(r.coupling), pts, color, dashed);
            }
        }
        if !c.series.is_empty() {
            report.add(&format!("{prefix}{file}"), &c, "Each unit's peak as the vehicle crosses the line from rest; the headline value of the summary is the largest of them, and `peak_unit` names its unit.")?;
        }
    }
    Ok(())
}
