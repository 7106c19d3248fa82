//! The occupied cells as few axis-aligned rectangles of whole cells.
//!
//! Each row is cut into maximal runs of blocked cells; a run that has exactly the
//! columns of a rectangle ending on the row below extends that rectangle upwards.
//! The rectangles are disjoint and their union is exactly the set of blocked cells
//! (tested by rasterising them back). A wall of one row or column is one rectangle;
//! a filled region of `r` distinct row extents is at most `r` rectangles.

use std::collections::HashMap;

/// A rectangle of cells `[i0, i1) × [j0, j1)` (`j` from the bottom row).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Rect {
    /// First column.
    pub i0: usize,
    /// One past the last column.
    pub i1: usize,
    /// First row (from the bottom).
    pub j0: usize,
    /// One past the last row.
    pub j1: usize,
}

/// Disjoint rectangles whose union is the blocked cells of a `width × height` grid
/// (`blocked` row-major from the bottom row), in order of their top row.
pub fn rectangles(width: usize, height: usize, blocked: &[bool]) -> Vec<Rect> {
    assert_eq!(blocked.len(), width * height);
    let mut done = Vec::new();
    // Rectangles still open on the previous row, by their column range.
    let mut open: HashMap<(usize, usize), Rect> = HashMap::new();
    for j in 0..height {
        let row = &blocked[j * width..(j + 1) * width];
        let mut next = HashMap::new();
        let mut i = 0;
        while i < width {
            if !row[i] {
                i += 1;
                continue;
            }
            let i0 = i;
            while i < width && row[i] {
                i += 1;
            }
            let r = match open.remove(&(i0, i)) {
                Some(r) => Rect { j1: j + 1, ..r },
                None => Rect {
                    i0,
                    i1: i,
                    j0: j,
                    j1: j + 1,
                },
            };
            next.insert((i0, i), r);
        }
        let mut closed: Vec<Rect> = open.into_values().collect();
        closed.sort_by_key(|r| (r.j0, r.i0));
        done.extend(closed);
        open = next;
    }
    let mut closed: Vec<Rect> = open.into_values().collect();
    closed.sort_by_key(|r| (r.j0, r.i0));
    done.extend(closed);
    done
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rng(state: &mut u64) -> u64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        *state >> 33
    }

    /// On random grids (sparse, dense, blocky) the rectangles cover every blocked cell
    /// exactly once and no free cell.
    #[test]
    fn union_is_exactly_the_blocked_cells() {
        let mut s = 7u64;
        for trial in 0..300 {
            let (w, h) = (1 + rng(&mut s) as usize % 40, 1 + rng(&mut s) as usize % 40);
            let density = [5, 50, 95][trial % 3];
            let blocky = trial % 2 == 0;
            let blocked: Vec<bool> = (0..w * h)
                .map(|k| {
                    let (i, j) = (k % w, k / w);
                    let key = if blocky {
                        (i / 4) * 97 + (j / 3) * 13
                    } else {
                        k
                    };
                    let mut t = key as u64 ^ (trial as u64) << 20;
                    (rng(&mut t) % 100) < density
                })
                .collect();
            let rects = rectangles(w, h, &blocked);
            let mut count = vec![0u32; w * h];
            for r in &rects {
                assert!(r.i0 < r.i1 && r.i1 <= w && r.j0 < r.j1 && r.j1 <= h);
                for j in r.j0..r.j1 {
                    for i in r.i0..r.i1 {
                        count[j * w + i] += 1;
                    }
                }
            }
            for k in 0..w * h {
                assert_eq!(count[k], u32::from(blocked[k]), "cell {k} of {w}×{h}");
            }
        }
    }

    #[test]
    fn a_filled_block_is_one_rectangle() {
        let (w, h) = (10, 8);
        let blocked: Vec<bool> = (0..w * h)
            .map(|k| (2..7).contains(&(k % w)) && (1..5).contains(&(k / w)))
            .collect();
        assert_eq!(
            rectangles(w, h, &blocked),
            vec![Rect {
                i0: 2,
                i1: 7,
                j0: 1,
                j1: 5
            }]
        );
    }
}
