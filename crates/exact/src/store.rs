//! A store that degrades gracefully at its memory limit
//! ([`crate::Switches::evict`], on; only under a time limit).
//!
//! When a new set would take the store past its limit, the search in
//! progress stops (as without eviction) and unwinds to the root. The store
//! then keeps its largest sets (those nearest the root, whose knowledge
//! every later search starts from) within a quarter of the limit, drops the
//! rest, compacts the arenas in place and resumes with the bound raising.
//! Everything a record holds is a valid lower bound of C(F, i) or its exact
//! value whatever else the store holds, so dropping records never makes a
//! bound invalid: the search below a dropped set only starts again from
//! its static bounds. Exact values are kept as lower bounds (their subtrees
//! may be gone; the final round proves again what the tree is rebuilt
//! from). The global bound (the root's record, always kept)
//! never decreases. To stay within the limit while both the old and the
//! compacted allocations exist, the search itself runs with the limit less
//! that quarter.
//!
//! A round between two evictions that changed nothing the store keeps (no
//! new set among the kept sizes, no kept value raised) would repeat
//! itself: the next round's first target is then nearer the bound (its
//! step halved, down to the bound raising's least share), and when even
//! the least step learns nothing the search stops with status
//! `memory_limit`.

use crate::bits::Bits;
use crate::engine::{set_bytes, sval_bytes, Abort, Answer, Engine, CAND_BYTES, EXACT};

/// The share of the memory limit kept at an eviction.
pub(crate) const KEEP_SHARE: f64 = 0.25;

/// What the last eviction kept, to tell whether the next round learnt
/// anything that survives.
#[derive(Debug, Default)]
pub(crate) struct Evictor {
    /// Sets with more faults than this were kept.
    threshold: u32,
    /// The knowledge of the kept sets ([`knowledge`]).
    kept: Option<(usize, u128)>,
    /// Evictions so far.
    pub evictions: u64,
    /// Sets dropped over all evictions.
    pub sets_dropped: u64,
}

impl Evictor {
    /// Evicts all but the largest sets of `eng`'s store within `keep_bytes`;
    /// false (nothing changed) when the round since the last eviction
    /// learnt nothing among the sets that were kept then and its first
    /// step was the least already (else the next round's first step is
    /// halved).
    pub(crate) fn evict<const W: usize>(
        &mut self,
        eng: &mut Engine<'_, W>,
        keep_bytes: f64,
    ) -> bool {
        if let Some(before) = self.kept {
            if knowledge(eng, self.threshold) == before {
                if eng.first_share <= crate::raise::MIN_SHARE {
                    return false;
                }
                eng.first_share = (eng.first_share / 2.0).max(crate::raise::MIN_SHARE);
            }
        }
        let threshold = threshold(eng, keep_bytes);
        let before = eng.memo.len();
        eng.memo.retain(|set, _| set.len() > threshold);
        eng.covered.retain(|set| set.len() > threshold);
        // Compact the arenas in place: move each kept record's candidates
        // down, in ascending order of offset (never onto unread entries).
        let mut kept: Vec<(u32, Bits<W>)> = eng.memo.iter().map(|(s, r)| (r.off, *s)).collect();
        kept.sort_unstable_by_key(|&(off, _)| off);
        let mut to = 0usize;
        for (off, set) in kept {
            let Some(r) = eng.memo.get_mut(&set) else {
                continue;
            };
            let (from, len) = (off as usize, r.len as usize);
            eng.cand_value.copy_within(from..from + len, to);
            eng.cand_task.copy_within(from..from + len, to);
            r.off = to as u32;
            to += len;
        }
        // Exact values stay as lower bounds only: an exact candidate's
        // subtree may have been dropped, and the tree is rebuilt from the
        // store after the last round. Every exact value the final round uses
        // is then proven in that round, with its subtree stored.
        for t in &mut eng.cand_task[..to] {
            *t &= !EXACT;
        }
        eng.cand_value.truncate(to);
        eng.cand_task.truncate(to);
        eng.cand_value.shrink_to_fit();
        eng.cand_task.shrink_to_fit();
        eng.memo.shrink_to_fit();
        let memo = &eng.memo;
        eng.sval.retain(|(set, _, _), e| {
            e.1 = false;
            memo.contains_key(set)
        });
        eng.sval.shrink_to_fit();
        self.evictions += 1;
        self.sets_dropped += (before - eng.memo.len()) as u64;
        self.threshold = threshold;
        self.kept = Some(knowledge(eng, threshold));
        true
    }
}

