//! [`BalanceTask`]: keep the centre of mass over the support.

use glam::DVec3;

use super::MassModel;
use crate::ik::IkError;
use crate::skeleton::PointId;

/// Where the CoM's ground projection must stay.
#[derive(Debug, Clone, PartialEq)]
pub enum Support {
    /// Above this world point (its ground projection).
    Point(DVec3),
    /// Inside the convex hull of these points' ground projections, where they are during the
    /// solve (feet pinned by other tasks, say): a segment for two soles, a polygon for more.
    Polygon(Vec<PointId>),
}

/// A balance task of a [`PrioritySolver`](crate::ik::PrioritySolver) stack: the CoM's
/// ground projection above a point or inside the support polygon. Inside the polygon the
/// task adds no rows (an inequality: it does not hold the other tasks back).
#[derive(Debug, Clone, PartialEq)]
pub struct BalanceTask {
    /// The segment masses.
    pub masses: MassModel,
    /// The support.
    pub support: Support,
    /// Weight within its level (>= 0, default 1).
    pub weight: f64,
    /// Priority level (0 first; default 0).
    pub priority: u32,
    /// Largest distance of the projection from the support that counts as met (metres,
    /// default 1e-4).
    pub tolerance: f64,
    /// Whether the root (the pelvis) may move and turn for balance (default true).
    pub move_root: bool,
}

impl BalanceTask {
    /// A balance task of weight 1 at level 0.
    #[must_use]
    pub fn new(masses: MassModel, support: Support) -> Self {
        Self {
            masses,
            support,
            weight: 1.0,
            priority: 0,
            tolerance: 1e-4,
            move_root: true,
        }
    }

    /// The same task at another level.
    #[must_use]
    pub fn with_priority(mut self, priority: u32) -> Self {
        self.priority = priority;
        self
    }

    /// Checks the numbers.
    ///
    /// # Errors
    /// [`IkError::InvalidConfig`] for a negative or non-finite weight or tolerance, a
    /// non-finite support point, or an empty polygon.
    pub(crate) fn check(&self) -> Result<(), IkError> {
        let bad = |why| IkError::InvalidConfig {
            name: "balance",
            why,
        };
        if !(self.weight.is_finite() && self.weight >= 0.0) {
            return Err(bad("the weight must be a finite number >= 0"));
        }
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return Err(bad("the tolerance must be a positive finite number"));
        }
        match &self.support {
            Support::Point(p) if !p.is_finite() => Err(bad("the support point must be finite")),
            Support::Polygon(v) if v.is_empty() => {
                Err(bad("a support polygon needs at least one point"))
            }
            _ => Ok(()),
        }
    }
}
