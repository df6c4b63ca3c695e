//! Builds the 60-joint humanoid with the Rust API, bends it a little and prints the world
//! position of every joint and effector.
//!
//! Run with `cargo run --example humanoid`.

use glam::DQuat;
use kinema::fk::WorldTransforms;
use kinema::pose::Pose;
use kinema::skeleton::{PointId, SkeletonError};

fn main() -> Result<(), SkeletonError> {
    let skeleton = kinema::rigs::humanoid()?;
    let mut pose = Pose::rest(&skeleton);
    // Bend the left knee 40° and the left elbow 60°, turn the head 20° about +Y.
    pose.set_coords(&skeleton, skeleton.find("calf_l")?, &[40f64.to_radians()])?;
    pose.set_coords(
        &skeleton,
        skeleton.find("lowerarm_l")?,
        &[-60f64.to_radians()],
    )?;
    pose.set_rotation(
        &skeleton,
        skeleton.find("head")?,
        DQuat::from_rotation_y(20f64.to_radians()),
    )?;
    let world = WorldTransforms::compute(&skeleton, &pose);
    println!(
        "{:<16} {:>9} {:>9} {:>9}   (metres, +Y up, +Z forward)",
        "joint", "x", "y", "z"
    );
    for id in skeleton.joint_ids() {
        let p = world.position(PointId::Joint(id));
        let j = skeleton.joint(id);
        let indent = "  ".repeat(j.depth().min(6));
        println!(
            "{:<16} {:>9.4} {:>9.4} {:>9.4}   {indent}{}",
            j.name(),
            p.x,
            p.y,
            p.z,
            j.kind().type_name()
        );
    }
    for e in skeleton.effectors() {
        let p = world.position(skeleton.find_point(e.name())?);
        println!(
            "{:<16} {:>9.4} {:>9.4} {:>9.4}   effector on {}",
            e.name(),
            p.x,
            p.y,
            p.z,
            skeleton.joint(e.joint()).name()
        );
    }
    println!("q has {} entries", skeleton.q_len());
    Ok(())
}
