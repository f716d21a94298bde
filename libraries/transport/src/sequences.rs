//! Lost-sample counting from sequence numbers, per publisher, in bounded memory: a subscriber
//! follows at most [`MAX_TRACKED_PUBLISHERS`]; a new publisher id beyond that (a graph has a few
//! per topic, so many means forged headers) evicts the one heard from longest ago, whose next gap
//! then goes uncounted.

use std::collections::HashMap;

pub const MAX_TRACKED_PUBLISHERS: usize = 64;

#[derive(Debug, Default)]
pub(crate) struct Sequences {
    /// Publisher id -> (its last sequence number, when it was heard: a count of samples).
    last: HashMap<u64, (u64, u64)>,
    heard: u64,
}

impl Sequences {
    /// How many samples of `publisher` were lost before this one, numbered `seq`.
    pub fn gap(&mut self, publisher: u64, seq: u64) -> u64 {
        self.heard += 1;
        if self.last.len() >= MAX_TRACKED_PUBLISHERS && !self.last.contains_key(&publisher) {
            self.forget_the_longest_silent();
        }
        match self.last.insert(publisher, (seq, self.heard)) {
            Some((previous, _)) if seq > previous + 1 => seq - previous - 1,
            _ => 0,
        }
    }

    fn forget_the_longest_silent(&mut self) {
        if let Some(&oldest) = self.last.iter().min_by_key(|(_, (_, heard))| *heard).map(|(id, _)| id) {
            self.last.remove(&oldest);
        }
    }

    #[cfg(test)]
    fn tracked(&self) -> usize {
        self.last.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaps_are_counted_per_publisher() {
        let mut sequences = Sequences::default();
        assert_eq!(sequences.gap(1, 0), 0);
        assert_eq!(sequences.gap(2, 10), 0);
        assert_eq!(sequences.gap(1, 3), 2);
        assert_eq!(sequences.gap(2, 11), 0);
    }

    #[test]
    fn forged_publisher_ids_do_not_grow_memory_and_the_real_one_stays() {
        let mut sequences = Sequences::default();
        for n in 0..10_000u64 {
            sequences.gap(7, 2 * n);
            sequences.gap(1_000 + n, 0);
        }
        assert_eq!(sequences.tracked(), MAX_TRACKED_PUBLISHERS);
        assert_eq!(sequences.gap(7, 20_001), 2, "the publisher heard all along is still followed");
    }
}
