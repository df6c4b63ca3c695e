//! `sin` and `cos` of one angle from one range reduction, inlined into the forward pass.
//!
//! Why: glibc's `sincos` is a library call that cannot be inlined and checks for every
//! special case; in the forward pass of a 7-joint arm it was 47 % of the time (perf). The
//! angles a joint takes are small (a few turns at most), so one Cody-Waite reduction by
//! `π/2` and two short polynomials give both values, as accurate as the C library.
//!
//! Source: the range reduction is fdlibm's medium case (`e_rem_pio2.c`: `π/2` split into
//! three 33-bit parts, each with its tail, a second and third step only where the first
//! cancels), and the polynomials are fdlibm's `__kernel_sin` / `__kernel_cos` (FreeBSD
//! `k_sin.c`, `k_cos.c`, Sun Microsystems 1993/2004): minimax on `[-π/4, π/4]`, error
//! below 1 ulp. The constants are fdlibm's, written as its IEEE 754 words. Above `2^19 π`
//! (where the 33-bit parts are no longer exact multiples) the standard library's `sin_cos`
//! answers.

/// `2/π`.
const INV_PIO2: f64 = std::f64::consts::FRAC_2_PI;
/// First 33 bits of `π/2`.
const PIO2_1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000);
/// `π/2 - PIO2_1`.
const PIO2_1T: f64 = f64::from_bits(0x3DD0_B461_1A62_6331);
/// Second 33 bits of `π/2`.
const PIO2_2: f64 = f64::from_bits(0x3DD0_B461_1A60_0000);
/// `π/2 - (PIO2_1 + PIO2_2)`.
const PIO2_2T: f64 = f64::from_bits(0x3BA3_198A_2E03_7073);
/// Third 33 bits of `π/2`.
const PIO2_3: f64 = f64::from_bits(0x3BA3_198A_2E00_0000);
/// `π/2 - (PIO2_1 + PIO2_2 + PIO2_3)`.
const PIO2_3T: f64 = f64::from_bits(0x397B_839A_2520_49C1);
/// `1.5 · 2^52`: adding and subtracting it rounds to the nearest integer (ties to even) for
/// magnitudes below `2^51`, without a call to `round` (which SSE2 has no instruction for).
const TO_INT: f64 = 6_755_399_441_055_744.0;
/// Magnitude below which `x · 2/π` rounds to 0 (`π/4` is 0.785398...): the kernels
/// take `x` as it is.
const SMALL: f64 = 0.785;
/// Magnitude up to which the reduction here is exact: `2^19 π` (fdlibm's medium range).
const MEDIUM: f64 = 1_647_099.0;

/// `__kernel_sin`'s coefficients `S1..S6` of `x³, x⁵, ..., x¹³`.
const S: [u64; 6] = [
    0xBFC5_5555_5555_5549,
    0x3F81_1111_1110_F8A6,
    0xBF2A_01A0_19C1_61D5,
    0x3EC7_1DE3_57B1_FE7D,
    0xBE5A_E5E6_8A2B_9CEB,
    0x3DE5_D93A_5ACF_D57C,
];
/// `__kernel_cos`'s coefficients `C1..C6` of `x⁴, x⁶, ..., x¹⁴`.
const C: [u64; 6] = [
    0x3FA5_5555_5555_554C,
    0xBF56_C16C_16C1_5177,
    0x3EFA_01A0_19CB_1590,
    0xBE92_7E4F_809C_52AD,
    0x3E21_EE9E_BDB4_B1C4,
    0xBDA8_FAE9_BE88_38D4,
];

