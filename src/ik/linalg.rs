//! Small dense linear algebra for the `m x m` normal equations of the Jacobian solvers
//! (`m` = 3 or 6 per goal): an in-place Cholesky factorisation and solve on caller-owned
//! slices, so the iteration loop never allocates. Larger problems (the SVD of the
//! pseudo-inverse solvers) use nalgebra.

/// `mat = J Jᵀ` (row-major `m x m`) for the column-major `m x n` Jacobian `jac`, each column
/// scaled by `col_scale[d]` (1 for the plain product; `1/w_d` for a weighted one).
pub(crate) fn normal_matrix(jac: &[f64], m: usize, col_scale: Option<&[f64]>, mat: &mut [f64]) {
    mat[..m * m].fill(0.0);
    for (d, col) in jac.chunks_exact(m).enumerate() {
        let s = col_scale.map_or(1.0, |w| w.get(d).copied().unwrap_or(1.0));
        // The column's non-zero rows span `first..=last` (a DOF moves only the goals
        // below it: on a tree most of a column is zero), and only that span is summed.
        let Some(first) = col.iter().position(|v| *v != 0.0) else {
            continue;
        };
        let last = col.iter().rposition(|v| *v != 0.0).unwrap_or(first);
        for r in first..=last {
            let a = col[r] * s;
            if a == 0.0 {
                continue; // a goal's rows that this DOF does not move
            }
            // Slices, not indices: no bounds check per product, so the row vectorises.
            let row = &mut mat[r * m + r..=r * m + last];
            for (x, v) in row.iter_mut().zip(&col[r..=last]) {
                *x += a * v;
            }
        }
    }
    for r in 0..m {
        for c in 0..r {
            mat[r * m + c] = mat[c * m + r];
        }
    }
}

/// `y = (A + δ I)⁻¹ e` by Cholesky for the `m x m` normal matrix `A` that `fill` writes
/// into `mat` (row-major; only its upper triangle is read), the factor `Lᵀ` left in `mat`'s
/// upper triangle ([`cholesky_upper_from`]) for a later [`cholesky_solve`]. When
/// `A + δ I` has no factor (`δ = λ² = 0` at a singularity) and `retry` is given, `A` is
/// written again and damped by `retry` instead (the damped least-squares solvers' minimal
/// extra damping). Returns `false` when no factor exists.
///
/// `fill(mat, δ)` returns the first row it wrote, `r` (0 for all of `A`): the rows above
/// it must already hold the factor of `A + δ I` (an active-set re-solve whose changed
/// columns meet only rows `r..`: row `j` of `Lᵀ` reads only `A`'s row `j` and the factor's
/// rows above, so those rows are the same numbers), and only rows `r..` are damped and
/// factored ([`cholesky_upper_from`]), bit for bit the full factor.
pub(crate) fn damped_normal_solve(
    m: usize,
    (delta, retry): (f64, Option<f64>),
    mut fill: impl FnMut(&mut [f64], f64) -> usize,
    mat: &mut [f64],
    err: &[f64],
    y: &mut [f64],
) -> bool {
    let mut factor = |mat: &mut [f64], delta: f64| {
        let from = fill(mat, delta).min(m);
        for i in from..m {
            mat[i * m + i] += delta;
        }
        cholesky_upper_from(mat, m, from)
    };
    if !factor(mat, delta) && !retry.is_some_and(|delta| factor(mat, delta)) {
        return false;
    }
    y[..m].copy_from_slice(&err[..m]);
    cholesky_solve(mat, m, y);
    true
}

