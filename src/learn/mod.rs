//! `graspflow train` and `graspflow eval`: the paper's learning and its evaluation on demonstrations
//! collected from the simulated Pepper (the scripted demonstrator, the rendered camera and the
//! detector: (Cx, Cy) are detected, not taken from ground truth).

use anyhow::{bail, Context as _, Result};
use graspflow_detector::{DetectorConfig, ImageView, MarkerDetector, RustDetector};
use graspflow_learn::augment::{Perturbation, SplitMix};
use graspflow_learn::dataset::{split_by_image, Sample, Split, Trajectories};
use graspflow_learn::store::{self, ModelCard, TrajectoryModel};
use graspflow_learn::svm::{ArmSelector, SvmConfig};
use graspflow_learn::train::{train, TrainConfig};
use graspflow_learn::trajectory::Point;
use graspflow_robot::{default_urdf, Arm, Pepper, ToolPoint};
use graspflow_sim::camera::Intrinsics;
use graspflow_sim::demonstrator::{views_per_position, Demonstrator, DemonstratorConfig};
use graspflow_sim::render::{Lighting, Renderer};
use graspflow_sim::scene::marked_positions;
use graspflow_sim::Rng;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The demonstrations a model was trained on, and which were held out.
#[derive(Debug, Serialize, Deserialize)]
pub struct DatasetFile {
    pub source: String,
    pub images: usize,
    pub missed_detections: usize,
    pub seed: u64,
    pub samples: Vec<Sample>,
    pub train: Vec<usize>,
    pub test: Vec<usize>,
}

/// The paper's collection on the simulator: `images` over the 24 marked positions.
pub fn collect_from_sim(images: usize, seed: u64) -> Result<(Vec<Sample>, usize)> {
    let pepper = Pepper::load(&default_urdf())?;
    let renderer = Renderer::new(pepper.clone(), Intrinsics::default());
    let mut demonstrator = Demonstrator::new(&pepper, &renderer, DemonstratorConfig::default(), seed);
    let mut detector = RustDetector::new(DetectorConfig::default());
    let mut rng = Rng::new(seed ^ 0xc011_ec75);
    let positions = marked_positions();
    let (mut samples, mut missed) = (Vec::new(), 0);
    let bar = progress_bar(images as u64, "rendering and detecting");
    for (position, (placement, views)) in
        positions.iter().zip(views_per_position(images, positions.len())).enumerate()
    {
        let demo = demonstrator.demonstrate(*placement, views)?;
        for (yaw, pitch) in demo.head_views_rad {
            let lighting = Lighting { gain: rng.range(0.85, 1.15), noise_std: 2.0 };
            let frame = renderer.render(yaw, pitch, Some(*placement), &lighting, rng.uniform().to_bits());
            let view =
                ImageView { width: frame.width as usize, height: frame.height as usize, rgb: &frame.rgb };
            let found = detector.detect(&view)?;
            bar.inc(1);
            let image = samples.len() + missed;
            if !found.found {
                missed += 1;
                continue;
            }
            samples.push(Sample {
                image,
                position,
                arm: demo.arm,
                cx: found.cx,
                cy: found.cy,
                head_pitch: pitch,
                head_yaw: yaw,
                initial: demo.initial,
                final_angles: demo.final_angles,
            });
        }
    }
    bar.finish_and_clear();
    Ok((samples, missed))
}

/// A bar on standard error for a long step; it draws only on a terminal, so logs stay clean.
fn progress_bar(len: u64, what: &str) -> indicatif::ProgressBar {
    let style = indicatif::ProgressStyle::with_template(
        "{prefix} [{bar:30}] {pos}/{len} {msg} ({elapsed}, eta {eta})",
    )
    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
    .progress_chars("=> ");
    indicatif::ProgressBar::new(len).with_style(style).with_prefix(what.to_string())
}

#[derive(Debug)]
pub struct TrainArgs {
    pub out: std::path::PathBuf,
    pub images: usize,
    pub seed: u64,
    pub test_fraction: f64,
    pub config: TrainConfig,
    pub svm: SvmConfig,
    pub baselines: bool,
}

