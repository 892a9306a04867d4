//! A tiny hand-made stroke font for the drawing's numbers: digits, `c`, `m`, `:`, `.`, `-`
//! and space.
//!
//! Why strokes and not `<text>`: resvg is built without its `text` feature (the machine has no
//! fonts), so `<text>` would be invisible in the PNG preview, and fonts differ between Inkscape
//! and Illustrator anyway. Polylines stroked with round caps look the same everywhere.
//!
//! Glyphs are designed on a grid 6 units tall (0 = cap line, 6 = baseline, y down) and scaled
//! to the requested cap height in mm.

use glam::DVec2;

/// Grid units per cap height.
const GRID: f64 = 6.0;
/// Space between glyphs, grid units.
const SPACING: f64 = 1.5;

type Stroke = &'static [(f64, f64)];

/// The strokes of `c` and its ink width (grid units); `None` for characters the font lacks.
fn glyph(c: char) -> Option<(&'static [Stroke], f64)> {
    const ZERO: &[Stroke] = &[&[
        (1.0, 0.0),
        (3.0, 0.0),
        (4.0, 1.0),
        (4.0, 5.0),
        (3.0, 6.0),
        (1.0, 6.0),
        (0.0, 5.0),
        (0.0, 1.0),
        (1.0, 0.0),
    ]];
    const ONE: &[Stroke] = &[
        &[(1.0, 1.0), (2.0, 0.0), (2.0, 6.0)],
        &[(1.0, 6.0), (3.0, 6.0)],
    ];
    const TWO: &[Stroke] = &[&[
        (0.0, 1.0),
        (1.0, 0.0),
        (3.0, 0.0),
        (4.0, 1.0),
        (4.0, 2.0),
        (0.0, 6.0),
        (4.0, 6.0),
    ]];
    const THREE: &[Stroke] = &[&[
        (0.0, 0.0),
        (4.0, 0.0),
        (1.8, 2.5),
        (3.0, 2.5),
        (4.0, 3.5),
        (4.0, 5.0),
        (3.0, 6.0),
        (1.0, 6.0),
        (0.0, 5.0),
    ]];
    const FOUR: &[Stroke] = &[&[(3.0, 6.0), (3.0, 0.0), (0.0, 4.0), (4.0, 4.0)]];
    const FIVE: &[Stroke] = &[&[
        (4.0, 0.0),
        (0.0, 0.0),
        (0.0, 2.5),
        (3.0, 2.5),
        (4.0, 3.5),
        (4.0, 5.0),
        (3.0, 6.0),
        (1.0, 6.0),
        (0.0, 5.0),
    ]];
    const SIX: &[Stroke] = &[&[
        (4.0, 1.0),
        (3.0, 0.0),
        (1.0, 0.0),
        (0.0, 1.0),
        (0.0, 5.0),
        (1.0, 6.0),
        (3.0, 6.0),
        (4.0, 5.0),
        (4.0, 3.5),
        (3.0, 2.5),
        (1.0, 2.5),
        (0.0, 3.5),
    ]];
    const SEVEN: &[Stroke] = &[&[(0.0, 0.0), (4.0, 0.0), (4.0, 1.0), (1.5, 6.0)]];
    const EIGHT: &[Stroke] = &[
        &[
            (1.0, 0.0),
            (3.0, 0.0),
            (4.0, 1.0),
            (4.0, 2.0),
            (3.0, 3.0),
            (1.0, 3.0),
            (0.0, 2.0),
            (0.0, 1.0),
            (1.0, 0.0),
        ],
        &[
            (1.0, 3.0),
            (0.0, 4.0),
            (0.0, 5.0),
            (1.0, 6.0),
            (3.0, 6.0),
            (4.0, 5.0),
            (4.0, 4.0),
            (3.0, 3.0),
        ],
    ];
    const NINE: &[Stroke] = &[&[
        (0.0, 5.0),
        (1.0, 6.0),
        (3.0, 6.0),
        (4.0, 5.0),
        (4.0, 1.0),
        (3.0, 0.0),
        (1.0, 0.0),
        (0.0, 1.0),
        (0.0, 2.5),
        (1.0, 3.5),
        (3.0, 3.5),
        (4.0, 2.5),
    ]];
    const C: &[Stroke] = &[&[
        (3.5, 2.5),
        (3.0, 2.0),
        (1.0, 2.0),
        (0.0, 3.0),
        (0.0, 5.0),
        (1.0, 6.0),
        (3.0, 6.0),
        (3.5, 5.5),
    ]];
    const M: &[Stroke] = &[
        &[(0.0, 6.0), (0.0, 2.0)],
        &[(0.0, 2.8), (0.8, 2.0), (1.2, 2.0), (2.0, 2.8), (2.0, 6.0)],
        &[(2.0, 2.8), (2.8, 2.0), (3.2, 2.0), (4.0, 2.8), (4.0, 6.0)],
    ];
    const COLON: &[Stroke] = &[&[(0.5, 2.2), (0.5, 2.6)], &[(0.5, 5.6), (0.5, 6.0)]];
    const DOT: &[Stroke] = &[&[(0.5, 5.6), (0.5, 6.0)]];
    const MINUS: &[Stroke] = &[&[(0.5, 3.5), (3.5, 3.5)]];
    // For the distortion annotations ("L2 1.0012 / L∞ 1.0345") and legend ("A2/A3").
    const CAP_A: &[Stroke] = &[
        &[(0.0, 6.0), (2.0, 0.0), (4.0, 6.0)],
        &[(0.7, 4.0), (3.3, 4.0)],
    ];
    const CAP_L: &[Stroke] = &[&[(0.0, 0.0), (0.0, 6.0), (3.5, 6.0)]];
    const SLASH: &[Stroke] = &[&[(0.0, 6.0), (3.0, 0.0)]];
    const INFINITY: &[Stroke] = &[&[
        (5.5, 3.5),
        (5.24, 4.21),
        (4.66, 4.55),
        (4.05, 4.51),
        (3.54, 4.25),
        (3.12, 3.89),
        (2.75, 3.5),
        (2.38, 3.11),
        (1.96, 2.75),
        (1.45, 2.49),
        (0.84, 2.45),
        (0.26, 2.79),
        (0.0, 3.5),
        (0.26, 4.21),
        (0.84, 4.55),
        (1.45, 4.51),
        (1.96, 4.25),
        (2.38, 3.89),
        (2.75, 3.5),
        (3.12, 3.11),
        (3.54, 2.75),
        (4.05, 2.49),
        (4.66, 2.45),
        (5.24, 2.79),
        (5.5, 3.5),
    ]];
    Some(match c {
        '0' => (ZERO, 4.0),
        '1' => (ONE, 4.0),
        '2' => (TWO, 4.0),
        '3' => (THREE, 4.0),
        '4' => (FOUR, 4.0),
        '5' => (FIVE, 4.0),
        '6' => (SIX, 4.0),
        '7' => (SEVEN, 4.0),
        '8' => (EIGHT, 4.0),
        '9' => (NINE, 4.0),
        'c' => (C, 3.5),
        'm' => (M, 4.0),
        ':' => (COLON, 1.0),
        '.' => (DOT, 1.0),
        '-' => (MINUS, 4.0),
        ' ' => (&[], 2.5),
        'A' => (CAP_A, 4.0),
        'L' => (CAP_L, 3.5),
        '/' => (SLASH, 3.0),
        '∞' => (INFINITY, 5.5),
        _ => return None,
    })
}

