//! OBJ writers: the unrolled mesh (texture coordinates = the rollout) and textured sample pots.

use crate::mesh::Mesh;
use crate::pipeline::{Prepared, Unrolled};
use rayon::prelude::*;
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
    // Each fragment's three blocks are formatted in chunks of CHUNK lines in parallel and
    // concatenated in order, so the text is the same as a sequential write.
    let mut base = 1usize;
    let mut parts: Vec<String> = Vec::new();
    for (f, off) in unrolled.fragments.iter().zip(&unrolled.offsets) {
        parts.push(format!("g fragment_{}\n", f.index));
        parts.extend(chunked(&f.mesh.positions, 40, |s, p| {
            let w = prep.frame.to_world(*p);
            s.push_str("v ");
            push_num(s, w.x, 6);
            s.push(' ');
            push_num(s, w.y, 6);
            s.push(' ');
            push_num(s, w.z, 6);
            s.push('\n');
        }));
        parts.extend(chunked(&f.plane, 30, |s, q| {
            let q = *q + *off;
            s.push_str("vt ");
            push_num(s, q.x, 6);
            s.push(' ');
            push_num(s, q.y, 6);
            s.push('\n');
        }));
        let b0 = base;
        parts.extend(chunked(&f.mesh.triangles, 40, move |s, t| {
            let [a, b, c] = t.map(|v| v as usize + b0);
            let _ = writeln!(s, "f {a}/{a} {b}/{b} {c}/{c}");
        }));
        base += f.mesh.positions.len();
    }
    s.reserve(parts.iter().map(String::len).sum());
    for p in &parts {
        s.push_str(p);
    }
    s
}

/// Lines per parallel chunk of [`unrolled_obj`].
const CHUNK: usize = 16_384;

/// `items` formatted by `line` (appending one line to the string), in chunks of [`CHUNK`]
/// items formatted in parallel; `bytes` is a guess of a line's length (preallocation).
fn chunked<T: Sync>(
    items: &[T],
    bytes: usize,
    line: impl Fn(&mut String, &T) + Sync,
) -> Vec<String> {
    items
        .par_chunks(CHUNK)
        .map(|c| {
            let mut s = String::with_capacity(c.len() * bytes);
            for it in c {
                line(&mut s, it);
            }
            s
        })
        .collect()
}

/// Appends `v` with `decimals` decimals, trailing zeros (and a bare point) trimmed and `-0`
/// written `0`: the same text as [`num`] / [`num4`] without allocating.
fn push_num(s: &mut String, v: f64, decimals: usize) {
    let start = s.len();
    let _ = write!(s, "{v:.decimals$}");
    if s[start..].contains('.') {
        let keep = s[start..].trim_end_matches('0').trim_end_matches('.').len();
        s.truncate(start + keep);
        if &s[start..] == "-0" {
            s.truncate(start);
            s.push('0');
        }
    }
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
#[cfg(test)]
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

    #[test]
    fn push_num_writes_what_num_does() {
        for v in [
            1.5,
            2.0,
            -0.0000001,
            0.0,
            -0.0,
            1e-7,
            -1.25e-3,
            123456.7890123,
            -42.0,
            1e15,
            0.1,
            f64::NAN,
            f64::INFINITY,
            -3.0000004,
            9.9999996,
        ] {
            let mut s = String::from("x");
            push_num(&mut s, v, 6);
            assert_eq!(s, format!("x{}", num(v)), "{v}");
            let mut s = String::new();
            push_num(&mut s, v, 4);
            assert_eq!(s, num4(v), "{v}");
        }
    }
}
