//! The straightforward local search, kept as the test oracle of the
//! incremental one ([`crate::climb`]): every iteration walks the whole tree
//! and prices every neighbour from scratch with
//! [`crate::insertion::restricted_cost`] and the EPC memo. Same scan order,
//! same tie rule, same stopping rule; it is slow beyond a few hundred faults.

use crate::epc::Epc;
use crate::insertion::{
    candidates, has_classes, insert, is_repose, restricted_cost, vertex_infos, Candidate, Operator,
};
use crate::local::{Operators, SearchStats, RELATIVE_EPSILON};
use diagseq_core::{Instance, PolicyTree, Vertex};

/// Improves `start` to a local optimum by full re-pricing; returns the
/// tree, its value and the counters. `epc` supplies (and memoises) the regenerated subtrees.
pub fn local_search_reference(
    inst: &Instance,
    start: PolicyTree,
    ops: Operators,
    epc: &mut Epc<'_>,
) -> (PolicyTree, f64, SearchStats) {
    let mut tree = start;
    let mut stats = SearchStats::default();
    let classes = has_classes(inst);
    loop {
        let infos = vertex_infos(inst, &tree);
        let total = infos.first().map(|i| i.cost).unwrap_or(0.0);
        let mut best: Option<(f64, usize, usize, Operator)> = None;
        for info in &infos {
            let Some(&Vertex::Test { task: own, .. }) = tree.get(info.id) else {
                continue;
            };
            for Candidate {
                task: i,
                ps,
                fs,
                base,
                q,
            } in candidates(inst, info)
            {
                let repose = classes && is_repose(inst, own, i);
                let mut consider = |value: f64, op: Operator| {
                    stats.neighbours += 1;
                    let delta = value - info.cost;
                    if best.as_ref().is_none_or(|b| delta < b.0) {
                        best = Some((delta, info.id, i, op));
                    }
                };
                if ops.duplication || repose {
                    // Re-posing v is the duplication of a class-mate of
                    // its task (v's own task then no longer splits).
                    let v = base
                        + restricted_cost(inst, &tree, info.id, &ps, q)
                        + restricted_cost(inst, &tree, info.id, &fs, q);
                    let op = if repose {
                        Operator::Repose
                    } else {
                        Operator::Duplication
                    };
                    consider(v, op);
                }
                if ops.regeneration {
                    let v = base + epc.cost(&ps, q) + epc.cost(&fs, q);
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
                    Operator::Repose => stats.improvements_repose += 1,
                }
            }
            _ => return (tree, total, stats),
        }
    }
}
