//! ROS map_server maps (docs/maps.md): a YAML file and its image (PGM P5 or P2, or PNG)
//! into an [`OccupancyMap`].
//!
//! The rules are map_server's (as Nav2's `map_io` applies them): pixel p in 0..255
//! (the mean of R, G and B for colour) gives occ = (255 − p) / 255, or p / 255 with
//! `negate`. In `trinary` mode (the default) occ > `occupied_thresh` is 100, occ <
//! `free_thresh` is 0, anything between −1. In `scale` mode a pixel that is not
//! opaque is −1, the thresholds give 100 and 0, and between them the value is
//! rint(100 (occ − free) / (occupied − free)). In `raw` mode the pixel is the value
//! (0..100; anything else, 255 included, is −1). The image's top row is the map's
//! last: row y of the map is image row height − 1 − y.
//!
//! Pure: the caller reads the files (the YAML's `image` is relative to it).

use crate::occupancy::{check_size, MapError, OccupancyMap};
use serde::Deserialize;

/// Why a map could not be imported; each names the key, or the byte offset.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RosMapError {
    /// The YAML is malformed, or a key is missing or of the wrong type.
    #[error("map YAML: {0}")]
    Yaml(String),
    /// A key holds a value map_server cannot use.
    #[error("map YAML: {key}: {message}")]
    Key {
        /// The key.
        key: &'static str,
        /// What is wrong.
        message: String,
    },
    /// A PGM image breaks its format.
    #[error("PGM at byte {offset}: {message}")]
    Pgm {
        /// Offset in the file.
        offset: usize,
        /// What is wrong there.
        message: String,
    },
    /// A PNG image could not be decoded.
    #[error("PNG: {0}")]
    Png(String),
    /// The image is neither PGM nor PNG.
    #[error("the image is neither a PGM (P5 or P2) nor a PNG (its first bytes are {0:?})")]
    UnknownImage(Vec<u8>),
    /// The map the file describes breaks a rule of the map model.
    #[error("map: {0}")]
    Map(#[from] MapError),
}

/// How pixels become occupancies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Occupied, free or unknown by the two thresholds (map_server's default).
    Trinary,
    /// Thresholds, and a linear scale between them.
    Scale,
    /// The pixel value is the occupancy.
    Raw,
}

/// The YAML file's keys.
#[derive(Clone, Debug, PartialEq)]
pub struct MapYaml {
    /// The image's path, relative to the YAML file.
    pub image: String,
    /// Metres per pixel.
    pub resolution: f64,
    /// Pose of the lower-left pixel: x, y, yaw.
    pub origin: [f64; 3],
    /// Whether white means occupied.
    pub negate: bool,
    /// Above this occ a cell is occupied.
    pub occupied_thresh: f64,
    /// Below this occ a cell is free.
    pub free_thresh: f64,
    /// How pixels become values.
    pub mode: Mode,
}

/// `negate` is written 0 / 1 by map_saver, true / false by hand.
#[derive(Deserialize)]
#[serde(untagged)]
enum Flag {
    Int(i64),
    Bool(bool),
}

#[derive(Deserialize)]
struct RawYaml {
    image: String,
    resolution: f64,
    origin: Vec<f64>,
    #[serde(default)]
    negate: Option<Flag>,
    occupied_thresh: f64,
    free_thresh: f64,
    #[serde(default)]
    mode: Option<String>,
}

