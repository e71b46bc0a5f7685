//! Policy trees and the one evaluator every method's result is checked by.
//!
//! A [`PolicyTree`] is an arena of [`Vertex`] values: an internal vertex
//! holds a task and the ids of its `pass` (outcome 0) and `fail` (outcome 1)
//! children, a leaf names a fault. [`evaluate`] walks the tree once with the
//! ambiguity set of each vertex, *validates* it (SPEC section 1: every task
//! splits its set, no task repeats, each leaf is reached by exactly its
//! fault, every fault has a leaf) and returns the expected duration and the
//! duration of every fault.

use crate::error::TreeError;
use crate::faultset::FaultSet;
use crate::instance::Instance;

/// Index of a vertex in a tree's arena.
pub type VertexId = usize;

/// A vertex of a policy tree.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Vertex {
    /// Execute `task` (0-based index); follow `pass` on outcome 0, `fail` on 1.
    Test {
        task: usize,
        pass: VertexId,
        fail: VertexId,
    },
    /// The fault is identified.
    Leaf { fault: usize },
}

/// A binary policy tree stored in an arena, with the pose of each task
/// vertex beside it (SPEC 7.1; empty for a tree without poses).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PolicyTree {
    vertices: Vec<Vertex>,
    root: VertexId,
    /// `poses[id]`: the pose (index into the instance's poses) vertex `id`
    /// is executed from; empty when no vertex has one.
    poses: Vec<Option<usize>>,
}

impl PolicyTree {
    /// A tree of one leaf (the K = 1 case).
    pub fn leaf(fault: usize) -> Self {
        PolicyTree {
            vertices: vec![Vertex::Leaf { fault }],
            root: 0,
            poses: Vec::new(),
        }
    }

    /// A tree from an arena and a root. Structure is checked by [`evaluate`].
    pub fn from_parts(vertices: Vec<Vertex>, root: VertexId) -> Self {
        PolicyTree {
            vertices,
            root,
            poses: Vec::new(),
        }
    }

    /// The same tree with `poses[id]` the pose of vertex `id` (an index
    /// into the instance's poses; `None` for leaves and stationary tasks).
    pub fn with_poses(mut self, poses: Vec<Option<usize>>) -> Self {
        self.poses = if poses.iter().all(Option::is_none) {
            Vec::new()
        } else {
            poses
        };
        self
    }

    /// The pose vertex `id` is executed from, where the tree names one.
    #[inline]
    pub fn pose(&self, id: VertexId) -> Option<usize> {
        self.poses.get(id).copied().flatten()
    }

    /// Whether some vertex names a pose.
    pub fn has_poses(&self) -> bool {
        !self.poses.is_empty()
    }

    /// The same tree with every leaf's fault `k` replaced by `map[k]` (a
    /// quotient instance's tree taken back to the instance with groups).
    pub fn map_leaves(&self, map: &[usize]) -> PolicyTree {
        let vertices = self
            .vertices
            .iter()
            .map(|v| match *v {
                Vertex::Leaf { fault } => Vertex::Leaf {
                    fault: map.get(fault).copied().unwrap_or(fault),
                },
                t => t,
            })
            .collect();
        PolicyTree {
            vertices,
            root: self.root,
            poses: self.poses.clone(),
        }
    }

    /// An empty arena to build into with [`TreeBuilder::push`].
    pub fn builder() -> TreeBuilder {
        TreeBuilder {
            vertices: Vec::new(),
            poses: Vec::new(),
        }
    }

    /// The root's id.
    pub fn root(&self) -> VertexId {
        self.root
    }
    /// The vertex with id `id`, if it exists.
    pub fn get(&self, id: VertexId) -> Option<&Vertex> {
        self.vertices.get(id)
    }
    /// The arena.
    pub fn vertices(&self) -> &[Vertex] {
        &self.vertices
    }

    /// The number of internal vertices (task executions in the tree).
    pub fn n_tests(&self) -> usize {
        self.vertices
            .iter()
            .filter(|v| matches!(v, Vertex::Test { .. }))
            .count()
    }

    /// A copy with only the vertices reachable from the root, numbered in
    /// depth-first pre-order (pass before fail): two trees with the same
    /// shape then compare equal whatever arena they were built in.
    pub fn canonical(&self) -> PolicyTree {
        let mut b = PolicyTree::builder();
        let root = copy_into(self, self.root, &mut b, 0);
        b.finish(root)
    }

