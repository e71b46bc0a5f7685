//! The posterior arithmetic the uncertain heuristics share, and their tree.
//!
//! A vertex's state is the joint masses `m_k = P(k, outcomes on the path)`,
//! the tasks on the path and the robot's position. A leaf always names the
//! most probable fault (the lowest index on ties): for a fixed shape of the
//! tree that label is optimal, so the heuristics work on shapes ([`Node`])
//! and label the leaves when the tree is written out.
//!
//! The masses are stored sparsely: only the faults with a positive mass, in
//! ascending order. Every sum runs over the faults in ascending order, as a
//! dense sum would (a zero term changes no sum of non-negative terms), so
//! the values are those of the dense arithmetic to the last bit.

use diagseq_core::{Instance, PolicyTree, TreeBuilder, VertexId};

/// A tree's shape: leaves carry no label (the most probable fault).
#[derive(Debug, Clone, PartialEq)]
pub enum Node {
    Leaf,
    Test(usize, Box<Node>, Box<Node>),
}

/// A fault with a positive joint mass: (fault index, mass).
pub type Live = (u32, f64);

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
    /// Fault-major copies for [`Model::splits`]: `qf[j * n + i]` = P(task
    /// i fails | fault j), `pf` = 1 - that, `hf` its binary entropy.
    qf: Vec<f64>,
    pf: Vec<f64>,
    hf: Vec<f64>,
    /// `costs[pos * n + i]` = cost(pos, i); `reach` the same plus the
    /// return home from after(pos, i) (the move bound of EPC's stop rule).
    costs: Vec<f64>,
    reach: Vec<f64>,
    /// Words of a task bitset.
    pub(crate) words: usize,
    /// `uses[i * words..]`: the tasks running task i puts on the path (i,
    /// and every other pose of its user task in a compiled pose instance).
    uses: Vec<u64>,
}

/// A vertex's state: the faults of positive joint mass, the observations
/// (tasks executed, and those of them that failed, as bitsets) and the
/// robot's position.
#[derive(Debug, Clone)]
pub struct State {
    /// The faults with a positive joint mass, ascending.
    pub live: Vec<Live>,
    /// The used bitset, the fails bitset, then the position: the store key.
    obs: Vec<u64>,
    /// The robot's position.
    pub pos: usize,
}

impl State {
    /// Whether task `i` is on the path.
    #[inline]
    pub fn is_used(&self, i: usize) -> bool {
        self.obs[i / 64] >> (i % 64) & 1 == 1
    }

    /// The observations and position, as a store key.
    #[inline]
    pub fn key(&self) -> &[u64] {
        &self.obs
    }
}

/// Per task: the mass failing it, the mass passing it, and the
/// mass-weighted entropy of its outcome given the fault ([`Model::splits`]).
#[derive(Debug, Clone, Default)]
pub struct Splits {
    pub fail: Vec<f64>,
    pub pass: Vec<f64>,
    pub cond: Vec<f64>,
}

/// The total mass of `live`, summed in ascending fault order.
#[inline]
pub fn mass_of(live: &[Live]) -> f64 {
    live.iter().fold(0.0, |a, e| a + e.1)
}

impl<'a> Model<'a> {
    /// The model of `inst`, None when it has no uncertain outcomes.
    pub fn new(inst: &'a Instance) -> Option<Self> {
        let u = inst.uncertain()?;
        let (n, k) = (inst.n_tasks(), inst.n_faults());
        let q = u.fail_by_task(n, k);
        let h: Vec<f64> = q.iter().map(|&x| crate::epc::binary_entropy(x)).collect();
        let mut qf = vec![0.0; n * k];
        let mut hf = vec![0.0; n * k];
        for j in 0..k {
            for i in 0..n {
                qf[j * n + i] = q[i * k + j];
                hf[j * n + i] = h[i * k + j];
            }
        }
        let pf = qf.iter().map(|&x| 1.0 - x).collect();
        let words = n.div_ceil(64);
        let classes = crate::insertion::has_classes(inst);
        let mut uses = vec![0u64; n * words];
        for i in 0..n {
            let class = inst.task_class(i);
            for j in 0..n {
                if j == i || (classes && inst.task_class(j) == class) {
                    uses[i * words + j / 64] |= 1 << (j % 64);
                }
            }
        }
        let positions = inst.n_positions();
        let mut costs = Vec::with_capacity(positions * n);
        let mut reach = Vec::with_capacity(positions * n);
        for pos in 0..positions {
            for i in 0..n {
                let cost = inst.cost(pos, i);
                costs.push(cost);
                reach.push(cost + inst.return_cost(inst.after(pos, i)));
            }
        }
        Some(Model {
            inst,
            costs,
            reach,
            n,
            k,
            q,
            h,
            qf,
            pf,
            hf,
            c: u.misdiagnosis_cost,
            words,
            uses,
        })
    }

