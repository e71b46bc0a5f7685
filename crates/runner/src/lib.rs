//! # diagseq-runner
//!
//! The workbench: [`methods`] runs any method and re-checks its tree with the
//! core evaluator.

pub mod methods;

pub use methods::{run, Method, RunError, RunOptions, WarmStart};
