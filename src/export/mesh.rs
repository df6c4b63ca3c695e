//! The generated body mesh: a tapered capsule per bone, in rest pose (bind pose), so the
//! skin follows the skeleton in any viewer.
//!
//! A bone runs from a joint's origin to each child joint's origin and to each of its
//! effectors. Its capsule is the sphere-swept cone between a sphere of radius `r_a` at the
//! joint and a smaller one `r_b` at the end: the side touches both spheres along the rings at
//! elevation `α = asin((r_a - r_b) / L)`, so every vertex normal is exact (the sphere's
//! normal on the caps, the cone's on the side, equal where they meet). A joint that ends no
//! bone and starts none (a single-joint skeleton, a leaf without an effector) gets a small
//! sphere. Vertices are counter-clockwise seen from outside (glTF front faces).
//!
//! Each bone belongs to a body side, named by the joint or end names (`left`, `_l`, `l_`,
//! `right`, ...) or else by the side of +X it lies on (+X is the character's left when it
//! faces +Z); the exporter gives each side its own material.

use glam::DVec3;

use super::skinning::{Influences, bone_influences, normalized};
use crate::fk::WorldTransforms;
use crate::skeleton::{JointId, Skeleton};

/// Segments around each ring.
const AROUND: usize = 12;
/// Rings on each cap, pole excluded.
const CAP_RINGS: usize = 4;

/// A body side, one material each.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Side {
    /// The character's left (+X).
    Left,
    /// The character's right (-X).
    Right,
    /// Spine, head, and anything on the mid-plane.
    Center,
}

impl Side {
    /// All sides, in material order.
    pub const ALL: [Side; 3] = [Side::Center, Side::Left, Side::Right];

    /// The material's name.
    #[must_use]
    pub const fn material_name(self) -> &'static str {
        match self {
            Self::Left => "kinema_left",
            Self::Right => "kinema_right",
            Self::Center => "kinema_center",
        }
    }

    /// Base colour (linear RGBA): blue left, red right, grey centre, as rigging tools show.
    #[must_use]
    pub const fn color(self) -> [f32; 4] {
        match self {
            Self::Left => [0.2, 0.4, 0.9, 1.0],
            Self::Right => [0.9, 0.25, 0.2, 1.0],
            Self::Center => [0.7, 0.7, 0.7, 1.0],
        }
    }

    /// The side a name says, if it says one.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Side> {
        let n = name.to_ascii_lowercase();
        let ends = |suffixes: &[&str]| suffixes.iter().any(|s| n.ends_with(s));
        let starts = |prefixes: &[&str]| prefixes.iter().any(|s| n.starts_with(s));
        if n.contains("left") || ends(&["_l", "-l"]) || starts(&["l_", "l-"]) {
            Some(Side::Left)
        } else if n.contains("right") || ends(&["_r", "-r"]) || starts(&["r_", "r-"]) {
            Some(Side::Right)
        } else {
            None
        }
    }

    fn from_x(x: f64) -> Side {
        if x > 1e-3 {
            Side::Left
        } else if x < -1e-3 {
            Side::Right
        } else {
            Side::Center
        }
    }
}

/// Vertex data and one triangle list per side, in the skeleton's bind (rest) pose.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BodyMesh {
    /// Positions in world space at rest (metres).
    pub positions: Vec<DVec3>,
    /// Unit normals.
    pub normals: Vec<DVec3>,
    /// Skin influences (joint indices in skeleton order).
    pub influences: Vec<Influences>,
    /// Triangle vertex indices per side (only sides with triangles).
    pub triangles: Vec<(Side, Vec<u32>)>,
}

impl BodyMesh {
    fn push_triangles(&mut self, side: Side, tris: impl IntoIterator<Item = u32>) {
        match self.triangles.iter_mut().find(|(s, _)| *s == side) {
            Some((_, list)) => list.extend(tris),
            None => self.triangles.push((side, tris.into_iter().collect())),
        }
    }
}

/// One bone to draw: from the origin of `joint` to `end` (rest world positions).
struct Bone {
    joint: JointId,
    child: Option<JointId>,
    start: DVec3,
    end: DVec3,
    side: Side,
}

/// Builds the body mesh of `skeleton` from its rest world transforms `rest`.
#[must_use]
pub fn body_mesh(skeleton: &Skeleton, rest: &WorldTransforms) -> BodyMesh {
    let mut bones = Vec::new();
    let side_of = |names: [&str; 2], mid: DVec3| {
        names
            .iter()
            .find_map(|n| Side::from_name(n))
            .unwrap_or_else(|| Side::from_x(mid.x))
    };
    for id in skeleton.joint_ids() {
        let start = rest.joint(id).translation;
        let name = skeleton.joint(id).name();
        for &c in skeleton.children(id) {
            let end = rest.joint(c).translation;
            let side = side_of([skeleton.joint(c).name(), name], (start + end) / 2.0);
            bones.push(Bone {
                joint: id,
                child: Some(c),
                start,
                end,
                side,
            });
        }
        for (k, e) in skeleton.effectors().iter().enumerate() {
            if e.joint() == id {
                let end = rest.effectors().get(k).map_or(start, |w| w.translation);
                let side = side_of([e.name(), name], (start + end) / 2.0);
                bones.push(Bone {
                    joint: id,
                    child: None,
                    start,
                    end,
                    side,
                });
            }
        }
    }
    let mut mesh = BodyMesh::default();
    for id in skeleton.joint_ids() {
        let starts = bones
            .iter()
            .any(|b| b.joint == id && (b.end - b.start).length() > 1e-4);
        let ends = bones
            .iter()
            .any(|b| b.child == Some(id) && (b.end - b.start).length() > 1e-4);
        if !starts && !ends {
            let c = rest.joint(id).translation;
            let side = side_of([skeleton.joint(id).name(), ""], c);
            let j = id.index() as u16;
            capsule(&mut mesh, side, c, c, 0.04, 0.04, |_| {
                normalized(&[(j, 1.0)])
            });
        }
    }
    for bone in &bones {
        let len = (bone.end - bone.start).length();
        if len <= 1e-4 {
            continue;
        }
        let r_a = (0.14 * len).clamp(0.006, 0.06);
        let r_b = 0.7 * r_a;
        let a = bone.joint.index() as u16;
        let parent = skeleton
            .joint(bone.joint)
            .parent()
            .map(|p| p.index() as u16);
        let child = bone.child.map(|c| c.index() as u16);
        let axis = (bone.end - bone.start) / len;
        let start = bone.start;
        capsule(&mut mesh, bone.side, bone.start, bone.end, r_a, r_b, |p| {
            bone_influences(a, parent, child, (p - start).dot(axis) / len)
        });
    }
    mesh
}

