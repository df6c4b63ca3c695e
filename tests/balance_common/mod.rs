//! Shared helper of the balance-along-time tests (`repl_balance`, `script_balance_anim`):
//! the CoM's distance from a support polygon measured from baked frames alone, to hold the
//! bake's own metrics to.

#![allow(dead_code)]

use kinema::anim::BalanceDrift;
use kinema::fk::WorldTransforms;
use kinema::ik::balance::{MassModel, support};
use kinema::model::{BakedAnimation, Model};

/// The worst distance of the CoM's ground projection from the support polygon of `points`
/// over the frames of `a` whose time lies in `range` (s), in metres.
pub fn worst_distance(model: &Model, a: &BakedAnimation, points: &[&str], range: [f64; 2]) -> f64 {
    let s = model.skeleton(a.skeleton).unwrap();
    let masses = MassModel::new(s, &model.masses_of(a.skeleton).unwrap().segments).unwrap();
    let points: Vec<_> = points.iter().map(|f| s.find_point(f).unwrap()).collect();
    let mut worst: f64 = 0.0;
    for (t, pose) in a.times.iter().zip(&a.frames) {
        if *t < range[0] - 1e-9 || *t > range[1] + 1e-9 {
            continue;
        }
        let world = WorldTransforms::compute(s, pose);
        let ground: Vec<_> = points
            .iter()
            .map(|&p| support::ground(world.position(p)))
            .collect();
        let hull = support::convex_hull(&ground);
        worst = worst.max(support::distance(
            &hull,
            support::ground(masses.com(&world)),
        ));
    }
    worst
}

/// What the bake says about a balance, held to the frames: the worst distance without the
/// balance (`without`, measured on the plain bake) is what it corrected, the worst with it
/// (`with`, measured on its own frames) is what it reports, within the tolerance on every
/// frame, and at least `factor` times smaller than without.
pub fn assert_held(held: &BalanceDrift, without: f64, with: f64, factor: f64) {
    assert!(
        (held.distance_max_without - without).abs() < 1e-9,
        "{held:?} vs {without}"
    );
    assert!(
        (held.distance_max - with).abs() < 1e-9,
        "{held:?} vs {with}"
    );
    assert!(
        with <= held.tolerance && held.frames_outside == 0,
        "{held:?}"
    );
    assert!(with * factor < without, "{with} vs {without}");
}
