//! Map images: 8-bit PGM (binary P5 and ASCII P2, `#` comments in the header) and
//! PNG (grey, grey + alpha, RGB, RGBA, palette; 16-bit channels are reduced to 8).
//! Each pixel keeps the sum of its channels, alpha included (`map_server`'s trinary
//! mode averages it in), and the largest such sum: its shade is their ratio.

use crate::{MapError, MAX_CELLS, MAX_SIDE};
use std::path::Path;

/// A decoded image: pixel sums row-major from the **top** row, as stored.
#[derive(Clone, Debug, PartialEq)]
pub struct Shades {
    /// Pixels per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Sum of each pixel's channels (0 black), top row first.
    pub sums: Vec<u32>,
    /// The sum of a white pixel: maxval times the number of channels.
    pub max: u32,
}

/// Decodes a PGM or PNG image by its magic bytes.
pub fn decode(bytes: &[u8], file: &Path) -> Result<Shades, MapError> {
    if bytes.starts_with(b"P5") || bytes.starts_with(b"P2") {
        pgm(bytes, file)
    } else if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        png_image(bytes, file)
    } else {
        Err(MapError::new(
            file,
            "header",
            printable_magic(bytes),
            "is not an 8-bit PGM (P5, P2) or PNG image",
        ))
    }
}

fn printable_magic(b: &[u8]) -> String {
    b.iter()
        .take(4)
        .map(|&c| {
            if c.is_ascii_graphic() {
                (c as char).to_string()
            } else {
                format!("\\x{c:02x}")
            }
        })
        .collect()
}

fn check_size(file: &Path, w: usize, h: usize) -> Result<(), MapError> {
    if w == 0 || h == 0 {
        return Err(MapError::new(
            file,
            "header",
            format!("{w} × {h}"),
            "the image has no pixels",
        ));
    }
    if w > MAX_SIDE || h > MAX_SIDE || w.saturating_mul(h) > MAX_CELLS {
        return Err(MapError::new(
            file,
            "header",
            format!("{w} × {h}"),
            format!("the image is larger than the cap of {MAX_CELLS} cells ({MAX_SIDE} a side)"),
        ));
    }
    Ok(())
}

/// Header tokens of a PGM: magic, width, height, maxval; `#` starts a comment to the
/// end of the line. Returns the tokens and the offset just after the single white
/// space that ends the header.
fn pgm_header(bytes: &[u8], file: &Path) -> Result<([u64; 3], usize), MapError> {
    let mut pos = 2;
    let mut vals = [0u64; 3];
    for (k, name) in ["width", "height", "maxval"].iter().enumerate() {
        loop {
            match bytes.get(pos) {
                Some(b'#') => {
                    while bytes.get(pos).is_some_and(|&c| c != b'\n' && c != b'\r') {
                        pos += 1;
                    }
                }
                Some(c) if c.is_ascii_whitespace() => pos += 1,
                _ => break,
            }
        }
        let start = pos;
        while bytes.get(pos).is_some_and(u8::is_ascii_digit) {
            pos += 1;
        }
        let tok = std::str::from_utf8(&bytes[start..pos]).unwrap_or("");
        vals[k] = tok.parse().map_err(|_| {
            MapError::new(
                file,
                "header",
                printable_magic(&bytes[start..]),
                format!("the PGM {name} must be a whole number"),
            )
        })?;
    }
    // Exactly one white-space byte ends the header.
    if !bytes.get(pos).is_some_and(u8::is_ascii_whitespace) {
        return Err(MapError::new(
            file,
            "header",
            "(maxval)",
            "the PGM maxval must be followed by white space",
        ));
    }
    Ok((vals, pos + 1))
}

fn pgm(bytes: &[u8], file: &Path) -> Result<Shades, MapError> {
    let ascii = bytes.starts_with(b"P2");
    let ([w, h, maxval], data) = pgm_header(bytes, file)?;
    let (w, h) = (
        usize::try_from(w).unwrap_or(usize::MAX),
        usize::try_from(h).unwrap_or(usize::MAX),
    );
    check_size(file, w, h)?;
    if !(1..=255).contains(&maxval) {
        return Err(MapError::new(
            file,
            "header",
            format!("maxval {maxval}"),
            "must be within 1..=255 (8-bit PGM only)",
        ));
    }
    let n = w * h;
    let mut shades = Vec::with_capacity(n);
    if ascii {
        let text = std::str::from_utf8(&bytes[data..])
            .map_err(|_| MapError::new(file, "pixels", "(bytes)", "P2 pixel data must be ASCII"))?;
        // Comments may also appear among the pixels of a P2 file.
        let tokens = text
            .lines()
            .flat_map(|l| l.split('#').next().unwrap_or("").split_whitespace());
        let mut count = 0usize;
        for t in tokens {
            count += 1;
            if count > n {
                continue;
            }
            let v: u64 = t.parse().map_err(|_| {
                MapError::new(file, "pixels", t, "a P2 pixel must be a whole number")
            })?;
            if v > maxval {
                return Err(MapError::new(
                    file,
                    "pixels",
                    v,
                    format!("a pixel exceeds the header's maxval {maxval}"),
                ));
            }
            shades.push(v as u32);
        }
        if count != n {
            return Err(MapError::new(
                file,
                "pixels",
                format!("{count} values"),
                format!("the header's {w} × {h} needs {n}"),
            ));
        }
    } else {
        let px = &bytes[data..];
        if px.len() != n {
            return Err(MapError::new(
                file,
                "pixels",
                format!("{} bytes", px.len()),
                format!("the header's {w} × {h} needs {n} bytes"),
            ));
        }
        for &v in px {
            if u64::from(v) > maxval {
                return Err(MapError::new(
                    file,
                    "pixels",
                    v,
                    format!("a pixel exceeds the header's maxval {maxval}"),
                ));
            }
            shades.push(u32::from(v));
        }
    }
    Ok(Shades {
        width: w,
        height: h,
        sums: shades,
        max: maxval as u32,
    })
}

fn png_image(bytes: &[u8], file: &Path) -> Result<Shades, MapError> {
    let bad = |e: png::DecodingError| MapError::new(file, "pixels", "(PNG)", e.to_string());
    let mut dec = png::Decoder::new(std::io::Cursor::new(bytes));
    dec.set_transformations(png::Transformations::normalize_to_color8());
    // The header alone first: refuse an oversized image before allocating its pixels.
    let mut reader = dec.read_info().map_err(bad)?;
    let (w, h) = (reader.info().width as usize, reader.info().height as usize);
    check_size(file, w, h)?;
    let mut buf = vec![0; reader.output_buffer_size()];
    let frame = reader.next_frame(&mut buf).map_err(bad)?;
    let channels = frame.color_type.samples();
    let stride = frame.line_size;
    if frame.width as usize != w || frame.height as usize != h {
        return Err(MapError::new(
            file,
            "pixels",
            format!("{} × {}", frame.width, frame.height),
            format!("the frame disagrees with the header's {w} × {h}"),
        ));
    }
    let mut shades = Vec::with_capacity(w * h);
    for r in 0..h {
        let row = &buf[r * stride..r * stride + w * channels];
        for px in row.chunks_exact(channels) {
            let sum: u32 = px.iter().map(|&c| u32::from(c)).sum();
            shades.push(sum);
        }
    }
    Ok(Shades {
        width: w,
        height: h,
        sums: shades,
        max: 255 * channels as u32,
    })
}
