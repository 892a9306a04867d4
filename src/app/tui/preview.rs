//! The layout preview: the drawing painted by tiny-skia as the PNG preview is, the pixels
//! resvg gives for its outlined SVG (off the UI thread), and drawn with
//! half-block cells (works in any terminal over ssh), or, as an option, also rasterised at
//! the cells' pixel size and encoded as a Kitty or Sixel image on the same worker
//! ([`crate::app::tui::graphics`]), so the UI thread only writes bytes.

use crate::app::tui::graphics::{self, Encoded, GraphicsMode};
use potroll::drawing::Drawing;
use potroll::io::output::preview::{Resampling, SheetPainter};
use potroll::params::Params;
use potroll::pipeline::{Prepared, Unrolled, bake_all, bake_px_size, draw};
use potroll::raster::bake::Baked;
use potroll::{Error, Result};
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::Color;
use ratatui::widgets::Widget;
use resvg::tiny_skia::{Pixmap, PixmapMut, Transform};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::mpsc::{Receiver, Sender};

/// A rendered preview, RGBA8, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct PreviewImage {
    pub generation: u64,
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
    /// The same layout as a terminal image over the preview's cells, when a graphics mode
    /// was asked for (and encoding worked).
    pub graphics: Option<Encoded>,
}

impl PreviewImage {
    /// The pixel at `(x, y)`, `None` outside the image or where it is mostly transparent.
    pub fn pixel(&self, x: u32, y: u32) -> Option<[u8; 3]> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let i = 4 * (y as usize * self.width as usize + x as usize);
        let p = self.rgba.get(i..i + 4)?;
        (p[3] >= 128).then_some([p[0], p[1], p[2]])
    }
}

/// Bake resolution of the preview, dots per inch on the drawing: enough for a terminal.
pub const PREVIEW_DPI: f64 = 40.0;

/// Renders the layout of `unrolled` into a `width × height` pixel image (the drawing fitted
/// and centred, transparent around it): bake at [`PREVIEW_DPI`], draw, paint. `height` is
/// twice the preview's rows (two pixels per cell).
///
/// Errors: [`Error::Output`] when the drawing cannot be made or the SVG does not parse.
#[cfg(test)]
pub fn render(
    prep: &Prepared,
    unrolled: &Unrolled,
    params: &Params,
    generation: u64,
    width: u32,
    height: u32,
) -> Result<PreviewImage> {
    let (drawing, baked) = layout(prep, unrolled, params)?;
    let painter = painter(&drawing, &baked)?;
    let rgba = rasterise(&painter, width, height)?;
    Ok(PreviewImage {
        generation,
        width: width.max(1),
        height: height.max(1),
        rgba,
        graphics: None,
    })
}

/// The error of a preview that could not be made.
fn preview_error(message: String) -> Error {
    Error::Output {
        path: PathBuf::from("preview"),
        message,
    }
}

/// The layout of `unrolled` at [`PREVIEW_DPI`]: the drawing and the rasters it was drawn
/// from.
fn layout(prep: &Prepared, unrolled: &Unrolled, params: &Params) -> Result<(Drawing, Vec<Baked>)> {
    let low = Params {
        dpi: Some(PREVIEW_DPI),
        ..params.clone()
    };
    let px = bake_px_size(prep, unrolled, &low, &mut Vec::new());
    let baked = bake_all(unrolled, px);
    let drawing = draw(prep, unrolled, &baked, &low, "")?;
    Ok((drawing, baked))
}

/// The painter of a layout (the export's preview's: the same pixels as resvg's rendering
/// of its outlined SVG).
fn painter<'a>(drawing: &Drawing, baked: &'a [Baked]) -> Result<SheetPainter<'a>> {
    SheetPainter::new(drawing, baked).ok_or_else(|| preview_error("the layout has no area".into()))
}

/// The sheet fitted and centred on white paper in a `width × height` RGBA8 image (at least
/// 1 × 1), transparent around the sheet. tiny-skia's premultiplied colours are divided by
/// alpha, so the antialiased edge of the sheet keeps its colour. Rasters are resampled
/// bicubically (usvg's default).
fn rasterise(painter: &SheetPainter, width: u32, height: u32) -> Result<Vec<u8>> {
    let size = painter.size();
    rasterise_with(
        (size.width(), size.height()),
        |ts, pixmap| painter.paint(ts, Resampling::Bicubic, pixmap),
        width,
        height,
    )
}

