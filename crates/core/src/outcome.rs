//! The outcome every solver returns, its re-check by the evaluator, and
//! what a caller hands a long-running solver: a deadline, an interrupt flag
//! and a progress sink ([`Control`]).

use crate::error::TreeError;
use crate::instance::Instance;
use crate::tree::{evaluate, values_agree, PolicyTree};
use std::collections::BTreeMap;
use std::fmt;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// How a run ended (the `status` column of result CSVs).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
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
    /// Stopped by the user (SIGINT); the tree is the best found.
    Interrupted,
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
            Status::Interrupted => "interrupted",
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
            "interrupted" => Status::Interrupted,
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

/// Counters and timings of a run, by name (kept sorted for stable output):
/// the flattened form of a method's typed statistics ([`flatten_stats`]).
pub type Statistics = BTreeMap<String, f64>;

/// Flattens a method's typed statistics (any struct that serialises to an
/// object of numbers, booleans and options) into [`Statistics`]: the one
/// place where typed counters become the named columns of CSV/JSON output.
/// Booleans become 0/1, `None` fields are left out, nested structs are
/// flattened with `outer.inner` names.
pub fn flatten_stats<S: serde::Serialize>(stats: &S) -> Statistics {
    fn walk(prefix: &str, v: &serde_json::Value, out: &mut Statistics) {
        match v {
            serde_json::Value::Number(n) => {
                if let Some(x) = n.as_f64() {
                    out.insert(prefix.to_string(), x);
                }
            }
            serde_json::Value::Bool(b) => {
                out.insert(prefix.to_string(), if *b { 1.0 } else { 0.0 });
            }
            serde_json::Value::Object(m) => {
                for (k, v) in m {
                    let name = if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}.{k}")
                    };
                    walk(&name, v, out);
                }
            }
            _ => {}
        }
    }
    let mut out = Statistics::new();
    if let Ok(v) = serde_json::to_value(stats) {
        walk("", &v, &mut out);
    }
    out
}

/// A snapshot of a long-running solve, for progress lines.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Progress {
    /// Time since the solve started.
    pub elapsed: Duration,
    /// The value of the best tree found so far.
    pub incumbent: Option<f64>,
    /// The best proven lower bound on the optimum so far.
    pub bound: Option<f64>,
    /// Exact search: sets stored.
    pub states: Option<u64>,
    /// MILP: branch-and-bound nodes explored.
    pub nodes: Option<u64>,
    /// Exact search: bytes held by the state store.
    pub store_bytes: Option<u64>,
}

impl Progress {
    /// The relative gap between incumbent and bound, when both are known.
    pub fn gap(&self) -> Option<f64> {
        let (v, lb) = (self.incumbent?, self.bound?);
        Some(if v > 0.0 {
            ((v - lb) / v).max(0.0)
        } else {
            0.0
        })
    }
}

/// Receives [`Progress`] about every second from a long-running solver.
pub type ProgressSink = Arc<dyn Fn(&Progress) + Send + Sync>;

/// How often solvers report progress.
pub const PROGRESS_INTERVAL: Duration = Duration::from_secs(1);

/// What a caller hands a solver to stop it and hear from it: a deadline, an
/// interrupt flag (set by a SIGINT handler, say) and a progress sink.
#[derive(Clone, Default)]
pub struct Control {
    /// The solve stops at this instant (None: no time limit).
    pub deadline: Option<Instant>,
    /// The solve stops as soon as this becomes true.
    pub interrupt: Option<Arc<AtomicBool>>,
    /// Called about every [`PROGRESS_INTERVAL`].
    pub progress: Option<ProgressSink>,
}

impl fmt::Debug for Control {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Control")
            .field("deadline", &self.deadline)
            .field("interrupt", &self.interrupted())
            .field("progress", &self.progress.is_some())
            .finish()
    }
}

