//! The whole pipeline on synthetic pots whose answer is known exactly.

use glam::{DVec2, DVec3};
use potroll::io::Loaded;
use potroll::mesh::synth::{self, Band, PotSpec, SampleKind, revolve};
use potroll::params::{
    DistortionMap, Field, FitKind, Ink, Orientation, Paper, Params, SegmentMode, Side, Stage,
    SurfaceModel, Units,
};
use potroll::pipeline::{Prepared, bake_all, prepare, segment, unroll_all};

fn prepared(mesh: potroll::mesh::Mesh, params: &Params) -> Prepared {
    prepare(
        "synthetic",
        Loaded {
            mesh,
            warnings: vec![],
            units: None,
            sources: vec![],
            ..Default::default()
        },
        params,
    )
    .expect("prepare")
}

/// Every parameter set to a valid value other than its default.
fn all_changed() -> Params {
    Params {
        flip: true,
        view_px: 512,
        threshold: Some(0.3),
        segment: SegmentMode::Paper,
        min_band_pct: 4.0,
        max_stretch: 1.02,
        max_linf: 2.0,
        min_frieze_mm: 8.0,
        smooth_pct: 3.0,
        side: Side::Inner,
        fit: FitKind::Ends,
        model: SurfaceModel::Cylinder,
        seam_deg: 90.0,
        plain: Some(0.05),
        auto_merge: false,
        merges: vec![(0, 1)],
        disabled_cuts: vec![90.0],
        kept_cuts: vec![60.0],
        gap_mm: 12.0,
        units: Some(Units::Cm),
        scale: 2.0,
        dpi: Some(100.0),
        preview_px: 600,
        tolerance_mm: 0.2,
        objects: vec!["all".into()],
        keep_handles: true,
        max_tilt_deg: 60.0,
        sheet: Orientation::Portrait,
        paper: Paper::A4,
        pdf: true,
        date: Some("2026-01-01".into()),
        linework: false,
        ink_threshold: Some(0.4),
        ink: Ink::Light,
        line_tol_mm: 0.3,
        distortion_map: Some(DistortionMap::L2),
        annotate: true,
    }
}

/// The stage of each parameter ([`Field::stage`]) is the first that reads it: a parameter of a
/// later stage changes nothing that `prepare` makes, and one of the sheet nothing that
/// `segment` and `unroll_all` make (the TUI re-prepares, re-cuts or only redraws by it).
#[test]
fn each_parameter_reruns_its_stage_and_nothing_before() {
    let (mesh, _) = synth::sample(SampleKind::Vase);
    let base = Params::default();
    let other = all_changed();
    assert!(other.validate().is_ok());
    for f in Field::ALL {
        assert!(base.differs(&other, f), "{f} is not changed by all_changed");
    }
    let prep = prepared(mesh.clone(), &base);
    let seg = segment(&prep, &base).unwrap();
    let unrolled = unroll_all(&prep, &seg, &base);
    let one = |f: Field| {
        let mut p = base.clone();
        p.set_from(&other, f);
        assert_eq!(p.reruns_from(&base), Some(f.stage()), "{f}");
        p
    };
    for f in Field::ALL
        .into_iter()
        .filter(|f| f.stage() > Stage::Prepare)
    {
        let p = one(f);
        let again = prepared(mesh.clone(), &p);
        // The mode prepared for may differ (`segment`, `model`): the curve each mode reads
        // does not.
        for mode in [SegmentMode::Fidelity, SegmentMode::Paper] {
            assert_eq!(
                again.curves(mode).1.values,
                prep.curves(mode).1.values,
                "{f} {mode:?}"
            );
        }
        assert_eq!(again.axis.direction, prep.axis.direction, "{f}");
        assert_eq!(again.wall.triangles, prep.wall.triangles, "{f}");
    }
    let cut = |p: &Params| {
        let seg = segment(&prep, p).unwrap();
        let u = unroll_all(&prep, &seg, p);
        (seg.cuts, u.offsets, u.distortion.l2)
    };
    let whole = (
        seg.cuts.clone(),
        unrolled.offsets.clone(),
        unrolled.distortion.l2,
    );
    for f in Params::fields_of(Stage::Sheet) {
        assert_eq!(cut(&one(f)), whole, "{f}");
    }
    // The comparison sees a parameter of the cut: the gap moves the fragments.
    assert_ne!(cut(&one(Field::GapMm)).1, whole.1);
    assert_eq!(base.reruns_from(&base), None);
}

