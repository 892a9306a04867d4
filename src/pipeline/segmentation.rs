//! The cheap stage re-run on every change of ε, merges or side: cuts, merges and the
//! frustums ([`segment`]).

use super::{CAP_ANGLE_DEG, Prepared};
use crate::develop::frustum::{Frustum, MomentSums, fit_sums};
use crate::mesh::Mesh;
use crate::params::{CUT_MATCH_FRAC, Params, SegmentMode, SurfaceModel, cut_listed};
use crate::params::{Field, ParamError};
use crate::segment::merge::{Group, auto_merge, merge_pair, singletons};
use crate::segment::planes::{cut_core, default_tolerance, select_side};
use crate::segment::recut::{RawPass, piece_meshes, piece_sums, visit_pieces, wall_tri_terms};
use crate::segment::threshold::{auto_threshold, find_cuts};
use crate::{Error, Result};
use glam::DVec2;
use rayon::prelude::*;

/// One segment after cutting and merging.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SegmentInfo {
    /// Bottom = 0.
    pub index: usize,
    /// Height range, model units from the foot.
    pub bottom: f64,
    /// The top of the height range.
    pub top: f64,
    /// The frustum the segment's piece of the wall is developed on (`params.fit`'s fit, or
    /// the fidelity mode's frustum of least stretch for its cuts).
    pub frustum: Frustum,
    /// Mean of the gradient curve over the segment's heights (0..1).
    pub mean_gradient: f64,
    /// The raw segments (between consecutive Eq. 1 cuts) merged into this one.
    pub merged_from: Vec<usize>,
    /// Facets left out for standing across the frustum (`params.max_tilt_deg`).
    pub tilted: crate::segment::facets::Tilted,
}

/// The segmentation of a prepared model for one set of parameters.
///
/// The words every front end uses for it: the *crossings* (`raw_cuts`) are where Eq. 1 finds
/// the curve crossing ε; they divide the pot into *strips* (bottom = 0, the `merged_from` of
/// a segment); merging joins strips into the *fragments* drawn (`segments`, bottom = 0), and
/// the crossings left between fragments are the *cuts*.
#[derive(Clone, Debug)]
pub struct Segmentation {
    /// ε used (given or automatic).
    pub threshold: f64,
    /// How the cuts were chosen (the paper's rule for the cylinder models).
    pub mode: SegmentMode,
    /// Fidelity: which constraints the cuts had to drop (`None` in the paper's mode).
    pub relaxed: Option<crate::segment::fidelity::Relaxed>,
    /// The crossings: every Eq. 1 cut, before merging (heights, model units); with the
    /// fidelity mode, also every cut it chose (the cuts a merge or a split by hand can switch).
    pub raw_cuts: Vec<f64>,
    /// The cuts: the crossings that remain after merging, between the fragments.
    pub cuts: Vec<f64>,
    /// One per fragment, bottom first.
    pub segments: Vec<SegmentInfo>,
    /// The crossings `params.merges` switched off
    /// (see [`crate::segment::merge::merged_crossings`]).
    pub merged_off: Vec<f64>,
    /// The wall's piece of each segment (local coordinates).
    pub pieces: Vec<Mesh>,
    /// Per piece, the vertex of [`Prepared::wall`] each of its vertices is (an index past the
    /// wall's vertices for one a cut made); empty for all when the wall was not
    /// `Prepared::wall` (another side).
    pub sources: Vec<Vec<u32>>,
    /// Per piece, the triangle of [`Prepared::wall`] each of its triangles is (`u32::MAX`
    /// for a piece of a triangle a cut split); empty for all when the wall was not
    /// `Prepared::wall`.
    pub origins: Vec<Vec<u32>>,
}

