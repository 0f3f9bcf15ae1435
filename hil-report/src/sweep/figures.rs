//! Figures of a sweep table: a heat-map of one index over two keys, a line
//! plot of one index against one key (one line per value of the other keys,
//! drawn by [`crate::plot`]), and the best point.

use super::table;
use crate::plot::{self, Figure, Panel, Series};
use hil_engine::HilError;
use plotters::coord::ranged1d::{IntoSegmentedCoord, SegmentValue};
use plotters::prelude::*;
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Once;

/// DejaVu Sans, the font of [`crate::plot`] (`hil-report/assets/`, licence next to it).
static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, FONT);
    });
}

/// A sweep table parsed into columns.
#[derive(Debug, Clone)]
pub struct Results {
    /// Column names.
    pub columns: Vec<String>,
    /// Rows of fields, in point order.
    pub rows: Vec<Vec<String>>,
    /// The `--where` conditions applied so far (named in figure titles).
    pub conditions: Vec<String>,
}

/// The best point of an index.
#[derive(Debug, Clone, PartialEq)]
pub struct Best {
    /// Its point index.
    pub point: usize,
    /// The index's value there.
    pub value: f64,
    /// The swept keys and their values there.
    pub keys: Vec<(String, String)>,
}

impl Results {
    /// Reads a sweep CSV.
    pub fn read(path: &Path) -> Result<Self, HilError> {
        let t = table::Table::read(path)?;
        Ok(Self {
            columns: table::fields(&t.header),
            rows: t.rows.values().map(|r| table::fields(r)).collect(),
            conditions: Vec::new(),
        })
    }

    /// The position of a column; the error lists the columns.
    pub fn column(&self, name: &str) -> Result<usize, HilError> {
        self.columns.iter().position(|c| c == name).ok_or_else(|| {
            HilError::BadInput(format!(
                "{name}: not a column of this sweep table; its columns are {}",
                self.columns.join(", ")
            ))
        })
    }

    /// The swept keys (the columns between `point` and the indices).
    pub fn keys(&self) -> Vec<String> {
        let end = self
            .columns
            .iter()
            .position(|c| c == table::INDICES[0])
            .unwrap_or(self.columns.len());
        self.columns[1.min(end)..end].to_vec()
    }

    /// Uses only the rows where `cond` holds: `COLUMN<=X`, `>=`, `<`, `>`, `=`
    /// or `!=` (numbers compare as numbers, anything else as text).
    pub fn filter(&mut self, cond: &str) -> Result<(), HilError> {
        let ops = ["<=", ">=", "!=", "<", ">", "="];
        let (col, op, want) = ops
            .iter()
            .find_map(|op| cond.split_once(op).map(|(c, w)| (c.trim(), *op, w.trim())))
            .ok_or_else(|| {
                HilError::BadInput(format!(
                    "--where {cond:?}: expected COLUMN<=VALUE (or >=, <, >, =, !=)"
                ))
            })?;
        let c = self.column(col)?;
        let keep = |field: &str| match (field.parse::<f64>(), want.parse::<f64>()) {
            (Ok(a), Ok(b)) => match op {
                "<=" => a <= b,
                ">=" => a >= b,
                "<" => a < b,
                ">" => a > b,
                "=" => a == b,
                _ => a != b,
            },
            _ => match op {
                "=" => field == want,
                "!=" => field != want,
                _ => false,
            },
        };
        self.conditions.push(format!("{col}{op}{want}"));
        // Rows that fail are marked, not dropped: they keep their cells
        // (grey) in a heat-map, but no value.
        let status = self.column("status")?;
        for r in &mut self.rows {
            if !r.get(c).is_some_and(|f| keep(f.as_str())) {
                if let Some(s) = r.get_mut(status) {
                    *s = "excluded".into();
                }
            }
        }
        Ok(())
    }

