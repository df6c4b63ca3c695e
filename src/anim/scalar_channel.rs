//! A scalar channel: keys with per-key interpolation, evaluated for value and
//! velocity at any time, with clamping or looping outside the key range.

use super::bezier::BezierSegment;
use super::bspline::{approximating_run, interpolating_run};
use super::key_times::{self, KeyTimes, Span};
use super::segment::Segment;
use super::tangent::{Point, catmull_rom_slope, clamped_slope};
use super::{AnimError, Extrapolation, Handle, Handles, Interpolation, ScalarKey};

/// Value and velocity of a scalar channel at one time.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ScalarSample {
    /// Value (the channel's unit: metres, radians, ...).
    pub value: f64,
    /// Time derivative of the value (unit / s). Zero where the channel is held
    /// (step segments, clamped extrapolation). At a key it is the derivative of
    /// the segment that starts there (right derivative); at the last key, of the
    /// segment that ends there.
    pub velocity: f64,
}

/// An immutable scalar animation curve built from [`ScalarKey`]s.
///
/// Building validates the keys and lowers every key interval to a self-contained
/// segment (handles resolved, splines solved), so evaluation is a binary search
/// plus a few multiplications and never allocates.
///
/// # Invariants
/// At least one key; key times finite and strictly increasing; one segment per
/// consecutive pair of keys.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalarChannel {
    keys: Vec<ScalarKey>,
    times: KeyTimes,
    segments: Vec<Segment>,
    last_value: f64,
}

/// Handle time lengths and slopes of one key once `Auto`/`Slope` are resolved.
#[derive(Debug, Clone, Copy)]
struct Resolved {
    left: Handle,
    right: Handle,
}

impl ScalarChannel {
    /// Builds a channel from its keys (in time order).
    ///
    /// # Errors
    /// [`AnimError::NoKeys`] for no keys, [`AnimError::NonFinite`] for a NaN or
    /// infinite time, value or handle, [`AnimError::KeyTimesNotIncreasing`] when
    /// a key is not strictly after the previous one, [`AnimError::BadHandle`] for
    /// an explicit handle with `dt < 0`, or `dt = 0` and `dv != 0`.
    pub fn new(keys: Vec<ScalarKey>, extrapolation: Extrapolation) -> Result<Self, AnimError> {
        let key_times = KeyTimes::new(keys.iter().map(|k| k.time).collect(), extrapolation)?;
        validate(&keys)?;
        let last_value = keys.last().map_or(0.0, |k| k.value);
        let times = key_times.times();
        let points: Vec<Point> = keys.iter().map(|k| (k.time, k.value)).collect();
        let resolved: Vec<Resolved> = (0..keys.len())
            .map(|i| resolve(&keys, &points, i))
            .collect();
        let mut segments = Vec::with_capacity(keys.len().saturating_sub(1));
        let mut i = 0;
        while i + 1 < keys.len() {
            let interp = keys[i].interpolation;
            if matches!(
                interp,
                Interpolation::BSpline | Interpolation::InterpolatingBSpline
            ) {
                // A run of segments i..j-1 (keys i..=j) with the same spline kind.
                let mut j = i + 1;
                while j + 1 < keys.len() && keys[j].interpolation == interp {
                    j += 1;
                }
                let values: Vec<f64> = keys[i..=j].iter().map(|k| k.value).collect();
                let cubics = if interp == Interpolation::BSpline {
                    approximating_run(&values)
                } else {
                    interpolating_run(&times[i..=j], &values).ok_or(AnimError::NonFinite {
                        index: i,
                        what: "spline solve",
                    })?
                };
                segments.extend(cubics.into_iter().map(Segment::Cubic));
                i = j;
                continue;
            }
            segments.push(lower(&keys, &points, &resolved, i));
            i += 1;
        }
        Ok(Self {
            keys,
            times: key_times,
            segments,
            last_value,
        })
    }

    /// A channel through `points` = `(time s, value)` with one interpolation for
    /// every segment and auto-clamped handles.
    ///
    /// # Errors
    /// As [`ScalarChannel::new`].
    pub fn from_points(
        points: &[(f64, f64)],
        interpolation: Interpolation,
        extrapolation: Extrapolation,
    ) -> Result<Self, AnimError> {
        let keys = points
            .iter()
            .map(|&(t, v)| ScalarKey::new(t, v, interpolation))
            .collect();
        Self::new(keys, extrapolation)
    }

    /// A channel holding `value` forever (one key at t = 0).
    #[must_use]
    pub fn constant(value: f64) -> Self {
        Self {
            keys: vec![ScalarKey::new(0.0, value, Interpolation::Step)],
            times: KeyTimes::single(),
            segments: Vec::new(),
            last_value: value,
        }
    }

    key_times::key_time_accessors!(ScalarKey);

    /// Value at time `t` (s).
    #[must_use]
    pub fn value(&self, t: f64) -> f64 {
        self.sample(t).value
    }

    /// Value and velocity at time `t` (s). Never allocates; never NaN for finite
    /// keys (a NaN `t` is treated as the start time).
    #[must_use]
    pub fn sample(&self, t: f64) -> ScalarSample {
        self.sample_located(self.times.locate(t))
    }

