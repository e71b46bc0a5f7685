//! # diagseq-exact
//!
//! The optimal policy tree with a proof. The cost still to come depends only
//! on the current ambiguity set F and the last executed task j, so
//!
//! ```text
//! V(F, j) = min over tasks i splitting F of P(F) t[j][i] + W(F_pass, i) + W(F_fail, i)
//! W({k}, i) = p_k t[i][0],   W(F', i) = V(F', i) otherwise
//! ```
//!
//! is solved by a memoised depth-first branch and bound ([`engine`]) with the
//! admissible lower bounds of [`bounds`] (first move + moves home + a
//! Huffman bound on how many more tasks each fault needs, with the cost of
//! the deeper moves). The store is keyed by the fault set alone, a
//! fixed-width bitset (`[u64; W]`, W chosen from K up to 1024 faults); for
//! each set it keeps what is known of C(F, i) for every splitting task i, in
//! two flat arenas, so what was learnt from one last position serves every
//! other: no heap allocation per state. Two-fault sets are priced from a
//! table of the cheapest distinguishing task per pair and position.
//!
//! Every technique is a switch ([`Switches`]): turning one off may change
//! the time, never the optimum (the tests check every combination). Under a
//! time or memory limit the solver returns its best tree (the caller's
//! incumbent, a tree completed at the root, or a tree chosen greedily by the
//! bounds) and a valid global lower bound: the least recorded cost over the
//! root's candidates. The memory limit caps the store's allocated bytes,
//! counting the moment a growing table holds its old and new allocation.
//!
//! Statistics: [`ExactStats`], flattened into
//! [`diagseq_core::Outcome::stats`]. The reported value is the search's own
//! (the DP value of the rebuilt tree), so [`diagseq_core::Outcome::verify`]
//! is a real check of the rebuilt tree. [`ExactConfig::control`] carries the
//! deadline (checked every 256 expanded states), an interrupt flag (status
//! `interrupted`) and a progress sink called about every second.
//!
//! Measured on this project's 2-core machine (`diagseq bench --method exact
//! --sizes 10x10,25x40,30x60,40x80,50x100 --instances 10 --repeat 1
//! --time-limit 60`, medians, local-search incumbent included): see
//! `results/bench/exact.txt`.
//!
//! The solver does not depend on the heuristics; a caller may pass an
//! incumbent tree ([`ExactConfig::incumbent`]) to prune from the start.
//!
//! ```
//! use diagseq_core::generator::{generate, GeneratorConfig};
//! use diagseq_exact::{solve, ExactConfig};
//! let inst = generate(&GeneratorConfig::new(8, 10, 3), 1).unwrap();
//! let mut out = solve(&inst, &ExactConfig::default());
//! assert_eq!(out.status, diagseq_core::Status::Optimal);
//! assert_eq!(out.lower_bound, out.value); // the DP value, both
//! out.verify(&inst, 1e-9).unwrap(); // the evaluator agrees with it
//! ```

mod bits;
pub mod bounds;
pub mod engine;
pub mod uncertain;

pub use uncertain::solve_uncertain;

use bits::Bits;
use bounds::Bounds;
use diagseq_core::{evaluate, Control, Instance, Outcome, PolicyTree, Status};
use engine::{Abort, Engine};
use std::time::{Duration, Instant};

/// The pruning techniques, each a switch (all on by default).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Switches {
    /// Start from the caller's incumbent value as the budget.
    pub incumbent: bool,
    /// The move bound (first move, moves home, later moves).
    pub move_bound: bool,
    /// The Huffman bound on the number of tasks per fault.
    pub huffman_bound: bool,
    /// Try the candidate tasks in order of their lower bound.
    pub child_ordering: bool,
    /// Memoise states (off: plain exhaustive recursion; tiny instances only).
    pub cache: bool,
    /// Solve two-fault sets directly.
    pub terminal: bool,
}

impl Default for Switches {
    fn default() -> Self {
        Switches {
            incumbent: true,
            move_bound: true,
            huffman_bound: true,
            child_ordering: true,
            cache: true,
            terminal: true,
        }
    }
}

/// Limits and options of an exact solve.
#[derive(Debug, Clone, Default)]
pub struct ExactConfig {
    /// Deadline, interrupt flag and progress sink.
    pub control: Control,
    /// A cap on the bytes of the state store.
    pub memory_limit_bytes: Option<u64>,
    pub switches: Switches,
    /// An incumbent tree from any source (its value is the evaluator's).
    pub incumbent: Option<PolicyTree>,
}

impl ExactConfig {
    /// A configuration whose deadline lies `limit` from now.
    pub fn with_time_limit(limit: Duration) -> Self {
        let mut cfg = ExactConfig::default();
        cfg.control.deadline = Control::deadline_after(Instant::now(), Some(limit));
        cfg
    }
}

/// The exact search's counters (flattened into
/// [`diagseq_core::Outcome::stats`] by [`diagseq_core::flatten_stats`]).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ExactStats {
    /// States whose candidates were searched.
    pub states_expanded: u64,
    /// Fault sets in the store.
    pub sets_stored: u64,
    /// Candidates (set, task) in the store.
    pub candidates_stored: u64,
    /// Visits answered from the store.
    pub memo_hits: u64,
    /// Visits whose least candidate bound reached the budget.
    pub bound_prunes: u64,
    /// Candidates skipped by their bound.
    pub candidate_prunes: u64,
    /// Two-fault sets priced from the table.
    pub terminal_solves: u64,
    /// Bytes allocated by the store at the end.
    pub store_bytes: u64,
    /// The incumbent's value, when one was given.
    pub incumbent_value: Option<f64>,
}

