//! The pieces every report page is made of: the report itself (named SVGs and the page), the
//! speed axis, the style of each coupling, peak-against-speed curves, and the words for what
//! a regime's results run over.

use crate::io::output::coupling_name;
use crate::physics::crossing::Coupling;
use crate::study::{CaseResult, Regime, Study};
use crate::units::m_s_to_kmh;

use super::ReportError;
use super::chart::{Chart, palette, render};
use super::html::figure;

/// The report: named SVGs (also written as files) and the HTML page that inlines them.
pub struct Report {
    /// (file name, SVG, caption) of every chart.
    pub svgs: Vec<(String, String, String)>,
    /// The page.
    pub html: String,
}

impl Report {
    /// An empty report.
    pub fn new() -> Self {
        Report {
            svgs: Vec::new(),
            html: String::new(),
        }
    }

    /// Renders a chart and keeps it with its caption.
    pub fn add(&mut self, file: &str, chart: &Chart, caption: &str) -> Result<(), ReportError> {
        self.svgs
            .push((file.to_string(), render(chart)?, caption.to_string()));
        Ok(())
    }

    /// Every chart as an HTML figure.
    pub fn figures(&self) -> String {
        self.svgs
            .iter()
            .map(|(_, svg, cap)| figure(svg, cap))
            .collect()
    }
}

impl Default for Report {
    fn default() -> Self {
        Self::new()
    }
}

pub(super) fn style(c: Option<Coupling>) -> (plotters::style::RGBColor, bool) {
    match c {
        Some(Coupling::Uncoupled) => (palette::UNCOUPLED, true),
        _ => (palette::COUPLED, false),
    }
}

/// Speed axis: km/h for physical problems, v/v_c for dimensionless ones.
pub struct SpeedAxis {
    /// The axis label.
    pub label: &'static str,
    /// Factor from m/s to the axis unit.
    pub scale: f64,
}

impl SpeedAxis {
    /// The axis a study's speeds are plotted on.
    pub fn of(study: &Study) -> Self {
        // A rigid guideway has no v_c; the reader refuses a ratio axis there, and km/h is the
        // only axis that means anything.
        match study.system.guideway.critical_speed_m_s() {
            Some(v_c) if study.speed_ratio_axis => SpeedAxis {
                label: "speed ratio v/v_c",
                scale: 1.0 / v_c,
            },
            _ => SpeedAxis {
                label: "speed (km/h)",
                scale: m_s_to_kmh(1.0),
            },
        }
    }
}

/// Peak-against-speed curves of one quantity, one per coupling.
pub fn peak_curves(
    chart: Chart,
    results: &[CaseResult],
    axis: &SpeedAxis,
    name: &str,
    value: impl Fn(&CaseResult) -> Option<f64>,
) -> Chart {
    styled_peak_curves(chart, results, axis, name, &value, &style)
}

/// Peak-against-speed curves of one quantity, one per coupling, each drawn in the colour and
/// dash `style` gives its coupling. `None` is a rigid guideway's or a moving force's, which
/// have no coupling; its curve carries the bare name.
pub(super) fn styled_peak_curves(
    mut chart: Chart,
    results: &[CaseResult],
    axis: &SpeedAxis,
    name: &str,
    value: &dyn Fn(&CaseResult) -> Option<f64>,
    style: &dyn Fn(Option<Coupling>) -> (plotters::style::RGBColor, bool),
) -> Chart {
    for coupling in [Some(Coupling::Coupled), Some(Coupling::Uncoupled), None] {
        let pts: Vec<(f64, f64)> = results
            .iter()
            .filter(|r| r.coupling == coupling)
            .filter_map(|r| value(r).map(|v| (r.speed_m_s * axis.scale, v)))
            .collect();
        if !pts.is_empty() {
            let (color, dashed) = style(coupling);
            let label = if coupling.is_some() {
                format!("{name}, {}", coupling_name(coupling))
            } else {
                name.to_string()
            };
            chart = chart.series(label, pts, color, dashed);
        }
    }
    chart
}

/// What a case's peaks and histories run over, in words, by regime.
pub fn crossing_phrase(regime: Regime) -> &'static str {
    match regime {
        Regime::Steady => "the steady crossing",
        Regime::FromRest { .. } => "the run from rest",
        Regime::Line { .. } => "the line run",
        Regime::Spectral => "the stationary ride",
    }
}
