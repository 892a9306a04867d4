//! Stage 11: rasterise each fragment's decoration into its 2D outline.
//!
//! Rasterisation samples pixel centres. Each triangle edge is evaluated in one canonical
//! direction (from its lexicographically smaller end point, by position), so two triangles
//! sharing an edge compute exactly opposite values; a centre exactly on the edge goes to the
//! triangle on the edge's positive (left) side. This is the same as nudging every sample by an
//! infinitesimal fixed offset, so shared edges and vertices are covered exactly once: no
//! cracks, no double hits. Rows are processed in parallel bands, each with the triangles binned
//! to it; nothing is allocated per pixel.

use crate::mesh::{Material, Mesh, Shade};
use crate::outline::{InsideTest, Outline};
use crate::rounding::{ceil, floor, unit_to_byte};
use crate::unroll::Fragment;
use glam::{DVec2, DVec3};
use rayon::prelude::*;

/// Rows per parallel work item.
const BAND_ROWS: usize = 16;

/// A baked fragment raster: RGBA8, row 0 at the top (highest Y), transparent outside.
#[derive(Clone, Debug, PartialEq)]
pub struct Baked {
    pub width: u32,
    pub height: u32,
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
    // Pass 1: every triangle's band range (in parallel), then the triangle indices binned
    // per band in triangle order (a counting sort). Only 8 bytes per triangle are kept: the
    // triangles are set up for rasterising in the band loop, where they are used.
    let bands = height.div_ceil(BAND_ROWS);
    let spans: Vec<(u32, u32)> = (0..mesh.triangles.len())
        .into_par_iter()
        .map(|t| {
            plane_corners(mesh, plane, t)
                .and_then(|verts| row_range(verts, top_left, px_size, height))
                .map_or((1, 0), |(r0, r1)| {
                    ((r0 / BAND_ROWS) as u32, (r1 / BAND_ROWS) as u32)
                })
        })
        .collect();
    let mut first = vec![0usize; bands + 1];
    for &(b0, b1) in &spans {
        for b in b0..=b1 {
            first[b as usize + 1] += 1;
        }
    }
    for b in 0..bands {
        first[b + 1] += first[b];
    }
    let mut bins = vec![0u32; first[bands]];
    let mut fill_at = first.clone();
    for (t, &(b0, b1)) in spans.iter().enumerate() {
        for b in b0 as usize..=b1 as usize {
            bins[fill_at[b]] = t as u32;
            fill_at[b] += 1;
        }
    }
    drop(spans);

