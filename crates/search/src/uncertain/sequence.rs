//! The fixed-sequence baselines under uncertain outcomes.
//!
//! - `fixed-full`: every task in the order of the shortest full tour found
//!   ([`crate::sequence::full_tour`]), whatever the outcomes, then the most
//!   probable fault given all of them is diagnosed. Every board costs the
//!   tour; the misdiagnosis is the Bayes error of the full outcome vector
//!   ([`diagseq_core::uncertain::full_sequence_objective`]). Not a policy
//!   tree (it runs tasks whose outcome is known), so its outcome carries
//!   the order and no tree.
//! - `fixed-stop`: the same order for every board, with the best stopping
//!   point on every branch: a task of the order that is on no use there
//!   (an outcome impossible, or no information) is skipped, and each vertex
//!   stops when that is no worse than going on along the order (the order's
//!   optimal stopping tree, found by recursion; a branch whose next move and
//!   return already cost more than stopping stops at once). It is a policy
//!   tree, checked like the others.

use super::epc::MAX_VERTICES;
use super::posterior::{Model, Node, State};

/// The order's optimal stopping tree at `s`, from position `at` of the
/// order on, and its value.
pub fn stop_along(
    md: &Model,
    order: &[usize],
    s: &State,
    at: usize,
    budget: &mut usize,
) -> (Node, f64) {
    let stop = md.stop(s).0;
    if Model::live(s) <= 1 || *budget == 0 {
        return (Node::Leaf, stop);
    }
    let Some(j) =
        (at..order.len()).find(|&j| md.information_gain(s, order[j]).is_some_and(|g| g > 1e-12))
    else {
        return (Node::Leaf, stop);
    };
    let i = order[j];
    let mass = Model::mass(s);
    let cost = md.inst.cost(s.pos, i);
    if mass * (cost + md.inst.return_cost(md.inst.after(s.pos, i))) >= stop {
        return (Node::Leaf, stop);
    }
    *budget -= 1;
    let (p, vp) = stop_along(md, order, &md.child(s, i, false), j + 1, budget);
    let (f, vf) = stop_along(md, order, &md.child(s, i, true), j + 1, budget);
    let v = mass * cost + vp + vf;
    if v >= stop {
        return (Node::Leaf, stop);
    }
    (Node::Test(i, Box::new(p), Box::new(f)), v)
}

/// The fixed-stop tree of `order` and its value.
pub fn fixed_stop_tree(md: &Model, order: &[usize]) -> (Node, f64) {
    let mut budget = MAX_VERTICES;
    stop_along(md, order, &md.root(), 0, &mut budget)
}
