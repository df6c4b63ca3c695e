//! The normal equations of [`super::PositionDls`] block by block: goals on limbs that share
//! no moving joint (two feet below a locked root) give a block-diagonal `J Jᵀ`, and its
//! Cholesky factor is block-diagonal too (no fill-in across blocks: George & Liu, *Computer
//! Solution of Large Sparse Positive Definite Systems*, 1981, §2.2), so each diagonal block
//! is formed, factorised and solved alone. Two 6x6 blocks cost a quarter of the 12x12
//! factorisation and half the product; the numbers are those of the full loops, which only
//! add zeros.
//!
//! Storage as in [`crate::ik::linalg`]: row-major `m x m`, column-major `m x n` Jacobian.
//! A block is a row range `[a, b)`; every column's rows outside its block are zero.

/// `mat = J Jᵀ` on the diagonal blocks (zero elsewhere): column `d` of `jac` has its
/// nonzero rows in `col_rows[d]`, one of `blocks`.
pub(super) fn normal_matrix_blocks(
    jac: &[f64],
    m: usize,
    col_rows: &[(usize, usize)],
    blocks: &[(usize, usize)],
    mat: &mut [f64],
) {
    mat[..m * m].fill(0.0);
    for (col, &(a, b)) in jac.chunks_exact(m).zip(col_rows) {
        let b = b.min(m);
        match (b.saturating_sub(a), col.get(a..b)) {
            (6, Some(x)) => add_column::<6>(mat, m, a, x),
            (3, Some(x)) => add_column::<3>(mat, m, a, x),
            _ => {
                for r in a..b {
                    let x = col[r];
                    if x == 0.0 {
                        continue; // a goal's rows that this DOF does not move
                    }
                    let row = &mut mat[r * m + r..r * m + b];
                    for (out, v) in row.iter_mut().zip(&col[r..b]) {
                        *out += x * v;
                    }
                }
            }
        }
    }
    // The lower triangle from the upper, block by block: outside the blocks both are zero.
    for &(a, b) in blocks {
        for r in a..b.min(m) {
            for c in a..r {
                mat[r * m + c] = mat[c * m + r];
            }
        }
    }
}

/// The upper triangle of `x xᵀ` added to the `N x N` block of `mat` at `(a, a)`: the general
/// loop of [`normal_matrix_blocks`] for a block of a size known at compile time (one point
/// goal's 3 rows, a foot's two goals' 6), the same products in the same order, without a
/// bounds check per entry (that loop was a third of the blocked product, callgrind).
#[inline(always)]
fn add_column<const N: usize>(mat: &mut [f64], m: usize, a: usize, x: &[f64]) {
    let Ok(x) = <&[f64; N]>::try_from(x) else {
        return;
    };
    for r in 0..N {
        let xr = x[r];
        if xr == 0.0 {
            continue; // a goal's rows that this DOF does not move
        }
        let Some(row) = mat.get_mut((a + r) * m + a..(a + r) * m + a + N) else {
            return;
        };
        for c in r..N {
            row[c] += xr * x[c];
        }
    }
}

/// Factorises each diagonal block `[a, b)` of the symmetric positive-definite row-major
/// `m x m` matrix in place into its lower Cholesky factor (Golub & Van Loan, *Matrix
/// Computations*, §4.2, restricted to the block). Returns `false` if a pivot is not
/// positive.
pub(super) fn cholesky_blocks(mat: &mut [f64], m: usize, blocks: &[(usize, usize)]) -> bool {
    for &(a, b) in blocks {
        let ok = match b.saturating_sub(a) {
            6 if b <= m => cholesky_fixed::<6>(mat, m, a),
            3 if b <= m => cholesky_fixed::<3>(mat, m, a),
            _ => cholesky_block(mat, m, a, b),
        };
        if !ok {
            return false;
        }
    }
    true
}

/// [`cholesky_blocks`] on one block `[a, b)`.
fn cholesky_block(mat: &mut [f64], m: usize, a: usize, b: usize) -> bool {
    for j in a..b {
        let row_j = &mat[j * m + a..j * m + j];
        let d = row_j.iter().fold(mat[j * m + j], |d, v| d - v * v);
        if !(d > 0.0) || !d.is_finite() {
            return false;
        }
        let l = d.sqrt();
        mat[j * m + j] = l;
        for i in j + 1..b {
            let (head, tail) = mat.split_at_mut(i * m);
            let row_j = &head[j * m + a..j * m + j];
            let s = tail[a..j]
                .iter()
                .zip(row_j)
                .fold(tail[j], |s, (x, y)| s - x * y);
            tail[j] = s / l;
        }
    }
    true
}

