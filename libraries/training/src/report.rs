//! `graspflow eval --report DIR`: the paper's figures as PNG files and `report.md` beside them,
//! every number in it taken from this evaluation.

use crate::folder::{HELDOUT_DIR, ORIGINAL_DIR, SEQ2SEQ_DIR};
use crate::measure::{arm_index, features_and_arms, perturbed};
use crate::metrics::{ErrorStats, Evaluation, Models, SVM_C, SVM_GAMMA};
use crate::plots::{histogram, lines, Line, Series, PALETTE};
use crate::training_figure::training_figure;
use graspflow_figures::canvas::{save_png, text, Area, DrawError, FigureError};
use graspflow_learn::augment::SplitMix;
use graspflow_learn::dataset::Sample;
use graspflow_learn::svm::ArmSelector;
use graspflow_learn::trajectory::{cubic, Point};
use graspflow_robot::Arm;
use plotters::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error("creating {}: {cause}", path.display())]
    CreateDir { path: PathBuf, cause: std::io::Error },
    #[error(transparent)]
    Figure(#[from] FigureError),
    #[error("writing {}: {cause}", path.display())]
    Write { path: PathBuf, cause: std::io::Error },
}

/// Writes the figures and `report.md` of `evaluation` into `dir`.
pub fn write(evaluation: &Evaluation, dir: &Path) -> Result<(), ReportError> {
    std::fs::create_dir_all(dir)
        .map_err(|cause| ReportError::CreateDir { path: dir.to_path_buf(), cause })?;
    error_figure(evaluation, &dir.join("fig6_errors.png"))?;
    trajectory_figure(evaluation, &dir.join("fig7_trajectories.png"))?;
    svm_figure(evaluation, &dir.join("fig9_svm_regions.png"))?;
    augmentation_figure(evaluation, &dir.join("fig10_augmented_vs_original.png"))?;
    perturbation_figure(evaluation, &dir.join("fig11_perturbation.png"))?;
    let curves = loss_figure(&evaluation.models, &dir.join("fig3_loss_curves.png"))?;
    training_figure(&evaluation.models, &dir.join("training.png"))?;
    let markdown = markdown(evaluation, curves);
    let path = dir.join("report.md");
    std::fs::write(&path, markdown).map_err(|cause| ReportError::Write { path, cause })
}

const BLUE: RGBColor = PALETTE[0];
const ORANGE: RGBColor = PALETTE[1];
const GREEN: RGBColor = PALETTE[2];

fn series<'a>(name: &str, values: &'a [f64], color: RGBColor) -> Series<'a> {
    Series { name: name.into(), values, color }
}

fn error_figure(e: &Evaluation, path: &Path) -> Result<(), FigureError> {
    save_png(path, (1500, 450), |root| {
        let panels = root.split_evenly((1, 3));
        histogram(&panels[0], "Left arm, held-out images", &[series("left", &e.errors.left, BLUE)])?;
        histogram(&panels[1], "Right arm, held-out images", &[series("right", &e.errors.right, ORANGE)])?;
        let far = &e.errors.heldout_positions;
        histogram(&panels[2], "Held-out table positions", &[series("never demonstrated", far, GREEN)])
    })
}

fn augmentation_figure(e: &Evaluation, path: &Path) -> Result<(), FigureError> {
    let augmented: Vec<f64> = e.errors.left.iter().chain(&e.errors.right).copied().collect();
    save_png(path, (1100, 450), |root| {
        let panels = root.split_evenly((1, 2));
        let start =
            [series("augmented", &augmented, BLUE), series("original", &e.errors.original_data, ORANGE)];
        histogram(&panels[0], "Demonstrated starts", &start)?;
        let perturbed = [
            series("augmented", &e.errors.perturbation, BLUE),
            series("original", &e.errors.original_data_perturbation, ORANGE),
        ];
        histogram(&panels[1], "Starts perturbed within 0.2 rad", &perturbed)
    })
}

fn perturbation_figure(e: &Evaluation, path: &Path) -> Result<(), FigureError> {
    save_png(path, (800, 450), |root| {
        let title = "1000 perturbed initial states (test samples)";
        histogram(root, title, &[series("augmented model", &e.errors.perturbation, BLUE)])
    })
}

