//! The bake's balance step ([`kinema::anim::Balanced`]) on the 60-joint humanoid rig: a
//! keyed forward bend with both soles pinned keeps the centre of mass over the soles on
//! every frame (recomputed here from the baked poses) while the pins hold; where the CoM is
//! already over the support, the frames are exactly the plain bake's.
#![allow(clippy::unwrap_used)]

use kinema::anim::{
    BalancePass, BalanceTrack, Balanced, Clip, ClipBuilder, HOLD_SLACK, IkFrameSolver, IkTarget,
    IkTrack, bake_plain, bake_until,
};
use kinema::fk::WorldTransforms;
use kinema::ik::Cancel;
use kinema::ik::balance::{MassModel, Support};
use kinema::pose::Pose;
use kinema::skeleton::{PointId, Skeleton};

/// The humanoid rig, every joint's segment 1 kg (the CoM is the mean of the segment
/// midpoints).
fn figure() -> (Skeleton, MassModel) {
    let s = kinema::rigs::humanoid().unwrap();
    let segments: Vec<_> = s.joint_ids().map(|j| (j, 1.0, None)).collect();
    let m = MassModel::new(&s, &segments).unwrap();
    (s, m)
}

fn clip_of(s: &Skeleton, keys: &[(f64, &Pose)]) -> Clip {
    let mut b = ClipBuilder::new(s, "c");
    for (t, p) in keys {
        b.key_pose(*t, p).unwrap();
    }
    b.build().unwrap()
}

#[test]
fn the_com_stays_over_the_pinned_feet_and_the_pins_hold() {
    let (s, m) = figure();
    // The spine bends forward 40 degrees at each of its four joints by 0.5 s: the CoM leaves
    // the segment between the soles unless something moves the pelvis back.
    let rest = Pose::rest(&s);
    let mut lean = rest.clone();
    for i in 1..=4 {
        let spine = s.find(&format!("spine_{i:02}")).unwrap();
        lean.set_coords(&s, spine, &[0.0, 40f64.to_radians(), 0.0])
            .unwrap();
    }
    let clip = clip_of(&s, &[(0.0, &rest), (0.5, &lean), (1.0, &lean)]);
    let soles: Vec<PointId> = ["foot_l_sole", "foot_r_sole"]
        .iter()
        .map(|n| s.find_point(n).unwrap())
        .collect();
    let pins: Vec<IkTrack> = soles
        .iter()
        .map(|&p| IkTrack::new(&s, p, 0.0, 1.0, IkTarget::Pin).unwrap())
        .collect();
    let track = BalanceTrack::new(&s, 0.0, 1.0, Support::Polygon(soles.clone()), None).unwrap();
    let mut solver = Balanced {
        solver: IkFrameSolver::default(),
        pass: Some(BalancePass::new(&s, m.clone(), vec![track.clone()])),
    };
    let baked = bake_until(&s, &clip, 20.0, &pins, &mut solver, &Cancel::never()).unwrap();
    let drift = solver.pass.unwrap().into_drift();
    assert!(drift[0].distance_max_without > 0.05, "{drift:?}");
    assert!(drift[0].frames_balanced > 0);
    // Every frame recomputed from the baked pose, not from the pass's report: the CoM's
    // ground projection (x, z) on the segment between the soles.
    for f in &baked.frames {
        let w = WorldTransforms::compute(&s, f);
        let (a, b) = (w.position(soles[0]), w.position(soles[1]));
        let c = m.com(&w);
        let (a, b, c) = (
            glam::DVec2::new(a.x, a.z),
            glam::DVec2::new(b.x, b.z),
            glam::DVec2::new(c.x, c.z),
        );
        let t = ((c - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
        let d = (a + (b - a) * t - c).length();
        assert!(d <= 1e-4 + 1e-9, "{d}");
    }
    for p in &baked.metrics.pins {
        assert!(p.drift_max < HOLD_SLACK, "{p:?}");
    }
    assert_eq!(drift[0].frames, baked.frames.len());
    assert_eq!(drift[0].frames_outside, 0);
}

#[test]
fn inside_the_support_the_frame_is_left_alone() {
    let (s, m) = figure();
    let rest = Pose::rest(&s);
    let clip = clip_of(&s, &[(0.0, &rest), (1.0, &rest)]);
    // Above the rest pose's own CoM.
    let com = m.com(&WorldTransforms::compute(&s, &rest));
    let track = BalanceTrack::new(&s, 0.0, 1.0, Support::Point(com), None).unwrap();
    let mut solver = Balanced {
        solver: IkFrameSolver::default(),
        pass: Some(BalancePass::new(&s, m, vec![track])),
    };
    let baked = bake_until(&s, &clip, 10.0, &[], &mut solver, &Cancel::never()).unwrap();
    assert_eq!(baked.frames, bake_plain(&s, &clip, 10.0).unwrap().frames);
    assert_eq!(solver.pass.unwrap().into_drift()[0].frames_balanced, 0);
}
