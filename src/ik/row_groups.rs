//! [`RowGroups`]: the sparsity of a stacked Jacobian by groups of three rows, and the normal
//! matrix `J Jᵀ` summed over it ([`RowGroups::normal_upper`]).
//!
//! A goal's rows are one or two groups of three (position, then orientation), and a DOF's
//! column is non-zero only in the groups of the goals it moves (a DOF moves only the goals
//! below it on the tree), and in a goal's orientation group only when it turns. So the
//! `3 x 3` block `(g, h)` of `J Jᵀ` is a sum over the DOF that move both groups alone:
//! `Σ_{d ∈ D(g) ∩ D(h)} J_g(d) J_h(d)ᵀ`, the list `D(g) ∩ D(h)` compiled once with the
//! problem (only the blocks `g <= h`: the Cholesky factor reads the upper triangle) (a sparse outer-product sum: George & Liu, *Computer Solution of Large Sparse
//! Positive Definite Systems*, 1981, §2.1). On the whole-body stack (four pose goals on a
//! humanoid, `benches/data/ik_whole_body.json`) a leg's DOF meets three of the 36 blocks and
//! the hips' slides ten, where the row-span loop of [`normal_matrix`](super::linalg::normal_matrix)
//! summed each column's whole span.

/// The groups of three rows of a stacked Jacobian and, for every pair of groups `g <= h`, the
/// DOF whose columns may be non-zero in both (ascending). Built once per compiled problem.
///
/// # Invariants
/// `rows = 3 × groups`; every column's non-zero rows lie in the groups listed for it (a
/// superset is fine: a listed column with zeros there adds only zero products, as do the
/// zeroed columns of locked DOF).
#[derive(Debug, Clone, Default)]
pub(crate) struct RowGroups {
    rows: usize,
    groups: usize,
    /// `(first, end)` into `dofs` per pair, in the order `(0,0), (0,1), .., (0,G-1), (1,1), ..`.
    pairs: Vec<(u32, u32)>,
    /// The pairs' DOF `d` (ascending).
    dofs: Vec<u32>,
    /// `(first, end)` into `col_groups` per DOF: the groups its column may be non-zero in.
    cols: Vec<(u32, u32)>,
    col_groups: Vec<u32>,
}

/// The bit set of the DOF `d < n` for which `f(d)`, 64 to a word (bit `d % 64` of word
/// `d / 64`).
pub(crate) fn dof_bits(n: usize, f: impl Fn(usize) -> bool) -> Vec<u64> {
    let mut bits = vec![0u64; n.div_ceil(64)];
    for d in (0..n).filter(|&d| f(d)) {
        bits[d / 64] |= 1 << (d % 64);
    }
    bits
}

