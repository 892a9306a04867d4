//! Stage 3: four orthographic side views of the aligned pot (software rasteriser).
//!
//! The aligned mesh is in local coordinates: `z = h` is the height along the axis, `x`/`y` are
//! horizontal and the azimuth is `φ = atan2(y, x)`. A view with camera azimuth `β` looks from
//! direction `d = (cos β, sin β, 0)` toward the axis, with
//!
//! ```text
//! image right  r = (−sin β, cos β, 0)     (increasing φ moves right, as seen from outside)
//! image up       = +z
//! depth          = p · d                  (larger = nearer the camera)
//! ```
//!
//! Pixels are square, of side `px = (h_max − h_min) / (view_px − 2·MARGIN)` model units, so the
//! pot fills the image height but for a margin of [`MARGIN`] pixels at the top and the bottom.
//! Every view has the same width, `⌈2·r_max / px⌉ + 2·MARGIN` pixels where `r_max` is the largest
//! distance of a vertex from the axis, with the axis through the middle of the image. Column `j`
//! samples `s = (j + ½ − width/2)·px` along `r`; row `i` (row 0 = top) samples
//! `h = h_bottom + (height − 1 − i)·px` ([`SideViews::row_height`]).
//!
//! Rasterisation samples each pixel centre, keeps the nearest triangle (z-buffer) and colours
//! the pixel with the surface colour at the screen-space barycentrics of the sample (exact for an
//! orthographic projection). Opposite views are mirror images with reversed depth, so one pass
//! renders two of them (see `Pair`): each triangle is set up once per pass (barycentrics and
//! depth affine in the pixel offset, `TriSetup`) and its bounding box scanned against a
//! z-buffer that keeps both the nearest and the farthest fragment. The image rows are split
//! into strips, triangles are binned into the strips their bounding box touches, and strips
//! are rendered in parallel (rayon), so no work is shared between threads and nothing is
//! allocated per pixel.
//!
//! What the pipeline renders ([`render_wall_gradients`]) is the near wall alone: each triangle
//! seen only from its outer face ([`WallFaces`]), and nothing of the pot's far half, so that a
//! hole in a scan shows nothing rather than the far wall's inside.

use crate::analysis::sobel::{RowGradient, sobel_row};
use crate::mesh::{LumaPlane, Mesh};
use crate::raster::paint::centre_range;
use crate::util::rounding::unit_to_bytes;
use glam::DVec3;
#[cfg(test)]
pub(crate) use paint::luma_of_unit;
use paint::{Paint, luma_weights};
use rayon::prelude::*;
use std::hint::select_unpredictable;

mod paint;

/// Empty pixels kept above and below the pot (and left and right of it), in pixels.
pub const MARGIN: u32 = 3;

/// The camera azimuths of the four views, in degrees.
pub const AZIMUTHS_DEG: [f64; 4] = [0.0, 90.0, 180.0, 270.0];

/// Widest image allowed, as a multiple of `view_px`: a pot wider than this (a plate) gets
/// larger pixels, and then fewer than `view_px` rows, instead of an enormous image.
pub const MAX_ASPECT: u32 = 4;

/// Rows per strip (the unit of parallel work).
const STRIP_ROWS: usize = 32;

/// Slack on the barycentric inside test, so that pixel centres exactly on an edge shared by
/// two triangles never fall through both (the z-buffer settles the double hit).
const INSIDE_SLACK: f64 = 1e-9;

/// No triangle covers this pixel.
const NO_TRIANGLE: u32 = u32::MAX;

/// One orthographic side view: colour, luminance and the silhouette mask.
#[derive(Clone, Debug, PartialEq)]
pub struct View {
    /// Azimuth of the viewing direction's camera position (0, 90, 180, 270 degrees).
    pub azimuth_deg: f64,
    /// Image width, px.
    pub width: u32,
    /// Image height, px (one row per row of the gradient curve).
    pub height: u32,
    /// RGBA8, row 0 at the TOP of the image (highest h). Covered pixels are opaque (alpha 255,
    /// whatever the texture's alpha); uncovered ones are transparent black.
    pub rgba: Vec<u8>,
    /// The luminance the gradient curve differentiates, per pixel (0 where uncovered): that of
    /// the surface colour before it is rounded to the bytes of `rgba` (`luma_of_unit`; for a
    /// texture, of the texels blended, see [`crate::mesh::Texture::sample_texel_luma`]), in byte units.
    pub luma: Vec<f32>,
    /// True where a pot triangle covers the pixel.
    pub mask: Vec<bool>,
}

/// The four views plus the mapping from image rows to heights.
#[derive(Clone, Debug, PartialEq)]
pub struct SideViews {
    /// The four views, in [`AZIMUTHS_DEG`] order.
    pub views: Vec<View>,
    /// Height `h` (local z) of the centre of image row `height-1` (the bottom row).
    pub h_bottom: f64,
    /// Model units per pixel (same horizontally and vertically).
    pub px_size: f64,
}

impl SideViews {
    /// Height at the centre of image row `row` (row 0 = top).
    pub fn row_height(&self, row: usize) -> f64 {
        let h = self.views.first().map_or(0, |v| v.height as usize);
        self.h_bottom + (h - 1 - row) as f64 * self.px_size
    }
}

/// What the gradient curve needs of the four views, without the images: per view (in
/// [`AZIMUTHS_DEG`] order) and image row (row 0 = top), the Sobel sum of
/// [`crate::analysis::curve`] over the row's interior pixels, and the mapping from rows to heights.
#[derive(Clone, Debug, PartialEq)]
pub struct SideGradients {
    /// Per view, one Sobel sum per image row.
    pub views: [Vec<RowGradient>; 4],
    /// Image rows (of every view).
    pub height: usize,
    /// Height `h` (local z) of the centre of image row `height-1` (the bottom row).
    pub h_bottom: f64,
    /// Model units per pixel (same horizontally and vertically).
    pub px_size: f64,
}

impl SideGradients {
    /// Height at the centre of image row `row` (row 0 = top): [`SideViews::row_height`].
    pub fn row_height(&self, row: usize) -> f64 {
        self.h_bottom + (self.height - 1 - row) as f64 * self.px_size
    }
}

/// The row gradients of the four views that [`render_side_views`] would render, computed
/// strip by strip as the pixels are shaded, so that no image is kept: each strip shades the
/// luminance of one view at a time into a buffer its thread reuses and sums `|Gx|` over its
/// rows whose neighbours are in the strip; the first and last row of a strip need a row of
/// the strip beside it, so every strip keeps its first two and last two rows (luminance and
/// mask) and those rows are summed once all strips are done. The luminance is the RGBA
/// path's ([`View::luma`], the same `Paint::luma`) and every sum has the same terms
/// in the same order, so [`crate::analysis::curve::gradient_curve_of_rows`] of the result equals
/// [`crate::analysis::curve::gradient_curve`] of the rendered views bit for bit.
pub fn render_side_gradients(aligned: &Mesh, view_px: u32) -> SideGradients {
    side_gradients(aligned, None, view_px)
}

/// [`render_side_gradients`] of the near wall alone, as the pot is seen from outside: each
/// view shows only the faces `faces` gives (see [`WallFaces`]), and nothing whose nearest
/// surface lies more than `see_through_px` pixels behind the plane through the axis facing
/// the camera (the far half of the pot, seen through a hole in the near wall). Where the wall
/// has a hole the view sees nothing, rather than the far wall's inside, and those pixels,
/// being uncovered, add no gradient (the Sobel sum keeps only pixels whose whole
/// neighbourhood is covered). On a closed pot wound consistently nothing changes: the nearest
/// surface is a front face of the near half. The image frame (rows, heights, pixel size) is
/// that of the whole of `aligned`, as without `faces`.
pub fn render_wall_gradients(
    aligned: &Mesh,
    faces: &WallFaces,
    see_through_px: f64,
    view_px: u32,
) -> SideGradients {
    side_gradients(aligned, Some((faces, see_through_px)), view_px)
}

/// The default `see_through_px` of [`render_wall_gradients`]: a few pixels, so that the
/// near wall at the silhouette (depth about 0, give or take its facets and a scan's noise)
/// is kept.
pub const SEE_THROUGH_PX: f64 = 3.0;

