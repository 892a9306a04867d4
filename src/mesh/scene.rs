//! A museum scan's scene, made up: a vase split over several objects, on a plinth, beside a
//! label card (the test of [`crate::analysis::assembly`]).
//!
//! As a photoscan publishes a vessel, the sample vase's surface is spread over `parts`
//! objects by an interleaved patchwork (patches of [`PATCHES_AROUND`] × [`PATCHES_UP`] on the
//! surface, each given to a part in turn, with a shift per ring so that no part holds a
//! whole ring), and every part has its own texture atlas page with its own layout: part 0 the
//! vase's texture as it is, part 1 mirrored left to right, part 2 upside down, and so on
//! (the texture coordinates transformed to match). A triangle sampled from another part's
//! page would take a colour from elsewhere on the pot. The vase stands on a box plinth of
//! larger area, and a thin card with painted "lines of text" stands beside it. A plain jar,
//! larger than the vase, may stand on the floor beside them (the default vessel is the
//! decorated vase, not the largest).

use super::synth::{SampleKind, sample};
use super::{Material, Mesh, Texture};
use glam::{DVec2, DVec3};
use std::ops::Range;
use std::sync::Arc;

/// Patches around the vase in the patchwork.
pub const PATCHES_AROUND: usize = 12;
/// Patches up the vase.
pub const PATCHES_UP: usize = 9;

/// What goes into the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneSpec {
    /// Objects the vase is split into (1 = unsplit).
    pub parts: usize,
    /// A box plinth under the vase.
    pub plinth: bool,
    /// A label card beside it.
    pub card: bool,
    /// A domed lid with a knob on the mouth, an object of its own.
    pub lid: bool,
    /// A plain jar (one colour, no texture) beside the plinth, with more area than the vase.
    pub jar: bool,
}

impl Default for SceneSpec {
    fn default() -> Self {
        SceneSpec {
            parts: 3,
            plinth: true,
            card: true,
            lid: false,
            jar: false,
        }
    }
}

