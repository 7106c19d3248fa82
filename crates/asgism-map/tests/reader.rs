//! The map reader against `map_server`'s rules on crafted images: each threshold edge,
//! negate, unknown, P2/P5/PNG, row order, origin yaw, and the validation of every
//! field.

use asgism_map::{load, Cell, Unknown};
use std::path::{Path, PathBuf};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("asgism-map-reader-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn yaml(d: &Path, image: &str, extra: &str) -> PathBuf {
    let p = d.join("map.yaml");
    std::fs::write(
        &p,
        format!(
            "# a map\nimage: {image}\nresolution: 0.5\norigin: [0.0, 0.0, 0.0]\n{extra}\
             occupied_thresh: 0.6\nfree_thresh: 0.2\n"
        ),
    )
    .unwrap();
    p
}

fn p5(w: usize, h: usize, px: &[u8]) -> Vec<u8> {
    let mut b = format!("P5\n# made by a test\n{w} {h}\n# another comment\n255\n").into_bytes();
    b.extend_from_slice(px);
    b
}

fn p2(w: usize, h: usize, px: &[u8]) -> Vec<u8> {
    let vals: Vec<String> = px.iter().map(|v| v.to_string()).collect();
    format!("P2\n{w} {h} # size\n255\n{}\n", vals.join(" ")).into_bytes()
}

fn png(w: usize, h: usize, color: png::ColorType, px: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    {
        let mut e = png::Encoder::new(&mut out, w as u32, h as u32);
        e.set_color(color);
        e.set_depth(png::BitDepth::Eight);
        let mut wr = e.write_header().unwrap();
        wr.write_image_data(px).unwrap();
    }
    out
}

/// Thresholds 0.6 = 153/255 and 0.2 = 51/255: the pixel 102 has p = 0.6 exactly (not
/// above: unknown), 101 is above (occupied), 204 has p = 0.2 exactly (not below:
/// unknown), 205 is below (free).
const EDGE_PIXELS: [u8; 6] = [0, 101, 102, 204, 205, 255];
const EDGE_CLASSES: [Cell; 6] = [
    Cell::Occupied,
    Cell::Occupied,
    Cell::Unknown,
    Cell::Unknown,
    Cell::Free,
    Cell::Free,
];

#[test]
fn threshold_edges_in_every_format() {
    let cases: Vec<(&str, &str, Vec<u8>)> = vec![
        ("p5", "m.pgm", p5(6, 1, &EDGE_PIXELS)),
        ("p2", "m.pgm", p2(6, 1, &EDGE_PIXELS)),
        (
            "png-gray",
            "m.png",
            png(6, 1, png::ColorType::Grayscale, &EDGE_PIXELS),
        ),
        (
            "png-rgb",
            "m.png",
            png(
                6,
                1,
                png::ColorType::Rgb,
                &EDGE_PIXELS
                    .iter()
                    .flat_map(|&v| [v, v, v])
                    .collect::<Vec<_>>(),
            ),
        ),
    ];
    for (name, file, bytes) in cases {
        let d = dir(name);
        std::fs::write(d.join(file), bytes).unwrap();
        let m = load(&yaml(&d, file, "")).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!((m.width, m.height), (6, 1), "{name}");
        assert_eq!(m.cells, EDGE_CLASSES, "{name}");
    }
}

#[test]
fn negate_swaps_black_and_white() {
    // negate: p = v/255; 153 is p = 0.6 (unknown), 154 occupied, 51 unknown, 50 free.
    let d = dir("negate");
    std::fs::write(d.join("m.pgm"), p5(4, 1, &[154, 153, 51, 50])).unwrap();
    let m = load(&yaml(&d, "m.pgm", "negate: 1\n")).unwrap();
    assert_eq!(
        m.cells,
        [Cell::Occupied, Cell::Unknown, Cell::Unknown, Cell::Free]
    );
}

#[test]
fn colour_and_alpha_are_averaged() {
    // RGB (255, 0, 0): mean 85, p = 170/255 > 0.6: occupied; (0, 255, 255): mean 170,
    // p = 85/255 in [0.2, 0.6]: unknown.
    let d = dir("rgb");
    std::fs::write(
        d.join("m.png"),
        png(2, 1, png::ColorType::Rgb, &[255, 0, 0, 0, 255, 255]),
    )
    .unwrap();
    assert_eq!(
        load(&yaml(&d, "m.png", "")).unwrap().cells,
        [Cell::Occupied, Cell::Unknown]
    );
    // With alpha, map_server's trinary mode averages the opacity in (Nav2 map_io.cpp:
    // "average in alpha with color channels"): an opaque black pixel has mean 63.75,
    // p = 0.75 (occupied); an opaque grey 101, mean 139.5, p = 0.453 (unknown, where
    // without alpha it is occupied); a transparent white, mean 191.25, p = 0.25
    // (unknown); an opaque white, free.
    let d = dir("alpha");
    std::fs::write(
        d.join("m.png"),
        png(
            4,
            1,
            png::ColorType::Rgba,
            &[
                0, 0, 0, 255, 101, 101, 101, 255, 255, 255, 255, 0, 255, 255, 255, 255,
            ],
        ),
    )
    .unwrap();
    assert_eq!(
        load(&yaml(&d, "m.png", "")).unwrap().cells,
        [Cell::Occupied, Cell::Unknown, Cell::Unknown, Cell::Free]
    );
    let d = dir("grey-alpha");
    std::fs::write(
        d.join("m.png"),
        png(1, 1, png::ColorType::GrayscaleAlpha, &[255, 0]),
    )
    .unwrap();
    // Mean 127.5: p = 0.5: unknown.
    assert_eq!(load(&yaml(&d, "m.png", "")).unwrap().cells, [Cell::Unknown]);
}

