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
/// nonzero rows in `col_rows[d]`.
pub(super) fn normal_matrix_blocks(
    jac: &[f64],
    m: usize,
    col_rows: &[(usize, usize)],
    mat: &mut [f64],
) {
    mat[..m * m].fill(0.0);
    for (col, &(a, b)) in jac.chunks_exact(m).zip(col_rows) {
        let b = b.min(m);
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
    for r in 0..m {
        for c in 0..r {
            mat[r * m + c] = mat[c * m + r];
        }
    }
}

/// Factorises each diagonal block `[a, b)` of the symmetric positive-definite row-major
/// `m x m` matrix in place into its lower Cholesky factor (Golub & Van Loan, *Matrix
/// Computations*, §4.2, restricted to the block). Returns `false` if a pivot is not
/// positive.
pub(super) fn cholesky_blocks(mat: &mut [f64], m: usize, blocks: &[(usize, usize)]) -> bool {
    for &(a, b) in blocks {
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
    }
    true
}

/// Solves `L Lᵀ y = b` in place block by block (`y` holds `b` on entry), with `l` from
/// [`cholesky_blocks`] on the same blocks.
pub(super) fn cholesky_solve_blocks(l: &[f64], m: usize, blocks: &[(usize, usize)], y: &mut [f64]) {
    for &(a, b) in blocks {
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
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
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
        normal_matrix_blocks(&jac, m, &col_rows, &mut blocked);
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
}
