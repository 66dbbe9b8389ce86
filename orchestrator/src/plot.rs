//! Figures as PNG and SVG: one or more panels stacked vertically, each with
//! labelled axes, a legend and line or marker series.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Where the text font is read from. DejaVu Sans ships with Debian's
/// `fonts-dejavu-core` (installed by `scripts/setup`).
pub const FONT_PATHS: [&str; 2] = ["/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf", "/usr/share/fonts/TTF/DejaVuSans.ttf"];

#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("no font for figure text: none of {paths:?} exists (install Debian's fonts-dejavu-core)")]
    NoFont { paths: Vec<String> },
    #[error("font {path}: not a usable TrueType font")]
    BadFont { path: String },
    #[error("figure {path}: {message}")]
    Draw { path: PathBuf, message: String },
    #[error("figure {name}: panel `{panel}` has no finite data to plot")]
    Empty { name: String, panel: String },
}

/// One series of a panel.
#[derive(Debug, Clone)]
pub struct Line {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    /// Index into the palette.
    pub color: usize,
    pub style: Style,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    Solid,
    Dashed,
    /// Markers only, no line.
    Points,
    /// A 1-pixel line, for dense trajectories (wide strokes of many tiny
    /// segments render badly).
    Thin,
}

impl Line {
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, color: usize, style: Style) -> Line {
        Line { label: label.into(), points, color, style }
    }
}

#[derive(Debug, Clone, Default)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub lines: Vec<Line>,
    /// Fixed y range; otherwise from the data with a margin.
    pub y_range: Option<(f64, f64)>,
    /// Filled rectangles drawn under the lines (a heat map).
    pub cells: Vec<Cell>,
}

/// A filled rectangle [x0, x1] x [y0, y1].
#[derive(Debug, Clone, Copy)]
pub struct Cell {
    pub x: (f64, f64),
    pub y: (f64, f64),
    pub rgb: (u8, u8, u8),
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 0, 0),
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(127, 127, 127),
];

fn ensure_font() -> Result<(), PlotError> {
    static FONT: OnceLock<Result<(), PlotError>> = OnceLock::new();
    let result = FONT.get_or_init(|| {
        let path = FONT_PATHS
            .iter()
            .find(|p| Path::new(p).exists())
            .ok_or_else(|| PlotError::NoFont { paths: FONT_PATHS.iter().map(|s| s.to_string()).collect() })?;
        let bytes = std::fs::read(path).map_err(|_| PlotError::BadFont { path: path.to_string() })?;
        let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
        plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).map_err(|_| PlotError::BadFont { path: path.to_string() })
    });
    match result {
        Ok(()) => Ok(()),
        Err(PlotError::NoFont { paths }) => Err(PlotError::NoFont { paths: paths.clone() }),
        Err(PlotError::BadFont { path }) => Err(PlotError::BadFont { path: path.clone() }),
        Err(_) => unreachable!("only font errors are cached"),
    }
}

fn bounds(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return None;
    }
    if hi - lo < 1e-12 {
        let pad = if hi.abs() > 1e-12 { hi.abs() * 0.1 } else { 1.0 };
        return Some((lo - pad, hi + pad));
    }
    let pad = 0.05 * (hi - lo);
    Some((lo - pad, hi + pad))
}

/// The layout every panel uses (shared by the measuring pass).
fn chart_builder<'a, 'b, DB: DrawingBackend>(area: &'a DrawingArea<DB, Shift>, title: &str) -> ChartBuilder<'a, 'b, DB> {
    let mut b = ChartBuilder::on(area);
    b.caption(title, ("sans-serif", 22)).margin(12).x_label_area_size(45).y_label_area_size(95);
    b
}

/// plotters insets the legend by 5 px from the plotting area's edges.
const LEGEND_INSET: f64 = 5.0;
/// The legend's padding (plotters' default margin) and symbol column.
const LEGEND_MARGIN: f64 = 10.0;
const LEGEND_SYMBOL: f64 = 30.0;

/// Sizes [px] of a panel's plotting area and of its legend box.
struct Layout {
    plot_px: (f64, f64),
    legend_px: (f64, f64),
}

