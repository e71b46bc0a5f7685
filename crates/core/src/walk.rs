//! Running a policy tree as the cell does: one outcome at a time.
//!
//! A [`Walk`] holds the outcomes observed so far and, from them, the state a
//! controller or an operator needs: the tree vertex reached, the faults still
//! possible with their posterior probabilities, the probability of each
//! outcome of the next task, the planned time elapsed and the expected time
//! remaining. Every recorded outcome pushes a snapshot, so [`Walk::undo`]
//! returns exactly to the state before it.
//!
//! Outcomes usually answer the task the tree asks for. An outcome of another
//! task (a probe the operator ran anyway, or a script's observations in any
//! order) is kept as an *extra* observation: it narrows the faults still
//! possible, and when the tree later asks for that task the walk moves on
//! with the known outcome (a task's outcome never changes). When no fault of
//! the instance explains the observations, the state is a
//! [`Contradiction`] naming each outcome and the faults it rules out, never
//! a made-up diagnosis.
//!
//! Time is the tree's *planned* time: home, then the tree's tasks on the
//! path so far; at a diagnosis the return home is included, so a fault's
//! elapsed time is its duration by [`crate::evaluate`]. Outcomes of tasks
//! off the path add nothing to it.
//!
//! Model extensions are meant to slot in here: a vertex's pose goes into
//! [`NextTask::pose`], a group leaf into [`Diagnosis::faults`], and the
//! uncertain model replaces [`explains`] by a likelihood (the posterior then
//! weighs, rather than filters, the faults).

mod outcomes;
mod table;

pub use outcomes::{diagnosis_key, escape_task_name, outcomes_key, parse_named, Named, Outcomes};
pub use table::{lookup_table, TableRow};

use crate::error::TreeError;
use crate::faultset::FaultSet;
use crate::instance::Instance;
use crate::tree::{evaluate, PolicyTree, Vertex, VertexId};
use thiserror::Error;

/// The binary outcome of a task.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TaskOutcome {
    /// Outcome 0.
    Pass,
    /// Outcome 1.
    Fail,
}

impl TaskOutcome {
    /// Reads `p`, `pass`, `0`, `f`, `fail` or `1` (any case).
    pub fn parse(text: &str) -> Option<TaskOutcome> {
        match text.trim().to_ascii_lowercase().as_str() {
            "p" | "pass" | "0" => Some(TaskOutcome::Pass),
            "f" | "fail" | "1" => Some(TaskOutcome::Fail),
            _ => None,
        }
    }
    /// `"pass"` or `"fail"`.
    pub fn as_str(self) -> &'static str {
        match self {
            TaskOutcome::Pass => "pass",
            TaskOutcome::Fail => "fail",
        }
    }
    /// The outcome a signature character encodes (`true` = fail).
    pub fn from_fails(fails: bool) -> TaskOutcome {
        if fails {
            TaskOutcome::Fail
        } else {
            TaskOutcome::Pass
        }
    }
}

/// One observed outcome of one task (by index).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Observation {
    /// The task's index in [`Instance::tasks`].
    pub task: usize,
    /// What it gave.
    pub outcome: TaskOutcome,
}

