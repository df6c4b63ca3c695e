//! The judge: success is decided from the returned joint values with a plain FK written from
//! docs/ik-cases.md (Rodrigues), apart from the library's, so it never trusts the solver's
//! own report.

use glam::{DMat3, DQuat, DVec3};

use super::format::{CaseSpec, ChainSpec, Criterion, JointSpec, SetSpec};
use crate::ik::balance::support;

/// Rodrigues: the rotation by `angle` about the unit `a`, `I + sin q [a]x + (1 - cos q) [a]x²`.
fn rodrigues(a: DVec3, angle: f64) -> DMat3 {
    let k = DMat3::from_cols(
        DVec3::new(0.0, a.z, -a.y),
        DVec3::new(-a.z, 0.0, a.x),
        DVec3::new(a.y, -a.x, 0.0),
    );
    DMat3::IDENTITY + k * angle.sin() + (k * k) * (1.0 - angle.cos())
}

/// The rotation of a free joint's value `v` (a rotation vector: angle `|v|` about `v/|v|`).
fn rotvec_matrix(v: DVec3) -> DMat3 {
    let angle = v.length();
    if angle < 1e-300 {
        DMat3::IDENTITY
    } else {
        rodrigues(v / angle, angle)
    }
}

/// The README's FK of every joint: the position and rotation of each joint's frame after its
/// motion, `W_j = W_parent(j) Tr(offset_j) M_j(q_j)`, in `joints` order (parents first).
/// A joint with an unknown parent hangs from the base.
#[must_use]
pub fn judge_frames(spec: &ChainSpec, q: &[f64]) -> Vec<(DVec3, DMat3)> {
    let parents = spec.parents().unwrap_or_default();
    let mut out: Vec<(DVec3, DMat3)> = Vec::with_capacity(spec.joints.len());
    let mut k = 0;
    for (i, j) in spec.joints.iter().enumerate() {
        let (mut p, mut r) = parents
            .get(i)
            .copied()
            .flatten()
            .and_then(|pi| out.get(pi).copied())
            .unwrap_or((DVec3::ZERO, DMat3::IDENTITY));
        p += r * DVec3::from_array(j.offset);
        let a = DVec3::from_array(j.axis);
        let v = |d: usize| q.get(k + d).copied().unwrap_or(0.0);
        match j.kind.as_str() {
            "prismatic" => p += r * (a * v(0)),
            "free" => r *= rotvec_matrix(DVec3::new(v(0), v(1), v(2))),
            _ => r *= rodrigues(a, v(0)),
        }
        k += j.dof();
        out.push((p, r));
    }
    out
}

/// The README's FK: position and rotation of
/// `T = Tr(o1) M1(q1) ... Tr(on) Mn(qn) Tr(effector_offset)`.
#[must_use]
pub fn judge_fk(spec: &ChainSpec, q: &[f64]) -> (DVec3, DMat3) {
    let frames = judge_frames(spec, q);
    let (p, r) = frames
        .last()
        .copied()
        .unwrap_or((DVec3::ZERO, DMat3::IDENTITY));
    (p + r * DVec3::from_array(spec.effector_offset), r)
}

/// The world position and rotation of the named effector, from [`judge_frames`].
#[must_use]
pub fn effector_at(
    spec: &ChainSpec,
    frames: &[(DVec3, DMat3)],
    name: &str,
) -> Option<(DVec3, DMat3)> {
    let e = spec.effectors.get(name)?;
    let i = spec.joints.iter().position(|j| j.name == e.joint)?;
    let (p, r) = frames.get(i)?;
    Some((*p + *r * DVec3::from_array(e.offset), *r))
}

/// The centre of mass of the chain's `mass`es, world space: `Σ mᵢ W_i(cᵢ) / Σ mᵢ`, each
/// centre `cᵢ` the joint's `com` or its segment's midpoint (half the mean offset of its child
/// joints and effectors). `None` without masses.
#[must_use]
pub fn centre_of_mass(spec: &ChainSpec, frames: &[(DVec3, DMat3)]) -> Option<DVec3> {
    let parents = spec.parents().unwrap_or_default();
    let (mut sum, mut total) = (DVec3::ZERO, 0.0);
    for (i, j) in spec.joints.iter().enumerate() {
        let Some(m) = j.mass else { continue };
        let c = j.com.map_or_else(
            || {
                let mut offs: Vec<DVec3> = spec
                    .joints
                    .iter()
                    .zip(&parents)
                    .filter(|(_, p)| **p == Some(i))
                    .map(|(c, _)| DVec3::from_array(c.offset))
                    .collect();
                offs.extend(
                    spec.effectors
                        .values()
                        .filter(|e| e.joint == j.name)
                        .map(|e| DVec3::from_array(e.offset)),
                );
                if offs.is_empty() {
                    DVec3::ZERO
                } else {
                    offs.iter().sum::<DVec3>() * (0.5 / offs.len() as f64)
                }
            },
            DVec3::from_array,
        );
        let (p, r) = frames.get(i)?;
        sum += (*p + *r * c) * m;
        total += m;
    }
    (total > 0.0).then(|| sum / total)
}