/// The layout of a panel in an area of `dims`, measured on a scratch bitmap
/// with the same layout and font (nothing is drawn on the real backend, so
/// an SVG holds no trace of it).
fn measure_layout(dims: (u32, u32), title: &str, labels: &[&str]) -> Result<Layout, String> {
    let mut scratch = vec![0u8; dims.0 as usize * dims.1 as usize * 3];
    let root = BitMapBackend::with_buffer(&mut scratch, dims).into_drawing_area();
    let chart = chart_builder(&root, title).build_cartesian_2d(0.0..1.0, 0.0..1.0).map_err(|e| e.to_string())?;
    let (w, h) = chart.plotting_area().dim_in_pixel();
    let font = TextStyle::from(("sans-serif", 15).into_font());
    let (mut text_w, mut text_h) = (0.0f64, 0.0f64);
    for label in labels {
        let (lw, lh) = root.estimate_text_size(label, &font).map_err(|e| e.to_string())?;
        text_w = text_w.max(lw as f64);
        // MultiLineText spaces lines at 1.25 font heights.
        text_h += (lh as f64).max(15.0 * 1.25);
    }
    Ok(Layout { plot_px: (w as f64, h as f64), legend_px: (text_w + LEGEND_SYMBOL + 2.0 * LEGEND_MARGIN, text_h + 2.0 * LEGEND_MARGIN) })
}

