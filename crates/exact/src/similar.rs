//! Similarity between ambiguity sets (after STreeD's similarity bound).
//!
//! On an instance whose durations satisfy the triangle inequality (over
//! the positions, home included), a tree for F restricted to a subset G
//! (faults of F \ G dropped, vertices that no longer split removed) is a
//! tree for G whose every path is a subsequence of the same fault's path
//! in F, so no dearer (skipping a stop never costs more; a stationary
//! task's duration is >= 0). So the cost of a tree splits over any
//! partition of its faults, each part paying at least what it would pay
//! alone.
//!
//! When a new set F is recorded, each split of F by one of its candidates
//! i0 that puts at most [`MAX_SIDE`] faults on one side A gives the
//! partition F = G + A with G = F \ A (a child of F, often searched
//! already from another parent: the same tasks passed in another order).
//! If G is stored, every robotic candidate i of F (position q) gets
//!
//! ```text
//! C(F, i) >= [C(G, i) if i splits G, else V(G, q)] + sum over the parts S of A by i of own(S)
//! ```
//!
//! Take the best subtrees below i. Restricted to G they form a tree for G
//! that starts with i if i splits G (at least C(G, i), what the store knows
//! of it), or else a tree for G from q (at least the store's bound of
//! V(G, q): its candidates priced from q). The faults of A pay besides: a
//! part S of A on a side X of i pays p_k ret(q) if X = {k}; else each of
//! its faults has a further task below i, at least the cheapest move from
//! q into another task splitting F plus the cheapest move home
//! (`child_moves`), and the tree restricted to S is a tree for S from q:
//! own(S) is the larger of that sum and S's own value from q (exact for
//! two or three faults, the store's bound for more, if stored). The parts are
//! disjoint, so the terms add. With A = {k} and
//! without the faults' own parts this is STreeD's similarity bound; the
//! parts, the positions and the larger sides are worth it on sparse
//! signatures (25x40 at density 0.1, ten instances: 3.25 M states with
//! the one-fault subsets alone, 1.02 M with the sides of up to four
//! faults, 0.64 M with the stored values priced from q, 0.57 M with sides
//! of up to six).
//!
//! The bound is applied when a set is recorded, and again at a later
//! visit that is about to expand the set once the store has grown by a
//! factor of about 1.41 since (a [`generation`](crate::engine::generation)
//! kept in spare bits of the record: no more bytes per set), since the
//! subsets stored meanwhile and what was learnt of them raise it further
//! (ten sparse 25x40 instances: 0.57 M states expanded with the bound
//! applied once, 0.37 M with it applied again; the whole-process CPU time
//! 1.08 times less). Statistic `similarity_reapplied`.
//!
//! It runs only on sparse signatures, up to a mean split share of 0.26
//! (0.15 above 128 faults; [`crate::bounds::SIMILARITY_MAX_SPLIT`], with
//! the measurements): on dense ones its look-ups cost more time than the
//! states it saves (40x80 at the default density 0.3: 2-4 times fewer
//! states, 1.5 times the time).
//! Statistic `similarity_raises`.

use crate::bits::Bits;
use crate::bounds::StateInfo;
use crate::engine::{Engine, Rec, EXACT, TASK};

/// A candidate the similarity bound may raise: robotic, not known exactly.
#[derive(Clone, Copy)]
struct Raisable<const W: usize> {
    /// Its task's fail set.
    fails: Bits<W>,
    /// The least cost of a fault's path below it that has another task
    /// (NaN until needed).
    moves: f64,
    /// Its value, raised.
    value: f64,
    /// Its index in the candidate arena.
    c: u32,
    /// Its task's position.
    q: u32,
    /// Its fail side's size in the set.
    nf: u32,
    task: u16,
}

