//! glTF 2.0 (.gltf, .glb) loading: embedded and external images, base-colour texture, node transforms, primitives merged in world space.
//!
//! The JSON is parsed into `gltf::json` types, but everything after that is done here with
//! checked look-ups: the container (GLB chunks), buffers (`data:` URIs, external files, the GLB
//! binary chunk), accessors (any component type, normalised or not, strided, sparse) and
//! images. A malformed index or a short buffer is therefore an [`Error::BadModel`] naming the
//! file, never a panic, and a texture that does not decode is only a warning.
//!
//! What is read: every triangle primitive of the nodes of the default scene (all scenes when
//! none is named; all root nodes when there are no scenes), with the node transforms applied,
//! merged into one [`Mesh`] in world space, each node with a mesh recorded as an [`Object`]
//! (named after the node, else its mesh, else `node N`). Strips and fans are converted to triangles;
//! points and lines are skipped with a warning. Texture coordinates come from the set the
//! material's base-colour texture names; `COLOR_0` becomes vertex colours.
//!
//! Colour spaces: glTF's `baseColorFactor` and `COLOR_0` are linear, while [`Material`]'s base
//! colour is a display (sRGB-encoded) value like the texture it multiplies; both are encoded
//! with the sRGB transfer curve (alpha unchanged).

mod compressed;

use super::texture::{self, MAX_TEXTURE_SIDE};
use super::validate::check_mesh;
use super::{Loaded, Object};
use crate::mesh::{Material, Mesh, Texture};
use crate::params::Units;
use crate::{Error, Result, Warning};
use base64::Engine;
use glam::{DMat4, DQuat, DVec2, DVec3};
use gltf::json;
use gltf::json::validation::Checked;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Required extensions potroll can honour: quantised attributes are read like any other
/// accessor, and the material extensions only change shading, not the base colour.
fn extension_supported(name: &str) -> bool {
    name == "KHR_mesh_quantization"
        || name == "KHR_draco_mesh_compression"
        || name == "EXT_meshopt_compression"
        || name == "EXT_texture_webp"
        || name == "KHR_materials_unlit"
        || name == "KHR_materials_emissive_strength"
        || name == "KHR_materials_ior"
        || name == "KHR_materials_specular"
        || name == "KHR_materials_transmission"
        || name == "KHR_materials_volume"
        || name == "KHR_materials_clearcoat"
        || name == "KHR_materials_sheen"
}

/// Loads a .gltf or .glb file (every object merged).
pub fn load(path: &Path) -> Result<Loaded> {
    load_objects(path).map(|(loaded, _)| loaded)
}

/// Loads a .gltf or .glb file and the objects it holds (see [`Object`]).
pub fn load_objects(path: &Path) -> Result<(Loaded, Vec<Object>)> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    from_bytes(path, &bytes)
}

/// [`load_objects`] from the file's content: `path` only names the file in messages and
/// gives the folder that external buffers and images are looked up in.
pub fn from_bytes(path: &Path, bytes: &[u8]) -> Result<(Loaded, Vec<Object>)> {
    let bad = |m: String| Error::bad_model(path, m);
    let (json_bytes, blob) = if bytes.starts_with(b"glTF") {
        split_glb(bytes).map_err(bad)?
    } else {
        (bytes, None)
    };
    let root: json::Root = serde_json::from_slice(json_bytes)
        .map_err(|e| bad(format!("not a valid glTF document: {e}")))?;
    // The extensions' own fields are read from the plain JSON (the typed one drops them).
    let raw: serde_json::Value = serde_json::from_slice(json_bytes)
        .map_err(|e| bad(format!("not a valid glTF document: {e}")))?;
    if let Some(ext) = root
        .extensions_required
        .iter()
        .find(|e| !extension_supported(e))
    {
        let how = if ext == "KHR_texture_basisu" {
            "decompress its textures with `gltf-transform ktxdecompress IN.glb OUT.glb`"
        } else {
            "re-export the model without it"
        };
        return Err(bad(format!(
            "requires the glTF extension {ext}, which potroll cannot read ({how})"
        )));
    }
    let dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
    let buffers = load_buffers(&root, &raw, &dir, blob).map_err(bad)?;
    let decoded = compressed::meshopt_views(&raw, &buffers).map_err(bad)?;
    let mut ctx = Ctx {
        root: &root,
        raw: &raw,
        buffers: &buffers,
        decoded_views: &decoded,
        dir,
        warnings: Vec::new(),
        images: HashMap::new(),
        materials: Vec::new(),
        material_slot: HashMap::new(),
        chunks: Vec::new(),
        nodes: Vec::new(),
    };
    ctx.walk_scenes().map_err(bad)?;
    // The side files read: external buffers, then the images the materials used.
    let mut read_images: Vec<usize> = ctx.images.keys().copied().collect();
    read_images.sort_unstable();
    let mut sources: Vec<PathBuf> = Vec::new();
    let uris = root.buffers.iter().map(|b| b.uri.as_deref()).chain(
        read_images
            .iter()
            .map(|&i| root.images.get(i).and_then(|img| img.uri.as_deref())),
    );
    for file in uris.flatten().filter_map(|u| uri_file(u, &ctx.dir)) {
        if !sources.contains(&file) {
            sources.push(file);
        }
    }
    let Ctx {
        warnings,
        materials,
        chunks,
        nodes,
        ..
    } = ctx;
    // Chunk k's triangles start at first[k] in the merged mesh (merge keeps chunk order).
    let mut first = Vec::with_capacity(chunks.len() + 1);
    first.push(0usize);
    for c in &chunks {
        first.push(first[first.len() - 1] + c.triangles.len());
    }
    let objects = nodes
        .into_iter()
        .filter_map(|(name, r)| {
            Some(Object {
                name,
                triangles: *first.get(r.start)?..*first.get(r.end)?,
            })
        })
        .collect();
    let mesh = merge(chunks, materials);
    check_mesh(path, &mesh)?;
    Ok((
        Loaded {
            mesh,
            warnings,
            units: Some(Units::M),
            sources,
            ..Loaded::default()
        },
        objects,
    ))
}