#[test]
fn a_flip_turns_the_axis_and_the_report_notes_it() {
    let (mesh, _) = synth::sample(SampleKind::Vase);
    let plain = prepared(mesh.clone(), &Params::default());
    let flip = Params {
        flip: true,
        ..Params::default()
    };
    let turned = prepared(mesh, &flip);
    let (a, b) = (plain.axis.direction, turned.axis.direction);
    assert!(a.dot(b) < -0.999, "{a} {b}");
    // The axis's notes (the report's `axis.notes`) name the parameter, not the option: the
    // note read "flipped on request (--flip)" while the library named the command line's
    // options.
    assert!(!plain.axis.notes.iter().any(|n| n.contains("flip")));
    assert_eq!(
        turned.axis.notes.last().map(String::as_str),
        Some("flipped on request (parameter flip)")
    );
}

/// An "F" 0.6 rad wide and 40 mm tall, in dark ink on light clay: `x` runs left to right
/// across it as the viewer sees it (stem at x ≈ −0.24, arms reaching right), `h` up.
fn f_glyph(x: f64, h: f64) -> [u8; 3] {
    let stem = (-0.30..-0.18).contains(&x) && (30.0..70.0).contains(&h);
    let top = (-0.30..0.30).contains(&x) && (62.0..70.0).contains(&h);
    let mid = (-0.30..0.10).contains(&x) && (46.0..52.0).contains(&h);
    if stem || top || mid {
        [20, 20, 20]
    } else {
        [230, 230, 230]
    }
}

/// Is the baked pixel at plane position (x, y) opaque and dark?
fn inked(b: &potroll::raster::bake::Baked, x: f64, y: f64) -> bool {
    let col = ((x - b.top_left.x) / b.px_size) as usize;
    let row = ((b.top_left.y - y) / b.px_size) as usize;
    let i = (row * b.width as usize + col) * 4;
    b.rgba[i + 3] > 0 && b.rgba[i] < 100
}

/// Checks the raw Eq. 1 cuts against the bands' ink extents: each band edge has a cut
/// within 1 % of the height, no cut lies inside a band, and neighbouring bands are
/// separated by a cut.
fn check_cuts(kind: SampleKind, cuts: &[f64], bands: &[Band], height: f64) {
    let tol = 0.01 * height;
    for b in bands {
        for edge in [b.bottom, b.top] {
            let nearest = cuts
                .iter()
                .map(|c| (c - edge).abs())
                .fold(f64::INFINITY, f64::min);
            eprintln!(
                "{kind:?}: band edge {edge:.2} mm, nearest cut {:.3} mm away",
                nearest
            );
            assert!(
                nearest <= tol,
                "{kind:?}: no cut within {tol:.2} of {edge} (cuts {cuts:?})"
            );
        }
        for c in cuts {
            assert!(
                *c <= b.bottom + tol || *c >= b.top - tol,
                "{kind:?}: cut {c} inside band {b:?}"
            );
        }
    }
    for pair in bands.windows(2) {
        assert!(
            cuts.iter()
                .any(|c| *c > pair[0].top - tol && *c < pair[1].bottom + tol),
            "{kind:?}: bands {:?} and {:?} not separated",
            pair[0],
            pair[1]
        );
    }
}

#[test]
fn cuts_fall_on_the_band_edges_of_every_sample() {
    for kind in SampleKind::ALL {
        let (mesh, bands) = synth::sample(kind);
        let params = Params {
            auto_merge: false,
            ..Params::default()
        };
        let prep = prepared(mesh, &params);
        let seg = segment(&prep, &params).unwrap();
        check_cuts(kind, &seg.raw_cuts, &bands, prep.height);
        // After the automatic merge, every band still has its own fragment.
        let merged = segment(&prep, &Params::default()).unwrap();
        for pair in bands.windows(2) {
            let tol = 0.01 * prep.height;
            assert!(
                merged
                    .cuts
                    .iter()
                    .any(|c| *c > pair[0].top - tol && *c < pair[1].bottom + tol),
                "{kind:?}: merging joined two patterned bands (cuts {:?})",
                merged.cuts
            );
        }
    }
}