fn side_gradients(aligned: &Mesh, faces: Option<(&WallFaces, f64)>, view_px: u32) -> SideGradients {
    let frame = ImageFrame::new(aligned, view_px.max(2 * MARGIN + 2));
    let scene = Scene::new(aligned, &frame, faces);
    let ([v0, v180], [v90, v270]) = rayon::join(
        || pair_gradients(&scene, &frame, Pair::Zero),
        || pair_gradients(&scene, &frame, Pair::Ninety),
    );
    SideGradients {
        views: [v0, v90, v180, v270],
        height: frame.height,
        h_bottom: frame.h_bottom,
        px_size: frame.px,
    }
}

/// Renders the aligned mesh (local coordinates, z up) from azimuths 0°, 90°, 180°, 270°,
/// z-buffered and coloured by [`Mesh::color_at`]; `view_px` is the image height in pixels
/// (at least `2·MARGIN + 2`; fewer rows only for a pot more than [`MAX_ASPECT`] times wider
/// than tall). A mesh without triangles gives four empty views with `px_size = 1`.
///
/// Opposite views come in pairs from one pass (see `Pair`): 0° with 180°, 90° with 270°,
/// and the two passes run in parallel.
pub fn render_side_views(aligned: &Mesh, view_px: u32) -> SideViews {
    side_views(aligned, None, view_px)
}

/// [`render_side_views`] of the near wall alone, as [`render_wall_gradients`] shades it: the
/// same pixels, so that the curve of these views is that of those rows.
pub fn render_wall_views(
    aligned: &Mesh,
    faces: &WallFaces,
    see_through_px: f64,
    view_px: u32,
) -> SideViews {
    side_views(aligned, Some((faces, see_through_px)), view_px)
}

fn side_views(aligned: &Mesh, faces: Option<(&WallFaces, f64)>, view_px: u32) -> SideViews {
    let frame = ImageFrame::new(aligned, view_px.max(2 * MARGIN + 2));
    let scene = Scene::new(aligned, &frame, faces);
    let ((v0, v180), (v90, v270)) = rayon::join(
        || render_pair(&scene, &frame, Pair::Zero),
        || render_pair(&scene, &frame, Pair::Ninety),
    );
    SideViews {
        views: vec![v0, v90, v180, v270],
        h_bottom: frame.h_bottom,
        px_size: frame.px,
    }
}

/// Which face of which triangle the side views may show: per triangle of the mesh rendered,
/// `σ ∈ {−1, +1}` when the triangle is of the wall being unrolled and its face on the side of
/// the normal `σ·(b − a) × (c − a)` is the wall's visible surface (the outer wall's face
/// away from the axis, the inner wall's face toward it), or 0 for a triangle no view shows.
/// A view shows a triangle only from the side of that face: from a camera in direction `d`
/// when `σ·n·d > 0` (the far wall seen from behind, through a hole, is not shown). Made by
/// [`crate::segment::planes::wall_faces`].
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct WallFaces(pub Vec<i8>);

/// Image size and the pixel ↔ model mapping shared by the four views.
#[derive(Clone, Copy, Debug)]
struct ImageFrame {
    px: f64,
    width: usize,
    height: usize,
    h_bottom: f64,
}

impl ImageFrame {
    fn new(mesh: &Mesh, view_px: u32) -> Self {
        // The extent of the triangles' corners: min and max are exact whatever the order, so
        // the chunks are folded in parallel; `√` is monotonic and correctly rounded, so the
        // largest `√(x² + y²)` is `√` of the largest `x² + y²`.
        let (mut h_min, mut h_max, r2_max) = mesh
            .triangles
            .par_chunks(4096)
            .map(|tris| {
                let (mut h_min, mut h_max, mut r2_max) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
                for p in tris
                    .iter()
                    .flatten()
                    .filter_map(|&v| mesh.positions.get(v as usize))
                {
                    if p.is_finite() {
                        h_min = h_min.min(p.z);
                        h_max = h_max.max(p.z);
                        r2_max = r2_max.max(p.truncate().length_squared());
                    }
                }
                (h_min, h_max, r2_max)
            })
            .reduce(
                || (f64::INFINITY, f64::NEG_INFINITY, 0.0),
                |a, b| (a.0.min(b.0), a.1.max(b.1), a.2.max(b.2)),
            );
        let r_max = r2_max.sqrt();
        if h_min > h_max {
            (h_min, h_max) = (0.0, 0.0);
        }
        let span = h_max - h_min;
        let inner = (view_px - 2 * MARGIN) as f64;
        let mut px = if span > 0.0 {
            span / inner
        } else if r_max > 0.0 {
            2.0 * r_max / inner
        } else {
            1.0
        };
        let max_width = (MAX_ASPECT * view_px) as usize;
        let margin = MARGIN as usize;
        let mut width = (2.0 * r_max / px).ceil() as usize + 2 * margin;
        let mut height = view_px as usize;
        if width > max_width {
            px = 2.0 * r_max / (max_width - 2 * margin) as f64;
            width = max_width;
            height = (span / px).ceil() as usize + 2 * margin;
        }
        ImageFrame {
            px,
            width,
            height,
            h_bottom: h_min - (MARGIN as f64 - 0.5) * px,
        }
    }

    /// Screen position (column, row, in pixel units with pixel centres at half-integers) and
    /// depth of model point `p` in the front view of `pair`.
    fn project(&self, p: DVec3, pair: Pair) -> DVec3 {
        let top = self.h_bottom + (self.height as f64 - 0.5) * self.px;
        let (s, depth) = pair.right_and_depth(p);
        DVec3::new(
            s / self.px + self.width as f64 / 2.0,
            (top - p.z) / self.px,
            depth,
        )
    }
}

/// A front view and the back view opposite it, rendered in one pass.
///
/// With `β` a multiple of 90° the view vectors are exact: for `β = 0°` `r = (0, 1, 0)` and
/// `d = (1, 0, 0)`, for `β = 90°` `r = (−1, 0, 0)` and `d = (0, 1, 0)`. The back view
/// `β + 180°` has `r' = −r` and `d' = −d`: its column `j` samples `s = (j + ½ − width/2)·px`
/// along `−r`, which is the front view's column `width − 1 − j`, and its nearest surface is the
/// front view's farthest. So one set of screen coordinates, one rasterisation (the same
/// barycentrics at the same pixel centres) and a z-buffer keeping both the largest and the
/// smallest depth give both views; the back view is written mirrored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Pair {
    /// 0° (front) and 180° (back).
    Zero,
    /// 90° (front) and 270° (back).
    Ninety,
}

impl Pair {
    /// `(p · r, p · d)` for the front view (exact: a component, or its negation).
    #[inline]
    fn right_and_depth(self, p: DVec3) -> (f64, f64) {
        match self {
            Pair::Zero => (p.y, p.x),
            Pair::Ninety => (-p.x, p.y),
        }
    }

    /// Azimuths of the front and the back view, degrees.
    fn azimuths_deg(self) -> (f64, f64) {
        match self {
            Pair::Zero => (AZIMUTHS_DEG[0], AZIMUTHS_DEG[2]),
            Pair::Ninety => (AZIMUTHS_DEG[1], AZIMUTHS_DEG[3]),
        }
    }
}

/// Renders the front and the back view of `pair`. The image rows are split into strips,
/// triangles are binned into the strips their bounding box touches, and strips are rendered
/// in parallel.
fn render_pair(scene: &Scene, frame: &ImageFrame, pair: Pair) -> (View, View) {
    let mesh = scene.mesh;
    let (w, h) = (frame.width, frame.height);
    let screen: Vec<DVec3> = mesh
        .positions
        .par_iter()
        .map(|&p| frame.project(p, pair))
        .collect();

    let bins = bin_triangles(mesh, &screen, w, h);

    let mut front = Image::new(w, h);
    let mut back = Image::new(w, h);
    if w > 0 {
        let strip = STRIP_ROWS * w;
        front
            .strips(strip)
            .zip(back.strips(strip))
            .zip(bins.par_iter())
            .enumerate()
            .for_each_init(
                StripBuffers::default,
                |buffers, (s, ((mut f, mut b), bin))| {
                    let strip = StripFrame {
                        row0: s * STRIP_ROWS,
                        rows: f.mask.len() / w,
                        w,
                        h,
                    };
                    rasterise_strip(&screen, scene, bin, &strip, buffers);
                    let StripBuffers {
                        near_hit,
                        far_hit,
                        tris,
                        ..
                    } = buffers;
                    shade_strip(tris, near_hit, &strip, false, &mut f);
                    shade_strip(tris, far_hit, &strip, true, &mut b);
                },
            );
    }
    let (beta_front, beta_back) = pair.azimuths_deg();
    (front.into_view(beta_front), back.into_view(beta_back))
}

