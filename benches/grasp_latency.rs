//! Camera-frame-to-trajectory latency: the grasping graph as processes against the in-process
//! floor of the same computation. See benches/README.md for the method.
//!
//! `cargo bench --bench grasp_latency [-- --trials N --frames N]`

use anyhow::{bail, Result};
use graspflow_arm_selector::{Selector, SelectorConfig};
use graspflow_learn::store::{default_model_dir, svm_path};
use graspflow_learn::svm::ArmSelector;
use graspflow_robot::Pepper;
use graspflow_schemas::builtin_interfaces::Time;
use graspflow_schemas::sensor_msgs::{Image, JointState};
use graspflow_schemas::std_msgs::Header;
use graspflow_sim::body::Body;
use graspflow_sim::camera::Intrinsics;
use graspflow_sim::demonstrator::{Demonstrator, DemonstratorConfig};
use graspflow_sim::render::{Lighting, Renderer};
use graspflow_trajectory_generator::Generator;
use graspflow_trials::{percentile, plan_trials, PlacementMode};
use graspflow_vision::{to_message, ImageView, MarkerDetector, RustDetector};
mod common;
#[path = "common/grasp_run.rs"]
mod grasp_run;

use common::arg;
use grasp_run::run_report;
use std::time::Instant;

/// Frames of random placements seen from head views that show the mark, with their head state.
fn frames(pepper: &Pepper, count: usize) -> Result<Vec<(Image, JointState)>> {
    let renderer = Renderer::new(pepper.clone(), Intrinsics::default());
    let setups = plan_trials(pepper, PlacementMode::Random, count as u32, 11, 0.0);
    let mut demonstrator = Demonstrator::new(pepper, &renderer, DemonstratorConfig::default(), 11);
    let mut body = Body::new(pepper, Default::default(), 0);
    setups
        .iter()
        .map(|s| {
            let (yaw, pitch) = demonstrator.head_view(&s.placement)?;
            let frame = renderer.render(yaw, pitch, Some(s.placement), &Lighting::default(), 0);
            let mut image = Image::rgb8(Header::new(Time::now(), "camera"), frame.width, frame.height);
            image.data = frame.rgb;
            let _ = body.place("HeadYaw", yaw);
            let _ = body.place("HeadPitch", pitch);
            let state = body.joint_state(image.header.stamp);
            Ok((image, state))
        })
        .collect()
}

/// Detector, selector and generator called one after the other on each frame: no transport.
fn in_process(frames: &[(Image, JointState)]) -> Result<Vec<f64>> {
    let model = default_model_dir()?;
    let mut detector = RustDetector::new(Default::default());
    let mut selector = Selector::new(ArmSelector::load(&svm_path(&model))?, SelectorConfig::default());
    let mut generator = Generator::load(&model, 2.5)?;
    let mut latencies_ms = Vec::new();
    for (image, state) in frames {
        selector.on_joint_state(state);
        generator.on_joint_state(state.clone());
        let began = Instant::now();
        let detection = detector.detect(&ImageView::of(image)?)?;
        let Ok(choice) = selector.on_detection(&to_message(&detection, &image.header)) else { continue };
        let generated = generator.generate(&choice)?;
        latencies_ms.push(began.elapsed().as_secs_f64() * 1e3);
        std::hint::black_box(generated);
    }
    Ok(latencies_ms)
}

/// The committed pipeline for `trials` grasps, with its nodes' zenoh links `direct` (the default)
/// or through the `router`; its report carries the latency percentiles.
fn pipeline(trials: usize, links: &str) -> Result<serde_json::Value> {
    let committed =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/pipelines/grasp_sim.yaml"))?;
    let variant = committed.replace(
        "    multicast_scouting: false\n",
        &format!("    multicast_scouting: false\n    node_links: {links}\n"),
    );
    if variant == committed {
        bail!("pipelines/grasp_sim.yaml no longer has the `multicast_scouting: false` line this bench edits");
    }
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/target/bench-runs");
    std::fs::create_dir_all(dir)?;
    let file = format!("{dir}/grasp_sim_{links}.yaml");
    std::fs::write(&file, variant)?;
    run_report(&file, trials)
}

fn main() -> Result<()> {
    let (trials, count) = (arg("--trials", 10), arg("--frames", 300));
    let pepper = Pepper::load_default()?;
    let floor = in_process(&frames(&pepper, count)?)?;
    let direct = pipeline(trials, "direct")?;
    let router = pipeline(trials, "router")?;
    println!("| path                                        | samples | p50 ms | p99 ms |");
    println!("|---------------------------------------------|--------:|-------:|-------:|");
    let (n, p50, p99) = (floor.len(), percentile(&floor, 0.5), percentile(&floor, 0.99));
    println!("| in one process (detect, SVM, GRU)           | {n:>7} | {p50:>6.3} | {p99:>6.3} |");
    report_row("pipeline: frame stamp to trajectory", &direct, "latency");
    report_row("  with node_links: router", &router, "latency");
    report_row("pipeline: GRU inference alone", &direct, "inference");
    println!("({trials} grasp trials each: {} and {} successes)", direct["successes"], router["successes"]);
    println!();
    stage_table(&direct, &router);
    Ok(())
}

/// The hop trace's stages (`latency_stages_ms`) of both runs, side by side, in chain order.
fn stage_table(direct: &serde_json::Value, router: &serde_json::Value) {
    let empty = serde_json::Map::new();
    let stages = direct["latency_stages_ms"].as_object().unwrap_or(&empty);
    let mut names: Vec<&String> = stages.keys().collect();
    names.sort_by_key(|name| stages[*name]["order"].as_u64().unwrap_or(u64::MAX));
    println!("| stage (hop trace)              | direct p50 | direct p99 | router p50 | router p99 |");
    println!("|--------------------------------|-----------:|-----------:|-----------:|-----------:|");
    for name in names {
        let at =
            |run: &serde_json::Value, q: &str| run["latency_stages_ms"][name][q].as_f64().unwrap_or(f64::NAN);
        let (a, b, c, d) = (at(direct, "p50"), at(direct, "p99"), at(router, "p50"), at(router, "p99"));
        println!("| {name:<30} | {a:>10.3} | {b:>10.3} | {c:>10.3} | {d:>10.3} |");
    }
}

/// One row from a run's report: `{what}_p50_ms` and `{what}_p99_ms`.
fn report_row(name: &str, report: &serde_json::Value, what: &str) {
    let get = |key: String| report[key].as_f64().unwrap_or(f64::NAN);
    let samples = report["latency_samples"].as_u64().unwrap_or(0);
    let (p50, p99) = (get(format!("{what}_p50_ms")), get(format!("{what}_p99_ms")));
    println!("| {name:<43} | {samples:>7} | {p50:>6.3} | {p99:>6.3} |");
}
