//! The guideway unit and what crosses it, drawn to scale: a chain's mode shapes and supports,
//! and a train's loads along the unit.

use super::ReportError;
use super::chart::{Chart, palette};
use super::figures::Report;
use crate::Vehicle;
use crate::io::output::coupling_name;
use crate::physics::response::History;
use crate::study::{CaseResult, Study};

/// The modes drawn (the lowest; the rest are in `derived.guideway_frequencies_hz`).
const MODES_DRAWN: usize = 6;

/// The chain's mode shapes and, for a train, the train to scale on the unit. Only for a span
/// chain or a train (the analytic layouts' shapes are the report's Eqs. 9-10).
pub fn guideway_charts(
    report: &mut Report,
    study: &Study,
    prefix: &str,
) -> Result<(), ReportError> {
    let g = &study.system.guideway;
    if !g.is_flexible() {
        return Ok(());
    }
    let basis = g.modal_basis()?;
    let unit = basis.unit_length_m();
    let supports: Vec<f64> = std::iter::once(0.0)
        .chain(basis.span_bounds_m().iter().map(|b| b.1))
        .collect();
    if g.chain().is_some() {
        let mut c = Chart::new(
            "Mode shapes of the unit",
            "x along the unit (m)",
            "ψ_n / max |ψ_n|",
        )
        .signed();
        let mut psi = vec![0.0; basis.len()];
        let points = 400;
        let samples: Vec<(f64, Vec<f64>)> = (0..=points)
            .map(|i| {
                let x = unit * i as f64 / points as f64;
                basis.shapes_at(x, &mut psi);
                (x, psi.clone())
            })
            .collect();
        for (j, m) in basis.modes.iter().enumerate().take(MODES_DRAWN) {
            let peak = samples.iter().fold(0.0f64, |a, (_, p)| a.max(p[j].abs()));
            let f = m.omega_rad_s / (2.0 * std::f64::consts::PI);
            c = c.series(
                format!("mode {}: {f:.2} Hz", j + 1),
                samples.iter().map(|(x, p)| (*x, p[j] / peak)).collect(),
                palette::FAMILY[j % palette::FAMILY.len()],
                j >= palette::FAMILY.len(),
            );
        }
        c = with_supports(c, &supports, 1.0);
        report.add(
            &format!("{prefix}guideway_modes.svg"),
            &c,
            &format!(
                "The lowest {} of the unit's {} finite-element modes, each scaled to its largest \
                 value; the ticks at 0 are the supports ({}).",
                basis.len().min(MODES_DRAWN),
                basis.len(),
                support_list(&supports)
            ),
        )?;
    }
    let train = match &study.system.vehicle {
        Vehicle::ForceTrain(t) => Some(t.clone()),
        // A maglev train's frames drawn by their static loads, each over its magnet.
        Vehicle::MaglevTrain(m) => Some(m.static_force_train()),
        _ => None,
    };
    if let Some(t) = &train {
        report.add(
            &format!("{prefix}train_on_the_unit.svg"),
            &train_chart(t, unit, &supports),
            "The train to scale on the unit, its first load's front at the unit's far end: the \
             load along the line (spread loads in kN/m; point forces as spikes in kN).",
        )?;
    }
    Ok(())
}

/// The deflection envelope along the unit for each coupling's history: the largest deflection
/// (solid) and the smallest (dashed, an uplift where below zero) at every station.
pub fn envelope_chart(
    report: &mut Report,
    study: &Study,
    hist: &[(&CaseResult, &History)],
    title: String,
    prefix: &str,
) -> Result<(), ReportError> {
    let basis = study.system.guideway.modal_basis()?;
    let supports: Vec<f64> = std::iter::once(0.0)
        .chain(basis.span_bounds_m().iter().map(|b| b.1))
        .collect();
    let spans = basis.span_bounds_m().len().max(1);
    let per_span = hist
        .first()
        .map_or(0, |(_, h)| h.envelope.x_m.len().saturating_sub(1) / spans);
    let mut c = Chart::new(title, "x along the unit (m)", "deflection (mm)").signed();
    let mut top = 0.0f64;
    for (k, (case, h)) in hist.iter().enumerate() {
        let e = &h.envelope;
        let color = palette::FAMILY[(2 * k) % palette::FAMILY.len()];
        let pts = |w: &[f64]| -> Vec<(f64, f64)> {
            e.x_m.iter().zip(w).map(|(&x, &w)| (x, w * 1e3)).collect()
        };
        top = e.max_m.iter().fold(top, |a, &w| a.max(w * 1e3));
        // One history (a train, or one coupling) needs no coupling in its legend.
        let name = if hist.len() > 1 {
            format!(", {}", coupling_name(case.coupling))
        } else {
            String::new()
        };
        c = c
            .series(format!("largest{name}"), pts(&e.max_m), color, false)
            .series(format!("smallest{name}"), pts(&e.min_m), color, true);
    }
    report.add(
        &format!("{prefix}deflection_envelope.svg"),
        &with_supports(c, &supports, top),
        &format!(
            "The deflection envelope along the whole unit: at each station (every 1/{} of a \
             span), the largest and the smallest deflection over the same samples as the \
             midspan histories (downward positive; below zero the girder lifts). The ticks \
             are the supports ({}).",
            per_span,
            support_list(&supports)
        ),
    )
}

/// The train's loads along x with its front at the unit's end, and the unit with its supports.
fn train_chart(t: &crate::physics::vehicle::ForceTrain, unit: f64, supports: &[f64]) -> Chart {
    let spread = t.load_length_m > 0.0;
    let unit_label = if spread { "load (kN/m)" } else { "force (kN)" };
    let mut c = Chart::new(
        "The train on the unit, to scale",
        "x along the line (m)",
        unit_label,
    );
    let scale = 1e-3;
    let mut top = 0.0f64;
    for (k, (&f, &a)) in t.forces_n.iter().zip(&t.offsets_m).enumerate() {
        let front = unit - a;
        let (pts, height) = if spread {
            let q = f / t.load_length_m * scale;
            let rear = front - t.load_length_m;
            (vec![(rear, 0.0), (rear, q), (front, q), (front, 0.0)], q)
        } else {
            (vec![(front, 0.0), (front, f * scale)], f * scale)
        };
        top = top.max(height);
        c = c.series(
            if k == 0 { "the train" } else { "" },
            pts,
            palette::FAMILY[0],
            false,
        );
    }
    c = c.series(
        "the unit",
        vec![(0.0, 0.0), (unit, 0.0)],
        palette::FAMILY[1],
        false,
    );
    with_supports(c, supports, top)
}

/// Ticks below the axis at the supports, unlabelled.
fn with_supports(mut c: Chart, supports: &[f64], height: f64) -> Chart {
    for &x in supports {
        c = c.series(
            "",
            vec![(x, 0.0), (x, -0.12 * height)],
            palette::BASELINE,
            false,
        );
    }
    c
}

fn support_list(supports: &[f64]) -> String {
    supports
        .iter()
        .map(|x| format!("{x:.3} m"))
        .collect::<Vec<_>>()
        .join(", ")
}
