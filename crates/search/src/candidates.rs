//! Candidate lists for the rollout method: at a vertex, only the splitting
//! tasks that EPC ranks highest are looked ahead (issue 16: "candidate
//! lists, only probes that split the vertex's set well").
//!
//! A rollout look-ahead builds the base heuristic's subtree below each
//! candidate, which is where the rollout method spends most of its time; the
//! entropy-per-cost ranking of all splitting tasks costs one pass over their
//! fail sets. The ranking is EPC's own (see [`crate::epc`]): zero-cost tasks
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
            let (mut any_pass, mut any_fail) = (false, false);
            for (j, &fj) in f.iter().enumerate().take(w) {
                let s = set.word(j);
                any_pass |= s & !fj != 0;
                any_fail |= s & fj != 0;
            }
            if !(any_pass && any_fail) {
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
