//! ROS `map_server` maps: PGM/PNG images plus their YAML metadata.
//!
//! Decoding follows nav2_map_server's `loadMapFromFile` (GraphicsMagick,
//! 16-bit quantum build) pixel by pixel:
//!
//! - **Formats**: PGM binary `P5` and ASCII `P2` (maxval 1–65535, `#`
//!   comments in the header, 16-bit samples big-endian), and PNG via the
//!   `png` crate (gray, gray+alpha, RGB, RGBA, palette and low bit depths
//!   expanded, `tRNS` becomes alpha; 8 and 16 bit).
//! - **Shade**: the mean of the colour channels (gray counts as R = G = B)
//!   divided by the maximum sample value, so `shade ∈ [0, 1]`; for 8-bit
//!   images this is `v / 255`, and 16-bit (or other maxval) images are
//!   normalised exactly, without first rounding to 8 bits. In **trinary**
//!   mode an image that has an alpha channel averages alpha in as a fourth
//!   channel (opaque = 1), exactly like map_server; other modes ignore alpha
//!   for the shade.
//! - **Occupancy** `p = 1 − shade`, or `p = shade` when `negate`.
//! - **trinary** (default): `p > occupied_thresh` → 100,
//!   `p < free_thresh` → 0, otherwise −1. Comparisons are strict, as in
//!   nav2 (not `>=`/`<=`).
//! - **scale**: a pixel whose alpha is not fully opaque → −1; otherwise as
//!   trinary for the two ends, and in between
//!   `rint(100 · (p − free) / (occupied − free))` (round half to even).
//! - **raw**: `round(255 · shade)` passed through when it is in `0..=100`
//!   (negate is ignored, as in nav2); brighter pixels (> 100) become −1
//!   (unknown), again as nav2 does.
//! - **Rows**: the image's first row is the top of the map (largest y), so
//!   image row `r`, column `c` becomes grid cell `(c, h − 1 − r)` and grid
//!   cell `(0, 0)` sits at `origin`.
//!
//! Image dimensions are read from the header and checked against
//! [`MapLimits::max_cells_2d`] before any pixel data is decoded.
//!
//! YAML metadata ([`MapServerMeta`]): `resolution` is required; `origin`
//! (`[x, y, yaw]` or `[x, y]`) defaults to zeros and a non-zero yaw is
//! rejected; `negate` (0/1 or false/true) defaults to 0; `occupied_thresh`
//! and `free_thresh` default to map_saver's 0.65 and 0.25; `mode` defaults to
//! trinary; `image` is optional (only [`load_map_server_yaml`] needs it).
//! Unknown keys are ignored, as map_server does.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::{inflate::prepare, values::grid_from_values, Grid, MapError, MapLimits, MapOptions};

/// How pixel shades become occupancy values (map_server's `mode`). Its
/// OpenAPI schema is `api::map_spec::MapModeSchema`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MapMode {
    /// Occupied (100), free (0) or unknown (−1) by the two thresholds.
    #[default]
    Trinary,
    /// Like trinary at the ends, linear 0–100 in between; non-opaque → −1.
    Scale,
    /// The pixel value itself (0–100), −1 above 100.
    Raw,
}

/// map_server's `negate`, written either as 0/1 or as false/true. Its
/// OpenAPI schema is `api::map_spec::NegateFlagSchema`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(untagged)]
pub enum NegateFlag {
    /// `true` / `false`.
    Bool(bool),
    /// `0` / `1`.
    Int(i64),
}

// A bool or an integer (`1.0` counts as `1`, as JSON Schema's `integer`
// does); anything else is an error that says what `negate` takes.
impl<'de> Deserialize<'de> for NegateFlag {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct FlagVisitor;

        impl serde::de::Visitor<'_> for FlagVisitor {
            type Value = NegateFlag;

            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("negate as 0, 1, false or true")
            }

            fn visit_bool<E: serde::de::Error>(self, v: bool) -> Result<NegateFlag, E> {
                Ok(NegateFlag::Bool(v))
            }

            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<NegateFlag, E> {
                Ok(NegateFlag::Int(v))
            }

            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<NegateFlag, E> {
                i64::try_from(v)
                    .map(NegateFlag::Int)
                    .map_err(|_| E::invalid_value(serde::de::Unexpected::Unsigned(v), &self))
            }

            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<NegateFlag, E> {
                if v.fract() == 0.0 && v.abs() < 1e15 {
                    Ok(NegateFlag::Int(v as i64))
                } else {
                    Err(E::invalid_value(serde::de::Unexpected::Float(v), &self))
                }
            }
        }

        d.deserialize_any(FlagVisitor)
    }
}

impl NegateFlag {
    /// The flag as a bool.
    ///
    /// # Errors
    /// [`MapError::Invalid`] for an integer other than 0 or 1.
    pub fn as_bool(self) -> Result<bool, MapError> {
        match self {
            NegateFlag::Bool(b) => Ok(b),
            NegateFlag::Int(0) => Ok(false),
            NegateFlag::Int(1) => Ok(true),
            NegateFlag::Int(n) => Err(MapError::Invalid(format!(
                "negate must be 0, 1, false or true, got {n}"
            ))),
        }
    }
}

/// Default `occupied_thresh` (map_saver's default).
pub const DEFAULT_OCCUPIED_THRESH: f64 = 0.65;
/// Default `free_thresh` (map_saver's default).
pub const DEFAULT_FREE_THRESH: f64 = 0.25;

/// The metadata of a map_server map (the YAML file's fields).
#[derive(Debug, Clone, PartialEq)]
pub struct MapServerMeta {
    /// The image file, relative to the YAML file (or absolute), if given.
    pub image: Option<String>,
    /// Metres (world units) per pixel.
    pub resolution: f64,
    /// `[x, y, yaw]` of the lower-left pixel's corner; yaw must be 0.
    pub origin: [f64; 3],
    /// Dark pixels are free and bright ones occupied.
    pub negate: bool,
    /// Occupancy above this is occupied.
    pub occupied_thresh: f64,
    /// Occupancy below this is free.
    pub free_thresh: f64,
    /// How shades become values.
    pub mode: MapMode,
}

