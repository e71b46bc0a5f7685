//! The branch-and-bound engine over states (ambiguity set F, last position j).
//!
//! `solve(F, j, budget)` answers: "is V(F, j) < budget, and if so what is
//! it?" It returns either the exact value (when it is below the budget) or a
//! valid lower bound that is >= the budget. This is the classic memoised
//! depth-first branch and bound of optimal decision tree solvers (STreeD,
//! MurTree), with the cost-to-go of SPEC section 2:
//!
//! ```text
//! V(F, j) = min over tasks i splitting F of P(F) t[j][i] + C(F, i)
//! C(F, i) = W(F_pass, i) + W(F_fail, i)
//! W(F', i) = p_k t[i][0] if F' = {k}, else V(F', i)
//! ```
//!
//! The store is keyed by the set F alone, not by (F, j): what it keeps for
//! F is, for every task i splitting F, the knowledge of C(F, i) (its exact
//! value, or the best lower bound proven so far). C does not depend on the
//! last position j, so whatever was learnt about F when it was reached from
//! one task serves when it is reached from any other: V(F, j) for a new j is
//! a scan of the record, and only the candidates that the new first move
//! makes attractive are searched further. A record is a slice of two flat
//! arenas (values, tasks): no heap allocation per state.

use crate::bits::Bits;
use crate::bounds::Bounds;
use crate::{ExactConfig, Switches};
use diagseq_core::{Control, PolicyTree, Progress, TreeBuilder, VertexId, PROGRESS_INTERVAL};
use rustc_hash::FxHashMap;
use std::time::Instant;

/// The task field's flag: C(F, task) is exact.
pub(crate) const EXACT: u16 = 1 << 15;

/// Where a set's candidates live in the arenas.
#[derive(Clone, Copy)]
pub(crate) struct Rec {
    pub mass: f64,
    /// A lower bound of V(F, j) for every j: min over the candidates of
    /// P(F) (cheapest move into the task) + C(F, i), refreshed after each
    /// visit (the values only grow).
    pub lb_any: f64,
    /// The set's cheapest move home and between splitting tasks (`ret`,
    /// `arr` of [`crate::bounds`]), for its children's bounds.
    pub ret: f64,
    pub arr: f64,
    pub off: u32,
    pub len: u16,
    /// The set's [`crate::bounds::StateInfo::peel`], saturated.
    pub peel: u16,
}

/// Bytes of one stored set besides its candidates (key, record, hash
/// control byte, hashbrown's 8/7 load factor).
pub(crate) fn set_bytes<const W: usize>() -> f64 {
    (std::mem::size_of::<(Bits<W>, Rec)>() + 1) as f64 * 8.0 / 7.0
}

/// Bytes of one stationary candidate's entry per position.
pub(crate) fn sval_bytes<const W: usize>() -> f64 {
    (std::mem::size_of::<((Bits<W>, u32, u16), (f64, bool))>() + 1) as f64 * 8.0 / 7.0
}

/// Bytes of one stored candidate (value, task).
pub(crate) const CAND_BYTES: f64 = 10.0;

/// The set-dependent part of a child's static bound ([`Engine::child_bound`]
/// without the moves of the task above it).
#[derive(Clone, Copy)]
enum Part {
    /// One fault, of this prior: it goes home.
    Single(f64),
    /// Two faults: priced from the pair table.
    Pair,
    /// Stored (its bound valid from every position), or 0 with the move
    /// bound off.
    Known(f64),
    /// Not stored: mass, Huffman cost and depth terms.
    Static(f64, f64, f64),
}

/// Sets of at most this many faults look for tasks that split them alike
/// (on larger ones two tasks rarely do, unless they are of one split class).
const SHARED_SPLITS_MAX_FAULTS: usize = 12;

/// The distinct splits of the set being recorded, with their sides' parts.
#[derive(Default)]
struct Splits<const W: usize> {
    ids: FxHashMap<Bits<W>, u32>,
    sides: Vec<[(Bits<W>, Part); 2]>,
}

impl<const W: usize> Splits<W> {
    fn clear(&mut self) {
        self.ids.clear();
        self.sides.clear();
    }
}

