//! The one place that knows every method: parses method names, runs a
//! method on an instance, and re-checks its outcome with the core evaluator.

use diagseq_core::{CheckError, Control, Instance, Outcome, Status};
use diagseq_exact::{ExactConfig, Switches};
use diagseq_search::Operators;
use std::time::{Duration, Instant};

/// A method with its operator or model choice.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Method {
    Epc,
    Ls(Operators),
    FixedFull,
    FixedStop,
    Exact,
    /// The MILP; `state_graph` selects the second model.
    Milp {
        state_graph: bool,
    },
}

impl Method {
    /// Parses a method name as used on the command line and in CSV files.
    pub fn parse(s: &str) -> Result<Method, String> {
        Ok(match s {
            "epc" => Method::Epc,
            "ls" => Method::Ls(Operators::default()),
            "ls-dup" => Method::Ls(Operators { duplication: true, regeneration: false }),
            "ls-regen" => Method::Ls(Operators { duplication: false, regeneration: true }),
            "fixed-full" => Method::FixedFull,
            "fixed-stop" => Method::FixedStop,
            "exact" => Method::Exact,
            "milp" => Method::Milp { state_graph: false },
            "milp-sg" => Method::Milp { state_graph: true },
            other => {
                return Err(format!(
                    "unknown method {other:?}: expected epc, ls, ls-dup, ls-regen, fixed-full, fixed-stop, exact, milp or milp-sg"
                ))
            }
        })
    }

    /// The name used in CSV rows.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Epc => "epc",
            Method::Ls(o) => o.method_name(),
            Method::FixedFull => "fixed-full",
            Method::FixedStop => "fixed-stop",
            Method::Exact => "exact",
            Method::Milp { state_graph: false } => "milp",
            Method::Milp { state_graph: true } => "milp-sg",
        }
    }
}

/// Where a MILP's MIP start comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum WarmStart {
    None,
    Epc,
    #[default]
    Ls,
}

impl WarmStart {
    pub fn parse(s: &str) -> Result<WarmStart, String> {
        match s {
            "none" => Ok(WarmStart::None),
            "epc" => Ok(WarmStart::Epc),
            "ls" => Ok(WarmStart::Ls),
            other => Err(format!(
                "unknown warm start {other:?}: expected epc, ls or none"
            )),
        }
    }
}

/// Options shared by the methods (each uses what applies to it).
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// The limit of the whole solve (incumbent, model building, solving,
    /// extraction); a limit beyond the clock's range is no limit.
    pub time_limit: Option<Duration>,
    /// The exact search's store cap; the MILP refuses a model estimated
    /// above it.
    pub memory_limit_bytes: Option<u64>,
    pub switches: Switches,
    pub warm_start: WarmStart,
    pub threads: u32,
    pub seed: u64,
    pub write_model: Option<std::path::PathBuf>,
    /// Most states the state-graph MILP may build.
    pub state_cap: usize,
    /// Interrupt flag and progress sink for the exact search and the MILP;
    /// a deadline set here is combined with `time_limit` (the earlier wins).
    pub control: Control,
    /// Let HiGHS print its own log.
    pub solver_log: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            time_limit: None,
            memory_limit_bytes: None,
            switches: Switches::default(),
            warm_start: WarmStart::Ls,
            threads: 1,
            seed: 0,
            write_model: None,
            state_cap: 200_000,
            control: Control::default(),
            solver_log: false,
        }
    }
}

/// A method that could not run.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("{0}")]
    Check(#[from] CheckError),
    #[error("{method}: {message}")]
    Backend { method: String, message: String },
    #[error("{0}: this build has no MILP support (rebuild with the default `milp` feature)")]
    NoMilp(String),
}

/// Relative tolerance between a solver's value and the evaluator's.
pub const VALUE_TOLERANCE: f64 = 1e-9;

/// Share of the time limit the exact search's local-search incumbent may
/// use (it stops there with the best tree so far; the search gets the rest).
pub const EXACT_INCUMBENT_SHARE: f64 = 0.5;
/// Share of the time limit the MILP's warm start may use.
pub const WARM_START_SHARE: f64 = 0.25;

