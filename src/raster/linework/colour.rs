//! Ink by colour (step 5 of [`crate::raster::linework`]): the line art's two luminance
//! classes, ink and clay, each split in two by colour when its pixels hold two colours far
//! apart, so that black and red paint, or a blue wash on white, are told apart.
//!
//! 1. Every opaque pixel's colour in CIELAB (D65, from the stored sRGB values), clustered by
//!    its [`chromaticity`] `100 (a*, b*) / (L* + 16)`, which the light does not change
//!    (the luminance split has already used the lightness).
//! 2. Within a class, two-means on the chromaticity (seeded by the class's median and the mean of
//!    the pixels far from it: beyond three robust standard deviations and half of
//!    [`MIN_SEPARATION`]; eight rounds on at most [`MAX_SAMPLES`] evenly spaced pixels). The
//!    split is kept when the two centres are at least [`MIN_SEPARATION`] apart, at least
//!    [`MIN_FISHER`] times the classes' pooled spread, and the smaller holds at least
//!    [`MIN_SHARE`] of the class, and when the two halves have different names (step 4: a
//!    shadow's black and the lit black are one ink). Otherwise the class is one colour.
//! 3. The ink class's darker half (in mean `L*`) stays the principal ink, filled solid; its
//!    other half, and the clay class's smaller half (paint lighter than the luminance
//!    threshold: red, gold, green or blue on white ware), are coloured ink, drawn as
//!    outlines. A coloured class's field is the smaller of the luminance field (normalised
//!    by the ink's contrast, so ±½ at the two classes' means; negated for the clay's class)
//!    and the colour field `(|x − c_o|² − |x − c|²) / |c − c_o|²` (±1 at the two centres),
//!    so its edge is where either changes; transparent pixels are outside it.
//! 4. A class is named as lit: by its mean chromaticity at the lightness of its brightest
//!    tenth (the 90th percentile of its `L*`), as a colour: `black`, `grey` or `white` under
//!    [`GREY_CHROMA`] of chroma (under twice that when `L*` < 30: dark colours show little
//!    chroma), `brown` for dark, dull orange hues (20–80°, `L*` < 55, chroma under `0.7 (L* + 16)`),
//!    else by hue (`red`,
//!    `orange`, `yellow`, `green`, `blue`, `purple`).

use super::{EXTEND_PX, OPAQUE_ALPHA};
use crate::raster::bake::Baked;
use rayon::prelude::*;

/// Pixels clustered at most: evenly spaced over the class.
pub const MAX_SAMPLES: usize = 100_000;

/// Least distance between the two colours of a split, `(a*, b*)` units.
pub const MIN_SEPARATION: f64 = 20.0;

/// Least ratio of a split's centre distance to the pooled standard deviation of its halves
/// (along the line between the centres): a single noisy colour split in two gives about 1.6.
pub const MIN_FISHER: f64 = 3.0;

/// Least share of its class the smaller colour of a split holds.
pub const MIN_SHARE: f64 = 0.01;

/// Colours with less chroma than this are named black, grey or white.
pub const GREY_CHROMA: f64 = 15.0;

/// One colour of ink besides the principal: its name, mean colour and field.
#[derive(Clone, Debug, PartialEq)]
pub struct ColourField {
    /// Its name ([`colour_name`]).
    pub name: String,
    /// The mean sRGB colour of its pixels.
    pub rgb: [u8; 3],
    /// The field on the padded grid (positive inside), as the contours read it.
    pub field: Vec<f64>,
}

/// What the colour split of a fragment gives.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Split {
    /// The principal ink's field when the ink class was split (else the luminance field
    /// stands).
    pub principal: Option<Vec<f64>>,
    /// The principal ink's name and mean colour, when the ink class was split.
    pub principal_colour: Option<(String, [u8; 3])>,
    /// The coloured inks.
    pub colours: Vec<ColourField>,
}

