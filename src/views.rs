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
//! orthographic projection). The image rows are split into strips, triangles are binned into
//! the strips their bounding box touches, and strips are rendered in parallel (rayon), so no
//! work is shared between threads and nothing is allocated per pixel.

use crate::mesh::Mesh;
use crate::rounding::{ceil_i64, floor_i64};
use glam::{DVec2, DVec3};
use rayon::prelude::*;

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
    pub width: u32,
    pub height: u32,
    /// RGBA8, row 0 at the TOP of the image (highest h). Covered pixels are opaque (alpha 255,
    /// whatever the texture's alpha); uncovered ones are transparent black.
    pub rgba: Vec<u8>,
    /// True where a pot triangle covers the pixel.
    pub mask: Vec<bool>,
}

/// The four views plus the mapping from image rows to heights.
#[derive(Clone, Debug, PartialEq)]
pub struct SideViews {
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

/// Renders the aligned mesh (local coordinates, z up) from azimuths 0°, 90°, 180°, 270°,
/// z-buffered and coloured by [`Mesh::color_at`]; `view_px` is the image height in pixels
/// (at least `2·MARGIN + 2`; fewer rows only for a pot more than [`MAX_ASPECT`] times wider
/// than tall). A mesh without triangles gives four empty views with `px_size = 1`.
pub fn render_side_views(aligned: &Mesh, view_px: u32) -> SideViews {
    let frame = ImageFrame::new(aligned, view_px.max(2 * MARGIN + 2));
    let views = AZIMUTHS_DEG
        .par_iter()
        .map(|&beta| render_view(aligned, &frame, beta))
        .collect();
    SideViews {
        views,
        h_bottom: frame.h_bottom,
        px_size: frame.px,
    }
}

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
        let (mut h_min, mut h_max, mut r_max) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
        for p in mesh
            .triangles
            .iter()
            .flatten()
            .filter_map(|&v| mesh.positions.get(v as usize))
        {
            if p.is_finite() {
                h_min = h_min.min(p.z);
                h_max = h_max.max(p.z);
                r_max = r_max.max(p.truncate().length());
            }
        }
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
    /// depth of model point `p` in the view with right vector `right` and direction `dir`.
    fn project(&self, p: DVec3, right: DVec3, dir: DVec3) -> DVec3 {
        let top = self.h_bottom + (self.height as f64 - 0.5) * self.px;
        DVec3::new(
            p.dot(right) / self.px + self.width as f64 / 2.0,
            (top - p.z) / self.px,
            p.dot(dir),
        )
    }
}