    /// The tasks on the path of each fault (root first), for reports. Faults
    /// without a leaf get an empty path. Assumes a tree valid for `k` faults.
    pub fn paths(&self, k: usize) -> Vec<Vec<usize>> {
        let mut out = vec![Vec::new(); k];
        let mut stack = vec![(self.root, Vec::new())];
        while let Some((id, path)) = stack.pop() {
            match self.vertices.get(id) {
                Some(Vertex::Test { task, pass, fail }) => {
                    let mut p = path.clone();
                    p.push(*task);
                    stack.push((*fail, p.clone()));
                    stack.push((*pass, p));
                }
                Some(Vertex::Leaf { fault }) => {
                    if let Some(slot) = out.get_mut(*fault) {
                        *slot = path;
                    }
                }
                None => {}
            }
        }
        out
    }
}

fn copy_into(t: &PolicyTree, id: VertexId, b: &mut TreeBuilder, depth: usize) -> VertexId {
    match t.vertices.get(id) {
        Some(Vertex::Test { task, pass, fail }) if depth <= t.vertices.len() => {
            let me = b.push(Vertex::Leaf { fault: usize::MAX });
            b.set_pose(me, t.pose(id));
            let p = copy_into(t, *pass, b, depth + 1);
            let f = copy_into(t, *fail, b, depth + 1);
            b.vertices[me] = Vertex::Test {
                task: *task,
                pass: p,
                fail: f,
            };
            me
        }
        Some(v) => b.push(*v),
        None => b.push(Vertex::Leaf { fault: usize::MAX }),
    }
}

/// Builds a [`PolicyTree`] bottom-up or top-down.
#[derive(Debug, Default)]
pub struct TreeBuilder {
    vertices: Vec<Vertex>,
    poses: Vec<Option<usize>>,
}

impl TreeBuilder {
    /// Adds a vertex and returns its id.
    pub fn push(&mut self, v: Vertex) -> VertexId {
        self.vertices.push(v);
        self.vertices.len() - 1
    }
    /// Adds a leaf.
    pub fn leaf(&mut self, fault: usize) -> VertexId {
        self.push(Vertex::Leaf { fault })
    }
    /// Adds a test vertex.
    pub fn test(&mut self, task: usize, pass: VertexId, fail: VertexId) -> VertexId {
        self.push(Vertex::Test { task, pass, fail })
    }
    /// Replaces vertex `id` (for top-down construction with placeholders).
    pub fn set(&mut self, id: VertexId, v: Vertex) {
        if let Some(slot) = self.vertices.get_mut(id) {
            *slot = v;
        }
    }
    /// Sets the pose vertex `id` is executed from (SPEC 7.1).
    pub fn set_pose(&mut self, id: VertexId, pose: Option<usize>) {
        if pose.is_none() && self.poses.len() <= id {
            return;
        }
        if self.poses.len() <= id {
            self.poses.resize(id + 1, None);
        }
        self.poses[id] = pose;
    }
    /// The tree rooted at `root`.
    pub fn finish(self, root: VertexId) -> PolicyTree {
        PolicyTree {
            vertices: self.vertices,
            root,
            poses: Vec::new(),
        }
        .with_poses(self.poses)
    }
}

/// The evaluator's answer: the objective and each fault's duration.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// sum_k p_k * duration_k, summed in fault order.
    pub expected_duration: f64,
    /// `durations[k]`: home -> tasks on k's path -> home.
    pub durations: Vec<f64>,
    /// `depths[k]`: the number of tasks executed under fault k (0 in the
    /// uncertain model, where it depends on the outcomes).
    pub depths: Vec<usize>,
    /// Under the uncertain model (SPEC 7.5): the misdiagnosis probability,
    /// the objective and the confusion; `durations` are then expectations.
    pub uncertain: Option<crate::uncertain::UncertainEvaluation>,
}

impl Evaluation {
    /// What a method minimises: the expected duration, plus the
    /// misdiagnosis cost times the misdiagnosis probability in the
    /// uncertain model.
    pub fn objective(&self) -> f64 {
        self.uncertain
            .as_ref()
            .map_or(self.expected_duration, |u| u.objective)
    }
}

/// One vertex to visit during evaluation: where it is and what is known there.
struct Frame {
    id: VertexId,
    /// The ambiguity set F(v).
    set: FaultSet,
    /// The last position (0 = home, i + 1 = task i).
    last: usize,
    /// The time spent on the path so far.
    time: f64,
    /// The tasks on the path.
    used: FaultSet,
    depth: usize,
    /// The vertex's path from the root, for messages (`tree.pass.fail`).
    at: String,
}

