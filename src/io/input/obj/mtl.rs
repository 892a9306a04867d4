//! The MTL side of the OBJ loader: material libraries parsed (the statements potroll uses),
//! their `map_Kd` textures resolved and decoded (ahead of the parse, see [`Prefetched`]), and
//! the potroll material built for each block.

use crate::Warning;
use crate::io::input::texture::{self, MAX_TEXTURE_SIDE};
use crate::mesh::{Material, Texture};
use rayon::prelude::*;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Bytes at the head of an OBJ file searched for `mtllib` statements whose textures are
/// decoded beside the parse: exporters write them on the first lines.
pub(super) const PREFETCH_HEAD: usize = 64 << 10;

/// Textures decoded ahead, by resolved file: the decoding's result and the warnings it gave.
/// Only a cache: a material takes its texture from here when its file is here (as if decoded
/// at that moment, warnings included), and decodes it itself otherwise.
pub(super) type Prefetched = HashMap<PathBuf, (Result<Texture, String>, Vec<Warning>)>;

/// The `map_Kd` textures of the material libraries named by `mtllib` lines in the first
/// [`PREFETCH_HEAD`] bytes of the OBJ text `bytes` (libraries looked up in `dir`, as the
/// loader does), decoded in parallel. Whatever goes wrong here (a missing library, a bad
/// image) is only left out or recorded: the loader meets it again and words it then.
pub(super) fn prefetch_textures(bytes: &[u8], dir: &Path) -> Prefetched {
    let head = String::from_utf8_lossy(&bytes[..bytes.len().min(PREFETCH_HEAD)]);
    let mut files: Vec<PathBuf> = Vec::new();
    let mut ignored = Vec::new();
    for line in head.lines() {
        let mut words = line.split_whitespace();
        if words.next() != Some("mtllib") {
            continue;
        }
        let lib = line.split_once(' ').unwrap_or_default().1.trim();
        for m in load_mtl_libs(dir, Path::new(lib), &mut ignored, &mut Vec::new()) {
            if let Some(file) = m.map_kd.as_deref().and_then(|n| resolve(&m.dir, n))
                && !files.contains(&file)
            {
                files.push(file);
            }
        }
    }
    files
        .into_par_iter()
        .map(|file| {
            let mut warnings = Vec::new();
            let texture = texture::load_file(&file, MAX_TEXTURE_SIDE, &mut warnings);
            (file, (texture, warnings))
        })
        .collect()
}

/// One `newmtl` block of an MTL file, with the folder its file names are relative to.
#[derive(Clone, Debug, Default)]
pub(super) struct MtlMaterial {
    pub(super) name: String,
    pub(super) kd: Option<[f32; 3]>,
    pub(super) alpha: f32,
    pub(super) map_kd: Option<String>,
    /// Other maps (`map_Bump`, `bump`, `map_Ks`, …): key and file name.
    pub(super) other_maps: Vec<(String, String)>,
    pub(super) dir: PathBuf,
}

/// Reads the MTL file(s) a `mtllib` line names, relative to the OBJ's folder `dir`. A line
/// may name several files separated by spaces, or one name containing spaces.
pub(super) fn load_mtl_libs(
    dir: &Path,
    lib: &Path,
    warnings: &mut Vec<Warning>,
    read: &mut Vec<PathBuf>,
) -> Vec<MtlMaterial> {
    let whole = clean_file_name(&lib.to_string_lossy());
    let names: Vec<String> = if resolve(dir, &whole).is_some() || !whole.contains(' ') {
        vec![whole]
    } else {
        whole.split_whitespace().map(clean_file_name).collect()
    };
    let mut out = Vec::new();
    for name in names {
        let Some(file) = resolve(dir, &name) else {
            warnings.push(Warning::MaterialLibraryNotFound { name });
            continue;
        };
        match std::fs::read(&file) {
            Ok(bytes) => {
                if !read.contains(&file) {
                    read.push(file.clone());
                }
                let mtl_dir = file.parent().unwrap_or(Path::new("")).to_path_buf();
                out.extend(parse_mtl(&String::from_utf8_lossy(&bytes), &mtl_dir));
            }
            Err(e) => warnings.push(Warning::MaterialLibraryUnreadable {
                reason: crate::error::io_message(&e),
                file,
            }),
        }
    }
    out
}

/// Parses the MTL statements potroll uses; everything else is ignored.
pub(super) fn parse_mtl(text: &str, dir: &Path) -> Vec<MtlMaterial> {
    let mut out: Vec<MtlMaterial> = Vec::new();
    let mut has_d = false;
    for line in text.lines() {
        let line = line.trim();
        let (key, rest) = line
            .split_once(char::is_whitespace)
            .map_or((line, ""), |(k, r)| (k, r.trim()));
        if key == "newmtl" {
            out.push(MtlMaterial {
                name: rest.to_string(),
                alpha: 1.0,
                dir: dir.to_path_buf(),
                ..Default::default()
            });
            has_d = false;
            continue;
        }
        let Some(m) = out.last_mut() else { continue };
        let numbers: Vec<f32> = rest
            .split_whitespace()
            .map_while(|w| w.parse::<f32>().ok())
            .filter(|x| x.is_finite())
            .collect();
        match key {
            "Kd" => match numbers.as_slice() {
                [r, g, b, ..] => m.kd = Some([*r, *g, *b]),
                [r] => m.kd = Some([*r; 3]),
                _ => {}
            },
            "d" => {
                if let Some(d) = numbers.first() {
                    m.alpha = d.clamp(0.0, 1.0);
                    has_d = true;
                }
            }
            "Tr" if !has_d => {
                if let Some(t) = numbers.first() {
                    m.alpha = (1.0 - t).clamp(0.0, 1.0);
                }
            }
            "map_Kd" => m.map_kd = map_file_name(rest),
            _ => {
                let lower = key.to_ascii_lowercase();
                let is_map = lower.starts_with("map_")
                    || ["bump", "disp", "decal", "refl", "norm"].contains(&lower.as_str());
                if is_map && let Some(file) = map_file_name(rest) {
                    m.other_maps.push((key.to_string(), file));
                }
            }
        }
    }
    out
}

