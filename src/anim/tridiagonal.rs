//! Tridiagonal linear solve (Thomas algorithm), for interpolating splines.

/// Solves `a_i x_(i-1) + b_i x_i + c_i x_(i+1) = d_i` for `i = 0..n` in place:
/// on return `d` holds `x`. `a[0]` and `c[n-1]` are ignored; `c` is overwritten.
///
/// The Thomas algorithm without pivoting (Conte & de Boor, *Elementary Numerical
/// Analysis*, §4.6): stable for the strictly diagonally dominant systems the
/// spline code builds (`|b_i| > |a_i| + |c_i|`). Returns `false`, leaving `d`
/// unspecified, if a pivot is zero or the result is not finite.
#[must_use]
pub(crate) fn solve_tridiagonal(a: &[f64], b: &[f64], c: &mut [f64], d: &mut [f64]) -> bool {
    let n = d.len();
    if n == 0 {
        return true;
    }
    if a.len() != n || b.len() != n || c.len() != n {
        return false;
    }
    // Forward sweep: c'_i = c_i / (b_i - a_i c'_(i-1)), d'_i likewise.
    let mut prev_c = 0.0;
    let mut prev_d = 0.0;
    for i in 0..n {
        let pivot = b[i] - a[i] * prev_c;
        if pivot == 0.0 || !pivot.is_finite() {
            return false;
        }
        c[i] /= pivot;
        d[i] = (d[i] - a[i] * prev_d) / pivot;
        prev_c = c[i];
        prev_d = d[i];
    }
    // Back substitution.
    for i in (0..n.saturating_sub(1)).rev() {
        d[i] -= c[i] * d[i + 1];
    }
    d.iter().all(|x| x.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_known_system() {
        // [4 1 0; 1 4 1; 0 1 4] x = [5, 6, 5] -> x = [1, 1, 1]
        let a = [0.0, 1.0, 1.0];
        let b = [4.0, 4.0, 4.0];
        let mut c = [1.0, 1.0, 0.0];
        let mut d = [5.0, 6.0, 5.0];
        assert!(solve_tridiagonal(&a, &b, &mut c, &mut d));
        for x in d {
            assert!((x - 1.0).abs() < 1e-14);
        }
    }

    #[test]
    fn residual_is_small_for_a_random_dominant_system() {
        let n = 50;
        let a: Vec<f64> = (0..n).map(|i| ((i * 7) % 5) as f64 * 0.3).collect();
        let c0: Vec<f64> = (0..n).map(|i| ((i * 3) % 4) as f64 * 0.4).collect();
        let b: Vec<f64> = (0..n).map(|i| 4.0 + (i % 3) as f64).collect();
        let rhs: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
        let mut c = c0.clone();
        let mut x = rhs.clone();
        assert!(solve_tridiagonal(&a, &b, &mut c, &mut x));
        for i in 0..n {
            let mut r = b[i] * x[i];
            if i > 0 {
                r += a[i] * x[i - 1];
            }
            if i + 1 < n {
                r += c0[i] * x[i + 1];
            }
            assert!((r - rhs[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn zero_pivot_is_reported() {
        let mut c = [0.0];
        let mut d = [1.0];
        assert!(!solve_tridiagonal(&[0.0], &[0.0], &mut c, &mut d));
    }
}