/// Does the font have a glyph for every character of `text`?
pub fn covers(text: &str) -> bool {
    text.chars().all(|c| glyph(c).is_some())
}

/// Width in mm of `text` set at cap height `height_mm` (ink extent: no trailing spacing).
/// Characters the font lacks take the width of a space.
pub fn text_width(text: &str, height_mm: f64) -> f64 {
    let mut width = 0.0;
    let mut first = true;
    for c in text.chars() {
        let w = glyph(c).map_or(2.5, |g| g.1);
        if !first {
            width += SPACING;
        }
        width += w;
        first = false;
    }
    width * height_mm / GRID
}

/// Recommended stroke width (mm) for text of cap height `height_mm`.
pub fn stroke_width(height_mm: f64) -> f64 {
    height_mm * 0.12
}

/// The strokes (polylines, mm on the sheet, y down) of `text` with cap height `height_mm`,
/// its left end at `x` and its baseline at `y`. Characters the font lacks are left blank.
pub fn text_strokes(text: &str, x: f64, y: f64, height_mm: f64) -> Vec<Vec<DVec2>> {
    let unit = height_mm / GRID;
    let mut pen = 0.0;
    let mut out = Vec::new();
    for c in text.chars() {
        let (strokes, w) = glyph(c).unwrap_or((&[], 2.5));
        for stroke in strokes {
            out.push(
                stroke
                    .iter()
                    .map(|&(gx, gy)| DVec2::new(x + (pen + gx) * unit, y + (gy - GRID) * unit))
                    .collect(),
            );
        }
        pen += w + SPACING;
    }
    out
}

