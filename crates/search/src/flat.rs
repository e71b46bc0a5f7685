//! A policy tree flattened in pre-order with each vertex's ambiguity set as
//! plain `u64` words, for pricing insertion neighbours without allocating.
//!
//! [`Flat::dup_cost`] is [`crate::insertion::restricted_cost`] computed on
//! these words, with the same floating-point operations in the same order
//! (so the same bits), and two shortcuts that change no value:
//! - the faults of F(w) that reach w in a restricted copy are exactly
//!   `F(w) ∩ side` (a skipped vertex sends all of them the same way), so no
//!   set is carried down the walk;
//! - when `F(w) ∩ side = F(w)`, the copy of w's subtree is w's subtree, so
//!   its cost is the stored one (re-priced at the top for a new parent).

use diagseq_core::{FaultSet, Instance, PolicyTree, Vertex, VertexId};

/// A vertex of a [`Flat`] tree; children are pre-order indices.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Node {
    Leaf(usize),
    Test {
        task: usize,
        pass: usize,
        fail: usize,
    },
}

/// The fail sets of an instance as words: `fail[i * w..(i + 1) * w]`.
pub struct FailWords {
    pub w: usize,
    pub fail: Vec<u64>,
}

impl FailWords {
    /// The fail set of every task of `inst`.
    pub fn new(inst: &Instance) -> FailWords {
        let w = inst.n_faults().div_ceil(64).max(1);
        let mut fail = Vec::with_capacity(w * inst.n_tasks());
        for i in 0..inst.n_tasks() {
            let f = inst.fail_set(i);
            fail.extend((0..w).map(|j| f.word(j)));
        }
        FailWords { w, fail }
    }

    /// The words of task `i`'s fail set.
    #[inline]
    pub fn of(&self, i: usize) -> &[u64] {
        &self.fail[i * self.w..(i + 1) * self.w]
    }

    /// Whether task `i` splits `set`: some member passes it and some fails.
    #[inline]
    pub fn splits(&self, i: usize, set: &FaultSet) -> bool {
        let (mut any_pass, mut any_fail) = (false, false);
        for (j, &fj) in self.of(i).iter().enumerate() {
            let s = set.word(j);
            any_pass |= s & !fj != 0;
            any_fail |= s & fj != 0;
        }
        any_pass && any_fail
    }
}

/// The sum of the priors of the members of `words`, in index order (the
/// same sum as [`Instance::probability`]).
#[inline]
pub fn mass_of(p: &[f64], words: impl Iterator<Item = u64>) -> f64 {
    words
        .enumerate()
        .flat_map(|(j, mut b)| {
            std::iter::from_fn(move || {
                (b != 0).then(|| {
                    let t = b.trailing_zeros() as usize;
                    b &= b - 1;
                    j * 64 + t
                })
            })
        })
        .map(|k| p[k])
        .sum()
}

/// Memoised restricted-copy costs, by pre-order vertex: entry `2 i + side`
/// of vertex v is (parent position, cost), `u32::MAX` when unknown. The
/// owner keeps it in step with the tree (see [`crate::climb`]).
#[derive(Debug, Default)]
pub struct DupMemo(pub Vec<Vec<(u32, f64)>>);

/// A tree in pre-order (pass before fail) with per-vertex data.
pub struct Flat {
    pub w: usize,
    /// The vertex's id in the [`PolicyTree`].
    pub id: Vec<VertexId>,
    pub node: Vec<Node>,
    /// F(v) of vertex `v`: `sets[v * w..(v + 1) * w]`.
    pub sets: Vec<u64>,
    /// P(F(v)).
    pub mass: Vec<f64>,
    /// v's subtree contribution to the expected duration.
    pub cost: Vec<f64>,
    /// Position of the parent's task (0 = home for the root).
    pub parent_pos: Vec<usize>,
    /// Index of the parent vertex (`usize::MAX` for the root).
    pub up: Vec<usize>,
    /// Number of vertices in v's subtree, v included.
    pub size: Vec<usize>,
}

impl Flat {
    /// Flattens a valid tree of `inst`.
    pub fn new(inst: &Instance, fw: &FailWords, tree: &PolicyTree) -> Flat {
        let n = tree.vertices().len();
        let mut f = Flat {
            w: fw.w,
            id: Vec::with_capacity(n),
            node: Vec::with_capacity(n),
            sets: Vec::with_capacity(n * fw.w),
            mass: Vec::with_capacity(n),
            cost: Vec::with_capacity(n),
            parent_pos: Vec::with_capacity(n),
            up: Vec::with_capacity(n),
            size: Vec::with_capacity(n),
        };
        f.fill(inst, fw, tree);
        f
    }