impl RowGroups {
    /// The groups of a stack of `rows` rows (a multiple of 3) whose group `g` is moved by the
    /// DOF of the bit set `moved[g]` ([`dof_bits`]; a missing or short set moves none).
    pub(crate) fn new(rows: usize, moved: &[Vec<u64>]) -> Self {
        let groups = rows / 3;
        let none = Vec::new();
        let set = |g: usize| moved.get(g).unwrap_or(&none);
        // A pair's DOF are the set bits of the intersection of its groups' sets.
        let both = |g: usize, h: usize| set(g).iter().zip(set(h)).map(|(x, y)| x & y);
        let count: u32 = (0..groups)
            .flat_map(|g| (g..groups).map(move |h| (g, h)))
            .map(|(g, h)| both(g, h).map(u64::count_ones).sum::<u32>())
            .sum();
        let mut pairs = Vec::with_capacity(groups * (groups + 1) / 2);
        let mut dofs = Vec::with_capacity(count as usize);
        for g in 0..groups {
            for h in g..groups {
                let first = dofs.len();
                for (w, mut bits) in both(g, h).enumerate() {
                    while bits != 0 {
                        dofs.push(to_u32(64 * w + bits.trailing_zeros() as usize));
                        bits &= bits - 1;
                    }
                }
                pairs.push((to_u32(first), to_u32(dofs.len())));
            }
        }
        // Per DOF, its groups (ascending): a counting sort of the groups' set bits by DOF.
        let n = (0..groups).map(|g| 64 * set(g).len()).max().unwrap_or(0);
        let bits_of = |g: usize| {
            set(g).iter().enumerate().flat_map(|(w, &word)| {
                let mut bits = word;
                std::iter::from_fn(move || {
                    (bits != 0).then(|| {
                        let d = 64 * w + bits.trailing_zeros() as usize;
                        bits &= bits - 1;
                        d
                    })
                })
            })
        };
        let mut ends = vec![0u32; n];
        for d in (0..groups).flat_map(bits_of) {
            ends[d] += 1;
        }
        let mut total = 0;
        for e in &mut ends {
            total += *e;
            *e = total;
        }
        let mut col_groups = vec![0u32; total as usize];
        let mut next: Vec<u32> = (0..n)
            .map(|d| if d == 0 { 0 } else { ends[d - 1] })
            .collect();
        let cols = next.iter().zip(&ends).map(|(a, b)| (*a, *b)).collect();
        for g in 0..groups {
            for d in bits_of(g) {
                col_groups[next[d] as usize] = to_u32(g);
                next[d] += 1;
            }
        }
        Self {
            rows: if rows.is_multiple_of(3) { rows } else { 0 },
            groups,
            pairs,
            dofs,
            cols,
            col_groups,
        }
    }

    /// `out = Jᵀ y` (length `n`, one entry per column of the column-major `m x n` `jac`),
    /// summing each column's groups only: the same non-zero products in the same (row)
    /// order as [`jt_times`](super::linalg::jt_times), so every non-zero entry is bit for
    /// bit its; an entry whose products are all zero may differ in the sign of its zero.
    /// Returns `false` (and writes nothing) when the groups do not cover `m` rows or the
    /// lengths do not fit.
    pub(crate) fn jt_times(&self, jac: &[f64], m: usize, y: &[f64], out: &mut [f64]) -> bool {
        self.covers(m) && self.jt_into(jac, m, y, out, None)
    }

    /// [`jt_times`](Self::jt_times) for the `m`-row stack of the groups' rows and one dense
    /// border row below them (the balance row of `ik/priority/balance_rows.rs`): each
    /// column's groups, then the border's product, the sums of the span loop it replaces
    /// (the same non-zero products in the same row order). Returns `false` (and writes
    /// nothing) when the groups do not cover `m - 1` rows or the lengths do not fit.
    pub(crate) fn jt_times_bordered(
        &self,
        jac: &[f64],
        m: usize,
        y: &[f64],
        out: &mut [f64],
    ) -> bool {
        self.covers(m.wrapping_sub(1)) && self.jt_into(jac, m, y, out, Some(m - 1))
    }

    /// `out = Jᵀ y` for the column-major Jacobian of `stride` rows per column, over the
    /// groups and then the `border` row.
    fn jt_into(
        &self,
        jac: &[f64],
        stride: usize,
        y: &[f64],
        out: &mut [f64],
        border: Option<usize>,
    ) -> bool {
        let n = out.len();
        if jac.len() < stride * n || y.len() < stride || self.cols.len() < n {
            return false;
        }
        let (ys, _) = y[..self.rows].as_chunks::<3>();
        for (d, (o, &(first, end))) in out.iter_mut().zip(&self.cols).enumerate() {
            let col = &jac[d * stride..(d + 1) * stride];
            let (rows, _) = col[..self.rows].as_chunks::<3>();
            let groups = self
                .col_groups
                .get(first as usize..end as usize)
                .unwrap_or(&[]);
            let mut s = -0.0;
            for &g in groups {
                let g = g as usize;
                let (Some(a), Some(b)) = (rows.get(g), ys.get(g)) else {
                    continue;
                };
                for (a, b) in a.iter().zip(b) {
                    s += a * b;
                }
            }
            *o = match border {
                Some(last) => s + col[last] * y[last],
                None => s,
            };
        }
        true
    }

