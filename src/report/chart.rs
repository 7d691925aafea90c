//! Line charts as SVG strings, with plotters' SVG backend (no native fonts: text is written as
//! SVG `<text>` and laid out by the viewer). Coordinates are integers, so the output is
//! compact and byte-for-byte deterministic.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::ReportError;

/// One curve.
#[derive(Clone, Debug)]
pub struct Series {
    /// The legend's label.
    pub label: String,
    /// (x, y) points.
    pub points: Vec<(f64, f64)>,
    /// Line colour.
    pub color: RGBColor,
    /// Dashed (uncoupled, reference) or solid.
    pub dashed: bool,
}

/// A horizontal reference line (a limit), drawn dotted and named in the legend.
#[derive(Clone, Debug)]
pub struct Limit {
    /// The legend's label.
    pub label: String,
    /// The value, in the y axis's unit.
    pub value: f64,
    /// Line colour.
    pub color: RGBColor,
}

/// A horizontal band (a range of the y axis with a meaning, such as a comfort band), shaded
/// and named in the legend.
#[derive(Clone, Debug)]
pub struct Band {
    /// The legend's label.
    pub label: String,
    /// Its lower and upper y values, in the y axis's unit.
    pub from: f64,
    /// Upper y value.
    pub to: f64,
    /// Fill colour (drawn at 15 % opacity).
    pub color: RGBColor,
}

/// A chart: title, axes with units, curves, limits. The legend is drawn beside the plot so it
/// never covers a curve.
#[derive(Clone, Debug)]
pub struct Chart {
    /// The title.
    pub title: String,
    /// The x axis's label, with its unit.
    pub x_label: String,
    /// The y axis's label, with its unit.
    pub y_label: String,
    /// The curves.
    pub series: Vec<Series>,
    /// The horizontal limit lines.
    pub limits: Vec<Limit>,
    /// Width, px.
    pub width: u32,
    /// Height, px.
    pub height: u32,
    /// Include zero on the y axis.
    pub y_from_zero: bool,
    /// Shaded horizontal bands.
    pub bands: Vec<Band>,
    /// Logarithmic x axis (positive x only).
    pub log_x: bool,
    /// Logarithmic y axis (positive y only).
    pub log_y: bool,
}

impl Chart {
    /// An empty chart with its title and axis labels.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Chart {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Vec::new(),
            limits: Vec::new(),
            width: 760,
            height: 420,
            y_from_zero: true,
            bands: Vec::new(),
            log_x: false,
            log_y: false,
        }
    }

    /// Adds a shaded band.
    pub fn band(mut self, label: impl Into<String>, from: f64, to: f64, color: RGBColor) -> Self {
        self.bands.push(Band {
            label: label.into(),
            from,
            to,
            color,
        });
        self
    }

    /// Logarithmic axes: x, y or both (points ≤ 0 on a log axis are left out).
    pub fn log_axes(mut self, x: bool, y: bool) -> Self {
        self.log_x = x;
        self.log_y = y;
        if y {
            self.y_from_zero = false;
        }
        self
    }

    /// The chart in drawing coordinates: log10 of the log axes' values.
    fn in_drawing_coordinates(&self) -> Chart {
        if !(self.log_x || self.log_y) {
            return self.clone();
        }
        let fx = |x: f64| if self.log_x { x.log10() } else { x };
        let fy = |y: f64| if self.log_y { y.log10() } else { y };
        let mut c = self.clone();
        for s in &mut c.series {
            s.points = s
                .points
                .iter()
                .filter(|p| (!self.log_x || p.0 > 0.0) && (!self.log_y || p.1 > 0.0))
                .map(|p| (fx(p.0), fy(p.1)))
                .collect();
        }
        c.limits.retain(|l| !self.log_y || l.value > 0.0);
        for l in &mut c.limits {
            l.value = fy(l.value);
        }
        for b in &mut c.bands {
            b.from = if self.log_y {
                b.from.max(1e-300).log10()
            } else {
                b.from
            };
            b.to = fy(b.to);
        }
        c
    }

    /// Adds a curve.
    pub fn series(
        mut self,
        label: impl Into<String>,
        points: Vec<(f64, f64)>,
        color: RGBColor,
        dashed: bool,
    ) -> Self {
        self.series.push(Series {
            label: label.into(),
            points,
            color,
            dashed,
        });
        self
    }

    /// Adds a limit line.
    pub fn limit(mut self, label: impl Into<String>, value: f64, color: RGBColor) -> Self {
        self.limits.push(Limit {
            label: label.into(),
            value,
            color,
        });
        self
    }

    /// A travel limit ±`mm`, drawn at both signs and named once in the legend.
    pub fn travel_limit(self, mm: f64) -> Self {
        self.limit(
            format!("travel limit ±{} mm", super::html::num(mm)),
            mm,
            palette::LIMIT,
        )
        .limit("", -mm, palette::LIMIT)
    }

    /// Lets the y axis run negative (no forced zero at the bottom).
    pub fn signed(mut self) -> Self {
        self.y_from_zero = false;
        self
    }
}