pub fn train_cmd(args: &TrainArgs) -> Result<()> {
    eprintln!("collecting {} demonstration images from the simulator (seed {})", args.images, args.seed);
    let (samples, missed) = collect_from_sim(args.images, args.seed)?;
    let Split { train: train_set, test } = split_by_image(&samples, args.test_fraction, args.seed);
    eprintln!(
        "{} samples ({missed} frames without a detection), {} for training, {} held out",
        samples.len(),
        train_set.len(),
        test.len()
    );
    let dataset = DatasetFile {
        source: "pepper_sim scripted demonstrator".into(),
        images: args.images,
        missed_detections: missed,
        seed: args.seed,
        samples,
        train: train_set,
        test,
    };
    std::fs::create_dir_all(&args.out).with_context(|| format!("creating {}", args.out.display()))?;
    write_json(&args.out.join("dataset.json"), &dataset)?;
    train_svm(&dataset, args)?;
    for arm in [Arm::Left, Arm::Right] {
        train_arm(&dataset, arm, &Perturbation::default(), &args.out, &args.config)?;
        if args.baselines {
            train_arm(&dataset, arm, &Perturbation::None, &args.out.join("original"), &args.config)?;
        }
    }
    eprintln!("model written to {}", args.out.display());
    Ok(())
}

fn train_svm(dataset: &DatasetFile, args: &TrainArgs) -> Result<()> {
    let features: Vec<[f64; 4]> = dataset.train.iter().map(|i| dataset.samples[*i].features()).collect();
    let arms: Vec<Arm> = dataset.train.iter().map(|i| dataset.samples[*i].arm).collect();
    let selector = ArmSelector::train(&features, &arms, args.svm)?;
    write_json(&args.out.join("svm.json"), &selector)
}

fn train_arm(
    dataset: &DatasetFile,
    arm: Arm,
    perturbation: &Perturbation,
    out: &Path,
    config: &TrainConfig,
) -> Result<()> {
    let samples = dataset.train.iter().map(|i| &dataset.samples[*i]).filter(|s| s.arm == arm);
    let data = Trajectories::build(samples, perturbation);
    if data.is_empty() {
        bail!("no training demonstrations for the {arm:?} arm");
    }
    eprintln!("training the {arm:?} arm on {} trajectories ({perturbation:?})", data.len());
    let bar = progress_bar(config.iterations as u64, &format!("  {arm:?}"));
    let trained = train(&data, config, |iteration, loss| {
        bar.set_position(iteration as u64);
        bar.set_message(format!("loss {loss:.6}"));
        if iteration % 100 == 0 {
            bar.suspend(|| {
                eprintln!("  {arm:?} iteration {iteration}/{}: loss {loss:.6}", config.iterations)
            });
        }
    })?;
    bar.finish_and_clear();
    let report = &trained.report;
    eprintln!("  {arm:?} done in {:.1} s, {:.0} sequences/s", report.wall_secs, report.sequences_per_sec);
    let card = ModelCard {
        arm,
        architecture: Default::default(),
        joint_names: arm.joint_names().map(String::from).to_vec(),
        input_norm: trained.input_norm.clone(),
        output_norm: trained.output_norm.clone(),
        perturbation: *perturbation,
        training: trained.report.clone(),
    };
    store::save(out, &trained, &card)?;
    Ok(())
}

fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<()> {
    let text = serde_json::to_string_pretty(value)?;
    std::fs::write(path, text + "\n").with_context(|| format!("writing {}", path.display()))
}

fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))
}

/// Hand-position errors of one model on a set of samples, millimetres.
#[derive(Debug, Default, Serialize)]
pub struct ErrorStats {
    pub count: usize,
    pub mean_error_mm: f64,
    pub variance: f64,
    pub max_error_mm: f64,
}