    /// Whether the groups describe an `m`-row stack.
    pub(crate) fn covers(&self, m: usize) -> bool {
        m > 0 && self.rows == m
    }

    /// The upper triangle of `mat = J Jᵀ` (row-major `m x m`: the blocks on and right of the
    /// diagonal blocks, every entry of them written; the entries left of the diagonal blocks
    /// are left as they are, [`cholesky_upper_from`](super::linalg::cholesky_upper_from) does not read
    /// them) for the column-major `m x n` Jacobian `jac` of the stack
    /// [`covers`](Self::covers) accepts. Each entry sums the same products in the same
    /// (column) order as [`normal_matrix`](super::linalg::normal_matrix), which adds only
    /// zeros besides (to a sum that is never `-0`), so the result is bit for bit its (test).
    /// Returns `false` (and writes nothing) when the groups do not cover `m` rows or a buffer
    /// is short.
    #[cfg(test)]
    pub(crate) fn normal_upper(&self, jac: &[f64], m: usize, mat: &mut [f64]) -> bool {
        self.covers(m) && self.normal_into(jac, m, mat, None, None)
    }

    /// [`normal_upper`](Self::normal_upper) for the `m`-row stack of the groups' rows and one
    /// dense border row below them (the balance row, non-zero in nearly every column): the
    /// groups' blocks as there, the border's column `J Jᵀ_b` from each group's own DOF
    /// (the pair `(g, g)`) and its diagonal `J_b J_bᵀ` over every column, in column order:
    /// bit for bit [`normal_matrix_bordered`](super::linalg::normal_matrix_bordered)'s upper
    /// triangle (test), without its zero-fill and mirror. Returns `false` (and writes
    /// nothing) when the groups do not cover `m - 1` rows or a buffer is short.
    #[cfg(test)]
    pub(crate) fn normal_upper_bordered(&self, jac: &[f64], m: usize, mat: &mut [f64]) -> bool {
        self.covers(m.wrapping_sub(1)) && self.normal_into(jac, m, mat, Some(m - 1), None)
    }

    /// Marks in `out` (one flag per pair, in [`Self::pairs`]'s order) the pairs whose sums
    /// read a column `d` with `changed[d]`: the pairs `(g, h)` of two of its groups.
    fn mark_pairs(&self, changed: &[bool], out: &mut Vec<bool>) {
        out.clear();
        out.resize(self.pairs.len(), false);
        let big = self.groups;
        for (&(first, end), _) in self.cols.iter().zip(changed).filter(|(_, c)| **c) {
            let groups = self
                .col_groups
                .get(first as usize..end as usize)
                .unwrap_or(&[]);
            for (i, &g) in groups.iter().enumerate() {
                let g = g as usize;
                // Row `g` of the pairs starts after the `big - k` pairs of each row `k < g`.
                let row = g * (2 * big + 1 - g) / 2;
                for &h in &groups[i..] {
                    if let Some(flag) = out.get_mut(row + h as usize - g) {
                        *flag = true;
                    }
                }
            }
        }
    }

    /// The group of the first pair flagged in `pairs` ([`mark_pairs`](Self::mark_pairs)'s
    /// order), the group count when none is.
    fn first_marked_group(&self, pairs: &[bool]) -> usize {
        let Some(k) = pairs.iter().position(|&p| p) else {
            return self.groups;
        };
        let big = self.groups;
        // Row `g` of the pairs holds `big - g` of them.
        let (mut g, mut start) = (0, 0);
        while g < big && start + (big - g) <= k {
            start += big - g;
            g += 1;
        }
        g
    }

