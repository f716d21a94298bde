//! The learning pieces: the cubic's boundary conditions, the augmentation's counts, normalisation,
//! a short training run, the fused forward pass against candle, save and load, and the SVM.

use graspflow_learn::augment::{initial_states, Perturbation};
use graspflow_learn::dataset::{split_by_image, split_by_position, Sample, Trajectories};
use graspflow_learn::fused::FusedGru;
use graspflow_learn::model::Mode;
use graspflow_learn::normalise::MinMax;
use graspflow_learn::store::{self, ModelCard, TrajectoryModel};
use graspflow_learn::svm::{ArmSelector, SvmConfig};
use graspflow_learn::train::{train, TrainConfig};
use graspflow_learn::trajectory::{cubic, cubic_at, POINTS};
use graspflow_robot::Arm;

fn sample(image: usize, position: usize, arm: Arm, cx: f64) -> Sample {
    let side = if arm == Arm::Left { 1.0 } else { -1.0 };
    Sample {
        image,
        position,
        arm,
        cx,
        cy: 120.0 + position as f64,
        head_pitch: 0.2,
        head_yaw: 0.01 * image as f64,
        initial: [1.0, 0.3 * side, -side, -0.6 * side, 0.0, 0.3],
        final_angles: [0.5 + 0.01 * position as f64, 0.1 * side, -0.9 * side, -1.1 * side, 0.1, 0.9],
    }
}

#[test]
fn the_cubic_starts_and_ends_exactly_at_rest() {
    let (start, end) = ([0.1, -0.4, 1.0, 0.0, 2.0, 0.3], [1.1, 0.6, -1.0, 0.5, 2.0, 0.9]);
    let points = cubic(&start, &end);
    assert_eq!(points.len(), 21);
    assert_eq!(points[0], start);
    assert_eq!(points[POINTS - 1], end);
    let h = 1e-6;
    for j in 0..6 {
        let v0 = (cubic_at(start[j], end[j], h) - cubic_at(start[j], end[j], 0.0)) / h;
        let v1 = (cubic_at(start[j], end[j], 1.0) - cubic_at(start[j], end[j], 1.0 - h)) / h;
        assert!(v0.abs() < 1e-4 && v1.abs() < 1e-4, "joint {j}: velocities {v0}, {v1}");
        assert!((points[10][j] - (start[j] + end[j]) / 2.0).abs() < 1e-12, "symmetric about the middle");
    }
}

#[test]
fn every_sample_gives_243_trajectories_and_574_give_139482() {
    let initial = [1.0, 0.3, -1.0, -0.6, 0.0, 0.3];
    let states = initial_states(&initial, &Perturbation::default());
    assert_eq!(states.len(), 243);
    assert_eq!(states[0], initial);
    let mut distinct = states.clone();
    distinct.sort_by(|a, b| a.partial_cmp(b).expect("finite"));
    distinct.dedup();
    assert_eq!(distinct.len(), 243);
    assert!(states
        .iter()
        .all(|s| s[5] == initial[5] && (0..5).all(|j| (s[j] - initial[j]).abs() <= 0.2 + 1e-12)));
    let samples: Vec<Sample> = (0..574).map(|i| sample(i, i % 24, Arm::Left, 100.0)).collect();
    assert_eq!(Trajectories::build(&samples, &Perturbation::default()).len(), 139_482);
    assert_eq!(Trajectories::build(&samples, &Perturbation::None).len(), 574);
    let random = Perturbation::Random { range_rad: 0.2, count: 50, seed: 3 };
    assert_eq!(initial_states(&initial, &random), initial_states(&initial, &random), "seeded");
    assert_eq!(initial_states(&initial, &random).len(), 50);
    assert_eq!(initial_states(&initial, &random)[0], initial, "the demonstrated state comes first");
    let (one, other) = (random.for_image(1), random.for_image(2));
    assert_ne!(
        initial_states(&initial, &one)[1],
        initial_states(&initial, &other)[1],
        "each image draws its own"
    );
    assert_eq!(Trajectories::build(&samples, &Perturbation::random(0)).len(), 139_482);
}

#[test]
fn normalisation_round_trips_and_maps_to_the_unit_interval() {
    let rows = [[1.0, 5.0, 3.0], [3.0, 5.0, -1.0], [2.0, 5.0, 0.0]];
    let norm = MinMax::fit(rows.iter().map(|r| r.as_slice()));
    for row in &rows {
        for (i, value) in row.iter().enumerate() {
            let unit = norm.apply(i, *value);
            assert!((0.0..=1.0).contains(&unit));
            assert!((norm.invert(i, unit) - value).abs() < 1e-12);
        }
    }
    assert_eq!(norm.apply(0, 1.0), 0.0);
    assert_eq!(norm.apply(0, 3.0), 1.0);
    assert_eq!(norm.apply(1, 5.0), 0.0, "a constant column maps to 0");
    assert_eq!(norm.invert_within(0, 1.7), 3.0, "bounded to the fitted max, exactly");
    assert_eq!(norm.invert_within(2, -0.4), -1.0, "and to the fitted min");
    assert_eq!(norm.invert_within(0, 0.5), 2.0);
}