/// One strip's share of [`pair_gradients`], per view (front, back).
#[derive(Default)]
struct StripGradients {
    /// The strip's rows; the first and the last are completed afterwards.
    rows: [Vec<RowGradient>; 2],
    /// The image rows kept: the strip's first two and last two (fewer when it is short).
    edge_ys: Vec<usize>,
    /// Their luminance and mask, `edge_ys.len()` rows of `w` each.
    edge_luma: [Vec<f32>; 2],
    edge_mask: [Vec<bool>; 2],
}

/// The row gradients of the front and the back view of `pair` (see
/// [`render_side_gradients`]).
fn pair_gradients(scene: &Scene, frame: &ImageFrame, pair: Pair) -> [Vec<RowGradient>; 2] {
    let mesh = scene.mesh;
    let (w, h) = (frame.width, frame.height);
    if w == 0 {
        return [
            vec![RowGradient::default(); h],
            vec![RowGradient::default(); h],
        ];
    }
    let screen: Vec<DVec3> = mesh
        .positions
        .par_iter()
        .map(|&p| frame.project(p, pair))
        .collect();
    let bins = bin_triangles(mesh, &screen, w, h);
    let strips: Vec<StripGradients> = bins
        .par_iter()
        .enumerate()
        .map_init(StripBuffers::default, |buffers, (s, bin)| {
            let row0 = s * STRIP_ROWS;
            let strip = StripFrame {
                row0,
                rows: STRIP_ROWS.min(h - row0),
                w,
                h,
            };
            rasterise_strip(&screen, scene, bin, &strip, buffers);
            let StripBuffers {
                near_hit,
                far_hit,
                tris,
                luma,
                mask,
                column,
                inside,
                ..
            } = buffers;
            let rows = strip.rows;
            let mut out = StripGradients {
                edge_ys: (0..rows)
                    .filter(|&r| r < 2 || r + 2 >= rows)
                    .map(|r| row0 + r)
                    .collect(),
                ..StripGradients::default()
            };
            for v in 0..2 {
                let hit = if v == 0 { &near_hit[..] } else { &far_hit[..] };
                shade_strip_luma(tris, hit, &strip, v == 1, luma, mask);
                out.rows[v] = strip_row_gradients(&strip, luma, mask, column, inside);
                for &y in &out.edge_ys {
                    let r = (y - row0) * w;
                    out.edge_luma[v].extend_from_slice(&luma[r..r + w]);
                    out.edge_mask[v].extend_from_slice(&mask[r..r + w]);
                }
            }
            out
        })
        .collect();
    let (mut column, mut inside) = (Vec::with_capacity(w), Vec::with_capacity(w));
    std::array::from_fn(|v| {
        let mut rows: Vec<RowGradient> = strips
            .iter()
            .flat_map(|s| s.rows[v].iter().copied())
            .collect();
        // Image row `y` of view `v`, kept by its strip.
        let edge = |y: usize| -> Option<(&[f32], &[bool])> {
            let s = strips.get(y / STRIP_ROWS)?;
            let i = s.edge_ys.iter().position(|&e| e == y)?;
            Some((
                s.edge_luma[v].get(i * w..(i + 1) * w)?,
                s.edge_mask[v].get(i * w..(i + 1) * w)?,
            ))
        };
        for s in 0..strips.len() {
            let (row0, n) = (s * STRIP_ROWS, STRIP_ROWS.min(h - s * STRIP_ROWS));
            // The strip's first and last row (one row when the strip has only one).
            for y in [row0, row0 + n - 1]
                .into_iter()
                .take(if n == 1 { 1 } else { 2 })
            {
                if y == 0 || y + 1 >= h || !rows[y].covered {
                    continue;
                }
                if let (Some(a), Some(b), Some(c)) = (edge(y - 1), edge(y), edge(y + 1)) {
                    (rows[y].sum, rows[y].interior) =
                        sobel_row([a.0, b.0, c.0], [a.1, b.1, c.1], &mut column, &mut inside);
                }
            }
        }
        rows
    })
}

/// The row gradients of a strip's rows from its luminance and mask (`rows × w`, the strip's
/// rows): covered or not for every row, the sum for the rows with both neighbours inside the
/// strip (the first and the last row are left at 0).
fn strip_row_gradients(
    strip: &StripFrame,
    luma: &[f32],
    mask: &[bool],
    column: &mut Vec<f32>,
    inside: &mut Vec<bool>,
) -> Vec<RowGradient> {
    let (w, h, row0, rows) = (strip.w, strip.h, strip.row0, strip.rows);
    (0..rows)
        .map(|r| {
            let y = row0 + r;
            let covered = mask[r * w..(r + 1) * w].contains(&true);
            let mut g = RowGradient {
                covered,
                ..RowGradient::default()
            };
            if covered && y > 0 && y + 1 < h && r > 0 && r + 1 < rows {
                let (up, mid, down) = ((r - 1) * w, r * w, (r + 1) * w);
                (g.sum, g.interior) = sobel_row(
                    [&luma[up..mid], &luma[mid..down], &luma[down..down + w]],
                    [&mask[up..mid], &mask[mid..down], &mask[down..down + w]],
                    column,
                    inside,
                );
            }
            g
        })
        .collect()
}

/// Triangles per chunk of [`bin_triangles`] (the unit of parallel work).
const BIN_CHUNK: usize = 1 << 16;

/// For each strip of [`STRIP_ROWS`] image rows, the triangles (ascending) whose bounding box
/// holds a pixel centre of the strip. Chunks of triangles are binned in parallel and their
/// bins joined in chunk order, so the order is the sequential one.
fn bin_triangles(mesh: &Mesh, screen: &[DVec3], w: usize, h: usize) -> Vec<Vec<u32>> {
    let n_strips = h.div_ceil(STRIP_ROWS);
    let chunks: Vec<Vec<Vec<u32>>> = mesh
        .triangles
        .par_chunks(BIN_CHUNK)
        .enumerate()
        .map(|(k, tris)| {
            let mut bins: Vec<Vec<u32>> = vec![Vec::new(); n_strips];
            for (i, tri) in tris.iter().enumerate() {
                let Some([a, b, c]) = corners(screen, tri) else {
                    continue;
                };
                let Some((r0, r1)) = centre_range(
                    a.y.min(b.y).min(c.y),
                    a.y.max(b.y).max(c.y),
                    h,
                    RANGE_SLACK_PX,
                ) else {
                    continue;
                };
                if centre_range(
                    a.x.min(b.x).min(c.x),
                    a.x.max(b.x).max(c.x),
                    w,
                    RANGE_SLACK_PX,
                )
                .is_none()
                {
                    continue;
                }
                let t = (k * BIN_CHUNK + i) as u32;
                for bin in &mut bins[r0 / STRIP_ROWS..=r1 / STRIP_ROWS] {
                    bin.push(t);
                }
            }
            bins
        })
        .collect();
    let mut chunks = chunks.into_iter();
    let Some(mut bins) = chunks.next() else {
        return vec![Vec::new(); n_strips];
    };
    for chunk in chunks {
        for (bin, part) in bins.iter_mut().zip(chunk) {
            bin.extend(part);
        }
    }
    bins
}

/// The pixels of one view being rendered.
struct Image {
    w: usize,
    h: usize,
    rgba: Vec<u8>,
    luma: Vec<f32>,
    mask: Vec<bool>,
}

impl Image {
    fn new(w: usize, h: usize) -> Self {
        Image {
            w,
            h,
            rgba: vec![0u8; w * h * 4],
            luma: vec![0.0; w * h],
            mask: vec![false; w * h],
        }
    }

    /// The image's pixels in strips of `pixels` (a multiple of the width).
    fn strips(&mut self, pixels: usize) -> impl IndexedParallelIterator<Item = StripPixels<'_>> {
        self.rgba
            .par_chunks_mut(pixels * 4)
            .zip(self.luma.par_chunks_mut(pixels))
            .zip(self.mask.par_chunks_mut(pixels))
            .map(|((rgba, luma), mask)| StripPixels { rgba, luma, mask })
    }

    fn into_view(self, azimuth_deg: f64) -> View {
        View {
            azimuth_deg,
            width: self.w as u32,
            height: self.h as u32,
            rgba: self.rgba,
            luma: self.luma,
            mask: self.mask,
        }
    }
}