/// The pixel positions a line passes through, at most 3 px apart, so that a
/// sparse line crossing a corner is seen there even with no vertex in it.
fn trace_px(points: &[(f64, f64)], to_px: &impl Fn((f64, f64)) -> (f64, f64)) -> Vec<(f64, f64)> {
    let px: Vec<(f64, f64)> = points.iter().copied().filter(|p| p.0.is_finite() && p.1.is_finite()).map(to_px).collect();
    let mut out = Vec::with_capacity(px.len());
    for (i, &p) in px.iter().enumerate() {
        if let Some(&q) = px.get(i + 1) {
            let n = ((q.0 - p.0).hypot(q.1 - p.1) / 3.0).ceil().clamp(1.0, 400.0) as usize;
            out.extend((0..n).map(|k| {
                let s = k as f64 / n as f64;
                (p.0 + s * (q.0 - p.0), p.1 + s * (q.1 - p.1))
            }));
        } else {
            out.push(p);
        }
    }
    out
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum LegendCorner {
    UpperRight,
    UpperLeft,
    LowerRight,
    LowerLeft,
}

impl LegendCorner {
    fn position(self) -> SeriesLabelPosition {
        match self {
            LegendCorner::UpperRight => SeriesLabelPosition::UpperRight,
            LegendCorner::UpperLeft => SeriesLabelPosition::UpperLeft,
            LegendCorner::LowerRight => SeriesLabelPosition::LowerRight,
            LegendCorner::LowerLeft => SeriesLabelPosition::LowerLeft,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct LegendChoice {
    corner: LegendCorner,
    /// Traced points of the data under the legend there.
    covered: usize,
}

/// The corner whose legend box hides the fewest traced data points (pixel
/// coordinates, origin top left, in a plotting area of `plot` px); ties go
/// in the order upper right, upper left, lower right, lower left. A legend
/// that covers a peak would hide the very thing a figure is read for.
fn choose_legend(traced: &[(f64, f64)], plot: (f64, f64), legend: (f64, f64)) -> LegendChoice {
    let pad = 3.0;
    let (x_left, x_right) = (LEGEND_INSET - pad, plot.0 - LEGEND_INSET - legend.0 - pad);
    let (y_top, y_bottom) = (LEGEND_INSET - pad, plot.1 - LEGEND_INSET - legend.1 - pad);
    let (bw, bh) = (legend.0 + 2.0 * pad, legend.1 + 2.0 * pad);
    [
        (LegendCorner::UpperRight, x_right, y_top),
        (LegendCorner::UpperLeft, x_left, y_top),
        (LegendCorner::LowerRight, x_right, y_bottom),
        (LegendCorner::LowerLeft, x_left, y_bottom),
    ]
    .into_iter()
    .map(|(corner, x0, y0)| LegendChoice {
        corner,
        covered: traced.iter().filter(|p| p.0 >= x0 && p.0 <= x0 + bw && p.1 >= y0 && p.1 <= y0 + bh).count(),
    })
    .min_by_key(|c| c.covered)
    .expect("four corners")
}

/// How a backend strokes a line of more than one pixel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Stroke {
    /// The backend strokes a polyline itself (SVG: the viewer does it).
    Polyline,
    /// One two-point path per segment. plotters' bitmap backend turns a wide
    /// polyline into a single polygon, outline forth and back, and fills it;
    /// on dense data that reverses every sample (a power trace) the polygon
    /// crosses itself and the fill draws spikes that are not in the data
    /// (measured: a 1.67 kW spike on Fig. 15 where the data peak at
    /// 0.995 kW). A two-point path is a rectangle, drawn exactly.
    Segments,
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, panel: &Panel, name: &str, stroke: Stroke) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let xs = bounds(panel.lines.iter().flat_map(|l| l.points.iter().map(|p| p.0)).chain(panel.cells.iter().flat_map(|c| [c.x.0, c.x.1])));
    let ys = panel
        .y_range
        .or_else(|| bounds(panel.lines.iter().flat_map(|l| l.points.iter().map(|p| p.1)).chain(panel.cells.iter().flat_map(|c| [c.y.0, c.y.1]))));
    let (Some(xr), Some(mut yr)) = (xs, ys) else {
        return Err(PlotError::Empty { name: name.to_string(), panel: panel.title.clone() }.to_string());
    };
    let labels: Vec<&str> = panel.lines.iter().map(|l| l.label.as_str()).filter(|l| !l.is_empty()).collect();
    let mut legend_at = SeriesLabelPosition::UpperRight;
    if !labels.is_empty() {
        let Layout { plot_px, legend_px } = measure_layout(area.dim_in_pixel(), &panel.title, &labels)?;
        let to_px = |(x, y): (f64, f64)| ((x - xr.0) / (xr.1 - xr.0) * plot_px.0, (yr.1 - y) / (yr.1 - yr.0) * plot_px.1);
        let traced: Vec<(f64, f64)> = panel.lines.iter().flat_map(|l| trace_px(&l.points, &to_px)).collect();
        let choice = choose_legend(&traced, plot_px, legend_px);
        legend_at = choice.corner.position();
        if choice.covered > 0 && panel.y_range.is_none() {
            // Every corner would hide data: raise the top of the range so
            // that the data stay below the legend, which then sits top right.
            let free = (legend_px.1 + LEGEND_INSET + 6.0) / plot_px.1;
            if free < 0.6 {
                yr.1 = yr.0 + (yr.1 - yr.0) / (1.0 - free);
                legend_at = SeriesLabelPosition::UpperRight;
            }
        }
    }
    let mut chart = chart_builder(area, &panel.title).build_cartesian_2d(xr.0..xr.1, yr.0..yr.1).map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(&panel.x_label)
        .y_desc(&panel.y_label)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|e| e.to_string())?;
    chart
        .draw_series(panel.cells.iter().map(|c| {
            let rgb = RGBColor(c.rgb.0, c.rgb.1, c.rgb.2);
            Rectangle::new([(c.x.0, c.y.0), (c.x.1, c.y.1)], rgb.filled())
        }))
        .map_err(|e| e.to_string())?;
    for line in &panel.lines {
        let color = PALETTE[line.color % PALETTE.len()];
        let pts: Vec<(f64, f64)> = line.points.iter().copied().filter(|p| p.0.is_finite() && p.1.is_finite()).collect();
        let legend_style = ShapeStyle::from(color).stroke_width(2);
        let style = line.style;
        let series = match line.style {
            Style::Solid if stroke == Stroke::Segments => {
                chart.draw_series(pts.windows(2).map(|w| PathElement::new(vec![w[0], w[1]], color.stroke_width(2)))).map_err(|e| e.to_string())?
            }
            Style::Solid => chart.draw_series(LineSeries::new(pts, color.stroke_width(2))).map_err(|e| e.to_string())?,
            Style::Dashed => chart.draw_series(DashedLineSeries::new(pts, 8, 5, color.stroke_width(2))).map_err(|e| e.to_string())?,
            Style::Thin => chart.draw_series(LineSeries::new(pts, color.stroke_width(1))).map_err(|e| e.to_string())?,
            Style::Points => chart.draw_series(pts.into_iter().map(|p| Circle::new(p, 4, color.filled()))).map_err(|e| e.to_string())?,
        };
        if !line.label.is_empty() {
            series.label(&line.label).legend(move |(x, y)| {
                // The legend shows the line as drawn: two dashes, a dot, or a line.
                let (a, b, width) = match style {
                    Style::Dashed => (((0, 0), (8, 0)), ((13, 0), (21, 0)), 2),
                    Style::Points => (((8, 0), (12, 0)), ((8, 0), (12, 0)), 7),
                    Style::Solid | Style::Thin => (((0, 0), (10, 0)), ((10, 0), (20, 0)), 2),
                };
                let s = legend_style.stroke_width(width);
                EmptyElement::at((x, y)) + PathElement::new(vec![a.0, a.1], s) + PathElement::new(vec![b.0, b.1], s)
            });
        }
    }
    if panel.lines.iter().any(|l| !l.label.is_empty()) {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 15))
            .position(legend_at)
            .draw()
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

fn draw_all<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, panels: &[Panel], name: &str, stroke: Stroke) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let areas = root.split_evenly((panels.len(), 1));
    for (area, panel) in areas.iter().zip(panels) {
        draw_panel(area, panel, name, stroke)?;
    }
    root.present().map_err(|e| e.to_string())
}

