//! Stage 11: rasterise each fragment's decoration into its 2D outline.
//!
//! Rasterisation samples pixel centres. Each triangle edge is evaluated in one canonical
//! direction (from its lexicographically smaller end point, by position), so two triangles
//! sharing an edge compute exactly opposite values; a centre exactly on the edge goes to the
//! triangle on the edge's positive (left) side. This is the same as nudging every sample by an
//! infinitesimal fixed offset, so shared edges and vertices are covered exactly once: no
//! cracks, no double hits. Along a pixel row each edge's test passes on a prefix or a suffix of
//! the row (the edge value is monotone in the column, rounding included), so a triangle's
//! covered pixels on a row are one interval, found exactly by testing the columns next to
//! each edge's crossing (`RasterTri::span`); the pixels inside it are coloured without further
//! tests. Texel coordinates are affine in the pixel offset, set up once per triangle and
//! stepped (`texture_paint`): no per-pixel division or interpolation. Rows are processed in
//! parallel bands, each with the triangles binned to it; nothing is allocated per pixel.

use crate::develop::outline::{InsideTest, Outline};
use crate::develop::unroll::Fragment;
use crate::mesh::{Material, Mesh, Shade};
use crate::raster::paint::centre_range;
use crate::util::rounding::floor_i64;
#[cfg(doc)]
use crate::util::rounding::unit_to_byte;
use crate::util::rounding::unit_to_bytes as to_bytes;
use colour::{Colour, Paint, Resolved, Solid, Texels, Weights, texture_paint};
use glam::DVec2;
use rayon::prelude::*;
use std::hint::select_unpredictable;

/// Rows per parallel work item.
mod colour;

const BAND_ROWS: usize = 16;

/// A baked fragment raster: RGBA8, row 0 at the top (highest Y), transparent outside.
#[derive(Clone, Debug, PartialEq)]
pub struct Baked {
    /// Width, px.
    pub width: u32,
    /// Height, px.
    pub height: u32,
    /// RGBA8 pixels, row by row from the top, `4 · width · height` bytes.
    pub rgba: Vec<u8>,
    /// Plane position (model units, before layout) of the image's top-left corner.
    pub top_left: DVec2,
    /// Model units per pixel.
    pub px_size: f64,
}

impl Baked {
    /// Plane position (model units) of the centre of pixel `(col, row)`.
    pub fn pixel_centre(&self, col: u32, row: u32) -> DVec2 {
        pixel_centre(self.top_left, self.px_size, col as usize, row as usize)
    }

    /// The RGBA of pixel `(col, row)`, or None outside the image.
    pub fn pixel(&self, col: u32, row: u32) -> Option<[u8; 4]> {
        if col >= self.width || row >= self.height {
            return None;
        }
        let i = (row as usize * self.width as usize + col as usize) * 4;
        let p = self.rgba.get(i..i + 4)?;
        Some([p[0], p[1], p[2], p[3]])
    }
}

/// Bakes `fragment` at `px_size` model units per pixel: every pixel centre inside a triangle
/// of the fragment (and inside its outline) gets the surface colour there (bilinear texture
/// sampling through [`crate::mesh::Mesh::color_at`]); pixels outside are transparent.
///
/// The image covers the outline's bounds: `width = ⌈(max.x − min.x)/px_size⌉` (at least 1),
/// likewise `height`, with the top-left corner at `(min.x, max.y)`; pixel `(i, j)` samples
/// `(min.x + (i + ½)·px_size, max.y − (j + ½)·px_size)`. Colours are straight (not
/// premultiplied) alpha. A `px_size` that is not a positive number, or an outline with
/// non-finite bounds, gives an empty (0 × 0) image. Triangles whose vertices have no plane
/// position are skipped.
pub fn bake(fragment: &Fragment, px_size: f64) -> Baked {
    let (lo, hi) = fragment.outline.bounds();
    let top_left = DVec2::new(lo.x, hi.y);
    let empty = Baked {
        width: 0,
        height: 0,
        rgba: Vec::new(),
        top_left,
        px_size,
    };
    let extent = hi - lo;
    if !(px_size > 0.0 && px_size.is_finite() && extent.is_finite()) {
        return empty;
    }
    let width = (extent.x / px_size).ceil().clamp(1.0, u32::MAX as f64) as usize;
    let height = (extent.y / px_size).ceil().clamp(1.0, u32::MAX as f64) as usize;
    let Some(bytes) = width.checked_mul(height).and_then(|n| n.checked_mul(4)) else {
        return empty;
    };

    let mesh = &fragment.mesh;
    let plane = &fragment.plane;
    let inside = fragment.outline.inside_test();
    // Pass 1: every triangle's row range (in parallel; `(1, 0)`: none, also when no column
    // centre lies within its width, which drops most triangles smaller than a pixel that
    // cover none), then the triangle
    // indices binned per band in triangle order (a counting sort). Only 8 bytes per
    // triangle are kept: the triangles are set up for rasterising in the band loop, where
    // they are used.
    let bands = height.div_ceil(BAND_ROWS);
    let spans: Vec<(u32, u32)> = (0..mesh.triangles.len())
        .into_par_iter()
        .map(|t| {
            plane_corners(mesh, plane, t)
                .filter(|&verts| col_range(verts, top_left, px_size, width).is_some())
                .and_then(|verts| row_range(verts, top_left, px_size, height))
                .map_or((1, 0), |(r0, r1)| (r0 as u32, r1 as u32))
        })
        .collect();
    let band_of = |r: u32| r as usize / BAND_ROWS;
    let mut first = vec![0usize; bands + 1];
    for &(r0, r1) in &spans {
        if r0 <= r1 {
            for b in band_of(r0)..=band_of(r1) {
                first[b + 1] += 1;
            }
        }
    }
    for b in 0..bands {
        first[b + 1] += first[b];
    }
    let mut bins = vec![0u32; first[bands]];
    let mut fill_at = first.clone();
    for (t, &(r0, r1)) in spans.iter().enumerate() {
        if r0 <= r1 {
            for b in band_of(r0)..=band_of(r1) {
                bins[fill_at[b]] = t as u32;
                fill_at[b] += 1;
            }
        }
    }

    let mut rgba = vec![0u8; bytes];
    let ctx = Ctx {
        inside: &inside,
        within: Within::new(&inside),
        top_left,
        px_size,
        inv_px: 1.0 / px_size,
        width,
    };
    rgba.par_chunks_mut(BAND_ROWS * width * 4)
        .enumerate()
        .for_each(|(band, pixels)| {
            let first_row = band * BAND_ROWS;
            let last_row = (first_row + BAND_ROWS).min(height) - 1;
            for &t in &bins[first[band]..first[band + 1]] {
                let t = t as usize;
                let (r0, r1) = spans[t];
                let verts = plane_corners(mesh, plane, t);
                let ranges = verts.and_then(|verts| {
                    let cols = col_range(verts, top_left, px_size, width)?;
                    Some((verts, (r0 as usize, r1 as usize), cols))
                });
                if let Some((verts, rows, cols)) = ranges {
                    RasterTri::with_ranges(mesh, t, verts, rows, cols, top_left, ctx.inv_px)
                        .fill(&ctx, pixels, first_row, last_row);
                }
            }
        });

    Baked {
        width: width as u32,
        height: height as u32,
        rgba,
        top_left,
        px_size,
    }
}

