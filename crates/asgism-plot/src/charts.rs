//! The chart kinds, each drawn generically over the plotters backend.

use std::ops::Range;

use asgism_core::Obstacle;
use asgism_sim::Scene;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::Shift;
use plotters::element::{DashedPathElement, Polygon as FilledPolygon};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::data::{self, Bounds, Pt};
use crate::render::{DrawResult, Figure, FONT};

/// Colours of successive series (the "tab10" palette).
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// The colour of series number `i`.
pub(crate) fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

const TITLE_SIZE: u32 = 28;
const PANEL_TITLE_SIZE: u32 = 22;
const LABEL_SIZE: u32 = 16;
const DESC_SIZE: u32 = 20;
const LEGEND_SIZE: u32 = 17;
const NOTE_SIZE: u32 = 26;

/// One line of a chart, already split at non-finite values and thinned.
#[derive(Clone, Debug)]
pub(crate) struct Line {
    /// Legend label.
    pub label: String,
    /// Runs of finite points.
    pub segments: Vec<Vec<Pt>>,
    /// Colour.
    pub color: RGBColor,
    /// Stroke width (px).
    pub width: u32,
    /// Dashed stroke.
    pub dashed: bool,
}

impl Line {
    /// A solid line of width 2 from raw points.
    pub fn new(
        label: impl Into<String>,
        points: impl IntoIterator<Item = Pt>,
        thin: data::Thin,
        color: RGBColor,
    ) -> Self {
        Line {
            label: label.into(),
            segments: data::prepare(points, thin),
            color,
            width: 2,
            dashed: false,
        }
    }

    fn style(&self) -> ShapeStyle {
        ShapeStyle {
            color: self.color.to_rgba(),
            filled: false,
            stroke_width: self.width,
        }
    }
}

/// Draws the segments of `line` on `chart`, with a legend entry when `legend`.
fn draw_line<'a, DB, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    line: &Line,
    legend: bool,
) -> DrawResult<DB>
where
    DB: DrawingBackend + 'a,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let style = line.style();
    let anno = if line.dashed {
        chart.draw_series(
            line.segments
                .iter()
                .map(|s| DashedPathElement::new(s.clone(), 8, 5, style)),
        )?
    } else if line.width > 1 {
        // A segment that reverses often (chattering) is a band anyway: it is drawn as one
        // thin path rather than as hundreds of thick pieces.
        let thin = ShapeStyle {
            stroke_width: 1,
            ..style
        };
        let to_px = |p: &Pt| chart.backend_coord(p);
        let mut elements = Vec::new();
        for seg in &line.segments {
            let pieces = stroke_pieces(seg, to_px);
            if pieces.len() > MAX_THICK_PIECES {
                elements.push(PathElement::new(seg.clone(), thin));
            } else {
                elements.extend(pieces.into_iter().map(|p| PathElement::new(p, style)));
            }
        }
        chart.draw_series(elements)?
    } else {
        chart.draw_series(
            line.segments
                .iter()
                .map(|s| PathElement::new(s.clone(), style)),
        )?
    };
    if legend {
        let dashed = line.dashed;
        let mut lstyle = style;
        lstyle.stroke_width = lstyle.stroke_width.max(2);
        anno.label(line.label.clone()).legend(move |(x, y)| {
            let pts = if dashed {
                vec![(x, y), (x + 9, y)]
            } else {
                vec![(x, y), (x + 22, y)]
            };
            PathElement::new(pts, lstyle)
        });
    }
    Ok(())
}

/// Above this many pieces (see [`stroke_pieces`]) a segment is drawn thin, in one piece.
const MAX_THICK_PIECES: usize = 64;

