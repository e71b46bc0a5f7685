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
use super::posterior::{Model, Node, Splits, State};
use super::restricted::{self, Scratch};
use crate::local::Operators;
use rustc_hash::FxHashMap;
use std::time::Instant;

/// The relative improvement a move must make to be applied.
pub const EPSILON: f64 = 1e-9;

/// What a move puts at its vertex.
#[derive(Clone, Copy)]
enum Kind {
    Cut,
    Grow(usize),
    Duplicate(usize),
    Regenerate(usize),
}

/// A move: where (the path of outcomes from the root), what, and its gain.
struct Move {
    path: Vec<bool>,
    delta: f64,
    kind: Kind,
}

/// The search's progress.
pub struct Climb<'m, 'a> {
    model: &'m Model<'a>,
    epc: UncertainEpc<'m, 'a>,
    ops: Operators,
    deadline: Option<Instant>,
    /// The best move at each vertex (by path), valid while neither the
    /// vertex's subtree nor its path changes.
    cache: FxHashMap<Vec<bool>, Option<(f64, Kind)>>,
    /// The regeneration values at each vertex (by path), per task (NaN:
    /// the task may not stand there): they depend on the vertex's state
    /// only, so a move keeps those of the vertices not below it.
    regen: FxHashMap<Vec<bool>, Vec<f64>>,
    /// Scratch for pricing moves.
    splits: Splits,
    scratch: Scratch,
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
            epc: UncertainEpc::new(model),
            ops,
            deadline,
            cache: FxHashMap::default(),
            regen: FxHashMap::default(),
            splits: Splits::default(),
            scratch: Scratch::default(),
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
            let mut next = tree.clone();
            self.apply(&mut next, &mv);
            let v = self.model.value(&next, &root);
            if v >= value {
                break;
            }
            // A move changes the moves of the vertices below it (their
            // subtrees or states) and above it (their subtrees).
            self.cache
                .retain(|k, _| !(k.starts_with(&mv.path) || mv.path.starts_with(k)));
            self.regen
                .retain(|k, _| !(k.len() > mv.path.len() && k.starts_with(&mv.path)));
            tree = next;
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

    /// Applies `mv` to `tree`.
    fn apply(&mut self, tree: &mut Node, mv: &Move) {
        let md = self.model;
        let mut s = md.root();
        let mut at = tree;
        for &fails in &mv.path {
            match at {
                Node::Test(i, p, f) => {
                    s = md.child(&s, *i, fails);
                    at = if fails { f } else { p };
                }
                Node::Leaf => return,
            }
        }
        let new = match mv.kind {
            Kind::Cut => Node::Leaf,
            Kind::Grow(i) => Node::Test(i, Box::new(Node::Leaf), Box::new(Node::Leaf)),
            Kind::Duplicate(i) => {
                let p = md.restrict(at, &md.child(&s, i, false), (i, false));
                let f = md.restrict(at, &md.child(&s, i, true), (i, true));
                Node::Test(i, Box::new(p), Box::new(f))
            }
            Kind::Regenerate(i) => {
                let (p, _) = self.epc.build(&md.child(&s, i, false));
                let (f, _) = self.epc.build(&md.child(&s, i, true));
                Node::Test(i, Box::new(p), Box::new(f))
            }
        };
        *at = new;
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
        let local = match self.cache.get(path.as_slice()) {
            Some(c) => *c,
            None => {
                let c = self.best_here(node, s, here, path);
                self.cache.insert(path.clone(), c);
                c
            }
        };
        if let Some((delta, kind)) = local {
            if delta < threshold && best.as_ref().is_none_or(|b| delta < b.delta) {
                *best = Some(Move {
                    path: path.clone(),
                    delta,
                    kind,
                });
            }
        }
        here
    }

    /// The best move at one vertex (`node` at `s`, worth `here`): its
    /// change of the objective and kind; ties go to the earlier kind and
    /// the lower task (the order cut, then per task grow, duplicate,
    /// regenerate). The duplications are priced last, each given up once
    /// it provably costs more than the best move found so far or than
    /// keeping the subtree: the best is exact when it improves, and only
    /// an improving one is ever applied.
    fn best_here(
        &mut self,
        node: &Node,
        s: &State,
        here: f64,
        path: &[bool],
    ) -> Option<(f64, Kind)> {
        let md = self.model;
        // (delta, rank in the order above, kind)
        let mut best: Option<(f64, usize, Kind)> = None;
        let offer = |best: &mut Option<(f64, usize, Kind)>, delta: f64, rank: usize, kind| {
            if best.is_none_or(|b| delta < b.0 || (delta == b.0 && rank < b.1)) {
                *best = Some((delta, rank, kind));
            }
        };
        if let Node::Test(..) = node {
            offer(&mut best, md.stop(s).0 - here, 0, Kind::Cut);
        }
        let mass = Model::mass(s);
        md.splits(&s.live, &mut self.splits);
        let mut dups = Vec::new();
        let regen = self.regen.get(path).cloned();
        let mut fresh = vec![f64::NAN; md.n];
        for i in 0..md.n {
            if s.is_used(i) || !(self.splits.fail[i] > 0.0 && self.splits.pass[i] > 0.0) {
                continue;
            }
            let base = mass * md.inst.cost(s.pos, i);
            if let Node::Leaf = node {
                let v = base + md.child_stop(s, i, false) + md.child_stop(s, i, true);
                offer(&mut best, v - here, 3 * i + 1, Kind::Grow(i));
                continue;
            }
            if self.ops.regeneration {
                let v = match regen.as_ref().map(|r| r[i]) {
                    Some(v) => v,
                    None => {
                        let v = base
                            + self.epc.child_value(s, i, false)
                            + self.epc.child_value(s, i, true);
                        fresh[i] = v;
                        v
                    }
                };
                offer(&mut best, v - here, 3 * i + 3, Kind::Regenerate(i));
                if self.ops.duplication {
                    dups.push((v, i, base));
                }
            } else if self.ops.duplication {
                dups.push((0.0, i, base));
            }
        }
        if regen.is_none() && self.ops.regeneration && matches!(node, Node::Test(..)) {
            self.regen.insert(path.to_vec(), fresh);
        }
        // The duplications in the order of their regenerations' values (a
        // good bound early): the best is the least (delta, rank) whatever
        // the order.
        dups.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for (_, i, base) in dups {
            // Past `limit`, the value minus `here` exceeds the best delta
            // or zero (the margin covers the rounding of both sums): a move
            // that does not improve is never applied (the threshold of
            // `run` is negative), so which of them a vertex keeps is moot.
            let bar = best.map_or(0.0, |b| b.0.min(0.0));
            let limit = here + bar + 1e-7 * (here.abs() + bar.abs());
            let sc = &mut self.scratch;
            let v = restricted::duplicate_value(md, sc, node, s, i, base, limit);
            if v.is_finite() {
                offer(&mut best, v - here, 3 * i + 2, Kind::Duplicate(i));
            }
        }
        best.map(|b| (b.0, b.2))
    }
}