/// The texture's own density on the pot: model units per texel, area-weighted median over
/// the triangles of `fragments` (None when there is no texture).
///
/// A triangle counts when its material has a texture and the mesh has texture coordinates;
/// its density is `√(A₃ / Aₜ)` with `A₃` its 3D area (model units²) and `Aₜ` its area in
/// texture space in texels² (uv area × width × height), weighted by `A₃`. Triangles with no
/// area in either space are ignored; None when none is left.
pub fn texel_size(fragments: &[Fragment]) -> Option<f64> {
    // Gathered in parallel, in the same order as a sequential pass (fragment by fragment,
    // triangle by triangle).
    let mut samples: Vec<(f64, f64)> = Vec::new();
    for fragment in fragments {
        let mesh = &fragment.mesh;
        if mesh.uvs.is_empty() {
            continue;
        }
        let part: Vec<(f64, f64)> = mesh
            .triangles
            .par_iter()
            .enumerate()
            .filter_map(|(t, tri)| {
                let tex = material_of(mesh, t).and_then(|m| m.texture.as_deref())?;
                let uv = tri.map(|v| mesh.uvs.get(v as usize).copied());
                let pos = tri.map(|v| mesh.positions.get(v as usize).copied());
                let (Some(a), Some(b), Some(c)) = (uv[0], uv[1], uv[2]) else {
                    return None;
                };
                let (Some(p), Some(q), Some(r)) = (pos[0], pos[1], pos[2]) else {
                    return None;
                };
                let texels =
                    0.5 * (b - a).perp_dot(c - a).abs() * tex.width as f64 * tex.height as f64;
                let area = 0.5 * (q - p).cross(r - p).length();
                let size = (area / texels).sqrt();
                (area > 0.0 && texels > 0.0 && size.is_finite()).then_some((size, area))
            })
            .collect();
        samples.extend(part);
    }
    weighted_median(&samples)
}

/// The value at which the cumulative weight reaches half the total (`(value, weight)` pairs).
fn weighted_median(samples: &[(f64, f64)]) -> Option<f64> {
    // In the order of a stable sort by value (ties keep their order, so the sums keep their
    // rounding): the indices sorted unstably by (value, index), which is that order.
    let mut order: Vec<u32> = (0..samples.len() as u32).collect();
    order.par_sort_unstable_by(|&a, &b| {
        samples[a as usize]
            .0
            .total_cmp(&samples[b as usize].0)
            .then(a.cmp(&b))
    });
    let total: f64 = samples.iter().map(|s| s.1).sum();
    let mut acc = 0.0;
    for &i in &order {
        let (value, weight) = samples[i as usize];
        acc += weight;
        if acc >= 0.5 * total {
            return Some(value);
        }
    }
    order.last().map(|&i| samples[i as usize].0)
}

/// The material [`Mesh::shade`] uses for triangle `t` (None: the default grey).
fn material_of(mesh: &Mesh, t: usize) -> Option<&Material> {
    let m = mesh.tri_material.get(t).copied().unwrap_or(0) as usize;
    mesh.materials.get(m)
}

fn pixel_centre(top_left: DVec2, px_size: f64, col: usize, row: usize) -> DVec2 {
    DVec2::new(
        top_left.x + (col as f64 + 0.5) * px_size,
        top_left.y - (row as f64 + 0.5) * px_size,
    )
}

/// A quick test of whether a triangle lies wholly inside the outline (conservative: false
/// when unsure), set up once per bake. Only squared distances and products: no square root
/// or division per triangle.
///
/// Rectangles are convex: the three corners inside suffice. A sector `ρ_min ≤ |p − apex| ≤
/// ρ_max` within the wedge `along ≥ |p − apex|·cos(θ/2)` needs
/// - every corner within the outer disc, `r² ≤ ρ_max²` (a disc is convex);
/// - with a hole, the apex outside the triangle and every edge `ab` clear of the inner disc:
///   along the edge `|p − apex|² = (1 − t)·r_a² + t·r_b² − t(1 − t)·|ab|²`, so its closest
///   approach is at least `min(r_a², r_b²) − |ab|²/4`, which must be `≥ ρ_min²`;
/// - short of a full turn, a convex wedge (`θ ≤ π`, so `cos(θ/2) ≥ 0`) with every corner in
///   it: `along ≥ 0` and `along² ≥ r²·cos²(θ/2)`.
///
/// Each condition is the outline's own test ([`InsideTest::contains`]) without its 10⁻¹²
/// slack, or stricter, so a triangle it passes has every point inside.
#[derive(Clone, Copy)]
enum Within<'a> {
    Rect(&'a InsideTest),
    Sector {
        apex: DVec2,
        rho_max2: f64,
        /// `ρ_min²`, or None without a hole.
        hole2: Option<f64>,
        /// None for a full turn; else `(apex_above, cos²(θ/2))`, or the triangle is never
        /// surely inside (`wedge_convex` false).
        wedge: Option<(bool, f64)>,
        wedge_convex: bool,
    },
}