/// The first held-out image of `arm`, for the trajectory figure.
fn test_sample<'a>(e: &'a Evaluation, arm: Arm) -> Option<&'a Sample> {
    e.dataset.test.iter().map(|i| &e.dataset.samples[*i]).find(|s| s.arm == arm)
}

const STARTS: usize = 8;

fn trajectory_figure(e: &Evaluation, path: &Path) -> Result<(), FigureError> {
    let models = &e.models.main;
    save_png(path, (1600, 640), |root| {
        let rows = root.split_evenly((2, 1));
        for (row, arm) in rows.iter().zip([Arm::Left, Arm::Right]) {
            let Some(sample) = test_sample(e, arm) else { continue };
            let mut rng = SplitMix(0x7a1e ^ sample.image as u64);
            let starts: Vec<Point> = (0..STARTS).map(|_| perturbed(&sample.initial, &mut rng)).collect();
            let generated: Vec<[Point; 21]> =
                starts.iter().map(|s| models[arm_index(arm)].generate(&sample.features(), s)).collect();
            let demonstrated = cubic(&sample.initial, &sample.final_angles);
            let names = arm.joint_names();
            for (joint, panel) in row.split_evenly((1, 5)).iter().enumerate() {
                joint_panel(panel, names[joint], joint, &generated, &demonstrated)?;
            }
        }
        Ok(())
    })
}

fn joint_panel(
    area: &Area,
    name: &str,
    joint: usize,
    generated: &[[Point; 21]],
    demonstrated: &[Point; 21],
) -> Result<(), DrawError> {
    let values = generated.iter().flatten().chain(demonstrated).map(|p| p[joint]);
    let (lo, hi) = values.fold((f64::MAX, f64::MIN), |(lo, hi), v| (lo.min(v), hi.max(v)));
    let pad = (hi - lo).max(0.05) * 0.1;
    let mut chart = ChartBuilder::on(area)
        .caption(name, text(18))
        .margin(8)
        .x_label_area_size(30)
        .y_label_area_size(45)
        .build_cartesian_2d(0..20usize, (lo - pad)..(hi + pad))?;
    chart
        .configure_mesh()
        .x_desc("point")
        .y_desc("rad")
        .light_line_style(WHITE)
        .label_style(text(12))
        .draw()?;
    for (i, trajectory) in generated.iter().enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        chart.draw_series(LineSeries::new(
            trajectory.iter().enumerate().map(|(k, p)| (k, p[joint])),
            color.stroke_width(1),
        ))?;
    }
    let demo = demonstrated.iter().enumerate().map(|(k, p)| (k, p[joint]));
    chart.draw_series(LineSeries::new(demo, BLACK.stroke_width(3)))?;
    chart.draw_series(std::iter::once(Circle::new((20, demonstrated[20][joint]), 5, BLACK.filled())))?;
    Ok(())
}

/// Decision regions in the (Cx, HeadPitch) plane, Cy and HeadYaw held at their test-set means.
fn svm_figure(e: &Evaluation, path: &Path) -> Result<(), FigureError> {
    let (train_x, _) = features_and_arms(&e.dataset, &e.dataset.train);
    let (test_x, test_y) = features_and_arms(&e.dataset, &e.dataset.test);
    let mean = |k: usize| test_x.iter().map(|f| f[k]).sum::<f64>() / test_x.len().max(1) as f64;
    let (cy, yaw) = (mean(1), mean(3));
    let pitches = train_x.iter().chain(&test_x).map(|f| f[2]);
    let (pitch_lo, pitch_hi) = pitches.fold((f64::MAX, f64::MIN), |(lo, hi), v| (lo.min(v), hi.max(v)));
    let region = Region { cy, yaw, pitch: (pitch_lo, pitch_hi) };
    save_png(path, (1500, 1200), |root| {
        let panels = root.split_evenly((SVM_C.len(), SVM_GAMMA.len()));
        for (cell, panel) in e.sweep.iter().zip(&panels) {
            let Some(selector) = &cell.selector else { continue };
            let (c, gamma) = (cell.config.c, cell.config.gamma);
            let title = format!("C {c} gamma {gamma}: {:.1} %", cell.test_accuracy * 100.0);
            region_panel(panel, &title, selector, &region, (&test_x, &test_y))?;
        }
        Ok(())
    })
}

