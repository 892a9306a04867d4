//! The publication sheet: the profile drawing beside (landscape) or above (portrait) the
//! rollout, one scale bar and a title block, all in mm at one scale.
//!
//! Arrangement (`m` the margin, `G` = [`BLOCK_GAP_MM`]):
//!
//! ```text
//! landscape:  profile at (m, m), rollout at (m + w_profile + G, m)
//! portrait:   profile at (m, m), rollout at (m, m + h_profile + G)
//! ```
//!
//! and below both, `BAR_GAP_MM` lower (on a fixed paper: at the bottom margin), the scale bar
//! at the left margin and the title block flush with the right margin. `Paper::Fit` sizes the
//! sheet to that content; A4 and A3 fix it (ISO 216, portrait 210 × 297 and 297 × 420 mm,
//! swapped for landscape) and the content must fit inside the margins.
//!
//! Profile mapping. A profile point `(r, h)` (model units) of the right half is drawn at
//! `(x_axis + s·r, y_top + s·(h_max − h))`, the left half at `x_axis − s·r`, `s` the sheet's
//! mm per model unit.

use super::glyphs;
use super::style::{
    AXIS_OVERHANG_MM, BAR_GAP_MM, BLOCK_GAP_MM, CUT_OVERHANG_MM, LEGEND_MARGIN_MM,
    PROFILE_LABEL_MM, PROFILE_TEXT_MM, TITLE_PAD_MM, TITLE_ROW_MM, TITLE_TEXT_MM,
};
use super::{Drawing, PathCmd, format_number};
use crate::analysis::profile::Profile;
use crate::params::{Orientation, Paper};
use glam::DVec2;

/// The standard reductions tried on a fixed paper, as N of 1:N, largest scale first.
pub const STANDARD_SCALES: [f64; 7] = [1.0, 2.0, 2.5, 3.0, 4.0, 5.0, 10.0];

/// The profile as drawn, mm on the sheet (y down).
#[derive(Clone, Debug, PartialEq)]
pub struct DrawnProfile {
    /// The closed section of the left half (filled black); empty without an inner wall.
    pub section: Vec<DVec2>,
    /// The outer wall of the left half as a line, when there is no section to fill (or under
    /// an open section, [`crate::analysis::profile::Profile::open`]).
    pub section_line: Vec<DVec2>,
    /// The exterior silhouette of the right half (open polyline, axis to axis).
    pub silhouette: Vec<DVec2>,
    /// The lid in elevation: its outer wall on the left half and on the right half (open
    /// polylines ending on the axis); empty without a lid.
    pub lid_outline: Vec<DVec2>,
    /// The lid's outer wall on the right half (see `lid_outline`).
    pub lid_silhouette: Vec<DVec2>,
    /// The axis, from below the foot to above the rim (dash-dot).
    pub axis: [DVec2; 2],
    /// The cut planes: horizontal lines over the right half.
    pub cuts: Vec<[DVec2; 2]>,
    /// Fragment numbers (text, centre of its ink box) right of the silhouette.
    pub labels: Vec<(String, DVec2)>,
    /// The pot's dimensions ([`dimension_texts`]; text, centre) below the foot.
    pub texts: Vec<(String, DVec2)>,
}

/// The title block: rows of (label, value), framed, mm on the sheet.
#[derive(Clone, Debug, PartialEq)]
pub struct TitleBlock {
    /// Top-left corner.
    pub origin: DVec2,
    /// Width of the label column.
    pub label_width: f64,
    /// Width and height of the block, mm.
    pub size: DVec2,
    /// The rows, top first: (label, value).
    pub rows: Vec<(String, String)>,
}

impl TitleBlock {
    /// A block of `rows` at the origin, sized to its texts.
    pub fn new(rows: Vec<(String, String)>) -> TitleBlock {
        let col = |f: fn(&(String, String)) -> &String| {
            rows.iter()
                .map(|r| glyphs::text_width(f(r), TITLE_TEXT_MM))
                .fold(0.0, f64::max)
                + 2.0 * TITLE_PAD_MM
        };
        let label_width = col(|r| &r.0);
        let value_width = col(|r| &r.1);
        TitleBlock {
            origin: DVec2::ZERO,
            label_width,
            size: DVec2::new(label_width + value_width, TITLE_ROW_MM * rows.len() as f64),
            rows,
        }
    }

