//! IK along time: a goal on one effector, held at full weight over a time range, with
//! blend-in and blend-out ramps outside it so nothing pops at the range edges.

use glam::DVec3;

use super::{AnimError, GoalSettings, ScalarChannel};
use crate::skeleton::{PointId, Skeleton};

/// Where an [`IkTrack`] wants its effector, in world space (metres).
// A clip holds a handful of tracks: the curve variant's size costs nothing worth a box.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum IkTarget {
    /// A fixed world point (metres).
    Point(DVec3),
    /// A target moving along its own curve: world x, y, z (metres) as functions of
    /// the clip's time.
    Curve {
        /// World x (m).
        x: ScalarChannel,
        /// World y (m).
        y: ScalarChannel,
        /// World z (m).
        z: ScalarChannel,
    },
    /// A pin: the effector keeps the world position it has, in the clip's
    /// interpolated pose (no IK), at the start of the range. The foot-sliding fix.
    Pin,
}

/// An IK goal over a time range `[start, end]` (s) of a clip.
///
/// # Weight over time
/// The declared range is where the goal holds: for a pin, the contact phase, where the
/// effector must not move. The weight `w(t)` is 1 over the whole of `[start, end]`, rises
/// from 0 over `[start - blend_in, start]` and falls back over `[end, end + blend_out]`
/// (smoothstep `3s² - 2s³`, C1, so velocities do not jump either), and is 0 elsewhere:
///
/// ```text
///  w
///  1 |         ___________________
///    |        /:                 :\
///    |       / :                 : \
///  0 |______/  :                 :  \______  t
///          a-t a                 b  b+t
/// ```
///
/// Inside the range the frame's goal is the target itself. On a ramp it is the effector's
/// position in the interpolated pose plus the correction the range's nearest edge `e`
/// needs, faded by the weight: `p_anim(t) + w(t) (target(e) - p_anim(e))` ([`Ramp`]), so
/// at `w = 0` the solve leaves the pose alone and at the edge it meets the target. The
/// correction, not the target, is blended (a displacement map: Bruderlin and Williams,
/// "Motion signal processing", SIGGRAPH 1995; Kovar, Schreiner and Gleicher 2002 blend
/// their footskate corrections the same way): blending toward the fixed target instead,
/// `lerp(p_anim(t), target, w(t))`, drags the foot back toward the floor point while the
/// animation already lifts it away, and the further it has gone the larger the pull, so
/// the foot lags and then snaps to its path at the ramp's end (measured on a Blender walk
/// whose stance creeps 3 cm: the knee's largest frame-to-frame step grew from 6.1 to
/// 6.6 cm). A pin's correction is zero at its start (it pins where the foot is), so its
/// blend-in changes nothing; its blend-out fades out the drift it held back. A zero blend
/// time makes that edge a hard switch. A ramp that reaches past a clamped clip's ends is cut there (those times are
/// never sampled); in a looping clip it wraps around ([`IkTrack::weight_in_loop`]).
///
/// # Invariants
/// `start <= end`, both finite; `blend_in, blend_out >= 0` and finite; `weight > 0`.
#[derive(Debug, Clone, PartialEq)]
pub struct IkTrack {
    effector: PointId,
    start: f64,
    end: f64,
    blend_in: f64,
    blend_out: f64,
    target: IkTarget,
    weight: f64,
    settings: GoalSettings,
}

impl IkTrack {
    /// A goal on `effector` over `[start, end]` (s), without blending, weight 1.
    ///
    /// # Errors
    /// [`AnimError::BadIkTrack`] for a non-finite or reversed range.
    pub fn new(
        skeleton: &Skeleton,
        effector: PointId,
        start: f64,
        end: f64,
        target: IkTarget,
    ) -> Result<Self, AnimError> {
        let track = Self {
            effector,
            start,
            end,
            blend_in: 0.0,
            blend_out: 0.0,
            target,
            weight: 1.0,
            settings: GoalSettings::default(),
        };
        track.validate(skeleton)?;
        Ok(track)
    }

    /// The same track with blend-in and blend-out times (s).
    ///
    /// # Errors
    /// [`AnimError::BadIkTrack`] if a blend is negative or not finite.
    pub fn with_blend(
        mut self,
        skeleton: &Skeleton,
        blend_in: f64,
        blend_out: f64,
    ) -> Result<Self, AnimError> {
        self.blend_in = blend_in;
        self.blend_out = blend_out;
        self.validate(skeleton)?;
        Ok(self)
    }