    /// Where `t` (s) falls among the keys ([`KeyTimes::locate`]): the part of [`Self::sample`]
    /// that channels with the same key times can share.
    pub(crate) fn locate(&self, t: f64) -> (Option<Span>, bool) {
        self.times.locate(t)
    }

    /// [`Self::sample`] at a time located by [`Self::locate`] on this channel or one with the
    /// same key times and extrapolation.
    pub(crate) fn sample_located(&self, located: (Option<Span>, bool)) -> ScalarSample {
        let hold = ScalarSample {
            value: self.last_value,
            velocity: 0.0,
        };
        let (Some(span), held) = located else {
            return hold;
        };
        // At the last key after a step: the held value (the step's own value is the
        // previous key's).
        if span.at_end && matches!(self.segments.last(), Some(Segment::Hold(_)) | None) {
            return hold;
        }
        let Some(segment) = self.segments.get(span.index) else {
            return hold;
        };
        let (value, velocity) = segment.eval(span.u, span.dt);
        ScalarSample {
            value,
            velocity: if held { 0.0 } else { velocity },
        }
    }
}

/// Checks the values and handles (the times are [`KeyTimes::new`]'s).
fn validate(keys: &[ScalarKey]) -> Result<(), AnimError> {
    for (index, key) in keys.iter().enumerate() {
        if !key.value.is_finite() {
            return Err(AnimError::NonFinite {
                index,
                what: "value",
            });
        }
        match key.handles {
            Handles::Slope(m) if !m.is_finite() => {
                return Err(AnimError::NonFinite {
                    index,
                    what: "handle slope",
                });
            }
            Handles::Explicit { left, right } => {
                for h in [left, right] {
                    if !(h.dt.is_finite() && h.dv.is_finite()) {
                        return Err(AnimError::NonFinite {
                            index,
                            what: "handle",
                        });
                    }
                    if h.dt < 0.0 || (h.dt == 0.0 && h.dv != 0.0) {
                        return Err(AnimError::BadHandle {
                            index,
                            dt: h.dt,
                            dv: h.dv,
                        });
                    }
                }
            }
            _ => {}
        }
    }
    Ok(())
}

/// Resolves key `i`'s handles to explicit (dt, dv) offsets.
fn resolve(keys: &[ScalarKey], points: &[Point], i: usize) -> Resolved {
    let cur = points[i];
    let prev = i.checked_sub(1).and_then(|j| points.get(j)).copied();
    let next = points.get(i + 1).copied();
    let left_dt = prev.map_or(0.0, |p| (cur.0 - p.0) / 3.0);
    let right_dt = next.map_or(0.0, |n| (n.0 - cur.0) / 3.0);
    let aligned = |m: f64| Resolved {
        left: Handle::from_slope(left_dt, m),
        right: Handle::from_slope(right_dt, m),
    };
    match keys[i].handles {
        Handles::Auto => aligned(catmull_rom_slope(prev, cur, next)),
        Handles::AutoClamped => aligned(clamped_slope(prev, cur, next)),
        Handles::Slope(m) => aligned(m),
        Handles::Explicit { left, right } => Resolved { left, right },
    }
}

/// Lowers the (non-B-spline) segment from key `i` to key `i + 1`.
fn lower(keys: &[ScalarKey], points: &[Point], resolved: &[Resolved], i: usize) -> Segment {
    let (t0, v0) = points[i];
    let (t1, v1) = points[i + 1];
    let dt = t1 - t0;
    let (out0, in1) = (resolved[i].right, resolved[i + 1].left);
    match keys[i].interpolation {
        Interpolation::Step => Segment::Hold(v0),
        Interpolation::Linear => Segment::Linear { v0, v1 },
        Interpolation::Ease(ease) => Segment::Bezier(ease.segment(v0, v1)),
        Interpolation::Hermite => Segment::hermite(v0, out0.slope(), v1, in1.slope(), dt),
        Interpolation::CatmullRom => {
            let prev = i.checked_sub(1).and_then(|j| points.get(j)).copied();
            let next = points.get(i + 2).copied();
            let m0 = catmull_rom_slope(prev, points[i], Some(points[i + 1]));
            let m1 = catmull_rom_slope(Some(points[i]), points[i + 1], next);
            Segment::hermite(v0, m0, v1, m1, dt)
        }
        Interpolation::Bezier | Interpolation::BSpline | Interpolation::InterpolatingBSpline => {
            // Shorten a handle longer than the segment, keeping its slope (so an
            // aligned key stays C1) and keeping x monotone in the curve parameter.
            let shorten = |h: Handle| {
                if h.dt > dt {
                    Handle {
                        dt,
                        dv: h.dv * dt / h.dt,
                    }
                } else {
                    h
                }
            };
            let (out0, in1) = (shorten(out0), shorten(in1));
            let (a, b) = (out0.dt / dt, in1.dt / dt);
            let third = 1.0 / 3.0;
            if (a - third).abs() < 1e-12 && (b - third).abs() < 1e-12 {
                // x(u) = u: the Bezier is exactly the Hermite cubic with these slopes.
                Segment::hermite(v0, out0.slope(), v1, in1.slope(), dt)
            } else {
                Segment::Bezier(BezierSegment {
                    x: [0.0, a, 1.0 - b, 1.0],
                    y: [v0, v0 + out0.dv, v1 - in1.dv, v1],
                })
            }
        }
    }
}
