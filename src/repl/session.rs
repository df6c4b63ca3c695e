//! The session document: everything `:undo` restores. The model, the source it came from,
//! the current skeleton and pose, the keyframed takes and the last IK targets.

use std::path::PathBuf;

use crate::model::{Model, SkeletonIndex};
use crate::pose::Pose;
use crate::render::RenderTarget;
use crate::skeleton::Skeleton;

/// The pose being edited, on one skeleton of the model.
#[derive(Debug, Clone, PartialEq)]
pub struct Current {
    /// The skeleton's name (indices may change when the model is re-evaluated).
    pub skeleton: String,
    /// The working pose.
    pub pose: Pose,
    /// The named pose it started from, if any (`None` after a change).
    pub from: Option<String>,
}

/// An animation recorded with `:key`: keyframes in increasing time.
#[derive(Debug, Clone, PartialEq)]
pub struct Take {
    /// The animation's name.
    pub name: String,
    /// The skeleton it animates.
    pub skeleton: String,
    /// Sampling rate used for frame times and export (frames per second).
    pub fps: f64,
    /// `(time in seconds, pose)`, strictly increasing in time.
    pub keys: Vec<(f64, Pose)>,
    /// `:balance over ..`: the animation's `balance over .. during ..` statements, as the
    /// language reads them (parsed and checked with the keys on every bake and `:save`).
    pub balance: Vec<String>,
}

impl Take {
    /// Inserts or replaces (same time within 1 µs) the key at `time`; returns whether it
    /// replaced one.
    pub fn insert(&mut self, time: f64, pose: Pose) -> bool {
        match self.keys.iter().position(|(t, _)| *t >= time - 1e-6) {
            Some(i) if (self.keys[i].0 - time).abs() <= 1e-6 => {
                self.keys[i].1 = pose;
                true
            }
            Some(i) => {
                self.keys.insert(i, (time, pose));
                false
            }
            None => {
                self.keys.push((time, pose));
                false
            }
        }
    }
}

/// The source text a session's model is evaluated from.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Source {
    /// The loaded file, if any (`:reload` reads it again; imports resolve next to it).
    pub path: Option<PathBuf>,
    /// The base text: the file's contents, or a model written as source.
    pub base: String,
    /// Language statements typed in the session and accepted, in order.
    pub typed: Vec<String>,
}

impl Source {
    /// The whole text: base, then every typed statement on its own lines.
    #[must_use]
    pub fn text(&self) -> String {
        let mut out = self.base.clone();
        for t in &self.typed {
            if !out.is_empty() && !out.ends_with('\n') {
                out.push('\n');
            }
            out.push_str(t);
            out.push('\n');
        }
        out
    }
}

/// Everything `:undo` and `:redo` swap.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Document {
    /// The evaluated model.
    pub model: Model,
    /// Where the model comes from.
    pub source: Source,
    /// The pose being edited.
    pub current: Option<Current>,
    /// Takes recorded with `:key`.
    pub takes: Vec<Take>,
    /// The take `:key` records into.
    pub take: String,
    /// IK targets to draw with `:show` (the last `:ik` goal).
    pub targets: Vec<RenderTarget>,
}

impl Document {
    /// The current skeleton and working pose.
    #[must_use]
    pub fn current(&self) -> Option<(SkeletonIndex, &Skeleton, &Current)> {
        let c = self.current.as_ref()?;
        let index = self.model.find_skeleton(&c.skeleton)?;
        Some((index, self.model.skeleton(index)?, c))
    }

    /// Makes the first skeleton current in its rest pose (after a load), or none.
    pub fn reset_current(&mut self) {
        self.current = self.model.skeletons.first().map(|s| Current {
            skeleton: s.name().to_string(),
            pose: Pose::rest(s),
            from: Some("rest".into()),
        });
        self.targets.clear();
    }

    /// After the model was re-evaluated: keep the working pose if its skeleton still exists
    /// with the same layout, else fall back to the first skeleton at rest. Takes on a
    /// skeleton whose layout changed are dropped.
    pub fn reconcile(&mut self) {
        fn fits_in(model: &Model, name: &str, pose: &Pose) -> bool {
            model.skeleton_named(name).is_some_and(|s| {
                pose.coords_all().len() == s.coord_len()
                    && pose.rotations_all().len() == s.rot_len()
            })
        }
        let keep = self
            .current
            .as_ref()
            .is_some_and(|c| fits_in(&self.model, &c.skeleton, &c.pose));
        if !keep {
            self.reset_current();
        }
        let takes = std::mem::take(&mut self.takes);
        let model = &self.model;
        self.takes = takes
            .into_iter()
            .filter(|t| t.keys.iter().all(|(_, p)| fits_in(model, &t.skeleton, p)))
            .collect();
    }
}