impl ErrorStats {
    fn of(errors: &[f64]) -> Self {
        let count = errors.len();
        let mean = errors.iter().sum::<f64>() / count.max(1) as f64;
        let variance = errors.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / count.max(1) as f64;
        Self {
            count,
            mean_error_mm: mean,
            variance,
            max_error_mm: errors.iter().copied().fold(0.0, f64::max),
        }
    }
}

#[derive(Debug, Serialize)]
pub struct SvmMetrics {
    pub c: f64,
    pub gamma: f64,
    pub test_accuracy: f64,
}

#[derive(Debug, Serialize)]
pub struct Metrics {
    pub tool_point: String,
    pub left: ErrorStats,
    pub right: ErrorStats,
    pub perturbation: ErrorStats,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub original_data: Option<ErrorStats>,
    /// The un-augmented model from the same 1000 perturbed starts.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub original_data_perturbation: Option<ErrorStats>,
    pub svm: SvmMetrics,
    /// The paper's Fig. 9 sweep: test accuracy of SVMs trained on the same split.
    pub svm_grid: Vec<SvmMetrics>,
}

/// C and gamma of the SVM sweep, decades around the paper's C = 100, gamma = 0.1.
const SVM_C: [f64; 5] = [0.1, 1.0, 10.0, 100.0, 1000.0];
const SVM_GAMMA: [f64; 5] = [0.01, 0.1, 1.0, 10.0, 100.0];

fn features_and_arms(dataset: &DatasetFile, indices: &[usize]) -> (Vec<[f64; 4]>, Vec<Arm>) {
    indices.iter().map(|i| (dataset.samples[*i].features(), dataset.samples[*i].arm)).unzip()
}

/// Test accuracy of an SVM for every (C, gamma) of the sweep, trained on the training images.
fn svm_grid(dataset: &DatasetFile) -> Vec<SvmMetrics> {
    let (train_x, train_y) = features_and_arms(dataset, &dataset.train);
    let (test_x, test_y) = features_and_arms(dataset, &dataset.test);
    let mut grid = Vec::new();
    for c in SVM_C {
        for gamma in SVM_GAMMA {
            let test_accuracy = match ArmSelector::train(&train_x, &train_y, SvmConfig { c, gamma }) {
                Ok(selector) => selector.accuracy(&test_x, &test_y),
                Err(err) => {
                    eprintln!("warning: {err}");
                    f64::NAN
                }
            };
            grid.push(SvmMetrics { c, gamma, test_accuracy });
        }
    }
    grid
}

/// Where the final generated point puts the hand, against where the demonstration put it.
fn final_error_mm(
    pepper: &Pepper,
    model: &TrajectoryModel,
    sample: &Sample,
    start: &Point,
    tool: ToolPoint,
) -> f64 {
    let trajectory = model.generate(&sample.features(), start);
    let last = trajectory[trajectory.len() - 1];
    let five = |p: &Point| std::array::from_fn(|i| p[i]);
    let reached = pepper.torso_from_hand(sample.arm, &five(&last), tool);
    let wanted = pepper.torso_from_hand(sample.arm, &five(&sample.final_angles), tool);
    (reached - wanted).norm() * 1000.0
}

/// The left and right models of a folder, indexed by `arm_index`.
fn load_models(dir: &Path) -> Result<[TrajectoryModel; 2]> {
    Ok([TrajectoryModel::load(dir, Arm::Left)?, TrajectoryModel::load(dir, Arm::Right)?])
}

fn arm_index(arm: Arm) -> usize {
    usize::from(arm == Arm::Right)
}

fn errors_on(pepper: &Pepper, models: &[TrajectoryModel; 2], dataset: &DatasetFile, arm: Arm) -> Vec<f64> {
    let model = &models[arm_index(arm)];
    let test = dataset.test.iter().map(|i| &dataset.samples[*i]).filter(|s| s.arm == arm);
    test.map(|s| final_error_mm(pepper, model, s, &s.initial, ToolPoint::NaoqiHand)).collect()
}

