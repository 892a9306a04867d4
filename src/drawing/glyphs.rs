//! A tiny hand-made stroke font for the drawing's texts: digits, capitals `A`–`Z`, lower-case
//! `a`–`z` (file names are printed as they are: they are case-sensitive), `ε`, `ø`/`Ø`
//! (diameter), and `: . , - _ / ( ) · = + ?` and space. A character the font lacks is drawn
//! as `?`.
//!
//! Why strokes and not `<text>`: resvg is built without its `text` feature (the machine has no
//! fonts), so `<text>` would be invisible in the PNG preview, and fonts differ between Inkscape
//! and Illustrator anyway. Polylines stroked with round caps look the same everywhere.
//!
//! Glyphs are designed on a grid 6 units tall (0 = cap line, 6 = baseline, y down) and scaled
//! to the requested cap height in mm. Lower-case letters stand [`X_HEIGHT`] tall on the
//! baseline (y 2 to 6), their ascenders reach the cap line and the descenders of `g j p q y`
//! reach [`DESCENDER`] below it.

use glam::DVec2;

/// Grid units per cap height.
const GRID: f64 = 6.0;
/// Space between glyphs, grid units.
const SPACING: f64 = 1.5;
/// The lower-case letters' height above the baseline, grid units.
pub const X_HEIGHT: f64 = 4.0;
/// Where the descenders of `g j p q y` end, grid units (below the baseline at 6).
pub const DESCENDER: f64 = 8.0;

type Stroke = &'static [(f64, f64)];

