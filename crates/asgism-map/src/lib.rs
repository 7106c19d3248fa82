//! Occupancy-grid maps in the ROS `map_server` / Nav2 `map_saver` format (issue #26).
//!
//! A map is a YAML file (`image`, `resolution`, `origin: [x, y, yaw]`, `negate`,
//! `occupied_thresh`, `free_thresh`, `mode`) naming an 8-bit image (PGM P5 or P2, PNG).
//! [`load`] reads both and classifies every pixel by `map_server`'s trinary rule
//! (Nav2 `map_io.cpp`, `loadMapFromFile`):
//!
//! * the pixel's shade `s ∈ [0, 1]` is the mean of its colour channels over the
//!   maximum value (for an image with alpha, the alpha channel is averaged in, as
//!   `map_server` does in trinary mode);
//! * its occupancy is `p = (max − sum)/max` (`= 1 − s`), or `p = sum/max` (`= s`)
//!   when `negate` is set, `sum` being the pixel's channel sum and `max` that of
//!   white: one division of exact integers, so `p` is the double nearest the rational
//!   occupancy and a threshold written as that rational's decimal is met exactly;
//! * occupied if `p > occupied_thresh`, free if `p < free_thresh`, else unknown.
//!
//! The image's first row is the top of the map (largest y); `origin` is the pose of
//! the lower-left corner of the lower-left pixel, its yaw rotating the whole grid about
//! that corner. Unknown cells are obstacles unless [`Unknown::Free`] is asked for.
//!
//! Each occupied cell is the closed square `[i h, (i + 1) h] × [j h, (j + 1) h]` of the
//! map frame (`h` = `resolution`, `j` counted from the bottom row). [`Distance`] gives
//! the exact signed distance to the union of those squares and its gradient
//! ([`mod@distance`]); [`rectangles`] merges the squares into few axis-aligned
//! rectangles whose union is exactly the occupied set ([`mod@rects`]).

// `!(x > 0.0)` is deliberate: it rejects NaN, which `x <= 0.0` would let through.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod distance;
pub mod image;
pub mod rects;
mod yaml;

pub use distance::{Distance, Query};
pub use rects::{rectangles, Rect};

use std::fmt;
use std::path::{Path, PathBuf};

/// Largest number of cells (`width × height`) a map may have: 16 million (e.g.
/// 4,000 × 4,000). Loading keeps about 20 bytes a cell (the classes, the distance
/// transform and the column indices of [`Distance`]), so 320 MB at the cap.
pub const MAX_CELLS: usize = 16_000_000;

/// Largest width or height of a map image (cells).
pub const MAX_SIDE: usize = 65_536;

/// A map that could not be read: one line naming the file, the field, the value and
/// what is wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MapError {
    /// The file at fault (the YAML or the image).
    pub file: String,
    /// The YAML key or the part of the image (`header`, `pixels`).
    pub field: String,
    /// The offending value.
    pub value: String,
    /// What is wrong, or the valid range.
    pub message: String,
}

impl fmt::Display for MapError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: {} = {}: {}",
            self.file, self.field, self.value, self.message
        )
    }
}

impl std::error::Error for MapError {}

impl MapError {
    pub(crate) fn new(
        file: &Path,
        field: &str,
        value: impl fmt::Display,
        message: impl Into<String>,
    ) -> Self {
        MapError {
            file: file.display().to_string(),
            field: field.into(),
            value: one_line(&value.to_string()),
            message: one_line(&message.into()),
        }
    }
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// What an unknown cell is.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Unknown {
    /// An obstacle (the default: a robot does not drive where it has not looked).
    #[default]
    Occupied,
    /// Free space.
    Free,
}

/// The class of one cell by the trinary rule.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cell {
    /// `p < free_thresh`.
    Free,
    /// `p > occupied_thresh`.
    Occupied,
    /// Neither.
    Unknown,
}

/// The `map_server` YAML (the keys of Nav2's `map_saver`).
#[derive(Clone, Debug, PartialEq)]
pub struct MapYaml {
    /// The image file, relative to the YAML's directory unless absolute.
    pub image: PathBuf,
    /// Cell side (m), positive.
    pub resolution: f64,
    /// Pose `[x, y, yaw]` (m, m, rad) of the lower-left corner of the image.
    pub origin: [f64; 3],
    /// Whether white means occupied.
    pub negate: bool,
    /// Occupancy above which a cell is occupied, in `(free_thresh, 1]`.
    pub occupied_thresh: f64,
    /// Occupancy below which a cell is free, in `[0, occupied_thresh)`.
    pub free_thresh: f64,
}

/// A loaded occupancy grid.
#[derive(Clone, Debug, PartialEq)]
pub struct OccupancyMap {
    /// Cells along x.
    pub width: usize,
    /// Cells along y.
    pub height: usize,
    /// Cell side (m).
    pub resolution: f64,
    /// Pose `[x, y, yaw]` of the lower-left corner (m, m, rad).
    pub origin: [f64; 3],
    /// Classes, row-major from the **bottom** row: cell `(i, j)` is `cells[j·width + i]`.
    pub cells: Vec<Cell>,
}

