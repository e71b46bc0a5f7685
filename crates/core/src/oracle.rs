//! A brute-force reference optimum for tiny instances (tests and benches).
//!
//! It enumerates every policy tree: at each ambiguity set every splitting
//! task (and, with poses, every pose of it: SPEC 7.1) is tried from the
//! robot's last position and the cheapest subtrees are combined, down to a
//! single fault or ambiguity group (SPEC 7.3); a stationary task (SPEC
//! 7.2) costs its duration and leaves the robot in place. It works on the
//! user's instance directly, not on a compiled one. There is no
//! memoisation and no bound, so it is exponential and independent of the
//! exact solver's machinery. It accepts at most [`BRUTE_FORCE_MAX_TASKS`]
//! (8) tasks and returns `None` above; the number of faults is not capped,
//! but the work grows exponentially with both, so keep instances tiny.

use crate::faultset::FaultSet;
use crate::instance::Instance;
use crate::tree::{PolicyTree, TreeBuilder, VertexId};

/// Largest N accepted by [`brute_force`].
pub const BRUTE_FORCE_MAX_TASKS: usize = 8;

#[derive(Clone)]
enum Plan {
    Leaf(usize),
    /// Task, the pose it is executed from (instances with poses), children.
    Test(usize, Option<usize>, Box<Plan>, Box<Plan>),
}

/// The ways to execute task `i` from position `last`, straight from SPEC
/// 7.1-7.2: (time, position after, pose). A stationary task takes its
/// duration and leaves the robot where it is; with poses, each pose of the
/// task is a choice; otherwise the task's one position.
fn moves(inst: &Instance, i: usize, last: usize) -> Vec<(f64, usize, Option<usize>)> {
    if let Some(d) = inst.stationary_duration(i) {
        return vec![(d, last, None)];
    }
    match inst.poses() {
        Some(ps) => ps
            .of_task(i)
            .iter()
            .map(|&q| (inst.t(last, q + 1), q + 1, Some(q)))
            .collect(),
        None => inst
            .position_of(i)
            .map(|q| vec![(inst.t(last, q), q, None)])
            .unwrap_or_default(),
    }
}

fn best(inst: &Instance, set: &FaultSet, last: usize) -> (f64, Plan) {
    if inst.is_terminal(set) {
        // One fault, or one ambiguity group: a leaf, the group's mass home
        // (nothing from home: a robot that never left).
        let k = set.first().unwrap_or(0);
        let home = if last == 0 { 0.0 } else { inst.t(last, 0) };
        return (
            inst.probability(set) * home,
            Plan::Leaf(inst.representative(k)),
        );
    }
    let p = inst.probability(set);
    let mut out: Option<(f64, Plan)> = None;
    for i in 0..inst.n_tasks() {
        if !inst.splits(set, i) {
            continue;
        }
        let (ps, fs) = inst.split(set, i);
        for (time, next, pose) in moves(inst, i, last) {
            let (a, pa) = best(inst, &ps, next);
            let (b, pb) = best(inst, &fs, next);
            let v = p * time + a + b;
            if out.as_ref().is_none_or(|(bv, _)| v < *bv) {
                out = Some((v, Plan::Test(i, pose, Box::new(pa), Box::new(pb))));
            }
        }
    }
    out.unwrap_or((f64::INFINITY, Plan::Leaf(usize::MAX)))
}

fn build(plan: &Plan, b: &mut TreeBuilder) -> VertexId {
    match plan {
        Plan::Leaf(k) => b.leaf(*k),
        Plan::Test(i, pose, p, f) => {
            let pv = build(p, b);
            let fv = build(f, b);
            let me = b.test(*i, pv, fv);
            b.set_pose(me, *pose);
            me
        }
    }
}

/// The optimal expected duration and one optimal tree, by enumeration.
/// Returns `None` when N exceeds [`BRUTE_FORCE_MAX_TASKS`].
pub fn brute_force(inst: &Instance) -> Option<(f64, PolicyTree)> {
    if inst.n_tasks() > BRUTE_FORCE_MAX_TASKS {
        return None;
    }
    if inst.is_terminal(&inst.all_faults()) {
        return Some((0.0, PolicyTree::leaf(0)));
    }
    let (v, plan) = best(inst, &inst.all_faults(), 0);
    let mut b = PolicyTree::builder();
    let root = build(&plan, &mut b);
    Some((v, b.finish(root)))
}
