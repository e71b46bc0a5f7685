//! The base heuristic of the rollout method and rollout over it (see
//! [`crate::rollout()`] for the method).

use crate::bounds::Bounds;
use crate::candidates::Candidates;
use crate::epc::Epc;
use diagseq_core::{FaultSet, Instance, TreeBuilder, VertexId};
use rustc_hash::FxHashMap;
use std::time::Instant;

mod lookahead;
pub use lookahead::ByRollout;

const LEAF: u32 = u32::MAX;

/// Memo entries above which [`Hybrid::release`] frees them on a thread of
/// their own.
pub const RELEASE_AWAY: usize = 100_000;

/// The hybrid base heuristic: exact below `leaf_size` faults, EPC above.
pub struct Hybrid<'a> {
    inst: &'a Instance,
    epc: Epc<'a>,
    leaf_size: usize,
    /// (set, parent) -> (cost, task) of the base heuristic.
    memo: FxHashMap<(FaultSet, u32), (f64, u32)>,
    /// Tasks by ascending duration from each position, made on first use.
    order: Vec<Vec<u32>>,
    /// The lower bounds of the exact part.
    bounds: Bounds,
    deadline: Option<Instant>,
    late: bool,
    steps: u64,
    /// (set, parent) -> (cost, task) of rollout over the base heuristic.
    rmemo: FxHashMap<(FaultSet, u32), (f64, u32)>,
    /// set -> (P(set), the extra moves of [`Bounds::extra_moves`]): the
    /// exact part asks for the same set below many parents.
    sets: FxHashMap<FaultSet, (f64, f64)>,
    /// The EPC ranking of the rollout look-ahead's candidates.
    ranking: Candidates,
    /// Most candidates looked ahead per vertex (0 = every splitting task).
    limit: usize,
    /// Most tasks whose regeneration local search prices per vertex (0 =
    /// every task).
    regen_limit: usize,
    /// (set, parent) -> those tasks (local search asks again after every
    /// kick).
    masks: FxHashMap<(FaultSet, u32), Vec<bool>>,
    /// (set, parent, candidate limit) -> the rollout look-ahead's choice
    /// (`LEAF`: none).
    choices: FxHashMap<(FaultSet, u32, u32), u32>,
}

impl<'a> Hybrid<'a> {
    /// An empty memo for `inst`.
    pub fn new(inst: &'a Instance, leaf_size: usize, deadline: Option<Instant>) -> Self {
        Hybrid {
            inst,
            epc: Epc::new(inst),
            leaf_size,
            memo: FxHashMap::default(),
            order: vec![Vec::new(); inst.n_positions()],
            bounds: Bounds::new(inst),
            deadline,
            late: false,
            steps: 0,
            rmemo: FxHashMap::default(),
            sets: FxHashMap::default(),
            ranking: Candidates::new(inst),
            limit: 0,
            regen_limit: 0,
            masks: FxHashMap::default(),
            choices: FxHashMap::default(),
        }
    }

    /// Local search over this heuristic prices insertion-with-regeneration
    /// only for the best `limit` tasks by EPC's ratio at each vertex (0 =
    /// every task, the default).
    pub fn set_regen_candidates(&mut self, limit: usize) {
        self.regen_limit = limit;
    }

    /// Looks ahead at most `limit` tasks per vertex, the best by EPC's
    /// ratio (0 = every splitting task, the default).
    pub fn set_candidates(&mut self, limit: usize) {
        self.limit = limit;
    }

    /// The look-ahead's candidates at (set, parent): the splitting tasks
    /// that `skip` keeps, best EPC ratio first, at most the limit.
    pub fn candidates(
        &self,
        set: &FaultSet,
        parent: usize,
        skip: impl Fn(usize) -> bool,
    ) -> Vec<usize> {
        self.ranking
            .ranked(self.inst, set, parent, self.limit, skip)
    }

    /// Whether the deadline was found passed (no new check).
    pub fn was_late(&self) -> bool {
        self.late
    }