/// Why a search stopped early.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Abort {
    Time,
    /// The depth-first phase's share of the time limit is over: the bound
    /// raising takes over (not a stop).
    Switch,
    Memory,
    Interrupt,
}

/// Expanded states between two looks at the clock and the interrupt flag.
const CHECK_EVERY: u64 = 256;

#[derive(Default, Debug, Clone)]
pub(crate) struct Counters {
    pub expanded: u64,
    pub memo_hits: u64,
    pub bound_prunes: u64,
    pub candidate_prunes: u64,
    pub terminal: u64,
    pub cover_raises: u64,
    pub similarity_raises: u64,
    pub dominated: u64,
}

pub(crate) struct Engine<'a, const W: usize> {
    pub b: &'a Bounds<W>,
    pub sw: Switches,
    pub memo: FxHashMap<Bits<W>, Rec>,
    /// C(F, i) knowledge: exact value or lower bound.
    pub cval: Vec<f64>,
    /// The candidate task, with [`EXACT`] set when `cval` is exact.
    pub ctask: Vec<u16>,
    /// Stationary candidates' C(F, i) below a position j (set, j, task):
    /// (exact value or lower bound, exact).
    pub sval: FxHashMap<(Bits<W>, u32, u16), (f64, bool)>,
    pub counters: Counters,
    pub abort: Option<Abort>,
    control: Control,
    start: Instant,
    next_report: Instant,
    /// The incumbent's value, for progress lines.
    pub incumbent_value: Option<f64>,
    /// The root set, for the global bound in progress lines.
    root: Bits<W>,
    max_bytes: f64,
    /// Scratch for candidate ordering, one buffer per depth.
    order: Vec<Vec<(f64, u16)>>,
    /// When the plain depth-first search hands over to the bound raising.
    pub switch_at: Option<Instant>,
    /// The anytime trace: a point per root search (see [`crate::TracePoint`]).
    pub trace: Vec<crate::TracePoint>,
    /// Scratch for a new record's state information.
    info: Option<Box<crate::bounds::StateInfo>>,
    /// Scratch for a new record's distinct splits.
    splits: Splits<W>,
}

impl<'a, const W: usize> Engine<'a, W> {
    pub fn new(b: &'a Bounds<W>, cfg: &ExactConfig, start: Instant, root: Bits<W>) -> Self {
        Engine {
            b,
            sw: cfg.switches,
            memo: FxHashMap::default(),
            cval: Vec::new(),
            ctask: Vec::new(),
            sval: FxHashMap::default(),
            counters: Counters::default(),
            abort: None,
            control: cfg.control.clone(),
            start,
            next_report: start + PROGRESS_INTERVAL,
            incumbent_value: None,
            root,
            max_bytes: cfg
                .memory_limit_bytes
                .map(|m| m as f64)
                .unwrap_or(f64::INFINITY),
            order: Vec::new(),
            trace: Vec::new(),
            switch_at: None,
            info: None,
            splits: Splits::default(),
        }
    }

    /// Bytes held by the store now (allocated capacity; a hash table's
    /// buckets are 8/7 of its capacity).
    pub fn store_bytes(&self) -> f64 {
        self.memo.capacity() as f64 * set_bytes::<W>()
            + self.cval.capacity() as f64 * CAND_BYTES
            + self.sval.capacity() as f64 * sval_bytes::<W>()
    }

    /// The store's peak if `extra` more candidates and one more set were
    /// added now: a container that must grow holds its old and its new
    /// (doubled) allocation at once while it moves.
    fn peak_after(&self, extra: usize) -> f64 {
        let mut peak = self.store_bytes();
        if self.cval.len() + extra > self.cval.capacity() {
            let cap = (self.cval.capacity() * 2).max(self.cval.len() + extra);
            peak += cap as f64 * CAND_BYTES;
        }
        if self.sval.len() >= self.sval.capacity() && self.b.has_stationary {
            peak += (self.sval.capacity().max(3) * 2) as f64 * sval_bytes::<W>();
        }
        if self.memo.len() >= self.memo.capacity() {
            peak += (self.memo.capacity().max(3) * 2) as f64 * set_bytes::<W>();
        }
        peak
    }