/// The scene's mesh (model units: mm, the vase's foot at height 0 on +z) and its objects,
/// named `vase part K` (1-based), `plinth`, `label card`, `lid` and `plain jar`, in that
/// order, each a run of triangles with materials of its own.
pub fn museum_scene(spec: &SceneSpec) -> (Mesh, Vec<(String, Range<usize>)>) {
    let (vase, _) = sample(SampleKind::Vase);
    let parts = spec.parts.max(1);
    let height = vase
        .positions
        .iter()
        .map(|p| p.z)
        .fold(f64::NEG_INFINITY, f64::max);
    let radius = vase
        .positions
        .iter()
        .map(|p| p.truncate().length())
        .fold(0.0, f64::max);
    let part_of = |t: usize| {
        let [a, b, c] = vase.corners(t);
        let m = (a + b + c) / 3.0;
        let phi = m.y.atan2(m.x).rem_euclid(std::f64::consts::TAU);
        let i = ((phi / std::f64::consts::TAU * PATCHES_AROUND as f64) as usize)
            .min(PATCHES_AROUND - 1);
        let j = ((m.z / height * PATCHES_UP as f64).max(0.0) as usize).min(PATCHES_UP - 1);
        (i + j) % parts
    };
    let page = vase
        .materials
        .first()
        .and_then(|m| m.texture.clone())
        .map(|t| (*t).clone());
    let mut out = Mesh::default();
    let mut materials = Vec::new();
    let mut objects = Vec::new();
    for k in 0..parts {
        let mut piece = vase.filter_triangles(|t| part_of(t) == k);
        for uv in &mut piece.uvs {
            *uv = page_uv(k, *uv);
        }
        let texture = page.as_ref().map(|t| Arc::new(page_texture(k, t)));
        materials.push(Material {
            name: format!("atlas page {}", k + 1),
            base_color: [1.0; 4],
            texture,
        });
        let start = out.triangles.len();
        append(&mut out, &piece, k as u32);
        objects.push((format!("vase part {}", k + 1), start..out.triangles.len()));
    }
    if spec.plinth {
        // Wider and deeper than the vase, tall enough to have the larger area.
        let half = DVec3::new(1.6 * radius, 1.6 * radius, 0.35 * height);
        let plinth = box_mesh(DVec3::new(0.0, 0.0, -half.z), half);
        materials.push(Material {
            name: "plinth".into(),
            base_color: [0.55, 0.53, 0.5, 1.0],
            texture: None,
        });
        let start = out.triangles.len();
        append(&mut out, &plinth, (materials.len() - 1) as u32);
        objects.push(("plinth".into(), start..out.triangles.len()));
    }
    if spec.card {
        // A card 60 × 40 mm, 0.5 mm thick, standing upright beside the vase, facing it.
        let c = DVec3::new(0.0, -2.4 * radius, 20.0);
        let card = box_mesh(c, DVec3::new(30.0, 0.25, 20.0));
        let mut card = card;
        card.uvs = card
            .positions
            .iter()
            .map(|p| DVec2::new((p.x - c.x) / 60.0 + 0.5, 0.5 - (p.z - c.z) / 40.0))
            .collect();
        materials.push(Material {
            name: "label card".into(),
            base_color: [1.0; 4],
            texture: Some(Arc::new(text_texture())),
        });
        let start = out.triangles.len();
        append(&mut out, &card, (materials.len() - 1) as u32);
        objects.push(("label card".into(), start..out.triangles.len()));
    }
    if spec.lid {
        // The mouth is 37 mm in radius at 180 mm: a dome resting on it, its skirt inside.
        use super::synth::{PotSpec, revolve};
        let lid = revolve(
            &PotSpec {
                profile: [
                    (172.0, 34.0),
                    (180.0, 35.0),
                    (180.5, 40.0),
                    (186.0, 33.0),
                    (191.0, 14.0),
                    (192.0, 6.0),
                    (198.0, 7.0),
                    (201.0, 0.5),
                ]
                .iter()
                .map(|&(h, r)| DVec2::new(h, r))
                .collect(),
                around: 64,
                rings_per_span: 2,
                base: false,
                texture_size: (64, 64),
            },
            &|_, _| [214, 172, 128],
        );
        let texture = lid.materials.first().and_then(|m| m.texture.clone());
        materials.push(Material {
            name: "lid".into(),
            base_color: [1.0; 4],
            texture,
        });
        let start = out.triangles.len();
        append(&mut out, &lid, (materials.len() - 1) as u32);
        objects.push(("lid".into(), start..out.triangles.len()));
    }
    if spec.jar {
        // Wider than the vase and taller, standing on the floor 5 radii away (clear of the
        // plinth, which reaches 1.6 radii).
        use super::synth::{PotSpec, revolve};
        let jar = revolve(
            &PotSpec {
                profile: [(0.0, 1.0), (0.45, 1.4), (0.9, 1.0), (1.0, 0.75)]
                    .iter()
                    .map(|&(h, r)| DVec2::new(h * 1.1 * height, r * radius))
                    .collect(),
                around: 64,
                rings_per_span: 4,
                base: true,
                texture_size: (8, 8),
            },
            &|_, _| [180, 150, 120],
        )
        .map_positions(|p| p + DVec3::new(5.0 * radius, 0.0, -0.7 * height));
        materials.push(Material {
            name: "plain jar".into(),
            base_color: [0.7, 0.6, 0.5, 1.0],
            texture: None,
        });
        let start = out.triangles.len();
        append(&mut out, &jar, (materials.len() - 1) as u32);
        objects.push(("plain jar".into(), start..out.triangles.len()));
    }
    out.materials = Arc::new(materials);
    (out, objects)
}

/// The texture coordinates on page `k` of a point at `uv` on the vase's own texture.
pub fn page_uv(k: usize, uv: DVec2) -> DVec2 {
    match k % 3 {
        0 => uv,
        1 => DVec2::new(1.0 - uv.x, uv.y),
        _ => DVec2::new(uv.x, 1.0 - uv.y),
    }
}

/// Page `k` of the atlas: the vase's texture laid out as [`page_uv`] addresses it.
fn page_texture(k: usize, t: &Texture) -> Texture {
    let (w, h) = (t.width as usize, t.height as usize);
    let mut rgba = vec![0u8; w * h * 4];
    for y in 0..h {
        for x in 0..w {
            let (sx, sy) = match k % 3 {
                0 => (x, y),
                1 => (w - 1 - x, y),
                _ => (x, h - 1 - y),
            };
            let (i, j) = ((y * w + x) * 4, (sy * w + sx) * 4);
            rgba[i..i + 4].copy_from_slice(&t.rgba[j..j + 4]);
        }
    }
    Texture {
        width: t.width,
        height: t.height,
        rgba,
        source: format!("atlas page {}", k + 1),
    }
}

/// A card's texture: dark "lines of text" on white, 256 × 128.
fn text_texture() -> Texture {
    let (w, h) = (256usize, 128usize);
    let mut rgba = vec![255u8; w * h * 4];
    for y in 0..h {
        for x in 0..w {
            let line = y % 20 < 7 && (16..h - 16).contains(&y);
            let word = (x / 9) % 5 != 4 && (20..w - 20).contains(&x);
            if line && word {
                let i = (y * w + x) * 4;
                rgba[i..i + 3].copy_from_slice(&[30, 30, 30]);
            }
        }
    }
    Texture {
        width: w as u32,
        height: h as u32,
        rgba,
        source: "label card".into(),
    }
}

