//! A set's record: its candidates' static bounds when it is first met,
//! what the store knows of each candidate since, and the children's bounds
//! during a visit.

use super::{Abort, Engine, Rec, EXACT, LAZY, TASK};
use crate::bits::Bits;
use crate::bounds::StateInfo;
use rustc_hash::FxHashMap;

/// The set-dependent part of a child's static bound ([`Engine::child_bound`]
/// without the moves of the task above it).
#[derive(Clone, Copy)]
enum Part {
    /// One fault, of this prior: it goes home.
    Single(f64),
    /// Two faults: priced from the pair table.
    Pair,
    /// Three faults: priced by [`Renumbered::triple`].
    Triple,
    /// Stored (its bound valid from every position), or 0 with the move
    /// bound off.
    Known(f64),
    /// Not stored: mass, Huffman cost and depth terms.
    Static(f64, f64, f64),
}

/// The distinct splits of the set being recorded, with their sides' parts.
#[derive(Default)]
pub(super) struct Splits<const W: usize> {
    ids: FxHashMap<Bits<W>, u32>,
    sides: Vec<[(Bits<W>, Part); 2]>,
}

impl<const W: usize> Splits<W> {
    pub(super) fn clear(&mut self) {
        self.ids.clear();
        self.sides.clear();
    }
}

/// What [`Engine::cheap_candidate_bound`] sums over the two sides of a
/// split.
#[derive(Default)]
struct CheapSides {
    /// The sides of one or two faults, exactly.
    exact: f64,
    /// Their mass.
    small_mass: f64,
    /// The mass of the sides of two faults (their Huffman cost).
    small_h: f64,
    /// The larger sides' entropy terms.
    entropy: f64,
    big_sides: u32,
}