/// How far the free joint `j`'s rotation vector `v` lies outside its swing cone and twist
/// range (radians, 0 inside): `q = swing · twist` with the twist about local +Y (the
/// normalised projection of `q`'s vector part on Y), the swing `(sx, 0, sz)` as a rotation
/// vector; the cone holds `(sx/ax)² + (sz/az)² <= 1`, and a swing outside it is
/// `|s| (1 - 1/ratio)` out (along its own direction).
#[must_use]
pub fn free_violation(j: &JointSpec, v: DVec3) -> f64 {
    let angle = v.length();
    let mut q = if angle < 1e-300 {
        DQuat::IDENTITY
    } else {
        DQuat::from_axis_angle(v / angle, angle)
    };
    if q.w < 0.0 {
        q = -q;
    }
    // atan2(0, 0) = 0: a half-turn swing (no Y or W part) has no twist.
    let twist = 2.0 * q.y.atan2(q.w);
    let sq = q * DQuat::from_rotation_y(-twist);
    let sq = if sq.w < 0.0 { -sq } else { sq };
    let half = sq.xyz().length();
    let s = if half < 1e-300 {
        DVec3::ZERO
    } else {
        sq.xyz() * (2.0 * half.atan2(sq.w) / half)
    };
    let mut out = 0.0f64;
    if let Some((ax, az)) = j.cone() {
        let part = |x: f64, a: f64| {
            if x.abs() < 1e-300 {
                0.0
            } else if a <= 0.0 {
                f64::INFINITY
            } else {
                (x / a).powi(2)
            }
        };
        let ratio = (part(s.x, ax) + part(s.z, az)).sqrt();
        if ratio > 1.0 {
            let len = DVec3::new(s.x, 0.0, s.z).length();
            out = out.max(if ratio.is_finite() {
                len * (1.0 - 1.0 / ratio)
            } else {
                len
            });
        }
    }
    if let Some([lo, hi]) = j.twist {
        out = out.max(lo - twist).max(twist - hi);
    }
    out
}

/// Whether every value of `q` is inside its joint's limits within `slack`.
#[must_use]
pub fn inside_limits(spec: &ChainSpec, q: &[f64], slack: f64) -> bool {
    let mut k = 0;
    for j in &spec.joints {
        let ok = if j.is_free() {
            match q.get(k..k + 3) {
                Some(v) => free_violation(j, DVec3::new(v[0], v[1], v[2])) <= slack,
                None => false,
            }
        } else {
            q.get(k)
                .is_some_and(|&x| x >= j.limits[0] - slack && x <= j.limits[1] + slack)
        };
        if !ok {
            return false;
        }
        k += j.dof();
    }
    true
}

/// The angle of `R_target^T R` (radians), from both its sine and cosine (stable near 0).
#[must_use]
pub fn rotation_angle(target: DMat3, r: DMat3) -> f64 {
    let d = target.transpose() * r;
    let cos = 0.5 * (d.x_axis.x + d.y_axis.y + d.z_axis.z - 1.0);
    let v = DVec3::new(
        d.y_axis.z - d.z_axis.y,
        d.z_axis.x - d.x_axis.z,
        d.x_axis.y - d.y_axis.x,
    );
    (0.5 * v.length()).atan2(cos)
}

/// What the judge finds in one answer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Verdict {
    /// Position error (metres or chain units); NaN when the answer has a NaN.
    pub position_error: f64,
    /// Orientation error (radians), pose goals only.
    pub orientation_error: Option<f64>,
    /// Every joint value inside its limits, within the criterion's slack.
    pub inside_limits: bool,
    /// Reachable, within both tolerances, inside the limits and within the iteration budget.
    pub success: bool,
    /// Some joint value is NaN or infinite.
    pub nan: bool,
    /// Balance goals: the distance of the centre of mass's ground projection from the
    /// support polygon (metres, 0 inside).
    pub balance_distance: Option<f64>,
}

impl Verdict {
    /// Nothing judged yet: no errors, not inside, no success; `nan` from `q`.
    pub(super) fn unjudged(q: &[f64]) -> Self {
        Self {
            position_error: f64::NAN,
            orientation_error: None,
            inside_limits: false,
            success: false,
            nan: q.iter().any(|v| !v.is_finite()),
            balance_distance: None,
        }
    }

