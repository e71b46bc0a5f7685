//! The error types of diagseq-core.
//!
//! [`ValidationError`] says what is wrong with an instance, naming the field
//! and the value; [`TreeError`] what is wrong with a policy tree, naming the
//! vertex by its path from the root; [`Error`](enum@Error) adds the file it came from.

use std::path::PathBuf;
use thiserror::Error;

/// What is wrong with an instance's data.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ValidationError {
    #[error("tasks: the list is empty (an instance needs at least one task)")]
    NoTasks,
    #[error("faults: the list is empty (an instance needs at least one fault)")]
    NoFaults,
    #[error("{field}: name {name:?} is used twice")]
    DuplicateName { field: &'static str, name: String },
    #[error("{field}: name is empty")]
    EmptyName { field: String },
    #[error("faults[{index}].signature = {value:?}: has {len} characters, expected {expected} (one per task)")]
    SignatureLength {
        index: usize,
        value: String,
        len: usize,
        expected: usize,
    },
    #[error("faults[{index}].signature = {value:?}: character {position} is {found:?}, expected '0' or '1' (or 'x', a don't-care, with misdiagnosis_cost)")]
    SignatureCharacter {
        index: usize,
        value: String,
        position: usize,
        found: char,
    },
    #[error("faults {first:?} and {second:?} have the same signature {signature:?}: they can never be told apart (set \"ambiguity_groups\": true to allow such groups)")]
    SameSignature {
        first: String,
        second: String,
        signature: String,
    },
    #[error("faults[{index}].probability = {value}: must be a finite number >= 0")]
    BadProbability { index: usize, value: f64 },
    #[error("faults[].probability: the probabilities sum to {}, not 1 (tolerance 1e-6); `validate`, `solve` and `convert` take --normalise to rescale them", sig(.sum))]
    ProbabilitySum { sum: f64 },
    #[error("faults[].probability: the probabilities sum to {}; they cannot be normalised", sig(.sum))]
    CannotNormalise { sum: f64 },
    #[error("durations: has {rows} rows, expected {expected} ({why})")]
    DurationRows {
        rows: usize,
        expected: usize,
        /// What the rows stand for (`N+1 with N = 4 tasks`, `home + the 5 poses`).
        why: String,
    },
    #[error("durations: has {rows} rows, one per task and home, but the stationary tasks {tasks:?} have no row or column: expected {expected} (home + the robotic tasks in task order)")]
    StationaryInDurations {
        rows: usize,
        expected: usize,
        tasks: Vec<String>,
    },
    #[error("durations[{row}]: has {len} values, expected {expected}")]
    DurationRowLength {
        row: usize,
        len: usize,
        expected: usize,
    },
    #[error(
        "durations[{row}][{col}] = {}: must be a number from 0 to 1e12 (seconds)",
        sig(value)
    )]
    BadDuration { row: usize, col: usize, value: f64 },
    #[error("faults: K = {faults} faults cannot have distinct signatures over N = {tasks} tasks (K <= 2^N is required)")]
    TooManyFaults { faults: usize, tasks: usize },
    #[error("faults: K = {faults} exceeds the supported maximum of {max}")]
    FaultLimit { faults: usize, max: usize },
    #[error("tasks: N = {tasks} exceeds the supported maximum of {max}")]
    TaskLimit { tasks: usize, max: usize },
    #[error("stationary.{task}: unknown task {task:?} (a stationary task is listed in tasks)")]
    StationaryUnknownTask { task: String },
    #[error(
        "stationary.{task} = {}: a duration must be a number from 0 to 1e12 (seconds)",
        sig(value)
    )]
    BadStationaryDuration { task: String, value: f64 },
    #[error("poses[{index}].task = {task:?}: unknown task (pose {pose:?})")]
    PoseUnknownTask {
        index: usize,
        pose: String,
        task: String,
    },
    #[error("poses[{index}].task = {task:?}: {task:?} is a stationary task, which runs where the robot is and has no pose (pose {pose:?})")]
    StationaryWithPose {
        index: usize,
        pose: String,
        task: String,
    },
    #[error("poses: task {task:?} has no pose (with poses, every task not in stationary needs one or more)")]
    TaskWithoutPose { task: String },
    #[error("{field}: {message}")]
    UncertainField { field: String, message: String },
    #[error("misdiagnosis_cost: missing; the uncertain model (a signature 'x', fail_probability, false_alarm or missed_detection) needs the cost of a wrong diagnosis")]
    MissingMisdiagnosisCost,
    #[error("max_faults = 0: must be at least 1")]
    MaxFaultsZero,
    #[error("faults[{index}].probability = {value}: with max_faults, a fault's probability is its marginal rate and must be strictly between 0 and 1")]
    MarginalProbability { index: usize, value: f64 },
    #[error("faults[{index}].name = {name:?}: '+' joins the faults of a hypothesis, so it may not stand in a fault's name when max_faults is set")]
    PlusInName { index: usize, name: String },
    #[error("max_faults = {m} with {faults} faults gives {count} hypotheses; at most {max} are supported")]
    TooManyHypotheses {
        m: usize,
        faults: usize,
        /// The number of hypotheses, written out (exact, or about it in
        /// scientific notation past 2^128).
        count: String,
        max: usize,
    },
}

