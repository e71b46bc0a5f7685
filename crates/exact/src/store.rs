//! A store that degrades gracefully at its memory limit
//! ([`crate::Switches::evict`], on; only under a time limit).
//!
//! When a new set would take the store past its limit, the search in
//! progress stops (as without eviction) and unwinds to the root. The store
//! then keeps the sets that hold the most work per byte within a quarter of
//! the limit: each record counts the states expanded at or below it over
//! all its visits ([`crate::engine::Rec::work`]), the search a revisit of
//! the set saves, and the sets are kept in the order of that count over the
//! set's bytes (the root always), a knapsack's greedy order. The rest is
//! dropped, the arenas compacted in place and the search resumes with the
//! bound raising. (The largest sets, those nearest the root, were kept
//! before: with that and the doubling arenas below, the sparse 40x80 bench
//! under 64 MiB ended a median 15.26 % below the tree, now 13.39 %, side by
//! side: `results/bench/exact-evict-work.txt`.)
//!
//! Everything a record holds is a valid lower bound of C(F, i) or its exact
//! value whatever else the store holds, so dropping records never makes a
//! bound invalid: the search below a dropped set only starts again from
//! its static bounds. Exact values are kept as lower bounds (their subtrees
//! may be gone; the final round proves again what the tree is rebuilt
//! from). The global bound (the root's record, always kept)
//! never decreases.
//!
//! Memory. Under a limit the candidate arenas are reserved whole at the
//! start (address space only: a page counts once written), so they never
//! grow by doubling, which held the old and the new allocation at once and
//! left the store at about half its limit. They count by their high-water
//! mark, as the pages once written stay with the process. A new set that
//! fits within that mark and the set table's capacity takes no new memory
//! and is always recorded; one that grows the store must leave an eighth
//! of the limit free ([`crate::engine::EVICTION_SHARE`]). That eighth holds
//! an eviction's working copies (16 bytes a stored set to rank them, then
//! the kept sets' records while the set table is rebuilt at its capacity,
//! the old table dropped first; the arenas are compacted in place) and
//! what grows outside the records between two evictions (the sets that got
//! cover floors, stationary candidates' values), which a check every few
//! thousand expansions holds within the limit (it stops the round as the
//! limit does). Should the reservation fail, the store grows as without a
//! limit and the search runs with the limit less the quarter kept, so that
//! the old and the compacted allocations fit together.
//!
//! A round between two evictions that changed nothing the store keeps (no
//! new set among the kept ranks, no kept value raised) would repeat
//! itself: the next round's first target is then nearer the bound (its
//! step halved, down to the bound raising's least share), and when even
//! the least step learns nothing the search stops with status
//! `memory_limit`.

use crate::bits::Bits;
use crate::engine::{set_bytes, sval_bytes, Abort, Answer, Engine, Rec, CAND_BYTES, EXACT};

/// The share of the memory limit kept at an eviction.
pub(crate) const KEEP_SHARE: f64 = 0.25;

/// An eviction's order of the stored sets: the root first, then by the
/// work below the set per byte it takes (a knapsack's greedy order), its
/// size, a fold of its bits. A rank depends on the set and its record
/// alone, so the order is the same on every machine and in any order of
/// iteration; sets of one rank are kept or dropped together.
type Rank = u64;

/// The bytes a stored set takes besides stationary candidates' values.
fn record_bytes<const W: usize>(r: &Rec) -> f64 {
    set_bytes::<W>() + r.len as f64 * CAND_BYTES
}

fn rank<const W: usize>(set: &Bits<W>, r: &Rec, root: &Bits<W>) -> Rank {
    if set == root {
        return u64::MAX;
    }
    let n = set.len();
    // States per byte: a non-negative f32's bits order as the f32 does
    // (and below the root's).
    let density = (r.work as f64 / record_bytes::<W>(r)) as f32;
    let fold = set.0.iter().fold(0u64, |a, &w| a.rotate_left(17) ^ w);
    let fold = (fold ^ (fold >> 16) ^ (fold >> 32) ^ (fold >> 48)) & 0xffff;
    (density.to_bits() as u64) << 32 | (n.min(0xffff) as u64) << 16 | fold
}

/// What the last eviction kept, to tell whether the next round learnt
/// anything that survives.
#[derive(Debug, Default)]
pub(crate) struct Evictor {
    /// Sets ranked at least this were kept.
    cutoff: Rank,
    /// The knowledge of the kept sets ([`knowledge`]).
    kept: Option<(usize, u128)>,
    /// Evictions so far.
    pub evictions: u64,
    /// Sets dropped over all evictions.
    pub sets_dropped: u64,
}