impl<const W: usize> Engine<'_, W> {
    /// The record of `set`, created with the static bounds of its
    /// candidates when new. None when the memory limit forbids a new one.
    pub(super) fn record(&mut self, set: &Bits<W>) -> Option<Rec> {
        if let Some(r) = self.memo.get(set) {
            self.counters.memo_hits += 1;
            return Some(*r);
        }
        let b = self.b;
        let mut info = self.info.take().unwrap_or_default();
        b.fill_state_info(set, &self.sw, &mut info);
        if self.over_limit(info.n_split) {
            self.abort = Some(Abort::Memory);
            self.info = Some(info);
            return None;
        }
        let off = self.cand_value.len() as u32;
        self.splits.clear();
        let mut moves_of = std::mem::take(&mut self.record_moves);
        moves_of.clear();
        // Deferred bounds: the Huffman cost of the set, shared by every
        // candidate's cheap bound. Not at the root, whose candidates'
        // bounds are the global bound.
        let lazy = self.defers && *set != self.root;
        let whole = if lazy {
            self.whole_terms(set, info.size)
        } else {
            (0.0, 0.0)
        };
        // Dominance: everywhere with split classes (poses), else only on
        // small sets (`dominance::PLAIN_MAX_SET`).
        let dom =
            self.sw.dominance && (b.shared_classes || info.size <= crate::dominance::PLAIN_MAX_SET);
        for &i in &info.split_tasks {
            if dom && !b.stationary(i) && b.dominated(set, i) {
                self.counters.dominated += 1;
                continue;
            }
            if lazy && !b.stationary(i) {
                let (v, moves) = self.cheap_candidate_bound(set, i, &info, whole);
                moves_of.push(moves);
                self.cand_value.push(v);
                self.cand_task.push(i as u16 | LAZY);
                continue;
            }
            let (v, moves) = if b.stationary(i) {
                let fails = &b.fails[i];
                let v = self.child_bound(&set.and_not(fails), i, &info, None)
                    + self.child_bound(&set.and(fails), i, &info, None);
                (v, f64::NAN)
            } else {
                self.robotic_candidate_bound(set, i, &info)
            };
            moves_of.push(moves);
            self.cand_value.push(v);
            self.cand_task.push(i as u16);
        }
        let len = self.cand_value.len() - off as usize;
        if self.sw.info_bound && self.sw.move_bound {
            self.info_raise(set, off as usize, len, &info);
        }
        self.similar(set, off as usize, len, &info, Some(&moves_of));
        self.record_moves = moves_of;
        let lb_any = self.lb_any(off as usize, len, info.mass);
        let rec = Rec {
            mass: info.mass,
            lb_any,
            ret: info.ret,
            arr: info.arr,
            off,
            len: len as u16,
            peel: Rec::with_generation(
                info.peel.min(super::PEEL as usize) as u16,
                super::generation(self.memo.len()),
            ),
            work: 0,
        };
        self.memo.insert(*set, rec);
        self.info = Some(info);
        Some(rec)
    }

    /// The cheap bound of a robotic candidate's C(F, i), a lower bound of
    /// its static bound ([`Engine::robotic_candidate_bound`]): sides of
    /// one or two faults exactly (three-fault sides are priced by their
    /// entropy here: measured, their closed form costs more than it prunes
    /// in this bound); the larger sides together pay their
    /// mass times (first + ret - arr) plus arr times their Huffman costs,
    /// whose sum is at least H(F) - P(F) less the small sides' (a split
    /// of F into A and B followed by Huffman trees is a tree over F, so
    /// P(F) + H(A) + H(B) >= H(F)) and at least the sum of the sides'
    /// entropy bounds P(S) log2 P(S) - sum_{k in S} p_k log2 p_k
    /// (Shannon); the depth terms are left out. `whole`: H(F) and
    /// sum_{k in F} p_k log2 p_k.
    fn cheap_candidate_bound(
        &mut self,
        set: &Bits<W>,
        i: usize,
        info: &StateInfo,
        whole: (f64, f64),
    ) -> (f64, f64) {
        let b = self.b;
        let fs = set.and(&b.fails[i]);
        let nf = fs.len() as usize;
        let (mut mass_f, mut pl_f) = (0.0, 0.0);
        fs.for_each(|k| {
            mass_f += b.p[k];
            pl_f += self.plogp[k];
        });
        let pos = b.after(0, i);
        let mut sides = CheapSides::default();
        self.cheap_side(&mut sides, (mass_f, pl_f, nf), pos, || fs);
        let pass = (info.mass - mass_f, whole.1 - pl_f, info.size - nf);
        // The pass side's set is built only when it is small (a big side
        // needs only its mass and sum of p log2 p).
        self.cheap_side(&mut sides, pass, pos, || set.and_not(&fs));
        let CheapSides {
            exact,
            small_mass,
            small_h,
            entropy,
            big_sides,
        } = sides;
        if big_sides == 0 {
            return (exact, f64::NAN);
        }
        let big_mass = info.mass - small_mass;
        let (first, ret) = b.child_moves(i, info, None);
        // Less a margin for the rounding of the sums taken apart.
        let depth = (whole.0 - info.mass - small_h).max(entropy * (1.0 - 1e-9));
        let big = big_mass * (first + ret - info.arr) + info.arr * depth.max(0.0);
        // The walk bound of the larger sides together: their Huffman costs
        // sum to at least `depth`, and the least increment over the deeper
        // side's depths serves both (the `walk` module).
        let deep = nf.max(info.size - nf);
        let walk = b.walk_of_depth(i, deep, big_mass, depth.max(0.0), &self.sw);
        (exact + big.max(walk).max(0.0), first + ret)
    }

    /// One side of [`Engine::cheap_candidate_bound`]'s split (its mass,
    /// sum of p log2 p and size; `faults` builds its set, needed only for
    /// one or two faults) into `acc`: a side of one or two faults exactly,
    /// a larger one by its entropy term.
    #[inline(always)]
    fn cheap_side(
        &mut self,
        acc: &mut CheapSides,
        (m, pl, n): (f64, f64, usize),
        pos: usize,
        faults: impl FnOnce() -> Bits<W>,
    ) {
        let b = self.b;
        if n >= 3 || (n == 2 && !self.sw.terminal) {
            acc.big_sides += 1;
            acc.entropy += (m * log2_below(m, log2_table()) - pl).max(0.0);
        } else if n == 1 {
            // The side's own prior and mass, not the difference of sums.
            let p = b.p[faults().first()];
            acc.exact += p * b.ret(pos);
            acc.small_mass += p;
        } else if n == 2 {
            let g = faults();
            self.counters.terminal += 1;
            acc.exact += b.pair(&g, pos).0;
            let m = b.mass(&g);
            acc.small_mass += m;
            acc.small_h += m;
        }
    }

    /// The set-wide terms of [`Engine::cheap_candidate_bound`] for a set of
    /// `size` faults: its Huffman cost H(F) and sum_{k in F} p_k log2 p_k.
    fn whole_terms(&self, set: &Bits<W>, size: usize) -> (f64, f64) {
        let mut pl = 0.0;
        set.for_each(|k| pl += self.plogp[k]);
        (self.b.huffman_of_len(set, size, &[], usize::MAX).1, pl)
    }

    /// Makes candidate `c`'s deferred bound full: the static bound of
    /// [`Engine::robotic_candidate_bound`] with what the store knows of
    /// its children now (`info`: its set's state information).
    pub(super) fn refine(&mut self, set: &Bits<W>, c: usize, info: &StateInfo) {
        let i = (self.cand_task[c] & TASK) as usize;
        let fs = set.and(&self.b.fails[i]);
        let nf = fs.len() as usize;
        let mut moves = None;
        let v = self.plain_side(&fs, nf, i, info, &mut moves)
            + self.plain_side(&set.and_not(&fs), info.size - nf, i, info, &mut moves);
        self.cand_value[c] = self.cand_value[c].max(v);
        self.cand_task[c] &= !LAZY;
        self.counters.refined += 1;
    }

    /// The static bound of a robotic candidate's C(F, i) (the sum of
    /// [`Engine::child_bound`] over its two children). Tasks that split F
    /// alike (more of them the smaller F, and a user task's poses) share
    /// the children's set-dependent parts, computed once per split.
    fn robotic_candidate_bound(&mut self, set: &Bits<W>, i: usize, info: &StateInfo) -> (f64, f64) {
        let b = self.b;
        let fs = set.and(&b.fails[i]);
        // Only split classes share splits often enough to pay for the
        // lookup (measured: 3 % more instructions on plain 25x40 sets).
        let sides = if b.shared_classes {
            // The split's key: its side holding the set's first member.
            let key = if fs.contains(set.first()) {
                fs
            } else {
                set.and_not(&fs)
            };
            let known = self
                .splits
                .ids
                .get(&key)
                .map(|&id| self.splits.sides[id as usize]);
            known.unwrap_or_else(|| {
                let other = set.and_not(&key);
                let sides = [
                    (key, self.part(&key, info)),
                    (other, self.part(&other, info)),
                ];
                self.splits.ids.insert(key, self.splits.sides.len() as u32);
                self.splits.sides.push(sides);
                sides
            })
        } else {
            // One count gives both sides' sizes; each side priced at once
            // (no `Part` to dispatch on: measured, its jump table's
            // branch mispredicted 40 % of the time).
            let ps = set.and_not(&fs);
            let nf = fs.len() as usize;
            let mut moves = None;
            let vf = self.plain_side(&fs, nf, i, info, &mut moves);
            let v = vf + self.plain_side(&ps, info.size - nf, i, info, &mut moves);
            return (v, moves.map_or(f64::NAN, |(first, ret)| first + ret));
        };
        let pos = b.after(0, i);
        let moves = sides
            .iter()
            .any(|s| matches!(s.1, Part::Static(..)))
            .then(|| b.child_moves(i, info, None));
        let v = sides
            .iter()
            .map(|(g, part)| match *part {
                Part::Single(p) => p * b.ret(pos),
                Part::Pair => {
                    self.counters.terminal += 1;
                    b.pair(g, pos).0
                }
                Part::Triple => {
                    self.counters.terminal += 1;
                    b.triple(g, pos).map_or(0.0, |t| t.0)
                }
                Part::Known(v) => v,
                Part::Static(mass, h, extra) => {
                    let (first, ret) = moves.unwrap_or_default();
                    let v = crate::bounds::combine(mass, h, extra, first, ret, info.arr);
                    // The walk below this task (the part is shared by the
                    // tasks of the split, at other positions).
                    let n = g.len() as usize;
                    v.max(b.walk_bound(g, n, info.peel, &self.sw, i))
                }
            })
            .sum();
        (v, moves.map_or(f64::NAN, |(first, ret)| first + ret))
    }

    /// A side's term of [`Engine::robotic_candidate_bound`] without shared
    /// splits: the value [`Engine::part_of_len`] leads to, with the moves
    /// below task i computed once for both sides (`moves`).
    #[inline]
    fn plain_side(
        &mut self,
        g: &Bits<W>,
        n: usize,
        i: usize,
        info: &StateInfo,
        moves: &mut Option<(f64, f64)>,
    ) -> f64 {
        let b = self.b;
        let pos = b.after(0, i);
        if let Some((v, _)) = self.closed_form_of_len(g, n, pos) {
            return v;
        }
        if self.sw.cache {
            if let Some(r) = self.memo.get(g) {
                return r.lb_any;
            }
        }
        if !self.sw.move_bound {
            return 0.0;
        }
        let t = b.child_terms_of_len(g, n, &info.incr, info.peel, &self.sw, i);
        let m = *moves.get_or_insert_with(|| b.child_moves(i, info, None));
        let v = crate::bounds::combine(t.mass, t.h, t.extra, m.0, m.1, info.arr);
        self.walk_raised(v, t.walk, t.by_kraft)
    }

    /// The larger of a child's per-move bound `v` and its walk bound,
    /// counted when the walk is larger (statistic `walk_raises`; and
    /// `kraft_raises` when the walk's depth part came from the Kraft
    /// relaxation, `by_kraft`).
    #[inline]
    fn walk_raised(&mut self, v: f64, walk: f64, by_kraft: bool) -> f64 {
        if walk > v {
            self.counters.walk_raises += 1;
            self.counters.kraft_raises += by_kraft as u64;
            return walk;
        }
        v
    }

    /// The set-dependent part of a child's bound below a robotic task.
    fn part(&self, g: &Bits<W>, info: &StateInfo) -> Part {
        self.part_of_len(g, g.len() as usize, info)
    }

    /// [`Engine::part`] of a set of `n` faults.
    #[inline]
    fn part_of_len(&self, g: &Bits<W>, n: usize, info: &StateInfo) -> Part {
        match n {
            1 => return Part::Single(self.b.p[g.first()]),
            2 if self.sw.terminal => return Part::Pair,
            3 if self.b.closed_max(self.sw.terminal) >= 3 => return Part::Triple,
            _ => {}
        }
        if self.sw.cache {
            if let Some(r) = self.memo.get(g) {
                return Part::Known(r.lb_any);
            }
        }
        if !self.sw.move_bound {
            return Part::Known(0.0);
        }
        let (mass, h, extra) = self
            .b
            .child_depth_of_len(g, n, &info.incr, info.peel, &self.sw);
        Part::Static(mass, h, extra)
    }

    /// The static bound of a candidate's C(F, i) below position j, for the
    /// cache switch off.
    pub(super) fn fresh_candidate_bound(&mut self, set: &Bits<W>, i: usize, j: usize) -> f64 {
        let info = self.b.state_info(set, &self.sw);
        let fails = &self.b.fails[i];
        self.child_bound(&set.and_not(fails), i, &info, Some(j))
            + self.child_bound(&set.and(fails), i, &info, Some(j))
    }

    /// What the store knows of candidate `c` (task i) of `set` below
    /// position j: (a lower bound or the exact value of C, exact). A robotic
    /// task's C does not depend on j; a stationary task's children stay at
    /// j, so its knowledge per j lives in `sval` (the record holds a bound
    /// valid for every j).
    #[inline(always)]
    pub fn known(&self, set: &Bits<W>, j: usize, c: usize) -> (f64, bool) {
        let t = self.cand_task[c];
        let i = t & TASK;
        if self.b.stationary(i as usize) {
            return self.known_stationary(set, j, c, i);
        }
        (self.cand_value[c], t & EXACT != 0)
    }

    #[inline(never)]
    fn known_stationary(&self, set: &Bits<W>, j: usize, c: usize, i: u16) -> (f64, bool) {
        match self.sval.get(&(*set, j as u32, i)) {
            Some(&(v, e)) => (v.max(self.cand_value[c]), e),
            None => (self.cand_value[c], false),
        }
    }

    /// Records what a visit learnt of candidate `c` of `set` below j: a
    /// lower bound (kept if higher) or the exact value.
    #[inline]
    pub(super) fn learn(&mut self, set: &Bits<W>, j: usize, c: usize, v: f64, exact: bool) {
        let i = self.cand_task[c] & TASK;
        if self.b.stationary(i as usize) {
            let e = self
                .sval
                .entry((*set, j as u32, i))
                .or_insert((f64::NEG_INFINITY, false));
            if exact {
                *e = (v, true);
            } else if !e.1 {
                e.0 = e.0.max(v);
            }
        } else if exact {
            self.cand_value[c] = v;
            self.cand_task[c] = (self.cand_task[c] | EXACT) & !LAZY;
        } else {
            self.cand_value[c] = self.cand_value[c].max(v);
        }
    }

    pub(crate) fn lb_any(&self, off: usize, len: usize, mass: f64) -> f64 {
        let (tasks, values) = (
            &self.cand_task[off..off + len],
            &self.cand_value[off..off + len],
        );
        super::least(
            tasks
                .iter()
                .zip(values)
                .map(|(&t, &v)| mass * self.b.min_in[(t & TASK) as usize] + v),
        )
    }

    /// A lower bound of W(F', pos) for a child of the state with record
    /// `parent` below its task i, as known now. For a child not stored yet,
    /// the static child bound from the parent's record (its candidates are
    /// the parent's splitting tasks; the depth terms are left out), without
    /// computing the child's own information.
    /// `first_move`: the cheapest move from `pos` into another of the
    /// parent's candidates, shared by the two children of i (filled here).
    pub(super) fn child_bound_now(
        &mut self,
        set: &Bits<W>,
        pos: usize,
        i: usize,
        parent: &Rec,
        first_move: &mut Option<f64>,
    ) -> f64 {
        let n = set.len() as usize;
        if let Some((v, _)) = self.closed_form_of_len(set, n, pos) {
            return v;
        }
        if self.sw.cache {
            if let Some(v) = self.record_bound(set, pos) {
                return v;
            }
        }
        if !self.sw.move_bound {
            return 0.0;
        }
        let b = self.b;
        // The same for both children of i (from `pos`): computed once.
        let first = match *first_move {
            Some(f) => f,
            None => {
                let (off, len) = (parent.off as usize, parent.len as usize);
                let f = (off..off + len)
                    .map(|c| (self.cand_task[c] & TASK) as usize)
                    .filter(|&o| b.class[o] != b.class[i])
                    .map(|o| b.cost(pos, o))
                    .fold(f64::INFINITY, f64::min);
                let f = if f.is_finite() { f } else { 0.0 };
                *first_move = Some(f);
                f
            }
        };
        // Below a stationary task the last position may stay `pos`.
        let ret = if b.stationary(i) {
            parent.ret.min(b.ret(pos))
        } else {
            parent.ret
        };
        // Below a stationary task the child stays at `pos`: no walk.
        let t = if b.stationary(i) {
            let (mass, h, extra) = b.child_depth_of_len(set, n, &[], parent.peel(), &self.sw);
            crate::bounds::ChildTerms {
                mass,
                h,
                extra,
                walk: 0.0,
                by_kraft: false,
            }
        } else {
            b.child_terms_of_len(set, n, &[], parent.peel(), &self.sw, i)
        };
        let v = crate::bounds::combine(t.mass, t.h, t.extra, first, ret, parent.arr);
        self.walk_raised(v, t.walk, t.by_kraft)
    }

    /// min over the stored candidates of P(F) `t[j][i]` + C(F, i), if stored.
    #[inline]
    pub(super) fn record_bound(&self, set: &Bits<W>, j: usize) -> Option<f64> {
        let r = self.memo.get(set)?;
        Some(self.bound_of(set, r, j))
    }

    /// [`Engine::record_bound`] of `set`, whose record `r` is at hand.
    #[inline]
    pub(crate) fn bound_of(&self, set: &Bits<W>, r: &Rec, j: usize) -> f64 {
        let (off, len) = (r.off as usize, r.len as usize);
        if !self.b.has_stationary {
            // Every candidate robotic: its knowledge is the record's.
            let b = self.b;
            let tasks = &self.cand_task[off..off + len];
            let values = &self.cand_value[off..off + len];
            return super::least(
                tasks
                    .iter()
                    .zip(values)
                    .map(|(&t, &v)| r.mass * b.cost(j, (t & TASK) as usize) + v),
            );
        }
        (off..off + len)
            .map(|c| {
                let i = (self.cand_task[c] & TASK) as usize;
                r.mass * self.b.cost(j, i) + self.known(set, j, c).0
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// A lower bound of W(F', after(j, i)) for a child below task i, cheap:
    /// exact for |F'| <= 2, the store's knowledge if any, else the static
    /// bound from the parent's information. `j`: the parent's position, or
    /// None for a bound valid from every position.
    #[inline]
    pub(super) fn child_bound(
        &mut self,
        set: &Bits<W>,
        i: usize,
        parent: &StateInfo,
        j: Option<usize>,
    ) -> f64 {
        match self.b.robotic_pos(i).or(j) {
            Some(pos) => {
                if let Some((v, _)) = self.closed_form(set, pos) {
                    return v;
                }
            }
            // A stationary task's child, from any position: a single fault
            // may be at home already.
            None if set.len() == 1 => return 0.0,
            None => {}
        }
        if self.sw.cache {
            if let Some(r) = self.memo.get(set) {
                return r.lb_any;
            }
        }
        self.b.child_lower_bound(set, i, parent, &self.sw, j)
    }
}

impl<const W: usize> Engine<'_, W> {
    /// Raises the new record's candidates (at `off..off + len`) to their
    /// information floors (the `info` module).
    fn info_raise(&mut self, set: &Bits<W>, off: usize, len: usize, info: &StateInfo) {
        let mut tasks = std::mem::take(&mut self.info_tasks);
        let mut floors = std::mem::take(&mut self.info_floors);
        tasks.clear();
        tasks.extend(self.cand_task[off..off + len].iter().map(|&t| t & TASK));
        self.b.info_floors(
            set,
            info,
            &tasks,
            &self.plogp,
            &mut self.info_scratch,
            &mut floors,
        );
        for (x, &f) in floors.iter().enumerate() {
            let v = &mut self.cand_value[off + x];
            if f > *v {
                *v = f;
                self.counters.info_raises += 1;
            }
        }
        self.info_tasks = tasks;
        self.info_floors = floors;
    }
}

/// The least number of faults of an instance whose sets' candidate bounds
/// are deferred: on smaller ones the full bounds are cheap and most get
/// refined anyway (at 10x10 deferring cost 8 % more instructions). On
/// larger ones every set defers, the small ones too: they are most of the
/// records (at 40x80, deferring on sets of 16 faults or more only kept a
/// sixth of the refinements and none of the gain).
pub(super) const LAZY_MIN_FAULTS: usize = 16;

/// The least number of tasks of an instance that defers: with fewer, a set
/// has few candidates and most of them get tried (m = 2 at 15x20: 70 % of
/// the deferred bounds were refined, 28 % more states, 1.32 times the CPU).
pub(super) const LAZY_MIN_TASKS: usize = 20;

/// Whether an engine defers its new sets' robotic candidates' bounds
/// ([`crate::Switches::lazy_bounds`]): with the store, the move and
/// Huffman bounds, no split classes (whose shared splits are priced once
/// per record anyway), and an instance large enough.
pub(super) fn defers<const W: usize>(
    sw: &crate::Switches,
    b: &crate::bounds::Renumbered<W>,
    faults: usize,
) -> bool {
    sw.lazy_bounds
        && sw.cache
        && sw.move_bound
        && sw.huffman_bound
        && !b.shared_classes
        && b.n < LAZY as usize
        && b.n >= LAZY_MIN_TASKS
        && faults >= LAZY_MIN_FAULTS
}

/// p log2 p of each prior (0 for 0).
pub(crate) fn plogp_of(p: &[f64]) -> Vec<f64> {
    p.iter()
        .map(|&p| if p > 0.0 { p * p.log2() } else { 0.0 })
        .collect()
}

/// Segments of the mantissa in [`log2_below`]'s table.
const LOG2_SEGMENTS: usize = 256;

/// The table of [`log2_below`]: log2(1 + s / 256) for s = 0..=256, built
/// once per process.
pub(crate) fn log2_table() -> &'static [f64] {
    static TABLE: std::sync::OnceLock<Vec<f64>> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        (0..=LOG2_SEGMENTS)
            .map(|s| (1.0 + s as f64 / LOG2_SEGMENTS as f64).log2())
            .collect()
    })
}