#[test]
fn unknown_cells_are_obstacles_unless_free() {
    let d = dir("unknown");
    std::fs::write(d.join("m.pgm"), p5(3, 1, &[0, 128, 255])).unwrap();
    let m = load(&yaml(&d, "m.pgm", "")).unwrap();
    assert_eq!(m.blocked(Unknown::Occupied), [true, true, false]);
    assert_eq!(m.blocked(Unknown::Free), [true, false, false]);
}

#[test]
fn first_image_row_is_the_top_and_origin_yaw_rotates() {
    // 2 × 2: top-left black, the rest white. In the map frame the black cell is (0, 1).
    let d = dir("rows");
    std::fs::write(d.join("m.pgm"), p5(2, 2, &[0, 255, 255, 255])).unwrap();
    let p = d.join("map.yaml");
    std::fs::write(
        &p,
        "image: m.pgm\nresolution: 0.5\norigin: [1.0, 2.0, 1.5707963267948966]\nnegate: 0\n\
         occupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\n",
    )
    .unwrap();
    let m = load(&p).unwrap();
    assert_eq!(m.cell(0, 1), Cell::Occupied);
    assert_eq!(m.cell(0, 0), Cell::Free);
    assert_eq!(m.cell(1, 1), Cell::Free);
    // Cell (0, 1) has its centre at (0.25, 0.75) in the map frame; the yaw of π/2
    // about the origin (1, 2) puts it at (1 − 0.75, 2 + 0.25).
    let c = m.centre(0, 1);
    assert!(
        (c[0] - 0.25).abs() < 1e-12 && (c[1] - 2.25).abs() < 1e-12,
        "{c:?}"
    );
    assert_eq!(m.cell_at([0.25, 2.25]), Some((0, 1)));
    assert_eq!(m.cell_at([1.25, 2.25]), None);
}

/// Every validation failure is one line naming the file and the field.
#[test]
fn bad_maps_are_refused_naming_file_and_field() {
    let cases: Vec<(&str, String, Option<Vec<u8>>, &str)> = vec![
        (
            "missing-image",
            "image: nope.pgm\nresolution: 0.5\norigin: [0, 0, 0]\noccupied_thresh: 0.6\nfree_thresh: 0.2\n".into(),
            None,
            "map.yaml: image = nope.pgm:",
        ),
        (
            "short-p5",
            "image: m.pgm\nresolution: 0.5\norigin: [0, 0, 0]\noccupied_thresh: 0.6\nfree_thresh: 0.2\n".into(),
            Some(p5(3, 3, &[0; 8])),
            "m.pgm: pixels = 8 bytes: the header's 3 × 3 needs 9 bytes",
        ),
        (
            "long-p2",
            "image: m.pgm\nresolution: 0.5\norigin: [0, 0, 0]\noccupied_thresh: 0.6\nfree_thresh: 0.2\n".into(),
            Some(p2(2, 1, &[0, 0, 0])),
            "m.pgm: pixels = 3 values: the header's 2 × 1 needs 2",
        ),
        (
            "resolution",
            "image: m.pgm\nresolution: -0.05\norigin: [0, 0, 0]\noccupied_thresh: 0.6\nfree_thresh: 0.2\n".into(),
            Some(p5(1, 1, &[0])),
            "map.yaml: resolution = -0.05: must be positive",
        ),
        (
            "order",
            "image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\noccupied_thresh: 0.2\nfree_thresh: 0.6\n".into(),
            Some(p5(1, 1, &[0])),
            "map.yaml: free_thresh = 0.6: must be below occupied_thresh = 0.2",
        ),
        (
            "cap",
            "image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\noccupied_thresh: 0.6\nfree_thresh: 0.2\n".into(),
            Some(b"P5 5000 5000 255\n\0".to_vec()),
            "m.pgm: header = 5000 × 5000: the image is larger than the cap of 16000000 cells",
        ),
        (
            "mode",
            "image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nmode: scale\noccupied_thresh: 0.6\nfree_thresh: 0.2\n".into(),
            Some(p5(1, 1, &[0])),
            "map.yaml: mode = scale: only `trinary` is supported",
        ),
        (
            "key",
            "image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nocupied_thresh: 0.6\nfree_thresh: 0.2\n".into(),
            Some(p5(1, 1, &[0])),
            "map.yaml: ocupied_thresh = 0.6: is not a map_server key",
        ),
        (
            "origin",
            "image: m.pgm\nresolution: 0.05\norigin: [0, 0]\noccupied_thresh: 0.6\nfree_thresh: 0.2\n".into(),
            Some(p5(1, 1, &[0])),
            "map.yaml: origin = [0, 0]: must be [x, y, yaw]",
        ),
        (
            "not-an-image",
            "image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\noccupied_thresh: 0.6\nfree_thresh: 0.2\n".into(),
            Some(b"GIF89a".to_vec()),
            "m.pgm: header = GIF8: is not an 8-bit PGM (P5, P2) or PNG image",
        ),
        (
            "16-bit",
            "image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\noccupied_thresh: 0.6\nfree_thresh: 0.2\n".into(),
            Some(b"P5 1 1 65535\n\0\0".to_vec()),
            "m.pgm: header = maxval 65535: must be within 1..=255",
        ),
    ];
    for (name, text, image, want) in cases {
        let d = dir(name);
        if let Some(b) = image {
            std::fs::write(d.join("m.pgm"), b).unwrap();
        }
        std::fs::write(d.join("map.yaml"), text).unwrap();
        let e = load(&d.join("map.yaml")).unwrap_err().to_string();
        assert!(e.contains(want), "{name}: {e}");
        assert!(!e.contains('\n'), "{name}: {e}");
    }
}
