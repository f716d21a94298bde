//! `graspflow train` and `graspflow eval` end to end on a small collection: the model folder holds
//! what the online nodes load, and `eval --json` ends with the metrics object.

use std::process::Command;

const GRASPFLOW: &str = env!("CARGO_BIN_EXE_graspflow");

#[test]
fn train_then_eval_writes_a_model_and_prints_metrics() {
    let dir = std::env::temp_dir().join(format!("graspflow-test-{}-learn", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let train = Command::new(GRASPFLOW)
        .args(["train", "--images", "96", "--iterations", "20", "--batch", "32", "--out"])
        .arg(&dir)
        .output()
        .expect("graspflow train");
    assert!(train.status.success(), "{}", String::from_utf8_lossy(&train.stderr));
    for file in ["dataset.json", "svm.json", "gru_left.json", "gru_left.safetensors", "gru_right.safetensors"]
    {
        assert!(dir.join(file).is_file(), "{file} missing");
    }
    for comparison in ["original", "seq2seq", "heldout_positions"] {
        assert!(dir.join(comparison).join("gru_right.json").is_file(), "{comparison} is trained too");
    }
    let report = dir.join("report");
    let eval = Command::new(GRASPFLOW)
        .args(["eval", "--json", "--by-position", "--model"])
        .arg(&dir)
        .arg("--report")
        .arg(&report)
        .output()
        .expect("graspflow eval");
    assert!(eval.status.success(), "{}", String::from_utf8_lossy(&eval.stderr));
    let stdout = String::from_utf8_lossy(&eval.stdout);
    let metrics: serde_json::Value =
        serde_json::from_str(stdout.lines().last().expect("a last line")).expect("JSON");
    for key in ["left", "right", "perturbation", "original_data", "heldout_positions", "sequence_to_sequence"]
    {
        assert!(metrics[key]["mean_error_mm"].as_f64().is_some_and(f64::is_finite), "{key} in {metrics}");
    }
    assert_eq!(metrics["perturbation"]["count"], 1000);
    assert_eq!(metrics["tool_point"], "naoqi_hand");
    assert!(metrics["svm"]["test_accuracy"].as_f64().expect("accuracy") >= 0.9, "{metrics}");
    assert_eq!(metrics["heldout_positions"]["positions"].as_array().map(Vec::len), Some(4), "{metrics}");
    let dataset: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("dataset.json")).expect("dataset.json"))
            .expect("dataset JSON");
    let training_images = dataset["train"].as_array().expect("train indices").len() as u64;
    assert_counts_by_position(&stdout, &metrics, training_images);
    assert_figures(&report);

    let missing =
        Command::new(GRASPFLOW).args(["eval", "--model", "/nonexistent/model"]).output().expect("eval");
    assert!(!missing.status.success());
    assert!(String::from_utf8_lossy(&missing.stderr).contains("/nonexistent/model/dataset.json"));
}

/// `--by-position` has a row per table position, and its counts add up to the training images and
/// to those of the metrics.
fn assert_counts_by_position(stdout: &str, metrics: &serde_json::Value, training_images: u64) {
    let table = stdout.split("by table position").nth(1).expect("the by-position table");
    let rows: Vec<Vec<&str>> = table
        .lines()
        .skip(3)
        .map(|line| line.split_whitespace().collect::<Vec<_>>())
        .take_while(|words| words.first().is_some_and(|w| w.parse::<usize>().is_ok()))
        .collect();
    assert!(rows.len() > 4, "{table}");
    // After the position and the arm, each set is "n mean max" or "-".
    let mut totals = [0u64; 4];
    for row in &rows {
        let mut words = row[2..].iter();
        for total in &mut totals {
            let first = words.next().expect("a cell");
            if *first != "-" {
                *total += first.parse::<u64>().expect("n");
                assert!(
                    words.next().and_then(|m| m.parse::<f64>().ok()).is_some_and(f64::is_finite),
                    "{row:?}"
                );
                words.next();
            }
        }
    }
    let count = |key: &str| metrics[key]["count"].as_u64().expect("count");
    let held_out = count("left") + count("right");
    assert_eq!(totals, [training_images, held_out, count("perturbation"), count("heldout_positions")]);
}