/// The palette: the same quantity keeps its colour across figures.
pub mod palette {
    use plotters::style::RGBColor;
    /// Coupled results.
    pub const COUPLED: RGBColor = RGBColor(0x1f, 0x5f, 0xbf);
    /// Uncoupled results.
    pub const UNCOUPLED: RGBColor = RGBColor(0xe0, 0x7b, 0x00);
    /// Limits.
    pub const LIMIT: RGBColor = RGBColor(0xc0, 0x1c, 0x28);
    /// The baseline design, and references.
    pub const BASELINE: RGBColor = RGBColor(0x55, 0x55, 0x55);
    /// The optimum design.
    pub const OPTIMUM: RGBColor = RGBColor(0x1a, 0x93, 0x3a);
    /// For families of curves (parameter values).
    pub const FAMILY: [RGBColor; 7] = [
        RGBColor(0x1f, 0x5f, 0xbf),
        RGBColor(0xe0, 0x7b, 0x00),
        RGBColor(0x1a, 0x93, 0x3a),
        RGBColor(0xc0, 0x1c, 0x28),
        RGBColor(0x7b, 0x3f, 0xa0),
        RGBColor(0x8c, 0x56, 0x4b),
        RGBColor(0x17, 0xa0, 0xb5),
    ];
}

fn nice_range(lo: f64, hi: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    if hi - lo <= 1e-300 {
        let pad = if lo.abs() > 0.0 { 0.1 * lo.abs() } else { 1.0 };
        return (lo - pad, hi + pad);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

/// Renders the chart to an SVG string.
pub fn render(chart: &Chart) -> Result<String, ReportError> {
    render_panels(std::slice::from_ref(chart))
}

/// Renders several charts stacked in one SVG (a figure's panels (a), (b), ...). The width and
/// height of the first chart apply to every panel.
pub fn render_panels(panels: &[Chart]) -> Result<String, ReportError> {
    let Some(first) = panels.first() else {
        return Ok(String::new());
    };
    let (w, h) = (first.width, first.height);
    let mut svg = String::new();
    {
        let root =
            SVGBackend::with_string(&mut svg, (w, h * panels.len() as u32)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        for (area, chart) in root.split_evenly((panels.len(), 1)).iter().zip(panels) {
            draw(area, chart, w)?;
        }
        root.present().map_err(err)?;
    }
    Ok(svg
        .replace(
            &format!("stroke-width=\"{DASHED_WIDTH}\""),
            "stroke-width=\"2\" stroke-dasharray=\"7,4\"",
        )
        .replace(
            &format!("stroke-width=\"{LIMIT_WIDTH}\""),
            "stroke-width=\"2\" stroke-dasharray=\"3,4\"",
        ))
}

/// Sentinel stroke widths for dashed curves and limit lines (no other element uses them).
const DASHED_WIDTH: u32 = 3;
const LIMIT_WIDTH: u32 = 4;

fn draw(
    root: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    chart: &Chart,
    width: u32,
) -> Result<(), ReportError> {
    let legend_width = legend_width(chart, width);
    let (plot_area, legend_area) = root.split_horizontally(width - legend_width);
    draw_plot(&plot_area, chart)?;
    draw_legend(&legend_area, chart, legend_width)
}

/// Width per character of a 13 px sans-serif label, px (an upper estimate: text is laid out
/// by the viewer).
const CHAR_PX: f64 = 7.0;
/// The legend's line sample and its gap before the label, px.
const SAMPLE_PX: u32 = 44;

/// The legend's width: 190 px, or wide enough for the longest label up to 42 % of the chart
/// (longer labels wrap), so that no label runs off the picture.
fn legend_width(chart: &Chart, width: u32) -> u32 {
    let longest = chart
        .series
        .iter()
        .map(|s| s.label.chars().count())
        .chain(chart.limits.iter().map(|l| l.label.chars().count()))
        .chain(chart.bands.iter().map(|b| b.label.chars().count()))
        .max()
        .unwrap_or(0);
    let wanted = SAMPLE_PX + (CHAR_PX * longest as f64).ceil() as u32;
    wanted.clamp(190, (0.42 * width as f64) as u32)
}

/// A label broken at spaces into lines of at most `chars` characters (a longer word stays
/// whole).
fn wrap(label: &str, chars: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in label.split(' ') {
        match lines.last_mut() {
            Some(line) if line.chars().count() + 1 + word.chars().count() <= chars => {
                line.push(' ');
                line.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    lines
}

/// The axis ranges: the data's, with zero on the y axis when the chart asks for it.
fn ranges(chart: &Chart) -> ((f64, f64), (f64, f64)) {
    let xs = chart
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.0));
    let (x0, x1) = xs
        .clone()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
    let ys = chart
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .chain(chart.limits.iter().map(|l| l.value))
        .filter(|y| y.is_finite());
    let (mut y0, y1) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
        (a.min(y), b.max(y))
    });
    if chart.y_from_zero && y0 > 0.0 {
        y0 = 0.0;
    }
    let (x0, x1) = if x1 > x0 {
        (x0, x1)
    } else {
        nice_range(x0, x1)
    };
    let (y0, y1) = nice_range(y0, y1);
    let y0 = if chart.y_from_zero && y0 < 0.0 && y0 > -0.051 * (y1 - y0) {
        0.0
    } else {
        y0
    };
    ((x0, x1), (y0, y1))
}

/// The axes, the limit lines and the curves.
fn draw_plot(
    plot_area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    original: &Chart,
) -> Result<(), ReportError> {
    let chart = &original.in_drawing_coordinates();
    let ((x0, x1), (y0, y1)) = ranges(chart);
    let x_tick = |v: f64| {
        if chart.log_x {
            log_tick(v)
        } else {
            tick(v, x1 - x0)
        }
    };
    let y_tick = |v: f64| {
        if chart.log_y {
            log_tick(v)
        } else {
            tick(v, y1 - y0)
        }
    };
    let mut c = ChartBuilder::on(plot_area)
        .caption(&chart.title, ("sans-serif", 17))
        .margin(12)
        .x_label_area_size(46)
        .y_label_area_size(72)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    c.configure_mesh()
        .x_desc(&chart.x_label)
        .y_desc(&chart.y_label)
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 14))
        .x_max_light_lines(1)
        .y_max_light_lines(1)
        .light_line_style(RGBColor(0xf2, 0xf2, 0xf2))
        .bold_line_style(RGBColor(0xd0, 0xd0, 0xd0))
        .x_labels(8)
        .y_labels(7)
        .y_label_formatter(&|v| y_tick(*v))
        .x_label_formatter(&|v| x_tick(*v))
        .draw()
        .map_err(err)?;
    for b in &chart.bands {
        let (lo, hi) = (b.from.max(y0), b.to.min(y1));
        if hi > lo {
            c.draw_series(std::iter::once(Rectangle::new(
                [(x0, lo), (x1, hi)],
                b.color.mix(0.15).filled(),
            )))
            .map_err(err)?;
        }
    }
    // Dashed lines are drawn as one polyline each with a sentinel stroke width, which
    // `render_panels` turns into an SVG dash pattern (plotters would write one element per
    // dash).
    for l in &chart.limits {
        let style = ShapeStyle {
            color: l.color.to_rgba(),
            filled: false,
            stroke_width: LIMIT_WIDTH,
        };
        c.draw_series(LineSeries::new(vec![(x0, l.value), (x1, l.value)], style))
            .map_err(err)?;
    }
    for s in &chart.series {
        let s = &Series {
            points: thin(&s.points, 600),
            ..s.clone()
        };
        let width = if s.dashed { DASHED_WIDTH } else { 2 };
        let style = ShapeStyle {
            color: s.color.to_rgba(),
            filled: false,
            stroke_width: width,
        };
        c.draw_series(LineSeries::new(s.points.clone(), style))
            .map_err(err)?;
        if s.points.len() < 4 {
            // A line through so few points is hard to see: mark them.
            let dot = ShapeStyle {
                stroke_width: 2,
                ..style
            };
            c.draw_series(s.points.iter().map(|p| Circle::new(*p, 4, dot.filled())))
                .map_err(err)?;
        }
    }
    Ok(())
}

