//! The insertion neighbourhood of the paper: insert a task T_i above a vertex
//! v of the policy tree.
//!
//! - [`insert_with_duplication`]: both children of the new vertex get a copy
//!   of v's old subtree, restricted to the faults that reach them; vertices
//!   that no longer split their ambiguity set are removed (replaced by their
//!   only reached child).
//! - [`insert_with_regeneration`]: both children are built from scratch by
//!   EPC with T_i as their parent task.
//!
//! The cost functions here let local search price a neighbour without
//! building it: a subtree's cost is `P(F(v)) * t[parent][task]` plus its
//! children's costs, so an insertion at v changes only v's own subtree
//! contribution (the ancestors' terms depend on their own sets and tasks).

use crate::epc::Epc;
use diagseq_core::{FaultSet, Instance, PolicyTree, TreeBuilder, Vertex, VertexId};

/// What builds (and prices) the children of insertion-with-regeneration:
/// the paper's EPC ([`Epc`]), or another sequentially consistent heuristic
/// (one whose subtree depends only on the ambiguity set and the parent).
pub trait Regenerate {
    /// The cost of the subtree for `set` below position `parent`.
    fn cost(&mut self, set: &FaultSet, parent: usize) -> f64;
    /// Builds that subtree into `b`.
    fn build(&mut self, set: &FaultSet, parent: usize, b: &mut TreeBuilder) -> VertexId;
    /// [`Regenerate::cost`] of the set of `width` elements with these
    /// words (bit `i % 64` of word `i / 64`).
    fn cost_words(&mut self, words: &[u64], width: usize, parent: usize) -> f64 {
        self.cost(&FaultSet::from_words(width, words), parent)
    }
    /// The tasks whose insertion-with-regeneration local search prices at a
    /// vertex whose set has these words (`mask[i]` for task i), below
    /// `parent`; `None`, the default, prices every task (the paper's
    /// neighbourhood). A costly heuristic may narrow it to a candidate list.
    fn regen_tasks(&mut self, _words: &[u64], _width: usize, _parent: usize) -> Option<Vec<bool>> {
        None
    }
}

impl Regenerate for Epc<'_> {
    fn cost(&mut self, set: &FaultSet, parent: usize) -> f64 {
        Epc::cost(self, set, parent)
    }
    fn build(&mut self, set: &FaultSet, parent: usize, b: &mut TreeBuilder) -> VertexId {
        Epc::build(self, set, parent, b)
    }
    fn cost_words(&mut self, words: &[u64], _width: usize, parent: usize) -> f64 {
        Epc::cost_words(self, words, parent)
    }
}

/// What a walk from the root knows about each vertex.
#[derive(Debug, Clone)]
pub struct VertexInfo {
    pub id: VertexId,
    /// F(v), the faults that reach v.
    pub set: FaultSet,
    /// Position of the parent's task (0 = home for the root).
    pub parent: usize,
    /// Tasks on the path from the root to v (v's own task excluded).
    pub path: FaultSet,
    /// v's subtree contribution to the expected duration.
    pub cost: f64,
}

/// Where v's subtree restricted to `set` ⊆ F(v) starts: the first vertex
/// on the way down whose task still splits `set` (the others, which send
/// all of `set` one way, are skipped), or the leaf reached.
enum Restricted {
    /// A leaf of the tree.
    Leaf(usize),
    /// A vertex whose task splits `set`.
    Split(Cut),
    /// A vertex id outside the tree.
    Missing,
}

/// A vertex whose task splits the restricted set into `ps` (pass) and `fs`
/// (fail).
struct Cut {
    task: usize,
    pass: VertexId,
    fail: VertexId,
    ps: FaultSet,
    fs: FaultSet,
}

/// The restriction walk shared by [`restricted_cost`] and
/// [`restricted_copy`].
#[inline]
fn restrict(inst: &Instance, tree: &PolicyTree, mut id: VertexId, set: &FaultSet) -> Restricted {
    loop {
        match tree.get(id) {
            Some(&Vertex::Leaf { fault }) => return Restricted::Leaf(fault),
            Some(&Vertex::Test { task, pass, fail }) => {
                let (ps, fs) = inst.split(set, task);
                if ps.is_empty() {
                    id = fail;
                } else if fs.is_empty() {
                    id = pass;
                } else {
                    return Restricted::Split(Cut {
                        task,
                        pass,
                        fail,
                        ps,
                        fs,
                    });
                }
            }
            None => return Restricted::Missing,
        }
    }
}

