//! Elevation files for agripath. GeoTIFF digital elevation models (float or integer samples,
//! striped or tiled, uncompressed, DEFLATE or LZW; georeferenced by ModelPixelScale +
//! ModelTiepoint or by an axis-aligned ModelTransformation; PixelIsArea or PixelIsPoint;
//! nodata from the GDAL_NODATA tag) are read into an [`agripath::world::DemGrid`] placed in
//! the local frame.

#![warn(missing_docs)]
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)
)]

use std::io::BufReader;
use std::path::Path;

pub mod input;
pub use input::{open_plain, read_limited, read_text_limited, InputError};

use agripath::world::DemGrid;
use tiff::decoder::{Decoder, DecodingResult, Limits};
use tiff::tags::Tag;

/// Largest DEM accepted, in samples (a 20,000 x 20,000 grid).
pub const MAX_SAMPLES: u64 = 400_000_000;
/// Most bytes a GeoTIFF's samples may decode to (4 bytes a sample at the largest size; a
/// double-precision DEM may hold half as many samples), whatever its compression.
pub const MAX_DECODED_BYTES: u64 = 4 * MAX_SAMPLES;
/// Largest GeoTIFF file read, bytes.
pub const MAX_GEOTIFF_BYTES: u64 = 4 << 30;
/// Largest ESRI ASCII grid file read, bytes.
pub const MAX_ASCII_GRID_BYTES: u64 = 2 << 30;

/// Why an elevation file could not be used.
#[derive(Debug, thiserror::Error)]
pub enum DemError {
    /// The file could not be opened.
    #[error("{path}: cannot open: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// Not a plain file, or larger than the limit for its kind.
    #[error(transparent)]
    Input(InputError),
    /// The TIFF structure is broken or unsupported.
    #[error("{path}: not a readable GeoTIFF: {reason}")]
    Tiff {
        /// The file.
        path: String,
        /// What went wrong.
        reason: String,
    },
    /// The georeferencing is missing or unsupported.
    #[error("{path}: {reason}")]
    Georeference {
        /// The file.
        path: String,
        /// What is missing or wrong.
        reason: String,
    },
}

impl From<InputError> for DemError {
    fn from(e: InputError) -> Self {
        match e {
            InputError::Io { path, source } => DemError::Io { path, source },
            other => DemError::Input(other),
        }
    }
}

/// A GeoTIFF elevation model as read: samples and where they lie in projected coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct GeoTiffDem {
    /// Columns (width).
    pub cols: usize,
    /// Rows (height).
    pub rows: usize,
    /// Heights row by row from the top (north) row, NaN for nodata.
    pub heights: Vec<f32>,
    /// Projected x of the centre of column 0.
    pub x_first: f64,
    /// Projected y of the centre of row 0 (the top row).
    pub y_first: f64,
    /// Pixel size along x.
    pub dx: f64,
    /// Pixel size along y (positive; rows run southwards).
    pub dy: f64,
    /// Whether the raster type is PixelIsPoint (else PixelIsArea).
    pub pixel_is_point: bool,
    /// The nodata value declared by the GDAL_NODATA tag.
    pub nodata: Option<f64>,
    /// The GeoTIFF citation (the CRS description of a user-defined CRS).
    pub citation: Option<String>,
}

impl GeoTiffDem {
    /// Lowest and highest height, ignoring voids; `None` if all are void.
    pub fn range(&self) -> Option<(f32, f32)> {
        let mut it = self.heights.iter().copied().filter(|h| h.is_finite());
        let first = it.next()?;
        Some(it.fold((first, first), |(lo, hi), h| (lo.min(h), hi.max(h))))
    }

    /// Projected coordinates of the south-west node.
    pub fn south_west(&self) -> [f64; 2] {
        [
            self.x_first,
            self.y_first - (self.rows - 1) as f64 * self.dy,
        ]
    }

    /// The grid in the local frame whose origin is the projected point `origin` (default:
    /// the south-west node), rows reordered south to north.
    pub fn to_local(&self, origin: Option<[f64; 2]>) -> DemGrid {
        self.clone().into_local(origin)
    }

    /// [`GeoTiffDem::to_local`] without a copy: the rows are flipped in place.
    pub fn into_local(self, origin: Option<[f64; 2]>) -> DemGrid {
        let sw = self.south_west();
        let o = origin.unwrap_or(sw);
        let mut heights = self.heights;
        flip_rows(&mut heights, self.cols, self.rows);
        DemGrid {
            cols: self.cols,
            rows: self.rows,
            x0: sw[0] - o[0],
            y0: sw[1] - o[1],
            dx: self.dx,
            dy: self.dy,
            heights,
            resample_error_m: 0.0,
        }
    }
}