/// The strokes of `c` and its ink width (grid units); `None` for characters the font lacks.
fn base_glyph(c: char) -> Option<(&'static [Stroke], f64)> {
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
    // Lower case: x-height bowls (octagons, as the capitals' rounds) with stems.
    const LA: &[Stroke] = &[
        &[(3.5, 2.0), (3.5, 6.0)],
        &[
            (3.5, 3.0),
            (2.5, 2.0),
            (1.0, 2.0),
            (0.0, 3.0),
            (0.0, 5.0),
            (1.0, 6.0),
            (2.5, 6.0),
            (3.5, 5.0),
        ],
    ];
    const LB: &[Stroke] = &[
        &[(0.0, 0.0), (0.0, 6.0)],
        &[
            (0.0, 3.0),
            (1.0, 2.0),
            (2.5, 2.0),
            (3.5, 3.0),
            (3.5, 5.0),
            (2.5, 6.0),
            (1.0, 6.0),
            (0.0, 5.0),
        ],
    ];
    const LD: &[Stroke] = &[
        &[(3.5, 0.0), (3.5, 6.0)],
        &[
            (3.5, 3.0),
            (2.5, 2.0),
            (1.0, 2.0),
            (0.0, 3.0),
            (0.0, 5.0),
            (1.0, 6.0),
            (2.5, 6.0),
            (3.5, 5.0),
        ],
    ];
    const LE: &[Stroke] = &[&[
        (0.0, 4.0),
        (3.5, 4.0),
        (3.5, 3.0),
        (2.5, 2.0),
        (1.0, 2.0),
        (0.0, 3.0),
        (0.0, 5.0),
        (1.0, 6.0),
        (3.0, 6.0),
        (3.5, 5.5),
    ]];
    const LF: &[Stroke] = &[
        &[(3.0, 0.5), (2.5, 0.0), (1.8, 0.0), (1.0, 0.8), (1.0, 6.0)],
        &[(0.0, 2.0), (2.5, 2.0)],
    ];
    const LG: &[Stroke] = &[
        &[(3.5, 2.0), (3.5, 7.0), (2.5, 8.0), (1.0, 8.0), (0.3, 7.3)],
        &[
            (3.5, 3.0),
            (2.5, 2.0),
            (1.0, 2.0),
            (0.0, 3.0),
            (0.0, 5.0),
            (1.0, 6.0),
            (2.5, 6.0),
            (3.5, 5.0),
        ],
    ];
    const LH: &[Stroke] = &[
        &[(0.0, 0.0), (0.0, 6.0)],
        &[(0.0, 3.0), (1.0, 2.0), (2.5, 2.0), (3.5, 3.0), (3.5, 6.0)],
    ];
    const LI: &[Stroke] = &[&[(0.5, 2.0), (0.5, 6.0)], &[(0.5, 0.4), (0.5, 0.8)]];
    const LJ: &[Stroke] = &[
        &[(1.5, 2.0), (1.5, 7.2), (0.7, 8.0), (0.0, 7.6)],
        &[(1.5, 0.4), (1.5, 0.8)],
    ];
    const LK: &[Stroke] = &[
        &[(0.0, 0.0), (0.0, 6.0)],
        &[(3.0, 2.0), (0.0, 4.5)],
        &[(1.1, 3.6), (3.2, 6.0)],
    ];
    const LL: &[Stroke] = &[&[(0.3, 0.0), (0.3, 5.3), (1.0, 6.0), (1.3, 6.0)]];
    const LN: &[Stroke] = &[
        &[(0.0, 2.0), (0.0, 6.0)],
        &[(0.0, 3.0), (1.0, 2.0), (2.5, 2.0), (3.5, 3.0), (3.5, 6.0)],
    ];
    const LO: &[Stroke] = &[&[
        (1.0, 2.0),
        (2.5, 2.0),
        (3.5, 3.0),
        (3.5, 5.0),
        (2.5, 6.0),
        (1.0, 6.0),
        (0.0, 5.0),
        (0.0, 3.0),
        (1.0, 2.0),
    ]];
    const LP: &[Stroke] = &[
        &[(0.0, 2.0), (0.0, 8.0)],
        &[
            (0.0, 3.0),
            (1.0, 2.0),
            (2.5, 2.0),
            (3.5, 3.0),
            (3.5, 5.0),
            (2.5, 6.0),
            (1.0, 6.0),
            (0.0, 5.0),
        ],
    ];
    const LQ: &[Stroke] = &[
        &[(3.5, 2.0), (3.5, 8.0)],
        &[
            (3.5, 3.0),
            (2.5, 2.0),
            (1.0, 2.0),
            (0.0, 3.0),
            (0.0, 5.0),
            (1.0, 6.0),
            (2.5, 6.0),
            (3.5, 5.0),
        ],
    ];
    const LR: &[Stroke] = &[
        &[(0.0, 2.0), (0.0, 6.0)],
        &[(0.0, 3.2), (1.2, 2.0), (2.8, 2.0)],
    ];
    const LS: &[Stroke] = &[&[
        (3.0, 2.6),
        (2.4, 2.0),
        (0.6, 2.0),
        (0.0, 2.6),
        (0.0, 3.4),
        (0.6, 4.0),
        (2.4, 4.0),
        (3.0, 4.6),
        (3.0, 5.4),
        (2.4, 6.0),
        (0.6, 6.0),
        (0.0, 5.4),
    ]];
    const LT: &[Stroke] = &[
        &[(1.0, 0.5), (1.0, 5.3), (1.7, 6.0), (2.5, 6.0)],
        &[(0.0, 2.0), (2.5, 2.0)],
    ];
    const LU: &[Stroke] = &[
        &[(0.0, 2.0), (0.0, 5.0), (1.0, 6.0), (2.5, 6.0), (3.5, 5.0)],
        &[(3.5, 2.0), (3.5, 6.0)],
    ];
    const LV: &[Stroke] = &[&[(0.0, 2.0), (1.75, 6.0), (3.5, 2.0)]];
    const LW: &[Stroke] = &[&[(0.0, 2.0), (1.0, 6.0), (2.0, 3.0), (3.0, 6.0), (4.0, 2.0)]];
    const LX: &[Stroke] = &[&[(0.0, 2.0), (3.5, 6.0)], &[(3.5, 2.0), (0.0, 6.0)]];
    const LY: &[Stroke] = &[&[(0.0, 2.0), (1.83, 6.0)], &[(3.5, 2.0), (1.0, 8.0)]];
    const LZ: &[Stroke] = &[&[(0.0, 2.0), (3.5, 2.0), (0.0, 6.0), (3.5, 6.0)]];
    const COLON: &[Stroke] = &[&[(0.5, 2.2), (0.5, 2.6)], &[(0.5, 5.6), (0.5, 6.0)]];
    const DOT: &[Stroke] = &[&[(0.5, 5.6), (0.5, 6.0)]];
    const MINUS: &[Stroke] = &[&[(0.5, 3.5), (3.5, 3.5)]];

    const A: &[Stroke] = &[
        &[(0.0, 6.0), (2.0, 0.0), (4.0, 6.0)],
        &[(0.7, 4.0), (3.3, 4.0)],
    ];
    const B: &[Stroke] = &[
        &[
            (0.0, 6.0),
            (0.0, 0.0),
            (3.0, 0.0),
            (4.0, 1.0),
            (4.0, 2.0),
            (3.0, 3.0),
            (0.0, 3.0),
        ],
        &[(3.0, 3.0), (4.0, 4.0), (4.0, 5.0), (3.0, 6.0), (0.0, 6.0)],
    ];
    const CAP_C: &[Stroke] = &[&[
        (4.0, 1.0),
        (3.0, 0.0),
        (1.0, 0.0),
        (0.0, 1.0),
        (0.0, 5.0),
        (1.0, 6.0),
        (3.0, 6.0),
        (4.0, 5.0),
    ]];
    const D: &[Stroke] = &[&[
        (0.0, 0.0),
        (2.5, 0.0),
        (4.0, 1.5),
        (4.0, 4.5),
        (2.5, 6.0),
        (0.0, 6.0),
        (0.0, 0.0),
    ]];
    const E: &[Stroke] = &[
        &[(4.0, 0.0), (0.0, 0.0), (0.0, 6.0), (4.0, 6.0)],
        &[(0.0, 3.0), (3.0, 3.0)],
    ];
    const F: &[Stroke] = &[
        &[(4.0, 0.0), (0.0, 0.0), (0.0, 6.0)],
        &[(0.0, 3.0), (3.0, 3.0)],
    ];
    const G: &[Stroke] = &[&[
        (4.0, 1.0),
        (3.0, 0.0),
        (1.0, 0.0),
        (0.0, 1.0),
        (0.0, 5.0),
        (1.0, 6.0),
        (3.0, 6.0),
        (4.0, 5.0),
        (4.0, 3.5),
        (2.5, 3.5),
    ]];
    const H: &[Stroke] = &[
        &[(0.0, 0.0), (0.0, 6.0)],
        &[(4.0, 0.0), (4.0, 6.0)],
        &[(0.0, 3.0), (4.0, 3.0)],
    ];
    const I: &[Stroke] = &[
        &[(1.0, 0.0), (1.0, 6.0)],
        &[(0.0, 0.0), (2.0, 0.0)],
        &[(0.0, 6.0), (2.0, 6.0)],
    ];
    const J: &[Stroke] = &[&[(4.0, 0.0), (4.0, 5.0), (3.0, 6.0), (1.0, 6.0), (0.0, 5.0)]];
    const K: &[Stroke] = &[
        &[(0.0, 0.0), (0.0, 6.0)],
        &[(4.0, 0.0), (0.0, 3.5)],
        &[(1.3, 2.4), (4.0, 6.0)],
    ];
    const L: &[Stroke] = &[&[(0.0, 0.0), (0.0, 6.0), (4.0, 6.0)]];
    const CAP_M: &[Stroke] = &[&[(0.0, 6.0), (0.0, 0.0), (2.0, 3.5), (4.0, 0.0), (4.0, 6.0)]];
    const N: &[Stroke] = &[&[(0.0, 6.0), (0.0, 0.0), (4.0, 6.0), (4.0, 0.0)]];
    const O: &[Stroke] = ZERO;
    const P: &[Stroke] = &[&[
        (0.0, 6.0),
        (0.0, 0.0),
        (3.0, 0.0),
        (4.0, 1.0),
        (4.0, 2.5),
        (3.0, 3.5),
        (0.0, 3.5),
    ]];
    const Q: &[Stroke] = &[
        &[
            (1.0, 0.0),
            (3.0, 0.0),
            (4.0, 1.0),
            (4.0, 5.0),
            (3.0, 6.0),
            (1.0, 6.0),
            (0.0, 5.0),
            (0.0, 1.0),
            (1.0, 0.0),
        ],
        &[(2.5, 4.5), (4.0, 6.0)],
    ];
    const R: &[Stroke] = &[
        &[
            (0.0, 6.0),
            (0.0, 0.0),
            (3.0, 0.0),
            (4.0, 1.0),
            (4.0, 2.5),
            (3.0, 3.5),
            (0.0, 3.5),
        ],
        &[(2.0, 3.5), (4.0, 6.0)],
    ];
    const S: &[Stroke] = &[&[
        (4.0, 1.0),
        (3.0, 0.0),
        (1.0, 0.0),
        (0.0, 1.0),
        (0.0, 2.0),
        (1.0, 3.0),
        (3.0, 3.0),
        (4.0, 4.0),
        (4.0, 5.0),
        (3.0, 6.0),
        (1.0, 6.0),
        (0.0, 5.0),
    ]];
    const T: &[Stroke] = &[&[(0.0, 0.0), (4.0, 0.0)], &[(2.0, 0.0), (2.0, 6.0)]];
    const U: &[Stroke] = &[&[
        (0.0, 0.0),
        (0.0, 5.0),
        (1.0, 6.0),
        (3.0, 6.0),
        (4.0, 5.0),
        (4.0, 0.0),
    ]];
    const V: &[Stroke] = &[&[(0.0, 0.0), (2.0, 6.0), (4.0, 0.0)]];
    const W: &[Stroke] = &[&[(0.0, 0.0), (1.0, 6.0), (2.0, 2.5), (3.0, 6.0), (4.0, 0.0)]];
    const X: &[Stroke] = &[&[(0.0, 0.0), (4.0, 6.0)], &[(4.0, 0.0), (0.0, 6.0)]];
    const Y: &[Stroke] = &[
        &[(0.0, 0.0), (2.0, 3.0), (4.0, 0.0)],
        &[(2.0, 3.0), (2.0, 6.0)],
    ];
    const Z: &[Stroke] = &[&[(0.0, 0.0), (4.0, 0.0), (0.0, 6.0), (4.0, 6.0)]];
    const EPSILON: &[Stroke] = &[
        &[
            (3.5, 2.5),
            (3.0, 2.0),
            (1.0, 2.0),
            (0.0, 2.8),
            (0.8, 4.0),
            (0.0, 5.2),
            (1.0, 6.0),
            (3.0, 6.0),
            (3.5, 5.5),
        ],
        &[(0.8, 4.0), (2.5, 4.0)],
    ];
    const DIAMETER: &[Stroke] = &[
        &[
            (1.0, 1.0),
            (3.0, 1.0),
            (4.0, 2.0),
            (4.0, 5.0),
            (3.0, 6.0),
            (1.0, 6.0),
            (0.0, 5.0),
            (0.0, 2.0),
            (1.0, 1.0),
        ],
        &[(0.0, 6.5), (4.0, 0.5)],
    ];
    const COMMA: &[Stroke] = &[&[(0.5, 5.4), (0.5, 6.0), (0.0, 7.0)]];
    const UNDERSCORE: &[Stroke] = &[&[(0.0, 6.5), (4.0, 6.5)]];
    const SLASH: &[Stroke] = &[&[(0.0, 6.0), (3.0, 0.0)]];
    const LPAREN: &[Stroke] = &[&[(1.5, 0.0), (0.3, 1.5), (0.3, 4.5), (1.5, 6.0)]];
    const RPAREN: &[Stroke] = &[&[(0.0, 0.0), (1.2, 1.5), (1.2, 4.5), (0.0, 6.0)]];
    const MIDDOT: &[Stroke] = &[&[(0.5, 3.3), (0.5, 3.7)]];
    const EQUALS: &[Stroke] = &[&[(0.5, 2.5), (3.5, 2.5)], &[(0.5, 4.5), (3.5, 4.5)]];
    const PLUS: &[Stroke] = &[&[(0.5, 3.5), (3.5, 3.5)], &[(2.0, 2.0), (2.0, 5.0)]];
    const QUESTION: &[Stroke] = &[
        &[
            (0.0, 1.0),
            (1.0, 0.0),
            (3.0, 0.0),
            (4.0, 1.0),
            (4.0, 2.0),
            (2.0, 3.5),
            (2.0, 4.5),
        ],
        &[(2.0, 5.6), (2.0, 6.0)],
    ];
    // For the distortion annotations ("L2 1.0012 / L∞ 1.0345").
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
        'a' => (LA, 3.5),
        'b' => (LB, 3.5),
        'c' => (C, 3.5),
        'd' => (LD, 3.5),
        'e' => (LE, 3.5),
        'f' => (LF, 3.0),
        'g' => (LG, 3.5),
        'h' => (LH, 3.5),
        'i' => (LI, 1.0),
        'j' => (LJ, 1.5),
        'k' => (LK, 3.2),
        'l' => (LL, 1.3),
        'm' => (M, 4.0),
        'n' => (LN, 3.5),
        'o' => (LO, 3.5),
        'p' => (LP, 3.5),
        'q' => (LQ, 3.5),
        'r' => (LR, 2.8),
        's' => (LS, 3.0),
        't' => (LT, 2.5),
        'u' => (LU, 3.5),
        'v' => (LV, 3.5),
        'w' => (LW, 4.0),
        'x' => (LX, 3.5),
        'y' => (LY, 3.5),
        'z' => (LZ, 3.5),
        ':' => (COLON, 1.0),
        '.' => (DOT, 1.0),
        '-' => (MINUS, 4.0),
        ' ' => (&[], 2.5),
        'A' => (A, 4.0),
        'B' => (B, 4.0),
        'C' => (CAP_C, 4.0),
        'D' => (D, 4.0),
        'E' => (E, 4.0),
        'F' => (F, 4.0),
        'G' => (G, 4.0),
        'H' => (H, 4.0),
        'I' => (I, 2.0),
        'J' => (J, 4.0),
        'K' => (K, 4.0),
        'L' => (L, 4.0),
        'M' => (CAP_M, 4.0),
        'N' => (N, 4.0),
        'O' => (O, 4.0),
        'P' => (P, 4.0),
        'Q' => (Q, 4.0),
        'R' => (R, 4.0),
        'S' => (S, 4.0),
        'T' => (T, 4.0),
        'U' => (U, 4.0),
        'V' => (V, 4.0),
        'W' => (W, 4.0),
        'X' => (X, 4.0),
        'Y' => (Y, 4.0),
        'Z' => (Z, 4.0),
        'ε' => (EPSILON, 3.5),
        'ø' | 'Ø' | '⌀' => (DIAMETER, 4.0),
        ',' => (COMMA, 1.0),
        '_' => (UNDERSCORE, 4.0),
        '/' => (SLASH, 3.0),
        '∞' => (INFINITY, 5.5),
        '(' => (LPAREN, 1.5),
        ')' => (RPAREN, 1.2),
        '·' => (MIDDOT, 1.0),
        '=' => (EQUALS, 4.0),
        '+' => (PLUS, 4.0),
        '?' => (QUESTION, 4.0),
        _ => return None,
    })
}