impl<'a> Within<'a> {
    fn new(inside: &'a InsideTest) -> Within<'a> {
        match *inside.outline() {
            Outline::Rect { .. } => Within::Rect(inside),
            Outline::Sector {
                apex,
                rho_min,
                rho_max,
                theta,
                apex_above,
            } => {
                let full_turn = crate::develop::outline::is_full_turn(theta);
                let cos_half = (0.5 * theta).cos();
                Within::Sector {
                    apex,
                    rho_max2: rho_max * rho_max,
                    hole2: (rho_min > 0.0).then_some(rho_min * rho_min),
                    wedge: (!full_turn).then_some((apex_above, cos_half * cos_half)),
                    wedge_convex: full_turn || theta <= std::f64::consts::PI,
                }
            }
        }
    }

    /// Is the triangle `verts` surely inside?
    fn triangle(&self, verts: [DVec2; 3]) -> bool {
        match *self {
            Within::Rect(inside) => verts.iter().all(|v| inside.contains(*v)),
            Within::Sector {
                apex,
                rho_max2,
                hole2,
                wedge,
                wedge_convex,
            } => {
                let d = verts.map(|v| v - apex);
                let r2 = d.map(|v| v.length_squared());
                if !wedge_convex || !r2.iter().all(|&r| r <= rho_max2) {
                    return false;
                }
                if let Some(hole2) = hole2 {
                    // The apex strictly outside: the corner cross products have both signs.
                    let (mut pos, mut neg) = (false, false);
                    for k in 0..3 {
                        let side = (verts[(k + 1) % 3] - verts[k]).perp_dot(apex - verts[k]);
                        pos |= side > 0.0;
                        neg |= side < 0.0;
                    }
                    let clear = (0..3).all(|k| {
                        let j = (k + 1) % 3;
                        let ab2 = (verts[j] - verts[k]).length_squared();
                        r2[k].min(r2[j]) - 0.25 * ab2 >= hole2
                    });
                    if !(pos && neg && clear) {
                        return false;
                    }
                }
                match wedge {
                    None => true,
                    Some((apex_above, cos2)) => (0..3).all(|k| {
                        let along = if apex_above { -d[k].y } else { d[k].y };
                        along >= 0.0 && along * along >= r2[k] * cos2
                    }),
                }
            }
        }
    }
}

/// [`Within::triangle`] for one triangle.
#[cfg(test)]
fn triangle_within(inside: &InsideTest, verts: [DVec2; 3]) -> bool {
    Within::new(inside).triangle(verts)
}

/// The plane positions of triangle `t`'s corners, or None when one is missing or the
/// triangle has no (finite) area in the plane.
fn plane_corners(mesh: &Mesh, plane: &[DVec2], t: usize) -> Option<[DVec2; 3]> {
    let corners = mesh.triangles.get(t)?.map(|v| v as usize);
    let verts = [
        *plane.get(corners[0])?,
        *plane.get(corners[1])?,
        *plane.get(corners[2])?,
    ];
    let area2 = (verts[1] - verts[0]).perp_dot(verts[2] - verts[0]);
    (area2 != 0.0 && area2.is_finite()).then_some(verts)
}

/// Slack of the row and column ranges, pixels: a row is tested when its centre is within
/// this distance of the triangle's height range (a column likewise for its width). Only rows
/// whose centre `y` lies in `[y_min, y_max]` can be covered (on any other row no edge spans
/// `y`); the slack is far above the rounding of the range arithmetic (about 10⁻¹³ px on a
/// raster of some thousand pixels) and far below a pixel, so a triangle smaller than a pixel
/// is binned and set up only where a row's centre line crosses it.
const RANGE_SLACK_PX: f64 = 1e-6;

/// The inclusive pixel rows whose centre may lie within the triangle's height range: row
/// `r`'s centre `y_r = top.y − (r + ½)·px` within [`RANGE_SLACK_PX`] pixels of
/// `[y_min, y_max]`, i.e. `⌈(top.y − y_max)/px − ½ − s⌉ ≤ r ≤ ⌊(top.y − y_min)/px − ½ + s⌋`,
/// clamped to the image's `height` rows; None when none is left.
fn row_range(
    verts: [DVec2; 3],
    top_left: DVec2,
    px_size: f64,
    height: usize,
) -> Option<(usize, usize)> {
    let y_min = verts[0].y.min(verts[1].y).min(verts[2].y);
    let y_max = verts[0].y.max(verts[1].y).max(verts[2].y);
    centre_range(
        (top_left.y - y_max) / px_size,
        (top_left.y - y_min) / px_size,
        height,
        RANGE_SLACK_PX,
    )
}

/// The inclusive pixel columns whose centre may lie within the triangle's width range:
/// column `c`'s centre `x_c = top.x + (c + ½)·px` within [`RANGE_SLACK_PX`] pixels of
/// `[x_min, x_max]` (as for [`row_range`]), clamped to the image's `width` columns; None
/// when none is left.
fn col_range(
    verts: [DVec2; 3],
    top_left: DVec2,
    px_size: f64,
    width: usize,
) -> Option<(usize, usize)> {
    let x_min = verts[0].x.min(verts[1].x).min(verts[2].x);
    let x_max = verts[0].x.max(verts[1].x).max(verts[2].x);
    centre_range(
        (x_min - top_left.x) / px_size,
        (x_max - top_left.x) / px_size,
        width,
        RANGE_SLACK_PX,
    )
}

/// Triangles at most this many columns wide have their row spans found by testing every
/// column of their width ([`RasterTri::span`]); wider ones search from the edge crossings.
const SCAN_COLS: usize = 12;

/// What every band needs to fill pixels.
struct Ctx<'a> {
    inside: &'a InsideTest,
    within: Within<'a>,
    top_left: DVec2,
    px_size: f64,
    /// `1 / px_size`, for estimates.
    inv_px: f64,
    width: usize,
}

impl Ctx<'_> {
    /// The `x` of column `col`'s pixel centres ([`pixel_centre`]'s expression).
    #[inline(always)]
    fn x(&self, col: usize) -> f64 {
        self.top_left.x + (col as f64 + 0.5) * self.px_size
    }
}

/// Which columns of a row an edge's inside test passes. The edge value
/// `E = row_term − dir.y·(x − from.x)` is computed with monotone operations only (each
/// correctly rounded step is monotone in its argument), and `x` grows with the column, so
/// along a row `E` is monotone in the column as computed, bits included: the test passes on
/// a prefix of the row (`Upper`), a suffix (`Lower`) or all or none of it (`Flat`,
/// `dir.y = 0`, where `E = row_term` whatever `x`).
#[derive(Clone, Copy, PartialEq)]
enum Bound {
    /// The test passes up to a last column.
    Upper,
    /// The test passes from a first column on.
    Lower,
    /// The test passes everywhere or nowhere on the row.
    Flat,
}

/// One edge in canonical direction `from → from + dir` (lexicographically increasing).
/// `E(p) = dir × (p − from)`; the triangle lies on side `side` (±1) of it.
#[derive(Clone, Copy)]
struct Edge {
    from: DVec2,
    dir: DVec2,
    side: f64,
    bound: Bound,
    /// The column where `E = 0` on a row, estimated (only a starting point for the exact
    /// search, see [`RasterTri::span`]): `cross_at + row_term·cross_per`, from
    /// `x = from.x + row_term/dir.y` and column `(x − top.x)/px − ½`.
    cross_at: f64,
    cross_per: f64,
}

impl Edge {
    /// Edge `p → q` of a triangle with orientation `orientation` (±1), in a raster with
    /// top-left corner `top_left` and `inv_px` pixels per model unit.
    /// The crossing estimate is set up only when `estimate` (else 0).
    fn new(
        p: DVec2,
        q: DVec2,
        orientation: f64,
        top_left: DVec2,
        inv_px: f64,
        estimate: bool,
    ) -> Edge {
        let forward = (p.x, p.y) < (q.x, q.y);
        let (from, to) = if forward { (p, q) } else { (q, p) };
        let dir = to - from;
        let side = if forward { orientation } else { -orientation };
        // E falls along the row when dir.y > 0; the inside is E ≥ 0 for side > 0, E < 0 else.
        let bound = if dir.y == 0.0 {
            Bound::Flat
        } else if (dir.y > 0.0) == (side > 0.0) {
            Bound::Upper
        } else {
            Bound::Lower
        };
        let (cross_at, cross_per) = if estimate {
            ((from.x - top_left.x) * inv_px - 0.5, inv_px / dir.y)
        } else {
            (0.0, 0.0)
        };
        Edge {
            from,
            dir,
            side,
            bound,
            cross_at,
            cross_per,
        }
    }

    /// The part of `E(p)` that depends on the row only.
    fn row_term(&self, y: f64) -> f64 {
        self.dir.x * (y - self.from.y)
    }

    /// `E(p)` for the row with `row_term`, at `x`.
    #[inline(always)]
    fn value(&self, row_term: f64, x: f64) -> f64 {
        row_term - self.dir.y * (x - self.from.x)
    }

    /// Is `p` inside (ties on the edge go to the triangle on the positive side)?
    #[inline(always)]
    fn inside(&self, row_term: f64, x: f64) -> bool {
        let e = self.value(row_term, x);
        // Both tests, the side picking one (no branch; NaN is outside either way).
        let positive = self.side > 0.0;
        (positive & (e >= 0.0)) | (!positive & (e < 0.0))
    }