/// Reverses the order of the `rows` rows of `cols` values in `v`, in place.
fn flip_rows(v: &mut [f32], cols: usize, rows: usize) {
    for r in 0..rows / 2 {
        let (top, bottom) = v.split_at_mut((rows - 1 - r) * cols);
        top[r * cols..(r + 1) * cols].swap_with_slice(&mut bottom[..cols]);
    }
}

/// Reads a GeoTIFF elevation model.
pub fn read_geotiff(path: &Path) -> Result<GeoTiffDem, DemError> {
    let name = path.display().to_string();
    let (file, len) = open_plain(path)?;
    if len > MAX_GEOTIFF_BYTES {
        return Err(InputError::TooLarge {
            path: name,
            limit: MAX_GEOTIFF_BYTES,
            what: "a GeoTIFF",
        }
        .into());
    }
    read_from(BufReader::new(file), name)
}

/// Reads a GeoTIFF elevation model held in memory; `name` names it in errors.
pub fn read_geotiff_bytes(bytes: &[u8], name: &str) -> Result<GeoTiffDem, DemError> {
    read_from(std::io::Cursor::new(bytes), name.to_string())
}

fn read_from<R: std::io::Read + std::io::Seek>(
    reader: R,
    name: String,
) -> Result<GeoTiffDem, DemError> {
    let tiff_err = |e: tiff::TiffError| DemError::Tiff {
        path: name.clone(),
        reason: e.to_string(),
    };
    let geo_err = |reason: String| DemError::Georeference {
        path: name.clone(),
        reason,
    };
    let mut limits = Limits::default();
    limits.decoding_buffer_size = MAX_DECODED_BYTES as usize;
    let mut dec = Decoder::new(reader).map_err(tiff_err)?.with_limits(limits);
    let (w, h) = dec.dimensions().map_err(tiff_err)?;
    let (cols, rows) = (w as usize, h as usize);
    if (w as u64) * (h as u64) > MAX_SAMPLES {
        return Err(geo_err(format!(
            "{w} x {h} samples is more than the limit of {MAX_SAMPLES}"
        )));
    }
    // Decompression is bounded by the declared size (the decoder never inflates past the
    // image) and by MAX_DECODED_BYTES; what that size needs must also be to be had: ask for
    // it now, so that a machine without the memory gets an error, not an abort.
    let bits = dec
        .find_tag_unsigned::<u16>(Tag::BitsPerSample)
        .map_err(tiff_err)?
        .unwrap_or(8);
    let decoded = (w as u64) * (h as u64) * u64::from(bits.div_ceil(8));
    if decoded > MAX_DECODED_BYTES {
        return Err(geo_err(format!(
            "{w} x {h} samples of {bits} bits decode to {decoded} bytes, more than the limit of {MAX_DECODED_BYTES}"
        )));
    }
    let mut probe: Vec<u8> = Vec::new();
    probe
        .try_reserve_exact(decoded as usize + (w as usize) * (h as usize) * 4)
        .map_err(|_| {
            geo_err(format!(
                "{w} x {h} samples need {} bytes of memory, which this machine cannot give",
                decoded + (w as u64) * (h as u64) * 4
            ))
        })?;
    drop(probe);
    if cols < 2 || rows < 2 {
        return Err(geo_err(format!(
            "{w} x {h} samples: at least 2 x 2 are needed"
        )));
    }
    let samples = dec
        .find_tag_unsigned::<u16>(Tag::SamplesPerPixel)
        .map_err(tiff_err)?
        .unwrap_or(1);
    if samples != 1 {
        return Err(geo_err(format!(
            "{samples} samples per pixel: an elevation model has one"
        )));
    }
    let scale = f64_tag(&mut dec, Tag::ModelPixelScaleTag).map_err(tiff_err)?;
    let tie = f64_tag(&mut dec, Tag::ModelTiepointTag).map_err(tiff_err)?;
    let transform = f64_tag(&mut dec, Tag::ModelTransformationTag).map_err(tiff_err)?;
    let keys = dec
        .find_tag(Tag::GeoKeyDirectoryTag)
        .map_err(tiff_err)?
        .map(|v| v.into_u16_vec())
        .transpose()
        .map_err(tiff_err)?;
    let pixel_is_point = keys.as_deref().and_then(|k| geo_key(k, 1025)) == Some(2);
    let citation = dec
        .find_tag(Tag::Unknown(34737))
        .map_err(tiff_err)?
        .and_then(|v| v.into_string().ok())
        .map(|s| s.trim_end_matches(['|', '\0']).to_string());
    let nodata = match dec.find_tag(Tag::GdalNodata).map_err(tiff_err)? {
        None => None,
        Some(v) => {
            let text = v.into_string().map_err(tiff_err)?;
            let t = text.trim_matches(|c: char| c == '\0' || c.is_whitespace());
            Some(
                t.parse::<f64>()
                    .map_err(|_| geo_err(format!("GDAL_NODATA tag `{t}` is not a number")))?,
            )
        }
    };

    // The corner of pixel (0, 0) and the pixel size, from either georeferencing.
    let (corner_x, corner_y, dx, dy) = match (scale, tie, transform) {
        (Some(s), Some(t), _) if s.len() >= 2 && t.len() >= 6 => {
            let (sx, sy) = (s[0], s[1]);
            (t[3] - t[0] * sx, t[4] + t[1] * sy, sx, sy)
        }
        (_, _, Some(m)) if m.len() >= 16 => {
            if m[1] != 0.0 || m[4] != 0.0 {
                return Err(geo_err(
                    "ModelTransformation with rotation or shear is not supported".into(),
                ));
            }
            if m[5] >= 0.0 {
                return Err(geo_err(
                    "ModelTransformation with rows running north is not supported".into(),
                ));
            }
            (m[3], m[7], m[0], -m[5])
        }
        _ => return Err(geo_err(
            "no georeferencing: neither ModelPixelScale with ModelTiepoint nor ModelTransformation"
                .into(),
        )),
    };
    if !(dx.is_finite()
        && dx > 0.0
        && dy.is_finite()
        && dy > 0.0
        && corner_x.is_finite()
        && corner_y.is_finite())
    {
        return Err(geo_err(format!(
            "unusable pixel size {dx} x {dy} or origin ({corner_x}, {corner_y})"
        )));
    }
    // PixelIsArea: the tie point is a pixel's corner and heights belong to pixel centres.
    let half = if pixel_is_point { 0.0 } else { 0.5 };
    let x_first = corner_x + half * dx;
    let y_first = corner_y - half * dy;

    let image = dec.read_image().map_err(tiff_err)?;
    let mut heights: Vec<f32> = match image {
        DecodingResult::F32(v) => v,
        DecodingResult::F64(v) => v.into_iter().map(|x| x as f32).collect(),
        DecodingResult::I16(v) => v.into_iter().map(f32::from).collect(),
        DecodingResult::U16(v) => v.into_iter().map(f32::from).collect(),
        DecodingResult::I32(v) => v.into_iter().map(|x| x as f32).collect(),
        DecodingResult::U32(v) => v.into_iter().map(|x| x as f32).collect(),
        DecodingResult::I8(v) => v.into_iter().map(f32::from).collect(),
        DecodingResult::U8(v) => v.into_iter().map(f32::from).collect(),
        _ => return Err(geo_err("unsupported sample type".into())),
    };
    if heights.len() != cols * rows {
        return Err(geo_err(format!(
            "{} samples decoded for a {cols} x {rows} image",
            heights.len()
        )));
    }
    for v in &mut heights {
        let is_nodata = nodata.is_some_and(|n| {
            let nv = n as f32;
            *v == nv || ((*v - nv).abs() <= nv.abs() * 1e-6)
        });
        if is_nodata || !v.is_finite() {
            *v = f32::NAN;
        }
    }
    Ok(GeoTiffDem {
        cols,
        rows,
        heights,
        x_first,
        y_first,
        dx,
        dy,
        pixel_is_point,
        nodata,
        citation,
    })
}

