//! `graspflow replay --shadow NODE.PARAM=VALUE[,...]`: how the outputs of the shadow copy of the
//! kept nodes (which launch adds, publishing under `/shadow`) differ from the kept nodes'. This is
//! how a new model (`generator.model=...`) is judged on real data before it goes onto the robot.

use graspflow_training::shadow::{Detail, TopicDiff};
use graspflow_trials::percentile;
use std::fmt::Write as _;

/// What `-o` files the kept nodes' outputs under when a shadow runs beside them.
pub const KEPT_PREFIX: &str = "/kept";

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