/// A lower bound of log2(x) for x > 0, cheaper than `log2`: the exponent
/// plus the chord of log2 over the mantissa's 1/256 segment (below the
/// concave curve, by at most 3e-6), less a margin for rounding.
#[inline]
pub(crate) fn log2_below(x: f64, table: &[f64]) -> f64 {
    let normal = x.is_normal() && x > 0.0;
    if !normal || table.len() != LOG2_SEGMENTS + 1 {
        return x.log2();
    }
    let bits = x.to_bits();
    let e = ((bits >> 52) & 0x7ff) as i64 - 1023;
    let mant = bits & ((1u64 << 52) - 1);
    let s = (mant >> 44) as usize;
    let frac = (mant & ((1u64 << 44) - 1)) as f64 / (1u64 << 44) as f64;
    let (lo, hi) = (table[s], table[s + 1]);
    e as f64 + lo + (hi - lo) * frac - 1e-9
}

#[cfg(test)]
mod tests {
    use super::{log2_below, log2_table};
    use crate::bits::Bits;
    use crate::bounds::Renumbered;
    use crate::cover::tests::{exact_w, instance_with, plain_w, subsets};
    use crate::engine::Engine;
    use crate::engine::TASK;
    use crate::{ExactConfig, Switches};

    /// Three-fault sets in closed form (the `terminal` switch): the value
    /// of [`Renumbered::triple`] is the plain recursion's over every split,
    /// and its task attains it, for every three-fault set and position of
    /// sparse, dense, m = 2, pose and stationary-task instances.
    #[test]
    fn three_fault_sets_in_closed_form_equal_the_plain_recursion() {
        let mut checked = 0;
        for seed in 0..24u64 {
            let density = [0.1, 0.3, 0.5][seed as usize % 3];
            let m2 = seed % 4 == 1;
            let stationary = (seed % 4 == 2) as usize * 2;
            let (n, k) = if m2 { (6, 5) } else { (8, 9) };
            let mut inst = instance_with(n, k, seed, density, m2, stationary);
            if seed % 4 == 3 {
                let mut g = diagseq_core::generator::GeneratorConfig::new(n, k, seed);
                g.fail_density = density;
                g.pose_model = Some(diagseq_core::generator::extend::PoseModel::new(3));
                inst = diagseq_core::generator::generate(&g, 1).unwrap();
            }
            let b = Renumbered::<1>::new(&inst);
            assert_eq!(b.closed_max(true), 3);
            let kk = b.p.len();
            let mut memo = Default::default();
            for x in 0..kk {
                for y in x + 1..kk {
                    for z in y + 1..kk {
                        let mut set = Bits::<1>::EMPTY;
                        for f in [x, y, z] {
                            set.insert(f);
                        }
                        for j in 0..b.np {
                            let (v, task) = b.triple(&set, j).unwrap();
                            let want = plain_w(&b, set, j, &mut memo);
                            assert!(
                                (v - want).abs() <= 1e-12 * want.max(1.0),
                                "seed {seed} {{{x}, {y}, {z}}} at {j}: {v} vs {want}"
                            );
                            let i = task as usize;
                            let (fs, q) = (set.and(&b.fails[i]), b.after(j, i));
                            assert!(fs != Bits::EMPTY && fs != set, "seed {seed}: no split");
                            let by_task = b.mass(&set) * b.cost(j, i)
                                + plain_w(&b, fs, q, &mut memo)
                                + plain_w(&b, set.and_not(&fs), q, &mut memo);
                            assert!((by_task - v).abs() <= 1e-12 * v.max(1.0), "seed {seed}");
                            checked += 1;
                        }
                    }
                }
            }
        }
        assert!(checked > 5000, "{checked}");
    }