/// Writes `<stem>.png` and `<stem>.svg`; returns both paths.
pub fn save(stem: &Path, panels: &[Panel], width: u32, height_per_panel: u32) -> Result<Vec<PathBuf>, PlotError> {
    ensure_font()?;
    let name = stem.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let size = (width, height_per_panel * panels.len().max(1) as u32);
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    draw_all(BitMapBackend::new(&png, size).into_drawing_area(), panels, &name, Stroke::Segments)
        .map_err(|message| PlotError::Draw { path: png.clone(), message })?;
    draw_all(SVGBackend::new(&svg, size).into_drawing_area(), panels, &name, Stroke::Polyline)
        .map_err(|message| PlotError::Draw { path: svg.clone(), message })?;
    Ok(vec![png, svg])
}

/// One series of a histogram on log-log axes: (bin low, bin high, count).
#[derive(Debug, Clone)]
pub struct Histogram {
    pub label: String,
    /// Index into the palette.
    pub color: usize,
    pub bins: Vec<(f64, f64, u64)>,
}

/// The outline of a histogram's bins as a step line; an empty bin drops to
/// `floor` (below a count of 1, the bottom of the log axis).
fn histogram_outline(bins: &[(f64, f64, u64)], floor: f64) -> Vec<(f64, f64)> {
    let mut pts = Vec::with_capacity(2 * bins.len() + 2);
    let y = |c: u64| if c == 0 { floor } else { c as f64 };
    if let Some(first) = bins.first() {
        pts.push((first.0, floor));
    }
    for &(lo, hi, c) in bins {
        pts.push((lo, y(c)));
        pts.push((hi, y(c)));
    }
    if let Some(last) = bins.last() {
        pts.push((last.1, floor));
    }
    pts
}