/// The time of executing `task` at vertex `id` right after being at
/// position `last`, and the robot's position after it: from the vertex's
/// pose where the instance has poses, in place for a stationary task
/// (SPEC 7.1-7.2). Checks the pose: none in an instance without poses or
/// on a stationary task, one of the task's own poses, and one on every
/// robotic task of an instance with poses.
pub fn vertex_move(
    instance: &Instance,
    tree: &PolicyTree,
    id: VertexId,
    task: usize,
    last: usize,
    at: &str,
) -> Result<(f64, usize), TreeError> {
    let name = |i: usize| instance.tasks()[i].clone();
    match (instance.poses(), tree.pose(id)) {
        (None, None) => Ok((instance.cost(last, task), instance.after(last, task))),
        (None, Some(p)) => Err(TreeError::PoseWithoutPoses {
            at: at.to_string(),
            pose: format!("#{p}"),
        }),
        (Some(_), None) => match instance.stationary_duration(task) {
            Some(d) => Ok((d, last)),
            None => Err(TreeError::MissingPose {
                at: at.to_string(),
                task: name(task),
            }),
        },
        (Some(ps), Some(p)) if p >= ps.len() => Err(TreeError::UnknownPose {
            at: at.to_string(),
            name: format!("#{p}"),
        }),
        (Some(ps), Some(p)) if instance.is_stationary(task) => Err(TreeError::PoseOnStationary {
            at: at.to_string(),
            task: name(task),
            pose: ps.name(p).to_string(),
        }),
        (Some(ps), Some(p)) if ps.task(p) != task => Err(TreeError::PoseOfOtherTask {
            at: at.to_string(),
            task: name(task),
            pose: format!("{:?} (a pose of {:?})", ps.name(p), name(ps.task(p))),
        }),
        (Some(ps), Some(p)) => {
            let q = ps.position(p);
            Ok((instance.t(last, q), q))
        }
    }
}

/// Checks a task vertex (known task, not repeated, splitting F(v)) and
/// returns its two children's frames (fail first, so pass is visited first).
fn visit_test(
    instance: &Instance,
    tree: &PolicyTree,
    f: Frame,
    task: usize,
    pass: VertexId,
    fail: VertexId,
) -> Result<[Frame; 2], TreeError> {
    if task >= instance.n_tasks() {
        return Err(TreeError::UnknownTask {
            at: f.at,
            name: format!("#{task}"),
        });
    }
    if f.used.contains(task) {
        return Err(TreeError::RepeatedTask {
            at: f.at,
            task: instance.tasks()[task].clone(),
        });
    }
    if !instance.splits(&f.set, task) {
        return Err(TreeError::RedundantTask {
            at: f.at,
            task: instance.tasks()[task].clone(),
            faults: instance.fault_names(&f.set),
        });
    }
    let (ps, fs) = instance.split(&f.set, task);
    let (cost, last) = vertex_move(instance, tree, f.id, task, f.last, &f.at)?;
    let time = f.time + cost;
    let mut used = f.used;
    used.insert(task);
    let child = |id, set, used, side: &str| Frame {
        id,
        set,
        last,
        time,
        used,
        depth: f.depth + 1,
        at: {
            // format!'s machinery cost more than the walk on small trees.
            let mut at = String::with_capacity(f.at.len() + 1 + side.len());
            at.push_str(&f.at);
            at.push('.');
            at.push_str(side);
            at
        },
    };
    Ok([
        child(fail, fs, used.clone(), "fail"),
        child(pass, ps, used, "pass"),
    ])
}

/// Checks a leaf (a known fault whose ambiguity group is exactly F(v): the
/// fault alone, or its group where the instance has groups) and returns
/// the duration of each of its faults.
fn visit_leaf(instance: &Instance, f: &Frame, fault: usize) -> Result<f64, TreeError> {
    if fault >= instance.n_faults() {
        return Err(TreeError::UnknownFault {
            at: f.at.clone(),
            name: format!("#{fault}"),
        });
    }
    let name = instance.faults()[fault].name.clone();
    if !instance.is_terminal(&f.set) {
        return Err(TreeError::AmbiguousLeaf {
            at: f.at.clone(),
            fault: name,
            faults: instance.fault_names(&f.set),
        });
    }
    if !f.set.contains(fault) {
        let reached = f.set.first().unwrap_or(usize::MAX);
        return Err(TreeError::WrongLeaf {
            at: f.at.clone(),
            fault: name,
            reached: instance
                .faults()
                .get(reached)
                .map_or_else(String::new, |x| x.name.clone()),
        });
    }
    // K = 1 (or a single group): the tree is a single leaf, no task, duration 0.
    Ok(if f.depth == 0 {
        0.0
    } else {
        f.time + instance.return_cost(f.last)
    })
}

