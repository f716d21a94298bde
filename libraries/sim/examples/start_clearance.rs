//! Measures how a start state clears the table: for each marked position's demonstrated grasp and
//! every corner of the +-0.2 rad perturbation grid (3^5 starts), the joint-space cubic from the
//! start to the grasp, sampled every 1 % of its duration, with every link's shape against the
//! table top and (all but the fingers) against the cube.
//!
//!   cargo run --release -p graspflow-sim --example start_clearance -- [DEMONSTRATOR] [sp sr ey er wy]
//!
//! DEMONSTRATOR: `pepper_sim` (the default) or `qibullet`, whose grasps are measured.

use graspflow_robot::collision::{arm_shape, nearest, Aabb};
use graspflow_robot::{Arm, Pepper, ARM_JOINTS};
use graspflow_sim::contact::table_box;
use graspflow_sim::demonstrator::{Demonstrator, DemonstratorConfig};
use graspflow_sim::render::Renderer;
use graspflow_sim::scene::{marked_positions, Placement, TABLE_TOP_Z_M};
use graspflow_sim::Rng;

fn main() -> anyhow::Result<()> {
    let pepper = Pepper::load_default()?;
    let renderer = Renderer::new(pepper.clone(), Default::default());
    let mut words: Vec<String> = std::env::args().skip(1).collect();
    let named = words.first().is_some_and(|w| w.parse::<f64>().is_err());
    let config =
        if named { DemonstratorConfig::named(&words.remove(0))? } else { DemonstratorConfig::default() };
    let args: Vec<f64> = words.iter().map(|a| a.parse()).collect::<Result<_, _>>()?;
    let search = args.len() == ARM_JOINTS + 1;
    let mut demonstrator = Demonstrator::new(&pepper, &renderer, config, 0);
    let corners = |p: &Placement| p.y_m.abs() < 0.05 || p.y_m.abs() > 0.25;
    let demos: Vec<_> = marked_positions()
        .into_iter()
        .filter(|p| !search || corners(p))
        .map(|p| demonstrator.demonstrate(p, 1))
        .collect::<Result<_, _>>()?;
    let table = table_box(TABLE_TOP_Z_M);
    let (mut worst_table, mut worst_cube) = ((f64::INFINITY, String::new()), (f64::INFINITY, String::new()));
    if search {
        return local_search(&pepper, &demos, &table, &args);
    }
    for demo in &demos {
        let placement = demo.placement;
        let mut start = demo.initial;
        if args.len() == ARM_JOINTS {
            let side = if demo.arm == Arm::Left { 1.0 } else { -1.0 };
            for (i, a) in args.iter().enumerate() {
                start[i] = if i == 0 { *a } else { a * side };
            }
        }
        let (t, c) = worst_over_corners(&pepper, demo, &start, &table, &placement);
        if t.0 < worst_table.0 {
            worst_table = t;
        }
        if c.0 < worst_cube.0 {
            worst_cube = c;
        }
    }
    println!(
        "start {:?} (every corner within the limits: {})",
        args,
        args.len() == ARM_JOINTS && corners_within_limits(&pepper, &std::array::from_fn(|i| args[i]))
    );
    println!("worst table clearance {:.1} mm ({})", worst_table.0 * 1000.0, worst_table.1);
    println!("worst cube clearance (not fingers) {:.1} mm ({})", worst_cube.0 * 1000.0, worst_cube.1);
    Ok(())
}

type Worst = (f64, String);

/// The `k`th of the 3^5 corners of the +-0.2 rad grid around `start` (the hand unchanged).
fn corner(start: &[f64; ARM_JOINTS + 1], k: usize) -> [f64; ARM_JOINTS + 1] {
    let mut q = *start;
    let mut code = k;
    for angle in q.iter_mut().take(ARM_JOINTS) {
        *angle += 0.2 * ((code % 3) as f64 - 1.0);
        code /= 3;
    }
    q
}

/// Whether every corner of the +-0.2 rad grid around the left-arm `start` is within the joint
/// limits and NAOqi's elbow anti-collision range (a trial's start must be a state the robot may be
/// in).
fn corners_within_limits(pepper: &Pepper, start: &[f64; 5]) -> bool {
    let limits = pepper.limits(Arm::Left);
    (0..243usize).all(|k| {
        let mut q = [0.0; ARM_JOINTS + 1];
        q[..ARM_JOINTS].copy_from_slice(start);
        let q = corner(&q, k);
        let (lower, upper) = graspflow_robot::anticollision::elbow_roll_limits(Arm::Left, q[2]);
        q.iter().zip(limits).all(|(v, (lo, hi))| (lo..=hi).contains(v)) && (lower..=upper).contains(&q[3])
    })
}