/// Reads the YAML file's keys (other keys are ignored, as map_server does).
pub fn parse_yaml(text: &str) -> Result<MapYaml, RosMapError> {
    let raw: RawYaml =
        serde_saphyr::from_str(text).map_err(|e| RosMapError::Yaml(e.to_string()))?;
    let key = |key, message: String| RosMapError::Key { key, message };
    if raw.image.trim().is_empty() {
        return Err(key("image", "must name the image file".into()));
    }
    if !(raw.resolution.is_finite()
        && raw.resolution > 0.0
        && raw.resolution <= crate::occupancy::MAX_RESOLUTION)
    {
        return Err(key(
            "resolution",
            format!(
                "must be a number > 0 and at most {} m (got {})",
                crate::occupancy::MAX_RESOLUTION,
                crate::occupancy::shown(raw.resolution)
            ),
        ));
    }
    let bounded = |v: f64| v.is_finite() && v.abs() <= crate::occupancy::MAX_ORIGIN;
    let origin: [f64; 3] = match raw.origin.as_slice() {
        &[x, y, yaw] if bounded(x) && bounded(y) && bounded(yaw) => [x, y, yaw],
        other => {
            return Err(key(
                "origin",
                format!(
                    "must be three numbers [x, y, yaw], each from -{m} to {m} (got {other:?})",
                    m = crate::occupancy::MAX_ORIGIN
                ),
            ))
        }
    };
    let negate = match raw.negate {
        None | Some(Flag::Int(0)) | Some(Flag::Bool(false)) => false,
        Some(Flag::Int(1)) | Some(Flag::Bool(true)) => true,
        Some(Flag::Int(n)) => return Err(key("negate", format!("must be 0 or 1 (got {n})"))),
    };
    for (name, v) in [
        ("occupied_thresh", raw.occupied_thresh),
        ("free_thresh", raw.free_thresh),
    ] {
        if !(0.0..=1.0).contains(&v) {
            return Err(key(name, format!("must lie in 0..1 (got {v})")));
        }
    }
    if raw.free_thresh > raw.occupied_thresh {
        return Err(key(
            "free_thresh",
            format!(
                "{} is above occupied_thresh {}",
                raw.free_thresh, raw.occupied_thresh
            ),
        ));
    }
    let mode = match raw.mode.as_deref() {
        None | Some("trinary") => Mode::Trinary,
        Some("scale") => Mode::Scale,
        Some("raw") => Mode::Raw,
        Some(other) => {
            return Err(key(
                "mode",
                format!("{other:?} is not trinary, scale or raw"),
            ))
        }
    };
    Ok(MapYaml {
        image: raw.image,
        resolution: raw.resolution,
        origin,
        negate,
        occupied_thresh: raw.occupied_thresh,
        free_thresh: raw.free_thresh,
        mode,
    })
}

/// A decoded image: per pixel, top row first, the grey value (mean of R, G, B)
/// and the alpha (255 where the image has none).
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Grey values, row-major from the top-left pixel.
    pub grey: Vec<u8>,
    /// Alpha values, the same order.
    pub alpha: Vec<u8>,
}

/// Decodes a PGM (P5 or P2) or PNG image, told apart by its first bytes.
pub fn decode_image(bytes: &[u8]) -> Result<Image, RosMapError> {
    if bytes.starts_with(b"P5") || bytes.starts_with(b"P2") {
        decode_pgm(bytes)
    } else if bytes.starts_with(b"\x89PNG") {
        decode_png(bytes)
    } else {
        Err(RosMapError::UnknownImage(
            bytes.iter().take(4).copied().collect(),
        ))
    }
}

/// The PGM header's tokens and where the pixels start.
struct PgmCursor<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl PgmCursor<'_> {
    fn error(&self, offset: usize, message: impl Into<String>) -> RosMapError {
        RosMapError::Pgm {
            offset,
            message: message.into(),
        }
    }

    /// Skips whitespace and `#` comments.
    fn skip_blank(&mut self) {
        while self.at < self.bytes.len() {
            match self.bytes[self.at] {
                b'#' => {
                    while self.at < self.bytes.len() && self.bytes[self.at] != b'\n' {
                        self.at += 1;
                    }
                }
                b' ' | b'\t' | b'\n' | b'\r' | 0x0b | 0x0c => self.at += 1,
                _ => break,
            }
        }
    }

    /// The next decimal number, naming `what` it should be.
    fn number(&mut self, what: &str) -> Result<u64, RosMapError> {
        self.skip_blank();
        let start = self.at;
        while self.at < self.bytes.len() && self.bytes[self.at].is_ascii_digit() {
            self.at += 1;
        }
        if start == self.at {
            return Err(if start == self.bytes.len() {
                self.error(start, format!("the file ends where the {what} should be"))
            } else {
                self.error(start, format!("expected the {what} (a decimal number)"))
            });
        }
        std::str::from_utf8(&self.bytes[start..self.at])
            .ok()
            .and_then(|s| s.parse::<u64>().ok())
            .ok_or_else(|| self.error(start, format!("the {what} is too large")))
    }
}