/// Pieces of `seg` that a thick stroke draws without artefacts.
///
/// plotters outlines a thick polyline as one polygon, which breaks down where the line
/// reverses (min/max-thinned or chattering data) and at repeated pixels. So, in pixels
/// as mapped by `to_px`, points within one pixel of the previous kept point are dropped
/// (except a segment's last point) and the line is cut wherever it turns by more than
/// 120°.
fn stroke_pieces(seg: &[Pt], to_px: impl Fn(&Pt) -> (i32, i32)) -> Vec<Vec<Pt>> {
    let mut pieces = Vec::new();
    let mut cur: Vec<Pt> = Vec::new();
    let mut last_px: Option<(i32, i32)> = None;
    let mut last_dir: Option<(f64, f64)> = None;
    for (k, p) in seg.iter().enumerate() {
        let px = to_px(p);
        let Some(lp) = last_px else {
            cur.push(*p);
            last_px = Some(px);
            continue;
        };
        let d = (
            f64::from(px.0) - f64::from(lp.0),
            f64::from(px.1) - f64::from(lp.1),
        );
        let far = d.0.abs().max(d.1.abs()) >= 2.0;
        let last = k + 1 == seg.len() && px != lp;
        if !far && !last {
            continue;
        }
        if let Some(ld) = last_dir {
            let dot = ld.0 * d.0 + ld.1 * d.1;
            let norms = (ld.0 * ld.0 + ld.1 * ld.1) * (d.0 * d.0 + d.1 * d.1);
            if dot < 0.0 && dot * dot > 0.25 * norms {
                let corner = cur[cur.len() - 1];
                pieces.push(std::mem::replace(&mut cur, vec![corner]));
            }
        }
        cur.push(*p);
        last_dir = Some(d);
        last_px = Some(px);
    }
    if cur.len() >= 2 || pieces.is_empty() {
        pieces.push(cur);
    }
    pieces
}

/// Draws a centred message over `area`.
fn draw_note<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, note: &str) -> DrawResult<DB> {
    let (w, h) = area.dim_in_pixel();
    let style = TextStyle::from((FONT, NOTE_SIZE).into_font())
        .color(&RGBColor(90, 90, 90))
        .pos(Pos::new(HPos::Center, VPos::Center));
    area.draw(&Text::new(
        note.to_string(),
        ((w / 2) as i32, (h / 2) as i32),
        style,
    ))
}

fn draw_legend<'a, DB, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    pos: SeriesLabelPosition,
) -> DrawResult<DB>
where
    DB: DrawingBackend + 'a,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    chart
        .configure_series_labels()
        .position(pos)
        .margin(12)
        .legend_area_size(30)
        .background_style(WHITE.mix(0.88))
        .border_style(BLACK.mix(0.6))
        .label_font((FONT, LEGEND_SIZE))
        .draw()
}

/// A chart of lines against a common `x` axis.
#[derive(Clone, Debug)]
pub(crate) struct LineChart {
    /// Title drawn above the chart.
    pub title: String,
    /// `x` axis description.
    pub x_label: String,
    /// `y` axis description.
    pub y_label: String,
    /// The lines.
    pub lines: Vec<Line>,
    /// Log `y` axis if the data allow one.
    pub log_y: bool,
    /// Message shown when there is nothing to draw (default: "no data").
    pub empty_note: Option<String>,
    /// Draw a horizontal line at `y = 0` (linear axes only).
    pub zero_line: bool,
}

