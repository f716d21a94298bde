//! What the world side tells qiBullet for a trial, and what it makes of the verdict: plain data,
//! no sockets.

use graspflow_robot::{Arm, ARM_JOINTS};
use graspflow_schemas::builtin_interfaces::Time;
use graspflow_schemas::geometry_msgs::{Point, Pose, PoseStamped, Quaternion};
use graspflow_schemas::graspflow_msgs::{GraspResult, SimScene, ARM_LEFT, ARM_RIGHT};
use graspflow_schemas::std_msgs::Header;
use graspflow_sim::scene::TABLE_TOP_Z_M;
use graspflow_sim::Rng;
use serde_json::{json, Value};

/// The `reset` request for `scene`: the cube's bottom-face centre, the table top, and each arm
/// at its demonstrated start with every joint within `scene.start_noise_rad` of it (uniform).
pub fn reset_request(scene: &SimScene, initial: &[[f64; ARM_JOINTS + 1]; 2], rng: &mut Rng) -> Value {
    let noise = scene.start_noise_rad.abs();
    let mut names = Vec::new();
    let mut angles = Vec::new();
    for (arm, start) in [Arm::Left, Arm::Right].into_iter().zip(initial) {
        for (j, (name, angle)) in arm.joint_names().iter().zip(start).enumerate() {
            names.push(*name);
            angles.push(if j < ARM_JOINTS { angle + rng.range(-noise, noise) } else { *angle });
        }
    }
    json!({
        "trial": scene.trial,
        "cube_x_m": scene.torso_from_cube.x,
        "cube_y_m": scene.torso_from_cube.y,
        "table_top_z_m": TABLE_TOP_Z_M + scene.table_height_offset_m,
        "arm_start": {"names": names, "angles": angles},
    })
}

/// The world's verdict (`status` reply's `verdict`) as the trial's `GraspResult`.
pub fn grasp_result(trial: u32, verdict: &Value) -> GraspResult {
    let number = |key: &str| verdict[key].as_f64().unwrap_or(f64::NAN);
    let failure = verdict["failure"].as_str().unwrap_or_default().to_string();
    GraspResult {
        header: Header::new(Time::now(), "torso"),
        trial,
        success: verdict["success"] == true && failure.is_empty(),
        arm: if verdict["arm"] == "right" { ARM_RIGHT } else { ARM_LEFT },
        hand_error_mm: number("hand_error_mm"),
        lateral_error_mm: number("lateral_error_mm"),
        vertical_error_mm: number("vertical_error_mm"),
        table_clearance_mm: number("min_table_clearance_mm"),
        tool_point: verdict["tool_point"].as_str().unwrap_or("qibullet").to_string(),
        failure,
        reason: verdict["reason"].as_str().unwrap_or_default().to_string(),
    }
}

/// The `cube_pose` reply as `/world/cube_pose`, in the torso frame.
pub fn cube_pose(reply: &Value) -> Option<PoseStamped> {
    let at = |key: &str, i: usize| reply[key].get(i).and_then(Value::as_f64).filter(|v| v.is_finite());
    let position = Point { x: at("position", 0)?, y: at("position", 1)?, z: at("position", 2)? };
    let orientation = Quaternion {
        x: at("orientation", 0)?,
        y: at("orientation", 1)?,
        z: at("orientation", 2)?,
        w: at("orientation", 3)?,
    };
    Some(PoseStamped { header: Header::new(Time::now(), "torso"), pose: Pose { position, orientation } })
}