impl Evictor {
    /// Evicts all but the highest ranked sets of `eng`'s store within
    /// `keep_bytes`; false (nothing changed) when the round since the last
    /// eviction learnt nothing among the sets that were kept then and its
    /// first step was the least already (else the next round's first step
    /// is halved).
    pub(crate) fn evict<const W: usize>(
        &mut self,
        eng: &mut Engine<'_, W>,
        keep_bytes: f64,
    ) -> bool {
        if let Some(before) = self.kept {
            if knowledge(eng, self.cutoff) == before {
                if eng.first_share <= crate::raise::MIN_SHARE {
                    return false;
                }
                eng.first_share = (eng.first_share / 2.0).max(crate::raise::MIN_SHARE);
            }
        }
        let root = eng.root;
        let cutoff = cutoff(eng, keep_bytes);
        let before = eng.memo.len();
        if eng.reserved {
            // Rebuilt at the same capacity (a retain leaves tombstones that
            // count against it), the old table dropped first.
            let cap = eng.memo.capacity();
            let kept: Vec<(Bits<W>, Rec)> = eng
                .memo
                .drain()
                .filter(|(set, r)| rank(set, r, &root) >= cutoff)
                .collect();
            eng.memo = Default::default();
            eng.memo.reserve(cap);
            eng.memo.extend(kept);
        } else {
            eng.memo.retain(|set, r| rank(set, r, &root) >= cutoff);
        }
        let memo = &eng.memo;
        eng.covered.retain(|set| memo.contains_key(set));
        eng.covered.shrink_to_fit();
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
        eng.arena_hwm = eng.arena_hwm.max(eng.cand_value.len());
        eng.cand_value.truncate(to);
        eng.cand_task.truncate(to);
        if !eng.reserved {
            eng.cand_value.shrink_to_fit();
            eng.cand_task.shrink_to_fit();
            eng.memo.shrink_to_fit();
        }
        let memo = &eng.memo;
        eng.sval.retain(|(set, _, _), e| {
            e.1 = false;
            memo.contains_key(set)
        });
        eng.sval.shrink_to_fit();
        self.evictions += 1;
        self.sets_dropped += (before - eng.memo.len()) as u64;
        self.cutoff = cutoff;
        self.kept = Some(knowledge(eng, cutoff));
        true
    }
}

/// The least rank such that the sets ranked at least it fit in
/// `keep_bytes` (the root at least).
fn cutoff<const W: usize>(eng: &Engine<'_, W>, keep_bytes: f64) -> Rank {
    // Stationary candidates' entries, per set.
    let mut svals: rustc_hash::FxHashMap<Bits<W>, f64> = Default::default();
    if eng.b.has_stationary {
        for (set, _, _) in eng.sval.keys() {
            *svals.entry(*set).or_default() += sval_bytes::<W>();
        }
    }
    // 16 bytes a set (a stored set takes at least 80).
    let mut ranked: Vec<(Rank, f32)> = eng
        .memo
        .iter()
        .map(|(set, r)| {
            let bytes = record_bytes::<W>(r) + svals.get(set).copied().unwrap_or(0.0);
            (rank(set, r, &eng.root), bytes as f32)
        })
        .collect();
    ranked.sort_unstable_by_key(|x| std::cmp::Reverse(x.0));
    let mut total = 0.0;
    for (i, &(rk, bytes)) in ranked.iter().enumerate() {
        total += bytes as f64;
        if total > keep_bytes {
            // Drop this rank and every lower one (the root stays).
            return if i == 0 { u64::MAX } else { rk + 1 };
        }
    }
    0
}