    /// The limit check and the verdict: a success has `ok` (the goals met), every value
    /// inside its limits, a reachable case and `iterations` within the budget.
    fn finish(
        mut self,
        spec: &ChainSpec,
        case: &CaseSpec,
        q: &[f64],
        ok: bool,
        iterations: usize,
        crit: &Criterion,
    ) -> Self {
        self.inside_limits = inside_limits(spec, q, crit.limit_slack);
        self.success =
            ok && self.inside_limits && iterations <= crit.max_iterations && case.reachable;
        self
    }
}

/// Judges the joint values `q` a solver returned for `case` after `iterations`.
#[must_use]
pub fn judge(
    spec: &ChainSpec,
    case: &CaseSpec,
    pose_goal: bool,
    q: &[f64],
    iterations: usize,
    crit: &Criterion,
) -> Verdict {
    let mut v = Verdict::unjudged(q);
    if v.nan {
        return v;
    }
    let (p, r) = judge_fk(spec, q);
    let target = case.single();
    v.position_error = (p - DVec3::from_array(target.position)).length();
    let mut ok = v.position_error < crit.position_tolerance;
    if pose_goal && let Some([w, x, y, z]) = target.orientation {
        let t = DMat3::from_quat(DQuat::from_xyzw(x, y, z, w).normalize());
        let e = rotation_angle(t, r);
        v.orientation_error = Some(e);
        ok &= e < crit.orientation_tolerance;
    }
    v.finish(spec, case, q, ok, iterations, crit)
}

/// Judges the joint values `q` a solver returned for `case` of the multi-goal `set`: the
/// position error is the largest over the goals, the orientation error the largest over the
/// pose goals, and a balance goal needs the centre of mass's ground projection within the
/// position tolerance of the support polygon.
#[must_use]
pub fn judge_multi(
    spec: &ChainSpec,
    set: &SetSpec,
    case: &CaseSpec,
    q: &[f64],
    iterations: usize,
    crit: &Criterion,
) -> Verdict {
    let mut v = Verdict::unjudged(q);
    // NaN values only make NaN frames; the verdict is decided before they are used.
    let frames = judge_frames(spec, q);
    if v.nan {
        return v;
    }
    let mut ok = true;
    let (mut pos, mut rot) = (0.0f64, None::<f64>);
    for (g, t) in set.goals.iter().zip(&case.targets) {
        let Some((p, r)) = effector_at(spec, &frames, &g.effector) else {
            return v;
        };
        let e = (p - DVec3::from_array(t.position)).length();
        pos = pos.max(e);
        ok &= e < crit.position_tolerance;
        if g.is_pose()
            && let Some([w, x, y, z]) = t.orientation
        {
            let target = DMat3::from_quat(DQuat::from_xyzw(x, y, z, w).normalize());
            let a = rotation_angle(target, r);
            rot = Some(rot.map_or(a, |m: f64| m.max(a)));
            ok &= a < crit.orientation_tolerance;
        }
    }
    v.position_error = pos;
    v.orientation_error = rot;
    if let Some(b) = &set.balance {
        let ground: Vec<_> = b
            .support
            .iter()
            .filter_map(|e| effector_at(spec, &frames, e))
            .map(|(p, _)| support::ground(p))
            .collect();
        let d = centre_of_mass(spec, &frames).map_or(f64::INFINITY, |c| {
            support::distance(&support::convex_hull(&ground), support::ground(c))
        });
        v.balance_distance = Some(d);
        ok &= d < crit.position_tolerance;
    }
    v.finish(spec, case, q, ok, iterations, crit)
}

#[cfg(test)]
mod tests {
    use super::super::chain::BuiltChain;
    use super::*;