    /// The upper triangle of `J Jᵀ` into the row-major `stride x stride` `mat`, for the
    /// column-major Jacobian of `stride` rows per column: the groups' blocks, and with a
    /// `border` row its column and diagonal.
    fn normal_into(
        &self,
        jac: &[f64],
        stride: usize,
        mat: &mut [f64],
        border: Option<usize>,
        only: Option<&[bool]>,
    ) -> bool {
        let m = stride;
        if mat.len() < m * m || !jac.len().is_multiple_of(m) {
            return false;
        }
        // Column `d`'s group `g`: its three rows.
        let block = |d: usize, g: usize| -> Option<&[f64; 3]> {
            jac.get(d * m + 3 * g..d * m + 3 * g + 3)
                .and_then(|s| s.try_into().ok())
        };
        let mut pair = self.pairs.iter().enumerate();
        for (g, strip) in mat.chunks_exact_mut(3 * m).take(self.groups).enumerate() {
            // The three rows of group `g`, each as blocks of three columns.
            let (r0, rest) = strip.split_at_mut(m);
            let (r1, r2) = rest.split_at_mut(m);
            let mut out = [r0, r1, r2];
            for h in g..self.groups {
                let Some((k, &(first, end))) = pair.next() else {
                    return false;
                };
                // A pair none of whose columns changed keeps the sums already in `mat`.
                if only.is_some_and(|o| !o.get(k).copied().unwrap_or(true)) {
                    continue;
                }
                let dofs = self.dofs.get(first as usize..end as usize).unwrap_or(&[]);
                let mut acc = [[0.0f64; 3]; 3];
                // On the diagonal pair (the group's own DOF), the border's column too.
                let mut side = [0.0f64; 3];
                let last = border.filter(|_| h == g);
                for &d in dofs {
                    let d = d as usize;
                    let (Some(a), Some(b)) = (block(d, g), block(d, h)) else {
                        continue;
                    };
                    for (row, x) in acc.iter_mut().zip(a) {
                        for (out, y) in row.iter_mut().zip(b) {
                            *out += x * y;
                        }
                    }
                    if let Some(last) = last {
                        let z = jac[d * m + last];
                        for (s, x) in side.iter_mut().zip(a) {
                            *s += x * z;
                        }
                    }
                }
                for (row, sums) in out.iter_mut().zip(acc) {
                    if let Some(entries) = row.get_mut(3 * h..3 * h + 3) {
                        entries.copy_from_slice(&sums);
                    }
                }
                if let Some(last) = last {
                    for (row, s) in out.iter_mut().zip(side) {
                        row[last] = s;
                    }
                }
            }
        }
        if let Some(last) = border {
            mat[last * m + last] = jac
                .chunks_exact(m)
                .fold(0.0, |s, col| s + col[last] * col[last]);
        }
        true
    }
}

/// The upper triangle of the last `J Jᵀ` summed by the row groups, kept for the active
/// set's second and third solves of one iteration ([`JacobianStep`](super::iterate)): a DOF
/// locked at its limit (its column zeroed) or a free joint with a swing-twist normal taken
/// out changes only the columns of those DOF, so only the pairs of groups that such a
/// column meets are summed again ([`RowGroups::mark_pairs`]); every other pair's sum reads
/// the same columns as before and is the same number. On `humanoid_4goals` a third of the
/// solves are such re-solves, and a limb's DOF meets three of the 36 pairs.
///
/// # Invariants
/// While `valid`, `a` holds the sums of the Jacobian as it was then, except in the columns
/// marked in `changed` ([`column_changed`](Self::column_changed)); anything else that writes
/// the Jacobian calls [`invalidate`](Self::invalidate).
#[derive(Debug, Clone, Default)]
pub(crate) struct NormalCache {
    /// The sums, row-major `m x m` (the upper triangle; the rest unread).
    a: Vec<f64>,
    m: usize,
    valid: bool,
    /// Per column: changed since the last sum.
    changed: Vec<bool>,
    /// Per column: zeroed (a locked DOF's) since the Jacobian was built.
    zeroed: Vec<bool>,
    /// Per pair: summed again by the next re-solve.
    pairs: Vec<bool>,
    /// The damping `δ` (its bits) whose factor of `a + δ I` the solve's matrix holds
    /// ([`keep_factor`](Self::keep_factor)), while `valid`: a re-solve with the same `δ`
    /// factors only the rows from the first one a changed pair meets.
    factor: Option<u64>,
    /// The `δ` of the last fill, the factor's once the solve succeeds.
    pending: Option<u64>,
}

