//! Kicks for the rollout method: the local search's optimum is perturbed at
//! its heaviest vertices and polished again, and the change is kept when it
//! is cheaper (an iterated local search without randomness).
//!
//! A kick (v, i) replaces the task at an internal vertex v of the current
//! best tree by another task i (not on v's path), builds both children by
//! rollout, and polishes the whole tree (local search, exact small
//! subtrees). Local search alone does not make such a move when it costs
//! more before the children below are improved.
//!
//! The candidates are the `heavy` heaviest vertices with more than
//! `leaf_size` faults, each with its `alts` best other tasks by rollout
//! look-ahead. They are tried in the order of their **look-ahead ratio**,
//! the base heuristic's value with i at v over v's current subtree cost
//! (the kicks that start least far above the incumbent first), at most
//! `kicks` of them, and never the same (set, position, task) twice: after
//! an improvement the list is drawn again from the new tree. On the seed-1
//! instances every improving kick of the earlier vertex-by-vertex order was
//! among the first third by ratio. A kicked tree more than `SCREEN` times
//! the best before polishing is dropped unpolished (it counts as a kick);
//! with the best tree's prices (`climb::Start::Replaced`) the
//! polish re-prices only the kicked subtree and its ancestors.

use crate::climb::{Priced, Start};
use crate::flat::{FailWords, Flat, Node};
use crate::rollout::{polish, Hybrid, RolloutConfig};
use diagseq_core::{FaultSet, Instance, PolicyTree, TreeBuilder, VertexId};
use rustc_hash::FxHashSet;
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

/// A kick whose tree (before polishing) costs more than this times the
/// best is not polished: on the seed-1 instances from 30x60 to 50x100,
/// all but one of the 35 improving kicks started within 1.4 % of the best
/// (one at 3.7 %), the median kick 0.8 % above it and the slowest tenth
/// more than 2.5 %; the screen saves about a fifth of the time with the
/// same gaps.
const SCREEN: f64 = 1.02;

/// One kick: the vertex, its task's replacement, and the look-ahead ratio.
struct Kick {
    ratio: f64,
    v: usize,
    task: usize,
}

/// The untried kicks of `flat`'s tree, best ratio first.
fn ranked_kicks(
    inst: &Instance,
    cfg: RolloutConfig,
    h: &mut Hybrid<'_>,
    flat: &Flat,
    tried: &FxHashSet<(FaultSet, u32, u32)>,
) -> Vec<Kick> {
    let mut heavy: Vec<usize> = (0..flat.len())
        .filter(|&v| matches!(flat.node[v], Node::Test { .. }))
        .filter(|&v| flat.fault_set(inst, v).len() > cfg.leaf_size)
        .collect();
    heavy.sort_by(|&a, &b| flat.mass[b].total_cmp(&flat.mass[a]).then(a.cmp(&b)));
    let mut out = Vec::new();
    for &v in heavy.iter().take(cfg.heavy.max(1)) {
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
        for &(value, task) in alts.iter().take(cfg.alts.max(1)) {
            if !tried.contains(&(set.clone(), parent as u32, task as u32)) {
                let ratio = value / flat.cost[v].max(f64::MIN_POSITIVE);
                out.push(Kick { ratio, v, task });
            }
        }
    }
    out.sort_by(|a, b| {
        (a.ratio.total_cmp(&b.ratio))
            .then(a.v.cmp(&b.v))
            .then(a.task.cmp(&b.task))
    });
    out
}

/// Applies at most `cfg.kicks` kicks to `best` (tree, value), keeping
/// improvements; returns whether the deadline stopped them. With the best
/// tree's prices (`priced`), each kick's climb re-prices only the kicked
/// subtree and its ancestors.
pub(crate) fn kick(
    inst: &Instance,
    cfg: RolloutConfig,
    h: &mut Hybrid<'_>,
    (best, mut priced): (&mut (PolicyTree, f64), Option<Priced>),
    deadline: Option<Instant>,
) -> bool {
    let fw = FailWords::new(inst);
    let mut tried: FxHashSet<(FaultSet, u32, u32)> = FxHashSet::default();
    let mut done = 0;
    while done < cfg.kicks {
        let flat = Flat::new(inst, &fw, &best.0);
        let list = ranked_kicks(inst, cfg, h, &flat, &tried);
        if list.is_empty() {
            return false;
        }
        for Kick { v, task, .. } in list {
            if done >= cfg.kicks {
                break;
            }
            if h.late() {
                return true;
            }
            done += 1;
            let set = flat.fault_set(inst, v);
            tried.insert((set, flat.parent_pos[v] as u32, task as u32));
            let mut b = PolicyTree::builder();
            let Some(root) = replace_at(h, inst, &flat, (v, task), 0, &mut b) else {
                return true;
            };
            let tree = b.finish(root);
            if Flat::new(inst, &fw, &tree).cost[0] > best.1 * SCREEN {
                continue;
            }
            let start = match &priced {
                Some(priced) => Start::Replaced { priced, v, tree },
                None => Start::Tree(tree),
            };
            let (t, value, late, p) = polish(inst, cfg, h, start, deadline);
            let improved = value < best.1 * (1.0 - 1e-12);
            if improved {
                *best = (t, value);
                priced = p;
            }
            if late {
                return true;
            }
            if improved {
                // The tree changed: rank the new tree's kicks.
                break;
            }
        }
    }
    false
}