/// Appends `piece` to `out`, its triangles with material `material`. Texture coordinates
/// are kept when both have them (a piece without is given (0, 0)); colours are dropped.
fn append(out: &mut Mesh, piece: &Mesh, material: u32) {
    let base = out.positions.len() as u32;
    let had = out.triangles.len();
    out.positions.extend_from_slice(&piece.positions);
    let uvs = if piece.uvs.len() == piece.positions.len() {
        piece.uvs.clone()
    } else {
        vec![DVec2::ZERO; piece.positions.len()]
    };
    out.uvs.extend(uvs);
    out.triangles
        .extend(piece.triangles.iter().map(|t| t.map(|v| v + base)));
    out.tri_material.resize(had, 0);
    out.tri_material
        .extend(std::iter::repeat_n(material, piece.triangles.len()));
}

/// A closed box of half-sizes `half` centred at `c`, 12 triangles wound outward.
pub fn box_mesh(c: DVec3, half: DVec3) -> Mesh {
    let corner = |i: usize| {
        let s = |b: usize| if i >> b & 1 == 1 { 1.0 } else { -1.0 };
        c + half * DVec3::new(s(0), s(1), s(2))
    };
    // Each face as four corners, counter-clockwise seen from outside.
    let faces: [[usize; 4]; 6] = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let mut mesh = Mesh::default();
    for f in faces {
        let base = mesh.positions.len() as u32;
        mesh.positions.extend(f.iter().map(|&i| corner(i)));
        mesh.triangles.push([base, base + 1, base + 2]);
        mesh.triangles.push([base, base + 2, base + 3]);
    }
    mesh.uvs = vec![DVec2::ZERO; mesh.positions.len()];
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_parts_cover_the_vase_once_and_interleave() {
        let (vase, _) = sample(SampleKind::Vase);
        let (scene, objects) = museum_scene(&SceneSpec::default());
        let names: Vec<&str> = objects.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(
            names,
            [
                "vase part 1",
                "vase part 2",
                "vase part 3",
                "plinth",
                "label card"
            ]
        );
        let vase_tris: usize = objects[..3].iter().map(|(_, r)| r.len()).sum();
        assert_eq!(vase_tris, vase.triangles.len());
        let area = |r: &Range<usize>| r.clone().map(|t| scene.triangle_area(t)).sum::<f64>();
        let parts: f64 = objects[..3].iter().map(|(_, r)| area(r)).sum();
        assert!((parts - vase.area()).abs() < 1e-6 * vase.area());
        // Every part spans the vase's whole height (interleaved, not stacked).
        let top = vase
            .positions
            .iter()
            .map(|p| p.z)
            .fold(f64::NEG_INFINITY, f64::max);
        for (name, r) in &objects[..3] {
            let z = |f: fn(f64, f64) -> f64, init| {
                r.clone()
                    .flat_map(|t| scene.corners(t))
                    .map(|p| p.z)
                    .fold(init, f)
            };
            let (lo, hi) = (z(f64::min, f64::INFINITY), z(f64::max, f64::NEG_INFINITY));
            assert!(
                lo < 0.1 * top && hi > 0.9 * top,
                "{name}: {lo}..{hi} of {top}"
            );
        }
        // The plinth has more area than the vase.
        assert!(area(&objects[3].1) > vase.area());
    }

    #[test]
    fn each_page_gives_the_vases_own_colour_at_every_vertex() {
        let (vase, _) = sample(SampleKind::Vase);
        let tex = vase.materials[0].texture.clone().unwrap();
        let (scene, objects) = museum_scene(&SceneSpec::default());
        for (k, (_, r)) in objects[..3].iter().enumerate() {
            let page = scene.materials[k].texture.clone().unwrap();
            for t in r.clone().step_by(97) {
                assert_eq!(scene.tri_material[t], k as u32);
                for v in scene.triangles[t] {
                    let uv = scene.uvs[v as usize];
                    // The vase's own coordinates of this vertex: page_uv is an involution.
                    let own = page_uv(k, uv);
                    let a = page.sample_bilinear(uv);
                    let b = tex.sample_bilinear(own);
                    for c in 0..3 {
                        assert!((a[c] - b[c]).abs() < 0.02, "part {k}: {a:?} vs {b:?}");
                    }
                }
            }
        }
    }
}