/// [`cholesky_block`] for an `N x N` block at `(a, a)` (`a + N <= m`), in a local copy:
/// the same operations in the same order (bit for bit, test), without the bounds checks
/// and slice splits per entry that were most of its cost (callgrind). The block's lower
/// triangle is written back, as far as it got, also when a pivot fails.
#[inline(always)]
fn cholesky_fixed<const N: usize>(mat: &mut [f64], m: usize, a: usize) -> bool {
    let mut blk = [[0.0f64; N]; N];
    for (r, row) in blk.iter_mut().enumerate() {
        let Some(src) = mat.get((a + r) * m + a..(a + r) * m + a + N) else {
            return cholesky_block(mat, m, a, a + N);
        };
        row.copy_from_slice(src);
    }
    let mut ok = true;
    'columns: for j in 0..N {
        let mut d = blk[j][j];
        for k in 0..j {
            d -= blk[j][k] * blk[j][k];
        }
        if !(d > 0.0) || !d.is_finite() {
            ok = false;
            break 'columns;
        }
        let l = d.sqrt();
        blk[j][j] = l;
        for i in j + 1..N {
            let mut s = blk[i][j];
            for k in 0..j {
                s -= blk[i][k] * blk[j][k];
            }
            blk[i][j] = s / l;
        }
    }
    for (r, row) in blk.iter().enumerate() {
        if let Some(dst) = mat.get_mut((a + r) * m + a..(a + r) * m + a + r + 1) {
            dst.copy_from_slice(&row[..=r]);
        }
    }
    ok
}

/// Solves `L Lᵀ y = b` in place block by block (`y` holds `b` on entry), with `l` from
/// [`cholesky_blocks`] on the same blocks.
pub(super) fn cholesky_solve_blocks(l: &[f64], m: usize, blocks: &[(usize, usize)], y: &mut [f64]) {
    for &(a, b) in blocks {
        match b.saturating_sub(a) {
            6 if b <= m && b <= y.len() => solve_fixed::<6>(l, m, a, y),
            3 if b <= m && b <= y.len() => solve_fixed::<3>(l, m, a, y),
            _ => solve_block(l, m, a, b, y),
        }
    }
}

/// [`cholesky_solve_blocks`] on one block `[a, b)`.
fn solve_block(l: &[f64], m: usize, a: usize, b: usize, y: &mut [f64]) {
    for i in a..b {
        let s = l[i * m + a..i * m + i]
            .iter()
            .zip(&y[a..i])
            .fold(y[i], |s, (x, v)| s - x * v);
        y[i] = s / l[i * m + i];
    }
    for i in (a..b).rev() {
        let mut s = y[i];
        for k in i + 1..b {
            s -= l[k * m + i] * y[k];
        }
        y[i] = s / l[i * m + i];
    }
}

