//! Line plots: stacked panels sharing one time axis, with legends and axis
//! labels, written as PNG and SVG.
//!
//! Drawn with `plotters` (no default features: only the SVG and bitmap
//! back ends, the PNG encoder, line series and the `ab_glyph` text renderer).
//! Text uses DejaVu Sans embedded in the binary (`hil-report/assets/`, licence next
//! to it), so plots look the same on a fresh machine without fonts.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Once;

/// DejaVu Sans (Bitstream Vera licence, `hil-report/assets/DejaVuSans-LICENSE.txt`).
static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";

/// Most points drawn per series (min/max per bucket keeps spikes visible).
const MAX_POINTS: usize = 2400;

/// Line colours, in legend order.
const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

/// What went wrong while plotting.
#[derive(Debug, Clone, PartialEq)]
pub enum PlotError {
    /// The figure has nothing to draw (named).
    Empty(String),
    /// The back end failed (file, encoder, font).
    Draw(String),
    /// An output format that is not `png` or `svg`.
    Format(String),
}

impl fmt::Display for PlotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Empty(m) => write!(f, "nothing to plot: {m}"),
            Self::Draw(m) => write!(f, "plotting: {m}"),
            Self::Format(m) => write!(f, "{m}: allowed output formats are .png and .svg"),
        }
    }
}

impl std::error::Error for PlotError {}

/// One line: a label and its (x, y) samples.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// Abscissae (time [s]).
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
}

impl Series {
    /// A series from slices.
    pub fn new(label: impl Into<String>, x: &[f64], y: &[f64]) -> Self {
        Self {
            label: label.into(),
            x: x.to_vec(),
            y: y.to_vec(),
        }
    }
}

/// One panel: a y-axis label (with unit) and its lines.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// Y-axis label, e.g. `f1yF [N]`.
    pub y_label: String,
    /// Lines drawn in this panel.
    pub series: Vec<Series>,
}

impl Panel {
    /// A panel with a label and lines.
    pub fn new(y_label: impl Into<String>, series: Vec<Series>) -> Self {
        Self {
            y_label: y_label.into(),
            series,
        }
    }
}

/// A figure: a title and panels stacked over one shared x axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Title drawn on top.
    pub title: String,
    /// X-axis label of the bottom panel, e.g. `t [s]`.
    pub x_label: String,
    /// X range shown; `None` = the data's range.
    pub x_range: Option<(f64, f64)>,
    /// Panels, top to bottom.
    pub panels: Vec<Panel>,
}

/// The output formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Raster, 100 dpi-ish, for documents and the README.
    Png,
    /// Vector.
    Svg,
}

impl Format {
    /// The format of a file name's extension.
    pub fn of(path: &Path) -> Result<Self, PlotError> {
        match path.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("png") => Ok(Self::Png),
            Some(e) if e.eq_ignore_ascii_case("svg") => Ok(Self::Svg),
            _ => Err(PlotError::Format(path.display().to_string())),
        }
    }
}

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The font is a fixed, valid asset; a failure would show as missing text.
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, FONT);
    });
}

/// Writes `stem.png` and `stem.svg`; returns the paths written.
pub fn write_png_svg(fig: &Figure, stem: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    write(fig, &png)?;
    write(fig, &svg)?;
    Ok(vec![png, svg])
}

/// Writes the figure to `path` (format from the extension: .png or .svg).
pub fn write(fig: &Figure, path: &Path) -> Result<(), PlotError> {
    let format = Format::of(path)?;
    check(fig)?;
    register_font();
    let size = (960 + legend_width(fig), 240 + 230 * fig.panels.len() as u32);
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| PlotError::Draw(format!("{}: {e}", dir.display())))?;
    }
    let err = |e: String| PlotError::Draw(format!("{}: {e}", path.display()));
    match format {
        // The bitmap back end draws wide, steep polylines with stray
        // segments (seen on touchdown spikes), so PNG lines are 1 px wide.
        Format::Png => {
            draw(BitMapBackend::new(path, size).into_drawing_area(), fig, 1).map_err(err)
        }
        Format::Svg => draw(SVGBackend::new(path, size).into_drawing_area(), fig, 2).map_err(err),
    }
}