/// The similarity bound's buffers, reused from one new set to the next.
#[derive(Default)]
pub(crate) struct Scratch<const W: usize> {
    /// The candidates of the new set that the bound may raise.
    cands: Vec<Raisable<W>>,
    /// The distinct small sides of the set's splits.
    sides: Vec<Bits<W>>,
    /// The small sides whose complements are stored, with their records.
    found: Vec<(Bits<W>, Rec)>,
    /// What is known of the parts of the small side being merged, indexed
    /// by the part's members as a mask over the side's (see [`Parts`]);
    /// boxed once, so that taking the scratch copies no table.
    parts: Option<Box<Parts>>,
}

/// The parts of one small side A (at most [`MAX_SIDE`] faults): each part
/// S of A below a candidate is a subset of A, so it is named by a mask over
/// A's members (bit x: A's x-th fault), and its mass and its record (looked
/// up once) are kept per mask, valid while `stamp` equals `now`.
pub(crate) struct Parts {
    now: u32,
    stamp: [u32; 1 << MAX_SIDE],
    mass: [f64; 1 << MAX_SIDE],
    /// The part's record, if it was looked up (`looked`) and is stored.
    rec: [Option<Rec>; 1 << MAX_SIDE],
    looked: [bool; 1 << MAX_SIDE],
    /// A's members, ascending, and their priors.
    members: [usize; MAX_SIDE],
    priors: [f64; MAX_SIDE],
    len: usize,
}

impl Default for Parts {
    fn default() -> Self {
        Parts {
            now: 0,
            stamp: [0; 1 << MAX_SIDE],
            mass: [0.0; 1 << MAX_SIDE],
            rec: [None; 1 << MAX_SIDE],
            looked: [false; 1 << MAX_SIDE],
            members: [0; MAX_SIDE],
            priors: [0.0; MAX_SIDE],
            len: 0,
        }
    }
}

impl Parts {
    /// Starts the side `small` (at most [`MAX_SIDE`] faults): every mask
    /// forgotten.
    fn start<const W: usize>(&mut self, small: &Bits<W>, p: &[f64]) {
        self.now = self.now.wrapping_add(1);
        if self.now == 0 {
            self.stamp = [0; 1 << MAX_SIDE];
            self.now = 1;
        }
        let mut n = 0;
        small.for_each(|k| {
            self.members[n] = k;
            self.priors[n] = p[k];
            n += 1;
        });
        self.len = n;
    }

    /// The mask of the side's members that are in `set`.
    #[inline(always)]
    fn mask_of<const W: usize>(&self, set: &Bits<W>) -> usize {
        let mut m = 0;
        for x in 0..self.len {
            m |= (set.contains(self.members[x]) as usize) << x;
        }
        m
    }

    /// The mask of the whole side.
    #[inline(always)]
    fn full(&self) -> usize {
        (1 << self.len) - 1
    }

    /// Makes the slot of `mask` current (its mass summed once).
    #[inline(always)]
    fn slot(&mut self, mask: usize) {
        if self.stamp[mask] != self.now {
            self.stamp[mask] = self.now;
            let mut m = 0.0;
            for x in 0..self.len {
                if mask >> x & 1 == 1 {
                    m += self.priors[x];
                }
            }
            self.mass[mask] = m;
            self.looked[mask] = false;
        }
    }
}

/// The largest side of a split whose complement is looked up (measured on
/// the ten sparse 25x40 instances, seed 1: 0.64 M states with 4, 0.57 M
/// with 6 at 1.15x less CPU than 4, 0.58 M with 8 at more time).
pub(crate) const MAX_SIDE: usize = 6;

/// The store's growth, in generations, before the bound is applied again
/// to a set about to be expanded.
pub(crate) const REAPPLY_STEPS: u16 = 1;

