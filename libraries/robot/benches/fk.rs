//! Forward and inverse kinematics timing. See README.md beside this file.
//!
//! `cargo bench -p graspflow-robot --bench fk`

use graspflow_robot::{ik, Arm, ArmAngles, Pepper, ToolPoint};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use std::hint::black_box;
use std::time::{Duration, Instant};

const BATCH: usize = 1000;
const BATCHES: usize = 200;

/// The left arm written out by hand: the baseline the generic URDF chain is compared with.
fn hand_written(q: &ArmAngles) -> Point3<f64> {
    let y = Vector3::y_axis();
    let z = Vector3::z_axis();
    let x = Vector3::x_axis();
    let shoulder = Isometry3::from_parts(
        Translation3::new(-0.057, 0.14974, 0.08682),
        UnitQuaternion::from_axis_angle(&y, q[0]),
    );
    let bicep = Isometry3::rotation(z.into_inner() * q[1]);
    let elbow_origin = Isometry3::from_parts(
        Translation3::new(0.1812, 0.015, 0.00013),
        UnitQuaternion::from_euler_angles(0.0, -0.157079, 0.0),
    );
    let elbow = elbow_origin * UnitQuaternion::from_axis_angle(&x, q[2]);
    let forearm = Isometry3::rotation(z.into_inner() * q[3]);
    let wrist =
        Isometry3::from_parts(Translation3::new(0.15, 0.0, 0.0), UnitQuaternion::from_axis_angle(&x, q[4]));
    (shoulder * bicep * elbow * forearm * wrist) * Point3::new(0.0695, 0.0, -0.0303)
}

fn per_call(mut f: impl FnMut(usize)) -> Vec<Duration> {
    let mut per_call = Vec::with_capacity(BATCHES);
    for batch in 0..BATCHES {
        let start = Instant::now();
        for i in 0..BATCH {
            f(batch * BATCH + i);
        }
        per_call.push(start.elapsed() / BATCH as u32);
    }
    per_call.sort();
    per_call
}

fn row(name: &str, times: &[Duration]) {
    let at = |p: f64| times[((times.len() - 1) as f64 * p) as usize].as_secs_f64() * 1e9;
    println!("| {name:<34} | {:>9.0} | {:>9.0} |", at(0.5), at(0.99));
}

fn main() {
    let pepper = Pepper::load_default().expect("committed URDF");
    let postures: Vec<ArmAngles> = (0..BATCH)
        .map(|i| {
            let t = i as f64 / BATCH as f64;
            [0.2 + t, 0.1 + 0.5 * t, -1.0 + t, -1.0 + 0.5 * t, 0.3 * t]
        })
        .collect();
    println!("per call, over {BATCHES} batches of {BATCH} calls (p50 and p99 of the batch means)");
    println!("| what                               |  p50 ns   |  p99 ns   |");
    println!("|------------------------------------|----------:|----------:|");
    row(
        "FK, URDF chain (torso_from_hand)",
        &per_call(|i| {
            black_box(pepper.torso_from_hand(
                Arm::Left,
                black_box(&postures[i % BATCH]),
                ToolPoint::NaoqiHand,
            ));
        }),
    );
    row(
        "FK, hand-written chain (baseline)",
        &per_call(|i| {
            black_box(hand_written(black_box(&postures[i % BATCH])));
        }),
    );
    let targets: Vec<Point3<f64>> =
        postures.iter().map(|q| pepper.torso_from_hand(Arm::Left, q, ToolPoint::NaoqiHand)).collect();
    let mut times = Vec::new();
    for (target, posture) in targets.iter().zip(&postures).take(200) {
        let seed = [posture[0] + 0.2, posture[1], posture[2] - 0.2, posture[3], posture[4]];
        let start = Instant::now();
        black_box(ik::solve(&pepper, Arm::Left, ToolPoint::NaoqiHand, target, &seed).ok());
        times.push(start.elapsed());
    }
    times.sort();
    row("IK, seed 0.2 rad off (one solve)", &times);
}