impl LineChart {
    /// A chart without lines.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        LineChart {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            lines: Vec::new(),
            log_y: false,
            empty_note: None,
            zero_line: false,
        }
    }

    /// Draws the chart with its title in `area`.
    pub fn draw_in<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        title_size: u32,
    ) -> DrawResult<DB> {
        let area = area.titled(&self.title, (FONT, title_size))?;
        let mut b = Bounds::default();
        for l in &self.lines {
            b.add_segments(&l.segments);
        }
        let x = if b.is_empty() {
            0.0..1.0
        } else {
            data::linear_range(b.x, 0.0)
        };
        let log = if self.log_y {
            data::log_floor(
                self.lines
                    .iter()
                    .flat_map(|l| l.segments.iter().flatten().map(|p| p.1)),
            )
        } else {
            None
        };
        match log {
            Some((floor, max)) => {
                // Values below the floor (zeros, negatives) are clamped onto it.
                let lines: Vec<Line> = self
                    .lines
                    .iter()
                    .map(|l| Line {
                        segments: l
                            .segments
                            .iter()
                            .map(|s| s.iter().map(|&(x, y)| (x, y.max(floor))).collect())
                            .collect(),
                        ..l.clone()
                    })
                    .collect();
                let fmt = |v: &f64| format!("{v:.0e}");
                self.draw_axes(
                    &area,
                    x,
                    data::log_range(floor, max).log_scale(),
                    &lines,
                    Some(&fmt),
                )
            }
            None => {
                let y = if b.is_empty() {
                    -1.0..1.0
                } else {
                    data::linear_range(b.y, 0.05)
                };
                self.draw_axes(&area, x, y, &self.lines, None)
            }
        }
    }

    fn draw_axes<DB, YS>(
        &self,
        area: &DrawingArea<DB, Shift>,
        x: Range<f64>,
        y: YS,
        lines: &[Line],
        y_fmt: Option<&dyn Fn(&f64) -> String>,
    ) -> DrawResult<DB>
    where
        DB: DrawingBackend,
        YS: AsRangedCoord<Value = f64>,
        YS::CoordDescType: ValueFormatter<f64>,
    {
        let mut chart = ChartBuilder::on(area)
            .margin(18)
            .x_label_area_size(60)
            .y_label_area_size(90)
            .build_cartesian_2d(x.clone(), y)?;
        let xt = data::Ticks::new(&x);
        let x_fmt = move |v: &f64| xt.label(*v);
        let yt = data::Ticks::new(&chart.y_range());
        let y_lin = move |v: &f64| yt.label(*v);
        {
            let mut mesh = chart.configure_mesh();
            mesh.x_label_formatter(&x_fmt)
                .y_label_formatter(y_fmt.unwrap_or(&y_lin));
            mesh.x_desc(self.x_label.as_str())
                .y_desc(self.y_label.as_str())
                .label_style((FONT, LABEL_SIZE))
                .axis_desc_style((FONT, DESC_SIZE))
                .bold_line_style(BLACK.mix(0.12))
                .light_line_style(BLACK.mix(0.04));
            mesh.draw()?;
        }
        if self.zero_line && y_fmt.is_none() {
            let yr = chart.y_range();
            if yr.start < 0.0 && yr.end > 0.0 {
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![(x.start, 0.0), (x.end, 0.0)],
                    BLACK.mix(0.35).stroke_width(1),
                )))?;
            }
        }
        let legend = lines.len() > 1;
        for l in lines {
            draw_line(&mut chart, l, legend)?;
        }
        if legend {
            draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        }
        let empty = lines
            .iter()
            .all(|l| l.segments.iter().all(|s| s.is_empty()));
        if empty {
            draw_note(
                &chart.plotting_area().strip_coord_spec(),
                self.empty_note.as_deref().unwrap_or("no data"),
            )?;
        }
        Ok(())
    }
}

impl Figure for LineChart {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        self.draw_in(root, TITLE_SIZE)
    }
}

/// Line charts stacked vertically under a common title.
#[derive(Clone, Debug)]
pub(crate) struct Stacked {
    /// Overall title.
    pub title: String,
    /// Panels, top to bottom.
    pub panels: Vec<LineChart>,
}

impl Figure for Stacked {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let area = root.titled(&self.title, (FONT, TITLE_SIZE))?;
        let n = self.panels.len().max(1);
        for (panel, a) in self.panels.iter().zip(area.split_evenly((n, 1))) {
            panel.draw_in(&a, PANEL_TITLE_SIZE)?;
        }
        Ok(())
    }
}

/// A histogram with precomputed bins.
#[derive(Clone, Debug)]
pub(crate) struct Histogram {
    /// Title.
    pub title: String,
    /// `x` axis description.
    pub x_label: String,
    /// Bin edges `lo..hi` and counts.
    pub bins: Vec<(f64, f64, usize)>,
    /// Number of finite values, and how many were not finite.
    pub n: (usize, usize),
}

/// Largest number of histogram bins.
const MAX_BINS: usize = 10_000;