#[test]
fn a_tilted_offset_noisy_vase_is_cut_the_same_way() {
    let (mesh, bands) = synth::sample(SampleKind::Vase);
    let moved = synth::transform(
        &mesh,
        DVec3::new(1.0, 2.0, 0.0),
        25f64.to_radians(),
        DVec3::new(40.0, -70.0, 15.0),
    );
    let noisy = synth::add_noise(&moved, 0.05, 3);
    let params = Params {
        auto_merge: false,
        ..Params::default()
    };
    let prep = prepared(noisy, &params);
    let truth = synth::transform(
        &potroll::mesh::Mesh {
            positions: vec![DVec3::ZERO, DVec3::Z],
            ..Default::default()
        },
        DVec3::new(1.0, 2.0, 0.0),
        25f64.to_radians(),
        DVec3::ZERO,
    );
    let true_axis = (truth.positions[1] - truth.positions[0]).normalize();
    let angle = prep
        .axis
        .direction
        .dot(true_axis)
        .clamp(-1.0, 1.0)
        .acos()
        .to_degrees();
    assert!(angle < 0.3, "axis off by {angle}°");
    let seg = segment(&prep, &params).unwrap();
    check_cuts(SampleKind::Vase, &seg.raw_cuts, &bands, prep.height);
}

#[test]
fn the_rollout_preserves_area_and_nothing_overlaps() {
    let (mesh, _) = synth::sample(SampleKind::Vase);
    let params = Params::default();
    let prep = prepared(mesh, &params);
    let seg = segment(&prep, &params).unwrap();
    let unrolled = unroll_all(&prep, &seg, &params);
    let fragment_area: f64 = unrolled.fragments.iter().map(|f| f.mesh.area()).sum();
    let wall_area = prep.wall.area();
    assert!(
        ((fragment_area - wall_area) / wall_area).abs() < 1e-9,
        "area {fragment_area} vs {wall_area}"
    );
    let tol = params.tolerance_mm;
    for (i, a) in unrolled.fragments.iter().enumerate() {
        for (j, b) in unrolled.fragments.iter().enumerate().skip(i + 1) {
            let oa = a.outline.translated(unrolled.offsets[i]);
            let ob = b.outline.translated(unrolled.offsets[j]);
            assert!(
                !potroll::develop::layout::overlaps(&oa, &ob, tol),
                "fragments {i} and {j} overlap"
            );
        }
        assert_eq!(a.distortion.flipped, 0, "fragment {i} has folds");
        assert!(
            a.distortion.linf < 1.5,
            "fragment {i}: L∞ {}",
            a.distortion.linf
        );
    }
    assert!(
        unrolled.distortion.l2 < 1.05,
        "L2 {}",
        unrolled.distortion.l2
    );
}

#[test]
fn an_asymmetric_glyph_reads_the_same_way_in_the_rollout() {
    // An "F" centred at φ = π (the middle of the rollout) on a plain cylinder, as seen from
    // outside the pot: stem on the left (smaller φ), arms to the right, top arm at the top.
    let pi = std::f64::consts::PI;
    let paint = move |phi: f64, h: f64| f_glyph(phi - pi, h);
    let spec = PotSpec {
        profile: vec![DVec2::new(0.0, 35.0), DVec2::new(100.0, 35.0)],
        around: 180,
        rings_per_span: 20,
        base: true,
        texture_size: (1024, 512),
    };
    let mesh = revolve(&spec, &paint);
    let params = Params {
        model: SurfaceModel::Cylinder,
        ..Params::default()
    };
    let prep = prepared(mesh, &params);
    let seg = segment(&prep, &params).unwrap();
    let unrolled = unroll_all(&prep, &seg, &params);
    let baked = bake_all(&unrolled, 0.25);
    assert_eq!(baked.len(), 1);
    let b = &baked[0];
    let r = seg.segments[0].frustum.bottom.y;
    let ink = |x_over_r: f64, h: f64| inked(b, x_over_r * r, h);
    for h in [32.0, 40.0, 56.0, 68.0] {
        assert!(ink(-0.24, h), "stem at h {h} on the left");
        assert!(!ink(0.24, h) || h > 62.0, "no stem on the right at h {h}");
    }
    assert!(ink(0.25, 66.0), "top arm reaches right");
    assert!(ink(0.05, 49.0), "middle arm");
    assert!(!ink(0.25, 49.0), "middle arm is shorter than the top one");
    assert!(
        !ink(0.25, 40.0),
        "nothing right of the stem below the middle arm"
    );
}

