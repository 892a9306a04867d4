//! The line art scored against a known truth: a model whose true ink is given as a mask
//! texture run through the pipeline as the CLI runs it, each fragment baked twice (from its
//! own texture and from the mask) and its traced loops compared with the mask's ink
//! ([`crate::raster::linework::score`]). The generated scans of
//! [`crate::mesh::scanlook`] are scored this way in the tests and in `examples/ink_iou`.

use super::{bake_all, bake_px_size, mm_per_unit, prepare, segment, unroll_all};
use crate::drawing::overlay::{OverlayParams, trace_all};
use crate::io::Loaded;
use crate::mesh::{Mesh, Texture};
use crate::params::Params;
use crate::raster::linework::score::{InkScore, fill_mask, score_mask};
use crate::raster::linework::{TraceParams, trace};
use crate::{Error, Result};
use std::sync::Arc;

/// Pixels either side of the true ink's edges left out of the comparison (at the bake's
/// resolution, about 0.1 mm each on a scan-sized texture).
pub const EDGE_PX: usize = 2;

/// How the line art of a model compares with its true ink.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct InkCheck {
    /// The pixel counts over every fragment.
    pub score: InkScore,
    /// Loops traced.
    pub loops: usize,
    /// Loops of the true ink (the mask traced at its own threshold, as the line art would
    /// draw it exactly).
    pub true_loops: usize,
    /// Fragments judged plain (no ink traced) while the mask has ink there.
    pub missed_fragments: usize,
    /// The names of the inks traced: the principal's, then `colour NAME` for the others.
    pub inks: std::collections::BTreeSet<String>,
    /// When asked for, per fragment: its raster's size and the comparison as an RGBA image
    /// (ink in both black, traced only red, true only blue, clay white, left out grey,
    /// outside transparent).
    pub pictures: Vec<(u32, u32, Vec<u8>)>,
}

/// Runs `mesh` through the pipeline under `params` and scores its line art against `mask`,
/// a texture of the same mapping as every material's (black ink on white).
///
/// Errors: those of the pipeline's stages; [`Error::Argument`] when `params` ask for no
/// line art.
pub fn ink_check(mesh: Mesh, mask: &Texture, params: &Params, pictures: bool) -> Result<InkCheck> {
    let loaded = Loaded {
        mesh,
        ..Loaded::default()
    };
    let prep = prepare("generated", loaded, params)?;
    let seg = segment(&prep, params)?;
    let unrolled = unroll_all(&prep, &seg, params);
    let px = bake_px_size(&prep, &unrolled, params, &mut Vec::new());
    let baked = bake_all(&unrolled, px);
    let mut truth_unrolled = unrolled.clone();
    for f in &mut truth_unrolled.fragments {
        let mut materials = (*f.mesh.materials).clone();
        for m in &mut materials {
            m.texture = Some(Arc::new(mask.clone()));
            m.base_color = [1.0; 4];
        }
        f.mesh.materials = Arc::new(materials);
    }
    let truth = bake_all(&truth_unrolled, px);
    let overlays = OverlayParams::from_params(params, mm_per_unit(&prep, params));
    let Some(tp) = overlays.trace else {
        return Err(Error::Argument {
            name: "linework",
            message: "the ink check needs the line art".into(),
        });
    };
    let traced = trace_all(&baked, &overlays);
    let mut check = InkCheck::default();
    for (lw, truth) in traced.iter().zip(&truth) {
        let loops = lw.as_ref().map_or(&[][..], |l| &l.loops[..]);
        // Every ink, whatever its colour, against the mask of all paint.
        let mut mask = fill_mask(loops, truth);
        for c in lw.iter().flat_map(|l| &l.colours) {
            for (m, c) in mask.iter_mut().zip(fill_mask(&c.loops, truth)) {
                *m |= c;
            }
            check.inks.insert(format!("colour {}", c.name));
            check.loops += c.loops.len();
        }
        if let Some((name, _)) = lw.as_ref().and_then(|l| l.ink.as_ref()) {
            check.inks.insert(name.clone());
        }
        let s = score_mask(&mask, truth, EDGE_PX);
        let exact = trace(
            truth,
            &TraceParams {
                threshold: Some(0.5),
                min_area: tp
                    .min_area
                    .max(crate::drawing::overlay::SPECKLE_PX2 * px * px),
                ..tp
            },
        );
        check.loops += loops.len();
        check.true_loops += exact.loops.len();
        if loops.is_empty() && !exact.loops.is_empty() {
            check.missed_fragments += 1;
        }
        check.score = check.score.plus(s);
        if pictures {
            check
                .pictures
                .push((truth.width, truth.height, picture(&mask, truth)));
        }
    }
    Ok(check)
}

/// The comparison of the traced mask `f` with `truth` as an RGBA image (see [`InkCheck::pictures`]).
fn picture(f: &[bool], truth: &crate::raster::bake::Baked) -> Vec<u8> {
    use crate::raster::linework::score::{left_out, true_mask};
    let t = true_mask(truth);
    let out = left_out(&t, truth.width as usize, truth.height as usize, EDGE_PX);
    t.iter()
        .zip(f)
        .zip(&out)
        .flat_map(|((t, &f), &o)| match (t, f) {
            (None, _) => [0, 0, 0, 0],
            (Some(_), _) if o => [200, 200, 200, 255],
            (Some(true), true) => [0, 0, 0, 255],
            (Some(false), true) => [230, 30, 30, 255],
            (Some(true), false) => [30, 60, 230, 255],
            (Some(false), false) => [255, 255, 255, 255],
        })
        .collect()
}