/// Factorises the symmetric positive-definite row-major `m x m` matrix in place into its
/// lower Cholesky factor `L` (`A = L Lᵀ`, Golub & Van Loan, *Matrix Computations*, §4.2),
/// written to the lower triangle; `A` is read from the upper triangle, which is left
/// holding `Lᵀ`. Returns `false` if a pivot is not positive (the matrix is not positive
/// definite); the matrix is then left part-way.
///
/// Row `j` of `Lᵀ` is `(A[j][c] - Σ_{k<j} Lᵀ[k][j] Lᵀ[k][c]) / l_jj` for `c >= j` (the pivot
/// `l_jj` the square root of the `c = j` entry): the rows `k` above are contiguous, so the
/// row is summed four entries at a time in registers ([`cholesky_row`]), the pivot among
/// them. Each entry receives its subtractions in ascending `k` and one division, so the
/// factor is bit for bit that of the textbook's left-looking dot products (test).
#[cfg(test)]
pub(crate) fn cholesky(mat: &mut [f64], m: usize) -> bool {
    if !cholesky_upper_from(mat, m, 0) {
        return false;
    }
    // `L` below the diagonal, the mirror of `Lᵀ`.
    for j in 1..m {
        let (above, rest) = mat.split_at_mut(j * m);
        for (x, u) in rest[..j].iter_mut().zip(above.chunks_exact(m)) {
            *x = u[j];
        }
    }
    true
}

/// [`cholesky`] without `L` below the diagonal: `Lᵀ` in the upper triangle, the lower
/// triangle scratch (what [`cholesky_solve`] needs). Returns `false` if a pivot is not
/// positive.
///
/// With `from > 0`, only rows `from..m`: the rows above already hold their part of `Lᵀ`
/// (row `j` reads `A`'s row `j` and the factor's rows above it, nothing else).
pub(crate) fn cholesky_upper_from(mat: &mut [f64], m: usize, from: usize) -> bool {
    if mat.len() < m * m {
        return false;
    }
    for j in from..m {
        let (above, rest) = mat.split_at_mut(j * m);
        if !cholesky_row(above, &mut rest[..m], m, j) {
            return false;
        }
    }
    true
}

/// Row `j` of [`cholesky`]'s `Lᵀ` into `row` (entries `j..m`), from the rows `above` (`j`
/// rows of `m`, their entries right of their diagonal already factored), in groups of
/// eight entries (the first may be four) aligned to the row's end: the first group holds
/// the pivot and up to three entries left of it, which are scratch (lanes of their own:
/// what they compute is never read). Returns `false` if the pivot is not positive.
fn cholesky_row(above: &[f64], row: &mut [f64], m: usize, j: usize) -> bool {
    // The first group reaches back at most three entries before `j`; where that is before
    // the row's start (the first rows of a matrix whose order is not a multiple of four,
    // or one narrower than four) the row is summed an entry at a time.
    let Some(first) = m.checked_sub((m - j).next_multiple_of(4)) else {
        return cholesky_row_narrow(above, row, m, j);
    };
    let ks = above.chunks_exact(m);
    let mut rest = &mut row[first..];
    let mut c = first;
    // The pivot's group: four wide when an odd number of fours is left, else eight.
    let l = if (m - first) % 8 == 4 {
        let (quad, tail) = rest.split_at_mut(4);
        rest = tail;
        let Some(l) = group::<4>(ks.clone(), quad, (j, c), None) else {
            return false;
        };
        c += 4;
        l
    } else {
        let (oct, tail) = rest.split_at_mut(8);
        rest = tail;
        let Some(l) = group::<8>(ks.clone(), oct, (j, c), None) else {
            return false;
        };
        c += 8;
        l
    };
    for oct in rest.chunks_exact_mut(8) {
        group::<8>(ks.clone(), oct, (j, c), Some(l));
        c += 8;
    }
    true
}

/// The `W` entries `c..c + W` of row `j` of `Lᵀ` (`out`, holding `A`'s entries on entry):
/// each minus its products with the rows `ks` above, summed in registers in ascending `k`,
/// then divided by the pivot `l`; without `l` the group holds the pivot, which it computes
/// (`None` when it is not positive) and returns.
#[inline(always)]
fn group<const W: usize>(
    ks: std::slice::ChunksExact<'_, f64>,
    out: &mut [f64],
    (j, c): (usize, usize),
    l: Option<f64>,
) -> Option<f64> {
    let Ok(out) = <&mut [f64; W]>::try_from(out) else {
        return None;
    };
    let mut x = *out;
    for u in ks {
        let (Some(&a), Some(v)) = (u.get(j), u.get(c..c + W)) else {
            return None;
        };
        for (x, v) in x.iter_mut().zip(v) {
            *x -= a * v;
        }
    }
    let l = match l {
        Some(l) => l,
        None => {
            let d = x[j - c];
            // Positive and finite (NaN fails both), in two comparisons.
            if !(d > 0.0 && d < f64::INFINITY) {
                return None;
            }
            d.sqrt()
        }
    };
    for (out, x) in out.iter_mut().zip(x) {
        *out = x / l;
    }
    if j >= c && j < c + W {
        out[j - c] = l;
    }
    Some(l)
}

