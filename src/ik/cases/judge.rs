//! The judge: success is decided from the returned joint values with a plain FK written from
//! docs/ik-cases.md (Rodrigues), apart from the library's, so it never trusts the solver's
//! own report.

use glam::{DMat3, DQuat, DVec3};

use super::format::{CaseSpec, ChainSpec, Criterion};

/// The README's FK: position and rotation of
/// `T = Tr(o1) M1(q1) ... Tr(on) Mn(qn) Tr(effector_offset)`.
#[must_use]
pub fn judge_fk(spec: &ChainSpec, q: &[f64]) -> (DVec3, DMat3) {
    let mut r = DMat3::IDENTITY;
    let mut p = DVec3::ZERO;
    for (j, &v) in spec.joints.iter().zip(q) {
        p += r * DVec3::from_array(j.offset);
        let a = DVec3::from_array(j.axis);
        if j.kind == "prismatic" {
            p += r * (a * v);
        } else {
            // Rodrigues: R = I + sin q [a]x + (1 - cos q) [a]x².
            let k = DMat3::from_cols(
                DVec3::new(0.0, a.z, -a.y),
                DVec3::new(-a.z, 0.0, a.x),
                DVec3::new(a.y, -a.x, 0.0),
            );
            let rot = DMat3::IDENTITY + k * v.sin() + (k * k) * (1.0 - v.cos());
            r *= rot;
        }
    }
    p += r * DVec3::from_array(spec.effector_offset);
    (p, r)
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
    let mut v = Verdict {
        position_error: f64::NAN,
        orientation_error: None,
        inside_limits: false,
        success: false,
        nan: q.iter().any(|v| !v.is_finite()),
    };
    if v.nan {
        return v;
    }
    let (p, r) = judge_fk(spec, q);
    v.position_error = (p - DVec3::from_array(case.target.position)).length();
    let mut ok = v.position_error < crit.position_tolerance;
    if pose_goal && let Some([w, x, y, z]) = case.target.orientation {
        let t = DMat3::from_quat(DQuat::from_xyzw(x, y, z, w).normalize());
        let e = rotation_angle(t, r);
        v.orientation_error = Some(e);
        ok &= e < crit.orientation_tolerance;
    }
    v.inside_limits =
        spec.joints.iter().zip(q).all(|(j, &x)| {
            x >= j.limits[0] - crit.limit_slack && x <= j.limits[1] + crit.limit_slack
        });
    v.success = ok && v.inside_limits && iterations <= crit.max_iterations && case.reachable;
    v
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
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
}
