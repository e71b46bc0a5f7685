//! The outcome every solver returns, and its re-check by the evaluator.

use crate::error::TreeError;
use crate::instance::Instance;
use crate::tree::{evaluate, values_agree, PolicyTree};
use std::collections::BTreeMap;
use std::fmt;

/// How a run ended (the `status` column of result CSVs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Status {
    /// Proven optimal.
    Optimal,
    /// Stopped by the time limit; the tree is the best found.
    TimeLimit,
    /// Stopped by the memory limit; the tree is the best found.
    MemoryLimit,
    /// A local search stopped at a local optimum.
    LocalOptimum,
    /// A constructive heuristic or a baseline: no optimality claim.
    Heuristic,
    /// No tree was found within the limits.
    NoSolution,
    /// The run failed (the message says why).
    Error,
}

impl Status {
    /// The CSV/JSON spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Optimal => "optimal",
            Status::TimeLimit => "time_limit",
            Status::MemoryLimit => "memory_limit",
            Status::LocalOptimum => "local_optimum",
            Status::Heuristic => "heuristic",
            Status::NoSolution => "no_solution",
            Status::Error => "error",
        }
    }
    /// Parses the CSV/JSON spelling.
    pub fn parse(s: &str) -> Option<Status> {
        Some(match s {
            "optimal" => Status::Optimal,
            "time_limit" => Status::TimeLimit,
            "memory_limit" => Status::MemoryLimit,
            "local_optimum" => Status::LocalOptimum,
            "heuristic" => Status::Heuristic,
            "no_solution" => Status::NoSolution,
            "error" => Status::Error,
            _ => return None,
        })
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Counters and timings of a run, by name (kept sorted for stable output).
pub type Statistics = BTreeMap<String, f64>;

/// What a solver returns.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The method's name (`epc`, `ls`, `exact`, `milp`, ...).
    pub method: String,
    /// The best tree found, if any.
    pub tree: Option<PolicyTree>,
    /// The expected duration of `tree` as the solver computed it.
    pub value: Option<f64>,
    /// A proven lower bound on the optimum, where the method gives one.
    pub lower_bound: Option<f64>,
    pub status: Status,
    /// Wall-clock seconds of the solve.
    pub time_s: f64,
    pub stats: Statistics,
    /// For the fixed-sequence baselines: the task order.
    pub sequence: Option<Vec<usize>>,
}

/// A solver's tree that the evaluator rejects or values differently.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CheckError {
    #[error("{method}: returned an invalid tree: {source}")]
    InvalidTree { method: String, source: TreeError },
    #[error("{method}: reported value {reported} but the evaluator gives {evaluated}")]
    ValueMismatch {
        method: String,
        reported: f64,
        evaluated: f64,
    },
    #[error("{method}: lower bound {bound} exceeds the tree's value {value}")]
    BoundAboveValue {
        method: String,
        bound: f64,
        value: f64,
    },
}

impl Outcome {
    /// An outcome with a tree and the solver's value of it.
    pub fn with_tree(method: &str, tree: PolicyTree, value: f64, status: Status) -> Self {
        Outcome {
            method: method.to_string(),
            tree: Some(tree),
            value: Some(value),
            lower_bound: None,
            status,
            time_s: 0.0,
            stats: Statistics::new(),
            sequence: None,
        }
    }

    /// Re-evaluates the tree with the core evaluator: the tree must be valid
    /// and the reported value must agree to `rel` (relative). On success the
    /// value is replaced by the evaluator's, so reports show that number.
    pub fn verify(&mut self, instance: &Instance, rel: f64) -> Result<(), CheckError> {
        let Some(tree) = &self.tree else {
            if let (Some(order), Some(v)) = (&self.sequence, self.value) {
                let full = crate::tree::full_sequence_duration(instance, order);
                if !values_agree(v, full, rel) {
                    return Err(CheckError::ValueMismatch {
                        method: self.method.clone(),
                        reported: v,
                        evaluated: full,
                    });
                }
                self.value = Some(full);
            }
            return Ok(());
        };
        let e = evaluate(instance, tree).map_err(|source| CheckError::InvalidTree {
            method: self.method.clone(),
            source,
        })?;
        if let Some(v) = self.value {
            if !values_agree(v, e.expected_duration, rel) {
                return Err(CheckError::ValueMismatch {
                    method: self.method.clone(),
                    reported: v,
                    evaluated: e.expected_duration,
                });
            }
        }
        if let Some(lb) = self.lower_bound {
            if lb > e.expected_duration && !values_agree(lb, e.expected_duration, rel) {
                return Err(CheckError::BoundAboveValue {
                    method: self.method.clone(),
                    bound: lb,
                    value: e.expected_duration,
                });
            }
        }
        self.value = Some(e.expected_duration);
        Ok(())
    }
}