/// Appends a sphere-swept cone from `a` (radius `ra`) to `b` (radius `rb`); with `a == b`
/// and equal radii it is a sphere. `weights` gives each vertex's influences from its
/// position.
fn capsule(
    mesh: &mut BodyMesh,
    side: Side,
    a: DVec3,
    b: DVec3,
    ra: f64,
    rb: f64,
    weights: impl Fn(DVec3) -> Influences,
) {
    let d = b - a;
    let len = d.length();
    let axis = if len > 1e-9 { d / len } else { DVec3::Y };
    let u = axis.any_orthonormal_vector();
    let v = axis.cross(u);
    let alpha = if len > 1e-9 {
        ((ra - rb) / len).clamp(-0.9, 0.9).asin()
    } else {
        0.0
    };
    let half_pi = std::f64::consts::FRAC_PI_2;
    // Rings from the bottom pole to the top pole: (centre, radius, elevation).
    let mut rings: Vec<(DVec3, f64, f64)> = Vec::new();
    for k in 1..=CAP_RINGS {
        let phi = -half_pi + (alpha + half_pi) * k as f64 / CAP_RINGS as f64;
        rings.push((a, ra, phi));
    }
    for k in 0..CAP_RINGS {
        let phi = alpha + (half_pi - alpha) * k as f64 / CAP_RINGS as f64;
        rings.push((b, rb, phi));
    }
    let base = mesh.positions.len() as u32;
    let push = |p: DVec3, n: DVec3, mesh: &mut BodyMesh| {
        mesh.positions.push(p);
        mesh.normals.push(n.normalize());
        mesh.influences.push(weights(p));
    };
    push(a - axis * ra, -axis, mesh);
    for &(c, r, phi) in &rings {
        let (sp, cp) = phi.sin_cos();
        for j in 0..AROUND {
            let theta = std::f64::consts::TAU * j as f64 / AROUND as f64;
            let radial = u * theta.cos() + v * theta.sin();
            let n = radial * cp + axis * sp;
            push(c + n * r, n, mesh);
        }
    }
    push(b + axis * rb, axis, mesh);
    let ring = |k: usize, j: usize| base + 1 + (k * AROUND + j % AROUND) as u32;
    let top = base + 1 + (rings.len() * AROUND) as u32;
    let mut tris = Vec::with_capacity(6 * AROUND * rings.len());
    for j in 0..AROUND {
        tris.extend([base, ring(0, j + 1), ring(0, j)]);
        for k in 0..rings.len() - 1 {
            tris.extend([ring(k, j), ring(k, j + 1), ring(k + 1, j + 1)]);
            tris.extend([ring(k, j), ring(k + 1, j + 1), ring(k + 1, j)]);
        }
        tris.extend([ring(rings.len() - 1, j), ring(rings.len() - 1, j + 1), top]);
    }
    mesh.push_triangles(side, tris);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::Pose;
    use crate::skeleton::{JointDef, JointKind, SkeletonBuilder};

    #[test]
    fn sides_from_names() {
        assert_eq!(Side::from_name("knee_l"), Some(Side::Left));
        assert_eq!(Side::from_name("RightArm"), Some(Side::Right));
        assert_eq!(Side::from_name("spine"), None);
    }

    #[test]
    fn faces_point_outwards_and_normals_are_unit() {
        let mut b = SkeletonBuilder::new("s");
        let r = b.add_root("root", DVec3::ZERO).unwrap();
        let k = b
            .add_joint(
                r,
                JointDef::new(
                    "knee",
                    JointKind::Hinge { axis: DVec3::X },
                    DVec3::new(0.1, -0.4, 0.0),
                ),
            )
            .unwrap();
        b.add_effector(k, "toe", DVec3::new(0.0, -0.4, 0.1))
            .unwrap();
        let s = b.build().unwrap();
        let rest = WorldTransforms::compute(&s, &Pose::rest(&s));
        let m = body_mesh(&s, &rest);
        assert_eq!(m.positions.len(), m.normals.len());
        for (_, tris) in &m.triangles {
            for t in tris.chunks(3) {
                let [p0, p1, p2] = [0, 1, 2].map(|i| m.positions[t[i] as usize]);
                let face = (p1 - p0).cross(p2 - p0);
                assert!(face.length() > 0.0, "degenerate triangle");
                let n =
                    m.normals[t[0] as usize] + m.normals[t[1] as usize] + m.normals[t[2] as usize];
                assert!(face.dot(n) > 0.0, "inward face");
            }
        }
        assert!(m.normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-12));
    }
}
