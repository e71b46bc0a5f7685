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
//! Statistics (in [`diagseq_core::Outcome::stats`]): `states_expanded`,
//! `sets_stored`, `candidates_stored`, `memo_hits`, `bound_prunes` (a visit
//! whose least candidate bound reached the budget), `candidate_prunes`,
//! `terminal_solves` (two-fault sets priced from the table) and
//! `store_bytes`.
//!
//! Measured on this project's 2-core machine (`diagseq bench --method exact
//! --sizes 10x10,25x40,30x60,40x80,50x100 --instances 10 --repeat 1
//! --time-limit 60`, medians, local-search incumbent included): see
//! `results/bench/exact.txt`.
//!
//! The solver does not depend on the heuristics; a caller may pass an
//! incumbent tree and its value ([`ExactConfig::upper_bound`]) to prune from
//! the start.
//!
//! ```
//! use diagseq_core::generator::{generate, GeneratorConfig};
//! use diagseq_exact::{solve, ExactConfig};
//! let inst = generate(&GeneratorConfig::new(8, 10, 3), 1).unwrap();
//! let mut out = solve(&inst, &ExactConfig::default());
//! assert_eq!(out.status, diagseq_core::Status::Optimal);
//! out.verify(&inst, 1e-9).unwrap();
//! assert_eq!(out.lower_bound, out.value);
//! ```

mod bits;
pub mod bounds;
pub mod engine;

use bits::Bits;
use bounds::Bounds;
use diagseq_core::{evaluate, Instance, Outcome, PolicyTree, Status};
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
    pub time_limit: Option<Duration>,
    /// A cap on the bytes of the state store.
    pub memory_limit_bytes: Option<u64>,
    pub switches: Switches,
    /// An incumbent tree and its value, from any source.
    pub upper_bound: Option<(PolicyTree, f64)>,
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
    let mut eng = Engine::<W>::new(&b, cfg, start);
    let all = Bits::<W>::full(k);
    let incumbent = cfg
        .upper_bound
        .as_ref()
        .filter(|_| cfg.switches.incumbent)
        .and_then(|(t, _)| {
            evaluate(inst, t)
                .ok()
                .map(|e| (t.clone(), e.expected_duration))
        });
    let budget = match &incumbent {
        // Slightly above the incumbent, so an optimum equal to it is proven
        // and its tree rebuilt here.
        Some((_, v)) => v + 1e-9 * v.abs().max(1e-300) + f64::MIN_POSITIVE,
        None => f64::INFINITY,
    };
    let (value, exact) = eng.solve(all, 0, budget, 0);
    let mut stats = diagseq_core::Statistics::new();
    let c = &eng.counters;
    stats.insert("states_expanded".into(), c.expanded as f64);
    stats.insert("sets_stored".into(), eng.memo.len() as f64);
    stats.insert("candidates_stored".into(), eng.cval.len() as f64);
    stats.insert("memo_hits".into(), c.memo_hits as f64);
    stats.insert("bound_prunes".into(), c.bound_prunes as f64);
    stats.insert("candidate_prunes".into(), c.candidate_prunes as f64);
    stats.insert("terminal_solves".into(), c.terminal as f64);
    stats.insert("store_bytes".into(), eng.store_bytes());

    let (tree, tree_value, lower_bound, status) = if exact && eng.abort.is_none() {
        let t = eng.tree(all);
        (t, value, value, Status::Optimal)
    } else if eng.abort.is_none() {
        // Not below the budget: the incumbent is optimal (within 1e-9).
        let (t, v) = incumbent
            .clone()
            .unwrap_or_else(|| (eng.tree(all), f64::INFINITY));
        (t, v, value.min(v), Status::Optimal)
    } else {
        // Every root candidate's recorded cost is a lower bound (or exact).
        let lb = eng.root_bound(all);
        let mut best: Option<(PolicyTree, f64)> = incumbent.clone();
        if let Some((v, task)) = eng.root_best(all) {
            if best.as_ref().is_none_or(|b| v < b.1) {
                let mut tb = PolicyTree::builder();
                let root = eng.build_with(all, task, &mut tb);
                best = Some((tb.finish(root), v));
            }
        }
        let (t, v) = best.unwrap_or_else(|| {
            let t = eng.tree(all);
            let v = evaluate(inst, &t)
                .map(|e| e.expected_duration)
                .unwrap_or(f64::INFINITY);
            (t, v)
        });
        let status = match eng.abort {
            Some(Abort::Memory) => Status::MemoryLimit,
            _ => Status::TimeLimit,
        };
        let lb = if lb.is_finite() { lb.min(v) } else { 0.0 };
        (t, v, lb, status)
    };
    let mut out = Outcome::with_tree("exact", tree, tree_value, status);
    out.lower_bound = Some(lower_bound);
    out.stats = stats;
    out.time_s = start.elapsed().as_secs_f64();
    // Re-evaluate here: the memo's values were summed in another order.
    if let Some(t) = &out.tree {
        if let Ok(e) = evaluate(inst, t) {
            out.value = Some(e.expected_duration);
        }
    }
    if status == Status::Optimal {
        out.lower_bound = out.value;
    }
    out
}