    /// `E(p)` signed so the triangle's inside is positive, or None when `p` is outside
    /// ([`Edge::inside`]).
    #[inline(always)]
    fn weight(&self, row_term: f64, x: f64) -> Option<f64> {
        self.inside(row_term, x)
            .then_some(self.side * self.value(row_term, x))
    }
}

/// A triangle ready to rasterise.
struct RasterTri<'a> {
    verts: [DVec2; 3],
    /// Edge `k` is opposite vertex `k`.
    edges: [Edge; 3],
    /// Inclusive pixel row range (clamped to the image).
    rows: (usize, usize),
    /// Inclusive pixel column range ([`col_range`]).
    cols: (usize, usize),
    /// The mesh and the triangle's index: its colouring and whether it lies wholly inside
    /// the outline are worked out at its first covered pixel (most triangles of a fine mesh
    /// cover none).
    mesh: &'a Mesh,
    t: usize,
}

impl<'a> RasterTri<'a> {
    /// Triangle `t` set up from scratch (the tests' brute-force references).
    #[cfg(test)]
    fn new(
        mesh: &'a Mesh,
        plane: &[DVec2],
        t: usize,
        top_left: DVec2,
        px_size: f64,
        height: usize,
    ) -> Option<RasterTri<'a>> {
        let verts = plane_corners(mesh, plane, t)?;
        let rows = row_range(verts, top_left, px_size, height)?;
        // Wide enough for every column to be tested.
        let cols = (0, usize::MAX >> 2);
        Some(RasterTri::with_ranges(
            mesh,
            t,
            verts,
            rows,
            cols,
            top_left,
            1.0 / px_size,
        ))
    }

    /// The triangle `t` with plane corners `verts` ([`plane_corners`]) on pixel rows `rows`
    /// ([`row_range`]) and columns `cols` ([`col_range`]).
    fn with_ranges(
        mesh: &'a Mesh,
        t: usize,
        verts: [DVec2; 3],
        rows: (usize, usize),
        cols: (usize, usize),
        top_left: DVec2,
        inv_px: f64,
    ) -> RasterTri<'a> {
        let area2 = (verts[1] - verts[0]).perp_dot(verts[2] - verts[0]);
        let orientation = area2.signum();
        let estimate = cols.1 - cols.0 >= SCAN_COLS;
        let edge = |p, q| Edge::new(p, q, orientation, top_left, inv_px, estimate);
        let edges = [
            edge(verts[1], verts[2]),
            edge(verts[2], verts[0]),
            edge(verts[0], verts[1]),
        ];
        RasterTri {
            verts,
            edges,
            rows,
            cols,
            mesh,
            t,
        }
    }

    /// The columns `lo..=hi` of the row with edge row terms `terms` whose centre passes all
    /// three edge tests, or None. Exact: each edge's tests pass on a prefix, a suffix, or all
    /// or none of the row ([`Bound`]), so the covered columns are one interval, and each of
    /// its ends is found by testing columns next to the edge's estimated crossing
    /// ([`Edge::cross_at`]) and stepping while the tests say so (one or two tests an edge:
    /// the estimate is off by far less than a pixel). The tests are [`Edge::inside`] itself,
    /// so this is the set of centres a test of every column would give.
    #[inline(always)]
    fn span(&self, ctx: &Ctx, terms: [f64; 3]) -> Option<(usize, usize)> {
        let (c0, c1) = (self.cols.0, self.cols.1.min(ctx.width - 1));
        if c1 < c0 + SCAN_COLS {
            // A narrow triangle: every column tested, without branches (where a row's span
            // starts and ends is a coin toss for a branch); the passing columns are an
            // interval, so the first and the last are its ends.
            let [e0, e1, e2] = self.edges;
            let (mut lo, mut hi) = (usize::MAX, 0);
            for c in c0..=c1 {
                let x = ctx.x(c);
                let pass = e0.inside(terms[0], x) & e1.inside(terms[1], x) & e2.inside(terms[2], x);
                lo = select_unpredictable(pass & (lo == usize::MAX), c, lo);
                hi = select_unpredictable(pass, c, hi);
            }
            return (lo != usize::MAX).then_some((lo, hi));
        }
        let (mut lo, mut hi) = (c0 as i64, c1 as i64);
        // The clamp keeps the estimate (finite, or NaN for an edge of denormal height, which
        // casts to 0) in range for the integer rounding; the search corrects it either way.
        let limit = (lo as f64 - 2.0, hi as f64 + 1.0);
        for (edge, &term) in self.edges.iter().zip(&terms) {
            let inside = |c: i64| edge.inside(term, ctx.x(c as usize));
            let guess =
                || floor_i64((edge.cross_at + term * edge.cross_per).clamp(limit.0, limit.1));
            match edge.bound {
                Bound::Flat => {
                    if !inside(lo) {
                        return None;
                    }
                }
                Bound::Upper => {
                    // The last passing column in lo..=hi (lo − 1: none).
                    let mut c = guess().clamp(lo - 1, hi);
                    while c < hi && inside(c + 1) {
                        c += 1;
                    }
                    while c >= lo && !inside(c) {
                        c -= 1;
                    }
                    if c < lo {
                        return None;
                    }
                    hi = c;
                }
                Bound::Lower => {
                    // The first passing column in lo..=hi (hi + 1: none).
                    let mut c = (guess() + 1).clamp(lo, hi + 1);
                    while c > lo && inside(c - 1) {
                        c -= 1;
                    }
                    while c <= hi && !inside(c) {
                        c += 1;
                    }
                    if c > hi {
                        return None;
                    }
                    lo = c;
                }
            }
        }
        Some((lo as usize, hi as usize))
    }

    /// Fills this triangle's pixels within rows `first_row..=last_row`, `pixels` holding
    /// exactly those rows.
    fn fill(&self, ctx: &Ctx, pixels: &mut [u8], first_row: usize, last_row: usize) {
        let rows = (self.rows.0.max(first_row), self.rows.1.min(last_row));
        if rows.0 > rows.1 {
            return;
        }
        // Resolved at the first covered pixel.
        let mut resolved: Option<Resolved> = None;
        let row_bytes = ctx.width * 4;
        for row in rows.0..=rows.1 {
            let y = ctx.top_left.y - (row as f64 + 0.5) * ctx.px_size;
            let terms = self.edges.map(|e| e.row_term(y));
            let Some((lo, hi)) = self.span(ctx, terms) else {
                continue;
            };
            if resolved.is_none() {
                // No colouring (an attribute out of range): nothing is drawn.
                let Some(r) = self.resolve(ctx, lo, row) else {
                    return;
                };
                resolved = Some(r);
            }
            let Some(r) = &resolved else {
                return;
            };
            let start = (row - first_row) * row_bytes;
            let Some(line) = pixels.get_mut(start + lo * 4..start + (hi + 1) * 4) else {
                continue;
            };
            let span = Span {
                ctx,
                y,
                lo,
                clip: !r.within,
            };
            match &r.paint {
                Paint::Texture { texture, map, base } => {
                    let (fx, fy) = map.row(row as f64 - r.origin.1);
                    let kx0 = lo as f64 - r.origin.0;
                    let texels = Texels {
                        texture,
                        fx,
                        fy,
                        base: *base,
                    };
                    span.paint(line, kx0, &texels);
                }
                Paint::Solid(bytes) => span.paint(line, 0.0, &Solid(*bytes)),
                Paint::Weights(shade) => {
                    let weights = Weights {
                        ctx,
                        edges: &self.edges,
                        terms,
                        shade,
                    };
                    span.paint(line, 0.0, &weights);
                }
            }
        }
    }

    /// The colouring of this triangle and whether it lies wholly inside the outline, worked
    /// out at its first covered pixel `(col, row)` (None: [`Mesh::shade`] has none).
    fn resolve(&self, ctx: &Ctx, col: usize, row: usize) -> Option<Resolved<'a>> {
        let shade = self.mesh.shade(self.t)?;
        let origin = (col as f64, row as f64);
        let paint = match shade {
            Shade::Texture { texture, uv, base } => texture_paint(
                self.verts,
                texture,
                uv,
                base,
                ctx,
                pixel_centre(ctx.top_left, ctx.px_size, col, row),
            ),
            Shade::Flat(c) => Paint::Solid(to_bytes(c)),
            vertex @ Shade::Vertex(_) => Paint::Weights(vertex),
        };
        Some(Resolved {
            within: ctx.within.triangle(self.verts),
            paint,
            origin,
        })
    }
}

