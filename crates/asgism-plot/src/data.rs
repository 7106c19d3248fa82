//! Data preparation: finite segments, downsampling, axis ranges.

/// Largest number of points drawn per series.
pub(crate) const MAX_POINTS: usize = 4000;

/// Largest magnitude drawn; larger finite values are clamped so ranges stay finite.
const CLAMP: f64 = 1e300;

/// Above this many gaps a series is drawn as one line through its finite points.
const MAX_SEGMENTS: usize = 256;

/// A drawable point (both coordinates finite).
pub(crate) type Pt = (f64, f64);

/// How a series is thinned when it has more than its budget of points.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Thin {
    /// Keep the minimum and the maximum (in `y`) of every bucket, in order, so that
    /// spikes stay visible (time series).
    MinMax,
    /// Keep every k-th point (plane paths).
    Stride,
}

/// Splits `points` into runs of finite points (a non-finite coordinate breaks the
/// line), clamps huge values, and thins the runs to about [`MAX_POINTS`] in total.
pub(crate) fn prepare(points: impl IntoIterator<Item = (f64, f64)>, thin: Thin) -> Vec<Vec<Pt>> {
    let mut segments: Vec<Vec<Pt>> = Vec::new();
    let mut current: Vec<Pt> = Vec::new();
    for (x, y) in points {
        if x.is_finite() && y.is_finite() {
            current.push((x.clamp(-CLAMP, CLAMP), y.clamp(-CLAMP, CLAMP)));
        } else if !current.is_empty() {
            segments.push(std::mem::take(&mut current));
        }
    }
    if !current.is_empty() {
        segments.push(current);
    }
    if segments.len() > MAX_SEGMENTS {
        segments = vec![segments.concat()];
    }
    let total: usize = segments.iter().map(Vec::len).sum();
    if total <= MAX_POINTS {
        return segments;
    }
    segments
        .into_iter()
        .map(|seg| {
            let budget = ((MAX_POINTS as f64) * seg.len() as f64 / total as f64).ceil() as usize;
            let budget = budget.max(2);
            match thin {
                Thin::MinMax => downsample_minmax(&seg, budget),
                Thin::Stride => downsample_stride(&seg, budget),
            }
        })
        .collect()
}

/// Keeps the first and last points and, per bucket, the points of smallest and largest
/// `y` in their original order (at most `max + 2` points).
pub(crate) fn downsample_minmax(points: &[Pt], max: usize) -> Vec<Pt> {
    if points.len() <= max.max(2) {
        return points.to_vec();
    }
    let buckets = (max / 2).max(1);
    let per = points.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets + 2);
    out.push(points[0]);
    let last = points.len() - 1;
    for (b, chunk) in points.chunks(per).enumerate() {
        let base = b * per;
        let (mut imin, mut imax) = (0, 0);
        for (i, p) in chunk.iter().enumerate() {
            if p.1 < chunk[imin].1 {
                imin = i;
            }
            if p.1 > chunk[imax].1 {
                imax = i;
            }
        }
        let (i1, i2) = if imin <= imax {
            (imin, imax)
        } else {
            (imax, imin)
        };
        for i in [i1, i2] {
            let gi = base + i;
            if gi != 0 && gi != last && out.last() != Some(&chunk[i]) {
                out.push(chunk[i]);
            }
        }
    }
    out.push(points[last]);
    out
}

/// Keeps every k-th point and the last one (at most about `max + 1` points).
pub(crate) fn downsample_stride(points: &[Pt], max: usize) -> Vec<Pt> {
    if points.len() <= max.max(2) {
        return points.to_vec();
    }
    let step = points.len().div_ceil(max.max(2) - 1);
    let mut out: Vec<Pt> = points.iter().step_by(step).copied().collect();
    let last = points[points.len() - 1];
    if out.last() != Some(&last) {
        out.push(last);
    }
    out
}

/// An axis-aligned box, empty until a finite point is added.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Bounds {
    /// Smallest and largest `x`.
    pub x: (f64, f64),
    /// Smallest and largest `y`.
    pub y: (f64, f64),
}

impl Default for Bounds {
    fn default() -> Self {
        Bounds {
            x: (f64::INFINITY, f64::NEG_INFINITY),
            y: (f64::INFINITY, f64::NEG_INFINITY),
        }
    }
}

