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
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Most points drawn per trace; longer traces are thinned (min/max per bucket).
pub const MAX_POINTS: usize = 2000;

/// Width of a figure, px.
const WIDTH: u32 = 900;
/// Height of one subplot, px.
const PANEL_HEIGHT: u32 = 230;

/// One time series to draw.
#[derive(Debug, Clone, Copy)]
pub struct Series<'a> {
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
    pub traces: Vec<Series<'a>>,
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

/// Colour of the `p_c` line (near black, dashed and 2 px wide over the
/// traces; distinct from the black axes by its dashes).
pub const PC_COLOR: RGBColor = RGBColor(32, 32, 32);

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

/// A series ready to draw.
struct Drawn {
    /// Legend label; empty: not in the legend.
    label: String,
    colour: RGBColor,
    points: Vec<(f64, f64)>,
    /// A reference line (`p_c`): dashed, 2 px, drawn over the traces so
    /// they never hide it.
    reference: bool,
}

/// Width of the legend column right of each panel's plot, px: the legend
/// never covers data.
const LEGEND_WIDTH: u32 = 80;
/// Right margin of the plot, px: room for half the last x tick label.
const PLOT_RIGHT_MARGIN: u32 = 24;
/// Font size of tick and legend labels.
const LABEL_FONT: u32 = 13;

/// Dash and gap of a reference line, px.
const DASH: (i32, i32) = (8, 5);

/// One panel: the plot, and the legend in a column right of it when any
/// label is non-empty.
fn panel(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    y_label: &str,
    x_label: bool,
    series: &[Drawn],
    extra_y: &[f64],
) -> Result<(), FigureError> {
    let (t, mut v) = extent(series.iter().map(|s| s.points.as_slice()));
    for &y in extra_y {
        v = padded(v.0.min(y), v.1.max(y));
    }
    let legend: Vec<&Drawn> = series.iter().filter(|s| !s.label.is_empty()).collect();
    let (plot_area, legend_area) = if legend.is_empty() {
        (area.clone(), None)
    } else {
        let width = area.dim_in_pixel().0.saturating_sub(LEGEND_WIDTH);
        let (p, l) = area.split_horizontally(i32::try_from(width).map_err(fail)?);
        (p, Some(l))
    };
    let mut chart = ChartBuilder::on(&plot_area)
        .margin(8)
        .margin_right(PLOT_RIGHT_MARGIN)
        .x_label_area_size(if x_label { 36 } else { 22 })
        .y_label_area_size(70)
        .build_cartesian_2d(t.0..t.1, v.0..v.1)
        .map_err(fail)?;
    let mut mesh = chart.configure_mesh();
    mesh.y_desc(y_label)
        .light_line_style(RGBColor(235, 235, 235))
        .label_style(("sans-serif", LABEL_FONT));
    if x_label {
        mesh.x_desc("time [s]");
    }
    mesh.draw().map_err(fail)?;
    let style = |s: &Drawn| ShapeStyle {
        color: s.colour.to_rgba(),
        filled: false,
        stroke_width: if s.reference { 2 } else { 1 },
    };
    // SeriesRecorder first, reference lines over them.
    for s in series.iter().filter(|s| !s.reference) {
        chart
            .draw_series(LineSeries::new(s.points.iter().copied(), style(s)))
            .map_err(fail)?;
    }
    for s in series.iter().filter(|s| s.reference) {
        chart
            .draw_series(DashedLineSeries::new(
                s.points.iter().copied(),
                DASH.0,
                DASH.1,
                style(s),
            ))
            .map_err(fail)?;
    }
    if let Some(area) = legend_area {
        // Entries from the top of the plot down: a sample of the line, the label.
        let text = TextStyle::from(("sans-serif", LABEL_FONT).into_font())
            .pos(Pos::new(HPos::Left, VPos::Center));
        for (i, s) in legend.iter().enumerate() {
            let y = 20 + 18 * i32::try_from(i).map_err(fail)?;
            // Samples as filled bars (not polylines, which are the data).
            let segments: &[(i32, i32)] = if s.reference {
                &[(2, 10), (15, 23)]
            } else {
                &[(2, 23)]
            };
            for &(a, b) in segments {
                area.draw(&Rectangle::new([(a, y - 1), (b, y + 1)], s.colour.filled()))
                    .map_err(fail)?;
            }
            area.draw(&Text::new(s.label.clone(), (30, y), text.clone()))
                .map_err(fail)?;
        }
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
                    Drawn {
                        label: tr.label.to_string(),
                        colour: PALETTE[k % PALETTE.len()],
                        points: pts,
                        reference: false,
                    }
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
            let trace = |label: &str, colour, points| Drawn {
                label: label.to_string(),
                colour,
                points,
                reference: false,
            };
            let series = vec![
                trace("head", PALETTE[0], head),
                trace("rod", PALETTE[1], rod),
                Drawn {
                    reference: true,
                    ..trace("p_c", PC_COLOR, vec![(t0, pc), (t1, pc)])
                },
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