/// `(sin x, cos x)`, within about 1 ulp of the exact values (as `f64::sin_cos`); NaN for a
/// NaN or infinite `x`.
#[inline(always)]
#[must_use]
pub fn sin_cos(x: f64) -> (f64, f64) {
    // Most joint angles: no reduction. For `|x| < SMALL` it would give `n = 0`, `hi = x`,
    // `lo = +0` exactly, so skipping it changes no bit (the test below checks it).
    if x.abs() < SMALL {
        return (kernel_sin(x, 0.0), kernel_cos(x, 0.0));
    }
    if x.abs() >= MEDIUM || x.is_nan() {
        return x.sin_cos();
    }
    let (n, hi, lo) = reduce(x);
    let (s, c) = (kernel_sin(hi, lo), kernel_cos(hi, lo));
    match n & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// `x = n π/2 + (hi + lo)` with `|hi + lo| <= π/4` (about), `lo` below an ulp of `hi`
/// (fdlibm's `__ieee754_rem_pio2`, medium case). `|x| < MEDIUM`.
#[inline(always)]
fn reduce(x: f64) -> (i64, f64, f64) {
    let f = (x * INV_PIO2 + TO_INT) - TO_INT;
    // |f| < 2^20: the conversion is exact.
    let n = f as i64;
    let mut r = x - f * PIO2_1;
    let mut w = f * PIO2_1T;
    let mut y0 = r - w;
    // Bits lost to cancellation in the first step: more than 16 calls for the second part.
    let exp = |v: f64| ((v.to_bits() >> 52) & 0x7ff) as i64;
    let ex = exp(x);
    if ex - exp(y0) > 16 {
        (r, w, y0) = refine(r, f, PIO2_2, PIO2_2T);
        if ex - exp(y0) > 49 {
            (r, w, y0) = refine(r, f, PIO2_3, PIO2_3T);
        }
    }
    let y1 = (r - y0) - w;
    (n, y0, y1)
}

/// One more step of the reduction: `r - f·part`, with what that subtraction and the next
/// part's `tail` leave (`w`), and their difference (the new head).
#[inline(always)]
fn refine(r: f64, f: f64, part: f64, tail: f64) -> (f64, f64, f64) {
    let w = f * part;
    let next = r - w;
    let w = f * tail - ((r - next) - w);
    (next, w, next - w)
}

/// `sin(x + y)` for `|x| <= π/4`, `y` a tail below an ulp of `x` (fdlibm `k_sin.c`).
#[inline(always)]
fn kernel_sin(x: f64, y: f64) -> f64 {
    let [s1, s2, s3, s4, s5, s6] = S.map(f64::from_bits);
    let z = x * x;
    let w = z * z;
    let r = s2 + z * (s3 + z * s4) + z * w * (s5 + z * s6);
    let v = z * x;
    x - ((z * (0.5 * y - v * r) - y) - v * s1)
}

/// `cos(x + y)` for `|x| <= π/4`, `y` a tail below an ulp of `x` (fdlibm `k_cos.c`).
#[inline(always)]
fn kernel_cos(x: f64, y: f64) -> f64 {
    let [c1, c2, c3, c4, c5, c6] = C.map(f64::from_bits);
    let z = x * x;
    let w = z * z;
    let r = z * (c1 + z * (c2 + z * c3)) + w * w * (c4 + z * (c5 + z * c6));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + (z * r - x * y))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Within 1e-15 of the standard library's value, relative (an exact 0 only by 0).
    fn close(got: f64, want: f64) -> bool {
        (got - want).abs() <= 1e-15 * want.abs()
    }

    fn check(x: f64) {
        let (s, c) = sin_cos(x);
        let (ws, wc) = x.sin_cos();
        assert!(close(s, ws), "sin({x:e}) = {s:e}, std {ws:e}");
        assert!(close(c, wc), "cos({x:e}) = {c:e}, std {wc:e}");
    }

    #[test]
    fn equals_std_on_a_dense_grid_of_joint_angles() {
        for i in -200_000..=200_000 {
            check(f64::from(i) * 1e-4);
        }
    }

    #[test]
    fn equals_std_near_multiples_of_a_quarter_turn() {
        // Where the reduction cancels: the second and third steps.
        for k in -4000..=4000 {
            let base = f64::from(k) * std::f64::consts::FRAC_PI_2;
            let mut x = base;
            for _ in 0..40 {
                check(x);
                x = x.next_up();
            }
            for d in [1e-9, 1e-6, 1e-3, 0.1] {
                check(base + d);
                check(base - d);
            }
        }
    }

    #[test]
    fn equals_std_for_large_tiny_and_special_angles() {
        let mut x = 1e-300;
        while x < 1e7 {
            check(x);
            check(-x);
            x *= 1.37;
        }
        for x in [0.0, -0.0, f64::MIN_POSITIVE, 1e5 + 0.3, MEDIUM, 1e300] {
            check(x);
        }
        assert_eq!(sin_cos(-0.0).0.to_bits(), (-0.0f64).to_bits());
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let (s, c) = sin_cos(x);
            assert!(s.is_nan() && c.is_nan());
        }
    }

    /// The shortcut below `SMALL` is the reduction's own answer, bit for bit.
    #[test]
    fn small_angles_skip_the_reduction_without_changing_a_bit() {
        let mut xs = vec![0.0, -0.0, SMALL.next_down(), -SMALL.next_down(), 1e-300];
        xs.extend((-7850..7850).map(|i| f64::from(i) * 1e-4 + 3.7e-6));
        for x in xs {
            let (n, hi, lo) = reduce(x);
            let want = (kernel_sin(hi, lo), kernel_cos(hi, lo));
            assert_eq!(n, 0, "{x:e}");
            let got = sin_cos(x);
            assert_eq!(got.0.to_bits(), want.0.to_bits(), "sin {x:e}");
            assert_eq!(got.1.to_bits(), want.1.to_bits(), "cos {x:e}");
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(20_000))]
        #[test]
        fn equals_std_anywhere_in_the_medium_range(x in -2e6f64..2e6) {
            check(x);
        }
    }
}
