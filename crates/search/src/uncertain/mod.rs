//! Heuristics and baselines for uncertain outcomes (SPEC 7.5).
//!
//! - [`epc`]: EPC on the posterior (information gain per unit of cost) with
//!   its stopping rule;
//! - [`local`]: hill climbing with cut, grow and the two insertions;
//! - [`sequence`]: the `fixed-full` and `fixed-stop` baselines;
//! - [`posterior`]: the state arithmetic they share;
//! - [`restricted`]: pricing a shape without building its states.
//!
//! The entry points return [`Outcome`]s whose value is the objective
//! (expected duration + c P(misdiagnosis)); callers re-check them with
//! [`Outcome::verify`]. Each refuses (panics never) an instance without
//! uncertain outcomes by handing it to the deterministic method.

pub mod epc;
pub mod local;
pub mod memo;
pub mod posterior;
pub mod restricted;
pub mod sequence;

use crate::local::Operators;
use diagseq_core::{Instance, Outcome, Status};
use posterior::Model;
use std::time::Instant;

/// EPC on the posterior (the deterministic EPC without uncertain outcomes).
pub fn epc_uncertain(inst: &Instance) -> Outcome {
    let start = Instant::now();
    let Some(md) = Model::new(inst) else {
        return crate::epc(inst);
    };
    let (node, value) = epc::UncertainEpc::new(&md).build(&md.root());
    let mut out = Outcome::with_tree("epc", md.to_tree(&node), value, Status::Heuristic);
    out.time_s = start.elapsed().as_secs_f64();
    out
}

/// Local search from the posterior EPC tree, under `deadline` (the
/// deterministic local search without uncertain outcomes).
pub fn ls_uncertain(inst: &Instance, ops: Operators, deadline: Option<Instant>) -> Outcome {
    let start = Instant::now();
    let Some(md) = Model::new(inst) else {
        return crate::ls_until(inst, ops, deadline);
    };
    let (node, _) = epc::UncertainEpc::new(&md).build(&md.root());
    let mut climb = local::Climb::new(&md, ops, deadline);
    let (node, value) = climb.run(node);
    let status = if climb.late {
        Status::TimeLimit
    } else {
        Status::LocalOptimum
    };
    let mut out = Outcome::with_tree(ops.method_name(), md.to_tree(&node), value, status);
    out.stats = diagseq_core::flatten_stats(&UncertainLsStats { moves: climb.moves });
    out.time_s = start.elapsed().as_secs_f64();
    out
}

/// The statistics of the uncertain local search (`Outcome::stats`).
#[derive(Debug, Clone, serde::Serialize)]
struct UncertainLsStats {
    /// Improving moves applied.
    moves: u64,
}

/// The `fixed-full` baseline (see [`sequence`]); status `no_solution` when
/// the outcome combinations are too many to price.
pub fn fixed_full_uncertain(inst: &Instance) -> Outcome {
    let start = Instant::now();
    let Some(u) = inst.uncertain() else {
        return crate::fixed_full(inst);
    };
    let order = crate::sequence::full_tour(inst);
    let value = diagseq_core::uncertain::full_sequence_objective(inst, u, &order);
    let mut out = crate::fixed_full(inst);
    out.value = value;
    out.status = if value.is_some() {
        Status::Heuristic
    } else {
        Status::NoSolution
    };
    out.sequence = Some(order);
    out.time_s = start.elapsed().as_secs_f64();
    out
}

/// The `fixed-stop` baseline (see [`sequence`]).
pub fn fixed_stop_uncertain(inst: &Instance) -> Outcome {
    let start = Instant::now();
    let Some(md) = Model::new(inst) else {
        return crate::fixed_stop(inst);
    };
    let order = crate::sequence::full_tour(inst);
    let (node, value) = sequence::fixed_stop_tree(&md, &order);
    let mut out = Outcome::with_tree("fixed-stop", md.to_tree(&node), value, Status::Heuristic);
    out.sequence = Some(order);
    out.time_s = start.elapsed().as_secs_f64();
    out
}