    #[inline]
    fn check_limits(&mut self) -> bool {
        if self.abort.is_some() {
            return true;
        }
        if self.switch_at.is_some_and(|d| d <= self.start) {
            // Raising from the start: hand over at the first expansion.
            self.switch_at = None;
            self.abort = Some(Abort::Switch);
            return true;
        }
        if self.counters.expanded.is_multiple_of(CHECK_EVERY) {
            if self.control.interrupted() {
                self.abort = Some(Abort::Interrupt);
                return true;
            }
            let now = Instant::now();
            if self.control.deadline.is_some_and(|d| now >= d) {
                self.abort = Some(Abort::Time);
                return true;
            }
            if self.switch_at.is_some_and(|d| now >= d) {
                self.switch_at = None;
                self.abort = Some(Abort::Switch);
                return true;
            }
            if self.control.progress.is_some() && now >= self.next_report {
                self.next_report = now + PROGRESS_INTERVAL;
                self.control.report(&self.progress(now));
            }
        }
        false
    }

    /// The search's state now: the best tree's value (the incumbent's or a
    /// root candidate proven since), the global bound, the store's size.
    fn progress(&self, now: Instant) -> Progress {
        let incumbent = self.best_known();
        let prev = self.trace.last().map_or(0.0, |t| t.bound);
        let bound = self.root_bound(self.root).max(prev);
        Progress {
            elapsed: now - self.start,
            incumbent,
            bound: Some(incumbent.map_or(bound, |v| bound.min(v))),
            states: Some(self.memo.len() as u64),
            nodes: None,
            store_bytes: Some(self.store_bytes() as u64),
        }
    }

    /// Exact W(F', i) for |F'| <= 2 (no store needed), else None.
    #[inline]
    fn small(&mut self, set: &Bits<W>, j: usize) -> Option<(f64, u16)> {
        let n = set.len();
        if n == 1 {
            return Some((self.b.p[set.first()] * self.b.ret(j), u16::MAX));
        }
        if n == 2 && self.sw.terminal {
            self.counters.terminal += 1;
            return Some(self.b.pair(set, j));
        }
        None
    }

    /// The record of `set`, created with the static bounds of its
    /// candidates when new. None when the memory limit forbids a new one.
    fn record(&mut self, set: &Bits<W>) -> Option<Rec> {
        if let Some(r) = self.memo.get(set) {
            self.counters.memo_hits += 1;
            return Some(*r);
        }
        let b = self.b;
        let mut info = self.info.take().unwrap_or_default();
        b.fill_state_info(set, &self.sw, &mut info);
        if self.peak_after(info.n_split) > self.max_bytes {
            self.abort = Some(Abort::Memory);
            self.info = Some(info);
            return None;
        }
        let off = self.cval.len() as u32;
        b.cover_floors(set, &mut info, &self.sw);
        self.splits.clear();
        for (x, &i) in info.split_tasks.iter().enumerate() {
            let floor = info.floor.get(x).copied().unwrap_or(0.0);
            if self.sw.dominance && !b.stationary(i) && b.dominated(set, i) {
                self.counters.dominated += 1;
                continue;
            }
            let v = if b.stationary(i) {
                let fails = &b.fails[i];
                self.child_bound(&set.and_not(fails), i, &info, None)
                    + self.child_bound(&set.and(fails), i, &info, None)
            } else {
                let v = self.robotic_candidate_bound(set, i, &info);
                if v >= floor {
                    v
                } else {
                    self.counters.cover_raises += 1;
                    floor
                }
            };
            self.cval.push(v);
            self.ctask.push(i as u16);
        }
        let len = self.cval.len() - off as usize;
        self.similar(set, off as usize, len, &info.singles);
        let lb_any = self.lb_any(off as usize, len, info.mass);
        let rec = Rec {
            mass: info.mass,
            lb_any,
            ret: info.ret,
            arr: info.arr,
            off,
            len: len as u16,
            peel: info.peel.min(u16::MAX as usize) as u16,
        };
        self.memo.insert(*set, rec);
        self.info = Some(info);
        Some(rec)
    }

