//! The state-graph (AND/OR) formulation, beyond the paper.
//!
//! A state is a reachable (ambiguity set F with |F| >= 2, robot position j).
//! One binary `z[F,j,i]` per state and task i splitting F: "at state (F, j)
//! execute i". Flow conservation: the root's arcs sum to 1; every other
//! state's outgoing arcs sum to the chosen arcs that lead into it (an arc
//! (F, j, i) leads into (F_pass, q) and (F_fail, q), q the position after i,
//! each when not a single fault). An arc costs `P(F) t[j][i]` plus
//! `p_k t[q][0]` for each child that is a single fault k. A feasible 0/1
//! flow is exactly a policy tree, and the objective is its expected
//! duration.
//!
//! Moves are priced through the instance's position API (`cost`, `after`,
//! `return_cost`): on an instance compiled from poses a position is a pose
//! (each (task, pose) pair is a task, SPEC 7.1), and a stationary task costs
//! its duration and leaves the position unchanged (SPEC 7.2), so the states
//! are (F, position) and the model is exact for both extensions.
//!
//! Why it is so much tighter than the scenario model: its LP relaxation is
//! the LP of the dynamic program's recursion — a fractional flow is a
//! mixture of trees over the *same* states — whereas the scenario model links
//! positions through big-M style products (`y >= x + x - 1`) whose relaxation
//! lets every scenario pay only a fraction of its moves.
//!
//! HiGHS runs it without presolve: on generated 10x10 instances with two
//! poses per task its MIP presolve took 0.2-6 s (median 4.4 s) for a model
//! of 2,500-6,500 columns that it shrank by 2-3 %, and the root LP, usually
//! integral, took 0.1 s; without presolve the median solve was 0.1 s, and
//! 12x16 (three poses) and 15x20 were 1.5-3 times faster too (see
//! results/bench/milp-sg-poses.txt).

use crate::{Built, MilpError};
use diagseq_core::{FaultSet, Instance, PolicyTree, TreeBuilder, Vertex, VertexId};
use good_lp::solvers::highs::highs;
use good_lp::{variable, Expression, ProblemVariables, SolverModel, Variable};
use std::collections::HashMap;

struct Arc {
    task: usize,
    cost: f64,
    /// Child states (non-singleton children).
    children: Vec<usize>,
}

pub struct StateGraph {
    /// (set, last position) per state; state 0 is the root.
    states: Vec<(FaultSet, usize)>,
    /// Arcs of each state.
    arcs: Vec<Vec<usize>>,
    all_arcs: Vec<Arc>,
    index: HashMap<(FaultSet, usize), usize>,
}

/// States expanded between two questions whether to stop counting.
const STOP_EVERY: usize = 256;

impl StateGraph {
    /// The graph of `inst`'s states, refused past `cap` states; None when
    /// `stop` (asked every 256 states) says so: the deadline or
    /// an interrupt came while it was being counted.
    pub fn new(
        inst: &Instance,
        cap: usize,
        stop: &dyn Fn() -> bool,
    ) -> Result<Option<Self>, MilpError> {
        let mut g = StateGraph {
            states: Vec::new(),
            arcs: Vec::new(),
            all_arcs: Vec::new(),
            index: HashMap::new(),
        };
        let root = (inst.all_faults(), 0usize);
        g.index.insert(root.clone(), 0);
        g.states.push(root);
        let mut next = 0;
        while next < g.states.len() {
            if next % STOP_EVERY == 0 && stop() {
                // Freed on a thread of its own: millions of sets took about
                // a second to free, past the limit.
                // Should no thread start, it is freed here instead.
                let _ = std::thread::Builder::new().spawn(move || drop(g));
                return Ok(None);
            }
            let (set, j) = g.states[next].clone();
            let mass = inst.probability(&set);
            let mut mine = Vec::new();
            for i in 0..inst.n_tasks() {
                if !inst.splits(&set, i) {
                    continue;
                }
                let (ps, fs) = inst.split(&set, i);
                let q = inst.after(j, i);
                let mut cost = mass * inst.cost(j, i);
                let mut children = Vec::new();
                for c in [ps, fs] {
                    if c.len() == 1 {
                        cost += inst.probabilities()[c.first().unwrap_or(0)] * inst.return_cost(q);
                    } else {
                        let key = (c, q);
                        let id = match g.index.get(&key) {
                            Some(&id) => id,
                            None => {
                                if g.states.len() >= cap {
                                    return Err(MilpError::StateCap { cap });
                                }
                                let id = g.states.len();
                                g.index.insert(key.clone(), id);
                                g.states.push(key);
                                id
                            }
                        };
                        children.push(id);
                    }
                }
                mine.push(g.all_arcs.len());
                g.all_arcs.push(Arc {
                    task: i,
                    cost,
                    children,
                });
            }
            g.arcs.push(mine);
            next += 1;
        }
        Ok(Some(g))
    }

