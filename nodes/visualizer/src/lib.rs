//! Two node programs that turn the graph's data into what Foxglove, RViz and `graspflow mcap
//! render` draw. They only read what the graph already publishes; no robot-side node reads what
//! they write.
//!
//! **`robot_state_publisher`** (as ROS 2's): the robot model and its transform tree.
//! - Subscribes to `joint_states` (`sensor_msgs/msg/JointState`).
//! - Publishes `tf` (`tf2_msgs/msg/TFMessage`: every movable joint of the URDF, parent link to
//!   child link, stamped with the joint state's stamp; joints the state does not name at zero),
//!   `tf_static` (the fixed joints) and `robot_description` (`std_msgs/msg/String`: the URDF,
//!   with a stick figure of primitive visuals added so a 3D panel draws the arm). zenoh keeps no
//!   history, so the last two are latched by publishing them again every `latch_secs`.
//! - Parameters (defaults): `urdf` (the committed Pepper), `max_rate_hz` (30: joint states
//!   beyond this rate are dropped, not queued), `latch_secs` (1.0), `stick_figure` (true).
//!
//! **`grasp_markers`**: the detection over the image and the planned hand path in 3D.
//! - Subscribes to `detection` (`graspflow_msgs/msg/MarkerDetection`) and `trajectory`
//!   (`trajectory_msgs/msg/JointTrajectory`).
//! - Publishes `annotations` (`foxglove_msgs/msg/ImageAnnotations`: a circle on the mark's
//!   centroid sized by its area, a cross, and a label; stamped with the frame's stamp so the
//!   image panel pairs it with its frame) and `hand_path` (`visualization_msgs/msg/Marker`: a
//!   line strip through the tool point of every trajectory point by forward kinematics, in the
//!   `torso` frame, plus a sphere list at the points).
//! - Parameters (defaults): `urdf` (the committed Pepper), `tool` (`naoqi_hand`).

pub mod annotations;
pub mod hand_path;
pub mod markers_node;
pub mod state_node;
pub mod tf_tree;

pub use annotations::annotate;
pub use hand_path::{HandPath, HandPathError};
pub use tf_tree::TfTree;