#[test]
fn splits_hold_out_images_or_whole_positions() {
    let samples: Vec<Sample> = (0..100).map(|i| sample(i, i % 10, Arm::Left, 100.0)).collect();
    let split = split_by_image(&samples, 0.2, 1);
    assert_eq!((split.train.len(), split.test.len()), (80, 20));
    assert_eq!(split, split_by_image(&samples, 0.2, 1));
    let by_position = split_by_position(&samples, &[3, 7]);
    assert_eq!(by_position.test.len(), 20);
    assert!(by_position.test.iter().all(|i| [3, 7].contains(&samples[*i].position)));
    assert!(by_position.train.iter().all(|i| ![3, 7].contains(&samples[*i].position)));
}

#[test]
fn a_short_training_run_lowers_the_loss_and_the_saved_model_generates_the_same() {
    let samples: Vec<Sample> = (0..12).map(|i| sample(i, i, Arm::Left, 100.0 + 5.0 * i as f64)).collect();
    let data = Trajectories::build(&samples, &Perturbation::Grid { step_rad: 0.1 });
    let config =
        TrainConfig { iterations: 150, batch: 64, learning_rate: 0.001, seed: 5, ..Default::default() };
    let trained = train(&data, None, &config, 2, |_| {}).expect("train");
    let losses = &trained.report.losses;
    let (first, last) = (losses[0].1, losses[losses.len() - 1].1);
    assert!(last < first * 0.5, "loss {first} -> {last}");

    let card = ModelCard {
        format: store::CARD_FORMAT,
        arm: Arm::Left,
        architecture: Default::default(),
        joint_names: Arm::Left.joint_names().map(String::from).to_vec(),
        input_norm: trained.input_norm.clone(),
        output_norm: trained.output_norm.clone(),
        perturbation: Perturbation::Grid { step_rad: 0.1 },
        training: trained.report.clone(),
    };
    let dir = std::env::temp_dir().join(format!("graspflow-test-{}-model", std::process::id()));
    store::save(&dir, &trained, &card).expect("save");
    let loaded = TrajectoryModel::load(&dir, Arm::Left).expect("load");
    assert_eq!(loaded.card, card);

    // A card of the first format (no "format" field) is refused for that, by name.
    let card_file = store::card_path(&dir, Arm::Left);
    let mut json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&card_file).expect("card")).expect("json");
    json.as_object_mut().expect("object").remove("format");
    std::fs::write(&card_file, json.to_string()).expect("write");
    let refused = TrajectoryModel::load(&dir, Arm::Left).expect_err("an old card").to_string();
    assert!(
        refused.contains("gru_left.json") && refused.contains("field \"format\" is missing"),
        "{refused}"
    );

    // The fused pass against candle's, on the same normalised input.
    let (inputs, _) =
        graspflow_learn::train::tensors(&data, Mode::OneToMany, &trained.input_norm, &trained.output_norm)
            .expect("tensors");
    let candle_out = trained.net.forward(&inputs.narrow(0, 0, 1).expect("row")).expect("forward");
    let candle_points: Vec<Vec<f32>> = candle_out.squeeze(0).expect("squeeze").to_vec2().expect("values");
    let generated = loaded.generate(&samples[0].features(), &samples[0].initial);
    for (k, row) in candle_points.iter().enumerate() {
        for (j, value) in row.iter().enumerate() {
            let from_candle = trained.output_norm.invert(j, f64::from(*value));
            assert!((generated[k + 1][j] - from_candle).abs() < 1e-5, "point {k} joint {j}");
        }
    }
    assert_eq!(generated[0], samples[0].initial, "the trajectory starts where the arm is");
}

#[test]
fn the_svm_separates_the_arms_and_takes_c_and_gamma() {
    let mut features = Vec::new();
    let mut arms = Vec::new();
    for i in 0..60 {
        let left = i % 2 == 0;
        let cx = if left { 60.0 + i as f64 } else { 200.0 + i as f64 };
        features.push([cx, 100.0 + (i % 7) as f64, 0.2, if left { 0.3 } else { -0.3 }]);
        arms.push(if left { Arm::Left } else { Arm::Right });
    }
    let selector = ArmSelector::train(&features, &arms, SvmConfig::default()).expect("train");
    assert_eq!(selector.config, SvmConfig { c: 100.0, gamma: 0.1 });
    assert_eq!(selector.accuracy(&features, &arms), 1.0);
    assert_eq!(selector.choose(&[70.0, 100.0, 0.2, 0.3]), Arm::Left);
    let json = serde_json::to_string(&selector).expect("serialise");
    let back: ArmSelector = serde_json::from_str(&json).expect("deserialise");
    assert_eq!(back.choose(&[250.0, 100.0, 0.2, -0.3]), Arm::Right);
    assert!(ArmSelector::train(&[], &[], SvmConfig::default()).is_err());
}