#[test]
fn the_inner_wall_unrolls_on_its_own_and_reads_as_seen_from_inside() {
    // A thick-walled beaker: a plain outer wall and an inner wall (reversed winding) painted
    // with an "F" that reads correctly as seen from inside: from the axis, looking at φ = π,
    // decreasing φ is to the right, so the stem is at larger φ and the arms reach to smaller φ.
    let pi = std::f64::consts::PI;
    let outer = revolve(
        &PotSpec {
            profile: vec![DVec2::new(0.0, 40.0), DVec2::new(100.0, 40.0)],
            around: 180,
            rings_per_span: 20,
            base: true,
            texture_size: (64, 64),
        },
        &|_, _| [230, 230, 230],
    );
    let paint = move |phi: f64, h: f64| f_glyph(pi - phi, h);
    let mut inner = revolve(
        &PotSpec {
            profile: vec![DVec2::new(5.0, 35.0), DVec2::new(100.0, 35.0)],
            around: 180,
            rings_per_span: 20,
            base: false,
            texture_size: (1024, 512),
        },
        &paint,
    );
    for t in &mut inner.triangles {
        t.swap(1, 2);
    }
    let inner_area = inner.area();
    let pot = potroll::mesh::Mesh::join(&[&outer, &inner]);
    let params = Params {
        side: Side::Inner,
        model: SurfaceModel::Cylinder,
        ..Params::default()
    };
    let prep = prepared(pot, &params);
    let seg = segment(&prep, &params).unwrap();
    let unrolled = unroll_all(&prep, &seg, &params);
    let area: f64 = unrolled.fragments.iter().map(|f| f.mesh.area()).sum();
    assert!(
        (area - inner_area).abs() < 1e-9 * inner_area,
        "{area} vs {inner_area}"
    );
    assert_eq!(unrolled.distortion.flipped, 0);
    let baked = bake_all(&unrolled, 0.25);
    let b = &baked[0];
    let r = seg.segments[0].frustum.bottom.y;
    let ink = |x_over_r: f64, h: f64| inked(b, x_over_r * r, h);
    for h in [32.0, 40.0, 56.0] {
        assert!(ink(-0.24, h), "stem at h {h} on the left");
    }
    assert!(ink(0.25, 66.0), "top arm reaches right");
    assert!(!ink(0.25, 49.0), "middle arm is shorter");
}