/// [`cholesky_row`] one entry at a time (the rows whose first group would begin before the
/// row).
fn cholesky_row_narrow(above: &[f64], row: &mut [f64], m: usize, j: usize) -> bool {
    let sum = |c: usize, x: f64| above.chunks_exact(m).fold(x, |s, u| s - u[j] * u[c]);
    let d = sum(j, row[j]);
    if !(d > 0.0 && d < f64::INFINITY) {
        return false;
    }
    let l = d.sqrt();
    row[j] = l;
    for c in j + 1..m {
        row[c] = sum(c, row[c]) / l;
    }
    true
}

/// Solves `L Lᵀ y = b` in place (`y` holds `b` on entry), with `Lᵀ` in the upper triangle
/// of `l` (from [`cholesky`], [`cholesky_upper_from`] or [`damped_solve_fixed`]'s factor; the
/// lower triangle is not read). The forward pass runs by columns of `L`, the rows of `Lᵀ`
/// (contiguous): `y[k]` is final once divided, then taken off every `y[i]` below, so each
/// `y[i]` receives the products `L[i][k] y[k]` in ascending `k` and one division, as the
/// row-by-row dot products (bit for bit, test). The backward pass runs by columns of `Lᵀ`
/// likewise: `y[i]` final once divided, then taken off every `y[k]` above (the products in
/// descending index, test). Its row-by-row form (`y[i] -= Σ_{c>i} Lᵀ[i][c] y[c]` in
/// ascending `c`) is one chain of dependent subtractions per row that can only start once
/// the row below is final: about four times the latency on a 25-row stack, where the
/// column form's only chain is the divisions (`humanoid_balance`: 10 % of the time in this
/// function before, latency-bound).
pub(crate) fn cholesky_solve(l: &[f64], m: usize, y: &mut [f64]) {
    for (k, row) in l.chunks_exact(m).take(m).enumerate() {
        let Some((yk, below)) = y[k..m].split_first_mut() else {
            return;
        };
        *yk /= row[k];
        let v = *yk;
        for (x, u) in below.iter_mut().zip(&row[k + 1..]) {
            *x -= u * v;
        }
    }
    for i in (0..m).rev() {
        let Some((yi, above)) = y[..=i].split_last_mut() else {
            return;
        };
        *yi /= l[i * m + i];
        let v = *yi;
        for (x, u) in above.iter_mut().zip(l[i..].iter().step_by(m)) {
            *x -= u * v;
        }
    }
}

/// `out = Jᵀ y` (length `n`), for the column-major `m x n` `jac`.
pub(crate) fn jt_times(jac: &[f64], m: usize, y: &[f64], out: &mut [f64]) {
    for (o, col) in out.iter_mut().zip(jac.chunks_exact(m)) {
        *o = col.iter().zip(y).map(|(a, b)| a * b).sum();
    }
}

