//! What a shadow replay (`graspflow replay --shadow`) found: the outputs of a node with other
//! parameters (say, another model) beside the kept node's, over the same recorded inputs, paired
//! by frame stamp; trajectories compared by where forward kinematics puts the final hand.

use graspflow_recording::{header_stamp_nanos, Replayed};
use graspflow_robot::{Arm, Pepper, ToolPoint, ARM_JOINTS};
use graspflow_schemas::graspflow_msgs::{ArmChoice, TrajectoryTiming};
use graspflow_schemas::trajectory_msgs::JointTrajectory;
use graspflow_schemas::Message;
use std::collections::HashMap;

/// How the shadow's outputs on one topic differ from the kept nodes'.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TopicDiff {
    pub topic: String,
    pub kept: usize,
    pub shadow: usize,
    /// Messages of the two with the same frame stamp.
    pub paired: usize,
    /// Paired messages whose bytes differ.
    pub differing: usize,
    pub detail: Detail,
}

#[derive(Clone, Debug, Default, PartialEq)]
pub enum Detail {
    #[default]
    None,
    Choices {
        disagreements: usize,
    },
    Trajectories {
        /// Per pair: the distance between the two final hand positions (mm), by forward kinematics.
        final_hand_mm: Vec<f64>,
        /// The largest difference of one joint at one point, radians.
        largest_joint_rad: f64,
        /// Pairs that are for different arms (no hand distance).
        other_arm: usize,
    },
    Timing {
        kept_inference_ms: Vec<f64>,
        shadow_inference_ms: Vec<f64>,
    },
}

/// Compares the outputs on each pair of topics, message by message, paired by frame stamp.
pub fn compare(outputs: &[Replayed], pairs: &[(String, String)], pepper: &Pepper) -> Vec<TopicDiff> {
    pairs.iter().map(|(kept, shadow)| compare_topic(outputs, kept, shadow, pepper)).collect()
}

fn by_stamp<'a>(outputs: &'a [Replayed], topic: &str) -> (usize, HashMap<u64, &'a Replayed>) {
    let on: Vec<&Replayed> = outputs.iter().filter(|m| m.topic == topic).collect();
    let stamped = on.iter().filter_map(|m| Some((header_stamp_nanos(m.info, &m.data)?, *m))).collect();
    (on.len(), stamped)
}

fn compare_topic(outputs: &[Replayed], kept: &str, shadow: &str, pepper: &Pepper) -> TopicDiff {
    let ((kept_count, a), (shadow_count, b)) = (by_stamp(outputs, kept), by_stamp(outputs, shadow));
    let mut stamps: Vec<u64> = a.keys().filter(|s| b.contains_key(s)).copied().collect();
    stamps.sort_unstable();
    let pairs: Vec<(&Replayed, &Replayed)> = stamps.iter().map(|s| (a[s], b[s])).collect();
    let type_name = pairs.first().map(|(m, _)| m.info.name);
    let detail = match type_name {
        Some(JointTrajectory::TYPE_NAME) => trajectories(&pairs, pepper),
        Some(ArmChoice::TYPE_NAME) => Detail::Choices {
            disagreements: decoded::<ArmChoice>(&pairs).filter(|(x, y)| x.arm != y.arm).count(),
        },
        Some(TrajectoryTiming::TYPE_NAME) => {
            let (kept_ms, shadow_ms) = decoded::<TrajectoryTiming>(&pairs)
                .map(|(x, y)| (x.inference_secs * 1e3, y.inference_secs * 1e3))
                .unzip();
            Detail::Timing { kept_inference_ms: kept_ms, shadow_inference_ms: shadow_ms }
        }
        _ => Detail::None,
    };
    TopicDiff {
        topic: kept.to_string(),
        kept: kept_count,
        shadow: shadow_count,
        paired: pairs.len(),
        differing: pairs.iter().filter(|(x, y)| x.data != y.data).count(),
        detail,
    }
}

/// The pairs that both decode as `M` (a message that does not is left out of the detail).
fn decoded<'a, M: Message + 'a>(pairs: &'a [(&Replayed, &Replayed)]) -> impl Iterator<Item = (M, M)> + 'a {
    pairs.iter().filter_map(|(x, y)| Some((M::decode(&x.data).ok()?, M::decode(&y.data).ok()?)))
}

fn trajectories(pairs: &[(&Replayed, &Replayed)], pepper: &Pepper) -> Detail {
    let (mut final_hand_mm, mut largest_joint_rad, mut other_arm) = (Vec::new(), 0.0_f64, 0);
    for (x, y) in decoded::<JointTrajectory>(pairs) {
        for (p, q) in x.points.iter().zip(&y.points) {
            for (a, b) in p.positions.iter().zip(&q.positions) {
                largest_joint_rad = largest_joint_rad.max((a - b).abs());
            }
        }
        match (final_hand(&x, pepper), final_hand(&y, pepper)) {
            (Some((arm_x, hand_x)), Some((arm_y, hand_y))) if arm_x == arm_y => {
                final_hand_mm.push((hand_x - hand_y).norm() * 1000.0)
            }
            _ => other_arm += 1,
        }
    }
    Detail::Trajectories { final_hand_mm, largest_joint_rad, other_arm }
}

/// The arm (from the first joint's name, `L...` or `R...`) and where its last point puts the hand.
fn final_hand(trajectory: &JointTrajectory, pepper: &Pepper) -> Option<(Arm, nalgebra::Point3<f64>)> {
    let arm = match trajectory.joint_names.first()?.chars().next()? {
        'L' => Arm::Left,
        'R' => Arm::Right,
        _ => return None,
    };
    let last = &trajectory.points.last()?.positions;
    let angles: [f64; ARM_JOINTS] = last.get(..ARM_JOINTS)?.try_into().ok()?;
    Some((arm, pepper.torso_from_hand(arm, &angles, ToolPoint::NaoqiHand)))
}