/// A tag's values as numbers, `None` when the tag is absent.
fn f64_tag<R: std::io::Read + std::io::Seek>(
    dec: &mut Decoder<R>,
    tag: Tag,
) -> Result<Option<Vec<f64>>, tiff::TiffError> {
    dec.find_tag(tag)?.map(|v| v.into_f64_vec()).transpose()
}

/// The inline value of GeoKey `key` in a GeoKeyDirectory.
fn geo_key(dir: &[u16], key: u16) -> Option<u16> {
    let count = *dir.get(3)? as usize;
    (0..count).find_map(|i| {
        let e = dir.get(4 + 4 * i..8 + 4 * i)?;
        (e[0] == key && e[1] == 0).then_some(e[3])
    })
}

/// An ESRI ASCII grid read: samples from the top row, and the projected position of the
/// centre of the bottom-left cell.
#[derive(Debug, Clone, PartialEq)]
pub struct AsciiGrid {
    /// Columns.
    pub cols: usize,
    /// Rows.
    pub rows: usize,
    /// Cell size.
    pub cell: f64,
    /// x of the centre of the bottom-left cell.
    pub x_center: f64,
    /// y of the centre of the bottom-left cell.
    pub y_center: f64,
    /// Heights from the top row, NaN for nodata.
    pub heights: Vec<f32>,
}

