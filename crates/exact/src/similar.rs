//! Similarity between ambiguity sets (after STreeD's similarity bound).
//!
//! On an instance whose durations satisfy the triangle inequality (over
//! the positions, home included), V is monotone in the set: a tree for F
//! restricted to a subset G (faults of F \ G dropped, vertices that no
//! longer split removed) is a tree for G whose every path is a subsequence
//! of the same fault's path in F, so no dearer (skipping a stop never costs
//! more; a stationary task's duration is >= 0). Per candidate, the same
//! holds below a first task i: if i splits G, C(G, i) <= C(F, i); if not (i
//! splits off faults of F \ G only), the restricted tree starts below i and
//! W(G, pos) <= C(F, i) for the position pos after i, so the stored bound
//! for every position, `lb_any` of G, is one of C(F, i). When a new set F
//! is recorded, its candidates' static bounds are raised by what the store
//! knows of each F \ {k} (statistic `similarity_raises`). It runs only on
//! sparse signatures ([`crate::bounds::SIMILARITY_MAX_SPLIT`]): on dense
//! ones its lookups cost more time than the states it saves.

use crate::bits::Bits;
use crate::engine::{Engine, TASK};

impl<const W: usize> Engine<'_, W> {
    /// Whether task `i` splits `set`.
    fn task_splits(&self, set: &Bits<W>, i: usize) -> bool {
        let f = set.and(&self.b.fails[i]).len();
        f != 0 && f != set.len()
    }

    /// Raises the static bounds of the new record `set` (candidates at
    /// `off..off + len`) from its stored one-smaller subsets F \ {k}, for
    /// the faults k that some task splits off alone (`singles`: those
    /// subsets are children, likely searched; looking up every k costs more
    /// than it finds on dense signatures).
    pub(crate) fn similar(&mut self, set: &Bits<W>, off: usize, len: usize, singles: &[usize]) {
        if !(self.sw.similarity && self.sw.cache && self.b.similarity) || set.len() < 4 {
            return;
        }
        for &k in singles {
            let mut one = Bits::<W>::EMPTY;
            one.insert(k);
            let sub = set.and_not(&one);
            let Some(r) = self.memo.get(&sub).copied() else {
                continue;
            };
            // Both candidate lists ascend by task; the subset's splitting
            // tasks are among the set's.
            let (mut x, end) = (r.off as usize, (r.off + r.len as u32) as usize);
            for c in off..off + len {
                let i = self.cand_task[c] & TASK;
                while x < end && (self.cand_task[x] & TASK) < i {
                    x += 1;
                }
                let known = if x < end && (self.cand_task[x] & TASK) == i {
                    self.cand_value[x]
                } else if self.task_splits(&sub, i as usize) {
                    // Splits the subset, but dominated there: nothing known.
                    continue;
                } else {
                    r.lb_any
                };
                if known > self.cand_value[c] {
                    self.cand_value[c] = known;
                    self.counters.similarity_raises += 1;
                }
            }
        }
    }
}
