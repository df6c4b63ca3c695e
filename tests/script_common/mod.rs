//! Shared helpers of the `script_*` tests: the model checks every generated model passes.

#![allow(dead_code)]

use kinema::fk::WorldTransforms;
use kinema::model::Model;
use kinema::skeleton::validate_name;

/// Path of a file in `scripts/`.
pub fn script_path(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scripts")
        .join(name)
}

/// The checks a `.kin` model passes too: unique valid names, poses and frames sized for
/// their skeleton, finite, within limits, frame times `k / fps` strictly increasing, and
/// finite FK everywhere.
pub fn check_model(model: &Model) -> Result<(), String> {
    let mut names = std::collections::HashSet::new();
    for s in &model.skeletons {
        if !names.insert(s.name().to_string()) {
            return Err(format!("duplicate skeleton `{}`", s.name()));
        }
        let mut joint_names = std::collections::HashSet::new();
        for j in s.joints() {
            validate_name(j.name()).map_err(|r| format!("{}: {r}", j.name()))?;
            if !joint_names.insert(j.name()) {
                return Err(format!("duplicate joint `{}`", j.name()));
            }
        }
        for e in s.effectors() {
            if !joint_names.insert(e.name()) {
                return Err(format!("duplicate effector `{}`", e.name()));
            }
        }
        if s.joints().iter().skip(1).any(|j| j.parent().is_none()) {
            return Err("a second root".into());
        }
        check_pose(s, &kinema::pose::Pose::rest(s))?;
    }
    for p in &model.poses {
        let s = model
            .skeleton(p.skeleton)
            .ok_or_else(|| format!("pose `{}` of a missing skeleton", p.name))?;
        check_pose(s, &p.pose).map_err(|e| format!("pose `{}`: {e}", p.name))?;
    }
    for a in &model.animations {
        let s = model
            .skeleton(a.skeleton)
            .ok_or_else(|| format!("animation `{}` of a missing skeleton", a.name))?;
        if a.times.len() != a.frames.len() || a.frames.is_empty() {
            return Err(format!("animation `{}`: times and frames differ", a.name));
        }
        for (k, t) in a.times.iter().enumerate() {
            let expected = k as f64 / a.fps;
            if (t - expected).abs() > 1e-9 {
                return Err(format!(
                    "animation `{}`: frame {k} at {t}, not k/fps",
                    a.name
                ));
            }
        }
        if a.times.windows(2).any(|w| w[1] <= w[0]) {
            return Err(format!("animation `{}`: times not increasing", a.name));
        }
        for (k, f) in a.frames.iter().enumerate() {
            check_pose(s, f).map_err(|e| format!("animation `{}` frame {k}: {e}", a.name))?;
        }
    }
    Ok(())
}

fn check_pose(s: &kinema::skeleton::Skeleton, p: &kinema::pose::Pose) -> Result<(), String> {
    if p.coords_all().len() != s.coord_len() || p.rotations_all().len() != s.rot_len() {
        return Err("pose sized for another skeleton".into());
    }
    if p.coords_all().iter().any(|c| !c.is_finite()) {
        return Err("non-finite coordinate".into());
    }
    if p.rotations_all()
        .iter()
        .any(|q| !q.is_finite() || (q.length() - 1.0).abs() > 1e-9)
    {
        return Err("non-unit rotation".into());
    }
    if let Some(v) = p.limit_violations(s, 1e-9).first() {
        return Err(format!(
            "`{}` coordinate {} = {} outside [{}, {}]",
            s.joint(v.joint).name(),
            v.coord,
            v.value,
            v.limit.lo,
            v.limit.hi
        ));
    }
    let world = WorldTransforms::compute(s, p);
    if world
        .joints()
        .iter()
        .chain(world.effectors())
        .any(|t| !t.is_finite())
    {
        return Err("non-finite FK".into());
    }
    Ok(())
}