/// One covered run of a row, columns `lo..`, at height `y`.
struct Span<'c, 'a> {
    ctx: &'c Ctx<'a>,
    y: f64,
    lo: usize,
    /// Test every centre against the outline (the triangle is not surely inside it).
    clip: bool,
}

impl Span<'_, '_> {
    /// Writes `colour.at(col, kx)` (None: leave the pixel) into the pixels of `line`, the
    /// run's bytes, `kx` stepping by 1 from `kx0`; pixels outside the outline are left when
    /// clipping. The clipping branch is taken out of the loop.
    #[inline(always)]
    fn paint(&self, line: &mut [u8], kx0: f64, colour: &impl Colour) {
        if self.clip {
            self.run::<true>(line, kx0, colour);
        } else {
            self.run::<false>(line, kx0, colour);
        }
    }

    #[inline(always)]
    fn run<const CLIP: bool>(&self, line: &mut [u8], kx0: f64, colour: &impl Colour) {
        // `kf` steps through the integers exactly: `kx0 + k` at the k-th pixel.
        let mut kf = kx0;
        for (k, out) in line.chunks_exact_mut(4).enumerate() {
            let (col, kx) = (self.lo + k, kf);
            kf += 1.0;
            if CLIP
                && !self
                    .ctx
                    .inside
                    .contains(DVec2::new(self.ctx.x(col), self.y))
            {
                continue;
            }
            if let Some(c) = colour.at(col, kx) {
                out.copy_from_slice(&c);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::develop::frustum::Frustum;
    use crate::mesh::Texture;
    use glam::DVec3;
    use std::f64::consts::TAU;
    use std::sync::Arc;

    const RED: [u8; 4] = [255, 0, 0, 255];
    const BLUE: [u8; 4] = [0, 0, 255, 255];

    fn texture(width: u32, height: u32, texels: &[[u8; 4]]) -> Arc<Texture> {
        Arc::new(Texture {
            width,
            height,
            rgba: texels.concat(),
            source: "test".into(),
        })
    }

    fn fragment(mesh: Mesh, plane: Vec<DVec2>, outline: Outline) -> Fragment {
        Fragment {
            index: 0,
            frustum: Frustum {
                bottom: DVec2::new(0.0, 1.0),
                top: DVec2::new(1.0, 1.0),
            },
            map: Default::default(),
            mesh,
            plane,
            outline,
            distortion: Default::default(),
            at_axis: Default::default(),
        }
    }

    fn rect(w: f64, h: f64) -> Outline {
        Outline::Rect {
            min: DVec2::ZERO,
            max: DVec2::new(w, h),
        }
    }

    /// A flat `w × h` quad in the x–z plane, two triangles sharing the diagonal (0,0)–(w,h),
    /// uv spanning the texture (v down), plane = (x, z).
    fn quad(w: f64, h: f64, materials: Vec<Material>) -> (Mesh, Vec<DVec2>) {
        let plane = vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(w, 0.0),
            DVec2::new(w, h),
            DVec2::new(0.0, h),
        ];
        let mesh = Mesh {
            positions: plane.iter().map(|p| DVec3::new(p.x, 0.0, p.y)).collect(),
            uvs: plane
                .iter()
                .map(|p| DVec2::new(p.x / w, 1.0 - p.y / h))
                .collect(),
            triangles: vec![[0, 1, 2], [0, 2, 3]],
            tri_material: vec![0, materials.len().saturating_sub(1) as u32],
            materials: Arc::new(materials),
            ..Mesh::default()
        };
        (mesh, plane)
    }

    fn textured(tex: Arc<Texture>) -> Material {
        Material {
            name: "tex".into(),
            base_color: [1.0; 4],
            texture: Some(tex),
        }
    }

    fn flat(c: [f32; 4]) -> Material {
        Material {
            name: "flat".into(),
            base_color: c,
            texture: None,
        }
    }

    fn px(b: &Baked, col: u32, row: u32) -> [u8; 4] {
        b.pixel(col, row).unwrap_or([1, 2, 3, 4])
    }

    #[test]
    fn texel_centres_give_texel_colours_unmirrored() {
        // 4 × 2 texels, all different; the quad maps one texel onto one pixel.
        let texels: Vec<[u8; 4]> = (0..8u8).map(|k| [k * 30, 200 - k * 20, k, 255]).collect();
        let (mesh, plane) = quad(4.0, 2.0, vec![textured(texture(4, 2, &texels))]);
        let b = bake(&fragment(mesh, plane, rect(4.0, 2.0)), 1.0);
        assert_eq!(
            (b.width, b.height, b.top_left),
            (4, 2, DVec2::new(0.0, 2.0))
        );
        for row in 0..2 {
            for col in 0..4 {
                // Row 0 is the top (max Y) = texture row 0 (v = 0); X grows with u.
                assert_eq!(px(&b, col, row), texels[(row * 4 + col) as usize]);
            }
        }
        assert_eq!(b.pixel_centre(3, 0), DVec2::new(3.5, 1.5));
    }

    #[test]
    fn bilinear_blends_between_the_two_colours() {
        let (mesh, plane) = quad(2.0, 1.0, vec![textured(texture(2, 1, &[RED, BLUE]))]);
        let f = fragment(mesh, plane, rect(2.0, 1.0));
        let b = bake(&f, 1.0);
        assert_eq!((px(&b, 0, 0), px(&b, 1, 0)), (RED, BLUE));
        // At px 0.5, u = 0.125 + 0.25·i; red weight 1 − 2·(periodic distance to u = 0.25).
        let b = bake(&f, 0.5);
        assert_eq!((b.width, b.height), (4, 2));
        for row in 0..2 {
            for (col, red) in [0.75f64, 0.75, 0.25, 0.25].into_iter().enumerate() {
                let p = px(&b, col as u32, row);
                let want = (255.0 * red).round() as i32;
                assert!((p[0] as i32 - want).abs() <= 1, "{p:?} at {col}");
                assert!((p[2] as i32 - (255 - want)).abs() <= 1, "{p:?} at {col}");
                assert_eq!((p[1], p[3]), (0, 255));
            }
        }
    }

    #[test]
    fn transparent_outside_mesh_and_outline() {
        let (mesh, plane) = quad(2.0, 1.0, vec![flat([0.0, 1.0, 0.0, 1.0])]);
        // Outline larger than the mesh: pixels off the mesh stay clear.
        let outline = Outline::Rect {
            min: DVec2::new(-1.0, -1.0),
            max: DVec2::new(3.0, 2.0),
        };
        let b = bake(&fragment(mesh.clone(), plane.clone(), outline), 0.5);
        assert_eq!((b.width, b.height), (8, 6));
        for row in 0..b.height {
            for col in 0..b.width {
                let c = b.pixel_centre(col, row);
                let on_mesh = c.x > 0.0 && c.x < 2.0 && c.y > 0.0 && c.y < 1.0;
                let want = if on_mesh { [0, 255, 0, 255] } else { [0; 4] };
                assert_eq!(px(&b, col, row), want, "at {c}");
            }
        }
        // Outline smaller than the mesh (a disc): pixels outside it stay clear.
        let disc = Outline::Sector {
            apex: DVec2::new(1.0, 0.5),
            rho_min: 0.0,
            rho_max: 0.5,
            theta: TAU,
            apex_above: false,
        };
        let b = bake(&fragment(mesh, plane, disc), 0.05);
        assert_eq!((b.width, b.height), (20, 20));
        let mut opaque = 0;
        for row in 0..b.height {
            for col in 0..b.width {
                let inside = b.pixel_centre(col, row).distance(DVec2::new(1.0, 0.5)) <= 0.5;
                assert_eq!(px(&b, col, row)[3] == 255, inside);
                opaque += inside as usize;
            }
        }
        assert!((opaque as f64 - 400.0 * std::f64::consts::FRAC_PI_4).abs() < 12.0);
    }

    #[test]
    fn clipping_respects_hole_and_wide_wedge() {
        let apex = DVec2::new(1.0, 1.0);
        let outlines = [
            Outline::Sector {
                apex,
                rho_min: 0.4,
                rho_max: 0.9,
                theta: TAU,
                apex_above: true,
            },
            Outline::Sector {
                apex,
                rho_min: 0.3,
                rho_max: 0.9,
                theta: 4.5,
                apex_above: false,
            },
            Outline::Sector {
                apex,
                rho_min: 0.0,
                rho_max: 0.9,
                theta: 2.0,
                apex_above: true,
            },
        ];
        // One quad whose two big triangles cover every outline (and its hole) whole.
        let (mesh, plane) = quad(2.0, 2.0, vec![flat([1.0; 4])]);
        for o in outlines {
            let b = bake(&fragment(mesh.clone(), plane.clone(), o), 0.02);
            let mut opaque = 0usize;
            for row in 0..b.height {
                for col in 0..b.width {
                    let inside = o.contains(b.pixel_centre(col, row));
                    assert_eq!(px(&b, col, row)[3] == 255, inside, "{o:?}");
                    opaque += inside as usize;
                }
            }
            let area = opaque as f64 * 0.02 * 0.02;
            assert!((area - o.area()).abs() < 0.02 * o.area(), "{o:?}: {area}");
        }
        // Small triangles well inside skip the per-pixel test; ones crossing the hole don't.
        let ring = outlines[0];
        let inside = [
            DVec2::new(1.0, 0.3),
            DVec2::new(1.1, 0.3),
            DVec2::new(1.0, 0.4),
        ];
        assert!(triangle_within(&ring.inside_test(), inside));
        let across = [
            DVec2::new(0.3, 1.0),
            DVec2::new(1.7, 0.9),
            DVec2::new(1.7, 1.1),
        ];
        assert!(!triangle_within(&ring.inside_test(), across));
        let around = [
            DVec2::new(1.0, 1.5),
            DVec2::new(0.5, 0.6),
            DVec2::new(1.5, 0.6),
        ];
        assert!(!triangle_within(&ring.inside_test(), around));
    }

    #[test]
    fn shared_diagonal_has_no_holes_welded_or_not() {
        let materials = vec![flat([1.0, 0.0, 0.0, 1.0]), flat([0.0, 0.0, 1.0, 1.0])];
        let (mesh, plane) = quad(8.0, 8.0, materials);
        // Unwelded copy: the second triangle gets its own copies of the diagonal's ends.
        let mut loose = mesh.clone();
        loose
            .positions
            .extend([DVec3::ZERO, DVec3::new(8.0, 0.0, 8.0)]);
        loose
            .uvs
            .extend([DVec2::new(0.0, 1.0), DVec2::new(1.0, 0.0)]);
        loose.triangles[1] = [4, 5, 3];
        let mut loose_plane = plane.clone();
        loose_plane.extend([DVec2::ZERO, DVec2::new(8.0, 8.0)]);
        for (mesh, plane) in [(mesh, plane), (loose, loose_plane)] {
            let b = bake(&fragment(mesh, plane, rect(8.0, 8.0)), 0.5);
            assert_eq!((b.width, b.height), (16, 16));
            for row in 0..16 {
                for col in 0..16 {
                    // Centres with col + row = 15 lie exactly on the diagonal; they go to the
                    // triangle above it (the edge's left side), like the rest of that half.
                    let want = if col + row <= 15 { BLUE } else { RED };
                    assert_eq!(px(&b, col, row), want, "at {col},{row}");
                }
            }
        }
    }

    /// Every (triangle, pixel, edge weights) whose three edge tests (the rasteriser's own)
    /// pass at the pixel centre, by brute force: every pixel against every triangle, in mesh
    /// order.
    fn brute_force(
        f: &Fragment,
        px_size: f64,
        width: usize,
        height: usize,
        mut visit: impl FnMut(usize, usize, DVec2, DVec3),
    ) {
        let (lo, hi) = f.outline.bounds();
        let top_left = DVec2::new(lo.x, hi.y);
        for t in 0..f.mesh.triangles.len() {
            let Some(tri) = RasterTri::new(&f.mesh, &f.plane, t, top_left, px_size, height) else {
                continue;
            };
            for row in 0..height {
                let y = top_left.y - (row as f64 + 0.5) * px_size;
                let terms = tri.edges.map(|e| e.row_term(y));
                for col in 0..width {
                    let p = pixel_centre(top_left, px_size, col, row);
                    let w = [0, 1, 2].map(|k| tri.edges[k].weight(terms[k], p.x));
                    if let [Some(a), Some(b), Some(c)] = w {
                        visit(t, row * width + col, p, DVec3::new(a, b, c));
                    }
                }
            }
        }
    }

    /// How many triangles claim each pixel centre (through the rasteriser's own tests).
    fn claims(f: &Fragment, px_size: f64, width: usize, height: usize) -> Vec<u8> {
        let mut count = vec![0u8; width * height];
        brute_force(f, px_size, width, height, |_, i, _, _| count[i] += 1);
        count
    }

    /// A 10 × 10 grid over [0, 5]² (as plane positions and triangles), vertices jittered or
    /// exactly on pixel centres of `px_size` (computed as the rasteriser does), diagonals
    /// alternating and every other cell's triangles clockwise (orientation must not matter).
    fn jittered_grid(px_size: f64) -> (Vec<DVec2>, Vec<[u32; 3]>) {
        let n = 10;
        let top_left = DVec2::new(0.0, 5.0);
        let mut plane = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                let mut p = DVec2::new(i as f64 * 0.5, j as f64 * 0.5);
                if i > 0 && i < n && j > 0 && j < n {
                    p = if (i + j) % 3 == 0 {
                        pixel_centre(top_left, px_size, 4 * i, 40 - 4 * j)
                    } else {
                        p + 0.1 * DVec2::new((i as f64 * 7.3).sin(), (j as f64 * 3.1).cos())
                    };
                }
                plane.push(p);
            }
        }
        let mut triangles = Vec::new();
        for j in 0..n {
            for i in 0..n {
                let v = |a: usize, b: usize| ((j + b) * (n + 1) + i + a) as u32;
                if (i + j) % 2 == 0 {
                    triangles.push([v(0, 0), v(1, 0), v(1, 1)]);
                    triangles.push([v(0, 0), v(1, 1), v(0, 1)]);
                } else {
                    triangles.push([v(0, 0), v(0, 1), v(1, 0)]);
                    triangles.push([v(1, 0), v(0, 1), v(1, 1)]);
                }
            }
        }
        (plane, triangles)
    }

