//! Foot contacts found automatically: the time intervals where an effector is low and slow,
//! each turned into a pin (an [`IkTrack`] at full weight over the interval) so the foot stops
//! sliding.
//!
//! # The test per frame
//! A frame is in contact when both hold:
//! - **low**: the effector's height `y` is at most `height` above the LOWEST height that
//!   effector reaches in the motion (not above `y = 0`): a capture whose floor is not at
//!   zero, or a sole marker that sits a centimetre above the floor, is found all the same.
//!   The price: a motion in which the foot never touches anything (a swim) still has a
//!   lowest stretch; pass the feet and thresholds that fit, or do not clean such a motion.
//! - **slow**: its horizontal speed (in the XZ plane, +Y up) is at most `speed`, as a
//!   central difference `|p(k+1) - p(k-1)|_xz / (t(k+1) - t(k-1))` (one-sided at the ends).
//!
//! This is the usual threshold detector of footskate cleanup (Kovar, Schreiner and Gleicher,
//! "Footskate cleanup for motion capture editing", SCA 2002, mark the constraints it finds;
//! Ikemoto, Arikan and Forsyth 2006 use the same height-and-speed test as their baseline).
//! Runs of contact frames become intervals; a gap shorter than `min_duration` inside a
//! contact is closed (one noisy frame does not split a step) and a run shorter than
//! `min_duration` is dropped (a swing foot passing low and slow for a frame is no contact).
//!
//! A gap is also closed when the foot stays **low all through it**: between two slow
//! stretches it slid along the floor, fast, and did not step (a step lifts it above
//! `height`). Such a skid is exactly the skate a cleanup removes; splitting the contact
//! there would leave it in. `scripts/walk.kin` without its pins shows it: the interpolated
//! stance foot kinks at its keys and moves at up to 0.38 m/s for three frames in a row
//! (its sole's central-difference speed at 0.533, 0.55, 0.567 s: 0.374, 0.377, 0.377 m/s)
//! while it never leaves the floor; at the 0.3 m/s the right foot's second contact
//! was found from 0.583 s instead of 0.5 s (a 3-frame run at 0.517 s dropped as noise).
//! With the rule it is found from 0.517 s (one frame after the declared 0.5 s). The price:
//! a deliberate shuffle, a foot slid along the floor between two stands, is one contact.
//!
//! # Where the foot is pinned
//! At its MEAN position over the interval ([`ContactInterval::position`], a fixed target,
//! [`IkTarget::Point`]). A skating foot drifts by some distance `s` over its contact; pinned
//! at the touch-down frame, the whole of `s` would come back in the blend-out ramp, as the
//! foot lifts and speeds up (a pop); pinned at the mean, each ramp carries about `s / 2`,
//! and the largest correction over the contact is halved. Measured on `scripts/walk.kin`
//! without its pins: with the mean, no frame-to-frame step of the cleaned motion exceeds the
//! input's own largest one (tests/cleanup_walk.rs).
//!
//! A contact that runs into the first or the last frame of a motion that does not loop
//! ([`Extrapolation::Clamp`]) went on before or goes on after it: the ramp at that edge lies
//! outside the motion and is never sampled, so no correction needs fading there. Such a
//! contact is pinned where the foot is at its OTHER edge, the one inside the motion
//! ([`pin_point`]): nothing is left to fade out (or in) there, and the foot leaves (or lands)
//! exactly as the motion has it. Measured on the Blender walk of tests/blender_cleanup.rs,
//! whose stances creep 3 cm and whose every contact touches an end: at the mean the knee's
//! largest frame-to-frame step grew from 6.12 to 6.44 cm in the blend-out after lift-off;
//! pinned at the lift-off point it stays 6.12 cm. In a looping motion the ramp wraps around
//! and is sampled: there the mean is kept.

use glam::DVec3;

use super::{AnimError, Extrapolation, IkTarget, IkTrack};
use crate::fk::{WorldTransforms, forward};
use crate::pose::Pose;
use crate::skeleton::{PointId, Skeleton};

/// What a contact parameter measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactUnit {
    /// Metres (written with a length unit: `2cm`).
    Length,
    /// Metres per second (written `0.3m/s`, `30cm/s`).
    Speed,
    /// Seconds (written with a time unit: `0.1s`, `6f`).
    Time,
}

