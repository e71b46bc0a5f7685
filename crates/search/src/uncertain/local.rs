//! Local search for uncertain outcomes: best-improvement hill climbing.
//!
//! The neighbourhood of a tree, at every vertex v (state s_v):
//! - **cut**: a task vertex becomes a leaf (its subtree is cut);
//! - **grow**: a leaf becomes a task vertex i with two leaves;
//! - **insertion with duplication**: task i above a task vertex v, both
//!   children a copy of v's old subtree restricted to what reaches them (a
//!   vertex of i takes its known branch, a vertex with an impossible outcome
//!   its possible one);
//! - **insertion with regeneration**: task i above v, both children built
//!   by the posterior EPC from their states.
//!
//! Task i ranges over the tasks not on v's path with both outcomes possible.
//! Each iteration applies the best neighbour; the search stops when none
//! improves the objective by more than [`EPSILON`] (relative), or at the
//! deadline (status `time_limit`, the best tree so far).

use super::epc::UncertainEpc;
use super::posterior::{Model, Node, State};
use crate::local::Operators;
use std::time::Instant;

/// The relative improvement a move must make to be applied.
pub const EPSILON: f64 = 1e-9;

/// A move: where (the path of outcomes from the root) and the new subtree.
struct Move {
    path: Vec<bool>,
    delta: f64,
    subtree: Node,
}

/// The search's progress.
pub struct Climb<'m, 'a> {
    model: &'m Model<'a>,
    ops: Operators,
    deadline: Option<Instant>,
    /// Whether the deadline stopped the search.
    pub late: bool,
    /// Moves applied.
    pub moves: u64,
}

impl<'m, 'a> Climb<'m, 'a> {
    /// A search over `model` with the insertion operators `ops` (cut and
    /// grow are always on).
    pub fn new(model: &'m Model<'a>, ops: Operators, deadline: Option<Instant>) -> Self {
        Climb {
            model,
            ops,
            deadline,
            late: false,
            moves: 0,
        }
    }

    /// Climbs from `tree` to a local optimum; returns it and its value.
    pub fn run(&mut self, mut tree: Node) -> (Node, f64) {
        let root = self.model.root();
        let mut value = self.model.value(&tree, &root);
        loop {
            let mut best: Option<Move> = None;
            let mut path = Vec::new();
            let threshold = -EPSILON * value.abs().max(1e-12);
            self.scan(&tree, &root, &mut path, &mut best, threshold);
            if self.late {
                break;
            }
            let Some(mv) = best else { break };
            replace(&mut tree, &mv.path, mv.subtree);
            let v = self.model.value(&tree, &root);
            if v >= value {
                break;
            }
            value = v;
            self.moves += 1;
        }
        (tree, value)
    }

    fn past_deadline(&mut self) -> bool {
        if self.deadline.is_some_and(|d| Instant::now() >= d) {
            self.late = true;
        }
        self.late
    }

    /// Tries every move at `node` (at state `s`) and below it; returns the
    /// subtree's value.
    fn scan(
        &mut self,
        node: &Node,
        s: &State,
        path: &mut Vec<bool>,
        best: &mut Option<Move>,
        threshold: f64,
    ) -> f64 {
        let md = self.model;
        let here = match node {
            Node::Leaf => md.stop(s).0,
            Node::Test(i, p, f) => {
                let base = Model::mass(s) * md.inst.cost(s.pos, *i);
                path.push(false);
                let vp = self.scan(p, &md.child(s, *i, false), path, best, threshold);
                path.pop();
                path.push(true);
                let vf = self.scan(f, &md.child(s, *i, true), path, best, threshold);
                path.pop();
                base + vp + vf
            }
        };
        if self.past_deadline() {
            return here;
        }
        let mut offer = |delta: f64, subtree: Node| {
            if delta < threshold && best.as_ref().is_none_or(|b| delta < b.delta) {
                *best = Some(Move {
                    path: path.clone(),
                    delta,
                    subtree,
                });
            }
        };
        let stop = md.stop(s).0;
        if let Node::Test(..) = node {
            offer(stop - here, Node::Leaf);
        }
        let mass = Model::mass(s);
        for i in 0..md.n {
            if !md.valid(s, i) {
                continue;
            }
            let base = mass * md.inst.cost(s.pos, i);
            let (ps, fs) = (md.child(s, i, false), md.child(s, i, true));
            if let Node::Leaf = node {
                let v = base + md.stop(&ps).0 + md.stop(&fs).0;
                offer(
                    v - here,
                    Node::Test(i, Box::new(Node::Leaf), Box::new(Node::Leaf)),
                );
                continue;
            }
            if self.ops.duplication {
                let p = md.restrict(node, &ps, (i, false));
                let f = md.restrict(node, &fs, (i, true));
                let v = base + md.value(&p, &ps) + md.value(&f, &fs);
                offer(v - here, Node::Test(i, Box::new(p), Box::new(f)));
            }
            if self.ops.regeneration {
                let mut e = UncertainEpc::new(md);
                let (p, vp) = e.build(&ps);
                let (f, vf) = e.build(&fs);
                offer(
                    base + vp + vf - here,
                    Node::Test(i, Box::new(p), Box::new(f)),
                );
            }
        }
        here
    }
}

/// Replaces the subtree at `path` (outcomes from the root) by `subtree`.
fn replace(tree: &mut Node, path: &[bool], subtree: Node) {
    let mut at = tree;
    for &fails in path {
        match at {
            Node::Test(_, p, f) => at = if fails { f } else { p },
            Node::Leaf => return,
        }
    }
    *at = subtree;
}