    #[test]
    fn jittered_grid_is_covered_exactly_once() {
        // A 10 × 10 grid over [0, 5]², vertices on pixel centres (px 0.125) or jittered,
        // diagonals alternating; every interior centre must be claimed by exactly one triangle.
        let px_size = 0.125;
        let (plane, triangles) = jittered_grid(px_size);
        let mesh = Mesh {
            positions: plane.iter().map(|p| DVec3::new(p.x, 0.0, p.y)).collect(),
            triangles,
            ..Mesh::default()
        };
        let f = fragment(mesh, plane, rect(5.0, 5.0));
        let count = claims(&f, px_size, 40, 40);
        assert!(count.iter().all(|&c| c == 1), "{count:?}");
        let b = bake(&f, px_size);
        assert!(b.rgba.chunks(4).all(|p| p[3] == 255));
    }

    /// A mesh over `[0, 5]²` from the jittered grid of `jittered_grid_is_covered_exactly_once`
    /// plus slivers and triangles reaching outside it (overlapping the grid), each triangle
    /// with its own flat colour (`colour_of`) and texture coordinates that wrap.
    fn mixed_mesh(px_size: f64) -> (Mesh, Vec<DVec2>) {
        let (mut plane, mut triangles) = jittered_grid(px_size);
        let extra = [
            // Slivers: nearly horizontal, nearly vertical, and one along a pixel row.
            [(0.1, 0.2), (4.9, 0.2000001), (4.9, 0.3)],
            [(2.2, 0.1), (2.2000003, 4.9), (2.3, 4.9)],
            [
                (0.3, 5.0 - 3.5 * px_size),
                (4.7, 5.0 - 3.5 * px_size),
                (2.5, 3.0),
            ],
            // Reaching out of the image on every side.
            [(-2.0, 2.5), (7.0, -1.0), (3.0, 8.0)],
            [(-1.0, 4.8), (1.0, 6.0), (1.5, 4.0)],
        ];
        for tri in extra {
            let base = plane.len() as u32;
            plane.extend(tri.map(|(x, y)| DVec2::new(x, y)));
            triangles.push([base, base + 1, base + 2]);
        }
        let count = triangles.len();
        let mesh = Mesh {
            positions: plane.iter().map(|p| DVec3::new(p.x, 0.0, p.y)).collect(),
            uvs: plane
                .iter()
                .map(|p| DVec2::new(0.43 * p.x - 0.3 + 0.05 * p.y, 0.31 * p.y - 0.2))
                .collect(),
            triangles,
            tri_material: (0..count as u32).collect(),
            materials: Arc::new((0..count).map(|t| flat(colour_of(t))).collect()),
            ..Mesh::default()
        };
        (mesh, plane)
    }