impl Segmentation {
    /// The counts in the words of the CLI and the TUI: "6 crossings, 2 cuts, 3 fragments" by
    /// the paper's rule, "2 cuts for fidelity, 3 fragments" when the fidelity mode chose the
    /// cuts (its cuts need not be crossings, so crossings are not counted).
    pub fn summary(&self) -> String {
        let count = |n: usize, word: &str| format!("{n} {word}{}", if n == 1 { "" } else { "s" });
        match self.mode {
            SegmentMode::Paper => format!(
                "{}, {}, {}",
                count(self.raw_cuts.len(), "crossing"),
                count(self.cuts.len(), "cut"),
                count(self.segments.len(), "fragment")
            ),
            SegmentMode::Fidelity => format!(
                "{} for fidelity, {}",
                count(self.cuts.len(), "cut"),
                count(self.segments.len(), "fragment")
            ),
        }
    }
}

/// Wall triangles per [`crate::segment::facets::TiltRange`] of [`Prepared::wall_tilt_ranges`].
pub const TILT_RUN: usize = 256;

/// Cuts (Eq. 1), merges (by hand, then Eq. 6) and fits the frustums.
///
/// The index merges (`params.merges`, `--merge A,B`) name fragments as the same parameters
/// without them number them. By the paper's rule that segmentation is made first, the pairs
/// become the crossings they switch off ([`crate::segment::merge::merged_crossings`]) and the
/// segmentation is made again with those switched off as by hand. The fidelity mode joins
/// its fragments as they are ([`crate::segment::merge::merge_numbered`]): switching the cut
/// between two off would let its path choose other cuts, not join the two.
///
/// The wall is cut once, by the planes that remain after merging: Eq. 6's refits of runs of
/// raw segments need only the raw pieces' moments, summed from [`Prepared::wall_terms`]
/// without building the raw pieces (see the module docs). The fits equal those of the
/// pieces' meshes to rounding (the same sums in another order).
pub fn segment(prep: &Prepared, params: &Params) -> Result<Segmentation> {
    if params.merges.is_empty() || mode_of(params) == SegmentMode::Fidelity {
        return segment_once(prep, params);
    }
    let mut unmerged = Params {
        merges: Vec::new(),
        ..params.clone()
    };
    let reference = segment_once(prep, &unmerged)?;
    let fragments: Vec<(f64, f64)> = reference
        .segments
        .iter()
        .map(|s| (s.bottom, s.top))
        .collect();
    let off = crate::segment::merge::merged_crossings(
        &fragments,
        &reference.raw_cuts,
        &params.merges,
        CUT_MATCH_FRAC * prep.height,
    )?;
    drop(reference);
    unmerged.disabled_cuts.extend(&off);
    let mut seg = segment_once(prep, &unmerged)?;
    seg.merged_off = off;
    Ok(seg)
}

/// How the cuts are chosen for `params`: the fidelity mode is for frustums only.
pub(crate) fn mode_of(params: &Params) -> SegmentMode {
    match params.model {
        SurfaceModel::Frustum => params.segment,
        _ => SegmentMode::Paper,
    }
}