/// What is wrong with a walk's input.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum WalkError {
    /// The tree is not a valid policy tree for the instance.
    #[error("{0}")]
    Tree(#[from] TreeError),
    /// A task name the instance does not have.
    #[error("unknown task {name:?}")]
    UnknownTask { name: String },
    /// An outcome that is none of p, pass, 0, f, fail, 1.
    #[error("outcome {value:?}: expected pass or fail (p/f, 0/1)")]
    BadOutcome { value: String },
    /// A named outcome without its `=OUTCOME`.
    #[error("{item:?}: expected TASK=pass or TASK=fail")]
    MissingOutcome { item: String },
    /// Text that is neither a tree-order string nor `TASK=OUTCOME` pairs.
    #[error("{text:?}: expected outcomes in tree order (p/f or 0/1, such as pfp) or TASK=OUTCOME pairs (such as T1=pass,T2=fail)")]
    NotOutcomes { text: String },
    /// A second outcome for a task that has one.
    #[error("task {task:?} already has the outcome {known}; a task's outcome does not change")]
    Repeated { task: String, known: &'static str },
    /// An outcome after the diagnosis.
    #[error("the diagnosis {fault:?} is reached: no task is waiting for an outcome")]
    Finished { fault: String },
    /// An outcome while the observations contradict the instance.
    #[error("the outcomes so far contradict every fault: undo one first")]
    Contradicted,
}

/// The task the tree asks for next.
#[derive(Debug, Clone, PartialEq)]
pub struct NextTask {
    /// The task's index.
    pub task: usize,
    /// The pose to execute it from (instances with poses only).
    pub pose: Option<usize>,
    /// The robot's position before it (0 home; see [`Instance::position_name`]).
    pub from: usize,
    /// The planned time of this step, `t[from][task]`.
    pub step_time: f64,
}

/// The leaf reached.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnosis {
    /// The fault(s) the leaf names: one today; a group leaf would name several.
    pub faults: Vec<usize>,
}

/// Observations that no fault of the instance explains.
#[derive(Debug, Clone, PartialEq)]
pub struct Contradiction {
    /// Every observation, in the order recorded, with the faults it rules out.
    pub ruled_out: Vec<(Observation, FaultSet)>,
    /// The faults still possible just before the last observation.
    pub before_last: FaultSet,
}

/// Where a walk stands.
#[derive(Debug, Clone, PartialEq)]
pub enum Position {
    /// A task is waiting for its outcome.
    Next(NextTask),
    /// A leaf is reached.
    Diagnosis(Diagnosis),
    /// No fault explains the observations.
    Contradiction(Contradiction),
}

#[derive(Debug, Clone)]
struct State {
    vertex: VertexId,
    /// Faults consistent with every observation.
    possible: FaultSet,
    /// Planned time so far (the return home included at a leaf).
    elapsed: f64,
    /// The robot's position: 0 home, i + 1 after task i.
    last: usize,
    /// Observations along the tree's path, in tree order.
    path: Vec<Observation>,
    /// Observations of tasks the tree has not (yet) asked for.
    extra: Vec<Observation>,
    /// Every observation in the order recorded.
    recorded: Vec<Observation>,
}

/// A walk over a validated policy tree.
#[derive(Debug, Clone)]
pub struct Walk<'a> {
    instance: &'a Instance,
    tree: &'a PolicyTree,
    /// Snapshots: `states[0]` is the root, the last is the current state.
    states: Vec<State>,
}

/// Whether `fault` gives `obs.outcome` on `obs.task` (the deterministic model).
pub fn explains(instance: &Instance, fault: usize, obs: Observation) -> bool {
    instance.fail_set(obs.task).contains(fault) == (obs.outcome == TaskOutcome::Fail)
}

/// The faults of the instance that `obs` rules out.
pub fn ruled_out_by(instance: &Instance, obs: Observation) -> FaultSet {
    let (pass, fail) = instance.split(&instance.all_faults(), obs.task);
    match obs.outcome {
        TaskOutcome::Pass => fail,
        TaskOutcome::Fail => pass,
    }
}

