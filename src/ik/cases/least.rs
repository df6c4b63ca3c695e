//! The least position error a chain can reach for an unreachable target, found apart from the
//! solvers under test: a multi-start projected gradient descent of `f(q) = |p(q) - t|` over the
//! joint box, with the README's FK ([`judge_fk`]'s formulas) and its analytic gradient.
//!
//! The file's `min_position_error` is only a lower bound (`|t - origin| - sum of link
//! lengths`): with joint limits the chain usually cannot stretch straight at the target, and
//! the true least error is 15-40 % above it. The ratio the acceptance of issue #19 names is
//! the final error over *this* least error, so it is searched for here when the file does not
//! carry it (`least_position_error`).
//!
//! Method (bounded, deterministic): [`STARTS`] starts (the case's `q0`, the box middle, then
//! uniform draws from a fixed-seed SplitMix64), each [`STEPS`] steps of projected steepest
//! descent with a backtracking step length (grown x2 on success, shrunk x0.3 on failure, as
//! in Nocedal & Wright, "Numerical Optimization", 2nd ed., sec. 3.1 and 16.7 for the
//! projection on a box), then the best point polished with [`POLISH`] more steps. It never
//! looks at a solver's answer, so a solver can only match it, not be measured against
//! itself.
//!
//! [`judge_fk`]: super::judge::judge_fk

use glam::{DMat3, DVec3};

use super::format::ChainSpec;
use crate::ik::rng::SplitMix64;

/// Starts per case.
pub const STARTS: usize = 64;
/// Descent steps per start.
pub const STEPS: usize = 300;
/// Extra steps for the best start.
pub const POLISH: usize = 2000;
/// The fixed seed of the random starts.
const SEED: u64 = 0x1EA5_7E55_0519;

/// Effector position and the gradient of `|p(q) - t|` with respect to `q`.
///
/// The Jacobian column of a revolute joint is `w × (p - o)` (world axis `w`, joint origin
/// `o`), of a prismatic one `w`; the gradient is `Jᵀ (p - t) / |p - t|`. The frames are the
/// README's: `T = Tr(o1) M1(q1) ... Tr(on) Mn(qn) Tr(effector_offset)`, Rodrigues for `M`.
fn value_and_gradient(spec: &ChainSpec, q: &[f64], t: DVec3, grad: &mut [f64]) -> f64 {
    let mut r = DMat3::IDENTITY;
    let mut p = DVec3::ZERO;
    let mut frames = Vec::with_capacity(q.len());
    for (j, &v) in spec.joints.iter().zip(q) {
        p += r * DVec3::from_array(j.offset);
        let a = DVec3::from_array(j.axis);
        let w = r * a;
        if j.kind == "prismatic" {
            frames.push((true, w, p));
            p += w * v;
        } else {
            frames.push((false, w, p));
            let k = DMat3::from_cols(
                DVec3::new(0.0, a.z, -a.y),
                DVec3::new(-a.z, 0.0, a.x),
                DVec3::new(a.y, -a.x, 0.0),
            );
            r *= DMat3::IDENTITY + k * v.sin() + (k * k) * (1.0 - v.cos());
        }
    }
    let tip = p + r * DVec3::from_array(spec.effector_offset);
    let d = tip - t;
    let f = d.length();
    let u = if f > 0.0 { d / f } else { DVec3::ZERO };
    for (g, (prismatic, w, o)) in grad.iter_mut().zip(frames) {
        let col = if prismatic { w } else { w.cross(tip - o) };
        *g = col.dot(u);
    }
    f
}

/// The chain's reach bound `L`: the lengths of its offsets and effector offset plus the
/// largest travel of each slide (1 for a chain of no length).
fn reach(spec: &ChainSpec) -> f64 {
    let len = |v: [f64; 3]| DVec3::from_array(v).length();
    let l = spec
        .joints
        .iter()
        .map(|j| {
            let travel = if j.kind == "prismatic" {
                j.limits[0].abs().max(j.limits[1].abs())
            } else {
                0.0
            };
            len(j.offset) + travel
        })
        .sum::<f64>()
        + len(spec.effector_offset);
    if l.is_finite() && l > 0.0 { l } else { 1.0 }
}

