//! `[map]`: an occupancy-grid map in the ROS `map_server` format as one exact obstacle.
//!
//! The map's blocked cells (occupied, and unknown unless `unknown = "free"`) are one
//! [`Obstacle::Map`]: [`MapDistance`], the exact signed distance to the union of the
//! cell squares ([`asgism_map::Distance`]) with its gradient, behind the core's
//! [`MapField`]. Every controller, the metrics and the planner then ask the map one
//! exact query where they asked each of its rectangles before: collisions and
//! clearances are exact against the cell squares. In the cost (33) the map is one
//! penalty term `μ/(d_+² + ε)` with `map.mu`, `map.eps` (an extension of the paper,
//! whose obstacles are analytic; `asgism_core::obstacle_map`).
//!
//! The core borrows a field for `'static` (no allocation, `Copy` obstacles): each
//! distinct map (by its blocked cells, size, resolution and origin) is built once and
//! kept for the life of the process ([`field`]); loading the same map again (a
//! campaign's samples, the server's requests) reuses it. The disjoint rectangles of
//! whole cells ([`asgism_map::rectangles`]) whose union is the blocked set remain, for
//! drawing and export only ([`Obstacle::for_each_part`]).

use super::file::{CostFile, MapFile, ScenarioFile};
use crate::input::Check;
use asgism_core::obstacle::Polygon;
use asgism_core::{MapField, MapObstacle, Obstacle, Penalty};
use asgism_map::{Rect, Unknown};
use nalgebra::Vector2;
use std::hash::{Hash, Hasher};
use std::path::Path;
use std::sync::Mutex;

/// Most rectangles a map may give (drawn and exported, never on the control path):
/// 200,000.
pub const MAX_RECTANGLES: usize = 200_000;

/// Makes a relative `map.yaml` relative to `dir`, the scenario file's directory, and
/// absolute (so that the effective file written next to the results runs from
/// anywhere). Without `dir` (text not read from a file) the path is left as it is:
/// relative to the working directory.
pub(super) fn resolve(f: &mut ScenarioFile, dir: Option<&Path>) {
    let (Some(m), Some(dir)) = (f.map.as_mut(), dir) else {
        return;
    };
    let p = Path::new(&m.yaml);
    if m.yaml.is_empty() || p.is_absolute() {
        return;
    }
    if let Ok(abs) = std::path::absolute(dir.join(p)) {
        m.yaml = abs.display().to_string();
    }
}

/// The unknown-cell policy named by `map.unknown`.
pub fn unknown_policy(c: &Check, m: &MapFile) -> Result<Unknown, crate::input::InputError> {
    Ok(
        match c.one_of("map.unknown", &m.unknown, &["occupied", "free"])? {
            "free" => Unknown::Free,
            _ => Unknown::Occupied,
        },
    )
}

/// Loads the map of `[map]`; a failure names the scenario, `map.yaml` and, in the
/// message, the map file and its field.
pub fn load(c: &Check, m: &MapFile) -> Result<asgism_map::OccupancyMap, crate::input::InputError> {
    if m.yaml.is_empty() {
        return Err(c.fail("map.yaml", "\"\"", "must name a map_server YAML file"));
    }
    asgism_map::load(Path::new(&m.yaml)).map_err(|e| {
        // The YAML itself unreadable: its reason alone; else the map's file and field.
        let why = if e.field == "yaml" && Path::new(&e.file) == Path::new(&m.yaml) {
            e.message
        } else {
            e.to_string()
        };
        c.fail("map.yaml", format!("\"{}\"", m.yaml), &why)
    })
}

/// The world-frame polygon of a rectangle of cells of `map`.
pub fn rectangle_polygon(map: &asgism_map::OccupancyMap, r: &Rect) -> Polygon {
    let h = map.resolution;
    let (s, c) = map.origin[2].sin_cos();
    let o = Vector2::new(map.origin[0], map.origin[1]);
    let ex = Vector2::new(c, s);
    let ey = Vector2::new(-s, c);
    let (u0, u1) = (r.i0 as f64 * h, r.i1 as f64 * h);
    let (v0, v1) = (r.j0 as f64 * h, r.j1 as f64 * h);
    Polygon::from_half_planes(
        &[
            (ex, u1 + ex.dot(&o)),
            (-ex, -u0 - ex.dot(&o)),
            (ey, v1 + ey.dot(&o)),
            (-ey, -v0 - ey.dot(&o)),
        ],
        0.0,
    )
    .expect("a rectangle of whole cells bounds a polygon")
}

/// A map's exact distance as the core's [`MapField`], with its rectangles for drawing.
pub struct MapDistance {
    distance: asgism_map::Distance,
    rectangles: Vec<Polygon>,
    circle: (Vector2<f64>, f64),
    bbox: (Vector2<f64>, Vector2<f64>),
    fingerprint: u64,
    /// What the fingerprint hashed, compared in full before a field is reused.
    key: (usize, usize, [u64; 4], Vec<bool>),
}

