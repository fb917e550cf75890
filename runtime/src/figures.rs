//! SVG figures of a run, drawn with plotters: tracking error per joint (the
//! paper's Fig. 4) and chamber pressures against the offside set-point `p_c`
//! (Fig. 5).
//!
//! **No fonts are needed, at build or run time.** plotters is built without
//! its default `ttf` feature (which pulls font-kit and the system's
//! fontconfig) and without `ab_glyph` (which needs a font file registered at
//! run time), so it uses its built-in *naive* font backend: text extents are
//! estimated from the character count (0.7 em per character), which only
//! serves the layout of axis labels. The SVG backend writes every label as an
//! SVG `<text>` element with `font-family="sans-serif"`, and the program that
//! displays the SVG (browser, Inkscape, a LaTeX converter) picks its own font.
//! Nothing is rasterized here, so a fresh machine with no fonts installed
//! renders the same bytes. Label areas are sized explicitly so the crude
//! estimate does not matter.
//!
//! Long traces are thinned before drawing by keeping the minimum and maximum
//! of each of [`MAX_POINTS`]`/2` time buckets, in time order, so peaks (e_max)
//! stay visible and the files stay small.

use std::fmt;

use plotters::coord::Shift;
use plotters::prelude::*;

/// Most points drawn per trace; longer traces are thinned (min/max per bucket).
pub const MAX_POINTS: usize = 2000;

/// Width of a figure, px.
const WIDTH: u32 = 900;
/// Height of one subplot, px.
const PANEL_HEIGHT: u32 = 230;

/// One time series to draw.
#[derive(Debug, Clone, Copy)]
pub struct Trace<'a> {
    /// Legend label (e.g. the controller's name).
    pub label: &'a str,
    /// Sample times, s.
    pub time: &'a [f64],
    /// Values, SI (rad, m or Pa); as long as `time`.
    pub values: &'a [f64],
}

/// One subplot of the tracking-error figure.
#[derive(Debug, Clone)]
pub struct ErrorPanel<'a> {
    /// Joint name, used in the axis label.
    pub joint: &'a str,
    /// True for a prismatic joint (error in m or mm), false for revolute (rad).
    pub prismatic: bool,
    /// The error traces `e1 = q − q_d`, SI; several to compare controllers.
    pub traces: Vec<Trace<'a>>,
}

/// One subplot of the pressure figure: one cylinder.
#[derive(Debug, Clone, Copy)]
pub struct PressurePanel<'a> {
    /// Cylinder or joint name.
    pub cylinder: &'a str,
    /// Sample times, s.
    pub time: &'a [f64],
    /// Head-chamber pressure, Pa.
    pub p_head: &'a [f64],
    /// Rod-chamber pressure, Pa.
    pub p_rod: &'a [f64],
    /// Offside pressure set-point, Pa (drawn as a horizontal line).
    pub p_c: f64,
}

/// Scale of the tracking-error axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ErrorScale {
    /// rad (or m for prismatic joints).
    Base,
    /// mrad (or mm).
    #[default]
    Milli,
}

/// A figure could not be drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureError(pub String);

impl fmt::Display for FigureError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "figure: {}", self.0)
    }
}

impl std::error::Error for FigureError {}

fn fail<E: fmt::Debug>(e: E) -> FigureError {
    FigureError(format!("{e:?}"))
}

/// Colours of successive traces: blue, red, green, orange, purple, grey.
pub const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(127, 127, 127),
];

/// Colour of the `p_c` line (dark grey, distinct from the black axes).
pub const PC_COLOR: RGBColor = RGBColor(64, 64, 64);