/// `share` of the time limit from `start`, capped by the deadline.
fn phase_deadline(start: Instant, opts: &RunOptions, ctl: &Control, share: f64) -> Option<Instant> {
    let phase = opts
        .time_limit
        .and_then(|d| start.checked_add(d.mul_f64(share)));
    match (phase, ctl.deadline) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    }
}

/// Runs `method` on `inst` and verifies the outcome with the evaluator:
/// the solver's own value must agree with the evaluator's (a disagreement
/// is a [`RunError::Check`]). The time limit covers the whole run.
pub fn run(inst: &Instance, method: Method, opts: &RunOptions) -> Result<Outcome, RunError> {
    let start = Instant::now();
    let mut ctl = opts.control.clone();
    ctl.deadline = match (
        ctl.deadline,
        Control::deadline_after(start, opts.time_limit),
    ) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    };
    let mut out = match method {
        Method::Epc => diagseq_search::epc(inst),
        Method::Ls(ops) => diagseq_search::ls_until(inst, ops, ctl.deadline),
        Method::FixedFull => diagseq_search::fixed_full(inst),
        Method::FixedStop => diagseq_search::fixed_stop(inst),
        Method::Exact => {
            // The incumbent comes from local search, handed over here so
            // that the exact crate stays independent of the heuristics; it
            // stops at its share of the limit with the best tree so far.
            let incumbent = if opts.switches.incumbent {
                let until = phase_deadline(start, opts, &ctl, EXACT_INCUMBENT_SHARE);
                diagseq_search::ls_until(inst, Operators::default(), until).tree
            } else {
                None
            };
            let cfg = ExactConfig {
                control: ctl,
                memory_limit_bytes: opts.memory_limit_bytes,
                switches: opts.switches,
                incumbent,
            };
            diagseq_exact::solve(inst, &cfg)
        }
        Method::Milp { state_graph } => run_milp(inst, state_graph, opts, ctl, start)?,
    };
    // The reported time includes the incumbent or warm start.
    out.time_s = start.elapsed().as_secs_f64();
    let tol = match method {
        Method::Milp { .. } => 1e-6,
        _ => VALUE_TOLERANCE,
    };
    out.verify(inst, tol)?;
    if out.status == Status::Optimal && out.lower_bound.is_none() {
        out.lower_bound = out.value;
    }
    Ok(out)
}

#[cfg(feature = "milp")]
fn run_milp(
    inst: &Instance,
    state_graph: bool,
    opts: &RunOptions,
    ctl: Control,
    start: Instant,
) -> Result<Outcome, RunError> {
    let until = phase_deadline(start, opts, &ctl, WARM_START_SHARE);
    let warm_start = match opts.warm_start {
        WarmStart::None => None,
        WarmStart::Epc => diagseq_search::epc(inst).tree,
        WarmStart::Ls => diagseq_search::ls_until(inst, Operators::default(), until).tree,
    };
    let cfg = diagseq_milp::MilpConfig {
        model: if state_graph {
            diagseq_milp::Model::StateGraph
        } else {
            diagseq_milp::Model::Scenario
        },
        control: ctl,
        memory_limit_bytes: opts.memory_limit_bytes,
        threads: opts.threads,
        seed: opts.seed,
        warm_start,
        write_model: opts.write_model.clone(),
        state_cap: opts.state_cap,
        solver_log: opts.solver_log,
    };
    let name = if state_graph { "milp-sg" } else { "milp" };
    diagseq_milp::solve(inst, &cfg).map_err(|e| RunError::Backend {
        method: name.into(),
        message: e.to_string(),
    })
}

#[cfg(not(feature = "milp"))]
fn run_milp(
    _inst: &Instance,
    state_graph: bool,
    _opts: &RunOptions,
    _ctl: Control,
    _start: Instant,
) -> Result<Outcome, RunError> {
    Err(RunError::NoMilp(
        if state_graph { "milp-sg" } else { "milp" }.into(),
    ))
}
