//! The `.msg` texts of every type, as macros so that `concat!` can join a type's text with the
//! texts of its dependencies at compile time.

macro_rules! time_msg {
    () => {
        "int32 sec\nuint32 nanosec\n"
    };
}
macro_rules! duration_msg {
    () => {
        "int32 sec\nuint32 nanosec\n"
    };
}
macro_rules! header_msg {
    () => {
        "builtin_interfaces/Time stamp\nstring frame_id\n"
    };
}
macro_rules! point_msg {
    () => {
        "float64 x\nfloat64 y\nfloat64 z\n"
    };
}
macro_rules! image_msg {
    () => {
        "std_msgs/Header header\nuint32 height\nuint32 width\n\
string encoding\nuint8 is_bigendian\nuint32 step\nuint8[] data\n"
    };
}
macro_rules! joint_state_msg {
    () => {
        "std_msgs/Header header\nstring[] name\n\
float64[] position\nfloat64[] velocity\nfloat64[] effort\n"
    };
}
macro_rules! joint_trajectory_msg {
    () => {
        "std_msgs/Header header\nstring[] joint_names\n\
JointTrajectoryPoint[] points\n"
    };
}
macro_rules! joint_trajectory_point_msg {
    () => {
        "float64[] positions\nfloat64[] velocities\n\
float64[] accelerations\nfloat64[] effort\nbuiltin_interfaces/Duration time_from_start\n"
    };
}

macro_rules! marker_detection_msg {
    () => {
        "\
# The red mark found in one camera frame, or an explicit \"no marker\" (found = false).
# header.stamp is the stamp of the camera frame this was computed from.
std_msgs/Header header
bool found
# Centroid in pixels from the top-left corner of the image.
float64 cx
float64 cy
uint32 area_px
# 0 (no marker) .. 1 (certain).
float32 confidence
uint32 image_width
uint32 image_height
"
    };
}

macro_rules! arm_choice_msg {
    () => {
        "\
# The arm chosen for a detected mark, with the features the choice was made from.
# header.stamp is the stamp of the camera frame the detection came from.
uint8 LEFT=0
uint8 RIGHT=1
std_msgs/Header header
uint8 arm
float64 cx
float64 cy
# Head joint angles in radians when the frame was taken.
float64 head_pitch
float64 head_yaw
# Signed distance to the SVM decision boundary (positive: right).
float64 decision_value
"
    };
}

macro_rules! grasp_request_msg {
    () => {
        "\
# Grasp now: the robot finds the cube itself. Says nothing about where the cube is.
std_msgs/Header header
uint32 trial
"
    };
}

macro_rules! sim_scene_msg {
    () => {
        "\
# The simulator's world for one trial (simulation only: ground truth the robot must not see).
std_msgs/Header header
uint32 trial
# Centre of the cube in the torso frame, metres.
geometry_msgs/Point torso_from_cube
# The table top's height above the demonstrations' table, metres.
float64 table_height_offset_m
# Each arm joint's start differs from the demonstrated start by up to this, radians.
float64 start_noise_rad
"
    };
}

macro_rules! gaze_status_msg {
    () => {
        "\
# What the gaze node is doing. header.stamp: when; for `ready`, the stamp of the frame the
# ready detection came from.
std_msgs/Header header
uint32 trial
# idle | searching | confirming | servoing | ready | not_found
string state
# The mark's centroid in the last detection used, pixels (NaN when none).
float64 cx
float64 cy
# Head joint angles the state was reached with, radians.
float64 head_yaw
float64 head_pitch
# From the grasp request to this state, seconds.
float64 elapsed_secs
# Why, for not_found.
string reason
"
    };
}

macro_rules! grasp_result_msg {
    () => {
        "\
# The outcome of one grasp trial.
uint8 LEFT=0
uint8 RIGHT=1
std_msgs/Header header
uint32 trial
bool success
uint8 arm
# Distance from the hand tool point to the cube centre when the hand closed, millimetres.
float64 hand_error_mm
# Its part across the table (in the table's plane) and along the vertical, millimetres.
float64 lateral_error_mm
float64 vertical_error_mm
# Lowest point of the hand and forearm above the table top during the motion, millimetres.
float64 table_clearance_mm
# Which hand point the error is measured at (e.g. naoqi_hand).
string tool_point
# Empty on success, else one of: missed, collision, timeout.
string failure
# Why the trial failed, in words; empty on success.
string reason
"
    };
}

macro_rules! bool_msg {
    () => {
        "bool data\n"
    };
}

macro_rules! trajectory_timing_msg {
    () => {
        "\
# How long one trajectory took to make. header.stamp is the stamp of the camera frame it came from.
uint8 LEFT=0
uint8 RIGHT=1
std_msgs/Header header
uint8 arm
# The GRU forward pass and de-normalisation alone, seconds.
float64 inference_secs
# From the camera frame's stamp to the trajectory's publication, seconds.
float64 frame_to_trajectory_secs
# Generated joint values bounded to the range the network was trained on (0: none).
uint32 clamped_values
# Generated points whose elbow roll was moved inside the anti-collision range (0: none).
uint32 projected_points
"
    };
}

macro_rules! execution_status_msg {
    () => {
        "\
# What the executor did with a trajectory. header.stamp is the stamp of the camera frame the
# trajectory came from.
uint8 LEFT=0
uint8 RIGHT=1
std_msgs/Header header
uint8 arm
# rejected (failed validation, never executed), executing, succeeded, aborted (stopped by a
# tolerance violation, the watchdog or the emergency stop).
string state
# Why it was rejected or aborted; empty otherwise.
string reason
# Largest joint tracking error seen during execution, radians.
float64 max_tracking_error_rad
"
    };
}

macro_rules! launcher_status_msg {
    () => {
        "\
# A launcher's word to the launchers of the same pipeline on other hosts (`graspflow run --host`):
# sent twice a second while it runs, and once more when it ends.
string host
string pipeline
# running, or ended
string state
# Why it ended; empty while it runs.
string reason
# Its wall clock (CLOCK_REALTIME) when it sent this, nanoseconds since the epoch.
int64 stamp_nanos
"
    };
}

/// The `MSG:` sections that follow a type's own text in a `ros2msg` schema.
macro_rules! trace_events_msg {
    () => {
        "\
# When one node received and published messages stamped with a camera frame (the hop trace).
# The arrays are parallel: event i is topics[i], stamp_nanos[i], kinds[i], monotonic_nanos[i].
uint8 RECEIVED=0
uint8 PUBLISHED=1
# The node's id.
string node
# The host's boot id: monotonic times of one clock compare, others do not.
string clock_id
string[] topics
# The message's header.stamp, nanoseconds since the epoch: the frame it came from.
int64[] stamp_nanos
uint8[] kinds
# CLOCK_MONOTONIC when the node took the message from its queue or published it.
int64[] monotonic_nanos
"
    };
}
macro_rules! dependency {
    ($name:literal, $text:expr) => {
        concat!(
            "================================================================================\nMSG: ",
            $name,
            "\n",
            $text
        )
    };
}
