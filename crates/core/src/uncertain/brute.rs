//! A brute-force reference optimum for tiny uncertain instances (SPEC 7.5),
//! for tests: every tree is enumerated, written from the SPEC alone and
//! independent of the exact solver (no store, no bound, no skipped task).
//!
//! At a vertex with joint masses `m_k = P(k, outcomes so far)` the tree
//! either stops with a leaf naming any fault d (cost: the mass times the
//! return home, plus c times the mass of the other faults) or executes any
//! task not yet on the path whose two outcomes both have positive
//! probability. Accepts at most [`BRUTE_FORCE_MAX_TASKS`] tasks.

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

fn best(cx: &Ctx, m: &[f64], used: &mut Vec<bool>, last: usize, depth: usize) -> (f64, Plan) {
    let (n, k) = (cx.inst.n_tasks(), cx.inst.n_faults());
    let mass: f64 = m.iter().sum();
    let home = if depth == 0 { 0.0 } else { cx.inst.t(last, 0) };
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
        used[i] = true;
        let (a, pa) = best(cx, &pass, used, i + 1, depth + 1);
        let (b, pb) = best(cx, &fail, used, i + 1, depth + 1);
        used[i] = false;
        let v = mass * cx.inst.t(last, i + 1) + a + b;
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
    let (v, plan) = best(&cx, inst.probabilities(), &mut used, 0, 0);
    let mut b = PolicyTree::builder();
    let root = build(&plan, &mut b);
    Some((v, b.finish(root)))
}
