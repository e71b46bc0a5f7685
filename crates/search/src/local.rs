//! Best-improvement hill climbing over the insertion neighbourhood (SPEC
//! section 2; the paper's local search).
//!
//! Each iteration prices every neighbour — every internal vertex v (root
//! included), every task i that splits F(v) and is not on v's path, every
//! operator switched on — *without building it*: only v's subtree
//! contribution changes, and it is priced by [`restricted_cost`] for
//! duplication and by the memoised EPC costs for regeneration. The best
//! neighbour is then built once. The search stops when no neighbour improves
//! the incumbent by more than [`RELATIVE_EPSILON`] of its value.
//!
//! Ties between equally good neighbours go to the first in the scan order
//! (vertices in pre-order, tasks ascending, duplication before
//! regeneration), so the result is deterministic.
//!
//! On the operators: duplication keeps the structure below v and can only
//! *remove* work from it, so it is strong at moving one good task up the
//! tree, but cannot repair a poor subtree; regeneration rebuilds both sides
//! with EPC from the new task's position, so it repairs subtrees but throws
//! away structure that local search built below v. Together they reach
//! clearly better optima than either alone (see the closing figures in the
//! README).

use crate::epc::Epc;
use crate::insertion::{insert, restricted_cost, vertex_infos, Operator};
use diagseq_core::{Instance, Outcome, PolicyTree, Status, Vertex};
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
}

/// Improves `start` to a local optimum; returns the tree, its value and the
/// counters. `epc` supplies (and memoises) the regenerated subtrees.
pub fn local_search(
    inst: &Instance,
    start: PolicyTree,
    ops: Operators,
    epc: &mut Epc<'_>,
) -> (PolicyTree, f64, SearchStats) {
    let (tree, value, stats, _) = local_search_until(inst, start, ops, epc, None);
    (tree, value, stats)
}

/// [`local_search`] that stops at `deadline` (checked at each vertex of an
/// iteration's scan); the last flag tells whether it stopped there.
fn local_search_until(
    inst: &Instance,
    start: PolicyTree,
    ops: Operators,
    epc: &mut Epc<'_>,
    deadline: Option<Instant>,
) -> (PolicyTree, f64, SearchStats, bool) {
    let mut tree = start;
    let mut stats = SearchStats::default();
    loop {
        let infos = vertex_infos(inst, &tree);
        let total = infos.first().map(|i| i.cost).unwrap_or(0.0);
        let mut best: Option<(f64, usize, usize, Operator)> = None;
        for info in &infos {
            // One iteration prices every neighbour (seconds at 200x400):
            // look at the clock per vertex, dropping the unfinished scan.
            if deadline.is_some_and(|d| Instant::now() >= d) {
                return (tree, total, stats, true);
            }
            if !matches!(tree.get(info.id), Some(Vertex::Test { .. })) {
                continue;
            }
            let mass = inst.probability(&info.set);
            for i in 0..inst.n_tasks() {
                if info.path.contains(i) || !inst.splits(&info.set, i) {
                    continue;
                }
                let (ps, fs) = inst.split(&info.set, i);
                let base = mass * inst.t(info.parent, i + 1);
                let mut consider = |value: f64, op: Operator| {
                    stats.neighbours += 1;
                    let delta = value - info.cost;
                    if best.as_ref().is_none_or(|b| delta < b.0) {
                        best = Some((delta, info.id, i, op));
                    }
                };
                if ops.duplication {
                    let v = base
                        + restricted_cost(inst, &tree, info.id, &ps, i + 1)
                        + restricted_cost(inst, &tree, info.id, &fs, i + 1);
                    consider(v, Operator::Duplication);
                }
                if ops.regeneration {
                    let v = base + epc.cost(&ps, i + 1) + epc.cost(&fs, i + 1);
                    consider(v, Operator::Regeneration);
                }
            }
        }
        match best {
            Some((delta, v, i, op))
                if delta < -RELATIVE_EPSILON * total.abs().max(f64::MIN_POSITIVE) =>
            {
                tree = insert(inst, &tree, v, i, op, epc);
                stats.iterations += 1;
                match op {
                    Operator::Duplication => stats.improvements_duplication += 1,
                    Operator::Regeneration => stats.improvements_regeneration += 1,
                }
            }
            _ => return (tree, total, stats, false),
        }
    }
}

/// EPC followed by local search with `ops`: status local_optimum.
pub fn ls(inst: &Instance, ops: Operators) -> Outcome {
    ls_until(inst, ops, None)
}

/// [`ls`] that stops improving at `deadline`: the tree is then the best
/// found so far (EPC's at worst) with status time_limit.
pub fn ls_until(inst: &Instance, ops: Operators, deadline: Option<Instant>) -> Outcome {
    let start = Instant::now();
    let mut epc = Epc::new(inst);
    let (initial, initial_value) = epc.tree();
    let (tree, value, s, stopped) = local_search_until(inst, initial, ops, &mut epc, deadline);
    let status = if stopped {
        Status::TimeLimit
    } else {
        Status::LocalOptimum
    };
    let mut out = Outcome::with_tree(ops.method_name(), tree, value, status);
    out.time_s = start.elapsed().as_secs_f64();
    out.stats.insert("initial_value".into(), initial_value);
    out.stats.insert("iterations".into(), s.iterations as f64);
    out.stats.insert("neighbours".into(), s.neighbours as f64);
    out.stats.insert(
        "improvements_duplication".into(),
        s.improvements_duplication as f64,
    );
    out.stats.insert(
        "improvements_regeneration".into(),
        s.improvements_regeneration as f64,
    );
    out.stats.insert("epc_memo".into(), epc.memo_len() as f64);
    out
}