/// Every figure is a PNG of its stated size that is not blank, and the report links each.
fn assert_figures(report: &std::path::Path) {
    let markdown = std::fs::read_to_string(report.join("report.md")).expect("report.md");
    for figure in [
        "fig3_loss_curves.png",
        "fig6_errors.png",
        "fig7_trajectories.png",
        "fig9_svm_regions.png",
        "fig10_augmented_vs_original.png",
        "fig11_perturbation.png",
    ] {
        assert!(markdown.contains(&format!("({figure})")), "report.md links {figure}");
        let decoder = png::Decoder::new(std::io::BufReader::new(
            std::fs::File::open(report.join(figure)).expect(figure),
        ));
        let mut reader = decoder.read_info().expect("a PNG");
        let mut pixels = vec![0; reader.output_buffer_size().expect("size")];
        reader.next_frame(&mut pixels).expect("pixels");
        let drawn = pixels.iter().filter(|value| **value < 200).count();
        assert!(drawn > pixels.len() / 100, "{figure}: only {drawn} dark values");
    }
}

#[test]
fn collect_writes_demonstrations_that_train_reads_as_the_simulator_gives_them() {
    let dir = std::env::temp_dir().join(format!("graspflow-test-{}-collect", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    let recording = dir.join("demos.mcap");
    let collect = Command::new(GRASPFLOW)
        .args(["collect", "--images", "48", "-o"])
        .arg(&recording)
        .output()
        .expect("graspflow collect");
    assert!(collect.status.success(), "{}", String::from_utf8_lossy(&collect.stderr));
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("demos.manifest.json")).expect("manifest"))
            .expect("JSON");
    assert_eq!(manifest["demonstrations"].as_array().map(Vec::len), Some(24), "{manifest}");
    assert_eq!(manifest["images"], 48);

    let train = |args: &[&str], out: &std::path::Path| {
        let output = Command::new(GRASPFLOW)
            .args(["train", "--images", "48", "--iterations", "5", "--batch", "16", "--no-baselines"])
            .args(args)
            .arg("--out")
            .arg(out)
            .output()
            .expect("graspflow train");
        assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
        let text = std::fs::read_to_string(out.join("dataset.json")).expect("dataset.json");
        serde_json::from_str::<serde_json::Value>(&text).expect("JSON")
    };
    let from_file = train(&["--demos", recording.to_str().expect("utf-8 path")], &dir.join("from-file"));
    let from_sim = train(&[], &dir.join("from-sim"));
    assert_eq!(from_file["samples"], from_sim["samples"], "the recording holds what the simulator showed");
    assert!(from_file["source"].as_str().is_some_and(|s| s.contains("demos.mcap")));

    let not_demos = Command::new(GRASPFLOW)
        .args(["train", "--demos", "recordings/grasp_sim_demo.mcap", "--out"])
        .arg(dir.join("never"))
        .output()
        .expect("graspflow train");
    assert!(!not_demos.status.success());
    let stderr = String::from_utf8_lossy(&not_demos.stderr);
    assert!(stderr.contains("grasp_sim_demo.mcap") && stderr.contains("/demonstration"), "{stderr}");
}

/// Two networks side by side on one thread each, or one after the other on two threads: the same
/// bits, because a mini-batch is cut into the same shards either way.
#[test]
fn train_gives_the_same_weights_whatever_the_jobs() {
    let dir = std::env::temp_dir().join(format!("graspflow-test-{}-jobs", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let train = |jobs: &str| {
        let out = dir.join(format!("jobs-{jobs}"));
        let output = Command::new(GRASPFLOW)
            .args(["train", "--images", "48", "--iterations", "30", "--batch", "32", "--no-baselines"])
            .args(["--jobs", jobs, "--out"])
            .arg(&out)
            .output()
            .expect("graspflow train");
        assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
        let stderr = String::from_utf8_lossy(&output.stderr).to_string();
        let weights = ["gru_left.safetensors", "gru_right.safetensors"]
            .map(|file| std::fs::read(out.join(file)).expect("weights"));
        (weights, stderr)
    };
    let (side_by_side, stderr) = train("2");
    assert!(stderr.contains("2 at a time"), "{stderr}");
    let (one_after_the_other, stderr) = train("1");
    assert!(stderr.contains("1 at a time"), "{stderr}");
    assert!(side_by_side == one_after_the_other, "--jobs changed the trained weights");

    for (flags, named) in
        [(["--shards", "0"], "--shards"), (["--shards", "64"], "--shards 64"), (["--jobs", "0"], "--jobs")]
    {
        let refused = Command::new(GRASPFLOW)
            .args(["train", "--images", "48", "--batch", "32"])
            .args(flags)
            .arg("--out")
            .arg(dir.join("never"))
            .output()
            .expect("graspflow train");
        assert!(!refused.status.success(), "{flags:?} was accepted");
        let stderr = String::from_utf8_lossy(&refused.stderr);
        assert!(stderr.contains(named), "{flags:?}: {stderr}");
    }
    assert!(!dir.join("never").exists(), "a refused run wrote a model");
    let _ = std::fs::remove_dir_all(&dir);
}
