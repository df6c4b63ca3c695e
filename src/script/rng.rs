//! A seeded random generator for scripts (`let r = rng(42); r.range(0.1, 0.3)`): the same
//! seed gives the same rig on every machine, which tests and benchmarks need.
//!
//! SplitMix64 (Steele, Lea and Flood, "Fast splittable pseudorandom number generators",
//! OOPSLA 2014; constants as in Vigna's public-domain `splitmix64.c`). The handle is shared
//! by its copies, so a generator passed to a function keeps advancing.

use std::sync::{Arc, Mutex};

use glam::{DQuat, DVec3};
use rhai::{Array, Dynamic, Engine, INT};

use super::api_error::{RhaiResult, api};
use super::sink::lock;
use super::value::{Angle, to_angle, to_f64};

/// A SplitMix64 generator shared by its copies.
#[derive(Debug, Clone)]
pub struct ScriptRng(Arc<Mutex<u64>>);

impl ScriptRng {
    /// A generator seeded with `seed`.
    #[must_use]
    pub fn new(seed: u64) -> Self {
        Self(Arc::new(Mutex::new(seed)))
    }

    /// The next 64 random bits.
    pub fn next_u64(&self) -> u64 {
        let mut s = lock(&self.0);
        *s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = *s;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A float uniform in `[0, 1)`, from the top 53 bits.
    #[allow(clippy::cast_precision_loss)]
    pub fn next_f64(&self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// An integer uniform in `[lo, hi]` (Lemire's multiply-shift, negligible bias for the
    /// ranges scripts use).
    pub fn int(&self, lo: i64, hi: i64) -> i64 {
        let span = (hi as i128 - lo as i128 + 1) as u128;
        let r = (u128::from(self.next_u64()) * span) >> 64;
        (lo as i128 + r as i128) as i64
    }
}

/// Registers `rng(seed)` and the generator's methods.
pub(crate) fn register(engine: &mut Engine) {
    engine.register_type_with_name::<ScriptRng>("Rng");
    engine.register_fn("rng", |seed: INT| ScriptRng::new(seed as u64));
    engine.register_fn("float", |r: &mut ScriptRng| r.next_f64());
    engine.register_fn(
        "range",
        |r: &mut ScriptRng, lo: Dynamic, hi: Dynamic| -> RhaiResult<f64> {
            let (lo, hi) = (to_f64(&lo, "lo")?, to_f64(&hi, "hi")?);
            uniform(r, "range", lo, hi)
        },
    );
    engine.register_fn(
        "angle",
        |r: &mut ScriptRng, lo: Dynamic, hi: Dynamic| -> RhaiResult<Angle> {
            let (lo, hi) = (to_angle(&lo, "lo")?, to_angle(&hi, "hi")?);
            uniform(r, "angle", lo, hi).map(Angle)
        },
    );
    engine.register_fn(
        "int",
        |r: &mut ScriptRng, lo: INT, hi: INT| -> RhaiResult<INT> {
            if lo > hi {
                return api("int(lo, hi) needs lo <= hi", "swap the bounds");
            }
            Ok(r.int(lo, hi))
        },
    );
    engine.register_fn(
        "chance",
        |r: &mut ScriptRng, p: Dynamic| -> RhaiResult<bool> {
            Ok(r.next_f64() < to_f64(&p, "the probability")?)
        },
    );
    engine.register_fn(
        "pick",
        |r: &mut ScriptRng, items: Array| -> RhaiResult<Dynamic> {
            if items.is_empty() {
                return api("pick() needs a non-empty array", "give at least one item");
            }
            let i = r.int(0, items.len() as i64 - 1);
            Ok(items
                .get(usize::try_from(i).unwrap_or(0))
                .cloned()
                .unwrap_or(Dynamic::UNIT))
        },
    );
    engine.register_fn("unit_vec3", |r: &mut ScriptRng| {
        // Uniform on the sphere: z uniform in [-1, 1], longitude uniform (Archimedes).
        let z = 2.0 * r.next_f64() - 1.0;
        let phi = std::f64::consts::TAU * r.next_f64();
        let s = (1.0 - z * z).max(0.0).sqrt();
        DVec3::new(s * phi.cos(), s * phi.sin(), z)
    });
    engine.register_fn("quat", |r: &mut ScriptRng| {
        // Uniform rotation (Shoemake, "Uniform random rotations", Graphics Gems III, 1992).
        let (u1, u2, u3) = (r.next_f64(), r.next_f64(), r.next_f64());
        let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
        let (t2, t3) = (std::f64::consts::TAU * u2, std::f64::consts::TAU * u3);
        DQuat::from_xyzw(a * t2.sin(), a * t2.cos(), b * t3.sin(), b * t3.cos()).normalize()
    });
    engine.register_fn("to_string", |_: &mut ScriptRng| "rng".to_string());
}

/// A uniform number in `lo..hi` for `name(lo, hi)`; refused unless `lo <= hi`.
fn uniform(r: &mut ScriptRng, name: &str, lo: f64, hi: f64) -> RhaiResult<f64> {
    if !(lo <= hi) {
        return api(format!("{name}(lo, hi) needs lo <= hi"), "swap the bounds");
    }
    Ok(lo + (hi - lo) * r.next_f64())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix_reference_values() {
        // First outputs of splitmix64 seeded with 1234567 (Vigna's reference program).
        let r = ScriptRng::new(1_234_567);
        assert_eq!(r.next_u64(), 6_457_827_717_110_365_317);
        assert_eq!(r.next_u64(), 3_203_168_211_198_807_973);
    }

    #[test]
    fn ints_stay_in_range() {
        let r = ScriptRng::new(7);
        for _ in 0..1000 {
            let v = r.int(-3, 5);
            assert!((-3..=5).contains(&v));
        }
        assert_eq!(r.int(4, 4), 4);
    }
}