impl ContactUnit {
    /// The unit as the docs and messages write it.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Length => "m",
            Self::Speed => "m/s",
            Self::Time => "s",
        }
    }
}

/// One parameter of contact detection: the row of [`CONTACT_PARAMS`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactParamSpec {
    /// The name as written: `height`.
    pub name: &'static str,
    /// What it measures.
    pub unit: ContactUnit,
    /// Smallest accepted value (inclusive, SI units).
    pub min: f64,
    /// Largest accepted value (inclusive, SI units).
    pub max: f64,
    /// The default (SI units).
    pub default: f64,
    /// The default as the docs write it (`2cm`).
    pub default_text: &'static str,
    /// What it does, one line.
    pub doc: &'static str,
}

impl ContactParamSpec {
    /// The accepted range as text, with the unit: `0 to 1 m`.
    #[must_use]
    pub fn range_text(&self) -> String {
        format!("{} to {} {}", self.min, self.max, self.unit.name())
    }
}

/// The one table of contact parameters: the language's `pin A, B auto(..)` (checker and
/// evaluator), the REPL, Rhai and `kinema cleanup`'s flags all read it.
pub const CONTACT_PARAMS: &[ContactParamSpec] = &[
    ContactParamSpec {
        name: "height",
        unit: ContactUnit::Length,
        min: 0.0,
        max: 1.0,
        default: 0.02,
        default_text: "2cm",
        doc: "low: at most this far above the lowest height the effector reaches",
    },
    ContactParamSpec {
        name: "speed",
        unit: ContactUnit::Speed,
        min: 0.0,
        max: 10.0,
        default: 0.3,
        default_text: "0.3m/s",
        doc: "slow: horizontal speed at most this",
    },
    ContactParamSpec {
        name: "blend",
        unit: ContactUnit::Time,
        min: 0.0,
        max: 10.0,
        default: 0.1,
        default_text: "0.1s",
        doc: "ramp in and out of each pin (cut to half the gap to the next contact)",
    },
    ContactParamSpec {
        name: "min_duration",
        unit: ContactUnit::Time,
        min: 0.0,
        max: 10.0,
        default: 0.04,
        default_text: "40ms",
        doc: "contacts and gaps inside a contact shorter than this are noise",
    },
];

/// A contact parameter that is not in [`CONTACT_PARAMS`], or out of its range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ContactParamError {
    /// No parameter of that name.
    #[error("unknown contact parameter `{name}` (known: {known})")]
    Unknown {
        /// The name given.
        name: String,
        /// The known names, comma-separated.
        known: String,
    },
    /// A value outside the parameter's range (or not finite).
    #[error("contact parameter `{name}` = {value} is outside {range}")]
    OutOfRange {
        /// The parameter.
        name: &'static str,
        /// The value given (SI units).
        value: f64,
        /// The accepted range, as text.
        range: String,
    },
}

/// Contact detection settings; each field is a row of [`CONTACT_PARAMS`] (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactParams {
    /// Largest height above the effector's lowest height that counts as low (m).
    pub height: f64,
    /// Largest horizontal speed that counts as slow (m/s).
    pub speed: f64,
    /// Blend time of each pin's ramps (s).
    pub blend: f64,
    /// Shortest contact kept, and longest gap closed inside one (s).
    pub min_duration: f64,
}

impl Default for ContactParams {
    fn default() -> Self {
        let mut p = Self {
            height: 0.0,
            speed: 0.0,
            blend: 0.0,
            min_duration: 0.0,
        };
        for spec in CONTACT_PARAMS {
            *p.slot(spec.name) = spec.default;
        }
        p
    }
}