/// Validates `tree` against `instance` and computes its cost (SPEC section 1).
pub fn evaluate(instance: &Instance, tree: &PolicyTree) -> Result<Evaluation, TreeError> {
    let k = instance.n_faults();
    if tree.vertices.is_empty() {
        return Err(TreeError::Empty);
    }
    if let Some(u) = instance.uncertain() {
        let e = crate::uncertain::evaluate(instance, u, tree)?;
        return Ok(Evaluation {
            expected_duration: e.expected_duration,
            durations: e.durations.clone(),
            depths: vec![0; k],
            uncertain: Some(e),
        });
    }
    let mut durations = vec![f64::NAN; k];
    let mut depths = vec![0usize; k];
    let mut reached = vec![false; k];
    let mut stack = vec![Frame {
        id: tree.root,
        set: instance.all_faults(),
        last: 0,
        time: 0.0,
        used: FaultSet::empty(instance.n_tasks()),
        depth: 0,
        at: "tree".to_string(),
    }];
    while let Some(f) = stack.pop() {
        let v = tree
            .vertices
            .get(f.id)
            .ok_or_else(|| TreeError::DanglingVertex {
                at: f.at.clone(),
                id: f.id,
            })?;
        match *v {
            Vertex::Test { task, pass, fail } => {
                stack.extend(visit_test(instance, tree, f, task, pass, fail)?);
            }
            Vertex::Leaf { fault } => {
                let d = visit_leaf(instance, &f, fault)?;
                // Every fault of the leaf's set (its group) ends here.
                for member in f.set.iter() {
                    if reached[member] {
                        return Err(TreeError::Malformed {
                            at: f.at.clone(),
                            what: format!(
                                "fault {:?} has two leaves",
                                instance.faults()[member].name
                            ),
                        });
                    }
                    durations[member] = d;
                    reached[member] = true;
                    depths[member] = f.depth;
                }
            }
        }
    }
    // Every fault reaches exactly one leaf by construction (the leaves'
    // ambiguity sets partition the faults); this is a belt-and-braces check.
    if let Some(missing) = reached.iter().position(|r| !r) {
        return Err(TreeError::Malformed {
            at: "tree".into(),
            what: format!(
                "fault {:?} has no leaf",
                instance.faults()[missing].name.clone()
            ),
        });
    }
    let expected_duration = durations
        .iter()
        .zip(instance.probabilities())
        .map(|(d, p)| d * p)
        .sum();
    Ok(Evaluation {
        expected_duration,
        durations,
        depths,
        uncertain: None,
    })
}

/// The duration of executing every task of `order` (and returning home),
/// whatever the outcomes: the `fixed-full` baseline. Every fault takes it.
pub fn full_sequence_duration(instance: &Instance, order: &[usize]) -> f64 {
    if order.is_empty() {
        return 0.0;
    }
    let mut last = 0;
    let mut total = 0.0;
    for &task in order {
        total += instance.cost(last, task);
        last = instance.after(last, task);
    }
    total + instance.return_cost(last)
}