/// The YAML as written, before defaults and validation.
#[derive(Debug, Deserialize)]
struct RawMeta {
    image: Option<String>,
    resolution: Option<f64>,
    origin: Option<Vec<f64>>,
    negate: Option<NegateFlag>,
    occupied_thresh: Option<f64>,
    free_thresh: Option<f64>,
    mode: Option<MapMode>,
}

impl MapServerMeta {
    /// Builds and validates metadata from optional fields, applying the
    /// defaults documented in the module docs.
    ///
    /// # Errors
    /// [`MapError::Invalid`] when `resolution` is missing, `origin` does not
    /// have 2 or 3 elements, `negate` is not 0/1/bool, or
    /// [`MapServerMeta::validate`] fails.
    pub fn from_parts(
        image: Option<String>,
        resolution: Option<f64>,
        origin: Option<&[f64]>,
        negate: Option<NegateFlag>,
        occupied_thresh: Option<f64>,
        free_thresh: Option<f64>,
        mode: Option<MapMode>,
    ) -> Result<Self, MapError> {
        let resolution = resolution
            .ok_or_else(|| MapError::Invalid("map image metadata needs a resolution".into()))?;
        let origin = match origin {
            None => [0.0; 3],
            Some(&[x, y]) => [x, y, 0.0],
            Some(&[x, y, yaw]) => [x, y, yaw],
            Some(o) => {
                return Err(MapError::Invalid(format!(
                    "origin must be [x, y, yaw] (or [x, y]), got {} numbers",
                    o.len()
                )))
            }
        };
        let meta = Self {
            image,
            resolution,
            origin,
            negate: match negate {
                Some(n) => n.as_bool()?,
                None => false,
            },
            occupied_thresh: occupied_thresh.unwrap_or(DEFAULT_OCCUPIED_THRESH),
            free_thresh: free_thresh.unwrap_or(DEFAULT_FREE_THRESH),
            mode: mode.unwrap_or_default(),
        };
        meta.validate()?;
        Ok(meta)
    }

    /// Parses map_server YAML text.
    ///
    /// # Errors
    /// [`MapError::Invalid`] for malformed YAML, wrongly typed fields, or
    /// anything [`MapServerMeta::from_parts`] rejects.
    pub fn from_yaml(text: &str) -> Result<Self, MapError> {
        let raw: RawMeta = serde_yaml_ng::from_str(text)
            .map_err(|e| MapError::Invalid(format!("bad map_server YAML: {e}")))?;
        Self::from_parts(
            raw.image,
            raw.resolution,
            raw.origin.as_deref(),
            raw.negate,
            raw.occupied_thresh,
            raw.free_thresh,
            raw.mode,
        )
    }

    /// Checks resolution, origin and thresholds.
    ///
    /// # Errors
    /// [`MapError::Invalid`] when the resolution is not positive and finite,
    /// the origin is not finite, the yaw is not 0 (|yaw| > 1e-9: rotated
    /// maps are not supported), a threshold is outside `[0, 1]`, or
    /// `free_thresh >= occupied_thresh`.
    pub fn validate(&self) -> Result<(), MapError> {
        if !(self.resolution.is_finite() && self.resolution > 0.0) {
            return Err(MapError::Invalid(format!(
                "resolution must be a positive finite number, got {}",
                self.resolution
            )));
        }
        if self.origin.iter().any(|o| !o.is_finite()) {
            return Err(MapError::Invalid(format!(
                "origin must be finite, got {:?}",
                self.origin
            )));
        }
        if self.origin[2].abs() > 1e-9 {
            return Err(MapError::Invalid(format!(
                "rotated map origins are not supported; origin yaw must be 0, got {}",
                self.origin[2]
            )));
        }
        for (name, t) in [
            ("occupied_thresh", self.occupied_thresh),
            ("free_thresh", self.free_thresh),
        ] {
            if !(0.0..=1.0).contains(&t) {
                return Err(MapError::Invalid(format!(
                    "{name} must be within [0, 1], got {t}"
                )));
            }
        }
        if self.free_thresh >= self.occupied_thresh {
            return Err(MapError::Invalid(format!(
                "free_thresh ({}) must be below occupied_thresh ({})",
                self.free_thresh, self.occupied_thresh
            )));
        }
        Ok(())
    }

    /// The ROS value of one pixel. `colour` holds 1 (gray) or 3 (RGB)
    /// samples, `alpha` the alpha sample when the image has one, all in
    /// `0..=maxval`.
    fn pixel_value(&self, colour: &[u32], alpha: Option<u32>, maxval: u32) -> i8 {
        let max = f64::from(maxval);
        let (sum, n) = match colour {
            [g] => (3.0 * f64::from(*g), 3.0),
            _ => (colour.iter().map(|&c| f64::from(c)).sum::<f64>(), 3.0),
        };
        let (sum, n) = match (self.mode, alpha) {
            (MapMode::Trinary, Some(a)) => (sum + f64::from(a), n + 1.0),
            _ => (sum, n),
        };
        let shade = sum / (n * max);
        let occ = if self.negate { shade } else { 1.0 - shade };
        match self.mode {
            MapMode::Trinary => {
                if self.occupied_thresh < occ {
                    100
                } else if occ < self.free_thresh {
                    0
                } else {
                    -1
                }
            }
            MapMode::Scale => {
                if alpha.is_some_and(|a| a != maxval) {
                    -1
                } else if self.occupied_thresh < occ {
                    100
                } else if occ < self.free_thresh {
                    0
                } else {
                    let v = ((occ - self.free_thresh) / (self.occupied_thresh - self.free_thresh)
                        * 100.0)
                        .round_ties_even();
                    v.clamp(0.0, 100.0) as i8
                }
            }
            MapMode::Raw => {
                let v = (shade * 255.0).round();
                if (0.0..=100.0).contains(&v) {
                    v as i8
                } else {
                    -1
                }
            }
        }
    }
}

