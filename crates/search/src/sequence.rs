//! The fixed-sequence baselines: what a policy tree saves.
//!
//! - `fixed-full`: every task, in one order, whatever the outcomes — what the
//!   industrial cell does today. Every fault costs the same home-to-home tour,
//!   so the order is a short asymmetric tour: exact (Held-Karp) up to 12
//!   tasks, otherwise nearest neighbour improved by or-opt moves to a local
//!   optimum. It is not a policy tree (it runs redundant tasks), so its
//!   outcome carries the order and no tree; the runner checks its value with
//!   `full_sequence_duration`.
//! - `fixed-stop`: one order for every board, stopping as soon as the fault
//!   is identified. A task of the order that cannot split the faults still
//!   possible is skipped (running it would tell nothing), so the result *is* a
//!   valid policy tree — every branch follows the same order — and is checked
//!   and drawn like the others. The order is chosen greedily (largest
//!   expected entropy gain per unit of time) and improved by task-relocation
//!   moves to a local optimum.
//!
//! With poses (SPEC 7.1) a sequence runs each user task once, in one of its
//! poses: the tours are over task classes ([`crate::tour`]; Held-Karp over
//! class subsets and robot positions, or the poses chosen by a shortest path
//! for each order tried), and fixed-stop also re-poses tasks of its order.
//! Stationary tasks (SPEC 7.2) are priced through the position API: their
//! duration, the robot staying where it is.

use crate::tour::{best_poses, classes, exact_fits, exact_tour, nearest_neighbour};
use diagseq_core::tree::full_sequence_duration as tour_duration;
use diagseq_core::{FaultSet, Instance, Outcome, PolicyTree, Status, TreeBuilder, VertexId};
use std::time::Instant;

/// The greedy order's floor under a block's probability, so that a block of
/// zero prior still counts (a little) for the entropy it splits.
const MIN_BLOCK_MASS: f64 = 1e-300;

/// The greedy order's floor under a move's duration (a zero-time move
/// would divide by zero).
const MIN_MOVE_COST: f64 = 1e-12;

/// Relative improvement below which a relocation move is not taken.
const RELOCATION_EPSILON: f64 = 1e-12;

/// A short home-to-home tour through every class, one pose each (see the
/// module docs).
pub fn full_tour(inst: &Instance) -> Vec<usize> {
    let (members, of_task) = classes(inst);
    if exact_fits(inst, members.len()) {
        return exact_tour(inst, &members);
    }
    let mut order = nearest_neighbour(inst, &of_task, members.len());
    if members.len() == inst.n_tasks() {
        improve_by_relocation(&mut order, |o| tour_duration(inst, o));
    } else {
        // The classes' order is improved with the best poses for each
        // order (a shortest path over the poses), then those poses taken.
        improve_by_relocation(&mut order, |o| best_poses(inst, &members, &of_task, o).1);
        order = best_poses(inst, &members, &of_task, &order).0;
    }
    order
}

/// First-improvement relocation (or-opt of one task) until no move helps.
fn improve_by_relocation(order: &mut Vec<usize>, cost: impl Fn(&[usize]) -> f64) {
    let mut best = cost(order);
    let n = order.len();
    let mut improved = true;
    while improved {
        improved = false;
        'outer: for a in 0..n {
            for b in 0..n {
                if a == b {
                    continue;
                }
                let mut cand = order.clone();
                let x = cand.remove(a);
                cand.insert(b, x);
                let c = cost(&cand);
                if c < best - RELOCATION_EPSILON * best.abs().max(1.0) {
                    *order = cand;
                    best = c;
                    improved = true;
                    continue 'outer;
                }
            }
        }
    }
}

/// First-improvement re-posing: each task of `order` replaced by another
/// task of its class while that helps; whether anything changed.
fn improve_by_reposing(
    order: &mut [usize],
    members: &[Vec<usize>],
    of_task: &[usize],
    cost: impl Fn(&[usize]) -> f64,
) -> bool {
    let mut best = cost(order);
    let mut changed = false;
    let mut improved = true;
    while improved {
        improved = false;
        for a in 0..order.len() {
            let own = order[a];
            for &other in members[of_task[own]].iter().filter(|&&o| o != own) {
                let keep = order[a];
                order[a] = other;
                let c = cost(order);
                if c < best - RELOCATION_EPSILON * best.abs().max(1.0) {
                    best = c;
                    (improved, changed) = (true, true);
                } else {
                    order[a] = keep;
                }
            }
        }
    }
    changed
}

/// Builds the stop-early tree of an order (skipping non-splitting tasks).
pub fn stop_tree(inst: &Instance, order: &[usize]) -> PolicyTree {
    fn go(inst: &Instance, order: &[usize], set: &FaultSet, b: &mut TreeBuilder) -> VertexId {
        if set.len() <= 1 {
            return b.leaf(set.first().unwrap_or(0));
        }
        match order.iter().position(|&i| inst.splits(set, i)) {
            Some(pos) => {
                let i = order[pos];
                let (ps, fs) = inst.split(set, i);
                let rest = &order[pos + 1..];
                let p = go(inst, rest, &ps, b);
                let f = go(inst, rest, &fs, b);
                b.test(i, p, f)
            }
            None => b.leaf(set.first().unwrap_or(0)),
        }
    }
    let mut b = PolicyTree::builder();
    let root = go(inst, order, &inst.all_faults(), &mut b);
    b.finish(root)
}