/// The largest set size t such that the sets with more than t faults fit
/// in `keep_bytes` (the root's size less one if even they do not).
fn threshold<const W: usize>(eng: &Engine<'_, W>, keep_bytes: f64) -> u32 {
    let root = eng.memo.keys().map(|s| s.len()).max().unwrap_or(0);
    let mut bytes = vec![0.0f64; root as usize + 1];
    for (set, r) in &eng.memo {
        bytes[set.len() as usize] += set_bytes::<W>() + r.len as f64 * CAND_BYTES;
    }
    if eng.b.has_stationary {
        for (set, _, _) in eng.sval.keys() {
            bytes[set.len() as usize] += sval_bytes::<W>();
        }
    }
    let mut total = 0.0;
    for size in (1..=root).rev() {
        total += bytes[size as usize];
        if total > keep_bytes {
            return size.min(root.saturating_sub(1));
        }
    }
    0
}

/// (sets, sum of the candidate values' bit patterns) over the stored sets
/// with more than `threshold` faults. The values are >= 0 and only grow,
/// and so do their bit patterns: the sum is exact and independent of the
/// order of iteration. (A value proven exact again is no progress.)
fn knowledge<const W: usize>(eng: &Engine<'_, W>, threshold: u32) -> (usize, u128) {
    let (mut sets, mut sum) = (0, 0u128);
    for (set, r) in &eng.memo {
        if set.len() <= threshold {
            continue;
        }
        sets += 1;
        for c in r.off as usize..r.off as usize + r.len as usize {
            sum = sum.wrapping_add(eng.cand_value[c].max(0.0).to_bits() as u128);
        }
    }
    (sets, sum)
}

/// Continues a search that stopped for the bound raising's turn
/// ([`Abort::Switch`]) or, with `keep_bytes` (eviction on), at the memory
/// limit: evicts, then searches the root again (with the bound raising if
/// it is on). Returns the last search's answer, `first` if none ran.
pub(crate) fn resume<const W: usize>(
    eng: &mut Engine<'_, W>,
    all: Bits<W>,
    budget: f64,
    keep_bytes: Option<f64>,
    ev: &mut Evictor,
    first: Answer,
) -> Answer {
    let mut res = first;
    loop {
        match (eng.abort, keep_bytes) {
            (Some(Abort::Switch), _) => {}
            (Some(Abort::Memory), Some(keep)) => {
                if !ev.evict(eng, keep) {
                    return res;
                }
            }
            _ => return res,
        }
        eng.abort = None;
        eng.mark(eng.root_bound(all));
        res = if eng.sw.bound_raising {
            eng.raise_root(all, budget)
        } else {
            eng.solve(all, 0, budget, 0)
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bounds::Renumbered;
    use diagseq_core::generator::{generate, GeneratorConfig};

    #[test]
    fn a_round_that_learnt_nothing_halves_the_first_step_before_it_stops() {
        let inst = generate(&GeneratorConfig::new(5, 6, 1), 1).unwrap();
        let b = Renumbered::<1>::new(&inst);
        let all = Bits::<1>::full(6);
        let cfg = crate::ExactConfig::default();
        let mut eng = Engine::<1>::new(&b, &cfg, std::time::Instant::now(), all);
        let mut ev = Evictor::default();
        // The first eviction always goes ahead; the store then never changes.
        assert!(ev.evict(&mut eng, 1e9));
        let first = eng.first_share;
        assert!(ev.evict(&mut eng, 1e9));
        assert_eq!(eng.first_share, first / 2.0);
        assert!(ev.evict(&mut eng, 1e9));
        assert_eq!(eng.first_share, crate::raise::MIN_SHARE);
        assert!(!ev.evict(&mut eng, 1e9));
        assert_eq!(ev.evictions, 3);
    }
}