/// [`rasterise`] of a sheet `w × h` CSS pixels that `paint` paints at a transform.
fn rasterise_with(
    (w, h): (f32, f32),
    paint: impl Fn(Transform, &mut PixmapMut),
    width: u32,
    height: u32,
) -> Result<Vec<u8>> {
    let mut pixmap = Pixmap::new(width.max(1), height.max(1))
        .ok_or_else(|| preview_error(format!("cannot allocate a {width}×{height} preview")))?;
    if w > 0.0 && h > 0.0 {
        let s = (width as f32 / w).min(height as f32 / h);
        let (dx, dy) = ((width as f32 - w * s) / 2.0, (height as f32 - h * s) / 2.0);
        // The sheet is white paper; its area is filled before the drawing goes on it.
        let mut paper = Pixmap::new(
            ((w * s).round() as u32).max(1),
            ((h * s).round() as u32).max(1),
        )
        .ok_or_else(|| preview_error("cannot allocate the preview sheet".into()))?;
        paper.fill(tiny_skia::Color::WHITE);
        paint(Transform::from_scale(s, s), &mut paper.as_mut());
        pixmap.draw_pixmap(
            dx.round() as i32,
            dy.round() as i32,
            paper.as_ref(),
            &tiny_skia::PixmapPaint::default(),
            Transform::identity(),
            None,
        );
    }
    let mut rgba = pixmap.take();
    for p in rgba.chunks_exact_mut(4) {
        let a = p[3] as u32;
        if a > 0 && a < 255 {
            for c in &mut p[..3] {
                *c = ((*c as u32 * 255 + a / 2) / a).min(255) as u8;
            }
        }
    }
    Ok(rgba)
}

/// The largest terminal image rendered, in pixels (width × height); a larger cell area is
/// rendered smaller (Kitty scales it up onto the cells, Sixel shows it smaller).
pub const MAX_GRAPHICS_PIXELS: u64 = 4_000_000;

/// The pixel size of a `cols × rows` cell image with `cell_px` cells, within
/// [`MAX_GRAPHICS_PIXELS`] (the aspect kept).
pub fn graphics_px(cols: u16, rows: u16, cell_px: (u16, u16)) -> (u32, u32) {
    let w = cols as u64 * cell_px.0.max(1) as u64;
    let h = rows as u64 * cell_px.1.max(1) as u64;
    let n = w * h;
    if n <= MAX_GRAPHICS_PIXELS {
        return (w.max(1) as u32, h.max(1) as u32);
    }
    let s = (MAX_GRAPHICS_PIXELS as f64 / n as f64).sqrt();
    (
        ((w as f64 * s) as u32).max(1),
        ((h as f64 * s) as u32).max(1),
    )
}

/// Renders a job: the half-block image, and the terminal image when one is asked for (its
/// encoding error goes to the caller like any other).
pub fn render_job(job: &PreviewJob) -> Result<PreviewImage> {
    let (drawing, baked) = layout(&job.prep, &job.unrolled, &job.params)?;
    let painter = painter(&drawing, &baked)?;
    let rgba = rasterise(&painter, job.width, job.height)?;
    let mut img = PreviewImage {
        generation: job.generation,
        width: job.width.max(1),
        height: job.height.max(1),
        rgba,
        graphics: None,
    };
    if let Some(g) = job.graphics.filter(|g| g.mode != GraphicsMode::Blocks) {
        let (w, h) = graphics_px(g.cols, g.rows, g.cell_px);
        let big = graphics::Pixels {
            width: w,
            height: h,
            rgba: rasterise(&painter, w, h)?,
        };
        img.graphics = Some(match g.mode {
            GraphicsMode::Sixel => graphics::sixel_encode(&big, g.cols, g.rows),
            _ => graphics::kitty_encode(&big, g.cols, g.rows)?,
        });
    }
    Ok(img)
}

/// The half-block drawing of a preview: each cell shows two pixels, `▀` in the upper one's
/// colour over the lower one's as background. Without colours (`mono`) each cell shows the
/// pair's darkness as a shade `░▒▓█` instead.
pub struct HalfBlocks<'a> {
    pub image: &'a PreviewImage,
    pub mono: bool,
}

impl Widget for HalfBlocks<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let img = self.image;
        // Centre the image in the area when they differ in size (a resize is pending).
        let ox = (area.width as i64 - img.width as i64) / 2;
        let oy = (area.height as i64 * 2 - img.height as i64) / 4 * 2;
        for row in 0..area.height {
            for col in 0..area.width {
                let x = col as i64 - ox;
                let y = 2 * row as i64 - oy;
                let at = |y: i64| {
                    (x >= 0 && y >= 0)
                        .then(|| img.pixel(x as u32, y as u32))
                        .flatten()
                };
                let (top, bottom) = (at(y), at(y + 1));
                if top.is_none() && bottom.is_none() {
                    continue;
                }
                let cell = &mut buf[(area.x + col, area.y + row)];
                if self.mono {
                    cell.set_symbol(shade(top, bottom));
                    continue;
                }
                let rgb = |p: [u8; 3]| Color::Rgb(p[0], p[1], p[2]);
                match (top, bottom) {
                    (Some(t), Some(b)) => cell.set_symbol("▀").set_fg(rgb(t)).set_bg(rgb(b)),
                    (Some(t), None) => cell.set_symbol("▀").set_fg(rgb(t)).set_bg(Color::Reset),
                    (None, Some(b)) => cell.set_symbol("▄").set_fg(rgb(b)).set_bg(Color::Reset),
                    (None, None) => cell,
                };
            }
        }
    }
}