/// An sRGB channel (0..255) as linear light (0..1), from a table made once.
fn linear(c: u8) -> f64 {
    static TABLE: std::sync::OnceLock<[f64; 256]> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        std::array::from_fn(|k| {
            let c = k as f64 / 255.0;
            if c <= 0.04045 {
                c / 12.92
            } else {
                ((c + 0.055) / 1.055).powf(2.4)
            }
        })
    })[usize::from(c)]
}

/// sRGB (0..255) to CIELAB, D65.
pub fn lab(rgb: [u8; 3]) -> [f64; 3] {
    let (x, y, z) = xyz(linear(rgb[0]), linear(rgb[1]), linear(rgb[2]));
    let (fx, fy, fz) = (lab_f(x), lab_f(y), lab_f(z));
    [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)]
}

/// [`lab`] with CIELAB's `f(t)` read from a table of 4096 steps over `0..1`, linearly
/// interpolated (within 0.005 of the exact `L*`, `a*`, `b*`: the clustering's colours, at about a
/// third of the time of three cube roots).
pub fn lab_fast(rgb: [u8; 3]) -> [f64; 3] {
    const STEPS: usize = 4096;
    static F: std::sync::OnceLock<Vec<f64>> = std::sync::OnceLock::new();
    let table = F.get_or_init(|| {
        (0..=STEPS)
            .map(|k| lab_f(k as f64 / STEPS as f64))
            .collect()
    });
    let f = |t: f64| {
        let x = t.clamp(0.0, 1.0) * STEPS as f64;
        let k = (x as usize).min(STEPS - 1);
        table[k] + (x - k as f64) * (table[k + 1] - table[k])
    };
    let (x, y, z) = xyz(linear(rgb[0]), linear(rgb[1]), linear(rgb[2]));
    let (fx, fy, fz) = (f(x), f(y), f(z));
    [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)]
}

/// Linear sRGB to CIE XYZ relative to D65's white (`X/Xn`, `Y/Yn`, `Z/Zn`).
fn xyz(r: f64, g: f64, b: f64) -> (f64, f64, f64) {
    (
        (0.412_456_4 * r + 0.357_576_1 * g + 0.180_437_5 * b) / 0.950_47,
        0.212_672_9 * r + 0.715_152_2 * g + 0.072_175 * b,
        (0.019_333_9 * r + 0.119_192 * g + 0.950_304_1 * b) / 1.088_83,
    )
}

/// CIELAB's `f(t)`: the cube root, linear below `(6/29)³`.
fn lab_f(t: f64) -> f64 {
    if t > 216.0 / 24389.0 {
        t.cbrt()
    } else {
        (24389.0 / 27.0 * t + 16.0) / 116.0
    }
}

/// [`chromaticity`] of an sRGB colour, from a table over its six high bits per channel
/// (made once, 2 MiB; each colour read as the middle of its cell, at most two levels off).
/// The fields of the colours read every pixel's, where the clustering's samples take
/// [`lab_fast`].
pub fn chromaticity_of(r: u8, g: u8, b: u8) -> [f32; 2] {
    static TABLE: std::sync::OnceLock<Vec<[f32; 2]>> = std::sync::OnceLock::new();
    let table = TABLE.get_or_init(|| {
        (0..1usize << 18)
            .into_par_iter()
            .map(|k| {
                let mid = |q: usize| ((q << 2) | 2) as u8;
                let x = chromaticity(lab_fast([mid(k >> 12), mid((k >> 6) & 63), mid(k & 63)]));
                [x[0] as f32, x[1] as f32]
            })
            .collect()
    });
    table[(usize::from(r >> 2) << 12) | (usize::from(g >> 2) << 6) | usize::from(b >> 2)]
}