    /// The same track with a relative weight (> 0; non-positive or non-finite
    /// weights are ignored) for solvers that trade goals off.
    #[must_use]
    pub fn with_weight(mut self, weight: f64) -> Self {
        if weight.is_finite() && weight > 0.0 {
            self.weight = weight;
        }
        self
    }

    /// The same track with the goal's own solver, chain, tolerance and orientation.
    #[must_use]
    pub fn with_settings(mut self, settings: GoalSettings) -> Self {
        self.settings = settings;
        self
    }

    /// The goal's own solver, chain, tolerance and orientation.
    #[must_use]
    pub fn settings(&self) -> &GoalSettings {
        &self.settings
    }

    fn validate(&self, skeleton: &Skeleton) -> Result<(), AnimError> {
        let (s, e, bi, bo) = (self.start, self.end, self.blend_in, self.blend_out);
        let ok = s.is_finite()
            && e.is_finite()
            && s <= e
            && bi.is_finite()
            && bo.is_finite()
            && bi >= 0.0
            && bo >= 0.0;
        if ok {
            Ok(())
        } else {
            Err(AnimError::BadIkTrack {
                effector: point_name(skeleton, self.effector),
                start: s,
                end: e,
                blend_in: bi,
                blend_out: bo,
            })
        }
    }

    /// The effector (a joint origin or an effector point).
    #[must_use]
    pub fn effector(&self) -> PointId {
        self.effector
    }

    /// The range `[start, end]` (s).
    #[must_use]
    pub fn range(&self) -> [f64; 2] {
        [self.start, self.end]
    }

    /// Blend-in and blend-out times (s).
    #[must_use]
    pub fn blend(&self) -> (f64, f64) {
        (self.blend_in, self.blend_out)
    }

    /// Where the weight is above 0, ramps included: `[start - blend_in, end + blend_out]`
    /// (s), before any clipping or wrapping by the clip.
    #[must_use]
    pub fn support(&self) -> [f64; 2] {
        [self.start - self.blend_in, self.end + self.blend_out]
    }

    /// The target.
    #[must_use]
    pub fn target(&self) -> &IkTarget {
        &self.target
    }

    /// Whether the track is a pin.
    #[must_use]
    pub fn is_pin(&self) -> bool {
        matches!(self.target, IkTarget::Pin)
    }

    /// The relative weight.
    #[must_use]
    pub fn weight(&self) -> f64 {
        self.weight
    }

    /// Blend weight `w(t)` in `[0, 1]` (see the type's docs): 1 on `[start, end]`, the
    /// ramps outside it, 0 elsewhere.
    #[must_use]
    pub fn blend_weight(&self, t: f64) -> f64 {
        if (self.start..=self.end).contains(&t) {
            return 1.0;
        }
        let smooth = |s: f64| {
            let s = s.clamp(0.0, 1.0);
            s * s * (3.0 - 2.0 * s)
        };
        if t < self.start && self.blend_in > 0.0 {
            smooth(1.0 - (self.start - t) / self.blend_in)
        } else if t > self.end && self.blend_out > 0.0 {
            smooth(1.0 - (t - self.end) / self.blend_out)
        } else {
            0.0
        }
    }

    /// Where `t` (s) lies for this track in a clip looping with period `period` (s; not
    /// finite and positive means no loop): inside the range, on the ramp of one of its
    /// edges (with the weight [`IkTrack::weight_in_loop`] gives), or outside the support.
    #[must_use]
    pub fn ramp_in_loop(&self, t: f64, period: f64) -> Ramp {
        let looping = period.is_finite() && period > 0.0;
        let times = if looping {
            [t, t - period, t + period]
        } else {
            [t; 3]
        };
        let mut best = Ramp::Off;
        for u in times {
            let w = self.blend_weight(u);
            let here = if (self.start..=self.end).contains(&u) {
                Ramp::Inside
            } else if w <= 0.0 {
                Ramp::Off
            } else if u < self.start {
                Ramp::In(w)
            } else {
                Ramp::Out(w)
            };
            if here.weight() > best.weight() {
                best = here;
            }
        }
        best
    }