impl NormalCache {
    /// The Jacobian was rebuilt: the next sum is a full one, and no column is zeroed yet.
    pub(crate) fn invalidate(&mut self) {
        self.valid = false;
        self.factor = None;
        self.zeroed.fill(false);
    }

    /// The last fill's matrix was factored (damped by the `δ` it was given): a re-solve with
    /// the same `δ` keeps the factor's rows above the first changed one
    /// ([`normal_upper_from`](Self::normal_upper_from)).
    pub(crate) fn keep_factor(&mut self) {
        if self.valid {
            self.factor = self.pending.take();
        }
    }

    /// Column `d` of the Jacobian changed since the last sum.
    pub(crate) fn column_changed(&mut self, d: usize) {
        if self.valid {
            if self.changed.len() <= d {
                self.changed.resize(d + 1, false);
            }
            self.changed[d] = true;
        }
    }

    /// Column `d` is to be zeroed: returns `false` when it already was since the Jacobian
    /// was built (it is still zero: nothing writes a zeroed column but the projection of
    /// a free joint's columns, which keeps it zero), else marks it zeroed and changed.
    pub(crate) fn zero_column(&mut self, d: usize) -> bool {
        if self.zeroed.len() <= d {
            self.zeroed.resize(d + 1, false);
        }
        if self.zeroed[d] {
            return false;
        }
        self.zeroed[d] = true;
        self.column_changed(d);
        true
    }

    /// [`RowGroups::normal_upper`] (or with the `bordered` row below the groups'
    /// [`RowGroups::normal_upper_bordered`]) into `mat`, summing again only the pairs that a
    /// changed column meets when the last sum is still valid; the same numbers bit for bit
    /// (test). Returns `false` (and forgets the sum) when the groups refuse the stack.
    #[cfg(test)]
    pub(crate) fn normal_upper(
        &mut self,
        groups: &RowGroups,
        jac: &[f64],
        m: usize,
        mat: &mut [f64],
        bordered: bool,
    ) -> bool {
        self.normal_upper_from(groups, jac, m, mat, (bordered, f64::NAN))
            .is_some()
    }

    /// [`normal_upper`](Self::normal_upper) for the solve damped by `delta`
    /// ([`damped_normal_solve`](super::linalg::damped_normal_solve)'s `fill`): returns the
    /// first row written (`None` when the groups refuse the stack). A re-solve whose last
    /// factor ([`keep_factor`](Self::keep_factor)) had the same `delta` writes only the rows
    /// from the first group that a changed pair meets (the border row, the last, always:
    /// its diagonal reads every column); the rows above still hold that factor, which is
    /// the new one's there.
    pub(crate) fn normal_upper_from(
        &mut self,
        groups: &RowGroups,
        jac: &[f64],
        m: usize,
        mat: &mut [f64],
        (bordered, delta): (bool, f64),
    ) -> Option<usize> {
        // `mat` is written now: its factor is gone unless kept below.
        let factor = self.factor.take();
        let size = m * m;
        let (border, covered) = if bordered {
            (Some(m.wrapping_sub(1)), groups.covers(m.wrapping_sub(1)))
        } else {
            (None, groups.covers(m))
        };
        if !covered || mat.len() < size {
            self.valid = false;
            return None;
        }
        let reuse = self.valid && self.m == m && self.a.len() == size;
        let (ok, from) = if reuse {
            groups.mark_pairs(&self.changed, &mut self.pairs);
            let ok = groups.normal_into(jac, m, &mut self.a, border, Some(&self.pairs));
            // Pairs run group by group (`(g, g..)`): the first marked one's group `g`.
            let first = groups.first_marked_group(&self.pairs);
            let from = match border {
                Some(last) => (3 * first).min(last),
                None => (3 * first).min(m),
            };
            (
                ok,
                if factor == Some(delta.to_bits()) {
                    from
                } else {
                    0
                },
            )
        } else {
            self.a.resize(size, 0.0);
            (groups.normal_into(jac, m, &mut self.a, border, None), 0)
        };
        self.valid = ok;
        if !ok {
            return None;
        }
        mat[from * m..size].copy_from_slice(&self.a[from * m..]);
        self.m = m;
        self.changed.fill(false);
        self.pending = Some(delta.to_bits());
        Some(from)
    }