/// `out = J x` (length `m`), for the column-major `m x n` `jac`.
pub(crate) fn j_times(jac: &[f64], m: usize, x: &[f64], out: &mut [f64]) {
    out[..m].fill(0.0);
    for (col, xi) in jac.chunks_exact(m).zip(x) {
        if *xi != 0.0 {
            for r in 0..m {
                out[r] += col[r] * xi;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_solves_spd_system() {
        // A = J Jᵀ + I for a 3 x 4 J.
        let jac = [1.0, 2.0, 0.5, -1.0, 0.0, 3.0, 0.2, 0.1, -0.4, 2.0, 1.0, 1.0];
        let mut a = [0.0; 9];
        normal_matrix(&jac, 3, None, &mut a);
        for i in 0..3 {
            a[i * 3 + i] += 1.0;
        }
        let a0 = a;
        let b = [1.0, -2.0, 0.5];
        let mut y = b;
        assert!(cholesky(&mut a, 3));
        cholesky_solve(&a, 3, &mut y);
        for r in 0..3 {
            let s: f64 = (0..3).map(|c| a0[r * 3 + c] * y[c]).sum();
            assert!((s - b[r]).abs() < 1e-12);
        }
    }

    /// The grouped product and the right-looking factor give the textbook loops' numbers bit
    /// for bit, on a tree-shaped Jacobian (columns on row spans, some exact zeros inside a
    /// span, spans repeated and longer than a group) with and without column scales.
    #[test]
    fn grouped_product_and_factor_equal_the_textbook_loops_bit_for_bit() {
        let m = 15;
        let spans = [(0, 15), (0, 15), (9, 15), (0, 6), (6, 9), (9, 15), (3, 12)];
        let n = 40;
        let mut jac = vec![0.0; m * n];
        for d in 0..n {
            let (a, b) = spans[(d / 3) % spans.len()];
            for r in a..b {
                if (d + r) % 7 != 3 || r == a || r + 1 == b {
                    jac[d * m + r] = ((d * 11 + r * 5) as f64 * 0.61).sin();
                }
            }
        }
        let scales: Vec<f64> = (0..n).map(|d| 1.0 + 0.1 * d as f64).collect();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for col_scale in [None, Some(&scales[..])] {
            let mut want = vec![0.0; m * m];
            for (d, col) in jac.chunks_exact(m).enumerate() {
                let s = col_scale.map_or(1.0, |w| w[d]);
                for r in 0..m {
                    if col[r] != 0.0 {
                        for c in r..m {
                            want[r * m + c] += col[r] * s * col[c];
                        }
                    }
                }
            }
            for r in 0..m {
                for c in 0..r {
                    want[r * m + c] = want[c * m + r];
                }
            }
            let mut got = vec![0.0; m * m];
            normal_matrix(&jac, m, col_scale, &mut got);
            assert_eq!(bits(&got), bits(&want));
            for lambda2 in [1e-3, 0.0, -5.0] {
                let mut a = want.clone();
                for i in 0..m {
                    a[i * m + i] += lambda2;
                }
                let (l, ok) = textbook_cholesky(&a, m);
                assert_eq!(cholesky(&mut a, m), ok, "lambda2 {lambda2}");
                if ok {
                    let lower = |v: &[f64]| {
                        (0..m)
                            .flat_map(|i| (0..=i).map(move |j| v[i * m + j].to_bits()))
                            .collect::<Vec<_>>()
                    };
                    assert_eq!(lower(&a), lower(&l), "lambda2 {lambda2}");
                }
            }
        }
    }

    /// The lower Cholesky factor by left-looking dot products (Golub & Van Loan, Algorithm
    /// 4.2.1), in the lower triangle of a copy of `a`, and whether every pivot was positive.
    fn textbook_cholesky(a: &[f64], m: usize) -> (Vec<f64>, bool) {
        let mut l = a.to_vec();
        for j in 0..m {
            let mut d = l[j * m + j];
            for k in 0..j {
                d -= l[j * m + k] * l[j * m + k];
            }
            if !(d > 0.0) {
                return (l, false);
            }
            l[j * m + j] = d.sqrt();
            for i in j + 1..m {
                let mut s = l[i * m + j];
                for k in 0..j {
                    s -= l[i * m + k] * l[j * m + k];
                }
                l[i * m + j] = s / l[j * m + j];
            }
        }
        (l, true)
    }

    /// The grouped factor equals the textbook's left-looking dot products bit for bit on
    /// every order from 1 (narrower than a group) to 26 (rows before the first group's
    /// start, groups ending at the row's end), and fails where they fail; the solve from
    /// the upper triangle alone equals the substitutions in its order.
    #[test]
    fn grouped_factor_equals_the_textbook_on_every_order() {
        for m in 1..=26 {
            // A = B Bᵀ + shift I for a random-ish B (m x m+2); a negative shift breaks it.
            let b: Vec<f64> = (0..m * (m + 2)).map(|i| (i as f64 * 0.71).sin()).collect();
            for shift in [1e-3, -0.5] {
                let mut a = vec![0.0; m * m];
                for r in 0..m {
                    for c in 0..m {
                        let dot: f64 = (0..m + 2)
                            .map(|k| b[r * (m + 2) + k] * b[c * (m + 2) + k])
                            .sum();
                        a[r * m + c] = dot + if r == c { shift } else { 0.0 };
                    }
                }
                let (l, ok) = textbook_cholesky(&a, m);
                assert_eq!(cholesky(&mut a, m), ok, "m {m} shift {shift}");
                if ok {
                    for i in 0..m {
                        for j in 0..=i {
                            let want = l[i * m + j].to_bits();
                            assert_eq!(a[i * m + j].to_bits(), want, "m {m} L[{i}][{j}]");
                            assert_eq!(a[j * m + i].to_bits(), want, "m {m} Lt[{j}][{i}]");
                        }
                    }
                    // The forward solve by columns equals the row-by-row dot products with `L`.
                    let rhs: Vec<f64> = (0..m).map(|i| (i as f64 * 1.3).cos()).collect();
                    let mut want = rhs.clone();
                    for i in 0..m {
                        let s = (0..i).fold(want[i], |s, k| s - l[i * m + k] * want[k]);
                        want[i] = s / l[i * m + i];
                    }
                    // Backward by columns of `Lᵀ`: each `y[i]` takes the products of the
                    // final `y[k]` below it in descending `k`.
                    for i in (0..m).rev() {
                        let s = (i + 1..m)
                            .rev()
                            .fold(want[i], |s, k| s - l[k * m + i] * want[k]);
                        want[i] = s / l[i * m + i];
                    }
                    // From the upper triangle alone.
                    let mut upper = a.clone();
                    for i in 0..m {
                        upper[i * m..i * m + i].fill(f64::NAN);
                    }
                    let mut got = rhs;
                    cholesky_solve(&upper, m, &mut got);
                    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                    assert_eq!(bits(&got), bits(&want), "m {m}");
                }
            }
        }
    }

    /// Without damping a rank-deficient `J Jᵀ` has no factor; the retry's damping gives one,
    /// and the answer solves the retried system.
    #[test]
    fn damped_solve_retries_with_more_damping() {
        let jac = [1.0, 1.0, 2.0, 2.0]; // 2 x 2, rank 1
        let fill = |mat: &mut [f64], _: f64| {
            normal_matrix(&jac, 2, None, mat);
            0
        };
        let (mut mat, err, mut y) = ([0.0; 4], [1.0, -1.0], [0.0; 2]);
        assert!(!damped_normal_solve(
            2,
            (0.0, None),
            fill,
            &mut mat,
            &err,
            &mut y
        ));
        assert!(damped_normal_solve(
            2,
            (0.0, Some(0.5)),
            fill,
            &mut mat,
            &err,
            &mut y
        ));
        let mut a = [0.0; 4];
        normal_matrix(&jac, 2, None, &mut a);
        for r in 0..2 {
            let s = a[r * 2] * y[0] + a[r * 2 + 1] * y[1] + 0.5 * y[r];
            assert!((s - err[r]).abs() < 1e-12, "{r}: {s}");
        }
    }

    #[test]
    fn cholesky_rejects_singular() {
        let mut a = [1.0, 1.0, 1.0, 1.0];
        assert!(!cholesky(&mut a, 2));
    }

    #[test]
    fn products_match_definitions() {
        let jac = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]; // 2 x 3, columns (1,2), (3,4), (5,6)
        let mut out = [0.0; 3];
        jt_times(&jac, 2, &[1.0, -1.0], &mut out);
        assert_eq!(out, [-1.0, -1.0, -1.0]);
        let mut y = [0.0; 2];
        j_times(&jac, 2, &[1.0, 0.0, 2.0], &mut y);
        assert_eq!(y, [11.0, 14.0]);
    }
}

/// The damped least-squares core for a fixed row count `M` (3 or 6) on stack arrays:
/// `y = (J Jᵀ + λ² I)⁻¹ e` by Cholesky, for the column-major `M x n` `jac`. With `factor`,
/// the factor is also written there (row-major `M x M`, `L` below the diagonal and `Lᵀ`
/// above, as [`cholesky`] leaves it) for a later [`cholesky_solve`] (the null-space step).
/// Returns `false` if the matrix is not positive definite.
pub(crate) fn damped_solve_fixed<const M: usize>(
    jac: &[f64],
    err: &[f64],
    lambda2: f64,
    y: &mut [f64],
    factor: Option<&mut [f64]>,
) -> bool {
    let mut a = [[0.0f64; M]; M];
    for col in jac.chunks_exact(M) {
        let Ok(c) = <&[f64; M]>::try_from(col) else {
            return false;
        };
        for r in 0..M {
            for k in 0..=r {
                a[r][k] += c[r] * c[k];
            }
        }
    }
    // Cholesky on the lower triangle, keeping the reciprocals of the pivots.
    let mut inv = [0.0f64; M];
    for j in 0..M {
        let mut d = a[j][j] + lambda2;
        for k in 0..j {
            d -= a[j][k] * a[j][k];
        }
        if !(d > 0.0) || !d.is_finite() {
            return false;
        }
        let l = d.sqrt();
        a[j][j] = l;
        inv[j] = 1.0 / l;
        for i in j + 1..M {
            let mut s = a[i][j];
            for k in 0..j {
                s -= a[i][k] * a[j][k];
            }
            a[i][j] = s * inv[j];
        }
    }
    let (Some(err), Some(y)) = (err.get(..M), y.get_mut(..M)) else {
        return false;
    };
    let mut v = [0.0f64; M];
    v.copy_from_slice(err);
    for i in 0..M {
        let mut s = v[i];
        for k in 0..i {
            s -= a[i][k] * v[k];
        }
        v[i] = s * inv[i];
    }
    for i in (0..M).rev() {
        let mut s = v[i];
        for k in i + 1..M {
            s -= a[k][i] * v[k];
        }
        v[i] = s * inv[i];
    }
    y.copy_from_slice(&v);
    if let Some(factor) = factor {
        for r in 0..M {
            for c in 0..M {
                factor[r * M + c] = if c <= r { a[r][c] } else { a[c][r] };
            }
        }
    }
    true
}

#[cfg(test)]
mod fixed_tests {
    use super::*;

    #[test]
    fn fixed_path_matches_the_general_one() {
        let jac: Vec<f64> = (0..6 * 7).map(|i| ((i as f64) * 0.37).sin()).collect();
        let err = [0.1, -0.2, 0.3, 0.05, 0.0, -0.1];
        let (mut y1, mut f1) = ([0.0; 6], [0.0; 36]);
        assert!(damped_solve_fixed::<6>(
            &jac,
            &err,
            0.01,
            &mut y1,
            Some(&mut f1)
        ));
        let mut a = [0.0; 36];
        normal_matrix(&jac, 6, None, &mut a);
        for i in 0..6 {
            a[i * 6 + i] += 0.01;
        }
        assert!(cholesky(&mut a, 6));
        let mut y2 = err;
        cholesky_solve(&a, 6, &mut y2);
        // Same algorithm, different summation order: agree to rounding of a damped 6x6.
        let assert_close = |got: &[f64; 6], want: &[f64; 6]| {
            for (g, w) in got.iter().zip(want) {
                assert!((g - w).abs() < 1e-9 * (1.0 + w.abs()), "{g} vs {w}");
            }
        };
        assert_close(&y1, &y2);
        let mut y3 = err;
        cholesky_solve(&f1, 6, &mut y3);
        assert_close(&y3, &y2);
    }
}
