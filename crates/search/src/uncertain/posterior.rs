//! The posterior arithmetic the uncertain heuristics share, and their tree.
//!
//! A vertex's state is the joint masses `m_k = P(k, outcomes on the path)`,
//! the tasks on the path and the robot's position. A leaf always names the
//! most probable fault (the lowest index on ties): for a fixed shape of the
//! tree that label is optimal, so the heuristics work on shapes ([`Node`])
//! and label the leaves when the tree is written out.

use diagseq_core::{Instance, PolicyTree, TreeBuilder, VertexId};

/// A tree's shape: leaves carry no label (the most probable fault).
#[derive(Debug, Clone, PartialEq)]
pub enum Node {
    Leaf,
    Test(usize, Box<Node>, Box<Node>),
}

/// The uncertain instance in the layout the heuristics read.
pub struct Model<'a> {
    pub inst: &'a Instance,
    pub n: usize,
    pub k: usize,
    /// `q[i * k + j]` = P(task i fails | fault j).
    q: Vec<f64>,
    /// `h[i * k + j]` = the binary entropy of `q[i * k + j]`, in bits.
    h: Vec<f64>,
    /// The misdiagnosis cost c.
    pub c: f64,
    /// Whether some task class has several tasks (a compiled pose instance).
    classes: bool,
}

/// A vertex's state: the joint masses, the observations (tasks executed,
/// and those of them that failed, as bitsets) and the robot's position.
#[derive(Debug, Clone)]
pub struct State {
    pub m: Vec<f64>,
    pub used: Vec<u64>,
    pub fails: Vec<u64>,
    pub pos: usize,
}

impl State {
    /// Whether task `i` is on the path.
    #[inline]
    pub fn is_used(&self, i: usize) -> bool {
        self.used[i / 64] >> (i % 64) & 1 == 1
    }

    /// The observations and position, as a store key.
    pub fn key(&self) -> (Vec<u64>, usize) {
        let mut k = self.used.clone();
        k.extend_from_slice(&self.fails);
        (k, self.pos)
    }
}

impl<'a> Model<'a> {
    /// The model of `inst`, None when it has no uncertain outcomes.
    pub fn new(inst: &'a Instance) -> Option<Self> {
        let u = inst.uncertain()?;
        let (n, k) = (inst.n_tasks(), inst.n_faults());
        let mut q = vec![0.0; n * k];
        for j in 0..k {
            for i in 0..n {
                q[i * k + j] = u.fail[j * n + i];
            }
        }
        let h = q.iter().map(|&x| crate::epc::binary_entropy(x)).collect();
        Some(Model {
            inst,
            n,
            k,
            q,
            h,
            c: u.misdiagnosis_cost,
            classes: crate::insertion::has_classes(inst),
        })
    }

    /// The root's state: the prior, nothing executed, the robot at home.
    pub fn root(&self) -> State {
        State {
            m: self.inst.probabilities().to_vec(),
            used: vec![0; self.n.div_ceil(64)],
            fails: vec![0; self.n.div_ceil(64)],
            pos: 0,
        }
    }

    /// P(task i fails | fault j) for every j.
    pub fn column(&self, i: usize) -> &[f64] {
        &self.q[i * self.k..(i + 1) * self.k]
    }

    /// The stop-now value (the leaf's return home and misdiagnosis) and the
    /// diagnosed fault.
    pub fn stop(&self, s: &State) -> (f64, usize) {
        let (mut mass, mut best, mut arg) = (0.0, f64::NEG_INFINITY, 0);
        for (j, &x) in s.m.iter().enumerate() {
            mass += x;
            if x > best {
                best = x;
                arg = j;
            }
        }
        let ret = self.inst.return_cost(s.pos);
        (mass * ret + self.c * (mass - best.max(0.0)), arg)
    }

    /// The total mass of a state.
    pub fn mass(s: &State) -> f64 {
        s.m.iter().sum()
    }

    /// Whether task `i` may stand at `s`: not on the path, both outcomes
    /// possible.
    pub fn valid(&self, s: &State, i: usize) -> bool {
        if s.is_used(i) {
            return false;
        }
        let col = self.column(i);
        let (mut f, mut p) = (0.0, 0.0);
        for (j, &mj) in s.m.iter().enumerate() {
            f += mj * col[j];
            p += mj * (1.0 - col[j]);
        }
        f > 0.0 && p > 0.0
    }

    /// The state after task `i` with outcome `fails`.
    pub fn child(&self, s: &State, i: usize, fails: bool) -> State {
        let col = self.column(i);
        let m =
            s.m.iter()
                .zip(col)
                .map(|(&mj, &q)| if fails { mj * q } else { mj * (1.0 - q) })
                .collect();
        // A task runs at most once on a path (SPEC 7.5): running one pose of
        // a user task (a (task, pose) pair of a compiled instance, SPEC 7.1)
        // uses every pose of it.
        let mut used = s.used.clone();
        let class = self.inst.task_class(i);
        for j in 0..self.n {
            if j == i || (self.classes && self.inst.task_class(j) == class) {
                used[j / 64] |= 1 << (j % 64);
            }
        }
        let mut f = s.fails.clone();
        if fails {
            f[i / 64] |= 1 << (i % 64);
        }
        State {
            m,
            used,
            fails: f,
            pos: self.inst.after(s.pos, i),
        }
    }