struct Region {
    cy: f64,
    yaw: f64,
    pitch: (f64, f64),
}

const CELLS: (usize, usize) = (48, 32);

fn region_panel(
    area: &Area,
    title: &str,
    selector: &ArmSelector,
    region: &Region,
    test: (&[[f64; 4]], &[Arm]),
) -> Result<(), DrawError> {
    let (p0, p1) = region.pitch;
    let mut chart = ChartBuilder::on(area)
        .caption(title, text(14))
        .margin(6)
        .x_label_area_size(25)
        .y_label_area_size(40)
        .build_cartesian_2d(0.0..320.0, p0..p1)?;
    chart.configure_mesh().disable_mesh().x_desc("Cx").y_desc("Hp").label_style(text(11)).draw()?;
    let (dx, dp) = (320.0 / CELLS.0 as f64, (p1 - p0) / CELLS.1 as f64);
    let cells = (0..CELLS.0).flat_map(|i| (0..CELLS.1).map(move |j| (i, j)));
    let shaded = cells.map(|(i, j)| {
        let (x, p) = (i as f64 * dx, p0 + j as f64 * dp);
        let arm = selector.choose(&[x + dx / 2.0, region.cy, p + dp / 2.0, region.yaw]);
        Rectangle::new([(x, p), (x + dx, p + dp)], arm_color(arm).mix(0.25).filled())
    });
    chart.draw_series(shaded)?;
    let points =
        test.0.iter().zip(test.1).map(|(f, arm)| Circle::new((f[0], f[2]), 2, arm_color(*arm).filled()));
    chart.draw_series(points)?;
    Ok(())
}

fn arm_color(arm: Arm) -> RGBColor {
    if arm == Arm::Left {
        BLUE
    } else {
        ORANGE
    }
}

/// One network's training losses, for the curves and the report.
#[derive(Debug)]
pub struct Curve {
    pub name: String,
    pub final_loss: f64,
    /// The best validation loss, when the network was validated.
    pub best_validation: Option<f64>,
    pub kept_iteration: usize,
    pub stopped_at: usize,
    pub wall_secs: f64,
}

/// Training loss of one-to-many against sequence-to-sequence, per arm, from the model cards.
fn loss_figure(models: &Models, path: &Path) -> Result<Vec<Curve>, FigureError> {
    let mut series = Vec::new();
    let mut curves = Vec::new();
    let pairs = [("one-to-many", Some(&models.main)), ("sequence-to-sequence", models.seq2seq.as_ref())];
    for (k, (mode, pair)) in pairs.iter().enumerate() {
        for model in pair.iter().flat_map(|pair| pair.iter()) {
            let (arm, training) = (model.card.arm, &model.card.training);
            let name = format!("{arm:?} arm, {mode}");
            let points: Vec<(f64, f64)> =
                training.losses.iter().map(|(i, l)| (*i as f64, f64::from(*l))).collect();
            let final_loss = points.last().map_or(f64::NAN, |p| p.1);
            let best_validation = training.validation_losses.iter().map(|(_, l)| *l).reduce(f64::min);
            curves.push(Curve {
                name: name.clone(),
                final_loss,
                best_validation,
                kept_iteration: training.best_iteration,
                stopped_at: training.stopped_at,
                wall_secs: training.wall_secs,
            });
            series.push(Line { name, points, color: PALETTE[2 * k + arm_index(arm)] });
        }
    }
    save_png(path, (900, 500), |root| {
        lines(root, "Training loss (MSE, normalised)", ("iteration", "loss"), &series)
    })?;
    Ok(curves)
}

fn stats_row(out: &mut String, name: &str, stats: Option<&ErrorStats>, paper: &str) {
    match stats {
        Some(s) => {
            let _ = writeln!(
                out,
                "| {name} | {} | {:.2} | {:.2} | {:.2} | {paper} |",
                s.count, s.mean_error_mm, s.variance, s.max_error_mm
            );
        }
        None => {
            let _ = writeln!(out, "| {name} | not trained | | | | {paper} |");
        }
    }
}

