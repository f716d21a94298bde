//! Which samples, and from which starts, each set of errors is measured on: shared by the
//! evaluation and by what groups or draws its errors, so they pair each error with its sample.

use crate::folder::DatasetFile;
use graspflow_learn::augment::SplitMix;
use graspflow_learn::dataset::Sample;
use graspflow_learn::trajectory::Point;
use graspflow_robot::Arm;

pub const BOTH: [Arm; 2] = [Arm::Left, Arm::Right];

pub fn features_and_arms(dataset: &DatasetFile, indices: &[usize]) -> (Vec<[f64; 4]>, Vec<Arm>) {
    indices.iter().map(|i| (dataset.samples[*i].features(), dataset.samples[*i].arm)).unzip()
}

/// The index of an arm's model in a left-right pair.
pub fn arm_index(arm: Arm) -> usize {
    usize::from(arm == Arm::Right)
}

/// The `indices` whose samples are of one of `arms`, in order: those an error set measures.
pub fn measured(samples: &[Sample], indices: &[usize], arms: &[Arm]) -> Vec<usize> {
    indices.iter().copied().filter(|i| arms.contains(&samples[*i].arm)).collect()
}

/// `initial` with each arm joint moved uniformly within +-0.2 rad (the hand left as it is).
pub fn perturbed(initial: &Point, rng: &mut SplitMix) -> Point {
    let mut start = *initial;
    for angle in start.iter_mut().take(5) {
        *angle += (rng.uniform() * 2.0 - 1.0) * 0.2;
    }
    start
}

/// 1000 initial states perturbed within +-0.2 rad per joint, spread over the test samples.
pub fn perturbed_starts(dataset: &DatasetFile) -> Vec<(usize, Point)> {
    let mut rng = SplitMix(0x0070_e27b);
    (0..1000)
        .map(|_| {
            let index = dataset.test[rng.below(dataset.test.len())];
            (index, perturbed(&dataset.samples[index].initial, &mut rng))
        })
        .collect()
}
