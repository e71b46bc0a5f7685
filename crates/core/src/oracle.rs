//! A brute-force reference optimum for tiny instances (tests and benches).
//!
//! It enumerates every policy tree: at each ambiguity set every splitting
//! task is tried and the cheapest subtrees are combined, down to a single
//! fault or ambiguity group (SPEC 7.3). There is no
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
    Test(usize, Box<Plan>, Box<Plan>),
}

fn best(inst: &Instance, set: &FaultSet, last: usize) -> (f64, Plan) {
    if inst.is_terminal(set) {
        // One fault, or one ambiguity group: a leaf, the group's mass home.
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
        let (a, pa) = best(inst, &ps, i + 1);
        let (b, pb) = best(inst, &fs, i + 1);
        let v = p * inst.t(last, i + 1) + a + b;
        if out.as_ref().is_none_or(|(bv, _)| v < *bv) {
            out = Some((v, Plan::Test(i, Box::new(pa), Box::new(pb))));
        }
    }
    out.unwrap_or((f64::INFINITY, Plan::Leaf(usize::MAX)))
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