    /// Rows that completed and have a finite `index`: (row, value).
    fn usable(&self, index: usize) -> Result<Vec<(&Vec<String>, f64)>, HilError> {
        let status = self.column("status")?;
        Ok(self
            .rows
            .iter()
            .filter(|r| r.get(status).map(String::as_str) == Some("completed"))
            .filter_map(|r| {
                let v = r.get(index)?.parse::<f64>().ok()?;
                v.is_finite().then_some((r, v))
            })
            .collect())
    }

    /// The completed point with the lowest (or with `maximize`, highest) `index`.
    pub fn best(&self, index: &str, maximize: bool) -> Result<Option<Best>, HilError> {
        let c = self.column(index)?;
        let keys = self.keys();
        let better = |a: f64, b: f64| if maximize { a > b } else { a < b };
        let mut best: Option<(&Vec<String>, f64)> = None;
        for (r, v) in self.usable(c)? {
            if best.is_none_or(|(_, b)| better(v, b)) {
                best = Some((r, v));
            }
        }
        Ok(best.map(|(r, v)| Best {
            point: r[0].parse().unwrap_or(0),
            value: v,
            keys: keys
                .iter()
                .enumerate()
                .map(|(k, name)| (name.clone(), r[k + 1].clone()))
                .collect(),
        }))
    }
}

/// Values of column `c` in order of first appearance.
fn levels(rows: &[Vec<String>], c: usize) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for r in rows {
        if let Some(v) = r.get(c) {
            if !out.contains(v) {
                out.push(v.clone());
            }
        }
    }
    out
}

/// A viridis-like colour for `t` in [0, 1].
fn colour(t: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (STOPS.len() - 1) as f64;
    let i = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    let mix = |p: f64, q: f64| (p + (q - p) * f).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Number text with three significant digits, for cells and the colour bar.
fn short(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if (1e-3..1e5).contains(&a) {
        let prec = (2 - a.log10().floor() as i32).max(0) as usize;
        format!("{v:.prec$}")
    } else {
        format!("{v:.2e}")
    }
}

/// What a heat-map shows: which cell is best, and the colour scale.
#[derive(Debug, Clone, PartialEq)]
pub struct HeatMap {
    /// Cells with a value, of all cells.
    pub filled: (usize, usize),
    /// The best cell's (x, y) labels and value.
    pub best: Option<(String, String, f64)>,
    /// True when the colour scale is logarithmic (values spanning over 10x).
    pub log: bool,
}

/// Draws `index` over keys `x` and `y` to `path` (.png or .svg). With more
/// than two swept keys each cell shows the best over the others.
pub fn heatmap(
    res: &Results,
    index: &str,
    x: &str,
    y: &str,
    maximize: bool,
    path: &Path,
) -> Result<HeatMap, HilError> {
    let (ci, cx, cy) = (res.column(index)?, res.column(x)?, res.column(y)?);
    let (xs, ys) = (levels(&res.rows, cx), levels(&res.rows, cy));
    let better = |a: f64, b: f64| if maximize { a > b } else { a < b };
    let mut cells: BTreeMap<(usize, usize), f64> = BTreeMap::new();
    for (r, v) in res.usable(ci)? {
        let key = (
            xs.iter().position(|s| *s == r[cx]).unwrap_or(0),
            ys.iter().position(|s| *s == r[cy]).unwrap_or(0),
        );
        let e = cells.entry(key).or_insert(v);
        if better(v, *e) {
            *e = v;
        }
    }
    if cells.is_empty() {
        return Err(HilError::BadInput(format!(
            "{index}: no completed point has a value to plot"
        )));
    }
    let lo = cells.values().copied().fold(f64::INFINITY, f64::min);
    let hi = cells.values().copied().fold(f64::NEG_INFINITY, f64::max);
    let log = lo > 0.0 && hi / lo > 10.0;
    let scale = move |v: f64| {
        let (a, b, v) = if log {
            (lo.log10(), hi.log10(), v.log10())
        } else {
            (lo, hi, v)
        };
        if b > a {
            (v - a) / (b - a)
        } else {
            0.5
        }
    };
    let best = cells
        .iter()
        .fold(None::<(&(usize, usize), f64)>, |acc, (k, v)| match acc {
            Some((_, b)) if !better(*v, b) => acc,
            _ => Some((k, *v)),
        })
        .map(|(k, v)| (xs[k.0].clone(), ys[k.1].clone(), v));
    let title = format!(
        "{index} over {x} and {y}{}{}",
        if res.conditions.is_empty() {
            String::new()
        } else {
            format!(", where {}", res.conditions.join(", "))
        },
        if res.keys().len() > 2 {
            if maximize {
                " (max over the other keys)"
            } else {
                " (min over the other keys)"
            }
        } else {
            ""
        }
    );
    let spec = Spec {
        xs: &xs,
        ys: &ys,
        cells: &cells,
        x,
        y,
        title: &title,
        index,
        best: best.as_ref().map(|b| {
            (
                xs.iter().position(|s| *s == b.0).unwrap_or(0),
                ys.iter().position(|s| *s == b.1).unwrap_or(0),
            )
        }),
        range: (lo, hi),
        log,
        scale: &scale,
    };
    draw_file(&spec, path)?;
    Ok(HeatMap {
        filled: (cells.len(), xs.len() * ys.len()),
        best,
        log,
    })
}

struct Spec<'a> {
    xs: &'a [String],
    ys: &'a [String],
    cells: &'a BTreeMap<(usize, usize), f64>,
    x: &'a str,
    y: &'a str,
    title: &'a str,
    index: &'a str,
    best: Option<(usize, usize)>,
    range: (f64, f64),
    log: bool,
    scale: &'a dyn Fn(f64) -> f64,
}

