//! PLY loading (ascii and binary, vertex colours).
//!
//! Parsing is done by `ply-rs-bw` (ascii, binary little- and big-endian). From the `vertex`
//! element: `x y z`; colours `red green blue [alpha]` (or `r g b a`, `diffuse_red` …) as
//! integers (0–255, or 0–65535 for 16-bit types) or floats (0–1); texture coordinates
//! `s t`, `u v`, `texture_u texture_v` or `texture_s texture_t`. From the `face` element:
//! `vertex_indices` or `vertex_index`, polygons fan-triangulated, plus MeshLab's per-corner
//! `texcoord` lists (then every corner becomes its own vertex) and `texnumber`.
//!
//! PLY texture coordinates follow OBJ (v up the image), so `v` is flipped to `1 - v`.
//! Texture files come from `comment TextureFile name.png` header lines, relative to the PLY's
//! folder; one material per file (`texnumber` picks it, default the first). A missing or
//! undecodable texture is a warning.

use super::texture::{self, MAX_TEXTURE_SIDE};
use super::validate::check_mesh;
use super::{Loaded, Object};
use crate::mesh::{Material, Mesh};
use crate::{Error, Result, Warning};
use glam::{DVec2, DVec3};
use ply_rs_bw::ply::{DefaultElement, Property};
use std::path::Path;
use std::sync::Arc;

/// Loads a PLY file (every object merged).
pub fn load(path: &Path) -> Result<Loaded> {
    load_objects(path).map(|(loaded, _)| loaded)
}

/// Loads a PLY file and the objects it holds (see [`Object`]).
pub fn load_objects(path: &Path) -> Result<(Loaded, Vec<Object>)> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    from_bytes(path, &bytes)
}