    /// The number of states and arcs.
    pub fn size(&self) -> (usize, usize) {
        (self.states.len(), self.all_arcs.len())
    }

    /// Columns (arcs), rows (states) and nonzeros (each arc leaves one
    /// state and enters its children) of the model.
    pub fn model_size(&self) -> crate::ModelSize {
        let children: usize = self.all_arcs.iter().map(|a| a.children.len()).sum();
        crate::ModelSize {
            columns: self.all_arcs.len() as u64,
            rows: self.states.len() as u64,
            nonzeros: (self.all_arcs.len() + children) as u64,
        }
    }

    /// Builds the model (with `start` as a full MIP start); None when `stop`
    /// says so before the flow constraints.
    pub(crate) fn build(
        &self,
        inst: &Instance,
        start: Option<&PolicyTree>,
        stop: &dyn Fn() -> bool,
    ) -> Option<Built> {
        let mut vars = ProblemVariables::new();
        let z: Vec<Variable> = (0..self.all_arcs.len())
            .map(|_| vars.add(variable().binary()))
            .collect();
        let mut obj = Expression::with_capacity(z.len());
        for (a, arc) in self.all_arcs.iter().enumerate() {
            obj.add_mul(arc.cost, z[a]);
        }
        let mut problem = vars.minimise(obj).using(highs);
        let mut inflow: Vec<Expression> = vec![Expression::default(); self.states.len()];
        for (a, arc) in self.all_arcs.iter().enumerate() {
            for &c in &arc.children {
                inflow[c].add_mul(1.0, z[a]);
            }
        }
        if stop() {
            return None;
        }
        for (s, arcs) in self.arcs.iter().enumerate() {
            let out: Expression = arcs.iter().map(|&a| z[a]).sum();
            if s == 0 {
                problem.add_constraint(out.eq(1.0));
            } else {
                problem.add_constraint(out.eq(std::mem::take(&mut inflow[s])));
            }
        }
        let start = start.and_then(|t| self.encode(inst, t));
        Some(Built {
            problem,
            start,
            costs: self.all_arcs.iter().map(|a| a.cost).collect(),
            n_cols: self.all_arcs.len(),
            n_rows: self.states.len(),
            // See the module docs: presolve costs seconds and removes
            // almost nothing here.
            presolve: false,
        })
    }

    /// The arcs a tree uses (None when it leaves the enumerated graph).
    pub(crate) fn encode(&self, inst: &Instance, tree: &PolicyTree) -> Option<Vec<f64>> {
        let mut s = vec![0.0; self.all_arcs.len()];
        let mut stack = vec![(tree.root(), inst.all_faults(), 0usize)];
        while let Some((id, set, j)) = stack.pop() {
            if let Some(&Vertex::Test { task, pass, fail }) = tree.get(id) {
                let state = *self.index.get(&(set.clone(), j))?;
                let arc = *self.arcs[state]
                    .iter()
                    .find(|&&a| self.all_arcs[a].task == task)?;
                s[arc] = 1.0;
                let (ps, fs) = inst.split(&set, task);
                let q = inst.after(j, task);
                stack.push((pass, ps, q));
                stack.push((fail, fs, q));
            }
        }
        Some(s)
    }

    pub(crate) fn extract(&self, inst: &Instance, cols: &[f64]) -> Result<PolicyTree, MilpError> {
        fn go(
            g: &StateGraph,
            inst: &Instance,
            cols: &[f64],
            set: FaultSet,
            j: usize,
            b: &mut TreeBuilder,
        ) -> Result<VertexId, MilpError> {
            if set.len() == 1 {
                return Ok(b.leaf(set.first().unwrap_or(0)));
            }
            let state = *g.index.get(&(set.clone(), j)).ok_or_else(|| {
                MilpError::Extraction("a state of the tree is not in the graph".into())
            })?;
            let arc = g.arcs[state]
                .iter()
                .copied()
                .find(|&a| cols[a] > 0.5)
                .ok_or_else(|| {
                    MilpError::Extraction(format!(
                        "no arc chosen at faults {:?}",
                        inst.fault_names(&set)
                    ))
                })?;
            let task = g.all_arcs[arc].task;
            let (ps, fs) = inst.split(&set, task);
            let q = inst.after(j, task);
            let p = go(g, inst, cols, ps, q, b)?;
            let f = go(g, inst, cols, fs, q, b)?;
            Ok(b.test(task, p, f))
        }
        let mut b = PolicyTree::builder();
        let root = go(self, inst, cols, inst.all_faults(), 0, &mut b)?;
        Ok(b.finish(root))
    }
}
