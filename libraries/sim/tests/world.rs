//! The compliant body, the world's determinism and grasp judgement, and the scripted demonstrator.

use graspflow_robot::{ik, Arm, Pepper, ToolPoint, ARM_JOINTS};
use graspflow_schemas::builtin_interfaces::Time;
use graspflow_sim::body::{Body, Compliance, UnknownJoint};
use graspflow_sim::camera::Intrinsics;
use graspflow_sim::demonstrator::{views_per_position, Demonstrator, DemonstratorConfig};
use graspflow_sim::render::Renderer;
use graspflow_sim::scene::{marked_positions, Placement};
use graspflow_sim::world::{World, WorldConfig, ENVELOPE_LATERAL_M};

fn pepper() -> Pepper {
    Pepper::load_default().expect("URDF")
}

fn world(seed: u64) -> World {
    let pepper = pepper();
    let renderer = Renderer::new(pepper.clone(), Intrinsics::default());
    World::new(pepper, renderer, WorldConfig { seed, ..WorldConfig::default() })
}

#[test]
fn a_joint_lags_behind_its_command_then_arrives() {
    let mut body = Body::new(&pepper(), Compliance::default(), 1);
    body.command("LElbowYaw", -0.5).expect("joint");
    let start = body.angle_rad("LElbowYaw").expect("joint");
    for _ in 0..10 {
        body.step(0.005);
    }
    let after_50_ms = body.angle_rad("LElbowYaw").expect("joint");
    assert!(after_50_ms > start && after_50_ms < -0.6, "lagging: {start} -> {after_50_ms}");
    for _ in 0..400 {
        body.step(0.005);
    }
    let settled = body.angle_rad("LElbowYaw").expect("joint");
    assert!((settled + 0.5).abs() < 0.005, "arrived within the disturbance: {settled}");
    assert!(body.arm_settled(Arm::Left, 0.01, 0.05));
}

#[test]
fn a_horizontal_arm_sags_below_its_command() {
    let mut body = Body::new(&pepper(), Compliance { disturbance_std_rad: 0.0, ..Compliance::default() }, 1);
    body.command("RShoulderPitch", 0.0).expect("joint");
    for _ in 0..400 {
        body.step(0.005);
    }
    let sag = body.angle_rad("RShoulderPitch").expect("joint");
    assert!((sag - Compliance::default().shoulder_sag_rad).abs() < 1e-4, "sag {sag}");
}

#[test]
fn commands_beyond_the_limits_are_held_at_the_limit() {
    let pepper = pepper();
    let mut body = Body::new(&pepper, Compliance::default(), 3);
    assert_eq!(body.command("LShoulderRoll", 3.0), Ok(true));
    assert_eq!(body.command("HeadPitch", 0.1), Ok(false));
    assert_eq!(body.command("LKnee", 0.0), Err(UnknownJoint("LKnee".into())));
    for _ in 0..600 {
        body.step(0.005);
        for joint in pepper.body_joints() {
            let angle = body.angle_rad(&joint.name).expect("known joint");
            assert!(
                (joint.limits.lower_rad..=joint.limits.upper_rad).contains(&angle),
                "{} at {angle}",
                joint.name
            );
        }
    }
    let upper = pepper.limits(Arm::Left)[1].1;
    assert!((body.angle_rad("LShoulderRoll").expect("joint") - upper).abs() < 0.01);
}

#[test]
fn joint_states_name_every_body_joint_in_urdf_order() {
    let state = Body::new(&pepper(), Compliance::default(), 0).joint_state(Time::default());
    assert_eq!(state.name.len(), 2 + 2 * (ARM_JOINTS + 1));
    assert_eq!(&state.name[..3], ["HeadYaw", "HeadPitch", "LShoulderPitch"]);
    assert_eq!(state.name.last().map(String::as_str), Some("RHand"));
    assert_eq!(state.position.len(), state.name.len());
}