    /// The root's state: the prior, nothing executed, the robot at home.
    pub fn root(&self) -> State {
        let live = self
            .inst
            .probabilities()
            .iter()
            .enumerate()
            .filter(|(_, &p)| p > 0.0)
            .map(|(j, &p)| (j as u32, p))
            .collect();
        let mut obs = vec![0; 2 * self.words + 1];
        obs[2 * self.words] = 0;
        State { live, obs, pos: 0 }
    }

    /// P(task i fails | fault j) for every j.
    #[inline]
    pub fn column(&self, i: usize) -> &[f64] {
        &self.q[i * self.k..(i + 1) * self.k]
    }

    /// cost(pos, i) for every task i.
    #[inline]
    pub fn costs(&self, pos: usize) -> &[f64] {
        &self.costs[pos * self.n..(pos + 1) * self.n]
    }

    /// cost(pos, i) + return_cost(after(pos, i)) for every task i.
    #[inline]
    pub fn reach(&self, pos: usize) -> &[f64] {
        &self.reach[pos * self.n..(pos + 1) * self.n]
    }

    /// The tasks running task `i` puts on the path, as a bitset.
    #[inline]
    pub(crate) fn uses(&self, i: usize) -> &[u64] {
        &self.uses[i * self.words..(i + 1) * self.words]
    }

    /// The stop-now value of the faults `live` with the robot at `pos` (the
    /// leaf's return home and misdiagnosis) and the diagnosed fault.
    #[inline]
    pub fn stop_at(&self, live: &[Live], pos: usize) -> (f64, usize) {
        let (mut mass, mut best, mut arg) = (0.0, f64::NEG_INFINITY, 0);
        for &(j, x) in live {
            mass += x;
            if x > best {
                best = x;
                arg = j as usize;
            }
        }
        let ret = self.inst.return_cost(pos);
        (mass * ret + self.c * (mass - best.max(0.0)), arg)
    }

    /// The stop-now value (the leaf's return home and misdiagnosis) and the
    /// diagnosed fault.
    #[inline]
    pub fn stop(&self, s: &State) -> (f64, usize) {
        self.stop_at(&s.live, s.pos)
    }

    /// The total mass of a state.
    #[inline]
    pub fn mass(s: &State) -> f64 {
        mass_of(&s.live)
    }

    /// The masses failing and passing task `i` over `live`: the outcomes
    /// are both possible when both are positive.
    #[inline]
    pub fn split(&self, live: &[Live], i: usize) -> (f64, f64) {
        let col = self.column(i);
        let (mut f, mut p) = (0.0, 0.0);
        for &(j, mj) in live {
            let q = col[j as usize];
            f += mj * q;
            p += mj * (1.0 - q);
        }
        (f, p)
    }

    /// [`Model::split`] and the conditional-entropy sum of
    /// [`Model::information_gain`] for every task at once, into `out`
    /// (each task's sums in ascending fault order, as the per-task ones).
    pub fn splits(&self, live: &[Live], out: &mut Splits) {
        let n = self.n;
        for v in [&mut out.fail, &mut out.pass, &mut out.cond] {
            v.clear();
            v.resize(n, 0.0);
        }
        for &(j, mj) in live {
            let row = j as usize * n..(j as usize + 1) * n;
            let (qr, pr, hr) = (&self.qf[row.clone()], &self.pf[row.clone()], &self.hf[row]);
            for (f, q) in out.fail.iter_mut().zip(qr) {
                *f += mj * q;
            }
            for (p, q) in out.pass.iter_mut().zip(pr) {
                *p += mj * q;
            }
            for (c, h) in out.cond.iter_mut().zip(hr) {
                *c += mj * h;
            }
        }
    }

    /// Whether task `i` may stand at `s`: not on the path, both outcomes
    /// possible.
    pub fn valid(&self, s: &State, i: usize) -> bool {
        if s.is_used(i) {
            return false;
        }
        let (f, p) = self.split(&s.live, i);
        f > 0.0 && p > 0.0
    }

    /// Appends to `out` the faults of `live` with a positive mass after
    /// task `i` with outcome `fails`.
    #[inline]
    pub fn push_child(&self, live: &[Live], i: usize, fails: bool, out: &mut Vec<Live>) {
        let col = self.column(i);
        for &(j, mj) in live {
            let q = col[j as usize];
            let x = if fails { mj * q } else { mj * (1.0 - q) };
            if x > 0.0 {
                out.push((j, x));
            }
        }
    }