#[test]
fn the_wall_data_cached_by_prepare_change_no_bit_of_the_rollout() {
    let (mesh, _) = synth::sample(SampleKind::Vase);
    let params = Params::default();
    let prep = prepared(mesh, &params);
    assert_eq!(prep.wall_azimuths.phi.len(), prep.wall.positions.len());
    assert_eq!(prep.wall_area3.len(), prep.wall.triangles.len());
    assert_eq!(
        prep.wall_tolerance.to_bits(),
        potroll::segment::planes::default_tolerance(&prep.wall).to_bits()
    );
    assert!(prep.wall_tolerance > 0.0);
    let clear = &prep.wall_azimuths.clear;
    assert_eq!(clear.len(), prep.wall.triangles.len());
    assert!(clear.iter().any(|&c| c) && !clear.iter().all(|&c| c));
    // The same model without the caches: every azimuth is computed by the seam split, every
    // 3D area by the distortion measure, every triangle tested against the seam.
    let mut bare = prep.clone();
    bare.wall_azimuths = Default::default();
    bare.wall_area3 = Default::default();
    let other_seam = Params {
        seam_deg: 123.0,
        ..params.clone()
    };
    // The paper's cuts leave bands whose facets stand 45° off their frustum (the cuts for
    // fidelity fit the vase too well for any to): the cached tilt terms are exercised.
    let tilted = Params {
        max_tilt_deg: 45.0,
        segment: SegmentMode::Paper,
        ..params.clone()
    };
    for (name, p) in [
        ("default", &params),
        ("seam 123°", &other_seam),
        ("tilt 45°, the paper's cuts", &tilted),
    ] {
        let seg = segment(&prep, p).unwrap();
        assert_eq!(seg.sources.len(), seg.pieces.len(), "{name}");
        for (piece, sources) in seg.pieces.iter().zip(&seg.sources) {
            assert_eq!(sources.len(), piece.positions.len(), "{name}");
            // A vertex from the wall is that vertex of the wall.
            for (v, &s) in sources.iter().enumerate() {
                if let Some(w) = prep.wall.positions.get(s as usize) {
                    assert_eq!(*w, piece.positions[v], "{name}");
                }
            }
        }
        // A triangle from the wall is that triangle of the wall, corner for corner.
        assert_eq!(seg.origins.len(), seg.pieces.len(), "{name}");
        let mut from_wall = 0;
        for (piece, origin) in seg.pieces.iter().zip(&seg.origins) {
            assert_eq!(origin.len(), piece.triangles.len(), "{name}");
            for (t, &o) in origin.iter().enumerate() {
                if let Some(w) = prep.wall.triangles.get(o as usize) {
                    let wall_corners = w.map(|v| prep.wall.positions[v as usize]);
                    let corners = piece.triangles[t].map(|v| piece.positions[v as usize]);
                    assert_eq!(wall_corners, corners, "{name}");
                    from_wall += 1;
                }
            }
        }
        let total: usize = seg.pieces.iter().map(|p| p.triangles.len()).sum();
        assert!(from_wall > total / 2, "{name}: {from_wall} of {total}");
        // Without the caches: the same segmentation.
        let seg_bare = segment(&bare, p).unwrap();
        assert_eq!(seg_bare.segments, seg.segments, "{name}");
        for (a, b) in seg.pieces.iter().zip(&seg_bare.pieces) {
            assert_eq!(format!("{a:?}"), format!("{b:?}"), "{name}");
        }
        let dropped: usize = seg.segments.iter().map(|s| s.tilted.triangles).sum();
        assert_eq!(
            dropped > 0,
            name.starts_with("tilt"),
            "{name}: {dropped} dropped"
        );
        let cached = unroll_all(&prep, &seg, p);
        let computed = unroll_all(&bare, &seg, p);
        for (a, b) in cached.fragments.iter().zip(&computed.fragments) {
            assert_eq!(format!("{:?}", a.mesh), format!("{:?}", b.mesh), "{name}");
            assert_eq!(format!("{:?}", a.plane), format!("{:?}", b.plane), "{name}");
        }
        assert_eq!(
            format!("{:?}", cached.distortion),
            format!("{:?}", computed.distortion),
            "{name}"
        );
    }
}