    fn spec() -> ChainSpec {
        serde_json::from_str(
            r#"{"joints": [
                {"name": "a", "type": "revolute", "offset": [0, 0, 0.1], "axis": [0, 0, 1], "limits": [-3, 3]},
                {"name": "b", "type": "prismatic", "offset": [0.2, 0, 0], "axis": [0, 1, 0], "limits": [0, 1]},
                {"name": "c", "type": "revolute", "offset": [0, 0.3, 0], "axis": [0.6, 0, 0.8], "limits": [-3, 3]}],
                "effector_offset": [0.1, 0.2, 0.3]}"#,
        )
        .unwrap()
    }

    #[test]
    fn judge_fk_matches_library_fk() {
        let spec = spec();
        let chain = BuiltChain::build("t", &spec).unwrap();
        let q = [0.7, 0.4, -1.1];
        let pose = chain.pose_at(&q);
        let w = crate::fk::WorldTransforms::compute(&chain.skeleton, &pose);
        let (p, r) = judge_fk(&spec, &q);
        assert!((w.position(chain.tip) - p).length() < 1e-12);
        assert!(rotation_angle(r, w.point(chain.tip).matrix3) < 1e-7);
        assert_eq!(chain.values_of(&pose), q);
    }

    #[test]
    fn rotation_angle_is_exact_small_and_large() {
        for a in [1e-6, 1e-3, 0.5, 3.0] {
            let r = DMat3::from_rotation_y(a);
            assert!((rotation_angle(DMat3::IDENTITY, r) - a).abs() < 1e-12);
        }
    }

    #[test]
    fn the_verdict_needs_reach_limits_and_budget() {
        let spec = spec();
        let q = [0.7, 0.4, -1.1];
        let (p, _) = judge_fk(&spec, &q);
        let mut case: CaseSpec = serde_json::from_value(serde_json::json!({
            "id": "c", "reachable": true, "target": {"position": p.to_array()}, "q0": [0, 0, 0]
        }))
        .unwrap();
        let crit = Criterion::default();
        assert!(judge(&spec, &case, false, &q, 5, &crit).success);
        assert!(!judge(&spec, &case, false, &q, 201, &crit).success);
        // The slide's limit is [0, 1]: 1.5 is outside even if the target were met.
        let out = judge(&spec, &case, false, &[0.7, 1.5, -1.1], 5, &crit);
        assert!(!out.inside_limits && !out.success);
        let nan = judge(&spec, &case, false, &[f64::NAN, 0.0, 0.0], 5, &crit);
        assert!(nan.nan && !nan.success && nan.position_error.is_nan());
        case.reachable = false;
        assert!(!judge(&spec, &case, false, &q, 5, &crit).success);
    }

    /// A tree with a free joint (cone and twist), a branch and named effectors.
    fn tree() -> ChainSpec {
        serde_json::from_str(
            r#"{"joints": [
                {"name": "base", "type": "revolute", "offset": [0, 0.5, 0], "axis": [0, 1, 0], "limits": [-3, 3], "mass": 4},
                {"name": "ball", "type": "free", "offset": [0.2, 0, 0], "swing": [1.0, 0.6], "twist": [-0.5, 0.8], "mass": 2},
                {"name": "hinge", "type": "revolute", "offset": [0, -0.3, 0], "axis": [1, 0, 0], "limits": [-2, 0]},
                {"name": "other", "type": "prismatic", "parent": "base", "offset": [-0.2, 0, 0], "axis": [0, 0, 1], "limits": [0, 1], "mass": 1, "com": [0, 0.1, 0]}],
                "effectors": {"hand": {"joint": "hinge", "offset": [0, -0.25, 0]},
                              "foot": {"joint": "other", "offset": [0, -0.4, 0.1]}}}"#,
        )
        .unwrap()
    }

    #[test]
    fn tree_frames_effectors_and_com_match_the_library() {
        let spec = tree();
        let chain = BuiltChain::build("t", &spec).unwrap();
        let q = [0.4, 0.3, -0.2, 0.5, -1.1, 0.7];
        let pose = chain.pose_at(&q);
        let back = chain.values_of(&pose);
        assert!(
            back.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-12),
            "{back:?}"
        );
        let w = crate::fk::WorldTransforms::compute(&chain.skeleton, &pose);
        let frames = judge_frames(&spec, &q);
        for (name, p) in &chain.effectors {
            let (at, r) = effector_at(&spec, &frames, name).unwrap();
            assert!((w.position(*p) - at).length() < 1e-12, "{name}");
            assert!(rotation_angle(r, w.point(*p).matrix3) < 1e-7, "{name}");
        }
        let model = crate::ik::balance::MassModel::new(&chain.skeleton, &chain.masses).unwrap();
        let com = centre_of_mass(&spec, &frames).unwrap();
        assert!((model.com(&w) - com).length() < 1e-12, "{com}");
    }

    #[test]
    fn free_limits_agree_with_the_library_swing_twist() {
        let spec = tree();
        let ball = &spec.joints[1];
        let st = crate::skeleton::SwingTwist {
            swing: ball.cone(),
            twist: ball
                .twist
                .map(|[lo, hi]| crate::skeleton::Limit::new(lo, hi)),
        };
        let mut rng = crate::ik::rng::SplitMix64::new(3);
        for _ in 0..500 {
            let v = DVec3::new(
                rng.uniform(-2.0, 2.0),
                rng.uniform(-2.0, 2.0),
                rng.uniform(-2.0, 2.0),
            );
            let lib = st.violation(crate::math::rotvec_exp(v));
            let ours = free_violation(ball, v);
            assert!((lib - ours).abs() < 1e-9, "{v}: {lib} vs {ours}");
        }
        assert!(inside_limits(&spec, &[0.0; 6], 0.0));
        assert!(!inside_limits(
            &spec,
            &[0.0, 0.0, 1.0, 0.0, -1.0, 0.5],
            1e-9
        ));
    }
}
