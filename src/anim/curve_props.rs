//! Property tests of the curve library (the acceptance list of issue 5).

use glam::{DQuat, DVec4};
use proptest::prelude::*;

use super::*;

/// Keys with gaps in [0.1, 2] s and values in [-5, 5], starting at `t0`.
fn points() -> impl Strategy<Value = Vec<(f64, f64)>> {
    (
        -3.0f64..3.0,
        prop::collection::vec((0.1f64..2.0, -5.0f64..5.0), 2..8),
    )
        .prop_map(|(t0, steps)| {
            let mut t = t0;
            steps
                .into_iter()
                .map(|(gap, v)| {
                    let key = (t, v);
                    t += gap;
                    key
                })
                .collect()
        })
}

fn unit_quat() -> impl Strategy<Value = DQuat> {
    (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0)
        .prop_filter("not too short to normalise", |&(x, y, z, w)| {
            DVec4::new(x, y, z, w).length() > 0.2
        })
        .prop_map(|(x, y, z, w)| DQuat::from_vec4(DVec4::new(x, y, z, w).normalize()))
}

const INTERPOLATING: [Interpolation; 9] = [
    Interpolation::Step,
    Interpolation::Linear,
    Interpolation::Bezier,
    Interpolation::Ease(CubicBezierEase::EASE_IN),
    Interpolation::Ease(CubicBezierEase::EASE_OUT),
    Interpolation::Ease(CubicBezierEase::EASE_IN_OUT),
    Interpolation::Hermite,
    Interpolation::CatmullRom,
    Interpolation::InterpolatingBSpline,
];

const HANDLES: [Handles; 3] = [Handles::Auto, Handles::AutoClamped, Handles::Slope(1.5)];

fn channel(points: &[(f64, f64)], interp: Interpolation, handles: Handles) -> ScalarChannel {
    let keys = points
        .iter()
        .map(|&(t, v)| ScalarKey::new(t, v, interp).with_handles(handles))
        .collect();
    ScalarChannel::new(keys, Extrapolation::Clamp).unwrap()
}

fn min_gap(points: &[(f64, f64)]) -> f64 {
    points
        .windows(2)
        .map(|w| w[1].0 - w[0].0)
        .fold(f64::INFINITY, f64::min)
}

/// Second-order one-sided difference quotients left and right of `t`.
fn one_sided_slopes(c: &ScalarChannel, t: f64, h: f64) -> (f64, f64) {
    let f = |x: f64| c.value(x);
    let right = (-3.0 * f(t) + 4.0 * f(t + h) - f(t + 2.0 * h)) / (2.0 * h);
    let left = (3.0 * f(t) - 4.0 * f(t - h) + f(t - 2.0 * h)) / (2.0 * h);
    (left, right)
}