impl<const W: usize> Engine<'_, W> {
    /// Whether the similarity bound acts on `set`.
    pub(crate) fn similar_applies(&self, set: &Bits<W>) -> bool {
        self.sw.similarity && self.sw.cache && self.b.similarity && set.len() >= 4
    }

    /// Whether the similarity bound is worth applying again to the stored
    /// `set` (record `rec`) about to be expanded: the store has grown by
    /// [`REAPPLY_STEPS`] generations since it was last applied.
    pub(crate) fn similar_again(&self, set: &Bits<W>, rec: &Rec) -> bool {
        let g = crate::engine::generation(self.memo.len());
        g >= rec.generation() + REAPPLY_STEPS && self.similar_applies(set)
    }

    /// Applies the similarity bound again at `set`'s record `rec`: its
    /// candidates raised, its `lb_any` refreshed, its generation now's.
    /// The new record.
    pub(crate) fn apply_similar(&mut self, set: &Bits<W>, mut rec: Rec) -> Rec {
        let info = self.light_info(set, &rec);
        self.similar(set, rec.off as usize, rec.len as usize, &info, None);
        self.spare_infos.push(info);
        self.counters.similarity_reapplied += 1;
        rec.peel = Rec::with_generation(rec.peel, crate::engine::generation(self.memo.len()));
        rec.lb_any = self.lb_any(rec.off as usize, rec.len as usize, rec.mass);
        if let Some(r) = self.memo.get_mut(set) {
            *r = rec;
        }
        rec
    }

    /// The own share of a part S of the small side below candidate `cd`
    /// (`part`: S, its size, its mask over the side in `parts`), on the
    /// side of `whole` faults of F (module docs): p_k ret(q) if that side is
    /// {k}, else the larger of each fault's further task and S's own value
    /// from q (exact for two or three faults, the store's bound for more if stored;
    /// `parts`: the side's masses and records, each looked up once).
    #[inline(always)]
    fn part_own(
        &self,
        (part, np, mask): (Bits<W>, u32, usize),
        whole: usize,
        cd: &mut Raisable<W>,
        info: &StateInfo,
        parts: &mut Parts,
    ) -> f64 {
        let b = self.b;
        let q = cd.q as usize;
        if whole == 1 {
            return b.p[part.first()] * b.ret(q);
        }
        if cd.moves.is_nan() {
            let (first, ret) = b.child_moves(cd.task as usize, info, None);
            cd.moves = first + ret;
        }
        parts.slot(mask);
        let v = parts.mass[mask] * cd.moves;
        if np == 2 || np == 3 {
            if let Some((t, _)) = b.closed_form(&part, np as usize, q, self.sw.terminal) {
                return v.max(t);
            }
        }
        if np < 3 {
            return v;
        }
        if !parts.looked[mask] {
            parts.looked[mask] = true;
            parts.rec[mask] = self.memo.get(&part).copied();
        }
        match parts.rec[mask] {
            Some(pr) => v.max(self.bound_of(&part, &pr, q)),
            None => v,
        }
    }

    /// Raises the static bounds of the new record `set` (candidates at
    /// `off..off + len`, `info` its state information) from its stored
    /// subsets F \ A, A a side of at most [`MAX_SIDE`] faults of one of
    /// its splits (module docs). `moves`: per candidate, the moves below it
    /// (first + ret) where the record's static bounds computed them, else
    /// NaN (None on a later visit: computed when needed).
    pub(crate) fn similar(
        &mut self,
        set: &Bits<W>,
        off: usize,
        len: usize,
        info: &StateInfo,
        moves: Option<&[f64]>,
    ) {
        if !self.similar_applies(set) {
            return;
        }
        let b = self.b;
        let n = set.len() as usize;
        let lim = MAX_SIDE;
        // Sets of at most this many faults are in closed form, never stored
        // (two-fault sets are not looked up even with the switch off).
        let stored_above = b.closed_max(self.sw.terminal).max(2);
        let Scratch {
            mut cands,
            sides: mut seen,
            mut found,
            parts,
        } = std::mem::take(&mut self.similar_scratch);
        let mut parts = parts.unwrap_or_default();
        // The distinct small sides, then their complements' records (the
        // look-ups apart from the merges, so that their cache misses
        // overlap).
        cands.clear();
        seen.clear();
        for c0 in off..off + len {
            let t = self.cand_task[c0];
            let i0 = (t & TASK) as usize;
            let fails = b.fails[i0];
            let nf = set.and(&fails).len() as usize;
            if let Some(q) = b.robotic_pos(i0) {
                // Known exactly (on a visit after the first): left alone.
                if t & EXACT == 0 {
                    cands.push(Raisable {
                        fails,
                        moves: moves.map_or(f64::NAN, |m| m[c0 - off]),
                        value: self.cand_value[c0],
                        c: c0 as u32,
                        q: q as u32,
                        nf: nf as u32,
                        task: t & TASK,
                    });
                }
            }
            let small = if nf <= lim {
                set.and(&fails)
            } else if n - nf <= lim {
                set.and_not(&fails)
            } else {
                continue;
            };
            if n - (small.len() as usize) > stored_above && !seen.contains(&small) {
                seen.push(small);
            }
        }
        found.clear();
        for small in &seen {
            if let Some(r) = self.memo.get(&set.and_not(small)) {
                found.push((*small, *r));
            }
        }
        // A first read of each found record's candidates, so that their
        // cache misses overlap too instead of one merge waiting for each.
        let mut touch = 0u16;
        for (_, r) in found.iter().filter(|(_, r)| r.len > 0) {
            let (a, z) = (r.off as usize, (r.off + r.len as u32) as usize - 1);
            touch ^= self.cand_task[a];
            touch ^= self.cand_value[a].to_bits() as u16 ^ self.cand_value[z].to_bits() as u16;
        }
        std::hint::black_box(touch);
        // The raises are kept beside the candidates and written back at
        // the end (the subsets' records are other arena ranges).
        let mut raises = 0;
        for &(small, r) in &found {
            let sub = set.and_not(&small);
            let small_len = small.len();
            // The masses and records of A's parts (A itself the most
            // often: most candidates leave it whole), each found once.
            parts.start(&small, &b.p);
            let full = parts.full();
            let range = r.off as usize..(r.off + r.len as u32) as usize;
            let (sub_tasks, sub_values) = (&self.cand_task[range.clone()], &self.cand_value[range]);
            let mut x = 0;
            for cd in cands.iter_mut() {
                let t = cd.task;
                while x < sub_tasks.len() && (sub_tasks[x] & TASK) < t {
                    x += 1;
                }
                let q = cd.q as usize;
                let rest = if x < sub_tasks.len() && (sub_tasks[x] & TASK) == t {
                    sub_values[x]
                } else {
                    let f = sub.and(&cd.fails).len();
                    if f != 0 && f != sub.len() {
                        continue;
                    }
                    self.bound_of(&sub, &r, q)
                };
                // The small side's own part below i: each side of it by i
                // from q (a tree restricted to it), or each fault's path.
                // (part, its side's size in F, its size, its mass or NaN.)
                let nfi = cd.nf as usize;
                let fs = small.and(&cd.fails);
                let mut own = 0.0;
                if fs == Bits::EMPTY || fs == small {
                    // A whole on one side of i (the most common case).
                    let whole = if fs == Bits::EMPTY { n - nfi } else { nfi };
                    let side = (small, small_len, full);
                    own += self.part_own(side, whole, cd, info, &mut parts);
                } else {
                    let fmask = parts.mask_of(&fs);
                    let nfp = fmask.count_ones();
                    let ps = small.and_not(&cd.fails);
                    own += self.part_own((fs, nfp, fmask), nfi, cd, info, &mut parts);
                    let pass = (ps, small_len - nfp, full ^ fmask);
                    own += self.part_own(pass, n - nfi, cd, info, &mut parts);
                }
                let known = rest + own;
                if known > cd.value {
                    cd.value = known;
                    raises += 1;
                }
            }
        }
        for cd in &cands {
            self.cand_value[cd.c as usize] = cd.value;
        }
        self.counters.similarity_raises += raises;
        self.similar_scratch = Scratch {
            cands,
            sides: seen,
            found,
            parts: Some(parts),
        };
    }
}
