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

mod record;
mod root;
mod splice;

#[cfg(test)]
pub(crate) use record::plogp_of;
pub(crate) use record::{log2_below, log2_table};

use crate::bits::Bits;
use crate::bounds::Renumbered;
use crate::{ExactConfig, Switches};
use diagseq_core::{Control, Progress, PROGRESS_INTERVAL};
use record::Splits;
use rustc_hash::FxHashMap;
use std::time::Instant;

/// The task field's flag: C(F, task) is exact.
pub(crate) const EXACT: u16 = 1 << 15;

/// The task field's flag: `cand_value` is the deferred (cheap) bound of
/// [`Switches::lazy_bounds`], refined when the candidate is first about to
/// be searched.
pub(crate) const LAZY: u16 = 1 << 14;

/// The task field's task bits.
pub(crate) const TASK: u16 = !(EXACT | LAZY);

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
    /// The set's [`crate::bounds::StateInfo::peel`], saturated at
    /// [`PEEL`] (read back as unbounded: [`Rec::peel`]), and in the bits
    /// above, the store's [`generation`] when the similarity bound was
    /// last applied to the set.
    pub peel: u16,
    /// States expanded at or below this set over all its visits
    /// (saturating): what an eviction weighs the record by.
    pub work: u32,
}

/// The peel field's peel bits.
pub(crate) const PEEL: u16 = (1 << 10) - 1;

/// The store's generation: twice the log2 of its number of sets, rounded
/// down (the log2 of its square), at most 63 (each step a growth by about
/// 1.41).
pub(crate) fn generation(sets: usize) -> u16 {
    ((sets.max(1) as u128).pow(2).ilog2() as u16).min(63)
}

impl Rec {
    /// The set's peel; unbounded (`usize::MAX`, always valid) where it
    /// was saturated (a peel of [`PEEL`] or more, possible above 2,046
    /// faults, or the split bound off).
    pub fn peel(&self) -> usize {
        match (self.peel & PEEL) as usize {
            p if p == PEEL as usize => usize::MAX,
            p => p,
        }
    }

    /// The store's generation when the similarity bound was last applied.
    pub fn generation(&self) -> u16 {
        self.peel >> 10
    }

    /// `peel` with the generation `g`.
    pub fn with_generation(peel: u16, g: u16) -> u16 {
        (peel & PEEL) | (g.min(63) << 10)
    }
}

/// Bytes of one stored set besides its candidates (key, record, hash
/// control byte, hashbrown's 8/7 load factor).
pub(crate) fn set_bytes<const W: usize>() -> f64 {
    (std::mem::size_of::<(Bits<W>, Rec)>() + 1) as f64 * 8.0 / 7.0
}

/// Bytes of one entry of the sets that got cover floors.
pub(crate) fn covered_bytes<const W: usize>() -> f64 {
    (std::mem::size_of::<Bits<W>>() + 1) as f64 * 8.0 / 7.0
}

/// With reserved arenas, the share of the memory limit a growing store
/// leaves free: an eviction's working copies (16 bytes a set to rank them,
/// the kept sets' records while the set table is rebuilt) and what grows
/// outside the records between two evictions (the cover floors' sets,
/// stationary candidates' values), which the periodic check in
/// [`Engine::check_limits`] bounds.
pub(crate) const EVICTION_SHARE: f64 = 1.0 / 8.0;

/// Bytes of one stationary candidate's entry per position.
pub(crate) fn sval_bytes<const W: usize>() -> f64 {
    (std::mem::size_of::<((Bits<W>, u32, u16), (f64, bool))>() + 1) as f64 * 8.0 / 7.0
}

/// Bytes of one stored candidate (value, task).
pub(crate) const CAND_BYTES: f64 = 10.0;

/// The most candidates the store holds: a record's offset into the arenas
/// is a u32. A search that would need more stops as at its memory limit
/// (or evicts), whatever that limit.
pub(crate) const MAX_CANDIDATES: usize = u32::MAX as usize;