impl AsciiGrid {
    /// The grid in the local frame whose origin is the projected point `origin` (default:
    /// the centre of the bottom-left cell).
    pub fn to_local(&self, origin: Option<[f64; 2]>) -> DemGrid {
        self.clone().into_local(origin)
    }

    /// [`AsciiGrid::to_local`] without a copy: the rows are flipped in place.
    pub fn into_local(self, origin: Option<[f64; 2]>) -> DemGrid {
        let o = origin.unwrap_or([self.x_center, self.y_center]);
        let mut heights = self.heights;
        flip_rows(&mut heights, self.cols, self.rows);
        DemGrid {
            cols: self.cols,
            rows: self.rows,
            x0: self.x_center - o[0],
            y0: self.y_center - o[1],
            dx: self.cell,
            dy: self.cell,
            heights,
            resample_error_m: 0.0,
        }
    }
}

/// Reads an ESRI ASCII grid (`.asc`): `ncols`, `nrows`, `xllcorner` or `xllcenter`,
/// `yllcorner` or `yllcenter`, `cellsize`, optional `NODATA_value`, then the rows from the
/// north. Sizes are checked before anything is allocated.
pub fn read_ascii_grid(path: &Path) -> Result<AsciiGrid, DemError> {
    let name = path.display().to_string();
    let text = read_text_limited(path, MAX_ASCII_GRID_BYTES, "an ESRI ASCII grid")?;
    parse_ascii_grid(&text, &name)
}

