//! [`RenderOptions`] and [`RenderTarget`]: what to draw besides the skeleton, and how big.

use glam::DVec3;

use crate::skeleton::PointId;

/// An IK target to mark in the drawing.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderTarget {
    /// Target position, in world space (metres).
    pub position_world: DVec3,
    /// The effector (or joint) that is asked to reach it; when given, a dashed line joins the
    /// point to its target so the remaining error is visible.
    pub point: Option<PointId>,
    /// Text shown on hover (for example `hand -> (0.4, 1.5, 0.2)`).
    pub label: String,
}

/// The balance to draw: the centre of mass, its ground projection, and the support polygon.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderBalance {
    /// The centre of mass, world space (metres).
    pub com_world: DVec3,
    /// The support points, world space (metres); the polygon drawn is the convex hull of
    /// their ground projections, at their mean height. Empty: only the CoM is drawn.
    pub support_world: Vec<DVec3>,
}

/// How [`svg`](super::svg()) draws a skeleton.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderOptions {
    /// IK targets to mark (crossed circles). Default: none.
    pub targets: Vec<RenderTarget>,
    /// Side of each view's square drawing area, in SVG pixels. Default 320; values that are
    /// not finite or below 16 are raised to 16.
    pub view_size: f64,
    /// Blank space around each view's drawing area, in SVG pixels. Default 24.
    pub margin: f64,
    /// Also write each joint's name as text next to it (names are always on hover).
    /// Default `false`: on a dense rig the text hides the bones.
    pub labels: bool,
    /// A title for the document; the skeleton's name when `None`.
    pub title: Option<String>,
    /// The centre of mass and support polygon to draw. Default: none.
    pub balance: Option<RenderBalance>,
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            targets: Vec::new(),
            view_size: 320.0,
            margin: 24.0,
            labels: false,
            title: None,
            balance: None,
        }
    }
}
