//! # diagseq-runner
//!
//! The workbench: [`methods`] runs any method and re-checks its tree with the
//! core evaluator; [`experiment`] runs configs in parallel into a result CSV
//! (resumable, shardable); [`report`] renders tables from that CSV alone;
//! [`plot`] draws its charts and pictures of policy trees (SVG, PNG);
//! [`summary`] defines the metrics both use (gaps, medians, optima);
//! [`single_fault`] measures what the single-fault assumption costs;
//! [`poses_study`] what choosing the pose saves and what software tasks change.

pub mod experiment;
pub mod methods;
pub mod plot;
pub mod poses_study;
pub mod report;
pub mod single_fault;
pub mod summary;
pub mod uncertain;

pub use methods::{run, Method, RunError, RunOptions, WarmStart};
