//! The distortion map: every unrolled triangle coloured by how faithfully it is drawn.
//!
//! The value of a triangle is its [`TriangleStretch`] at true scale: the area ratio
//! `|A_plane| / A_3D` or Sander's L2 stretch of the plane → 3D map (both 1 for a perfect
//! rollout). It is shown on a diverging scale in `ln v`: class
//! `k = round(MAP_CLASSES · ln v / ln range)`, clamped to `±MAP_CLASSES`, so class 0 (neutral
//! grey-white) holds `|ln v| < ln range / (2·MAP_CLASSES)` (±0.5 % at the default range 1.1),
//! blue classes are below 1, red above, and the colour saturates at `v = range^±1`.
//! Triangles of one class are drawn as one path.

use crate::develop::distortion::{TriangleStretch, triangle_stretch};
use crate::develop::unroll::Fragment;
use crate::params::DistortionMap;
use glam::DVec2;

/// Classes on each side of neutral.
pub const MAP_CLASSES: i32 = 10;

/// Default saturation of the scale: values beyond `×/÷ MAP_RANGE` get the end colours.
pub const MAP_RANGE: f64 = 1.1;

/// The scale's anchors from class −[`MAP_CLASSES`] to +[`MAP_CLASSES`] (sRGB), evenly spaced:
/// deep blue, light blue, neutral, light red, deep red. Colours between anchors are linear
/// blends, rounded.
const ANCHORS: [[u8; 3]; 5] = [
    [42, 94, 168],
    [156, 195, 224],
    [245, 245, 245],
    [240, 164, 136],
    [178, 35, 47],
];

/// Triangles of one class, plane or sheet coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct Patch {
    /// `−MAP_CLASSES..=MAP_CLASSES`, 0 = neutral.
    pub class: i32,
    /// The class's colour, sRGB.
    pub colour: [u8; 3],
    /// The triangles, as three corners each.
    pub triangles: Vec<[DVec2; 3]>,
}

/// The quantity a map shows, for the triangle `t`.
pub fn value(t: &TriangleStretch, quantity: DistortionMap) -> f64 {
    match quantity {
        DistortionMap::Area => t.area_ratio,
        DistortionMap::L2 => t.l2,
    }
}

/// The class of value `v` (see the module docs); 0 for a non-finite or non-positive `v` or
/// a `range` not above 1.
pub fn class_of(v: f64, range: f64) -> i32 {
    if !(v > 0.0 && v.is_finite() && range > 1.0 && range.is_finite()) {
        return 0;
    }
    let k = (MAP_CLASSES as f64 * v.ln() / range.ln()).round();
    k.clamp(-MAP_CLASSES as f64, MAP_CLASSES as f64) as i32
}

/// The colour of class `k` (clamped to `±MAP_CLASSES`).
pub fn class_colour(k: i32) -> [u8; 3] {
    let k = k.clamp(-MAP_CLASSES, MAP_CLASSES);
    // Position 0..4 along the anchors.
    let pos = 2.0 + 2.0 * k as f64 / MAP_CLASSES as f64;
    let i = (pos.floor() as usize).min(ANCHORS.len() - 2);
    let f = pos - i as f64;
    let (a, b) = (ANCHORS[i], ANCHORS[i + 1]);
    [0, 1, 2].map(|c| (a[c] as f64 + f * (b[c] as f64 - a[c] as f64)).round() as u8)
}

/// The value at the centre of class `k`: `range^(k / MAP_CLASSES)`.
pub fn class_value(k: i32, range: f64) -> f64 {
    range.powf(k as f64 / MAP_CLASSES as f64)
}