/// `steps` projected descent steps from `q` (kept inside the box); returns the final error.
///
/// The descent runs with each slide measured in reach lengths (`u = q / L`, [`reach`]): a
/// hinge's partial derivative grows with the chain's size and a slide's does not, so in
/// plain metres the steepest direction of a chain of 100 m links all but ignores its slides
/// and of a millimetre one its hinges. In `u` the path is the same at any scale.
fn descend(spec: &ChainSpec, q: &mut [f64], t: DVec3, steps: usize) -> f64 {
    let n = q.len();
    let l = reach(spec);
    let scale: Vec<f64> = spec
        .joints
        .iter()
        .map(|j| if j.kind == "prismatic" { l } else { 1.0 })
        .collect();
    let (mut g, mut scratch) = (vec![0.0; n], vec![0.0; n]);
    let mut cand = vec![0.0; n];
    let mut f = value_and_gradient(spec, q, t, &mut g);
    let mut step = 0.1;
    for _ in 0..steps {
        // Components pushing out of an active bound do not move (projected gradient); the
        // rest in reach lengths: `∂f/∂u = L ∂f/∂q` for a slide.
        for (((gi, &qi), j), s) in g.iter_mut().zip(q.iter()).zip(&spec.joints).zip(&scale) {
            if (qi <= j.limits[0] && *gi > 0.0) || (qi >= j.limits[1] && *gi < 0.0) {
                *gi = 0.0;
            }
            *gi *= s;
        }
        let norm = g.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm < 1e-14 {
            break;
        }
        let mut moved = false;
        while step > 1e-14 {
            for ((((c, &qi), &gi), j), s) in cand
                .iter_mut()
                .zip(q.iter())
                .zip(&g)
                .zip(&spec.joints)
                .zip(&scale)
            {
                *c = (qi - s * step * gi / norm).clamp(j.limits[0], j.limits[1]);
            }
            let fc = value_and_gradient(spec, &cand, t, &mut scratch);
            if fc < f {
                q.copy_from_slice(&cand);
                g.copy_from_slice(&scratch);
                f = fc;
                step *= 2.0;
                moved = true;
                break;
            }
            step *= 0.3;
        }
        if !moved {
            break;
        }
    }
    f
}

/// The least `|p(q) - target|` over the joint box of `spec` found by the bounded multi-start
/// search (module docs); `q0` is the first start (clamped into the box).
#[must_use]
pub fn least_position_error(spec: &ChainSpec, q0: &[f64], target: [f64; 3]) -> f64 {
    let t = DVec3::from_array(target);
    let mut rng = SplitMix64::new(SEED);
    let mut best = (f64::INFINITY, Vec::new());
    for s in 0..STARTS {
        let mut q: Vec<f64> = spec
            .joints
            .iter()
            .enumerate()
            .map(|(i, j)| {
                let [lo, hi] = j.limits;
                match s {
                    0 => q0.get(i).copied().unwrap_or(0.0).clamp(lo, hi),
                    1 => 0.5 * (lo + hi),
                    _ => rng.uniform(lo, hi),
                }
            })
            .collect();
        let f = descend(spec, &mut q, t, STEPS);
        if f < best.0 {
            best = (f, q);
        }
    }
    let (f, mut q) = best;
    if q.is_empty() {
        return f;
    }
    descend(spec, &mut q, t, POLISH).min(f)
}

#[cfg(test)]
mod tests {
    use super::super::judge::judge_fk;
    use super::*;

    fn chain(json: &str) -> ChainSpec {
        serde_json::from_str(json).unwrap()
    }

