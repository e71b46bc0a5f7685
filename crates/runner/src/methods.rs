//! The one place that knows every method: parses method names, runs a
//! method on an instance, and re-checks its outcome with the core evaluator.

use diagseq_core::{CheckError, Instance, Outcome, Status};
use diagseq_exact::{ExactConfig, Switches};
use diagseq_search::{Operators, RolloutConfig};
use std::time::Duration;

/// A method with its operator or model choice.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Method {
    Epc,
    Ls(Operators),
    /// Rollout with exact small subtrees and local search: `rollout`,
    /// `rollout:leaf=S,starts=M,rounds=R,deep`, and `best` (the strongest
    /// heuristic by default).
    Rollout(RolloutConfig),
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
            "rollout" => Method::Rollout(RolloutConfig::default()),
            "best" => Method::Rollout(RolloutConfig::best()),
            r if r.starts_with("rollout:") => {
                Method::Rollout(RolloutConfig::parse(&r["rollout:".len()..])?)
            }
            "fixed-full" => Method::FixedFull,
            "fixed-stop" => Method::FixedStop,
            "exact" => Method::Exact,
            "milp" => Method::Milp { state_graph: false },
            "milp-sg" => Method::Milp { state_graph: true },
            other => {
                return Err(format!(
                    "unknown method {other:?}: expected epc, ls, ls-dup, ls-regen, rollout, rollout:PARAMS, best, fixed-full, fixed-stop, exact, milp or milp-sg"
                ))
            }
        })
    }

    /// The name used in CSV rows.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Epc => "epc",
            Method::Ls(o) => o.method_name(),
            Method::Rollout(_) => "rollout",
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
    pub time_limit: Option<Duration>,
    pub memory_limit_bytes: Option<u64>,
    pub switches: Switches,
    pub warm_start: WarmStart,
    pub threads: u32,
    pub seed: u64,
    pub write_model: Option<std::path::PathBuf>,
    /// Most states the state-graph MILP may build.
    pub state_cap: usize,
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

/// The most faults the exact solver holds (its sets have fixed widths).
pub const EXACT_MAX_FAULTS: usize = 1024;

/// Relative tolerance between a solver's value and the evaluator's.
pub const VALUE_TOLERANCE: f64 = 1e-9;

/// Runs `method` on `inst` and verifies the outcome with the evaluator.
pub fn run(inst: &Instance, method: Method, opts: &RunOptions) -> Result<Outcome, RunError> {
    let start = std::time::Instant::now();
    let deadline = opts.time_limit.map(|d| start + d);
    let mut out = match method {
        Method::Epc => diagseq_search::epc_until(inst, deadline),
        Method::Ls(ops) => diagseq_search::ls_until(inst, ops, deadline),
        Method::Rollout(cfg) => diagseq_search::rollout_until(inst, cfg, deadline),
        Method::FixedFull => diagseq_search::fixed_full(inst),
        Method::FixedStop => diagseq_search::fixed_stop(inst),
        Method::Exact if inst.n_faults() > EXACT_MAX_FAULTS => {
            return Err(RunError::Backend {
                method: "exact".into(),
                message: format!(
                    "at most {EXACT_MAX_FAULTS} faults (the solver's fixed set width); this instance has K = {}",
                    inst.n_faults()
                ),
            })
        }
        Method::Exact => {
            // The incumbent comes from local search, handed over here so
            // that the exact crate stays independent of the heuristics.
            let upper_bound = if opts.switches.incumbent {
                let ls = diagseq_search::ls(inst, Operators::default());
                ls.tree.zip(ls.value)
            } else {
                None
            };
            let cfg = ExactConfig {
                time_limit: opts.time_limit,
                memory_limit_bytes: opts.memory_limit_bytes,
                switches: opts.switches,
                upper_bound,
            };
            let mut o = diagseq_exact::solve(inst, &cfg);
            // The reported time includes the incumbent's local search.
            o.time_s = start.elapsed().as_secs_f64();
            o
        }
        Method::Milp { state_graph } => run_milp(inst, state_graph, opts)?,
    };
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
fn run_milp(inst: &Instance, state_graph: bool, opts: &RunOptions) -> Result<Outcome, RunError> {
    let warm_start = match opts.warm_start {
        WarmStart::None => None,
        WarmStart::Epc => diagseq_search::epc(inst).tree,
        WarmStart::Ls => diagseq_search::ls(inst, Operators::default()).tree,
    };
    let cfg = diagseq_milp::MilpConfig {
        model: if state_graph {
            diagseq_milp::Model::StateGraph
        } else {
            diagseq_milp::Model::Scenario
        },
        time_limit: opts.time_limit,
        threads: opts.threads,
        seed: opts.seed,
        warm_start,
        write_model: opts.write_model.clone(),
        state_cap: opts.state_cap,
    };
    let name = if state_graph { "milp-sg" } else { "milp" };
    diagseq_milp::solve(inst, &cfg).map_err(|e| RunError::Backend {
        method: name.into(),
        message: e.to_string(),
    })
}

#[cfg(not(feature = "milp"))]
fn run_milp(_inst: &Instance, state_graph: bool, _opts: &RunOptions) -> Result<Outcome, RunError> {
    Err(RunError::NoMilp(
        if state_graph { "milp-sg" } else { "milp" }.into(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use diagseq_core::generator::{generate, GeneratorConfig};

    #[test]
    fn best_is_rollout_and_bad_rollout_parameters_are_named() {
        assert_eq!(
            Method::parse("best").unwrap(),
            Method::Rollout(RolloutConfig::best())
        );
        assert_eq!(Method::parse("rollout:leaf=4").unwrap().name(), "rollout");
        let e = Method::parse("rollout:leaf=99").unwrap_err();
        assert!(e.contains("leaf") && e.contains("99"), "{e}");
    }

    #[test]
    fn the_exact_solver_refuses_more_faults_than_it_holds_and_heuristics_run() {
        let inst = generate(&GeneratorConfig::new(12, 1100, 1), 1).unwrap();
        let e = run(&inst, Method::Exact, &RunOptions::default()).unwrap_err();
        assert!(e.to_string().contains("1100"), "{e}");
        let out = run(&inst, Method::Epc, &RunOptions::default()).unwrap();
        assert!(out.value.unwrap() > 0.0);
    }

    #[test]
    fn a_time_limit_stops_local_search_with_a_valid_tree() {
        let inst = generate(&GeneratorConfig::new(150, 300, 2), 1).unwrap();
        let opts = RunOptions {
            time_limit: Some(Duration::from_millis(20)),
            ..RunOptions::default()
        };
        // run() verifies the tree with the evaluator.
        let out = run(&inst, Method::Ls(Operators::default()), &opts).unwrap();
        assert_eq!(out.status, Status::TimeLimit);
    }
}