/// Whether two objective values agree to `rel` relative tolerance.
pub fn values_agree(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()).max(1e-12)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::instance::build::*;

    /// The 4-fault, 4-task example (shared with the other crates' tests).
    pub(crate) fn sample() -> Instance {
        crate::instance::build::sample()
    }

    fn t2_t3_tree() -> PolicyTree {
        // T2? pass -> F1 ; fail -> T3? pass -> F3 ; fail -> T1? pass F2, fail F4
        let mut b = PolicyTree::builder();
        let f1 = b.leaf(0);
        let f2 = b.leaf(1);
        let f3 = b.leaf(2);
        let f4 = b.leaf(3);
        let t1 = b.test(0, f2, f4);
        let t3 = b.test(2, f3, t1);
        let root = b.test(1, f1, t3);
        b.finish(root)
    }

    #[test]
    fn evaluator_matches_a_hand_computed_tree() {
        let inst = sample();
        let e = evaluate(&inst, &t2_t3_tree()).unwrap();
        // F1: home->T2 (3) + T2->home (3) = 6
        // F3: 3 + T2->T3 (1) + T3->home (4) = 8
        // F2: 3 + 1 + T3->T1 (2) + T1->home (2) = 8 ; F4 the same path = 8
        assert_eq!(e.durations, vec![6.0, 8.0, 8.0, 8.0]);
        assert!((e.expected_duration - (0.4 * 6.0 + 0.6 * 8.0)).abs() < 1e-12);
        assert_eq!(e.depths, vec![1, 3, 2, 3]);
    }

    #[test]
    fn evaluator_uses_the_direction_of_an_asymmetric_matrix() {
        let inst = instance(
            "asym",
            &["0", "1"],
            &[0.25, 0.75],
            vec![vec![0.0, 1.0], vec![10.0, 0.0]],
        )
        .unwrap();
        let mut b = PolicyTree::builder();
        let (a, c) = (b.leaf(0), b.leaf(1));
        let r = b.test(0, a, c);
        let e = evaluate(&inst, &b.finish(r)).unwrap();
        assert_eq!(e.durations, vec![11.0, 11.0]);
        assert_eq!(e.expected_duration, 11.0);
    }

    #[test]
    fn a_single_fault_needs_no_task_and_costs_nothing() {
        let inst = instance("one", &["01"], &[1.0], uniform_durations(2, 3.0)).unwrap();
        let e = evaluate(&inst, &PolicyTree::leaf(0)).unwrap();
        assert_eq!(e.expected_duration, 0.0);
        assert_eq!(e.durations, vec![0.0]);
    }

    #[test]
    fn validation_rejects_redundant_repeated_missing_and_extra_leaves() {
        let inst = sample();
        // Redundant: T2 fails for F2,F3,F4: T4 at fail splits {F2,F3,F4}? T4 = 0,0,1 yes.
        // Use T1 under pass of T2 ({F1}): but {F1} is a leaf set; put a test there.
        let mut b = PolicyTree::builder();
        let (f1, f2, f3, f4) = (b.leaf(0), b.leaf(1), b.leaf(2), b.leaf(3));
        let red = b.test(0, f1, f1); // T1 on {F1}: does not split
        let t1 = b.test(0, f2, f4);
        let t3 = b.test(2, f3, t1);
        let root = b.test(1, red, t3);
        let e = evaluate(&inst, &b.finish(root)).unwrap_err();
        assert!(matches!(e, TreeError::RedundantTask { ref at, .. } if at == "tree.pass"));

        // Repeated: T3 again below T3's fail branch.
        let mut b = PolicyTree::builder();
        let (f1, f2, f3, f4) = (b.leaf(0), b.leaf(1), b.leaf(2), b.leaf(3));
        let t1 = b.test(0, f2, f4);
        let again = b.test(2, t1, t1);
        let t3 = b.test(2, f3, again);
        let root = b.test(1, f1, t3);
        let e = evaluate(&inst, &b.finish(root)).unwrap_err();
        assert!(matches!(e, TreeError::RepeatedTask { ref at, .. } if at == "tree.fail.fail"));

        // Missing leaf: {F2, F4} end in one leaf.
        let mut b = PolicyTree::builder();
        let (f1, f2, f3) = (b.leaf(0), b.leaf(1), b.leaf(2));
        let t3 = b.test(2, f3, f2);
        let root = b.test(1, f1, t3);
        let e = evaluate(&inst, &b.finish(root)).unwrap_err();
        assert!(matches!(e, TreeError::AmbiguousLeaf { .. }), "{e}");

        // Wrong / extra leaf: a leaf naming a fault that does not reach it.
        let mut b = PolicyTree::builder();
        let (f1, f2, f3, f4) = (b.leaf(0), b.leaf(1), b.leaf(2), b.leaf(3));
        let t1 = b.test(0, f2, f4);
        let t3 = b.test(2, f3, t1);
        let root = b.test(1, f2, t3);
        let _ = f1;
        let e = evaluate(&inst, &b.finish(root)).unwrap_err();
        assert!(matches!(e, TreeError::WrongLeaf { .. }), "{e}");
    }

    #[test]
    fn canonical_form_drops_unreachable_vertices() {
        let t = t2_t3_tree();
        // The same tree in an arena with two vertices no path reaches.
        let mut vertices = t.vertices().to_vec();
        vertices.push(Vertex::Leaf { fault: 0 });
        vertices.push(Vertex::Test {
            task: 0,
            pass: 0,
            fail: 1,
        });
        let padded = PolicyTree::from_parts(vertices, t.root());
        assert_eq!(padded.vertices().len(), t.vertices().len() + 2);
        let c = padded.canonical();
        assert_eq!(c.vertices().len(), 7);
        assert_eq!(c, t.canonical());
        assert_eq!(c.root(), 0);
        assert_eq!(
            evaluate(&sample(), &c).unwrap(),
            evaluate(&sample(), &t).unwrap()
        );
    }
}