/// Splits a GLB container into its JSON chunk and optional binary chunk.
fn split_glb(bytes: &[u8]) -> Result<(&[u8], Option<Vec<u8>>), String> {
    let word = |at: usize| -> Option<u32> {
        let b = bytes.get(at..at.checked_add(4)?)?;
        Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    };
    let version = word(4).ok_or("GLB header truncated")?;
    if version != 2 {
        return Err(format!("GLB version {version} (only 2 is supported)"));
    }
    let total = word(8).ok_or("GLB header truncated")? as usize;
    if total > bytes.len() {
        return Err(format!(
            "GLB truncated: header says {total} bytes, file has {}",
            bytes.len()
        ));
    }
    let mut at = 12;
    let mut json = None;
    let mut bin = None;
    while at + 8 <= total {
        let len = word(at).ok_or("GLB chunk header truncated")? as usize;
        let kind = word(at + 4).ok_or("GLB chunk header truncated")?;
        let data = bytes
            .get(at + 8..(at + 8).saturating_add(len))
            .filter(|_| at + 8 + len <= total)
            .ok_or("GLB chunk runs past the end of the file")?;
        match kind {
            0x4E4F_534A if json.is_none() => json = Some(data),
            0x004E_4942 if bin.is_none() => bin = Some(data.to_vec()),
            _ => {}
        }
        at += 8 + len;
    }
    Ok((json.ok_or("GLB has no JSON chunk")?, bin))
}

/// The bytes of every buffer, in order.
/// A buffer that only stands in for EXT_meshopt_compression data (`fallback: true`, no
/// URI) is empty: its views are decoded from the compressed buffer instead.
fn load_buffers(
    root: &json::Root,
    raw: &serde_json::Value,
    dir: &Path,
    blob: Option<Vec<u8>>,
) -> Result<Vec<Vec<u8>>, String> {
    let mut blob = blob;
    let mut out = Vec::with_capacity(root.buffers.len());
    for (i, b) in root.buffers.iter().enumerate() {
        let fallback = raw["buffers"][i]["extensions"]["EXT_meshopt_compression"]["fallback"]
            .as_bool()
            .unwrap_or(false);
        if fallback && b.uri.is_none() {
            out.push(Vec::new());
            continue;
        }
        let data = match &b.uri {
            None => blob.take().ok_or_else(|| {
                format!("buffer {i} refers to a GLB binary chunk that is missing")
            })?,
            Some(uri) => read_uri(uri, dir).map_err(|e| format!("buffer {i}: {e}"))?,
        };
        let want = b.byte_length.0;
        if (data.len() as u64) < want {
            return Err(format!(
                "buffer {i} is truncated: {} of {want} bytes",
                data.len()
            ));
        }
        out.push(data);
    }
    Ok(out)
}

/// The file a URI names relative to `dir` (percent-decoded), `None` for a `data:` URI.
fn uri_file(uri: &str, dir: &Path) -> Option<PathBuf> {
    if uri.starts_with("data:") {
        return None;
    }
    let name = percent_decode(uri.strip_prefix("file://").unwrap_or(uri)).replace('\\', "/");
    Some(dir.join(name))
}

/// The bytes a URI names: a base64 `data:` URI or a file relative to `dir` (percent-decoded).
fn read_uri(uri: &str, dir: &Path) -> Result<Vec<u8>, String> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (_, payload) = rest
            .split_once(";base64,")
            .ok_or("data URI is not base64")?;
        return base64::engine::general_purpose::STANDARD
            .decode(payload.trim())
            .map_err(|e| format!("bad base64 data URI: {e}"));
    }
    let name = percent_decode(uri.strip_prefix("file://").unwrap_or(uri)).replace('\\', "/");
    let file: PathBuf = dir.join(&name);
    std::fs::read(&file)
        .map_err(|e| format!("{}: {}", file.display(), crate::error::io_message(&e)))
}

