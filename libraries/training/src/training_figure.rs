//! `eval --report`'s training figure: each network's training and validation losses with the
//! iteration whose variables were kept (early stopping's choice), and the learning rate they
//! followed until they stopped.

use crate::metrics::Models;
use crate::plots::{lines, Line, PALETTE};
use graspflow_figures::canvas::{save_png, FigureError};
use graspflow_learn::store::TrajectoryModel;
use graspflow_learn::train::TrainingReport;
use std::path::Path;

/// The rate is drawn at every this many iterations.
const RATE_EVERY: usize = 50;

pub fn training_figure(models: &Models, path: &Path) -> Result<(), FigureError> {
    let original = models.original.as_ref();
    save_png(path, (1650, 480), |root| {
        let panels = root.split_evenly((1, 3));
        lines(&panels[0], "Augmented: loss (MSE)", ("iteration", "loss"), &loss_lines(&models.main))?;
        let plain = original.map(loss_lines).unwrap_or_default();
        lines(&panels[1], "Un-augmented: loss (MSE)", ("iteration", "loss"), &plain)?;
        let networks = models.main.iter().map(|m| ("augmented", m));
        let networks = networks.chain(original.into_iter().flatten().map(|m| ("un-augmented", m)));
        let rates: Vec<Line> = networks.enumerate().map(|(k, (set, m))| rate_line(set, m, k)).collect();
        lines(&panels[2], "Learning rate", ("iteration", "rate"), &rates)
    })
}

/// Per arm: the mini-batch loss, the validation loss, and a vertical line at the kept iteration.
fn loss_lines(pair: &[TrajectoryModel; 2]) -> Vec<Line> {
    let mut out = Vec::new();
    for (k, model) in pair.iter().enumerate() {
        let (arm, report) = (model.card.arm, &model.card.training);
        let training: Vec<(f64, f64)> =
            report.losses.iter().map(|(i, l)| (*i as f64, f64::from(*l))).collect();
        let validation: Vec<(f64, f64)> =
            report.validation_losses.iter().map(|(i, l)| (*i as f64, *l)).collect();
        let kept = kept_marker(report, &training, &validation);
        out.push(Line { name: format!("{arm:?}, training"), points: training, color: PALETTE[3 * k] });
        out.push(Line {
            name: format!("{arm:?}, validation"),
            points: validation,
            color: PALETTE[3 * k + 1],
        });
        out.push(Line {
            name: format!("{arm:?}, kept at {}", report.best_iteration),
            points: kept,
            color: PALETTE[3 * k + 2],
        });
    }
    out
}

/// A vertical line at the kept iteration, over the range of both curves.
fn kept_marker(
    report: &TrainingReport,
    training: &[(f64, f64)],
    validation: &[(f64, f64)],
) -> Vec<(f64, f64)> {
    let values = training.iter().chain(validation).map(|p| p.1).filter(|v| *v > 0.0);
    let (low, high) = values.fold((f64::MAX, f64::MIN_POSITIVE), |(lo, hi), v| (lo.min(v), hi.max(v)));
    let x = report.best_iteration as f64;
    vec![(x, low), (x, high)]
}

fn rate_line(set: &str, model: &TrajectoryModel, k: usize) -> Line {
    let report = &model.card.training;
    let config = &report.config;
    let points = (1..=report.stopped_at)
        .step_by(RATE_EVERY)
        .chain([report.stopped_at])
        .map(|i| (i as f64, config.schedule.at(i, config.iterations, config.learning_rate)))
        .collect();
    Line {
        name: format!("{:?}, {set} (stopped at {})", model.card.arm, report.stopped_at),
        points,
        color: PALETTE[k],
    }
}