fn draw_file(s: &Spec, path: &Path) -> Result<(), HilError> {
    register_font();
    let format = plot::Format::of(path).map_err(|e| HilError::BadInput(e.to_string()))?;
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| HilError::io(format!("creating {}", dir.display()), e))?;
    }
    let size = (1000, 820);
    let err = |e: String| HilError::RunFailed(format!("plotting {}: {e}", path.display()));
    match format {
        plot::Format::Png => draw(BitMapBackend::new(path, size).into_drawing_area(), s),
        plot::Format::Svg => draw(SVGBackend::new(path, size).into_drawing_area(), s),
    }
    .map_err(err)
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    s: &Spec,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let root = root.titled(s.title, (FAMILY, 20)).map_err(e)?;
    let (main, bar) = root.split_horizontally(860);
    let (nx, ny) = (s.xs.len() as i32, s.ys.len() as i32);
    let mut chart = ChartBuilder::on(&main)
        .margin(12)
        .x_label_area_size(56)
        .y_label_area_size(90)
        .build_cartesian_2d(
            (0..(nx - 1).max(0)).into_segmented(),
            (0..(ny - 1).max(0)).into_segmented(),
        )
        .map_err(e)?;
    let xl = |v: &SegmentValue<i32>| seg_label(s.xs, v);
    let yl = |v: &SegmentValue<i32>| seg_label(s.ys, v);
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(s.x)
        .y_desc(s.y)
        .x_labels(s.xs.len())
        .y_labels(s.ys.len())
        .x_label_formatter(&xl)
        .y_label_formatter(&yl)
        .label_style((FAMILY, 14))
        .axis_desc_style((FAMILY, 16))
        .draw()
        .map_err(e)?;
    let cell = |i: usize, j: usize| {
        [
            (SegmentValue::Exact(i as i32), SegmentValue::Exact(j as i32)),
            (
                SegmentValue::Exact(i as i32 + 1),
                SegmentValue::Exact(j as i32 + 1),
            ),
        ]
    };
    let grey = RGBColor(200, 200, 200);
    for i in 0..s.xs.len() {
        for j in 0..s.ys.len() {
            let fill = match s.cells.get(&(i, j)) {
                Some(v) => colour((s.scale)(*v)),
                None => grey,
            };
            chart
                .draw_series(std::iter::once(Rectangle::new(cell(i, j), fill.filled())))
                .map_err(e)?;
        }
    }
    if s.xs.len() <= 16 && s.ys.len() <= 24 {
        for (&(i, j), v) in s.cells {
            let t = (s.scale)(*v);
            let ink = if t > 0.6 { BLACK } else { WHITE };
            let style = TextStyle::from((FAMILY, 12).into_font()).color(&ink).pos(
                plotters::style::text_anchor::Pos::new(
                    plotters::style::text_anchor::HPos::Center,
                    plotters::style::text_anchor::VPos::Center,
                ),
            );
            chart
                .draw_series(std::iter::once(Text::new(
                    short(*v),
                    (
                        SegmentValue::CenterOf(i as i32),
                        SegmentValue::CenterOf(j as i32),
                    ),
                    style,
                )))
                .map_err(e)?;
        }
    }
    if let Some((i, j)) = s.best {
        chart
            .draw_series(std::iter::once(Rectangle::new(
                cell(i, j),
                RGBColor(220, 20, 60).stroke_width(4),
            )))
            .map_err(e)?;
    }
    colour_bar(&bar, s).map_err(e)?;
    root.present().map_err(e)
}

