//! The robot side knows only what a real robot could: on every shipped pipeline, the simulated
//! world's ground truth (`SimScene`, the cube's true pose) reaches the worlds, the trials harness,
//! the recorder and viewers alone, the grasp
//! command says nothing about where, the simulator's scene markers reach viewers only, and the
//! arm acts only on the gaze's ready views. Gaze
//! parameters outside Pepper's head limits are refused when the file is validated.

mod common;

use common::{catalog, shipped_pipelines as shipped};
use graspflow_launch::load;
use graspflow_schemas::graspflow_msgs::{GraspRequest, SimScene};
use graspflow_schemas::Message;
use std::path::Path;
use std::process::Command;

#[test]
fn only_the_simulator_and_the_trials_harness_see_the_scene() {
    let files = shipped();
    assert!(files.len() >= 5, "{files:?}");
    for file in files {
        let graph = load(&file, &[], &catalog()).unwrap_or_else(|err| panic!("{err}"));
        for node in &graph.nodes {
            let program = format!("{:?}", node.executable);
            for (port, input) in &node.inputs {
                if input.msg_type == SimScene::TYPE_NAME {
                    assert!(
                        ["pepper_sim", "qibullet", "trials"].iter().any(|world| program.contains(world)),
                        "{}: node {} ({program}) subscribes to the ground truth on {port}",
                        file.display(),
                        node.id
                    );
                }
            }
        }
    }
}

#[test]
fn the_simulators_scene_markers_reach_viewers_only() {
    for file in shipped() {
        let graph = load(&file, &[], &catalog()).unwrap_or_else(|err| panic!("{err}"));
        let sim_markers = graph
            .nodes
            .iter()
            .filter(|n| format!("{:?}", n.executable).contains("pepper_sim"))
            .filter_map(|n| n.outputs.get("scene_markers").map(|port| port.topic.clone()));
        for topic in sim_markers {
            for subscriber in &graph.topics[&topic].subscribers {
                let node = graph.nodes.iter().find(|n| &n.id == subscriber).expect("subscriber");
                let program = format!("{:?}", node.executable);
                assert!(
                    program.contains("recorder") || program.contains("foxglove_bridge"),
                    "{}: node {subscriber} ({program}) reads the sim's true cube on {topic}",
                    file.display()
                );
            }
        }
    }
}

#[test]
fn the_cubes_true_pose_reaches_recorders_and_viewers_only() {
    let mut seen = 0;
    for file in shipped() {
        let graph = load(&file, &[], &catalog()).unwrap_or_else(|err| panic!("{err}"));
        let Some(topic) = graph.topics.get("/world/cube_pose") else { continue };
        seen += 1;
        for subscriber in &topic.subscribers {
            let node = graph.nodes.iter().find(|n| &n.id == subscriber).expect("subscriber");
            let program = format!("{:?}", node.executable);
            assert!(
                program.contains("recorder") || program.contains("foxglove_bridge"),
                "{}: node {subscriber} ({program}) reads the cube's true pose",
                file.display()
            );
        }
    }
    assert!(seen >= 1, "no shipped pipeline publishes /world/cube_pose");
}

#[test]
fn the_grasp_command_says_nothing_about_where() {
    // Its own fields: the lines before the first dependency, without comments.
    let own = GraspRequest::DEFINITION.split("\n=====").next().unwrap_or_default();
    let fields: Vec<&str> = own.lines().filter(|l| !l.trim().is_empty() && !l.starts_with('#')).collect();
    assert_eq!(fields, ["std_msgs/Header header", "uint32 trial"], "{own}");
}

#[test]
fn the_selector_acts_on_the_gazes_ready_views_only() {
    for name in ["grasp_sim.yaml", "grasp_pepper.yaml"] {
        let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("pipelines").join(name);
        let graph = load(&file, &[], &catalog()).unwrap_or_else(|err| panic!("{err}"));
        let selector = graph.nodes.iter().find(|n| n.id == "selector").expect("selector");
        let topic = &selector.inputs["detection"].topic;
        let publisher = &graph.topics[topic].publisher;
        assert_eq!(
            publisher.as_deref(),
            Some("gaze"),
            "{name}: the selector's detections come from {publisher:?}"
        );
    }
}

#[test]
fn gaze_parameters_outside_the_head_limits_are_refused_with_file_and_line() {
    let dir = std::env::temp_dir().join(format!("graspflow-gaze-limits-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch");
    let shipped =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("pipelines/grasp_sim.yaml"))
            .expect("grasp_sim.yaml");
    let bad = shipped.replace(
        "    program: gaze\n",
        "    program: gaze\n    params: {yaw_max_rad: 2.5, speed_fraction: 1.5}\n",
    );
    assert_ne!(bad, shipped);
    let path = dir.join("bad_gaze.yaml");
    std::fs::write(&path, &bad).expect("write");
    let line = bad.lines().position(|l| l.contains("yaw_max_rad")).expect("line") + 1;
    let output =
        Command::new(env!("CARGO_BIN_EXE_graspflow")).arg("validate").arg(&path).output().expect("run");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success(), "{stderr}");
    assert!(stderr.contains(&format!("{}:{line}:", path.display())), "{stderr}");
    assert!(stderr.contains("yaw_max_rad must be a number from -2.08567 to 2.08567"), "{stderr}");
    assert!(stderr.contains("speed_fraction"), "{stderr}");
    std::fs::remove_dir_all(&dir).ok();
}
