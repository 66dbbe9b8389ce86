//! Figures as PNG and SVG: one or more panels stacked vertically, each with
//! labelled axes, a legend and line or marker series.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Where the text font is read from. DejaVu Sans ships with Debian's
/// `fonts-dejavu-core` (installed by `scripts/setup`).
pub const FONT_PATHS: [&str; 2] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
];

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
        let path = FONT_PATHS.iter().find(|p| Path::new(p).exists()).ok_or_else(|| PlotError::NoFont {
            paths: FONT_PATHS.iter().map(|s| s.to_string()).collect(),
        })?;
        let bytes = std::fs::read(path).map_err(|_| PlotError::BadFont { path: path.to_string() })?;
        let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
        plotters::style::register_font("sans-serif", FontStyle::Normal, bytes)
            .map_err(|_| PlotError::BadFont { path: path.to_string() })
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

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, panel: &Panel, name: &str) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let xs = bounds(panel.lines.iter().flat_map(|l| l.points.iter().map(|p| p.0)).chain(panel.cells.iter().flat_map(|c| [c.x.0, c.x.1])));
    let ys = panel.y_range.or_else(|| {
        bounds(panel.lines.iter().flat_map(|l| l.points.iter().map(|p| p.1)).chain(panel.cells.iter().flat_map(|c| [c.y.0, c.y.1])))
    });
    let (Some(xr), Some(yr)) = (xs, ys) else {
        return Err(PlotError::Empty { name: name.to_string(), panel: panel.title.clone() }.to_string());
    };
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(95)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
        .map_err(|e| e.to_string())?;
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
        let series = match line.style {
            Style::Solid => chart
                .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                .map_err(|e| e.to_string())?,
            Style::Dashed => chart
                .draw_series(DashedLineSeries::new(pts, 8, 5, color.stroke_width(2)))
                .map_err(|e| e.to_string())?,
            Style::Thin => chart
                .draw_series(LineSeries::new(pts, color.stroke_width(1)))
                .map_err(|e| e.to_string())?,
            Style::Points => chart
                .draw_series(pts.into_iter().map(|p| Circle::new(p, 4, color.filled())))
                .map_err(|e| e.to_string())?,
        };
        if !line.label.is_empty() {
            series
                .label(&line.label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], legend_style));
        }
    }
    if panel.lines.iter().any(|l| !l.label.is_empty()) {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 15))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

fn draw_all<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, panels: &[Panel], name: &str) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let areas = root.split_evenly((panels.len(), 1));
    for (area, panel) in areas.iter().zip(panels) {
        draw_panel(area, panel, name)?;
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
    draw_all(BitMapBackend::new(&png, size).into_drawing_area(), panels, &name)
        .map_err(|message| PlotError::Draw { path: png.clone(), message })?;
    draw_all(SVGBackend::new(&svg, size).into_drawing_area(), panels, &name)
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