/// The screen corners of `tri`, or `None` when an index is out of range or a corner is not
/// finite.
fn corners(screen: &[DVec3], tri: &[u32; 3]) -> Option<[DVec3; 3]> {
    let c = [
        *screen.get(tri[0] as usize)?,
        *screen.get(tri[1] as usize)?,
        *screen.get(tri[2] as usize)?,
    ];
    c.iter().all(|p| p.is_finite()).then_some(c)
}

/// The slack (pixels) of [`centre_range`] for the side views.
const RANGE_SLACK_PX: f64 = 1e-7;

/// Where a strip lies: its first image row, its number of rows and the image size.
struct StripFrame {
    row0: usize,
    rows: usize,
    w: usize,
    h: usize,
}

/// A triangle prepared for rasterising: its barycentrics and depth as affine functions of the
/// pixel offset `(kx, ky)` from the centre of the first pixel `(x0, y0)` of its bounding box
/// (over the whole image, so every strip gets the same values at the same pixel):
///
/// ```text
/// w_a(kx, ky) = (ca + ya·ky) + xa·kx      w_b likewise      w_c = 1 − w_a − w_b
/// z(kx, ky)   = (cz + yz·ky) + xz·kx
/// ```
///
/// where `w_a` is the signed area of the sub-triangle (pixel centre, b, c) over the
/// triangle's (and so on round): the screen-space barycentrics of the pixel centre, which for
/// an orthographic projection are the surface's.
#[derive(Clone, Copy, Debug)]
struct TriSetup<'a> {
    /// How the triangle's pixels are coloured, resolved once per strip ([`Paint::of`]).
    paint: Paint<'a>,
    x0: usize,
    y0: usize,
    /// Last column offset of the bounding box, `x1 − x0`.
    kx_last: usize,
    /// Last row of the bounding box (the rows are `y0..=y1`).
    y1: usize,
    ca: f64,
    xa: f64,
    ya: f64,
    cb: f64,
    xb: f64,
    yb: f64,
    cz: f64,
    xz: f64,
    yz: f64,
}

impl<'a> TriSetup<'a> {
    /// The setup of a triangle with screen corners `a`, `b`, `c` in a `w × h` image, or
    /// `None` when its bounding box holds no pixel centre or it has no area (edge-on, as the
    /// base disc seen from the side, or degenerate). Corners are finite, so nothing here is
    /// NaN. The paint is filled in by the caller ([`Paint::of`]).
    fn new([a, b, c]: [DVec3; 3], w: usize, h: usize) -> Option<Self> {
        let area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
        if area.abs() <= 1e-12 {
            return None;
        }
        let (y0, y1) = centre_range(
            a.y.min(b.y).min(c.y),
            a.y.max(b.y).max(c.y),
            h,
            RANGE_SLACK_PX,
        )?;
        let (x0, x1) = centre_range(
            a.x.min(b.x).min(c.x),
            a.x.max(b.x).max(c.x),
            w,
            RANGE_SLACK_PX,
        )?;
        let inv = 1.0 / area;
        let (ox, oy) = (x0 as f64 + 0.5, y0 as f64 + 0.5);
        // Signed sub-triangle areas over the whole area at the origin pixel centre, and their
        // derivatives along x and y.
        let ca = ((b.x - ox) * (c.y - oy) - (b.y - oy) * (c.x - ox)) * inv;
        let cb = ((c.x - ox) * (a.y - oy) - (c.y - oy) * (a.x - ox)) * inv;
        let (xa, ya) = ((b.y - c.y) * inv, (c.x - b.x) * inv);
        let (xb, yb) = ((c.y - a.y) * inv, (a.x - c.x) * inv);
        // z = w_a·a.z + w_b·b.z + w_c·c.z = c.z + w_a·(a.z − c.z) + w_b·(b.z − c.z).
        let (dza, dzb) = (a.z - c.z, b.z - c.z);
        Some(TriSetup {
            paint: Paint::Black,
            x0,
            y0,
            kx_last: x1 - x0,
            y1,
            ca,
            xa,
            ya,
            cb,
            xb,
            yb,
            cz: c.z + ca * dza + cb * dzb,
            xz: xa * dza + xb * dzb,
            yz: ya * dza + yb * dzb,
        })
    }

    /// The barycentrics `(w_a, w_b)` at pixel offset `(kx, ky)`: the rasteriser's values bit
    /// for bit (the same expressions in the same order).
    #[inline(always)]
    fn bary(&self, kx: f64, ky: f64) -> (f64, f64) {
        (
            (self.ca + self.ya * ky) + self.xa * kx,
            (self.cb + self.yb * ky) + self.xb * kx,
        )
    }
}

/// The mesh being rendered and, per material, the luminance plane of its texture when one
/// is worth keeping.
struct Scene<'a> {
    mesh: &'a Mesh,
    planes: Vec<Option<LumaPlane>>,
    /// The faces shown ([`WallFaces`]), or None for every triangle from both sides.
    faces: Option<&'a [i8]>,
    /// How far behind the axis (model units of depth) a front view's nearest surface may lie
    /// (and in front of it a back view's) before it counts as seen through the near wall;
    /// None: no limit.
    far_tol: Option<f64>,
}

/// A texture gets a [`LumaPlane`] when it has at most this many texels per pixel of the
/// four views: each view pixel samples four texels, so a plane made once (one pass over the
/// texels) is repaid when the views sample about as many pixels as it has texels. Larger
/// textures are sampled as they are (a 4096² texture for 1024-row views would cost more to
/// convert than it saves, and 64 MB).
const PLANE_TEXELS_PER_PIXEL: usize = 2;

impl<'a> Scene<'a> {
    /// The scene of `mesh` rendered in `frame`: planes for the textured materials (when the
    /// mesh has texture coordinates) whose texture is small enough
    /// ([`PLANE_TEXELS_PER_PIXEL`]).
    fn new(mesh: &'a Mesh, frame: &ImageFrame, faces: Option<(&'a WallFaces, f64)>) -> Scene<'a> {
        let pixels = 4 * frame.width * frame.height;
        let planes = mesh
            .materials
            .iter()
            .map(|m| {
                let texture = m.texture.as_deref().filter(|_| !mesh.uvs.is_empty())?;
                let texels = texture.width as usize * texture.height as usize;
                (texels <= PLANE_TEXELS_PER_PIXEL * pixels)
                    .then(|| LumaPlane::of(texture, luma_weights(m.base_color)))
            })
            .collect();
        Scene {
            mesh,
            planes,
            faces: faces.map(|f| &f.0.0[..]),
            far_tol: faces.map(|f| f.1.max(0.0) * frame.px),
        }
    }

    /// Whether the front and the back view of a pair may show triangle `t`, whose signed
    /// area in the front view's screen coordinates is `area`. The screen area is `−n·d/px²`
    /// (`n = (b − a) × (c − a)`, `d` the front camera's direction, for both pairs), so the
    /// front camera sees the face `σ` when `σ·area < 0` and the back camera when `σ·area > 0`.
    #[inline]
    fn shown(&self, t: usize, area: f64) -> (bool, bool) {
        match self.faces {
            None => (true, true),
            Some(faces) => {
                let s = f64::from(faces.get(t).copied().unwrap_or(0)) * area;
                (s < 0.0, s > 0.0)
            }
        }
    }

    /// The plane of triangle `t`'s material ([`Mesh::shade`]'s material), if it has one.
    fn plane(&self, t: usize) -> Option<&LumaPlane> {
        let m = self.mesh.tri_material.get(t).copied().unwrap_or(0) as usize;
        self.planes.get(m)?.as_ref()
    }
}

