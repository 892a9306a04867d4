//! Stage 9: merging neighbouring segments, by hand or by Eq. 6 of the paper.
//!
//! A segmentation is a list of *groups*, each a run of consecutive *strips* (the raw
//! segments between consecutive crossings, bottom = 0). Merging two neighbouring groups
//! removes the crossing between them; the crossings left are the *cuts*, and the groups the
//! *fragments* drawn. The paper's Eq. 6 merges a less-textured segment into the neighbour
//! whose fitted frustum has the nearer mean radius.

use crate::Result;
use crate::params::{Field, ParamError};
use rayon::prelude::*;
use std::ops::RangeInclusive;

/// A run of raw segments `first..=last` merged into one.
pub type Group = RangeInclusive<usize>;

/// One group per raw segment: no merges.
pub fn singletons(raw_segments: usize) -> Vec<Group> {
    (0..raw_segments).map(|i| i..=i).collect()
}

/// Merges the neighbouring groups `a` and `b` (indices into `groups`, in either order).
/// `Err` when they are not neighbours or out of range.
pub fn merge_pair(groups: &mut Vec<Group>, a: usize, b: usize) -> Result<()> {
    let (lo, hi) = (a.min(b), a.max(b));
    if hi != lo + 1 || hi >= groups.len() {
        return Err(ParamError::new(
            Field::Merges,
            format!(
                "segments {a} and {b} are not neighbours among the {} segments (bottom = 0)",
                groups.len()
            ),
        )
        .into());
    }
    let merged = *groups[lo].start()..=*groups[hi].end();
    groups[lo] = merged;
    groups.remove(hi);
    Ok(())
}

/// The crossings that the `--merge` pairs switch off. `fragments[k]` is the height range
/// (bottom, top) of fragment `k` as a run without `--merge` numbers them (bottom = 0, the
/// numbers of the sheet and of the TUI's list); each pair `(a, b)` names two neighbours of
/// that one numbering (in either order, so `--merge 1,2 --merge 2,3` joins 1, 2 and 3), and
/// every crossing strictly inside the two (more than `tol` from their outer ends) goes, so
/// they become one fragment whatever the automatic merge makes of their plain strips. In
/// order of the pairs, each height once. `Err` ([`Field::Merges`]) when a pair is not two
/// neighbours.
pub fn merged_crossings(
    fragments: &[(f64, f64)],
    crossings: &[f64],
    merges: &[(usize, usize)],
    tol: f64,
) -> Result<Vec<f64>> {
    let mut off: Vec<f64> = Vec::new();
    for &(a, b) in merges {
        let (lo, hi) = (a.min(b), a.max(b));
        let (Some(bottom), Some(top), true) = (fragments.get(lo), fragments.get(hi), hi == lo + 1)
        else {
            return Err(ParamError::new(
                Field::Merges,
                format!(
                    "fragments {a} and {b} are not neighbours among the {} fragments (bottom = 0)",
                    fragments.len()
                ),
            )
            .into());
        };
        for &h in crossings {
            if h > bottom.0 + tol && h < top.1 - tol && !off.contains(&h) {
                off.push(h);
            }
        }
    }
    Ok(off)
}

/// Joins the neighbouring groups that each pair `(a, b)` of `merges` names, every pair in the
/// one numbering `groups` has as given (in either order, so `(1, 2), (2, 3)` joins 1, 2 and
/// 3). Returns the boundaries removed, increasing: `k` for the one between groups `k` and
/// `k + 1` of the given numbering. `Err` ([`Field::Merges`]) when a pair is not two
/// neighbours.
pub fn merge_numbered(groups: &mut Vec<Group>, merges: &[(usize, usize)]) -> Result<Vec<usize>> {
    let n = groups.len();
    let mut gone: Vec<usize> = Vec::new();
    for &(a, b) in merges {
        let (lo, hi) = (a.min(b), a.max(b));
        if hi != lo + 1 || hi >= n {
            return Err(ParamError::new(
                Field::Merges,
                format!(
                    "fragments {a} and {b} are not neighbours among the {n} fragments (bottom = 0)"
                ),
            )
            .into());
        }
        if !gone.contains(&lo) {
            gone.push(lo);
        }
    }
    gone.sort_unstable();
    for &k in gone.iter().rev() {
        merge_pair(groups, k, k + 1)?;
    }
    Ok(gone)
}