    /// The static bound of a robotic candidate's C(F, i) (the sum of
    /// [`Engine::child_bound`] over its two children). Tasks that split F
    /// alike (more of them the smaller F, and a user task's poses) share
    /// the children's set-dependent parts, computed once per split.
    fn robotic_candidate_bound(
        &mut self,
        set: &Bits<W>,
        i: usize,
        info: &crate::bounds::StateInfo,
    ) -> f64 {
        let b = self.b;
        let fs = set.and(&b.fails[i]);
        // The split's key: its side holding the set's first member.
        let key = if fs.contains(set.first()) {
            fs
        } else {
            set.and_not(&fs)
        };
        let shared = b.shared_classes || set.len() as usize <= SHARED_SPLITS_MAX_FAULTS;
        let known = if shared {
            self.splits
                .ids
                .get(&key)
                .map(|&id| self.splits.sides[id as usize])
        } else {
            None
        };
        let sides = known.unwrap_or_else(|| {
            let other = set.and_not(&key);
            let sides = [
                (key, self.part(&key, info)),
                (other, self.part(&other, info)),
            ];
            if shared {
                self.splits.ids.insert(key, self.splits.sides.len() as u32);
                self.splits.sides.push(sides);
            }
            sides
        });
        let pos = b.after(0, i);
        let moves = if sides.iter().any(|s| matches!(s.1, Part::Static(..))) {
            b.child_moves(i, info, None)
        } else {
            (0.0, 0.0)
        };
        sides
            .iter()
            .map(|(g, part)| match *part {
                Part::Single(p) => p * b.ret(pos),
                Part::Pair => {
                    self.counters.terminal += 1;
                    b.pair(g, pos).0
                }
                Part::Known(v) => v,
                Part::Static(mass, h, extra) => {
                    crate::bounds::combine(mass, h, extra, moves.0, moves.1, info.arr)
                }
            })
            .sum()
    }

    /// The set-dependent part of a child's bound below a robotic task.
    fn part(&self, g: &Bits<W>, info: &crate::bounds::StateInfo) -> Part {
        match g.len() {
            1 => return Part::Single(self.b.p[g.first()]),
            2 if self.sw.terminal => return Part::Pair,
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
        let (mass, h, extra) = self.b.child_depth(g, &info.incr, info.peel, &self.sw);
        Part::Static(mass, h, extra)
    }

    /// The static bound of a candidate's C(F, i) below position j, for the
    /// cache switch off.
    fn fresh_candidate_bound(&mut self, set: &Bits<W>, i: usize, j: usize) -> f64 {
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
        let i = self.ctask[c] & !EXACT;
        if self.b.stationary(i as usize) {
            return self.known_stationary(set, j, c, i);
        }
        (self.cval[c], self.ctask[c] & EXACT != 0)
    }

    #[inline(never)]
    fn known_stationary(&self, set: &Bits<W>, j: usize, c: usize, i: u16) -> (f64, bool) {
        match self.sval.get(&(*set, j as u32, i)) {
            Some(&(v, e)) => (v.max(self.cval[c]), e),
            None => (self.cval[c], false),
        }
    }

    /// Records what a visit learnt of candidate `c` of `set` below j: a
    /// lower bound (kept if higher) or the exact value.
    #[inline]
    fn learn(&mut self, set: &Bits<W>, j: usize, c: usize, v: f64, exact: bool) {
        let i = self.ctask[c] & !EXACT;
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
            self.cval[c] = v;
            self.ctask[c] |= EXACT;
        } else {
            self.cval[c] = self.cval[c].max(v);
        }
    }