/// A strip's z-buffers for a pair of views: per pixel the largest depth (the front view's
/// nearest surface) and the smallest (the back view's), and the triangle, an index into
/// `tris`, that has it. Reused from strip to strip by one thread (a fresh allocation per
/// strip costs more in page faults than the clearing).
#[derive(Default)]
struct StripBuffers<'a> {
    near: Vec<f64>,
    far: Vec<f64>,
    near_hit: Vec<u32>,
    far_hit: Vec<u32>,
    tris: Vec<TriSetup<'a>>,
    /// One view of the strip shaded to luminance, and its mask ([`shade_strip_luma`]).
    luma: Vec<f32>,
    mask: Vec<bool>,
    /// Scratch rows of [`sobel_row`].
    column: Vec<f32>,
    inside: Vec<bool>,
}

/// Z-buffers the triangles of `bin` into the strip. A fragment is a pixel centre of a
/// triangle's bounding box where all three barycentrics are `≥ −INSIDE_SLACK`; the front view
/// keeps the fragment of largest depth, the back view the smallest, the first in bin order on
/// a tie.
fn rasterise_strip<'a>(
    screen: &[DVec3],
    scene: &'a Scene,
    bin: &[u32],
    strip: &StripFrame,
    buffers: &mut StripBuffers<'a>,
) {
    let (row0, rows, w) = (strip.row0, strip.rows, strip.w);
    let StripBuffers {
        near,
        far,
        near_hit,
        far_hit,
        tris,
        ..
    } = buffers;
    near.clear();
    near.resize(rows * w, f64::NEG_INFINITY);
    far.clear();
    far.resize(rows * w, f64::INFINITY);
    near_hit.clear();
    near_hit.resize(rows * w, NO_TRIANGLE);
    far_hit.clear();
    far_hit.resize(rows * w, NO_TRIANGLE);
    tris.clear();
    let mesh = scene.mesh;
    for &t in bin {
        let Some(c) = corners(screen, &mesh.triangles[t as usize]) else {
            continue;
        };
        let [a, b, cc] = c;
        let (front, back) = scene.shown(
            t as usize,
            (b.x - a.x) * (cc.y - a.y) - (b.y - a.y) * (cc.x - a.x),
        );
        if !(front || back) {
            continue;
        }
        let Some(mut s) = TriSetup::new(c, w, strip.h) else {
            continue;
        };
        // The triangle's rows inside this strip (the binning says there is at least one).
        let (first, last) = (s.y0.max(row0), s.y1.min(row0 + rows - 1));
        if first > last {
            continue;
        }
        let index = tris.len() as u32;
        s.paint = Paint::of(mesh.shade(t as usize), &s, scene.plane(t as usize));
        tris.push(s);
        for y in first..=last {
            let ky = (y - s.y0) as f64;
            let (ra, rb, rz) = (s.ca + s.ya * ky, s.cb + s.yb * ky, s.cz + s.yz * ky);
            let start = (y - row0) * w + s.x0;
            let row = RowBuffers {
                near: &mut near[..],
                far: &mut far[..],
                near_hit: &mut near_hit[..],
                far_hit: &mut far_hit[..],
            };
            // On a wide box only the columns that may pass the inside test are visited (the
            // others would leave the buffers as they are); solving for them costs more than
            // it saves on a narrow one, which keeps the plain loop from its first column.
            if s.kx_last >= SPAN_MIN_WIDTH_PX {
                if let Some((k0, k1)) = row_span(ra, s.xa, rb, s.xb, s.kx_last) {
                    scan_row(row, &s, (ra, rb, rz), start, k0, k1, (front, back, index));
                }
            } else {
                scan_row(
                    row,
                    &s,
                    (ra, rb, rz),
                    start,
                    0,
                    s.kx_last,
                    (front, back, index),
                );
            }
        }
    }
    // The far half seen through a hole in the near wall: not shown.
    if let Some(tol) = scene.far_tol {
        for (n, h) in near.iter().zip(near_hit.iter_mut()) {
            if *n < -tol {
                *h = NO_TRIANGLE;
            }
        }
        for (f, h) in far.iter().zip(far_hit.iter_mut()) {
            if *f > tol {
                *h = NO_TRIANGLE;
            }
        }
    }
}

/// A strip's z-buffers, as [`scan_row`] writes them.
struct RowBuffers<'b> {
    near: &'b mut [f64],
    far: &'b mut [f64],
    near_hit: &'b mut [u32],
    far_hit: &'b mut [u32],
}

/// Z-buffers columns `k0..=k1` of one bounding-box row of triangle `s` (the row's affine
/// starts `(ra, rb, rz)`, its first pixel at `start` in the strip's buffers): a pixel
/// centre whose three barycentrics are `≥ −INSIDE_SLACK` is a fragment, kept by the front
/// view when nearer (`front`), by the back view when farther (`back`), as triangle `index`.
#[inline(always)]
fn scan_row(
    row: RowBuffers,
    s: &TriSetup,
    (ra, rb, rz): (f64, f64, f64),
    start: usize,
    k0: usize,
    k1: usize,
    (front, back, index): (bool, bool, u32),
) {
    let span = start + k0..start + k1 + 1;
    // `kf` steps through the integers exactly, so it is `kx as f64` without the cast (the
    // same values as stepping from the row's first pixel).
    let mut kf = k0 as f64;
    for (((n, f), nh), fh) in row.near[span.clone()]
        .iter_mut()
        .zip(&mut row.far[span.clone()])
        .zip(&mut row.near_hit[span.clone()])
        .zip(&mut row.far_hit[span])
    {
        let wa = ra + s.xa * kf;
        let wb = rb + s.xb * kf;
        let wc = 1.0 - wa - wb;
        let z = rz + s.xz * kf;
        let inside = (wa >= -INSIDE_SLACK) & (wb >= -INSIDE_SLACK) & (wc >= -INSIDE_SLACK);
        // Selects rather than branches: whether a bounding-box pixel is inside, and which
        // of two walls is nearer, are coin tosses pixel by pixel, and a mispredicted branch
        // costs more than the stores. A plain `if` is turned back into branches by the
        // compiler, and so is `select_unpredictable` of two floats on this target (no
        // conditional move between float registers): the depths are selected as bits,
        // with integer conditional moves.
        let nearer = inside & front & (z > *n);
        let farther = inside & back & (z < *f);
        let pick = |c: bool, a: f64, b: f64| {
            f64::from_bits(select_unpredictable(c, a.to_bits(), b.to_bits()))
        };
        *n = pick(nearer, z, *n);
        *nh = select_unpredictable(nearer, index, *nh);
        *f = pick(farther, z, *f);
        *fh = select_unpredictable(farther, index, *fh);
        kf += 1.0;
    }
}

/// The bounding-box width (last column offset, px) from which a row's columns are narrowed
/// by [`row_span`].
const SPAN_MIN_WIDTH_PX: usize = 24;

/// Pixels of margin [`row_span`] keeps either side of the columns it solves for.
const SPAN_MARGIN_PX: f64 = 2.0;

/// A slope below which [`row_span`] does not bound the columns by that barycentric (its
/// value barely changes along the row, and the rounding of the solved column would matter).
const SPAN_MIN_SLOPE: f64 = 1e-9;

/// The column offsets `k0..=k1` (within `0..=kx_last`) of a bounding-box row whose
/// barycentrics are `wa = ra + xa·k`, `wb = rb + xb·k` and `wc = 1 − wa − wb` outside which
/// no pixel can pass the rasteriser's test `w ≥ −INSIDE_SLACK`: each is solved for `k` and
/// the range widened by [`SPAN_MARGIN_PX`], far more than the rounding of the affine
/// values, so the test itself decides every pixel that could pass. `None` when no column
/// can.
fn row_span(ra: f64, xa: f64, rb: f64, xb: f64, kx_last: usize) -> Option<(usize, usize)> {
    let last = kx_last as f64;
    let (mut lo, mut hi) = (0.0f64, last);
    for (r, x) in [(ra, xa), (rb, xb), (1.0 - ra - rb, -(xa + xb))] {
        if x.abs() < SPAN_MIN_SLOPE {
            continue;
        }
        let k = (-INSIDE_SLACK - r) / x;
        if x > 0.0 {
            lo = lo.max((k - SPAN_MARGIN_PX).floor());
        } else {
            hi = hi.min((k + SPAN_MARGIN_PX).ceil());
        }
    }
    // NaN-free: the corners are finite and the slopes bounded away from zero.
    (lo <= hi).then(|| (lo.max(0.0) as usize, hi.min(last) as usize))
}

/// One view's pixels of a strip, being shaded.
struct StripPixels<'a> {
    rgba: &'a mut [u8],
    luma: &'a mut [f32],
    mask: &'a mut [bool],
}