const PNG_SIGNATURE: &[u8] = b"\x89PNG\r\n\x1a\n";

/// Upper bound on encoded image bytes we are willing to look at for a map
/// of `limits.max_cells_2d` pixels (RGBA16 plus generous slack).
pub fn max_image_bytes(limits: &MapLimits) -> u64 {
    limits
        .max_cells_2d
        .saturating_mul(8)
        .saturating_add(16 << 20)
}

/// Decodes a PGM or PNG map image into ROS occupancy values, row-flipped so
/// that index `x + w·y` is grid cell `(x, y)` with `y = 0` at the bottom.
///
/// Returns `([width, height], values)`. See the module docs for the exact
/// map_server semantics.
///
/// # Errors
/// - [`MapError::Invalid`] for invalid `meta`, an unknown format (bad
///   magic), a malformed header, zero width or height, truncated pixel data,
///   a PGM sample above maxval, or any PNG decoding error;
/// - [`MapError::TooLarge`] when `width · height` exceeds
///   `limits.max_cells_2d` (checked from the header, before decoding).
pub fn decode_map_image(
    bytes: &[u8],
    meta: &MapServerMeta,
    limits: &MapLimits,
) -> Result<([usize; 2], Vec<i8>), MapError> {
    meta.validate()?;
    if bytes.starts_with(PNG_SIGNATURE) {
        // A bug in the third-party decoder must not turn a bad file into a
        // 500: its panic is a refused image (png 0.17 had one, found by
        // fuzzing; 0.18 fixed it).
        std::panic::catch_unwind(|| decode_png(bytes, meta, limits)).unwrap_or_else(|_| {
            Err(MapError::Invalid(
                "bad PNG map image: the decoder failed on it (a malformed file)".into(),
            ))
        })
    } else if bytes.starts_with(b"P5") || bytes.starts_with(b"P2") {
        decode_pgm(bytes, meta, limits)
    } else {
        Err(MapError::Invalid(
            "unsupported map image: expected a PGM (P5/P2) or PNG file".into(),
        ))
    }
}

fn check_dims(width: u64, height: u64, limits: &MapLimits) -> Result<[usize; 2], MapError> {
    if width == 0 || height == 0 {
        return Err(MapError::Invalid(format!(
            "map image must not be empty, got {width}×{height}"
        )));
    }
    limits.check(2, width.saturating_mul(height))?;
    let w = usize::try_from(width)
        .map_err(|_| MapError::Invalid("map image width does not fit in memory".into()))?;
    let h = usize::try_from(height)
        .map_err(|_| MapError::Invalid("map image height does not fit in memory".into()))?;
    Ok([w, h])
}

/// A cursor over a PNM header/body: whitespace and `#` comments skipped.
struct PnmCursor<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl PnmCursor<'_> {
    fn skip_space_and_comments(&mut self) {
        while let Some(&b) = self.bytes.get(self.pos) {
            if b.is_ascii_whitespace() {
                self.pos += 1;
            } else if b == b'#' {
                while let Some(&c) = self.bytes.get(self.pos) {
                    if c == b'\n' || c == b'\r' {
                        break;
                    }
                    self.pos += 1;
                }
            } else {
                break;
            }
        }
    }

    /// The next unsigned decimal number, `what` naming it for errors.
    fn number(&mut self, what: &str) -> Result<u64, MapError> {
        self.skip_space_and_comments();
        let start = self.pos;
        let mut value: u64 = 0;
        while let Some(&b) = self.bytes.get(self.pos) {
            if !b.is_ascii_digit() {
                break;
            }
            value = value
                .checked_mul(10)
                .and_then(|v| v.checked_add(u64::from(b - b'0')))
                .ok_or_else(|| MapError::Invalid(format!("PGM {what} is too large")))?;
            self.pos += 1;
        }
        if self.pos == start {
            return Err(MapError::Invalid(match self.bytes.get(self.pos) {
                None => format!("PGM data is truncated: missing {what}"),
                Some(_) => format!("PGM {what} is not a number"),
            }));
        }
        Ok(value)
    }
}

fn decode_pgm(
    bytes: &[u8],
    meta: &MapServerMeta,
    limits: &MapLimits,
) -> Result<([usize; 2], Vec<i8>), MapError> {
    let binary = bytes.starts_with(b"P5");
    let mut cur = PnmCursor { bytes, pos: 2 };
    if !cur
        .bytes
        .get(2)
        .is_some_and(|b| b.is_ascii_whitespace() || *b == b'#')
    {
        return Err(MapError::Invalid("bad PGM magic".into()));
    }
    let width = cur.number("width")?;
    let height = cur.number("height")?;
    let maxval = cur.number("maxval")?;
    if !(1..=65535).contains(&maxval) {
        return Err(MapError::Invalid(format!(
            "PGM maxval must be 1..=65535, got {maxval}"
        )));
    }
    let maxval = maxval as u32;
    let [w, h] = check_dims(width, height, limits)?;
    let pixels = w * h;
    let mut values = vec![0i8; pixels];
    let mut put = |i: usize, sample: u32| -> Result<(), MapError> {
        if sample > maxval {
            return Err(MapError::Invalid(format!(
                "PGM sample {sample} at pixel {i} exceeds maxval {maxval}"
            )));
        }
        let (row, col) = (i / w, i % w);
        values[w * (h - 1 - row) + col] = meta.pixel_value(&[sample], None, maxval);
        Ok(())
    };
    if binary {
        // Exactly one whitespace byte separates maxval from the raster.
        if !cur
            .bytes
            .get(cur.pos)
            .is_some_and(|b| b.is_ascii_whitespace())
        {
            return Err(MapError::Invalid(
                "PGM header must end with a single whitespace byte".into(),
            ));
        }
        let data = &bytes[cur.pos + 1..];
        let bps = if maxval > 255 { 2 } else { 1 };
        if data.len() / bps < pixels {
            return Err(MapError::Invalid(format!(
                "PGM data is truncated: {} bytes for {w}×{h} pixels of {bps} byte(s)",
                data.len()
            )));
        }
        if bps == 1 {
            for (i, &b) in data[..pixels].iter().enumerate() {
                put(i, u32::from(b))?;
            }
        } else {
            for (i, pair) in data[..2 * pixels].chunks_exact(2).enumerate() {
                put(i, u32::from(u16::from_be_bytes([pair[0], pair[1]])))?;
            }
        }
    } else {
        for i in 0..pixels {
            let s = cur.number("pixel sample")?;
            put(i, u32::try_from(s).unwrap_or(u32::MAX))?;
        }
    }
    Ok(([w, h], values))
}

