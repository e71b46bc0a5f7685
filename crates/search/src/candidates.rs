//! Candidate lists for the rollout method: at a vertex, only the splitting
//! tasks that EPC ranks highest are looked ahead (issue 16: "candidate
//! lists, only probes that split the vertex's set well").
//!
//! A rollout look-ahead builds the base heuristic's subtree below each
//! candidate, which is where the rollout method spends most of its time; the
//! entropy-per-cost ranking of all splitting tasks costs one pass over their
//! fail sets. The ranking is EPC's own (see [`mod@crate::epc`]): zero-cost tasks
//! first by entropy, then by entropy per unit of time, ties to the lower
//! index, so the first candidate is always EPC's choice and a rollout over a
//! list of one is EPC.

use crate::epc::binary_entropy;
use crate::flat::{mass_of, FailWords};
use diagseq_core::{FaultSet, Instance};
use std::cmp::Ordering;

/// Ranks splitting tasks by EPC's rule.
pub struct Candidates {
    fw: FailWords,
}

impl Candidates {
    /// The fail sets of `inst`'s tasks, as words.
    pub fn new(inst: &Instance) -> Candidates {
        Candidates {
            fw: FailWords::new(inst),
        }
    }

    /// The tasks that split `set` below position `parent`, best EPC ratio
    /// first, at most `limit` of them (0 = all), skipping those `skip`
    /// rejects.
    pub fn ranked(
        &self,
        inst: &Instance,
        set: &FaultSet,
        parent: usize,
        limit: usize,
        skip: impl Fn(usize) -> bool,
    ) -> Vec<usize> {
        let p = inst.probabilities();
        let mass = inst.probability(set);
        let uniform = mass <= 0.0;
        let total = if uniform { set.len() as f64 } else { mass };
        let w = self.fw.w;
        // (zero cost, entropy or entropy per time, task)
        let mut keyed: Vec<(bool, f64, usize)> = Vec::new();
        for i in (0..inst.n_tasks()).filter(|&i| !skip(i)) {
            let f = self.fw.of(i);
            if !self.fw.splits(i, set) {
                continue;
            }
            let wf = if uniform {
                (0..w)
                    .map(|j| (set.word(j) & f[j]).count_ones() as f64)
                    .sum::<f64>()
            } else {
                mass_of(p, (0..w).map(|j| set.word(j) & f[j]))
            };
            let h = binary_entropy((wf / total).clamp(0.0, 1.0));
            let c = inst.cost(parent, i);
            keyed.push(if c == 0.0 {
                (true, h, i)
            } else {
                (false, h / c, i)
            });
        }
        keyed.sort_by(|a, b| match b.0.cmp(&a.0) {
            Ordering::Equal => b.1.total_cmp(&a.1).then(a.2.cmp(&b.2)),
            o => o,
        });
        if limit > 0 {
            keyed.truncate(limit);
        }
        keyed.into_iter().map(|k| k.2).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::epc::Epc;
    use diagseq_core::generator::{generate, GeneratorConfig};

    /// The ranking puts EPC's choice first and lists exactly the splitting
    /// tasks (the limit truncating it), on random sets, zero-cost ties too.
    #[test]
    fn the_first_candidate_is_epcs_choice_and_only_splitting_tasks_are_listed() {
        for (n, k, seed, scale) in [(8, 20, 1, 1.0), (30, 60, 2, 1.0), (40, 200, 3, 0.0)] {
            let inst = generate(&GeneratorConfig::new(n, k, seed), 1)
                .unwrap()
                .scaled(scale);
            let (epc, ranking) = (Epc::new(&inst), Candidates::new(&inst));
            let mut r: u64 = 0x9E37_79B9_7F4A_7C15 ^ seed;
            for _ in 0..200 {
                r ^= r << 13;
                r ^= r >> 7;
                r ^= r << 17;
                let set =
                    FaultSet::from_iter_width(k, (0..k).filter(|&f| (r >> (f % 59)) & 1 == 1));
                let parent = (r % inst.n_positions() as u64) as usize;
                let all = ranking.ranked(&inst, &set, parent, 0, |_| false);
                let splitting: Vec<usize> = (0..n).filter(|&i| inst.splits(&set, i)).collect();
                let mut sorted = all.clone();
                sorted.sort_unstable();
                assert_eq!(sorted, splitting, "{n}x{k}: the splitting tasks");
                assert_eq!(all.first().copied(), epc.choose(&set, parent), "{n}x{k}");
                let three = ranking.ranked(&inst, &set, parent, 3, |_| false);
                assert_eq!(three[..], all[..all.len().min(3)], "{n}x{k}: the limit");
                let skipped = ranking.ranked(&inst, &set, parent, 0, |i| i % 2 == 0);
                assert!(skipped.iter().all(|i| i % 2 == 1), "{n}x{k}: skip");
            }
        }
    }
}