    /// Makes this the flattening of `tree` ([`Flat::new`]), reusing the
    /// buffers.
    pub fn refill(&mut self, inst: &Instance, fw: &FailWords, tree: &PolicyTree) {
        self.w = fw.w;
        self.id.clear();
        self.node.clear();
        self.sets.clear();
        self.mass.clear();
        self.cost.clear();
        self.parent_pos.clear();
        self.up.clear();
        self.size.clear();
        self.fill(inst, fw, tree);
    }

    fn fill(&mut self, inst: &Instance, fw: &FailWords, tree: &PolicyTree) {
        let all = inst.all_faults();
        self.sets.extend((0..fw.w).map(|j| all.word(j)));
        self.go(inst, fw, tree, tree.root(), 0, usize::MAX);
    }

    /// Flattens the subtree at `id`, whose set the caller has pushed onto
    /// `sets` already (so that no set is allocated on the way down).
    fn go(
        &mut self,
        inst: &Instance,
        fw: &FailWords,
        tree: &PolicyTree,
        id: VertexId,
        parent: usize,
        up: usize,
    ) -> f64 {
        let me = self.id.len();
        let p = inst.probabilities();
        self.id.push(id);
        self.node.push(Node::Leaf(usize::MAX));
        self.mass.push(mass_of(p, self.set(me).iter().copied()));
        self.cost.push(0.0);
        self.parent_pos.push(parent);
        self.up.push(up);
        self.size.push(1);
        let cost = match tree.get(id) {
            Some(&Vertex::Test { task, pass, fail }) => {
                let q = inst.after(parent, task);
                let pi = self.id.len();
                self.push_child_set(fw, me, task, false);
                let cp = self.go(inst, fw, tree, pass, q, me);
                let fi = self.id.len();
                self.push_child_set(fw, me, task, true);
                let cf = self.go(inst, fw, tree, fail, q, me);
                self.node[me] = Node::Test {
                    task,
                    pass: pi,
                    fail: fi,
                };
                self.mass[me] * inst.cost(parent, task) + cp + cf
            }
            Some(&Vertex::Leaf { fault }) => {
                self.node[me] = Node::Leaf(fault);
                if parent != 0 {
                    p[fault] * inst.return_cost(parent)
                } else {
                    0.0
                }
            }
            None => f64::INFINITY,
        };
        self.cost[me] = cost;
        self.size[me] = self.id.len() - me;
        cost
    }

    /// Pushes the set of vertex `v`'s pass (or fail) child under `task`.
    #[inline]
    fn push_child_set(&mut self, fw: &FailWords, v: usize, task: usize, fail: bool) {
        let flip = if fail { 0 } else { u64::MAX };
        for j in 0..self.w {
            let word = self.sets[v * self.w + j] & (fw.of(task)[j] ^ flip);
            self.sets.push(word);
        }
    }

    /// The number of vertices.
    pub fn len(&self) -> usize {
        self.id.len()
    }

    /// Whether the tree has no vertex (never, for a valid tree).
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    /// F(v) as words.
    #[inline]
    pub fn set(&self, v: usize) -> &[u64] {
        &self.sets[v * self.w..(v + 1) * self.w]
    }

    /// F(v) as a [`FaultSet`] of `inst`.
    pub fn fault_set(&self, inst: &Instance, v: usize) -> FaultSet {
        FaultSet::from_words(inst.n_faults(), self.set(v))
    }

    /// Whether task `i` splits F(v).
    #[inline]
    pub fn splits(&self, fw: &FailWords, v: usize, i: usize) -> bool {
        let (mut pass, mut fail) = (false, false);
        for (a, b) in self.set(v).iter().zip(fw.of(i)) {
            pass |= a & !b != 0;
            fail |= a & b != 0;
        }
        pass && fail
    }

    /// The tasks on the path from the root to v (v's own task excluded).
    pub fn path(&self, n_tasks: usize, v: usize) -> Vec<bool> {
        let mut on = Vec::new();
        self.path_into(n_tasks, v, &mut on);
        on
    }

