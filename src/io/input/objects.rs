//! Several objects in one model file: listing them and keeping the vessel's.
//!
//! A file often holds a whole scene (a tea set: pot, cups, saucers, …; a scan on its
//! pedestal, in several atlas parts, with a label card). The axis estimate fits one surface
//! of revolution to everything it is given, so the pipeline must see a single vessel. The
//! loaders record each object as a contiguous run of triangles ([`Object`]);
//! [`select_objects`] keeps the ones the user names, or else the vessel
//! [`crate::analysis::assembly::assemble`] finds (its parts and lids).

use super::{Loaded, Object};
use crate::analysis::assembly::{Role, assemble};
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

/// Which objects a run used and which it left out, and why (in the report).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct ObjectsUsed {
    /// The objects unrolled, in file order (empty when the file has a single object).
    pub used: Vec<String>,
    /// The objects left out, each with the reason.
    pub left_out: Vec<LeftOut>,
    /// The triangles of the kept mesh that are a lid or knob of the vessel (its axis is
    /// found with them, the profile draws them, the rollout leaves them out).
    #[serde(skip)]
    pub lid_triangles: Vec<std::ops::Range<usize>>,
}

impl ObjectsUsed {
    /// Whether nothing was chosen (a file of one object).
    pub fn is_empty(&self) -> bool {
        self.used.is_empty() && self.left_out.is_empty()
    }
}

/// An object left out of the run.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct LeftOut {
    /// The object's name (unique in the file, see [`tidy`]).
    pub name: String,
    /// Why it was left out, in a few words ("box-like: a plinth, pedestal or box", …).
    pub reason: String,
}

/// Why an object was left out when the objects asked for ([`crate::params::Params::objects`])
/// are not one vessel of the file.
pub const NOT_ASKED_FOR: &str = "not asked for (parameter object)";

/// The word `--object` takes for every object of the file (unless an object has that name).
pub const ALL: &str = "all";

/// Keeps the objects of `loaded` (as [`super::load_model_objects`] returns them) that
/// `names` asks for: those named (a union; an [`Error::Param`] naming `path` and listing the
/// available names for a name the file does not have), every object for [`ALL`], or without
/// names the default vessel [`crate::analysis::assembly::assemble`] finds, with a note saying
/// what was used and what left out when there was a choice. With a single object the model
/// is returned unchanged (and no note). The kept mesh is compacted
/// ([`crate::mesh::Mesh::filter_triangles`]); warnings and units are kept, and
/// [`Loaded::objects`] says what was used.
pub fn select_objects(
    loaded: Loaded,
    objects: &[Object],
    names: &[String],
    path: &Path,
) -> Result<(Loaded, Option<crate::Warning>)> {
    let objects = objects_of(&loaded.mesh, objects);
    if objects.len() <= 1 && names.iter().all(|n| n == ALL) {
        return Ok((loaded, None));
    }
    let mut keep = vec![false; objects.len()];
    let mut lid = vec![false; objects.len()];
    let mut note = None;
    let mut reasons: Vec<Option<String>> = vec![None; objects.len()];
    let by_name = |want: &str| {
        objects
            .iter()
            .position(|o| o.name == want)
            .or_else(|| objects.iter().position(|o| o.name.trim() == want.trim()))
    };
    if names.is_empty() {
        let ranges: Vec<_> = objects.iter().map(|o| o.triangles.clone()).collect();
        let asm = assemble(&loaded.mesh, &ranges);
        match asm.vessels.first() {
            Some(v) => {
                for i in v.used() {
                    keep[i] = true;
                }
                for &i in &v.lids {
                    lid[i] = true;
                }
                for (i, r) in reasons.iter_mut().enumerate() {
                    let role = asm.role(0, i);
                    if !role.is_used() {
                        *r = Some(role.reason().to_string());
                    }
                }
                note = Some(vessel_note(&objects, &keep, &lid, &reasons));
            }
            None => {
                let infos = list_objects(&loaded.mesh, &objects);
                // The first of equal largest areas wins, so the choice is deterministic.
                let mut best = 0;
                for (i, info) in infos.iter().enumerate() {
                    if info.area > infos[best].area {
                        best = i;
                    }
                }
                keep[best] = true;
                for (i, r) in reasons.iter_mut().enumerate() {
                    if i != best {
                        *r = Some("no vessel found: the largest object was taken".into());
                    }
                }
                note = Some(crate::Warning::LargestObject {
                    objects: objects.len(),
                    name: objects[best].name.clone(),
                    share: infos[best].share,
                });
            }
        }
    } else {
        for want in names {
            match by_name(want) {
                Some(i) => keep[i] = true,
                None if want == ALL => keep.iter_mut().for_each(|k| *k = true),
                None => return Err(unknown(path, want, &objects)),
            }
        }
        let asked: Vec<usize> = (0..objects.len()).filter(|&i| keep[i]).collect();
        // The objects asked for are exactly one vessel of the file (as `--each-vessel`
        // asks): its lids are lids, and the others are left out for what they are.
        let whole = (asked.len() < objects.len()).then(|| {
            let ranges: Vec<_> = objects.iter().map(|o| o.triangles.clone()).collect();
            assemble(&loaded.mesh, &ranges)
        });
        let vessel = whole
            .as_ref()
            .and_then(|asm| Some((asm, asm.vessels.iter().position(|v| v.used() == asked)?)));
        for (i, r) in reasons.iter_mut().enumerate() {
            if !keep[i] {
                *r = Some(match vessel {
                    Some((asm, v)) => asm.role(v, i).reason().to_string(),
                    None => NOT_ASKED_FOR.into(),
                });
            }
        }
        if let Some((asm, v)) = vessel {
            for &i in &asm.vessels[v].lids {
                lid[i] = true;
            }
        } else if asked.len() > 1 {
            // Among the objects asked for, a lid of another is still a lid.
            let ranges: Vec<_> = asked
                .iter()
                .map(|&i| objects[i].triangles.clone())
                .collect();
            let asm = assemble(&loaded.mesh, &ranges);
            for v in &asm.vessels {
                for &k in &v.lids {
                    lid[asked[k]] = true;
                }
            }
        }
    }
    let mut used = ObjectsUsed {
        used: (0..objects.len())
            .filter(|&i| keep[i])
            .map(|i| objects[i].name.clone())
            .collect(),
        left_out: (0..objects.len())
            .filter_map(|i| {
                reasons[i].clone().map(|reason| LeftOut {
                    name: objects[i].name.clone(),
                    reason,
                })
            })
            .collect(),
        lid_triangles: Vec::new(),
    };
    let ranges: Vec<_> = (0..objects.len())
        .filter(|&i| keep[i])
        .map(|i| objects[i].triangles.clone())
        .collect();
    // The kept mesh holds the kept objects' triangles in file order: a lid's range there
    // starts at the count kept before it.
    let mut order: Vec<usize> = (0..objects.len()).filter(|&i| keep[i]).collect();
    order.sort_by_key(|&i| objects[i].triangles.start);
    let mut at = 0;
    let mut lid_triangles = Vec::new();
    for i in order {
        let n = objects[i].triangles.len();
        if lid[i] {
            lid_triangles.push(at..at + n);
        }
        at += n;
    }
    used.lid_triangles = lid_triangles;
    let n = loaded.mesh.triangles.len();
    let mesh = if ranges.iter().map(|r| r.len()).sum::<usize>() == n {
        loaded.mesh
    } else {
        loaded
            .mesh
            .filter_triangles(|t| ranges.iter().any(|r| r.contains(&t)))
    };
    Ok((
        Loaded {
            mesh,
            objects: used,
            ..loaded
        },
        note,
    ))
}

