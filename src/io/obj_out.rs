//! OBJ writers: the unrolled mesh (texture coordinates = the rollout) and textured sample pots.

use crate::mesh::Mesh;
use crate::pipeline::{Prepared, Unrolled};
use std::fmt::Write;

/// The segmented 3D mesh after every split, in input coordinates, one group per fragment,
/// whose texture coordinates are the laid-out 2D positions in model units (the same units
/// as the vertices, so lengths can be compared triangle by triangle).
pub fn unrolled_obj(prep: &Prepared, unrolled: &Unrolled) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# potroll {}: unrolled {}",
        env!("CARGO_PKG_VERSION"),
        prep.path.display()
    );
    let _ = writeln!(
        s,
        "# v: input coordinates; vt: unrolled plane position (model units, laid out)"
    );
    let mut base = 1usize;
    for (f, off) in unrolled.fragments.iter().zip(&unrolled.offsets) {
        let _ = writeln!(s, "g fragment_{}", f.index);
        for p in &f.mesh.positions {
            let w = prep.frame.to_world(*p);
            let _ = writeln!(s, "v {} {} {}", num(w.x), num(w.y), num(w.z));
        }
        for q in &f.plane {
            let q = *q + *off;
            let _ = writeln!(s, "vt {} {}", num(q.x), num(q.y));
        }
        for t in &f.mesh.triangles {
            let [a, b, c] = t.map(|v| v as usize + base);
            let _ = writeln!(s, "f {a}/{a} {b}/{b} {c}/{c}");
        }
        base += f.mesh.positions.len();
    }
    s
}

/// A textured mesh as OBJ text referring to `mtl_name` and material `material`
/// (texture coordinates written OBJ-style, v up).
pub fn textured_obj(mesh: &Mesh, mtl_name: &str, material: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# made by potroll {} (potroll sample)",
        env!("CARGO_PKG_VERSION")
    );
    let _ = writeln!(s, "mtllib {mtl_name}\nusemtl {material}");
    for p in &mesh.positions {
        let _ = writeln!(s, "v {} {} {}", num4(p.x), num4(p.y), num4(p.z));
    }
    for uv in &mesh.uvs {
        let _ = writeln!(s, "vt {} {}", num4(uv.x), num4(1.0 - uv.y));
    }
    let with_uv = !mesh.uvs.is_empty();
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|v| v + 1);
        if with_uv {
            let _ = writeln!(s, "f {a}/{a} {b}/{b} {c}/{c}");
        } else {
            let _ = writeln!(s, "f {a} {b} {c}");
        }
    }
    s
}

/// The MTL text for one material with a diffuse texture.
pub fn mtl(material: &str, texture_file: &str) -> String {
    format!("newmtl {material}\nKa 0 0 0\nKd 1 1 1\nKs 0 0 0\nd 1\nmap_Kd {texture_file}\n")
}

/// A number with up to 6 decimals, trailing zeros trimmed.
fn num(v: f64) -> String {
    trim(format!("{v:.6}"))
}

/// A number with up to 4 decimals, trailing zeros trimmed.
fn num4(v: f64) -> String {
    trim(format!("{v:.4}"))
}

fn trim(s: String) -> String {
    if !s.contains('.') {
        return s;
    }
    let t = s.trim_end_matches('0').trim_end_matches('.');
    if t == "-0" { "0".into() } else { t.to_string() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_compact() {
        assert_eq!(num(1.5), "1.5");
        assert_eq!(num(2.0), "2");
        assert_eq!(num(-0.0000001), "0");
        assert_eq!(num4(0.12345), "0.1235");
    }
}
