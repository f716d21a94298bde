//! `graspflow eval --by-position`: the main networks' errors grouped by the table position the
//! cube stood at. A position whose demonstration is off shows at every image and start drawn
//! there, which the means over all positions hide.

use crate::folder::DatasetFile;
use crate::measure::{measured, perturbed_starts, BOTH};
use crate::metrics::{ErrorStats, Errors};
use graspflow_robot::Arm;
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// One position's errors in each of the four sets that have them.
#[derive(Debug, Default)]
struct PositionErrors {
    arms: Vec<Arm>,
    training_images: Vec<f64>,
    held_out_images: Vec<f64>,
    perturbed_starts: Vec<f64>,
    never_shown: Vec<f64>,
}

/// Every error of `errors` that belongs to a sample, by that sample's table position.
fn group(dataset: &DatasetFile, errors: &Errors) -> BTreeMap<usize, PositionErrors> {
    let samples = &dataset.samples;
    let mut positions: BTreeMap<usize, PositionErrors> = BTreeMap::new();
    let mut add = |indices: Vec<usize>, errors: &[f64], pick: fn(&mut PositionErrors) -> &mut Vec<f64>| {
        for (index, error) in indices.into_iter().zip(errors) {
            let entry = positions.entry(samples[index].position).or_default();
            if !entry.arms.contains(&samples[index].arm) {
                entry.arms.push(samples[index].arm);
            }
            pick(entry).push(*error);
        }
    };
    let test = &dataset.test;
    add(measured(samples, &dataset.train, &BOTH), &errors.training, |p| &mut p.training_images);
    add(measured(samples, test, &[Arm::Left]), &errors.left, |p| &mut p.held_out_images);
    add(measured(samples, test, &[Arm::Right]), &errors.right, |p| &mut p.held_out_images);
    let starts = perturbed_starts(dataset).into_iter().map(|(index, _)| index).collect();
    add(starts, &errors.perturbation, |p| &mut p.perturbed_starts);
    if let Some(split) = &dataset.heldout_positions {
        add(measured(samples, &split.test, &BOTH), &errors.heldout_positions, |p| &mut p.never_shown);
    }
    positions
}

/// The table `graspflow eval --by-position` prints: a row per position, each set's n, mean and
/// max.
pub fn table(dataset: &DatasetFile, errors: &Errors) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "by table position (final hand-position error, mm; never shown: the held-out-position networks):"
    );
    let _ = writeln!(
        out,
        "  position  arm         training images     held-out images     perturbed starts    never shown"
    );
    let _ = writeln!(
        out,
        "  {:>8}  {:<10} {}",
        "",
        "",
        ["n   mean    max"; 4].map(|h| format!("{h:>18}")).join(" ")
    );
    for (position, errors) in group(dataset, errors) {
        let arms: Vec<String> = errors.arms.iter().map(|arm| format!("{arm:?}").to_lowercase()).collect();
        let sets =
            [&errors.training_images, &errors.held_out_images, &errors.perturbed_starts, &errors.never_shown];
        let cells = sets.map(|set| cell(set)).join(" ");
        let _ = writeln!(out, "  {position:>8}  {:<10} {cells}", arms.join(","));
    }
    out
}

/// n, mean and max of one set, or a dash where the position has none.
fn cell(errors: &[f64]) -> String {
    let text = if errors.is_empty() {
        "-".to_string()
    } else {
        let stats = ErrorStats::of(errors);
        format!("{:>4} {:>6.2} {:>6.2}", stats.count, stats.mean_error_mm, stats.max_error_mm)
    };
    format!("{text:>18}")
}