/// [`text_strokes`] with the text's ink box centred on `centre` (mm).
pub fn centred_strokes(text: &str, centre: DVec2, height_mm: f64) -> Vec<Vec<DVec2>> {
    let w = text_width(text, height_mm);
    text_strokes(
        text,
        centre.x - 0.5 * w,
        centre.y + 0.5 * height_mm,
        height_mm,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_glyph_stays_in_its_cell() {
        for c in "0123456789cm:.- AL/∞".chars() {
            let (strokes, w) = glyph(c).unwrap_or_else(|| panic!("missing glyph {c:?}"));
            for s in strokes {
                assert!(s.len() >= 2, "{c:?}: a stroke needs two points");
                for &(x, y) in s.iter() {
                    assert!((0.0..=w).contains(&x) && (0.0..=GRID).contains(&y), "{c:?}");
                }
            }
        }
        assert!(covers("10 cm 1:2.5"));
        assert!(!covers("10 in"));
    }

    #[test]
    fn strokes_fill_the_measured_box() {
        let h = 6.0;
        let text = "1:50";
        let strokes = text_strokes(text, 10.0, 20.0, h);
        let pts: Vec<DVec2> = strokes.into_iter().flatten().collect();
        let min = pts.iter().fold(DVec2::INFINITY, |a, p| a.min(*p));
        let max = pts.iter().fold(DVec2::NEG_INFINITY, |a, p| a.max(*p));
        // '1' starts at x = 1 grid unit, '0' ends at the cell's right edge.
        assert!((min.x - 11.0).abs() < 1e-12);
        assert!((max.x - (10.0 + text_width(text, h))).abs() < 1e-12);
        assert!((min.y - 14.0).abs() < 1e-12 && (max.y - 20.0).abs() < 1e-12);
        // 4 + 1.5 + 1 + 1.5 + 4 + 1.5 + 4 grid units at 1 mm each.
        assert!((text_width(text, h) - 17.5).abs() < 1e-12);
    }

    #[test]
    fn centred_text_is_centred() {
        let c = DVec2::new(50.0, 40.0);
        let pts: Vec<DVec2> = centred_strokes("808", c, 4.0)
            .into_iter()
            .flatten()
            .collect();
        let min = pts.iter().fold(DVec2::INFINITY, |a, p| a.min(*p));
        let max = pts.iter().fold(DVec2::NEG_INFINITY, |a, p| a.max(*p));
        assert!(((min + max) * 0.5 - c).length() < 1e-12);
    }
}