#[test]
fn sequence_to_sequence_trains_and_its_fused_pass_matches_candle_under_teacher_forcing() {
    let samples: Vec<Sample> = (0..12).map(|i| sample(i, i, Arm::Left, 100.0 + 5.0 * i as f64)).collect();
    let data = Trajectories::build(&samples, &Perturbation::Grid { step_rad: 0.1 });
    let mode = Mode::SequenceToSequence;
    let config = TrainConfig { iterations: 150, batch: 64, seed: 5, mode, ..Default::default() };
    let trained = train(&data, None, &config, 2, |_| {}).expect("train");
    let losses = &trained.report.losses;
    let (first, last) = (losses[0].1, losses[losses.len() - 1].1);
    assert!(last < first * 0.5, "loss {first} -> {last}");

    let (inputs, _) = graspflow_learn::train::tensors(&data, mode, &trained.input_norm, &trained.output_norm)
        .expect("tensors");
    let row = inputs.narrow(0, 0, 1).expect("row");
    let candle_points: Vec<Vec<f32>> = trained
        .net
        .forward_sequence(&row)
        .expect("forward")
        .squeeze(0)
        .expect("squeeze")
        .to_vec2()
        .expect("values");
    let steps: Vec<Vec<f32>> = row.squeeze(0).expect("squeeze").to_vec2().expect("values");
    let tensors = trained
        .vars
        .data()
        .lock()
        .expect("vars")
        .iter()
        .map(|(n, v)| (n.clone(), v.as_tensor().clone()))
        .collect();
    let fused = FusedGru::from_tensors(&tensors).expect("weights");
    let first: [f32; 10] = std::array::from_fn(|i| steps[0][i]);
    let mut t = 0;
    let generated = fused.run(&first, |_| {
        t += 1;
        std::array::from_fn(|i| steps[t.min(steps.len() - 1)][i])
    });
    for (k, row) in candle_points.iter().enumerate() {
        for (j, value) in row.iter().enumerate() {
            assert!(
                (generated[k][j] - value).abs() < 1e-5,
                "point {k} joint {j}: {} vs {value}",
                generated[k][j]
            );
        }
    }
}

#[test]
fn the_vectorisable_exp_is_within_two_ulp_of_libm_where_the_network_lives() {
    let mut worst = 0.0f32;
    for i in -40_000..=40_000 {
        let x = i as f32 * 0.0005;
        let (fast, exact) = (graspflow_learn::fused::exp(x), x.exp());
        worst = worst.max(((fast - exact) / exact).abs());
    }
    assert!(worst < 2.5e-7, "worst relative error {worst:e} on [-20, 20]");
    assert!(graspflow_learn::fused::exp(-1000.0) > 0.0 && graspflow_learn::fused::exp(1000.0).is_finite());
}

#[test]
fn the_wide_and_the_portable_fused_paths_give_the_same_bits_on_the_committed_model() {
    for arm in [Arm::Left, Arm::Right] {
        let weights = store::weights_path(&store::default_model_dir().expect("model dir"), arm);
        let tensors = candle_core::safetensors::load(&weights, &candle_core::Device::Cpu).expect("weights");
        let fused = FusedGru::from_tensors(&tensors).expect("network");
        for case in 0..50 {
            let input: [f32; graspflow_learn::dataset::INPUTS] =
                std::array::from_fn(|i| ((case * 7 + i * 13) % 50) as f32 / 49.0);
            let (dispatched, portable) = (fused.forward(&input), fused.forward_portable(&input));
            let bits = |points: &[[f32; 6]; 20]| {
                points.as_flattened().iter().map(|v| v.to_bits()).collect::<Vec<_>>()
            };
            assert_eq!(bits(&dispatched), bits(&portable), "{arm:?} input {input:?}");
        }
    }
}

#[test]
fn validation_keeps_the_best_variables_and_patience_ends_a_run_that_stopped_improving() {
    let samples: Vec<Sample> = (0..12).map(|i| sample(i, i, Arm::Left, 100.0 + 5.0 * i as f64)).collect();
    let data = Trajectories::build(&samples[..10], &Perturbation::Grid { step_rad: 0.1 });
    let held = Trajectories::build(&samples[10..], &Perturbation::Grid { step_rad: 0.1 });
    let config =
        TrainConfig { iterations: 300, batch: 32, validate_every: 20, patience: 3, ..Default::default() };
    let report = train(&data, Some(&held), &config, 2, |_| {}).expect("train").report;
    let best = report.validation_losses.iter().min_by(|a, b| a.1.total_cmp(&b.1)).expect("validations");
    assert_eq!(report.best_iteration, best.0, "the kept variables are the best validation's");
    assert_eq!(report.validation_trajectories, held.len());

    // A rate too small to move an f32 weight: the validation loss never improves on the first.
    let frozen = TrainConfig { learning_rate: 1e-15, ..config };
    let report = train(&data, Some(&held), &frozen, 2, |_| {}).expect("train").report;
    assert_eq!(report.best_iteration, 20);
    assert_eq!(report.stopped_at, 20 + 3 * 20, "stopped after 3 validations without a new best");
}