fn check(fig: &Figure) -> Result<(), PlotError> {
    if fig.panels.is_empty() {
        return Err(PlotError::Empty(format!("{:?} has no panels", fig.title)));
    }
    for p in &fig.panels {
        if p.series.iter().all(|s| s.x.is_empty()) {
            return Err(PlotError::Empty(format!(
                "{:?}: panel {:?} has no samples",
                fig.title, p.y_label
            )));
        }
        if let Some(s) = p.series.iter().find(|s| s.x.len() != s.y.len()) {
            return Err(PlotError::Empty(format!(
                "{:?}: series {:?} has {} x and {} y samples",
                fig.title,
                s.label,
                s.x.len(),
                s.y.len()
            )));
        }
    }
    Ok(())
}

fn x_range(fig: &Figure) -> (f64, f64) {
    if let Some((a, b)) = fig.x_range.filter(|(a, b)| b > a) {
        return (a, b);
    }
    let xs = fig
        .panels
        .iter()
        .flat_map(|p| &p.series)
        .flat_map(|s| s.x.iter().copied());
    let (lo, hi) = finite_range(xs);
    widen(lo, hi, 0.0)
}

fn finite_range(v: impl Iterator<Item = f64>) -> (f64, f64) {
    v.filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(x), hi.max(x))
        })
}

