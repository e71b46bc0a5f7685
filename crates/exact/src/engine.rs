//! The branch-and-bound engine over states (ambiguity set F, last position j).
//!
//! `solve(F, j, budget)` answers: "is V(F, j) < budget, and if so what is
//! it?" It returns either the exact value (when it is below the budget) or a
//! valid lower bound that is >= the budget. Both answers are memoised: an
//! exact value for good, a lower bound to be raised later. This is the
//! classic memoised depth-first branch and bound of optimal decision tree
//! solvers (STreeD, MurTree), with the cost-to-go of SPEC section 2:
//!
//! ```text
//! V(F, j) = min over tasks i splitting F of
//!           P(F) t[j][i] + W(F_pass, i) + W(F_fail, i)
//! W(F', i) = p_k t[i][0] if F' = {k}, else V(F', i)
//! ```

use crate::bits::Bits;
use crate::bounds::Bounds;
use crate::{ExactConfig, Switches};
use diagseq_core::{PolicyTree, TreeBuilder, VertexId};
use rustc_hash::FxHashMap;
use std::time::Instant;

#[derive(Clone, Copy)]
pub(crate) struct Entry {
    /// Exact value when `exact`, otherwise a lower bound.
    pub value: f64,
    pub task: u16,
    pub exact: bool,
}

/// Why a search stopped early.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Abort {
    Time,
    Memory,
}

#[derive(Default, Debug, Clone)]
pub(crate) struct Counters {
    pub expanded: u64,
    pub memo_hits: u64,
    pub bound_prunes: u64,
    pub candidate_prunes: u64,
    pub terminal: u64,
}

pub(crate) struct Engine<'a, const W: usize> {
    pub b: &'a Bounds<W>,
    pub sw: Switches,
    pub memo: FxHashMap<(Bits<W>, u16), Entry>,
    pub counters: Counters,
    pub abort: Option<Abort>,
    deadline: Option<Instant>,
    max_states: usize,
    /// Root candidates: (task, best known lower bound or exact cost).
    pub root_bounds: Vec<(usize, f64)>,
    /// Best complete root candidate found: (value, task).
    pub root_best: Option<(f64, usize)>,
}

impl<'a, const W: usize> Engine<'a, W> {
    pub fn new(b: &'a Bounds<W>, cfg: &ExactConfig, start: Instant) -> Self {
        let entry_bytes = std::mem::size_of::<((Bits<W>, u16), Entry)>() + 1;
        // hashbrown keeps at most 7/8 of its slots full and doubles.
        let max_states = match cfg.memory_limit_bytes {
            Some(bytes) => ((bytes as f64 / (entry_bytes as f64 * 8.0 / 7.0)) / 2.0) as usize,
            None => usize::MAX,
        };
        Engine {
            b,
            sw: cfg.switches,
            memo: FxHashMap::default(),
            counters: Counters::default(),
            abort: None,
            deadline: cfg.time_limit.map(|d| start + d),
            max_states: max_states.max(1024),
            root_bounds: Vec::new(),
            root_best: None,
        }
    }

    #[inline]
    fn check_limits(&mut self) -> bool {
        if self.abort.is_some() {
            return true;
        }
        if self.counters.expanded.is_multiple_of(256) {
            if let Some(d) = self.deadline {
                if Instant::now() >= d {
                    self.abort = Some(Abort::Time);
                    return true;
                }
            }
        }
        if self.memo.len() >= self.max_states {
            self.abort = Some(Abort::Memory);
            return true;
        }
        false
    }

    /// Exact W(F', i) for |F'| <= 2 (no memo needed), else None.
    #[inline]
    fn small(&mut self, set: &Bits<W>, j: usize) -> Option<(f64, u16)> {
        let n = set.len();
        if n == 1 {
            return Some((self.b.p[set.first()] * self.b.t(j, 0), u16::MAX));
        }
        if n == 2 && self.sw.terminal {
            self.counters.terminal += 1;
            return Some(self.b.pair(set, j));
        }
        None
    }