    /// The number of faults with positive mass.
    pub fn live(s: &State) -> usize {
        s.m.iter().filter(|&&x| x > 0.0).count()
    }

    /// The information task `i` gives about the fault at `s`, in bits: the
    /// mutual information H(outcome) - E_k[H(outcome | k)]; None when the
    /// task may not stand at `s` (on the path, or an outcome impossible).
    pub fn information_gain(&self, s: &State, i: usize) -> Option<f64> {
        if s.is_used(i) {
            return None;
        }
        let col = self.column(i);
        let h = &self.h[i * self.k..(i + 1) * self.k];
        let (mut pf, mut pp, mut cond) = (0.0, 0.0, 0.0);
        for (j, &mj) in s.m.iter().enumerate() {
            if mj > 0.0 {
                pf += mj * col[j];
                pp += mj * (1.0 - col[j]);
                cond += mj * h[j];
            }
        }
        if !(pf > 0.0 && pp > 0.0) {
            return None;
        }
        let mass = pf + pp;
        let (q, cond) = (pf / mass, cond / mass);
        Some((crate::epc::binary_entropy(q.clamp(0.0, 1.0)) - cond).max(0.0))
    }

    /// The objective of the subtree `node` at `s` (infinite when a task
    /// may not stand where it is).
    pub fn value(&self, node: &Node, s: &State) -> f64 {
        match node {
            Node::Leaf => self.stop(s).0,
            Node::Test(i, p, f) => {
                if !self.valid(s, *i) {
                    return f64::INFINITY;
                }
                let base = Self::mass(s) * self.inst.cost(s.pos, *i);
                base + self.value(p, &self.child(s, *i, false))
                    + self.value(f, &self.child(s, *i, true))
            }
        }
    }

    /// The policy tree of a shape, each leaf naming its most probable fault.
    pub fn to_tree(&self, node: &Node) -> PolicyTree {
        let mut b = PolicyTree::builder();
        let root = self.build(node, &self.root(), &mut b);
        b.finish(root)
    }

    fn build(&self, node: &Node, s: &State, b: &mut TreeBuilder) -> VertexId {
        match node {
            Node::Leaf => b.leaf(self.stop(s).1),
            Node::Test(i, p, f) => {
                let pv = self.build(p, &self.child(s, *i, false), b);
                let fv = self.build(f, &self.child(s, *i, true), b);
                b.test(*i, pv, fv)
            }
        }
    }

    /// A copy of `node` valid at `s`, where task `known.0` was just seen
    /// with outcome `known.1` (true: failed): a vertex with that task is
    /// replaced by its child for the known outcome, a vertex with an
    /// impossible outcome by its possible child.
    pub fn restrict(&self, node: &Node, s: &State, known: (usize, bool)) -> Node {
        match node {
            Node::Leaf => Node::Leaf,
            Node::Test(i, p, f) => {
                if *i == known.0 {
                    return self.restrict(if known.1 { f } else { p }, s, known);
                }
                if !self.valid(s, *i) {
                    let col = self.column(*i);
                    let fail_mass: f64 = s.m.iter().zip(col).map(|(m, q)| m * q).sum();
                    return self.restrict(if fail_mass > 0.0 { f } else { p }, s, known);
                }
                Node::Test(
                    *i,
                    Box::new(self.restrict(p, &self.child(s, *i, false), known)),
                    Box::new(self.restrict(f, &self.child(s, *i, true), known)),
                )
            }
        }
    }

    /// The value of [`Model::restrict`]'s copy, without building it.
    pub fn restricted_value(&self, node: &Node, s: &State, known: (usize, bool)) -> f64 {
        match node {
            Node::Leaf => self.stop(s).0,
            Node::Test(i, p, f) => {
                if *i == known.0 {
                    return self.restricted_value(if known.1 { f } else { p }, s, known);
                }
                if !self.valid(s, *i) {
                    let col = self.column(*i);
                    let fail_mass: f64 = s.m.iter().zip(col).map(|(m, q)| m * q).sum();
                    return self.restricted_value(if fail_mass > 0.0 { f } else { p }, s, known);
                }
                let base = Self::mass(s) * self.inst.cost(s.pos, *i);
                base + self.restricted_value(p, &self.child(s, *i, false), known)
                    + self.restricted_value(f, &self.child(s, *i, true), known)
            }
        }
    }
}

/// The number of task vertices of a shape.
pub fn tests(node: &Node) -> usize {
    match node {
        Node::Leaf => 0,
        Node::Test(_, p, f) => 1 + tests(p) + tests(f),
    }
}
