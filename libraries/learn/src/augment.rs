//! The paper's augmentation: many initial states near the demonstrated one, each joined to the
//! demonstrated final state by a cubic. As the paper words it ("randomly changing the initial state
//! within a small range"), the demonstrated state and uniform random ones within +-0.2 rad, seeded
//! per image (what `graspflow train` uses by default); or every combination of {-0.2, 0, +0.2} rad
//! on the five arm joints (3^5 = 243, this type's `Default`).

use crate::trajectory::{Point, JOINTS};

/// Arm joints perturbed; the hand (the sixth value) keeps its demonstrated start.
pub const ARM_JOINTS: usize = 5;

#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum Perturbation {
    /// Every combination of {-step, 0, +step} on each arm joint: 3^5 = 243 states.
    Grid { step_rad: f64 },
    /// The demonstrated state, then `count - 1` states uniform within +-`range_rad` per joint,
    /// from `seed` (mixed with the image's index when a dataset is built).
    Random { range_rad: f64, count: usize, seed: u64 },
    /// The demonstrated initial state only (the un-augmented data).
    None,
}

impl Default for Perturbation {
    fn default() -> Self {
        Self::grid()
    }
}

impl Perturbation {
    /// The grid of the paper's range: every combination of {-0.2, 0, +0.2} rad.
    pub fn grid() -> Self {
        Self::Grid { step_rad: 0.2 }
    }

    /// The paper's range and count, drawn at random: 243 states within +-0.2 rad.
    pub fn random(seed: u64) -> Self {
        Self::Random { range_rad: 0.2, count: 243, seed }
    }

    /// The perturbation of image `image`: random draws differ from image to image.
    pub fn for_image(&self, image: usize) -> Self {
        match *self {
            Self::Random { range_rad, count, seed } => Self::Random {
                range_rad,
                count,
                seed: seed ^ (image as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15),
            },
            other => other,
        }
    }
}

/// The initial states the perturbation gives around `initial`, the unperturbed one first for a grid.
pub fn initial_states(initial: &Point, perturbation: &Perturbation) -> Vec<Point> {
    match *perturbation {
        Perturbation::Grid { step_rad } => (0..3usize.pow(ARM_JOINTS as u32))
            .map(|code| {
                let mut state = *initial;
                let mut rest = code;
                for angle in state.iter_mut().take(ARM_JOINTS) {
                    // Digit 0 is no change, so code 0 is the demonstrated state itself.
                    *angle += [0.0, -step_rad, step_rad][rest % 3];
                    rest /= 3;
                }
                state
            })
            .collect(),
        Perturbation::Random { range_rad, count, seed } => {
            let mut rng = SplitMix(seed);
            let drawn = (1..count).map(|_| {
                let mut state = *initial;
                for angle in state.iter_mut().take(ARM_JOINTS) {
                    *angle += (rng.uniform() * 2.0 - 1.0) * range_rad;
                }
                state
            });
            std::iter::once(*initial).take(count).chain(drawn).collect()
        }
        Perturbation::None => vec![*initial],
    }
}

/// splitmix64: the same small seeded generator as the simulator's.
#[derive(Debug)]
pub struct SplitMix(pub u64);

impl SplitMix {
    pub fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    pub fn below(&mut self, n: usize) -> usize {
        ((self.uniform() * n as f64) as usize).min(n.saturating_sub(1))
    }
}

const _: () = assert!(ARM_JOINTS < JOINTS);