/// Renders one view.
fn render_view(mesh: &Mesh, frame: &ImageFrame, beta_deg: f64) -> View {
    let beta = beta_deg.to_radians();
    let dir = DVec3::new(beta.cos(), beta.sin(), 0.0);
    let right = DVec3::new(-beta.sin(), beta.cos(), 0.0);
    let (w, h) = (frame.width, frame.height);
    let screen: Vec<DVec3> = mesh
        .positions
        .iter()
        .map(|&p| frame.project(p, right, dir))
        .collect();

    // Bin every triangle into the strips its bounding box (in pixel centres) touches.
    let n_strips = h.div_ceil(STRIP_ROWS);
    let mut bins: Vec<Vec<u32>> = vec![Vec::new(); n_strips];
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let Some([a, b, c]) = corners(&screen, tri) else {
            continue;
        };
        let Some((r0, r1)) = centre_range(a.y.min(b.y).min(c.y), a.y.max(b.y).max(c.y), h) else {
            continue;
        };
        if centre_range(a.x.min(b.x).min(c.x), a.x.max(b.x).max(c.x), w).is_none() {
            continue;
        }
        for bin in &mut bins[r0 / STRIP_ROWS..=r1 / STRIP_ROWS] {
            bin.push(t as u32);
        }
    }

    let mut rgba = vec![0u8; w * h * 4];
    let mut mask = vec![false; w * h];
    if w > 0 {
        rgba.par_chunks_mut(STRIP_ROWS * w * 4)
            .zip(mask.par_chunks_mut(STRIP_ROWS * w))
            .zip(bins.par_iter())
            .enumerate()
            .for_each_init(
                StripBuffers::default,
                |buffers, (s, ((rgba, mask), bin))| {
                    render_strip(mesh, &screen, bin, s * STRIP_ROWS, w, rgba, mask, buffers);
                },
            );
    }
    View {
        azimuth_deg: beta_deg,
        width: w as u32,
        height: h as u32,
        rgba,
        mask,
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

/// The pixels `k` in `0..n` whose centre `k + ½` lies in `[lo, hi]` (with a little slack),
/// or `None` when there are none. `lo` and `hi` are finite.
#[inline]
fn centre_range(lo: f64, hi: f64, n: usize) -> Option<(usize, usize)> {
    // ⌈lo − ½ − 10⁻⁷⌉ clamped to 0 and ⌊hi − ½ + 10⁻⁷⌋ clamped to n − 1. The arguments are
    // first clamped to [−1, n], which changes neither clamped result, so the integer
    // roundings below cannot overflow.
    let k0 = ceil_i64((lo - 0.5 - 1e-7).max(-1.0)).max(0);
    let k1 = floor_i64((hi - 0.5 + 1e-7).min(n as f64)).min(n as i64 - 1);
    (k0 <= k1).then_some((k0 as usize, k1 as usize))
}

/// A strip's z-buffer: depth, triangle and barycentrics per pixel, reused from strip to strip
/// by one thread (a fresh allocation per strip costs more in page faults than the clearing).
/// Only `depth` and `hit` are cleared: a pixel's barycentrics are read only where `hit` names
/// a triangle, which wrote them.
#[derive(Default)]
struct StripBuffers {
    depth: Vec<f64>,
    hit: Vec<u32>,
    bary: Vec<DVec2>,
}

/// Z-buffers the triangles of `bin` into the strip of rows starting at `row0`, then shades it.
#[allow(clippy::too_many_arguments)]
fn render_strip(
    mesh: &Mesh,
    screen: &[DVec3],
    bin: &[u32],
    row0: usize,
    w: usize,
    rgba: &mut [u8],
    mask: &mut [bool],
    buffers: &mut StripBuffers,
) {
    let rows = mask.len() / w;
    let StripBuffers { depth, hit, bary } = buffers;
    depth.clear();
    depth.resize(rows * w, f64::NEG_INFINITY);
    hit.clear();
    hit.resize(rows * w, NO_TRIANGLE);
    if bary.len() < rows * w {
        bary.resize(rows * w, DVec2::ZERO);
    }
    for &t in bin {
        let Some([a, b, c]) = corners(screen, &mesh.triangles[t as usize]) else {
            continue;
        };
        let area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
        // Edge-on (the base disc, seen from the side) or degenerate: covers no area. (Corners
        // are finite, so neither this nor the span below can be NaN.)
        if area.abs() <= 1e-12 {
            continue;
        }
        let inv = 1.0 / area;
        let Some((y0, y1)) = centre_range(
            a.y.min(b.y).min(c.y) - row0 as f64,
            a.y.max(b.y).max(c.y) - row0 as f64,
            rows,
        ) else {
            continue;
        };
        let Some((x0, x1)) = centre_range(a.x.min(b.x).min(c.x), a.x.max(b.x).max(c.x), w) else {
            continue;
        };
        // Barycentrics are affine in the pixel centre: along a row, w(x0 + k) = w(x0) + k·dw.
        let dwa = (b.y - c.y) * inv;
        let dwb = (c.y - a.y) * inv;
        let dwc = -(dwa + dwb);
        let px0 = x0 as f64 + 0.5;
        for y in y0..=y1 {
            let py = (row0 + y) as f64 + 0.5;
            // Signed sub-triangle areas over the whole area.
            let wa0 = ((b.x - px0) * (c.y - py) - (b.y - py) * (c.x - px0)) * inv;
            let wb0 = ((c.x - px0) * (a.y - py) - (c.y - py) * (a.x - px0)) * inv;
            let wc0 = 1.0 - wa0 - wb0;
            // The span of k where every w ≥ −slack, so no pixel outside it is tested.
            let (mut lo, mut hi) = (0.0f64, (x1 - x0) as f64);
            for (w0, dw) in [(wa0, dwa), (wb0, dwb), (wc0, dwc)] {
                let k = (-INSIDE_SLACK - w0) / dw;
                if dw > 0.0 {
                    lo = lo.max(k);
                } else if dw < 0.0 {
                    hi = hi.min(k);
                } else if w0 < -INSIDE_SLACK {
                    hi = -1.0;
                }
            }
            // ⌈lo⌉ and ⌊hi⌋ as integers. lo ≥ 0 and hi ≤ x1 − x0; clamping lo to at most
            // x1 − x0 + 1 and hi to at least −1 (both may be huge for a nearly parallel edge)
            // leaves the span, or its emptiness, as it is.
            let last = (x1 - x0) as f64;
            let (k0, k1) = (ceil_i64(lo.min(last + 1.0)), floor_i64(hi.max(-1.0)));
            if k0 > k1 {
                continue;
            }
            // 0 ≤ k0 ≤ k1 ≤ x1 − x0: the pixels row + k0 ..= row + k1 of this strip row. `kf`
            // steps through the integers k exactly, so it is `k as f64` without the cast.
            let span = y * w + x0 + k0 as usize..y * w + x0 + k1 as usize + 1;
            let mut kf = k0 as f64;
            for (d, (h, bc)) in depth[span.clone()]
                .iter_mut()
                .zip(hit[span.clone()].iter_mut().zip(&mut bary[span]))
            {
                let wa = wa0 + kf * dwa;
                let wb = wb0 + kf * dwb;
                let wc = 1.0 - wa - wb;
                let z = wa * a.z + wb * b.z + wc * c.z;
                // Selects rather than a branch: which of two walls is nearer is a coin toss
                // pixel by pixel, and a mispredicted branch costs more than the stores.
                let nearer = z > *d;
                *d = if nearer { z } else { *d };
                *h = if nearer { t } else { *h };
                *bc = if nearer { DVec2::new(wa, wb) } else { *bc };
                kf += 1.0;
            }
        }
    }
    // Neighbouring pixels mostly show the same triangle: its shading is looked up once.
    let mut shade = (NO_TRIANGLE, None);
    for (i, &t) in hit.iter().enumerate() {
        if t == NO_TRIANGLE {
            continue;
        }
        if shade.0 != t {
            shade = (t, mesh.shade(t as usize));
        }
        let (wa, wb) = (bary[i].x.max(0.0), bary[i].y.max(0.0));
        let wc = (1.0 - wa - wb).max(0.0);
        let sum = wa + wb + wc;
        // Alpha is not kept, so only the colour channels are sampled (the same values).
        let c = shade
            .1
            .as_ref()
            .map_or([0.0; 3], |s| s.rgb_at(DVec3::new(wa, wb, wc) / sum));
        let p = &mut rgba[i * 4..i * 4 + 4];
        for k in 0..3 {
            // `round` of a value in 0..=255 (or NaN → 0): adding ½ is exact in f64 and the
            // cast truncates (NaN → 0), which is `f32::round` here without the libm call.
            p[k] = ((c[k].clamp(0.0, 1.0) * 255.0) as f64 + 0.5) as i32 as u8;
        }
        p[3] = 255;
        mask[i] = true;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::{PotSpec, revolve};
    use std::f64::consts::{FRAC_PI_2, PI, TAU};
    use std::sync::Arc;

    fn cylinder(radius: f64, height: f64, around: usize, paint: crate::synth::Painter) -> Mesh {
        let spec = PotSpec {
            profile: vec![DVec2::new(0.0, radius), DVec2::new(height, radius)],
            around,
            rings_per_span: 4,
            base: true,
            texture_size: (512, 256),
        };
        revolve(&spec, paint)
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
}