    /// Left end of the baseline of row `k`'s label (`value = false`) or value.
    pub fn text_at(&self, k: usize, value: bool) -> DVec2 {
        let x = if value { self.label_width } else { 0.0 } + TITLE_PAD_MM;
        let y = TITLE_ROW_MM * k as f64 + 0.5 * (TITLE_ROW_MM + TITLE_TEXT_MM);
        self.origin + DVec2::new(x, y)
    }
}

/// What the profile drawing needs besides the profile.
#[derive(Clone, Debug, PartialEq)]
pub struct ProfileMarks {
    /// Heights of the cut planes, model units from the foot.
    pub cuts: Vec<f64>,
    /// Each fragment's number and height range (model units).
    pub segments: Vec<(usize, f64, f64)>,
    /// Real millimetres per model unit (for the printed dimensions).
    pub real_mm_per_unit: f64,
}

/// The pot's dimensions as the sheet prints them below the profile (and the TUI beside its
/// pot): "rim ø 74 mm" (the mouth's outer diameter), "max ø 124 mm" (the widest) and
/// "H 180 mm", real millimetres to 0.1 mm at `real_mm_per_unit`.
pub fn dimension_texts(profile: &Profile, real_mm_per_unit: f64) -> [String; 3] {
    let real = |v: f64| {
        format!(
            "{} mm",
            format_number((v * real_mm_per_unit * 10.0).round() / 10.0)
        )
    };
    let (h_lo, h_hi) = profile.height_range();
    [
        format!("rim ø {}", real(2.0 * profile.rim_radius())),
        format!("max ø {}", real(2.0 * profile.max_radius())),
        format!("H {}", real(h_hi - h_lo)),
    ]
}