/// The finite points of a trace, thinned to at most `max_points` by keeping
/// each bucket's minimum and maximum in time order.
pub fn thin(time: &[f64], values: &[f64], max_points: usize) -> Vec<(f64, f64)> {
    let pts: Vec<(f64, f64)> = time
        .iter()
        .zip(values)
        .map(|(&t, &v)| (t, v))
        .filter(|(t, v)| t.is_finite() && v.is_finite())
        .collect();
    let buckets = (max_points / 2).max(1);
    if pts.len() <= max_points.max(2) {
        return pts;
    }
    let mut out = Vec::with_capacity(2 * buckets);
    let per = pts.len().div_ceil(buckets);
    for chunk in pts.chunks(per) {
        let (mut lo, mut hi) = (0, 0);
        for (i, p) in chunk.iter().enumerate() {
            if p.1 < chunk[lo].1 {
                lo = i;
            }
            if p.1 > chunk[hi].1 {
                hi = i;
            }
        }
        let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push(chunk[a]);
        if b != a {
            out.push(chunk[b]);
        }
    }
    out
}

/// Range covering the values with a 5 % margin (a unit range around a constant).
fn padded(lo: f64, hi: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) || lo > hi {
        return (-1.0, 1.0);
    }
    let span = hi - lo;
    if span <= f64::EPSILON * lo.abs().max(hi.abs()).max(1e-300) {
        let w = if lo == 0.0 { 1.0 } else { 0.05 * lo.abs() };
        return (lo - w, hi + w);
    }
    (lo - 0.05 * span, hi + 0.05 * span)
}

fn extent<'a>(series: impl Iterator<Item = &'a [(f64, f64)]>) -> ((f64, f64), (f64, f64)) {
    let mut t = (f64::INFINITY, f64::NEG_INFINITY);
    let mut v = (f64::INFINITY, f64::NEG_INFINITY);
    for s in series {
        for &(x, y) in s {
            t = (t.0.min(x), t.1.max(x));
            v = (v.0.min(y), v.1.max(y));
        }
    }
    let t = if t.0.is_finite() && t.1 > t.0 {
        t
    } else {
        padded(t.0, t.1)
    };
    (t, padded(v.0, v.1))
}

/// A trace ready to draw: legend label, colour, points.
type Drawn = (String, RGBColor, Vec<(f64, f64)>);

/// One panel; draws a legend when any label is non-empty.
fn panel(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    y_label: &str,
    x_label: bool,
    series: &[Drawn],
    extra_y: &[f64],
) -> Result<(), FigureError> {
    let (t, mut v) = extent(series.iter().map(|s| s.2.as_slice()));
    for &y in extra_y {
        v = padded(v.0.min(y), v.1.max(y));
    }
    let mut chart = ChartBuilder::on(area)
        .margin(8)
        .x_label_area_size(if x_label { 36 } else { 22 })
        .y_label_area_size(70)
        .build_cartesian_2d(t.0..t.1, v.0..v.1)
        .map_err(fail)?;
    let mut mesh = chart.configure_mesh();
    mesh.y_desc(y_label)
        .light_line_style(RGBColor(235, 235, 235))
        .label_style(("sans-serif", 13));
    if x_label {
        mesh.x_desc("time [s]");
    }
    mesh.draw().map_err(fail)?;
    for (label, color, pts) in series {
        let style = ShapeStyle {
            color: color.to_rgba(),
            filled: false,
            stroke_width: 1,
        };
        let drawn = chart
            .draw_series(LineSeries::new(pts.iter().copied(), style))
            .map_err(fail)?;
        if !label.is_empty() {
            let c = *color;
            drawn
                .label(label.as_str())
                .legend(move |(x, y)| Rectangle::new([(x, y - 1), (x + 16, y + 1)], c.filled()));
        }
    }
    if series.iter().any(|s| !s.0.is_empty()) {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .label_font(("sans-serif", 13))
            .draw()
            .map_err(fail)?;
    }
    Ok(())
}

