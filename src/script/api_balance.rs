//! Balance in Rhai: `p.com(masses)` (the centre of mass of a pose, from a map of segment
//! masses in kg by joint name, each centred at its segment's midpoint, as `mass M` on a
//! joint in a `.kin` script) and `p.support_distance(masses, points)` (the distance of its
//! ground projection from the support polygon of the points, as `balance over` measures
//! it), over [`crate::ik::balance`]; and the masses of a built skeleton's segments:
//! `free().mass(2.1)` / `.mass(2.1, vec3(0, -0.15, 0))` on a joint spec and
//! `b.mass(joint, kg [, com])` on the builder (the root's too), as `mass M [com at C]` on a
//! `.kin` joint, checked at the call by the rule [`MassModel::new`] applies.

use glam::DVec3;
use rhai::{Array, Dynamic, Engine, Map};

use super::api_error::{RhaiResult, api};
use super::api_pose::PoseValue;
use super::api_skeleton::{BuilderHandle, JointSpec, check_mass};
use super::value::{to_f64, to_vec3};
use crate::ik::balance::{MassModel, support};
use crate::skeleton::PointId;

/// The mass model of `masses` (`#{ joint: kg, .. }`) on `p`'s skeleton.
fn mass_model(p: &PoseValue, masses: &Map) -> RhaiResult<MassModel> {
    let mut segments = Vec::with_capacity(masses.len());
    for (name, kg) in masses {
        let PointId::Joint(joint) = p.point(name)? else {
            return api(
                format!("`{name}` is an effector: a mass belongs to a joint's segment"),
                "give the mass to the joint the effector hangs from",
            );
        };
        #[allow(clippy::cast_precision_loss)]
        let Some(kg) = kg
            .as_float()
            .ok()
            .or_else(|| kg.as_int().ok().map(|i| i as f64))
        else {
            return super::api_error::type_error(
                format!("the mass of `{name}` is not a number"),
                "masses are numbers of kilograms: #{ hips: 8.2, l_hip: 10.3 }",
            );
        };
        segments.push((joint, kg, None));
    }
    MassModel::new(&p.skeleton.skeleton, &segments)
        .or_else(|e| api(e.to_string(), "masses are positive numbers of kilograms"))
}

fn com(p: &mut PoseValue, masses: Map) -> RhaiResult<DVec3> {
    let m = mass_model(p, &masses)?;
    Ok(m.com(&p.world()))
}

fn support_distance(p: &mut PoseValue, masses: Map, points: Array) -> RhaiResult<f64> {
    let m = mass_model(p, &masses)?;
    let world = p.world();
    let mut ground = Vec::with_capacity(points.len());
    for name in &points {
        let Ok(name) = name.clone().into_string() else {
            return api(
                "support points are names".to_owned(),
                "e.g. [\"l_sole\", \"r_sole\"]",
            );
        };
        ground.push(support::ground(world.position(p.point(&name)?)));
    }
    if ground.is_empty() {
        return api(
            "a support polygon needs at least one point".to_owned(),
            "e.g. p.support_distance(masses, [\"l_sole\", \"r_sole\"])",
        );
    }
    let hull = support::convex_hull(&ground);
    Ok(support::distance(&hull, support::ground(m.com(&world))))
}

/// A mass argument in kg: a number.
fn kg(d: &Dynamic) -> RhaiResult<f64> {
    to_f64(d, "the mass (kg)")
}

pub(crate) fn register(engine: &mut Engine) {
    engine.register_fn("com", com);
    engine.register_fn("support_distance", support_distance);
    engine.register_fn(
        "mass",
        |s: &mut JointSpec, m: Dynamic| -> RhaiResult<JointSpec> {
            let m = kg(&m)?;
            check_mass(m, None)?;
            let mut out = s.clone();
            out.mass = Some((m, None));
            Ok(out)
        },
    );
    engine.register_fn(
        "mass",
        |s: &mut JointSpec, m: Dynamic, c: Dynamic| -> RhaiResult<JointSpec> {
            let (m, c) = (kg(&m)?, to_vec3(&c, "the centre of mass")?);
            check_mass(m, Some(c))?;
            let mut out = s.clone();
            out.mass = Some((m, Some(c)));
            Ok(out)
        },
    );
    engine.register_fn(
        "mass",
        |b: &mut BuilderHandle, joint: Dynamic, m: Dynamic| -> RhaiResult<()> {
            b.set_mass(&joint, kg(&m)?, None)
        },
    );
    engine.register_fn(
        "mass",
        |b: &mut BuilderHandle, joint: Dynamic, m: Dynamic, c: Dynamic| -> RhaiResult<()> {
            b.set_mass(&joint, kg(&m)?, Some(to_vec3(&c, "the centre of mass")?))
        },
    );
}