impl Histogram {
    /// Bins the finite `values` into `bins` equal bins (at least 1, at most 10 000).
    pub fn new(values: &[f64], bins: usize, title: String, x_label: String) -> Self {
        let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
        let n = (finite.len(), values.len() - finite.len());
        let mut out = Vec::new();
        if !finite.is_empty() {
            let lo = finite.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let r = if hi > lo && (hi - lo).is_finite() {
                lo..hi
            } else {
                data::linear_range((lo, hi), 0.0)
            };
            let nb = bins.clamp(1, MAX_BINS);
            let w = (r.end - r.start) / nb as f64;
            let mut counts = vec![0usize; nb];
            for v in &finite {
                let k = (((v - r.start) / w).floor().max(0.0) as usize).min(nb - 1);
                counts[k] += 1;
            }
            out = counts
                .into_iter()
                .enumerate()
                .map(|(k, c)| (r.start + k as f64 * w, r.start + (k + 1) as f64 * w, c))
                .collect();
        }
        Histogram {
            title,
            x_label,
            bins: out,
            n,
        }
    }
}

impl Figure for Histogram {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let area = root.titled(&self.title, (FONT, TITLE_SIZE))?;
        let x = match (self.bins.first(), self.bins.last()) {
            (Some(f), Some(l)) => data::linear_range((f.0, l.1), 0.02),
            _ => 0.0..1.0,
        };
        let xt = data::Ticks::new(&x);
        let max = self.bins.iter().map(|b| b.2).max().unwrap_or(0).max(1) as f64;
        let mut chart = ChartBuilder::on(&area)
            .margin(18)
            .x_label_area_size(60)
            .y_label_area_size(90)
            .build_cartesian_2d(x, 0.0..max * 1.08)?;
        chart
            .configure_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc("count")
            .label_style((FONT, LABEL_SIZE))
            .axis_desc_style((FONT, DESC_SIZE))
            .bold_line_style(BLACK.mix(0.12))
            .light_line_style(BLACK.mix(0.04))
            .x_label_formatter(&|v: &f64| xt.label(*v))
            .y_label_formatter(&|v: &f64| format!("{v:.0}"))
            .draw()?;
        let fill = color(0).mix(0.55).filled();
        let edge = color(0).stroke_width(1);
        let nonzero = || self.bins.iter().filter(|b| b.2 > 0);
        chart.draw_series(
            nonzero().map(|&(a, b, c)| Rectangle::new([(a, 0.0), (b, c as f64)], fill)),
        )?;
        chart.draw_series(
            nonzero().map(|&(a, b, c)| Rectangle::new([(a, 0.0), (b, c as f64)], edge)),
        )?;
        let plot = chart.plotting_area().strip_coord_spec();
        if self.n.0 == 0 {
            draw_note(&plot, "no data")?;
        } else {
            let mut text = format!("n = {}", self.n.0);
            if self.n.1 > 0 {
                text.push_str(&format!(" ({} non-finite skipped)", self.n.1));
            }
            let (w, _) = plot.dim_in_pixel();
            let style = TextStyle::from((FONT, LEGEND_SIZE).into_font())
                .pos(Pos::new(HPos::Right, VPos::Top));
            plot.draw(&Text::new(text, (w as i32 - 12, 12), style))?;
        }
        Ok(())
    }
}

/// A plane figure of the scene with paths of the vehicle.
#[derive(Clone, Debug)]
pub(crate) struct SceneFigure<'a> {
    /// Title.
    pub title: String,
    /// The scene.
    pub scene: &'a Scene,
    /// Paths (thinned by stride).
    pub paths: Vec<Line>,
}

/// Number of points of a drawn ellipse or circle outline.
const OUTLINE_POINTS: usize = 120;

