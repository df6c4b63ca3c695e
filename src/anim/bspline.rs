//! Cubic B-splines over a run of keys: the approximating uniform B-spline and the
//! interpolating (natural) cubic spline, both lowered to per-segment cubics in the
//! segment's normalised time `u = (t - t_i) / (t_(i+1) - t_i)`.

use super::tridiagonal::solve_tridiagonal;

/// Power-basis coefficients `[c0, c1, c2, c3]` (value = `c0 + c1 u + c2 u² + c3 u³`)
/// of the uniform cubic B-spline segment with control values `p`:
/// `((1-u)³ p0 + (3u³ - 6u² + 4) p1 + (-3u³ + 3u² + 3u + 1) p2 + u³ p3) / 6`
/// (Bartels, Beatty & Barsky, *An Introduction to Splines*, ch. 4). The four
/// basis functions are non-negative and sum to 1 on `[0, 1]`: the convex hull
/// property.
#[must_use]
pub(crate) fn uniform_bspline_coefficients(p: [f64; 4]) -> [f64; 4] {
    [
        (p[0] + 4.0 * p[1] + p[2]) / 6.0,
        (p[2] - p[0]) / 2.0,
        (p[0] - 2.0 * p[1] + p[2]) / 2.0,
        (-p[0] + 3.0 * p[1] - 3.0 * p[2] + p[3]) / 6.0,
    ]
}

/// Segment cubics of the approximating uniform B-spline whose control values are
/// `values` (one segment per consecutive pair, `values.len() - 1` in all). The
/// end control values are repeated (`p_(-1) = p_0`, `p_n = p_(n-1)`), so every
/// segment's control values are key values and the curve stays in their hull.
#[must_use]
pub(crate) fn approximating_run(values: &[f64]) -> Vec<[f64; 4]> {
    let n = values.len();
    let at = |i: isize| -> f64 {
        let clamped = i.clamp(0, n as isize - 1) as usize;
        values.get(clamped).copied().unwrap_or(0.0)
    };
    (0..n.saturating_sub(1))
        .map(|i| {
            let i = i as isize;
            uniform_bspline_coefficients([at(i - 1), at(i), at(i + 1), at(i + 2)])
        })
        .collect()
}

/// Segment cubics of the natural cubic spline through `(times[i], values[i])`:
/// the interpolating cubic B-spline with knots at the key times, C2 in time, with
/// zero second derivative at both ends. Its second derivatives ("moments") `M_i`
/// solve the tridiagonal system
/// `h_(i-1) M_(i-1) + 2 (h_(i-1) + h_i) M_i + h_i M_(i+1) = 6 (s_i - s_(i-1))`
/// (`h_i` the key intervals, `s_i` the secant slopes; Burden & Faires, *Numerical
/// Analysis*, §3.5), strictly diagonally dominant. On `[t_i, t_(i+1)]`:
/// `S = (1-u) v_i + u v_(i+1) + h²/6 (((1-u)³ - (1-u)) M_i + (u³ - u) M_(i+1))`.
///
/// `None` if the lengths differ or the solve fails (it cannot for strictly
/// increasing finite times).
#[must_use]
pub(crate) fn interpolating_run(times: &[f64], values: &[f64]) -> Option<Vec<[f64; 4]>> {
    let n = values.len();
    if times.len() != n {
        return None;
    }
    let h: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    let slopes: Vec<f64> = values
        .windows(2)
        .zip(&h)
        .map(|(v, h)| (v[1] - v[0]) / h)
        .collect();
    // Interior moments M_1..M_(n-2); M_0 = M_(n-1) = 0.
    let m_inner = n.saturating_sub(2);
    let mut moments = vec![0.0; n];
    if m_inner > 0 {
        let mut a = vec![0.0; m_inner];
        let mut b = vec![0.0; m_inner];
        let mut c = vec![0.0; m_inner];
        let mut d = vec![0.0; m_inner];
        for k in 0..m_inner {
            // Row for key i = k + 1.
            let (h0, h1) = (h[k], h[k + 1]);
            a[k] = h0;
            b[k] = 2.0 * (h0 + h1);
            c[k] = h1;
            d[k] = 6.0 * (slopes[k + 1] - slopes[k]);
        }
        if !solve_tridiagonal(&a, &b, &mut c, &mut d) {
            return None;
        }
        moments[1..n - 1].copy_from_slice(&d);
    }
    Some(
        (0..n.saturating_sub(1))
            .map(|i| {
                let (m0, m1) = (moments[i], moments[i + 1]);
                let k = h[i] * h[i] / 6.0;
                [
                    values[i],
                    (values[i + 1] - values[i]) + k * (-2.0 * m0 - m1),
                    k * 3.0 * m0,
                    k * (m1 - m0),
                ]
            })
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn eval(c: &[f64; 4], u: f64) -> f64 {
        c[0] + u * (c[1] + u * (c[2] + u * c[3]))
    }

    #[test]
    fn basis_is_a_partition_of_unity() {
        for i in 0..=10 {
            let u = f64::from(i) / 10.0;
            let c = uniform_bspline_coefficients([1.0, 1.0, 1.0, 1.0]);
            assert!((eval(&c, u) - 1.0).abs() < 1e-14);
        }
    }

    #[test]
    fn approximating_run_does_not_interpolate() {
        let segs = approximating_run(&[0.0, 1.0, 0.0]);
        assert_eq!(segs.len(), 2);
        // At the middle key: (0 + 4 + 0) / 6, not 1.
        assert!((eval(&segs[1], 0.0) - 4.0 / 6.0).abs() < 1e-14);
        // Continuous between segments.
        assert!((eval(&segs[0], 1.0) - eval(&segs[1], 0.0)).abs() < 1e-14);
    }

    #[test]
    fn natural_spline_interpolates_and_is_c2() {
        let t = [0.0, 0.5, 2.0, 2.2, 3.0];
        let v = [0.0, 1.0, -1.0, 0.5, 0.0];
        let segs = interpolating_run(&t, &v).unwrap();
        for i in 0..4 {
            assert!((eval(&segs[i], 0.0) - v[i]).abs() < 1e-12);
            assert!((eval(&segs[i], 1.0) - v[i + 1]).abs() < 1e-12);
        }
        for i in 0..3 {
            let (h0, h1) = (t[i + 1] - t[i], t[i + 2] - t[i + 1]);
            let (a, b) = (&segs[i], &segs[i + 1]);
            let d_left = (a[1] + 2.0 * a[2] + 3.0 * a[3]) / h0;
            let d_right = b[1] / h1;
            assert!((d_left - d_right).abs() < 1e-10, "C1 at key {}", i + 1);
            let dd_left = (2.0 * a[2] + 6.0 * a[3]) / (h0 * h0);
            let dd_right = 2.0 * b[2] / (h1 * h1);
            assert!((dd_left - dd_right).abs() < 1e-9, "C2 at key {}", i + 1);
        }
    }

    #[test]
    fn two_keys_make_a_line() {
        let segs = interpolating_run(&[0.0, 2.0], &[1.0, 3.0]).unwrap();
        assert_eq!(segs, vec![[1.0, 2.0, 0.0, 0.0]]);
    }
}