impl ValidationError {
    /// Whether the error is in what the CSV pair's durations file holds
    /// (the duration matrix, the poses, the stationary tasks), not in the
    /// tasks and faults.
    pub fn concerns_durations(&self) -> bool {
        matches!(
            self,
            ValidationError::DurationRows { .. }
                | ValidationError::StationaryInDurations { .. }
                | ValidationError::DurationRowLength { .. }
                | ValidationError::BadDuration { .. }
                | ValidationError::StationaryUnknownTask { .. }
                | ValidationError::BadStationaryDuration { .. }
                | ValidationError::PoseUnknownTask { .. }
                | ValidationError::StationaryWithPose { .. }
                | ValidationError::TaskWithoutPose { .. }
        ) || match self {
            ValidationError::DuplicateName { field, .. } => {
                matches!(*field, "poses" | "stationary")
            }
            ValidationError::EmptyName { field } => field.starts_with("poses["),
            _ => false,
        }
    }

    /// The error with `sig` as the signature it quotes, for a check made on
    /// a rewritten copy of the signature.
    pub(crate) fn quoting_signature(mut self, sig: &str) -> Self {
        if let ValidationError::SignatureLength { value, .. }
        | ValidationError::SignatureCharacter { value, .. } = &mut self
        {
            *value = sig.to_string();
        }
        self
    }
}