proptest! {
    #[test]
    fn interpolating_curves_pass_through_their_keys(
        pts in points(), which in 0usize..9, hw in 0usize..3,
    ) {
        let c = channel(&pts, INTERPOLATING[which], HANDLES[hw]);
        for &(t, v) in &pts {
            prop_assert!((c.value(t) - v).abs() < 1e-9, "{:?} at {t}: {} vs {v}", INTERPOLATING[which], c.value(t));
        }
    }

    #[test]
    fn hermite_catmull_rom_and_aligned_bezier_are_c1_at_keys(
        pts in points(),
        which in 0usize..4,
        slopes in prop::collection::vec(-8.0f64..8.0, 8),
        lengths in prop::collection::vec((0.05f64..1.5, 0.05f64..1.5), 8),
    ) {
        // Aligned explicit handles: same slope both sides, any lengths (fractions of
        // the adjacent intervals; longer than the interval gets shortened).
        let keys: Vec<ScalarKey> = pts.iter().enumerate().map(|(i, &(t, v))| {
            let gap_l = if i > 0 { t - pts[i - 1].0 } else { 1.0 };
            let gap_r = pts.get(i + 1).map_or(1.0, |n| n.0 - t);
            let (fl, fr) = lengths[i];
            let handles = match which {
                0 => Handles::Explicit {
                    left: Handle::from_slope(fl * gap_l, slopes[i]),
                    right: Handle::from_slope(fr * gap_r, slopes[i]),
                },
                1 => Handles::Slope(slopes[i]),
                _ => Handles::Auto,
            };
            let interp = match which {
                0 | 1 => Interpolation::Bezier,
                2 => Interpolation::Hermite,
                _ => Interpolation::CatmullRom,
            };
            ScalarKey::new(t, v, interp).with_handles(handles)
        }).collect();
        let c = ScalarChannel::new(keys, Extrapolation::Clamp).unwrap();
        let h = 1e-5 * min_gap(&pts);
        for &(t, _) in &pts[1..pts.len() - 1] {
            let (left, right) = one_sided_slopes(&c, t, h);
            prop_assert!((left - right).abs() < 1e-4 * (1.0 + left.abs()), "at {t}: {left} vs {right}");
        }
    }

    #[test]
    fn clamped_bezier_stays_in_the_key_range(pts in points(), hermite in any::<bool>()) {
        let interp = if hermite { Interpolation::Hermite } else { Interpolation::Bezier };
        let c = channel(&pts, interp, Handles::AutoClamped);
        let lo = pts.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        let hi = pts.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
        let (t0, t1) = (c.start_time(), c.end_time());
        for k in 0..=2000 {
            let v = c.value(t0 + (t1 - t0) * f64::from(k) / 2000.0);
            prop_assert!(v >= lo - 1e-12 && v <= hi + 1e-12, "{v} outside [{lo}, {hi}]");
        }
    }

    #[test]
    fn explicit_bezier_stays_in_its_control_hull(
        pts in points(),
        hs in prop::collection::vec((0.0f64..2.0, -4.0f64..4.0, 0.0f64..2.0, -4.0f64..4.0), 8),
    ) {
        // Unaligned handles too: each segment's values lie between its control values.
        let keys: Vec<ScalarKey> = pts.iter().enumerate().map(|(i, &(t, v))| {
            let (dl, vl, dr, vr) = hs[i];
            ScalarKey::new(t, v, Interpolation::Bezier).with_handles(Handles::Explicit {
                left: Handle { dt: dl, dv: vl },
                right: Handle { dt: dr, dv: vr },
            })
        }).collect();
        let c = ScalarChannel::new(keys, Extrapolation::Clamp).unwrap();
        for w in 0..pts.len() - 1 {
            let ((t0, v0), (t1, v1)) = (pts[w], pts[w + 1]);
            let dt = t1 - t0;
            let shorten = |d: f64, v: f64| if d > dt { v * dt / d } else { v };
            let y1 = v0 + shorten(hs[w].2, hs[w].3);
            let y2 = v1 - shorten(hs[w + 1].0, hs[w + 1].1);
            let lo = v0.min(v1).min(y1).min(y2);
            let hi = v0.max(v1).max(y1).max(y2);
            for k in 0..=200 {
                let v = c.value(t0 + dt * f64::from(k) / 200.0);
                prop_assert!(v >= lo - 1e-9 && v <= hi + 1e-9);
            }
        }
    }

    #[test]
    fn bspline_stays_in_the_convex_hull_of_its_controls(pts in points()) {
        let c = channel(&pts, Interpolation::BSpline, Handles::Auto);
        let n = pts.len();
        for i in 0..n - 1 {
            // Local hull: control values i-1..=i+2 (repeated at the ends).
            let local: Vec<f64> = (i as isize - 1..=i as isize + 2)
                .map(|j| pts[j.clamp(0, n as isize - 1) as usize].1)
                .collect();
            let lo = local.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = local.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let (t0, t1) = (pts[i].0, pts[i + 1].0);
            for k in 0..=100 {
                let v = c.value(t0 + (t1 - t0) * f64::from(k) / 100.0);
                prop_assert!(v >= lo - 1e-12 && v <= hi + 1e-12, "{v} outside [{lo}, {hi}]");
            }
        }
    }

    #[test]
    fn scalar_velocity_agrees_with_finite_differences(
        pts in points(), which in 0usize..9, hw in 0usize..3, f in 0.02f64..0.98,
    ) {
        let mut interps = INTERPOLATING.to_vec();
        interps[0] = Interpolation::BSpline; // Step has no interesting derivative.
        let c = channel(&pts, interps[which], HANDLES[hw]);
        let seg = ((pts.len() - 1) as f64 * f).floor() as usize;
        let (t0, t1) = (pts[seg].0, pts[seg + 1].0);
        let t = t0 + (t1 - t0) * f.clamp(0.05, 0.95);
        let h = 1e-6;
        let fd = (c.value(t + h) - c.value(t - h)) / (2.0 * h);
        let v = c.sample(t).velocity;
        prop_assert!((v - fd).abs() < 1e-4 * (1.0 + fd.abs()), "{:?}: {v} vs {fd}", interps[which]);
    }

    #[test]
    fn slerp_is_unit_constant_speed_and_short(q0 in unit_quat(), q1 in unit_quat(), flip in any::<bool>()) {
        let q1s = if flip { -q1 } else { q1 };
        let short = 2.0 * q0.dot(q1).abs().min(1.0).acos(); // rotation angle q0 -> q1, <= π
        let (_, w) = slerp_with_velocity(q0, q1s, 0.0, 1.0);
        for k in 0..=20 {
            let s = f64::from(k) / 20.0;
            let (q, wk) = slerp_with_velocity(q0, q1s, s, 1.0);
            prop_assert!((q.length() - 1.0).abs() < 1e-12);
            // Same curve for q1 and -q1: the short arc.
            let other = slerp(q0, -q1s, s);
            prop_assert!((q - other).length() < 1e-9);
            // Angle travelled is proportional to s.
            let travelled = 2.0 * q0.dot(q).abs().min(1.0).acos();
            prop_assert!((travelled - s * short).abs() < 1e-6, "{travelled} vs {}", s * short);
            prop_assert!((wk - w).length() < 1e-9);
            prop_assert!((wk.length() - short).abs() < 1e-9);
        }
    }

    #[test]
    fn rotation_channels_pass_through_keys_and_velocities_match(
        qs in prop::collection::vec(unit_quat(), 2..7),
        gaps in prop::collection::vec(0.2f64..1.5, 7),
        which in 0usize..3,
        f in 0.05f64..0.95,
    ) {
        let interp = [RotationInterpolation::Slerp, RotationInterpolation::Nlerp, RotationInterpolation::Squad][which];
        let mut t = 0.0;
        let keys: Vec<RotationKey> = qs.iter().zip(&gaps).map(|(&rotation, &gap)| {
            let k = RotationKey { time: t, rotation, interpolation: interp };
            t += gap;
            k
        }).collect();
        let c = RotationChannel::new(keys.clone(), Extrapolation::Clamp).unwrap();
        for k in &keys {
            let q = c.rotation(k.time);
            prop_assert!((q.dot(k.rotation).abs() - 1.0).abs() < 1e-9, "{interp:?}");
        }
        let t = c.end_time() * f;
        let h = 1e-6;
        let s = c.sample(t);
        prop_assert!((s.rotation.length() - 1.0).abs() < 1e-12);
        let dq = (c.rotation(t + h) - c.rotation(t - h)) * (0.5 / h);
        let fd = angular_velocity(s.rotation, dq);
        prop_assert!((s.angular_velocity - fd).length() < 1e-4 * (1.0 + fd.length()), "{interp:?}: {} vs {fd}", s.angular_velocity);
    }
}

