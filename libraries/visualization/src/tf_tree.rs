//! The transform tree of a robot description at given joint angles.

use graspflow_robot::{Description, LinkJoint};
use graspflow_schemas::builtin_interfaces::Time;
use graspflow_schemas::geometry_msgs::{Quaternion, Transform, TransformStamped, Vector3};
use graspflow_schemas::sensor_msgs::JointState;
use graspflow_schemas::std_msgs::Header;
use graspflow_schemas::tf2_msgs::TFMessage;
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use std::collections::BTreeMap;

/// Every joint of a description, split into moving and fixed ones.
#[derive(Clone, Debug)]
pub struct TfTree {
    moving: Vec<LinkJoint>,
    fixed: Vec<LinkJoint>,
}

impl TfTree {
    pub fn new(description: &Description) -> Self {
        let (fixed, moving) = description.link_joints().into_iter().partition(LinkJoint::is_fixed);
        Self { moving, fixed }
    }

    /// `/tf`: each moving joint at the state's angle (zero for joints it does not name, and for
    /// a non-finite reading), stamped with the state's stamp.
    pub fn moving(&self, state: &JointState) -> TFMessage {
        let angle = |name: &str| state.position_of(name).filter(|a| a.is_finite()).unwrap_or(0.0);
        let stamp = state.header.stamp;
        let transforms = self
            .moving
            .iter()
            .map(|j| stamped(j, j.parent_from_child(angle(&j.joint.name)), stamp))
            .collect();
        TFMessage { transforms }
    }

    /// `/tf_static`: the fixed joints.
    pub fn fixed(&self, stamp: Time) -> TFMessage {
        let transforms = self.fixed.iter().map(|j| stamped(j, j.parent_from_child(0.0), stamp)).collect();
        TFMessage { transforms }
    }
}

fn stamped(joint: &LinkJoint, parent_from_child: Isometry3<f64>, stamp: Time) -> TransformStamped {
    TransformStamped {
        header: Header::new(stamp, joint.parent_link.as_str()),
        child_frame_id: joint.child_link.clone(),
        transform: transform(&parent_from_child),
    }
}

/// A nalgebra isometry as a ROS 2 transform.
pub fn transform(pose: &Isometry3<f64>) -> Transform {
    let t = pose.translation.vector;
    let q = pose.rotation.into_inner();
    Transform {
        translation: Vector3 { x: t.x, y: t.y, z: t.z },
        rotation: Quaternion { x: q.i, y: q.j, z: q.k, w: q.w },
    }
}

/// Every frame's pose in `root`, from transforms as `/tf` and `/tf_static` carry them (later
/// transforms of a frame replace earlier ones); frames not connected to `root` are left out.
pub fn poses_in(root: &str, transforms: &[TransformStamped]) -> BTreeMap<String, Isometry3<f64>> {
    let parents: BTreeMap<&str, &TransformStamped> =
        transforms.iter().map(|t| (t.child_frame_id.as_str(), t)).collect();
    let mut poses = BTreeMap::from([(root.to_string(), Isometry3::identity())]);
    for frame in parents.keys() {
        let mut chain = Vec::new();
        let mut link = *frame;
        while let Some(t) = parents.get(link).filter(|_| link != root && chain.len() <= parents.len()) {
            chain.push(*t);
            link = t.header.frame_id.as_str();
        }
        if link == root {
            let pose =
                chain.iter().rev().fold(Isometry3::identity(), |pose, t| pose * isometry(&t.transform));
            poses.insert(frame.to_string(), pose);
        }
    }
    poses
}

/// A ROS 2 transform as a nalgebra isometry.
pub fn isometry(transform: &Transform) -> Isometry3<f64> {
    let (v, q) = (transform.translation, transform.rotation);
    let rotation = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z));
    Isometry3::from_parts(Translation3::new(v.x, v.y, v.z), rotation)
}