/// The outline of an obstacle's forbidden area, or `None` if the shape is invalid.
pub(crate) fn obstacle_outline(o: &Obstacle) -> Option<Vec<Pt>> {
    let ring = |c: (f64, f64), m: [[f64; 2]; 2]| -> Vec<Pt> {
        (0..OUTLINE_POINTS)
            .map(|k| {
                let t = k as f64 / OUTLINE_POINTS as f64 * std::f64::consts::TAU;
                let (s, co) = t.sin_cos();
                (
                    c.0 + m[0][0] * co + m[0][1] * s,
                    c.1 + m[1][0] * co + m[1][1] * s,
                )
            })
            .collect()
    };
    let pts = match o {
        Obstacle::Ellipse { center, a, chi } => {
            let level = 1.0 - chi;
            let (p, q, r) = (a[(0, 0)], 0.5 * (a[(0, 1)] + a[(1, 0)]), a[(1, 1)]);
            // Eigen-decomposition of the symmetric 2×2 A = Q diag(l0, l1) Qᵀ.
            let mean = 0.5 * (p + r);
            let rad = (0.25 * (p - r) * (p - r) + q * q).sqrt();
            let (l0, l1) = (mean - rad, mean + rad);
            if !(l0 > 0.0 && level > 0.0 && l1.is_finite()) {
                return None;
            }
            let v0 = if q.abs() > 1e-300 {
                let v = (q, l0 - p);
                let n = (v.0 * v.0 + v.1 * v.1).sqrt();
                (v.0 / n, v.1 / n)
            } else if p <= r {
                (1.0, 0.0)
            } else {
                (0.0, 1.0)
            };
            let v1 = (-v0.1, v0.0);
            let (e0, e1) = ((level / l0).sqrt(), (level / l1).sqrt());
            ring(
                (center.x, center.y),
                [[v0.0 * e0, v1.0 * e1], [v0.1 * e0, v1.1 * e1]],
            )
        }
        Obstacle::Circle {
            center,
            radius,
            chi,
        } => {
            let r = radius * (1.0 - chi).sqrt();
            if r.is_nan() || r <= 0.0 {
                return None;
            }
            ring((center.x, center.y), [[r, 0.0], [0.0, r]])
        }
        // Not `vertex_slice()`: a hand-built polygon with a bad count must not panic.
        Obstacle::Polygon(poly) => poly
            .vertices
            .get(..poly.n_vertices)
            .unwrap_or(&[])
            .iter()
            .map(|v| (v.x, v.y))
            .collect(),
        // A map is drawn by its parts (`Obstacle::for_each_part`).
        Obstacle::Map(_) => Vec::new(),
    };
    let ok = pts.len() >= 3 && pts.iter().all(|p| p.0.is_finite() && p.1.is_finite());
    ok.then_some(pts)
}

/// A circle of radius `r` around `c` as a closed polyline.
fn circle_points(c: Pt, r: f64) -> Vec<Pt> {
    (0..=OUTLINE_POINTS)
        .map(|k| {
            let t = k as f64 / OUTLINE_POINTS as f64 * std::f64::consts::TAU;
            (c.0 + r * t.cos(), c.1 + r * t.sin())
        })
        .collect()
}

/// Expands `b` (padded by 5 %) to the aspect ratio `w : h` so one metre is as long on
/// both axes.
fn equal_aspect(b: &Bounds, (w, h): (u32, u32)) -> (Range<f64>, Range<f64>) {
    let (x, y) = if b.is_empty() {
        ((-1.0, 1.0), (-1.0, 1.0))
    } else {
        (b.x, b.y)
    };
    let x = data::linear_range(x, 0.05);
    let y = data::linear_range(y, 0.05);
    let (w, h) = (f64::from(w.max(1)), f64::from(h.max(1)));
    let scale = ((x.end - x.start) / w).max((y.end - y.start) / h);
    let (cx, cy) = (0.5 * (x.start + x.end), 0.5 * (y.start + y.end));
    let (hw, hh) = (0.5 * scale * w, 0.5 * scale * h);
    ((cx - hw)..(cx + hw), (cy - hh)..(cy + hh))
}