fn draw_log_histogram<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Histogram],
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let occupied = || series.iter().flat_map(|s| s.bins.iter().filter(|b| b.2 > 0));
    let x_lo = occupied().map(|b| b.0).fold(f64::INFINITY, f64::min).max(1.0);
    let x_hi = occupied().map(|b| b.1).fold(0.0f64, f64::max);
    let y_hi = occupied().map(|b| b.2 as f64).fold(1.0f64, f64::max) * 3.0;
    let floor = 0.5;
    let mut chart = chart_builder(&root, title)
        .build_cartesian_2d((x_lo..x_hi.max(x_lo * 10.0)).log_scale(), (floor..y_hi).log_scale())
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .light_line_style(RGBColor(235, 235, 235))
        .y_label_formatter(&|v| if *v >= 1.0 { format!("{v:.0}") } else { String::new() })
        .x_label_formatter(&|v| format!("{v:.0}"))
        .draw()
        .map_err(|e| e.to_string())?;
    for s in series {
        let color = PALETTE[s.color % PALETTE.len()];
        let pts = histogram_outline(&s.bins, floor);
        chart
            .draw_series(pts.windows(2).map(|w| PathElement::new(vec![w[0], w[1]], color.stroke_width(2))))
            .map_err(|e| e.to_string())?
            .label(&s.label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}

/// Writes `<stem>.png` and `<stem>.svg`: histograms on a log latency axis
/// and a log count axis (a tail of single samples stays visible beside a
/// peak of thousands); returns both paths.
pub fn save_log_histogram(
    stem: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Histogram],
    width: u32,
    height: u32,
) -> Result<Vec<PathBuf>, PlotError> {
    ensure_font()?;
    let name = stem.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    if !series.iter().any(|s| s.bins.iter().any(|b| b.2 > 0)) {
        return Err(PlotError::Empty { name, panel: title.to_string() });
    }
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    draw_log_histogram(BitMapBackend::new(&png, (width, height)).into_drawing_area(), title, x_label, y_label, series)
        .map_err(|message| PlotError::Draw { path: png.clone(), message })?;
    draw_log_histogram(SVGBackend::new(&svg, (width, height)).into_drawing_area(), title, x_label, y_label, series)
        .map_err(|message| PlotError::Draw { path: svg.clone(), message })?;
    Ok(vec![png, svg])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_png_and_svg() {
        let dir = std::env::temp_dir().join(format!("savgs-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let panel = Panel {
            title: "sine".into(),
            x_label: "t (s)".into(),
            y_label: "y (-)".into(),
            lines: vec![
                Line::new("sin", (0..100).map(|i| (i as f64 * 0.1, (i as f64 * 0.1).sin())).collect(), 1, Style::Solid),
                Line::new("cos", (0..100).map(|i| (i as f64 * 0.1, (i as f64 * 0.1).cos())).collect(), 2, Style::Dashed),
            ],
            y_range: None,
            cells: vec![Cell { x: (1.0, 2.0), y: (0.0, 0.5), rgb: (200, 220, 255) }],
        };
        let files = save(&dir.join("fig"), &[panel.clone(), panel], 800, 300).unwrap();
        for f in &files {
            assert!(std::fs::metadata(f).unwrap().len() > 1000, "{f:?} too small");
        }
        let svg = std::fs::read_to_string(&files[1]).unwrap();
        assert!(svg.contains("sine") && svg.contains("t (s)"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// The topmost pixel row holding the palette colour `color` in a
    /// `w` x `h` RGB buffer, inside the columns `x0..x1`.
    fn top_row(buf: &[u8], w: usize, h: usize, color: usize, x0: usize, x1: usize) -> Option<usize> {
        let c = PALETTE[color];
        (0..h).find(|&y| (x0..x1).any(|x| buf[3 * (y * w + x)..3 * (y * w + x) + 3] == [c.0, c.1, c.2]))
    }

    fn render(panel: &Panel, stroke: Stroke, w: u32, h: u32) -> Vec<u8> {
        ensure_font().unwrap();
        let mut buf = vec![0u8; w as usize * h as usize * 3];
        draw_all(BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area(), std::slice::from_ref(panel), "test", stroke).unwrap();
        buf
    }

    #[test]
    fn a_dense_trace_is_drawn_no_higher_than_its_data_in_png() {
        // A bang-bang trace like a drive on its power limit: 0 until t = 1,
        // then 0 and 1 alternating every two samples, 3000 samples in all.
        let dense: Vec<(f64, f64)> = (0..3000)
            .map(|i| {
                let t = i as f64 * 0.005;
                (t, if t < 1.0 { 0.0 } else { ((i / 2) % 2) as f64 })
            })
            .collect();
        let flat: Vec<(f64, f64)> = vec![(0.0, 1.0), (15.0, 1.0)];
        let panel = |pts: Vec<(f64, f64)>| Panel {
            title: "dense".into(),
            x_label: "t".into(),
            y_label: "y".into(),
            lines: vec![Line::new("", pts, 2, Style::Solid)],
            y_range: Some((-0.5, 2.5)),
            cells: Vec::new(),
        };
        let (w, h) = (900u32, 500u32);
        let data_top = top_row(&render(&panel(flat), Stroke::Segments, w, h), w as usize, h as usize, 2, 0, w as usize).unwrap();
        let drawn_top = top_row(&render(&panel(dense), Stroke::Segments, w, h), w as usize, h as usize, 2, 0, w as usize).unwrap();
        assert!(drawn_top + 1 >= data_top, "the trace is drawn up to row {drawn_top}, its data reach row {data_top}");
    }

    #[test]
    fn the_legend_goes_to_a_free_corner() {
        let plot = (800.0, 400.0);
        let legend = (200.0, 60.0);
        // Nothing anywhere: the default corner, upper right.
        assert_eq!(choose_legend(&[], plot, legend), LegendChoice { corner: LegendCorner::UpperRight, covered: 0 });
        // A peak under the upper-right corner: upper left instead.
        let peak: Vec<(f64, f64)> = (0..50).map(|i| (700.0 + i as f64, 20.0)).collect();
        assert_eq!(choose_legend(&peak, plot, legend), LegendChoice { corner: LegendCorner::UpperLeft, covered: 0 });
        // Data along the whole top: a lower corner.
        let top: Vec<(f64, f64)> = (0..800).map(|i| (i as f64, 30.0)).collect();
        assert_eq!(choose_legend(&top, plot, legend).corner, LegendCorner::LowerRight);
        // Data in every corner: the least covered one, and the count says so.
        let mut all = top.clone();
        all.extend((0..800).map(|i| (i as f64, 380.0)));
        all.extend((0..10).map(|i| (10.0 + i as f64, 370.0)));
        let c = choose_legend(&all, plot, legend);
        assert!(c.covered > 0, "{c:?}");
        assert_eq!(c.corner, LegendCorner::UpperRight, "three corners tie, the lower left holds more");
    }

    #[test]
    fn a_legend_that_would_hide_data_everywhere_gets_room_above_it() {
        // A horizontal line at the data maximum crosses every upper corner,
        // and one at the minimum every lower one: the y range grows upwards.
        let lines = vec![
            Line::new("top", vec![(0.0, 1.0), (10.0, 1.0)], 1, Style::Solid),
            Line::new("bottom", vec![(0.0, 0.0), (10.0, 0.0)], 2, Style::Solid),
        ];
        let panel = Panel { title: "room".into(), x_label: "x".into(), y_label: "y".into(), lines, y_range: None, cells: Vec::new() };
        let (w, h) = (900u32, 500u32);
        let buf = render(&panel, Stroke::Segments, w, h);
        // The legend's own sample of line 1 is drawn inside its box, at the
        // right; the data line must run below the legend box there.
        let legend_sample = top_row(&buf, w as usize, h as usize, 1, 600, 900).unwrap();
        let data_line = top_row(&buf, w as usize, h as usize, 1, 150, 300).unwrap();
        assert!(data_line > legend_sample + 20, "data line at row {data_line}, legend sample at row {legend_sample}");
    }

    #[test]
    fn histogram_outline_drops_to_the_floor_at_empty_bins() {
        let o = histogram_outline(&[(1.0, 2.0, 3), (2.0, 4.0, 0), (4.0, 8.0, 1)], 0.5);
        assert_eq!(o, vec![(1.0, 0.5), (1.0, 3.0), (2.0, 3.0), (2.0, 0.5), (4.0, 0.5), (4.0, 1.0), (8.0, 1.0), (8.0, 0.5)]);
    }

    #[test]
    fn writes_a_log_histogram() {
        let dir = std::env::temp_dir().join(format!("savgs-plot-hist-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let h = Histogram { label: "a".into(), color: 1, bins: vec![(1.0, 2.0, 1000), (2.0, 4.0, 10), (100.0, 200.0, 1)] };
        let files = save_log_histogram(&dir.join("h"), "hist", "us", "count", &[h], 600, 400).unwrap();
        assert!(std::fs::read_to_string(&files[1]).unwrap().contains("hist"));
        let none = Histogram { label: "b".into(), color: 1, bins: vec![(1.0, 2.0, 0)] };
        assert!(save_log_histogram(&dir.join("e"), "empty", "us", "count", &[none], 600, 400).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn empty_panel_is_an_error_not_a_panic() {
        let dir = std::env::temp_dir().join(format!("savgs-plot-empty-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let panel = Panel { title: "nothing".into(), ..Default::default() };
        let err = save(&dir.join("fig"), &[panel], 400, 300).unwrap_err();
        assert!(err.to_string().contains("nothing"), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