/// Shades one view of the strip from its z-buffer `hit` (indices into `tris`): each covered
/// pixel gets the surface colour at the barycentrics of its centre (clamped to the triangle),
/// opaque, and its luminance ([`Paint::luma`]); `mirrored` writes pass column `x` to column
/// `w − 1 − x` (the back view).
fn shade_strip(
    tris: &[TriSetup],
    hit: &[u32],
    strip: &StripFrame,
    mirrored: bool,
    out: &mut StripPixels,
) {
    let w = strip.w;
    for (r, row) in hit.chunks_exact(w).enumerate() {
        let y = strip.row0 + r;
        for (x, &k) in row.iter().enumerate() {
            let Some(s) = tris.get(k as usize) else {
                continue;
            };
            // The pixel is in the triangle's bounding box, and the offsets are below the image
            // size (a u32), so the conversions through u32 are exact (and cheaper than from
            // usize).
            let (kx, ky) = ((x - s.x0) as u32 as f64, (y - s.y0) as u32 as f64);
            // Alpha is not kept, so only the colour channels are sampled.
            let c = s.paint.rgb(s, kx, ky);
            let i = r * w + if mirrored { w - 1 - x } else { x };
            let [r, g, b, _] = unit_to_bytes([c[0], c[1], c[2], 0.0]);
            out.rgba[i * 4..i * 4 + 4].copy_from_slice(&[r, g, b, 255]);
            out.luma[i] = s.paint.luma(s, kx, ky);
            out.mask[i] = true;
        }
    }
}

