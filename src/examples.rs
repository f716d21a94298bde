//! One filled-in message of every type, encoded: what `graspflow doctor` sends through a node.

use graspflow_robot::camera::Calibration;
use graspflow_schemas::builtin_interfaces::{Duration, Time};
use graspflow_schemas::geometry_msgs::{
    Point, Pose, PoseStamped, Quaternion, Transform, TransformStamped, Vector3,
};
use graspflow_schemas::graspflow_msgs::*;
use graspflow_schemas::sensor_msgs::{Image, JointState};
use graspflow_schemas::std_msgs::{Bool, ColorRGBA, Header, StringMsg};
use graspflow_schemas::tf2_msgs::TFMessage;
use graspflow_schemas::trajectory_msgs::{JointTrajectory, JointTrajectoryPoint};
use graspflow_schemas::visualization_msgs::{Marker, MARKER_LINE_STRIP};
use graspflow_schemas::{EncodeError, Message};

fn header() -> Header {
    Header::new(Time::now(), "CameraBottom_optical_frame")
}

fn frame() -> Image {
    let mut image = Image::rgb8(header(), 320, 240);
    image.data.iter_mut().enumerate().for_each(|(i, px)| *px = (i % 251) as u8);
    image
}

fn trajectory() -> JointTrajectory {
    let joints = ["LShoulderPitch", "LShoulderRoll", "LElbowYaw", "LElbowRoll", "LWristYaw", "LHand"];
    let point = |i: u32| JointTrajectoryPoint {
        positions: vec![f64::from(i) * 0.01; joints.len()],
        time_from_start: Duration::from_secs_f64(f64::from(i) * 0.1),
        ..Default::default()
    };
    JointTrajectory {
        header: header(),
        joint_names: joints.map(String::from).to_vec(),
        points: (0..21).map(point).collect(),
    }
}

/// `(type name, CDR payload)` for every message type.
pub fn examples() -> Result<Vec<(&'static str, Vec<u8>)>, EncodeError> {
    Ok(vec![
        one(header())?,
        one(frame())?,
        one(joint_state())?,
        one(trajectory())?,
        one(detection())?,
        one(arm_choice())?,
        one(GraspRequest { header: header(), trial: 1 })?,
        one(sim_scene())?,
        one(gaze_status())?,
        one(grasp_result())?,
        one(trajectory_timing())?,
        one(execution_status())?,
        one(Bool { data: true })?,
        one(StringMsg { data: "<robot name=\"pepper\"><link name=\"torso\"/></robot>".into() })?,
        one(transforms())?,
        one(cube_pose())?,
        one(Calibration::PEPPER_BOTTOM.camera_info(header()))?,
        one(hand_path())?,
        one(graspflow_visualization::annotate(&detection()))?,
        one(trace_events())?,
        one(launcher_status())?,
    ])
}

fn cube_pose() -> PoseStamped {
    let position = Point { x: 0.25, y: 0.1, z: 0.0275 };
    let orientation = Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 1.0 };
    PoseStamped { header: Header::new(Time::now(), "torso"), pose: Pose { position, orientation } }
}

fn one<T: Message>(message: T) -> Result<(&'static str, Vec<u8>), EncodeError> {
    Ok((T::TYPE_NAME, message.encode()?))
}

fn joint_state() -> JointState {
    JointState {
        header: header(),
        name: vec!["HeadYaw".into(), "HeadPitch".into()],
        position: vec![0.1, 0.35],
        velocity: vec![0.0; 2],
        effort: vec![],
    }
}

fn detection() -> MarkerDetection {
    MarkerDetection {
        header: header(),
        found: true,
        cx: 161.5,
        cy: 120.25,
        area_px: 96,
        confidence: 0.97,
        image_width: 320,
        image_height: 240,
    }
}

fn arm_choice() -> ArmChoice {
    ArmChoice {
        header: header(),
        arm: ARM_LEFT,
        cx: 161.5,
        cy: 120.25,
        head_pitch: 0.35,
        head_yaw: 0.1,
        decision_value: -1.2,
    }
}

fn sim_scene() -> SimScene {
    SimScene {
        header: header(),
        trial: 1,
        torso_from_cube: Point { x: 0.25, y: 0.05, z: 0.0275 },
        table_height_offset_m: 0.0,
        start_noise_rad: 0.2,
    }
}

fn gaze_status() -> GazeStatus {
    GazeStatus {
        header: header(),
        trial: 1,
        state: GAZE_READY.into(),
        cx: 161.5,
        cy: 120.25,
        head_yaw: 0.1,
        head_pitch: 0.35,
        elapsed_secs: 1.4,
        reason: String::new(),
    }
}

fn grasp_result() -> GraspResult {
    GraspResult {
        header: header(),
        trial: 1,
        success: true,
        arm: ARM_LEFT,
        hand_error_mm: 6.2,
        lateral_error_mm: 4.1,
        vertical_error_mm: 4.6,
        table_clearance_mm: 12.5,
        tool_point: "naoqi_hand".into(),
        failure: String::new(),
        reason: String::new(),
    }
}

fn trajectory_timing() -> TrajectoryTiming {
    TrajectoryTiming {
        header: header(),
        arm: ARM_RIGHT,
        inference_secs: 0.00023,
        frame_to_trajectory_secs: 0.0019,
        clamped_values: 0,
        projected_points: 0,
    }
}

fn execution_status() -> ExecutionStatus {
    ExecutionStatus {
        header: header(),
        arm: ARM_RIGHT,
        state: EXECUTION_REJECTED.into(),
        reason: "point 20: RElbowRoll = 1.5700 rad is outside its limits [0.0087, 1.5621]".into(),
        max_tracking_error_rad: 0.0,
    }
}

fn trace_events() -> TraceEvents {
    TraceEvents {
        node: "detector".into(),
        clock_id: "5f0c3c1e-9d7a-4c43-8a51-2b1f6f0e1a90".into(),
        topics: vec!["/camera/image".into(), "/marker".into()],
        stamp_nanos: vec![1_765_000_000_000_000_000; 2],
        kinds: vec![TRACE_RECEIVED, TRACE_PUBLISHED],
        monotonic_nanos: vec![81_000_000_000, 81_000_076_000],
    }
}

fn launcher_status() -> LauncherStatus {
    LauncherStatus {
        host: "robot".into(),
        pipeline: "grasp-sim-two-hosts".into(),
        state: LAUNCHER_RUNNING.into(),
        reason: String::new(),
        stamp_nanos: 1_765_000_000_000_000_000,
    }
}

fn transforms() -> TFMessage {
    let joint = |child: &str, z: f64| TransformStamped {
        header: Header::new(Time::now(), "torso"),
        child_frame_id: child.into(),
        transform: Transform { translation: Vector3 { x: 0.0, y: 0.0, z }, ..Default::default() },
    };
    TFMessage { transforms: vec![joint("Neck", 0.1699), joint("LShoulder", 0.0868)] }
}

fn hand_path() -> Marker {
    Marker {
        header: Header::new(Time::now(), "torso"),
        ns: "hand_path".into(),
        marker_type: MARKER_LINE_STRIP,
        scale: Vector3 { x: 0.004, y: 0.004, z: 0.004 },
        color: ColorRGBA::new(0.2, 0.6, 1.0, 1.0),
        points: (0..21).map(|i| Point { x: 0.1 + 0.01 * f64::from(i), y: 0.15, z: 0.05 }).collect(),
        ..Default::default()
    }
}