fn png_err(e: png::DecodingError) -> MapError {
    MapError::Invalid(format!("bad PNG map image: {e}"))
}

fn decode_png(
    bytes: &[u8],
    meta: &MapServerMeta,
    limits: &MapLimits,
) -> Result<([usize; 2], Vec<i8>), MapError> {
    let alloc_limit = usize::try_from(max_image_bytes(limits)).unwrap_or(usize::MAX);
    let mut decoder = png::Decoder::new_with_limits(
        std::io::Cursor::new(bytes),
        png::Limits { bytes: alloc_limit },
    );
    decoder.set_transformations(png::Transformations::EXPAND);
    let header = decoder.read_header_info().map_err(png_err)?;
    let [w, h] = check_dims(u64::from(header.width), u64::from(header.height), limits)?;
    let mut reader = decoder.read_info().map_err(png_err)?;
    // png 0.18's palette expansion indexes out of bounds (a panic) on a
    // palette that is not whole RGB entries, has more than 256 of them or
    // fewer than its transparency values (found by fuzzing): the PNG
    // specification forbids all three, so they are refused here.
    let info = reader.info();
    if info.color_type == png::ColorType::Indexed {
        let palette = info.palette.as_ref().map_or(0, |p| p.len());
        let trns = info.trns.as_ref().map_or(0, |t| t.len());
        if palette == 0 || !palette.is_multiple_of(3) || palette > 3 * 256 || trns > palette / 3 {
            return Err(MapError::Invalid(format!(
                "bad PNG map image: malformed palette ({palette} PLTE bytes, {trns} tRNS \
                 entries)"
            )));
        }
    }
    let (colour_type, depth) = reader.output_color_type();
    let channels = colour_type.samples();
    let (bytes_per_sample, maxval) = match depth {
        png::BitDepth::Sixteen => (2usize, 65535u32),
        png::BitDepth::Eight => (1, 255),
        other => {
            return Err(MapError::Invalid(format!(
                "unsupported PNG bit depth after expansion: {other:?}"
            )))
        }
    };
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| MapError::Invalid("PNG image is too large to decode".into()))?;
    let mut buf = vec![0u8; size];
    let frame = reader.next_frame(&mut buf).map_err(png_err)?;
    let row_bytes = w * channels * bytes_per_sample;
    let mut values = vec![0i8; w * h];
    let mut samples = [0u32; 4];
    for row in 0..h {
        let line = buf
            .get(row * frame.line_size..row * frame.line_size + row_bytes)
            .ok_or_else(|| MapError::Invalid("PNG data is truncated".into()))?;
        let out_row = &mut values[w * (h - 1 - row)..w * (h - row)];
        for (col, px) in line.chunks_exact(channels * bytes_per_sample).enumerate() {
            for (k, s) in samples.iter_mut().take(channels).enumerate() {
                *s = if bytes_per_sample == 2 {
                    u32::from(u16::from_be_bytes([px[2 * k], px[2 * k + 1]]))
                } else {
                    u32::from(px[k])
                };
            }
            let v = match colour_type {
                png::ColorType::Grayscale => meta.pixel_value(&samples[..1], None, maxval),
                png::ColorType::GrayscaleAlpha => {
                    meta.pixel_value(&samples[..1], Some(samples[1]), maxval)
                }
                png::ColorType::Rgb => meta.pixel_value(&samples[..3], None, maxval),
                png::ColorType::Rgba => meta.pixel_value(&samples[..3], Some(samples[3]), maxval),
                png::ColorType::Indexed => {
                    return Err(MapError::Invalid("PNG palette was not expanded".into()))
                }
            };
            out_row[col] = v;
        }
    }
    Ok(([w, h], values))
}

/// Decodes a map image and builds the (inflated) grid: values are
/// interpreted by [`grid_from_values`] with `opts`, then inflated by
/// `opts.robot_radius`. The origin is `meta.origin[..2]`.
///
/// # Errors
/// As [`decode_map_image`] and [`grid_from_values`].
pub fn grid_from_map_image(
    bytes: &[u8],
    meta: &MapServerMeta,
    opts: &MapOptions,
    limits: &MapLimits,
) -> Result<Grid<2>, MapError> {
    let (size, values) = decode_map_image(bytes, meta, limits)?;
    let grid = grid_from_values(
        size,
        meta.resolution,
        [meta.origin[0], meta.origin[1]],
        &values,
        opts,
    )?;
    Ok(prepare(&grid, opts))
}