    /// The weight at time `t` (s) of a clip that loops with period `period` (s): the
    /// largest of [`IkTrack::blend_weight`] at `t` and at the same point one period
    /// earlier and later, so a ramp that runs past the clip's end comes back at its start
    /// and one before the start comes back at the end. A period that is not finite and
    /// positive means no wrapping.
    #[must_use]
    pub fn weight_in_loop(&self, t: f64, period: f64) -> f64 {
        let w = self.blend_weight(t);
        if !(period.is_finite() && period > 0.0) {
            return w;
        }
        w.max(self.blend_weight(t - period))
            .max(self.blend_weight(t + period))
    }

    /// The (unblended) target at time `t` (s), world metres; `pin` is the pinned
    /// position for a pin track.
    #[must_use]
    pub fn target_at(&self, t: f64, pin: DVec3) -> DVec3 {
        match &self.target {
            IkTarget::Point(p) => *p,
            IkTarget::Curve { x, y, z } => DVec3::new(x.value(t), y.value(t), z.value(t)),
            IkTarget::Pin => pin,
        }
    }
}

/// Where a frame time lies for an [`IkTrack`]: what its goal is made of.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Ramp {
    /// Outside the support: no goal.
    Off,
    /// On the blend-in ramp, with this weight in `(0, 1)`: the start's correction, faded.
    In(f64),
    /// Inside the declared range: the target itself, at full weight.
    Inside,
    /// On the blend-out ramp, with this weight in `(0, 1)`: the end's correction, faded.
    Out(f64),
}

impl Ramp {
    /// The blend weight: 0 off, 1 inside.
    #[must_use]
    pub const fn weight(self) -> f64 {
        match self {
            Self::Off => 0.0,
            Self::In(w) | Self::Out(w) => w,
            Self::Inside => 1.0,
        }
    }
}

/// A point's name, or `#index` for a handle outside the skeleton.
pub(crate) fn point_name(skeleton: &Skeleton, p: PointId) -> String {
    let known = match p {
        PointId::Joint(j) => j.index() < skeleton.len(),
        PointId::Effector(e) => e.index() < skeleton.effectors().len(),
    };
    if known {
        skeleton.point_name(p).to_string()
    } else {
        match p {
            PointId::Joint(j) => format!("joint #{}", j.index()),
            PointId::Effector(e) => format!("effector #{}", e.index()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::JointId;

    fn track(start: f64, end: f64, blend: f64) -> IkTrack {
        let mut b = crate::skeleton::SkeletonBuilder::new("t");
        b.add_root("base", DVec3::ZERO).unwrap();
        let s = b.build().unwrap();
        IkTrack::new(&s, PointId::Joint(JointId::ROOT), start, end, IkTarget::Pin)
            .unwrap()
            .with_blend(&s, blend, blend)
            .unwrap()
    }

    #[test]
    fn full_weight_over_the_declared_range_ramps_outside() {
        let t = track(1.0, 2.0, 0.5);
        for x in [1.0, 1.2, 1.5, 1.8, 2.0] {
            assert_eq!(t.blend_weight(x), 1.0, "at {x}");
        }
        assert_eq!(t.blend_weight(0.5), 0.0);
        assert_eq!(t.blend_weight(2.5), 0.0);
        assert_eq!(t.blend_weight(0.4), 0.0);
        assert!((t.blend_weight(0.75) - 0.5).abs() < 1e-12);
        assert!((t.blend_weight(2.25) - 0.5).abs() < 1e-12);
        assert!(t.blend_weight(0.6) < t.blend_weight(0.9));
        assert_eq!(t.support(), [0.5, 2.5]);
    }

    #[test]
    fn a_blend_longer_than_half_the_range_is_fine() {
        let t = track(1.0, 1.2, 0.5);
        assert_eq!(t.blend_weight(1.1), 1.0);
        assert!(t.blend_weight(0.7) > 0.0);
    }

    #[test]
    fn ramps_wrap_around_a_loop() {
        // A loop of period 1 s: the ramp out of [0.7, 1.0] comes back at 0..0.2.
        let t = track(0.7, 1.0, 0.2);
        assert_eq!(t.blend_weight(0.1), 0.0);
        assert!((t.weight_in_loop(0.1, 1.0) - 0.5).abs() < 1e-12);
        assert_eq!(t.weight_in_loop(0.3, 1.0), 0.0);
        // The ramp in of [0.0, 0.3] comes back at 0.8..1.0.
        let u = track(0.0, 0.3, 0.2);
        assert!((u.weight_in_loop(0.9, 1.0) - 0.5).abs() < 1e-12);
        assert_eq!(u.weight_in_loop(0.9, f64::NAN), 0.0);
    }
}