/// The chromaticity the colours are clustered by: `100 (a*, b*) / (L* + 16)`. Light falling
/// on a colour scales its CIE XYZ, and so `L* + 16`, `a*` and `b*` alike (by the cube root
/// of the factor, above the darkest shades), so this ratio is the paint's whatever the light:
/// a shadow side's clay is the lit side's clay.
pub fn chromaticity(lab: [f64; 3]) -> [f64; 2] {
    let s = 100.0 / (lab[0] + 16.0);
    [lab[1] * s, lab[2] * s]
}

/// The name of a colour by its CIELAB coordinates (see the module docs).
pub fn colour_name(lab: [f64; 3]) -> &'static str {
    let chroma = lab[1].hypot(lab[2]);
    let hue = lab[2].atan2(lab[1]).to_degrees().rem_euclid(360.0);
    // Dark colours show little chroma: a dark brown or a deep blue-black is black paint.
    if chroma < GREY_CHROMA || (lab[0] < 30.0 && chroma < 2.0 * GREY_CHROMA) {
        return if lab[0] < 35.0 {
            "black"
        } else if lab[0] < 75.0 {
            "grey"
        } else {
            "white"
        };
    }
    match hue {
        h if (20.0..80.0).contains(&h) && lab[0] < 55.0 && chroma < 0.7 * (lab[0] + 16.0) => {
            "brown"
        }
        h if h < 45.0 => "red",
        h if h < 70.0 => "orange",
        h if h < 105.0 => "yellow",
        h if h < 200.0 => "green",
        h if h < 300.0 => "blue",
        h if h < 345.0 => "purple",
        _ => "red",
    }
}

/// Two-means of `pts` (see the module docs): the two centres and the share of the points
/// nearer the second, when the split is kept.
pub fn two_means(pts: &[[f64; 2]]) -> Option<([f64; 2], [f64; 2], f64)> {
    if pts.len() < 2 {
        return None;
    }
    let d2 = |p: &[f64; 2], c: &[f64; 2]| (p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2);
    let mean = |it: &mut dyn Iterator<Item = &[f64; 2]>| {
        let (mut s, mut n) = ([0.0; 2], 0usize);
        for p in it {
            s[0] += p[0];
            s[1] += p[1];
            n += 1;
        }
        (n > 0).then(|| [s[0] / n as f64, s[1] / n as f64])
    };
    // Seeds: the points' median, and the mean of those far from it (beyond three robust
    // standard deviations, and at least half the least separation): a small colour far
    // from a broad one is found, where the farthest point would be an outlier.
    let median = |k: usize| {
        let mut v: Vec<f64> = pts.iter().map(|p| p[k]).collect();
        let mid = v.len() / 2;
        *v.select_nth_unstable_by(mid, f64::total_cmp).1
    };
    let m = [median(0), median(1)];
    let mut dist: Vec<f64> = pts.iter().map(|p| d2(p, &m).sqrt()).collect();
    let mid = dist.len() / 2;
    let mad = *dist.select_nth_unstable_by(mid, f64::total_cmp).1;
    let reach = (3.0 * 1.4826 * mad).max(0.5 * MIN_SEPARATION);
    let far = mean(&mut pts.iter().filter(|p| d2(p, &m).sqrt() > reach))?;
    let (mut c0, mut c1) = (m, far);
    for _ in 0..8 {
        let near1 = |p: &&[f64; 2]| d2(p, &c1) < d2(p, &c0);
        let n0 = mean(&mut pts.iter().filter(|p| !near1(p)));
        let n1 = mean(&mut pts.iter().filter(near1));
        match (n0, n1) {
            (Some(a), Some(b)) => (c0, c1) = (a, b),
            _ => return None,
        }
    }
    // The smaller half second.
    let ones = pts.iter().filter(|p| d2(p, &c1) < d2(p, &c0)).count();
    if ones * 2 > pts.len() {
        std::mem::swap(&mut c0, &mut c1);
    }
    let share = pts.iter().filter(|p| d2(p, &c1) < d2(p, &c0)).count() as f64 / pts.len() as f64;
    let sep = d2(&c0, &c1).sqrt();
    // The spread along the line between the centres, pooled over both halves.
    let dir = [(c1[0] - c0[0]) / sep, (c1[1] - c0[1]) / sep];
    let var: f64 = pts
        .iter()
        .map(|p| {
            let c = if d2(p, &c1) < d2(p, &c0) { c1 } else { c0 };
            ((p[0] - c[0]) * dir[0] + (p[1] - c[1]) * dir[1]).powi(2)
        })
        .sum::<f64>()
        / pts.len() as f64;
    let kept = sep >= MIN_SEPARATION && sep >= MIN_FISHER * var.sqrt() && share >= MIN_SHARE;
    kept.then_some((c0, c1, share))
}

