//! The three orthographic views and their projections.
//!
//! World frame (CONVENTIONS.md): right-handed, +Y up, +Z forward (the character faces +Z, so
//! its left is +X). Each view maps a world point to screen coordinates `(u, v)` with `u` to
//! the right and `v` up, in metres; the SVG writer flips `v` because SVG's y grows downwards.
//!
//! | view  | camera looks along | screen right `u` | screen up `v` | the character ... |
//! | ----- | ------------------ | ---------------- | ------------- | ----------------- |
//! | front | -Z (camera at +Z)  | +X               | +Y            | faces the viewer  |
//! | side  | +X (camera at -X)  | +Z               | +Y            | faces right       |
//! | top   | -Y (camera at +Y)  | +X               | -Z            | faces down the page |
//!
//! Each triple (right, up, towards the camera) is right-handed, so no view is mirrored:
//! front `(X, Y, Z)`, side `(Z, Y, -X)`, top `(X, -Z, Y)`. Front and top share the
//! horizontal axis, and front and side share the vertical one, as in a drafting layout.

use glam::{DVec2, DVec3};

/// One orthographic view of the skeleton.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum View {
    /// Looking along -Z at the character's front: `u = x`, `v = y`.
    Front,
    /// Looking along +X at the character's right side: `u = z`, `v = y`.
    Side,
    /// Looking down along -Y: `u = x`, `v = -z`.
    Top,
}

impl View {
    /// Front, side and top, the order in which they are drawn left to right.
    pub const ALL: [View; 3] = [View::Front, View::Side, View::Top];

    /// The view's name, as used in element ids and captions.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Front => "front",
            Self::Side => "side",
            Self::Top => "top",
        }
    }

    /// The caption drawn above the view: the name, the viewing direction and the screen axes.
    #[must_use]
    pub const fn caption(self) -> &'static str {
        match self {
            Self::Front => "front (along -Z) right +X, up +Y",
            Self::Side => "side (along +X) right +Z, up +Y",
            Self::Top => "top (along -Y) right +X, up -Z",
        }
    }

    /// Projects a world point (metres) to screen coordinates `(u right, v up)`, metres.
    #[must_use]
    pub fn project(self, p_world: DVec3) -> DVec2 {
        match self {
            Self::Front => DVec2::new(p_world.x, p_world.y),
            Self::Side => DVec2::new(p_world.z, p_world.y),
            Self::Top => DVec2::new(p_world.x, -p_world.z),
        }
    }

    /// The world unit vectors along screen right and screen up, and towards the camera.
    #[must_use]
    pub const fn basis(self) -> [DVec3; 3] {
        match self {
            Self::Front => [DVec3::X, DVec3::Y, DVec3::Z],
            Self::Side => [DVec3::Z, DVec3::Y, DVec3::NEG_X],
            Self::Top => [DVec3::X, DVec3::NEG_Z, DVec3::Y],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn projections_follow_the_basis() {
        let p = DVec3::new(0.3, -1.2, 2.5);
        for view in View::ALL {
            let [right, up, towards] = view.basis();
            assert_eq!(view.project(p), DVec2::new(p.dot(right), p.dot(up)));
            // Right-handed: right x up = towards the camera, so no view is mirrored.
            assert_eq!(right.cross(up), towards, "{view:?}");
        }
    }

    #[test]
    fn front_and_top_share_u_front_and_side_share_v() {
        let p = DVec3::new(0.7, 1.1, -0.4);
        assert_eq!(View::Front.project(p).x, View::Top.project(p).x);
        assert_eq!(View::Front.project(p).y, View::Side.project(p).y);
        // The character faces +Z: forward is right in the side view, down in the top view.
        assert!(View::Side.project(DVec3::Z).x > 0.0);
        assert!(View::Top.project(DVec3::Z).y < 0.0);
    }
}
