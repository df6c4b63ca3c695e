//! The support polygon on the ground: with +Y up (CONVENTIONS.md) the ground projection of a
//! point is its `(x, z)`; the polygon is the convex hull of the support points' projections
//! (Andrew's monotone chain, *Information Processing Letters* 9(5), 1979), a segment or a
//! point when they are fewer or collinear.

use glam::{DVec2, DVec3};

/// The ground projection `(x, z)` of a world point.
#[must_use]
pub fn ground(p: DVec3) -> DVec2 {
    DVec2::new(p.x, p.z)
}

/// The convex hull of `points`, counter-clockwise seen from above, without repeated or
/// collinear points (one point for coincident input, two for collinear input; empty for
/// none).
#[must_use]
pub fn convex_hull(points: &[DVec2]) -> Vec<DVec2> {
    let mut hull = Vec::new();
    convex_hull_in(&mut points.to_vec(), &mut hull);
    hull
}

/// [`convex_hull`] of the points `pts` into `hull`, on the caller's buffers (`pts` is left
/// sorted and filtered, `hull` replaced): the balance stack measures the hull at every
/// evaluation, and two allocations each were 1.5 % of `humanoid_balance`'s instructions.
/// The lower chain and then the upper one are built in `hull` itself, the upper popping
/// only its own points: the same points in the same order as two separate chains joined.
pub fn convex_hull_in(pts: &mut Vec<DVec2>, hull: &mut Vec<DVec2>) {
    pts.retain(|p| p.is_finite());
    pts.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    pts.dedup_by(|a, b| (*a - *b).length() < 1e-12);
    hull.clear();
    if pts.len() < 3 {
        hull.extend_from_slice(pts);
        return;
    }
    half_hull(hull, 0, pts.iter().copied());
    // The upper chain starts at the lower one's last point (the rightmost).
    let start = hull.len() - 1;
    half_hull(hull, start, pts.iter().rev().skip(1).copied());
    // Its last point is the leftmost again, the hull's first.
    hull.pop();
}

/// One half of the monotone chain onto `h`, whose points from `start` on are the chain's so
/// far: the points kept while turning left only.
fn half_hull(h: &mut Vec<DVec2>, start: usize, points: impl Iterator<Item = DVec2>) {
    for p in points {
        while let [.., a, b] = h[start..] {
            if (b - a).perp_dot(p - a) > 1e-15 {
                break;
            }
            h.pop();
        }
        h.push(p);
    }
}

/// The point of the hull `hull` (from [`convex_hull`]) closest to `p`: `p` itself when it
/// is inside.
#[must_use]
pub fn closest_point(hull: &[DVec2], p: DVec2) -> DVec2 {
    match hull {
        [] => p,
        [a] => *a,
        _ => {
            let n = hull.len();
            let inside = n >= 3
                && (0..n).all(|i| (hull[(i + 1) % n] - hull[i]).perp_dot(p - hull[i]) >= 0.0);
            if inside {
                return p;
            }
            let edges = if n == 2 { 1 } else { n };
            (0..edges)
                .map(|i| closest_on_segment(hull[i], hull[(i + 1) % n], p))
                .min_by(|a, b| {
                    (*a - p)
                        .length_squared()
                        .total_cmp(&(*b - p).length_squared())
                })
                .unwrap_or(p)
        }
    }
}

/// The distance from `p` to the hull (0 inside).
#[must_use]
pub fn distance(hull: &[DVec2], p: DVec2) -> f64 {
    (closest_point(hull, p) - p).length()
}

fn closest_on_segment(a: DVec2, b: DVec2, p: DVec2) -> DVec2 {
    let ab = b - a;
    let len2 = ab.length_squared();
    if len2 < 1e-300 {
        return a;
    }
    a + ab * ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hulls_drop_inner_and_collinear_points() {
        let sq = [
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 0.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(0.0, 1.0),
            DVec2::new(0.5, 0.5),
            DVec2::new(0.5, 0.0),
        ];
        let h = convex_hull(&sq);
        assert_eq!(h.len(), 4);
        // Counter-clockwise: every turn is to the left.
        for i in 0..4 {
            let (a, b, c) = (h[i], h[(i + 1) % 4], h[(i + 2) % 4]);
            assert!((b - a).perp_dot(c - b) > 0.0);
        }
        let line = convex_hull(&[DVec2::ZERO, DVec2::X, DVec2::X * 2.0]);
        assert_eq!(line, vec![DVec2::ZERO, DVec2::X * 2.0]);
        assert_eq!(convex_hull(&[DVec2::X, DVec2::X]), vec![DVec2::X]);
    }

    /// Buffers reused across point sets (left dirty by the last) give each set's own hull:
    /// convex, counter-clockwise, every point inside.
    #[test]
    fn hulls_on_reused_buffers_are_each_sets_own() {
        let (mut pts, mut hull) = (Vec::new(), vec![DVec2::NAN; 5]);
        for k in 0..20 {
            let set: Vec<DVec2> = (0..3 + k % 6)
                .map(|i| {
                    let t = (i * 7 + k * 13) as f64;
                    DVec2::new((t * 0.37).sin(), (t * 0.71).cos())
                })
                .collect();
            pts.clear();
            pts.extend_from_slice(&set);
            convex_hull_in(&mut pts, &mut hull);
            assert_eq!(hull, convex_hull(&set), "{k}");
            let n = hull.len();
            assert!(n >= 3, "{k}");
            for i in 0..n {
                let (a, b) = (hull[i], hull[(i + 1) % n]);
                assert!((b - a).perp_dot(hull[(i + 2) % n] - b) > 0.0, "{k}");
                assert!(
                    set.iter().all(|p| (b - a).perp_dot(*p - a) >= -1e-12),
                    "{k}"
                );
            }
        }
    }

    #[test]
    fn distances_are_zero_inside_and_to_the_nearest_edge_outside() {
        let h = convex_hull(&[
            DVec2::new(0.0, 0.0),
            DVec2::new(2.0, 0.0),
            DVec2::new(2.0, 1.0),
            DVec2::new(0.0, 1.0),
        ]);
        assert_eq!(distance(&h, DVec2::new(1.0, 0.5)), 0.0);
        assert!((distance(&h, DVec2::new(1.0, 3.0)) - 2.0).abs() < 1e-12);
        assert!((distance(&h, DVec2::new(3.0, 2.0)) - 2f64.sqrt()).abs() < 1e-12);
        // Two feet: a segment.
        let seg = convex_hull(&[DVec2::new(-0.1, 0.0), DVec2::new(0.1, 0.0)]);
        assert!((distance(&seg, DVec2::new(0.0, 0.3)) - 0.3).abs() < 1e-12);
        assert_eq!(closest_point(&[], DVec2::X), DVec2::X);
        assert_eq!(ground(DVec3::new(1.0, 2.0, 3.0)), DVec2::new(1.0, 3.0));
    }
}
