//! `tf2_msgs`: the transform tree as `/tf` and `/tf_static` carry it.

use crate::geometry_msgs::TransformStamped;
use crate::Message;
use serde::{Deserialize, Serialize};

/// ROS 2 `tf2_msgs/msg/TFMessage`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TFMessage {
    pub transforms: Vec<TransformStamped>,
}

impl Message for TFMessage {
    const TYPE_NAME: &'static str = "tf2_msgs/msg/TFMessage";
    const DEFINITION: &'static str = concat!(
        tf_message_msg!(),
        dependency!("geometry_msgs/TransformStamped", transform_stamped_msg!()),
        dependency!("std_msgs/Header", header_msg!()),
        dependency!("builtin_interfaces/Time", time_msg!()),
        dependency!("geometry_msgs/Transform", transform_msg!()),
        dependency!("geometry_msgs/Vector3", vector3_msg!()),
        dependency!("geometry_msgs/Quaternion", quaternion_msg!()),
    );
}