/// Decodes `%XX` escapes (invalid escapes are kept as written).
fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = b
            .get(i + 1..i + 3)
            .and_then(|h| std::str::from_utf8(h).ok())
            .and_then(|h| u8::from_str_radix(h, 16).ok());
        match (b[i], hex) {
            (b'%', Some(v)) => {
                out.push(v);
                i += 3;
            }
            (c, _) => {
                out.push(c);
                i += 1;
            }
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Display value of a linear colour component (sRGB transfer curve).
fn linear_to_srgb(c: f32) -> f32 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.003_130_8 {
        12.92 * c
    } else if c >= 1.0 {
        1.0
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// One primitive's contribution, in world space.
struct Chunk {
    positions: Vec<DVec3>,
    uvs: Option<Vec<DVec2>>,
    colors: Option<Vec<[f32; 4]>>,
    triangles: Vec<[u32; 3]>,
    material: u32,
}

struct Ctx<'a> {
    root: &'a json::Root,
    /// The same document as plain JSON, for the extensions' fields.
    raw: &'a serde_json::Value,
    buffers: &'a [Vec<u8>],
    /// Buffer views decoded from EXT_meshopt_compression, by view index.
    decoded_views: &'a HashMap<usize, Vec<u8>>,
    dir: PathBuf,
    warnings: Vec<Warning>,
    /// Decoded images by glTF image index (`None`: failed, already warned).
    images: HashMap<usize, Option<Arc<Texture>>>,
    materials: Vec<Material>,
    /// glTF material index (`None`: the default material) → index in `materials`, plus the
    /// texture-coordinate set its base-colour texture reads.
    material_slot: HashMap<Option<usize>, (u32, Option<u32>)>,
    chunks: Vec<Chunk>,
    /// One entry per visited node with a mesh: its object name and the range of `chunks`
    /// its primitives produced.
    nodes: Vec<(String, std::ops::Range<usize>)>,
}

impl Ctx<'_> {
    fn walk_scenes(&mut self) -> Result<(), String> {
        let root = self.root;
        let roots: Vec<usize> = match root.scene {
            Some(s) => root
                .get(s)
                .ok_or_else(|| format!("default scene {} does not exist", s.value()))?
                .nodes
                .iter()
                .map(|n| n.value())
                .collect(),
            None if !root.scenes.is_empty() => root
                .scenes
                .iter()
                .flat_map(|s| s.nodes.iter().map(|n| n.value()))
                .collect(),
            None => {
                let mut is_child = vec![false; root.nodes.len()];
                for n in &root.nodes {
                    for c in n.children.iter().flatten() {
                        if let Some(f) = is_child.get_mut(c.value()) {
                            *f = true;
                        }
                    }
                }
                (0..root.nodes.len()).filter(|&i| !is_child[i]).collect()
            }
        };
        // Depth-first, with a depth bound (a tree cannot be deeper than its node count) and a
        // visit budget so a cyclic or exponentially shared hierarchy is an error, not a hang.
        let mut stack: Vec<(usize, DMat4, usize)> = roots
            .into_iter()
            .rev()
            .map(|n| (n, DMat4::IDENTITY, 0))
            .collect();
        let mut visits = 0usize;
        while let Some((n, parent, depth)) = stack.pop() {
            visits += 1;
            if depth > root.nodes.len() || visits > 1_000_000 {
                return Err("node hierarchy has a cycle".into());
            }
            let node = root
                .nodes
                .get(n)
                .ok_or_else(|| format!("node {n} does not exist"))?;
            let world = parent * node_matrix(node);
            if let Some(m) = node.mesh {
                let mesh = root
                    .get(m)
                    .ok_or_else(|| format!("node {n} refers to missing mesh {}", m.value()))?;
                let start = self.chunks.len();
                for (p, prim) in mesh.primitives.iter().enumerate() {
                    self.primitive(prim, (m.value(), p), &world)
                        .map_err(|e| format!("mesh {} primitive {p}: {e}", m.value()))?;
                }
                let name = [node.name.as_deref(), mesh.name.as_deref()]
                    .into_iter()
                    .flatten()
                    .map(str::trim)
                    .find(|s| !s.is_empty())
                    .map_or_else(|| format!("node {n}"), str::to_string);
                self.nodes.push((name, start..self.chunks.len()));
            }
            for c in node.children.iter().flatten().rev() {
                stack.push((c.value(), world, depth + 1));
            }
        }
        Ok(())
    }

    fn primitive(
        &mut self,
        prim: &json::mesh::Primitive,
        (mesh_i, prim_i): (usize, usize),
        world: &DMat4,
    ) -> Result<(), String> {
        use json::mesh::{Mode, Semantic};
        let mode = match prim.mode {
            Checked::Valid(m) => m,
            Checked::Invalid => return Err("unknown primitive mode".into()),
        };
        if matches!(
            mode,
            Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip
        ) {
            self.warnings.push(Warning::NotTriangles {
                mode: format!("{mode:?}"),
            });
            return Ok(());
        }
        let attr = |s: Semantic| prim.attributes.get(&Checked::Valid(s)).map(|a| a.value());
        let Some(pos_acc) = attr(Semantic::Positions) else {
            self.warnings.push(Warning::NoPositions);
            return Ok(());
        };
        let ext = &self.raw["meshes"][mesh_i]["primitives"][prim_i]["extensions"];
        let draco = match ext.get("KHR_draco_mesh_compression") {
            Some(d) => Some(compressed::Draco::decode(self, d)?),
            None => None,
        };
        let read = |this: &Self, semantic: &str, acc: usize| match &draco {
            Some(d) if d.has(semantic) => d.rows(this.root, semantic, acc),
            _ => this.read_accessor(acc),
        };
        let local = read(self, "POSITION", pos_acc).map_err(|e| format!("POSITION: {e}"))?;
        let n = local.len();
        let positions: Vec<DVec3> = local
            .iter()
            .map(|p| world.transform_point3(DVec3::new(p[0], p[1], p[2])))
            .collect();

        let indices: Vec<u32> = match (&draco, prim.indices) {
            (Some(d), _) => d.indices(),
            (None, Some(a)) => self
                .read_accessor(a.value())
                .map_err(|e| format!("indices: {e}"))?
                .iter()
                .map(|v| v[0] as u32)
                .collect(),
            (None, None) => (0..n as u32).collect(),
        };
        if let Some(bad) = indices.iter().find(|&&i| i as usize >= n) {
            return Err(format!("index {bad} out of range ({n} vertices)"));
        }
        let mut triangles = assemble(&indices, mode);
        if !indices.len().is_multiple_of(3) && mode == Mode::Triangles {
            self.warnings.push(Warning::TrailingIndices {
                count: indices.len() % 3,
            });
        }
        // A mirroring transform turns the faces inside out; keep them facing outward.
        if world.determinant() < 0.0 {
            for t in &mut triangles {
                t.swap(1, 2);
            }
        }

        let (material, uv_set) = self.material(prim.material.map(|m| m.value()))?;
        let uvs = match uv_set {
            None => None,
            Some(set) => match attr(Semantic::TexCoords(set)) {
                Some(a) => {
                    let t = read(self, &format!("TEXCOORD_{set}"), a)
                        .map_err(|e| format!("TEXCOORD_{set}: {e}"))?;
                    Some(t.iter().map(|v| DVec2::new(v[0], v[1])).collect::<Vec<_>>())
                }
                None => {
                    self.warnings.push(Warning::NoTexcoordSet { set });
                    None
                }
            },
        };
        let colors = match attr(Semantic::Colors(0)) {
            Some(a) => {
                let is_vec3 = matches!(
                    self.root.accessors.get(a).map(|x| x.type_),
                    Some(Checked::Valid(json::accessor::Type::Vec3))
                );
                let c = read(self, "COLOR_0", a).map_err(|e| format!("COLOR_0: {e}"))?;
                Some(
                    c.iter()
                        .map(|v| {
                            [
                                linear_to_srgb(v[0] as f32),
                                linear_to_srgb(v[1] as f32),
                                linear_to_srgb(v[2] as f32),
                                if is_vec3 {
                                    1.0
                                } else {
                                    v[3].clamp(0.0, 1.0) as f32
                                },
                            ]
                        })
                        .collect::<Vec<_>>(),
                )
            }
            None => None,
        };
        for (what, len) in [
            ("TEXCOORD", uvs.as_ref().map(Vec::len)),
            ("COLOR_0", colors.as_ref().map(Vec::len)),
        ] {
            if let Some(len) = len
                && len != n
            {
                return Err(format!("{what} has {len} entries for {n} vertices"));
            }
        }
        self.chunks.push(Chunk {
            positions,
            uvs,
            colors,
            triangles,
            material,
        });
        Ok(())
    }

    /// The potroll material for glTF material `index`, built on first use, and the texture
    /// coordinate set its (successfully decoded) base-colour texture reads.
    fn material(&mut self, index: Option<usize>) -> Result<(u32, Option<u32>), String> {
        if let Some(&slot) = self.material_slot.get(&index) {
            return Ok(slot);
        }
        let mut mat = Material::default();
        let mut uv_set = None;
        if let Some(i) = index {
            let m = self
                .root
                .materials
                .get(i)
                .ok_or_else(|| format!("material {i} does not exist"))?;
            let pbr = &m.pbr_metallic_roughness;
            let f = pbr.base_color_factor.0;
            mat.name = m.name.clone().unwrap_or_else(|| format!("material {i}"));
            mat.base_color = [
                linear_to_srgb(f[0]),
                linear_to_srgb(f[1]),
                linear_to_srgb(f[2]),
                f[3].clamp(0.0, 1.0),
            ];
            if let Some(info) = &pbr.base_color_texture {
                let t = info.index.value();
                // EXT_texture_webp names its WebP image in the extension; prefer it.
                let webp = self.raw["textures"][t]["extensions"]["EXT_texture_webp"]["source"]
                    .as_u64()
                    .map(|i| i as usize);
                let image = webp
                    .or_else(|| self.root.textures.get(t).map(|t| t.source.value()))
                    .ok_or_else(|| format!("texture {t} does not exist"))?;
                mat.texture = self.image(image, &mat.name);
                if mat.texture.is_some() {
                    uv_set = Some(info.tex_coord);
                }
            }
        }
        self.materials.push(mat);
        let slot = ((self.materials.len() - 1) as u32, uv_set);
        self.material_slot.insert(index, slot);
        Ok(slot)
    }

    /// Decodes image `i` once; failures become a warning and `None`.
    fn image(&mut self, i: usize, material: &str) -> Option<Arc<Texture>> {
        if let Some(t) = self.images.get(&i) {
            return t.clone();
        }
        let result = self.image_bytes(i).and_then(|(bytes, source)| {
            texture::decode(&bytes, &source, MAX_TEXTURE_SIDE, &mut self.warnings)
        });
        let t = match result {
            Ok(t) => Some(Arc::new(t)),
            Err(e) => {
                self.warnings.push(Warning::BaseColourImage {
                    material: material.to_string(),
                    image: i,
                    reason: e,
                });
                None
            }
        };
        self.images.insert(i, t.clone());
        t
    }

    fn image_bytes(&self, i: usize) -> Result<(Vec<u8>, String), String> {
        let img = self
            .root
            .images
            .get(i)
            .ok_or_else(|| format!("image {i} does not exist"))?;
        if let Some(v) = img.buffer_view {
            let bytes = self.view_bytes(v.value())?;
            let name = img
                .name
                .clone()
                .unwrap_or_else(|| format!("embedded image {i}"));
            return Ok((bytes.to_vec(), name));
        }
        let uri = img
            .uri
            .as_deref()
            .ok_or("image has neither uri nor bufferView")?;
        let name = if uri.starts_with("data:") {
            format!("data URI image {i}")
        } else {
            percent_decode(uri)
        };
        Ok((read_uri(uri, &self.dir)?, name))
    }

    /// The bytes of buffer view `view`: decoded from EXT_meshopt_compression, or the slice
    /// of its buffer, bounds-checked.
    fn view_bytes(&self, view: usize) -> Result<&[u8], String> {
        if let Some(d) = self.decoded_views.get(&view) {
            return Ok(d);
        }
        let v = self
            .root
            .buffer_views
            .get(view)
            .ok_or_else(|| format!("buffer view {view} does not exist"))?;
        let buf = self
            .buffers
            .get(v.buffer.value())
            .ok_or_else(|| format!("buffer {} does not exist", v.buffer.value()))?;
        let start = v.byte_offset.map_or(0, |o| o.0) as usize;
        buf.get(start..start.saturating_add(v.byte_length.0 as usize))
            .ok_or_else(|| format!("buffer view {view} runs past the end of its buffer"))
    }

    /// Reads accessor `i` as rows of up to 4 components (unused ones 0), integer components
    /// normalised to 0..1 (unsigned) or -1..1 (signed) when the accessor says so.
    fn read_accessor(&self, i: usize) -> Result<Vec<[f64; 4]>, String> {
        let acc = self
            .root
            .accessors
            .get(i)
            .ok_or_else(|| format!("accessor {i} does not exist"))?;
        let (Checked::Valid(ct), Checked::Valid(ty)) = (acc.component_type, acc.type_) else {
            return Err(format!("accessor {i} has an unknown type"));
        };
        let ct = ct.0;
        let dims = dimensions(ty).ok_or_else(|| format!("accessor {i}: matrices not supported"))?;
        let count = usize::try_from(acc.count.0).map_err(|_| "count too large")?;
        let mut rows = match acc.buffer_view {
            Some(v) => self.read_rows(
                v.value(),
                acc.byte_offset.map_or(0, |o| o.0),
                count,
                ct,
                dims,
                acc.normalized,
            )?,
            // Without a view the base values are zeros (only sparse entries are stored).
            None if count <= 1 << 24 => vec![[0.0; 4]; count],
            None => return Err(format!("accessor {i}: count {count} too large")),
        };
        if let Some(sparse) = &acc.sparse {
            let sc = usize::try_from(sparse.count.0).map_err(|_| "sparse count too large")?;
            let Checked::Valid(ict) = sparse.indices.component_type else {
                return Err(format!("accessor {i}: unknown sparse index type"));
            };
            let idx = self.read_rows(
                sparse.indices.buffer_view.value(),
                sparse.indices.byte_offset.0,
                sc,
                ict.0,
                1,
                false,
            )?;
            let vals = self.read_rows(
                sparse.values.buffer_view.value(),
                sparse.values.byte_offset.0,
                sc,
                ct,
                dims,
                acc.normalized,
            )?;
            for (k, v) in idx.iter().zip(vals) {
                let k = k[0] as usize;
                *rows
                    .get_mut(k)
                    .ok_or_else(|| format!("accessor {i}: sparse index {k} out of range"))? = v;
            }
        }
        Ok(rows)
    }

    /// Reads `count` elements of `dims` components of type `ct` from buffer view `view`,
    /// starting `offset` bytes in, bounds-checked against the view and its buffer.
    fn read_rows(
        &self,
        view: usize,
        offset: u64,
        count: usize,
        ct: json::accessor::ComponentType,
        dims: usize,
        normalized: bool,
    ) -> Result<Vec<[f64; 4]>, String> {
        use json::accessor::ComponentType as C;
        let v = self
            .root
            .buffer_views
            .get(view)
            .ok_or_else(|| format!("buffer view {view} does not exist"))?;
        let size = match ct {
            C::I8 | C::U8 => 1,
            C::I16 | C::U16 => 2,
            C::U32 | C::F32 => 4,
        };
        let elem = size * dims;
        let stride = v.byte_stride.map_or(elem, |s| s.0);
        if stride < elem {
            return Err(format!(
                "buffer view {view}: stride {stride} < element size {elem}"
            ));
        }
        let view_bytes = self.view_bytes(view)?;
        if count == 0 {
            return Ok(Vec::new());
        }
        let need = (count - 1)
            .checked_mul(stride)
            .and_then(|x| x.checked_add(elem))
            .and_then(|x| x.checked_add(offset as usize))
            .filter(|&x| x <= view_bytes.len())
            .ok_or_else(|| {
                format!("accessor data runs past the end of buffer view {view} (truncated file?)")
            })?;
        let data = &view_bytes[..need];
        let start = offset as usize;
        let mut out = Vec::with_capacity(count);
        for k in 0..count {
            let at = start + k * stride;
            let mut row = [0.0f64; 4];
            for (c, slot) in row.iter_mut().enumerate().take(dims) {
                let p = at + c * size;
                let b = data.get(p..p + size).ok_or("accessor read out of range")?;
                *slot = match ct {
                    C::I8 => {
                        let x = b[0] as i8 as f64;
                        if normalized { (x / 127.0).max(-1.0) } else { x }
                    }
                    C::U8 => {
                        let x = b[0] as f64;
                        if normalized { x / 255.0 } else { x }
                    }
                    C::I16 => {
                        let x = i16::from_le_bytes([b[0], b[1]]) as f64;
                        if normalized {
                            (x / 32767.0).max(-1.0)
                        } else {
                            x
                        }
                    }
                    C::U16 => {
                        let x = u16::from_le_bytes([b[0], b[1]]) as f64;
                        if normalized { x / 65535.0 } else { x }
                    }
                    C::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                    C::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                };
            }
            out.push(row);
        }
        Ok(out)
    }
}