/// The file name of a texture statement's arguments, skipping options such as `-s 1 1 1`,
/// `-bm 0.5`, `-clamp on`, and stripping quotes.
pub(super) fn map_file_name(args: &str) -> Option<String> {
    let words: Vec<&str> = args.split_whitespace().collect();
    let mut i = 0;
    while let Some(w) = words.get(i) {
        if !w.starts_with('-') || w.len() < 2 {
            break;
        }
        // Up to this many numeric (or on/off) arguments follow each option.
        let (max_args, numeric) = match *w {
            "-o" | "-s" | "-t" => (3, true),
            "-mm" => (2, true),
            "-boost" | "-texres" | "-bm" => (1, true),
            "-blendu" | "-blendv" | "-clamp" | "-cc" | "-imfchan" | "-type" => (1, false),
            _ => (0, true),
        };
        i += 1;
        let mut taken = 0;
        while taken < max_args {
            match words.get(i) {
                Some(a) if !numeric || a.parse::<f64>().is_ok() => {
                    i += 1;
                    taken += 1;
                }
                _ => break,
            }
        }
    }
    let name = clean_file_name(&words.get(i..)?.join(" "));
    (!name.is_empty()).then_some(name)
}

/// Strips surrounding quotes and reads backslashes as folder separators.
pub(super) fn clean_file_name(name: &str) -> String {
    let name = name.trim();
    let name = name
        .strip_prefix('"')
        .and_then(|n| n.strip_suffix('"'))
        .or_else(|| name.strip_prefix('\'').and_then(|n| n.strip_suffix('\'')))
        .unwrap_or(name);
    name.replace('\\', "/")
}

/// The existing file `name` names relative to `dir`, else the bare file name in `dir`.
pub(super) fn resolve(dir: &Path, name: &str) -> Option<PathBuf> {
    if name.is_empty() {
        return None;
    }
    let direct = dir.join(name);
    if direct.is_file() {
        return Some(direct);
    }
    let base = Path::new(name).file_name()?;
    let fallback = dir.join(base);
    fallback.is_file().then_some(fallback)
}

/// Builds the potroll material for one MTL block, loading its `map_Kd` (cached by path).
pub(super) fn build_material(
    m: &MtlMaterial,
    cache: &mut HashMap<PathBuf, Option<Arc<Texture>>>,
    prefetched: &mut Prefetched,
    warnings: &mut Vec<Warning>,
    sources: &mut Vec<PathBuf>,
) -> Material {
    let mut texture = None;
    if let Some(name) = &m.map_kd {
        match resolve(&m.dir, name) {
            None => warnings.push(Warning::TextureNotFound {
                material: m.name.clone(),
                name: name.clone(),
                dir: m.dir.clone(),
            }),
            Some(file) => {
                if !cache.contains_key(&file) {
                    sources.push(file.clone());
                }
                texture = cache
                    .entry(file.clone())
                    .or_insert_with(|| {
                        let decoded = match prefetched.remove(&file) {
                            Some((texture, given)) => {
                                warnings.extend(given);
                                texture
                            }
                            None => texture::load_file(&file, MAX_TEXTURE_SIDE, warnings),
                        };
                        match decoded {
                            Ok(t) => Some(Arc::new(t)),
                            Err(e) => {
                                warnings.push(Warning::TextureUnreadable {
                                    material: m.name.clone(),
                                    reason: e,
                                });
                                None
                            }
                        }
                    })
                    .clone();
            }
        }
    }
    for (key, name) in &m.other_maps {
        if resolve(&m.dir, name).is_none() {
            warnings.push(Warning::UnusedMapMissing {
                material: m.name.clone(),
                key: key.clone(),
                name: name.clone(),
            });
        }
    }
    let rgb = if texture.is_some() {
        [1.0; 3]
    } else {
        m.kd.unwrap_or([0.8; 3])
    };
    Material {
        name: m.name.clone(),
        base_color: [rgb[0], rgb[1], rgb[2], m.alpha],
        texture,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn map_option_parsing() {
        assert_eq!(
            map_file_name("-s 1 1 1 tex.png").as_deref(),
            Some("tex.png")
        );
        assert_eq!(
            map_file_name("-clamp on -o 0.5 my tex.png").as_deref(),
            Some("my tex.png")
        );
        assert_eq!(
            map_file_name("\"a b\\c.jpg\"").as_deref(),
            Some("a b/c.jpg")
        );
        assert_eq!(map_file_name("-bm 0.3"), None);
    }
}
