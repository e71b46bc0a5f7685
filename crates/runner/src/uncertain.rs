//! Running a method on an instance with uncertain outcomes (SPEC 7.5).
//!
//! The methods that support the model: `exact` (the observation-state
//! solver, with a local-search incumbent), `epc` (on the posterior), `ls`,
//! `ls-dup`, `ls-regen` (cut, grow and the insertions), `best` (here the
//! local search with both insertions: rollout has no uncertain version),
//! `fixed-full` and `fixed-stop`. The others are refused by
//! [`crate::methods::check_supported`]. Every value is the objective:
//! expected duration + misdiagnosis cost x P(wrong diagnosis).

use crate::methods::{
    exact_config, finish, phase_deadline, run_control, Method, RunError, RunOptions,
    EXACT_INCUMBENT_SHARE,
};
use diagseq_core::{Instance, Outcome};
use diagseq_exact::uncertain::UNCERTAIN_MAX_TASKS;
use diagseq_search::Operators;
use std::time::Instant;

/// Whether `method` supports uncertain outcomes.
pub fn supports(method: Method) -> bool {
    match method {
        Method::Epc | Method::Ls(_) | Method::Exact | Method::FixedFull | Method::FixedStop => true,
        Method::Rollout(c) => c == diagseq_search::RolloutConfig::best(),
        Method::Milp { .. } => false,
    }
}

/// Runs `method` on the uncertain instance `inst` and verifies the outcome
/// with the evaluator (its objective).
pub fn run(inst: &Instance, method: Method, opts: &RunOptions) -> Result<Outcome, RunError> {
    let start = Instant::now();
    let ctl = run_control(start, opts);
    let mut out = match method {
        Method::Epc => diagseq_search::epc_uncertain(inst),
        Method::Ls(ops) => diagseq_search::ls_uncertain(inst, ops, ctl.deadline),
        Method::Rollout(_) => diagseq_search::ls_uncertain(inst, Operators::default(), ctl.deadline),
        Method::FixedFull => diagseq_search::fixed_full_uncertain(inst),
        Method::FixedStop => diagseq_search::fixed_stop_uncertain(inst),
        Method::Exact if inst.n_tasks() > UNCERTAIN_MAX_TASKS => {
            return Err(RunError::Backend {
                method: "exact".into(),
                message: format!(
                    "at most {UNCERTAIN_MAX_TASKS} tasks with uncertain outcomes (the states are 64-bit masks); this instance has N = {}",
                    inst.n_tasks()
                ),
            })
        }
        Method::Exact => {
            let incumbent = if opts.switches.incumbent {
                let until = phase_deadline(start, opts, &ctl, EXACT_INCUMBENT_SHARE);
                diagseq_search::ls_uncertain(inst, Operators::default(), until).tree
            } else {
                None
            };
            diagseq_exact::solve_uncertain(inst, &exact_config(ctl, opts, incumbent))
        }
        Method::Milp { .. } => unreachable_milp(method)?,
    };
    if out.value.is_none() && out.tree.is_none() {
        return Err(RunError::Backend {
            method: method.name().into(),
            message: format!(
                "more than {} outcome combinations to price the full sequence",
                diagseq_core::uncertain::FULL_SEQUENCE_MAX_BRANCHES
            ),
        });
    }
    out.method = method.name().into();
    finish(out, inst, method, start)
}

/// The MILPs are refused before this is reached (check_supported).
fn unreachable_milp(method: Method) -> Result<Outcome, RunError> {
    Err(RunError::Unsupported {
        method: method.name().into(),
        field: "misdiagnosis_cost (uncertain outcomes)",
    })
}