/// The legend beside the plot: a line sample and the label, one row each.
fn draw_legend(
    legend_area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    chart: &Chart,
    legend_width: u32,
) -> Result<(), ReportError> {
    let chars = ((legend_width - SAMPLE_PX) as f64 / CHAR_PX).floor() as usize;
    let entries: Vec<(&str, RGBColor, u8)> = chart
        .series
        .iter()
        .map(|s| (s.label.as_str(), s.color, if s.dashed { 1 } else { 0 }))
        .chain(chart.limits.iter().map(|l| (l.label.as_str(), l.color, 2)))
        .chain(chart.bands.iter().map(|b| (b.label.as_str(), b.color, 3)))
        // An unlabelled line (the second of a ± pair) shares the legend entry of the first.
        .filter(|(label, _, _)| !label.is_empty())
        .collect();
    let text =
        TextStyle::from(("sans-serif", 13).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    let mut y = 50;
    for (label, color, kind) in &entries {
        let style = ShapeStyle {
            color: color.to_rgba(),
            filled: false,
            stroke_width: 2,
        };
        if *kind == 3 {
            legend_area
                .draw(&Rectangle::new(
                    [(4, y - 6), (34, y + 6)],
                    color.mix(0.3).filled(),
                ))
                .map_err(err)?;
        }
        let pts = match kind {
            3 => vec![],
            0 => vec![vec![(4, y), (34, y)]],
            1 => vec![vec![(4, y), (15, y)], vec![(22, y), (34, y)]],
            _ => vec![
                vec![(4, y), (9, y)],
                vec![(14, y), (19, y)],
                vec![(24, y), (29, y)],
            ],
        };
        for p in pts {
            legend_area.draw(&PathElement::new(p, style)).map_err(err)?;
        }
        for line in wrap(label, chars) {
            legend_area
                .draw(&Text::new(line, (40, y), text.clone()))
                .map_err(err)?;
            y += 16;
        }
        y += 6;
    }
    Ok(())
}

/// At most two points per bin of `bins` equal x-intervals (each bin's smallest and largest
/// value, in order), so that long time histories stay small without losing their peaks: at
/// the plot's resolution the picture is the same.
pub fn thin(points: &[(f64, f64)], bins: usize) -> Vec<(f64, f64)> {
    if points.len() <= 2 * bins {
        return points.to_vec();
    }
    let (x0, x1) = (points[0].0, points[points.len() - 1].0);
    let width = (x1 - x0) / bins as f64;
    if width.is_nan() || width <= 0.0 {
        return points.to_vec();
    }
    let mut out = Vec::with_capacity(2 * bins + 2);
    let mut i = 0;
    while i < points.len() {
        let bin = ((points[i].0 - x0) / width).floor();
        let (mut lo, mut hi) = (i, i);
        let mut j = i;
        while j < points.len() && ((points[j].0 - x0) / width).floor() == bin {
            if points[j].1 < points[lo].1 {
                lo = j;
            }
            if points[j].1 > points[hi].1 {
                hi = j;
            }
            j += 1;
        }
        let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push(points[a]);
        if b != a {
            out.push(points[b]);
        }
        i = j;
    }
    out
}

/// Tick labels: few significant digits, no trailing noise.
/// A tick label. A value within 1e-9 of the axis's span from zero is zero: plotters places
/// ticks by summing steps, and a label "−2.8e-17" where the axis crosses zero says nothing
/// true.
fn tick(v: f64, span: f64) -> String {
    if v == 0.0 || v.abs() <= 1e-9 * span.abs() {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        return format!("{v:.1e}");
    }
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// A tick label of a log axis at log10 value `v`: the value to two significant figures (the
/// ticks fall between decades, where more digits say nothing).
fn log_tick(v: f64) -> String {
    let x = 10f64.powf(v);
    let digits = (1 - x.log10().floor() as i32).max(0) as usize;
    if (1e-3..1e5).contains(&x) {
        let s = format!("{:.*}", digits, x);
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        };
        // Two significant figures above 100 as well.
        match s.parse::<f64>() {
            Ok(y) if y >= 100.0 => {
                let p = 10f64.powi(y.log10().floor() as i32 - 1);
                format!("{}", (y / p).round() * p)
            }
            _ => s,
        }
    } else {
        format!("{x:.1e}")
    }
}

fn err<E: std::fmt::Debug>(e: E) -> ReportError {
    ReportError::Plot(format!("{e:?}"))
}