impl ContactParams {
    /// The table row of `name`.
    #[must_use]
    pub fn spec(name: &str) -> Option<&'static ContactParamSpec> {
        CONTACT_PARAMS.iter().find(|s| s.name == name)
    }

    /// The value of the parameter `name` (SI units); an unknown name reads `min_duration`,
    /// as every name here comes from [`CONTACT_PARAMS`].
    #[must_use]
    pub fn get(&self, name: &str) -> f64 {
        match name {
            "height" => self.height,
            "speed" => self.speed,
            "blend" => self.blend,
            _ => self.min_duration,
        }
    }

    fn slot(&mut self, name: &str) -> &mut f64 {
        match name {
            "height" => &mut self.height,
            "speed" => &mut self.speed,
            "blend" => &mut self.blend,
            _ => &mut self.min_duration,
        }
    }

    /// Sets the parameter `name` to `value` (SI units), checked against its range.
    ///
    /// # Errors
    /// [`ContactParamError`] for an unknown name or a value out of range.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), ContactParamError> {
        let Some(spec) = Self::spec(name) else {
            return Err(ContactParamError::Unknown {
                name: name.to_owned(),
                known: CONTACT_PARAMS
                    .iter()
                    .map(|s| s.name)
                    .collect::<Vec<_>>()
                    .join(", "),
            });
        };
        if !(value.is_finite() && value >= spec.min && value <= spec.max) {
            return Err(ContactParamError::OutOfRange {
                name: spec.name,
                value,
                range: spec.range_text(),
            });
        }
        *self.slot(spec.name) = value;
        Ok(())
    }
}

/// One contact: frames `first..=last` of the motion, times `[start, end]` (s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactInterval {
    /// Time of the first contact frame (s).
    pub start: f64,
    /// Time of the last contact frame (s).
    pub end: f64,
    /// Index of the first contact frame.
    pub first: usize,
    /// Index of the last contact frame.
    pub last: usize,
    /// Where the effector is pinned (m): its mean world position over the interval, or its
    /// position at the interval's edge inside the motion ([`pin_point`]).
    pub position: DVec3,
}

impl ContactInterval {
    /// Frames in the interval.
    #[must_use]
    pub fn frames(&self) -> usize {
        self.last - self.first + 1
    }

    /// Its length in time (s).
    #[must_use]
    pub fn duration(&self) -> f64 {
        self.end - self.start
    }
}

/// The contacts of one effector.
#[derive(Debug, Clone, PartialEq)]
pub struct FootContacts {
    /// The effector.
    pub effector: PointId,
    /// Its name.
    pub effector_name: String,
    /// The lowest height it reaches in the motion, world y (m): heights are measured from it.
    pub floor: f64,
    /// The intervals found, in time order, disjoint.
    pub intervals: Vec<ContactInterval>,
}

/// World positions (m) of each of `points` at each frame: `paths[i][k]` is point `i` at
/// frame `k`.
#[must_use]
pub fn point_paths(skeleton: &Skeleton, frames: &[Pose], points: &[PointId]) -> Vec<Vec<DVec3>> {
    let mut world = WorldTransforms::new(skeleton);
    let mut paths = vec![Vec::with_capacity(frames.len()); points.len()];
    for pose in frames {
        forward(skeleton, pose, &mut world);
        for (path, p) in paths.iter_mut().zip(points) {
            path.push(world.position(*p));
        }
    }
    paths
}

/// Horizontal (XZ) speed at frame `k` of `path` sampled at `times`, m/s (see the module docs).
fn horizontal_speed(times: &[f64], path: &[DVec3], k: usize) -> f64 {
    let lo = k.saturating_sub(1);
    let hi = (k + 1).min(path.len() - 1);
    let dt = times[hi] - times[lo];
    if hi == lo || !(dt > 0.0) {
        return 0.0;
    }
    let d = path[hi] - path[lo];
    (d.x * d.x + d.z * d.z).sqrt() / dt
}

/// Where a contact over frames `first..=last` of `path` is pinned: its mean position, or,
/// in a motion that does not loop (`ends` is [`Extrapolation::Clamp`]), for a contact that
/// touches the first or the last frame (but not both), the foot's position at its edge
/// inside the motion (see the module docs).
///
/// # Panics
/// Never for `first <= last < path.len()`.
#[must_use]
pub fn pin_point(path: &[DVec3], first: usize, last: usize, ends: Extrapolation) -> DVec3 {
    let open = ends == Extrapolation::Clamp;
    match (open && first == 0, open && last + 1 == path.len()) {
        (true, false) => path[last],
        (false, true) => path[first],
        _ => path[first..=last].iter().copied().sum::<DVec3>() / (last - first + 1) as f64,
    }
}