/// The largest K the solver accepts (the core's limit).
pub const MAX_FAULTS: usize = diagseq_core::MAX_FAULTS;

/// Solves `inst` to optimality, or to the limits of `cfg`.
pub fn solve(inst: &Instance, cfg: &ExactConfig) -> Outcome {
    let k = inst.n_faults();
    match k.div_ceil(64) {
        0 | 1 => run::<1>(inst, cfg),
        2 => run::<2>(inst, cfg),
        3 | 4 => run::<4>(inst, cfg),
        5..=8 => run::<8>(inst, cfg),
        _ => run::<16>(inst, cfg),
    }
}

/// A budget slightly above the incumbent's value, so that an optimum equal
/// to it is proven and its tree rebuilt by the search.
fn budget_above(v: f64) -> f64 {
    v + 1e-9 * v.abs().max(f64::MIN_POSITIVE) + f64::MIN_POSITIVE
}

fn run<const W: usize>(inst: &Instance, cfg: &ExactConfig) -> Outcome {
    let start = Instant::now();
    let k = inst.n_faults();
    if k == 1 {
        let mut o = Outcome::with_tree("exact", PolicyTree::leaf(0), 0.0, Status::Optimal);
        o.lower_bound = Some(0.0);
        o.time_s = start.elapsed().as_secs_f64();
        return o;
    }
    let b = Bounds::<W>::new(inst);
    let all = Bits::<W>::full(k);
    let mut eng = Engine::<W>::new(&b, cfg, start, all);
    let incumbent = cfg
        .incumbent
        .as_ref()
        .filter(|_| cfg.switches.incumbent)
        .and_then(|t| {
            evaluate(inst, t)
                .ok()
                .map(|e| (t.clone(), e.expected_duration))
        });
    eng.incumbent_value = incumbent.as_ref().map(|(_, v)| *v);
    let budget = incumbent
        .as_ref()
        .map_or(f64::INFINITY, |(_, v)| budget_above(*v));
    let (value, exact) = eng.solve(all, 0, budget, 0);
    let c = &eng.counters;
    let stats = ExactStats {
        states_expanded: c.expanded,
        sets_stored: eng.memo.len() as u64,
        candidates_stored: eng.cval.len() as u64,
        memo_hits: c.memo_hits,
        bound_prunes: c.bound_prunes,
        candidate_prunes: c.candidate_prunes,
        terminal_solves: c.terminal,
        store_bytes: eng.store_bytes() as u64,
        incumbent_value: eng.incumbent_value,
    };
    // The value reported is the search's own (the DP value, or the
    // incumbent's): `Outcome::verify` compares it with the evaluator's.
    let (tree, tree_value, lower_bound, status) = if exact && eng.abort.is_none() {
        (eng.tree(all), value, value, Status::Optimal)
    } else if eng.abort.is_none() {
        // Not below the budget: the incumbent is optimal (within 1e-9).
        match incumbent {
            Some((t, v)) => (t, v, value.min(v), Status::Optimal),
            None => {
                let t = eng.tree(all);
                let v = value_of(inst, &t);
                (t, v, value.min(v), Status::Optimal)
            }
        }
    } else {
        stopped_early(inst, &mut eng, all, incumbent)
    };
    let mut out = Outcome::with_tree("exact", tree, tree_value, status);
    out.lower_bound = Some(lower_bound);
    out.stats = diagseq_core::flatten_stats(&stats);
    out.time_s = start.elapsed().as_secs_f64();
    out
}

/// The evaluator's value of a tree the search did not price.
fn value_of(inst: &Instance, t: &PolicyTree) -> f64 {
    evaluate(inst, t)
        .map(|e| e.expected_duration)
        .unwrap_or(f64::INFINITY)
}

/// After a limit or an interrupt: the best of the incumbent and the best
/// root candidate proven exact, else a tree chosen by the bounds; the
/// global bound is the least recorded cost over the root's candidates.
fn stopped_early<const W: usize>(
    inst: &Instance,
    eng: &mut Engine<'_, W>,
    all: Bits<W>,
    incumbent: Option<(PolicyTree, f64)>,
) -> (PolicyTree, f64, f64, Status) {
    let lb = eng.root_bound(all);
    let mut best = incumbent;
    if let Some((v, task)) = eng.root_best(all) {
        if best.as_ref().is_none_or(|b| v < b.1) {
            let mut tb = PolicyTree::builder();
            let root = eng.build_with(all, task, &mut tb);
            best = Some((tb.finish(root), v));
        }
    }
    let (t, v) = best.unwrap_or_else(|| {
        let t = eng.tree(all);
        let v = value_of(inst, &t);
        (t, v)
    });
    let status = match eng.abort {
        Some(Abort::Memory) => Status::MemoryLimit,
        Some(Abort::Interrupt) => Status::Interrupted,
        _ => Status::TimeLimit,
    };
    let lb = if lb.is_finite() { lb.min(v) } else { 0.0 };
    (t, v, lb, status)
}
