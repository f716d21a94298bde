//! Demonstration samples and the trajectories made from them: one sample per demonstration image,
//! {Cx, Cy, HeadPitch, HeadYaw} seen in it, the demonstrated arm with its initial and final states.

use crate::augment::{initial_states, Perturbation, SplitMix};
use crate::trajectory::{cubic, Point, POINTS};
use graspflow_robot::Arm;
use serde::{Deserialize, Serialize};

/// The view features that open each input: Cx, Cy, Hp, Hy.
pub const VIEW_FEATURES: usize = 4;
/// Values of the first trajectory point fed to the GRU: the view features, then J0 (six joints).
pub const INPUTS: usize = VIEW_FEATURES + crate::trajectory::JOINTS;
/// Points the GRU generates: all but the first.
pub const GENERATED: usize = POINTS - 1;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Index of the image in its recording.
    pub image: usize,
    /// Index of the table position the cube stood at.
    pub position: usize,
    pub arm: Arm,
    /// The mark's centroid as the detector found it, pixels.
    pub cx: f64,
    pub cy: f64,
    pub head_pitch: f64,
    pub head_yaw: f64,
    pub initial: Point,
    pub final_angles: Point,
}

impl Sample {
    /// The SVM's features, in the paper's order {Cx, Cy, HeadPitch, HeadYaw}.
    pub fn features(&self) -> [f64; 4] {
        [self.cx, self.cy, self.head_pitch, self.head_yaw]
    }

    /// The GRU's input for a trajectory from `start`.
    pub fn input(&self, start: &Point) -> [f64; INPUTS] {
        let mut input = [0.0; INPUTS];
        input[..4].copy_from_slice(&self.features());
        input[4..].copy_from_slice(start);
        input
    }
}

/// GRU training pairs: the first point's input and the 20 points after it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trajectories {
    pub inputs: Vec<[f64; INPUTS]>,
    pub targets: Vec<[Point; GENERATED]>,
}

impl Trajectories {
    /// One cubic per sample and perturbed initial state, to the sample's final state.
    pub fn build<'a>(samples: impl IntoIterator<Item = &'a Sample>, perturbation: &Perturbation) -> Self {
        let mut out = Self::default();
        for sample in samples {
            for start in initial_states(&sample.initial, &perturbation.for_image(sample.image)) {
                let points = cubic(&start, &sample.final_angles);
                out.inputs.push(sample.input(&start));
                out.targets.push(std::array::from_fn(|k| points[k + 1]));
            }
        }
        out
    }

    pub fn len(&self) -> usize {
        self.inputs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.inputs.is_empty()
    }
}

/// Test and training samples (indices into `samples`).
#[derive(Clone, Debug, PartialEq)]
pub struct Split {
    pub train: Vec<usize>,
    pub test: Vec<usize>,
}

/// A seeded split by image: `test_fraction` of the images are held out.
pub fn split_by_image(samples: &[Sample], test_fraction: f64, seed: u64) -> Split {
    split_count(samples.len(), test_fraction, seed)
}

/// [`split_by_image`] of `count` items, by index.
pub fn split_count(count: usize, test_fraction: f64, seed: u64) -> Split {
    let mut order: Vec<usize> = (0..count).collect();
    let mut rng = SplitMix(seed);
    for i in (1..order.len()).rev() {
        order.swap(i, rng.below(i + 1));
    }
    let test_count = (count as f64 * test_fraction).round() as usize;
    let mut test = order[..test_count].to_vec();
    let mut train = order[test_count..].to_vec();
    test.sort_unstable();
    train.sort_unstable();
    Split { train, test }
}

/// Every image of the `held_out` positions is held out: generalisation to places never shown.
pub fn split_by_position(samples: &[Sample], held_out: &[usize]) -> Split {
    let (test, train) = (0..samples.len()).partition(|&i| held_out.contains(&samples[i].position));
    Split { train, test }
}
