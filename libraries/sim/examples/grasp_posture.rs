//! Searches the demonstrator's preferred grasping posture: random postures, each used as the IK
//! preference at the 24 marked positions, scored by the smallest clearance of any link (fingers
//! closed) to the table at the grasp.
//!
//!   cargo run --release -p graspflow-sim --example grasp_posture -- [candidates]

use graspflow_robot::collision::{arm_shape, nearest, Aabb};
use graspflow_robot::{ik, Arm, ArmAngles, Pepper, ToolPoint};
use graspflow_sim::contact::table_box;
use graspflow_sim::scene::{marked_positions, TABLE_TOP_Z_M};
use graspflow_sim::Rng;

fn main() -> anyhow::Result<()> {
    let pepper = Pepper::load_default()?;
    let candidates: usize = std::env::args().nth(1).map_or(Ok(100), |a| a.parse())?;
    let table = table_box(TABLE_TOP_Z_M);
    let limits = pepper.limits(Arm::Left);
    let mut rng = Rng::new(0x1234_5678);
    let mut best = (f64::NEG_INFINITY, [0.0; 5]);
    let start: Vec<f64> = std::env::args().skip(2).map(|a| a.parse()).collect::<Result<_, _>>()?;
    if start.len() == 5 {
        best = (-0.005, std::array::from_fn(|j| start[j]));
    }
    for _ in 0..candidates {
        let around = best.1;
        let local = best.0 > -0.01;
        let posture: ArmAngles = std::array::from_fn(|j| {
            if local {
                (around[j] + 0.3 * (rng.uniform() - 0.5)).clamp(limits[j].0, limits[j].1)
            } else {
                limits[j].0 + (limits[j].1 - limits[j].0) * rng.uniform()
            }
        });
        let score = score(&pepper, &posture, &table);
        if score > best.0 {
            best = (score, posture);
            println!("{:.1} mm at {:?}", score * 1000.0, posture.map(|a| (a * 100.0).round() / 100.0));
            report(&pepper, &posture, &table);
        }
    }
    Ok(())
}

/// The worst clearance over the left arm's marked positions (the right arm mirrors it).
fn score(pepper: &Pepper, posture: &ArmAngles, table: &Aabb) -> f64 {
    let mut worst = f64::INFINITY;
    let corners = |p: &graspflow_sim::scene::Placement| p.y_m > 0.0 && (p.y_m < 0.05 || p.y_m > 0.25);
    for placement in marked_positions().into_iter().filter(corners) {
        let target = placement.grasp_point();
        match ik::solve_near(pepper, Arm::Left, ToolPoint::NaoqiHand, &target, posture) {
            Ok(angles) => {
                let shape = arm_shape(pepper, Arm::Left, &angles, 0.0);
                worst = worst.min(nearest(&shape, table).map_or(f64::INFINITY, |n| n.clearance_m));
                let cube = Aabb { min: placement.cube_min(), max: placement.cube_max() };
                let palm = nearest(shape.iter().filter(|l| !l.grips), &cube);
                worst = worst.min(palm.map_or(f64::INFINITY, |n| n.clearance_m));
            }
            Err(_) => return f64::NEG_INFINITY,
        }
    }
    worst
}

fn report(pepper: &Pepper, posture: &ArmAngles, table: &Aabb) {
    for placement in marked_positions().into_iter().filter(|p| p.y_m > 0.0 && (p.y_m < 0.05 || p.y_m > 0.25))
    {
        if let Ok(angles) =
            ik::solve_near(pepper, Arm::Left, ToolPoint::NaoqiHand, &placement.cube_centre(), posture)
        {
            let shape = arm_shape(pepper, Arm::Left, &angles, 0.0);
            let n = nearest(&shape, table);
            println!(
                "   ({:.3},{:.3}) {:?} {:?}",
                placement.x_m,
                placement.y_m,
                angles.map(|a| (a * 100.0).round() / 100.0),
                n
            );
        }
    }
}
