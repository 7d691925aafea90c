//! The ride-comfort part of a report: a_w and Wz against speed with their scales, the r.m.s.
//! values, the cabin acceleration's spectrum with the weightings, the distribution of a line
//! run's peaks over its realisations, and the strokes through a vertical curve.

use crate::signal::weighting::{WK, sperling_b};
use crate::signal::{LineSpectrum, series::percentile};
use crate::study::{CaseResult, Quantity, Study};
use crate::units::m_s_to_kmh;

use super::ReportError;
use super::chart::{Chart, palette};
use super::figures::{Report, SpeedAxis, peak_curves};
use super::html::{num, opt, table};

/// ISO 2631-1:1997 Annex C's comfort reactions in public transport, as shaded bands of the
/// a_w axis. The standard's bands overlap; each is shaded from its lower limit to the next
/// band's lower limit.
const ISO_BANDS: &[(f64, f64, &str)] = &[
    (0.0, 0.315, "ISO 2631-1: not uncomfortable (< 0.315)"),
    (0.315, 0.5, "a little uncomfortable (0.315-0.63)"),
    (0.5, 0.8, "fairly uncomfortable (0.5-1)"),
    (0.8, 1.25, "uncomfortable (0.8-1.6)"),
    (1.25, 2.0, "very uncomfortable (1.25-2.5)"),
    (2.0, 100.0, "extremely uncomfortable (> 2)"),
];

/// Sperling's perception scale for Wz (Urban Rail Transit 2015, Table 4), as reference lines.
const SPERLING_SCALE: &[(f64, &str)] = &[
    (2.0, "Wz 2: clearly noticeable"),
    (2.5, "Wz 2.5: more pronounced, not unpleasant"),
    (3.0, "Wz 3: strong, irregular, still tolerable"),
    (3.5, "Wz 3.5: extremely irregular, unpleasant"),
];

/// Curves of a quantity against speed, plus its 95th percentile over realisations (dashed)
/// where the cases have them.
fn with_p95(
    chart: Chart,
    study: &Study,
    results: &[CaseResult],
    axis: &SpeedAxis,
    q: Quantity,
    p95: Option<Quantity>,
    scale: f64,
) -> Chart {
    let sys = &study.system;
    let mean_label = if results.iter().any(|r| r.spread.is_some()) {
        "mean"
    } else {
        q.name()
    };
    let mut c = peak_curves(chart, results, axis, mean_label, |r| {
        q.value(&r.view(sys)).map(|v| v * scale)
    });
    if let Some(p) = p95
        && results.iter().any(|r| r.spread.is_some())
    {
        let pts: Vec<(f64, f64)> = results
            .iter()
            .filter_map(|r| {
                p.value(&r.view(sys))
                    .map(|v| (r.speed_m_s * axis.scale, v * scale))
            })
            .collect();
        c = c.series(
            "95th percentile of the realisations",
            pts,
            palette::FAMILY[4],
            true,
        );
    }
    c
}