impl std::fmt::Debug for MapDistance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MapDistance")
            .field("width", &self.key.0)
            .field("height", &self.key.1)
            .field("rectangles", &self.rectangles.len())
            .field("fingerprint", &format_args!("{:016x}", self.fingerprint))
            .finish()
    }
}

impl MapField for MapDistance {
    #[inline]
    fn distance(&self, p: &Vector2<f64>, cap: f64) -> (f64, Vector2<f64>) {
        let q = self.distance.query([p.x, p.y], cap);
        (q.distance, Vector2::new(q.gradient[0], q.gradient[1]))
    }

    fn bounding_circle(&self) -> (Vector2<f64>, f64) {
        self.circle
    }

    fn bounding_box(&self) -> (Vector2<f64>, Vector2<f64>) {
        self.bbox
    }

    fn for_each_rectangle(&self, f: &mut dyn FnMut(&Polygon)) {
        self.rectangles.iter().for_each(f);
    }

    fn fingerprint(&self) -> u64 {
        self.fingerprint
    }

    /// [`asgism_map::Distance::grid`]: a map of yaw 0 answers a whole grid by the lower
    /// envelope of each row.
    fn distance_grid(
        &self,
        origin: &Vector2<f64>,
        step: f64,
        nx: usize,
        ny: usize,
        out: &mut [f64],
    ) -> bool {
        self.distance.grid(origin.x, origin.y, step, nx, ny, out)
    }
}

impl MapDistance {
    /// The number of rectangles of blocked cells.
    pub fn rectangle_count(&self) -> usize {
        self.rectangles.len()
    }

    /// The exact distance structure.
    pub fn exact(&self) -> &asgism_map::Distance {
        &self.distance
    }
}

/// The fields built so far, kept for the life of the process (see the module docs).
static FIELDS: Mutex<Vec<&'static MapDistance>> = Mutex::new(Vec::new());

/// The field of `map` with unknown cells as `unknown`, built once per distinct map and
/// kept for the life of the process; `None` when the map has no blocked cell. Fails
/// (with the message) when it has more than [`MAX_RECTANGLES`] rectangles.
pub fn field(
    map: &asgism_map::OccupancyMap,
    unknown: Unknown,
) -> Result<Option<&'static MapDistance>, String> {
    let blocked = map.blocked(unknown);
    if !blocked.iter().any(|&b| b) {
        return Ok(None);
    }
    let geometry = [
        map.resolution.to_bits(),
        map.origin[0].to_bits(),
        map.origin[1].to_bits(),
        map.origin[2].to_bits(),
    ];
    let key = (map.width, map.height, geometry, blocked);
    let mut hasher = std::hash::DefaultHasher::new();
    key.hash(&mut hasher);
    let fingerprint = hasher.finish();
    let mut fields = FIELDS.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(f) = fields
        .iter()
        .find(|f| f.fingerprint == fingerprint && f.key == key)
    {
        return Ok(Some(*f));
    }
    let rects = asgism_map::rectangles(map.width, map.height, &key.3);
    if rects.len() > MAX_RECTANGLES {
        return Err(format!(
            "gives {} rectangles of blocked cells, more than the cap of {MAX_RECTANGLES}",
            rects.len()
        ));
    }
    let rectangles: Vec<Polygon> = rects.iter().map(|r| rectangle_polygon(map, r)).collect();
    let (mut lo, mut hi) = (
        Vector2::repeat(f64::INFINITY),
        Vector2::repeat(f64::NEG_INFINITY),
    );
    for v in rectangles.iter().flat_map(|p| p.vertex_slice()) {
        lo = lo.inf(v);
        hi = hi.sup(v);
    }
    let c = (lo + hi) / 2.0;
    let r = rectangles
        .iter()
        .flat_map(|p| p.vertex_slice())
        .map(|v| (v - c).norm())
        .fold(0.0, f64::max);
    let built: &'static MapDistance = Box::leak(Box::new(MapDistance {
        distance: asgism_map::Distance::new(map, unknown),
        rectangles,
        circle: (c, r * (1.0 + 1e-12) + 1e-12),
        bbox: (lo, hi),
        fingerprint,
        key,
    }));
    fields.push(built);
    Ok(Some(built))
}

/// The penalty term of the map of `[map]`: one [`Obstacle::Map`] (none when the map
/// has no blocked cell).
pub fn penalties(
    c: &Check,
    m: &MapFile,
    cost: &CostFile,
) -> Result<Vec<Penalty>, crate::input::InputError> {
    let unknown = unknown_policy(c, m)?;
    let mu = c.non_negative("map.mu", m.mu.unwrap_or(cost.mu))?;
    let eps = c.positive("map.eps", m.eps.unwrap_or(cost.eps))?;
    let map = load(c, m)?;
    let field =
        field(&map, unknown).map_err(|why| c.fail("map.yaml", format!("\"{}\"", m.yaml), &why))?;
    Ok(field
        .into_iter()
        .map(|f| Penalty {
            obstacle: Obstacle::Map(MapObstacle { field: f }),
            mu,
            eps,
        })
        .collect())
}