/// What a search of (F, j) below a budget found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Answer {
    /// V(F, j), below the budget.
    Exact(f64),
    /// A lower bound of V(F, j), at least the budget (after an abort: some
    /// valid lower bound).
    AtLeast(f64),
}

impl Answer {
    /// The value or the bound.
    pub fn value(self) -> f64 {
        match self {
            Answer::Exact(v) | Answer::AtLeast(v) => v,
        }
    }
    /// Whether it is the exact value.
    pub fn is_exact(self) -> bool {
        matches!(self, Answer::Exact(_))
    }
}

/// The least of `values` (infinity if none) by plain comparisons (one
/// minsd each), not `f64::min`'s NaN handling: no bound or key is NaN.
#[inline(always)]
pub(crate) fn least(values: impl Iterator<Item = f64>) -> f64 {
    let mut m = f64::INFINITY;
    for v in values {
        if v < m {
            m = v;
        }
    }
    m
}

/// Moves the least (key, index) of `order[from..]` to `from`: a selection,
/// not a sort, since most visits try one or two candidates before the rest
/// are pruned.
fn select_least(order: &mut [(f64, u16)], from: usize) {
    let Some(&(mut least, mut index)) = order.get(from) else {
        return;
    };
    let mut m = from;
    // The least so far kept in registers, no bound checks (the scan is
    // most of a dense visit's selection work).
    for (x, &(key, i)) in (from + 1..).zip(&order[from + 1..]) {
        if key < least || (key == least && i < index) {
            (least, index, m) = (key, i, x);
        }
    }
    order.swap(from, m);
}

/// Why a search stopped early.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Abort {
    Time,
    /// The depth-first phase's share of the time limit is over: the bound
    /// raising takes over (not a stop).
    Switch,
    /// A root search of the bound raising has had its share of the time
    /// left: the raising retries with a smaller step (not a stop).
    Step,
    Memory,
    Interrupt,
}

/// Expanded states between two looks at the clock and the interrupt flag.
const CHECK_EVERY: u64 = 256;

/// The clock's checks adapt to the cost of an expansion: the interval is
/// halved (down to every expansion) after a check that came more than
/// [`CHECK_SLOW`] after the last, and doubled (up to [`CHECK_EVERY`]) after
/// one within a tenth of it. An expansion of a set of 1,500 faults with
/// 1,500 splitting tasks costs tenths of a second (its information floors),
/// so 256 of them overran a time limit by a minute.
const CHECK_SLOW: std::time::Duration = std::time::Duration::from_millis(5);

#[derive(Default, Debug, Clone)]
pub(crate) struct Counters {
    pub expanded: u64,
    pub memo_hits: u64,
    pub bound_prunes: u64,
    pub candidate_prunes: u64,
    pub terminal: u64,
    pub cover_raises: u64,
    pub zone_raises: u64,
    pub similarity_raises: u64,
    pub similarity_reapplied: u64,
    pub dominated: u64,
    pub child_prunes: u64,
    /// Deferred candidate bounds made full ([`Switches::lazy_bounds`]).
    pub refined: u64,
    /// Candidates raised by their information floor ([`Switches::info_bound`]).
    pub info_raises: u64,
    /// Child bounds the walk bound raised ([`Switches::walk_bound`]).
    pub walk_raises: u64,
    /// Of those, the ones whose depth part came from the Kraft relaxation
    /// ([`Switches::kraft_bound`]).
    pub kraft_raises: u64,
}