/// What is wrong with a policy tree for a given instance. `at` is the path of
/// the vertex from the root, such as `tree.pass.fail`.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TreeError {
    #[error("{at}: unknown task {name:?}")]
    UnknownTask { at: String, name: String },
    #[error("{at}: unknown fault {name:?}")]
    UnknownFault { at: String, name: String },
    #[error("{at}: unknown fault {name:?}; did you mean {hypothesis:?}? (a hypothesis names its faults in file order)")]
    MisorderedHypothesis {
        at: String,
        name: String,
        /// The hypothesis of the same faults, named in file order.
        hypothesis: String,
    },
    #[error("{at}: the leaf lists {name:?} twice: a group leaf names each of its faults once")]
    RepeatedFault { at: String, name: String },
    #[error("{at}: task {task:?} repeats on its path")]
    RepeatedTask { at: String, task: String },
    #[error("{at}: task {task:?} is redundant: it does not split the ambiguity set {faults:?}")]
    RedundantTask {
        at: String,
        task: String,
        faults: Vec<String>,
    },
    #[error("{at}: the leaf says {fault:?} but the faults that reach it are {faults:?} (a leaf is missing)")]
    AmbiguousLeaf {
        at: String,
        fault: String,
        faults: Vec<String>,
    },
    #[error("{at}: the leaf says {fault:?} but the fault that reaches it is {reached:?}")]
    WrongLeaf {
        at: String,
        fault: String,
        reached: String,
    },
    #[error("{at}: the leaf lists {listed:?}, but {missing:?} has the same signature: an ambiguity group has one leaf, listing every member")]
    GroupIncomplete {
        at: String,
        listed: Vec<String>,
        missing: String,
    },
    #[error("{at}: the leaf lists {first:?} and {second:?}, which have different signatures: a leaf holds one ambiguity group")]
    MixedGroup {
        at: String,
        first: String,
        second: String,
    },
    #[error("{at}: task {task:?} cannot {outcome} here (probability 0 given the path): every task vertex needs both outcomes possible")]
    ImpossibleOutcome {
        at: String,
        task: String,
        outcome: &'static str,
    },
    #[error("{at}: {what}")]
    Malformed { at: String, what: String },
    #[error("the tree has no vertex")]
    Empty,
    #[error("{at}: vertex id {id} does not exist in the tree's arena")]
    DanglingVertex { at: String, id: usize },
    #[error("{at}: pose {pose:?}: the instance has no poses (a vertex names a pose only where the instance lists them)")]
    PoseWithoutPoses { at: String, pose: String },
    #[error("{at}: unknown pose {name:?}")]
    UnknownPose { at: String, name: String },
    #[error("{at}: pose {pose:?} on the stationary task {task:?}: a stationary task runs where the robot is and has no pose")]
    PoseOnStationary {
        at: String,
        task: String,
        pose: String,
    },
    #[error("{at}: pose {pose} of task {task:?}: it is not one of that task's poses")]
    PoseOfOtherTask {
        at: String,
        task: String,
        /// The pose's name and its own task (`"P2" (a pose of "T2")`).
        pose: String,
    },
    #[error("{at}: task {task:?} has no \"pose\": in an instance with poses every robotic task vertex names the pose it is executed from")]
    MissingPose { at: String, task: String },
    #[error("tree is for instance {tree:?}, not {instance:?}")]
    InstanceMismatch { tree: String, instance: String },
}

/// An error of diagseq-core, with the file it concerns where there is one.
#[derive(Debug, Error)]
pub enum Error {
    #[error("{}: {error}", path.display())]
    Io {
        path: PathBuf,
        error: std::io::Error,
    },
    /// Malformed JSON, or well-formed JSON of the wrong shape (a missing
    /// field, a wrong type: the message then names the field).
    #[error("{}: {}{error}", path.display(), if error.is_data() { "" } else { "invalid JSON: " })]
    Json {
        path: PathBuf,
        error: serde_json::Error,
    },
    #[error("{}: {message}", path.display())]
    Format { path: PathBuf, message: String },
    #[error("{}: {error}", path.display())]
    Instance {
        path: PathBuf,
        error: ValidationError,
    },
    #[error("{}: {error}", path.display())]
    Tree { path: PathBuf, error: TreeError },
    #[error(transparent)]
    Validation(#[from] ValidationError),
    #[error(transparent)]
    InvalidTree(#[from] TreeError),
    #[error("generator: {0}")]
    Generator(String),
}

impl Error {
    /// Attaches a file path to an error that has none.
    pub fn in_file(self, path: impl Into<PathBuf>) -> Self {
        let path = path.into();
        match self {
            Error::Validation(error) => Error::Instance { path, error },
            Error::InvalidTree(error) => Error::Tree { path, error },
            other => other,
        }
    }
}

/// Result alias of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// A number in at most 10 significant digits, for messages (no
/// `1.0999999999999999`).
pub fn sig(x: &f64) -> String {
    if !x.is_finite() || *x == 0.0 {
        return format!("{x}");
    }
    let s = format!("{:.*e}", 9, x);
    let v: f64 = s.parse().unwrap_or(*x);
    if !(1e-6..1e15).contains(&v.abs()) {
        return format!("{v:e}"); // 1e308, not 309 digits
    }
    format!("{v}")
}
