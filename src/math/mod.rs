//! Rotation math: quaternions written `(w, x, y, z)`, rotation vectors (exp/log maps),
//! Euler angles in all six Tait-Bryan orders (extrinsic naming, as Blender and Maya), the
//! gimbal-lock measure and the BVH channel-order mapping.
//!
//! Everything is f64 (glam's `DVec3`, `DQuat`, `DMat3`). See `CONVENTIONS.md`, "Rotations".

pub mod axis_quat;
pub mod euler;
pub mod quat;
pub mod rotvec;
pub mod sincos;

pub use axis_quat::{euler_quat, principal_quat, unit_axis_quat};
pub use euler::{
    EulerOrder, euler_to_mat, euler_to_quat, gimbal_lock_distance, mat_to_euler, quat_to_euler,
};
pub use quat::{hemisphere_continuous, quat_angle_between, quat_from_wxyz, quat_to_wxyz};
pub use rotvec::{rotvec_exp, rotvec_log};