impl<'a> Walk<'a> {
    /// Starts a walk at the root; fails if `tree` is not valid for `instance`.
    pub fn new(instance: &'a Instance, tree: &'a PolicyTree) -> Result<Walk<'a>, WalkError> {
        evaluate(instance, tree)?;
        let root = State {
            vertex: tree.root(),
            possible: instance.all_faults(),
            elapsed: 0.0,
            last: 0,
            path: Vec::new(),
            extra: Vec::new(),
            recorded: Vec::new(),
        };
        let mut walk = Walk {
            instance,
            tree,
            states: vec![root],
        };
        let mut s = walk.current().clone();
        walk.settle(&mut s);
        walk.states[0] = s;
        Ok(walk)
    }

    /// The instance walked over.
    pub fn instance(&self) -> &'a Instance {
        self.instance
    }

    fn current(&self) -> &State {
        // `states` is never empty: undo keeps the root.
        &self.states[self.states.len() - 1]
    }

    /// Where the walk stands.
    pub fn position(&self) -> Position {
        let s = self.current();
        if s.possible.is_empty() {
            let before_last = match self.states.len() {
                0 | 1 => self.instance.all_faults(),
                n => self.states[n - 2].possible.clone(),
            };
            return Position::Contradiction(Contradiction {
                ruled_out: s
                    .recorded
                    .iter()
                    .map(|&o| (o, ruled_out_by(self.instance, o)))
                    .collect(),
                before_last,
            });
        }
        match self.tree.get(s.vertex) {
            Some(&Vertex::Test { task, .. }) => Position::Next(NextTask {
                task,
                pose: self.tree.pose(s.vertex),
                from: s.last,
                step_time: self.step(s.vertex, task, s.last).0,
            }),
            // A leaf diagnoses its fault's whole ambiguity group.
            Some(&Vertex::Leaf { fault }) => Position::Diagnosis(Diagnosis {
                faults: self.instance.group(fault).iter().collect(),
            }),
            // Unreachable for a tree `evaluate` accepted.
            None => Position::Diagnosis(Diagnosis { faults: Vec::new() }),
        }
    }

    /// Records the outcome of the task the tree asks for.
    pub fn record(&mut self, outcome: TaskOutcome) -> Result<(), WalkError> {
        match self.position() {
            Position::Next(n) => self.record_task(n.task, outcome),
            Position::Diagnosis(d) => Err(self.finished(&d)),
            Position::Contradiction(_) => Err(WalkError::Contradicted),
        }
    }

    /// Records the outcome of any task: the one asked for moves the walk
    /// down the tree; another narrows the faults still possible.
    pub fn record_task(&mut self, task: usize, outcome: TaskOutcome) -> Result<(), WalkError> {
        let name =
            self.instance
                .tasks()
                .get(task)
                .cloned()
                .ok_or_else(|| WalkError::UnknownTask {
                    name: format!("#{task}"),
                })?;
        if let Position::Contradiction(_) = self.position() {
            return Err(WalkError::Contradicted);
        }
        let mut s = self.current().clone();
        if let Some(known) = s.recorded.iter().find(|o| o.task == task) {
            return Err(WalkError::Repeated {
                task: name,
                known: known.outcome.as_str(),
            });
        }
        let obs = Observation { task, outcome };
        s.recorded.push(obs);
        s.extra.push(obs);
        s.possible = s
            .possible
            .iter()
            .filter(|&k| explains(self.instance, k, obs))
            .fold(FaultSet::empty(self.instance.n_faults()), |mut acc, k| {
                acc.insert(k);
                acc
            });
        self.settle(&mut s);
        self.states.push(s);
        Ok(())
    }

    fn finished(&self, d: &Diagnosis) -> WalkError {
        let names: Vec<&str> = d
            .faults
            .iter()
            .map(|&k| self.instance.faults()[k].name.as_str())
            .collect();
        WalkError::Finished {
            fault: names.join(" or "),
        }
    }

    /// Moves down the tree while the asked task's outcome is known.
    fn settle(&self, s: &mut State) {
        while let Some(&Vertex::Test { task, pass, fail }) = self.tree.get(s.vertex) {
            let Some(i) = s.extra.iter().position(|o| o.task == task) else {
                break;
            };
            let obs = s.extra.remove(i);
            let (time, next) = self.step(s.vertex, task, s.last);
            s.elapsed += time;
            s.last = next;
            s.path.push(obs);
            s.vertex = match obs.outcome {
                TaskOutcome::Pass => pass,
                TaskOutcome::Fail => fail,
            };
        }
        if let Some(Vertex::Leaf { .. }) = self.tree.get(s.vertex) {
            if !s.path.is_empty() && s.last != 0 {
                s.elapsed += self.instance.return_cost(s.last);
                s.last = 0;
            }
        }
    }

    /// The time of vertex `id`'s task from `last` and the position after
    /// it (from the vertex's pose; the tree was accepted by `evaluate`).
    fn step(&self, id: VertexId, task: usize, last: usize) -> (f64, usize) {
        crate::tree::vertex_move(self.instance, self.tree, id, task, last, "").unwrap_or_else(
            |_| {
                (
                    self.instance.cost(last, task),
                    self.instance.after(last, task),
                )
            },
        )
    }

    /// Undoes the last recorded outcome; false at the root.
    pub fn undo(&mut self) -> bool {
        if self.states.len() > 1 {
            self.states.pop();
            true
        } else {
            false
        }
    }

    /// The number of outcomes recorded (and not undone).
    pub fn n_recorded(&self) -> usize {
        self.states.len() - 1
    }

    /// The outcomes along the tree's path, in tree order.
    pub fn path(&self) -> &[Observation] {
        &self.current().path
    }

    /// Outcomes of tasks off the tree's path so far, in the order recorded.
    pub fn extra(&self) -> &[Observation] {
        &self.current().extra
    }

    /// Every outcome in the order recorded.
    pub fn recorded(&self) -> &[Observation] {
        &self.current().recorded
    }

    /// The faults consistent with every outcome.
    pub fn possible_set(&self) -> &FaultSet {
        &self.current().possible
    }

    /// The planned time so far (with the return home once diagnosed).
    pub fn elapsed(&self) -> f64 {
        self.current().elapsed
    }

    /// The prior mass of the faults still possible.
    fn mass(&self) -> f64 {
        self.instance.probability(&self.current().possible)
    }

    /// The faults still possible with their posterior probabilities, most
    /// likely first (ties in file order). The posterior is `None` when every
    /// possible fault has prior 0 (the observations then have probability 0).
    pub fn posterior(&self) -> Vec<(usize, Option<f64>)> {
        let mass = self.mass();
        let p = self.instance.probabilities();
        let mut out: Vec<(usize, Option<f64>)> = self
            .current()
            .possible
            .iter()
            .map(|k| (k, (mass > 0.0).then(|| p[k] / mass)))
            .collect();
        out.sort_by(|a, b| {
            let (x, y) = (a.1.unwrap_or(0.0), b.1.unwrap_or(0.0));
            y.total_cmp(&x).then(a.0.cmp(&b.0))
        });
        out
    }

    /// P(pass), P(fail) of the next task given the observations, if a task
    /// is waiting and the possible faults have positive mass.
    pub fn outcome_probabilities(&self) -> Option<(f64, f64)> {
        let Position::Next(n) = self.position() else {
            return None;
        };
        let mass = self.mass();
        if mass <= 0.0 {
            return None;
        }
        let (_, fails) = self.instance.split(&self.current().possible, n.task);
        let fail = self.instance.probability(&fails) / mass;
        Some((1.0 - fail, fail))
    }

    /// The expected planned time still to come, over the posterior: 0 at a
    /// diagnosis, whatever its probability (nothing is left to run, the
    /// return home is in [`Walk::elapsed`]); `None` in a contradiction or at
    /// a task whose possible faults all have prior 0 (the posterior is then
    /// undefined).
    pub fn expected_remaining(&self) -> Option<f64> {
        let s = self.current();
        let leaf = matches!(self.tree.get(s.vertex), Some(Vertex::Leaf { .. }));
        if leaf && !s.possible.is_empty() {
            return Some(0.0);
        }
        let mass = self.mass();
        if s.possible.is_empty() || mass <= 0.0 {
            return None;
        }
        let p = self.instance.probabilities();
        let total: f64 = s
            .possible
            .iter()
            .map(|k| p[k] * self.remaining_for(s, k))
            .sum();
        Some(total / mass)
    }

    /// The planned time from `s` to fault `k`'s leaf and back home.
    fn remaining_for(&self, s: &State, k: usize) -> f64 {
        let (mut id, mut last, mut time) = (s.vertex, s.last, 0.0);
        while let Some(&Vertex::Test { task, pass, fail }) = self.tree.get(id) {
            let (step, next) = self.step(id, task, last);
            time += step;
            last = next;
            id = if self.instance.fail_set(task).contains(k) {
                fail
            } else {
                pass
            };
        }
        if last != 0 {
            time += self.instance.return_cost(last);
        }
        time
    }
}

#[cfg(test)]
mod tests;