    /// [`Flat::path`] into `on` (its buffer reused).
    pub fn path_into(&self, n_tasks: usize, v: usize, on: &mut Vec<bool>) {
        on.clear();
        on.resize(n_tasks, false);
        let mut u = self.up[v];
        while u != usize::MAX {
            if let Node::Test { task, .. } = self.node[u] {
                on[task] = true;
            }
            u = self.up[u];
        }
    }

    /// v's subtree contribution when its parent is at position `parent`
    /// instead of `parent_pos[v]`: the stored cost when the position is the
    /// same; otherwise v's move is re-priced, and so are its children where
    /// they start from another position (only below a stationary task: a
    /// robotic task's children start at its own position whatever the
    /// parent's).
    pub fn cost_from(&self, inst: &Instance, v: usize, parent: usize) -> f64 {
        if parent == self.parent_pos[v] {
            return self.cost[v];
        }
        match self.node[v] {
            Node::Leaf(fault) => inst.probabilities()[fault] * inst.return_cost(parent),
            Node::Test { task, pass, fail } => {
                let q = inst.after(parent, task);
                self.mass[v] * inst.cost(parent, task)
                    + self.cost_from(inst, pass, q)
                    + self.cost_from(inst, fail, q)
            }
        }
    }

    /// The cost of v's subtree restricted to `F(v) ∩ side`, where side is
    /// the faults that fail task `i` (`fail_side`) or pass it, below position
    /// `parent`: [`crate::insertion::restricted_cost`] on these words. The
    /// result of every internal vertex's walk is kept in `memo` (it depends
    /// only on the vertex's subtree, `i`, the side and `parent`).
    #[allow(clippy::too_many_arguments)]
    pub fn dup_cost(
        &self,
        inst: &Instance,
        fw: &FailWords,
        memo: &mut DupMemo,
        v: usize,
        i: usize,
        fail_side: bool,
        parent: usize,
    ) -> f64 {
        let slot = 2 * i + fail_side as usize;
        let internal = matches!(self.node[v], Node::Test { .. });
        if internal {
            if let Some(&(p, value)) = memo.0[v].get(slot) {
                if p == parent as u32 {
                    return value;
                }
            }
        }
        let value = self.dup_walk(inst, fw, memo, v, i, fail_side, parent);
        if internal {
            let m = &mut memo.0[v];
            if m.is_empty() {
                m.resize(2 * inst.n_tasks(), (u32::MAX, 0.0));
            }
            m[slot] = (parent as u32, value);
        }
        value
    }

    #[allow(clippy::too_many_arguments)]
    fn dup_walk(
        &self,
        inst: &Instance,
        fw: &FailWords,
        memo: &mut DupMemo,
        mut v: usize,
        i: usize,
        fail_side: bool,
        parent: usize,
    ) -> f64 {
        let fi = fw.of(i);
        // side = fail_i (fail_side) or its complement: fi ^ flip.
        let flip = if fail_side { 0 } else { u64::MAX };
        loop {
            match self.node[v] {
                Node::Leaf(fault) => {
                    return if parent == 0 {
                        0.0
                    } else {
                        inst.probabilities()[fault] * inst.return_cost(parent)
                    }
                }
                Node::Test { task, pass, fail } => {
                    let ft = fw.of(task);
                    let fv = self.set(v);
                    let (mut has_p, mut has_f, mut out) = (0u64, 0u64, 0u64);
                    for ((&a, &b), &t) in fv.iter().zip(fi).zip(ft) {
                        let s = a & (b ^ flip);
                        has_p |= s & !t;
                        has_f |= s & t;
                        out |= a & !(b ^ flip);
                    }
                    let (has_p, has_f, whole) = (has_p != 0, has_f != 0, out == 0);
                    if !has_p {
                        v = fail;
                    } else if !has_f {
                        v = pass;
                    } else if whole {
                        return self.cost_from(inst, v, parent);
                    } else {
                        let m = mass_of(
                            inst.probabilities(),
                            fv.iter().zip(fi).map(|(a, b)| a & (b ^ flip)),
                        );
                        let q = inst.after(parent, task);
                        return m * inst.cost(parent, task)
                            + self.dup_cost(inst, fw, memo, pass, i, fail_side, q)
                            + self.dup_cost(inst, fw, memo, fail, i, fail_side, q);
                    }
                }
            }
        }
    }
}
