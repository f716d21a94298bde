//! The gaze's search raster sees the whole workspace: every placement of the demonstrated band
//! widened past the `extrapolate` mode's 15 mm (a 1 cm grid over x 0.205..0.295 m, |y| up to
//! 0.295 m) shows its mark at least 10 px inside the image from some view, and already from the
//! raster's first row, so a search of the table ends within its first three views.

use graspflow_gaze::{scan_pattern, GazeConfig};
use graspflow_robot::Pepper;
use graspflow_sim::camera::Intrinsics;
use graspflow_sim::render::Renderer;
use graspflow_sim::scene::Placement;

#[test]
fn the_first_row_of_the_search_sees_every_placement() {
    let renderer = Renderer::new(Pepper::load_default().expect("committed URDF"), Intrinsics::default());
    let config = GazeConfig::default();
    let views = scan_pattern(config.yaw_range_rad, config.pitch_range_rad);
    for i in 0..10 {
        for j in 0..60 {
            let placement = Placement::at(0.205 + 0.01 * f64::from(i), -0.295 + 0.01 * f64::from(j));
            let first = views.iter().position(|(yaw, pitch)| {
                renderer
                    .project(*yaw, *pitch, &placement.mark_centre())
                    .is_some_and(|p| (10.0..310.0).contains(&p.x) && (10.0..230.0).contains(&p.y))
            });
            assert!(
                first.is_some_and(|view| view < 3),
                "{placement:?} first seen in view {first:?} of {views:?}"
            );
        }
    }
}