/// A glyph: its strokes (grid units, left end of the baseline at `(0, GRID)`) and its advance
/// width (grid units).
#[derive(Clone, Copy)]
struct Glyph {
    strokes: &'static [Stroke],
    width: f64,
}

/// The glyph of `c`; `None` when the font lacks it.
fn glyph(c: char) -> Option<Glyph> {
    base_glyph(c).map(|(strokes, width)| Glyph { strokes, width })
}

/// The glyph of `c`, or `?` for a character the font lacks.
fn glyph_or_question(c: char) -> Glyph {
    glyph(c).unwrap_or_else(|| {
        glyph('?').unwrap_or(Glyph {
            strokes: &[],
            width: 2.5,
        })
    })
}

/// Does the font have a glyph for every character of `text`?
pub fn covers(text: &str) -> bool {
    text.chars().all(|c| glyph(c).is_some())
}

/// Width in mm of `text` set at cap height `height_mm` (ink extent: no trailing spacing).
/// Characters the font lacks take the width of `?`.
pub fn text_width(text: &str, height_mm: f64) -> f64 {
    let mut width = 0.0;
    let mut first = true;
    for c in text.chars() {
        let w = glyph_or_question(c).width;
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
/// its left end at `x` and its baseline at `y`. Characters the font lacks are drawn as `?`.
pub fn text_strokes(text: &str, x: f64, y: f64, height_mm: f64) -> Vec<Vec<DVec2>> {
    let unit = height_mm / GRID;
    let mut pen = 0.0;
    let mut out = Vec::new();
    for c in text.chars() {
        let g = glyph_or_question(c);
        for stroke in g.strokes {
            out.push(
                stroke
                    .iter()
                    .map(|&(gx, gy)| DVec2::new(x + (pen + gx) * unit, y + (gy - GRID) * unit))
                    .collect(),
            );
        }
        pen += g.width + SPACING;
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
        let all = "0123456789:.- ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyzε()·=+?/∞";
        for c in all.chars() {
            let g = glyph(c).unwrap_or_else(|| panic!("missing glyph {c:?}"));
            let bottom = if "gjpqy".contains(c) { DESCENDER } else { GRID };
            for s in g.strokes {
                assert!(s.len() >= 2, "{c:?}: a stroke needs two points");
                for &(x, y) in s.iter() {
                    assert!(
                        (0.0..=g.width + 1e-12).contains(&x) && (0.0..=bottom).contains(&y),
                        "{c:?}"
                    );
                }
            }
        }
        // The descenders of `,` and `_` (and the slash of `ø`) may leave the cell downward.
        for c in [',', '_', 'ø'] {
            assert!(glyph(c).is_some());
        }
        assert!(covers("10 cm 1:2.5"));
        assert!(covers("Vase_01.obj 2026-12-13 ε 0.123 ø 74 mm"));
        assert!(!covers("10 §"));
        // A missing character takes the place and shape of `?`.
        assert_eq!(text_width("§", 6.0), text_width("?", 6.0));
        assert_eq!(
            text_strokes("§", 0.0, 0.0, 6.0),
            text_strokes("?", 0.0, 0.0, 6.0)
        );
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
    fn lower_case_letters_are_their_own_on_the_baseline() {
        // At 6 mm a grid unit is 1 mm: the baseline at y = 10, the cap line at 4.
        let pts = |t: &str| -> Vec<DVec2> { text_strokes(t, 0.0, 10.0, 6.0).concat() };
        let top = |p: &[DVec2]| p.iter().map(|q| q.y).fold(f64::INFINITY, f64::min);
        let bottom = |p: &[DVec2]| p.iter().map(|q| q.y).fold(f64::NEG_INFINITY, f64::max);
        for c in 'a'..='z' {
            let (lower, upper) = (c.to_string(), c.to_ascii_uppercase().to_string());
            let p = pts(&lower);
            assert_ne!(p, pts(&upper), "{c}: not the capital");
            let ascender = "bdfhklt".contains(c);
            let dotted = "ij".contains(c);
            let want_top = if ascender { 4.0 } else { 10.0 - X_HEIGHT };
            if !dotted {
                assert!(
                    (top(&p) - want_top).abs() <= 0.5 + 1e-12,
                    "{c}: top {}",
                    top(&p)
                );
            }
            let want_bottom = if "gjpqy".contains(c) {
                10.0 + DESCENDER - GRID
            } else {
                10.0
            };
            assert!((bottom(&p) - want_bottom).abs() <= 0.5 + 1e-12, "{c}");
        }
        // A file name keeps its case: `Vase.obj` is not `VASE.OBJ`.
        assert_ne!(pts("Vase.obj"), pts("VASE.OBJ"));
        assert!(covers("Vase_01.obj"));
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