impl Figure for SceneFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let area = root.titled(&self.title, (FONT, TITLE_SIZE))?;
        let scene = self.scene;
        let mut outlines: Vec<Vec<Pt>> = Vec::new();
        for o in scene.obstacles() {
            o.for_each_part(&mut |part| outlines.extend(obstacle_outline(part)));
        }
        let start = (scene.start.x, scene.start.y);
        let goal = (scene.goal.x, scene.goal.y);
        let tol = if scene.goal_tolerance.is_finite() {
            scene.goal_tolerance.max(0.0)
        } else {
            0.0
        };

        let mut b = Bounds::default();
        for o in &outlines {
            for p in o {
                b.add(*p);
            }
        }
        b.add(start);
        b.add((goal.0 - tol, goal.1 - tol));
        b.add((goal.0 + tol, goal.1 + tol));
        for l in &self.paths {
            b.add_segments(&l.segments);
        }

        let builder = |x: Range<f64>, y: Range<f64>| {
            ChartBuilder::on(&area)
                .margin(18)
                .x_label_area_size(60)
                .y_label_area_size(80)
                .build_cartesian_2d(x, y)
        };
        // Building a chart draws nothing: the first build only measures the plot area.
        let dims = builder(0.0..1.0, 0.0..1.0)?.plotting_area().dim_in_pixel();
        let (xr, yr) = equal_aspect(&b, dims);
        let view = (xr.end - xr.start).max(yr.end - yr.start);
        let (xt, yt) = (data::Ticks::new(&xr), data::Ticks::new(&yr));
        let mut chart = builder(xr, yr)?;
        chart
            .configure_mesh()
            .x_label_formatter(&|v: &f64| xt.label(*v))
            .y_label_formatter(&|v: &f64| yt.label(*v))
            .x_desc("x (m)")
            .y_desc("y (m)")
            .label_style((FONT, LABEL_SIZE))
            .axis_desc_style((FONT, DESC_SIZE))
            .bold_line_style(BLACK.mix(0.12))
            .light_line_style(BLACK.mix(0.04))
            .draw()?;

        let obstacle_color = RGBColor(200, 60, 50);
        if !outlines.is_empty() {
            let fill = obstacle_color.mix(0.18).filled();
            chart
                .draw_series(outlines.iter().map(|o| FilledPolygon::new(o.clone(), fill)))?
                .label("obstacle (forbidden area)")
                .legend(move |(x, y)| {
                    Rectangle::new(
                        [(x, y - 6), (x + 22, y + 6)],
                        ShapeStyle {
                            filled: true,
                            ..fill
                        },
                    )
                });
            let edge = obstacle_color.mix(0.8).stroke_width(2);
            chart.draw_series(outlines.iter().map(|o| {
                let mut closed = o.clone();
                closed.push(o[0]);
                PathElement::new(closed, edge)
            }))?;
        }

        // Goal: tolerance circle and marker.
        let goal_color = RGBColor(20, 130, 40);
        if goal.0.is_finite() && goal.1.is_finite() {
            if tol > 0.0 {
                let style = goal_color.stroke_width(1);
                chart
                    .draw_series(std::iter::once(DashedPathElement::new(
                        circle_points(goal, tol),
                        5,
                        4,
                        style,
                    )))?
                    .label(format!("goal tolerance ({tol} m)"))
                    .legend(move |(x, y)| Circle::new((x + 11, y), 7, style));
            }
            let style = goal_color.stroke_width(3);
            chart
                .draw_series(std::iter::once(Cross::new(goal, 9, style)))?
                .label("goal")
                .legend(move |(x, y)| Cross::new((x + 11, y), 7, style));
        }

        // Start: marker and heading.
        if start.0.is_finite() && start.1.is_finite() {
            let start_color = RGBColor(30, 30, 30);
            let fill = start_color.filled();
            if scene.start_heading.is_finite() {
                let len = 0.05 * view;
                let (s, c) = scene.start_heading.sin_cos();
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![start, (start.0 + len * c, start.1 + len * s)],
                    start_color.stroke_width(2),
                )))?;
            }
            let label = if scene.start_heading.is_finite() {
                "start (with heading)"
            } else {
                "start"
            };
            chart
                .draw_series(std::iter::once(Circle::new(start, 6, fill)))?
                .label(label)
                .legend(move |(x, y)| Circle::new((x + 11, y), 5, fill));
        }

        // Runs without a finite point get no legend entry.
        let mut labelled = !outlines.is_empty() || (goal.0.is_finite() && goal.1.is_finite());
        labelled |= start.0.is_finite() && start.1.is_finite();
        for l in &self.paths {
            let drawn = l.segments.iter().any(|s| !s.is_empty());
            draw_line(&mut chart, l, drawn)?;
            labelled |= drawn;
        }
        if labelled {
            draw_legend(&mut chart, SeriesLabelPosition::LowerRight)?;
        }
        Ok(())
    }
}