/// The comfort charts against speed (every regime with a suspension).
pub fn comfort_charts(
    report: &mut Report,
    study: &Study,
    results: &[CaseResult],
    prefix: &str,
) -> Result<(), ReportError> {
    let sys = &study.system;
    if !results
        .iter()
        .any(|r| Quantity::ComfortWkRms.value(&r.view(sys)).is_some())
    {
        return Ok(());
    }
    let axis = SpeedAxis::of(study);
    let mut c = with_p95(
        Chart::new(
            "Ride comfort: a_w (ISO 2631-1, Wk)",
            axis.label,
            "a_w (m/s²)",
        ),
        study,
        results,
        &axis,
        Quantity::ComfortWkRms,
        Some(Quantity::ComfortWkRmsP95),
        1.0,
    );
    let top = c
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .fold(0.0f64, f64::max);
    for (i, &(lo, hi, label)) in ISO_BANDS.iter().enumerate() {
        if lo <= top * 1.05 {
            c = c.band(
                label,
                lo,
                hi,
                palette::FAMILY[(i + 2) % palette::FAMILY.len()],
            );
        }
    }
    report.add(&format!("{prefix}comfort_wk_vs_speed.svg"), &c, "The Wk-weighted r.m.s. cabin acceleration a_w against speed, on the comfort reactions of ISO 2631-1:1997 Annex C (its bands overlap; each is shaded from its lower limit).")?;

    let mut c = with_p95(
        Chart::new("Sperling ride index Wz", axis.label, "Wz"),
        study,
        results,
        &axis,
        Quantity::SperlingWz,
        Some(Quantity::SperlingWzP95),
        1.0,
    );
    for (i, &(v, label)) in SPERLING_SCALE.iter().enumerate() {
        c = c.limit(label, v, palette::FAMILY[(i + 3) % palette::FAMILY.len()]);
    }
    report.add(&format!("{prefix}sperling_vs_speed.svg"), &c, "Sperling's vertical ride index Wz = 4.42 a_B^0.3 from the B-weighted r.m.s. cabin acceleration, with the perception scale.")?;

    let c = with_p95(
        Chart::new("r.m.s. cabin acceleration", axis.label, "r.m.s. (m/s²)"),
        study,
        results,
        &axis,
        Quantity::SecondaryAccRms,
        Some(Quantity::SecondaryAccRmsP95),
        1.0,
    );
    report.add(
        &format!("{prefix}secondary_acc_rms_vs_speed.svg"),
        &c,
        "Unweighted r.m.s. cabin acceleration against speed.",
    )?;
    if results
        .iter()
        .any(|r| Quantity::SecondaryStrokeRms.value(&r.view(sys)).is_some())
    {
        let c = with_p95(
            Chart::new(
                "r.m.s. secondary stroke",
                axis.label,
                "r.m.s. y_s − y_p (mm)",
            ),
            study,
            results,
            &axis,
            Quantity::SecondaryStrokeRms,
            Some(Quantity::SecondaryStrokeRmsP95),
            1e3,
        );
        report.add(
            &format!("{prefix}secondary_stroke_rms_vs_speed.svg"),
            &c,
            "r.m.s. secondary (cabin suspension) stroke against speed.",
        )?;
    }
    Ok(())
}

/// Mean-square lines gathered into twelfth-octave bands and divided by the band's width: a
/// one-sided density, (unit)²/Hz, for plotting (the r.m.s. values use the lines themselves).
fn density(lines: &LineSpectrum, gain: impl Fn(f64) -> f64) -> Vec<(f64, f64)> {
    let (f_lo, f_hi) = (0.05f64, 100.0f64);
    let per_octave = 12.0;
    let bands = ((f_hi / f_lo).log2() * per_octave).ceil() as usize;
    let mut acc = vec![0.0; bands];
    for (&f, &ms) in lines.f_hz.iter().zip(&lines.mean_square) {
        if f < f_lo || f >= f_hi {
            continue;
        }
        let b = (((f / f_lo).log2() * per_octave).floor() as usize).min(bands - 1);
        acc[b] += gain(f).powi(2) * ms;
    }
    acc.iter()
        .enumerate()
        .filter(|(_, ms)| **ms > 0.0)
        .map(|(b, ms)| {
            let lo = f_lo * 2f64.powf(b as f64 / per_octave);
            let hi = lo * 2f64.powf(1.0 / per_octave);
            ((lo * hi).sqrt(), ms / (hi - lo))
        })
        .collect()
}