    /// The key ([`State::key`]) of `child(s, i, fails)`, into `out`.
    pub fn child_key(&self, s: &State, i: usize, fails: bool, out: &mut Vec<u64>) {
        out.clear();
        out.extend_from_slice(&s.obs);
        let w = self.words;
        for (o, u) in out[..w].iter_mut().zip(self.uses(i)) {
            *o |= u;
        }
        if fails {
            out[w + i / 64] |= 1 << (i % 64);
        }
        out[2 * w] = self.inst.after(s.pos, i) as u64;
    }

    /// The stop-now value of `child(s, i, fails)`, without building it.
    pub fn child_stop(&self, s: &State, i: usize, fails: bool) -> f64 {
        let col = self.column(i);
        let (mut mass, mut best) = (0.0, f64::NEG_INFINITY);
        for &(j, mj) in &s.live {
            let q = col[j as usize];
            let x = if fails { mj * q } else { mj * (1.0 - q) };
            if x > 0.0 {
                mass += x;
                best = best.max(x);
            }
        }
        let ret = self.inst.return_cost(self.inst.after(s.pos, i));
        mass * ret + self.c * (mass - best.max(0.0))
    }

    /// The stop-now value of `child(s, i, fails)` when at most one fault is
    /// left there, without building it; None when more are.
    pub fn single_child_stop(&self, s: &State, i: usize, fails: bool) -> Option<f64> {
        let col = self.column(i);
        let mut one: Option<Live> = None;
        for &(j, mj) in &s.live {
            let q = col[j as usize];
            let x = if fails { mj * q } else { mj * (1.0 - q) };
            if x > 0.0 {
                if one.is_some() {
                    return None;
                }
                one = Some((j, x));
            }
        }
        let pos = self.inst.after(s.pos, i);
        Some(match one {
            Some(e) => self.stop_at(&[e], pos).0,
            None => self.stop_at(&[], pos).0,
        })
    }

    /// The state after task `i` with outcome `fails`.
    pub fn child(&self, s: &State, i: usize, fails: bool) -> State {
        let mut live = Vec::with_capacity(s.live.len());
        self.push_child(&s.live, i, fails, &mut live);
        // A task runs at most once on a path (SPEC 7.5): running one pose of
        // a user task (a (task, pose) pair of a compiled instance, SPEC 7.1)
        // uses every pose of it.
        let w = self.words;
        let mut obs = s.obs.clone();
        for (o, u) in obs[..w].iter_mut().zip(self.uses(i)) {
            *o |= u;
        }
        if fails {
            obs[w + i / 64] |= 1 << (i % 64);
        }
        let pos = self.inst.after(s.pos, i);
        obs[2 * w] = pos as u64;
        State { live, obs, pos }
    }

    /// The number of faults with positive mass.
    #[inline]
    pub fn live(s: &State) -> usize {
        s.live.len()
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
        for &(j, mj) in &s.live {
            let j = j as usize;
            pf += mj * col[j];
            pp += mj * (1.0 - col[j]);
            cond += mj * h[j];
        }
        gain_of(pf, pp, cond)
    }

    /// The objective of the subtree `node` at `s` (infinite when a task
    /// may not stand where it is).
    pub fn value(&self, node: &Node, s: &State) -> f64 {
        super::restricted::value(self, node, s)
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
    /// replaced by its child for the known outcome, a vertex that may not
    /// stand (on the path, or an outcome impossible) by its fail child when
    /// failing has a positive mass, else by its pass child.
    pub fn restrict(&self, node: &Node, s: &State, known: (usize, bool)) -> Node {
        match node {
            Node::Leaf => Node::Leaf,
            Node::Test(i, p, f) => {
                if *i == known.0 {
                    return self.restrict(if known.1 { f } else { p }, s, known);
                }
                if !self.valid(s, *i) {
                    let (fail_mass, _) = self.split(&s.live, *i);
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
        super::restricted::restricted_value(self, node, s, known, f64::INFINITY)
    }
}

/// The information gain of a task from its sums ([`Splits`]): None when
/// an outcome is impossible.
#[inline]
pub fn gain_of(pf: f64, pp: f64, cond: f64) -> Option<f64> {
    if !(pf > 0.0 && pp > 0.0) {
        return None;
    }
    let mass = pf + pp;
    let (q, cond) = (pf / mass, cond / mass);
    Some((crate::epc::binary_entropy(q.clamp(0.0, 1.0)) - cond).max(0.0))
}

/// The number of task vertices of a shape.
pub fn tests(node: &Node) -> usize {
    match node {
        Node::Leaf => 0,
        Node::Test(_, p, f) => 1 + tests(p) + tests(f),
    }
}