/// The same commands on two worlds of one seed; returns what they published.
fn scripted_run(seed: u64) -> (Vec<Vec<f64>>, Vec<Vec<u8>>) {
    let mut world = world(seed);
    world.place_cube(Some(marked_positions()[5]));
    world.body_mut().command("HeadPitch", 0.3).expect("joint");
    world.body_mut().command("LShoulderPitch", 0.6).expect("joint");
    let mut states = Vec::new();
    let mut frames = Vec::new();
    for tick in 0..40 {
        world.step(0.02);
        states.push(world.body_mut().joint_state(Time::default()).position);
        if tick % 10 == 0 {
            frames.push(world.render().rgb);
        }
    }
    (states, frames)
}

#[test]
fn one_seed_gives_identical_joint_states_and_frames() {
    let (states_a, frames_a) = scripted_run(7);
    let (states_b, frames_b) = scripted_run(7);
    assert_eq!(states_a, states_b);
    assert!(frames_a == frames_b, "frames differ between two runs of seed 7");
    let (states_c, frames_c) = scripted_run(8);
    assert_ne!(states_a, states_c, "another seed, other disturbances");
    assert!(frames_a != frames_c, "another seed, other noise");
}

#[test]
fn demonstrations_end_within_a_centimetre_of_the_cube_on_the_expected_arm() {
    let pepper = pepper();
    let renderer = Renderer::new(pepper.clone(), Intrinsics::default());
    let config = DemonstratorConfig::default();
    let mut demonstrator = Demonstrator::new(&pepper, &renderer, config, 11);
    let positions = marked_positions();
    let views = views_per_position(574, positions.len());
    let mut images = 0;
    for (placement, views) in positions.iter().zip(views) {
        let demo = demonstrator.demonstrate(*placement, views).expect("every marked position is reachable");
        let expected = if placement.y_m > 0.0 { Arm::Left } else { Arm::Right };
        assert_eq!(demo.arm, expected, "{placement:?}");
        let angles: [f64; ARM_JOINTS] = std::array::from_fn(|i| demo.final_angles[i]);
        assert!(ik::within_limits(&pepper, demo.arm, &angles), "{placement:?}: {angles:?}");
        let hand = pepper.torso_from_hand(demo.arm, &angles, ToolPoint::NaoqiHand);
        let error_m = (hand - placement.grasp_point()).norm();
        assert!(error_m < 0.01, "{placement:?}: hand {:.1} mm from the grasp point", error_m * 1000.0);
        for (yaw, pitch) in &demo.head_views_rad {
            assert!(renderer.project(*yaw, *pitch, &placement.mark_centre()).is_some());
        }
        images += demo.head_views_rad.len();
    }
    assert_eq!(images, 574);
}

#[test]
fn the_overlap_band_uses_both_arms_and_the_initial_states_allow_the_augmentation() {
    let pepper = pepper();
    let renderer = Renderer::new(pepper.clone(), Intrinsics::default());
    let mut demonstrator = Demonstrator::new(&pepper, &renderer, DemonstratorConfig::default(), 5);
    let middle = Placement::at(0.2, 0.0);
    let arms: Vec<Arm> = (0..40).map(|_| demonstrator.choose_arm(&middle)).collect();
    assert!(arms.contains(&Arm::Left) && arms.contains(&Arm::Right));
    for arm in [Arm::Left, Arm::Right] {
        let initial = demonstrator.initial_state(arm);
        let limits = pepper.limits(arm);
        for (joint, (lower, upper)) in limits.iter().enumerate() {
            let angle = initial[joint];
            assert!(angle - 0.2 >= *lower && angle + 0.2 <= *upper, "{arm:?} joint {joint} at {angle}");
        }
    }
}