/// The profile drawn at `s` mm per model unit with its block's top-left corner at `origin`;
/// returns the drawing and the block's size (mm). `None` for an empty profile.
pub fn draw_profile(
    profile: &Profile,
    marks: &ProfileMarks,
    s: f64,
    origin: DVec2,
) -> Option<(DrawnProfile, DVec2)> {
    if profile.outer.len() < 2 {
        return None;
    }
    let r_max = profile.drawn_max_radius();
    let (h_lo, h_body) = profile.height_range();
    // The rollout's fragments reach the lid's top when the lid is unrolled with the vessel
    // (a lid left out of the rollout has none above the body).
    let h_hi = profile.drawn_top();
    let texts_raw = dimension_texts(profile, marks.real_mm_per_unit);
    let text_w = texts_raw
        .iter()
        .map(|t| glyphs::text_width(t, PROFILE_TEXT_MM))
        .fold(0.0, f64::max);
    let label_w = marks
        .segments
        .iter()
        .map(|(i, _, _)| glyphs::text_width(&i.to_string(), PROFILE_LABEL_MM))
        .fold(0.0, f64::max);
    let half = r_max * s;
    let left_extra = (0.5 * text_w - half).max(0.0);
    let axis_x = origin.x + left_extra + half;
    let top = origin.y + AXIS_OVERHANG_MM;
    let map = |p: DVec2| DVec2::new(axis_x + s * p.x, top + s * (h_hi - p.y));
    let foot_y = top + s * (h_hi - h_lo);
    let section: Vec<DVec2> = profile.section().into_iter().map(map).collect();
    let section_line = if section.is_empty() {
        let mut line: Vec<DVec2> = profile
            .outer
            .iter()
            .map(|p| map(DVec2::new(-p.x, p.y)))
            .collect();
        line.insert(0, DVec2::new(axis_x, foot_y));
        line.push(DVec2::new(axis_x, top));
        line
    } else {
        profile.below_section().into_iter().map(map).collect()
    };
    let silhouette = profile.silhouette().into_iter().map(map).collect();
    let lid_outline = profile.lid_outline().into_iter().map(map).collect();
    let lid_silhouette = profile.lid_silhouette().into_iter().map(map).collect();
    let cuts = marks
        .cuts
        .iter()
        .filter(|&&h| h > h_lo && h < h_hi)
        .map(|&h| {
            let y = top + s * (h_hi - h);
            // Above the body, a cut of the rollout is through the lid (one modelled in the
            // vessel's mesh is unrolled with it).
            let r = match &profile.lid {
                Some(lid) if h > h_body => lid.outer_radius_at(h),
                _ => profile.outer_radius_at(h),
            };
            let x1 = axis_x + s * r + CUT_OVERHANG_MM;
            [DVec2::new(axis_x, y), DVec2::new(x1, y)]
        })
        .collect();
    let label_x = axis_x + half + 2.0 * CUT_OVERHANG_MM + 0.5 * label_w;
    let labels = marks
        .segments
        .iter()
        .map(|&(i, b, t)| {
            let h = 0.5 * (b.max(h_lo) + t.min(h_hi));
            (i.to_string(), DVec2::new(label_x, top + s * (h_hi - h)))
        })
        .collect();
    let text_top = foot_y + AXIS_OVERHANG_MM + 2.0;
    let texts: Vec<(String, DVec2)> = texts_raw
        .iter()
        .enumerate()
        .map(|(k, t)| {
            let y = text_top + (k as f64 + 0.5) * PROFILE_TEXT_MM * 1.8;
            (t.clone(), DVec2::new(axis_x, y))
        })
        .collect();
    let right = (axis_x + half + 2.0 * CUT_OVERHANG_MM + label_w).max(axis_x + 0.5 * text_w);
    let bottom = text_top + texts.len() as f64 * PROFILE_TEXT_MM * 1.8;
    let drawn = DrawnProfile {
        section,
        section_line,
        silhouette,
        lid_outline,
        lid_silhouette,
        axis: [
            DVec2::new(axis_x, top - AXIS_OVERHANG_MM),
            DVec2::new(axis_x, foot_y + AXIS_OVERHANG_MM),
        ],
        cuts,
        labels,
        texts,
    };
    Some((drawn, DVec2::new(right - origin.x, bottom - origin.y)))
}

/// Where the blocks go on the sheet.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arrangement {
    /// Sheet size, mm.
    pub size: DVec2,
    /// Top-left corners of the profile, the rollout, the scale bar and the title block.
    pub profile: DVec2,
    /// Top-left corner of the rollout.
    pub rollout: DVec2,
    /// Top-left corner of the scale bar.
    pub bar: DVec2,
    /// Top-left corner of the title block.
    pub title: DVec2,
}

/// The paper's size in mm for `orientation`; `None` for [`Paper::Fit`].
pub fn paper_size(paper: Paper, orientation: Orientation) -> Option<DVec2> {
    let portrait = match paper {
        Paper::Fit => return None,
        Paper::A4 => DVec2::new(210.0, 297.0),
        Paper::A3 => DVec2::new(297.0, 420.0),
    };
    Some(match orientation {
        Orientation::Portrait => portrait,
        Orientation::Landscape => DVec2::new(portrait.y, portrait.x),
    })
}

/// Arranges blocks of the given sizes (mm; a zero-size profile takes no room) on the sheet
/// (see the module doc). `None` when they do not fit the paper.
pub fn arrange(
    profile: DVec2,
    rollout: DVec2,
    bar: DVec2,
    title: DVec2,
    orientation: Orientation,
    paper: Paper,
    margin: f64,
) -> Option<Arrangement> {
    let gap = if profile == DVec2::ZERO {
        0.0
    } else {
        BLOCK_GAP_MM
    };
    let m = DVec2::splat(margin);
    let (rollout_at, top) = match orientation {
        Orientation::Landscape => (
            DVec2::new(profile.x + gap, 0.0),
            DVec2::new(profile.x + gap + rollout.x, profile.y.max(rollout.y)),
        ),
        Orientation::Portrait => (
            DVec2::new(0.0, profile.y + gap),
            DVec2::new(profile.x.max(rollout.x), profile.y + gap + rollout.y),
        ),
    };
    let foot = DVec2::new(bar.x + BLOCK_GAP_MM + title.x, bar.y.max(title.y));
    let need = DVec2::new(top.x.max(foot.x), top.y + BAR_GAP_MM + foot.y) + 2.0 * m;
    let size = match paper_size(paper, orientation) {
        None => need,
        Some(p) if need.x <= p.x + 1e-9 && need.y <= p.y + 1e-9 => p,
        Some(_) => return None,
    };
    let foot_y = size.y - margin - foot.y;
    Some(Arrangement {
        size,
        profile: m,
        rollout: m + rollout_at,
        bar: DVec2::new(margin, foot_y),
        title: DVec2::new(size.x - margin - title.x, foot_y),
    })
}