    /// Memoised depth-first branch and bound; see the module docs.
    pub fn solve(&mut self, set: Bits<W>, j: usize, budget: f64, root: bool) -> (f64, bool) {
        if let Some((v, _)) = self.small(&set, j) {
            return (v, true);
        }
        let key = (set, j as u16);
        let mut stored = 0.0;
        if self.sw.cache {
            if let Some(e) = self.memo.get(&key) {
                if e.exact {
                    self.counters.memo_hits += 1;
                    return (e.value, true);
                }
                if e.value >= budget {
                    self.counters.memo_hits += 1;
                    return (e.value, false);
                }
                stored = e.value;
            }
        }
        let b = self.b;
        let info = b.state_info(&set, &self.sw);
        let lb0 = b.lower_bound(&info, j, &self.sw).max(stored);
        if lb0 >= budget {
            self.counters.bound_prunes += 1;
            self.store(key, lb0, u16::MAX, false);
            return (lb0, false);
        }
        self.counters.expanded += 1;
        if self.check_limits() {
            return (lb0, false);
        }
        let mass = info.mass;
        // Candidates: (lower bound of the whole cost via i, i, pass, fail, lb pass, lb fail).
        let mut cands: Vec<(f64, usize, Bits<W>, Bits<W>, f64, f64)> =
            Vec::with_capacity(info.n_split);
        for &i in &info.split_tasks {
            let fails = &b.fails[i];
            let (ps, fs) = (set.and_not(fails), set.and(fails));
            let base = mass * b.t(j, i + 1);
            let lp = self.child_bound(&ps, i, &info);
            let lf = self.child_bound(&fs, i, &info);
            cands.push((base + lp + lf, i, ps, fs, lp, lf));
        }
        if self.sw.child_ordering {
            cands.sort_by(|a, c| a.0.total_cmp(&c.0).then(a.1.cmp(&c.1)));
        }
        if root {
            self.root_bounds = cands.iter().map(|c| (c.1, c.0)).collect();
        }
        let mut best = budget;
        let mut best_task = u16::MAX;
        let mut min_lb = f64::INFINITY;
        for (ci, &(lbi, i, ps, fs, _lp, lf)) in cands.iter().enumerate() {
            if lbi >= best {
                self.counters.candidate_prunes += 1;
                min_lb = min_lb.min(lbi);
                if self.sw.child_ordering {
                    // Sorted: every later candidate is at least as bad.
                    self.counters.candidate_prunes += (cands.len() - ci - 1) as u64;
                    break;
                }
                continue;
            }
            let base = mass * b.t(j, i + 1);
            let (vp, ep) = self.solve(ps, i + 1, best - base - lf, false);
            if root {
                self.raise_root(i, base + vp + lf);
            }
            if self.abort.is_some() {
                return (lb0, false);
            }
            if !ep {
                min_lb = min_lb.min(base + vp + lf);
                continue;
            }
            let (vf, ef) = self.solve(fs, i + 1, best - base - vp, false);
            if root {
                self.raise_root(i, base + vp + vf);
            }
            if self.abort.is_some() {
                return (lb0, false);
            }
            let v = base + vp + vf;
            if !ef {
                min_lb = min_lb.min(v);
                continue;
            }
            if root && self.root_best.is_none_or(|r| v < r.0) {
                self.root_best = Some((v, i));
            }
            if v < best {
                if best_task != u16::MAX {
                    min_lb = min_lb.min(best);
                }
                best = v;
                best_task = i as u16;
            } else {
                min_lb = min_lb.min(v);
            }
        }
        if best_task != u16::MAX {
            self.store(key, best, best_task, true);
            (best, true)
        } else {
            let lb = lb0.max(min_lb);
            self.store(key, lb, u16::MAX, false);
            (lb, false)
        }
    }

    fn raise_root(&mut self, task: usize, lb: f64) {
        if let Some(r) = self.root_bounds.iter_mut().find(|r| r.0 == task) {
            r.1 = r.1.max(lb);
        }
    }

    #[inline]
    fn store(&mut self, key: (Bits<W>, u16), value: f64, task: u16, exact: bool) {
        // With the cache switched off nothing is looked up, but exact
        // decisions are still recorded: the optimal tree is rebuilt from them.
        if !self.sw.cache && !exact {
            return;
        }
        let e = self.memo.entry(key).or_insert(Entry { value, task, exact });
        if !e.exact && (exact || value > e.value) {
            *e = Entry { value, task, exact };
        }
    }

    /// A lower bound of W(F', i) for a child, cheap: exact for |F'| <= 2,
    /// the memo's knowledge if any, else the static bound from the parent's
    /// information.
    #[inline]
    fn child_bound(&mut self, set: &Bits<W>, i: usize, parent: &crate::bounds::StateInfo) -> f64 {
        if let Some((v, _)) = self.small(set, i + 1) {
            return v;
        }
        if self.sw.cache {
            if let Some(e) = self.memo.get(&(*set, (i + 1) as u16)) {
                return e.value;
            }
        }
        self.b.child_lower_bound(set, i, parent, &self.sw)
    }

    /// The tree of exact decisions below (set, j), from the memo; where a
    /// state is not exact (after an abort) the bound-greedy choice is used.
    pub fn build(&mut self, set: Bits<W>, j: usize, tb: &mut TreeBuilder) -> VertexId {
        if set.len() == 1 {
            return tb.leaf(self.b.to_orig[set.first()]);
        }
        let task = if set.len() == 2 {
            self.b.pair(&set, j).1 as usize
        } else {
            match self.memo.get(&(set, j as u16)) {
                Some(e) if e.exact && e.task != u16::MAX => e.task as usize,
                _ => self.greedy_choice(&set, j),
            }
        };
        let fails = &self.b.fails[task];
        let (ps, fs) = (set.and_not(fails), set.and(fails));
        let p = self.build(ps, task + 1, tb);
        let f = self.build(fs, task + 1, tb);
        tb.test(task, p, f)
    }

    /// The task with the smallest lower bound (or exact cost) at (set, j).
    pub fn greedy_choice(&mut self, set: &Bits<W>, j: usize) -> usize {
        let info = self.b.state_info(set, &self.sw);
        let mut best = (f64::INFINITY, usize::MAX);
        for &i in &info.split_tasks {
            let fails = &self.b.fails[i];
            let (ps, fs) = (set.and_not(fails), set.and(fails));
            let v = info.mass * self.b.t(j, i + 1)
                + self.child_bound(&ps, i, &info)
                + self.child_bound(&fs, i, &info);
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