    let mut rgba = vec![0u8; bytes];
    let ctx = Ctx {
        inside: &inside,
        top_left,
        px_size,
        width,
    };
    rgba.par_chunks_mut(BAND_ROWS * width * 4)
        .enumerate()
        .for_each(|(band, pixels)| {
            let first_row = band * BAND_ROWS;
            let last_row = (first_row + BAND_ROWS).min(height) - 1;
            for &t in &bins[first[band]..first[band + 1]] {
                if let Some(tri) =
                    RasterTri::new(mesh, plane, t as usize, top_left, px_size, height)
                {
                    tri.fill(&ctx, pixels, first_row, last_row);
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
    weighted_median(&mut samples)
}

/// The value at which the cumulative weight reaches half the total (`(value, weight)` pairs).
fn weighted_median(samples: &mut [(f64, f64)]) -> Option<f64> {
    // Stable (like `sort_by`), so ties keep their order and the sums their rounding.
    samples.par_sort_by(|a, b| a.0.total_cmp(&b.0));
    let total: f64 = samples.iter().map(|s| s.1).sum();
    let mut acc = 0.0;
    for &(value, weight) in samples.iter() {
        acc += weight;
        if acc >= 0.5 * total {
            return Some(value);
        }
    }
    samples.last().map(|s| s.0)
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

/// Is the triangle `verts` surely inside `outline` (conservative: false when unsure)?
/// Rectangles and discs are convex; a sector also needs every edge to stay out of the inner
/// disc, and its wedge is convex only up to a half turn.
fn triangle_within(inside: &InsideTest, verts: [DVec2; 3]) -> bool {
    if !verts.iter().all(|v| inside.contains(*v)) {
        return false;
    }
    match *inside.outline() {
        Outline::Rect { .. } => true,
        Outline::Sector {
            apex,
            rho_min,
            theta,
            ..
        } => {
            let wedge_convex =
                theta <= std::f64::consts::PI || theta >= std::f64::consts::TAU - 1e-9;
            let clear_of_hole = (0..3).all(|k| {
                let (a, b) = (verts[k], verts[(k + 1) % 3]);
                let ab = b - a;
                let t = ((apex - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
                apex.distance(a + t * ab) >= rho_min
            });
            let signs = (0..3).map(|k| (verts[(k + 1) % 3] - verts[k]).perp_dot(apex - verts[k]));
            let (mut pos, mut neg) = (false, false);
            for d in signs {
                pos |= d > 0.0;
                neg |= d < 0.0;
            }
            let apex_outside = pos && neg;
            wedge_convex && clear_of_hole && (rho_min <= 0.0 || apex_outside)
        }
    }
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

/// Slack of the row range, pixels: a row is tested when its centre is within this distance
/// of the triangle's height range. Only rows whose centre `y` lies in `[y_min, y_max]` can
/// be covered (on any other row no edge spans `y`, see [`RasterTri::columns`]); the slack is
/// far above the rounding of the range arithmetic (about 10⁻¹³ px on a raster of some
/// thousand pixels) and far below a pixel, so a triangle smaller than a pixel is binned and
/// set up only where a row's centre line crosses it.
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
    let first = ceil((top_left.y - y_max) / px_size - 0.5 - RANGE_SLACK_PX);
    let last = floor((top_left.y - y_min) / px_size - 0.5 + RANGE_SLACK_PX);
    let max_row = height as f64 - 1.0;
    // Also None for NaN bounds (every comparison false).
    if !(last >= 0.0 && first <= max_row && first <= last) {
        return None;
    }
    Some((first.max(0.0) as usize, last.min(max_row) as usize))
}

/// What every band needs to fill pixels.
struct Ctx<'a> {
    inside: &'a InsideTest,
    top_left: DVec2,
    px_size: f64,
    width: usize,
}

/// One edge in canonical direction `from → from + dir` (lexicographically increasing).
/// `E(p) = dir × (p − from)`; the triangle lies on side `side` (±1) of it.
#[derive(Clone, Copy)]
struct Edge {
    from: DVec2,
    dir: DVec2,
    side: f64,
}

impl Edge {
    /// Edge `p → q` of a triangle with orientation `orientation` (±1).
    fn new(p: DVec2, q: DVec2, orientation: f64) -> Edge {
        let forward = (p.x, p.y) < (q.x, q.y);
        let (from, to) = if forward { (p, q) } else { (q, p) };
        Edge {
            from,
            dir: to - from,
            side: if forward { orientation } else { -orientation },
        }
    }

    /// The part of `E(p)` that depends on the row only.
    fn row_term(&self, y: f64) -> f64 {
        self.dir.x * (y - self.from.y)
    }

    /// `E(p)` signed so the triangle's inside is positive, or None when `p` is outside
    /// (ties on the edge go to the triangle on the positive side).
    fn weight(&self, row_term: f64, x: f64) -> Option<f64> {
        let e = row_term - self.dir.y * (x - self.from.x);
        let inside = if self.side > 0.0 { e >= 0.0 } else { e < 0.0 };
        inside.then_some(self.side * e)
    }
}

/// A triangle ready to rasterise.
struct RasterTri<'a> {
    verts: [DVec2; 3],
    /// Edge `k` is opposite vertex `k`.
    edges: [Edge; 3],
    /// Inclusive pixel row range (clamped to the image).
    rows: (usize, usize),
    /// The mesh and the triangle's index: its colouring and whether it lies wholly inside
    /// the outline are worked out at its first covered pixel (most triangles of a fine mesh
    /// cover none).
    mesh: &'a Mesh,
    t: usize,
}

impl<'a> RasterTri<'a> {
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
        let area2 = (verts[1] - verts[0]).perp_dot(verts[2] - verts[0]);
        let orientation = area2.signum();
        let edges = [
            Edge::new(verts[1], verts[2], orientation),
            Edge::new(verts[2], verts[0], orientation),
            Edge::new(verts[0], verts[1], orientation),
        ];
        Some(RasterTri {
            verts,
            edges,
            rows,
            mesh,
            t,
        })
    }

    /// Columns whose centre may lie in the triangle on the horizontal line `y` (inclusive,
    /// one pixel of slack each side: an edge test near a steep crossing is not the
    /// interpolated crossing to the last bit), or None.
    fn columns(&self, ctx: &Ctx, y: f64) -> Option<(usize, usize)> {
        let (mut x_min, mut x_max) = (f64::INFINITY, f64::NEG_INFINITY);
        for k in 0..3 {
            let (p, q) = (self.verts[k], self.verts[(k + 1) % 3]);
            let (lo, hi) = if p.y <= q.y { (p, q) } else { (q, p) };
            if y < lo.y || y > hi.y {
                continue;
            }
            let x = if hi.y > lo.y {
                lo.x + (y - lo.y) / (hi.y - lo.y) * (hi.x - lo.x)
            } else {
                x_min = x_min.min(lo.x.min(hi.x));
                lo.x.max(hi.x)
            };
            x_min = x_min.min(x);
            x_max = x_max.max(x);
        }
        if x_min > x_max {
            return None;
        }
        let first = floor((x_min - ctx.top_left.x) / ctx.px_size - 0.5) - 1.0;
        let last = ceil((x_max - ctx.top_left.x) / ctx.px_size - 0.5) + 1.0;
        let max_col = ctx.width as f64 - 1.0;
        if last < 0.0 || first > max_col {
            return None;
        }
        Some((first.max(0.0) as usize, last.min(max_col) as usize))
    }

    /// Fills this triangle's pixels within rows `first_row..=last_row`, `pixels` holding
    /// exactly those rows.
    fn fill(&self, ctx: &Ctx, pixels: &mut [u8], first_row: usize, last_row: usize) {
        let rows = (self.rows.0.max(first_row), self.rows.1.min(last_row));
        if rows.0 > rows.1 {
            return;
        }
        // (within the outline, colouring), resolved at the first covered pixel; None inside
        // when the triangle has no colouring (an attribute out of range): nothing is drawn.
        let mut resolved: Option<Option<(bool, Shade)>> = None;
        for row in rows.0..=rows.1 {
            let y = ctx.top_left.y - (row as f64 + 0.5) * ctx.px_size;
            let Some((c0, c1)) = self.columns(ctx, y) else {
                continue;
            };
            let terms = self.edges.map(|e| e.row_term(y));
            let line = (row - first_row) * ctx.width * 4;
            for col in c0..=c1 {
                // The centre's y is the row's (`pixel_centre`'s expression); the edges are
                // tested one after the other, most candidates failing the first or second.
                let x = ctx.top_left.x + (col as f64 + 0.5) * ctx.px_size;
                let Some(w0) = self.edges[0].weight(terms[0], x) else {
                    continue;
                };
                let Some(w1) = self.edges[1].weight(terms[1], x) else {
                    continue;
                };
                let Some(w2) = self.edges[2].weight(terms[2], x) else {
                    continue;
                };
                let p = DVec2::new(x, y);
                let sum = w0 + w1 + w2;
                if sum.is_nan() || sum <= 0.0 {
                    continue;
                }
                let Some((within, shade)) = *resolved.get_or_insert_with(|| {
                    let shade = self.mesh.shade(self.t)?;
                    Some((triangle_within(ctx.inside, self.verts), shade))
                }) else {
                    return;
                };
                if !within && !ctx.inside.contains(p) {
                    continue;
                }
                let colour = shade.at(DVec3::new(w0, w1, w2) / sum);
                let i = line + col * 4;
                for (byte, c) in pixels[i..i + 4].iter_mut().zip(colour) {
                    *byte = unit_to_byte(c);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frustum::Frustum;
    use crate::mesh::Texture;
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
            mesh,
            plane,
            outline,
            distortion: Default::default(),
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

    /// How many triangles claim each pixel centre (through the rasteriser's own tests).
    fn claims(f: &Fragment, px_size: f64, width: usize, height: usize) -> Vec<u8> {
        let (lo, hi) = f.outline.bounds();
        let top_left = DVec2::new(lo.x, hi.y);
        let mut count = vec![0u8; width * height];
        for t in 0..f.mesh.triangles.len() {
            let Some(tri) = RasterTri::new(&f.mesh, &f.plane, t, top_left, px_size, height) else {
                continue;
            };
            for row in 0..height {
                let y = top_left.y - (row as f64 + 0.5) * px_size;
                let terms = tri.edges.map(|e| e.row_term(y));
                for col in 0..width {
                    let p = pixel_centre(top_left, px_size, col, row);
                    if (0..3).all(|k| tri.edges[k].weight(terms[k], p.x).is_some()) {
                        count[row * width + col] += 1;
                    }
                }
            }
        }
        count
    }

    #[test]
    fn jittered_grid_is_covered_exactly_once() {
        // A 10 × 10 grid over [0, 5]², vertices on pixel centres (px 0.125) or jittered,
        // diagonals alternating; every interior centre must be claimed by exactly one triangle.
        let px_size = 0.125;
        let n = 10;
        let top_left = DVec2::new(0.0, 5.0);
        let mut plane = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                let mut p = DVec2::new(i as f64 * 0.5, j as f64 * 0.5);
                if i > 0 && i < n && j > 0 && j < n {
                    p = if (i + j) % 3 == 0 {
                        // Exactly a pixel centre, computed as the rasteriser does.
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
                    // Clockwise on purpose: orientation must not matter.
                    triangles.push([v(0, 0), v(0, 1), v(1, 0)]);
                    triangles.push([v(1, 0), v(0, 1), v(1, 1)]);
                }
            }
        }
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