/// A non-empty range around [lo, hi] with a relative margin.
fn widen(lo: f64, hi: f64, margin: f64) -> (f64, f64) {
    if !lo.is_finite() || !hi.is_finite() {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    if span <= f64::EPSILON * hi.abs().max(1.0) {
        let d = (hi.abs() * 0.05).max(1e-3);
        return (lo - d, hi + d);
    }
    (lo - margin * span, hi + margin * span)
}

/// The points of a series inside [x0, x1], reduced to at most MAX_POINTS by
/// keeping each bucket's first, min and max sample (spikes survive).
pub fn decimate(s: &Series, x0: f64, x1: f64) -> Vec<(f64, f64)> {
    let pts: Vec<(f64, f64)> =
        s.x.iter()
            .zip(&s.y)
            .filter(|(x, y)| **x >= x0 && **x <= x1 && x.is_finite() && y.is_finite())
            .map(|(x, y)| (*x, *y))
            .collect();
    if pts.len() <= MAX_POINTS {
        return pts;
    }
    let bucket = pts.len().div_ceil(MAX_POINTS / 3);
    let mut out = Vec::with_capacity(MAX_POINTS + 3);
    for chunk in pts.chunks(bucket) {
        let (mut lo, mut hi) = (0, 0);
        for (i, p) in chunk.iter().enumerate() {
            if p.1 < chunk[lo].1 {
                lo = i;
            }
            if p.1 > chunk[hi].1 {
                hi = i;
            }
        }
        let mut keep = [0, lo, hi];
        keep.sort_unstable();
        let mut last = usize::MAX;
        for k in keep {
            if k != last {
                out.push(chunk[k]);
                last = k;
            }
        }
    }
    out
}

/// Width [px] of the legend column right of the panels, from the longest
/// label: legends sit beside the data, never over it.
fn legend_width(fig: &Figure) -> u32 {
    let longest = fig
        .panels
        .iter()
        .flat_map(|p| &p.series)
        .map(|s| s.label.chars().count())
        .max()
        .unwrap_or(0);
    (44 + 8 * longest as u32).clamp(110, 420)
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    fig: &Figure,
    line_width: u32,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let root = root.titled(&fig.title, (FAMILY, 18)).map_err(e)?;
    let (x0, x1) = x_range(fig);
    let n = fig.panels.len();
    let legend_w = legend_width(fig);
    let areas = root.split_evenly((n, 1));
    for (k, (whole, panel)) in areas.iter().zip(&fig.panels).enumerate() {
        let width = whole.dim_in_pixel().0;
        let (area, legend) = whole.split_horizontally(width.saturating_sub(legend_w));
        let area = &area;
        let lines: Vec<Vec<(f64, f64)>> =
            panel.series.iter().map(|s| decimate(s, x0, x1)).collect();
        let (y0, y1) = finite_range(lines.iter().flatten().map(|p| p.1));
        let (y0, y1) = widen(y0, y1, 0.06);
        let bottom = k + 1 == n;
        let mut chart = ChartBuilder::on(area)
            .margin_left(12)
            .margin_right(24)
            .margin_top(8)
            .margin_bottom(4)
            .x_label_area_size(if bottom { 46 } else { 24 })
            .y_label_area_size(86)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(e)?;
        let mut mesh = chart.configure_mesh();
        mesh.y_desc(panel.y_label.as_str())
            .label_style((FAMILY, 14))
            .axis_desc_style((FAMILY, 16))
            .light_line_style(RGBColor(235, 235, 235))
            .bold_line_style(RGBColor(205, 205, 205))
            .x_labels(11)
            .y_labels(6)
            .y_label_formatter(&|v| short(*v));
        if bottom {
            mesh.x_desc(fig.x_label.as_str());
        }
        mesh.draw().map_err(e)?;
        for (j, (s, pts)) in panel.series.iter().zip(lines).enumerate() {
            let color = PALETTE[j % PALETTE.len()];
            chart
                .draw_series(LineSeries::new(pts, color.stroke_width(line_width)))
                .map_err(e)?;
            let y = 16 + 20 * j as i32;
            legend
                .draw(&PathElement::new(
                    vec![(4, y), (28, y)],
                    color.stroke_width(3),
                ))
                .map_err(e)?;
            legend
                .draw(&Text::new(
                    s.label.as_str(),
                    (34, y - 8),
                    (FAMILY, 14).into_font(),
                ))
                .map_err(e)?;
        }
    }
    root.present().map_err(e)
}

/// Tick label text: short, without trailing zeros.
fn short(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e5).contains(&a) {
        format!("{v:.1e}")
    } else if a >= 100.0 {
        format!("{v:.0}")
    } else {
        let s = format!("{v:.3}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" {
            "0".into()
        } else {
            s.to_string()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn figure() -> Figure {
        let t: Vec<f64> = (0..5000).map(|k| k as f64 / 1000.0).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|x| {
                if (x - 2.5).abs() < 1e-9 {
                    50.0
                } else {
                    x.sin()
                }
            })
            .collect();
        Figure {
            title: "test".into(),
            x_label: "t [s]".into(),
            x_range: None,
            panels: vec![
                Panel::new("y [m]", vec![Series::new("sin", &t, &y)]),
                Panel::new("z [N]", vec![Series::new("cos", &t, &t)]),
            ],
        }
    }

    #[test]
    fn decimation_keeps_the_spike_and_bounds_the_size() {
        let f = figure();
        let pts = decimate(&f.panels[0].series[0], 0.0, 5.0);
        assert!(pts.len() <= MAX_POINTS + 3, "{}", pts.len());
        assert!(pts.iter().any(|p| p.1 == 50.0), "spike kept");
        assert!(pts.windows(2).all(|w| w[0].0 < w[1].0), "x increasing");
    }

    #[test]
    fn writes_png_and_svg_with_text() {
        let dir = std::env::temp_dir().join(format!("hil-plot-{}", std::process::id()));
        let paths = write_png_svg(&figure(), &dir.join("fig")).unwrap();
        let png = std::fs::read(&paths[0]).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        let svg = std::fs::read_to_string(&paths[1]).unwrap();
        assert!(svg.contains("<svg") && svg.contains("t [s]") && svg.contains("sin"));
        std::fs::remove_dir_all(&dir).unwrap();
        assert!(matches!(
            write(&figure(), Path::new("x.pdf")),
            Err(PlotError::Format(_))
        ));
        let empty = Figure {
            panels: vec![],
            ..figure()
        };
        assert!(matches!(
            write(&empty, Path::new("x.png")),
            Err(PlotError::Empty(_))
        ));
    }

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(short(0.5), "0.5");
        assert_eq!(short(250.0), "250");
        assert_eq!(short(-0.0001), "-1.0e-4");
        assert_eq!(short(0.0), "0");
    }
}