    #[test]
    fn the_deferred_bound_is_at_most_the_static_bound_and_the_exact_cost() {
        // Sparse, dense and m = 2 instances, random sets, every robotic
        // candidate: cheap <= static <= C(F, i).
        let (mut checked, mut ratio) = (0usize, 0.0);
        for seed in 0..150u64 {
            let density = [0.1, 0.3, 0.5][seed as usize % 3];
            let m2 = seed % 2 == 1;
            let (n, k) = if m2 { (6, 5) } else { (7, 9) };
            let inst = instance_with(n, k, seed, density, m2, (seed % 5 == 4) as usize);
            let b = Renumbered::<1>::new(&inst);
            let sw = Switches::default();
            let cfg = ExactConfig::default();
            for set in subsets::<1>(b.p.len(), seed, 6) {
                let mut eng = Engine::<1>::new(&b, &cfg, std::time::Instant::now(), set);
                eng.plogp = super::plogp_of(&b.p);
                eng.defers = true;
                let info = b.state_info(&set, &sw);
                let whole = eng.whole_terms(&set, info.size);
                for &i in &info.split_tasks {
                    if b.stationary(i) {
                        continue;
                    }
                    let cheap = eng.cheap_candidate_bound(&set, i, &info, whole).0;
                    let full = eng.robotic_candidate_bound(&set, i, &info).0;
                    let fails = &b.fails[i];
                    let q = b.after(0, i);
                    let c = exact_w(&b, set.and_not(fails), q) + exact_w(&b, set.and(fails), q);
                    assert!(
                        cheap <= full * (1.0 + 1e-12) + 1e-12,
                        "seed {seed}: cheap {cheap} > static {full}"
                    );
                    assert!(
                        full <= c * (1.0 + 1e-9) + 1e-12,
                        "seed {seed}: {full} > C {c}"
                    );
                    if full > 0.0 {
                        ratio += cheap / full;
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 2000, "{checked}");
        // Close enough to prune most candidates without the full bound.
        let mean = ratio / checked as f64;
        assert!(mean > 0.8, "mean cheap / static {mean}");
    }

    /// The deferred candidate bounds act on instances of 16 faults and 20
    /// tasks or more: there, with and without them, the same optimum
    /// (dense, sparse, stationary tasks, m = 2 expansions), and they leave
    /// most candidates unrefined.
    #[test]
    fn deferred_bounds_keep_the_optimum_on_instances_large_enough_to_defer() {
        let (mut refined, mut stored) = (0.0, 0.0);
        for seed in 0..40u64 {
            let inst = if seed % 4 == 3 {
                instance_with(20, 7, seed, 0.3, true, 0)
            } else {
                let (n, k) = (20 + seed as usize % 6, 18 + seed as usize % 13);
                let density = [0.3, 0.1][seed as usize % 2];
                instance_with(n, k, seed, density, false, (seed % 3 == 2) as usize)
            };
            let run = |lazy: bool| {
                let cfg = ExactConfig {
                    // No incumbent: the search must find the optimum itself.
                    switches: Switches {
                        lazy_bounds: lazy,
                        incumbent: false,
                        ..Default::default()
                    },
                    ..Default::default()
                };
                let mut out = crate::solve(&inst, &cfg);
                assert_eq!(out.status, diagseq_core::Status::Optimal);
                out.verify(&inst, 1e-9).unwrap();
                out
            };
            let (on, off) = (run(true), run(false));
            let (a, b) = (on.value.unwrap(), off.value.unwrap());
            assert!((a - b).abs() <= 1e-9 * b, "seed {seed}: {a} vs {b}");
            assert_eq!(off.stats["lazy_refined"], 0.0);
            refined += on.stats["lazy_refined"];
            stored += on.stats["candidates_stored"];
        }
        assert!(refined > 0.0, "no deferred bound was refined");
        assert!(refined < stored / 2.0, "{refined} of {stored} refined");
    }

    /// The similarity bound (the `similar` module) never raises a
    /// candidate above its exact C(F, i): sets recorded afresh once the
    /// store holds a whole search's knowledge, on sparse and denser
    /// signatures, against the plain recursion.
    #[test]
    fn similarity_raises_no_candidate_above_its_exact_cost() {
        let (mut checked, mut raised, mut reapplied) = (0usize, 0u64, 0u64);
        for seed in 0..60u64 {
            let density = [0.1, 0.15, 0.3][seed as usize % 3];
            // Every fourth with a stationary task (whose candidates are left
            // alone, but which may lie on the subsets' paths).
            let inst = instance_with(8, 11, seed, density, false, (seed % 4 == 3) as usize);
            let mut b = Renumbered::<1>::new(&inst);
            // On every instance (the solver turns it on for sparse ones).
            b.similarity = true;
            let cfg = ExactConfig {
                switches: Switches {
                    incumbent: false,
                    ..Default::default()
                },
                ..Default::default()
            };
            let all = Bits::<1>::full(b.p.len());
            let mut eng = Engine::<1>::new(&b, &cfg, std::time::Instant::now(), all);
            let mut memo = std::collections::HashMap::new();
            // The search with the bound (applied again on its later
            // visits) finds the optimum.
            let v = eng.solve(all, 0, f64::INFINITY, 0);
            let opt = plain_w(&b, all, 0, &mut memo);
            assert!(
                v.is_exact() && (v.value() - opt).abs() <= 1e-9 * opt,
                "seed {seed}: {v:?} vs {opt}"
            );
            reapplied += eng.counters.similarity_reapplied;
            let mut sets: Vec<Bits<1>> =
                eng.memo.keys().copied().filter(|s| s.len() >= 4).collect();
            sets.sort_unstable_by_key(|s| s.0);
            for set in sets {
                // Recorded again, with all the store knows of its subsets.
                eng.memo.remove(&set);
                let before = eng.counters.similarity_raises;
                let rec = eng.record(&set).unwrap();
                // And applied again, as on a later visit (from the record
                // alone, without the new record's state information).
                let again = eng.apply_similar(&set, rec);
                assert_eq!((again.off, again.len), (rec.off, rec.len));
                raised += eng.counters.similarity_raises - before;
                for c in rec.off as usize..(rec.off + rec.len as u32) as usize {
                    let i = (eng.cand_task[c] & TASK) as usize;
                    let fs = set.and(&b.fails[i]);
                    let q = b.after(0, i);
                    let exact =
                        plain_w(&b, fs, q, &mut memo) + plain_w(&b, set.and_not(&fs), q, &mut memo);
                    let v = eng.cand_value[c];
                    assert!(
                        v <= exact * (1.0 + 1e-9) + 1e-12,
                        "seed {seed}: candidate {i} of {:b}: {v} > C {exact}",
                        set.0[0]
                    );
                    checked += 1;
                }
            }
        }
        assert!(checked > 5000, "{checked}");
        assert!(raised > 1000, "{raised} raises");
        assert!(reapplied > 100, "{reapplied} applied again");
    }

    #[test]
    fn log2_below_is_a_close_lower_bound_of_log2() {
        let table = log2_table();
        let mut x = 1e-300_f64;
        let mut worst = 0.0_f64;
        while x < 1e300 {
            for f in [1.0, 1.0001, 1.3, 1.5, 1.7777, 1.99999] {
                let y = x * f;
                let (lb, exact) = (log2_below(y, table), y.log2());
                assert!(lb <= exact, "{y}: {lb} > {exact}");
                worst = worst.max(exact - lb);
            }
            x *= 1.37;
        }
        assert!(worst < 1e-5, "worst gap {worst}");
        // Zero and subnormals take the exact path.
        assert_eq!(log2_below(0.0, table), f64::NEG_INFINITY);
        assert_eq!(log2_below(1e-310, table), 1e-310_f64.log2());
    }

    /// A record's offset is a u32: a store that would pass that many
    /// candidates stops as at its memory limit instead of wrapping (shown
    /// with a smaller cap), and a search within the cap is not affected.
    #[test]
    fn a_store_past_its_candidate_cap_stops_as_at_its_memory_limit() {
        use crate::engine::Abort;
        let inst = instance_with(9, 12, 3, 0.3, false, 0);
        let b = Renumbered::<1>::new(&inst);
        let cfg = ExactConfig::default();
        let all = crate::bits::Bits::<1>::full(inst.n_faults());
        let mut free = Engine::<1>::new(&b, &cfg, std::time::Instant::now(), all);
        let exact = free.solve(all, 0, f64::INFINITY, 0);
        assert!(free.abort.is_none() && exact.is_exact());
        let used = free.cand_value.len();
        assert!(used > 40, "{used}");
        let mut capped = Engine::<1>::new(&b, &cfg, std::time::Instant::now(), all);
        capped.max_cands = used / 2;
        capped.solve(all, 0, f64::INFINITY, 0);
        assert_eq!(capped.abort, Some(Abort::Memory));
        assert!(capped.cand_value.len() <= used / 2);
        let mut roomy = Engine::<1>::new(&b, &cfg, std::time::Instant::now(), all);
        roomy.max_cands = used;
        assert_eq!(roomy.solve(all, 0, f64::INFINITY, 0).value(), exact.value());
        assert!(roomy.abort.is_none());
    }
}
