//! OBJ + MTL loading (tobj, triangulated; `map_Kd` textures relative to the MTL).
//!
//! Geometry comes from `tobj` (triangulated, one index per vertex so every vertex has one
//! texture coordinate). Every object and group is merged into one [`Mesh`]; each triangle
//! keeps its material in `tri_material`, and each `o` / `g` model is recorded as an
//! [`Object`] (tobj's model name).
//!
//! Conventions and decisions:
//! - OBJ's `vt` has `v` pointing up the image; the mesh convention has `(0, 0)` at the top-left,
//!   so `v` is flipped to `1 - v`.
//! - The MTL files are parsed here (not by tobj): `Kd` (one or three values), `d` / `Tr`
//!   (alpha), `map_Kd` with its options (`-s 1 1 1`, `-o …`, `-clamp on`, …) skipped, quotes
//!   stripped, backslashes read as folder separators. Texture paths are relative to the MTL
//!   file's folder; when that path does not exist, the bare file name is tried there (exporters
//!   often write the author's absolute path).
//! - When a `map_Kd` texture loads, the base colour is white (alpha from `d`): exporters write
//!   `Kd 0.8` or `Kd 1` beside a map almost always, and multiplying the painting by 0.8 would
//!   only darken the drawing. Without a texture the base colour is `Kd` (default 0.8 grey).
//! - Other maps (bump, specular, roughness, …) are never loaded; a warning is given only when a
//!   referenced file is missing.
//! - Vertex colours (`v x y z r g b`) are kept; values above 1 mean a 0–255 scale and are
//!   divided by 255. If only some vertices carry colours, colours are dropped with a warning.
//! - A missing or unreadable MTL or texture is a warning; the load goes on.
//! - The textures of the material libraries named in the first 64 KiB (where exporters write
//!   `mtllib`) are decoded beside the parse of the geometry, and taken from there when the
//!   materials are built; any other texture is decoded then. The result is the same either way.

use super::validate::check_mesh;
use super::{Loaded, Object};
use crate::mesh::{Material, Mesh};
use crate::{Error, Result, Warning};
use glam::{DVec2, DVec3};
use rayon::prelude::*;
use std::borrow::Cow;
use std::cell::RefCell;
use std::collections::HashMap;
use std::fs::File;
use std::io::Cursor;
use std::path::{Path, PathBuf};
use std::sync::Arc;

mod mtl;

use mtl::{
    MtlMaterial, PREFETCH_HEAD, Prefetched, build_material, load_mtl_libs, prefetch_textures,
};

/// Loads an OBJ file (every object merged).
pub fn load(path: &Path) -> Result<Loaded> {
    load_objects(path).map(|(loaded, _)| loaded)
}

/// Loads an OBJ file and the objects it holds (see [`Object`]).
///
/// The file is not read whole first: the parallel reader's tasks read their own pieces
/// (see `file_models`), so that reading overlaps parsing and no buffer of the file's size
/// is touched. Only when that reader declines is the file read whole, for tobj.
pub fn load_objects(path: &Path) -> Result<(Loaded, Vec<Object>)> {
    let file = File::open(path).map_err(|e| Error::io(path, e))?;
    from_source(path, Source::File(&file))
}

/// [`load_objects`] from the file's content: `path` only names the file in messages and
/// gives the folder that material libraries are looked up in.
pub fn from_bytes(path: &Path, bytes: &[u8]) -> Result<(Loaded, Vec<Object>)> {
    from_source(path, Source::Bytes(bytes))
}

