//! What viewers draw, made from what the graph already publishes: the URDF's joint tree at
//! measured angles as transforms ([`tf_tree`]), a detection as image annotations
//! ([`annotations`]) and a trajectory's hand path by forward kinematics ([`hand_path`]). The node
//! programs `robot_state_publisher` and `grasp_markers` (`nodes/view/`) publish them.

pub mod annotations;
pub mod hand_path;
pub mod tf_tree;

pub use annotations::annotate;
pub use hand_path::{HandPath, HandPathError};
pub use tf_tree::TfTree;