impl Bounds {
    /// Adds a point (non-finite points are ignored).
    pub fn add(&mut self, (x, y): Pt) {
        if x.is_finite() && y.is_finite() {
            self.x = (self.x.0.min(x), self.x.1.max(x));
            self.y = (self.y.0.min(y), self.y.1.max(y));
        }
    }

    /// Adds all points of all segments.
    pub fn add_segments(&mut self, segs: &[Vec<Pt>]) {
        for p in segs.iter().flatten() {
            self.add(*p);
        }
    }

    /// Whether no point was added.
    pub fn is_empty(&self) -> bool {
        self.x.0 > self.x.1
    }
}

/// A non-degenerate range `lo < hi` around the finite interval `(lo, hi)` (or `0..1`
/// when empty), padded by `pad` of its width on each side.
pub(crate) fn linear_range((lo, hi): (f64, f64), pad: f64) -> std::ops::Range<f64> {
    if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
        return 0.0..1.0;
    }
    let (lo, hi) = (lo.clamp(-CLAMP, CLAMP), hi.clamp(-CLAMP, CLAMP));
    let span = hi - lo;
    let scale = lo.abs().max(hi.abs());
    if span <= 1e-12 * scale {
        let d = if scale > 0.0 { 0.1 * scale } else { 1.0 };
        return (lo - d)..(hi + d);
    }
    (lo - pad * span)..(hi + pad * span)
}

/// The log-axis interpretation of `values`: `Some((floor, max))` when a log axis can
/// show them (some value is positive), values below `floor` being clamped to it.
/// `floor` is the smallest positive value, but at most 12 decades below the largest
/// value `max`.
pub(crate) fn log_floor(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    let mut min_pos = f64::INFINITY;
    let mut max = f64::NEG_INFINITY;
    for v in values {
        if v.is_finite() && v > 0.0 {
            min_pos = min_pos.min(v);
            max = max.max(v);
        }
    }
    if min_pos > max {
        return None;
    }
    Some((min_pos.max(max * 1e-12), max))
}

/// Whether `values` deserve an automatic log axis: all finite values non-negative,
/// some positive, and the positive ones spanning more than three decades.
pub(crate) fn wants_log(values: &[f64]) -> bool {
    if values.iter().any(|v| v.is_finite() && *v < 0.0) {
        return false;
    }
    match log_floor(values.iter().copied()) {
        Some((lo, hi)) => hi / lo > 1e3,
        None => false,
    }
}

/// A range for a log axis covering `floor..=max`, slightly padded.
pub(crate) fn log_range(floor: f64, max: f64) -> std::ops::Range<f64> {
    if max <= floor {
        return (floor / 2.0)..(max.max(floor) * 2.0);
    }
    let f = (max / floor).powf(0.04).max(1.05);
    (floor / f)..(max * f)
}

/// Number of labelled ticks per axis (plotters' default).
const N_TICKS: usize = 11;

/// Tick labels of a linear axis: the same number of decimals for every tick (as few
/// as the ticks need), scientific notation for very large or small magnitudes, and
/// never "-0".
#[derive(Clone, Copy, Debug)]
pub(crate) struct Ticks {
    span: f64,
    decimals: usize,
    scientific: bool,
}

impl Ticks {
    /// The labels of the axis `range`.
    pub fn new(range: &std::ops::Range<f64>) -> Self {
        use plotters::coord::ranged1d::Ranged;
        use plotters::coord::types::RangedCoordf64;
        let span = range.end - range.start;
        let span = if span.is_finite() && span > 0.0 {
            span
        } else {
            1.0
        };
        let mag = range.start.abs().max(range.end.abs());
        let scientific = !(1e-3..1e6).contains(&mag.max(span));
        let keys = RangedCoordf64::from(range.clone()).key_points(N_TICKS);
        let decimals = keys
            .iter()
            .map(|&v| min_decimals(v, span))
            .max()
            .unwrap_or(0);
        Ticks {
            span,
            decimals,
            scientific,
        }
    }