/// Where the OBJ text comes from.
#[derive(Clone, Copy)]
enum Source<'a> {
    /// The whole text, in memory.
    Bytes(&'a [u8]),
    /// An open file (read by pieces).
    File(&'a File),
}

/// [`load_objects`] / [`from_bytes`] on either source.
fn from_source(path: &Path, source: Source) -> Result<(Loaded, Vec<Object>)> {
    let mut warnings = Vec::new();
    let dir = path.parent().unwrap_or(Path::new("")).to_path_buf();

    // tobj asks for each `mtllib`; we parse the MTL ourselves and hand tobj only the names, so
    // its material ids index `libs` one to one.
    let libs: RefCell<Vec<MtlMaterial>> = RefCell::new(Vec::new());
    let mtl_warnings: RefCell<Vec<Warning>> = RefCell::new(Vec::new());
    let mtl_files: RefCell<Vec<PathBuf>> = RefCell::new(Vec::new());
    let loader = |lib: &Path| {
        let found = load_mtl_libs(
            &dir,
            lib,
            &mut mtl_warnings.borrow_mut(),
            &mut mtl_files.borrow_mut(),
        );
        if found.is_empty() {
            return Err(tobj::LoadError::OpenFileFailed);
        }
        let mut libs = libs.borrow_mut();
        let start = libs.len();
        libs.extend(found);
        let names: Vec<tobj::Material> = libs[start..]
            .iter()
            .map(|m| tobj::Material {
                name: m.name.clone(),
                ..Default::default()
            })
            .collect();
        let map = names
            .iter()
            .enumerate()
            .map(|(i, m)| (m.name.clone(), i))
            .collect();
        Ok((names, map))
    };
    // The textures named near the top of the file are decoded beside the parse (they are
    // looked up there when the materials are built, see `Prefetched`).
    let head = match source {
        Source::Bytes(bytes) => Cow::Borrowed(&bytes[..bytes.len().min(PREFETCH_HEAD)]),
        // An unreadable head only means nothing is decoded ahead; the reading proper words
        // the error.
        Source::File(file) => {
            let mut head = Vec::new();
            let len = file.metadata().map_or(0, |m| m.len());
            let end = len.min(PREFETCH_HEAD as u64);
            if read_range(file, 0, end, &mut head, 0).is_err() {
                head.clear();
            }
            Cow::Owned(head)
        }
    };
    let mut prefetched = Prefetched::default();
    let parsed = rayon::in_place_scope(|scope| {
        scope.spawn(|_| prefetched = prefetch_textures(&head, &dir));
        parse_models(path, source, loader, &libs, &mtl_warnings, &mut warnings)
    });
    let models = parsed?;
    warnings.extend(mtl_warnings.into_inner());
    let libs = libs.into_inner();

    let mut sources = mtl_files.into_inner();
    let (mesh, objects) = merge_models(&models, &libs, prefetched, &mut warnings, &mut sources);
    check_mesh(path, &mesh)?;
    Ok((
        Loaded {
            mesh,
            warnings,
            sources,
            ..Loaded::default()
        },
        objects,
    ))
}

/// The models of the OBJ text `bytes` (`path` names it in errors): the parallel reader's, or
/// when it declines (invalid UTF-8, the forms the prescan rewrites, any error) the prescan's
/// and tobj's, which word the error. `libs` and `mtl_warnings` are the material loader's
/// (cleared before tobj reads again).
fn parse_models<ML>(
    path: &Path,
    source: Source,
    loader: ML,
    libs: &RefCell<Vec<MtlMaterial>>,
    mtl_warnings: &RefCell<Vec<Warning>>,
    warnings: &mut Vec<Warning>,
) -> Result<Vec<tobj::Model>>
where
    ML: Fn(&Path) -> tobj::MTLLoadResult + Copy,
{
    let fast = match source {
        Source::Bytes(bytes) => fast_models(bytes, loader),
        Source::File(file) => file_models(file, FAST_CHUNK, loader),
    };
    Ok(match fast {
        Some(models) => models,
        None => {
            libs.borrow_mut().clear();
            mtl_warnings.borrow_mut().clear();
            let bytes = match source {
                Source::Bytes(bytes) => Cow::Borrowed(bytes),
                Source::File(_) => Cow::Owned(std::fs::read(path).map_err(|e| Error::io(path, e))?),
            };
            let text = String::from_utf8_lossy(&bytes);
            let text = prescan(&text, warnings).map_err(|m| Error::bad_model(path, m))?;
            // `..Default::default()` covers the fields tobj adds behind its optional features.
            #[allow(clippy::needless_update)]
            let options = tobj::LoadOptions {
                triangulate: true,
                single_index: true,
                ignore_points: true,
                ignore_lines: true,
                ..Default::default()
            };
            tobj::load_obj_buf(&mut Cursor::new(text.as_bytes()), &options, loader)
                .map_err(|e| Error::bad_model(path, format!("not a readable OBJ file: {e}")))?
                .0
        }
    })
}

/// Checks face indices before tobj sees them (so an absurd index is an error with a line
/// number, not an arithmetic overflow inside tobj) and rewrites the few legal forms tobj
/// rejects: `vt u` (one value) and files where only some `v` lines carry colours.
fn prescan<'a>(text: &'a str, warnings: &mut Vec<Warning>) -> Result<Cow<'a, str>, String> {
    // Both passes run over line-aligned chunks in parallel; the second needs, per chunk, the
    // counts of the chunks before it (for relative indices and line numbers).
    let chunks = line_chunks(text, PRESCAN_CHUNK);
    let counts: Vec<LineCounts> = chunks.par_iter().map(|c| count_lines(c)).collect();
    let mut total = LineCounts::default();
    let mut before = Vec::with_capacity(counts.len());
    for c in &counts {
        before.push(total);
        total.add(c);
    }
    let LineCounts {
        v: nv,
        coloured,
        plain,
        short_vt,
        ..
    } = total;
    let totals = [total.v, total.vt, total.vn];
    let first_error = chunks
        .par_iter()
        .zip(&before)
        .map(|(c, b)| check_faces(c, b, &totals))
        .find_first(Option::is_some)
        .flatten();
    if let Some(e) = first_error {
        return Err(e);
    }
    let mixed_colours = coloured > 0 && plain > 0;
    if mixed_colours {
        warnings.push(Warning::PartialVertexColours {
            coloured,
            vertices: nv,
        });
    }
    if !mixed_colours && !short_vt {
        return Ok(Cow::Borrowed(text));
    }
    let mut out = String::with_capacity(text.len());
    for line in text.lines() {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            ["v", x, y, z, _, _, _, ..] if mixed_colours => {
                out.push_str(&format!("v {x} {y} {z}"));
            }
            ["vt", u] => out.push_str(&format!("vt {u} 0")),
            _ => out.push_str(line),
        }
        out.push('\n');
    }
    Ok(Cow::Owned(out))
}

/// Bytes of OBJ text per chunk of the parallel reader.
pub(super) const FAST_CHUNK: usize = 256 << 10;

/// tobj's models for the OBJ file `bytes` by the parallel reader ([`super::obj_par`]), or
/// `None` when the file is not UTF-8 or the reader declines it.
pub(super) fn fast_models<ML>(bytes: &[u8], loader: ML) -> Option<Vec<tobj::Model>>
where
    ML: Fn(&Path) -> tobj::MTLLoadResult,
{
    // A newline byte is never inside a UTF-8 sequence, so the chunks validate separately.
    let chunks: Vec<&str> = line_bounds(bytes, FAST_CHUNK)
        .into_par_iter()
        .map(|r| std::str::from_utf8(&bytes[r]).ok())
        .collect::<Option<_>>()?;
    super::obj_par::load_chunks(&chunks, loader)
}

