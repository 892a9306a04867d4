//! Texture decoding shared by the model loaders: PNG or JPEG bytes → [`Texture`] (RGBA8, top
//! row first), downscaled when a side exceeds a limit so a huge scan texture does not hold
//! gigabytes.

use crate::Warning;
use crate::mesh::Texture;
use image::imageops::FilterType;
use image::{ColorType, ImageDecoder};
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
    warnings: &mut Vec<Warning>,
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
    let max_side = max_side.max(1);
    if w > 0 && h > 0 && w <= max_side && h <= max_side {
        let decoder = reader
            .into_decoder()
            .map_err(|e| format!("texture {source} could not be decoded: {e}"))?;
        return decode_rgba(decoder, w, h)
            .map(|rgba| Texture {
                width: w,
                height: h,
                rgba,
                source: source.to_string(),
            })
            .map_err(|e| format!("texture {source} could not be decoded: {e}"));
    }
    let mut img = reader
        .decode()
        .map_err(|e| format!("texture {source} could not be decoded: {e}"))?;
    let (w, h) = (img.width(), img.height());
    if w == 0 || h == 0 {
        return Err(format!("texture {source} is empty ({w}×{h})"));
    }
    if w > max_side || h > max_side {
        img = img.resize(max_side, max_side, FilterType::Triangle);
        warnings.push(Warning::TextureDownscaled {
            source: source.to_string(),
            width: w,
            height: h,
            to: (img.width(), img.height()),
        });
    }
    let rgba = img.into_rgba8();
    Ok(Texture {
        width: rgba.width(),
        height: rgba.height(),
        rgba: rgba.into_raw(),
        source: source.to_string(),
    })
}

/// The `w × h` RGBA8 pixels of an image `decoder` decodes, as `DynamicImage::into_rgba8`
/// gives them. An RGB8 image (most textures) is decoded straight into the RGBA buffer and
/// widened in place, so that no RGB copy of it is made: fresh memory costs more than the
/// copying.
fn decode_rgba(decoder: impl ImageDecoder, w: u32, h: u32) -> image::ImageResult<Vec<u8>> {
    if decoder.color_type() != ColorType::Rgb8 {
        return Ok(image::DynamicImage::from_decoder(decoder)?
            .into_rgba8()
            .into_raw());
    }
    let pixels = w as usize * h as usize;
    let rgb = usize::try_from(decoder.total_bytes()).unwrap_or(usize::MAX);
    if rgb != pixels * 3 {
        return Err(image::ImageError::Limits(
            image::error::LimitError::from_kind(image::error::LimitErrorKind::DimensionError),
        ));
    }
    let mut rgba = vec![0u8; pixels * 4];
    decoder.read_image(&mut rgba[..rgb])?;
    // Pixel i moves from 3i to 4i, the last ones first, by blocks of pixels a..b whose new
    // places 4a..4b lie past their old ones 3a..3b (4a ≥ 3b, so a ≥ ¾ b); the first four
    // one at a time (a pixel's new place is past the old places of those before it).
    let mut b = pixels;
    while b > 4 {
        let a = (3 * b).div_ceil(4);
        let (old, new) = rgba.split_at_mut(4 * a);
        for (d, s) in new[..4 * (b - a)]
            .chunks_exact_mut(4)
            .zip(old[3 * a..3 * b].chunks_exact(3))
        {
            d.copy_from_slice(&[s[0], s[1], s[2], 255]);
        }
        b = a;
    }
    for i in (0..b).rev() {
        let (s, d) = (3 * i, 4 * i);
        let [r, g, b] = [rgba[s], rgba[s + 1], rgba[s + 2]];
        rgba[d..d + 4].copy_from_slice(&[r, g, b, 255]);
    }
    Ok(rgba)
}

/// Reads and decodes the image file at `path` (see [`decode`]); `source` in the texture is
/// the file name.
pub fn load_file(
    path: &Path,
    max_side: u32,
    warnings: &mut Vec<Warning>,
) -> Result<Texture, String> {
    let bytes = std::fs::read(path).map_err(|e| {
        format!(
            "texture {}: {}",
            path.display(),
            crate::error::io_message(&e)
        )
    })?;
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

    /// An RGB image (widened in place) and a grey one decode to the pixels `into_rgba8`
    /// gives.
    #[test]
    fn rgb_and_grey_images_decode_as_into_rgba8() {
        let mut images = vec![image::DynamicImage::ImageLuma8(image::GrayImage::from_fn(
            5,
            9,
            |x, y| image::Luma([(x * 40 + y) as u8]),
        ))];
        // RGB images of 1 to 407 pixels (widened by blocks, the first four one by one).
        for (w, h) in [(1, 1), (2, 1), (1, 4), (5, 1), (3, 3), (37, 11)] {
            images.push(image::DynamicImage::ImageRgb8(image::RgbImage::from_fn(
                w,
                h,
                |x, y| image::Rgb([x as u8 * 7, y as u8 * 23, (x * y) as u8 ^ 0x5a]),
            )));
        }
        for img in images {
            let mut png = Cursor::new(Vec::new());
            img.write_to(&mut png, image::ImageFormat::Png).unwrap();
            let mut w = Vec::new();
            let t = decode(png.get_ref(), "t.png", MAX_TEXTURE_SIDE, &mut w).unwrap();
            assert_eq!((t.width, t.height), (img.width(), img.height()));
            assert_eq!(t.rgba, img.into_rgba8().into_raw());
            assert!(w.is_empty());
        }
    }

    #[test]
    fn oversized_texture_is_downscaled_with_a_warning() {
        let png = png_bytes(40, 10, |_, _| [9, 9, 9, 255]);
        let mut w = Vec::new();
        let t = decode(&png, "big.png", 16, &mut w).unwrap();
        assert_eq!((t.width, t.height), (16, 4));
        assert_eq!(w.len(), 1);
        assert_eq!(
            w[0].to_string(),
            "texture big.png is 40×10 px; downscaled to 16×4"
        );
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