/// The triangles of `fragment` in its plane (model units, before layout), grouped by class of
/// `quantity` on a scale saturating at `range`, in increasing class order. Degenerate
/// triangles are left out.
pub fn shade(fragment: &Fragment, quantity: DistortionMap, range: f64) -> Vec<Patch> {
    let mesh = &fragment.mesh;
    let mut by_class: Vec<Vec<[DVec2; 3]>> = vec![Vec::new(); 2 * MAP_CLASSES as usize + 1];
    for tri in &mesh.triangles {
        let Some(t) = triangle_stretch(&mesh.positions, &fragment.plane, tri) else {
            continue;
        };
        let corners = tri.map(|v| fragment.plane.get(v as usize).copied());
        let (Some(a), Some(b), Some(c)) = (corners[0], corners[1], corners[2]) else {
            continue;
        };
        let k = class_of(value(&t, quantity), range);
        by_class[(k + MAP_CLASSES) as usize].push([a, b, c]);
    }
    by_class
        .into_iter()
        .enumerate()
        .filter(|(_, t)| !t.is_empty())
        .map(|(i, triangles)| {
            let class = i as i32 - MAP_CLASSES;
            Patch {
                class,
                colour: class_colour(class),
                triangles,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::develop::frustum::Frustum;
    use crate::develop::unroll::unroll;
    use crate::mesh::synth::{PotSpec, revolve};

    #[test]
    fn classes_and_colours() {
        assert_eq!(class_of(1.0, 1.1), 0);
        assert_eq!(class_of(1.1, 1.1), MAP_CLASSES);
        assert_eq!(class_of(1.0 / 1.1, 1.1), -MAP_CLASSES);
        assert_eq!(class_of(3.0, 1.1), MAP_CLASSES);
        assert_eq!(class_of(f64::NAN, 1.1), 0);
        assert_eq!(class_colour(0), ANCHORS[2]);
        assert_eq!(class_colour(MAP_CLASSES), ANCHORS[4]);
        assert_eq!(class_colour(-MAP_CLASSES), ANCHORS[0]);
        assert_eq!(class_colour(MAP_CLASSES / 2), ANCHORS[3]);
        // Red above 1, blue below: more red than blue, and the other way round.
        let (r, b) = (class_colour(3), class_colour(-3));
        assert!(r[0] > r[2] && b[2] > b[0]);
        assert!((class_value(MAP_CLASSES, 1.1) - 1.1).abs() < 1e-12);
    }

    fn fragment_of(mesh: crate::mesh::Mesh, frustum: Frustum) -> Fragment {
        unroll(0, &mesh, &frustum, 0.0, false)
    }

    #[test]
    fn an_exact_frustum_is_all_neutral() {
        // The lateral surface of a cone 60 → 25 over 120 (no base): every triangle a chord of
        // the cone, developed exactly.
        let spec = PotSpec {
            profile: vec![DVec2::new(0.0, 60.0), DVec2::new(120.0, 25.0)],
            around: 96,
            rings_per_span: 12,
            base: false,
            texture_size: (4, 4),
        };
        let mesh = revolve(&spec, &|_, _| [200, 100, 50]);
        let frustum = Frustum {
            bottom: DVec2::new(0.0, 60.0),
            top: DVec2::new(120.0, 25.0),
        };
        let f = fragment_of(mesh.clone(), frustum);
        for q in [DistortionMap::Area, DistortionMap::L2] {
            let patches = shade(&f, q, MAP_RANGE);
            assert_eq!(
                patches.len(),
                1,
                "{q:?}: {:?}",
                patches.iter().map(|p| p.class)
            );
            assert_eq!(patches[0].class, 0);
            assert_eq!(patches[0].colour, class_colour(0));
            assert_eq!(patches[0].triangles.len(), mesh.triangles.len());
        }
    }

    #[test]
    fn a_stretched_triangle_gets_its_colour() {
        // Two triangles of a unit square in the plane z = 0; the second one's plane corners
        // are stretched ×1.05 in x about its first corner: area ratio 1.05 exactly.
        let space = vec![
            glam::DVec3::new(0.0, 0.0, 0.0),
            glam::DVec3::new(1.0, 0.0, 0.0),
            glam::DVec3::new(1.0, 0.0, 1.0),
            glam::DVec3::new(0.0, 0.0, 1.0),
            glam::DVec3::new(0.0, 0.0, 0.0),
            glam::DVec3::new(1.0, 0.0, 1.0),
        ];
        let mut plane: Vec<DVec2> = space.iter().map(|p| DVec2::new(p.x, p.z)).collect();
        plane[5].x = 1.05;
        let mesh = crate::mesh::Mesh {
            positions: space,
            triangles: vec![[0, 1, 2], [4, 5, 3]],
            ..Default::default()
        };
        let frustum = Frustum {
            bottom: DVec2::new(0.0, 1.0),
            top: DVec2::new(1.0, 1.0),
        };
        let f = Fragment {
            index: 0,
            frustum,
            map: Default::default(),
            mesh,
            plane,
            outline: frustum.outline(),
            distortion: Default::default(),
            at_axis: Default::default(),
        };
        let patches = shade(&f, DistortionMap::Area, 1.1);
        // ln 1.05 / ln 1.1 · 10 = 5.12 → class 5: the light-red anchor exactly.
        let classes: Vec<(i32, [u8; 3], usize)> = patches
            .iter()
            .map(|p| (p.class, p.colour, p.triangles.len()))
            .collect();
        assert_eq!(classes, vec![(0, ANCHORS[2], 1), (5, ANCHORS[3], 1)]);
        // Its L2 stretch: the surface is shorter than the drawing in x, so below 1 (blue).
        let l2 = shade(&f, DistortionMap::L2, 1.1);
        assert!(l2.iter().any(|p| p.class < 0));
    }
}
