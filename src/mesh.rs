//! The triangle mesh every stage works on, with the attributes needed to colour it.
//!
//! Positions are in model units: input coordinates straight from the loader, or the aligned
//! frame (x along the seam direction `u`, y along `w = a × u`, z = height along the axis `a`)
//! once [`crate::axis::Frame::to_local`] has been applied. Splitting a triangle interpolates
//! every per-vertex attribute linearly, so a piece keeps the colours of its parent.

use glam::{DVec2, DVec3};
use std::sync::Arc;

/// An RGBA8 texture, row 0 at the top. Texture coordinates `(u, v)` address it with `(0, 0)`
/// at the top-left corner and `(1, 1)` at the bottom-right (glTF's convention; the OBJ loader
/// flips `v`). Coordinates outside 0..1 wrap (repeat).
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    pub width: u32,
    pub height: u32,
    /// `width * height * 4` bytes, row-major, top row first.
    pub rgba: Vec<u8>,
    /// Where it came from (file name or "embedded"), for messages.
    pub source: String,
}

impl Texture {
    /// The texel at integer coordinates (wrapped), as 0..1 floats.
    pub fn texel(&self, x: i64, y: i64) -> [f32; 4] {
        let w = self.width as i64;
        let h = self.height as i64;
        let x = x.rem_euclid(w) as usize;
        let y = y.rem_euclid(h) as usize;
        let i = (y * self.width as usize + x) * 4;
        let p = &self.rgba[i..i + 4];
        [
            p[0] as f32 / 255.0,
            p[1] as f32 / 255.0,
            p[2] as f32 / 255.0,
            p[3] as f32 / 255.0,
        ]
    }

    /// Bilinear sample at texture coordinates `uv` (texel centres at half-integers).
    pub fn sample_bilinear(&self, uv: DVec2) -> [f32; 4] {
        let fx = uv.x * self.width as f64 - 0.5;
        let fy = uv.y * self.height as f64 - 0.5;
        if !fx.is_finite() || !fy.is_finite() {
            return [0.0; 4];
        }
        let x0 = fx.floor();
        let y0 = fy.floor();
        let tx = (fx - x0) as f32;
        let ty = (fy - y0) as f32;
        let (x0, y0) = (x0 as i64, y0 as i64);
        let a = self.texel(x0, y0);
        let b = self.texel(x0 + 1, y0);
        let c = self.texel(x0, y0 + 1);
        let d = self.texel(x0 + 1, y0 + 1);
        let mut out = [0.0f32; 4];
        for k in 0..4 {
            let top = a[k] + (b[k] - a[k]) * tx;
            let bottom = c[k] + (d[k] - c[k]) * tx;
            out[k] = top + (bottom - top) * ty;
        }
        out
    }
}

/// A surface material: a base colour, optionally multiplied by a texture.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub name: String,
    /// RGBA in 0..1 (display values, not linearised).
    pub base_color: [f32; 4],
    pub texture: Option<Arc<Texture>>,
}

/// The material of a mesh that names none: a light grey.
pub static DEFAULT_MATERIAL: Material = Material {
    name: String::new(),
    base_color: [0.8, 0.8, 0.8, 1.0],
    texture: None,
};

impl Default for Material {
    fn default() -> Self {
        DEFAULT_MATERIAL.clone()
    }
}

/// An indexed triangle mesh with optional texture coordinates, vertex colours and materials.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    pub positions: Vec<DVec3>,
    /// Empty, or one per vertex (see [`Texture`] for the convention).
    pub uvs: Vec<DVec2>,
    /// Empty, or one RGBA (0..1) per vertex.
    pub colors: Vec<[f32; 4]>,
    pub triangles: Vec<[u32; 3]>,
    /// Empty (every triangle uses material 0), or one material index per triangle.
    pub tri_material: Vec<u32>,
    /// Shared between a mesh and the pieces cut from it. May be empty (then a default grey).
    pub materials: Arc<Vec<Material>>,
}

