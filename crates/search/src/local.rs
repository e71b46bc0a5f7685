//! Best-improvement hill climbing over the insertion neighbourhood (SPEC
//! section 2; the paper's local search).
//!
//! Each iteration considers every neighbour — every internal vertex v (root
//! included), every task i that splits F(v) and is not on v's path, every
//! operator switched on — *without building it*: only v's subtree
//! contribution changes, and it is priced by the cost of the restricted
//! copy for duplication and by the memoised EPC costs for regeneration.
//! Prices are kept between iterations and only those an insertion can
//! change are recomputed ([`crate::climb`]; the from-scratch version is
//! [`crate::reference`], the test oracle). The best neighbour is then built
//! once. The search stops when no neighbour improves
//! the incumbent by more than [`RELATIVE_EPSILON`] of its value.
//!
//! Ties between equally good neighbours go to the first in the scan order
//! (vertices in pre-order, tasks ascending, duplication before
//! regeneration), so the result is deterministic.
//!
//! Poses (SPEC 7.1) reach local search as an instance whose tasks are the
//! (task, pose) pairs ([`Instance::task_class`] names the user's task), so
//! the insertion neighbourhood is already over (task, pose) pairs. On such
//! an instance one more move exists: **re-posing** a vertex (its task
//! replaced by another pose of the same task, its subtree kept and priced
//! from the new position; [`crate::insertion::Operator::Repose`]). It is
//! considered whatever the operators, in place of the (identical)
//! duplication insertion of that task; on an instance without poses it does
//! not exist, so the paper's neighbourhood and trees are unchanged. Moves
//! are priced through the instance's position API (`cost`, `after`,
//! `return_cost`), so stationary tasks (SPEC 7.2) are priced right.
//!
//! On the operators: duplication keeps the structure below v and can only
//! *remove* work from it, so it is strong at moving one good task up the
//! tree, but cannot repair a poor subtree; regeneration rebuilds both sides
//! with EPC from the new task's position, so it repairs subtrees but throws
//! away structure that local search built below v. Together they reach
//! clearly better optima than either alone (paper/README.md, "which
//! operator does the work", from the sweep's results).

use crate::climb::climb;
use crate::epc::Epc;
use crate::stop::Stop;
use diagseq_core::{Instance, Outcome, PolicyTree, Status};
use std::time::Instant;

/// A neighbour must improve the incumbent by more than this fraction of its
/// value to be taken; it guarantees termination despite rounding.
pub const RELATIVE_EPSILON: f64 = 1e-9;

/// Which insertion operators the search uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Operators {
    pub duplication: bool,
    pub regeneration: bool,
}

impl Default for Operators {
    fn default() -> Self {
        Operators {
            duplication: true,
            regeneration: true,
        }
    }
}

impl Operators {
    /// Parses `duplication`, `regeneration`, `both` or a comma list.
    pub fn parse(s: &str) -> Result<Operators, String> {
        let mut o = Operators {
            duplication: false,
            regeneration: false,
        };
        for part in s.split(',').map(str::trim) {
            match part {
                "duplication" | "dup" => o.duplication = true,
                "regeneration" | "regen" => o.regeneration = true,
                "both" => {
                    o.duplication = true;
                    o.regeneration = true
                }
                other => {
                    return Err(format!(
                        "unknown operator {other:?}: expected duplication, regeneration or both"
                    ))
                }
            }
        }
        if !o.duplication && !o.regeneration {
            return Err("at least one operator is needed".into());
        }
        Ok(o)
    }

    /// The method name used in result files: `ls`, `ls-dup`, `ls-regen`.
    pub fn method_name(&self) -> &'static str {
        match (self.duplication, self.regeneration) {
            (true, true) => "ls",
            (true, false) => "ls-dup",
            _ => "ls-regen",
        }
    }
}

/// Counters of one local search run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SearchStats {
    pub iterations: u64,
    pub neighbours: u64,
    pub improvements_duplication: u64,
    pub improvements_regeneration: u64,
    /// Re-pose moves taken (only on instances with poses).
    pub improvements_repose: u64,
}

/// Improves `start` to a local optimum; returns the tree, its value and the
/// counters. `epc` supplies (and memoises) the regenerated subtrees.
pub fn local_search(
    inst: &Instance,
    start: PolicyTree,
    ops: Operators,
    epc: &mut Epc<'_>,
) -> (PolicyTree, f64, SearchStats) {
    let c = climb(inst, start, ops, epc, None);
    (c.tree, c.value, c.stats)
}

/// EPC followed by local search with `ops`: status local_optimum.
pub fn ls(inst: &Instance, ops: Operators) -> Outcome {
    ls_until(inst, ops, None)
}

/// EPC followed by local search with `ops`, stopped at `deadline`: the best
/// tree so far, status time_limit when the deadline stopped it and
/// local_optimum otherwise. When the deadline passes during EPC, EPC
/// finishes its tree with the first splitting task at each remaining vertex
/// (see [`Epc::with_deadline`]) so that a valid tree is always returned.
pub fn ls_until(inst: &Instance, ops: Operators, deadline: Option<Instant>) -> Outcome {
    ls_stopped(inst, ops, deadline.into())
}

/// [`ls_until`] that also stops when `stop`'s interrupt flag is set (Ctrl-C):
/// the best tree so far, status interrupted.
pub fn ls_stopped(inst: &Instance, ops: Operators, stop: Stop) -> Outcome {
    let start = Instant::now();
    let mut epc = Epc::with_stop(inst, stop.clone());
    let (initial, initial_value) = epc.tree();
    let c = climb(inst, initial, ops, &mut epc, stop.clone());
    let status = match (c.stopped || epc.was_late(), stop.interrupted()) {
        (true, true) => Status::Interrupted,
        (true, false) => Status::TimeLimit,
        (false, _) => Status::LocalOptimum,
    };
    let s = c.stats;
    let mut out = Outcome::with_tree(ops.method_name(), c.tree, c.value, status);
    out.time_s = start.elapsed().as_secs_f64();
    out.stats = diagseq_core::flatten_stats(&LsStats {
        initial_value,
        iterations: s.iterations,
        neighbours: s.neighbours,
        improvements_duplication: s.improvements_duplication,
        improvements_regeneration: s.improvements_regeneration,
        improvements_repose: crate::insertion::has_classes(inst).then_some(s.improvements_repose),
        epc_memo: epc.memo_len(),
    });
    epc.into_memo().release();
    out
}

/// The statistics of an LS run (`Outcome::stats`, flattened by
/// [`diagseq_core::flatten_stats`]).
#[derive(Debug, Clone, serde::Serialize)]
struct LsStats {
    /// The EPC tree's value, where the search started.
    initial_value: f64,
    /// Improving moves taken.
    iterations: u64,
    /// Neighbours priced.
    neighbours: u64,
    /// Improvements by subtree duplication.
    improvements_duplication: u64,
    /// Improvements by subtree regeneration.
    improvements_regeneration: u64,
    /// Re-pose moves taken (only on instances with poses).
    improvements_repose: Option<u64>,
    /// EPC subtrees memoised (by fault set and position).
    epc_memo: usize,
}