/// Expected duration of the stop-early sequence `order` (infinite when the
/// order does not identify every fault).
pub fn stop_cost(inst: &Instance, order: &[usize]) -> f64 {
    // Blocks of the partition: (set, last position).
    let mut blocks = vec![(inst.all_faults(), 0usize)];
    let mut total = 0.0;
    if inst.n_faults() == 1 {
        return 0.0;
    }
    for &i in order {
        let mut next = Vec::with_capacity(blocks.len() * 2);
        for (set, last) in blocks.drain(..) {
            if !inst.splits(&set, i) {
                next.push((set, last));
                continue;
            }
            total += inst.probability(&set) * inst.cost(last, i);
            let (ps, fs) = inst.split(&set, i);
            let q = inst.after(last, i);
            for s in [ps, fs] {
                if s.len() == 1 {
                    let k = s.first().unwrap_or(0);
                    total += inst.probabilities()[k] * inst.return_cost(q);
                } else {
                    next.push((s, q));
                }
            }
        }
        blocks = next;
        if blocks.is_empty() {
            return total;
        }
    }
    f64::INFINITY
}

/// The greedy start of `fixed-stop`: repeatedly the task (of a class not
/// yet used) with the largest expected entropy reduction of the current
/// partition per unit of time.
fn greedy_stop_order(inst: &Instance, of_task: &[usize], n_classes: usize) -> Vec<usize> {
    let mut blocks = vec![inst.all_faults()];
    let mut order = Vec::new();
    let mut used = vec![false; n_classes];
    let mut last = 0;
    while blocks.iter().any(|b| b.len() > 1) {
        let mut best: Option<(f64, usize)> = None;
        for i in (0..inst.n_tasks()).filter(|&i| !used[of_task[i]]) {
            let mut gain = 0.0;
            let mut splits_any = false;
            for s in &blocks {
                if s.len() < 2 || !inst.splits(s, i) {
                    continue;
                }
                splits_any = true;
                let p = inst.probability(s);
                let (ps, _) = inst.split(s, i);
                let q = if p > 0.0 {
                    inst.probability(&ps) / p
                } else {
                    0.5
                };
                gain += p.max(MIN_BLOCK_MASS) * crate::epc::binary_entropy(q);
            }
            if !splits_any {
                continue;
            }
            let c = inst.cost(last, i).max(MIN_MOVE_COST);
            let score = gain / c;
            if best.is_none_or(|b| score > b.0) {
                best = Some((score, i));
            }
        }
        let Some((_, i)) = best else { break };
        used[of_task[i]] = true;
        order.push(i);
        last = inst.after(last, i);
        blocks = blocks
            .into_iter()
            .flat_map(|s| {
                if s.len() > 1 && inst.splits(&s, i) {
                    let (a, b) = inst.split(&s, i);
                    vec![a, b]
                } else {
                    vec![s]
                }
            })
            .collect();
    }
    order
}

/// The `fixed-full` baseline: the tour's duration for every fault.
pub fn fixed_full(inst: &Instance) -> Outcome {
    let start = Instant::now();
    let order = full_tour(inst);
    let value = tour_duration(inst, &order);
    Outcome {
        method: "fixed-full".into(),
        tree: None,
        value: Some(value),
        lower_bound: None,
        status: Status::Heuristic,
        time_s: start.elapsed().as_secs_f64(),
        stats: Default::default(),
        sequence: Some(order),
    }
}

/// The `fixed-stop` baseline: one order, stopping once the fault is known.
pub fn fixed_stop(inst: &Instance) -> Outcome {
    let start = Instant::now();
    let (members, of_task) = classes(inst);
    let mut order = greedy_stop_order(inst, &of_task, members.len());
    // Classes not in the order may still help once relocated: append their
    // first task so the relocation moves can use them (unused trailing tasks
    // cost nothing).
    for m in &members {
        if !order.iter().any(|&i| of_task[i] == of_task[m[0]]) {
            order.push(m[0]);
        }
    }
    let cost = |o: &[usize]| stop_cost(inst, o);
    loop {
        improve_by_relocation(&mut order, cost);
        if members.len() == inst.n_tasks()
            || !improve_by_reposing(&mut order, &members, &of_task, cost)
        {
            break;
        }
    }
    let tree = stop_tree(inst, &order);
    let value = stop_cost(inst, &order);
    let mut out = Outcome::with_tree("fixed-stop", tree, value, Status::Heuristic);
    out.time_s = start.elapsed().as_secs_f64();
    out.sequence = Some(order);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use diagseq_core::{evaluate, generator};

    #[test]
    fn the_full_tour_is_never_worse_than_the_index_order_and_stop_tree_is_valid() {
        for (n, k, seed) in [(5, 5, 1), (10, 10, 2), (15, 20, 3)] {
            let inst =
                generator::generate(&generator::GeneratorConfig::new(n, k, seed), 1).unwrap();
            let f = fixed_full(&inst);
            let naive: Vec<usize> = (0..n).collect();
            assert!(f.value.unwrap() <= tour_duration(&inst, &naive) + 1e-9);

            let s = fixed_stop(&inst);
            let e = evaluate(&inst, s.tree.as_ref().unwrap()).unwrap();
            assert!((e.expected_duration - s.value.unwrap()).abs() < 1e-9);
            assert!(s.value.unwrap() <= f.value.unwrap() + 1e-9);
        }
    }
}