impl Mesh {
    /// The three corner positions of triangle `t`.
    pub fn corners(&self, t: usize) -> [DVec3; 3] {
        let [a, b, c] = self.triangles[t];
        [
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        ]
    }

    /// Area of triangle `t` in squared model units.
    pub fn triangle_area(&self, t: usize) -> f64 {
        let [a, b, c] = self.corners(t);
        0.5 * (b - a).cross(c - a).length()
    }

    /// Total surface area, summed in f64.
    pub fn area(&self) -> f64 {
        (0..self.triangles.len())
            .map(|t| self.triangle_area(t))
            .sum()
    }

    /// The material of triangle `t` (a default grey if there is none).
    pub fn material(&self, t: usize) -> Material {
        let m = self.tri_material.get(t).copied().unwrap_or(0) as usize;
        self.materials.get(m).cloned().unwrap_or_default()
    }

    /// Does any material carry a texture?
    pub fn has_texture(&self) -> bool {
        !self.uvs.is_empty() && self.materials.iter().any(|m| m.texture.is_some())
    }

    /// The surface colour of triangle `t` at barycentric coordinates `bary` (summing to 1):
    /// texture × base colour when the triangle's material has a texture and the mesh has
    /// texture coordinates, else the interpolated vertex colour, else the base colour.
    pub fn color_at(&self, t: usize, bary: DVec3) -> [f32; 4] {
        let m = self.tri_material.get(t).copied().unwrap_or(0) as usize;
        let mat = self.materials.get(m).unwrap_or(&DEFAULT_MATERIAL);
        let [i, j, k] = self.triangles[t].map(|v| v as usize);
        if let (Some(tex), false) = (&mat.texture, self.uvs.is_empty()) {
            let uv = self.uvs[i] * bary.x + self.uvs[j] * bary.y + self.uvs[k] * bary.z;
            let c = tex.sample_bilinear(uv);
            let b = mat.base_color;
            return [c[0] * b[0], c[1] * b[1], c[2] * b[2], c[3] * b[3]];
        }
        if !self.colors.is_empty() {
            let (a, b, c) = (self.colors[i], self.colors[j], self.colors[k]);
            let mut out = [0.0f32; 4];
            for n in 0..4 {
                out[n] = a[n] * bary.x as f32 + b[n] * bary.y as f32 + c[n] * bary.z as f32;
            }
            return out;
        }
        mat.base_color
    }

    /// Axis-aligned bounding box `(min, max)`, or `None` for a mesh with no vertices.
    pub fn bounds(&self) -> Option<(DVec3, DVec3)> {
        let first = *self.positions.first()?;
        Some(
            self.positions
                .iter()
                .fold((first, first), |(lo, hi), p| (lo.min(*p), hi.max(*p))),
        )
    }

    /// A copy with every position mapped by `f` (attributes and topology unchanged).
    pub fn map_positions(&self, f: impl Fn(DVec3) -> DVec3) -> Mesh {
        Mesh {
            positions: self.positions.iter().map(|p| f(*p)).collect(),
            ..self.clone()
        }
    }

    /// A mesh with the same vertices and attributes but only the triangles `keep` says.
    /// Unused vertices are dropped and indices remapped.
    pub fn filter_triangles(&self, keep: impl Fn(usize) -> bool) -> Mesh {
        let mut remap = vec![u32::MAX; self.positions.len()];
        let mut out = Mesh {
            materials: self.materials.clone(),
            ..Mesh::default()
        };
        for t in 0..self.triangles.len() {
            if !keep(t) {
                continue;
            }
            let tri = self.triangles[t].map(|v| {
                let v = v as usize;
                if remap[v] == u32::MAX {
                    remap[v] = out.positions.len() as u32;
                    out.positions.push(self.positions[v]);
                    if !self.uvs.is_empty() {
                        out.uvs.push(self.uvs[v]);
                    }
                    if !self.colors.is_empty() {
                        out.colors.push(self.colors[v]);
                    }
                }
                remap[v]
            });
            out.triangles.push(tri);
            if !self.tri_material.is_empty() {
                out.tri_material.push(self.tri_material[t]);
            }
        }
        out
    }

