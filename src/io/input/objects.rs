//! Several objects in one model file: listing them and keeping one.
//!
//! A file often holds a whole scene (a tea set: pot, cups, saucers, …). The axis estimate
//! fits one surface of revolution to everything it is given, so the pipeline must see a
//! single vessel. The loaders record each object as a contiguous run of triangles
//! ([`Object`]); [`select_object`] keeps the one the user names, or else the largest by
//! surface area.

use super::{Loaded, Object};
use crate::mesh::Mesh;
use crate::params::{Field, ParamError};
use crate::{Error, Result};
use std::collections::HashSet;
use std::path::Path;

/// One object as `--list-objects` shows it.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectInfo {
    /// The object's name, unique in the file.
    pub name: String,
    /// Number of triangles.
    pub triangles: usize,
    /// Surface area, model units².
    pub area: f64,
    /// `area` over the summed area of all objects, 0..1 (0 when that sum is 0).
    pub share: f64,
}

/// Name given to the single object of a mesh whose loader recorded none.
const WHOLE: &str = "(whole model)";

/// Drops empty objects, names unnamed ones `object N` (1-based, file order) and makes
/// repeated names unique by appending ` #2`, ` #3`, … (the first keeps its name).
pub fn tidy(objects: &mut Vec<Object>) {
    objects.retain(|o| !o.triangles.is_empty());
    let mut seen: HashSet<String> = HashSet::new();
    for (i, o) in objects.iter_mut().enumerate() {
        let base = match o.name.trim() {
            "" => format!("object {}", i + 1),
            n => n.to_string(),
        };
        let mut name = base.clone();
        let mut k = 2;
        while seen.contains(&name) {
            name = format!("{base} #{k}");
            k += 1;
        }
        seen.insert(name.clone());
        o.name = name;
    }
}

/// `objects` tidied as [`tidy`] does, with their ranges clipped to `mesh`, or one object
/// covering the whole mesh when the list is empty.
fn objects_of(mesh: &Mesh, objects: &[Object]) -> Vec<Object> {
    let n = mesh.triangles.len();
    if objects.is_empty() {
        return vec![Object {
            name: WHOLE.into(),
            triangles: 0..n,
        }];
    }
    let mut objects: Vec<Object> = objects
        .iter()
        .map(|o| Object {
            name: o.name.clone(),
            triangles: o.triangles.start.min(n)..o.triangles.end.min(n),
        })
        .collect();
    tidy(&mut objects);
    objects
}

/// Area of the triangles `range` of `mesh`, summed in f64 (model units²).
fn range_area(mesh: &Mesh, range: &std::ops::Range<usize>) -> f64 {
    range.clone().map(|t| mesh.triangle_area(t)).sum()
}

/// Every object of `objects` (of `mesh`, see [`Object`]) with its triangle count, area and
/// share of the total area, in file order.
pub fn list_objects(mesh: &Mesh, objects: &[Object]) -> Vec<ObjectInfo> {
    let objects = objects_of(mesh, objects);
    let areas: Vec<f64> = objects
        .iter()
        .map(|o| range_area(mesh, &o.triangles))
        .collect();
    let total: f64 = areas.iter().sum();
    objects
        .into_iter()
        .zip(areas)
        .map(|(o, area)| ObjectInfo {
            triangles: o.triangles.len(),
            name: o.name,
            area,
            share: if total > 0.0 { area / total } else { 0.0 },
        })
        .collect()
}

/// Keeps one of the `objects` of `loaded` (as [`super::load_model_objects`] returns them):
/// the one called `name` (an [`Error::Param`] naming `path` and listing the available names
/// when there is none), or without a name the largest by surface area, with a note saying so
/// when there was a choice. With a single object the model is returned unchanged (and no
/// note). The kept mesh is compacted ([`Mesh::filter_triangles`]); warnings and units are
/// kept.
pub fn select_object(
    loaded: Loaded,
    objects: &[Object],
    name: Option<&str>,
    path: &Path,
) -> Result<(Loaded, Option<crate::Warning>)> {
    let infos = list_objects(&loaded.mesh, objects);
    let objects = objects_of(&loaded.mesh, objects);
    let (index, note) = match name {
        Some(want) => {
            let found = objects
                .iter()
                .position(|o| o.name == want)
                .or_else(|| objects.iter().position(|o| o.name.trim() == want.trim()));
            match found {
                Some(i) => (i, None),
                None => return Err(unknown(path, want, &objects)),
            }
        }
        None if objects.len() <= 1 => return Ok((loaded, None)),
        None => {
            // The first of equal largest areas wins, so the choice is deterministic.
            let mut best = 0;
            for (i, info) in infos.iter().enumerate() {
                if info.area > infos[best].area {
                    best = i;
                }
            }
            let note = crate::Warning::LargestObject {
                objects: objects.len(),
                name: objects[best].name.clone(),
                share: infos[best].share,
            };
            (best, Some(note))
        }
    };
    let range = objects[index].triangles.clone();
    if range == (0..loaded.mesh.triangles.len()) {
        return Ok((loaded, note));
    }
    let mesh = loaded.mesh.filter_triangles(|t| range.contains(&t));
    Ok((Loaded { mesh, ..loaded }, note))
}

