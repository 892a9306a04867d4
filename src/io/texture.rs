//! Texture decoding shared by the model loaders: PNG or JPEG bytes → [`Texture`] (RGBA8, top
//! row first), downscaled when a side exceeds a limit so a huge scan texture does not hold
//! gigabytes.

use crate::mesh::Texture;
use image::imageops::FilterType;
use std::io::Cursor;
use std::path::Path;

/// The largest texture side (pixels) kept as is; larger images are downscaled to fit.
pub const MAX_TEXTURE_SIDE: u32 = 8192;

/// Memory the decoder may use for one image (bytes): enough for a 16k × 16k RGBA image,
/// which is then downscaled; a header claiming more is an error, not an allocation.
const DECODE_BUDGET: u64 = 1 << 30;

/// Decodes PNG or JPEG `bytes` (format sniffed from the content) into an RGBA8 texture.
///
/// If either side exceeds `max_side` pixels the image is resized (triangle filter, aspect
/// kept) so that both fit, and a warning naming `source` is pushed. The error is a
/// one-line reason, for the caller to turn into a warning.
pub fn decode(
    bytes: &[u8],
    source: &str,
    max_side: u32,
    warnings: &mut Vec<String>,
) -> Result<Texture, String> {
    let mut reader = image::ImageReader::new(Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| format!("texture {source}: {e}"))?;
    // The header says how large the image is: refuse before allocating anything for it.
    let (w, h) = image::ImageReader::new(Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| format!("texture {source}: {e}"))?
        .into_dimensions()
        .map_err(|e| format!("texture {source} could not be decoded: {e}"))?;
    let need = super::memory::decoded_image_bytes(w, h) / 2;
    if need > DECODE_BUDGET {
        return Err(format!(
            "texture {source} is {w}×{h} px: decoding it would take {}, more than the {} allowed for one texture (scale it down to at most {max_side} px a side)",
            super::memory::human(need),
            super::memory::human(DECODE_BUDGET)
        ));
    }
    let mut limits = image::Limits::default();
    limits.max_alloc = Some(DECODE_BUDGET);
    reader.limits(limits);
    let mut img = reader
        .decode()
        .map_err(|e| format!("texture {source} could not be decoded: {e}"))?;
    let (w, h) = (img.width(), img.height());
    if w == 0 || h == 0 {
        return Err(format!("texture {source} is empty ({w}×{h})"));
    }
    let max_side = max_side.max(1);
    if w > max_side || h > max_side {
        img = img.resize(max_side, max_side, FilterType::Triangle);
        warnings.push(format!(
            "texture {source} is {w}×{h} px; downscaled to {}×{}",
            img.width(),
            img.height()
        ));
    }
    let rgba = img.into_rgba8();
    Ok(Texture {
        width: rgba.width(),
        height: rgba.height(),
        rgba: rgba.into_raw(),
        source: source.to_string(),
    })
}

/// Reads and decodes the image file at `path` (see [`decode`]); `source` in the texture is
/// the file name.
pub fn load_file(
    path: &Path,
    max_side: u32,
    warnings: &mut Vec<String>,
) -> Result<Texture, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("texture {}: {e}", path.display()))?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.display().to_string());
    decode(&bytes, &name, max_side, warnings).map_err(|e| format!("{e} ({})", path.display()))
}

/// PNG bytes of a `w × h` RGBA image whose pixel `(x, y)` is `f(x, y)` (for tests).
#[cfg(test)]
pub(crate) fn png_bytes(w: u32, h: u32, f: impl Fn(u32, u32) -> [u8; 4]) -> Vec<u8> {
    let img = image::RgbaImage::from_fn(w, h, |x, y| image::Rgba(f(x, y)));
    let mut out = Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png)
        .expect("encode png");
    out.into_inner()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decodes_png_top_row_first() {
        let png = png_bytes(3, 2, |x, y| [x as u8 * 10, y as u8 * 100, 7, 255]);
        let mut w = Vec::new();
        let t = decode(&png, "t.png", MAX_TEXTURE_SIDE, &mut w).unwrap();
        assert_eq!((t.width, t.height), (3, 2));
        assert_eq!(t.rgba.len(), 24);
        // pixel (2, 1): row 1, column 2
        assert_eq!(&t.rgba[(3 + 2) * 4..(3 + 2) * 4 + 4], &[20, 100, 7, 255]);
        assert!(w.is_empty());
    }

    #[test]
    fn oversized_texture_is_downscaled_with_a_warning() {
        let png = png_bytes(40, 10, |_, _| [9, 9, 9, 255]);
        let mut w = Vec::new();
        let t = decode(&png, "big.png", 16, &mut w).unwrap();
        assert_eq!((t.width, t.height), (16, 4));
        assert_eq!(w.len(), 1);
        assert!(w[0].contains("big.png"), "{w:?}");
        assert_eq!(&t.rgba[0..4], &[9, 9, 9, 255]);
    }

    #[test]
    fn a_huge_texture_is_refused_from_its_header() {
        // 20000 × 20000 of one colour compresses to a few hundred kB; decoding would take 1.6 GB.
        let img = image::GrayImage::new(20000, 20000);
        let mut png = Cursor::new(Vec::new());
        img.write_to(&mut png, image::ImageFormat::Png).unwrap();
        let png = png.into_inner();
        assert!(png.len() < 2_000_000, "{}", png.len());
        let mut w = Vec::new();
        let e = decode(&png, "huge.png", MAX_TEXTURE_SIDE, &mut w).unwrap_err();
        assert!(
            e.contains("huge.png") && e.contains("20000×20000") && e.contains("1.5 GiB"),
            "{e}"
        );
    }

    #[test]
    fn garbage_is_an_error_not_a_panic() {
        let mut w = Vec::new();
        assert!(decode(b"not an image", "x.png", 64, &mut w).is_err());
        let png = png_bytes(4, 4, |_, _| [0; 4]);
        assert!(decode(&png[..png.len() / 2], "cut.png", 64, &mut w).is_err());
        assert!(load_file(Path::new("/nonexistent/t.png"), 64, &mut w).is_err());
    }
}