/// The size of a drawing's rollout (the bounding box of its outlines and of the fragment
/// numbers beside them, mm) and its top-left corner.
pub fn rollout_box(d: &Drawing) -> (DVec2, DVec2) {
    let pts = d.fragments.iter().flat_map(|f| {
        let label = f.label_box();
        f.outline
            .iter()
            .filter_map(PathCmd::end)
            .chain([label.min, label.max])
    });
    let (lo, hi) = pts.fold((DVec2::INFINITY, DVec2::NEG_INFINITY), |(a, b), p| {
        (a.min(p), b.max(p))
    });
    if lo.x > hi.x {
        return (DVec2::ZERO, DVec2::ZERO);
    }
    (lo, hi - lo)
}

/// Moves every fragment of `d` (outline, image, label, placement, line art, distortion map,
/// annotation) by `delta` mm.
pub fn translate_fragments(d: &mut Drawing, delta: DVec2) {
    for f in &mut d.fragments {
        for c in &mut f.outline {
            *c = match *c {
                PathCmd::MoveTo(p) => PathCmd::MoveTo(p + delta),
                PathCmd::LineTo(p) => PathCmd::LineTo(p + delta),
                PathCmd::ArcTo {
                    radius,
                    large_arc,
                    sweep,
                    to,
                } => PathCmd::ArcTo {
                    radius,
                    large_arc,
                    sweep,
                    to: to + delta,
                },
                PathCmd::Close => PathCmd::Close,
            };
        }
        f.image_min += delta;
        f.label_at += delta;
        f.centre += delta;
        // The plane-to-sheet map and everything already placed with it move too.
        f.placement.origin += delta;
        for p in f.overlay.linework.iter_mut().flatten() {
            *p += delta;
        }
        for p in f
            .overlay
            .colours
            .iter_mut()
            .flat_map(|c| c.2.iter_mut().flatten())
        {
            *p += delta;
        }
        for p in f
            .overlay
            .distortion
            .iter_mut()
            .flat_map(|patch| patch.triangles.iter_mut().flatten())
        {
            *p += delta;
        }
        if let Some((_, at)) = &mut f.overlay.annotation {
            *at += delta;
        }
    }
}

/// Moves a drawn profile by `delta` mm.
fn translate_profile(p: &mut DrawnProfile, delta: DVec2) {
    for q in p
        .section
        .iter_mut()
        .chain(&mut p.section_line)
        .chain(&mut p.silhouette)
        .chain(&mut p.lid_outline)
        .chain(&mut p.lid_silhouette)
        .chain(&mut p.axis)
        .chain(p.cuts.iter_mut().flatten())
        .chain(p.labels.iter_mut().map(|l| &mut l.1))
        .chain(p.texts.iter_mut().map(|l| &mut l.1))
    {
        *q += delta;
    }
}

/// What [`compose`] adds to a rollout drawing.
#[derive(Clone, Debug, PartialEq)]
pub struct SheetLayout {
    /// Profile beside (landscape) or above (portrait) the rollout.
    pub orientation: Orientation,
    /// The paper the sheet is drawn for.
    pub paper: Paper,
    /// Margin around the content, mm.
    pub margin_mm: f64,
    /// Title block rows (label, value).
    pub title_rows: Vec<(String, String)>,
}