fn decode_pgm(bytes: &[u8]) -> Result<Image, RosMapError> {
    let binary = bytes.starts_with(b"P5");
    let mut c = PgmCursor { bytes, at: 2 };
    if !c
        .bytes
        .get(2)
        .is_some_and(|b| b.is_ascii_whitespace() || *b == b'#')
    {
        return Err(c.error(2, "expected whitespace after the magic number"));
    }
    let width_at = c.at;
    let width = c.number("width")?;
    let height = c.number("height")?;
    let max_at = c.at;
    let maxval = c.number("maximum grey value")?;
    if width == 0 || height == 0 {
        return Err(c.error(width_at, format!("the image is {width} x {height}: empty")));
    }
    if !(1..=65535).contains(&maxval) {
        return Err(c.error(
            max_at,
            format!("maximum grey value {maxval} is not in 1..65535"),
        ));
    }
    let (w, h) = (width as usize, height as usize);
    check_size(w, h)?;
    let n = w * h;
    let scale = |v: u64| ((v * 255 + maxval / 2) / maxval) as u8;
    let mut grey = Vec::with_capacity(n);
    if binary {
        // Exactly one whitespace byte separates the header from the pixels.
        if !c.bytes.get(c.at).is_some_and(|b| b.is_ascii_whitespace()) {
            return Err(c.error(c.at, "expected one whitespace byte before the pixels"));
        }
        let data = c.at + 1;
        let per = if maxval < 256 { 1 } else { 2 };
        let need = n * per;
        let have = bytes.len().saturating_sub(data);
        if have < need {
            return Err(c.error(
                data,
                format!("pixel data: {w} x {h} pixels need {need} bytes, the file has {have}"),
            ));
        }
        for k in 0..n {
            let v = if per == 1 {
                u64::from(bytes[data + k])
            } else {
                u64::from(u16::from_be_bytes([
                    bytes[data + 2 * k],
                    bytes[data + 2 * k + 1],
                ]))
            };
            if v > maxval {
                return Err(c.error(
                    data + per * k,
                    format!("pixel {k} is {v}, above the maximum grey value {maxval}"),
                ));
            }
            grey.push(scale(v));
        }
    } else {
        for k in 0..n {
            let at = {
                c.skip_blank();
                c.at
            };
            let v = c.number(&format!("value of pixel {k}"))?;
            if v > maxval {
                return Err(c.error(
                    at,
                    format!("pixel {k} is {v}, above the maximum grey value {maxval}"),
                ));
            }
            grey.push(scale(v));
        }
    }
    Ok(Image {
        width: w,
        height: h,
        grey,
        alpha: vec![255; n],
    })
}

fn decode_png(bytes: &[u8]) -> Result<Image, RosMapError> {
    let png_error = |e: png::DecodingError| RosMapError::Png(e.to_string());
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    decoder.set_transformations(png::Transformations::normalize_to_color8());
    let mut reader = decoder.read_info().map_err(png_error)?;
    let (width, height) = reader.info().size();
    let (w, h) = (width as usize, height as usize);
    // Checked before the frame buffer is allocated.
    check_size(w, h)?;
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| RosMapError::Png("the image does not fit in memory".into()))?;
    let mut buffer = vec![0; size];
    let frame = reader.next_frame(&mut buffer).map_err(png_error)?;
    let channels = frame.color_type.samples();
    let mut grey = Vec::with_capacity(w * h);
    let mut alpha = Vec::with_capacity(w * h);
    for row in buffer.chunks(frame.line_size).take(h) {
        for px in row.chunks(channels).take(w) {
            let (g, a) = match px {
                [g] => (*g, 255),
                [g, a] => (*g, *a),
                [r, g, b] => (mean(*r, *g, *b), 255),
                [r, g, b, a] => (mean(*r, *g, *b), *a),
                _ => return Err(RosMapError::Png(format!("{channels} samples per pixel"))),
            };
            grey.push(g);
            alpha.push(a);
        }
    }
    Ok(Image {
        width: w,
        height: h,
        grey,
        alpha,
    })
}

fn mean(r: u8, g: u8, b: u8) -> u8 {
    ((u16::from(r) + u16::from(g) + u16::from(b) + 1) / 3) as u8
}

/// The map `yaml` and its decoded image describe, named `name`.
pub fn occupancy(yaml: &MapYaml, image: &Image, name: &str) -> Result<OccupancyMap, RosMapError> {
    let (w, h) = (image.width, image.height);
    let mut data = vec![-1i8; check_size(w, h)?];
    for row in 0..h {
        // The image's top row is the map's last.
        let y = h - 1 - row;
        for x in 0..w {
            let k = row * w + x;
            let p = image.grey[k];
            let occ = if yaml.negate {
                f64::from(p) / 255.0
            } else {
                f64::from(255 - p) / 255.0
            };
            data[y * w + x] = match yaml.mode {
                Mode::Trinary if occ > yaml.occupied_thresh => 100,
                Mode::Trinary if occ < yaml.free_thresh => 0,
                Mode::Trinary => -1,
                Mode::Scale if image.alpha[k] < 255 => -1,
                Mode::Scale if occ > yaml.occupied_thresh => 100,
                Mode::Scale if occ < yaml.free_thresh => 0,
                Mode::Scale => {
                    let ratio =
                        (occ - yaml.free_thresh) / (yaml.occupied_thresh - yaml.free_thresh);
                    (100.0 * ratio).round_ties_even() as i8
                }
                Mode::Raw if p <= 100 => p as i8,
                Mode::Raw => -1,
            };
        }
    }
    let map = OccupancyMap {
        name: name.to_string(),
        resolution: yaml.resolution,
        origin: yaml.origin,
        width: w,
        height: h,
        data,
    };
    map.validate()?;
    Ok(map)
}