/// A shade character for the mean darkness of two pixels (missing ones count as paper).
fn shade(top: Option<[u8; 3]>, bottom: Option<[u8; 3]>) -> &'static str {
    let lum = |p: Option<[u8; 3]>| p.map_or(255.0, potroll::util::luma::luma_of_bytes);
    let dark = 1.0 - (lum(top) + lum(bottom)) / 510.0;
    [" ", "░", "▒", "▓", "█"][((dark * 5.0) as usize).min(4)]
}

/// One preview wanted: the state to render and the pixel size.
pub struct PreviewJob {
    pub generation: u64,
    pub prep: Arc<Prepared>,
    pub unrolled: Unrolled,
    pub params: Params,
    pub width: u32,
    pub height: u32,
    /// A terminal image wanted besides the half blocks.
    pub graphics: Option<GraphicsJob>,
}

/// A terminal image to make for a preview job: the mode, the cells it covers, the pixel size
/// of a cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GraphicsJob {
    pub mode: GraphicsMode,
    pub cols: u16,
    pub rows: u16,
    pub cell_px: (u16, u16),
}

/// The preview worker's loop: renders jobs from `jobs` until the channel closes, keeping
/// only the newest job waiting (older ones are stale before they start), and sends each
/// result (or the error's message) to `done`. A panic while rendering is reported as an
/// error, not propagated.
pub fn worker(
    jobs: Receiver<PreviewJob>,
    done: impl Fn(u64, std::result::Result<PreviewImage, String>),
) {
    while let Ok(mut job) = jobs.recv() {
        while let Ok(newer) = jobs.try_recv() {
            job = newer;
        }
        let generation = job.generation;
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| render_job(&job)));
        let result = match result {
            Ok(Ok(img)) => Ok(img),
            Ok(Err(e)) => Err(e.to_string()),
            Err(panic) => Err(panic_message(&panic)),
        };
        done(generation, result);
    }
}

/// The text of a caught panic.
pub fn panic_message(panic: &Box<dyn std::any::Any + Send>) -> String {
    let text = panic
        .downcast_ref::<&str>()
        .map(ToString::to_string)
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into());
    format!("internal error: {text}")
}

