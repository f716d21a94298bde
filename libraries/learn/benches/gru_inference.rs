//! Inference time of the trajectory network at batch 1 (one grasp): graspflow's `FusedGru` (plain
//! arrays, what the generator node runs) against candle's forward of the same `GruNet` with the same
//! weights (the committed default model's left arm), in the same run. See benches/README.md
//! (repository root) for the method.
//!
//! `cargo bench -p graspflow-learn --bench gru_inference [-- --rounds N]`

use candle_core::{Device, Tensor};
use candle_nn::VarMap;
use graspflow_learn::dataset::INPUTS;
use graspflow_learn::fused::FusedGru;
use graspflow_learn::model::GruNet;
use graspflow_learn::store::{default_model_dir, weights_path};
use graspflow_robot::Arm;
use std::hint::black_box;
use std::time::Instant;

#[path = "../../../benches/common/mod.rs"]
mod common;
use common::arg;

const WARM_UP: usize = 200;

/// p50 and p99 of `rounds` timed calls of `call`, in microseconds.
fn time(rounds: usize, mut call: impl FnMut()) -> (f64, f64) {
    (0..WARM_UP).for_each(|_| call());
    percentiles((0..rounds).map(|_| micros_of(&mut call)).collect())
}

fn micros_of(call: &mut impl FnMut()) -> f64 {
    let start = Instant::now();
    call();
    start.elapsed().as_secs_f64() * 1e6
}

/// p50 and p99, nearest rank.
fn percentiles(mut micros: Vec<f64>) -> (f64, f64) {
    micros.sort_by(f64::total_cmp);
    let at = |q: f64| micros[((micros.len() as f64 * q) as usize).min(micros.len() - 1)];
    (at(0.5), at(0.99))
}

/// MiB written before each cold call, unless `--evict-mib` says otherwise: more than the L2 and
/// L3 this machine gives a core.
const EVICT_MIB: usize = 64;
/// Sleep before each cold call: the core goes to other work (or idles) in between.
const COLD_SLEEP: std::time::Duration = std::time::Duration::from_millis(20);

/// p50 and p99 of `rounds` calls each made as the generator node makes its one call per grasp:
/// after the caches were filled with other data and the thread slept.
fn time_cold(rounds: usize, evict_mib: usize, mut call: impl FnMut()) -> (f64, f64) {
    let mut other = vec![0u8; evict_mib << 20];
    let cold = |round: usize| {
        other.iter_mut().step_by(64).for_each(|byte| *byte = byte.wrapping_add(round as u8));
        black_box(&other);
        std::thread::sleep(COLD_SLEEP);
        micros_of(&mut call)
    };
    percentiles((0..rounds).map(cold).collect())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let rounds: usize = arg("--rounds", 5000);
    let cold_rounds: usize = arg("--cold-rounds", 300);
    let evict_mib: usize = arg("--evict-mib", EVICT_MIB);
    let weights = weights_path(&default_model_dir()?, Arm::Left);
    let tensors = candle_core::safetensors::load(&weights, &Device::Cpu)?;
    let fused = FusedGru::from_tensors(&tensors)?;
    let mut vars = VarMap::new();
    let net = GruNet::new(&vars, &Device::Cpu)?;
    vars.load(&weights)?;
    let input: [f32; INPUTS] = std::array::from_fn(|i| 0.1 + 0.08 * i as f32);
    let tensor = Tensor::from_slice(&input, (1, INPUTS), &Device::Cpu)?;
    let rows = [
        (
            "FusedGru::forward (graspflow)",
            time(rounds, || {
                black_box(fused.forward(black_box(&input)));
            }),
        ),
        (
            "FusedGru::forward, cold",
            time_cold(cold_rounds, evict_mib, || {
                black_box(fused.forward(black_box(&input)));
            }),
        ),
        (
            "FusedGru::forward_portable",
            time(rounds, || {
                black_box(fused.forward_portable(black_box(&input)));
            }),
        ),
        (
            "GruNet::forward (candle)",
            time(rounds, || {
                let out = net.forward(black_box(&tensor)).and_then(|t| t.flatten_all()?.to_vec1::<f32>());
                black_box(out.ok());
            }),
        ),
    ];
    println!("| forward, batch 1, 20 points     | p50 us  | p99 us  |");
    println!("|---------------------------------|--------:|--------:|");
    for (name, (p50, p99)) in rows {
        println!("| {name:<31} | {p50:>7.1} | {p99:>7.1} |");
    }
    println!("({rounds} timed calls each after {WARM_UP} warm-up calls, one thread of this process; cold:");
    println!(" {cold_rounds} calls, each after writing {evict_mib} MiB and sleeping {COLD_SLEEP:?})");
    Ok(())
}