    /// The meshes joined into one: vertices and triangles concatenated, materials listed one
    /// after the other (triangle material indices offset accordingly). Texture coordinates and
    /// colours are kept only when every part has them.
    pub fn join(parts: &[&Mesh]) -> Mesh {
        let mut materials: Vec<Material> = Vec::new();
        let mut out = Mesh::default();
        let all_uv = parts.iter().all(|m| m.uvs.len() == m.positions.len());
        let all_col = parts.iter().all(|m| m.colors.len() == m.positions.len());
        for m in parts {
            let base = out.positions.len() as u32;
            let mat_base = materials.len() as u32;
            if m.materials.is_empty() {
                materials.push(Material::default());
            } else {
                materials.extend(m.materials.iter().cloned());
            }
            out.positions.extend_from_slice(&m.positions);
            if all_uv {
                out.uvs.extend_from_slice(&m.uvs);
            }
            if all_col {
                out.colors.extend_from_slice(&m.colors);
            }
            out.triangles
                .extend(m.triangles.iter().map(|t| t.map(|v| v + base)));
            out.tri_material.extend(
                (0..m.triangles.len())
                    .map(|t| mat_base + m.tri_material.get(t).copied().unwrap_or(0)),
            );
        }
        out.materials = Arc::new(materials);
        out
    }

    /// Appends vertex `v` of `src` interpolated with weight `t` toward vertex `w`
    /// (`t = 0` gives `v`), returning its new index. Used by the splitting stages.
    pub fn push_lerp(&mut self, src: &Mesh, v: usize, w: usize, t: f64) -> u32 {
        let i = self.positions.len() as u32;
        self.positions
            .push(src.positions[v].lerp(src.positions[w], t));
        if !src.uvs.is_empty() {
            self.uvs.push(src.uvs[v].lerp(src.uvs[w], t));
        }
        if !src.colors.is_empty() {
            let (a, b) = (src.colors[v], src.colors[w]);
            let tf = t as f32;
            self.colors.push([
                a[0] + (b[0] - a[0]) * tf,
                a[1] + (b[1] - a[1]) * tf,
                a[2] + (b[2] - a[2]) * tf,
                a[3] + (b[3] - a[3]) * tf,
            ]);
        }
        i
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn checker() -> Texture {
        // 2×2: black, white / white, black
        let mut rgba = Vec::new();
        for v in [0u8, 255, 255, 0] {
            rgba.extend_from_slice(&[v, v, v, 255]);
        }
        Texture {
            width: 2,
            height: 2,
            rgba,
            source: "test".into(),
        }
    }

    #[test]
    fn bilinear_hits_texel_centres_and_blends_between() {
        let t = checker();
        assert_eq!(t.sample_bilinear(DVec2::new(0.25, 0.25))[0], 0.0);
        assert_eq!(t.sample_bilinear(DVec2::new(0.75, 0.25))[0], 1.0);
        let mid = t.sample_bilinear(DVec2::new(0.5, 0.25))[0];
        assert!((mid - 0.5).abs() < 1e-6);
    }

    #[test]
    fn filter_keeps_attributes_and_remaps() {
        let m = Mesh {
            positions: vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z],
            colors: vec![[0.0; 4], [1.0; 4], [0.5; 4], [0.25; 4]],
            triangles: vec![[0, 1, 2], [1, 3, 2]],
            ..Mesh::default()
        };
        let f = m.filter_triangles(|t| t == 1);
        assert_eq!(f.triangles, vec![[0, 1, 2]]);
        assert_eq!(f.positions, vec![DVec3::X, DVec3::Z, DVec3::Y]);
        assert_eq!(f.colors[1], [0.25; 4]);
        assert!((m.area() - (0.5 + 0.5 * 3f64.sqrt())).abs() < 1e-12);
    }
}
