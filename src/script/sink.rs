//! [`ModelSink`]: the model a script run is building, shared by the registered functions
//! (they capture an `Arc` of it), plus the caps of [`Limits`] that Rhai cannot count.

use std::sync::{Arc, Mutex, MutexGuard};

use super::Limits;
use super::api_error::{RhaiResult, api, limit};
use crate::model::{BakedAnimation, Model, NamedPose, SkeletonIndex};
use crate::skeleton::Skeleton;

/// The model under construction and what it has used of the budget.
#[derive(Debug)]
pub(crate) struct ModelSink {
    pub(crate) model: Model,
    pub(crate) limits: Limits,
    values: usize,
}

/// A shared [`ModelSink`].
pub(crate) type SharedSink = Arc<Mutex<ModelSink>>;

/// Locks a mutex, recovering the data if a panicking thread poisoned it (nothing here can
/// panic while holding the lock, but a poisoned lock must not become a panic either).
pub(crate) fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

impl ModelSink {
    /// An empty sink with the run's limits.
    pub(crate) fn new(limits: Limits) -> SharedSink {
        Arc::new(Mutex::new(Self {
            model: Model::default(),
            limits,
            values: 0,
        }))
    }

    /// Charges `n` stored numbers to the budget.
    pub(crate) fn charge(&mut self, n: usize) -> RhaiResult<()> {
        let total = self.values.saturating_add(n);
        if total > self.limits.max_model_values {
            return limit(
                format!(
                    "the model would hold {total} numbers, over the limit of {}",
                    self.limits.max_model_values
                ),
                "store fewer poses or frames, or raise Limits::max_model_values",
            );
        }
        self.values = total;
        Ok(())
    }

    /// Adds a built skeleton; names are unique in a model.
    pub(crate) fn add_skeleton(&mut self, skeleton: Skeleton) -> RhaiResult<SkeletonIndex> {
        if self.model.find_skeleton(skeleton.name()).is_some() {
            return api(
                format!(
                    "the model already has a skeleton named `{}`",
                    skeleton.name()
                ),
                "give each skeleton its own name",
            );
        }
        self.charge(skeleton.len())?;
        self.model.skeletons.push(skeleton);
        Ok(SkeletonIndex(self.model.skeletons.len() - 1))
    }

    /// Adds a named pose; names are unique in a model.
    pub(crate) fn add_pose(&mut self, pose: NamedPose) -> RhaiResult<()> {
        if self.model.find_pose(&pose.name).is_some() {
            return api(
                format!("the model already has a pose named `{}`", pose.name),
                "give each saved pose its own name",
            );
        }
        self.charge(pose.pose.coords_all().len() + 4 * pose.pose.rotations_all().len())?;
        self.model.poses.push(pose);
        Ok(())
    }

    /// Adds an animation; names are unique in a model.
    pub(crate) fn add_animation(&mut self, anim: BakedAnimation) -> RhaiResult<()> {
        if self.model.find_animation(&anim.name).is_some() {
            return api(
                format!("the model already has an animation named `{}`", anim.name),
                "give each animation its own name",
            );
        }
        self.model.animations.push(anim);
        Ok(())
    }
}
