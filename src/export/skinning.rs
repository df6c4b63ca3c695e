//! Skinning weights for the generated body mesh: smooth blends across each joint, at most
//! four influences per vertex, normalised in f32.
//!
//! A vertex of the bone from joint `A` to a child point sits at the axial parameter `s`
//! (0 at `A`, 1 at the child, measured along the bone in rest pose). Across the joint `A` it
//! blends with `A`'s parent `P`, and across the child end with the child joint `C` (when the
//! end is a joint, not an effector), with a smoothstep over `±BLEND` of the bone length:
//!
//! `w_P = 1 - smoothstep(-B, B, s)`, `w_C = smoothstep(1 - B, 1 + B, s)`, `w_A = 1 - w_P - w_C`.
//!
//! With `B < 1/2` the two ramps never overlap, so at most three weights are non-zero, and at
//! a joint both bones meeting there give it the same half-and-half split.

/// Half-width of the blend zone, as a fraction of the bone's length.
pub const BLEND: f64 = 0.25;

/// Hermite smoothstep from 0 at `lo` to 1 at `hi`.
#[must_use]
pub fn smoothstep(lo: f64, hi: f64, x: f64) -> f64 {
    let t = ((x - lo) / (hi - lo)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Influences of one vertex: joint indices (in skin order) and weights; unused slots have
/// index 0 and weight 0, slots are sorted by decreasing weight, and indices are unique among
/// the non-zero weights.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Influences {
    /// Joint indices.
    pub joints: [u16; 4],
    /// Weights, summing to 1 in f32 to within one unit in the last place.
    pub weights: [f32; 4],
}

/// The influences of a vertex at axial parameter `s` of the bone of joint `a`, with `parent`
/// the joint above `a` and `child` the joint at the bone's end (if either exists).
#[must_use]
pub fn bone_influences(a: u16, parent: Option<u16>, child: Option<u16>, s: f64) -> Influences {
    let w_p = parent.map_or(0.0, |_| 1.0 - smoothstep(-BLEND, BLEND, s));
    let w_c = child.map_or(0.0, |_| smoothstep(1.0 - BLEND, 1.0 + BLEND, s));
    let w_a = (1.0 - w_p - w_c).max(0.0);
    let mut list: Vec<(u16, f64)> = vec![(a, w_a)];
    if let Some(p) = parent {
        list.push((p, w_p));
    }
    if let Some(c) = child {
        list.push((c, w_c));
    }
    normalized(&list)
}

/// Influences from `(joint, weight)` pairs: merges repeated joints, keeps the four largest
/// positive weights and normalises them so their f32 sum is 1 (the rounding remainder goes
/// to the largest weight). A list without a positive weight gives its first joint with weight 1.
#[must_use]
pub fn normalized(pairs: &[(u16, f64)]) -> Influences {
    let mut merged: Vec<(u16, f64)> = Vec::with_capacity(pairs.len());
    for &(j, w) in pairs {
        if !(w.is_finite() && w > 1e-6) {
            continue;
        }
        match merged.iter_mut().find(|(k, _)| *k == j) {
            Some(e) => e.1 += w,
            None => merged.push((j, w)),
        }
    }
    merged.sort_by(|x, y| y.1.total_cmp(&x.1));
    merged.truncate(4);
    if merged.is_empty() {
        merged.push((pairs.first().map_or(0, |p| p.0), 1.0));
    }
    let total: f64 = merged.iter().map(|e| e.1).sum();
    let mut out = Influences {
        joints: [0; 4],
        weights: [0.0; 4],
    };
    for (k, (j, w)) in merged.iter().enumerate() {
        out.joints[k] = *j;
        out.weights[k] = (w / total) as f32;
    }
    let sum: f32 = out.weights.iter().sum();
    out.weights[0] += 1.0 - sum;
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joint_is_split_evenly_by_both_bones() {
        let child_bone = bone_influences(1, Some(0), None, 0.0);
        let parent_bone = bone_influences(0, None, Some(1), 1.0);
        let w = |inf: Influences, j: u16| {
            inf.joints
                .iter()
                .zip(inf.weights)
                .filter(|(k, _)| **k == j)
                .map(|(_, w)| w)
                .sum::<f32>()
        };
        assert!((w(child_bone, 0) - 0.5).abs() < 1e-6);
        assert!((w(parent_bone, 1) - 0.5).abs() < 1e-6);
    }

    #[test]
    fn weights_are_normalised_and_sorted() {
        for s in [-0.3, -0.1, 0.0, 0.2, 0.5, 0.8, 1.0, 1.3] {
            let inf = bone_influences(3, Some(2), Some(4), s);
            let sum: f32 = inf.weights.iter().sum();
            assert!((sum - 1.0).abs() <= f32::EPSILON, "{s}: {sum}");
            assert!(inf.weights.windows(2).all(|w| w[0] >= w[1]));
            let live: Vec<u16> = inf
                .joints
                .iter()
                .zip(inf.weights)
                .filter(|(_, w)| *w > 0.0)
                .map(|(j, _)| *j)
                .collect();
            let mut dedup = live.clone();
            dedup.dedup();
            assert_eq!(live.len(), dedup.len());
        }
    }

    #[test]
    fn middle_of_a_bone_is_rigid() {
        let inf = bone_influences(3, Some(2), Some(4), 0.5);
        assert_eq!(inf.joints[0], 3);
        assert_eq!(inf.weights[0], 1.0);
    }
}