/// The label of a segment centre; none elsewhere.
fn seg_label(names: &[String], v: &SegmentValue<i32>) -> String {
    match v {
        SegmentValue::CenterOf(i) => usize::try_from(*i)
            .ok()
            .and_then(|i| names.get(i))
            .cloned()
            .unwrap_or_default(),
        _ => String::new(),
    }
}

fn colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    s: &Spec,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (lo, hi) = s.range;
    let (a, b) = if s.log {
        (lo.log10(), hi.log10())
    } else {
        (lo, hi)
    };
    let b = if b > a { b } else { a + 1.0 };
    let fmt = |v: &f64| {
        if s.log {
            short(10f64.powf(*v))
        } else {
            short(*v)
        }
    };
    let mut chart = ChartBuilder::on(area)
        .margin_top(12)
        .margin_bottom(68)
        .margin_right(8)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..1.0, a..b)?;
    let desc = if s.log {
        format!("{} (log)", s.index)
    } else {
        s.index.to_string()
    };
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(8)
        .y_label_formatter(&fmt)
        .y_desc(desc)
        .label_style((FAMILY, 12))
        .axis_desc_style((FAMILY, 14))
        .draw()?;
    let n = 100;
    chart.draw_series((0..n).map(|k| {
        let y0 = a + (b - a) * k as f64 / n as f64;
        let y1 = a + (b - a) * (k + 1) as f64 / n as f64;
        Rectangle::new(
            [(0.0, y0), (1.0, y1)],
            colour((k as f64 + 0.5) / n as f64).filled(),
        )
    }))?;
    Ok(())
}