/// (sets, sum of the candidate values' bit patterns) over the stored sets
/// ranked at least `cutoff`. The values are >= 0 and only grow, and so do
/// their bit patterns: the sum is exact and independent of the order of
/// iteration. (A value proven exact again is no progress.)
fn knowledge<const W: usize>(eng: &Engine<'_, W>, cutoff: Rank) -> (usize, u128) {
    let (mut sets, mut sum) = (0, 0u128);
    for (set, r) in &eng.memo {
        if rank(set, r, &eng.root) < cutoff {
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
    on_raise: &mut dyn FnMut(&mut Engine<'_, W>),
) -> Answer {
    let mut res = first;
    let mut raised = false;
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
        if !raised && eng.sw.bound_raising {
            // The first hand-over (at the switch or the first eviction).
            raised = true;
            on_raise(eng);
        }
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

    /// Work per byte of a stored set, as the eviction ranks it.
    fn density<const W: usize>(r: &Rec) -> f64 {
        r.work as f64 / record_bytes::<W>(r)
    }

    #[test]
    fn an_eviction_keeps_the_root_and_the_most_work_per_byte_within_its_share() {
        let cases = [
            (1, 0.3, false),
            (2, 0.1, false),
            (3, 0.2, true),
            (4, 0.1, true),
        ];
        for (seed, density_of_fails, reserved) in cases {
            let mut gc = GeneratorConfig::new(16, 30, 1);
            gc.fail_density = density_of_fails;
            let inst = generate(&gc, seed).unwrap();
            let b = Renumbered::<1>::new(&inst);
            let all = Bits::<1>::full(30);
            // A limit far above the store: reserved arenas, no eviction.
            let cfg = crate::ExactConfig {
                memory_limit_bytes: reserved.then_some(1 << 30),
                ..Default::default()
            };
            let mut eng = Engine::<1>::new(&b, &cfg, std::time::Instant::now(), all);
            assert_eq!(eng.reserve_arenas(), reserved, "seed {seed}");
            let opt = eng.solve(all, 0, f64::INFINITY, 0);
            assert!(matches!(opt, Answer::Exact(_)));
            let before: Vec<(Bits<1>, Rec)> = eng.memo.iter().map(|(s, r)| (*s, *r)).collect();
            let total: f64 = before.iter().map(|(_, r)| record_bytes::<1>(r)).sum();
            let cands: rustc_hash::FxHashMap<Bits<1>, (Vec<u16>, Vec<f64>)> = before
                .iter()
                .map(|(s, r)| {
                    let (a, n) = (r.off as usize, r.len as usize);
                    let tasks = eng.cand_task[a..a + n].to_vec();
                    (*s, (tasks, eng.cand_value[a..a + n].to_vec()))
                })
                .collect();
            assert!(before.len() > 50, "seed {seed}: {} sets", before.len());
            let keep = total / 4.0;
            let (table, bytes) = (eng.memo.capacity(), eng.store_bytes());
            let mut ev = Evictor::default();
            assert!(ev.evict(&mut eng, keep));
            if reserved {
                // In place: the table keeps its capacity, the arenas their
                // high-water mark, and the store's bytes do not grow.
                assert_eq!(eng.memo.capacity(), table, "seed {seed}");
                assert!(eng.store_bytes() <= bytes, "seed {seed}");
            } else {
                assert!(eng.store_bytes() < bytes, "seed {seed}");
            }
            let kept: f64 = eng.memo.values().map(record_bytes::<1>).sum();
            assert!(kept <= keep, "seed {seed}: {kept} > {keep}");
            assert!(eng.memo.contains_key(&all), "seed {seed}: the root dropped");
            assert!(eng.memo.len() < before.len());
            // Every kept set (the root aside) holds at least the work per
            // byte of every dropped one.
            let least_kept = eng
                .memo
                .iter()
                .filter(|(s, _)| **s != all)
                .map(|(_, r)| density::<1>(r))
                .fold(f64::INFINITY, f64::min);
            let most_dropped = before
                .iter()
                .filter(|(s, _)| !eng.memo.contains_key(s))
                .map(|(_, r)| density::<1>(r))
                .fold(0.0, f64::max);
            assert!(
                least_kept >= most_dropped * (1.0 - 1e-6),
                "seed {seed}: kept {least_kept} < dropped {most_dropped}"
            );
            // The kept records are the old ones, compacted: the same
            // candidates and values (exact ones now lower bounds).
            for (s, r) in &before {
                if let Some(k) = eng.memo.get(s) {
                    assert_eq!((r.len, r.work), (k.len, k.work));
                    let (old_tasks, old_values) = &cands[s];
                    let z = k.off as usize;
                    let n = k.len as usize;
                    assert_eq!(&eng.cand_value[z..z + n], &old_values[..]);
                    let tasks: Vec<u16> = old_tasks.iter().map(|t| t & !EXACT).collect();
                    assert_eq!(&eng.cand_task[z..z + n], &tasks[..]);
                }
            }
        }
    }
}