    /// Three revolute joints with tight limits: the straight pose toward the target is out of
    /// the box, so the least error is well above the file-style bound.
    const LIMITED: &str = r#"{"joints": [
        {"name": "a", "type": "revolute", "offset": [0, 0, 0], "axis": [0, 0, 1], "limits": [-0.5, 0.4]},
        {"name": "b", "type": "revolute", "offset": [1, 0, 0], "axis": [0, 0, 1], "limits": [0.3, 1.2]},
        {"name": "c", "type": "revolute", "offset": [0.8, 0, 0], "axis": [0, 1, 0], "limits": [-0.7, 0.2]}],
        "effector_offset": [0.6, 0, 0]}"#;

    #[test]
    fn the_gradient_matches_central_differences() {
        let spec = chain(LIMITED);
        let t = DVec3::new(2.0, 2.5, 0.3);
        let q = [0.1, 0.6, -0.3];
        let mut g = [0.0; 3];
        let f = value_and_gradient(&spec, &q, t, &mut g);
        assert!((f - (judge_fk(&spec, &q).0 - t).length()).abs() < 1e-12);
        for d in 0..3 {
            let (mut a, mut b) = (q, q);
            a[d] += 1e-6;
            b[d] -= 1e-6;
            let e = |x: &[f64; 3]| (judge_fk(&spec, x).0 - t).length();
            let num = (e(&a) - e(&b)) / 2e-6;
            assert!((num - g[d]).abs() < 1e-7, "{d}: {num} vs {}", g[d]);
        }
    }

    #[test]
    fn the_search_finds_a_dense_grids_minimum() {
        let spec = chain(LIMITED);
        let target = [-1.0, 2.8, 0.9];
        let t = DVec3::from_array(target);
        let found = least_position_error(&spec, &[0.0, 0.3, 0.0], target);
        // A 121³ grid over the box, then the same grid refined around its best cell.
        let err = |q: &[f64]| (judge_fk(&spec, q).0 - t).length();
        let lim: Vec<[f64; 2]> = spec.joints.iter().map(|j| j.limits).collect();
        let mut box_ = lim.clone();
        let mut grid_best = (f64::INFINITY, [0.0; 3]);
        for _ in 0..6 {
            let n = 60;
            let at = |b: [f64; 2], i: usize| b[0] + (b[1] - b[0]) * i as f64 / n as f64;
            for i in 0..=n {
                for k in 0..=n {
                    for m in 0..=n {
                        let q = [at(box_[0], i), at(box_[1], k), at(box_[2], m)];
                        let e = err(&q);
                        if e < grid_best.0 {
                            grid_best = (e, q);
                        }
                    }
                }
            }
            for (d, b) in box_.iter_mut().enumerate() {
                let half = 2.0 * (b[1] - b[0]) / n as f64;
                let c = grid_best.1[d];
                *b = [(c - half).max(lim[d][0]), (c + half).min(lim[d][1])];
            }
        }
        assert!(
            (found - grid_best.0).abs() < 1e-6,
            "{found} vs grid {}",
            grid_best.0
        );
        // The limits matter here: the reach bound (|t| - 2.4) is far below.
        assert!(found > t.length() - 2.4 + 0.1, "{found}");
    }

    #[test]
    fn the_search_is_the_same_at_any_scale() {
        // Random axes, a slide of ±80 m beside links of 3 to 34 m (a held-out chain of
        // `tests/fixtures/ik_cases_scale.json`), and the same chain 1000 times smaller: the
        // least error must scale with it. (That the search now finds the minimum a solver
        // finds on such chains is checked end to end, `tests/ik_bench_cli.rs`.)
        let big = r#"{"joints": [
            {"name": "a", "type": "revolute", "offset": [0, 0, 0], "axis": [0.0021, 0.3422, 0.9396], "limits": [-2.36, 2.23]},
            {"name": "b", "type": "revolute", "offset": [33.16, 12.69, -12.37], "axis": [-0.3091, -0.9505, -0.0319], "limits": [-2.14, 1.86]},
            {"name": "c", "type": "prismatic", "offset": [1.56, -15.43, -2.99], "axis": [0.5461, 0.8250, -0.1453], "limits": [-15.8, 15.8]},
            {"name": "d", "type": "prismatic", "offset": [0, 0, 0], "axis": [0.6191, -0.0871, -0.7804], "limits": [-79.9, 79.9]},
            {"name": "e", "type": "revolute", "offset": [-3.515, -0.1175, 4.3815], "axis": [-0.0373, -0.6475, -0.7611], "limits": [-2.46, 2.08]}],
            "effector_offset": [0.277, 0.1086, 0.1467]}"#;
        let mut small = chain(big);
        for j in &mut small.joints {
            j.offset = j.offset.map(|v| v * 1e-3);
            if j.kind == "prismatic" {
                j.limits = j.limits.map(|v| v * 1e-3);
            }
        }
        small.effector_offset = small.effector_offset.map(|v| v * 1e-3);
        let target = [260.0, -140.0, 95.0];
        let q0 = [0.0; 5];
        let f_big = least_position_error(&chain(big), &q0, target);
        let f_small = least_position_error(&small, &q0, target.map(|v| v * 1e-3));
        assert!(f_big > 1.0, "{f_big}");
        let ratio = f_small * 1e3 / f_big;
        assert!((ratio - 1.0).abs() < 1e-6, "{f_small} vs {f_big}: {ratio}");
    }

    #[test]
    fn a_slide_and_a_hinge_stop_at_their_limits() {
        // A lift of [0, 1] under a hinge arm of 0.5: a target straight up at 3 is 3 - 1.5 away.
        let spec = chain(
            r#"{"joints": [
            {"name": "z", "type": "prismatic", "offset": [0, 0, 0], "axis": [0, 0, 1], "limits": [0, 1]},
            {"name": "r", "type": "revolute", "offset": [0, 0, 0], "axis": [0, 1, 0], "limits": [-1.5707963267948966, 0]}],
            "effector_offset": [0.5, 0, 0]}"#,
        );
        let found = least_position_error(&spec, &[0.5, 0.0], [0.0, 0.0, 3.0]);
        assert!((found - 1.5).abs() < 1e-9, "{found}");
    }
}
