//! What one image of a demonstration shows, and how images become samples: shared by collections
//! (the simulator's, through the command line) and the reading of a recording (`demos`).

use graspflow_learn::dataset::Sample;
use graspflow_learn::trajectory::Point;
use graspflow_robot::Arm;
use graspflow_vision::{DetectError, DetectorConfig, ImageView, MarkerDetector, RustDetector};

/// One view of a demonstration: what it shows and its rgb8 frame.
#[derive(Debug)]
pub struct View<'a> {
    pub shown: Shown,
    pub image: ImageView<'a>,
}

/// What one image teaches, before its mark is detected.
#[derive(Clone, Debug)]
pub struct Shown {
    pub position: usize,
    pub arm: Arm,
    pub head_yaw_rad: f64,
    pub head_pitch_rad: f64,
    pub initial: Point,
    pub final_angles: Point,
}

/// Turns images into samples with the detector; frames without a detection are counted.
#[derive(Debug)]
pub struct SampleMaker {
    detector: RustDetector,
    pub samples: Vec<Sample>,
    pub missed: usize,
}

impl Default for SampleMaker {
    fn default() -> Self {
        Self::new()
    }
}

impl SampleMaker {
    pub fn new() -> Self {
        Self { detector: RustDetector::new(DetectorConfig::default()), samples: Vec::new(), missed: 0 }
    }

    pub fn add(&mut self, shown: &Shown, image: &ImageView) -> Result<(), DetectError> {
        let found = self.detector.detect(image)?;
        let index = self.samples.len() + self.missed;
        if !found.found {
            self.missed += 1;
            return Ok(());
        }
        self.samples.push(Sample {
            image: index,
            position: shown.position,
            arm: shown.arm,
            cx: found.cx,
            cy: found.cy,
            head_pitch: shown.head_pitch_rad,
            head_yaw: shown.head_yaw_rad,
            initial: shown.initial,
            final_angles: shown.final_angles,
        });
        Ok(())
    }
}
