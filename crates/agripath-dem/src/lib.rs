//! Elevation files for agripath. GeoTIFF digital elevation models (float or integer samples,
//! striped or tiled, uncompressed, DEFLATE or LZW; georeferenced by ModelPixelScale +
//! ModelTiepoint or by an axis-aligned ModelTransformation; PixelIsArea or PixelIsPoint;
//! nodata from the GDAL_NODATA tag) are read into an [`agripath::world::DemGrid`] placed in
//! the local frame.

#![warn(missing_docs)]

use std::fs::File;
use std::io::BufReader;
use std::path::Path;

use agripath::world::DemGrid;
use tiff::decoder::{Decoder, DecodingResult, Limits};
use tiff::tags::Tag;

/// Largest DEM accepted, in samples (a 20,000 x 20,000 grid).
pub const MAX_SAMPLES: u64 = 400_000_000;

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
        let sw = self.south_west();
        let o = origin.unwrap_or(sw);
        let mut heights = Vec::with_capacity(self.heights.len());
        for r in (0..self.rows).rev() {
            heights.extend_from_slice(&self.heights[r * self.cols..(r + 1) * self.cols]);
        }
        DemGrid {
            cols: self.cols,
            rows: self.rows,
            x0: sw[0] - o[0],
            y0: sw[1] - o[1],
            dx: self.dx,
            dy: self.dy,
            heights,
        }
    }
}

/// Reads a GeoTIFF elevation model.
pub fn read_geotiff(path: &Path) -> Result<GeoTiffDem, DemError> {
    let name = path.display().to_string();
    let file = File::open(path).map_err(|source| DemError::Io {
        path: name.clone(),
        source,
    })?;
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
    limits.decoding_buffer_size = (MAX_SAMPLES * 8) as usize;
    let mut dec = Decoder::new(reader).map_err(tiff_err)?.with_limits(limits);
    let (w, h) = dec.dimensions().map_err(tiff_err)?;
    let (cols, rows) = (w as usize, h as usize);
    if (w as u64) * (h as u64) > MAX_SAMPLES {
        return Err(geo_err(format!(
            "{w} x {h} samples is more than the limit of {MAX_SAMPLES}"
        )));
    }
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
    let scale = dec
        .find_tag(Tag::ModelPixelScaleTag)
        .map_err(tiff_err)?
        .map(|v| v.into_f64_vec())
        .transpose()
        .map_err(tiff_err)?;
    let tie = dec
        .find_tag(Tag::ModelTiepointTag)
        .map_err(tiff_err)?
        .map(|v| v.into_f64_vec())
        .transpose()
        .map_err(tiff_err)?;
    let transform = dec
        .find_tag(Tag::ModelTransformationTag)
        .map_err(tiff_err)?
        .map(|v| v.into_f64_vec())
        .transpose()
        .map_err(tiff_err)?;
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

/// The inline value of GeoKey `key` in a GeoKeyDirectory.
fn geo_key(dir: &[u16], key: u16) -> Option<u16> {
    let count = *dir.get(3)? as usize;
    (0..count).find_map(|i| {
        let e = dir.get(4 + 4 * i..8 + 4 * i)?;
        (e[0] == key && e[1] == 0).then_some(e[3])
    })
}