/// The contact intervals of one effector's `path` (world m) at `times` (s), and its floor
/// (lowest y); `ends` says whether the motion loops ([`pin_point`]). `times` and `path` have
/// the same length; an empty path has no contacts.
#[must_use]
pub fn contacts_on_path(
    times: &[f64],
    path: &[DVec3],
    params: &ContactParams,
    ends: Extrapolation,
) -> (f64, Vec<ContactInterval>) {
    let n = path.len().min(times.len());
    let floor = path[..n].iter().map(|p| p.y).fold(f64::INFINITY, f64::min);
    let low: Vec<bool> = path[..n]
        .iter()
        .map(|p| p.y - floor <= params.height)
        .collect();
    // Runs of contact frames, as (first, last). A gap is closed when it is short, or when
    // the foot stays low all through it: it slid along the floor between two slow
    // stretches (the skate to remove), it did not step.
    let mut runs: Vec<(usize, usize)> = Vec::new();
    for k in (0..n).filter(|&k| low[k] && horizontal_speed(times, &path[..n], k) <= params.speed) {
        match runs.last_mut() {
            Some(run) if run.1 + 1 == k => run.1 = k,
            Some(run) if times[k] - times[run.1] <= params.min_duration => run.1 = k,
            Some(run) if low[run.1..k].iter().all(|&l| l) => run.1 = k,
            _ => runs.push((k, k)),
        }
    }
    let intervals = runs
        .into_iter()
        .filter(|&(a, b)| times[b] - times[a] >= params.min_duration)
        .map(|(first, last)| ContactInterval {
            start: times[first],
            end: times[last],
            first,
            last,
            position: pin_point(&path[..n], first, last, ends),
        })
        .collect();
    (if n == 0 { 0.0 } else { floor }, intervals)
}

/// The contacts of each of `effectors` in the motion `frames` at `times` (s); `ends` says
/// whether the motion loops (where a contact at its ends is pinned: [`pin_point`]).
#[must_use]
pub fn find_contacts(
    skeleton: &Skeleton,
    times: &[f64],
    frames: &[Pose],
    effectors: &[PointId],
    params: &ContactParams,
    ends: Extrapolation,
) -> Vec<FootContacts> {
    let paths = point_paths(skeleton, frames, effectors);
    effectors
        .iter()
        .zip(&paths)
        .map(|(&effector, path)| {
            let (floor, intervals) = contacts_on_path(times, path, params, ends);
            FootContacts {
                effector,
                effector_name: skeleton.point_name(effector).to_owned(),
                floor,
                intervals,
            }
        })
        .collect()
}