    /// [`damped_normal_solve`](super::linalg::damped_normal_solve)'s `fill` for the
    /// Jacobian `jac` of `m` rows (`bordered`: its last row the balance's dense one), damped
    /// by `delta`: by `groups` when there are any and they take the stack (an active-set
    /// re-solve sums again only the pairs its changed columns meet and factors again only
    /// the rows from the first of them), else the plain product. Returns the first row
    /// written.
    pub(crate) fn fill_normal(
        &mut self,
        groups: Option<&RowGroups>,
        (jac, m): (&[f64], usize),
        mat: &mut [f64],
        (bordered, delta): (bool, f64),
    ) -> usize {
        groups
            .and_then(|g| self.normal_upper_from(g, jac, m, mat, (bordered, delta)))
            .unwrap_or_else(|| {
                super::linalg::normal_matrix(jac, m, None, mat);
                0
            })
    }
}

fn to_u32(i: usize) -> u32 {
    u32::try_from(i).unwrap_or(u32::MAX)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ik::linalg::{jt_times, normal_matrix};

    /// A tree-shaped Jacobian, 24 rows by 41 DOF (groups moved by overlapping DOF sets,
    /// some columns with zero orientation groups, exact zeros inside a moved group), with
    /// the columns of DOF 2, 7, 20 and 33 zeroed as locked when `locked`, and its groups.
    fn tree_jacobian(locked: bool) -> (usize, usize, Vec<f64>, RowGroups) {
        let (m, n) = (24, 41);
        // Group g belongs to goal g / 2; DOF d moves goal k when `moves_goal(k, d)`; the
        // orientation groups (odd g) only for "turning" DOF (d % 5 != 0).
        let moves_goal = |k: usize, d: usize| match d {
            0..6 => true,
            6..13 => k < 2,
            13..29 => k == (d - 13) / 8,
            _ => k == 2 + (d - 29) / 6,
        };
        let moves = |g: usize, d: usize| {
            moves_goal(g / 2, d) && (g.is_multiple_of(2) || !d.is_multiple_of(5))
        };
        let mut jac = vec![0.0; m * n];
        for d in 0..n {
            for r in 0..m {
                if moves(r / 3, d) && (d + r) % 11 != 4 {
                    jac[d * m + r] = ((d * 13 + r * 7) as f64 * 0.37).sin();
                }
            }
        }
        if locked {
            for d in [2, 7, 20, 33] {
                jac[d * m..(d + 1) * m].fill(0.0);
            }
        }
        let moved: Vec<Vec<u64>> = (0..m / 3).map(|g| dof_bits(n, |d| moves(g, d))).collect();
        (m, n, jac, RowGroups::new(m, &moved))
    }

    /// `got` equals `want` bit for bit where `want` is non-zero, and is zero where it is
    /// (a locked column's entry may be either zero).
    fn assert_same_or_both_zero(got: &[f64], want: &[f64]) {
        for (d, (g, w)) in got.iter().zip(want).enumerate() {
            assert!(
                g.to_bits() == w.to_bits() || (*g == 0.0 && *w == 0.0),
                "{d}"
            );
        }
    }

    /// On the tree-shaped Jacobian, free and with locked columns, the grouped products give
    /// the full loops' numbers bit for bit; another row count is refused, nothing written.
    #[test]
    fn grouped_product_equals_the_span_loop_bit_for_bit() {
        for locked in [false, true] {
            let (m, n, jac, groups) = tree_jacobian(locked);
            let mut want = vec![0.0; m * m];
            normal_matrix(&jac, m, None, &mut want);
            let mut got = vec![f64::NAN; m * m];
            assert!(groups.normal_upper(&jac, m, &mut got));
            assert_eq!(picked(&got, m), picked(&want, m), "locked {locked}");
            // Jᵀ y: the non-zero entries bit for bit, the zero ones (locked columns) zero.
            let y: Vec<f64> = (0..m).map(|r| (r as f64 * 0.83).cos()).collect();
            let (mut want, mut got) = (vec![0.0; n], vec![f64::NAN; n]);
            jt_times(&jac, m, &y, &mut want);
            assert!(groups.jt_times(&jac, m, &y, &mut got));
            assert_same_or_both_zero(&got, &want);
            let mut untouched = vec![1.0; 9];
            assert!(!groups.normal_upper(&jac[..3 * n], 3, &mut untouched));
            assert_eq!(untouched, vec![1.0; 9]);
        }
    }

    /// Under a dense border row (zeros in it, one column non-zero only there), and with
    /// the Jacobian's buffer longer than its columns (the balance stack's), the grouped
    /// products give the full loops' numbers bit for bit.
    #[test]
    fn bordered_product_equals_the_span_loop_bit_for_bit() {
        let (m, n, jac, groups) = tree_jacobian(true);
        let mb = m + 1;
        let mut bordered = vec![f64::NAN; mb * n + 7];
        for d in 0..n {
            bordered[d * mb..d * mb + m].copy_from_slice(&jac[d * m..(d + 1) * m]);
            bordered[d * mb + m] = if d % 4 == 1 {
                0.0
            } else {
                (d as f64 * 0.29).cos()
            };
        }
        bordered[7 * mb..8 * mb - 1].fill(0.0);
        let cols = &bordered[..mb * n];
        let mut want = vec![0.0; mb * mb];
        normal_matrix(cols, mb, None, &mut want);
        let mut got = vec![f64::NAN; mb * mb];
        assert!(groups.normal_upper_bordered(cols, mb, &mut got));
        assert_eq!(picked(&got, mb), picked(&want, mb));
        let y: Vec<f64> = (0..mb).map(|r| (r as f64 * 0.61).sin()).collect();
        let (mut want, mut got) = (vec![0.0; n], vec![f64::NAN; n]);
        jt_times(cols, mb, &y, &mut want);
        assert!(groups.jt_times_bordered(&bordered, mb, &y, &mut got));
        assert_same_or_both_zero(&got, &want);
        assert!(!groups.normal_upper_bordered(cols, m, &mut got));
    }

    /// The cache of an active-set re-solve: after zeroing and rewriting some columns,
    /// summing again only the pairs they meet gives the full sum bit for bit, plain and
    /// under the border; a rebuilt Jacobian sums everything.
    #[test]
    fn the_normal_cache_resums_only_the_changed_pairs() {
        let (m, n, jac, groups) = tree_jacobian(true);
        for bordered in [false, true] {
            let (rows, mut cols) = if bordered {
                (m + 1, bordered_cols(&jac, m, n))
            } else {
                (m, jac.clone())
            };
            let full = |cols: &[f64]| {
                let mut want = vec![0.0; rows * rows];
                normal_matrix(cols, rows, None, &mut want);
                want
            };
            let mut cache = NormalCache::default();
            cache.invalidate();
            let mut got = vec![f64::NAN; rows * rows];
            assert!(cache.normal_upper(&groups, &cols, rows, &mut got, bordered));
            assert_eq!(picked(&got, rows), picked(&full(&cols), rows));
            for d in [0, 9, 17, 30] {
                assert!(cache.zero_column(d));
                cols[d * rows..(d + 1) * rows].fill(0.0);
            }
            assert!(!cache.zero_column(9), "zeroed once per Jacobian");
            for r in 0..rows {
                if cols[35 * rows + r] != 0.0 {
                    cols[35 * rows + r] *= 0.5;
                }
            }
            cache.column_changed(35);
            let mut again = vec![f64::NAN; rows * rows];
            assert!(cache.normal_upper(&groups, &cols, rows, &mut again, bordered));
            assert_eq!(picked(&again, rows), picked(&full(&cols), rows));
            // Changed without being marked: the stale pairs show that only marked ones
            // were summed, until the Jacobian is rebuilt.
            cols[3 * rows] += 1.0;
            assert!(cache.normal_upper(&groups, &cols, rows, &mut again, bordered));
            assert_ne!(picked(&again, rows), picked(&full(&cols), rows));
            cache.invalidate();
            assert!(cache.zero_column(9));
            assert!(cache.normal_upper(&groups, &cols, rows, &mut again, bordered));
            assert_eq!(picked(&again, rows), picked(&full(&cols), rows));
        }
    }

    /// A re-solve with the last factor kept factors only the rows from the first group its
    /// changed columns meet, and its factor is the full one's bit for bit; another damping,
    /// or no kept factor, factors every row.
    #[test]
    fn a_kept_factor_is_refactored_from_the_first_changed_group_only() {
        use crate::ik::linalg::cholesky_upper_from;
        // Four groups; DOF 0..4 move every group, 4..8 groups 0-1, 8..12 groups 2-3.
        let (m, n) = (12, 12);
        let moves = |g: usize, d: usize| d < 4 || (d < 8) == (g < 2);
        let mut jac = vec![0.0; m * n];
        for d in 0..n {
            for r in 0..m {
                if moves(r / 3, d) {
                    jac[d * m + r] = ((d * 7 + r * 3) as f64 * 0.53).sin();
                }
            }
        }
        let moved: Vec<Vec<u64>> = (0..m / 3).map(|g| dof_bits(n, |d| moves(g, d))).collect();
        let groups = RowGroups::new(m, &moved);
        let full = |jac: &[f64], delta: f64| {
            let mut a = vec![0.0; m * m];
            normal_matrix(jac, m, None, &mut a);
            for i in 0..m {
                a[i * m + i] += delta;
            }
            assert!(cholesky_upper_from(&mut a, m, 0));
            picked(&a, m)
        };
        let solve = |cache: &mut NormalCache, jac: &[f64], mat: &mut [f64], delta: f64| {
            let from = cache
                .normal_upper_from(&groups, jac, m, mat, (false, delta))
                .unwrap();
            for i in from..m {
                mat[i * m + i] += delta;
            }
            assert!(cholesky_upper_from(mat, m, from));
            cache.keep_factor();
            from
        };
        let mut cache = NormalCache::default();
        cache.invalidate();
        let mut mat = vec![f64::NAN; m * m];
        assert_eq!(solve(&mut cache, &jac, &mut mat, 0.1), 0);
        assert_eq!(picked(&mat, m), full(&jac, 0.1));
        // DOF 9 (groups 2-3) locked: rows 6.. only.
        assert!(cache.zero_column(9));
        jac[9 * m..10 * m].fill(0.0);
        assert_eq!(solve(&mut cache, &jac, &mut mat, 0.1), 6);
        assert_eq!(picked(&mat, m), full(&jac, 0.1));
        // Another damping: every row.
        assert!(cache.zero_column(10));
        jac[10 * m..11 * m].fill(0.0);
        assert_eq!(solve(&mut cache, &jac, &mut mat, 0.2), 0);
        assert_eq!(picked(&mat, m), full(&jac, 0.2));
        // A rebuilt Jacobian: every row.
        cache.invalidate();
        assert_eq!(solve(&mut cache, &jac, &mut mat, 0.2), 0);
        assert_eq!(picked(&mat, m), full(&jac, 0.2));
    }

    /// The upper triangle's bits of the row-major `rows x rows` `v`.
    fn picked(v: &[f64], rows: usize) -> Vec<u64> {
        (0..rows)
            .flat_map(|r| (r..rows).map(move |c| v[r * rows + c].to_bits()))
            .collect()
    }

    /// `jac` (`m` rows) with a dense border row below it.
    fn bordered_cols(jac: &[f64], m: usize, n: usize) -> Vec<f64> {
        let mb = m + 1;
        let mut out = vec![0.0; mb * n];
        for d in 0..n {
            out[d * mb..d * mb + m].copy_from_slice(&jac[d * m..(d + 1) * m]);
            out[d * mb + m] = (d as f64 * 0.41).sin();
        }
        out
    }
}