/// 1000 initial states perturbed within +-0.2 rad per joint, spread over the test samples.
fn perturbation_errors(pepper: &Pepper, models: &[TrajectoryModel; 2], dataset: &DatasetFile) -> Vec<f64> {
    let mut rng = SplitMix(0x0070_e27b);
    let mut errors = Vec::with_capacity(1000);
    for _ in 0..1000 {
        let sample = &dataset.samples[dataset.test[rng.below(dataset.test.len())]];
        let mut start = sample.initial;
        for angle in start.iter_mut().take(5) {
            *angle += (rng.uniform() * 2.0 - 1.0) * 0.2;
        }
        let model = &models[arm_index(sample.arm)];
        errors.push(final_error_mm(pepper, model, sample, &start, ToolPoint::NaoqiHand));
    }
    errors
}

pub fn eval_cmd(dir: &Path, json: bool) -> Result<()> {
    let pepper = Pepper::load(&default_urdf())?;
    let dataset: DatasetFile = read_json(&dir.join("dataset.json"))?;
    if dataset.test.is_empty() {
        bail!("{}: no held-out samples to evaluate on", dir.join("dataset.json").display());
    }
    let selector: ArmSelector = read_json(&dir.join("svm.json"))?;
    let (features, arms) = features_and_arms(&dataset, &dataset.test);
    let models = load_models(dir)?;
    let original = dir.join("original");
    let (original_data, original_data_perturbation) = if original.join("gru_left.json").exists() {
        let baselines = load_models(&original)?;
        let mut errors = errors_on(&pepper, &baselines, &dataset, Arm::Left);
        errors.extend(errors_on(&pepper, &baselines, &dataset, Arm::Right));
        let perturbed = perturbation_errors(&pepper, &baselines, &dataset);
        (Some(ErrorStats::of(&errors)), Some(ErrorStats::of(&perturbed)))
    } else {
        (None, None)
    };
    let metrics = Metrics {
        tool_point: ToolPoint::NaoqiHand.name().into(),
        left: ErrorStats::of(&errors_on(&pepper, &models, &dataset, Arm::Left)),
        right: ErrorStats::of(&errors_on(&pepper, &models, &dataset, Arm::Right)),
        perturbation: ErrorStats::of(&perturbation_errors(&pepper, &models, &dataset)),
        original_data,
        original_data_perturbation,
        svm: SvmMetrics {
            c: selector.config.c,
            gamma: selector.config.gamma,
            test_accuracy: selector.accuracy(&features, &arms),
        },
        svm_grid: svm_grid(&dataset),
    };
    write_json(&dir.join("metrics.json"), &metrics)?;
    print_metrics(&metrics);
    if json {
        println!("{}", serde_json::to_string(&metrics)?);
    }
    Ok(())
}

fn print_metrics(m: &Metrics) {
    println!("final hand-position error on held-out images ({} point):", m.tool_point);
    let row = |name: &str, s: &ErrorStats| {
        println!(
            "  {name:<30} n={:<5} mean {:>6.2} mm  variance {:>7.2} mm^2  max {:>6.2} mm",
            s.count, s.mean_error_mm, s.variance, s.max_error_mm
        );
    };
    row("left arm", &m.left);
    row("right arm", &m.right);
    row("perturbed starts (+-0.2 rad)", &m.perturbation);
    if let Some(original) = &m.original_data {
        row("un-augmented training data", original);
    }
    if let Some(original) = &m.original_data_perturbation {
        row("un-augmented, perturbed starts", original);
    }
    println!(
        "  SVM (C = {}, gamma = {}): test accuracy {:.1} %",
        m.svm.c,
        m.svm.gamma,
        m.svm.test_accuracy * 100.0
    );
    println!("  SVM test accuracy (%) by C (rows) and gamma (columns):");
    println!("  {:>8} {}", "C \\ gamma", SVM_GAMMA.map(|g| format!("{g:>7}")).join(""));
    for row in m.svm_grid.chunks(SVM_GAMMA.len()) {
        let cells: String = row.iter().map(|s| format!("{:>7.1}", s.test_accuracy * 100.0)).collect();
        println!("  {:>8} {cells}", row[0].c);
    }
}
