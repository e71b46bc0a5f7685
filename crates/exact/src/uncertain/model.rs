//! The uncertain model as the search sees it: fail probabilities by task,
//! joint masses of a state, the stop-now value and the admissible bounds.
//!
//! # The bounds (why they are admissible)
//!
//! A state s has joint masses `m_k = P(k, observations)`, total M, and the
//! robot at position `pos`. Its value is V(s) = min(stop(s), Vc(s)) with
//! `stop(s) = M ret(pos) + c (M - max_k m_k)` (the leaf naming the most
//! probable fault) and Vc the best tree that executes a task first.
//!
//! - **Move bound.** A tree that executes task i first pays `M cost(pos, i)`
//!   and, on every path, at least the return home from where i leaves the
//!   robot: with the triangle inequality any later moves and the return cost
//!   at least the direct return (a stationary task costs >= 0 and does not
//!   move the robot). So `Vc >= min_i M (cost(pos, i) + ret(after(pos, i)))`
//!   over the candidates i. Without the triangle inequality the return term
//!   is dropped (the bound stays valid, only weaker).
//! - **Class bound** (the `huffman_bound` switch). Two faults with equal
//!   fail probabilities on every task not yet executed keep their mass ratio
//!   in every state below s: each observation multiplies both by the same
//!   factor. Group the live faults into such classes G. At a leaf at most one
//!   fault is diagnosed, so the leaf's misdiagnosed mass is at least
//!   `sum_G (m_G(leaf) - max_{k in G} m_k(leaf))`, and `m_k(leaf) = m_k(s)
//!   f_G(leaf)` with `f_G(leaf)` = P(the leaf's outcomes | k) the same for
//!   all k of G. Summed over the leaves `f_G` sums to 1 (each fault reaches
//!   some leaf with probability 1), so every tree below s misdiagnoses at
//!   least `c sum_G (m_G(s) - max_G m_k(s))`: added to the move bound.
//! - **Child bound** (for the order of the candidates and their pruning):
//!   candidate i costs `M cost(pos, i) + V(s pass) + V(s fail)` and each
//!   child's V is at least `min(stop(child), M_child (cheapest move from the
//!   child's position + its return))`.
//!
//! A task whose outcome leaves the posterior unchanged (every live fault
//! has the same fail probability for it) is never useful under the
//! triangle inequality: its children are the parent's state scaled, with
//! one task fewer and the robot moved for nothing. Such tasks are skipped
//! (the `terminal` switch) only when the triangle inequality holds.

use diagseq_core::Instance;

/// The uncertain instance in the layout the search reads.
pub(crate) struct Model<'a> {
    pub inst: &'a Instance,
    pub n: usize,
    pub k: usize,
    /// `q[i * k + j]` = P(task i fails | fault j).
    pub q: Vec<f64>,
    pub prior: Vec<f64>,
    /// The misdiagnosis cost c.
    pub c: f64,
    /// Whether the duration matrix satisfies the triangle inequality.
    pub metric: bool,
    /// `class[i]`: the bits of every task of task i's class (the (task,
    /// pose) pairs of one user task, SPEC 7.1): running one uses them all,
    /// since a task runs at most once on a path (SPEC 7.5).
    pub class: Vec<u64>,
}

/// What one candidate task does to a state: the two children's masses and
/// stop values, without building them.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Split {
    pub pass_mass: f64,
    pub fail_mass: f64,
    pub pass_max: f64,
    pub fail_max: f64,
    /// Whether the posterior changes (some live faults differ on the task).
    pub informative: bool,
}

impl<'a> Model<'a> {
    /// The model of `inst`, or None when it has no uncertain outcomes.
    pub fn new(inst: &'a Instance) -> Option<Self> {
        let u = inst.uncertain()?;
        let (n, k) = (inst.n_tasks(), inst.n_faults());
        let q = u.fail_by_task(n, k);
        Some(Model {
            inst,
            n,
            k,
            q,
            prior: inst.probabilities().to_vec(),
            c: u.misdiagnosis_cost,
            metric: inst.triangle_violations().is_empty(),
            class: (0..n)
                .map(|i| {
                    (0..n.min(64))
                        .filter(|&j| inst.task_class(j) == inst.task_class(i))
                        .fold(0u64, |acc, j| acc | 1 << j)
                })
                .collect(),
        })
    }

    /// The used-task mask after running task `i` (its whole class).
    #[inline]
    pub fn use_task(&self, used: u64, i: usize) -> u64 {
        used | self.class[i]
    }