pub(crate) struct Engine<'a, const W: usize> {
    pub b: &'a Renumbered<W>,
    pub sw: Switches,
    pub memo: FxHashMap<Bits<W>, Rec>,
    /// C(F, i) knowledge: exact value or lower bound.
    pub cand_value: Vec<f64>,
    /// The candidate task, with [`EXACT`] set when `cand_value` is exact.
    pub cand_task: Vec<u16>,
    /// Stationary candidates' C(F, i) below a position j (set, j, task):
    /// (exact value or lower bound, exact).
    pub sval: FxHashMap<(Bits<W>, u32, u16), (f64, bool)>,
    pub counters: Counters,
    pub abort: Option<Abort>,
    pub(crate) control: Control,
    start: Instant,
    next_report: Instant,
    /// The expansion count of the next check of the clock and limits, the
    /// interval between two checks, and the last check's instant.
    next_check: u64,
    check_every: u64,
    last_check: Instant,
    /// The incumbent's value, for progress lines.
    pub incumbent_value: Option<f64>,
    /// The incumbent's tree, mended by the store at each trace point and
    /// progress line (the `splice` module).
    pub incumbent_tree: Option<diagseq_core::PolicyTree>,
    /// The value of the improver's tree, when it was called.
    pub improver_value: Option<f64>,
    /// The cheapest mended incumbent so far: (tree, value, swaps made).
    pub mended: Option<(diagseq_core::PolicyTree, f64, u64)>,
    /// The root set, for the global bound in progress lines.
    pub root: Bits<W>,
    /// The memory limit of the store (infinite without one).
    pub max_bytes: f64,
    /// The candidate arenas were reserved whole at the start (a memory
    /// limit): they never grow by doubling, count by their length (the
    /// pages ever written) and are compacted in place at an eviction.
    pub reserved: bool,
    /// The reserved arenas' high-water mark at the last eviction (their
    /// written pages stay with the process; [`Engine::arena_mark`]).
    pub arena_hwm: usize,
    /// Scratch for candidate ordering, one buffer per depth.
    order: Vec<Vec<(f64, u16)>>,
    /// When the plain depth-first search hands over to the bound raising.
    pub switch_at: Option<Instant>,
    /// When the root search in progress of the bound raising has had its
    /// share of the time left ([`Abort::Step`]).
    pub step_deadline: Option<Instant>,
    /// The anytime trace: a point per root search (see [`crate::TracePoint`]).
    pub trace: Vec<crate::TracePoint>,
    /// Scratch for a new record's state information.
    info: Option<Box<crate::bounds::StateInfo>>,
    /// p_k log2 p_k per fault (the entropy terms of the deferred bounds and
    /// of the information bound); empty where neither runs.
    pub plogp: Vec<f64>,
    /// Whether new sets' candidate bounds are deferred ([`record::defers`]).
    pub defers: bool,
    /// Spare state information for the visits that refine deferred bounds.
    pub(crate) spare_infos: Vec<crate::bounds::StateInfo>,
    /// Scratch for a new record's distinct splits.
    splits: Splits<W>,
    /// The sets whose cover floors were applied (the `cover` module).
    pub covered: rustc_hash::FxHashSet<Bits<W>>,
    /// The least set size that gets cover floors ([`crate::cover::min_faults`]).
    pub cover_min: usize,
    /// Cover floors from the first search on (tests), not only once the
    /// root is searched again, and on every set (no trial).
    pub cover_from_start: bool,
    /// Sets given cover floors so far, and how many of them had a
    /// candidate raised ([`crate::cover::TRIAL_SETS`]).
    pub cover_tried: u64,
    pub cover_paid: u64,
    /// The zone bound's buffers (the `zones` module).
    pub(crate) zone_state: crate::zones::ZoneState<W>,
    /// The first step of a root search of the bound raising, as a share of
    /// the gap (halved after a round at the memory limit that learnt
    /// nothing the store keeps: the `store` module).
    pub first_share: f64,
    /// Scratch of the similarity bound (the `similar` module).
    pub similar_scratch: crate::similar::Scratch<W>,
    /// Per candidate of the set being recorded, the moves below it
    /// (first + ret) where its static bound computed them, else NaN: handed
    /// to the similarity bound.
    record_moves: Vec<f64>,
    /// The information bound's buffers (the `info` module).
    pub(crate) info_scratch: crate::info::Scratch<W>,
    pub(crate) info_tasks: Vec<u16>,
    pub(crate) info_floors: Vec<f64>,
    /// The most candidates the arenas may hold ([`MAX_CANDIDATES`]; less
    /// in a test).
    pub(crate) max_cands: usize,
}