    /// Drops the memos, on a thread of their own when they hold more than
    /// [`RELEASE_AWAY`] entries: freeing millions of sets one by one took
    /// about a second at 4,096 faults, after the time limit. What is freed
    /// there changes no result.
    pub fn release(self) {
        let Hybrid {
            memo,
            rmemo,
            sets,
            masks,
            choices,
            epc,
            ..
        } = self;
        let entries = memo.len() + rmemo.len() + sets.len() + masks.len() + choices.len();
        let epc = epc.into_memo();
        if entries + epc.len() > RELEASE_AWAY {
            // Should no thread start, the memos are freed here instead.
            let _ = std::thread::Builder::new()
                .spawn(move || drop((memo, rmemo, sets, masks, choices, epc)));
        }
    }

    /// The number of stored base-heuristic subtrees.
    pub fn memo_len(&self) -> usize {
        self.memo.len()
    }

    /// Whether the deadline has passed (checked every few hundred steps).
    pub fn late(&mut self) -> bool {
        if !self.late {
            if let Some(d) = self.deadline {
                self.steps += 1;
                if self.steps.is_multiple_of(256) && Instant::now() >= d {
                    self.late = true;
                }
            }
        }
        self.late
    }

    fn leaf_cost(&self, set: &FaultSet, parent: usize) -> f64 {
        match set.first() {
            Some(k) if parent != 0 => self.inst.probabilities()[k] * self.inst.return_cost(parent),
            _ => 0.0,
        }
    }

    fn order(&mut self, parent: usize) -> &[u32] {
        if self.order[parent].is_empty() {
            let inst = self.inst;
            let mut o: Vec<u32> = (0..inst.n_tasks() as u32).collect();
            o.sort_by(|&a, &b| {
                inst.cost(parent, a as usize)
                    .total_cmp(&inst.cost(parent, b as usize))
            });
            self.order[parent] = o;
        }
        &self.order[parent]
    }

    /// The base heuristic's cost and root task for (set, parent).
    pub fn entry(&mut self, set: &FaultSet, parent: usize) -> (f64, u32) {
        if set.len() <= 1 {
            return (self.leaf_cost(set, parent), LEAF);
        }
        if set.len() == 2 {
            return self.pair(set, parent);
        }
        let key = (set.clone(), parent as u32);
        if let Some(&e) = self.memo.get(&key) {
            return e;
        }
        // Past the deadline the exact part is skipped: whatever is built
        // then is only finished, not kept (the callers stop).
        let e = if set.len() <= self.leaf_size && !self.late() {
            self.exact(set, parent)
        } else {
            match self.epc.choose_fast(set, parent) {
                Some(i) => (self.with_task(set, parent, i), i as u32),
                None => (f64::INFINITY, LEAF),
            }
        };
        self.memo.insert(key, e);
        e
    }

    /// `P(set) t[parent][i] + H(pass) + H(fail)`.
    pub fn with_task(&mut self, set: &FaultSet, parent: usize, i: usize) -> f64 {
        let (ps, fs) = self.inst.split(set, i);
        let q = self.inst.after(parent, i);
        self.inst.probability(set) * self.inst.cost(parent, i)
            + self.entry(&ps, q).0
            + self.entry(&fs, q).0
    }

    /// The optimum for two faults, without the memo: one task that tells
    /// them apart, then home from it.
    fn pair(&mut self, set: &FaultSet, parent: usize) -> (f64, u32) {
        let inst = self.inst;
        let p = inst.probabilities();
        let (a, b) = {
            let mut it = set.iter();
            (it.next().unwrap_or(0), it.next().unwrap_or(0))
        };
        let mass = inst.probability(set);
        self.best_by_cost(parent, mass, 0.0, |_, i, c, _| {
            let fails = inst.fail_set(i);
            let (fa, fb) = (fails.contains(a), fails.contains(b));
            if fa == fb {
                return None;
            }
            // The pass child first, as `with_task` adds them.
            let (first, second) = if fa { (b, a) } else { (a, b) };
            let home = inst.return_cost(inst.after(parent, i));
            Some(mass * c + p[first] * home + p[second] * home)
        })
    }