/// The one-line error for an object name the file does not have.
fn unknown(path: &Path, want: &str, objects: &[Object]) -> Error {
    const SHOWN: usize = 30;
    let mut names: Vec<String> = objects
        .iter()
        .take(SHOWN)
        .map(|o| format!("{:?}", o.name))
        .collect();
    if objects.len() > SHOWN {
        names.push(format!("… and {} more", objects.len() - SHOWN));
    }
    Error::from(ParamError::new(
        Field::Object,
        format!(
            "{}: no object named {want:?}; the file has {}",
            path.display(),
            names.join(", ")
        )
        .replace(['\n', '\r'], " "),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    /// Three objects: "small" (one unit right triangle, area 0.5), "big" (a 2×2 square, area
    /// 4) and an empty one, plus a repeated name "small" for a second tiny triangle (area 0.5).
    fn scene() -> (Loaded, Vec<Object>) {
        let p = |x: f64, y: f64| DVec3::new(x, y, 0.0);
        let mesh = Mesh {
            positions: vec![
                p(0.0, 0.0),
                p(1.0, 0.0),
                p(0.0, 1.0),
                p(10.0, 0.0),
                p(12.0, 0.0),
                p(12.0, 2.0),
                p(10.0, 2.0),
                p(20.0, 0.0),
                p(21.0, 0.0),
                p(20.0, 1.0),
            ],
            triangles: vec![[0, 1, 2], [3, 4, 5], [3, 5, 6], [7, 8, 9]],
            ..Mesh::default()
        };
        let o = |name: &str, triangles| Object {
            name: name.into(),
            triangles,
        };
        let loaded = Loaded {
            mesh,
            ..Loaded::default()
        };
        let objects = vec![
            o("small", 0..1),
            o("big", 1..3),
            o("empty", 3..3),
            o("small", 3..4),
        ];
        (loaded, objects)
    }

    #[test]
    fn tidy_drops_empty_and_numbers_repeats() {
        let mut objects = scene().1;
        objects.push(Object {
            name: "small #2".into(),
            triangles: 4..5,
        });
        objects.push(Object {
            name: " ".into(),
            triangles: 5..6,
        });
        tidy(&mut objects);
        let names: Vec<&str> = objects.iter().map(|o| o.name.as_str()).collect();
        assert_eq!(
            names,
            ["small", "big", "small #2", "small #2 #2", "object 5"]
        );
        assert_eq!(objects[2].triangles, 3..4);
    }

    #[test]
    fn list_gives_counts_areas_and_shares() {
        let (s, objects) = scene();
        let l = list_objects(&s.mesh, &objects);
        assert_eq!(l.len(), 3);
        assert_eq!((l[1].name.as_str(), l[1].triangles), ("big", 2));
        assert!((l[1].area - 4.0).abs() < 1e-12);
        assert!((l[1].share - 0.8).abs() < 1e-12);
        assert!((l[2].share - 0.1).abs() < 1e-12);
        assert_eq!(l[2].name, "small #2");
    }

    #[test]
    fn largest_is_kept_without_a_name() {
        let (s, objects) = scene();
        let (l, note) = select_object(s, &objects, None, Path::new("s.gltf")).unwrap();
        assert_eq!(l.mesh.triangles.len(), 2);
        assert_eq!(l.mesh.positions.len(), 4);
        assert!((l.mesh.area() - 4.0).abs() < 1e-12);
        assert!(l.mesh.positions.iter().all(|p| p.x >= 10.0 && p.x <= 12.0));
        let note = note.unwrap().to_string();
        assert!(
            note.starts_with(
                "3 objects in the file: unrolling the largest, \"big\" (80 % of the area)"
            ),
            "{note}"
        );
        assert!(note.contains("--object NAME") && note.contains("--list-objects"));
    }

    #[test]
    fn named_object_is_kept_and_repeats_are_addressable() {
        let (s, objects) = scene();
        let (l, note) =
            select_object(s.clone(), &objects, Some("small #2"), Path::new("s.gltf")).unwrap();
        assert!(note.is_none());
        assert_eq!(l.mesh.triangles, vec![[0, 1, 2]]);
        assert_eq!(l.mesh.positions[0], DVec3::new(20.0, 0.0, 0.0));
        let (l, _) = select_object(s, &objects, Some("small"), Path::new("s.gltf")).unwrap();
        assert_eq!(l.mesh.triangles, vec![[0, 1, 2]]);
        assert_eq!(l.mesh.positions[1], DVec3::new(1.0, 0.0, 0.0));
    }

    #[test]
    fn unknown_name_is_a_one_line_error_listing_the_names() {
        let (s, objects) = scene();
        let e = select_object(s, &objects, Some("teapot"), Path::new("dir/s.gltf")).unwrap_err();
        assert!(matches!(e, Error::Param { .. }));
        let msg = e.to_string();
        assert!(!msg.contains('\n'), "{msg}");
        assert!(
            msg.contains("dir/s.gltf") && msg.contains("\"teapot\""),
            "{msg}"
        );
        assert!(msg.contains("\"small\", \"big\", \"small #2\""), "{msg}");
        assert!(!msg.contains("empty"), "{msg}");
    }

    #[test]
    fn one_object_or_none_recorded_is_unchanged() {
        let (s, _) = scene();
        let (l, note) = select_object(s.clone(), &[], None, Path::new("s.obj")).unwrap();
        assert!(note.is_none());
        assert_eq!(l.mesh.triangles, s.mesh.triangles);
        let whole = list_objects(&s.mesh, &[]);
        assert_eq!(whole.len(), 1);
        assert_eq!((whole[0].name.as_str(), whole[0].triangles), (WHOLE, 4));
        assert!((whole[0].share - 1.0).abs() < 1e-12);
        let all = [Object {
            name: "all".into(),
            triangles: 0..4,
        }];
        let (l, note) = select_object(s.clone(), &all, None, Path::new("s.obj")).unwrap();
        assert!(note.is_none());
        assert_eq!(l.mesh.positions, s.mesh.positions);
        let (l, _) = select_object(s.clone(), &all, Some("all"), Path::new("s.obj")).unwrap();
        assert_eq!(l.mesh.positions, s.mesh.positions);
    }
}