/// The note of the default choice: the vessel's objects, and what was left out and why (by
/// name up to four, else counted by reason).
fn vessel_note(
    objects: &[Object],
    keep: &[bool],
    lid: &[bool],
    reasons: &[Option<String>],
) -> crate::Warning {
    let names = |f: &dyn Fn(usize) -> bool| -> Vec<String> {
        (0..objects.len())
            .filter(|&i| f(i))
            .map(|i| objects[i].name.clone())
            .collect()
    };
    crate::Warning::VesselChosen {
        objects: objects.len(),
        body: names(&|i| keep[i] && !lid[i]),
        lids: names(&|i| lid[i]),
        left_out: (0..objects.len())
            .filter_map(|i| Some((objects[i].name.clone(), reasons[i].clone()?)))
            .collect(),
    }
}

/// The vessels of a file as [`crate::analysis::assembly::assemble`] finds them, the default
/// first: for each, a name (its largest body object's) and the names of its objects (for
/// [`select_objects`]). Empty when the file has at most one object or no vessel.
pub fn vessels(mesh: &Mesh, objects: &[Object]) -> Vec<(String, Vec<String>)> {
    let objects = objects_of(mesh, objects);
    if objects.len() <= 1 {
        return Vec::new();
    }
    let ranges: Vec<_> = objects.iter().map(|o| o.triangles.clone()).collect();
    let asm = assemble(mesh, &ranges);
    asm.vessels
        .iter()
        .map(|v| {
            let main = main_part(&asm, v);
            (
                objects[main].name.clone(),
                v.used()
                    .into_iter()
                    .map(|i| objects[i].name.clone())
                    .collect(),
            )
        })
        .collect()
}

/// For `--list-objects`: what each object is, as [`crate::analysis::assembly::assemble`]
/// groups them ("vessel 1 (default): body", "vessel 2: lid", "left out: box-like: …"), in
/// file order.
pub fn object_roles(mesh: &Mesh, objects: &[Object]) -> Vec<String> {
    roles_and_ranking(mesh, objects).0
}

