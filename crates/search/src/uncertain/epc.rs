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
//! A cap of [`MAX_VERTICES`] stored states keeps a very noisy instance
//! from growing an exponential tree: past it, new states stop.

use super::memo::Memo;
use super::posterior::{gain_of, Model, Node, Splits, State};

/// The most states an EPC builder stores (past it every new state stops).
pub const MAX_VERTICES: usize = 200_000;

/// No task: the state is a leaf.
const LEAF: usize = usize::MAX;

/// The EPC builder. It memoises, per state (observations and position),
/// the EPC subtree's value and first task: local search's regeneration asks
/// for the same subtrees again and again.
pub struct UncertainEpc<'m, 'a> {
    pub model: &'m Model<'a>,
    memo: Memo,
    /// Scratch: the sums of [`UncertainEpc::choose`], a child's key.
    splits: Splits,
    key: Vec<u64>,
}

impl<'m, 'a> UncertainEpc<'m, 'a> {
    /// A builder for `model`.
    pub fn new(model: &'m Model<'a>) -> Self {
        UncertainEpc {
            model,
            memo: Memo::new(2 * model.words + 1),
            splits: Splits::default(),
            key: Vec::new(),
        }
    }

    /// The EPC choice at `s`, or None when the stopping rule stops.
    ///
    /// A task whose gain bound (one bit less its conditional entropy) shows it neither the best
    /// so far nor the cheapest informative move so far is passed over
    /// without its logarithms: the choice is the one of computing every
    /// gain.
    pub fn choose(&mut self, s: &State) -> Option<usize> {
        let mass = Model::mass(s);
        let stop = self.model.stop(s).0;
        self.choose_at(s, mass, stop)
    }

    /// [`UncertainEpc::choose`] given the state's mass and stop-now value.
    fn choose_at(&mut self, s: &State, mass: f64, stop: f64) -> Option<usize> {
        let md = self.model;
        if Model::live(s) <= 1 {
            return None;
        }
        md.splits(&s.live, &mut self.splits);
        let sp = &self.splits;
        let (costs, reaches) = (md.costs(s.pos), md.reach(s.pos));
        let mut cheapest = f64::INFINITY;
        // (zero cost, key, task): zero-cost candidates rank first.
        let mut best: Option<(bool, f64, usize)> = None;
        let inv = 1.0 / mass;
        for i in 0..md.n {
            if s.is_used(i) {
                continue;
            }
            let (pf, pp, cond) = (sp.fail[i], sp.pass[i], sp.cond[i]);
            if !(pf > 0.0 && pp > 0.0) {
                continue;
            }
            // At least the gain (the entropy is at most one bit; the
            // factors cover the rounding of `inv` and of the product).
            let bound = (1.0 + 1e-12) - cond * inv * (1.0 - 1e-9);
            if bound <= 1e-12 {
                continue;
            }
            let (cost, reach) = (costs[i], reaches[i]);
            // Surely not above the best key (`bound / cost < key` with a
            // margin over the rounding of the divisions).
            let beaten = match best {
                Some((z, key, _)) => cost > 0.0 && (z || bound < key * cost * (1.0 - 1e-9)),
                None => false,
            };
            if beaten && reach >= cheapest {
                continue;
            }
            let Some(gain) = gain_of(pf, pp, cond) else {
                continue;
            };
            if gain <= 1e-12 {
                continue;
            }
            cheapest = cheapest.min(reach);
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

    /// The value of the EPC subtree at `s` (and its first task, stored).
    pub fn value(&mut self, s: &State) -> f64 {
        if let Some(&(v, _)) = self.memo.get(s.key()) {
            return v;
        }
        self.compute(s)
    }

    /// [`UncertainEpc::value`] of a state not stored.
    fn compute(&mut self, s: &State) -> f64 {
        let md = self.model;
        let stop = md.stop(s).0;
        let mass = Model::mass(s);
        let choice = if self.memo.len() >= MAX_VERTICES {
            None
        } else {
            self.choose_at(s, mass, stop)
        };
        let (v, task) = match choice {
            None => (stop, LEAF),
            Some(i) => {
                let base = mass * md.inst.cost(s.pos, i);
                let v = base + self.child_value(s, i, false) + self.child_value(s, i, true);
                if v >= stop {
                    (stop, LEAF)
                } else {
                    (v, i)
                }
            }
        };
        self.memo.insert(s.key(), (v, task));
        v
    }

    /// The value of the EPC subtree after task `i` with outcome `fails`
    /// at `s` ([`UncertainEpc::value`] of the child); the child's state is
    /// built only when it is not stored and has several faults left (a
    /// state with one is a leaf: [`UncertainEpc::value`] would store its
    /// stop-now value).
    pub fn child_value(&mut self, s: &State, i: usize, fails: bool) -> f64 {
        let md = self.model;
        md.child_key(s, i, fails, &mut self.key);
        if let Some(&(v, _)) = self.memo.get(&self.key) {
            return v;
        }
        if let Some(stop) = md.single_child_stop(s, i, fails) {
            self.memo.insert(&self.key, (stop, LEAF));
            return stop;
        }
        let c = md.child(s, i, fails);
        self.compute(&c)
    }

    /// The EPC subtree at `s` and its value.
    pub fn build(&mut self, s: &State) -> (Node, f64) {
        let v = self.value(s);
        (self.node(s), v)
    }

    /// The stored EPC subtree at `s` (after [`UncertainEpc::value`]).
    fn node(&self, s: &State) -> Node {
        let md = self.model;
        match self.memo.get(s.key()) {
            Some(&(_, i)) if i != LEAF => Node::Test(
                i,
                Box::new(self.node(&md.child(s, i, false))),
                Box::new(self.node(&md.child(s, i, true))),
            ),
            _ => Node::Leaf,
        }
    }
}