    /// Triangle `t`'s flat colour, exact in bytes: `[t, 255 − t, 7·t mod 256, 255] / 255`.
    fn colour_of(t: usize) -> [f32; 4] {
        let t = t as u32;
        [t % 256, 255 - t % 256, (7 * t) % 256, 255].map(|k| k as f32 / 255.0)
    }

    /// Per pixel, the last triangle (in mesh order, as the bake draws them) whose edge tests
    /// pass at the centre, when the centre is inside the outline, with its edge weights.
    fn owners(
        f: &Fragment,
        px_size: f64,
        width: usize,
        height: usize,
    ) -> Vec<Option<(usize, DVec3)>> {
        let mut owner = vec![None; width * height];
        brute_force(f, px_size, width, height, |t, i, p, w| {
            if f.outline.contains(p) {
                owner[i] = Some((t, w));
            }
        });
        owner
    }

    fn mixed_outlines() -> [Outline; 3] {
        [
            rect(5.0, 5.0),
            // Cuts the mesh: the image bounds clip it.
            Outline::Rect {
                min: DVec2::new(0.3, 0.4),
                max: DVec2::new(4.6, 4.1),
            },
            // Per-pixel outline tests on the triangles crossing the ring.
            Outline::Sector {
                apex: DVec2::new(2.5, 2.5),
                rho_min: 0.7,
                rho_max: 2.4,
                theta: TAU,
                apex_above: false,
            },
        ]
    }

    #[test]
    fn spans_paint_exactly_the_pixels_every_edge_test_gives() {
        // The row spans found by searching from each edge's crossing must be the centres a
        // test of every pixel gives, to the pixel and the triangle.
        for px_size in [0.125, 0.37, 0.05, 0.0173] {
            let (mesh, plane) = mixed_mesh(px_size);
            for o in mixed_outlines() {
                let f = fragment(mesh.clone(), plane.clone(), o);
                let b = bake(&f, px_size);
                let (w, h) = (b.width as usize, b.height as usize);
                let owner = owners(&f, px_size, w, h);
                let mut painted = 0;
                for (i, o) in owner.iter().enumerate() {
                    let want = o.map_or([0; 4], |(t, _)| to_bytes(colour_of(t)));
                    let got = px(&b, (i % w) as u32, (i / w) as u32);
                    assert_eq!(got, want, "px {px_size}, pixel {i}, {o:?}");
                    painted += o.is_some() as usize;
                }
                assert!(painted > w * h / 10, "{painted} of {}", w * h);
            }
        }
    }