/// Cost of v's subtree restricted to `set` ⊆ F(v), below position `parent`,
/// with the vertices that no longer split removed: the cost of the
/// duplicated copy, computed without building it.
pub fn restricted_cost(
    inst: &Instance,
    tree: &PolicyTree,
    id: VertexId,
    set: &FaultSet,
    parent: usize,
) -> f64 {
    match restrict(inst, tree, id, set) {
        Restricted::Leaf(_) if parent == 0 => 0.0,
        Restricted::Leaf(fault) => inst.probabilities()[fault] * inst.return_cost(parent),
        Restricted::Split(c) => {
            let q = inst.after(parent, c.task);
            inst.probability(set) * inst.cost(parent, c.task)
                + restricted_cost(inst, tree, c.pass, &c.ps, q)
                + restricted_cost(inst, tree, c.fail, &c.fs, q)
        }
        Restricted::Missing => f64::INFINITY,
    }
}

/// Copies v's subtree restricted to `set` into `b` (see [`restricted_cost`]).
pub fn restricted_copy(
    inst: &Instance,
    tree: &PolicyTree,
    id: VertexId,
    set: &FaultSet,
    b: &mut TreeBuilder,
) -> VertexId {
    match restrict(inst, tree, id, set) {
        Restricted::Leaf(fault) => b.leaf(fault),
        Restricted::Split(c) => {
            let p = restricted_copy(inst, tree, c.pass, &c.ps, b);
            let f = restricted_copy(inst, tree, c.fail, &c.fs, b);
            b.test(c.task, p, f)
        }
        Restricted::Missing => b.leaf(set.first().unwrap_or(0)),
    }
}

/// One insertion candidate at a vertex v: a task off v's path that splits
/// F(v), as the straightforward (full re-pricing) search sees it.
pub struct Candidate {
    /// The task inserted at v.
    pub task: usize,
    /// F(v)'s faults that pass it.
    pub ps: FaultSet,
    /// F(v)'s faults that fail it.
    pub fs: FaultSet,
    /// The task's own share of the cost: P(F(v)) x cost(parent, task).
    pub base: f64,
    /// The robot's position after it.
    pub q: usize,
}

/// Every insertion candidate at `info`'s vertex, in task order.
pub fn candidates<'a>(
    inst: &'a Instance,
    info: &'a VertexInfo,
) -> impl Iterator<Item = Candidate> + 'a {
    let mass = inst.probability(&info.set);
    (0..inst.n_tasks())
        .filter(|&i| !info.path.contains(i) && inst.splits(&info.set, i))
        .map(move |i| {
            let (ps, fs) = inst.split(&info.set, i);
            Candidate {
                task: i,
                ps,
                fs,
                base: mass * inst.cost(info.parent, i),
                q: inst.after(info.parent, i),
            }
        })
}

/// Walks a valid tree and returns every vertex's info, in pre-order
/// (pass before fail).
pub fn vertex_infos(inst: &Instance, tree: &PolicyTree) -> Vec<VertexInfo> {
    let mut out = Vec::with_capacity(tree.vertices().len());
    fn go(
        inst: &Instance,
        tree: &PolicyTree,
        id: VertexId,
        set: FaultSet,
        parent: usize,
        path: FaultSet,
        out: &mut Vec<VertexInfo>,
    ) -> f64 {
        let slot = out.len();
        out.push(VertexInfo {
            id,
            set: set.clone(),
            parent,
            path: path.clone(),
            cost: 0.0,
        });
        let cost = match tree.get(id) {
            Some(&Vertex::Test { task, pass, fail }) => {
                let (ps, fs) = inst.split(&set, task);
                let mut p2 = path;
                p2.insert(task);
                let q = inst.after(parent, task);
                inst.probability(&set) * inst.cost(parent, task)
                    + go(inst, tree, pass, ps, q, p2.clone(), out)
                    + go(inst, tree, fail, fs, q, p2, out)
            }
            Some(Vertex::Leaf { fault }) if parent != 0 => {
                inst.probabilities()[*fault] * inst.return_cost(parent)
            }
            _ => 0.0,
        };
        out[slot].cost = cost;
        cost
    }
    go(
        inst,
        tree,
        tree.root(),
        inst.all_faults(),
        0,
        FaultSet::empty(inst.n_tasks()),
        &mut out,
    );
    out
}