#[test]
fn channel_errors_are_typed() {
    let k = |t: f64, v: f64| ScalarKey::new(t, v, Interpolation::Linear);
    assert_eq!(
        ScalarChannel::new(vec![], Extrapolation::Clamp),
        Err(AnimError::NoKeys)
    );
    assert!(matches!(
        ScalarChannel::new(
            vec![k(0.0, 0.0), k(1.0, 0.0), k(0.5, 1.0)],
            Extrapolation::Clamp
        ),
        Err(AnimError::KeyTimesNotIncreasing { index: 2, .. })
    ));
    assert!(matches!(
        ScalarChannel::new(vec![k(0.0, f64::NAN)], Extrapolation::Clamp),
        Err(AnimError::NonFinite { index: 0, .. })
    ));
    let bad = k(0.0, 0.0).with_handles(Handles::Explicit {
        left: Handle { dt: -1.0, dv: 0.0 },
        right: Handle::default(),
    });
    assert!(matches!(
        ScalarChannel::new(vec![bad], Extrapolation::Clamp),
        Err(AnimError::BadHandle { index: 0, .. })
    ));
}

#[test]
fn clamp_and_cycle_outside_the_range() {
    let pts = [(1.0, 0.0), (2.0, 10.0), (3.0, 0.0)];
    let c = ScalarChannel::from_points(&pts, Interpolation::Linear, Extrapolation::Clamp).unwrap();
    assert_eq!(
        c.sample(0.0),
        ScalarSample {
            value: 0.0,
            velocity: 0.0
        }
    );
    assert_eq!(
        c.sample(9.0),
        ScalarSample {
            value: 0.0,
            velocity: 0.0
        }
    );
    assert_eq!(c.duration(), 2.0);
    assert_eq!(c.key_times(), &[1.0, 2.0, 3.0]);
    let c = c.with_extrapolation(Extrapolation::Cycle);
    assert_eq!(c.value(3.5), 5.0);
    assert_eq!(c.value(0.5), 5.0);
    assert_eq!(c.sample(4.5).velocity, -10.0);
    assert_eq!(c.value(3.0), 0.0);
}

#[test]
fn step_jumps_at_keys_and_holds_the_last() {
    let pts = [(0.0, 1.0), (1.0, 2.0), (2.0, 3.0)];
    let c = ScalarChannel::from_points(&pts, Interpolation::Step, Extrapolation::Clamp).unwrap();
    assert_eq!(c.value(0.999), 1.0);
    assert_eq!(c.value(1.0), 2.0);
    assert_eq!(c.value(2.0), 3.0);
    assert_eq!(c.value(5.0), 3.0);
}

#[test]
fn approximating_bspline_does_not_pass_through_its_keys() {
    let pts = [(0.0, 0.0), (1.0, 1.0), (2.0, 0.0)];
    let c = ScalarChannel::from_points(&pts, Interpolation::BSpline, Extrapolation::Clamp).unwrap();
    assert!((c.value(1.0) - 4.0 / 6.0).abs() < 1e-12);
    let c = ScalarChannel::from_points(
        &pts,
        Interpolation::InterpolatingBSpline,
        Extrapolation::Clamp,
    )
    .unwrap();
    assert!((c.value(1.0) - 1.0).abs() < 1e-12);
}

#[test]
fn single_key_is_constant() {
    let c = ScalarChannel::from_points(&[(2.0, 7.0)], Interpolation::Bezier, Extrapolation::Cycle)
        .unwrap();
    assert_eq!(
        c.sample(-4.0),
        ScalarSample {
            value: 7.0,
            velocity: 0.0
        }
    );
    assert_eq!(ScalarChannel::constant(3.0).value(100.0), 3.0);
}