fn markdown(e: &Evaluation, curves: Vec<Curve>) -> String {
    let m = &e.metrics;
    let mut out = String::new();
    let _ = writeln!(out, "# Evaluation of `{}`\n", e.dir.display());
    let _ = writeln!(
        out,
        "Written by `graspflow eval --model {} --report <dir>`. Errors are distances (mm) between the {} point \
         of the generated final joint angles and of the demonstrated ones, by forward kinematics.\n",
        e.dir.display(),
        m.tool_point
    );
    error_table(&mut out, e);
    let _ = writeln!(
        out,
        "\nArm selector: RBF SVM, C = {}, gamma = {}: test accuracy {:.1} % on {} held-out images.\n",
        m.svm.c,
        m.svm.gamma,
        m.svm.test_accuracy * 100.0,
        e.dataset.test.len()
    );
    network_table(&mut out, &curves);
    figures(&mut out);
    let _ = writeln!(
        out,
        "\nComparison networks: `{ORIGINAL_DIR}/`, `{SEQ2SEQ_DIR}/`, `{HELDOUT_DIR}/` in the model folder."
    );
    out
}

/// Each error set against the paper's numbers, and which positions were held out.
fn error_table(out: &mut String, e: &Evaluation) {
    let m = &e.metrics;
    let _ = writeln!(
        out,
        "| set | n | mean (mm) | variance (mm^2) | max (mm) | paper |\n|---|---|---|---|---|---|"
    );
    stats_row(out, "left arm, held-out images", Some(&m.left), "6.35 / 14.07");
    stats_row(out, "right arm, held-out images", Some(&m.right), "7.07 / 23.74");
    stats_row(out, "1000 perturbed starts", Some(&m.perturbation), "max 12.4");
    let far = m.heldout_positions.as_ref().map(|h| &h.stats);
    stats_row(out, "held-out table positions", far, "");
    stats_row(out, "un-augmented data", m.original_data.as_ref(), "worse than augmented");
    stats_row(out, "un-augmented, perturbed starts", m.original_data_perturbation.as_ref(), "");
    stats_row(
        out,
        "sequence-to-sequence (fed its own points)",
        m.sequence_to_sequence.as_ref(),
        "unsuitable trajectories",
    );
    if let Some(h) = &m.heldout_positions {
        let _ = writeln!(
            out,
            "\nHeld-out positions (indices into the marked grid, never trained on): {:?}.",
            h.positions
        );
    }
}

/// Each network's training: where early stopping kept it, its losses and its time.
fn network_table(out: &mut String, curves: &[Curve]) {
    let _ = writeln!(
        out,
        "| network | kept iteration | stopped at | final training loss | best validation loss | wall time (s) |\n\
         |---|---|---|---|---|---|"
    );
    for c in curves {
        let validation = c.best_validation.map_or_else(|| "not validated".into(), |v| format!("{v:.3e}"));
        let _ = writeln!(
            out,
            "| {} | {} | {} | {:.3e} | {validation} | {:.0} |",
            c.name, c.kept_iteration, c.stopped_at, c.final_loss, c.wall_secs
        );
    }
}

fn figures(out: &mut String) {
    let list = [
        ("fig6_errors.png", "Error distributions per arm on held-out images, and on held-out table positions (paper Fig. 6)."),
        ("fig7_trajectories.png", "Trajectories from 8 random initial states (within 0.2 rad) converging to the demonstrated final state, black (Fig. 7)."),
        ("fig9_svm_regions.png", "SVM decision regions in (Cx, HeadPitch) for a grid of C and gamma, Cy and HeadYaw at their test means; test images as dots (Fig. 9)."),
        ("fig10_augmented_vs_original.png", "Augmented against original training data (Fig. 10)."),
        ("fig11_perturbation.png", "Errors from 1000 perturbed initial states (Fig. 11)."),
        ("fig3_loss_curves.png", "Training loss, one-to-many against sequence-to-sequence (the Fig. 3 discussion)."),
        ("training.png", "Training and validation losses of the augmented and un-augmented networks with the iteration early stopping kept, and the learning-rate schedule each followed."),
    ];
    for (file, caption) in list {
        let _ = writeln!(out, "\n![{caption}]({file})\n\n{caption}");
    }
}
