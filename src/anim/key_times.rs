//! [`KeyTimes`]: the key times of one channel and its [`Extrapolation`], shared by the scalar
//! and the rotation channels: validated once, then asked where a time falls.

use super::{AnimError, Extrapolation};

/// The key accessors every channel has (`keys`, `key_times`, `start_time`, `end_time`,
/// `duration`, `extrapolation`, `with_extrapolation`), for an `impl` block of a type whose
/// `keys` field holds keys of type `$key` and whose `times` field is a [`KeyTimes`]: one
/// copy for the scalar and the rotation channels.
macro_rules! key_time_accessors {
    ($key:ty) => {
        /// The keys, as given.
        #[must_use]
        pub fn keys(&self) -> &[$key] {
            &self.keys
        }

        /// The key times (s), strictly increasing.
        #[must_use]
        pub fn key_times(&self) -> &[f64] {
            self.times.times()
        }

        /// Time of the first key (s).
        #[must_use]
        pub fn start_time(&self) -> f64 {
            self.times.start()
        }

        /// Time of the last key (s).
        #[must_use]
        pub fn end_time(&self) -> f64 {
            self.times.end()
        }

        /// `end_time - start_time` (s); 0 for a single key.
        #[must_use]
        pub fn duration(&self) -> f64 {
            self.times.end() - self.times.start()
        }

        /// What the channel does outside its key range.
        #[must_use]
        pub fn extrapolation(&self) -> Extrapolation {
            self.times.extrapolation()
        }

        /// The same channel with another extrapolation.
        #[must_use]
        pub fn with_extrapolation(mut self, extrapolation: Extrapolation) -> Self {
            self.times.set_extrapolation(extrapolation);
            self
        }
    };
}
pub(crate) use key_time_accessors;

/// Where a time falls among the keys: in key interval `index` (`[t_index, t_index+1]`) at
/// normalised time `u ∈ [0, 1]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Span {
    /// The key interval.
    pub(crate) index: usize,
    /// `(t - t_index) / dt`, in `[0, 1]`.
    pub(crate) u: f64,
    /// The interval's duration `t_index+1 - t_index` (s, > 0).
    pub(crate) dt: f64,
    /// The time is at (or, clamped, after) the last key: `index` is the last interval and
    /// `u = 1`.
    pub(crate) at_end: bool,
}

/// Strictly increasing, finite key times (at least one) and the channel's behaviour outside
/// them.
///
/// # Invariants
/// `times` is non-empty, finite and strictly increasing.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct KeyTimes {
    times: Vec<f64>,
    extrapolation: Extrapolation,
}

/// Smallest time between two keys of a channel (s). Slopes divide by the gap: keys a
/// subnormal time apart (5e-324 s) made Catmull-Rom tangents infinite and the samples NaN.
/// A nanosecond is far below any frame time and far above rounding.
pub const MIN_KEY_GAP: f64 = 1e-9;

impl KeyTimes {
    /// Checks and keeps `times`.
    ///
    /// # Errors
    /// [`AnimError::NoKeys`], [`AnimError::NonFinite`] for a NaN or infinite time,
    /// [`AnimError::KeyTimesNotIncreasing`], [`AnimError::KeysTooClose`] (each naming the
    /// first offending key).
    pub(crate) fn new(times: Vec<f64>, extrapolation: Extrapolation) -> Result<Self, AnimError> {
        if times.is_empty() {
            return Err(AnimError::NoKeys);
        }
        let mut previous = f64::NEG_INFINITY;
        for (index, &time) in times.iter().enumerate() {
            if !time.is_finite() {
                return Err(AnimError::NonFinite {
                    index,
                    what: "time",
                });
            }
            if time <= previous {
                return Err(AnimError::KeyTimesNotIncreasing {
                    index,
                    time,
                    previous,
                });
            }
            if time - previous < MIN_KEY_GAP {
                return Err(AnimError::KeysTooClose {
                    index,
                    time,
                    previous,
                });
            }
            previous = time;
        }
        Ok(Self {
            times,
            extrapolation,
        })
    }