/// [`solve_block`] for an `N x N` block at `(a, a)` (`a + N <= m`, `y.len()`), in local
/// copies: the same operations in the same order (bit for bit, test).
#[inline(always)]
fn solve_fixed<const N: usize>(l: &[f64], m: usize, a: usize, y: &mut [f64]) {
    let mut blk = [[0.0f64; N]; N];
    for (r, row) in blk.iter_mut().enumerate() {
        let Some(src) = l.get((a + r) * m + a..(a + r) * m + a + N) else {
            return solve_block(l, m, a, a + N, y);
        };
        row.copy_from_slice(src);
    }
    let Some(y) = y.get_mut(a..a + N) else {
        return;
    };
    let mut v = [0.0f64; N];
    v.copy_from_slice(y);
    for (i, row) in blk.iter().enumerate() {
        let s = row[..i]
            .iter()
            .zip(&v[..i])
            .fold(v[i], |s, (x, w)| s - x * w);
        v[i] = s / row[i];
    }
    for i in (0..N).rev() {
        let mut s = v[i];
        for k in i + 1..N {
            s -= blk[k][i] * v[k];
        }
        v[i] = s / blk[i][i];
    }
    y.copy_from_slice(&v);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ik::linalg::{cholesky, cholesky_solve, normal_matrix};

    /// A 5-row Jacobian in blocks rows 0..3 and 3..5, columns on one block each: the blocked
    /// product, factor and solve equal the full ones.
    #[test]
    fn blocks_equal_the_full_factorisation() {
        let m = 5;
        let col_rows = [(0, 3), (3, 5), (0, 3), (3, 5), (0, 3)];
        let mut jac = vec![0.0; m * col_rows.len()];
        for (d, &(a, b)) in col_rows.iter().enumerate() {
            for r in a..b {
                jac[d * m + r] = ((d * 7 + r * 3) as f64 * 0.37).sin();
            }
        }
        let (mut full, mut blocked) = (vec![0.0; m * m], vec![0.0; m * m]);
        normal_matrix(&jac, m, None, &mut full);
        normal_matrix_blocks(&jac, m, &col_rows, &[(0, 3), (3, 5)], &mut blocked);
        assert_eq!(full, blocked);
        for i in 0..m {
            full[i * m + i] += 0.1;
            blocked[i * m + i] += 0.1;
        }
        let blocks = [(0, 3), (3, 5)];
        assert!(cholesky(&mut full, m));
        assert!(cholesky_blocks(&mut blocked, m, &blocks));
        for r in 0..m {
            for c in 0..=r {
                assert!((full[r * m + c] - blocked[r * m + c]).abs() < 1e-15);
            }
        }
        let b = [1.0, -2.0, 0.5, 3.0, -0.25];
        let (mut y_full, mut y_blocked) = (b, b);
        cholesky_solve(&full, m, &mut y_full);
        cholesky_solve_blocks(&blocked, m, &blocks, &mut y_blocked);
        for (x, y) in y_full.iter().zip(&y_blocked) {
            assert!((x - y).abs() < 1e-13, "{x} vs {y}");
        }
        let mut singular = vec![0.0; m * m];
        assert!(!cholesky_blocks(&mut singular, m, &blocks));
    }

    /// The fixed-size paths (blocks of 6 and 3 rows) give the general loops' numbers bit
    /// for bit: the product, the factor (a failing pivot included) and the solve.
    #[test]
    fn fixed_size_blocks_equal_the_general_loops_bit_for_bit() {
        let m = 15;
        let blocks = [(0, 6), (6, 9), (9, 15)];
        let n = 20;
        let col_rows: Vec<(usize, usize)> = (0..n).map(|d| blocks[(d * 5) % 3]).collect();
        let mut jac = vec![0.0; m * n];
        for (d, &(a, b)) in col_rows.iter().enumerate() {
            for r in a..b {
                // Some exact zeros: rows a DOF does not move.
                if (d + r) % 7 != 3 {
                    jac[d * m + r] = ((d * 11 + r * 5) as f64 * 0.61).sin();
                }
            }
        }
        let general = |jac: &[f64], mat: &mut [f64]| {
            mat.fill(0.0);
            for (col, &(a, b)) in jac.chunks_exact(m).zip(&col_rows) {
                for r in a..b {
                    if col[r] != 0.0 {
                        for c in r..b {
                            mat[r * m + c] += col[r] * col[c];
                        }
                    }
                }
            }
            for r in 0..m {
                for c in 0..r {
                    mat[r * m + c] = mat[c * m + r];
                }
            }
        };
        let (mut want, mut got) = (vec![0.0; m * m], vec![0.0; m * m]);
        general(&jac, &mut want);
        normal_matrix_blocks(&jac, m, &col_rows, &blocks, &mut got);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&got), bits(&want));
        for lambda2 in [1e-3, 0.0, -5.0] {
            let (mut want_l, mut got_l) = (want.clone(), want.clone());
            for i in 0..m {
                want_l[i * m + i] += lambda2;
                got_l[i * m + i] += lambda2;
            }
            let ok_want = blocks
                .iter()
                .all(|&(a, b)| cholesky_block(&mut want_l, m, a, b));
            let ok_got = cholesky_blocks(&mut got_l, m, &blocks);
            assert_eq!(ok_got, ok_want, "lambda2 {lambda2}");
            if !ok_want {
                continue;
            }
            assert_eq!(bits(&got_l), bits(&want_l), "lambda2 {lambda2}");
            let rhs: Vec<f64> = (0..m).map(|i| (i as f64 * 0.9).cos()).collect();
            let (mut y_want, mut y_got) = (rhs.clone(), rhs);
            for &(a, b) in &blocks {
                solve_block(&want_l, m, a, b, &mut y_want);
            }
            cholesky_solve_blocks(&got_l, m, &blocks, &mut y_got);
            assert_eq!(bits(&y_got), bits(&y_want));
        }
    }
}
