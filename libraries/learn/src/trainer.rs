//! Mini-batch steps of the hand-written loop ([`crate::bptt`]) over threads: a batch is cut into a
//! fixed number of [`Shard`]s, each runs its forward and backward pass, and the gradients are
//! summed in shard order before one Adam update. The threads only share the shards out, so a run
//! gives the same bits on one thread as on several: its result depends on the shard count alone.

use crate::adam::Adam;
use crate::bptt::{Pairs, Shard};
use crate::dataset::GENERATED;
use crate::params::Params;
use crate::trajectory::JOINTS;

#[derive(Debug)]
pub struct Trainer {
    shards: Vec<Shard>,
    threads: usize,
    params: Params,
    gradients: Params,
    adam: Adam,
}

impl Trainer {
    /// A trainer of `params` on batches of up to `batch` sequences cut into `shards`, run on up to
    /// `threads` threads.
    pub fn new(params: Params, batch: usize, input_steps: usize, shards: usize, threads: usize) -> Self {
        let shards = shards.clamp(1, batch.max(1));
        let capacity = batch.div_ceil(shards);
        Self {
            shards: (0..shards).map(|_| Shard::new(capacity, input_steps)).collect(),
            threads: threads.clamp(1, shards),
            params,
            gradients: Params::zeros(),
            adam: Adam::default(),
        }
    }

    /// The threads that run the shards: as asked, at most one per shard.
    pub fn threads(&self) -> usize {
        self.threads
    }

    pub fn params(&self) -> &Params {
        &self.params
    }

    /// One Adam step on the mean squared error of the sequences `picks` of `pairs`; returns that
    /// loss (before the step).
    pub fn step(&mut self, pairs: &Pairs, picks: &[usize], learning_rate: f64, weight_decay: f64) -> f64 {
        let scale = 1.0 / (picks.len() * GENERATED * JOINTS) as f32;
        let params = &self.params;
        let work = |shard: &mut Shard| shard.loss_and_gradients(params, scale);
        let sums = for_shards(&mut self.shards, self.threads, pairs, picks, work);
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
            let sums =
                for_shards(&mut self.shards, self.threads, pairs, picks, |shard| shard.forward(params));
            sum += sums.iter().sum::<f64>();
        }
        sum / (pairs.len().max(1) * GENERATED * JOINTS) as f64
    }
}

/// Loads `picks` across the shards and runs `work` on each loaded one, the shards dealt out in
/// runs to `threads` threads, the first run on this thread; returns what each returned, in shard
/// order.
fn for_shards(
    shards: &mut [Shard],
    threads: usize,
    pairs: &Pairs,
    picks: &[usize],
    work: impl Fn(&mut Shard) -> f64 + Sync,
) -> Vec<f64> {
    let capacity = shards[0].capacity();
    let mut jobs: Vec<_> = shards.iter_mut().zip(picks.chunks(capacity)).collect();
    let per_thread = jobs.len().div_ceil(threads.max(1)).max(1);
    let run = |jobs: &mut [(&mut Shard, &[usize])]| -> Vec<f64> {
        jobs.iter_mut()
            .map(|(shard, picks)| {
                shard.load(pairs, picks);
                work(shard)
            })
            .collect()
    };
    let mut runs = jobs.chunks_mut(per_thread);
    let Some(first) = runs.next() else { return Vec::new() };
    std::thread::scope(|scope| {
        let run = &run;
        let others: Vec<_> = runs.map(|jobs| scope.spawn(move || run(jobs))).collect();
        let mut sums = run(first);
        for other in others {
            sums.extend(other.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic)));
        }
        sums
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::augment::SplitMix;
    use crate::dataset::INPUTS;
    use crate::model::{seed_variables, GruNet};
    use candle_core::Device;
    use candle_nn::VarMap;

    fn random_pairs(n: usize, rng: &mut SplitMix) -> Pairs {
        let mut values = |count: usize| (0..count).map(|_| rng.uniform() as f32).collect::<Vec<_>>();
        let inputs = values(n * INPUTS);
        Pairs { input_steps: 1, inputs, targets: values(n * GENERATED * JOINTS) }
    }

    fn trained(shards: usize, threads: usize) -> (Params, Vec<f64>) {
        let vars = VarMap::new();
        GruNet::new(&vars, &Device::Cpu).expect("network");
        seed_variables(&vars, 3).expect("seeded");
        let mut rng = SplitMix(11);
        let pairs = random_pairs(64, &mut rng);
        let mut trainer = Trainer::new(Params::from_vars(&vars).expect("params"), 30, 1, shards, threads);
        let losses = (0..4)
            .map(|_| {
                let picks: Vec<usize> = (0..30).map(|_| rng.below(pairs.len())).collect();
                trainer.step(&pairs, &picks, 1e-3, 0.0)
            })
            .collect();
        (trainer.params().clone(), losses)
    }

    #[test]
    fn the_result_depends_on_the_shards_and_not_on_the_threads() {
        let one_thread = trained(3, 1);
        assert_eq!(one_thread, trained(3, 2), "2 threads changed the bits");
        assert_eq!(one_thread, trained(3, 3), "3 threads changed the bits");
        assert_ne!(one_thread.0, trained(1, 1).0, "one shard sums in another order");
    }
}