/// Which way the new vertex's children are made.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Operator {
    Duplication,
    Regeneration,
    /// Re-posing: v's task replaced by another task of its class (another
    /// pose of the same user task, SPEC 7.1), v's subtree kept and
    /// re-priced from the new position. The tree is the duplication
    /// insertion of that task above v (v's own task no longer splits and is
    /// dropped), so [`insert`] builds it that way; local search prices it
    /// on its own, in place of that duplication, on instances where some
    /// class has two or more tasks ([`has_classes`]).
    Repose,
}

/// Whether some task class has two or more members (an instance compiled
/// from poses): only then does local search consider re-posing moves, so a
/// plain instance keeps exactly the paper's neighbourhood.
pub fn has_classes(inst: &Instance) -> bool {
    let mut classes: Vec<usize> = (0..inst.n_tasks()).map(|i| inst.task_class(i)).collect();
    classes.sort_unstable();
    classes.dedup();
    classes.len() < inst.n_tasks()
}

/// Whether `other` re-poses a vertex executing `task`: a different task of
/// the same class.
#[inline]
pub fn is_repose(inst: &Instance, task: usize, other: usize) -> bool {
    other != task && inst.task_class(other) == inst.task_class(task)
}

/// The tree with `task` inserted above vertex `v` by `op`. The caller
/// guarantees that `task` splits F(v) and is not on v's path; otherwise the
/// tree is returned unchanged.
pub fn insert<R: Regenerate + ?Sized>(
    inst: &Instance,
    tree: &PolicyTree,
    v: VertexId,
    task: usize,
    op: Operator,
    epc: &mut R,
) -> PolicyTree {
    /// The vertex being copied: its id, set and its parent's position.
    struct At<'s> {
        id: VertexId,
        set: &'s FaultSet,
        parent: usize,
    }
    fn go<R: Regenerate + ?Sized>(
        inst: &Instance,
        tree: &PolicyTree,
        at: At<'_>,
        target: (VertexId, usize, Operator),
        epc: &mut R,
        b: &mut TreeBuilder,
    ) -> VertexId {
        let (v, task, op) = target;
        let At { id, set, parent } = at;
        if id == v && inst.splits(set, task) {
            let (ps, fs) = inst.split(set, task);
            let (p, f) = match op {
                Operator::Duplication | Operator::Repose => (
                    restricted_copy(inst, tree, v, &ps, b),
                    restricted_copy(inst, tree, v, &fs, b),
                ),
                Operator::Regeneration => {
                    let q = inst.after(parent, task);
                    (epc.build(&ps, q, b), epc.build(&fs, q, b))
                }
            };
            return b.test(task, p, f);
        }
        match tree.get(id) {
            Some(&Vertex::Test {
                task: a,
                pass,
                fail,
            }) => {
                let (ps, fs) = inst.split(set, a);
                let q = inst.after(parent, a);
                let p = go(
                    inst,
                    tree,
                    At {
                        id: pass,
                        set: &ps,
                        parent: q,
                    },
                    target,
                    epc,
                    b,
                );
                let f = go(
                    inst,
                    tree,
                    At {
                        id: fail,
                        set: &fs,
                        parent: q,
                    },
                    target,
                    epc,
                    b,
                );
                b.test(a, p, f)
            }
            Some(&Vertex::Leaf { fault }) => b.leaf(fault),
            None => b.leaf(set.first().unwrap_or(0)),
        }
    }
    let mut b = PolicyTree::builder();
    let all = inst.all_faults();
    let at = At {
        id: tree.root(),
        set: &all,
        parent: 0,
    };
    let root = go(inst, tree, at, (v, task, op), epc, &mut b);
    b.finish(root)
}