fn dimensions(t: json::accessor::Type) -> Option<usize> {
    use json::accessor::Type as T;
    match t {
        T::Scalar => Some(1),
        T::Vec2 => Some(2),
        T::Vec3 => Some(3),
        T::Vec4 => Some(4),
        _ => None,
    }
}

/// The node's local transform: its matrix, or translation × rotation × scale.
fn node_matrix(node: &json::Node) -> DMat4 {
    if let Some(m) = node.matrix {
        return DMat4::from_cols_array(&m.map(|x| x as f64));
    }
    let t = node.translation.unwrap_or([0.0; 3]).map(|x| x as f64);
    let r = node
        .rotation
        .map_or([0.0, 0.0, 0.0, 1.0], |q| q.0)
        .map(|x| x as f64);
    let s = node.scale.unwrap_or([1.0; 3]).map(|x| x as f64);
    let q = DQuat::from_xyzw(r[0], r[1], r[2], r[3]);
    let q = if q.length_squared() > 0.0 {
        q.normalize()
    } else {
        DQuat::IDENTITY
    };
    DMat4::from_scale_rotation_translation(DVec3::from(s), q, DVec3::from(t))
}

/// Triangles from an index list in `mode` (strips and fans converted; in those, triangles
/// that repeat a vertex — restart padding — are dropped).
fn assemble(ix: &[u32], mode: json::mesh::Mode) -> Vec<[u32; 3]> {
    use json::mesh::Mode;
    let distinct = |t: &[u32; 3]| t[0] != t[1] && t[1] != t[2] && t[0] != t[2];
    match mode {
        Mode::TriangleStrip => (0..ix.len().saturating_sub(2))
            .map(|i| {
                if i % 2 == 0 {
                    [ix[i], ix[i + 1], ix[i + 2]]
                } else {
                    [ix[i + 1], ix[i], ix[i + 2]]
                }
            })
            .filter(distinct)
            .collect(),
        Mode::TriangleFan => (1..ix.len().saturating_sub(1))
            .map(|i| [ix[0], ix[i], ix[i + 1]])
            .filter(distinct)
            .collect(),
        _ => ix.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect(),
    }
}