    /// P(task i fails | fault j) for every j.
    #[inline]
    pub fn column(&self, i: usize) -> &[f64] {
        &self.q[i * self.k..(i + 1) * self.k]
    }

    /// The stop-now value of masses `m` at `pos`, and the diagnosed fault
    /// (the most probable, the lowest index on ties).
    pub fn stop(&self, m: &[f64], pos: usize) -> (f64, usize) {
        let (mass, best, arg) = mass_max(m);
        (
            mass * self.inst.return_cost(pos) + self.c * (mass - best),
            arg,
        )
    }

    /// How task `i` splits the state with masses `m`.
    pub fn split(&self, m: &[f64], i: usize) -> Split {
        let col = self.column(i);
        let mut s = Split {
            pass_mass: 0.0,
            fail_mass: 0.0,
            pass_max: 0.0,
            fail_max: 0.0,
            informative: false,
        };
        let mut first: Option<f64> = None;
        for (j, &mj) in m.iter().enumerate() {
            if mj <= 0.0 {
                continue;
            }
            let f = mj * col[j];
            let p = mj * (1.0 - col[j]);
            s.fail_mass += f;
            s.pass_mass += p;
            s.fail_max = s.fail_max.max(f);
            s.pass_max = s.pass_max.max(p);
            match first {
                None => first = Some(col[j]),
                Some(q0) if q0 != col[j] => s.informative = true,
                _ => {}
            }
        }
        s
    }

    /// The masses after observing `fails` (true: the task failed) for task i.
    pub fn child(&self, m: &[f64], i: usize, fails: bool, out: &mut Vec<f64>) {
        let col = self.column(i);
        out.clear();
        out.extend(m.iter().zip(col).map(|(&mj, &q)| {
            if mj <= 0.0 {
                0.0
            } else if fails {
                mj * q
            } else {
                mj * (1.0 - q)
            }
        }));
    }

    /// The cheapest first move from `pos` over the unused tasks (`used`
    /// excluded), with the return from where it leaves the robot when the
    /// triangle inequality holds (the move bound of the module docs).
    pub fn cheapest_move(&self, pos: usize, used: u64) -> f64 {
        let mut best = f64::INFINITY;
        for i in 0..self.n {
            if used & (1 << i) != 0 {
                continue;
            }
            let mut v = self.inst.cost(pos, i);
            if self.metric {
                v += self.inst.return_cost(self.inst.after(pos, i));
            }
            best = best.min(v);
        }
        best
    }

    /// The move bound of one first task i from `pos`.
    pub fn move_of(&self, pos: usize, i: usize) -> f64 {
        let mut v = self.inst.cost(pos, i);
        if self.metric {
            v += self.inst.return_cost(self.inst.after(pos, i));
        }
        v
    }

    /// The class bound of the module docs: the misdiagnosed mass no tree
    /// below the state can avoid (faults equal on every unused task).
    pub fn class_bound(&self, m: &[f64], used: u64) -> f64 {
        let live: Vec<usize> = (0..self.k).filter(|&j| m[j] > 0.0).collect();
        let mut done = vec![false; live.len()];
        let mut total = 0.0;
        for a in 0..live.len() {
            if done[a] {
                continue;
            }
            let (mut mass, mut best) = (m[live[a]], m[live[a]]);
            for b in a + 1..live.len() {
                if !done[b] && self.equal_on_unused(live[a], live[b], used) {
                    done[b] = true;
                    mass += m[live[b]];
                    best = best.max(m[live[b]]);
                }
            }
            total += mass - best;
        }
        self.c * total
    }

    fn equal_on_unused(&self, a: usize, b: usize, used: u64) -> bool {
        (0..self.n)
            .all(|i| used & (1 << i) != 0 || self.q[i * self.k + a] == self.q[i * self.k + b])
    }
}

/// The total of `m`, its largest entry and that entry's index (lowest on ties).
pub(crate) fn mass_max(m: &[f64]) -> (f64, f64, usize) {
    let (mut mass, mut best, mut arg) = (0.0, f64::NEG_INFINITY, 0);
    for (j, &x) in m.iter().enumerate() {
        mass += x;
        if x > best {
            best = x;
            arg = j;
        }
    }
    (mass, best.max(0.0), arg)
}

/// The number of faults with positive mass.
pub(crate) fn live(m: &[f64]) -> usize {
    m.iter().filter(|&&x| x > 0.0).count()
}