/// [`fast_models`] on an open file, read by pieces: piece `k` holds the lines that start in
/// bytes `k·size .. (k+1)·size`, read by the task that parses it into a buffer its thread
/// keeps (so the file's text is never in memory whole, and reading overlaps parsing on the
/// cores). `None` also when a read fails (the caller then reads the file whole and words the
/// error).
pub(super) fn file_models<ML>(file: &File, size: usize, loader: ML) -> Option<Vec<tobj::Model>>
where
    ML: Fn(&Path) -> tobj::MTLLoadResult,
{
    let len = file.metadata().ok()?.len();
    let size = size.max(1) as u64;
    let parsed = (0..len.div_ceil(size))
        .into_par_iter()
        .map(|k| {
            PIECE.with_borrow_mut(|buf| {
                let lines = read_piece(file, len, k, size, buf).ok()?;
                super::obj_par::parse(std::str::from_utf8(buf.get(lines)?).ok()?)
            })
        })
        .collect::<Option<Vec<_>>>()?;
    super::obj_par::finish(parsed, loader)
}

thread_local! {
    /// The buffer a thread reads its pieces of an OBJ file into ([`file_models`]), kept for
    /// the next piece and the next file: fresh memory costs more than the reading.
    static PIECE: RefCell<Vec<u8>> = const { RefCell::new(Vec::new()) };
}

/// Bytes read at a time past a piece's end while looking for the end of its last line.
const TAIL_STEP: u64 = 4 << 10;

/// Reads into `buf` the lines of `file` (`len` bytes) that start in bytes
/// `k·size .. (k+1)·size`, returning where they are in `buf`: from just after the first
/// `\n` at or after byte `k·size − 1` (from byte 0 for `k = 0`) to just after the first
/// `\n` at or after byte `(k+1)·size − 1` (or the end of the file). The pieces `k = 0, 1, …`
/// are thus line-aligned and, one after the other, the whole file. `buf` keeps its length
/// (only grows), so that a reused buffer is not cleared every time.
fn read_piece(
    file: &File,
    len: u64,
    k: u64,
    size: u64,
    buf: &mut Vec<u8>,
) -> std::io::Result<std::ops::Range<usize>> {
    let start = k * size;
    let from = start.saturating_sub(1).min(len);
    let end = (start + size).min(len);
    let mut filled = read_range(file, from, end, buf, 0)?;
    let first = if k == 0 {
        0
    } else {
        match buf[..filled].iter().position(|&b| b == b'\n') {
            Some(i) => i + 1,
            // No line starts here: the one that does not end here began before.
            None => return Ok(0..0),
        }
    };
    // The last line runs on to its newline or the end of the file.
    let mut at = end;
    if first < filled && buf[filled - 1] != b'\n' {
        while at < len {
            let more = (at + TAIL_STEP).min(len);
            let scanned = filled;
            filled = read_range(file, at, more, buf, filled)?;
            at = more;
            if let Some(i) = buf[scanned..filled].iter().position(|&b| b == b'\n') {
                filled = scanned + i + 1;
                break;
            }
        }
    }
    Ok(first.min(filled)..filled)
}

/// Reads bytes `from..to` of `file` into `buf` at `at` (growing it if needed), returning the
/// end of what was read in `buf` (`at + to − from`); an error if the file is shorter.
fn read_range(
    file: &File,
    from: u64,
    to: u64,
    buf: &mut Vec<u8>,
    at: usize,
) -> std::io::Result<usize> {
    let n = usize::try_from(to.saturating_sub(from)).map_err(std::io::Error::other)?;
    let end = at + n;
    if buf.len() < end {
        buf.resize(end, 0);
    }
    read_exact_at(file, &mut buf[at..end], from)?;
    Ok(end)
}

/// Fills `buf` from byte `offset` of `file`, without moving the file's cursor (so that
/// threads can read one file at once).
#[cfg(unix)]
fn read_exact_at(file: &File, buf: &mut [u8], offset: u64) -> std::io::Result<()> {
    std::os::unix::fs::FileExt::read_exact_at(file, buf, offset)
}

/// Elsewhere no positioned reads: the pieces fail and the file is read whole.
#[cfg(not(unix))]
fn read_exact_at(_: &File, _: &mut [u8], _: u64) -> std::io::Result<()> {
    Err(std::io::Error::other("positioned reads are not available"))
}

/// Bytes of OBJ text per parallel prescan chunk.
const PRESCAN_CHUNK: usize = 1 << 20;

/// `text` cut into pieces of about `size` bytes, each ending just after a newline (the last
/// at the end of the text), so that their lines are the text's lines.
fn line_chunks(text: &str, size: usize) -> Vec<&str> {
    line_bounds(text.as_bytes(), size)
        .into_iter()
        .map(|r| &text[r])
        .collect()
}

/// The byte ranges of [`line_chunks`] in `bytes` (each ends just after a `\n` byte, the last
/// at the end).
fn line_bounds(bytes: &[u8], size: usize) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::with_capacity(bytes.len() / size.max(1) + 1);
    let mut start = 0;
    while start < bytes.len() {
        let mut end = (start + size.max(1)).min(bytes.len());
        while end < bytes.len() && bytes[end - 1] != b'\n' {
            end += 1;
        }
        out.push(start..end);
        start = end;
    }
    out
}