/// The cabin acceleration's spectrum at the report speed, unweighted and Wk- and B-weighted,
/// with the weightings themselves in a second panel.
pub fn spectrum_charts(
    report: &mut Report,
    cases: &[CaseResult],
    prefix: &str,
) -> Result<(), ReportError> {
    let Some((case, lines)) = cases
        .iter()
        .find_map(|c| c.acc_spectrum.as_ref().map(|s| (c, s)))
    else {
        return Ok(());
    };
    let v = num(m_s_to_kmh(case.speed_m_s));
    let c = Chart::new(
        format!("Cabin acceleration spectrum at {v} km/h"),
        "frequency (Hz)",
        "density ((m/s²)²/Hz)",
    )
    .log_axes(true, true)
    .series(
        "unweighted",
        density(lines, |_| 1.0),
        palette::BASELINE,
        false,
    )
    .series(
        "Wk-weighted (a_w)",
        density(lines, |f| WK.magnitude(f)),
        palette::COUPLED,
        false,
    )
    .series(
        "B-weighted (Wz)",
        density(lines, sperling_b),
        palette::UNCOUPLED,
        true,
    );
    let freqs: Vec<f64> = (0..=200)
        .map(|i| 0.05 * (2000f64).powf(i as f64 / 200.0))
        .collect();
    let w = Chart::new("The weightings", "frequency (Hz)", "gain")
        .log_axes(true, false)
        .series(
            "|Wk| (ISO 2631-1)",
            freqs.iter().map(|&f| (f, WK.magnitude(f))).collect(),
            palette::COUPLED,
            false,
        )
        .series(
            "B (Sperling)",
            freqs.iter().map(|&f| (f, sperling_b(f))).collect(),
            palette::UNCOUPLED,
            true,
        );
    report.add(&format!("{prefix}cabin_spectrum.svg"), &c, "The cabin acceleration's one-sided spectral density at the report speed (twelfth-octave bands of the exact mean-square lines, or of a run's periodogram), unweighted and after the comfort weightings; the r.m.s. values are computed from the lines, not from this picture.")?;
    report.add(
        &format!("{prefix}weightings.svg"),
        &w,
        "The weightings applied: ISO 2631-1 Wk (a_w) and Sperling's B (Wz).",
    )
}

/// For a line run: each realisation's peak at the report speed, sorted (the empirical
/// distribution), with the mean and the 95th percentile.
pub fn peak_distribution_chart(
    report: &mut Report,
    study: &Study,
    results: &[CaseResult],
    prefix: &str,
) -> Result<(), ReportError> {
    let at: Vec<&CaseResult> = results
        .iter()
        .filter(|r| r.speed_m_s == study.report_speed_m_s && r.spread.is_some())
        .collect();
    let Some(first) = at.first() else {
        return Ok(());
    };
    for (q, file, title, scale, unit) in [
        (
            Quantity::SecondaryAccMax,
            "peak_distribution_secondary_acc.svg",
            "Peak cabin acceleration over the realisations",
            1.0,
            "max |acceleration| (m/s²)",
        ),
        (
            Quantity::SecondaryStrokeMax,
            "peak_distribution_secondary_stroke.svg",
            "Peak secondary stroke over the realisations",
            1e3,
            "max |y_s − y_p| (mm)",
        ),
    ] {
        let Some(values) = first.spread.as_ref().and_then(|s| s.get(&q)) else {
            continue;
        };
        let mut v: Vec<f64> = values.iter().map(|x| x * scale).collect();
        v.sort_by(f64::total_cmp);
        let n = v.len() as f64;
        let pts: Vec<(f64, f64)> = v
            .iter()
            .enumerate()
            .map(|(i, x)| ((i as f64 + 0.5) / n, *x))
            .collect();
        let mean = v.iter().sum::<f64>() / n;
        let p95 = percentile(&v, 95.0).unwrap_or(mean);
        let c = Chart::new(
            format!(
                "{title} at {} km/h",
                num(m_s_to_kmh(study.report_speed_m_s))
            ),
            "fraction of realisations below",
            unit,
        )
        .series("realisations, sorted", pts, palette::COUPLED, false)
        .limit(format!("mean {}", num(mean)), mean, palette::BASELINE)
        .limit(format!("95th percentile {}", num(p95)), p95, palette::LIMIT);
        report.add(&format!("{prefix}{file}"), &c, "Each realisation of the roughness gives its own peak: their sorted values (the empirical distribution), the mean (the summary's plain key) and the 95th percentile (its _p95 key).")?;
    }
    Ok(())
}