/// Inserts `task` above `v`; both children get v's subtree, restricted.
pub fn insert_with_duplication(
    inst: &Instance,
    tree: &PolicyTree,
    v: VertexId,
    task: usize,
) -> PolicyTree {
    let mut epc = Epc::new(inst);
    insert(inst, tree, v, task, Operator::Duplication, &mut epc)
}

/// Inserts `task` above `v`; both children are regenerated by EPC.
pub fn insert_with_regeneration(
    inst: &Instance,
    tree: &PolicyTree,
    v: VertexId,
    task: usize,
    epc: &mut Epc<'_>,
) -> PolicyTree {
    insert(inst, tree, v, task, Operator::Regeneration, epc)
}

#[cfg(test)]
mod tests {
    use super::*;
    use diagseq_core::evaluate;
    use diagseq_core::instance::build;

    /// Fault-free, two broken components, a dead board (core's test example).
    fn sample() -> Instance {
        build::sample()
    }

    /// T2: pass F1; fail T3: pass F3; fail T4: pass F2, fail F4.
    fn fig4_like() -> PolicyTree {
        let mut b = PolicyTree::builder();
        let (f1, f2, f3, f4) = (b.leaf(0), b.leaf(1), b.leaf(2), b.leaf(3));
        let t4 = b.test(3, f2, f4);
        let t3 = b.test(2, f3, t4);
        let r = b.test(1, f1, t3);
        b.finish(r)
    }

    fn shape(inst: &Instance, t: &PolicyTree, id: VertexId) -> String {
        match t.get(id) {
            Some(&Vertex::Test { task, pass, fail }) => format!(
                "{}({},{})",
                inst.tasks()[task],
                shape(inst, t, pass),
                shape(inst, t, fail)
            ),
            Some(&Vertex::Leaf { fault }) => inst.faults()[fault].name.clone(),
            None => "?".into(),
        }
    }

    #[test]
    fn duplication_above_the_root_drops_the_redundant_vertices_as_in_figure_5() {
        let inst = sample();
        let t = fig4_like();
        let n = insert_with_duplication(&inst, &t, t.root(), 0);
        // Pass side {F1,F2,F3}: T2 and T3 are kept, T4 (F2 vs F4) is dropped.
        // Fail side {F4}: every task is dropped, a leaf remains.
        assert_eq!(shape(&inst, &n, n.root()), "T1(T2(F1,T3(F3,F2)),F4)");
        let e = evaluate(&inst, &n).unwrap();
        let infos = vertex_infos(&inst, &t);
        let (ps, fs) = inst.split(&infos[0].set, 0);
        let q = inst.after(0, 0);
        let priced = inst.cost(0, 0)
            + restricted_cost(&inst, &t, t.root(), &ps, q)
            + restricted_cost(&inst, &t, t.root(), &fs, q);
        assert!((e.expected_duration - priced).abs() < 1e-12);
    }

    #[test]
    fn regeneration_builds_both_children_by_epc_below_the_new_task() {
        let inst = sample();
        let t = fig4_like();
        let mut epc = Epc::new(&inst);
        let n = insert_with_regeneration(&inst, &t, t.root(), 0, &mut epc);
        let e = evaluate(&inst, &n).unwrap();
        let all = inst.all_faults();
        let (ps, fs) = inst.split(&all, 0);
        let q = inst.after(0, 0);
        let priced = inst.cost(0, 0) + epc.cost(&ps, q) + epc.cost(&fs, q);
        assert!((e.expected_duration - priced).abs() < 1e-12);
        assert!(shape(&inst, &n, n.root()).ends_with(",F4)"));
    }

    #[test]
    fn vertex_costs_sum_to_the_evaluators_value() {
        let inst = sample();
        let t = fig4_like();
        let infos = vertex_infos(&inst, &t);
        let e = evaluate(&inst, &t).unwrap();
        assert!((infos[0].cost - e.expected_duration).abs() < 1e-12);
    }
}
