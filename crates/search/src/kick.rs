//! Kicks for the rollout method: the local search's optimum is perturbed at
//! its heaviest vertices and polished again, and the change is kept when it
//! is cheaper (an iterated local search without randomness).
//!
//! The kicks go over the `kicks / alts` heaviest internal vertices of the
//! current best tree with more than `leaf_size` faults, `alts` times: the
//! j-th time, v's task is replaced by the j-th best *other* task by rollout
//! look-ahead (not on v's path), both children are built by rollout, and the
//! whole tree is polished (local search, exact small subtrees). Local search alone does not make such a move when it
//! costs more before the children below are improved.

use crate::flat::{FailWords, Flat, Node};
use crate::rollout::{polish, Hybrid, RolloutConfig};
use diagseq_core::{Instance, PolicyTree, TreeBuilder, VertexId};
use std::time::Instant;

/// Copies `flat`'s tree with the subtree at `v` replaced by task `task`
/// and rollout children; `None` when the deadline stopped the rollout.
fn replace_at(
    h: &mut Hybrid<'_>,
    inst: &Instance,
    flat: &Flat,
    at: (usize, usize),
    u: usize,
    b: &mut TreeBuilder,
) -> Option<VertexId> {
    let (v, task) = at;
    if u == v {
        let set = flat.fault_set(inst, v);
        let (ps, fs) = inst.split(&set, task);
        let q = inst.after(flat.parent_pos[v], task);
        let p = h.rollout_into(&ps, q, b)?;
        let f = h.rollout_into(&fs, q, b)?;
        return Some(b.test(task, p, f));
    }
    match flat.node[u] {
        Node::Leaf(fault) => Some(b.leaf(fault)),
        Node::Test {
            task: t,
            pass,
            fail,
        } => {
            let p = replace_at(h, inst, flat, at, pass, b)?;
            let f = replace_at(h, inst, flat, at, fail, b)?;
            Some(b.test(t, p, f))
        }
    }
}

/// Applies `cfg.kicks` kicks to `best` (tree, value), keeping improvements;
/// returns whether the deadline stopped them.
pub(crate) fn kick(
    inst: &Instance,
    cfg: RolloutConfig,
    h: &mut Hybrid<'_>,
    best: &mut (PolicyTree, f64),
    deadline: Option<Instant>,
) -> bool {
    let fw = FailWords::new(inst);
    for k in 0..cfg.kicks {
        if h.late() {
            return true;
        }
        let flat = Flat::new(inst, &fw, &best.0);
        let mut heavy: Vec<usize> = (0..flat.len())
            .filter(|&v| matches!(flat.node[v], Node::Test { .. }))
            .filter(|&v| flat.fault_set(inst, v).len() > cfg.leaf_size)
            .collect();
        heavy.sort_by(|&a, &b| flat.mass[b].total_cmp(&flat.mass[a]).then(a.cmp(&b)));
        // Kick k: vertex k % per of the heaviest, its (k / per)-th other task.
        let per = cfg.kicks.div_ceil(cfg.alts.max(1)).max(1);
        let Some(&v) = heavy.get(k % per) else {
            continue;
        };
        let Node::Test { task: now, .. } = flat.node[v] else {
            continue;
        };
        let set = flat.fault_set(inst, v);
        let parent = flat.parent_pos[v];
        let on_path = flat.path(inst.n_tasks(), v);
        let mut alts: Vec<(f64, usize)> = Vec::new();
        for i in h.candidates(&set, parent, |i| i == now || on_path[i]) {
            alts.push((h.with_task(&set, parent, i), i));
        }
        alts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let Some(&(_, task)) = alts.get(k / per) else {
            continue;
        };
        let mut b = PolicyTree::builder();
        let Some(root) = replace_at(h, inst, &flat, (v, task), 0, &mut b) else {
            return true;
        };
        let (t, value, late) = polish(inst, cfg, h, b.finish(root), deadline);
        if value < best.1 * (1.0 - 1e-12) {
            *best = (t, value);
        }
        if late {
            return true;
        }
    }
    false
}