impl OccupancyMap {
    /// A map from classes given row-major from the bottom row.
    ///
    /// # Panics
    /// If `cells.len() != width·height` or `resolution` is not positive.
    pub fn new(
        width: usize,
        height: usize,
        resolution: f64,
        origin: [f64; 3],
        cells: Vec<Cell>,
    ) -> Self {
        assert_eq!(cells.len(), width * height, "cells must be width × height");
        assert!(resolution > 0.0, "resolution must be positive");
        OccupancyMap {
            width,
            height,
            resolution,
            origin,
            cells,
        }
    }

    /// The class of cell `(i, j)` (`j` from the bottom).
    pub fn cell(&self, i: usize, j: usize) -> Cell {
        self.cells[j * self.width + i]
    }

    /// Whether each cell is an obstacle, with unknown cells as `unknown` says;
    /// row-major from the bottom row.
    pub fn blocked(&self, unknown: Unknown) -> Vec<bool> {
        self.cells
            .iter()
            .map(|c| match c {
                Cell::Occupied => true,
                Cell::Free => false,
                Cell::Unknown => unknown == Unknown::Occupied,
            })
            .collect()
    }

    /// World position of the map-frame point `(u, v)` (m).
    pub fn to_world(&self, u: f64, v: f64) -> [f64; 2] {
        let (s, c) = self.origin[2].sin_cos();
        [
            self.origin[0] + c * u - s * v,
            self.origin[1] + s * u + c * v,
        ]
    }

    /// Map-frame position (m) of the world point `p`.
    pub fn to_map(&self, p: [f64; 2]) -> [f64; 2] {
        let (s, c) = self.origin[2].sin_cos();
        let (dx, dy) = (p[0] - self.origin[0], p[1] - self.origin[1]);
        [c * dx + s * dy, -s * dx + c * dy]
    }

    /// The cell containing the world point `p`, if it is on the map.
    pub fn cell_at(&self, p: [f64; 2]) -> Option<(usize, usize)> {
        let [u, v] = self.to_map(p);
        let (i, j) = ((u / self.resolution).floor(), (v / self.resolution).floor());
        (i >= 0.0 && j >= 0.0 && i < self.width as f64 && j < self.height as f64)
            .then_some((i as usize, j as usize))
    }

    /// World centre of cell `(i, j)`.
    pub fn centre(&self, i: usize, j: usize) -> [f64; 2] {
        let h = self.resolution;
        self.to_world((i as f64 + 0.5) * h, (j as f64 + 0.5) * h)
    }
}

/// The trinary class of a pixel whose channels sum to `sum` out of `max` (white)
/// (`map_server`'s rule).
pub fn classify(sum: u32, max: u32, y: &MapYaml) -> Cell {
    let p = if y.negate {
        f64::from(sum) / f64::from(max)
    } else {
        f64::from(max - sum.min(max)) / f64::from(max)
    };
    if p > y.occupied_thresh {
        Cell::Occupied
    } else if p < y.free_thresh {
        Cell::Free
    } else {
        Cell::Unknown
    }
}

/// Reads a `map_server` YAML and its image. Every failure is a [`MapError`] naming
/// the YAML or the image and the field.
pub fn load(yaml_path: &Path) -> Result<OccupancyMap, MapError> {
    let text = read_limited(yaml_path, 1 << 20, "yaml")?;
    let text = String::from_utf8(text)
        .map_err(|_| MapError::new(yaml_path, "yaml", "(bytes)", "is not UTF-8 text"))?;
    let y = yaml::parse(&text, yaml_path)?;
    let dir = yaml_path.parent().unwrap_or(Path::new(""));
    let image_path = dir.join(&y.image);
    let bytes =
        read_limited(&image_path, 64 * MAX_CELLS as u64 + (1 << 16), "image").map_err(|e| {
            MapError {
                file: yaml_path.display().to_string(),
                field: "image".into(),
                value: y.image.display().to_string(),
                message: format!("{} {}", image_path.display(), e.message),
            }
        })?;
    let img = image::decode(&bytes, &image_path)?;
    let cells = img
        .sums
        .iter()
        .map(|&s| classify(s, img.max, &y))
        .collect::<Vec<_>>();
    // Flip: the image's first row is the top of the map.
    let (w, h) = (img.width, img.height);
    let mut bottom_up = Vec::with_capacity(w * h);
    for r in (0..h).rev() {
        bottom_up.extend_from_slice(&cells[r * w..(r + 1) * w]);
    }
    Ok(OccupancyMap::new(w, h, y.resolution, y.origin, bottom_up))
}

/// Reads a regular file of at most `cap` bytes.
fn read_limited(path: &Path, cap: u64, field: &str) -> Result<Vec<u8>, MapError> {
    use std::io::Read;
    let err = |m: String| MapError::new(path, field, path.display(), m);
    let meta = std::fs::metadata(path).map_err(|e| err(format!("cannot read: {e}")))?;
    if !meta.is_file() {
        return Err(err("is not a regular file".into()));
    }
    if meta.len() > cap {
        return Err(err(format!(
            "is {} bytes, more than the cap of {cap} bytes",
            meta.len()
        )));
    }
    let mut buf = Vec::with_capacity(meta.len() as usize);
    std::fs::File::open(path)
        .and_then(|f| f.take(cap + 1).read_to_end(&mut buf))
        .map_err(|e| err(format!("cannot read: {e}")))?;
    Ok(buf)
}