/// The colour split of `baked` (see the module docs), `field` its luminance field on the
/// padded grid and `contrast` the ink's contrast: the fields of the principal ink (when the
/// ink class holds two colours) and of the coloured inks. The clustering reads a sample of
/// the pixels; the fields, made only for a split that is kept, read them all.
pub fn split(baked: &Baked, field: &[f64], contrast: f64) -> Split {
    let (w, h) = (baked.width as usize, baked.height as usize);
    let e = EXTEND_PX;
    let pw = w + 2 * e;
    let opaque = |k: usize| baked.rgba[4 * k + 3] >= OPAQUE_ALPHA;
    let rgb = |k: usize| {
        [
            baked.rgba[4 * k],
            baked.rgba[4 * k + 1],
            baked.rgba[4 * k + 2],
        ]
    };
    let at = |k: usize| (k / w + e) * pw + k % w + e;
    let step = (w * h).div_ceil(2 * MAX_SAMPLES).max(1);
    let (mut ink, mut clay) = (Vec::new(), Vec::new());
    let (mut ink_lab, mut clay_lab) = (Vec::new(), Vec::new());
    for k in (0..w * h).step_by(step).filter(|&k| opaque(k)) {
        let l = lab_fast(rgb(k));
        if field[at(k)] > 0.0 {
            ink.push(chromaticity(l));
            ink_lab.push(l);
        } else {
            clay.push(chromaticity(l));
            clay_lab.push(l);
        }
    }
    // A split of a class into two colours of one name is no split (a shadow's black and
    // the lit black). Each half is named as lit: its mean chromaticity at the lightness
    // of its brightest tenth (the 90th percentile of its L*).
    let split_of = |pts: &[[f64; 2]], labs: &[[f64; 3]]| {
        let (c0, c1, share) = two_means(pts)?;
        let d2 = |p: &[f64; 2], c: &[f64; 2]| (p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2);
        let (mut l0, mut l1) = (Vec::new(), Vec::new());
        for (p, l) in pts.iter().zip(labs) {
            if d2(p, &c1) < d2(p, &c0) {
                l1.push(l[0]);
            } else {
                l0.push(l[0]);
            }
        }
        let name = |c: [f64; 2], mut ls: Vec<f64>| {
            let k = (ls.len() * 9 / 10).min(ls.len().saturating_sub(1));
            let l = ls.select_nth_unstable_by(k, f64::total_cmp).1.to_owned();
            let s = (l + 16.0) / 100.0;
            colour_name([l, c[0] * s, c[1] * s]).to_string()
        };
        if l0.is_empty() || l1.is_empty() {
            return None;
        }
        let (n0, n1) = (name(c0, l0), name(c1, l1));
        (n0 != n1).then_some((c0, c1, share, n0, n1))
    };
    // The field of centre `c` against `o` within class `ink` (the smaller of the colour
    // field and the class's normalised luminance field), `extended` the value past the
    // outline; and the mean colour of its pixels.
    // Every opaque pixel's chromaticity (NaN where transparent), made once a split is kept.
    let chroma_all = std::sync::OnceLock::new();
    let chroma_of = || {
        chroma_all.get_or_init(|| {
            baked
                .rgba
                .par_chunks_exact(4)
                .map(|p| {
                    if p[3] >= OPAQUE_ALPHA {
                        chromaticity_of(p[0], p[1], p[2])
                    } else {
                        [f32::NAN; 2]
                    }
                })
                .collect::<Vec<[f32; 2]>>()
        })
    };
    let class_field = |c: [f64; 2], o: [f64; 2], ink: bool, extended: bool| {
        let chroma = chroma_of();
        let norm = (c[0] - o[0]).powi(2) + (c[1] - o[1]).powi(2);
        let sign = if ink { 1.0 } else { -1.0 };
        let mut f: Vec<f64> = if extended {
            field.par_iter().map(|v| sign * v / contrast).collect()
        } else {
            vec![-1.0; field.len()]
        };
        // Image row `j` is padded row `j + e`, its pixels from column `e`.
        let (sum, n) = f
            .par_chunks_mut(pw)
            .skip(e)
            .take(h)
            .enumerate()
            .map(|(j, row)| {
                let (mut sum, mut n) = ([0.0f64; 3], 0usize);
                for i in 0..w {
                    let k = j * w + i;
                    let a = i + e;
                    if !opaque(k) {
                        if !extended {
                            row[a] = -1.0;
                        }
                        continue;
                    }
                    let x = chroma[k].map(f64::from);
                    let d = |q: [f64; 2]| (x[0] - q[0]).powi(2) + (x[1] - q[1]).powi(2);
                    let v = ((d(o) - d(c)) / norm).min(sign * field[(j + e) * pw + a] / contrast);
                    row[a] = v;
                    if v > 0.0 {
                        let p = rgb(k);
                        for ch in 0..3 {
                            sum[ch] += f64::from(p[ch]);
                        }
                        n += 1;
                    }
                }
                (sum, n)
            })
            .reduce(
                || ([0.0; 3], 0),
                |a, b| {
                    (
                        [a.0[0] + b.0[0], a.0[1] + b.0[1], a.0[2] + b.0[2]],
                        a.1 + b.1,
                    )
                },
            );
        let n = n.max(1) as f64;
        (f, sum.map(|s| (s / n).round() as u8))
    };
    let mut out = Split::default();
    if let Some((c0, c1, _, n0, n1)) = split_of(&ink, &ink_lab) {
        let darker_first = {
            // The mean L* of the ink samples nearer each centre.
            let d2 = |p: &[f64; 2], c: &[f64; 2]| (p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2);
            let (mut l0, mut n0, mut l1, mut n1) = (0.0, 0usize, 0.0, 0usize);
            for (x, l) in ink.iter().zip(&ink_lab) {
                if d2(x, &c1) < d2(x, &c0) {
                    l1 += l[0];
                    n1 += 1;
                } else {
                    l0 += l[0];
                    n0 += 1;
                }
            }
            l0 / n0.max(1) as f64 <= l1 / n1.max(1) as f64
        };
        let ((cp, np), (cs, ns)) = if darker_first {
            ((c0, n0), (c1, n1))
        } else {
            ((c1, n1), (c0, n0))
        };
        let (fp, rgbp) = class_field(cp, cs, true, true);
        let (fs, rgbs) = class_field(cs, cp, true, false);
        out.principal = Some(fp);
        out.principal_colour = Some((np, rgbp));
        out.colours.push(ColourField {
            name: ns,
            rgb: rgbs,
            field: fs,
        });
    }
    if let Some((c0, c1, _, _, n1)) = split_of(&clay, &clay_lab) {
        let (f1, rgb1) = class_field(c1, c0, false, false);
        out.colours.push(ColourField {
            name: n1,
            rgb: rgb1,
            field: f1,
        });
    }
    out
}

