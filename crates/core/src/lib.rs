//! # diagseq-core
//!
//! The problem model of robotic diagnostic task sequencing (Kovács and
//! Tipary), and the one evaluator that every method's tree is checked by.
//!
//! - [`Instance`]: tasks, faults (prior + pass/fail signature) and the
//!   sequence-dependent duration matrix, built only through validation.
//! - [`FaultSet`]: ambiguity sets as bitsets (inline up to 128 faults).
//! - [`PolicyTree`] and [`evaluate`]: a tree's validity and its expected
//!   duration, with each fault's duration.
//! - [`Outcome`]: what every solver returns, and [`Outcome::verify`], the
//!   re-evaluation that keeps solvers honest.
//! - [`json`], [`csvform`], [`dot`]: the SPEC's file formats.
//! - [`generator`]: the seeded instance generator.
//! - [`positions`] and [`compile`]: poses and stationary tasks (SPEC
//!   7.1-7.2), and the compile step that turns poses into plain tasks.
//! - [`walk`]: running a tree one outcome at a time (posterior, expected
//!   remaining time, undo) and its flat lookup table.
//!
//! ```
//! use diagseq_core::{instance::build, evaluate, PolicyTree};
//! // Two faults told apart by one task; every move costs 2.
//! let inst = build::instance("tiny", &["0", "1"], &[0.5, 0.5],
//!                            build::uniform_durations(1, 2.0)).unwrap();
//! let mut b = PolicyTree::builder();
//! let (ok, bad) = (b.leaf(0), b.leaf(1));
//! let root = b.test(0, ok, bad);
//! let e = evaluate(&inst, &b.finish(root)).unwrap();
//! assert_eq!(e.expected_duration, 4.0); // home -> T1 -> home
//! ```

pub mod compile;
pub mod csvform;
pub mod dot;
pub mod error;
pub mod faultset;
pub mod generator;
pub mod instance;
pub mod json;
pub mod multifault;
pub mod oracle;
pub mod outcome;
pub mod positions;
mod status_serde;
pub mod tree;
pub mod uncertain;
pub mod walk;
pub mod write;

pub use compile::PoseMap;
pub use error::{Error, Result, TreeError, ValidationError};
pub use faultset::FaultSet;
pub use instance::{Fault, Instance, InstanceData, ValidateOptions, MAX_FAULTS, MAX_TASKS};
pub use outcome::{
    flatten_stats, CheckError, Control, Outcome, Progress, ProgressSink, Statistics, Status,
    PROGRESS_INTERVAL,
};
pub use tree::{evaluate, values_agree, Evaluation, PolicyTree, TreeBuilder, Vertex, VertexId};
pub use walk::{Observation, Position, TaskOutcome, Walk, WalkError};