#[test]
fn a_demonstrated_pose_commanded_to_the_arm_is_a_successful_grasp() {
    let mut world = world(2);
    let pepper = world.pepper().clone();
    let placement = marked_positions()[13];
    world.place_cube(Some(placement));
    let renderer = Renderer::new(pepper.clone(), Intrinsics::default());
    let mut demonstrator = Demonstrator::new(&pepper, &renderer, DemonstratorConfig::default(), 2);
    let demo = demonstrator.demonstrate(placement, 1).expect("reachable");
    world.body_mut().place_arm(demo.arm, &demo.initial);
    world.reset_clearance();
    assert!(
        world.outcome(demo.arm).is_some_and(|o| !o.success),
        "at the start, the hand is far from the cube"
    );
    for (name, angle) in demo.arm.joint_names().iter().zip(demo.final_angles) {
        world.body_mut().command(name, angle).expect("joint");
    }
    world.step(2.0);
    let outcome = world.outcome(demo.arm).expect("a cube");
    assert!(outcome.success, "{outcome:?}");
    assert!(outcome.lateral_error_mm < ENVELOPE_LATERAL_M * 1000.0 / 2.0, "{outcome:?}");
    assert_eq!(world.contact().collision(demo.arm), None, "the demonstrated motion touches nothing");
    let clearance = world.contact().clearance(demo.arm).expect("judged");
    assert!(clearance.clearance_m > 0.0, "{clearance:?}");
}

#[test]
fn an_arm_swung_down_from_its_rest_posture_goes_through_the_table() {
    let mut world = world(2);
    world.place_cube(Some(marked_positions()[13]));
    world.reset_clearance();
    // From hanging at the side (under the table's near edge) straight to a grasp: the old start.
    for (name, angle) in Arm::Left.joint_names().iter().zip([0.17, 0.47, -0.04, -0.9, -0.09]) {
        world.body_mut().command(name, angle).expect("joint");
    }
    world.step(2.0);
    let hit = world.contact().collision(Arm::Left).expect("a collision");
    assert_eq!(hit.obstacle, "table", "{hit:?}");
    assert!(hit.depth_m > 0.0 && hit.at_secs > 0.0 && hit.at_secs < 2.0, "{hit:?}");
}

#[test]
fn an_arm_pushed_into_the_table_is_a_collision() {
    let mut world = world(2);
    let placement = marked_positions()[13];
    world.place_cube(Some(placement));
    let renderer = Renderer::new(world.pepper().clone(), Intrinsics::default());
    let pepper = world.pepper().clone();
    let demo = Demonstrator::new(&pepper, &renderer, DemonstratorConfig::default(), 2)
        .demonstrate(placement, 1)
        .expect("reachable");
    let mut low = demo.final_angles;
    for (name, angle) in demo.arm.joint_names().iter().zip(low) {
        world.body_mut().command(name, angle).expect("joint");
    }
    world.body_mut().place_arm(demo.arm, &demo.final_angles);
    world.reset_clearance();
    world.step(0.1);
    assert_eq!(world.contact().collision(demo.arm), None, "above the table at the cube");
    // Shoulder pitch down: the hand goes into the table top.
    low[0] += 0.25;
    world.body_mut().command(demo.arm.joint_names()[0], low[0]).expect("joint");
    world.step(1.0);
    let hit = world.contact().collision(demo.arm).expect("a collision");
    assert!(hit.depth_m > 0.0, "{hit:?}");
    assert!(world.contact().clearance(demo.arm).is_some_and(|c| c.clearance_m < 0.0));
}

#[test]
fn joint_readings_carry_seeded_encoder_noise_of_about_a_milliradian() {
    let compliance = Compliance { disturbance_std_rad: 0.0, ..Compliance::default() };
    let mut body = Body::new(&pepper(), compliance, 4);
    let truth = body.angle_rad("HeadYaw").expect("joint");
    let readings: Vec<f64> =
        (0..2000).map(|_| body.joint_state(Time::default()).position[0] - truth).collect();
    let std = (readings.iter().map(|r| r * r).sum::<f64>() / readings.len() as f64).sqrt();
    assert!((0.0008..0.0012).contains(&std), "encoder noise std {std}");
    let again: Vec<f64> = {
        let mut twin = Body::new(&pepper(), compliance, 4);
        (0..2000).map(|_| twin.joint_state(Time::default()).position[0] - truth).collect()
    };
    assert_eq!(readings, again, "seeded");
}