    /// Memoised depth-first branch and bound; see the module docs.
    pub fn solve(&mut self, set: Bits<W>, j: usize, budget: f64, depth: usize) -> (f64, bool) {
        if let Some((v, _)) = self.small(&set, j) {
            return (v, true);
        }
        let Some(rec) = self.record(&set) else {
            return (0.0, false);
        };
        let b = self.b;
        let (off, len, mass) = (rec.off as usize, rec.len as usize, rec.mass);
        if self.order.len() <= depth {
            self.order.push(Vec::new());
        }
        // This visit's knowledge of each candidate's C(F, i): the record's,
        // or with the cache switched off the static bound alone (what is
        // learnt is still recorded: the optimal tree is rebuilt from it).
        let mut order = std::mem::take(&mut self.order[depth]);
        order.clear();
        for c in off..off + len {
            let i = (self.ctask[c] & !EXACT) as usize;
            let known = if self.sw.cache {
                let (v, exact) = self.known(&set, j, c);
                if b.stationary(i) && !exact && !self.sval.contains_key(&(set, j as u32, i as u16))
                {
                    // First visit below j: the children's bounds at j.
                    let fails = &b.fails[i];
                    let l = self.child_bound_now(&set.and_not(fails), j, i, &rec)
                        + self.child_bound_now(&set.and(fails), j, i, &rec);
                    // Kept, so that the rebuild sees what this visit saw.
                    self.learn(&set, j, c, v.max(l), false);
                    v.max(l)
                } else {
                    v
                }
            } else {
                let fresh = self.fresh_candidate_bound(&set, i, j);
                self.learn(&set, j, c, fresh, false);
                fresh
            };
            order.push((mass * b.cost(j, i) + known, (c - off) as u16));
        }
        let lb0 = order.iter().map(|o| o.0).fold(f64::INFINITY, f64::min);
        if lb0 >= budget {
            self.counters.bound_prunes += 1;
            self.order[depth] = order;
            return (lb0, false);
        }
        self.counters.expanded += 1;
        if self.check_limits() {
            self.order[depth] = order;
            return (lb0, false);
        }
        let mut best = budget;
        let mut found = false;
        // The least lower bound over the candidates not below the budget.
        let mut rest = f64::INFINITY;
        for oi in 0..order.len() {
            if self.sw.child_ordering {
                // Selection, not a sort: most visits try one or two
                // candidates before the rest are pruned.
                let mut m = oi;
                for x in oi + 1..order.len() {
                    if order[x].0 < order[m].0
                        || (order[x].0 == order[m].0 && order[x].1 < order[m].1)
                    {
                        m = x;
                    }
                }
                order.swap(oi, m);
            }
            let (key, idx) = order[oi];
            if key >= best {
                self.counters.candidate_prunes += 1;
                rest = rest.min(key);
                if self.sw.child_ordering {
                    self.counters.candidate_prunes += (order.len() - oi - 1) as u64;
                    break;
                }
                continue;
            }
            let c = off + idx as usize;
            let i = (self.ctask[c] & !EXACT) as usize;
            let base = mass * b.cost(j, i);
            if self.sw.cache && self.known(&set, j, c).1 {
                best = key;
                found = true;
                continue;
            }
            let fails = &b.fails[i];
            let (ps, fs) = (set.and_not(fails), set.and(fails));
            let to = b.after(j, i);
            // The child with the larger bound first: the likelier to
            // exceed its budget, which spares solving the other.
            let (lp, lf) = (
                self.child_bound_now(&ps, to, i, &rec),
                self.child_bound_now(&fs, to, i, &rec),
            );
            let (first, second, l2) = if lf > lp { (fs, ps, lp) } else { (ps, fs, lf) };
            let (v1, e1) = self.solve(first, to, best - base - l2, depth + 1);
            if self.abort.is_some() {
                break;
            }
            if !e1 {
                self.learn(&set, j, c, v1 + l2, false);
                rest = rest.min(base + v1 + l2);
                continue;
            }
            let (v2, e2) = self.solve(second, to, best - base - v1, depth + 1);
            if self.abort.is_some() {
                break;
            }
            let (vp, vf) = (v1, v2);
            if !e2 {
                self.learn(&set, j, c, vp + vf, false);
                rest = rest.min(base + vp + vf);
                continue;
            }
            self.learn(&set, j, c, vp + vf, true);
            best = base + (vp + vf);
            found = true;
        }
        self.order[depth] = order;
        if self.abort.is_some() {
            return (lb0, false);
        }
        let lb_any = self.lb_any(off, len, mass);
        if let Some(r) = self.memo.get_mut(&set) {
            r.lb_any = lb_any;
        }
        if found {
            (best, true)
        } else {
            (rest.max(lb0), false)
        }
    }

    fn lb_any(&self, off: usize, len: usize, mass: f64) -> f64 {
        (off..off + len)
            .map(|c| mass * self.b.min_in[(self.ctask[c] & !EXACT) as usize] + self.cval[c])
            .fold(f64::INFINITY, f64::min)
    }