/// The rule the vessels are ranked by ([`crate::analysis::assembly::assemble`]), in one
/// line, with its thresholds.
pub fn ranking_rule() -> String {
    use crate::analysis::assembly::{DECORATED_MIN, DECORATED_SHARE, SYMMETRIC};
    format!(
        "vessels ranked: standing on nothing first, then symmetric (robust residual about its \
         own axis at most {} %), then decorated (luminance contrast at least {DECORATED_MIN} \
         and {} % of the most decorated vessel's), then the larger area",
        100.0 * SYMMETRIC,
        100.0 * DECORATED_SHARE
    )
}

/// [`object_roles`], and for `--list-objects`'s stderr why the vessels come in their order:
/// [`ranking_rule`], then one line per vessel, the default first (`vessel 1 (default):
/// NAME: symmetric (residual 0.74 %), decorated (contrast 0.066), area 1.7576e-1`, the area in
/// model units²; `carries another vessel` first when one stands on it, `not symmetric`,
/// `plain`). No ranking when the file has at most one object.
pub fn roles_and_ranking(mesh: &Mesh, objects: &[Object]) -> (Vec<String>, Vec<String>) {
    let objects = objects_of(mesh, objects);
    if objects.len() <= 1 {
        return (vec!["the whole model".into(); objects.len()], Vec::new());
    }
    let ranges: Vec<_> = objects.iter().map(|o| o.triangles.clone()).collect();
    let asm = assemble(mesh, &ranges);
    let mut ranking = vec![ranking_rule()];
    for (k, v) in asm.vessels.iter().enumerate() {
        let main = main_part(&asm, v);
        ranking.push(format!(
            "vessel {}{}: {}: {}{} (residual {:.2} %), {} (contrast {:.3}), area {:.4e}",
            k + 1,
            if k == 0 { " (default)" } else { "" },
            objects[main].name,
            if v.carries {
                "carries another vessel, "
            } else {
                ""
            },
            if v.symmetric {
                "symmetric"
            } else {
                "not symmetric"
            },
            100.0 * v.residual,
            if v.decorated { "decorated" } else { "plain" },
            v.contrast,
            v.area
        ));
    }
    let roles = (0..objects.len())
        .map(|i| match asm.vessel_of(i) {
            Some(v) => format!(
                "vessel {}{}: {}",
                v + 1,
                if v == 0 { " (default)" } else { "" },
                if asm.role(v, i) == Role::Lid {
                    "lid"
                } else {
                    "body"
                }
            ),
            None => {
                let role = if asm.vessels.is_empty() {
                    match asm.shapes[i].shape {
                        crate::analysis::assembly::Shape::Boxy => Role::Boxy,
                        _ => Role::Flat,
                    }
                } else {
                    asm.role(0, i)
                };
                format!("left out: {}", role.reason())
            }
        })
        .collect();
    (roles, ranking)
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

/// The largest object (by area) of vessel `v`'s body, the first of equals.
fn main_part(
    asm: &crate::analysis::assembly::Assembly,
    v: &crate::analysis::assembly::Vessel,
) -> usize {
    v.body
        .iter()
        .copied()
        .max_by(|&a, &b| {
            asm.shapes[a]
                .area
                .total_cmp(&asm.shapes[b].area)
                .then(b.cmp(&a))
        })
        .unwrap_or(0)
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
        let (l, note) = select_objects(s, &objects, &[], Path::new("s.gltf")).unwrap();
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
        assert!(note.ends_with("; parameter object picks another"), "{note}");
    }

    #[test]
    fn named_object_is_kept_and_repeats_are_addressable() {
        let (s, objects) = scene();
        let (l, note) = select_objects(
            s.clone(),
            &objects,
            &["small #2".into()],
            Path::new("s.gltf"),
        )
        .unwrap();
        assert!(note.is_none());
        assert_eq!(l.mesh.triangles, vec![[0, 1, 2]]);
        assert_eq!(l.mesh.positions[0], DVec3::new(20.0, 0.0, 0.0));
        let (l, _) = select_objects(s, &objects, &["small".into()], Path::new("s.gltf")).unwrap();
        assert_eq!(l.mesh.triangles, vec![[0, 1, 2]]);
        assert_eq!(l.mesh.positions[1], DVec3::new(1.0, 0.0, 0.0));
    }

    #[test]
    fn unknown_name_is_a_one_line_error_listing_the_names() {
        let (s, objects) = scene();
        let e =
            select_objects(s, &objects, &["teapot".into()], Path::new("dir/s.gltf")).unwrap_err();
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
        let (l, note) = select_objects(s.clone(), &[], &[], Path::new("s.obj")).unwrap();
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
        let (l, note) = select_objects(s.clone(), &all, &[], Path::new("s.obj")).unwrap();
        assert!(note.is_none());
        assert_eq!(l.mesh.positions, s.mesh.positions);
        let (l, _) = select_objects(s.clone(), &all, &["all".into()], Path::new("s.obj")).unwrap();
        assert_eq!(l.mesh.positions, s.mesh.positions);
    }
}