impl<'a, const W: usize> Engine<'a, W> {
    pub fn new(b: &'a Renumbered<W>, cfg: &ExactConfig, start: Instant, root: Bits<W>) -> Self {
        let defers = record::defers(&cfg.switches, b, root.len() as usize);
        Engine {
            b,
            sw: cfg.switches,
            memo: FxHashMap::default(),
            cand_value: Vec::new(),
            cand_task: Vec::new(),
            sval: FxHashMap::default(),
            counters: Counters::default(),
            abort: None,
            control: cfg.control.clone(),
            start,
            next_report: start + PROGRESS_INTERVAL,
            next_check: 1,
            check_every: 1,
            last_check: start,
            incumbent_value: None,
            incumbent_tree: None,
            improver_value: None,
            mended: None,
            root,
            max_bytes: cfg
                .memory_limit_bytes
                .map(|m| m as f64)
                .unwrap_or(f64::INFINITY),
            reserved: false,
            arena_hwm: 0,
            order: Vec::new(),
            trace: Vec::new(),
            switch_at: None,
            step_deadline: None,
            info: None,
            spare_infos: Vec::new(),
            plogp: if defers || (b.info && cfg.switches.info_bound) {
                record::plogp_of(&b.p)
            } else {
                Vec::new()
            },
            defers,
            splits: Splits::default(),
            covered: Default::default(),
            cover_min: crate::cover::min_faults(root.len() as usize, b.n),
            cover_from_start: false,
            cover_tried: 0,
            cover_paid: 0,
            zone_state: Default::default(),
            first_share: crate::raise::FIRST_SHARE,
            similar_scratch: Default::default(),
            record_moves: Vec::new(),
            info_scratch: Default::default(),
            info_tasks: Vec::new(),
            info_floors: Vec::new(),
            max_cands: MAX_CANDIDATES,
        }
    }

    /// Reserves the candidate arenas whole for a store of at most
    /// `max_bytes` ([`Engine::reserved`]); false (nothing reserved) when
    /// there is no limit or the reservation fails.
    pub fn reserve_arenas(&mut self) -> bool {
        if !self.max_bytes.is_finite() {
            return false;
        }
        let cap = ((self.max_bytes / CAND_BYTES) as usize).min(self.max_cands);
        let extra = cap.saturating_sub(self.cand_value.len());
        if self.cand_value.try_reserve_exact(extra).is_err()
            || self.cand_task.try_reserve_exact(extra).is_err()
        {
            self.cand_value.shrink_to_fit();
            self.cand_task.shrink_to_fit();
            return false;
        }
        self.reserved = true;
        true
    }

    /// Whether a new set of `extra` candidates would take the store past
    /// its limit. With reserved arenas a new set that fits within the
    /// arenas' high-water mark and the set table's capacity takes no new
    /// memory and always fits; one that grows the store must leave
    /// [`EVICTION_SHARE`] of the limit free, for an eviction's working
    /// copies and what grows outside the records between two evictions.
    pub(crate) fn over_limit(&self, extra: usize) -> bool {
        // A record's offset is a u32: past that many candidates the store
        // is full whatever its byte limit (about 40 GiB of arenas).
        if self.cand_value.len() + extra > self.max_cands {
            return true;
        }
        let peak = self.peak_after(extra);
        if !self.reserved {
            return peak > self.max_bytes;
        }
        let grows = self.cand_value.len() + extra > self.arena_mark()
            || self.memo.len() >= self.memo.capacity();
        grows && peak > self.max_bytes * (1.0 - EVICTION_SHARE)
    }

    /// The reserved arenas' high-water mark now.
    fn arena_mark(&self) -> usize {
        self.cand_value.len().max(self.arena_hwm)
    }

    /// Bytes held by the store now (allocated capacity, or the reserved
    /// arenas' length; a hash table's buckets are 8/7 of its capacity).
    pub fn store_bytes(&self) -> f64 {
        let arena = if self.reserved {
            self.arena_mark()
        } else {
            self.cand_value.capacity()
        };
        self.memo.capacity() as f64 * set_bytes::<W>()
            + arena as f64 * CAND_BYTES
            + self.sval.capacity() as f64 * sval_bytes::<W>()
            + self.covered.capacity() as f64 * covered_bytes::<W>()
    }