/// The symmetry residual is the body's: a vase with a loop handle (and a second, larger
/// one opposite) has the handles found and left out, and then the residual, measured on
/// what is unrolled, is the plain vase's (near 0) with no "not rotationally symmetric"
/// warning; the whole model's, handles included, is kept beside it and is far larger.
#[test]
fn the_symmetry_residual_is_measured_without_the_handles() {
    let (vase, _) = synth::sample(SampleKind::Vase);
    let small = synth::loop_handle(&vase, 56.0, 110.0, 1.0, 30.0, 5.0, 16, 40);
    let large = synth::loop_handle(
        &vase,
        56.0,
        100.0,
        1.0 + std::f64::consts::PI,
        45.0,
        9.0,
        16,
        40,
    );
    let mesh = potroll::mesh::Mesh::join(&[&vase, &small, &large]);
    let params = Params {
        view_px: 256,
        ..Params::default()
    };
    let plain = prepared(vase, &params);
    let handled = prepared(mesh.clone(), &params);
    let whole = handled.residual_with_handles.expect("handles left out");
    eprintln!(
        "residual: plain {:.2e}, body {:.2e}, with the handles {:.2e}",
        plain.axis.residual, handled.axis.residual, whole
    );
    assert_eq!(
        handled.handles.handles.len(),
        2,
        "{:?}",
        handled.handles.handles
    );
    assert!(plain.residual_with_handles.is_none());
    assert!(whole > potroll::pipeline::RESIDUAL_WARNING, "{whole}");
    assert!(handled.axis.residual < 1e-3, "{}", handled.axis.residual);
    assert!((handled.axis.residual - plain.axis.residual).abs() < 1e-5);
    assert!(
        !handled
            .warnings
            .iter()
            .any(|w| matches!(w, potroll::Warning::NotSymmetric { .. })),
        "{:?}",
        handled.warnings
    );
    // Kept (--keep-handles): the handles are the body, and the warning is given.
    let kept = prepared(
        mesh,
        &Params {
            keep_handles: true,
            ..params
        },
    );
    assert!(kept.residual_with_handles.is_none());
    assert!(
        (kept.axis.residual - whole).abs() < 1e-9 * whole.max(1.0),
        "{}",
        kept.axis.residual
    );
    assert!(
        kept.warnings
            .iter()
            .any(|w| w.to_string().contains("not rotationally symmetric")),
        "{:?}",
        kept.warnings
    );
}

/// A re-cut that reuses the last rollout's fragments gives the rollout a fresh unroll gives,
/// bit for bit, and does reuse them: after a cut is switched off, the fragments away from it
/// are the very ones of the last rollout (their plane positions not even copied); after the
/// seam moves, none is.
#[test]
fn a_re_cut_reuses_the_fragments_it_leaves_as_they_were() {
    use potroll::pipeline::{Reuse, Unrolled, unroll_all_reusing, unroll_all_with};
    let (mesh, _) = synth::sample(SampleKind::Vase);
    // Either rule: switching one cut off merges its two neighbours and leaves the rest.
    for mode in [SegmentMode::Paper, SegmentMode::Fidelity] {
        let base = Params {
            segment: mode,
            ..Params::default()
        };
        let prep = prepared(mesh.clone(), &base);
        let bits = |u: &Unrolled| {
            let mut v = vec![u.distortion.l2.to_bits(), u.distortion.linf.to_bits()];
            for (f, o) in u.fragments.iter().zip(&u.offsets) {
                v.push(f.index as u64);
                v.push(f.mesh.triangles.len() as u64);
                v.extend(f.plane.iter().flat_map(|p| [p.x.to_bits(), p.y.to_bits()]));
                v.extend([o.x.to_bits(), o.y.to_bits(), f.distortion.l2.to_bits()]);
                v.push(f.distortion.flipped as u64);
            }
            v
        };
        let mut reuse = Reuse::default();
        let mut seg = segment(&prep, &base).unwrap();
        let mut last = unroll_all_reusing(&prep, &seg, &base, false, None, &mut reuse);
        assert!(last.fragments.len() >= 3, "{}", last.fragments.len());
        let off = Params {
            disabled_cuts: vec![seg.cuts[seg.cuts.len() - 1]],
            ..base.clone()
        };
        let seam = Params {
            seam_deg: 40.0,
            ..off.clone()
        };
        for (params, reused) in [(&off, true), (&base, true), (&seam, false)] {
            let next = segment(&prep, params).unwrap();
            let planes: Vec<*const DVec2> =
                last.fragments.iter().map(|f| f.plane.as_ptr()).collect();
            let again =
                unroll_all_reusing(&prep, &next, params, false, Some((&seg, last)), &mut reuse);
            let fresh = unroll_all_with(&prep, &next, params, false);
            assert_eq!(bits(&again), bits(&fresh));
            let same = again
                .fragments
                .iter()
                .filter(|f| planes.contains(&f.plane.as_ptr()))
                .count();
            if reused {
                assert!(same >= 1 && same < again.fragments.len(), "{same} reused");
            } else {
                assert_eq!(same, 0);
            }
            (seg, last) = (next, again);
        }
    }
}

