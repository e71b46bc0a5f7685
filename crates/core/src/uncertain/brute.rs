//! A brute-force reference optimum for tiny uncertain instances (SPEC 7.5),
//! for tests: every tree is enumerated, written from the SPEC alone and
//! independent of the exact solver (no store, no bound, no skipped task).
//!
//! At a vertex with joint masses `m_k = P(k, outcomes so far)` the tree
//! either stops with a leaf naming any fault d (cost: the mass times the
//! return home, plus c times the mass of the other faults) or executes any
//! task not yet on the path whose two outcomes both have positive
//! probability (one pose of a user task uses all of its poses). Moves are
//! priced through the position API (poses, stationary tasks). Accepts at
//! most [`BRUTE_FORCE_MAX_TASKS`] tasks (pairs, with poses).

use crate::instance::Instance;
use crate::tree::{PolicyTree, TreeBuilder, VertexId};

/// Largest N accepted by [`brute_force`].
pub const BRUTE_FORCE_MAX_TASKS: usize = 6;

enum Plan {
    Leaf(usize),
    Test(usize, Box<Plan>, Box<Plan>),
}

struct Ctx<'a> {
    inst: &'a Instance,
    q: &'a [f64],
    c: f64,
}

/// The best plan from joint masses `m` with the robot at position `pos`
/// (priced through the position API: stationary tasks leave it in place).
fn best(cx: &Ctx, m: &[f64], used: &mut Vec<bool>, pos: usize) -> (f64, Plan) {
    let (n, k) = (cx.inst.n_tasks(), cx.inst.n_faults());
    let mass: f64 = m.iter().sum();
    let home = cx.inst.return_cost(pos);
    let mut out: Option<(f64, Plan)> = None;
    for (d, &md) in m.iter().enumerate() {
        let v = mass * home + cx.c * (mass - md);
        if out.as_ref().is_none_or(|(b, _)| v < *b) {
            out = Some((v, Plan::Leaf(d)));
        }
    }
    for i in 0..n {
        if used[i] {
            continue;
        }
        let fail: Vec<f64> = (0..k).map(|j| m[j] * cx.q[j * n + i]).collect();
        let pass: Vec<f64> = (0..k).map(|j| m[j] * (1.0 - cx.q[j * n + i])).collect();
        if fail.iter().sum::<f64>() <= 0.0 || pass.iter().sum::<f64>() <= 0.0 {
            continue;
        }
        // A task runs at most once on a path: every pose of it is used.
        let class: Vec<usize> = (0..n)
            .filter(|&j| !used[j] && cx.inst.task_class(j) == cx.inst.task_class(i))
            .collect();
        for &j in &class {
            used[j] = true;
        }
        let to = cx.inst.after(pos, i);
        let (a, pa) = best(cx, &pass, used, to);
        let (b, pb) = best(cx, &fail, used, to);
        for &j in &class {
            used[j] = false;
        }
        let v = mass * cx.inst.cost(pos, i) + a + b;
        if out.as_ref().is_none_or(|(bv, _)| v < *bv) {
            out = Some((v, Plan::Test(i, Box::new(pa), Box::new(pb))));
        }
    }
    out.unwrap_or((0.0, Plan::Leaf(0)))
}

fn build(plan: &Plan, b: &mut TreeBuilder) -> VertexId {
    match plan {
        Plan::Leaf(k) => b.leaf(*k),
        Plan::Test(i, p, f) => {
            let pv = build(p, b);
            let fv = build(f, b);
            b.test(*i, pv, fv)
        }
    }
}

/// The optimal objective (expected duration + c P(misdiagnosis)) and one
/// optimal tree, by enumeration. `None` when the instance has no uncertain
/// outcomes or more than [`BRUTE_FORCE_MAX_TASKS`] tasks.
pub fn brute_force(inst: &Instance) -> Option<(f64, PolicyTree)> {
    if inst.has_poses() {
        // Over the (task, pose) pairs; the tree is taken back to poses.
        let (compiled, map) = inst.compile_poses().ok()?;
        let (v, tree) = brute_force(&compiled)?;
        return Some((v, map.tree_back(&tree)));
    }
    let u = inst.uncertain()?;
    if inst.n_tasks() > BRUTE_FORCE_MAX_TASKS {
        return None;
    }
    let cx = Ctx {
        inst,
        q: &u.fail,
        c: u.misdiagnosis_cost,
    };
    let mut used = vec![false; inst.n_tasks()];
    let (v, plan) = best(&cx, inst.probabilities(), &mut used, 0);
    let mut b = PolicyTree::builder();
    let root = build(&plan, &mut b);
    Some((v, b.finish(root)))
}