fn worst_over_corners(
    pepper: &Pepper,
    demo: &graspflow_sim::demonstrator::Demonstration,
    start: &[f64; ARM_JOINTS + 1],
    table: &Aabb,
    placement: &Placement,
) -> (Worst, Worst) {
    let (mut worst_table, mut worst_cube) = ((f64::INFINITY, String::new()), (f64::INFINITY, String::new()));
    for k in 0..243usize {
        let (t, c) = sweep(pepper, demo.arm, &corner(start, k), &demo.final_angles, table, placement);
        if t.0 < worst_table.0 {
            worst_table = t;
        }
        if c.0 < worst_cube.0 {
            worst_cube = c;
        }
    }
    (worst_table, worst_cube)
}

/// From the left-arm start in `args[..5]`, `args[5]` random steps of up to 0.15 rad per joint,
/// keeping the start whose worst clearance (table or cube) is largest.
fn local_search(
    pepper: &Pepper,
    demos: &[graspflow_sim::demonstrator::Demonstration],
    table: &Aabb,
    args: &[f64],
) -> anyhow::Result<()> {
    let mut rng = Rng::new(0x9e37_79b9);
    let limits = pepper.limits(Arm::Left);
    let score = |left: &[f64; 5]| {
        if !corners_within_limits(pepper, left) {
            return f64::NEG_INFINITY;
        }
        demos.iter().fold(f64::INFINITY, |worst, demo| {
            let side = if demo.arm == Arm::Left { 1.0 } else { -1.0 };
            let mut start = demo.initial;
            for i in 0..ARM_JOINTS {
                start[i] = if i == 0 { left[i] } else { left[i] * side };
            }
            let (t, c) = worst_over_corners(pepper, demo, &start, table, &demo.placement);
            worst.min(t.0).min(c.0)
        })
    };
    let mut best: [f64; 5] = std::array::from_fn(|i| args[i]);
    let mut best_score = score(&best);
    println!("{:.1} mm at {:?}", best_score * 1000.0, best);
    for _ in 0..args[5] as usize {
        let candidate: [f64; 5] =
            std::array::from_fn(|j| (best[j] + 0.3 * (rng.uniform() - 0.5)).clamp(limits[j].0, limits[j].1));
        let s = score(&candidate);
        if s > best_score {
            (best, best_score) = (candidate, s);
            println!("{:.1} mm at {:?}", s * 1000.0, best.map(|a| (a * 100.0).round() / 100.0));
        }
    }
    Ok(())
}

fn sweep(
    pepper: &Pepper,
    arm: Arm,
    from: &[f64; ARM_JOINTS + 1],
    to: &[f64; ARM_JOINTS + 1],
    table: &Aabb,
    cube: &Placement,
) -> (Worst, Worst) {
    let cube_box = Aabb { min: cube.cube_min(), max: cube.cube_max() };
    let (mut table_worst, mut cube_worst) = ((f64::INFINITY, String::new()), (f64::INFINITY, String::new()));
    for k in 0..=100 {
        let s = f64::from(k) / 100.0;
        let blend = 3.0 * s * s - 2.0 * s * s * s;
        let q: [f64; ARM_JOINTS + 1] = std::array::from_fn(|j| from[j] + (to[j] - from[j]) * blend);
        let angles: [f64; ARM_JOINTS] = std::array::from_fn(|j| q[j]);
        let shape = arm_shape(pepper, arm, &angles, q[ARM_JOINTS]);
        if let Some(n) = nearest(&shape, table) {
            if n.clearance_m < table_worst.0 {
                table_worst = (n.clearance_m, format!("{} at s={s:.2}", n.link));
            }
        }
        if let Some(n) = nearest(shape.iter().filter(|l| !l.grips), &cube_box) {
            if n.clearance_m < cube_worst.0 {
                cube_worst = (n.clearance_m, format!("{} at s={s:.2}", n.link));
            }
        }
    }
    (table_worst, cube_worst)
}
