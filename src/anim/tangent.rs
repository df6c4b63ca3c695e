//! Slopes for automatic handles: Catmull-Rom and its no-overshoot clamp.

/// A key as (time s, value).
pub(crate) type Point = (f64, f64);

fn secant(a: Point, b: Point) -> f64 {
    (b.1 - a.1) / (b.0 - a.0)
}

/// The Catmull-Rom slope at `cur` (value units / s): the secant of its two
/// neighbours, `(v_next - v_prev) / (t_next - t_prev)`; one-sided at an end of
/// the channel, 0 for a lone key. Times are strictly increasing (checked by the
/// channel), so no division is by zero.
#[must_use]
pub(crate) fn catmull_rom_slope(prev: Option<Point>, cur: Point, next: Option<Point>) -> f64 {
    match (prev, next) {
        (Some(p), Some(n)) => secant(p, n),
        (None, Some(n)) => secant(cur, n),
        (Some(p), None) => secant(p, cur),
        (None, None) => 0.0,
    }
}

/// The auto-clamped slope at `cur`: 0 at the first and last key (as Blender's
/// auto-clamped handles) and at a local extremum or plateau (the neighbouring
/// secants do not share a sign); otherwise the Catmull-Rom slope limited to 3x the
/// smaller neighbouring secant, the Fritsch-Carlson bound (Fritsch & Carlson,
/// "Monotone piecewise cubic interpolation", SIAM J. Numer. Anal. 17, 1980). With
/// handles a third of the interval long, that bound keeps each Bezier control value
/// between the segment's key values, so the curve stays in the keys' range.
#[must_use]
pub(crate) fn clamped_slope(prev: Option<Point>, cur: Point, next: Option<Point>) -> f64 {
    let (Some(p), Some(n)) = (prev, next) else {
        return 0.0;
    };
    let s0 = secant(p, cur);
    let s1 = secant(cur, n);
    if s0 * s1 <= 0.0 {
        return 0.0;
    }
    let m = catmull_rom_slope(prev, cur, next);
    let bound = 3.0 * s0.abs().min(s1.abs());
    m.signum() * m.abs().min(bound)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn catmull_rom_uses_neighbours() {
        let m = catmull_rom_slope(Some((0.0, 0.0)), (1.0, 5.0), Some((2.0, 2.0)));
        assert_eq!(m, 1.0);
        assert_eq!(catmull_rom_slope(None, (0.0, 0.0), Some((2.0, 1.0))), 0.5);
        assert_eq!(catmull_rom_slope(None, (0.0, 0.0), None), 0.0);
    }

    #[test]
    fn clamped_is_flat_at_extrema_and_ends() {
        assert_eq!(
            clamped_slope(Some((0.0, 0.0)), (1.0, 5.0), Some((2.0, 2.0))),
            0.0
        );
        assert_eq!(clamped_slope(None, (0.0, 0.0), Some((1.0, 1.0))), 0.0);
        let m = clamped_slope(Some((0.0, 0.0)), (1.0, 1.0), Some((2.0, 3.0)));
        assert_eq!(m, 1.5);
        // A steep neighbour cannot push the slope past 3x the gentle secant.
        let m = clamped_slope(Some((0.0, 0.0)), (0.01, 1.0), Some((10.0, 1.1)));
        assert!(m <= 3.0 * 0.1 / 9.99 + 1e-12);
    }
}
