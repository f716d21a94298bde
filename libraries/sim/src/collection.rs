//! The paper's collection in the simulator: the scripted person demonstrates at each of the 24
//! marked positions and each head view is rendered, seeded, in order.

use crate::camera::Intrinsics;
use crate::demonstrator::{
    views_per_position, Demonstration, DemonstrationError, Demonstrator, DemonstratorConfig,
};
use crate::render::{Frame, Lighting, Renderer};
use crate::scene::marked_positions;
use crate::Rng;
use graspflow_robot::Pepper;

/// One rendered view of a demonstration.
#[derive(Debug)]
pub struct SimView<'a> {
    pub position: usize,
    pub demonstration: &'a Demonstration,
    pub head_yaw_rad: f64,
    pub head_pitch_rad: f64,
    pub frame: Frame,
}

/// `images` views over the marked positions, demonstrated by the person `config` describes, each
/// handed to `visit` in order.
pub fn for_each_view<E: From<DemonstrationError>>(
    pepper: &Pepper,
    config: DemonstratorConfig,
    images: usize,
    seed: u64,
    mut visit: impl FnMut(SimView) -> Result<(), E>,
) -> Result<(), E> {
    let renderer = Renderer::new(pepper.clone(), Intrinsics::default());
    let mut demonstrator = Demonstrator::new(pepper, &renderer, config, seed);
    let mut rng = Rng::new(seed ^ 0xc011_ec75);
    let positions = marked_positions();
    for (position, (placement, views)) in
        positions.iter().zip(views_per_position(images, positions.len())).enumerate()
    {
        let demonstration = demonstrator.demonstrate(*placement, views)?;
        for &(head_yaw_rad, head_pitch_rad) in &demonstration.head_views_rad {
            let lighting = Lighting { gain: rng.range(0.85, 1.15), noise_std: 2.0 };
            let cube = Some(*placement);
            let frame =
                renderer.render(head_yaw_rad, head_pitch_rad, cube, &lighting, rng.uniform().to_bits());
            visit(SimView { position, demonstration: &demonstration, head_yaw_rad, head_pitch_rad, frame })?;
        }
    }
    Ok(())
}