/// The name and mean colour of the ink of `baked` (the pixels where the padded `field` is
/// positive), from a sample of its pixels; `None` when the sample holds no ink.
pub fn ink_colour(baked: &Baked, field: &[f64]) -> Option<(String, [u8; 3])> {
    let (w, h) = (baked.width as usize, baked.height as usize);
    let e = EXTEND_PX;
    let pw = w + 2 * e;
    let step = (w * h).div_ceil(2 * MAX_SAMPLES).max(1);
    let (mut sum, mut n) = ([0.0f64; 3], 0usize);
    for k in (0..w * h).step_by(step) {
        let p = &baked.rgba[4 * k..4 * k + 4];
        if p[3] >= OPAQUE_ALPHA && field[(k / w + e) * pw + k % w + e] > 0.0 {
            for ch in 0..3 {
                sum[ch] += f64::from(p[ch]);
            }
            n += 1;
        }
    }
    (n > 0).then(|| {
        let rgb = sum.map(|s| (s / n as f64).round() as u8);
        (colour_name(lab(rgb)).to_string(), rgb)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lab_of_known_colours_and_their_names() {
        let white = lab([255, 255, 255]);
        assert!((white[0] - 100.0).abs() < 0.01 && white[1].abs() < 0.01 && white[2].abs() < 0.01);
        assert_eq!(lab([0, 0, 0]), [0.0, 0.0, 0.0]);
        // sRGB red: L* 53.24, a* 80.09, b* 67.20 (published values).
        let red = lab([255, 0, 0]);
        assert!((red[0] - 53.24).abs() < 0.05, "{red:?}");
        assert!(
            (red[1] - 80.09).abs() < 0.1 && (red[2] - 67.20).abs() < 0.1,
            "{red:?}"
        );
        assert_eq!(colour_name(red), "red");
        assert_eq!(colour_name(lab([20, 40, 140])), "blue");
        assert_eq!(colour_name(lab([30, 140, 40])), "green");
        assert_eq!(colour_name(lab([200, 160, 30])), "yellow");
        assert_eq!(colour_name(lab([20, 20, 22])), "black");
        assert_eq!(colour_name(lab([240, 240, 236])), "white");
        assert_eq!(colour_name(lab([150, 48, 34])), "red");
        // The table's Lab is the exact one to 0.005 over a grid of colours.
        for r in (0..=255u8).step_by(15) {
            for g in (0..=255u8).step_by(17) {
                for b in (0..=255u8).step_by(51) {
                    let (e, f) = (lab([r, g, b]), lab_fast([r, g, b]));
                    for k in 0..3 {
                        assert!((e[k] - f[k]).abs() < 5e-3, "{r} {g} {b}: {e:?} {f:?}");
                    }
                }
            }
        }
        assert_eq!(colour_name(lab([58, 32, 22])), "black");
        assert_eq!(colour_name(lab([110, 70, 40])), "brown");
    }

    #[test]
    fn two_means_splits_two_colours_and_not_one_noisy_colour() {
        let mut rng = crate::mesh::synth::SplitMix(5);
        let mut blob = |c: [f64; 2], n: usize, s: f64| -> Vec<[f64; 2]> {
            (0..n)
                .map(|_| [c[0] + s * rng.gauss(), c[1] + s * rng.gauss()])
                .collect()
        };
        let one = blob([10.0, 10.0], 2000, 6.0);
        assert_eq!(two_means(&one), None);
        let mut two = blob([10.0, 10.0], 1800, 4.0);
        two.extend(blob([50.0, 35.0], 200, 4.0));
        let (c0, c1, share) = two_means(&two).expect("two colours");
        assert!(
            (c0[0] - 10.0).abs() < 1.0 && (c1[0] - 50.0).abs() < 1.0,
            "{c0:?} {c1:?}"
        );
        assert!((share - 0.1).abs() < 0.01, "{share}");
        // Too few of the second colour: one colour.
        let mut rare = blob([10.0, 10.0], 2000, 4.0);
        rare.extend(blob([50.0, 35.0], 10, 4.0));
        assert_eq!(two_means(&rare), None);
    }
}
