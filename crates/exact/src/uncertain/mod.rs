//! The exact solver for uncertain outcomes (SPEC 7.5).
//!
//! The state is the set of observed (task, outcome) pairs and the robot's
//! position; the joint masses `m_k = P(k, observations)` are a function of
//! it, and
//!
//! ```text
//! V(s) = min( stop(s),  min over tasks i unused with both outcomes possible of
//!                       M cost(pos, i) + V(s + (i, pass)) + V(s + (i, fail)) )
//! stop(s) = M ret(pos) + c (M - max_k m_k)     (a leaf naming the likeliest fault)
//! ```
//!
//! with M = sum_k m_k. `search` solves it by memoised depth-first branch
//! and bound with the admissible bounds of `model`; faults whose mass is
//! zero drop out (a state with one live fault is a leaf: nothing is left to
//! learn). The switches of [`crate::Switches`] apply as follows:
//! `incumbent` (start from the caller's tree), `move_bound` (the move and
//! child bounds), `huffman_bound` (here: the class bound on the
//! misdiagnosis no tree can avoid), `child_ordering`, `cache` (the store
//! of lower bounds; exact values are kept to rebuild the tree) and
//! `terminal` (here: skipping tasks that leave the posterior unchanged,
//! under the triangle inequality). Turning one off may change the time,
//! never the optimum.
//!
//! Under a time or memory limit the solver returns the best of the
//! caller's incumbent and the root leaf, with the least bound the store
//! proves over the root's candidates. Deterministic instances go to the
//! deterministic solver ([`crate::solve`]), the fast path.

mod model;
mod search;

use crate::ExactConfig;
use diagseq_core::{evaluate, Outcome, PolicyTree, Status, TreeBuilder, VertexId};
use model::Model;
use search::{Abort, Search};
use std::time::Instant;

/// The most tasks the uncertain solver holds (its states are 64-bit masks).
pub const UNCERTAIN_MAX_TASKS: usize = 64;

/// The uncertain search's counters (flattened into
/// [`diagseq_core::Outcome::stats`]).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct UncertainStats {
    /// States whose candidates were searched.
    pub states_expanded: u64,
    /// States in the store.
    pub states_stored: u64,
    /// Visits that found their state in the store.
    pub memo_hits: u64,
    /// Visits whose least candidate bound reached the budget.
    pub bound_prunes: u64,
    /// Candidates skipped by their bound.
    pub candidate_prunes: u64,
    /// States with one live fault (leaves without search).
    pub single_fault_stops: u64,
    /// Bytes allocated by the store at the end.
    pub store_bytes: u64,
    /// The incumbent's objective, when one was given.
    pub incumbent_value: Option<f64>,
}

/// Solves an uncertain instance to optimality, or to the limits of `cfg`;
/// an instance without uncertain outcomes goes to [`crate::solve`]. The
/// instance must have at most [`UNCERTAIN_MAX_TASKS`] tasks (status
/// `error` and no tree otherwise).
pub fn solve_uncertain(inst: &diagseq_core::Instance, cfg: &ExactConfig) -> Outcome {
    let start = Instant::now();
    let Some(model) = Model::new(inst) else {
        return crate::solve(inst, cfg);
    };
    if inst.n_tasks() > UNCERTAIN_MAX_TASKS {
        let mut o = Outcome::with_tree("exact", PolicyTree::leaf(0), 0.0, Status::Error);
        o.tree = None;
        o.value = None;
        return o;
    }
    if inst.n_faults() == 1 {
        let mut o = Outcome::with_tree("exact", PolicyTree::leaf(0), 0.0, Status::Optimal);
        o.lower_bound = Some(0.0);
        o.time_s = start.elapsed().as_secs_f64();
        return o;
    }
    let incumbent = cfg
        .incumbent
        .as_ref()
        .filter(|_| cfg.switches.incumbent)
        .and_then(|t| evaluate(inst, t).ok().map(|e| (t.clone(), e.objective())));
    let budget = incumbent
        .as_ref()
        .map_or(f64::INFINITY, |(_, v)| crate::budget_above(*v));
    let mut s = Search::new(
        &model,
        cfg.switches,
        cfg.control.clone(),
        cfg.memory_limit_bytes,
    );
    s.incumbent_value = incumbent.as_ref().map(|(_, v)| *v);
    let root = model.prior.clone();
    let (v, exact) = s.solve(&root, 0, 0, 0, budget);
    let (tree, value, lb, status) = match (s.abort, exact, incumbent.clone()) {
        (None, true, _) => (rebuild(&s, &root), v, v, Status::Optimal),
        // Not below the incumbent's budget: the incumbent is optimal.
        (None, false, Some((t, iv))) => (t, iv, v.min(iv), Status::Optimal),
        (None, false, None) => (rebuild(&s, &root), v, v, Status::Optimal),
        (Some(a), _, inc) => stopped_early(&s, &root, a, inc),
    };
    let c = &s.counters;
    let stats = UncertainStats {
        states_expanded: c.expanded,
        states_stored: s.memo.len() as u64,
        memo_hits: c.memo_hits,
        bound_prunes: c.bound_prunes,
        candidate_prunes: c.candidate_prunes,
        single_fault_stops: c.stops,
        store_bytes: s.store_bytes() as u64,
        incumbent_value: incumbent.map(|(_, v)| v),
    };
    let mut out = Outcome::with_tree("exact", tree, value, status);
    out.lower_bound = Some(lb);
    out.stats = diagseq_core::flatten_stats(&stats);
    out.time_s = start.elapsed().as_secs_f64();
    out
}

/// After a limit or an interrupt: the better of the incumbent and the root
/// leaf, and the bound the store proves at the root.
fn stopped_early(
    s: &Search,
    root: &[f64],
    abort: Abort,
    incumbent: Option<(PolicyTree, f64)>,
) -> (PolicyTree, f64, f64, Status) {
    let (stop, diag) = s.m.stop(root, 0);
    let (tree, value) = match incumbent {
        Some((t, v)) if v < stop => (t, v),
        _ => (PolicyTree::leaf(diag), stop),
    };
    let lb = s.known_bound(root, 0, 0, 0).min(value);
    let status = match abort {
        Abort::Time => Status::TimeLimit,
        Abort::Memory => Status::MemoryLimit,
        Abort::Interrupt => Status::Interrupted,
    };
    (tree, value, lb, status)
}

/// The optimal tree, read from the store from the root down.
fn rebuild(s: &Search, root: &[f64]) -> PolicyTree {
    let mut b = PolicyTree::builder();
    let r = build(s, root, 0, 0, 0, &mut b);
    b.finish(r)
}

fn build(
    s: &Search,
    m: &[f64],
    used: u64,
    fails: u64,
    pos: usize,
    b: &mut TreeBuilder,
) -> VertexId {
    match s.task_at(m, used, fails, pos) {
        None => b.leaf(s.m.stop(m, pos).1),
        Some(i) => {
            let (mut pm, mut fm) = (Vec::new(), Vec::new());
            s.m.child(m, i, false, &mut pm);
            s.m.child(m, i, true, &mut fm);
            let to = s.m.inst.after(pos, i);
            let u2 = s.m.use_task(used, i);
            let p = build(s, &pm, u2, fails, to, b);
            let f = build(s, &fm, u2, fails | (1 << i), to, b);
            b.test(i, p, f)
        }
    }
}