    /// The optimum for a small set: every splitting task, cheapest first,
    /// until even its own move plus the cheapest return home cannot win.
    fn exact(&mut self, set: &FaultSet, parent: usize) -> (f64, u32) {
        let inst = self.inst;
        // P(set), and what every tree for the set adds beyond its first
        // move and the returns home (see [`crate::bounds`]).
        let (mass, extra) = self.set_info(set);
        self.best_by_cost(parent, mass, extra, |this, i, c, best| {
            if !inst.splits(set, i) {
                return None;
            }
            let (ps, fs) = inst.split(set, i);
            let q = inst.after(parent, i);
            // Skip the task when even the cheapest completion of both
            // children cannot beat the best so far (no new states); a
            // child already solved counts with its value.
            let (kp, kf) = (this.known(&ps, q), this.known(&fs, q));
            let lb = mass * c + kp.unwrap_or_else(|b| b) + kf.unwrap_or_else(|b| b);
            if lb > best {
                return None;
            }
            let vp = kp.unwrap_or_else(|_| this.entry(&ps, q).0);
            let vf = kf.unwrap_or_else(|_| this.entry(&fs, q).0);
            Some(mass * c + vp + vf)
        })
    }

    /// The tasks from `parent`, cheapest first, until even a task's move
    /// and the cheapest return home (times `mass`) plus `extra` cannot beat
    /// the best: the least `price(self, task, cost, best so far)` (None: the
    /// task is skipped), ties to the lower task index.
    #[inline]
    fn best_by_cost(
        &mut self,
        parent: usize,
        mass: f64,
        extra: f64,
        mut price: impl FnMut(&mut Self, usize, f64, f64) -> Option<f64>,
    ) -> (f64, u32) {
        self.order(parent);
        let min_return = self.bounds.min_return_from(parent);
        let mut best = (f64::INFINITY, LEAF);
        for idx in 0..self.inst.n_tasks() {
            let i = self.order[parent][idx] as usize;
            let c = self.inst.cost(parent, i);
            if mass * (c + min_return) + extra > best.0 {
                break;
            }
            let Some(v) = price(self, i, c, best.0) else {
                continue;
            };
            if v < best.0 || (v == best.0 && (i as u32) < best.1) {
                best = (v, i as u32);
            }
        }
        best
    }

    /// `Ok(cost)` of the base heuristic when it is known without work (a
    /// leaf, a stored set), else `Err(lower bound)`.
    fn known(&mut self, set: &FaultSet, parent: usize) -> Result<f64, f64> {
        if set.len() <= 1 {
            return Ok(self.leaf_cost(set, parent));
        }
        if set.len() > 2 {
            if let Some(&(v, _)) = self.memo.get(&(set.clone(), parent as u32)) {
                return Ok(v);
            }
        }
        Err(self.lower(set, parent))
    }

    /// P(set) and [`Bounds::extra_moves`] of `set`, remembered.
    fn set_info(&mut self, set: &FaultSet) -> (f64, f64) {
        if set.len() <= 2 {
            // No moves beyond the first: nothing to remember.
            return (self.inst.probability(set), 0.0);
        }
        if let Some(&e) = self.sets.get(set) {
            return e;
        }
        let mass = self.inst.probability(set);
        let e = (mass, self.bounds.extra_moves(self.inst, set, mass));
        self.sets.insert(set.clone(), e);
        e
    }

    /// A lower bound on any subtree for (set, parent): a leaf's exact cost,
    /// or [`Bounds::lower`] (the same sum, with the set's terms remembered).
    fn lower(&mut self, set: &FaultSet, parent: usize) -> f64 {
        if set.len() <= 1 {
            return self.leaf_cost(set, parent);
        }
        let (mass, extra) = self.set_info(set);
        mass * (self.bounds.min_move(self.inst, parent) + self.bounds.min_return_from(parent))
            + extra
    }

    /// Builds the base heuristic's subtree for (set, parent).
    pub fn build(&mut self, set: &FaultSet, parent: usize, b: &mut TreeBuilder) -> VertexId {
        self.build_by(set, parent, b, Self::entry)
    }

    /// Builds the subtree that `entry`'s memo chose for (set, parent).
    fn build_by(
        &mut self,
        set: &FaultSet,
        parent: usize,
        b: &mut TreeBuilder,
        entry: fn(&mut Self, &FaultSet, usize) -> (f64, u32),
    ) -> VertexId {
        let (_, task) = entry(self, set, parent);
        if task == LEAF {
            return b.leaf(set.first().unwrap_or(0));
        }
        let i = task as usize;
        let (ps, fs) = self.inst.split(set, i);
        let q = self.inst.after(parent, i);
        let p = self.build_by(&ps, q, b, entry);
        let f = self.build_by(&fs, q, b, entry);
        b.test(i, p, f)
    }
}