/// Loads a map_server map from its YAML file and the image it names
/// (resolved relative to the YAML file's folder unless absolute), then
/// builds the grid as [`grid_from_map_image`] does.
///
/// # Errors
/// [`MapError::Invalid`] when a file cannot be read, the YAML has no
/// `image`, or anything [`MapServerMeta::from_yaml`] or
/// [`grid_from_map_image`] rejects; [`MapError::TooLarge`] for images over
/// the limits (the file size is checked before reading it).
pub fn load_map_server_yaml(
    yaml_path: &Path,
    opts: &MapOptions,
    limits: &MapLimits,
) -> Result<Grid<2>, MapError> {
    let text = std::fs::read_to_string(yaml_path).map_err(|e| {
        MapError::Invalid(format!("cannot read map YAML {}: {e}", yaml_path.display()))
    })?;
    let meta = MapServerMeta::from_yaml(&text)?;
    let image = meta.image.as_deref().ok_or_else(|| {
        MapError::Invalid(format!(
            "map YAML {} has no `image` field",
            yaml_path.display()
        ))
    })?;
    let image_path = match yaml_path.parent() {
        Some(dir) => dir.join(image),
        None => Path::new(image).to_path_buf(),
    };
    let cannot_read = |e: std::io::Error| {
        MapError::Invalid(format!(
            "cannot read map image {}: {e}",
            image_path.display()
        ))
    };
    let len = std::fs::metadata(&image_path).map_err(cannot_read)?.len();
    let max = max_image_bytes(limits);
    if len > max {
        return Err(MapError::Invalid(format!(
            "map image {} is {len} bytes, more than the {max} bytes a map within the limits can need",
            image_path.display()
        )));
    }
    let bytes = std::fs::read(&image_path).map_err(cannot_read)?;
    grid_from_map_image(&bytes, &meta, opts, limits)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    #[test]
    fn negate_takes_bools_and_integers_and_says_so_otherwise() {
        let parse = |v: serde_json::Value| serde_json::from_value::<NegateFlag>(v);
        assert_eq!(
            parse(serde_json::json!(true)).unwrap(),
            NegateFlag::Bool(true)
        );
        assert_eq!(parse(serde_json::json!(1)).unwrap(), NegateFlag::Int(1));
        assert_eq!(parse(serde_json::json!(0.0)).unwrap(), NegateFlag::Int(0));
        for bad in [
            serde_json::json!(0.5),
            serde_json::json!("1"),
            serde_json::json!(null),
        ] {
            let e = parse(bad.clone()).unwrap_err().to_string();
            assert!(e.contains("0, 1, false or true"), "{bad}: {e}");
        }
        assert!(NegateFlag::Int(7).as_bool().is_err());
    }

    /// The repository's copy of the Nav2 maps (`assets/maps/nav2`).
    const NAV2: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/maps/nav2");

    pub(crate) fn meta(mode: MapMode, negate: bool) -> MapServerMeta {
        MapServerMeta {
            image: None,
            resolution: 0.05,
            origin: [0.0; 3],
            negate,
            occupied_thresh: 0.65,
            free_thresh: 0.25,
            mode,
        }
    }

    /// A P5 image from rows (top row first).
    pub(crate) fn p5(rows: &[&[u8]]) -> Vec<u8> {
        let mut out = format!("P5\n# test\n{} {}\n255\n", rows[0].len(), rows.len()).into_bytes();
        for r in rows {
            out.extend_from_slice(r);
        }
        out
    }

    /// Encodes a PNG with the `png` crate.
    pub(crate) fn png_bytes(
        w: u32,
        h: u32,
        colour: png::ColorType,
        depth: png::BitDepth,
        data: &[u8],
        palette: Option<(&[u8], &[u8])>,
    ) -> Vec<u8> {
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, w, h);
            enc.set_color(colour);
            enc.set_depth(depth);
            if let Some((pal, trns)) = palette {
                enc.set_palette(pal.to_vec());
                enc.set_trns(trns.to_vec());
            }
            let mut writer = enc.write_header().unwrap();
            writer.write_image_data(data).unwrap();
        }
        out
    }

    fn lim() -> MapLimits {
        MapLimits::default()
    }

    #[test]
    fn trinary_pgm_with_row_flip() {
        // Top row: black, white; bottom row: unknown grey (150), white.
        // (205, map_saver's "unknown", has p = 0.196: free at free_thresh 0.25.)
        let img = p5(&[&[0, 254], &[150, 255]]);
        let (size, v) = decode_map_image(&img, &meta(MapMode::Trinary, false), &lim()).unwrap();
        assert_eq!(size, [2, 2]);
        // Grid (0,0) is the image's bottom-left pixel.
        assert_eq!(v, vec![-1, 0, 100, 0]);
        let (_, v) = decode_map_image(&img, &meta(MapMode::Trinary, true), &lim()).unwrap();
        assert_eq!(v, vec![-1, 100, 0, 100]);
    }

    #[test]
    fn thresholds_are_strict_like_nav2() {
        // With negate, p = v/255 is exactly the threshold literal for
        // v = 153 (0.6) and v = 51 (0.2).
        let mut m = meta(MapMode::Trinary, true);
        m.occupied_thresh = 0.6;
        m.free_thresh = 0.2;
        let (_, v) = decode_map_image(&p5(&[&[153, 154, 51, 50]]), &m, &lim()).unwrap();
        assert_eq!(v, vec![-1, 100, -1, 0]);
    }

    #[test]
    fn scale_and_raw_modes() {
        let m = meta(MapMode::Scale, false);
        // v = 255·(1 − p): p = 0.45 ↔ v = 140.25; use v = 140 (p ≈ 0.451).
        let (_, v) = decode_map_image(&p5(&[&[0, 255, 140]]), &m, &lim()).unwrap();
        let p = 1.0 - 140.0 / 255.0;
        let want = ((p - 0.25) / 0.4 * 100.0_f64).round_ties_even() as i8;
        assert_eq!(v, vec![100, 0, want]);
        assert_eq!(want, 50);
        let (_, v) = decode_map_image(
            &p5(&[&[0, 100, 101, 255]]),
            &meta(MapMode::Raw, false),
            &lim(),
        )
        .unwrap();
        assert_eq!(v, vec![0, 100, -1, -1]);
    }

    #[test]
    fn ascii_pgm_and_16_bit() {
        let img = b"P2\n# c\n3 1\n# another\n1000\n0 1000 600\n";
        let (size, v) = decode_map_image(img, &meta(MapMode::Trinary, false), &lim()).unwrap();
        assert_eq!(size, [3, 1]);
        // p(600/1000) = 0.4 → unknown.
        assert_eq!(v, vec![100, 0, -1]);
        let mut p5_16 = b"P5 2 1 65535\n".to_vec();
        p5_16.extend_from_slice(&[0xff, 0xff, 0x00, 0x01]);
        let (_, v) = decode_map_image(&p5_16, &meta(MapMode::Trinary, false), &lim()).unwrap();
        assert_eq!(v, vec![0, 100]);
    }

    #[test]
    fn png_variants() {
        let m = meta(MapMode::Trinary, false);
        // Gray 8-bit, 2×2, top row black/white.
        let g = png_bytes(
            2,
            2,
            png::ColorType::Grayscale,
            png::BitDepth::Eight,
            &[0, 255, 255, 150],
            None,
        );
        assert_eq!(
            decode_map_image(&g, &m, &lim()).unwrap().1,
            vec![0, -1, 100, 0]
        );
        // Gray 16-bit.
        let g16 = png_bytes(
            2,
            1,
            png::ColorType::Grayscale,
            png::BitDepth::Sixteen,
            &[0, 0, 0xff, 0xff],
            None,
        );
        assert_eq!(decode_map_image(&g16, &m, &lim()).unwrap().1, vec![100, 0]);
        // RGB: mean of channels; (255, 255, 0) → shade 2/3 → p = 1/3 → unknown.
        let rgb = png_bytes(
            2,
            1,
            png::ColorType::Rgb,
            png::BitDepth::Eight,
            &[255, 255, 0, 10, 0, 0],
            None,
        );
        assert_eq!(decode_map_image(&rgb, &m, &lim()).unwrap().1, vec![-1, 100]);
        // RGBA in trinary: alpha averaged in (opaque white free, transparent
        // white → shade 0.75 → p 0.25 → unknown, opaque black → p 0.75 occupied).
        let rgba = png_bytes(
            3,
            1,
            png::ColorType::Rgba,
            png::BitDepth::Eight,
            &[255, 255, 255, 255, 255, 255, 255, 0, 0, 0, 0, 255],
            None,
        );
        assert_eq!(
            decode_map_image(&rgba, &m, &lim()).unwrap().1,
            vec![0, -1, 100]
        );
        // Scale mode: any non-opaque pixel is unknown.
        let ms = meta(MapMode::Scale, false);
        assert_eq!(
            decode_map_image(&rgba, &ms, &lim()).unwrap().1,
            vec![0, -1, 100]
        );
        let ga = png_bytes(
            2,
            1,
            png::ColorType::GrayscaleAlpha,
            png::BitDepth::Eight,
            &[0, 254, 0, 255],
            None,
        );
        assert_eq!(decode_map_image(&ga, &ms, &lim()).unwrap().1, vec![-1, 100]);
        // Palette with tRNS expands to RGBA.
        let pal = png_bytes(
            2,
            1,
            png::ColorType::Indexed,
            png::BitDepth::Eight,
            &[0, 1],
            Some((&[0, 0, 0, 255, 255, 255], &[255, 255])),
        );
        assert_eq!(decode_map_image(&pal, &m, &lim()).unwrap().1, vec![100, 0]);
    }

    #[test]
    fn rejects_bad_images() {
        let m = meta(MapMode::Trinary, false);
        let inv = |b: &[u8]| matches!(decode_map_image(b, &m, &lim()), Err(MapError::Invalid(_)));
        assert!(inv(b"GIF89a"));
        assert!(inv(b""));
        assert!(inv(b"P5\n2 2\n255\n\x00\x00\x00")); // truncated
        assert!(inv(b"P5\n0 2\n255\n"));
        assert!(inv(b"P5\n2 x\n255\n"));
        assert!(inv(b"P5\n2 2\n0\n\x00\x00\x00\x00"));
        assert!(inv(b"P5\n2 2\n70000\n"));
        assert!(inv(b"P5\n2"));
        assert!(inv(b"P2\n2 1\n255\n0\n"));
        assert!(inv(b"P2\n2 1\n10\n0 11\n"));
        assert!(inv(b"P2\n2 1\n10\n0 -1\n"));
        assert!(inv(b"\x89PNG\r\n\x1a\n\x00\x00"));
        let g = png_bytes(
            4,
            4,
            png::ColorType::Grayscale,
            png::BitDepth::Eight,
            &[0; 16],
            None,
        );
        assert!(inv(&g[..g.len() - 20]));
    }

    #[test]
    fn rejects_too_large_from_header() {
        let small = MapLimits {
            max_cells_2d: 10,
            max_cells_3d: 10,
            ..MapLimits::default()
        };
        let m = meta(MapMode::Trinary, false);
        // Header claims a huge image; no pixel data follows.
        assert!(matches!(
            decode_map_image(b"P5\n100000 100000\n255\n", &m, &small),
            Err(MapError::TooLarge { .. })
        ));
        let g = png_bytes(
            4,
            4,
            png::ColorType::Grayscale,
            png::BitDepth::Eight,
            &[0; 16],
            None,
        );
        assert!(matches!(
            decode_map_image(&g, &m, &small),
            Err(MapError::TooLarge {
                cells: 16,
                limit: 10
            })
        ));
    }

    #[test]
    fn yaml_meta_parsing_and_validation() {
        let m = MapServerMeta::from_yaml(
            "image: x.pgm\nresolution: 0.05\norigin: [-1, 2.5, 0]\nnegate: true\noccupied_thresh: 0.7\nfree_thresh: 0.2\nmode: scale\n",
        )
        .unwrap();
        assert_eq!(m.image.as_deref(), Some("x.pgm"));
        assert_eq!(m.origin, [-1.0, 2.5, 0.0]);
        assert!(m.negate);
        assert_eq!(m.mode, MapMode::Scale);
        let d = MapServerMeta::from_yaml("resolution: 1\n").unwrap();
        assert_eq!(d.mode, MapMode::Trinary);
        assert_eq!(
            (d.occupied_thresh, d.free_thresh, d.negate),
            (0.65, 0.25, false)
        );
        let err = |y: &str| match MapServerMeta::from_yaml(y) {
            Err(MapError::Invalid(m)) => m,
            other => panic!("expected Invalid for {y:?}, got {other:?}"),
        };
        assert!(err("resolution: 0.05\norigin: [0, 0, 0.5]\n")
            .contains("rotated map origins are not supported"));
        err("origin: [0, 0, 0]\n");
        err("resolution: 0.05\noccupied_thresh: 1.5\n");
        err("resolution: 0.05\nfree_thresh: 0.7\n");
        err("resolution: 0.05\nnegate: 2\n");
        err("resolution: 0.05\nmode: fancy\n");
        err("resolution: 0.05\norigin: [0]\n");
        err("resolution: -1\n");
        err("resolution: [\n");
    }

    /// Reads a P5 header independently of the decoder under test.
    fn raw_pgm(path: &str) -> (usize, usize, Vec<u8>) {
        let bytes = std::fs::read(path).unwrap();
        let mut fields = Vec::new();
        let mut pos = 2;
        while fields.len() < 3 {
            while bytes[pos].is_ascii_whitespace() {
                pos += 1;
            }
            if bytes[pos] == b'#' {
                while bytes[pos] != b'\n' {
                    pos += 1;
                }
                continue;
            }
            let start = pos;
            while bytes[pos].is_ascii_digit() {
                pos += 1;
            }
            fields.push(
                std::str::from_utf8(&bytes[start..pos])
                    .unwrap()
                    .parse::<usize>()
                    .unwrap(),
            );
        }
        assert_eq!(fields[2], 255);
        let (w, h) = (fields[0], fields[1]);
        (w, h, bytes[pos + 1..pos + 1 + w * h].to_vec())
    }

    fn check_nav2(name: &str, size: [usize; 2], res: f64, origin: [f64; 2], free_thresh: f64) {
        let yaml = format!("{NAV2}/{name}.yaml");
        let opts = MapOptions::default();
        let g = load_map_server_yaml(Path::new(&yaml), &opts, &lim()).unwrap();
        assert_eq!(g.size(), size, "{name}");
        assert_eq!(g.resolution(), res);
        assert_eq!(g.origin(), origin);
        let (w, h, px) = raw_pgm(&format!("{NAV2}/{name}.pgm"));
        assert_eq!([w, h], size);
        let (mut occ, mut free, mut unknown) = (0, 0, 0);
        for r in 0..h {
            for c in 0..w {
                let v = px[r * w + c];
                let p = (255.0 - f64::from(v)) / 255.0;
                let blocked = g.is_blocked([c as i64, (h - 1 - r) as i64]);
                if p > 0.65 {
                    occ += 1;
                    assert!(blocked, "{name} row {r} col {c}");
                } else if p < free_thresh {
                    free += 1;
                    assert!(!blocked, "{name} row {r} col {c}");
                } else {
                    unknown += 1;
                    assert!(blocked, "unknown is blocked by default");
                }
            }
        }
        assert!(occ > 100 && free > 1000, "{name}: {occ} {free} {unknown}");
        // depot's free_thresh 0.25 makes its grey (205, p = 0.196) free.
        assert_eq!(unknown > 0, name != "depot", "{name}: {unknown} unknown");
        // allow_unknown frees exactly the unknown cells.
        let opts = MapOptions {
            allow_unknown: true,
            ..MapOptions::default()
        };
        let g2 = load_map_server_yaml(Path::new(&yaml), &opts, &lim()).unwrap();
        assert_eq!(g2.blocked_count(), occ);
    }

    #[test]
    fn nav2_depot() {
        check_nav2("depot", [604, 307], 0.05, [0.0, 0.0], 0.25);
    }

    #[test]
    fn nav2_tb3_sandbox() {
        check_nav2("tb3_sandbox", [384, 384], 0.05, [-10.0, -10.0], 0.196);
    }

    #[test]
    fn nav2_warehouse() {
        check_nav2("warehouse", [1006, 1674], 0.03, [-15.1, -25.0], 0.1);
    }

    #[test]
    fn nav2_known_cells() {
        // Independently read pixels: pick the first black and first
        // near-white pixel in raster order and check the flipped grid cell.
        for name in ["depot", "tb3_sandbox", "warehouse"] {
            let (w, h, px) = raw_pgm(&format!("{NAV2}/{name}.pgm"));
            let g = load_map_server_yaml(
                Path::new(&format!("{NAV2}/{name}.yaml")),
                &MapOptions::default(),
                &lim(),
            )
            .unwrap();
            let black = px.iter().position(|&v| v == 0).unwrap();
            let white = px.iter().position(|&v| v >= 254).unwrap();
            for (i, want) in [(black, true), (white, false)] {
                let (r, c) = (i / w, i % w);
                assert_eq!(
                    g.is_blocked([c as i64, (h - 1 - r) as i64]),
                    want,
                    "{name} r{r} c{c}"
                );
                // The same cell un-flipped would be a different pixel.
                let world = g.cell_center([c, h - 1 - r]);
                assert!(g.contains_world(world));
            }
        }
        // A fixed known cell: tb3_sandbox's top-left pixel is unknown (205).
        let (_, _, px) = raw_pgm(&format!("{NAV2}/tb3_sandbox.pgm"));
        assert_eq!(px[0], 205);
    }

    #[test]
    fn robot_radius_inflates_loaded_map() {
        let yaml = format!("{NAV2}/tb3_sandbox.yaml");
        let base = load_map_server_yaml(Path::new(&yaml), &MapOptions::default(), &lim()).unwrap();
        let opts = MapOptions {
            robot_radius: 0.2,
            ..MapOptions::default()
        };
        let inf = load_map_server_yaml(Path::new(&yaml), &opts, &lim()).unwrap();
        assert!(inf.blocked_count() > base.blocked_count());
        assert!(base
            .blocked_cells()
            .iter()
            .zip(inf.blocked_cells())
            .all(|(&b, &i)| !b || i));
    }

    #[test]
    fn load_errors() {
        let opts = MapOptions::default();
        assert!(matches!(
            load_map_server_yaml(Path::new("/nonexistent/map.yaml"), &opts, &lim()),
            Err(MapError::Invalid(_))
        ));
        let small = MapLimits {
            max_cells_2d: 1000,
            max_cells_3d: 1000,
            ..MapLimits::default()
        };
        assert!(
            load_map_server_yaml(Path::new(&format!("{NAV2}/depot.yaml")), &opts, &small).is_err()
        );
    }

    /// A malformed PNG (two IHDR chunks, a one-entry palette, tRNS) that
    /// made the `png` crate panic while expanding the palette (found by the
    /// `fuzz/` target `png`): now a clear error, never a panic.
    #[test]
    fn a_png_that_crashed_the_decoder_is_refused() {
        const CRASH: &[u8] = &[
            0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48,
            0x44, 0x52, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00, 0x01, 0x08, 0x03, 0x00, 0x00,
            0x00, 0xc3, 0xfc, 0x8f, 0xb8, 0x00, 0x00, 0x00, 0x40, 0x50, 0x4c, 0x54, 0x45, 0x00,
            0x00, 0x00, 0x52, 0x01, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44, 0x52, 0x00, 0x00,
            0x00, 0x02, 0x00, 0x00, 0x00, 0x01, 0x08, 0x06, 0x00, 0x00, 0x00, 0x00, 0x00, 0x03,
            0x00, 0x00, 0x00, 0x00, 0x00, 0x02, 0x74, 0x52, 0x4e, 0x53, 0xff, 0x00, 0xe5, 0xb7,
            0x30, 0x4a, 0x01, 0x00, 0x00, 0x00, 0x8a, 0x00, 0x00, 0x00, 0x0f, 0x49, 0x44, 0x41,
            0x54, 0x00, 0x00, 0x00, 0xff, 0xff, 0xff, 0xfd, 0x0b, 0x78, 0x9c, 0x63, 0xf8, 0xcf,
            0xc0, 0x49, 0x44, 0x41, 0x54, 0x78, 0x9c, 0x63, 0x60, 0x60, 0x04, 0x00, 0x00, 0x04,
            0x00, 0x02, 0xbf, 0x7a, 0x3f, 0x4a, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x00, 0x44,
            0x0c, 0x44, 0x52, 0x45, 0x4e, 0x4e, 0x44, 0xae, 0x44, 0xae, 0x42, 0x42, 0x60, 0x82,
            0x60, 0x82,
        ];
        // And one that crashed 0.18.1 the same way (a 1-byte palette).
        const CRASH_018: &[u8] = &[
            0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48,
            0x44, 0x52, 0x00, 0x00, 0x00, 0x28, 0x00, 0x00, 0x00, 0x01, 0x08, 0x03, 0x00, 0x00,
            0x01, 0xc3, 0xfc, 0x8f, 0xb8, 0x00, 0x00, 0x00, 0x46, 0x50, 0x4c, 0x54, 0x45, 0x0a,
            0x00, 0x00, 0xff, 0xff, 0x00, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44, 0x52, 0x00,
            0x00, 0x00, 0x02, 0x00, 0x00, 0x00, 0x19, 0x02, 0x03, 0x00, 0x00, 0x01, 0xc3, 0xfc,
            0x8f, 0xb8, 0x00, 0x00, 0x00, 0x06, 0x50, 0x4c, 0x54, 0x45, 0x00, 0x00, 0x00, 0xff,
            0xff, 0xff, 0xa5, 0xd9, 0x9f, 0x2d, 0x00, 0x00, 0x00, 0x02, 0x74, 0xa1, 0x4e, 0x53,
            0xff, 0x00, 0xff, 0xa5, 0xd9, 0x9f, 0x2d, 0x00, 0x00, 0x00, 0x02, 0x7a, 0x52, 0xe5,
            0x80, 0x0b, 0xb7, 0x4a, 0xd8, 0x00, 0x00, 0x49, 0x44, 0x41, 0x54, 0x78, 0x9c, 0x63,
            0x60, 0x60, 0x06, 0x41, 0xb2, 0x00, 0x00, 0x00, 0x02, 0x4e, 0xff, 0x0b, 0x53, 0x00,
            0xe5, 0x80, 0xb7, 0x4a, 0xd8, 0x00, 0x74, 0x00, 0x49, 0x44, 0x41, 0x54, 0x78, 0x9c,
            0x63, 0x60, 0x60, 0x04, 0x41, 0x54, 0x78, 0xff, 0x60,
        ];
        for (mode, negate) in [
            (MapMode::Trinary, false),
            (MapMode::Scale, true),
            (MapMode::Raw, false),
        ] {
            for bytes in [CRASH, CRASH_018] {
                let e = decode_map_image(bytes, &meta(mode, negate), &MapLimits::default());
                assert!(matches!(e, Err(MapError::Invalid(_))), "{e:?}");
            }
        }
    }
}