/// [`shade_strip`]'s luminance and mask alone (no colour): each covered pixel gets
/// [`Paint::luma`], uncovered ones 0; `luma` and `mask` are resized to the strip (`rows × w`,
/// the back view mirrored).
fn shade_strip_luma(
    tris: &[TriSetup],
    hit: &[u32],
    strip: &StripFrame,
    mirrored: bool,
    luma: &mut Vec<f32>,
    mask: &mut Vec<bool>,
) {
    let w = strip.w;
    luma.clear();
    luma.resize(hit.len(), 0.0);
    mask.clear();
    mask.resize(hit.len(), false);
    for (r, row) in hit.chunks_exact(w).enumerate() {
        let y = strip.row0 + r;
        for (x, &k) in row.iter().enumerate() {
            let Some(s) = tris.get(k as usize) else {
                continue;
            };
            // As in `shade_strip`: offsets within the image, exact through u32.
            let (kx, ky) = ((x - s.x0) as u32 as f64, (y - s.y0) as u32 as f64);
            let out = r * w + if mirrored { w - 1 - x } else { x };
            luma[out] = s.paint.luma(s, kx, ky);
            mask[out] = true;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::synth::{PotSpec, revolve};
    use glam::DVec2;
    use std::f64::consts::{FRAC_PI_2, PI, TAU};
    use std::sync::Arc;

    /// Every pixel of a bounding-box row outside [`row_span`] fails the rasteriser's inside
    /// test (so narrowing the rows changes no buffer), on random triangles large and small,
    /// slivers and near-axis edges among them.
    #[test]
    fn row_spans_leave_out_only_pixels_outside() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut kept, mut all) = (0usize, 0usize);
        for n in 0..3000 {
            let scale = [3.0, 40.0, 400.0][n % 3];
            let mut corner = || DVec3::new(next() * scale, next() * scale, 0.0);
            let (a, mut b, c) = (corner(), corner(), corner());
            if n % 7 == 0 {
                b.y = a.y + 1e-6 * next(); // a near-horizontal edge
            }
            let Some(s) = TriSetup::new([a, b, c], 1024, 1024) else {
                continue;
            };
            for y in s.y0..=s.y1 {
                let ky = (y - s.y0) as f64;
                let (ra, rb) = (s.ca + s.ya * ky, s.cb + s.yb * ky);
                let span = row_span(ra, s.xa, rb, s.xb, s.kx_last);
                let mut kf = 0.0f64;
                for k in 0..=s.kx_last {
                    let wa = ra + s.xa * kf;
                    let wb = rb + s.xb * kf;
                    let wc = 1.0 - wa - wb;
                    let inside =
                        (wa >= -INSIDE_SLACK) & (wb >= -INSIDE_SLACK) & (wc >= -INSIDE_SLACK);
                    let within = span.is_some_and(|(k0, k1)| (k0..=k1).contains(&k));
                    assert!(within || !inside, "triangle {n}, row {y}, column {k}");
                    kept += usize::from(within);
                    all += 1;
                    kf += 1.0;
                }
            }
        }
        // And it does narrow: about half a triangle's box is outside it.
        assert!(kept * 10 < all * 8, "{kept} of {all}");
    }

    fn cylinder(
        radius: f64,
        height: f64,
        around: usize,
        paint: crate::mesh::synth::Painter,
    ) -> Mesh {
        let spec = PotSpec {
            profile: vec![DVec2::new(0.0, radius), DVec2::new(height, radius)],
            around,
            rings_per_span: 4,
            base: true,
            texture_size: (512, 256),
        };
        revolve(&spec, paint)
    }

    /// Uniform numbers in `[0, 1)` from an xorshift generator seeded with `seed`.
    pub(super) fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
        move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// `n` triangles scattered at random in a box, triangle `t` of flat colour
    /// [`soup_colour`]`(t)` (its own material).
    fn random_soup(n: usize) -> Mesh {
        let mut rnd = uniform(0x2545_f491_4f6c_dd1d);
        let mut mesh = Mesh::default();
        for t in 0..n {
            let centre = DVec3::new(rnd() * 40.0 - 20.0, rnd() * 40.0 - 20.0, rnd() * 50.0);
            for _ in 0..3 {
                let d = DVec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5) * 24.0;
                mesh.positions.push(centre + d);
            }
            let v = 3 * t as u32;
            mesh.triangles.push([v, v + 1, v + 2]);
            mesh.tri_material.push(t as u32);
        }
        mesh.materials = Arc::new(
            (0..n)
                .map(|t| crate::mesh::Material {
                    name: format!("t{t}"),
                    base_color: {
                        let [r, g, b] = soup_colour(t);
                        [r as f32 / 255.0, g as f32 / 255.0, b as f32 / 255.0, 1.0]
                    },
                    texture: None,
                })
                .collect(),
        );
        mesh
    }

    /// The colour of triangle `t` of [`random_soup`].
    fn soup_colour(t: usize) -> [u8; 3] {
        [t as u8 + 1, 250 - t as u8, 7 * t as u8]
    }

    fn pixel(v: &View, x: usize, y: usize) -> [u8; 4] {
        let i = (y * v.width as usize + x) * 4;
        [v.rgba[i], v.rgba[i + 1], v.rgba[i + 2], v.rgba[i + 3]]
    }

    fn is_red(p: [u8; 4]) -> bool {
        p[0] > 200 && p[1] < 60 && p[2] < 60
    }

    #[test]
    fn cylinder_silhouette_has_its_diameter_and_the_pot_fills_the_height() {
        let (r, hgt) = (30.0, 80.0);
        let mesh = cylinder(r, hgt, 128, &|_, _| [200, 200, 200]);
        let sv = render_side_views(&mesh, 256);
        assert_eq!(sv.views.len(), 4);
        assert!((sv.px_size - hgt / (256 - 2 * MARGIN) as f64).abs() < 1e-12);
        let expect = 2.0 * r / sv.px_size;
        for v in &sv.views {
            assert_eq!(v.height, 256);
            assert_eq!(v.rgba.len(), (v.width * v.height * 4) as usize);
            let mid = v.height as usize / 2;
            let w = v.width as usize;
            let covered = v.mask[mid * w..(mid + 1) * w]
                .iter()
                .filter(|&&m| m)
                .count();
            assert!(
                (covered as f64 - expect).abs() <= 2.0,
                "view {}: width {covered} px, expected {expect}",
                v.azimuth_deg
            );
            // Rows: covered exactly where the row's height is inside the pot.
            for row in 0..v.height as usize {
                let h = sv.row_height(row);
                let any = v.mask[row * w..(row + 1) * w].iter().any(|&m| m);
                assert_eq!(any, h > 0.0 && h < hgt, "row {row} at h {h}");
            }
        }
    }

    #[test]
    fn front_and_back_centres_show_the_texture_at_their_azimuth() {
        // Red around φ = 0, blue around φ = π, green elsewhere.
        let paint = |phi: f64, _h: f64| {
            let d0 = phi.min(TAU - phi);
            if d0 < 0.3 {
                [255, 0, 0]
            } else if (phi - PI).abs() < 0.3 {
                [0, 0, 255]
            } else {
                [0, 255, 0]
            }
        };
        let mesh = cylinder(20.0, 40.0, 96, &paint);
        let sv = render_side_views(&mesh, 200);
        let (w, h) = (sv.views[0].width as usize, sv.views[0].height as usize);
        let (cx, cy) = (w / 2, h / 2);
        assert_eq!(pixel(&sv.views[0], cx, cy), [255, 0, 0, 255]);
        assert_eq!(pixel(&sv.views[2], cx, cy), [0, 0, 255, 255]);
        assert_eq!(pixel(&sv.views[1], cx, cy), [0, 255, 0, 255]);
        // Outside the silhouette: transparent and unmasked.
        assert_eq!(pixel(&sv.views[0], 0, cy), [0, 0, 0, 0]);
        assert!(!sv.views[0].mask[cy * w]);
    }

    #[test]
    fn views_are_not_mirrored() {
        // φ ∈ (0, π/2) red on white: seen from β = 0 it is right of centre, from β = 90° left.
        let paint = |phi: f64, _h: f64| {
            if phi > 0.0 && phi < FRAC_PI_2 {
                [255, 0, 0]
            } else {
                [255, 255, 255]
            }
        };
        let mesh = cylinder(20.0, 40.0, 128, &paint);
        let sv = render_side_views(&mesh, 200);
        let w = sv.views[0].width as usize;
        let cy = sv.views[0].height as usize / 2;
        let red_columns =
            |v: &View| -> Vec<usize> { (0..w).filter(|&x| is_red(pixel(v, x, cy))).collect() };
        let front = red_columns(&sv.views[0]);
        assert!(!front.is_empty());
        assert!(front.iter().all(|&x| x > w / 2), "β=0: red at {front:?}");
        let side = red_columns(&sv.views[1]);
        assert!(!side.is_empty());
        assert!(side.iter().all(|&x| x < w / 2), "β=90: red at {side:?}");
        // From β = 180° and 270° the quadrant is on the far side.
        assert!(red_columns(&sv.views[2]).is_empty());
        assert!(red_columns(&sv.views[3]).is_empty());
    }

    #[test]
    fn nearest_surface_wins() {
        // Two concentric cylinders: only the outer one may show, from every side.
        let outer = cylinder(20.0, 40.0, 64, &|_, _| [255, 0, 0]);
        let inner = cylinder(10.0, 40.0, 64, &|_, _| [0, 0, 255]);
        let mut mesh = outer.clone();
        let off = mesh.positions.len() as u32;
        mesh.positions.extend(&inner.positions);
        mesh.uvs.extend(&inner.uvs);
        mesh.triangles
            .extend(inner.triangles.iter().map(|t| t.map(|v| v + off)));
        mesh.tri_material = vec![0; outer.triangles.len()];
        mesh.tri_material.resize(mesh.triangles.len(), 1);
        let mut mats = (*outer.materials).clone();
        mats.extend(inner.materials.iter().cloned());
        mesh.materials = Arc::new(mats);
        let sv = render_side_views(&mesh, 128);
        for v in &sv.views {
            for (i, &m) in v.mask.iter().enumerate() {
                if m {
                    let p = &v.rgba[i * 4..i * 4 + 4];
                    assert!(p[2] < 10, "view {}: inner wall visible", v.azimuth_deg);
                }
            }
        }
    }

    #[test]
    fn empty_and_wide_meshes_do_not_panic() {
        let sv = render_side_views(&Mesh::default(), 64);
        assert_eq!(sv.views.len(), 4);
        assert!(sv.views.iter().all(|v| v.mask.iter().all(|&m| !m)));
        // A plate 200 wide, 4 tall: width capped at MAX_ASPECT·view_px, rows shrink.
        let plate = cylinder(100.0, 4.0, 64, &|_, _| [9, 9, 9]);
        let sv = render_side_views(&plate, 100);
        let v = &sv.views[0];
        assert!(v.width <= MAX_ASPECT * 100);
        assert!(v.height < 100);
        let covered_rows = (0..v.height as usize)
            .filter(|&r| v.mask[r * v.width as usize..(r + 1) * v.width as usize].contains(&true))
            .count();
        assert!((covered_rows as f64 - 4.0 / sv.px_size).abs() <= 1.0);
    }

    /// Triangles scattered at random in a box, each with its own flat colour, rendered by
    /// brute force: every view on its own (its own exact view vectors, not a mirrored pair),
    /// every pixel centre against every triangle, the nearest inside one wins. The paired
    /// rasteriser must give the same pixels in all four views (the coordinates are random, so
    /// no pixel centre lies within rounding of an edge and no two depths tie).
    #[test]
    fn paired_views_match_a_brute_force_render_of_each_view() {
        let n = 40;
        let mesh = random_soup(n);
        let sv = render_side_views(&mesh, 72);
        let mut covered = 0;
        for v in &sv.views {
            let (w, h) = (v.width as usize, v.height as usize);
            // (p · r, p · d) of this view, with the exact unit vectors of β.
            let beta = v.azimuth_deg;
            let view_of = |p: DVec3| -> (f64, f64) {
                match beta as u32 {
                    0 => (p.y, p.x),
                    90 => (-p.x, p.y),
                    180 => (-p.y, -p.x),
                    _ => (p.x, -p.y),
                }
            };
            let top = sv.h_bottom + (h as f64 - 0.5) * sv.px_size;
            let screen = |p: DVec3| {
                let (s, d) = view_of(p);
                DVec3::new(s / sv.px_size + w as f64 / 2.0, (top - p.z) / sv.px_size, d)
            };
            for y in 0..h {
                for x in 0..w {
                    let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
                    let mut best: Option<(f64, usize)> = None;
                    for t in 0..n {
                        let [a, b, c] = mesh.corners(t).map(screen);
                        let area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
                        let wa = ((b.x - px) * (c.y - py) - (b.y - py) * (c.x - px)) / area;
                        let wb = ((c.x - px) * (a.y - py) - (c.y - py) * (a.x - px)) / area;
                        let wc = 1.0 - wa - wb;
                        if wa < 0.0 || wb < 0.0 || wc < 0.0 {
                            continue;
                        }
                        let z = wa * a.z + wb * b.z + wc * c.z;
                        if best.is_none_or(|(zb, _)| z > zb) {
                            best = Some((z, t));
                        }
                    }
                    let expect = best.map_or([0, 0, 0, 0], |(_, t)| {
                        let [r, g, b] = soup_colour(t);
                        [r, g, b, 255]
                    });
                    assert_eq!(pixel(v, x, y), expect, "view {beta}, pixel ({x}, {y})");
                    assert_eq!(v.mask[y * w + x], best.is_some());
                    covered += usize::from(best.is_some());
                }
            }
        }
        // The test means something: a good share of the pixels is covered.
        let total: usize = sv.views.iter().map(|v| v.mask.len()).sum();
        assert!(8 * covered > total, "{covered} of {total} pixels covered");
    }

    /// The row gradients shaded straight from the z-buffer must be those of the rendered RGBA
    /// views, bit for bit, view by view and row by row, and so must the curve: on a textured
    /// pot (the texture path) and a soup of flat-coloured triangles (the barycentric path), at
    /// image heights whose last strip has 1, 8 or all 32 rows, on a plate (fewer rows than
    /// asked) and on an empty mesh.
    #[test]
    fn row_gradients_shaded_straight_equal_those_of_the_rgba_views() {
        let paint = |phi: f64, h: f64| {
            if ((h / 7.0) as i32 + (phi * 5.0) as i32) % 2 == 0 {
                [200, 30, 40]
            } else {
                [20, 180, 90 + (h as u8 % 50)]
            }
        };
        let spec = PotSpec {
            profile: vec![
                DVec2::new(0.0, 20.0),
                DVec2::new(30.0, 34.0),
                DVec2::new(60.0, 15.0),
            ],
            around: 96,
            rings_per_span: 12,
            base: true,
            texture_size: (256, 128),
        };
        let pot = revolve(&spec, &paint);
        let soup = random_soup(40);
        let plate = cylinder(100.0, 4.0, 64, &paint);
        let cases: [(&str, &Mesh, &[u32]); 4] = [
            ("pot", &pot, &[65, 72, 96, 97, 256]),
            ("soup", &soup, &[65, 72]),
            ("plate", &plate, &[100]),
            ("empty", &Mesh::default(), &[64]),
        ];
        for (name, mesh, sizes) in cases {
            for &px in sizes {
                let sv = render_side_views(mesh, px);
                let g = render_side_gradients(mesh, px);
                assert_eq!(g.height, sv.views[0].height as usize, "{name} {px}");
                assert_eq!((g.h_bottom, g.px_size), (sv.h_bottom, sv.px_size));
                for (i, v) in sv.views.iter().enumerate() {
                    let rows = crate::analysis::curve::view_row_gradients(v);
                    assert_eq!(
                        g.views[i], rows,
                        "{name} at {px} px, view {}",
                        v.azimuth_deg
                    );
                }
                let (a, b) = (
                    crate::analysis::curve::gradient_curve(&sv),
                    crate::analysis::curve::gradient_curve_of_rows(&g),
                );
                assert_eq!(a, b, "{name} at {px} px");
                let bits = |c: &crate::analysis::curve::GradientCurve| -> Vec<u64> {
                    c.values.iter().map(|v| v.to_bits()).collect()
                };
                assert_eq!(bits(&a), bits(&b));
                if name != "empty" {
                    assert!(a.raw_max > 0.0, "{name} at {px} px has no gradient");
                }
            }
        }
    }

    /// The luminance planes only cache the texture's luminance: the row gradients are the
    /// same bit for bit without them, and a texture too large for a plane gets none.
    #[test]
    fn luminance_planes_change_no_gradient() {
        let paint = |phi: f64, h: f64| [(phi * 40.0) as u8, (h * 3.0) as u8, 255 - (h * 2.0) as u8];
        let pot = cylinder(20.0, 40.0, 96, &paint);
        let frame = ImageFrame::new(&pot, 150);
        let with = Scene::new(&pot, &frame, None);
        assert!(
            with.planes.iter().any(Option::is_some),
            "the test texture gets a plane"
        );
        let without = Scene {
            mesh: &pot,
            planes: vec![None; with.planes.len()],
            faces: None,
            far_tol: None,
        };
        for pair in [Pair::Zero, Pair::Ninety] {
            assert_eq!(
                pair_gradients(&with, &frame, pair),
                pair_gradients(&without, &frame, pair)
            );
        }
        let small = ImageFrame::new(&pot, 16);
        let texels = pot.materials[0]
            .texture
            .as_ref()
            .map_or(0, |t| t.width * t.height);
        assert!(texels as usize > PLANE_TEXELS_PER_PIXEL * 4 * small.width * small.height);
        assert!(
            Scene::new(&pot, &small, None)
                .planes
                .iter()
                .all(Option::is_none)
        );
    }

    /// The luminance the curve differentiates is that of the colour before its rounding to
    /// the view's bytes: within half a byte step of the bytes' own luminance (the weights sum
    /// to 1), 0 where uncovered, and not the bytes' luminance everywhere (it is not rounded).
    #[test]
    fn luminance_is_the_colour_before_rounding() {
        let paint = |phi: f64, h: f64| [(phi * 40.0) as u8, (h * 3.0) as u8, 255 - (h * 2.0) as u8];
        let pot = cylinder(20.0, 40.0, 96, &paint);
        let soup = random_soup(40);
        for (name, mesh) in [("textured", &pot), ("vertex colours", &soup)] {
            let sv = render_side_views(mesh, 120);
            let (mut covered, mut unrounded) = (0, 0);
            for v in &sv.views {
                for (i, (&m, &y)) in v.mask.iter().zip(&v.luma).enumerate() {
                    let [r, g, b, _] = pixel(v, i % v.width as usize, i / v.width as usize);
                    let k = crate::util::luma::REC709_F32;
                    let bytes = k[0] * r as f32 + k[1] * g as f32 + k[2] * b as f32;
                    if !m {
                        assert_eq!(y, 0.0, "{name}: uncovered pixel {i}");
                        continue;
                    }
                    covered += 1;
                    assert!(
                        (y - bytes).abs() <= 0.5 + 1e-3,
                        "{name} {i}: {y} vs {bytes}"
                    );
                    unrounded += usize::from((y - bytes).abs() > 1e-3);
                }
            }
            // (The soup's triangles are one colour each, of whole bytes.)
            let blended = if name == "textured" { covered / 4 } else { 0 };
            assert!(
                covered > 1000 && unrounded >= blended,
                "{name}: {unrounded} of {covered}"
            );
        }
    }

    /// Benchmark, not a test: `cargo test --lib views::tests::bench -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn bench_render_100k_triangles() {
        let spec = PotSpec {
            profile: vec![
                DVec2::new(0.0, 40.0),
                DVec2::new(30.0, 55.0),
                DVec2::new(90.0, 60.0),
                DVec2::new(150.0, 40.0),
                DVec2::new(180.0, 45.0),
            ],
            around: 256,
            rings_per_span: 49,
            base: false,
            texture_size: (1024, 1024),
        };
        let mesh = revolve(&spec, &|phi, h| [(phi * 40.0) as u8, (h) as u8, 90]);
        let t0 = std::time::Instant::now();
        let sv = render_side_views(&mesh, 1024);
        eprintln!(
            "{} triangles, views {}x{}: {:?}",
            mesh.triangles.len(),
            sv.views[0].width,
            sv.views[0].height,
            t0.elapsed()
        );
        let mut untextured = mesh.clone();
        untextured.materials = Arc::new(Vec::new());
        let t0 = std::time::Instant::now();
        let _ = render_side_views(&untextured, 1024);
        eprintln!("same, untextured: {:?}", t0.elapsed());
    }

    /// The wall's views show only its visible faces: through a hole in a cylinder's wall the
    /// view facing it sees nothing (not the far wall from behind, which the views of every
    /// face show), the views elsewhere are those of every face, and the rows shaded straight
    /// into sums are the curve of the images bit for bit.
    #[test]
    fn the_wall_s_views_see_through_a_hole_to_nothing() {
        let pot = revolve(
            &PotSpec {
                profile: vec![DVec2::new(0.0, 30.0), DVec2::new(60.0, 30.0)],
                around: 96,
                rings_per_span: 12,
                base: false,
                texture_size: (64, 64),
            },
            &|phi, _| {
                if phi < PI {
                    [200, 150, 100]
                } else {
                    [40, 40, 40]
                }
            },
        );
        // A hole facing the 0° view (φ near 0), from h 20 to 40.
        let holed = pot.filter_triangles(|t| {
            let c = pot.corners(t).iter().sum::<DVec3>() / 3.0;
            let phi = c.y.atan2(c.x);
            !((20.0..40.0).contains(&c.z) && phi.abs() < 0.4)
        });
        let faces = crate::segment::planes::view_faces(&holed, 10.0);
        assert!(faces.0.iter().all(|&f| f == 1));
        let all = render_side_views(&holed, 128);
        let wall = render_wall_views(&holed, &faces, SEE_THROUGH_PX, 128);
        let (w, h) = (all.views[0].width as usize, all.views[0].height as usize);
        let row = (0..h)
            .find(|&i| (all.row_height(i) - 30.0).abs() < all.px_size)
            .unwrap();
        let mid = w / 2;
        assert!(
            all.views[0].mask[row * w + mid],
            "every face: the far wall shows"
        );
        assert!(
            !wall.views[0].mask[row * w + mid],
            "the wall: nothing shows"
        );
        for v in 1..4 {
            assert_eq!(all.views[v], wall.views[v], "view {v}");
        }
        // A whole wall: its views are those of every face.
        let whole = crate::segment::planes::view_faces(&pot, 10.0);
        let whole_views = render_wall_views(&pot, &whole, SEE_THROUGH_PX, 128);
        assert_eq!(whole_views, render_side_views(&pot, 128));
        let rows = render_wall_gradients(&holed, &faces, SEE_THROUGH_PX, 128);
        assert_eq!(
            crate::analysis::curve::gradient_curve_of_rows(&rows),
            crate::analysis::curve::gradient_curve(&wall)
        );
    }
}