/// For a line run through vertical curves: the strokes along the line at the report speed,
/// with the settled (quasi-static) strokes of the tightest curve and the travel limit.
pub fn curve_stroke_chart(
    report: &mut Report,
    study: &Study,
    cases: &[CaseResult],
    travel_limit_m: Option<f64>,
    prefix: &str,
) -> Result<(), ReportError> {
    if study.system.alignment.is_none() {
        return Ok(());
    }
    let Some(case) = cases.iter().find(|c| c.record.is_some()) else {
        return Ok(());
    };
    let r = case.record.as_ref().expect("found with a record");
    let v = case.speed_m_s;
    let x: Vec<f64> = (0..r.len()).map(|k| v * k as f64 * r.dt_s).collect();
    let pts =
        |y: &[f64]| -> Vec<(f64, f64)> { x.iter().zip(y).map(|(x, y)| (*x, y * 1e3)).collect() };
    let view = case.view(&study.system);
    let mut c = Chart::new(
        format!("Strokes along the line at {} km/h", num(m_s_to_kmh(v))),
        "position along the line (m)",
        "stroke (mm)",
    )
    .signed()
    .series(
        "secondary y_s − y_p",
        pts(&r.secondary_stroke_m),
        palette::COUPLED,
        false,
    )
    .series(
        "gap change y_p + u",
        pts(&r.primary_stroke_m),
        palette::UNCOUPLED,
        true,
    );
    // The settled strokes carry the sign the run itself has at the tightest curve's end
    // (a sag and a crest load the suspension in opposite senses).
    let end_index = study
        .system
        .alignment
        .as_ref()
        .and_then(|a| a.tightest())
        .map(|c| ((c.start_m + c.length_m) / (v * r.dt_s)) as usize)
        .unwrap_or(0)
        .min(r.len().saturating_sub(1));
    for (q, label, run) in [
        (
            Quantity::SecondaryStrokeQuasiStatic,
            "secondary, settled in the curve",
            &r.secondary_stroke_m,
        ),
        (
            Quantity::PrimaryStrokeQuasiStatic,
            "gap, settled in the curve",
            &r.primary_stroke_m,
        ),
    ] {
        if let Some(s) = q.direct(&view) {
            let sign = run.get(end_index).map_or(1.0, |x| x.signum());
            let s_mm = sign * s * 1e3;
            c = c.limit(
                format!("{label}: {} mm", num(s_mm)),
                s_mm,
                palette::BASELINE,
            );
        }
    }
    if let Some(limit) = travel_limit_m {
        c = c.travel_limit(limit * 1e3);
    }
    report.add(&format!("{prefix}curve_strokes.svg"), &c, "The secondary stroke and the gap change along the line (realisation 0 of the roughness, if any), with the strokes the tightest vertical curve imposes once settled, m v²/(R k), so that the dynamic overshoot shows.")
}

/// The comfort values at the report speed, one row per coupling.
pub fn comfort_table(study: &Study, results: &[CaseResult]) -> String {
    let sys = &study.system;
    let rows: Vec<Vec<String>> = results
        .iter()
        .filter(|r| r.speed_m_s == study.report_speed_m_s)
        .filter(|r| Quantity::ComfortWkRms.value(&r.view(sys)).is_some())
        .map(|r| {
            let view = r.view(sys);
            let q = |q: Quantity| q.value(&view);
            let mm = |x: Option<f64>| x.map(|v| v * 1e3);
            vec![
                crate::io::output::coupling_name(r.coupling).to_string(),
                opt(q(Quantity::ComfortWkRms)),
                q(Quantity::ComfortWkRms)
                    .map(crate::signal::weighting::iso_comfort_band)
                    .unwrap_or("–")
                    .to_string(),
                opt(q(Quantity::SperlingWz)),
                opt(q(Quantity::SecondaryAccRms)),
                opt(mm(q(Quantity::SecondaryStrokeRms))),
                opt(mm(q(Quantity::PrimaryStrokeRms))),
                opt(q(Quantity::ComfortWbP95)),
                opt(q(Quantity::MotionSicknessWfRms)),
                opt(q(Quantity::MotionSicknessDose)),
            ]
        })
        .collect();
    if rows.is_empty() {
        return String::new();
    }
    format!(
        "<h2>Ride comfort at {} km/h</h2>\n{}",
        num(m_s_to_kmh(study.report_speed_m_s)),
        table(
            &[
                "coupling",
                "a_w (m/s²)",
                "ISO 2631-1 comfort",
                "Wz",
                "r.m.s. cabin (m/s²)",
                "r.m.s. secondary stroke (mm)",
                "r.m.s. gap change (mm)",
                "EN 12299 Wb 5-s P95 (m/s²)",
                "Wf r.m.s. (m/s²)",
                "sickness dose (m/s^1.5)",
            ],
            &rows
        )
    )
}