/// One pin per contact interval (a fixed target at [`ContactInterval::position`]), at full weight over the interval and blending over
/// `params.blend` outside it; a ramp is cut to half the gap to the same effector's
/// neighbouring contact, so that two pins of one foot never pull it at once.
///
/// # Errors
/// [`AnimError::BadIkTrack`] only for an interval that is not finite (never for the output
/// of [`find_contacts`]).
pub fn contact_tracks(
    skeleton: &Skeleton,
    contacts: &[FootContacts],
    params: &ContactParams,
) -> Result<Vec<IkTrack>, AnimError> {
    let mut tracks = Vec::new();
    for foot in contacts {
        for (i, c) in foot.intervals.iter().enumerate() {
            let gap_before = i
                .checked_sub(1)
                .map_or(f64::INFINITY, |j| c.start - foot.intervals[j].end);
            let gap_after = foot
                .intervals
                .get(i + 1)
                .map_or(f64::INFINITY, |n| n.start - c.end);
            let blend_in = params.blend.min(gap_before / 2.0);
            let blend_out = params.blend.min(gap_after / 2.0);
            let track = IkTrack::new(
                skeleton,
                foot.effector,
                c.start,
                c.end,
                IkTarget::Point(c.position),
            )?
            .with_blend(skeleton, blend_in, blend_out)?;
            tracks.push(track);
        }
    }
    Ok(tracks)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The contacts of `path` with the default parameters, in a motion that does not loop.
    fn on_path(times: &[f64], path: &[DVec3]) -> (f64, Vec<ContactInterval>) {
        contacts_on_path(times, path, &ContactParams::default(), Extrapolation::Clamp)
    }

    #[test]
    fn a_contact_at_an_open_end_is_pinned_at_its_edge_inside_the_motion() {
        let path: Vec<DVec3> = (0..5).map(|k| DVec3::X * f64::from(k)).collect();
        let mean = DVec3::X * 2.0;
        assert_eq!(pin_point(&path, 0, 2, Extrapolation::Clamp), path[2]);
        assert_eq!(pin_point(&path, 2, 4, Extrapolation::Clamp), path[2]);
        assert_eq!(pin_point(&path, 1, 3, Extrapolation::Clamp), mean);
        assert_eq!(pin_point(&path, 0, 4, Extrapolation::Clamp), mean);
        // A looping motion plays the ramps beyond its ends: the mean.
        assert_eq!(pin_point(&path, 0, 2, Extrapolation::Cycle), DVec3::X);
    }

    fn grid(n: usize, fps: f64) -> Vec<f64> {
        (0..n).map(|k| k as f64 / fps).collect()
    }

    #[test]
    fn the_table_holds_the_defaults() {
        let p = ContactParams::default();
        assert_eq!((p.height, p.speed, p.blend), (0.02, 0.3, 0.1));
        let mut q = p;
        q.set("speed", 0.5).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(q.speed, 0.5);
        assert!(matches!(
            q.set("sped", 1.0),
            Err(ContactParamError::Unknown { .. })
        ));
        assert!(matches!(
            q.set("height", -1.0),
            Err(ContactParamError::OutOfRange { .. })
        ));
        assert!(q.set("height", f64::NAN).is_err());
    }

    /// A foot that stands (slowly creeping) for 30 frames, lifts and swings for 20, lands.
    fn step_path(times: &[f64]) -> Vec<DVec3> {
        times
            .iter()
            .enumerate()
            .map(|(k, t)| match k {
                0..30 => DVec3::new(0.0, 0.05, 0.01 * t),
                30..50 => {
                    let s = (k - 30) as f64 / 20.0;
                    DVec3::new(0.0, 0.05 + 0.1 * (s * std::f64::consts::PI).sin(), 0.6 * s)
                }
                _ => DVec3::new(0.0, 0.05, 0.6),
            })
            .collect()
    }

    #[test]
    fn a_step_has_two_contacts_measured_from_the_lowest_height() {
        let times = grid(80, 60.0);
        let (floor, found) = on_path(&times, &step_path(&times));
        assert!((floor - 0.05).abs() < 1e-12, "{floor}");
        assert_eq!(found.len(), 2, "{found:?}");
        assert_eq!(found[0].first, 0);
        assert!((28..=30).contains(&found[0].last), "{found:?}");
        assert!((50..=52).contains(&found[1].first), "{found:?}");
        assert_eq!(found[1].last, 79);
        assert!(
            found[1].position.distance(DVec3::new(0.0, 0.05, 0.6)) < 1e-3,
            "{found:?}"
        );
    }

    #[test]
    fn short_runs_are_dropped_and_short_gaps_closed() {
        let times = grid(60, 60.0);
        let mut path: Vec<DVec3> = (0..60)
            .map(|k| DVec3::new(0.0, 0.0, k as f64 * 0.0))
            .collect();
        // One high frame inside the contact: closed over.
        path[20].y = 0.1;
        // A single low frame in a high stretch: dropped.
        for p in &mut path[40..] {
            p.y = 0.2;
        }
        path[50].y = 0.0;
        let (_, found) = on_path(&times, &path);
        assert_eq!(found.len(), 1, "{found:?}");
        assert_eq!((found[0].first, found[0].last), (0, 39));
    }

    #[test]
    fn a_skid_along_the_floor_stays_inside_the_contact_and_a_step_does_not() {
        let times = grid(60, 60.0);
        // Standing, a 5-frame skid at 1 m/s on the floor, standing again.
        let mut z = 0.0;
        let mut path: Vec<DVec3> = (0..60)
            .map(|k| {
                if (20..25).contains(&k) {
                    z += 1.0 / 60.0;
                }
                DVec3::new(0.0, 0.0, z)
            })
            .collect();
        let (_, found) = on_path(&times, &path);
        assert_eq!(found.len(), 1, "{found:?}");
        assert_eq!((found[0].first, found[0].last), (0, 59));
        // The same with the foot lifted 5 cm during the move: a step, two contacts.
        for p in &mut path[20..25] {
            p.y = 0.05;
        }
        let (_, found) = on_path(&times, &path);
        assert_eq!(found.len(), 2, "{found:?}");
    }

    #[test]
    fn an_empty_path_has_no_contacts() {
        let (floor, found) = on_path(&[], &[]);
        assert_eq!((floor, found.len()), (0.0, 0));
    }
}