    /// One key at time 0, clamped.
    pub(crate) fn single() -> Self {
        Self {
            times: vec![0.0],
            extrapolation: Extrapolation::Clamp,
        }
    }

    /// The key times (s).
    pub(crate) fn times(&self) -> &[f64] {
        &self.times
    }

    /// The first key time (s).
    pub(crate) fn start(&self) -> f64 {
        self.times.first().copied().unwrap_or(0.0)
    }

    /// The last key time (s).
    pub(crate) fn end(&self) -> f64 {
        self.times.last().copied().unwrap_or(0.0)
    }

    /// Clamp or cycle.
    pub(crate) fn extrapolation(&self) -> Extrapolation {
        self.extrapolation
    }

    /// Replaces the extrapolation.
    pub(crate) fn set_extrapolation(&mut self, extrapolation: Extrapolation) {
        self.extrapolation = extrapolation;
    }

    /// Maps `t` (s) into the key range ([`Extrapolation::map_time`]) and finds its key
    /// interval: `None` for a single key. The flag says the channel is held there (its
    /// velocity is zero). A binary search: `O(log keys)`, no allocation.
    pub(crate) fn locate(&self, t: f64) -> (Option<Span>, bool) {
        let (t, held) = self.extrapolation.map_time(t, self.start(), self.end());
        let n = self.times.len();
        if n < 2 {
            return (None, held);
        }
        // Keys at or before t: at least 1, since t >= start.
        let after = self.times.partition_point(|&k| k <= t);
        let at_end = after >= n;
        let index = if at_end {
            n - 2
        } else {
            after.saturating_sub(1)
        };
        let (Some(&t0), Some(&t1)) = (self.times.get(index), self.times.get(index + 1)) else {
            return (None, held);
        };
        let dt = t1 - t0;
        let u = if at_end {
            1.0
        } else {
            ((t - t0) / dt).clamp(0.0, 1.0)
        };
        (
            Some(Span {
                index,
                u,
                dt,
                at_end,
            }),
            held,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_bad_times_naming_the_key() {
        assert_eq!(
            KeyTimes::new(vec![], Extrapolation::Clamp),
            Err(AnimError::NoKeys)
        );
        assert!(matches!(
            KeyTimes::new(vec![0.0, f64::NAN], Extrapolation::Clamp),
            Err(AnimError::NonFinite { index: 1, .. })
        ));
        assert!(matches!(
            KeyTimes::new(vec![0.0, 1.0, 1.0], Extrapolation::Clamp),
            Err(AnimError::KeyTimesNotIncreasing { index: 2, .. })
        ));
        assert!(matches!(
            KeyTimes::new(vec![0.0, 5e-324, 1.0], Extrapolation::Clamp),
            Err(AnimError::KeysTooClose { index: 1, .. })
        ));
        assert!(KeyTimes::new(vec![0.0, MIN_KEY_GAP, 1.0], Extrapolation::Clamp).is_ok());
    }

    #[test]
    fn locates_intervals_ends_and_loops() {
        let k = KeyTimes::new(vec![0.0, 1.0, 3.0], Extrapolation::Clamp).unwrap();
        let (s, held) = k.locate(2.0);
        let s = s.unwrap();
        assert_eq!(
            (s.index, s.u, s.dt, s.at_end, held),
            (1, 0.5, 2.0, false, false)
        );
        let (s, held) = k.locate(1.0);
        assert_eq!((s.unwrap().index, s.unwrap().u, held), (1, 0.0, false));
        let (s, held) = k.locate(9.0);
        assert_eq!(
            (s.unwrap().index, s.unwrap().u, s.unwrap().at_end),
            (1, 1.0, true)
        );
        assert!(held);
        let (s, held) = k.locate(-1.0);
        assert_eq!((s.unwrap().index, s.unwrap().u, held), (0, 0.0, true));
        let mut c = k.clone();
        c.set_extrapolation(Extrapolation::Cycle);
        let (s, held) = c.locate(5.0); // 5 s is 2 s into the second loop
        assert_eq!((s.unwrap().index, s.unwrap().u, held), (1, 0.5, false));
        let (s, held) = KeyTimes::single().locate(4.0);
        assert!(s.is_none() && held);
    }
}