    /// The best value known now: the incumbent's or a root candidate's
    /// proven since.
    pub fn best_known(&self) -> Option<f64> {
        let root_exact = self.root_best(self.root).map(|(v, _)| v);
        match (self.incumbent_value, root_exact) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }

    /// Adds a trace point with the bound `lb` (kept monotone: never below
    /// the previous point's).
    pub fn mark(&mut self, lb: f64) {
        let prev = self.trace.last().map_or(0.0, |t| t.bound);
        let incumbent = self.best_known();
        let lb = incumbent.map_or(lb, |v| lb.min(v)).max(prev);
        self.trace.push(crate::TracePoint {
            time_s: self.start.elapsed().as_secs_f64(),
            bound: lb,
            incumbent,
        });
    }

    /// Iterative bound raising at the root: searches with budgets rising
    /// from the root's bound towards `budget` (the incumbent's). Each
    /// search below a target T either finds the optimum (< T) or proves
    /// V >= its returned bound >= T, so the global bound rises after every
    /// search; the store keeps what each search learnt for the next. The
    /// step is a fifth of the remaining gap to the incumbent (at least
    /// 0.2 % of the bound), or 5 % of the bound without an incumbent.
    pub fn raise_root(&mut self, all: Bits<W>, budget: f64) -> (f64, bool) {
        // Budget 0: only records the root, with its static bound.
        let (mut lb, _) = self.solve(all, 0, 0.0, 0);
        loop {
            if self.abort.is_some() {
                return (lb, false);
            }
            self.mark(lb);
            let ub = self.best_known().unwrap_or(f64::INFINITY).min(budget);
            let step = if ub.is_finite() {
                ((ub - lb) * 0.2).max(lb * 0.002)
            } else {
                lb * 0.05
            };
            let target = lb + step.max(f64::MIN_POSITIVE);
            if target >= budget || !target.is_finite() {
                return self.solve(all, 0, budget, 0);
            }
            let (v, exact) = self.solve(all, 0, target, 0);
            if exact {
                return (v, true);
            }
            lb = lb.max(v).max(self.root_bound(all));
        }
    }