/// [`read_ascii_grid`] on text; `name` names it in errors.
pub fn parse_ascii_grid(text: &str, name: &str) -> Result<AsciiGrid, DemError> {
    // Line 0 stands for "the header as a whole".
    let fail = |line: usize, reason: String| DemError::Georeference {
        path: if line == 0 {
            name.to_string()
        } else {
            format!("{name}:{line}")
        },
        reason,
    };
    let mut lines = text.lines().enumerate().peekable();
    let (mut ncols, mut nrows, mut cell, mut nodata) = (None, None, None, None);
    let (mut x, mut y, mut x_is_center, mut y_is_center) = (None, None, false, false);
    while let Some((i, line)) = lines.peek().copied() {
        let mut parts = line.split_whitespace();
        let Some(key) = parts.next() else {
            lines.next();
            continue;
        };
        if key.parse::<f64>().is_ok() {
            break;
        }
        let value = parts
            .next()
            .ok_or_else(|| fail(i + 1, format!("header `{key}` has no value")))?;
        let num: f64 = value
            .parse()
            .map_err(|_| fail(i + 1, format!("header `{key}`: `{value}` is not a number")))?;
        match key.to_ascii_lowercase().as_str() {
            "ncols" => ncols = Some(num),
            "nrows" => nrows = Some(num),
            "cellsize" => cell = Some(num),
            "nodata_value" => nodata = Some(num),
            "xllcorner" => x = Some(num),
            "xllcenter" => {
                x = Some(num);
                x_is_center = true;
            }
            "yllcorner" => y = Some(num),
            "yllcenter" => {
                y = Some(num);
                y_is_center = true;
            }
            other => return Err(fail(i + 1, format!("unknown header `{other}`"))),
        }
        lines.next();
    }
    let count = |v: Option<f64>, key: &str| -> Result<usize, DemError> {
        match v {
            Some(n) if n.fract() == 0.0 && (2.0..=1e6).contains(&n) => Ok(n as usize),
            Some(n) => Err(fail(
                0,
                format!("`{key}` {n} is not a whole number from 2 to 1000000"),
            )),
            None => Err(fail(0, format!("header `{key}` is missing"))),
        }
    };
    let (cols, rows) = (count(ncols, "ncols")?, count(nrows, "nrows")?);
    if (cols as u64) * (rows as u64) > MAX_SAMPLES {
        return Err(fail(
            0,
            format!("{cols} x {rows} cells is more than the limit of {MAX_SAMPLES}"),
        ));
    }
    let cell = match cell {
        Some(c) if c.is_finite() && c > 0.0 => c,
        _ => {
            return Err(fail(
                0,
                "header `cellsize` is missing or not positive".into(),
            ))
        }
    };
    let (x, y) = match (x, y) {
        (Some(x), Some(y)) if x.is_finite() && y.is_finite() => (x, y),
        _ => {
            return Err(fail(
                0,
                "headers `xllcorner`/`xllcenter` and `yllcorner`/`yllcenter` are needed".into(),
            ))
        }
    };
    // Each value takes at least one character and a separator: a header that declares more
    // cells than the text can hold is lying, and nothing is reserved for it.
    let room = text.len() / 2 + 1;
    if cols * rows > room {
        return Err(fail(
            0,
            format!(
                "the header declares {cols} x {rows} cells, but the file's {} bytes hold at most {room} values",
                text.len()
            ),
        ));
    }
    let mut heights = Vec::with_capacity(cols * rows);
    let mut last_line = 0;
    for (i, line) in lines {
        last_line = i + 1;
        for tok in line.split_whitespace() {
            let v: f64 = tok
                .parse()
                .map_err(|_| fail(i + 1, format!("`{tok}` is not a number")))?;
            if heights.len() == cols * rows {
                return Err(fail(
                    i + 1,
                    format!("more than the declared {cols} x {rows} values"),
                ));
            }
            let void = nodata.is_some_and(|n| v == n) || !v.is_finite();
            heights.push(if void { f32::NAN } else { v as f32 });
        }
    }
    if heights.len() != cols * rows {
        return Err(fail(
            last_line,
            format!("{} values for the declared {cols} x {rows}", heights.len()),
        ));
    }
    Ok(AsciiGrid {
        cols,
        rows,
        cell,
        x_center: if x_is_center { x } else { x + cell / 2.0 },
        y_center: if y_is_center { y } else { y + cell / 2.0 },
        heights,
    })
}

/// An SRTM tile (`.hgt`): square, big-endian 16-bit heights from the north-west corner, 1
/// or 3 arc-seconds apart (known from the file size), void -32768; the name (`N47E008.hgt`)
/// gives the south-west corner.
#[derive(Debug, Clone, PartialEq)]
pub struct SrtmTile {
    /// Samples per row and per column (3601 or 1201).
    pub size: usize,
    /// Latitude of the south edge, degrees.
    pub south: f64,
    /// Longitude of the west edge, degrees.
    pub west: f64,
    /// Heights from the north-west corner, row by row, NaN for voids (EGM96 geoid heights).
    pub heights: Vec<f32>,
}

impl SrtmTile {
    /// Bilinear height at (latitude, longitude); `None` outside the tile, NaN over a void.
    pub fn height(&self, lat: f64, lon: f64) -> Option<f64> {
        let n = (self.size - 1) as f64;
        let fx = (lon - self.west) * n;
        let fy = (self.south + 1.0 - lat) * n;
        if !(0.0..=n).contains(&fx) || !(0.0..=n).contains(&fy) {
            return None;
        }
        let i = (fx as usize).min(self.size - 2);
        let j = (fy as usize).min(self.size - 2);
        let (tx, ty) = (fx - i as f64, fy - j as f64);
        let at = |i: usize, j: usize| self.heights[j * self.size + i] as f64;
        let a = at(i, j) + (at(i + 1, j) - at(i, j)) * tx;
        let b = at(i, j + 1) + (at(i + 1, j + 1) - at(i, j + 1)) * tx;
        Some(a + (b - a) * ty)
    }

    /// Spacing of samples, degrees.
    pub fn step_deg(&self) -> f64 {
        1.0 / (self.size - 1) as f64
    }
}

