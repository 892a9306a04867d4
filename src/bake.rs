//! Stage 11: rasterise each fragment's decoration into its 2D outline.
//!
//! OWNER: layout/bake/drawing helper.
//!
//! Rasterisation samples pixel centres. Each triangle edge is evaluated in one canonical
//! direction (from its lexicographically smaller end point, by position), so two triangles
//! sharing an edge compute exactly opposite values; a centre exactly on the edge goes to the
//! triangle on the edge's positive (left) side. This is the same as nudging every sample by an
//! infinitesimal fixed offset, so shared edges and vertices are covered exactly once: no
//! cracks, no double hits. Rows are processed in parallel bands, each with the triangles binned
//! to it; nothing is allocated per pixel.

use crate::mesh::{Material, Mesh, Texture};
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
    if !(px_size > 0.0 && px_size.is_finite()) || !extent.is_finite() {
        return empty;
    }
    let width = (extent.x / px_size).ceil().clamp(1.0, u32::MAX as f64) as usize;
    let height = (extent.y / px_size).ceil().clamp(1.0, u32::MAX as f64) as usize;
    let Some(bytes) = width.checked_mul(height).and_then(|n| n.checked_mul(4)) else {
        return empty;
    };

    let mesh = &fragment.mesh;
    let tris: Vec<RasterTri> = (0..mesh.triangles.len())
        .into_par_iter()
        .filter_map(|t| RasterTri::new(mesh, &fragment.plane, t, top_left, px_size, height))
        .collect();
    let bands = height.div_ceil(BAND_ROWS);
    let mut bins: Vec<Vec<u32>> = vec![Vec::new(); bands];
    for (k, tri) in tris.iter().enumerate() {
        for bin in &mut bins[tri.rows.0 / BAND_ROWS..=tri.rows.1 / BAND_ROWS] {
            bin.push(k as u32);
        }
    }

    let mut rgba = vec![0u8; bytes];
    let ctx = Ctx {
        outline: &fragment.outline,
        top_left,
        px_size,
        width,
    };
    rgba.par_chunks_mut(BAND_ROWS * width * 4)
        .zip(bins.par_iter())
        .enumerate()
        .for_each(|(band, (pixels, bin))| {
            let first_row = band * BAND_ROWS;
            let last_row = (first_row + BAND_ROWS).min(height) - 1;
            for &k in bin {
                tris[k as usize].fill(&ctx, pixels, first_row, last_row);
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
    let mut samples: Vec<(f64, f64)> = Vec::new();
    for fragment in fragments {
        let mesh = &fragment.mesh;
        if mesh.uvs.is_empty() {
            continue;
        }
        for (t, tri) in mesh.triangles.iter().enumerate() {
            let Some(tex) = material_of(mesh, t).and_then(|m| m.texture.as_deref()) else {
                continue;
            };
            let uv = tri.map(|v| mesh.uvs.get(v as usize).copied());
            let pos = tri.map(|v| mesh.positions.get(v as usize).copied());
            let (Some(a), Some(b), Some(c)) = (uv[0], uv[1], uv[2]) else {
                continue;
            };
            let (Some(p), Some(q), Some(r)) = (pos[0], pos[1], pos[2]) else {
                continue;
            };
            let texels = 0.5 * (b - a).perp_dot(c - a).abs() * tex.width as f64 * tex.height as f64;
            let area = 0.5 * (q - p).cross(r - p).length();
            let size = (area / texels).sqrt();
            if area > 0.0 && texels > 0.0 && size.is_finite() {
                samples.push((size, area));
            }
        }
    }
    weighted_median(&mut samples)
}

/// The value at which the cumulative weight reaches half the total (`(value, weight)` pairs).
fn weighted_median(samples: &mut [(f64, f64)]) -> Option<f64> {
    samples.sort_by(|a, b| a.0.total_cmp(&b.0));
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

/// The material [`Mesh::color_at`] uses for triangle `t` (None: the default grey).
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

/// What every band needs to fill pixels.
struct Ctx<'a> {
    outline: &'a crate::outline::Outline,
    top_left: DVec2,
    px_size: f64,
    width: usize,
}

/// How a triangle is coloured: [`Mesh::color_at`] resolved once per triangle.
enum Shade<'a> {
    Texture {
        texture: &'a Texture,
        uv: [DVec2; 3],
        base: [f32; 4],
    },
    Vertex([[f32; 4]; 3]),
    Flat([f32; 4]),
}

impl Shade<'_> {
    fn new(mesh: &Mesh, t: usize, corners: [usize; 3]) -> Option<Shade<'_>> {
        let material = material_of(mesh, t);
        if let (Some(m), false) = (material, mesh.uvs.is_empty())
            && let Some(texture) = m.texture.as_deref()
        {
            let uv = [
                *mesh.uvs.get(corners[0])?,
                *mesh.uvs.get(corners[1])?,
                *mesh.uvs.get(corners[2])?,
            ];
            return Some(Shade::Texture {
                texture,
                uv,
                base: m.base_color,
            });
        }
        if !mesh.colors.is_empty() {
            return Some(Shade::Vertex([
                *mesh.colors.get(corners[0])?,
                *mesh.colors.get(corners[1])?,
                *mesh.colors.get(corners[2])?,
            ]));
        }
        Some(Shade::Flat(
            material.map_or(Material::default().base_color, |m| m.base_color),
        ))
    }

    /// The colour at barycentric coordinates `bary`, computed exactly as `Mesh::color_at`.
    fn at(&self, bary: DVec3) -> [f32; 4] {
        match self {
            Shade::Texture { texture, uv, base } => {
                let c = texture.sample_bilinear(uv[0] * bary.x + uv[1] * bary.y + uv[2] * bary.z);
                [
                    c[0] * base[0],
                    c[1] * base[1],
                    c[2] * base[2],
                    c[3] * base[3],
                ]
            }
            Shade::Vertex([a, b, c]) => {
                let mut out = [0.0f32; 4];
                for n in 0..4 {
                    out[n] = a[n] * bary.x as f32 + b[n] * bary.y as f32 + c[n] * bary.z as f32;
                }
                out
            }
            Shade::Flat(c) => *c,
        }
    }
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
    shade: Shade<'a>,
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
        let corners = mesh.triangles.get(t)?.map(|v| v as usize);
        let verts = [
            *plane.get(corners[0])?,
            *plane.get(corners[1])?,
            *plane.get(corners[2])?,
        ];
        let area2 = (verts[1] - verts[0]).perp_dot(verts[2] - verts[0]);
        if area2 == 0.0 || !area2.is_finite() {
            return None;
        }
        let orientation = area2.signum();
        let edges = [
            Edge::new(verts[1], verts[2], orientation),
            Edge::new(verts[2], verts[0], orientation),
            Edge::new(verts[0], verts[1], orientation),
        ];
        let y_min = verts[0].y.min(verts[1].y).min(verts[2].y);
        let y_max = verts[0].y.max(verts[1].y).max(verts[2].y);
        // Rows whose centre may lie within [y_min, y_max], one extra each side for safety.
        let first = ((top_left.y - y_max) / px_size - 0.5).floor() - 1.0;
        let last = ((top_left.y - y_min) / px_size - 0.5).ceil() + 1.0;
        let max_row = height as f64 - 1.0;
        if last < 0.0 || first > max_row {
            return None;
        }
        let rows = (first.max(0.0) as usize, last.min(max_row) as usize);
        Some(RasterTri {
            verts,
            edges,
            rows,
            shade: Shade::new(mesh, t, corners)?,
        })
    }

    /// Columns whose centre may lie in the triangle on the horizontal line `y` (inclusive,
    /// one pixel of slack each side), or None.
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
        let first = ((x_min - ctx.top_left.x) / ctx.px_size - 0.5).floor() - 1.0;
        let last = ((x_max - ctx.top_left.x) / ctx.px_size - 0.5).ceil() + 1.0;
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
        for row in rows.0..=rows.1 {
            let y = ctx.top_left.y - (row as f64 + 0.5) * ctx.px_size;
            let Some((c0, c1)) = self.columns(ctx, y) else {
                continue;
            };
            let terms = self.edges.map(|e| e.row_term(y));
            let line = (row - first_row) * ctx.width * 4;
            for col in c0..=c1 {
                let p = pixel_centre(ctx.top_left, ctx.px_size, col, row);
                let (Some(w0), Some(w1), Some(w2)) = (
                    self.edges[0].weight(terms[0], p.x),
                    self.edges[1].weight(terms[1], p.x),
                    self.edges[2].weight(terms[2], p.x),
                ) else {
                    continue;
                };
                let sum = w0 + w1 + w2;
                if !(sum > 0.0) || !ctx.outline.contains(p) {
                    continue;
                }
                let colour = self.shade.at(DVec3::new(w0, w1, w2) / sum);
                let i = line + col * 4;
                for (byte, c) in pixels[i..i + 4].iter_mut().zip(colour) {
                    *byte = (c.clamp(0.0, 1.0) * 255.0).round() as u8;
                }
            }
        }
    }
}
