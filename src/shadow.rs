//! `graspflow replay --shadow NODE.PARAM=VALUE[,...]`: how the outputs of the shadow copy of the
//! kept nodes (which launch adds, publishing under `/shadow`) differ from the kept nodes'. This is
//! how a new model (`generator.model=...`) is judged on real data before it goes onto the robot.

use graspflow_recording::{header_stamp_nanos, Replayed};
use graspflow_robot::{Arm, Pepper, ToolPoint, ARM_JOINTS};
use graspflow_schemas::graspflow_msgs::{ArmChoice, TrajectoryTiming};
use graspflow_schemas::trajectory_msgs::JointTrajectory;
use graspflow_schemas::Message;
use graspflow_trials::percentile;
use std::collections::HashMap;
use std::fmt::Write as _;

/// What `-o` files the kept nodes' outputs under when a shadow runs beside them.
pub const KEPT_PREFIX: &str = "/kept";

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

/// The table `replay --shadow` prints.
pub fn render(diffs: &[TopicDiff], overrides: &[String]) -> String {
    let mut out =
        format!("shadow ({}) against the kept nodes, paired by frame stamp:\n", overrides.join(", "));
    let _ = writeln!(
        out,
        "  {:<22} {:>5} {:>6} {:>6} {:>9}  detail",
        "topic", "kept", "shadow", "paired", "differing"
    );
    for d in diffs {
        let _ = writeln!(
            out,
            "  {:<22} {:>5} {:>6} {:>6} {:>9}  {}",
            d.topic,
            d.kept,
            d.shadow,
            d.paired,
            d.differing,
            detail_text(&d.detail)
        );
    }
    out
}

fn detail_text(detail: &Detail) -> String {
    match detail {
        Detail::None => String::new(),
        Detail::Choices { disagreements } => format!("{disagreements} arm choices differ"),
        Detail::Trajectories { final_hand_mm, largest_joint_rad, other_arm } => format!(
            "final hand position differs p50 {:.2} mm, max {:.2} mm; largest joint difference {:.4} rad{}",
            percentile(final_hand_mm, 0.5),
            percentile(final_hand_mm, 1.0),
            largest_joint_rad,
            if *other_arm > 0 { format!("; {other_arm} for the other arm") } else { String::new() }
        ),
        Detail::Timing { kept_inference_ms, shadow_inference_ms } => format!(
            "inference p50 {:.3} ms kept, {:.3} ms shadow",
            percentile(kept_inference_ms, 0.5),
            percentile(shadow_inference_ms, 0.5)
        ),
    }
}

/// The comparison as JSON, for `--json`.
pub fn to_json(diffs: &[TopicDiff]) -> serde_json::Value {
    let topics: serde_json::Map<String, serde_json::Value> = diffs
        .iter()
        .map(|d| {
            let mut entry = serde_json::json!({
                "kept": d.kept, "shadow": d.shadow, "paired": d.paired, "differing": d.differing,
            });
            match &d.detail {
                Detail::None => {}
                Detail::Choices { disagreements } => entry["arm_disagreements"] = (*disagreements).into(),
                Detail::Trajectories { final_hand_mm, largest_joint_rad, other_arm } => {
                    entry["final_hand_mm_p50"] = percentile(final_hand_mm, 0.5).into();
                    entry["final_hand_mm_max"] = percentile(final_hand_mm, 1.0).into();
                    entry["largest_joint_rad"] = (*largest_joint_rad).into();
                    entry["other_arm"] = (*other_arm).into();
                }
                Detail::Timing { kept_inference_ms, shadow_inference_ms } => {
                    entry["kept_inference_ms_p50"] = percentile(kept_inference_ms, 0.5).into();
                    entry["shadow_inference_ms_p50"] = percentile(shadow_inference_ms, 0.5).into();
                }
            }
            (d.topic.clone(), entry)
        })
        .collect();
    serde_json::Value::Object(topics)
}