impl SrtmTile {
    /// Resamples the tile onto a grid of the local frame covering `x` by `y`, nodes at most
    /// `spacing` metres apart, through `to_wgs84` (local point -> latitude, longitude). The
    /// largest difference between the new grid's bilinear surface and the tile's, measured
    /// at every cell centre, is recorded as `resample_error_m`. `None` if any node falls
    /// outside the tile.
    pub fn resample(
        &self,
        x: [f64; 2],
        y: [f64; 2],
        spacing: f64,
        to_wgs84: impl Fn([f64; 3]) -> [f64; 3],
    ) -> Option<DemGrid> {
        let cols = ((x[1] - x[0]) / spacing).ceil().max(1.0) as usize + 1;
        let rows = ((y[1] - y[0]) / spacing).ceil().max(1.0) as usize + 1;
        let dx = (x[1] - x[0]) / (cols - 1) as f64;
        let dy = (y[1] - y[0]) / (rows - 1) as f64;
        let sample = |px: f64, py: f64| -> Option<f64> {
            let g = to_wgs84([px, py, 0.0]);
            self.height(g[0], g[1])
        };
        let mut heights = Vec::with_capacity(cols * rows);
        for j in 0..rows {
            for i in 0..cols {
                heights.push(sample(x[0] + i as f64 * dx, y[0] + j as f64 * dy)? as f32);
            }
        }
        let mut grid = DemGrid {
            cols,
            rows,
            x0: x[0],
            y0: y[0],
            dx,
            dy,
            heights,
            resample_error_m: 0.0,
        };
        let mut worst: f64 = 0.0;
        for j in 0..rows - 1 {
            for i in 0..cols - 1 {
                let (px, py) = (x[0] + (i as f64 + 0.5) * dx, y[0] + (j as f64 + 0.5) * dy);
                if let Some(t) = sample(px, py) {
                    let d = (grid.height(px, py) - t).abs();
                    if d.is_finite() {
                        worst = worst.max(d);
                    }
                }
            }
        }
        grid.resample_error_m = worst;
        Some(grid)
    }
}

/// Reads an SRTM `.hgt` tile; the tile's corner comes from its file name.
pub fn read_srtm(path: &Path) -> Result<SrtmTile, DemError> {
    let name = path.display().to_string();
    let stem = path
        .file_stem()
        .and_then(|s| s.to_str())
        .ok_or_else(|| DemError::Georeference {
            path: name.clone(),
            reason: "no tile name".into(),
        })?;
    // The size decides the resolution: refuse a wrong size before reading the file.
    let (_, len) = open_plain(path)?;
    srtm_size(len, &name)?;
    let bytes = read_limited(path, 3601 * 3601 * 2, "an SRTM tile")?;
    parse_srtm(&bytes, stem, &name)
}

/// Tile side (3601 or 1201) of an `.hgt` file of `len` bytes.
fn srtm_size(len: u64, name: &str) -> Result<usize, DemError> {
    match len {
        n if n == 3601 * 3601 * 2 => Ok(3601),
        n if n == 1201 * 1201 * 2 => Ok(1201),
        n => Err(DemError::Georeference {
            path: name.to_string(),
            reason: format!(
                "{n} bytes is neither a 1 arc-second (3601 x 3601) nor a 3 arc-second (1201 x 1201) tile"
            ),
        }),
    }
}

/// Parses the bytes of an SRTM tile named `stem` (like `N47E008`); `name` is used in errors.
pub fn parse_srtm(bytes: &[u8], stem: &str, name: &str) -> Result<SrtmTile, DemError> {
    let bad = |reason: String| DemError::Georeference {
        path: name.to_string(),
        reason,
    };
    let stem = stem.to_ascii_uppercase();
    let parse = |s: &str, pos: char, neg: char, max: f64| -> Option<f64> {
        let sign = match s.chars().next()? {
            c if c == pos => 1.0,
            c if c == neg => -1.0,
            _ => return None,
        };
        let v: f64 = s.get(1..)?.parse().ok()?;
        (v <= max).then_some(sign * v)
    };
    let (south, west) = match (
        stem.get(0..3).and_then(|s| parse(s, 'N', 'S', 90.0)),
        stem.get(3..7).and_then(|s| parse(s, 'E', 'W', 180.0)),
    ) {
        (Some(s), Some(w)) if stem.len() == 7 => (s, w),
        _ => {
            return Err(bad(format!(
                "`{stem}` is not an SRTM tile name like N47E008 (south-west corner)"
            )))
        }
    };
    let size = srtm_size(bytes.len() as u64, name)?;
    let heights = bytes
        .chunks_exact(2)
        .map(|b| match i16::from_be_bytes([b[0], b[1]]) {
            -32768 => f32::NAN,
            v => f32::from(v),
        })
        .collect();
    Ok(SrtmTile {
        size,
        south,
        west,
        heights,
    })
}