/// Per-chunk tallies of the prescan's first pass.
#[derive(Clone, Copy, Debug, Default)]
struct LineCounts {
    lines: u64,
    v: u64,
    vt: u64,
    vn: u64,
    coloured: u64,
    plain: u64,
    short_vt: bool,
}

impl LineCounts {
    fn add(&mut self, o: &LineCounts) {
        self.lines += o.lines;
        self.v += o.v;
        self.vt += o.vt;
        self.vn += o.vn;
        self.coloured += o.coloured;
        self.plain += o.plain;
        self.short_vt |= o.short_vt;
    }
}

fn count_lines(text: &str) -> LineCounts {
    let mut c = LineCounts::default();
    for line in text.lines() {
        c.lines += 1;
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => {
                c.v += 1;
                if words.count() >= 6 {
                    c.coloured += 1;
                } else {
                    c.plain += 1;
                }
            }
            Some("vt") => {
                c.vt += 1;
                c.short_vt |= words.count() == 1;
            }
            Some("vn") => c.vn += 1,
            _ => {}
        }
    }
    c
}

/// The first bad face corner of chunk `text`, which follows the lines counted in `before`;
/// `totals` are the whole file's vertex, texture-coordinate and normal counts.
fn check_faces(text: &str, before: &LineCounts, totals: &[u64; 3]) -> Option<String> {
    let mut so_far = [before.v, before.vt, before.vn];
    for (i, line) in text.lines().enumerate() {
        let lineno = before.lines as usize + i;
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => so_far[0] += 1,
            Some("vt") => so_far[1] += 1,
            Some("vn") => so_far[2] += 1,
            Some("f") | Some("l") => {
                for corner in words {
                    for (k, part) in corner.split('/').enumerate() {
                        if part.is_empty() {
                            continue;
                        }
                        let what = ["vertex", "texture coordinate", "normal"];
                        let (Some(kind), Ok(x)) = (what.get(k), part.parse::<i64>()) else {
                            return Some(format!(
                                "line {}: bad face corner '{corner}'",
                                lineno + 1
                            ));
                        };
                        let ok = match x {
                            0 => false,
                            x if x > 0 => x.unsigned_abs() <= totals[k],
                            x => x.unsigned_abs() <= so_far[k],
                        };
                        if !ok {
                            return Some(format!(
                                "line {}: face refers to {kind} {x}, which does not exist ({} defined)",
                                lineno + 1,
                                totals[k]
                            ));
                        }
                    }
                }
            }
            _ => {}
        }
    }
    None
}

/// Vertices of a model from which [`merge_models`] writes its vertex and triangle arrays
/// on two cores.
const PARALLEL_MERGE: usize = 1 << 14;

/// Merges tobj's models into one mesh; materials used by no triangle are not built. Each
/// model becomes an object named as tobj names it (from `o` / `g`); consecutive models of
/// the same name are one object (tobj starts a new model at every `usemtl`).
fn merge_models(
    models: &[tobj::Model],
    libs: &[MtlMaterial],
    mut prefetched: Prefetched,
    warnings: &mut Vec<Warning>,
    sources: &mut Vec<PathBuf>,
) -> (Mesh, Vec<Object>) {
    let any_uv = models.iter().any(|m| has_uvs(&m.mesh));
    let any_colour = models.iter().any(|m| has_colours(&m.mesh));
    let colour_scale = if models
        .iter()
        .filter(|m| has_colours(&m.mesh))
        .any(|m| m.mesh.vertex_color.iter().any(|&c| c > 1.0))
    {
        1.0 / 255.0
    } else {
        1.0
    };

    let mut materials: Vec<Material> = Vec::new();
    let mut slot: HashMap<Option<usize>, u32> = HashMap::new();
    let mut cache = HashMap::new();
    let mut mesh = Mesh::default();
    let mut uvless_textured = false;
    let mut objects: Vec<Object> = Vec::new();
    // Every array written once at its final size (growing one copies it into fresh memory).
    let n_vertices: usize = models.iter().map(|m| m.mesh.positions.len() / 3).sum();
    let n_triangles: usize = models.iter().map(|m| m.mesh.indices.len() / 3).sum();
    mesh.positions.reserve_exact(n_vertices);
    if any_uv {
        mesh.uvs.reserve_exact(n_vertices);
    }
    if any_colour {
        mesh.colors.reserve_exact(n_vertices);
    }
    mesh.triangles.reserve_exact(n_triangles);
    // The material of each model's triangles, written out at the end only if there are
    // several materials.
    let mut runs: Vec<(usize, u32)> = Vec::with_capacity(models.len());
    for model in models {
        let first = mesh.triangles.len();
        let m = &model.mesh;
        let lib = m.material_id.and_then(|i| libs.get(i));
        let key = lib.map(|_| m.material_id.unwrap_or(0));
        let mat_index = *slot.entry(key).or_insert_with(|| {
            materials.push(match lib {
                Some(l) => build_material(l, &mut cache, &mut prefetched, warnings, sources),
                None => Material::default(),
            });
            (materials.len() - 1) as u32
        });
        let Some(mat) = materials.get(mat_index as usize) else {
            continue;
        };
        let base = mesh.positions.len() as u32;
        let nv = m.positions.len() / 3;
        if any_uv && !has_uvs(m) {
            uvless_textured |= mat.texture.is_some();
        }
        let (positions, uvs) = (&mut mesh.positions, &mut mesh.uvs);
        let (colors, triangles) = (&mut mesh.colors, &mut mesh.triangles);
        let mut attributes = move || {
            positions.extend(
                m.positions
                    .chunks_exact(3)
                    .map(|p| DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64)),
            );
            if any_uv {
                if has_uvs(m) {
                    uvs.extend(
                        m.texcoords
                            .chunks_exact(2)
                            .map(|t| DVec2::new(t[0] as f64, 1.0 - t[1] as f64)),
                    );
                } else {
                    uvs.extend(std::iter::repeat_n(DVec2::ZERO, nv));
                }
            }
            if any_colour {
                if has_colours(m) {
                    colors.extend(m.vertex_color.chunks_exact(3).map(|c| {
                        [
                            c[0] * colour_scale,
                            c[1] * colour_scale,
                            c[2] * colour_scale,
                            1.0,
                        ]
                    }));
                } else {
                    colors.extend(std::iter::repeat_n(mat.base_color, nv));
                }
            }
        };
        let mut faces = move || {
            triangles.extend(
                m.indices
                    .chunks_exact(3)
                    .map(|t| [t[0] + base, t[1] + base, t[2] + base]),
            );
        };
        // A large model's vertices and triangles are written on two cores: the arrays are
        // fresh memory, whose first touch costs more than the conversion.
        if nv >= PARALLEL_MERGE {
            rayon::join(attributes, faces);
        } else {
            attributes();
            faces();
        }
        let end = mesh.triangles.len();
        runs.push((end - first, mat_index));
        match objects.last_mut() {
            Some(o) if o.name == model.name && o.triangles.end == first => o.triangles.end = end,
            _ => objects.push(Object {
                name: model.name.clone(),
                triangles: first..end,
            }),
        }
    }
    if !any_uv && materials.iter().any(|m| m.texture.is_some()) {
        uvless_textured = true;
    }
    if uvless_textured {
        warnings.push(Warning::NoFaceTexcoords);
    }
    if materials.len() > 1 {
        mesh.tri_material.reserve_exact(n_triangles);
        for (n, mat_index) in runs {
            mesh.tri_material.extend(std::iter::repeat_n(mat_index, n));
        }
    }
    mesh.materials = Arc::new(materials);
    (mesh, objects)
}

