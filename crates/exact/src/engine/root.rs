//! The root: the anytime bound (iterative bound raising, the trace) and
//! the rebuild of the tree from the store.

use super::{Abort, Answer, Engine, TASK};
use crate::bits::Bits;
use diagseq_core::{PolicyTree, TreeBuilder, VertexId};

impl<const W: usize> Engine<'_, W> {
    /// The best value known now: the incumbent's or a root candidate's
    /// proven since.
    pub fn best_known(&self) -> Option<f64> {
        let root_exact = self.root_best(self.root).map(|(v, _)| v);
        match (self.incumbent_value, root_exact) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }

    /// The best value of a tree known now, for the trace and progress
    /// lines: [`Engine::best_known`] or the mended incumbent's (which the
    /// bound raising does not aim at: its steps stay as they were).
    pub fn best_shown(&self) -> Option<f64> {
        let mended = self.mended.as_ref().map(|m| m.1);
        match (self.best_known(), mended) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }

    /// Mends the incumbent by the store now, keeping the cheapest mended
    /// tree so far (an eviction may drop what proved a swap).
    pub fn mend(&mut self) {
        let Some(tree) = self.incumbent_tree.take() else {
            return;
        };
        if let Some(m) = self.splice(&tree, self.root) {
            let best = self
                .mended
                .as_ref()
                .map_or(self.incumbent_value, |b| Some(b.1));
            if best.is_none_or(|b| m.1 < b) {
                self.mended = Some(m);
            }
        }
        self.incumbent_tree = Some(tree);
    }

    /// Adds a trace point with the bound `lb` (kept monotone: never below
    /// the previous point's).
    pub fn mark(&mut self, lb: f64) {
        let prev = self.trace.last().map_or(0.0, |t| t.bound);
        self.mend();
        let incumbent = self.best_shown();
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
    /// step adapts to how long the searches take (`raise` module), or is
    /// 5 % of the bound without an incumbent.
    pub fn raise_root(&mut self, all: Bits<W>, budget: f64) -> Answer {
        // Budget 0: only records the root, with its static bound.
        let mut lb = self.solve(all, 0, 0.0, 0).value();
        let mut stepper = crate::raise::Stepper::starting_at(self.first_share);
        loop {
            if self.abort.is_some() {
                return Answer::AtLeast(lb);
            }
            self.mark(lb);
            let ub = self.best_known().unwrap_or(f64::INFINITY).min(budget);
            let step = stepper.step(lb, ub, self.control.deadline);
            let target = lb + step.max(f64::MIN_POSITIVE);
            if target >= budget || !target.is_finite() {
                return self.solve(all, 0, budget, 0);
            }
            // A search gets a share of the time left; one that overruns
            // it stops, keeps what it learnt, and the next aims lower.
            self.step_deadline = self.control.deadline.map(|d| {
                let now = std::time::Instant::now();
                now + d.saturating_duration_since(now) / crate::raise::STEP_SLICE
            });
            let answer = self.solve(all, 0, target, 0);
            self.step_deadline = None;
            if self.abort == Some(Abort::Step) {
                self.abort = None;
                stepper.overran();
                lb = lb.max(self.root_bound(all));
                continue;
            }
            match answer {
                Answer::Exact(v) => return Answer::Exact(v),
                Answer::AtLeast(v) => lb = lb.max(v).max(self.root_bound(all)),
            }
        }
    }

    /// The candidate of `set` below position j with the least known cost,
    /// preferring an exact one on ties: (cost, task, exact).
    pub fn best_candidate(&self, set: &Bits<W>, j: usize) -> Option<(f64, usize, bool)> {
        let r = self.memo.get(set)?;
        let mut best: Option<(f64, usize, bool)> = None;
        for c in r.off as usize..r.off as usize + r.len as usize {
            let i = (self.cand_task[c] & TASK) as usize;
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
                let i = (self.cand_task[c] & TASK) as usize;
                (r.mass * self.b.cost(0, i) + self.known(&all, 0, c).0, i)
            })
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)))
    }

    /// The tree of the best known decisions below (set, j): exact ones
    /// where proven, else the choice with the least lower bound.
    pub fn build(&mut self, set: Bits<W>, j: usize, tb: &mut TreeBuilder) -> VertexId {
        self.build_choosing(set, j, tb, false)
    }

    /// [`Engine::build`], or with `exact_first` each set's cheapest exact
    /// candidate where it has one (the `splice` module: below an exact
    /// C(F, i) each child holds an exact candidate of the value C was
    /// summed from, while the least key could be a bound that rounding put
    /// a unit below it).
    pub(crate) fn build_choosing(
        &mut self,
        set: Bits<W>,
        j: usize,
        tb: &mut TreeBuilder,
        exact_first: bool,
    ) -> VertexId {
        if set.len() == 1 {
            return tb.leaf(self.b.to_orig[set.first()]);
        }
        let closed = self
            .b
            .closed_form(&set, set.len() as usize, j, self.sw.terminal)
            .map(|(_, t)| t as usize);
        let task = if let Some(t) = closed {
            t
        } else {
            let proven = exact_first
                .then(|| self.cheapest_exact(&set, j))
                .flatten()
                .map(|(_, task)| task);
            match proven.or_else(|| self.best_candidate(&set, j).map(|(_, task, _)| task)) {
                Some(task) => task,
                None => self.greedy_choice(&set, j),
            }
        };
        self.build_with_choosing(set, j, task, tb, exact_first)
    }

    /// The tree below (`set`, j) that runs `task` first.
    pub fn build_with(
        &mut self,
        set: Bits<W>,
        j: usize,
        task: usize,
        tb: &mut TreeBuilder,
    ) -> VertexId {
        self.build_with_choosing(set, j, task, tb, false)
    }

    /// [`Engine::build_with`], its subtrees by [`Engine::build_choosing`].
    pub(crate) fn build_with_choosing(
        &mut self,
        set: Bits<W>,
        j: usize,
        task: usize,
        tb: &mut TreeBuilder,
        exact_first: bool,
    ) -> VertexId {
        let (ps, fs, to) = self.children(&set, j, task);
        let p = self.build_choosing(ps, to, tb, exact_first);
        let f = self.build_choosing(fs, to, tb, exact_first);
        tb.test(task, p, f)
    }

    /// The children of (set, j) below `task`: (pass side, fail side, the
    /// position after the task).
    pub(crate) fn children(
        &self,
        set: &Bits<W>,
        j: usize,
        task: usize,
    ) -> (Bits<W>, Bits<W>, usize) {
        let fails = &self.b.fails[task];
        (set.and_not(fails), set.and(fails), self.b.after(j, task))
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
