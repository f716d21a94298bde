//! Mini-batch steps of the hand-written loop ([`crate::bptt`]) over threads: a batch is cut into
//! one [`Shard`] per thread, each runs its forward and backward pass, and the gradients are summed
//! in shard order (so a run is reproducible for a given thread count) before one Adam update.

use crate::adam::Adam;
use crate::bptt::{Pairs, Shard};
use crate::dataset::GENERATED;
use crate::params::Params;
use crate::trajectory::JOINTS;

#[derive(Debug)]
pub struct Trainer {
    shards: Vec<Shard>,
    params: Params,
    gradients: Params,
    adam: Adam,
}

impl Trainer {
    /// A trainer of `params` on batches of up to `batch` sequences over `threads` threads.
    pub fn new(params: Params, batch: usize, input_steps: usize, threads: usize) -> Self {
        let threads = threads.clamp(1, batch.max(1));
        let capacity = batch.div_ceil(threads);
        Self {
            shards: (0..threads).map(|_| Shard::new(capacity, input_steps)).collect(),
            params,
            gradients: Params::zeros(),
            adam: Adam::default(),
        }
    }

    pub fn params(&self) -> &Params {
        &self.params
    }

    /// One Adam step on the mean squared error of the sequences `picks` of `pairs`; returns that
    /// loss (before the step).
    pub fn step(&mut self, pairs: &Pairs, picks: &[usize], learning_rate: f64, weight_decay: f64) -> f64 {
        let scale = 1.0 / (picks.len() * GENERATED * JOINTS) as f32;
        let params = &self.params;
        let sums =
            for_shards(&mut self.shards, pairs, picks, |shard| shard.loss_and_gradients(params, scale));
        self.gradients.clear();
        for shard in &self.shards[..sums.len()] {
            self.gradients.add(&shard.gradients);
        }
        self.adam.step(&mut self.params, &self.gradients, learning_rate, weight_decay);
        sums.iter().sum::<f64>() * f64::from(scale)
    }

    /// The mean squared error over every sequence of `pairs`, without learning.
    pub fn mean_loss(&mut self, pairs: &Pairs) -> f64 {
        let batch: usize = self.shards.iter().map(Shard::capacity).sum();
        let all: Vec<usize> = (0..pairs.len()).collect();
        let mut sum = 0.0;
        for picks in all.chunks(batch) {
            let params = &self.params;
            sum +=
                for_shards(&mut self.shards, pairs, picks, |shard| shard.forward(params)).iter().sum::<f64>();
        }
        sum / (pairs.len().max(1) * GENERATED * JOINTS) as f64
    }
}

/// Loads `picks` across the shards and runs `work` on each loaded one, the first on this thread;
/// returns what each returned, in shard order.
fn for_shards(
    shards: &mut [Shard],
    pairs: &Pairs,
    picks: &[usize],
    work: impl Fn(&mut Shard) -> f64 + Sync,
) -> Vec<f64> {
    let capacity = shards[0].capacity();
    let mut jobs = shards.iter_mut().zip(picks.chunks(capacity));
    let Some((first, first_picks)) = jobs.next() else { return Vec::new() };
    std::thread::scope(|scope| {
        let others: Vec<_> = jobs
            .map(|(shard, picks)| {
                let work = &work;
                scope.spawn(move || {
                    shard.load(pairs, picks);
                    work(shard)
                })
            })
            .collect();
        first.load(pairs, first_picks);
        let mut sums = vec![work(first)];
        sums.extend(
            others.into_iter().map(|h| h.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic))),
        );
        sums
    })
}