/// The sheet's block sizes for a rollout drawing `d` and a profile block: whether they fit.
pub fn fits(d: &Drawing, profile_size: DVec2, layout: &SheetLayout) -> bool {
    let (_, rollout) = rollout_box(d);
    let title = TitleBlock::new(layout.title_rows.clone());
    arrange(
        profile_size,
        rollout,
        d.scale_bar.extent(),
        title.size,
        layout.orientation,
        layout.paper,
        layout.margin_mm,
    )
    .is_some()
}

/// Puts the rollout drawing `d` (from [`super::build_drawing`]), the profile (already drawn
/// at the drawing's scale with its block at the origin, `profile_size` mm) and a title block
/// on one sheet. `None` when they do not fit the paper.
pub fn compose(
    mut d: Drawing,
    profile: Option<(DrawnProfile, DVec2)>,
    layout: &SheetLayout,
) -> Option<Drawing> {
    let (lo, rollout) = rollout_box(&d);
    let profile_size = profile.as_ref().map_or(DVec2::ZERO, |p| p.1);
    let mut title = TitleBlock::new(layout.title_rows.clone());
    let at = arrange(
        profile_size,
        rollout,
        d.scale_bar.extent(),
        title.size,
        layout.orientation,
        layout.paper,
        layout.margin_mm,
    )?;
    translate_fragments(&mut d, at.rollout - lo);
    // The distortion legend stays beside the scale bar.
    let bar_delta = at.bar - d.scale_bar.origin;
    if let Some(legend) = &mut d.legend {
        legend.origin += bar_delta;
    }
    d.scale_bar.origin = at.bar;
    title.origin = at.title;
    d.profile = profile.map(|(mut p, _)| {
        translate_profile(&mut p, at.profile);
        p
    });
    d.title_block = Some(title);
    d.width_mm = at.size.x;
    d.height_mm = at.size.y;
    if let Some(legend) = &d.legend {
        let corner = legend.max_corner() + DVec2::splat(LEGEND_MARGIN_MM);
        d.width_mm = d.width_mm.max(corner.x);
        d.height_mm = d.height_mm.max(corner.y);
    }
    Some(d)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::develop::outline::Outline;
    use crate::drawing::tests::{sheet, single};

    fn marks() -> ProfileMarks {
        ProfileMarks {
            cuts: vec![40.0, 70.0],
            segments: vec![(0, 0.0, 40.0), (1, 40.0, 70.0), (2, 70.0, 100.0)],
            real_mm_per_unit: 1.0,
        }
    }

    fn cylinder() -> Profile {
        Profile {
            outer: vec![DVec2::new(30.0, 0.0), DVec2::new(30.0, 100.0)],
            inner: Vec::new(),
            foot_ring: Vec::new(),
            lid: None,
            open: false,
        }
    }

    #[test]
    fn profile_maps_at_scale_with_axis_cuts_and_texts() {
        let origin = DVec2::new(5.0, 7.0);
        let (p, size) = draw_profile(&cylinder(), &marks(), 0.5, origin).expect("drawn");
        // Axis at origin.x + r·s (the texts are narrower than the pot).
        let axis_x = 5.0 + 15.0;
        assert_eq!(p.axis[0].x, axis_x);
        assert_eq!(p.axis[1].x, axis_x);
        // Rim at the top (after the axis overhang), foot 50 mm below.
        let top = 7.0 + AXIS_OVERHANG_MM;
        assert_eq!(p.silhouette[1], DVec2::new(axis_x + 15.0, top + 50.0));
        assert_eq!(p.silhouette[2], DVec2::new(axis_x + 15.0, top));
        assert_eq!(p.section_line[1], DVec2::new(axis_x - 15.0, top + 50.0));
        assert!(p.section.is_empty());
        assert_eq!(p.axis[1].y - p.axis[0].y, 50.0 + 2.0 * AXIS_OVERHANG_MM);
        // Cut at h = 40: 30 mm above the foot on the sheet → y = top + 30.
        assert_eq!(p.cuts.len(), 2);
        assert_eq!(p.cuts[0][0], DVec2::new(axis_x, top + 30.0));
        assert_eq!(p.cuts[0][1].x, axis_x + 15.0 + CUT_OVERHANG_MM);
        let labels: Vec<&str> = p.labels.iter().map(|l| l.0.as_str()).collect();
        assert_eq!(labels, ["0", "1", "2"]);
        assert_eq!(p.labels[0].1.y, top + 50.0 - 10.0);
        assert_eq!(p.texts[0].0, "rim ø 60 mm");
        assert_eq!(p.texts[1].0, "max ø 60 mm");
        assert_eq!(p.texts[2].0, "H 100 mm");
        assert!(size.x > 30.0 && size.y > 50.0 + 2.0 * AXIS_OVERHANG_MM);
        assert!(draw_profile(&Profile::default(), &marks(), 1.0, origin).is_none());
    }

    /// A lid unrolled with its vessel (modelled in the vessel's mesh): the fragments above the
    /// rim are numbered at their own heights and their cuts reach the lid's outline.
    #[test]
    fn a_lid_s_fragments_are_marked_on_the_lid() {
        let mut pot = cylinder();
        pot.lid = Some(Box::new(Profile {
            outer: vec![DVec2::new(30.0, 100.0), DVec2::new(10.0, 140.0)],
            ..Profile::default()
        }));
        let marks = ProfileMarks {
            cuts: vec![40.0, 120.0],
            segments: vec![(0, 0.0, 40.0), (1, 40.0, 120.0), (2, 120.0, 140.0)],
            real_mm_per_unit: 1.0,
        };
        let (p, _) = draw_profile(&pot, &marks, 1.0, DVec2::ZERO).expect("drawn");
        let top = AXIS_OVERHANG_MM;
        // The top fragment's number at 130 (10 below the knob's top), the lid's cut at 120
        // out to the lid's radius there (20).
        assert_eq!(p.labels[2].1.y, top + 10.0);
        assert_eq!(p.cuts.len(), 2);
        assert_eq!(p.cuts[1][0].y, top + 20.0);
        assert_eq!(p.cuts[1][1].x - p.axis[0].x, 20.0 + CUT_OVERHANG_MM);
    }

    #[test]
    fn arrangement_fits_or_refuses_the_paper() {
        let (profile, rollout) = (DVec2::new(80.0, 120.0), DVec2::new(150.0, 60.0));
        let (bar, title) = (DVec2::new(40.0, 6.0), DVec2::new(50.0, 20.0));
        let fit = arrange(
            profile,
            rollout,
            bar,
            title,
            Orientation::Landscape,
            Paper::Fit,
            10.0,
        )
        .expect("fit always fits");
        assert_eq!(fit.rollout, DVec2::new(10.0 + 80.0 + BLOCK_GAP_MM, 10.0));
        assert_eq!(
            fit.size,
            DVec2::new(
                20.0 + 80.0 + BLOCK_GAP_MM + 150.0,
                20.0 + 120.0 + BAR_GAP_MM + 20.0
            )
        );
        assert_eq!(fit.title.x + title.x, fit.size.x - 10.0);
        let a4 = arrange(
            profile,
            rollout,
            bar,
            title,
            Orientation::Landscape,
            Paper::A4,
            10.0,
        )
        .expect("fits A4 landscape");
        assert_eq!(a4.size, DVec2::new(297.0, 210.0));
        assert_eq!(a4.bar.y + 20.0, 200.0, "furniture on the bottom margin");
        let portrait = arrange(
            profile,
            rollout,
            bar,
            title,
            Orientation::Portrait,
            Paper::A4,
            10.0,
        )
        .expect("fits A4 portrait");
        assert_eq!(
            portrait.rollout,
            DVec2::new(10.0, 10.0 + 120.0 + BLOCK_GAP_MM)
        );
        assert!(
            arrange(
                profile * 2.0,
                rollout,
                bar,
                title,
                Orientation::Landscape,
                Paper::A4,
                10.0
            )
            .is_none()
        );
        assert!(
            arrange(
                profile * 2.0,
                rollout,
                bar,
                title,
                Orientation::Portrait,
                Paper::A3,
                10.0
            )
            .is_some()
        );
    }

    #[test]
    fn compose_moves_every_part_onto_the_sheet() {
        let o = Outline::Rect {
            min: DVec2::ZERO,
            max: DVec2::new(100.0, 40.0),
        };
        let d = single(o, &sheet(1.0, 1.0));
        let drawn = draw_profile(&cylinder(), &marks(), 1.0, DVec2::ZERO).expect("profile");
        let psize = drawn.1;
        let layout = SheetLayout {
            orientation: Orientation::Landscape,
            paper: Paper::Fit,
            margin_mm: 10.0,
            title_rows: vec![
                ("file".into(), "pot.obj".into()),
                ("date".into(), "2026-01-02".into()),
            ],
        };
        assert!(fits(&d, psize, &layout));
        let c = compose(d, Some(drawn), &layout).expect("composed");
        let (lo, size) = rollout_box(&c);
        // The outline and its number, 1.5 mm left of it (one digit: 2 mm wide at 3 mm).
        let number = crate::drawing::style::LABEL_CLEARANCE_MM + glyphs::text_width("3", 3.0);
        assert_eq!(size, DVec2::new(100.0 + number, 40.0));
        assert!((lo - DVec2::new(10.0 + psize.x + BLOCK_GAP_MM, 10.0)).length() < 1e-9);
        let p = c.profile.as_ref().expect("profile");
        assert!((p.axis[0] - DVec2::new(10.0 + 30.0, 10.0)).length() < 1e-9);
        let t = c.title_block.as_ref().expect("title");
        assert!((t.origin.x + t.size.x - (c.width_mm - 10.0)).abs() < 1e-9);
        assert!((t.origin.y + t.size.y - (c.height_mm - 10.0)).abs() < 1e-9);
        assert_eq!(t.rows.len(), 2);
        assert!(t.text_at(1, true).x > t.origin.x + t.label_width);
    }

    #[test]
    fn compose_moves_the_overlays_and_placement_with_their_fragment() {
        let o = Outline::Rect {
            min: DVec2::ZERO,
            max: DVec2::new(100.0, 40.0),
        };
        let mut d = single(o, &sheet(1.0, 1.0));
        let q = DVec2::new(20.0, 10.0);
        let f = &mut d.fragments[0];
        let placed = f.placement.apply(q);
        f.overlay.linework = vec![vec![placed, placed + DVec2::X, placed + DVec2::Y]];
        f.overlay.annotation = Some(("L2 1".into(), placed));
        f.overlay.distortion = vec![crate::drawing::distortion_map::Patch {
            class: 0,
            colour: [1, 2, 3],
            triangles: vec![[placed; 3]],
        }];
        let first = |d: &Drawing| d.fragments[0].outline.iter().find_map(PathCmd::end);
        let before = first(&d).expect("outline");
        let drawn = draw_profile(&cylinder(), &marks(), 1.0, DVec2::ZERO).expect("profile");
        let layout = SheetLayout {
            orientation: Orientation::Landscape,
            paper: Paper::Fit,
            margin_mm: 10.0,
            title_rows: vec![("file".into(), "pot.obj".into())],
        };
        let c = compose(d, Some(drawn), &layout).expect("composed");
        let delta = first(&c).expect("outline") - before;
        assert!(
            delta.length() > 10.0,
            "the rollout moved right of the profile"
        );
        let f = &c.fragments[0];
        let close = |a: DVec2, b: DVec2| (a - b).length() < 1e-9;
        assert!(close(f.placement.apply(q), placed + delta));
        assert!(close(f.overlay.linework[0][0], placed + delta));
        assert!(close(f.overlay.linework[0][2], placed + DVec2::Y + delta));
        assert!(close(
            f.overlay.annotation.as_ref().expect("note").1,
            placed + delta
        ));
        assert!(close(
            f.overlay.distortion[0].triangles[0][1],
            placed + delta
        ));
    }
}
