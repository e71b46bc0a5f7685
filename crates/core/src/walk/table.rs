//! The policy as a flat lookup table: one row per reachable state.
//!
//! A controller that cannot walk a tree looks up the outcomes it has seen
//! and reads the next task or the diagnosis. The rows are built by a
//! [`Walk`] itself (record, descend, undo), so the table says exactly what
//! `run` says in every state it lists.

use super::{Observation, Position, TaskOutcome, Walk, WalkError};

/// One reachable state of a policy tree.
#[derive(Debug, Clone, PartialEq)]
pub struct TableRow {
    /// The row's index (pre-order: a state, then its pass, then its fail subtree).
    pub id: usize,
    /// The outcomes that lead here, in tree order.
    pub path: Vec<Observation>,
    /// The next task or the diagnosis.
    pub position: Position,
    /// The prior probability of reaching this state.
    pub probability: f64,
    /// The planned time so far (the return home included at a diagnosis).
    pub elapsed: f64,
    /// The expected planned time still to come (`None` if every fault here has prior 0).
    pub expected_remaining: Option<f64>,
    /// The row reached on pass and on fail (for a task row).
    pub pass: Option<usize>,
    /// See [`TableRow::pass`].
    pub fail: Option<usize>,
}

enum Op {
    Record(TaskOutcome),
    Visit(Option<(usize, TaskOutcome)>),
    Undo,
}

/// Every state reachable in the walk's tree from where `walk` stands (the
/// root for a new walk), in pre-order, pass before fail. The walk is left
/// where it was.
pub fn lookup_table(walk: &mut Walk<'_>) -> Result<Vec<TableRow>, WalkError> {
    let mut rows: Vec<TableRow> = Vec::new();
    let mut stack = vec![Op::Visit(None)];
    while let Some(op) = stack.pop() {
        match op {
            Op::Record(o) => walk.record(o)?,
            Op::Undo => {
                walk.undo();
            }
            Op::Visit(parent) => {
                let id = rows.len();
                if let Some((p, o)) = parent {
                    match o {
                        TaskOutcome::Pass => rows[p].pass = Some(id),
                        TaskOutcome::Fail => rows[p].fail = Some(id),
                    }
                }
                let position = walk.position();
                if let Position::Next(_) = position {
                    stack.extend([
                        Op::Undo,
                        Op::Visit(Some((id, TaskOutcome::Fail))),
                        Op::Record(TaskOutcome::Fail),
                        Op::Undo,
                        Op::Visit(Some((id, TaskOutcome::Pass))),
                        Op::Record(TaskOutcome::Pass),
                    ]);
                }
                rows.push(TableRow {
                    id,
                    path: walk.path().to_vec(),
                    position,
                    probability: walk.instance().probability(walk.possible_set()),
                    elapsed: walk.elapsed(),
                    expected_remaining: walk.expected_remaining(),
                    pass: None,
                    fail: None,
                });
            }
        }
    }
    Ok(rows)
}