fn has_uvs(m: &tobj::Mesh) -> bool {
    !m.positions.is_empty() && m.texcoords.len() / 2 == m.positions.len() / 3
}

fn has_colours(m: &tobj::Mesh) -> bool {
    !m.positions.is_empty() && m.vertex_color.len() == m.positions.len()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::input::texture::png_bytes;
    use crate::io::input::validate::test_dir;
    use std::fs;

    const QUAD: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

    #[test]
    fn textured_quad_flips_v_and_uses_white_base() {
        let d = test_dir("obj-tex");
        fs::write(
            d.join("tex.png"),
            png_bytes(4, 2, |x, _| [x as u8, 0, 0, 255]),
        )
        .unwrap();
        fs::write(
            d.join("m.mtl"),
            "newmtl paint\nKd 0.8 0.8 0.8\nmap_Kd -s 1 1 1 -bm 0.5 tex.png\n",
        )
        .unwrap();
        let obj = format!(
            "mtllib m.mtl\n{QUAD}vt 0 0\nvt 1 0\nvt 1 1\nvt 0 0.25\nusemtl paint\nf 1/1 2/2 3/3 4/4\n"
        );
        fs::write(d.join("m.obj"), obj).unwrap();
        let l = load(&d.join("m.obj")).unwrap();
        assert!(l.warnings.is_empty(), "{:?}", l.warnings);
        let m = &l.mesh;
        assert_eq!(m.triangles.len(), 2);
        assert_eq!(m.positions.len(), 4);
        assert_eq!(m.uvs.len(), 4);
        // vertex 4 (0,1,0) had vt (0, 0.25) → (0, 0.75)
        let i = m.positions.iter().position(|p| *p == DVec3::Y).unwrap();
        assert_eq!(m.uvs[i], DVec2::new(0.0, 0.75));
        let mat = &m.materials[0];
        assert_eq!(mat.base_color, [1.0, 1.0, 1.0, 1.0]);
        let tex = mat.texture.as_ref().unwrap();
        assert_eq!((tex.width, tex.height), (4, 2));
        assert!(m.has_texture());
    }

    #[test]
    fn prefetched_textures_load_as_late_decoded_ones() {
        // Two materials, one with a good texture, one with a broken one: the same OBJ with its
        // `mtllib` on the first line (textures decoded beside the parse) and after 64 KiB of
        // comments (decoded when the materials are built) loads the same, warnings included.
        let d = test_dir("obj-prefetch");
        fs::write(
            d.join("tex.png"),
            png_bytes(3, 5, |x, y| [x as u8 * 40, y as u8 * 30, 7, 255]),
        )
        .unwrap();
        fs::write(d.join("broken.png"), b"\x89PNG not really").unwrap();
        fs::write(
            d.join("m.mtl"),
            "newmtl good\nmap_Kd tex.png\nnewmtl bad\nmap_Kd broken.png\n",
        )
        .unwrap();
        let body = format!(
            "{QUAD}vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl good\nf 1/1 2/2 3/3\nusemtl bad\nf 1/1 3/3 4/4\n"
        );
        let comments = "# padding\n".repeat(PREFETCH_HEAD / 10 + 1);
        fs::write(d.join("early.obj"), format!("mtllib m.mtl\n{body}")).unwrap();
        fs::write(
            d.join("late.obj"),
            format!("{comments}mtllib m.mtl\n{body}"),
        )
        .unwrap();
        let early_bytes = fs::read(d.join("early.obj")).unwrap();
        let late_bytes = fs::read(d.join("late.obj")).unwrap();
        assert_eq!(prefetch_textures(&early_bytes, &d).len(), 2);
        assert!(prefetch_textures(&late_bytes, &d).is_empty());
        let early = load(&d.join("early.obj")).unwrap();
        let late = load(&d.join("late.obj")).unwrap();
        assert_eq!(early.warnings, late.warnings);
        assert_eq!(early.warnings.len(), 1, "{:?}", early.warnings);
        assert!(
            early.warnings[0].to_string().contains("broken.png"),
            "{:?}",
            early.warnings
        );
        let (a, b) = (&early.mesh, &late.mesh);
        assert_eq!(a.triangles, b.triangles);
        assert_eq!(a.tri_material, b.tri_material);
        assert_eq!(a.materials.len(), 2);
        let tex = |m: &Mesh| {
            m.materials[0]
                .texture
                .as_ref()
                .map(|t| (t.width, t.height, t.rgba.clone()))
        };
        assert_eq!(tex(a), tex(b));
        assert_eq!(tex(a).map(|t| (t.0, t.1)), Some((3, 5)));
        assert!(a.materials[1].texture.is_none() && b.materials[1].texture.is_none());
    }

    #[test]
    fn missing_texture_and_maps_warn_and_keep_kd() {
        let d = test_dir("obj-missing");
        fs::write(
            d.join("m.mtl"),
            "newmtl a\nKd 0.5 0.25 0.125\nd 0.5\nmap_Kd \"C:\\\\scans\\\\gone.png\"\nmap_Bump nobump.png\n",
        )
        .unwrap();
        fs::write(
            d.join("m.obj"),
            format!("mtllib m.mtl\n{QUAD}usemtl a\nf 1 2 3 4\n"),
        )
        .unwrap();
        let l = load(&d.join("m.obj")).unwrap();
        assert_eq!(l.warnings.len(), 2, "{:?}", l.warnings);
        assert!(l.warnings[0].to_string().contains("gone.png"));
        assert!(l.warnings[1].to_string().contains("nobump.png"));
        assert_eq!(l.mesh.materials[0].base_color, [0.5, 0.25, 0.125, 0.5]);
        assert!(l.mesh.materials[0].texture.is_none());
    }

    #[test]
    fn missing_mtl_is_a_warning() {
        let d = test_dir("obj-nomtl");
        fs::write(
            d.join("m.obj"),
            format!("mtllib nothere.mtl\n{QUAD}usemtl x\nf 1 2 3\n"),
        )
        .unwrap();
        let l = load(&d.join("m.obj")).unwrap();
        assert_eq!(l.mesh.triangles.len(), 1);
        assert_eq!(l.warnings.len(), 1);
        assert!(l.warnings[0].to_string().contains("nothere.mtl"));
        assert_eq!(
            l.mesh.material(0).base_color,
            Material::default().base_color
        );
    }

    #[test]
    fn texture_found_by_bare_name_in_a_subfolder_mtl() {
        let d = test_dir("obj-sub");
        fs::create_dir_all(d.join("mats")).unwrap();
        fs::write(d.join("mats/t.png"), png_bytes(2, 3, |_, _| [1, 2, 3, 255])).unwrap();
        fs::write(
            d.join("mats/m.mtl"),
            "newmtl a\nmap_Kd D:\\old\\path\\t.png\n",
        )
        .unwrap();
        fs::write(
            d.join("m.obj"),
            format!("mtllib mats\\m.mtl\n{QUAD}vt 0 0\nusemtl a\nf 1/1 2/1 3/1\n"),
        )
        .unwrap();
        let l = load(&d.join("m.obj")).unwrap();
        assert!(l.warnings.is_empty(), "{:?}", l.warnings);
        let t = l.mesh.materials[0].texture.as_ref().unwrap();
        assert_eq!((t.width, t.height), (2, 3));
    }

    #[test]
    fn vertex_colours_and_two_materials_merge() {
        let d = test_dir("obj-col");
        fs::write(d.join("m.mtl"), "newmtl a\nKd 1 0 0\nnewmtl b\nKd 0 0 1\n").unwrap();
        let obj = "mtllib m.mtl\nv 0 0 0 255 0 0\nv 1 0 0 0 255 0\nv 1 1 0 0 0 255\nv 0 1 0 255 255 255\n\
                   o one\nusemtl a\nf 1 2 3\no two\nusemtl b\nf 1 3 4\n";
        fs::write(d.join("m.obj"), obj).unwrap();
        let l = load(&d.join("m.obj")).unwrap();
        let m = &l.mesh;
        assert_eq!(m.triangles.len(), 2);
        assert_eq!(m.colors.len(), m.positions.len());
        assert_eq!(m.tri_material.len(), 2);
        assert_eq!(m.material(0).base_color, [1.0, 0.0, 0.0, 1.0]);
        assert_eq!(m.material(1).base_color, [0.0, 0.0, 1.0, 1.0]);
        // 0–255 colours are scaled; vertex (1,0,0) is green
        let i = m.positions.iter().position(|p| *p == DVec3::X).unwrap();
        assert_eq!(m.colors[i], [0.0, 1.0, 0.0, 1.0]);
        assert_eq!(m.color_at(0, DVec3::new(0.0, 1.0, 0.0))[1], 1.0);
    }

    #[test]
    fn o_and_g_models_are_objects() {
        let d = test_dir("obj-objects");
        fs::write(d.join("m.mtl"), "newmtl a\nKd 1 0 0\nnewmtl b\nKd 0 0 1\n").unwrap();
        // "cup" changes material half way (tobj splits it; it stays one object), "saucer"
        // is a group, and the second "cup" is another object of the same name
        let obj = format!(
            "mtllib m.mtl\n{QUAD}o cup\nusemtl a\nf 1 2 3\nusemtl b\nf 1 3 4\n\
             g saucer\nf 1 2 4\nf 2 3 4\nf 1 2 3\no cup\nf 1 3 4\n"
        );
        fs::write(d.join("m.obj"), obj).unwrap();
        let (l, objects) = crate::io::load_model_objects(&d.join("m.obj")).unwrap();
        let o = |name: &str, triangles| Object {
            name: name.into(),
            triangles,
        };
        assert_eq!(
            objects,
            vec![o("cup", 0..2), o("saucer", 2..5), o("cup #2", 5..6)]
        );
        assert_eq!(l.mesh.triangles.len(), 6);
        let (s, note) =
            crate::io::select_objects(l, &objects, &["saucer".into()], &d.join("m.obj")).unwrap();
        assert!(note.is_none());
        assert_eq!(s.mesh.triangles.len(), 3);
    }

    #[test]
    fn bad_files_are_errors_naming_the_file() {
        let d = test_dir("obj-bad");
        let cases = [
            ("range.obj", format!("{QUAD}f 1 2 9\n")),
            ("zero.obj", format!("{QUAD}f 0 1 2\n")),
            (
                "rel.obj",
                format!("{QUAD}vt 0 0\nf 1/-9223372036854775807 2/1 3/1\n"),
            ),
            (
                "huge.obj",
                format!("{QUAD}vt 0 0\nf 1/9223372036854775807 2/1 3/1\n"),
            ),
            (
                "nan.obj",
                "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n".to_string(),
            ),
            ("empty.obj", QUAD.to_string()),
            ("garbage.obj", "v 1 2\nf 1 2 3\n".to_string()),
        ];
        for (name, text) in cases {
            fs::write(d.join(name), text).unwrap();
            let e = load(&d.join(name)).unwrap_err();
            let msg = e.to_string();
            assert!(msg.contains(name), "{msg}");
            assert!(!msg.contains('\n'), "{msg}");
            if name == "empty.obj" {
                assert!(matches!(e, Error::Degenerate { .. }), "{msg}");
            } else {
                assert!(matches!(e, Error::BadModel { .. }), "{msg}");
            }
        }
        assert!(matches!(load(&d.join("absent.obj")), Err(Error::Io { .. })));
    }

    #[test]
    fn prescan_over_many_chunks_counts_lines_and_indices_across_them() {
        assert_eq!(line_chunks("a\nbb\nc", 2), vec!["a\n", "bb\n", "c"]);
        assert_eq!(line_chunks("a\r\n\nb\n", 1), vec!["a\r\n", "\n", "b\n"]);
        assert!(line_chunks("", 4).is_empty());
        // ~3 MB: several chunks. Relative indices reach back across chunk borders.
        let n = 300_000;
        let mut text = String::new();
        for i in 0..n {
            text.push_str(&format!("v {i} 0 0\n"));
        }
        text.push_str(&format!("f 1 2 -{n}\nf -1 -2 -3\n"));
        assert!(line_chunks(&text, PRESCAN_CHUNK).len() > 2);
        assert!(prescan(&text, &mut Vec::new()).is_ok());
        let bad = format!("{text}f 1 2 -{}\n", n + 1);
        assert_eq!(
            prescan(&bad, &mut Vec::new()).err().as_deref(),
            Some(format!(
                "line {}: face refers to vertex -{}, which does not exist ({n} defined)",
                n + 3,
                n + 1
            ))
            .as_deref()
        );
        let late = format!("{text}f 1 2 {}\n{}f x\n", n + 1, "v 0 0 0\n");
        assert_eq!(
            prescan(&late, &mut Vec::new()).err().as_deref(),
            Some(format!("line {}: bad face corner 'x'", n + 5)).as_deref()
        );
    }

    #[test]
    fn real_evo_bowl_obj() {
        let p = Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../shared/data/rl-evo-bowl/evo_bowl_col.obj"
        ));
        if !p.exists() {
            crate::util::test_support::skip(&format!("{} is absent", p.display()));
            return;
        }
        let t = std::time::Instant::now();
        let l = load(p).unwrap();
        let (lo, hi) = l.mesh.bounds().unwrap();
        eprintln!(
            "evo_bowl_col.obj: {} triangles, {} vertices, bounds {lo:?}..{hi:?}, textured {}, colours {}, warnings {:?}, {:?}",
            l.mesh.triangles.len(),
            l.mesh.positions.len(),
            l.mesh.has_texture(),
            !l.mesh.colors.is_empty(),
            l.warnings,
            t.elapsed()
        );
        assert!(l.mesh.triangles.len() > 1000);
        assert!(!l.mesh.has_texture());
        assert!(l.mesh.area() > 0.0);
    }

    /// `read_piece` gives piece `k` exactly the lines (terminators included) that start in
    /// bytes `k·size .. (k+1)·size`, whatever the piece size and whatever the buffer held.
    #[test]
    fn file_pieces_are_the_lines_starting_in_them() {
        let d = test_dir("obj-pieces");
        let long = "v 1 2 3\r\nvt 0 0\r\n\r\nf 1 2 3\na rather longer line of words\n".repeat(3);
        let texts = [
            String::new(),
            "\n".into(),
            "a".into(),
            "a\n".into(),
            "ab\ncd".into(),
            "ab\ncd\n".into(),
            "\n\n\nx\n\n".into(),
            "one line without a newline at the end".into(),
            format!("{long}end"),
            "x".repeat(10_000) + "\ny\n",
        ];
        // Stale bytes, newlines among them, from an earlier piece.
        let mut buf = b"\n\nstale\n".to_vec();
        for (i, t) in texts.iter().enumerate() {
            let p = d.join(format!("{i}.obj"));
            fs::write(&p, t).unwrap();
            let file = File::open(&p).unwrap();
            let len = t.len() as u64;
            for size in [1u64, 2, 3, 5, 8, 13, 64, 1000, 1 << 20] {
                let n = len.div_ceil(size) as usize;
                let mut expected = vec![String::new(); n];
                let mut start = 0;
                for line in t.split_inclusive('\n') {
                    expected[start / size as usize].push_str(line);
                    start += line.len();
                }
                for (k, e) in expected.iter().enumerate() {
                    let r = read_piece(&file, len, k as u64, size, &mut buf).unwrap();
                    assert_eq!(&buf[r], e.as_bytes(), "text {i}, size {size}, piece {k}");
                }
            }
        }
    }

    /// The models of an OBJ file read by pieces of any size are those of its whole text, and
    /// a file the reader declines whole is declined by pieces too.
    #[test]
    fn file_pieces_parse_as_the_whole_text() {
        let d = test_dir("obj-piece-models");
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples");
        let mut texts: Vec<String> = ["vase", "bowl", "beaker", "cone"]
            .iter()
            .map(|n| fs::read_to_string(root.join(format!("{n}.obj"))).unwrap())
            .collect();
        let mut t = String::from("mtllib a.mtl\n");
        for i in 0..300 {
            t.push_str(&format!("v {i} {} 0.5\nvt 0.{i} 0.25\n", i % 7));
            if i >= 3 {
                t.push_str(&format!("f -1/-1 -2/-2 -3/{}\n", i % 5 + 1));
            }
            if i % 50 == 0 {
                t.push_str(&format!("o part{i}\nusemtl m{}\n", i % 3));
            }
        }
        texts.push(t);
        texts.push(format!("{QUAD}f 1 2 3\nf 1 2 9\n"));
        let loader = |_: &Path| Err(tobj::LoadError::OpenFileFailed);
        let mut declined = 0;
        for (i, t) in texts.iter().enumerate() {
            let p = d.join(format!("{i}.obj"));
            fs::write(&p, t).unwrap();
            let file = File::open(&p).unwrap();
            let whole = format!("{:?}", fast_models(t.as_bytes(), loader));
            declined += usize::from(whole == "None");
            for size in [1, 7, 100, 4096, FAST_CHUNK] {
                let pieces = format!("{:?}", file_models(&file, size, loader));
                assert!(pieces == whole, "text {i}, pieces of {size} bytes");
            }
        }
        assert_eq!(declined, 1);
    }

    /// Loading an OBJ file (by pieces) gives what loading its bytes gives: the mesh, the
    /// objects, the warnings, the error; also where the parallel reader declines and tobj
    /// reads or rejects the file.
    #[test]
    fn files_load_as_their_bytes() {
        let d = test_dir("obj-file-bytes");
        fs::write(
            d.join("tex.png"),
            png_bytes(4, 2, |x, y| [x as u8, y as u8, 9, 255]),
        )
        .unwrap();
        fs::write(
            d.join("m.mtl"),
            "newmtl paint\nmap_Kd tex.png\nnewmtl red\nKd 1 0 0\n",
        )
        .unwrap();
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples");
        let cases = [
            fs::read_to_string(root.join("vase.obj")).unwrap(),
            format!(
                "mtllib m.mtl\n{QUAD}vt 0 0\nvt 1 0\nvt 1 1\no a\nusemtl paint\nf 1/1 2/2 3/3\n\
                 o b\nusemtl red\nf 1 3 4\n"
            ),
            // Mixed vertex colours (read by tobj after the prescan, with a warning), a bad
            // index (an error), no faces (an error).
            "v 0 0 0 1 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".to_string(),
            format!("{QUAD}f 1 2 3\nf 1 2 9\n"),
            QUAD.to_string(),
        ];
        for (i, text) in cases.iter().enumerate() {
            let p = d.join(format!("{i}.obj"));
            fs::write(&p, text).unwrap();
            let by_file = load_objects(&p);
            let by_bytes = from_bytes(&p, text.as_bytes());
            match (by_file, by_bytes) {
                (Ok((a, oa)), Ok((b, ob))) => {
                    assert_eq!(format!("{:?}", a.mesh), format!("{:?}", b.mesh), "case {i}");
                    assert_eq!(a.warnings, b.warnings, "case {i}");
                    assert_eq!(oa, ob, "case {i}");
                }
                (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string(), "case {i}"),
                (a, b) => panic!("case {i}: {:?} / {:?}", a.err(), b.err()),
            }
        }
        let missing = d.join("missing.obj");
        let e = load_objects(&missing).unwrap_err().to_string();
        assert!(e.contains("missing.obj"), "{e}");
    }
}