    /// The store's peak if `extra` more candidates and one more set were
    /// added now: a container that must grow holds its old and its new
    /// (doubled) allocation at once while it moves.
    fn peak_after(&self, extra: usize) -> f64 {
        let mut peak = self.store_bytes();
        if self.reserved {
            let past = (self.cand_value.len() + extra).saturating_sub(self.arena_mark());
            peak += past as f64 * CAND_BYTES;
        }
        if self.cand_value.len() + extra > self.cand_value.capacity() {
            let cap = (self.cand_value.capacity() * 2).max(self.cand_value.len() + extra);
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
        if self.counters.expanded >= self.next_check {
            let now = Instant::now();
            let since = now.saturating_duration_since(self.last_check);
            self.check_every = if since > CHECK_SLOW {
                (self.check_every / 2).max(1)
            } else if since * 10 < CHECK_SLOW {
                (self.check_every * 2).min(CHECK_EVERY)
            } else {
                self.check_every
            };
            self.last_check = now;
            self.next_check = self.counters.expanded + self.check_every;
            if self.control.interrupted() {
                self.abort = Some(Abort::Interrupt);
                return true;
            }
            if self.control.deadline.is_some_and(|d| now >= d) {
                self.abort = Some(Abort::Time);
                return true;
            }
            if self.reserved && self.store_bytes() > self.max_bytes {
                // Grown outside the records (new sets within the arenas'
                // high-water mark are not checked): evict or stop.
                self.abort = Some(Abort::Memory);
                return true;
            }
            if self.switch_at.is_some_and(|d| now >= d) {
                self.switch_at = None;
                self.abort = Some(Abort::Switch);
                return true;
            }
            if self.step_deadline.is_some_and(|d| now >= d) {
                self.step_deadline = None;
                self.abort = Some(Abort::Step);
                return true;
            }
            if self.control.progress.is_some() && now >= self.next_report {
                self.next_report = now + PROGRESS_INTERVAL;
                self.mend();
                self.control.report(&self.progress(now));
            }
        }
        false
    }

    /// The search's state now: the best tree's value (the incumbent's,
    /// mended or not, or a root candidate proven since), the global bound,
    /// the store's size.
    fn progress(&self, now: Instant) -> Progress {
        let incumbent = self.best_shown();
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

    /// Exact W(F', i) for |F'| <= 2, and for |F'| = 3 with the pair table
    /// ([`Renumbered::triple`]): no store needed; else None.
    #[inline]
    fn closed_form(&mut self, set: &Bits<W>, j: usize) -> Option<(f64, u16)> {
        self.closed_form_of_len(set, set.len() as usize, j)
    }

    /// [`Engine::closed_form`] of a set of `n` faults (counted in the
    /// statistic `terminal_solves`).
    #[inline]
    fn closed_form_of_len(&mut self, set: &Bits<W>, n: usize, j: usize) -> Option<(f64, u16)> {
        if n == 2 || n == 3 {
            if !self.sw.terminal {
                return None;
            }
            self.counters.terminal += 1;
        }
        self.b.closed_form(set, n, j, self.sw.terminal)
    }

    /// Memoised depth-first branch and bound; see the module docs.
    pub fn solve(&mut self, set: Bits<W>, j: usize, budget: f64, depth: usize) -> Answer {
        if let Some((v, _)) = self.closed_form(&set, j) {
            return Answer::Exact(v);
        }
        let Some(mut rec) = self.record(&set) else {
            return Answer::AtLeast(0.0);
        };
        if self.order.len() <= depth {
            self.order.push(Vec::new());
        }
        let mut order = std::mem::take(&mut self.order[depth]);
        // The keys, then each raise that applies on this visit with the
        // keys again, as long as the least key is below the budget.
        let mut lb0 = self.least_key(&set, j, &rec, &mut order);
        if lb0 < budget && self.similar_again(&set, &rec) {
            rec = self.apply_similar(&set, rec);
            lb0 = self.least_key(&set, j, &rec, &mut order);
        }
        if lb0 < budget && self.cover_raise(&set, &rec) {
            lb0 = self.least_key(&set, j, &rec, &mut order);
        }
        if lb0 >= budget {
            self.counters.bound_prunes += 1;
            self.order[depth] = order;
            return Answer::AtLeast(lb0);
        }
        self.counters.expanded += 1;
        let expanded_before = self.counters.expanded;
        if self.check_limits() {
            self.order[depth] = order;
            return Answer::AtLeast(lb0);
        }
        let mut best = budget;
        let mut found = false;
        // The least lower bound over the candidates not below the budget.
        let mut rest = f64::INFINITY;
        // This visit's state information, filled when a deferred bound is
        // first refined.
        let mut vinfo: Option<crate::bounds::StateInfo> = None;
        for oi in 0..order.len() {
            if self.sw.child_ordering {
                select_least(&mut order, oi);
            }
            let (mut key, mut idx) = order[oi];
            // A deferred bound about to be tried is made full first (it
            // may then lose its place, or be pruned).
            while key < best && self.cand_task[rec.off as usize + idx as usize] & LAZY != 0 {
                let info = vinfo.get_or_insert_with(|| self.light_info(&set, &rec));
                let c = rec.off as usize + idx as usize;
                self.refine(&set, c, info);
                let i = (self.cand_task[c] & TASK) as usize;
                order[oi].0 = rec.mass * self.b.cost(j, i) + self.known(&set, j, c).0;
                if self.sw.child_ordering {
                    select_least(&mut order, oi);
                }
                (key, idx) = order[oi];
            }
            if key >= best {
                self.counters.candidate_prunes += 1;
                rest = rest.min(key);
                if self.sw.child_ordering {
                    self.counters.candidate_prunes += (order.len() - oi - 1) as u64;
                    break;
                }
                continue;
            }
            let c = rec.off as usize + idx as usize;
            match self.try_candidate(&set, j, &rec, c, key, best, depth) {
                _ if self.abort.is_some() => break,
                Answer::Exact(v) => {
                    best = v;
                    found = true;
                }
                Answer::AtLeast(v) => rest = rest.min(v),
            }
        }
        self.order[depth] = order;
        if let Some(info) = vinfo {
            self.spare_infos.push(info);
        }
        if self.abort.is_some() {
            return Answer::AtLeast(lb0);
        }
        let lb_any = self.lb_any(rec.off as usize, rec.len as usize, rec.mass);
        let work = (self.counters.expanded - expanded_before + 1).min(u32::MAX as u64) as u32;
        if let Some(r) = self.memo.get_mut(&set) {
            r.lb_any = lb_any;
            r.work = r.work.saturating_add(work);
        }
        if found {
            Answer::Exact(best)
        } else {
            Answer::AtLeast(rest.max(lb0))
        }
    }

    /// [`Engine::candidate_keys`] into `order`, and the least key.
    fn least_key(
        &mut self,
        set: &Bits<W>,
        j: usize,
        rec: &Rec,
        order: &mut Vec<(f64, u16)>,
    ) -> f64 {
        self.candidate_keys(set, j, rec, order);
        least(order.iter().map(|o| o.0))
    }

    /// The light state information of the stored `set` (record `rec`) in
    /// a spare buffer ([`Renumbered::fill_light_info`]); push it back to
    /// `spare_infos` when done.
    pub(crate) fn light_info(&mut self, set: &Bits<W>, rec: &Rec) -> crate::bounds::StateInfo {
        let mut info = self.spare_infos.pop().unwrap_or_default();
        let parts = (rec.mass, rec.ret, rec.arr, rec.peel());
        self.b.fill_light_info(set, parts, &mut info);
        info
    }

    /// This visit's key of each candidate of (set, j): P(F) cost(j, i) +
    /// what is known of C(F, i) (the record's knowledge, or with the cache
    /// off the static bound alone; what is learnt is still recorded, as
    /// the optimal tree is rebuilt from it).
    fn candidate_keys(&mut self, set: &Bits<W>, j: usize, rec: &Rec, order: &mut Vec<(f64, u16)>) {
        let b = self.b;
        let off = rec.off as usize;
        order.clear();
        if self.sw.cache && !b.has_stationary {
            // Every candidate robotic: the record's knowledge is the key's.
            let end = off + rec.len as usize;
            let (tasks, values) = (&self.cand_task[off..end], &self.cand_value[off..end]);
            order.extend(
                tasks
                    .iter()
                    .zip(values)
                    .enumerate()
                    .map(|(x, (&t, &v))| (rec.mass * b.cost(j, (t & TASK) as usize) + v, x as u16)),
            );
            return;
        }
        for c in off..off + rec.len as usize {
            let i = (self.cand_task[c] & TASK) as usize;
            let known = if self.sw.cache {
                let (v, exact) = self.known(set, j, c);
                if b.stationary(i) && !exact && !self.sval.contains_key(&(*set, j as u32, i as u16))
                {
                    // First visit below j: the children's bounds at j.
                    let fails = &b.fails[i];
                    let mut first = None;
                    let l = self.child_bound_now(&set.and_not(fails), j, i, rec, &mut first)
                        + self.child_bound_now(&set.and(fails), j, i, rec, &mut first);
                    // Kept, so that the rebuild sees what this visit saw.
                    self.learn(set, j, c, v.max(l), false);
                    v.max(l)
                } else {
                    v
                }
            } else {
                let fresh = self.fresh_candidate_bound(set, i, j);
                self.learn(set, j, c, fresh, false);
                fresh
            };
            order.push((rec.mass * b.cost(j, i) + known, (c - off) as u16));
        }
    }

    /// Searches candidate `c` (key `key`) of (set, j) below the budget
    /// `best`: its exact cost P(F) cost(j, i) + C(F, i), or a lower bound of
    /// it (at least `best`); what it learns of C(F, i) is recorded. After
    /// an abort the answer means nothing.
    #[allow(clippy::too_many_arguments)]
    fn try_candidate(
        &mut self,
        set: &Bits<W>,
        j: usize,
        rec: &Rec,
        c: usize,
        key: f64,
        best: f64,
        depth: usize,
    ) -> Answer {
        let b = self.b;
        let i = (self.cand_task[c] & TASK) as usize;
        let base = rec.mass * b.cost(j, i);
        if self.sw.cache && self.known(set, j, c).1 {
            return Answer::Exact(key);
        }
        let fails = &b.fails[i];
        let (ps, fs) = (set.and_not(fails), set.and(fails));
        let to = b.after(j, i);
        // The child with the larger bound first: the likelier to exceed
        // its budget, which spares solving the other.
        let mut first = None;
        let (lp, lf) = (
            self.child_bound_now(&ps, to, i, rec, &mut first),
            self.child_bound_now(&fs, to, i, rec, &mut first),
        );
        if base + lp + lf >= best {
            // The children's bounds as known now already reach the budget.
            self.counters.child_prunes += 1;
            self.learn(set, j, c, lp + lf, false);
            return Answer::AtLeast(base + lp + lf);
        }
        let (first, second, l2) = if lf > lp { (fs, ps, lp) } else { (ps, fs, lf) };
        let v1 = match self.solve(first, to, best - base - l2, depth + 1) {
            _ if self.abort.is_some() => return Answer::AtLeast(0.0),
            Answer::Exact(v) => v,
            Answer::AtLeast(v) => {
                self.learn(set, j, c, v + l2, false);
                return Answer::AtLeast(base + v + l2);
            }
        };
        match self.solve(second, to, best - base - v1, depth + 1) {
            _ if self.abort.is_some() => Answer::AtLeast(0.0),
            Answer::Exact(v2) => {
                self.learn(set, j, c, v1 + v2, true);
                Answer::Exact(base + (v1 + v2))
            }
            Answer::AtLeast(v2) => {
                self.learn(set, j, c, v1 + v2, false);
                Answer::AtLeast(base + v1 + v2)
            }
        }
    }
}
