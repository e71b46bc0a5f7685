//! EPC on the posterior: expected information gain per unit of cost.
//!
//! At a vertex with joint masses m (total M, largest `max`) and the robot at
//! `pos`, the candidates are the tasks not on the path with both outcomes
//! possible and a positive information gain (the mutual information between
//! the fault and the outcome, in bits, under the posterior). EPC picks the
//! largest `gain / cost(pos, i)`, with the zero-cost rule of the
//! deterministic EPC (a zero-cost candidate ranks above every positive-cost
//! one, the larger gain first; ties go to the lowest index).
//!
//! **Stopping rule.** The vertex becomes a leaf (naming the most probable
//! fault) when
//! - one fault is left, or no candidate is; or
//! - the cheapest informative move costs at least the misdiagnosis risk it
//!   could remove: `min_i M (cost(pos, i) + ret(after(pos, i))) >=
//!   M ret(pos) + c (M - max)`. Under the triangle inequality every tree that
//!   continues from here costs at least the left side, and stopping costs the
//!   right side, so stopping is then optimal; or
//! - (backward) the subtree EPC built costs no less than stopping.
//!
//! A cap of [`MAX_VERTICES`] task vertices keeps a very noisy instance
//! from growing an exponential tree: past it, vertices stop.

use super::posterior::{Model, Node, State};

/// The most task vertices an EPC tree gets (past it every vertex stops).
pub const MAX_VERTICES: usize = 200_000;

/// The EPC builder with its vertex budget.
pub struct UncertainEpc<'m, 'a> {
    pub model: &'m Model<'a>,
    /// Task vertices left in the budget.
    budget: usize,
}

impl<'m, 'a> UncertainEpc<'m, 'a> {
    /// A builder for `model`.
    pub fn new(model: &'m Model<'a>) -> Self {
        UncertainEpc {
            model,
            budget: MAX_VERTICES,
        }
    }

    /// The EPC choice at `s`, or None when the stopping rule stops.
    pub fn choose(&self, s: &State) -> Option<usize> {
        let md = self.model;
        if Model::live(s) <= 1 {
            return None;
        }
        let mass = Model::mass(s);
        let stop = md.stop(s).0;
        let mut cheapest = f64::INFINITY;
        // (zero cost, key, task): zero-cost candidates rank first.
        let mut best: Option<(bool, f64, usize)> = None;
        for i in 0..md.n {
            if !md.valid(s, i) {
                continue;
            }
            let gain = md.information_gain(s, i);
            if gain <= 1e-12 {
                continue;
            }
            let cost = md.inst.cost(s.pos, i);
            cheapest = cheapest.min(cost + md.inst.return_cost(md.inst.after(s.pos, i)));
            let cand = if cost > 0.0 {
                (false, gain / cost, i)
            } else {
                (true, gain, i)
            };
            let better = match best {
                None => true,
                Some((z, key, _)) => (cand.0 && !z) || (cand.0 == z && cand.1 > key),
            };
            if better {
                best = Some(cand);
            }
        }
        if mass * cheapest >= stop {
            return None;
        }
        best.map(|b| b.2)
    }

    /// The EPC subtree at `s` and its value.
    pub fn build(&mut self, s: &State) -> (Node, f64) {
        let md = self.model;
        let stop = md.stop(s).0;
        if self.budget == 0 {
            return (Node::Leaf, stop);
        }
        let Some(i) = self.choose(s) else {
            return (Node::Leaf, stop);
        };
        self.budget -= 1;
        let base = Model::mass(s) * md.inst.cost(s.pos, i);
        let (p, vp) = self.build(&md.child(s, i, false));
        let (f, vf) = self.build(&md.child(s, i, true));
        let v = base + vp + vf;
        if v >= stop {
            return (Node::Leaf, stop);
        }
        (Node::Test(i, Box::new(p), Box::new(f)), v)
    }
}