/// Eq. 6: the neighbour `i` merges into — `i + 1` when its mean radius is nearer to
/// `mean_radius[i]` than that of `i − 1`, else `i − 1`; the only neighbour at either end.
/// `None` when there is a single group.
pub fn eq6_neighbour(mean_radius: &[f64], i: usize) -> Option<usize> {
    let n = mean_radius.len();
    if n < 2 || i >= n {
        return None;
    }
    if i == 0 {
        return Some(1);
    }
    if i == n - 1 {
        return Some(n - 2);
    }
    let up = (mean_radius[i] - mean_radius[i + 1]).abs();
    let down = (mean_radius[i] - mean_radius[i - 1]).abs();
    Some(if up < down { i + 1 } else { i - 1 })
}

/// Automatic less-textured merging (Eq. 6). A group is *plain* while every raw segment in it
/// has a mean gradient (`raw_gradient[k]`) below `plain`; a group holding any textured raw
/// segment is textured and never starts a merge, so a plain gap is absorbed once and the
/// decorated bands on either side of it stay apart. While a plain group is left, the least
/// textured one merges into its Eq. 6 neighbour; `mean_radius(group)` is the mean radius of
/// the group's refitted frustum. A raw cut `k` (between raw segments `k` and `k + 1`) with
/// `protected[k]` is never removed: a plain group whose Eq. 6 neighbour lies across one merges
/// with its other neighbour, or stays as it is.
pub fn auto_merge(
    groups: &mut Vec<Group>,
    plain: f64,
    raw_gradient: &[f64],
    protected: &[bool],
    mean_radius: impl Fn(&Group) -> f64 + Sync,
) {
    let level = |g: &Group| {
        g.clone()
            .map(|k| raw_gradient.get(k).copied().unwrap_or(0.0))
            .fold(0.0f64, f64::max)
    };
    // The raw cut between group `lo` and group `lo + 1`.
    let open =
        |groups: &[Group], lo: usize| !protected.get(*groups[lo].end()).copied().unwrap_or(false);
    // The first fits are independent: in parallel (the same values in the same order).
    let mut radii: Vec<f64> = groups.par_iter().map(&mean_radius).collect();
    let mut stuck = vec![false; groups.len()];
    while groups.len() > 1 {
        let Some((i, _)) = groups
            .iter()
            .map(level)
            .enumerate()
            .filter(|(i, g)| *g < plain && !stuck[*i])
            .min_by(|a, b| a.1.total_cmp(&b.1))
        else {
            break;
        };
        let Some(first) = eq6_neighbour(&radii, i) else {
            break;
        };
        let other = if first > i {
            i.checked_sub(1)
        } else {
            Some(i + 1).filter(|&k| k < groups.len())
        };
        let Some(j) = [Some(first), other]
            .into_iter()
            .flatten()
            .find(|&j| open(groups, i.min(j)))
        else {
            stuck[i] = true;
            continue;
        };
        let lo = i.min(j);
        if merge_pair(groups, i, j).is_err() {
            break;
        }
        radii.remove(lo + 1);
        radii[lo] = mean_radius(&groups[lo]);
        stuck.remove(lo + 1);
        stuck[lo] = false;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq6_picks_the_nearer_mean_radius_and_the_only_neighbour_at_the_ends() {
        let r = [10.0, 20.0, 24.0, 40.0];
        assert_eq!(eq6_neighbour(&r, 0), Some(1));
        assert_eq!(eq6_neighbour(&r, 3), Some(2));
        assert_eq!(eq6_neighbour(&r, 1), Some(2));
        assert_eq!(eq6_neighbour(&r, 2), Some(1));
        assert_eq!(eq6_neighbour(&[5.0], 0), None);
    }

    #[test]
    fn merge_pair_joins_neighbours_and_refuses_others() {
        let mut g = singletons(4);
        merge_pair(&mut g, 2, 1).unwrap();
        assert_eq!(g, vec![0..=0, 1..=2, 3..=3]);
        assert!(merge_pair(&mut g, 0, 2).is_err());
        assert!(merge_pair(&mut g, 2, 3).is_err());
        merge_pair(&mut g, 1, 2).unwrap();
        assert_eq!(g, vec![0..=0, 1..=3]);
    }

    #[test]
    fn numbered_merges_join_fragments_of_one_numbering() {
        let mut groups: Vec<Group> = vec![0..=1, 2..=2, 3..=5, 6..=6, 7..=7];
        let gone = merge_numbered(&mut groups, &[(2, 1), (2, 3)]).unwrap();
        assert_eq!(gone, vec![1, 2]);
        assert_eq!(groups, vec![0..=1, 2..=6, 7..=7]);
        let mut groups: Vec<Group> = vec![0..=0, 1..=1, 2..=2];
        for bad in [(0, 2), (2, 3), (1, 1)] {
            let e = merge_numbered(&mut groups, &[bad]).unwrap_err();
            assert!(
                matches!(&e, crate::Error::Param(p) if p.field == Field::Merges
                    && p.message.contains("among the 3 fragments")),
                "{e}"
            );
        }
        assert_eq!(groups, vec![0..=0, 1..=1, 2..=2], "untouched on an error");
    }

    #[test]
    fn merge_pairs_count_fragments_and_switch_off_every_crossing_inside() {
        // Crossings 10..60; fragment 1 holds the strips between 20, 30 and 40 (auto-merged).
        let crossings = [10.0, 20.0, 30.0, 40.0, 50.0, 60.0];
        let fragments = [
            (0.0, 10.0),
            (10.0, 20.0),
            (20.0, 40.0),
            (40.0, 50.0),
            (50.0, 70.0),
        ];
        let off = merged_crossings(&fragments, &crossings, &[(2, 1)], 0.1).unwrap();
        assert_eq!(off, vec![20.0, 30.0]);
        // One numbering for every pair: 1,2 then 2,3 join 1, 2 and 3.
        let off = merged_crossings(&fragments, &crossings, &[(1, 2), (2, 3)], 0.1).unwrap();
        assert_eq!(off, vec![20.0, 30.0, 40.0]);
        // The top fragment's plain strip (crossing 60 inside it) goes with it.
        let off = merged_crossings(&fragments, &crossings, &[(3, 4)], 0.1).unwrap();
        assert_eq!(off, vec![50.0, 60.0]);
        for bad in [(1, 3), (4, 5), (2, 2)] {
            let e = merged_crossings(&fragments, &crossings, &[bad], 0.1).unwrap_err();
            assert!(
                matches!(&e, crate::Error::Param(p) if p.field == Field::Merges
                    && p.message.contains("among the 5 fragments")),
                "{e}"
            );
        }
        assert!(
            merged_crossings(&fragments, &crossings, &[], 0.1)
                .unwrap()
                .is_empty()
        );
    }

    #[test]
    fn auto_merge_absorbs_plain_segments_into_the_nearer_radius() {
        // Raw segments: textured, plain, textured, plain(top).
        let grad = [0.5, 0.01, 0.6, 0.02];
        let radius = [30.0, 41.0, 40.0, 20.0];
        let mean_radius = |grp: &Group| {
            let n = (grp.end() - grp.start() + 1) as f64;
            grp.clone().map(|k| radius[k]).sum::<f64>() / n
        };
        let mut g = singletons(4);
        auto_merge(&mut g, 0.05, &grad, &[false; 3], mean_radius);
        // Segment 1 (r 41) joins 2 (r 40), not 0 (r 30); the top joins its only neighbour.
        assert_eq!(g, vec![0..=0, 1..=3]);
    }

    #[test]
    fn textured_groups_never_absorb_each_other() {
        // Two plain gaps between three bands, and plain ends: five merges at most, bands apart.
        let grad = [0.0, 0.5, 0.01, 0.6, 0.02, 0.7, 0.0];
        let radius = [10.0, 20.0, 30.0, 40.0, 30.0, 20.0, 10.0];
        let mut g = singletons(7);
        auto_merge(&mut g, 0.1, &grad, &[], |grp| radius[*grp.start()]);
        assert_eq!(g.len(), 3, "{g:?}");
        for grp in &g {
            assert_eq!(grp.clone().filter(|k| grad[*k] >= 0.1).count(), 1, "{g:?}");
        }
        // Nothing is plain: nothing merges.
        let mut g = singletons(3);
        auto_merge(&mut g, 0.1, &[0.5, 0.4, 0.3], &[], |_| 1.0);
        assert_eq!(g.len(), 3);
    }

    #[test]
    fn protected_cuts_are_never_removed() {
        // Plain 1 would join 2 (nearer radius), but cut 1 is protected: it joins 0 instead.
        let grad = [0.5, 0.01, 0.6];
        let radius = [30.0, 41.0, 40.0];
        let mut g = singletons(3);
        auto_merge(&mut g, 0.05, &grad, &[false, true], |grp| {
            radius[*grp.start()]
        });
        assert_eq!(g, vec![0..=1, 2..=2]);
        // Both neighbours protected: it stays.
        let mut g = singletons(3);
        auto_merge(&mut g, 0.05, &grad, &[true, true], |grp| {
            radius[*grp.start()]
        });
        assert_eq!(g, singletons(3));
    }
}