fn figure<F>(panels: usize, draw: F) -> Result<String, FigureError>
where
    F: FnOnce(&[DrawingArea<SVGBackend<'_>, Shift>]) -> Result<(), FigureError>,
{
    if panels == 0 {
        return Err(FigureError("nothing to draw".into()));
    }
    let mut svg = String::new();
    {
        let height = 40 + PANEL_HEIGHT * u32::try_from(panels).map_err(fail)?;
        let root = SVGBackend::with_string(&mut svg, (WIDTH, height)).into_drawing_area();
        root.fill(&WHITE).map_err(fail)?;
        let (_, body) = root.split_vertically(40);
        draw(&body.split_evenly((panels, 1)))?;
        root.present().map_err(fail)?;
    }
    Ok(svg)
}

fn title(svg: String, text: &str) -> String {
    // The caption is added as plain SVG text so it centres without needing a
    // text-width estimate.
    let caption = format!(
        "<text x=\"{}\" y=\"26\" text-anchor=\"middle\" font-family=\"sans-serif\" font-size=\"18\">{}</text>\n",
        WIDTH / 2,
        escape(text)
    );
    match svg.rfind("</svg>") {
        Some(i) => format!("{}{caption}{}", &svg[..i], &svg[i..]),
        None => svg,
    }
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Tracking error per joint against time, one subplot per joint, every
/// panel's traces overlaid (paper Fig. 4). Returns the SVG text.
pub fn tracking_error_svg(
    title_text: &str,
    panels: &[ErrorPanel<'_>],
    scale: ErrorScale,
) -> Result<String, FigureError> {
    let factor = match scale {
        ErrorScale::Base => 1.0,
        ErrorScale::Milli => 1e3,
    };
    let svg = figure(panels.len(), |areas| {
        for (i, (p, area)) in panels.iter().zip(areas).enumerate() {
            let unit = match (p.prismatic, scale) {
                (false, ErrorScale::Base) => "rad",
                (false, ErrorScale::Milli) => "mrad",
                (true, ErrorScale::Base) => "m",
                (true, ErrorScale::Milli) => "mm",
            };
            let series: Vec<_> = p
                .traces
                .iter()
                .enumerate()
                .map(|(k, tr)| {
                    let pts = thin(tr.time, tr.values, MAX_POINTS)
                        .into_iter()
                        .map(|(t, v)| (t, v * factor))
                        .collect();
                    (tr.label.to_string(), PALETTE[k % PALETTE.len()], pts)
                })
                .collect();
            panel(
                area,
                &format!("e {} [{unit}]", p.joint),
                i + 1 == panels.len(),
                &series,
                &[0.0],
            )?;
        }
        Ok(())
    })?;
    Ok(title(svg, title_text))
}

/// Head and rod chamber pressure per cylinder against time with the offside
/// set-point `p_c`, in MPa, one subplot per cylinder (paper Fig. 5). Returns
/// the SVG text.
pub fn pressures_svg(
    title_text: &str,
    panels: &[PressurePanel<'_>],
) -> Result<String, FigureError> {
    let svg = figure(panels.len(), |areas| {
        for (i, (p, area)) in panels.iter().zip(areas).enumerate() {
            let mpa = |pts: Vec<(f64, f64)>| {
                pts.into_iter()
                    .map(|(t, v)| (t, v * 1e-6))
                    .collect::<Vec<_>>()
            };
            let head = mpa(thin(p.time, p.p_head, MAX_POINTS));
            let rod = mpa(thin(p.time, p.p_rod, MAX_POINTS));
            let (t0, t1) = extent([head.as_slice(), rod.as_slice()].into_iter()).0;
            let pc = p.p_c * 1e-6;
            let series = vec![
                ("head".to_string(), PALETTE[0], head),
                ("rod".to_string(), PALETTE[1], rod),
                ("p_c".to_string(), PC_COLOR, vec![(t0, pc), (t1, pc)]),
            ];
            panel(
                area,
                &format!("p {} [MPa]", p.cylinder),
                i + 1 == panels.len(),
                &series,
                &[pc, 0.0],
            )?;
        }
        Ok(())
    })?;
    Ok(title(svg, title_text))
}