#[test]
fn a_plate_is_laid_out_at_about_its_own_size() {
    // A plate 200 mm across, 18 mm high: a flat base disc of radius 60, its underside rising
    // 15° to radius 80, then the rim rising 32° to radius 100, a painted frieze on each.
    let rise = |dr: f64, deg: f64| dr * f64::to_radians(deg).tan();
    let (h1, h2) = (rise(20.0, 15.0), rise(20.0, 15.0) + rise(20.0, 32.0));
    let spec = PotSpec {
        profile: [(0.0, 60.0), (h1, 80.0), (h2, 100.0)]
            .iter()
            .map(|&(h, r)| DVec2::new(h, r))
            .collect(),
        around: 128,
        rings_per_span: 8,
        base: true,
        texture_size: (1024, 256),
    };
    let bands = vec![
        Band {
            bottom: 0.2 * h1,
            top: 0.7 * h1,
            motif: synth::Motif::Zigzag(24),
        },
        Band {
            bottom: h1 + 0.3 * (h2 - h1),
            top: h1 + 0.8 * (h2 - h1),
            motif: synth::Motif::Zigzag(32),
        },
    ];
    let mesh = revolve(&spec, &synth::band_painter(bands, vec![]));
    let params = Params::default();
    let prep = prepared(mesh, &params);
    let seg = segment(&prep, &params).unwrap();
    let unrolled = unroll_all(&prep, &seg, &params);
    let placed: Vec<_> = unrolled
        .fragments
        .iter()
        .zip(&unrolled.offsets)
        .map(|(f, d)| f.outline.translated(*d))
        .collect();
    let tol = params.tolerance_mm;
    for i in 0..placed.len() {
        for j in 0..i {
            assert!(
                !potroll::develop::layout::overlaps(&placed[i], &placed[j], tol),
                "fragments {i} and {j} overlap"
            );
        }
    }
    let extent = |placed: &[potroll::develop::outline::Outline]| {
        let (lo, hi) = placed.iter().fold(
            (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
            |(lo, hi), o| {
                let (a, b) = o.bounds();
                (lo.min(a), hi.max(b))
            },
        );
        hi - lo
    };
    let size = extent(&placed);
    let outlines: Vec<_> = unrolled.fragments.iter().map(|f| f.outline).collect();
    let column = potroll::develop::layout::column_layout(&outlines, params.gap_mm, tol);
    let stacked: Vec<_> = outlines
        .iter()
        .zip(&column)
        .map(|(o, d)| o.translated(*d))
        .collect();
    eprintln!(
        "plate 200 mm across, {} fragments: laid out {size:.1} mm, stacked {:.1} mm",
        placed.len(),
        extent(&stacked)
    );
    assert!(placed.len() >= 2);
    // The rim's development reaches 100 / cos 32° = 117.9 mm from its apex: 1.18 × the plate.
    assert!(
        size.max_element() <= 1.2 * 200.0 && size.min_element() >= 200.0,
        "{size}"
    );
    // Nested about one centre (the column leaves each ring lifted by about the gap).
    let apexes: Vec<DVec2> = placed
        .iter()
        .map(|o| match *o {
            potroll::develop::outline::Outline::Sector { apex, .. } => apex,
            potroll::develop::outline::Outline::Rect { .. } => panic!("a rectangle: {o:?}"),
        })
        .collect();
    assert!(
        apexes.iter().all(|a| a.distance(apexes[0]) < 1e-9),
        "{apexes:?}"
    );
    assert!(
        stacked.iter().any(
            |o| matches!(o, potroll::develop::outline::Outline::Sector { apex, .. }
                if apex.distance(apexes[0]) > 1.0)
        ),
        "the column nests it already"
    );
}