    /// A lower bound of W(F', pos) for a child of the state with record
    /// `parent` below its task i, as known now. For a child not stored yet,
    /// the static child bound from the parent's record (its candidates are
    /// the parent's splitting tasks; the depth terms are left out), without
    /// computing the child's own information.
    fn child_bound_now(&mut self, set: &Bits<W>, pos: usize, i: usize, parent: &Rec) -> f64 {
        if let Some((v, _)) = self.small(set, pos) {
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
        let (off, len) = (parent.off as usize, parent.len as usize);
        let first = (off..off + len)
            .map(|c| (self.ctask[c] & !EXACT) as usize)
            .filter(|&o| b.class[o] != b.class[i])
            .map(|o| b.cost(pos, o))
            .fold(f64::INFINITY, f64::min);
        let first = if first.is_finite() { first } else { 0.0 };
        // Below a stationary task the last position may stay `pos`.
        let ret = if b.stationary(i) {
            parent.ret.min(b.ret(pos))
        } else {
            parent.ret
        };
        let (mass, h, _) = if self.sw.huffman_bound {
            b.huffman(set, &[], parent.peel as usize)
        } else {
            let m = b.mass(set);
            (m, m, 0.0)
        };
        (mass * (first + ret - parent.arr) + parent.arr * h).max(0.0)
    }

    /// min over the stored candidates of P(F) `t[j][i]` + C(F, i), if stored.
    #[inline]
    fn record_bound(&self, set: &Bits<W>, j: usize) -> Option<f64> {
        let r = self.memo.get(set)?;
        let (off, len) = (r.off as usize, r.len as usize);
        Some(
            (off..off + len)
                .map(|c| {
                    let i = (self.ctask[c] & !EXACT) as usize;
                    r.mass * self.b.cost(j, i) + self.known(set, j, c).0
                })
                .fold(f64::INFINITY, f64::min),
        )
    }

    /// A lower bound of W(F', after(j, i)) for a child below task i, cheap:
    /// exact for |F'| <= 2, the store's knowledge if any, else the static
    /// bound from the parent's information. `j`: the parent's position, or
    /// None for a bound valid from every position.
    #[inline]
    fn child_bound(
        &mut self,
        set: &Bits<W>,
        i: usize,
        parent: &crate::bounds::StateInfo,
        j: Option<usize>,
    ) -> f64 {
        match self.b.robotic_pos(i).or(j) {
            Some(pos) => {
                if let Some((v, _)) = self.small(set, pos) {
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

    /// The candidate of `set` below position j with the least known cost,
    /// preferring an exact one on ties: (cost, task, exact).
    pub fn best_candidate(&self, set: &Bits<W>, j: usize) -> Option<(f64, usize, bool)> {
        let r = self.memo.get(set)?;
        let mut best: Option<(f64, usize, bool)> = None;
        for c in r.off as usize..r.off as usize + r.len as usize {
            let i = (self.ctask[c] & !EXACT) as usize;
            let (known, exact) = self.known(set, j, c);
            let v = r.mass * self.b.cost(j, i) + known;
            let better = match best {
                None => true,
                Some((bv, _, be)) => v < bv || (v == bv && exact && !be),
            };
            if better {
                best = Some((v, i, exact));
            }
        }
        best
    }

    /// The global lower bound: the least recorded cost over the root's
    /// candidates (0 when the root was never recorded).
    pub fn root_bound(&self, all: Bits<W>) -> f64 {
        self.record_bound(&all, 0).unwrap_or(0.0)
    }

    /// The best root candidate whose cost is exact: (value, task).
    pub fn root_best(&self, all: Bits<W>) -> Option<(f64, usize)> {
        let r = self.memo.get(&all)?;
        (r.off as usize..r.off as usize + r.len as usize)
            .filter(|&c| self.known(&all, 0, c).1)
            .map(|c| {
                let i = (self.ctask[c] & !EXACT) as usize;
                (r.mass * self.b.cost(0, i) + self.known(&all, 0, c).0, i)
            })
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)))
    }

    /// The tree of the best known decisions below (set, j): exact ones
    /// where proven, else the choice with the least lower bound.
    pub fn build(&mut self, set: Bits<W>, j: usize, tb: &mut TreeBuilder) -> VertexId {
        if set.len() == 1 {
            return tb.leaf(self.b.to_orig[set.first()]);
        }
        let task = if set.len() == 2 {
            self.b.pair(&set, j).1 as usize
        } else {
            match self.best_candidate(&set, j) {
                Some((_, task, _)) => task,
                None => self.greedy_choice(&set, j),
            }
        };
        self.build_with(set, j, task, tb)
    }

    /// The tree below (`set`, j) that runs `task` first.
    pub fn build_with(
        &mut self,
        set: Bits<W>,
        j: usize,
        task: usize,
        tb: &mut TreeBuilder,
    ) -> VertexId {
        let fails = &self.b.fails[task];
        let (ps, fs) = (set.and_not(fails), set.and(fails));
        let to = self.b.after(j, task);
        let p = self.build(ps, to, tb);
        let f = self.build(fs, to, tb);
        tb.test(task, p, f)
    }

    /// The task with the smallest static lower bound at (set, j), for a set
    /// the search never reached.
    pub fn greedy_choice(&mut self, set: &Bits<W>, j: usize) -> usize {
        let info = self.b.state_info(set, &self.sw);
        let mut best = (f64::INFINITY, usize::MAX);
        for &i in &info.split_tasks {
            let fails = &self.b.fails[i];
            let (ps, fs) = (set.and_not(fails), set.and(fails));
            let v = info.mass * self.b.cost(j, i)
                + self.child_bound(&ps, i, &info, Some(j))
                + self.child_bound(&fs, i, &info, Some(j));
            if v < best.0 || best.1 == usize::MAX {
                best = (v, i);
            }
        }
        best.1
    }

    /// The whole tree from the root.
    pub fn tree(&mut self, all: Bits<W>) -> PolicyTree {
        let mut tb = PolicyTree::builder();
        let root = self.build(all, 0, &mut tb);
        tb.finish(root)
    }
}