/// Merges the primitives into one mesh. Missing texture coordinates are filled with 0 and
/// missing vertex colours with the primitive's base colour (which is what it would show).
fn merge(chunks: Vec<Chunk>, materials: Vec<Material>) -> Mesh {
    let any_uv = chunks.iter().any(|c| c.uvs.is_some());
    let any_colour = chunks.iter().any(|c| c.colors.is_some());
    let mut mesh = Mesh::default();
    for c in chunks {
        let base = mesh.positions.len() as u32;
        let n = c.positions.len();
        mesh.positions.extend(c.positions);
        if any_uv {
            match c.uvs {
                Some(uv) => mesh.uvs.extend(uv),
                None => mesh.uvs.extend(std::iter::repeat_n(DVec2::ZERO, n)),
            }
        }
        if any_colour {
            match c.colors {
                Some(col) => mesh.colors.extend(col),
                None => {
                    let fill = materials
                        .get(c.material as usize)
                        .map_or(Material::default().base_color, |m| m.base_color);
                    mesh.colors.extend(std::iter::repeat_n(fill, n));
                }
            }
        }
        for t in c.triangles {
            mesh.triangles.push(t.map(|v| v + base));
            mesh.tri_material.push(c.material);
        }
    }
    if materials.len() <= 1 {
        mesh.tri_material.clear();
    }
    mesh.materials = Arc::new(materials);
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::input::texture::png_bytes;
    use crate::io::input::validate::test_dir;
    use serde_json::json;
    use std::fs;

    /// A binary buffer under construction, with the JSON views and accessors describing it.
    #[derive(Default)]
    struct Builder {
        bin: Vec<u8>,
        views: Vec<serde_json::Value>,
        accessors: Vec<serde_json::Value>,
    }

    impl Builder {
        fn view(&mut self, bytes: &[u8]) -> usize {
            while !self.bin.len().is_multiple_of(4) {
                self.bin.push(0);
            }
            self.views.push(
                json!({"buffer": 0, "byteOffset": self.bin.len(), "byteLength": bytes.len()}),
            );
            self.bin.extend_from_slice(bytes);
            self.views.len() - 1
        }

        fn floats(&mut self, v: &[f32], ty: &str) -> usize {
            let bytes: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
            let n = match ty {
                "VEC2" => 2,
                "VEC3" => 3,
                _ => 4,
            };
            let view = self.view(&bytes);
            let mut a = json!({"bufferView": view, "componentType": 5126, "count": v.len() / n, "type": ty});
            if ty == "VEC3" {
                let (mut lo, mut hi) = ([f32::MAX; 3], [f32::MIN; 3]);
                for p in v.chunks(3) {
                    for k in 0..3 {
                        lo[k] = lo[k].min(p[k]);
                        hi[k] = hi[k].max(p[k]);
                    }
                }
                a["min"] = json!(lo);
                a["max"] = json!(hi);
            }
            self.accessors.push(a);
            self.accessors.len() - 1
        }

        fn u16s(&mut self, v: &[u16]) -> usize {
            let bytes: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
            let view = self.view(&bytes);
            self.accessors.push(json!({"bufferView": view, "componentType": 5123, "count": v.len(), "type": "SCALAR"}));
            self.accessors.len() - 1
        }

        fn u8s_normalised(&mut self, v: &[u8], ty: &str) -> usize {
            let view = self.view(v);
            let n = if ty == "VEC3" { 3 } else { 4 };
            self.accessors.push(json!({"bufferView": view, "componentType": 5121, "normalized": true, "count": v.len() / n, "type": ty}));
            self.accessors.len() - 1
        }
    }

    use crate::util::test_support::glb;

    /// A textured quad (embedded PNG) under a translated, scaled node, plus a second node
    /// instancing a vertex-coloured triangle under a parent rotated 90° about z.
    fn scene(b: &mut Builder, image: serde_json::Value) -> serde_json::Value {
        let pos = b.floats(&[0., 0., 0., 1., 0., 0., 1., 1., 0., 0., 1., 0.], "VEC3");
        let uv = b.floats(&[0., 1., 1., 1., 1., 0., 0., 0.], "VEC2");
        let idx = b.u16s(&[0, 1, 2, 0, 2, 3]);
        let tri = b.floats(&[0., 0., 0., 1., 0., 0., 0., 1., 0.], "VEC3");
        let col = b.u8s_normalised(&[255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 128], "VEC4");
        let s = std::f32::consts::FRAC_1_SQRT_2;
        json!({
            "asset": {"version": "2.0"},
            "scene": 0,
            "scenes": [{"nodes": [0, 1]}],
            "nodes": [
                {"mesh": 0, "translation": [10, 0, 0], "scale": [2, 2, 2]},
                {"rotation": [0, 0, s, s], "children": [2]},
                {"mesh": 1, "translation": [1, 0, 0]},
                {"mesh": 1, "translation": [100, 100, 100]}
            ],
            "meshes": [
                {"primitives": [{"attributes": {"POSITION": pos, "TEXCOORD_0": uv}, "indices": idx, "material": 0}]},
                {"primitives": [{"attributes": {"POSITION": tri, "COLOR_0": col}, "material": 1}]}
            ],
            "materials": [
                {"name": "painted", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "baseColorFactor": [1, 1, 1, 1]}},
                {"name": "plain", "pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.5, 0.5, 1]}}
            ],
            "textures": [{"source": 0}],
            "images": [image],
            "accessors": b.accessors,
            "bufferViews": b.views,
        })
    }

    fn check_scene(l: &Loaded, tex_expected: bool) {
        let m = &l.mesh;
        assert_eq!(m.triangles.len(), 3);
        assert_eq!(m.positions.len(), 7);
        // quad vertex 2 (1,1,0) scaled by 2 and moved by +10 x
        assert!(m.positions.contains(&DVec3::new(12.0, 2.0, 0.0)));
        // triangle vertex (1,0,0): +1 x in the child, then rotated 90° about z → (0, 2, 0)
        let near = |a: DVec3, b: DVec3| (a - b).length() < 1e-6;
        assert!(
            m.positions
                .iter()
                .any(|p| near(*p, DVec3::new(0.0, 2.0, 0.0)))
        );
        assert!(
            !m.positions.iter().any(|p| p.x > 50.0),
            "node 3 is not in the scene"
        );
        assert_eq!(m.uvs.len(), 7);
        assert_eq!(m.colors.len(), 7);
        assert_eq!(m.tri_material, vec![0, 0, 1]);
        // uv of (0,0,0) of the quad stays (0,1): glTF already has v down
        let i = m
            .positions
            .iter()
            .position(|p| *p == DVec3::new(10.0, 0.0, 0.0))
            .unwrap();
        assert_eq!(m.uvs[i], DVec2::new(0.0, 1.0));
        // colours of the triangle: red, green, blue with alpha 128/255
        assert_eq!(
            &m.colors[4..7],
            &[
                [1.0, 0.0, 0.0, 1.0],
                [0.0, 1.0, 0.0, 1.0],
                [0.0, 0.0, 1.0, 128.0 / 255.0]
            ]
        );
        // linear 0.5 → display ≈ 0.7354
        assert!((m.materials[1].base_color[0] - 0.735_357).abs() < 1e-4);
        assert_eq!(m.materials[0].texture.is_some(), tex_expected);
        if tex_expected {
            let t = m.materials[0].texture.as_ref().unwrap();
            assert_eq!((t.width, t.height), (3, 5));
        }
    }

    #[test]
    fn glb_with_embedded_texture_transforms_and_colours() {
        let d = test_dir("glb");
        let mut b = Builder::default();
        let png = png_bytes(3, 5, |_, _| [10, 20, 30, 255]);
        let iv = b.view(&png);
        let mut doc = scene(&mut b, json!({"bufferView": iv, "mimeType": "image/png"}));
        doc["buffers"] = json!([{"byteLength": b.bin.len()}]);
        fs::write(d.join("s.glb"), glb(&doc, &b.bin)).unwrap();
        let l = load(&d.join("s.glb")).unwrap();
        assert!(l.warnings.is_empty(), "{:?}", l.warnings);
        check_scene(&l, true);
    }

    #[test]
    fn gltf_with_external_bin_and_texture() {
        let d = test_dir("gltf-ext");
        let mut b = Builder::default();
        fs::create_dir_all(d.join("tex dir")).unwrap();
        fs::write(
            d.join("tex dir/t.png"),
            png_bytes(3, 5, |_, _| [1, 1, 1, 255]),
        )
        .unwrap();
        let mut doc = scene(&mut b, json!({"uri": "tex%20dir/t.png"}));
        doc["buffers"] = json!([{"byteLength": b.bin.len(), "uri": "s.bin"}]);
        fs::write(d.join("s.bin"), &b.bin).unwrap();
        fs::write(d.join("s.gltf"), serde_json::to_vec(&doc).unwrap()).unwrap();
        let l = load(&d.join("s.gltf")).unwrap();
        assert!(l.warnings.is_empty(), "{:?}", l.warnings);
        check_scene(&l, true);

        // the same with the buffer as a data URI and a missing image: a warning only
        let data = base64::engine::general_purpose::STANDARD.encode(&b.bin);
        doc["buffers"] = json!([{"byteLength": b.bin.len(), "uri": format!("data:application/octet-stream;base64,{data}")}]);
        doc["images"] = json!([{"uri": "gone.png"}]);
        fs::write(d.join("d.gltf"), serde_json::to_vec(&doc).unwrap()).unwrap();
        let l = load(&d.join("d.gltf")).unwrap();
        assert_eq!(l.warnings.len(), 1, "{:?}", l.warnings);
        assert!(l.warnings[0].to_string().contains("gone.png"));
        assert_eq!(l.mesh.triangles.len(), 3);
        assert!(!l.mesh.has_texture());

        // a broken embedded image is a warning too
        let bad = base64::engine::general_purpose::STANDARD.encode(b"\x89PNG garbage");
        doc["images"] = json!([{"uri": format!("data:image/png;base64,{bad}")}]);
        fs::write(d.join("b.gltf"), serde_json::to_vec(&doc).unwrap()).unwrap();
        let l = load(&d.join("b.gltf")).unwrap();
        assert_eq!(l.warnings.len(), 1, "{:?}", l.warnings);
    }

    #[test]
    fn nodes_with_meshes_are_objects() {
        let d = test_dir("gltf-objects");
        let mut b = Builder::default();
        let png = png_bytes(3, 5, |_, _| [10, 20, 30, 255]);
        let iv = b.view(&png);
        let mut doc = scene(&mut b, json!({"bufferView": iv, "mimeType": "image/png"}));
        doc["buffers"] = json!([{"byteLength": b.bin.len()}]);
        fs::write(d.join("s.glb"), glb(&doc, &b.bin)).unwrap();
        let (_, objects) = load_objects(&d.join("s.glb")).unwrap();
        // unnamed: "node N" by the node's index; node 1 (no mesh) and node 3 (not in the
        // scene) are none
        let o = |name: &str, triangles| Object {
            name: name.into(),
            triangles,
        };
        assert_eq!(objects, vec![o("node 0", 0..2), o("node 2", 2..3)]);
        // node name first, else the mesh name; a second primitive stays with its node
        doc["nodes"][0]["name"] = json!("pot");
        doc["meshes"][1]["name"] = json!("lid");
        let prim = doc["meshes"][0]["primitives"][0].clone();
        doc["meshes"][0]["primitives"] = json!([prim.clone(), prim]);
        fs::write(d.join("n.glb"), glb(&doc, &b.bin)).unwrap();
        let (l, objects) = load_objects(&d.join("n.glb")).unwrap();
        assert_eq!(objects, vec![o("pot", 0..4), o("lid", 4..5)]);
        let (one, note) = crate::io::select_objects(l, &objects, &[], &d.join("n.glb")).unwrap();
        assert!(note.unwrap().to_string().contains("\"pot\""));
        assert_eq!(one.mesh.triangles.len(), 4);
    }

    #[test]
    fn strips_fans_and_mirrors() {
        assert_eq!(
            assemble(&[0, 1, 2, 3], json::mesh::Mode::TriangleStrip),
            vec![[0, 1, 2], [2, 1, 3]]
        );
        assert_eq!(
            assemble(&[0, 1, 2, 3], json::mesh::Mode::TriangleFan),
            vec![[0, 1, 2], [0, 2, 3]]
        );
        assert!(assemble(&[0, 1, 1, 2], json::mesh::Mode::TriangleStrip).is_empty());
        let d = test_dir("gltf-mirror");
        let mut b = Builder::default();
        let pos = b.floats(&[0., 0., 0., 1., 0., 0., 0., 1., 0.], "VEC3");
        let doc = json!({
            "asset": {"version": "2.0"},
            "nodes": [{"mesh": 0, "scale": [-1, 1, 1]}],
            "meshes": [{"primitives": [{"attributes": {"POSITION": pos}}]}],
            "accessors": b.accessors, "bufferViews": b.views,
            "buffers": [{"byteLength": b.bin.len()}],
        });
        fs::write(d.join("m.glb"), glb(&doc, &b.bin)).unwrap();
        let l = load(&d.join("m.glb")).unwrap();
        assert_eq!(l.mesh.triangles, vec![[0, 2, 1]]);
        assert_eq!(l.mesh.positions[1], DVec3::new(-1.0, 0.0, 0.0));
    }

    #[test]
    fn bad_files_are_one_line_errors() {
        let d = test_dir("gltf-bad");
        let mut b = Builder::default();
        let pos = b.floats(&[0., 0., 0., 1., 0., 0., 0., 1., 0.], "VEC3");
        let idx = b.u16s(&[0, 1, 7]);
        let base = json!({
            "asset": {"version": "2.0"},
            "nodes": [{"mesh": 0}],
            "meshes": [{"primitives": [{"attributes": {"POSITION": pos}, "indices": idx}]}],
            "accessors": b.accessors, "bufferViews": b.views,
            "buffers": [{"byteLength": b.bin.len()}],
        });
        let full = glb(&base, &b.bin);
        let mut cases: Vec<(&str, Vec<u8>)> = vec![
            ("range.glb", full.clone()),
            ("cut.glb", full[..full.len() - 10].to_vec()),
            ("tiny.glb", b"glTF\x02\0\0\0".to_vec()),
            ("junk.gltf", b"{not json".to_vec()),
        ];
        let mut basisu = base.clone();
        basisu["extensionsRequired"] = json!(["KHR_texture_basisu"]);
        cases.push(("basisu.glb", glb(&basisu, &b.bin)));
        let mut short = base.clone();
        short["buffers"] = json!([{"byteLength": b.bin.len() + 100}]);
        cases.push(("short.glb", glb(&short, &b.bin)));
        let mut noidx = base.clone();
        noidx["meshes"][0]["primitives"][0]["indices"] = json!(42);
        cases.push(("noacc.glb", glb(&noidx, &b.bin)));
        let mut cyc = base.clone();
        cyc["nodes"] = json!([{"children": [1]}, {"children": [0], "mesh": 0}]);
        cyc["scenes"] = json!([{"nodes": [0]}]);
        cases.push(("cycle.glb", glb(&cyc, &b.bin)));
        let mut empty = base.clone();
        empty["nodes"] = json!([]);
        cases.push(("empty.glb", glb(&empty, &b.bin)));
        for (name, bytes) in cases {
            fs::write(d.join(name), bytes).unwrap();
            let e = load(&d.join(name)).unwrap_err();
            let msg = e.to_string();
            assert!(msg.contains(name) && !msg.contains('\n'), "{msg}");
            if name == "basisu.glb" {
                assert!(msg.contains("KHR_texture_basisu"), "{msg}");
            }
            if name == "empty.glb" {
                assert!(matches!(e, Error::Degenerate { .. }), "{msg}");
            }
        }
    }

    fn real(rel: &str) -> Option<PathBuf> {
        let p = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../shared/data")
            .join(rel);
        if p.exists() {
            Some(p)
        } else {
            crate::util::test_support::skip(&format!("{} is absent", p.display()));
            None
        }
    }

    fn report(name: &str, l: &Loaded, t: std::time::Duration) {
        let (lo, hi) = l.mesh.bounds().unwrap();
        let tex: Vec<String> = l
            .mesh
            .materials
            .iter()
            .filter_map(|m| {
                m.texture
                    .as_ref()
                    .map(|t| format!("{} {}×{}", t.source, t.width, t.height))
            })
            .collect();
        eprintln!(
            "{name}: {} triangles, {} vertices, bounds {lo:.4?}..{hi:.4?}, textures {tex:?}, warnings {:?}, {t:?}",
            l.mesh.triangles.len(),
            l.mesh.positions.len(),
            l.warnings
        );
    }

    #[test]
    fn real_dragon_glb() {
        let Some(p) = real("cma-jar-dragon-1986-85/dragon.glb") else {
            return;
        };
        let t = std::time::Instant::now();
        let l = load(&p).unwrap();
        report("dragon.glb", &l, t.elapsed());
        assert_eq!(l.mesh.triangles.len(), 20_412);
        assert!(l.mesh.has_texture());
        assert_eq!(l.mesh.uvs.len(), l.mesh.positions.len());
    }

    #[test]
    fn real_tea_set_gltf() {
        let Some(p) = real("polyhaven-tea-set-01/tea_set_01_1k.gltf") else {
            return;
        };
        let t = std::time::Instant::now();
        let l = load(&p).unwrap();
        report("tea_set_01_1k.gltf", &l, t.elapsed());
        assert!(l.mesh.triangles.len() > 1000);
        assert!(l.mesh.has_texture());
        let tex = l.mesh.materials[0].texture.as_ref().unwrap();
        assert_eq!(tex.source, "textures/tea_set_01_diff_1k.jpg");
        assert_eq!(tex.width, 1024);
        // the ten nodes are spread along x by their translations (about ±0.35 … 0.40)
        let (lo, hi) = l.mesh.bounds().unwrap();
        assert!(hi.x - lo.x > 0.7, "{lo:?} {hi:?}");
        let (_, objects) = crate::io::load_model_objects(&p).unwrap();
        for o in crate::io::list_objects(&l.mesh, &objects) {
            eprintln!(
                "  {}: {} triangles, {:.1} %",
                o.name,
                o.triangles,
                o.share * 100.0
            );
        }
        assert!(objects.len() >= 5, "{objects:?}");
        assert_eq!(
            objects.last().map(|o| o.triangles.end),
            Some(l.mesh.triangles.len())
        );
    }

    #[test]
    fn real_evo_bowl_gltf() {
        let Some(p) = real("rl-evo-bowl/evo_bowl.gltf") else {
            return;
        };
        let t = std::time::Instant::now();
        let l = load(&p).unwrap();
        report("evo_bowl.gltf", &l, t.elapsed());
        assert_eq!(l.mesh.triangles.len(), 23_730 / 3);
        assert_eq!(l.mesh.positions.len(), 4118);
        assert!(!l.mesh.has_texture());
        let (lo, hi) = l.mesh.bounds().unwrap();
        assert!((hi.y - 0.03063).abs() < 1e-4 && (lo.y + 0.03063).abs() < 1e-4);
    }

    #[test]
    fn real_potpourri_vessel_glb() {
        let Some(p) = real("malopolska-vessel-potpourri/vessel_for_potpourri.glb") else {
            return;
        };
        let t = std::time::Instant::now();
        let l = load(&p).unwrap();
        report("vessel_for_potpourri.glb", &l, t.elapsed());
        assert!(l.mesh.triangles.len() > 1000);
    }

    #[test]
    fn corrupted_bytes_never_panic() {
        let d = test_dir("gltf-fuzz");
        let mut b = Builder::default();
        let png = png_bytes(2, 2, |_, _| [10, 20, 30, 255]);
        let iv = b.view(&png);
        let mut doc = scene(&mut b, json!({"bufferView": iv, "mimeType": "image/png"}));
        doc["buffers"] = json!([{"byteLength": b.bin.len()}]);
        let good = glb(&doc, &b.bin);
        let p = d.join("f.glb");
        let mut loaded = 0;
        // The embedded PNG sits at the start of the binary chunk; corrupting its header can
        // claim a huge image, which the texture tests cover, so it is skipped here.
        let png_at = good.len() - b.bin.len();
        let skip_png = |i: &usize| !(png_at..png_at + png.len()).contains(i);
        for i in (0..good.len()).filter(skip_png).step_by(2) {
            for v in [0xFFu8, b'9'] {
                let mut bytes = good.clone();
                bytes[i] = v;
                fs::write(&p, &bytes).unwrap();
                loaded += load(&p).is_ok() as usize;
            }
        }
        for i in (0..good.len()).step_by(7) {
            fs::write(&p, &good[..i]).unwrap();
            assert!(load(&p).is_err());
        }
        assert!(loaded > 0);
    }
}