/// [`load_objects`] from the file's content: `path` only names the file in messages and
/// gives the folder that texture files are looked up in.
pub fn from_bytes(path: &Path, bytes: &[u8]) -> Result<(Loaded, Vec<Object>)> {
    let bad = |m: String| Error::bad_model(path, m);
    let parser = ply_rs_bw::parser::Parser::<DefaultElement>::new();
    let ply = parser
        .read_ply(&mut std::io::Cursor::new(bytes))
        .map_err(|e| {
            bad(format!(
                "not a readable PLY file: {}",
                one_line(&e.to_string())
            ))
        })?;
    let mut warnings = Vec::new();
    let dir = path.parent().unwrap_or(Path::new(""));

    let vertices = ply
        .payload
        .get("vertex")
        .ok_or_else(|| bad("no vertex element".into()))?;
    let empty = Vec::new();
    let faces = ply.payload.get("face").unwrap_or(&empty);

    let mut positions: Vec<DVec3> = Vec::with_capacity(vertices.len());
    let mut colors = Vec::new();
    let mut uvs = Vec::new();
    let keys = |e: &DefaultElement, names: &[&str]| names.iter().find_map(|n| e.get(*n).cloned());
    for (i, v) in vertices.iter().enumerate() {
        let coord = |k: &str| v.get(k).and_then(scalar);
        let (Some(x), Some(y), Some(z)) = (coord("x"), coord("y"), coord("z")) else {
            return Err(bad(format!("vertex {i} lacks x, y or z")));
        };
        positions.push(DVec3::new(x, y, z));
        let rgb = [
            keys(v, &["red", "r", "diffuse_red"]),
            keys(v, &["green", "g", "diffuse_green"]),
            keys(v, &["blue", "b", "diffuse_blue"]),
        ];
        if let [Some(r), Some(g), Some(b)] = &rgb {
            let a = keys(v, &["alpha", "a", "diffuse_alpha"]);
            let a = a.as_ref().map_or(1.0, colour);
            colors.push([colour(r), colour(g), colour(b), a]);
        }
        let uv = [
            ["s", "t"],
            ["u", "v"],
            ["texture_u", "texture_v"],
            ["texture_s", "texture_t"],
        ]
        .iter()
        .find_map(|[a, b]| Some((v.get(*a).and_then(scalar)?, v.get(*b).and_then(scalar)?)));
        if let Some((s, t)) = uv {
            uvs.push(DVec2::new(s, 1.0 - t));
        }
    }
    if colors.len() != positions.len() {
        colors.clear();
    }
    if uvs.len() != positions.len() {
        uvs.clear();
    }

    // Textures named in the header, one material each.
    let mut materials = Vec::new();
    for c in &ply.header.comments {
        let mut words = c.split_whitespace();
        if !words
            .next()
            .is_some_and(|w| w.eq_ignore_ascii_case("texturefile"))
        {
            continue;
        }
        let name = words.collect::<Vec<_>>().join(" ").replace('\\', "/");
        let file = dir.join(&name);
        let tex = match texture::load_file(&file, MAX_TEXTURE_SIDE, &mut warnings) {
            Ok(t) => Some(Arc::new(t)),
            Err(e) => {
                warnings.push(Warning::PlyTextureUnreadable { reason: e });
                None
            }
        };
        materials.push(Material {
            name: name.clone(),
            base_color: if tex.is_some() {
                [1.0; 4]
            } else {
                Material::default().base_color
            },
            texture: tex,
        });
    }

    // Faces: fan-triangulated; per-corner texcoords unweld the corners.
    let wedge = faces.iter().any(|f| {
        f.get("texcoord")
            .and_then(list_f64)
            .is_some_and(|l| !l.is_empty())
    });
    let n = positions.len();
    let mut mesh = Mesh::default();
    if wedge {
        mesh.uvs.reserve(faces.len() * 3);
    } else {
        mesh.positions = std::mem::take(&mut positions);
        mesh.colors = std::mem::take(&mut colors);
        mesh.uvs = uvs;
    }
    let mut skipped = 0usize;
    for (fi, f) in faces.iter().enumerate() {
        let Some(idx) = ["vertex_indices", "vertex_index"]
            .iter()
            .find_map(|k| f.get(*k).and_then(list_i64))
        else {
            return Err(bad(format!("face {fi} has no vertex_indices list")));
        };
        if let Some(bad_i) = idx.iter().find(|&&i| i < 0 || i as usize >= n) {
            return Err(bad(format!(
                "face {fi} refers to vertex {bad_i} but there are only {n} vertices"
            )));
        }
        if idx.len() < 3 {
            skipped += 1;
            continue;
        }
        let material = f
            .get("texnumber")
            .and_then(scalar)
            .map_or(0, |t| t.max(0.0) as u32);
        let corners: Vec<u32> = if wedge {
            let tc = f.get("texcoord").and_then(list_f64).unwrap_or_default();
            let mut out = Vec::with_capacity(idx.len());
            for (k, &vi) in idx.iter().enumerate() {
                let vi = vi as usize;
                out.push(mesh.positions.len() as u32);
                mesh.positions.push(positions[vi]);
                if !colors.is_empty() {
                    mesh.colors.push(colors[vi]);
                }
                let st = (tc.get(2 * k).copied(), tc.get(2 * k + 1).copied());
                mesh.uvs.push(match st {
                    (Some(s), Some(t)) => DVec2::new(s, 1.0 - t),
                    _ => DVec2::ZERO,
                });
            }
            out
        } else {
            idx.iter().map(|&i| i as u32).collect()
        };
        for k in 1..corners.len() - 1 {
            mesh.triangles
                .push([corners[0], corners[k], corners[k + 1]]);
            mesh.tri_material.push(material);
        }
    }
    if skipped > 0 {
        warnings.push(Warning::ShortFaces { count: skipped });
    }
    if materials.len() <= 1
        || mesh
            .tri_material
            .iter()
            .any(|&m| m as usize >= materials.len())
    {
        if materials.len() > 1 {
            warnings.push(Warning::TexnumberOutOfRange);
        }
        mesh.tri_material.clear();
    }
    if !materials.is_empty() && mesh.uvs.is_empty() && materials.iter().any(|m| m.texture.is_some())
    {
        warnings.push(Warning::NoVertexTexcoords);
    }
    mesh.materials = Arc::new(materials);
    check_mesh(path, &mesh)?;
    // PLY has no notion of objects: the file is one, named after it.
    let objects = vec![Object {
        name: crate::io::model_stem(path),
        triangles: 0..mesh.triangles.len(),
    }];
    Ok((
        Loaded {
            mesh,
            warnings,
            ..Loaded::default()
        },
        objects,
    ))
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn scalar(p: &Property) -> Option<f64> {
    Some(match *p {
        Property::Char(x) => x as f64,
        Property::UChar(x) => x as f64,
        Property::Short(x) => x as f64,
        Property::UShort(x) => x as f64,
        Property::Int(x) => x as f64,
        Property::UInt(x) => x as f64,
        Property::Float(x) => x as f64,
        Property::Double(x) => x,
        _ => return None,
    })
}

/// A colour component in 0..1: 8-bit integers over 255, 16-bit over 65535, floats as is.
fn colour(p: &Property) -> f32 {
    let v = match *p {
        Property::Char(x) => x as f64 / 127.0,
        Property::UChar(x) => x as f64 / 255.0,
        Property::Short(x) => x as f64 / 32767.0,
        Property::UShort(x) => x as f64 / 65535.0,
        Property::Int(x) => x as f64 / 255.0,
        Property::UInt(x) => x as f64 / 255.0,
        Property::Float(x) => x as f64,
        Property::Double(x) => x,
        _ => 1.0,
    };
    if v.is_finite() {
        v.clamp(0.0, 1.0) as f32
    } else {
        1.0
    }
}

fn list_i64(p: &Property) -> Option<Vec<i64>> {
    Some(match p {
        Property::ListChar(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListUChar(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListShort(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListUShort(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListInt(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListUInt(v) => v.iter().map(|&x| x as i64).collect(),
        _ => return None,
    })
}

fn list_f64(p: &Property) -> Option<Vec<f64>> {
    Some(match p {
        Property::ListFloat(v) => v.iter().map(|&x| x as f64).collect(),
        Property::ListDouble(v) => v.clone(),
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::input::texture::png_bytes;
    use crate::io::input::validate::test_dir;
    use std::fs;

    const ASCII: &str = "ply\nformat ascii 1.0\ncomment TextureFile tex.png\n\
element vertex 4\nproperty float x\nproperty float y\nproperty float z\n\
property uchar red\nproperty uchar green\nproperty uchar blue\nproperty float s\nproperty float t\n\
element face 1\nproperty list uchar int vertex_indices\nend_header\n\
0 0 0 255 0 0 0 0\n1 0 0 0 255 0 1 0\n1 1 0 0 0 255 1 1\n0 1 0 255 255 255 0 0.25\n4 0 1 2 3\n";

    #[test]
    fn ascii_quad_with_colours_uvs_and_texture() {
        let d = test_dir("ply-ascii");
        fs::write(d.join("tex.png"), png_bytes(5, 3, |_, _| [0, 0, 0, 255])).unwrap();
        fs::write(d.join("q.ply"), ASCII).unwrap();
        let l = load(&d.join("q.ply")).unwrap();
        assert!(l.warnings.is_empty(), "{:?}", l.warnings);
        let m = &l.mesh;
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
        assert_eq!(
            load_objects(&d.join("q.ply")).unwrap().1,
            vec![Object {
                name: "q".into(),
                triangles: 0..2
            }]
        );
        assert_eq!(m.positions[2], DVec3::new(1.0, 1.0, 0.0));
        assert_eq!(m.colors[1], [0.0, 1.0, 0.0, 1.0]);
        assert_eq!(m.uvs[3], DVec2::new(0.0, 0.75));
        let t = m.materials[0].texture.as_ref().unwrap();
        assert_eq!((t.width, t.height), (5, 3));
        assert_eq!(m.materials[0].base_color, [1.0; 4]);
    }

    #[test]
    fn missing_texture_is_a_warning() {
        let d = test_dir("ply-notex");
        fs::write(d.join("q.ply"), ASCII).unwrap();
        let l = load(&d.join("q.ply")).unwrap();
        assert_eq!(l.warnings.len(), 1);
        assert!(l.warnings[0].to_string().contains("tex.png"));
        assert_eq!(l.mesh.triangles.len(), 2);
    }

    /// Binary PLY of a unit right triangle plus a pentagon, in the given byte order.
    fn binary(big: bool) -> Vec<u8> {
        let fmt = if big {
            "binary_big_endian"
        } else {
            "binary_little_endian"
        };
        let mut out = format!(
            "ply\nformat {fmt} 1.0\nelement vertex 5\nproperty double x\nproperty double y\n\
property double z\nproperty float red\nproperty float green\nproperty float blue\n\
element face 2\nproperty list uchar uint vertex_index\nend_header\n"
        )
        .into_bytes();
        let f64b = |x: f64| {
            if big {
                x.to_be_bytes()
            } else {
                x.to_le_bytes()
            }
        };
        let f32b = |x: f32| {
            if big {
                x.to_be_bytes()
            } else {
                x.to_le_bytes()
            }
        };
        let u32b = |x: u32| {
            if big {
                x.to_be_bytes()
            } else {
                x.to_le_bytes()
            }
        };
        for (i, p) in [
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [2.0, 2.0, 0.0],
            [1.0, 3.0, 0.0],
            [0.0, 2.0, 0.5],
        ]
        .iter()
        .enumerate()
        {
            for c in p {
                out.extend_from_slice(&f64b(*c));
            }
            for c in [i as f32 / 4.0, 0.5, 1.0] {
                out.extend_from_slice(&f32b(c));
            }
        }
        out.push(3);
        for i in [0, 1, 2] {
            out.extend_from_slice(&u32b(i));
        }
        out.push(5);
        for i in [0, 1, 2, 3, 4] {
            out.extend_from_slice(&u32b(i));
        }
        out
    }

    #[test]
    fn binary_both_endians() {
        let d = test_dir("ply-bin");
        for big in [false, true] {
            let p = d.join(format!("b{big}.ply"));
            fs::write(&p, binary(big)).unwrap();
            let l = load(&p).unwrap();
            let m = &l.mesh;
            assert_eq!(m.triangles.len(), 1 + 3);
            assert_eq!(m.triangles[3], [0, 3, 4]);
            assert_eq!(m.positions[4], DVec3::new(0.0, 2.0, 0.5));
            assert_eq!(m.colors[2], [0.5, 0.5, 1.0, 1.0]);
            assert!(m.uvs.is_empty());
            assert!(l.warnings.is_empty());
        }
    }

    #[test]
    fn wedge_texcoords_unweld_corners() {
        let d = test_dir("ply-wedge");
        let text = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n\
element face 1\nproperty list uchar int vertex_indices\nproperty list uchar float texcoord\nend_header\n\
0 0 0\n1 0 0\n0 1 0\n3 0 1 2 6 0 0 1 0 0 1\n";
        fs::write(d.join("w.ply"), text).unwrap();
        let l = load(&d.join("w.ply")).unwrap();
        assert_eq!(l.mesh.positions.len(), 3);
        assert_eq!(
            l.mesh.uvs,
            vec![
                DVec2::new(0.0, 1.0),
                DVec2::new(1.0, 1.0),
                DVec2::new(0.0, 0.0)
            ]
        );
    }

    #[test]
    fn bad_files_are_one_line_errors() {
        let d = test_dir("ply-bad");
        let full = binary(false);
        let cases: Vec<(&str, Vec<u8>)> = vec![
            ("cut.ply", full[..full.len() - 7].to_vec()),
            (
                "range.ply",
                ASCII.replace("4 0 1 2 3", "4 0 1 2 9").into_bytes(),
            ),
            (
                "neg.ply",
                ASCII.replace("4 0 1 2 3", "3 0 -1 2").into_bytes(),
            ),
            (
                "nan.ply",
                ASCII
                    .replace("1 1 0 0 0 255", "1 nan 0 0 0 255")
                    .into_bytes(),
            ),
            (
                "noface.ply",
                ASCII
                    .replace("element face 1", "element face 0")
                    .replace("4 0 1 2 3\n", "")
                    .into_bytes(),
            ),
            (
                "junk.ply",
                b"ply\nformat ascii 1.0\nelement vertex 1\nend_header\nxyz\n".to_vec(),
            ),
            (
                "header.ply",
                b"ply\nformat ascii 1.0\nproperty float x\n".to_vec(),
            ),
        ];
        for (name, bytes) in cases {
            fs::write(d.join(name), bytes).unwrap();
            let e = load(&d.join(name)).unwrap_err();
            let msg = e.to_string();
            assert!(msg.contains(name) && !msg.contains('\n'), "{msg}");
            if name == "noface.ply" {
                assert!(matches!(e, Error::Degenerate { .. }), "{msg}");
            }
        }
    }

    #[test]
    fn corrupted_bytes_never_panic() {
        let d = test_dir("ply-fuzz");
        let good = binary(false);
        let p = d.join("f.ply");
        for i in 0..good.len() {
            for v in [0x00u8, 0xFF, b'9'] {
                let mut bytes = good.clone();
                bytes[i] = v;
                fs::write(&p, &bytes).unwrap();
                let _ = load(&p);
            }
            fs::write(&p, &good[..i]).unwrap();
            assert!(load(&p).is_err());
        }
    }
}