/// Draws `index` against key `x` (numeric), one line per combination of the
/// other keys, through [`crate::plot`].
pub fn line_plot(res: &Results, index: &str, x: &str, path: &Path) -> Result<usize, HilError> {
    let (ci, cx) = (res.column(index)?, res.column(x)?);
    let others: Vec<usize> = res
        .keys()
        .iter()
        .filter(|k| k.as_str() != x)
        .filter_map(|k| res.column(k).ok())
        .collect();
    let mut lines: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
    let mut order: Vec<String> = Vec::new();
    for (r, v) in res.usable(ci)? {
        let xv = r[cx].parse::<f64>().map_err(|_| {
            HilError::BadInput(format!(
                "{x} = {:?}: a line plot needs a numeric key on the x axis (plot a word key with --y as a heat-map)",
                r[cx]
            ))
        })?;
        let label = others
            .iter()
            .map(|&c| format!("{}={}", res.columns[c], r[c]))
            .collect::<Vec<_>>()
            .join(", ");
        if !lines.contains_key(&label) {
            order.push(label.clone());
        }
        lines.entry(label).or_default().push((xv, v));
    }
    if lines.is_empty() {
        return Err(HilError::BadInput(format!(
            "{index}: no completed point has a value to plot"
        )));
    }
    let series: Vec<Series> = order
        .iter()
        .map(|l| {
            let mut pts = lines[l].clone();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let (xs, ys): (Vec<f64>, Vec<f64>) = pts.into_iter().unzip();
            Series::new(if l.is_empty() { index } else { l }, &xs, &ys)
        })
        .collect();
    let n = series.len();
    let fig = Figure {
        title: if res.conditions.is_empty() {
            format!("{index} against {x}")
        } else {
            format!("{index} against {x}, where {}", res.conditions.join(", "))
        },
        x_label: x.to_string(),
        x_range: None,
        panels: vec![Panel::new(index, series)],
    };
    plot::write(&fig, path).map_err(|e| HilError::RunFailed(e.to_string()))?;
    Ok(n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colours_run_dark_to_light() {
        let lum = |c: RGBColor| u32::from(c.0) + u32::from(c.1) + u32::from(c.2);
        assert!(lum(colour(0.0)) < lum(colour(0.5)));
        assert!(lum(colour(0.5)) < lum(colour(1.0)));
        assert_eq!(colour(f64::NAN), colour(0.0));
    }

    fn results() -> Results {
        let h = table::header(&["a.x".into(), "a.y".into()]);
        let mut rows = Vec::new();
        for (p, (x, y)) in [(1, 1), (1, 2), (2, 1), (2, 2)].iter().enumerate() {
            let mut s = hil_engine::summary::Summary::default();
            s.tracking.foot_rms_m = f64::from(x * 10 + y);
            rows.push(table::fields(&table::row_of_summary(
                p,
                &[x.to_string(), y.to_string()],
                &s,
            )));
        }
        Results {
            columns: table::fields(&h),
            rows,
            conditions: Vec::new(),
        }
    }

    #[test]
    fn best_heatmap_and_lines() {
        let r = results();
        assert_eq!(r.keys(), ["a.x", "a.y"]);
        let b = r.best("tracking.foot_rms_m", false).unwrap().unwrap();
        assert_eq!((b.point, b.value), (0, 11.0));
        let b = r.best("tracking.foot_rms_m", true).unwrap().unwrap();
        assert_eq!(b.keys[0], ("a.x".to_string(), "2".to_string()));
        assert!(r.best("nope", false).is_err());
        let mut f = r.clone();
        f.filter("a.y>=2").unwrap();
        assert_eq!(
            f.best("tracking.foot_rms_m", false).unwrap().unwrap().value,
            12.0
        );
        f.filter("a.x=2").unwrap();
        let status = f.column("status").unwrap();
        assert_eq!(
            f.rows.iter().filter(|r| r[status] == "completed").count(),
            1
        );
        assert!(f.filter("a.x~2").is_err());
        assert!(f.filter("zz<1").is_err());
        let dir = std::env::temp_dir().join(format!("hil-sweep-fig-{}", std::process::id()));
        let h = heatmap(
            &r,
            "tracking.foot_rms_m",
            "a.x",
            "a.y",
            false,
            &dir.join("h.svg"),
        )
        .unwrap();
        assert_eq!(h.filled, (4, 4));
        assert_eq!(h.best, Some(("1".into(), "1".into(), 11.0)));
        let svg = std::fs::read_to_string(dir.join("h.svg")).unwrap();
        assert!(svg.contains("a.x") && svg.contains("tracking.foot_rms_m"));
        assert_eq!(
            line_plot(&r, "tracking.foot_rms_m", "a.x", &dir.join("l.png")).unwrap(),
            2
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