/// Reads a whole map: the YAML text, the bytes of the image it names, a name.
pub fn import(yaml_text: &str, image: &[u8], name: &str) -> Result<OccupancyMap, RosMapError> {
    let yaml = parse_yaml(yaml_text)?;
    occupancy(&yaml, &decode_image(image)?, name)
}

/// The grey value map_saver writes for a cell: 254 free, 0 occupied, 205 unknown;
/// a value between 0 and 100 scaled linearly (255 (100 − v) / 100, rounded), so
/// that reading the image back in `trinary` mode with map_server's default
/// thresholds gives 0, 100 and -1 back.
pub fn grey_of(value: i8) -> u8 {
    match value {
        0 => 254,
        100 => 0,
        v if v < 0 => 205,
        v => ((255.0 * f64::from(100 - v)) / 100.0).round() as u8,
    }
}

/// The map as the PNG image map_saver would write: 8-bit grey, one pixel per
/// cell, the map's last row at the top.
pub fn png(map: &OccupancyMap) -> Vec<u8> {
    let (w, h) = (map.width, map.height);
    let mut pixels = Vec::with_capacity(w * h);
    for row in map.data.chunks_exact(w).rev() {
        pixels.extend(row.iter().map(|&v| grey_of(v)));
    }
    let mut bytes = Vec::new();
    {
        // Validated maps have at most MAX_CELLS cells, so both sides fit in u32.
        let mut enc = png::Encoder::new(&mut bytes, w as u32, h as u32);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header().expect("writing to memory");
        writer.write_image_data(&pixels).expect("writing to memory");
    }
    bytes
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn png_export_reads_back_as_the_same_map() {
        let mut data = vec![0i8; 7 * 5];
        data[3] = 100;
        data[12] = -1;
        data[7 * 4 + 6] = 100;
        data[20] = 30;
        let map = OccupancyMap {
            name: "export".into(),
            resolution: 0.05,
            origin: [-1.0, -2.0, 0.0],
            width: 7,
            height: 5,
            data,
        };
        let back = import(YAML, &png(&map), "export").unwrap();
        let mut expected = map.clone();
        // 30 is grey 179, occ 0.298: between the thresholds, unknown in trinary.
        expected.data[20] = -1;
        assert_eq!(back, expected);
        assert_eq!(grey_of(30), 179);
    }

    const YAML: &str = "image: lab.pgm\nresolution: 0.05\norigin: [-1.0, -2.0, 0.0]\n\
                        negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";

    /// map_saver's three values in a 3 x 2 P5 image: top row occupied, free,
    /// unknown; bottom row free, unknown, occupied.
    fn p5() -> Vec<u8> {
        let mut f = b"P5\n# written by a test\n3 2\n255\n".to_vec();
        f.extend([0, 254, 205, 254, 205, 0]);
        f
    }

    #[test]
    fn trinary_rows_flip_and_values_follow_the_thresholds() {
        let m = import(YAML, &p5(), "lab").unwrap();
        assert_eq!((m.width, m.height, m.resolution), (3, 2, 0.05));
        assert_eq!(m.origin, [-1.0, -2.0, 0.0]);
        // Map row 0 is the image's bottom row.
        assert_eq!(m.data, vec![0, -1, 100, 100, 0, -1]);
        // P2 of the same pixels, with maxval 15 scaled to 0..255.
        let p2 = b"P2 3 2 15\n0 15 12\n15 12 0\n";
        let m2 = import(YAML, p2, "lab").unwrap();
        assert_eq!(m2.data, m.data);
        // map_saver's unknown 205 is occ 0.196: unknown at free_thresh 0.196, free
        // at 0.25 (docs/maps.md gives both thresholds; the rule decides).
        let loose = import(&YAML.replace("0.196", "0.25"), &p5(), "lab").unwrap();
        assert_eq!(loose.data, vec![0, 0, 100, 100, 0, 0]);
        // negate: white is occupied, and map_saver's grey 205 (occ 0.80) with it.
        let neg = YAML.replace("negate: 0", "negate: 1");
        let m3 = import(&neg, &p5(), "lab").unwrap();
        assert_eq!(m3.data, vec![100, 100, 0, 0, 100, 100]);
    }

    #[test]
    fn resolutions_and_origins_past_physical_bounds_are_refused_by_key() {
        let huge = YAML.replace("resolution: 0.05", "resolution: 1e308");
        let e = import(&huge, &p5(), "lab").unwrap_err().to_string();
        assert!(
            e.contains("resolution") && e.contains("at most 100 m"),
            "{e}"
        );
        let far = YAML.replace("[-1.0, -2.0, 0.0]", "[1.0e308, -2.0, 0.0]");
        assert_ne!(far, YAML, "the test's YAML has that origin");
        let e = import(&far, &p5(), "lab").unwrap_err().to_string();
        assert!(e.contains("origin") && e.contains("from -1000000"), "{e}");
    }

    #[test]
    fn scale_and_raw_modes() {
        let mut f = b"P5 4 1 255 ".to_vec();
        // occ = (255 - p) / 255: 1.0, 0.0, 0.4235, 0.3
        f.extend([0, 255, 147, 178]);
        let yaml = YAML.replace("negate: 0", "mode: scale");
        let m = import(&yaml, &f, "s").unwrap();
        let ratio = |occ: f64| (100.0 * (occ - 0.196) / (0.65 - 0.196)).round() as i8;
        assert_eq!(
            m.data,
            vec![100, 0, ratio(108.0 / 255.0), ratio(77.0 / 255.0)]
        );
        let yaml = YAML.replace("negate: 0", "mode: raw");
        let mut f = b"P5 3 1 255 ".to_vec();
        f.extend([0, 100, 255]);
        assert_eq!(import(&yaml, &f, "r").unwrap().data, vec![0, 100, -1]);
    }

    #[test]
    fn errors_name_the_key_or_the_byte() {
        let e = import(&YAML.replace("resolution: 0.05\n", ""), &p5(), "x").unwrap_err();
        assert!(e.to_string().contains("resolution"), "{e}");
        let e = import(&YAML.replace("[-1.0, -2.0, 0.0]", "[1, 2]"), &p5(), "x").unwrap_err();
        assert!(
            e.to_string().starts_with("map YAML: origin: must be three"),
            "{e}"
        );
        let e = import(&YAML.replace("0.196", "0.9"), &p5(), "x").unwrap_err();
        assert!(
            e.to_string()
                .contains("free_thresh: 0.9 is above occupied_thresh"),
            "{e}"
        );
        let e = import(&format!("{YAML}mode: fuzzy\n"), &p5(), "x").unwrap_err();
        assert!(e.to_string().contains("\"fuzzy\" is not trinary"), "{e}");
        let e = import("image: [", &p5(), "x").unwrap_err();
        assert!(e.to_string().starts_with("map YAML:"), "{e}");
        let mut short = p5();
        short.pop();
        let e = import(YAML, &short, "x").unwrap_err();
        assert_eq!(
            e.to_string(),
            "PGM at byte 31: pixel data: 3 x 2 pixels need 6 bytes, the file has 5"
        );
        let e = import(YAML, b"P5 3 x 255 ", "x").unwrap_err();
        assert_eq!(
            e.to_string(),
            "PGM at byte 5: expected the height (a decimal number)"
        );
        let e = import(YAML, b"P5 100000 100000 255 ", "x").unwrap_err();
        assert!(e.to_string().contains("over the limit"), "{e}");
        let e = import(YAML, b"GIF89a", "x").unwrap_err();
        assert!(e.to_string().starts_with("the image is neither"), "{e}");
        let e = import(YAML, b"\x89PNG\r\n\x1a\nbroken", "x").unwrap_err();
        assert!(e.to_string().starts_with("PNG:"), "{e}");
    }

    /// A PNG written with the `png` crate's encoder: RGBA, so both the mean of the
    /// channels and, in scale mode, the alpha count.
    #[test]
    fn png_colour_and_alpha() {
        let mut bytes = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut bytes, 2, 2);
            enc.set_color(png::ColorType::Rgba);
            enc.set_depth(png::BitDepth::Eight);
            let mut w = enc.write_header().unwrap();
            // Top row: black, white; bottom: mid grey (205 as a colour mean), white
            // but half transparent.
            w.write_image_data(&[
                0, 0, 0, 255, 255, 255, 255, 255, 200, 205, 210, 255, 255, 255, 255, 128,
            ])
            .unwrap();
        }
        let m = import(YAML, &bytes, "p").unwrap();
        assert_eq!(m.data, vec![-1, 0, 100, 0]);
        let m = import(&YAML.replace("negate: 0", "mode: scale"), &bytes, "p").unwrap();
        assert_eq!(m.data[1], -1, "not opaque: unknown in scale mode");
    }
}
