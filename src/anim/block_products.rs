//! `Jᵀ y` and `J x` for a Jacobian whose columns are nonzero only in their block's rows
//! ([`super::block_cholesky`]): the products of [`crate::ik::linalg`] without the half of
//! the multiplications that only add zeros (two feet: each column has 6 of its 12 rows).
//!
//! The numbers are those of the full products bit for bit, the sign of a zero included,
//! since [`super::PositionDls`] must give the same poses (and so the same files) as before:
//! a skipped term is `(+0) · v`, a zero, and adding a zero to a nonzero sum changes nothing.
//! Only a sum that is itself zero can differ, in its sign: Rust's `f64` sum starts from
//! `-0`, so the full sum is `-0` exactly when every term is `-0`, and a skipped term
//! `(+0) · v` is `-0` exactly when `v`'s sign bit is set (IEEE 754-2019, §6.3). `J x`
//! starts from `+0`, which adding zeros never turns into `-0`: nothing to correct there.

/// A column-major `m x n` Jacobian whose column `d` is `+0` outside the rows `col_rows[d]`.
#[derive(Clone, Copy)]
pub(super) struct BlockJacobian<'a> {
    pub jac: &'a [f64],
    pub m: usize,
    pub col_rows: &'a [(usize, usize)],
}

/// `out = Jᵀ y`: as [`crate::ik::linalg::jt_times`], bit for bit.
pub(super) fn jt_times_blocks(j: BlockJacobian<'_>, y: &[f64], out: &mut [f64]) {
    let BlockJacobian { jac, m, col_rows } = j;
    let y = &y[..m.min(y.len())];
    for ((o, col), &(a, b)) in out.iter_mut().zip(jac.chunks_exact(m)).zip(col_rows) {
        let (a, b) = (a.min(y.len()), b.min(y.len()));
        let (Some(rows), Some(ys)) = (col.get(a..b), y.get(a..b)) else {
            continue;
        };
        let s = match rows.len() {
            6 => dot_fixed::<6>(rows, ys),
            3 => dot_fixed::<3>(rows, ys),
            _ => rows.iter().zip(ys).map(|(c, v)| c * v).sum(),
        };
        // The full sum adds `(+0) · v` for every other row: `+0` unless `v` is negative.
        let outside_positive = || y[..a].iter().chain(&y[b..]).any(|v| !v.is_sign_negative());
        *o = if s == 0.0 && s.is_sign_negative() && outside_positive() {
            0.0
        } else {
            s
        };
    }
}

/// `Σ c_k v_k` from `-0` in order, as `Iterator::sum` adds, for blocks of a size known at
/// compile time (a foot's two goals' 6 rows, one goal's 3): the loop unrolled, without the
/// bounds checks that made the general one cost more than the full product (callgrind).
#[inline(always)]
fn dot_fixed<const N: usize>(c: &[f64], v: &[f64]) -> f64 {
    let (Ok(c), Ok(v)) = (<&[f64; N]>::try_from(c), <&[f64; N]>::try_from(v)) else {
        return c.iter().zip(v).map(|(c, v)| c * v).sum();
    };
    let mut s = -0.0;
    for k in 0..N {
        s += c[k] * v[k];
    }
    s
}

/// `out = J x` (length `m`): as [`crate::ik::linalg::j_times`], bit for bit.
pub(super) fn j_times_blocks(j: BlockJacobian<'_>, x: &[f64], out: &mut [f64]) {
    let BlockJacobian { jac, m, col_rows } = j;
    out[..m].fill(0.0);
    for ((col, xi), &(a, b)) in jac.chunks_exact(m).zip(x).zip(col_rows) {
        if *xi != 0.0 {
            let b = b.min(m);
            let (Some(rows), Some(o)) = (col.get(a..b), out.get_mut(a..b)) else {
                continue;
            };
            if let (Ok(o), Ok(rows)) = (
                <&mut [f64; 6]>::try_from(&mut *o),
                <&[f64; 6]>::try_from(rows),
            ) {
                for k in 0..6 {
                    o[k] += rows[k] * xi;
                }
            } else {
                for (o, c) in o.iter_mut().zip(rows) {
                    *o += c * xi;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ik::linalg::{j_times, jt_times};

    /// Bit patterns, so that `-0` and `+0` differ.
    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    /// Random-looking blocks with exact zeros, zero columns and signed-zero inputs: the
    /// blocked products equal the full ones bit for bit.
    #[test]
    fn blocked_products_equal_the_full_ones_bit_for_bit() {
        let m = 12;
        let blocks = [(0, 6), (6, 12)];
        let n = 14;
        let col_rows: Vec<(usize, usize)> = (0..n).map(|d| blocks[d % 2]).collect();
        let mut jac = vec![0.0; m * n];
        for (d, &(a, b)) in col_rows.iter().enumerate() {
            // Column 3 stays zero (a locked DOF); some entries are exact zeros.
            for r in a..b {
                if d != 3 && (d + r) % 5 != 2 {
                    jac[d * m + r] = ((d * 13 + r * 7) as f64 * 0.43).sin();
                }
            }
        }
        let inputs: [Vec<f64>; 4] = [
            (0..m).map(|i| (i as f64 * 0.7).cos()).collect(),
            // Negative zeros and negatives inside, positives outside block 0.
            (0..m)
                .map(|i| if i < 6 { -0.0 } else { 1.0 + i as f64 })
                .collect(),
            vec![-0.0; m],
            (0..m)
                .map(|i| if i % 2 == 0 { -1.0 } else { 0.0 })
                .collect(),
        ];
        let blocked = BlockJacobian {
            jac: &jac,
            m,
            col_rows: &col_rows,
        };
        for y in &inputs {
            let (mut want, mut got) = (vec![7.0; n], vec![7.0; n]);
            jt_times(&jac, m, y, &mut want);
            jt_times_blocks(blocked, y, &mut got);
            assert_eq!(bits(&got), bits(&want), "Jᵀ y for {y:?}");
        }
        let xs: [Vec<f64>; 3] = [
            (0..n).map(|i| (i as f64 * 1.3).sin()).collect(),
            (0..n)
                .map(|i| if i % 3 == 0 { -0.0 } else { -2.0 })
                .collect(),
            vec![0.0; n],
        ];
        for x in &xs {
            let (mut want, mut got) = (vec![7.0; m], vec![7.0; m]);
            j_times(&jac, m, x, &mut want);
            j_times_blocks(blocked, x, &mut got);
            assert_eq!(bits(&got), bits(&want), "J x for {x:?}");
        }
    }
}