    #[test]
    fn stepped_texel_coordinates_match_the_barycentric_colour() {
        // The texture paint steps texel coordinates; the colour from the normalised edge
        // weights through `Mesh::color_at` is the reference. Bilinear sampling is continuous,
        // so rounding-level differences of the coordinates change a byte by at most 1, and
        // only at the rare pixels where a value sits on a rounding boundary.
        let texels: Vec<[u8; 4]> = (0..35u32)
            .map(|k| {
                [
                    (k * 73 % 256) as u8,
                    (k * 151 % 256) as u8,
                    (k * 29 % 256) as u8,
                    200 + (k % 56) as u8,
                ]
            })
            .collect();
        let tex = texture(7, 5, &texels);
        let (mut total, mut differ) = (0usize, 0usize);
        for px_size in [0.125, 0.037] {
            let (mut mesh, plane) = mixed_mesh(px_size);
            mesh.tri_material.clear();
            mesh.materials = Arc::new(vec![Material {
                base_color: [1.0, 0.9, 0.8, 1.0],
                ..textured(tex.clone())
            }]);
            for o in mixed_outlines() {
                let f = fragment(mesh.clone(), plane.clone(), o);
                let b = bake(&f, px_size);
                let (w, h) = (b.width as usize, b.height as usize);
                for (i, o) in owners(&f, px_size, w, h).iter().enumerate() {
                    let got = px(&b, (i % w) as u32, (i / w) as u32);
                    let Some((t, weights)) = *o else {
                        assert_eq!(got, [0; 4]);
                        continue;
                    };
                    let sum = weights.x + weights.y + weights.z;
                    let want = to_bytes(f.mesh.color_at(t, weights / sum));
                    let most = (0..4).map(|k| got[k].abs_diff(want[k])).max().unwrap_or(0);
                    assert!(most <= 1, "pixel {i}: {got:?} vs {want:?}");
                    total += 1;
                    differ += (got != want) as usize;
                }
            }
        }
        assert!(
            total > 10_000 && differ * 1000 <= total,
            "{differ} of {total} differ"
        );
    }

    #[test]
    fn vertex_colours_are_the_normalised_edge_weights() {
        let (mut mesh, plane) = mixed_mesh(0.1);
        mesh.uvs.clear();
        mesh.colors = (0..mesh.positions.len())
            .map(|v| [(v % 7) as f32 / 6.0, (v % 5) as f32 / 4.0, 0.5, 1.0])
            .collect();
        for o in mixed_outlines() {
            let f = fragment(mesh.clone(), plane.clone(), o);
            let b = bake(&f, 0.1);
            let (w, h) = (b.width as usize, b.height as usize);
            for (i, o) in owners(&f, 0.1, w, h).iter().enumerate() {
                let want = o.map_or([0; 4], |(t, wt)| {
                    to_bytes(f.mesh.color_at(t, wt / (wt.x + wt.y + wt.z)))
                });
                assert_eq!(px(&b, (i % w) as u32, (i / w) as u32), want, "pixel {i}");
            }
        }
    }

    #[test]
    fn bad_sizes_give_empty_images() {
        let (mesh, plane) = quad(2.0, 1.0, vec![]);
        let f = fragment(mesh, plane, rect(2.0, 1.0));
        for s in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let b = bake(&f, s);
            assert_eq!((b.width, b.height, b.rgba.len()), (0, 0, 0));
        }
        // No materials at all: the default grey, like color_at.
        let b = bake(&f, 1.0);
        assert_eq!(px(&b, 0, 0), [204, 204, 204, 255]);
    }

    #[test]
    fn texel_size_is_area_weighted_median() {
        // 4 × 2 model units over an 8 × 4 texture: 0.5 units per texel.
        let tex = texture(8, 4, &[RED; 32]);
        let (mesh, plane) = quad(4.0, 2.0, vec![textured(tex.clone())]);
        let big = fragment(mesh, plane, rect(4.0, 2.0));
        assert!((texel_size(std::slice::from_ref(&big)).unwrap_or(0.0) - 0.5).abs() < 1e-12);
        // A smaller fragment at 0.1 units per texel does not outweigh it...
        let (mesh, plane) = quad(0.8, 0.4, vec![textured(tex.clone())]);
        let small = fragment(mesh, plane, rect(0.8, 0.4));
        let both = [big.clone(), small];
        assert!((texel_size(&both).unwrap_or(0.0) - 0.5).abs() < 1e-12);
        // ...but a larger one does.
        let (mesh, plane) = quad(40.0, 20.0, vec![textured(tex)]);
        let huge = fragment(mesh, plane, rect(40.0, 20.0));
        assert!((texel_size(&[big, huge]).unwrap_or(0.0) - 5.0).abs() < 1e-12);
        // No texture: None.
        let (mesh, plane) = quad(4.0, 2.0, vec![flat([1.0; 4])]);
        assert_eq!(texel_size(&[fragment(mesh, plane, rect(4.0, 2.0))]), None);
        assert_eq!(texel_size(&[]), None);
    }

    /// The weighted median is the one a stable sort by value gives (ties in their order, the
    /// weights summed in that order), on values with many ties, of both signs and zeros.
    #[test]
    fn weighted_median_is_the_stable_sorts() {
        let reference = |samples: &[(f64, f64)]| {
            let mut s = samples.to_vec();
            s.sort_by(|a, b| a.0.total_cmp(&b.0));
            let total: f64 = s.iter().map(|s| s.1).sum();
            let mut acc = 0.0;
            for &(v, w) in &s {
                acc += w;
                if acc >= 0.5 * total {
                    return Some(v);
                }
            }
            s.last().map(|s| s.0)
        };
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for case in 0..300 {
            let n = (next() % 400) as usize;
            let samples: Vec<(f64, f64)> = (0..n)
                .map(|_| {
                    let v = match next() % 4 {
                        0 => (next() % 5) as f64 * 0.25,
                        1 => -((next() % 3) as f64),
                        2 => [0.0, -0.0][(next() % 2) as usize],
                        _ => (next() >> 11) as f64 * 1e-12,
                    };
                    (v, (next() % 1000) as f64 * 1e-3 + 1e-9)
                })
                .collect();
            let want = reference(&samples).map(f64::to_bits);
            assert_eq!(
                weighted_median(&samples).map(f64::to_bits),
                want,
                "case {case}"
            );
        }
    }

    /// Throughput figure, not a test: `cargo test --lib bake_throughput -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn bake_throughput() {
        let tex = texture(2, 2, &[RED, BLUE, BLUE, RED]);
        let (w, h) = (800.0, 300.0);
        let n = 200;
        let mut plane = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                plane.push(DVec2::new(w * i as f64 / n as f64, h * j as f64 / n as f64));
            }
        }
        let mut triangles = Vec::new();
        for j in 0..n {
            for i in 0..n {
                let v = |a: usize, b: usize| ((j + b) * (n + 1) + i + a) as u32;
                triangles.push([v(0, 0), v(1, 0), v(1, 1)]);
                triangles.push([v(0, 0), v(1, 1), v(0, 1)]);
            }
        }
        let mesh = Mesh {
            positions: plane.iter().map(|p| DVec3::new(p.x, 0.0, p.y)).collect(),
            uvs: plane
                .iter()
                .map(|p| DVec2::new(p.x / w, 1.0 - p.y / h))
                .collect(),
            triangles,
            materials: Arc::new(vec![textured(tex)]),
            ..Mesh::default()
        };
        let mut f = fragment(mesh, plane, rect(w, h));
        for label in ["textured", "flat"] {
            let start = std::time::Instant::now();
            let b = bake(&f, 0.1);
            let s = start.elapsed().as_secs_f64();
            let mp = (b.width as f64 * b.height as f64) / 1e6;
            eprintln!(
                "{label} {}×{}: {s:.2} s, {:.1} MP/s",
                b.width,
                b.height,
                mp / s
            );
            f.mesh.materials = Arc::new(vec![flat([0.5; 4])]);
        }
    }
}