impl Control {
    /// A deadline `limit` after `start`; None when there is no limit or it
    /// lies beyond what the clock can represent (a limit of 1e20 s).
    pub fn deadline_after(start: Instant, limit: Option<Duration>) -> Option<Instant> {
        limit.and_then(|d| start.checked_add(d))
    }
    /// Whether the interrupt flag is set.
    pub fn interrupted(&self) -> bool {
        self.interrupt
            .as_ref()
            .is_some_and(|f| f.load(Ordering::Relaxed))
    }
    /// Whether the deadline has passed.
    pub fn past_deadline(&self) -> bool {
        self.deadline.is_some_and(|d| Instant::now() >= d)
    }
    /// The time left before the deadline (None: unlimited).
    pub fn remaining(&self) -> Option<Duration> {
        self.deadline
            .map(|d| d.saturating_duration_since(Instant::now()))
    }
    /// Sends `p` to the progress sink, if any.
    pub fn report(&self, p: &Progress) {
        if let Some(sink) = &self.progress {
            sink(p);
        }
    }
}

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
    /// How the run ended.
    pub status: Status,
    /// Wall-clock seconds of the solve.
    pub time_s: f64,
    /// The method's statistics, flattened ([`flatten_stats`]).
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

    /// Re-evaluates the tree with the core evaluator: the tree must be valid,
    /// the reported value (the solver's own number: the exact search's DP
    /// value, the MILP's objective) must agree to `rel` (relative), and the
    /// lower bound must not exceed the evaluated value. On success the value
    /// is replaced by the evaluator's, so reports show that number.
    pub fn verify(&mut self, instance: &Instance, rel: f64) -> Result<(), CheckError> {
        let Some(tree) = &self.tree else {
            if let (Some(order), Some(v)) = (&self.sequence, self.value) {
                let full = match instance.uncertain() {
                    Some(u) => crate::uncertain::full_sequence_objective(instance, u, order)
                        .unwrap_or(f64::NAN),
                    None => crate::tree::full_sequence_duration(instance, order),
                };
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
        // The objective: the expected duration, plus the misdiagnosis
        // cost's share under uncertain outcomes (SPEC 7.5).
        if let Some(v) = self.value {
            if !values_agree(v, e.objective(), rel) {
                return Err(CheckError::ValueMismatch {
                    method: self.method.clone(),
                    reported: v,
                    evaluated: e.objective(),
                });
            }
        }
        if let Some(lb) = self.lower_bound {
            if lb > e.objective() && !values_agree(lb, e.objective(), rel) {
                return Err(CheckError::BoundAboveValue {
                    method: self.method.clone(),
                    bound: lb,
                    value: e.objective(),
                });
            }
        }
        self.value = Some(e.objective());
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(serde::Serialize)]
    struct Inner {
        depth: u32,
    }
    #[derive(serde::Serialize)]
    struct Typed {
        nodes: u64,
        start: bool,
        objective: Option<f64>,
        skipped: Option<f64>,
        inner: Inner,
    }

    #[test]
    fn typed_statistics_flatten_to_named_numbers() {
        let s = flatten_stats(&Typed {
            nodes: 12,
            start: true,
            objective: Some(2.5),
            skipped: None,
            inner: Inner { depth: 3 },
        });
        let want: Statistics = [
            ("nodes", 12.0),
            ("start", 1.0),
            ("objective", 2.5),
            ("inner.depth", 3.0),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
        assert_eq!(s, want);
    }

    #[test]
    fn status_spellings_round_trip_through_serde_and_parse() {
        for st in [Status::Interrupted, Status::TimeLimit, Status::Optimal] {
            let json = serde_json::to_string(&st).unwrap();
            assert_eq!(json, format!("\"{}\"", st.as_str()));
            assert_eq!(Status::parse(st.as_str()), Some(st));
        }
    }

    #[test]
    fn a_deadline_beyond_the_clock_is_no_deadline() {
        let now = Instant::now();
        assert_eq!(Control::deadline_after(now, Some(Duration::MAX)), None);
        assert!(Control::deadline_after(now, Some(Duration::from_secs(1))).is_some());
    }
}