/// [`segment`] in one pass: the index merges (`params.merges`) apply in the fidelity mode
/// only, to its fragments; by the paper's rule they are ignored here.
fn segment_once(prep: &Prepared, params: &Params) -> Result<Segmentation> {
    let (recomputed, recomputed_terms);
    let own_wall = params.side == prep.side;
    let (wall, wall_terms) = if own_wall {
        (&prep.wall, &prep.wall_terms[..])
    } else {
        recomputed = select_side(prep.body(), params.side, CAP_ANGLE_DEG);
        recomputed_terms = wall_tri_terms(&recomputed);
        (&recomputed, &recomputed_terms[..])
    };
    if let Some(t) = params.threshold.filter(|t| !(0.0..=1.0).contains(t)) {
        return Err(ParamError::new(Field::Threshold, format!("{t} is outside 0..1")).into());
    }
    // The curve of the views this mode reads (of the near wall alone for fidelity).
    let mode = mode_of(params);
    let curve = prep.curves(mode).1;
    let threshold = params.threshold.unwrap_or_else(|| auto_threshold(curve));
    let raw_cuts = match params.model {
        SurfaceModel::Cylinder => Vec::new(),
        _ => find_cuts(curve, threshold, params.min_band_pct / 100.0 * prep.height),
    };
    // The fidelity mode chooses the cuts (frustums only); the raw cuts are then its cuts and
    // Eq. 1's together, each of its fragments a run of them.
    let choice = (mode == SegmentMode::Fidelity).then(|| {
        let recomputed_inputs;
        let inputs = if own_wall {
            &prep.fidelity
        } else {
            recomputed_inputs =
                crate::segment::fidelity::choose::Inputs::of(wall, curve, prep.height);
            &recomputed_inputs
        };
        let mm = prep.units.mm_per_unit();
        crate::segment::fidelity::choose::choose(inputs, curve, threshold, params, prep.height, mm)
    });
    let (raw_cuts, fidelity_groups) = match &choice {
        Some(c) => {
            let (raw, groups) =
                crate::segment::fidelity::choose::raw_groups(&c.cuts, &raw_cuts, prep.height);
            (raw, Some(groups))
        }
        None => (raw_cuts, None),
    };
    let bounds = |cuts: &[f64], k: usize| {
        let bottom = if k == 0 { 0.0 } else { cuts[k - 1] };
        let top = cuts.get(k).copied().unwrap_or(prep.height);
        (bottom, top)
    };
    let cylinder = params.model != SurfaceModel::Frustum;
    let tol = if own_wall {
        prep.wall_tolerance
    } else {
        default_tolerance(wall)
    };
    let has_mat = wall.tri_material.len() == wall.triangles.len();
    let mut groups = match fidelity_groups {
        Some(g) => g,
        None => {
            let mut groups = singletons(raw_cuts.len() + 1);
            for k in (0..raw_cuts.len()).rev() {
                if cut_listed(&params.disabled_cuts, raw_cuts[k], prep.height) {
                    merge_pair(&mut groups, k, k + 1)?;
                }
            }
            groups
        }
    };
    let mut merged_off = Vec::new();
    if mode == SegmentMode::Fidelity && !params.merges.is_empty() {
        let before = groups.clone();
        let gone = crate::segment::merge::merge_numbered(&mut groups, &params.merges)?;
        merged_off = gone
            .iter()
            .map(|&k| raw_cuts[*before[k + 1].start() - 1])
            .collect();
    }
    // Per raw piece, computed once: the moments every Eq. 6 refit of a run of pieces combines.
    let mut raw_pass = None;
    if params.auto_merge && groups.len() > 1 && mode == SegmentMode::Paper {
        let chunks = own_wall.then_some(&prep.wall_chunks[..]);
        let raw = RawPass::new(wall, wall_terms, chunks, &raw_cuts, tol);
        let raw_sums = raw.sums(wall_terms);
        let raw_gradient: Vec<f64> = (0..raw_sums.len())
            .map(|k| {
                let (bottom, top) = bounds(&raw_cuts, k);
                curve.mean_over(bottom, top)
            })
            .collect();
        let plain = params.plain.unwrap_or(threshold);
        let protected: Vec<bool> = raw_cuts
            .iter()
            .map(|&h| cut_listed(&params.kept_cuts, h, prep.height))
            .collect();
        auto_merge(
            &mut groups,
            plain,
            &raw_gradient,
            &protected,
            |g: &Group| {
                let (bottom, _) = bounds(&raw_cuts, *g.start());
                let (_, top) = bounds(&raw_cuts, *g.end());
                let sums = raw_sums[g.clone()]
                    .iter()
                    .fold(MomentSums::default(), |acc, s| acc.combine(s));
                let points = |f: &mut dyn FnMut(DVec2)| raw.visit(g.clone(), wall_terms, f);
                fit_sums(&sums, &points, bottom, top, params.fit, cylinder)
                    .map_or(0.0, |f| 0.5 * (f.bottom.y + f.top.y))
            },
        );
        raw_pass = Some(raw);
    }
    let cuts: Vec<f64> = groups
        .iter()
        .skip(1)
        .map(|g| raw_cuts[*g.start() - 1])
        .collect();
    let cut = match &raw_pass {
        Some(raw) => raw.final_cut(wall, &cuts, &groups),
        None => cut_core(wall, &cuts, tol),
    };
    let sums = match &raw_pass {
        Some(raw) => raw.final_sums(&cut, &cuts, &groups, wall_terms),
        None => piece_sums(&cut, wall_terms),
    };
    drop(raw_pass);
    // Fit every final piece (in parallel).
    let fits: Vec<Option<Frustum>> = (0..cut.pieces.len())
        .into_par_iter()
        .map(|k| {
            let (bottom, top) = bounds(&cuts, k);
            let points = |f: &mut dyn FnMut(DVec2)| visit_pieces(&cut, k..=k, wall_terms, f);
            fit_sums(&sums[k], &points, bottom, top, params.fit, cylinder)
        })
        .collect();
    // The fidelity mode's frustums of least stretch, where it has them for these cuts (the
    // paper's own fit, `--fit ends`, stands as asked).
    let fits: Vec<Option<Frustum>> = match &choice {
        Some(c) if c.cuts == cuts && params.fit == crate::params::FitKind::Lsq => fits
            .into_iter()
            .zip(c.frusta.iter().chain(std::iter::repeat(&None)))
            .map(|(f, best)| f.map(|lsq| best.unwrap_or(lsq)))
            .collect(),
        _ => fits,
    };
    let pieces = piece_meshes(cut, has_mat);
    // Leave out the tilted facets of every fitted piece (in parallel, in order).
    type Kept = (
        usize,
        Frustum,
        Mesh,
        Vec<u32>,
        Vec<u32>,
        crate::segment::facets::Tilted,
    );
    let kept: Vec<Kept> = pieces
        .into_par_iter()
        .zip(fits)
        .enumerate()
        .filter_map(|(k, ((piece, used, origin), frustum))| {
            let frustum = frustum?;
            let known = own_wall.then_some(crate::segment::facets::KnownTilt {
                origin: &origin,
                terms: &prep.wall_tilt,
                ranges: &prep.wall_tilt_ranges,
                run: TILT_RUN,
            });
            let facing = choice.as_ref().map(|c| c.facing);
            let (piece, tilted, kept) = crate::segment::facets::drop_tilted_facing(
                piece,
                &frustum,
                params.max_tilt_deg,
                known,
                facing,
            );
            let (used, origin) = match kept {
                _ if !own_wall => (Vec::new(), Vec::new()),
                None => (used, origin),
                // Vertex v of the kept piece is vertex verts[v] of the cut piece, triangle t
                // is triangle tris[t].
                Some((verts, tris)) => (
                    verts
                        .iter()
                        .map(|&v| used.get(v as usize).copied().unwrap_or(u32::MAX))
                        .collect(),
                    tris.iter()
                        .map(|&t| origin.get(t as usize).copied().unwrap_or(u32::MAX))
                        .collect(),
                ),
            };
            Some((k, frustum, piece, used, origin, tilted))
        })
        .collect();
    let mut segments = Vec::with_capacity(kept.len());
    let mut pieces = Vec::with_capacity(kept.len());
    let mut sources = Vec::with_capacity(kept.len());
    let mut origins = Vec::with_capacity(kept.len());
    for (k, frustum, piece, used, origin, tilted) in kept {
        let (bottom, top) = bounds(&cuts, k);
        segments.push(SegmentInfo {
            index: segments.len(),
            bottom,
            top,
            frustum,
            mean_gradient: curve.mean_over(bottom, top),
            merged_from: groups[k].clone().collect(),
            tilted,
        });
        pieces.push(piece);
        sources.push(used);
        origins.push(origin);
    }
    if segments.is_empty() {
        return Err(Error::Degenerate {
            path: prep.path.clone(),
            message: "no fragment has any surface to unroll".into(),
        });
    }
    Ok(Segmentation {
        threshold,
        mode,
        relaxed: choice.map(|c| c.relaxed),
        raw_cuts,
        cuts,
        segments,
        merged_off,
        pieces,
        sources,
        origins,
    })
}