/// Sends `job`, ignoring a closed channel (the worker is gone only when the TUI ends).
pub fn request(tx: &Sender<PreviewJob>, job: PreviewJob) {
    let _ = tx.send(job);
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A test image of `w × h` pixels coloured by `f(x, y)` (RGBA).
    fn image(w: u32, h: u32, f: impl Fn(u32, u32) -> [u8; 4]) -> PreviewImage {
        let mut rgba = Vec::new();
        for y in 0..h {
            for x in 0..w {
                rgba.extend_from_slice(&f(x, y));
            }
        }
        PreviewImage {
            generation: 0,
            width: w,
            height: h,
            rgba,
            graphics: None,
        }
    }

    #[test]
    fn half_blocks_put_the_upper_pixel_in_front_and_the_lower_behind() {
        // Column x, row y: red = 10 x, green = 10 y; row 3 transparent.
        let img = image(3, 4, |x, y| {
            [10 * x as u8, 10 * y as u8, 0, if y == 3 { 0 } else { 255 }]
        });
        let area = Rect::new(0, 0, 3, 2);
        let mut buf = Buffer::empty(area);
        HalfBlocks {
            image: &img,
            mono: false,
        }
        .render(area, &mut buf);
        for x in 0..3u16 {
            let c = &buf[(x, 0)];
            assert_eq!(c.symbol(), "▀");
            assert_eq!(c.fg, Color::Rgb(10 * x as u8, 0, 0));
            assert_eq!(c.bg, Color::Rgb(10 * x as u8, 10, 0));
            let c = &buf[(x, 1)];
            assert_eq!(c.symbol(), "▀");
            assert_eq!(c.fg, Color::Rgb(10 * x as u8, 20, 0));
            assert_eq!(c.bg, Color::Reset, "the transparent row shows the terminal");
        }
    }

    #[test]
    fn a_smaller_image_is_centred_and_mono_shades_by_darkness() {
        let img = image(2, 2, |x, _| {
            if x == 0 {
                [0, 0, 0, 255]
            } else {
                [128, 128, 128, 255]
            }
        });
        let area = Rect::new(0, 0, 4, 3);
        let mut buf = Buffer::empty(area);
        HalfBlocks {
            image: &img,
            mono: true,
        }
        .render(area, &mut buf);
        let rows: Vec<String> = (0..3)
            .map(|y| (0..4).map(|x| buf[(x, y)].symbol().to_string()).collect())
            .collect();
        assert_eq!(rows, ["    ", " █▒ ", "    "]);
    }

    #[test]
    fn the_preview_of_a_sample_shows_paper_and_ink() {
        let (mesh, _) = potroll::mesh::synth::sample(potroll::mesh::synth::SampleKind::Beaker);
        let params = Params {
            view_px: 128,
            ..Params::default()
        };
        let loaded = potroll::io::Loaded {
            mesh,
            ..Default::default()
        };
        let prep = potroll::pipeline::prepare("beaker.obj", loaded, &params).unwrap();
        let seg = potroll::pipeline::segment(&prep, &params).unwrap();
        let unrolled = potroll::pipeline::unroll_all(&prep, &seg, &params);
        let img = render(&prep, &unrolled, &params, 7, 60, 40).unwrap();
        assert_eq!((img.generation, img.width, img.height), (7, 60, 40));
        // The painted layout is resvg's rendering of its outlined SVG, pixel for pixel, at
        // the terminal's size and larger.
        let (drawing, baked) = layout(&prep, &unrolled, &params).unwrap();
        let tree = resvg::usvg::Tree::from_str(
            &potroll::io::output::svg::to_svg_outlined(&drawing),
            &resvg::usvg::Options::default(),
        )
        .unwrap();
        let painter = painter(&drawing, &baked).unwrap();
        let size = (tree.size().width(), tree.size().height());
        assert_eq!(size, (painter.size().width(), painter.size().height()));
        for (w, h) in [(60, 40), (600, 400)] {
            let rendered = rasterise_with(size, |ts, p| resvg::render(&tree, ts, p), w, h).unwrap();
            assert_eq!(rasterise(&painter, w, h).unwrap(), rendered);
        }
        let (mut paper, mut ink, mut clear) = (0, 0, 0);
        for y in 0..40 {
            for x in 0..60 {
                match img.pixel(x, y) {
                    None => clear += 1,
                    Some(p) if p.iter().all(|&c| c > 245) => paper += 1,
                    Some(_) => ink += 1,
                }
            }
        }
        assert!(paper > 100 && ink > 100, "paper {paper}, ink {ink}");
        // Fitted: the sheet touches two opposite edges, the rest is clear.
        let edge_rows = img.pixel(30, 0).is_some() && img.pixel(30, 39).is_some();
        let edge_cols = img.pixel(0, 20).is_some() && img.pixel(59, 20).is_some();
        assert!(edge_rows || edge_cols);
        assert_eq!(clear + paper + ink, 2400);
        // With a terminal image asked for: the half blocks as before, and the image for the
        // cells at their pixel size.
        let job = |mode| PreviewJob {
            generation: 9,
            prep: Arc::new(prep.clone()),
            unrolled: unrolled.clone(),
            params: params.clone(),
            width: 60,
            height: 40,
            graphics: Some(GraphicsJob {
                mode,
                cols: 60,
                rows: 20,
                cell_px: (4, 8),
            }),
        };
        for mode in [GraphicsMode::Kitty, GraphicsMode::Sixel] {
            let out = render_job(&job(mode)).unwrap();
            assert_eq!(out.rgba, img.rgba, "the half blocks do not change");
            let e = out.graphics.unwrap();
            assert_eq!((e.mode, e.cols, e.rows), (mode, 60, 20));
            let head = match mode {
                GraphicsMode::Sixel => "\x1bP0;1;0q\"1;1;240;160#",
                _ => "\x1b_Ga=T,f=100,",
            };
            assert!(e.bytes.starts_with(head.as_bytes()), "{mode:?}");
        }
        let blocks = render_job(&job(GraphicsMode::Blocks)).unwrap();
        assert_eq!((blocks.graphics, blocks.generation), (None, 9));
    }

    #[test]
    fn graphics_pixels_are_the_cells_within_a_cap() {
        assert_eq!(graphics_px(90, 37, (10, 20)), (900, 740));
        let (w, h) = graphics_px(400, 200, (20, 40));
        assert!(w as u64 * h as u64 <= MAX_GRAPHICS_PIXELS);
        assert!((w as f64 / h as f64 - 1.0).abs() < 0.01, "{w}×{h}");
        assert_eq!(graphics_px(0, 5, (0, 0)), (1, 5));
    }
}