    /// The label of the tick at `v`.
    pub fn label(&self, v: f64) -> String {
        if !v.is_finite() {
            return String::new();
        }
        if v.abs() <= 1e-9 * self.span {
            return "0".to_string();
        }
        if self.scientific {
            let s = format!("{v:.3e}");
            return match s.split_once('e') {
                Some((m, e)) if m.contains('.') => {
                    format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.'))
                }
                _ => s,
            };
        }
        let d = self.decimals;
        let s = format!("{v:.d$}");
        if s.trim_start_matches('-')
            .chars()
            .all(|c| c == '0' || c == '.')
        {
            "0".to_string()
        } else {
            s
        }
    }
}

/// The fewest decimals (at most 8) that show `v` to within a millionth of `span`.
fn min_decimals(v: f64, span: f64) -> usize {
    (0..8)
        .find(|&d| {
            format!("{v:.d$}")
                .parse::<f64>()
                .is_ok_and(|r| (r - v).abs() <= 1e-6 * span)
        })
        .unwrap_or(8)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels() {
        let t = Ticks::new(&(-3.1..3.1));
        assert_eq!(t.label(-3.0), "-3");
        assert_eq!(t.label(0.0), "0");
        let t = Ticks::new(&(0.0..1.4));
        assert_eq!(t.label(0.2), "0.2");
        assert_eq!(t.label(-1e-17), "0");
        assert_eq!(t.label(1.0), "1.0");
        let t = Ticks::new(&(0.0..1e-4));
        assert_eq!(t.label(2e-5), "2e-5");
        let t = Ticks::new(&(0.0..2e7));
        assert_eq!(t.label(1.5e7), "1.5e7");
    }

    #[test]
    fn minmax_keeps_spike_and_budget() {
        let mut pts: Vec<Pt> = (0..60_000)
            .map(|i| (i as f64, (i as f64 * 0.01).sin()))
            .collect();
        pts[31_234].1 = 100.0;
        pts[45_000].1 = -50.0;
        let segs = prepare(pts, Thin::MinMax);
        assert_eq!(segs.len(), 1);
        let s = &segs[0];
        assert!(s.len() <= MAX_POINTS + 2, "{}", s.len());
        assert!(s.iter().any(|p| p.1 == 100.0));
        assert!(s.iter().any(|p| p.1 == -50.0));
        assert_eq!(s[0].0, 0.0);
        assert_eq!(s[s.len() - 1].0, 59_999.0);
        assert!(s.windows(2).all(|w| w[0].0 < w[1].0));
    }

    #[test]
    fn stride_budget() {
        let pts: Vec<Pt> = (0..60_000).map(|i| (i as f64, 0.0)).collect();
        let s = downsample_stride(&pts, 4000);
        assert!(s.len() <= 4001);
        assert_eq!(s.last().unwrap().0, 59_999.0);
    }

    #[test]
    fn non_finite_split_segments() {
        let pts = vec![
            (0.0, 1.0),
            (1.0, f64::NAN),
            (2.0, 3.0),
            (3.0, 4.0),
            (f64::INFINITY, 0.0),
        ];
        let segs = prepare(pts, Thin::MinMax);
        assert_eq!(segs, vec![vec![(0.0, 1.0)], vec![(2.0, 3.0), (3.0, 4.0)]]);
    }

    #[test]
    fn ranges_are_non_degenerate() {
        let r = linear_range((f64::INFINITY, f64::NEG_INFINITY), 0.05);
        assert!(r.start < r.end);
        let r = linear_range((0.0, 0.0), 0.05);
        assert!(r.start < r.end);
        let r = linear_range((5.0, 5.0), 0.05);
        assert!(r.start < 5.0 && r.end > 5.0);
        let r = linear_range((-f64::MAX, f64::MAX), 0.05);
        assert!(r.start.is_finite() && r.end.is_finite() && r.start < r.end);
    }

    #[test]
    fn log_decision() {
        assert!(wants_log(&[1.0, 1e-5, 0.0, f64::NAN]));
        assert!(!wants_log(&[1.0, 1e-2]));
        assert!(!wants_log(&[1.0, 1e-5, -1.0]));
        assert!(!wants_log(&[0.0, 0.0]));
        assert_eq!(log_floor([0.0, 1.0, 1e-20]), Some((1e-12, 1.0)));
    }
}
