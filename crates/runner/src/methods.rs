//! The one place that knows every method: parses method names, runs a
//! method on an instance, and re-checks its outcome with the core evaluator.

use diagseq_core::{CheckError, Control, Instance, Outcome, Status};
use diagseq_exact::{ExactConfig, Switches};
use diagseq_search::{Operators, RolloutConfig};
use std::time::{Duration, Instant};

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

/// Every method, by its one spelling (command line, configs, CSV rows), in
/// the order of tables and of the canonical row order. A new method is
/// registered here and nowhere else.
/// A row of [`METHODS`]: a name and the method it stands for.
pub type MethodEntry = (&'static str, fn() -> Method);

pub const METHODS: &[MethodEntry] = &[
    ("milp", || Method::Milp { state_graph: false }),
    ("milp-sg", || Method::Milp { state_graph: true }),
    ("epc", || Method::Epc),
    ("ls", || Method::Ls(Operators::default())),
    ("ls-dup", || {
        Method::Ls(Operators {
            duplication: true,
            regeneration: false,
        })
    }),
    ("ls-regen", || {
        Method::Ls(Operators {
            duplication: false,
            regeneration: true,
        })
    }),
    ("rollout", || Method::Rollout(RolloutConfig::default())),
    ("best", || Method::Rollout(RolloutConfig::best())),
    ("exact", || Method::Exact),
    ("fixed-full", || Method::FixedFull),
    ("fixed-stop", || Method::FixedStop),
];

impl Method {
    /// Every method's name, in table order.
    pub fn names() -> impl Iterator<Item = &'static str> {
        METHODS.iter().map(|(n, _)| *n)
    }

    /// Parses a method name as used on the command line and in CSV files.
    pub fn parse(s: &str) -> Result<Method, String> {
        if let Some(params) = s.strip_prefix("rollout:") {
            return RolloutConfig::parse(params).map(Method::Rollout);
        }
        METHODS
            .iter()
            .find(|(n, _)| *n == s)
            .map(|(_, m)| m())
            .ok_or_else(|| {
                format!(
                    "unknown method {s:?}: expected one of {}, or rollout:PARAMS",
                    Method::names().collect::<Vec<_>>().join(", ")
                )
            })
    }

    /// The name used in CSV rows.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Epc => "epc",
            Method::Ls(o) => o.method_name(),
            Method::Rollout(c) if *c == RolloutConfig::best() => "best",
            Method::Rollout(_) => "rollout",
            Method::FixedFull => "fixed-full",
            Method::FixedStop => "fixed-stop",
            Method::Exact => "exact",
            Method::Milp { state_graph: false } => "milp",
            Method::Milp { state_graph: true } => "milp-sg",
        }
    }

    /// The position of this method in tables and in the canonical row order.
    pub fn rank(&self) -> usize {
        let name = self.name();
        METHODS
            .iter()
            .position(|(n, _)| *n == name)
            .unwrap_or(METHODS.len())
    }

    /// Whether the method solves instances with stationary tasks (SPEC
    /// 7.2): every method prices its moves through the position API
    /// ([`Instance::cost`], [`Instance::after`], [`Instance::return_cost`])
    /// but the scenario MILP, whose move variables know no position
    /// before a stationary task (it takes poses, on the compiled instance:
    /// one task per (task, pose) pair, R counting the user's tasks).
    pub fn takes_stationary(&self) -> bool {
        *self != (Method::Milp { state_graph: false })
    }

    /// Whether the method takes a time limit (the fixed sequences do not).
    pub fn takes_time_limit(&self) -> bool {
        !matches!(self, Method::FixedFull | Method::FixedStop)
    }
}

/// Refuses an instance that uses a model field the method does not support
/// (SPEC 7: one line naming the field, never a silent wrong answer).
pub fn check_supported(inst: &Instance, method: Method) -> Result<(), RunError> {
    if inst.uncertain().is_some() && !crate::uncertain::supports(method) {
        return Err(RunError::Unsupported {
            method: method.name().into(),
            field: "misdiagnosis_cost (uncertain outcomes: use exact, epc, ls, ls-dup, ls-regen, best, fixed-full or fixed-stop)",
        });
    }
    check_stationary(inst.has_stationary(), method)
}

/// Refuses stationary tasks (`has`) that `method` does not take.
pub(crate) fn check_stationary(has: bool, method: Method) -> Result<(), RunError> {
    if has && !method.takes_stationary() {
        return Err(RunError::Unsupported {
            method: method.name().into(),
            field: "stationary",
        });
    }
    Ok(())
}

/// The position of a method name in tables (unknown names last).
pub fn method_rank(name: &str) -> usize {
    Method::parse(name).map_or(METHODS.len(), |m| m.rank())
}

impl std::str::FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> Result<Method, String> {
        Method::parse(s)
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl serde::Serialize for Method {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> serde::Deserialize<'de> for Method {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Method, D::Error> {
        let s = String::deserialize(d)?;
        Method::parse(&s).map_err(serde::de::Error::custom)
    }
}

/// Where a MILP's MIP start comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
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

    /// The config/CSV spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            WarmStart::None => "none",
            WarmStart::Epc => "epc",
            WarmStart::Ls => "ls",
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
    #[error("--method {method} does not support the instance field {field} yet")]
    Unsupported { method: String, field: &'static str },
    #[error("{0}: this build has no MILP support (rebuild with the default `milp` feature)")]
    NoMilp(String),
}

/// The most faults the exact solver holds (its sets have fixed widths).
pub const EXACT_MAX_FAULTS: usize = diagseq_exact::MAX_FAULTS;

/// The exact solver's refusal of an instance of `distinct` signatures,
/// past [`EXACT_MAX_FAULTS`].
fn exact_too_wide(distinct: usize) -> RunError {
    RunError::Backend {
        method: "exact".into(),
        message: format!(
            "at most {EXACT_MAX_FAULTS} distinct signatures (the solver's fixed set width; faults or hypotheses of one signature count once, as their ambiguity group); this instance has {distinct}"
        ),
    }
}

/// Refuses, before any run, an instance the exact solver cannot hold (more
/// than [`EXACT_MAX_FAULTS`] distinct signatures), when `method` is exact.
pub fn check_width(inst: &Instance, method: Method) -> Result<(), RunError> {
    if method != Method::Exact {
        return Ok(());
    }
    let distinct = (0..inst.n_faults())
        .filter(|&k| inst.representative(k) == k)
        .count();
    if distinct > EXACT_MAX_FAULTS {
        return Err(exact_too_wide(distinct));
    }
    Ok(())
}

/// Relative tolerance between a solver's value and the evaluator's.
pub const VALUE_TOLERANCE: f64 = 1e-9;

/// Share of the time limit the exact search's local-search incumbent may
/// use (it stops there with the best tree so far; the search gets the rest).
/// Up to hundreds of faults local search ends within about a second (200x400:
/// 1.3 s), so the search gets nearly all of any limit; at thousands a better
/// tree is worth more than the search's bound, which moves little: at 60x2000
/// (seed 1) under 5 s, three runs each, the tree is 16.18-16.19 with 80 %
/// (bound 11.84) against 16.72-16.80 with half (bound 11.81).
pub const EXACT_INCUMBENT_SHARE: f64 = 0.8;
/// Share of the time limit the MILP's warm start may use.
pub const WARM_START_SHARE: f64 = 0.25;

/// `share` of the time limit from `start`, capped by the deadline.
pub(crate) fn phase_deadline(
    start: Instant,
    opts: &RunOptions,
    ctl: &Control,
    share: f64,
) -> Option<Instant> {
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
    check_supported(inst, method)?;
    if inst.has_poses() {
        return run_on_compiled(inst, method, opts);
    }
    if inst.uncertain().is_some() {
        return crate::uncertain::run(inst, method, opts);
    }
    if inst.has_groups() {
        return run_on_quotient(inst, method, opts);
    }
    let start = Instant::now();
    let ctl = run_control(start, opts);
    let out = match method {
        Method::Epc => diagseq_search::epc_until(inst, ctl.deadline),
        // Stopped by the deadline or Ctrl-C, with the best tree so far.
        Method::Ls(ops) => diagseq_search::ls_stopped(inst, ops, (&ctl).into()),
        Method::Rollout(cfg) => diagseq_search::rollout_until(inst, cfg, ctl.deadline),
        Method::FixedFull => diagseq_search::fixed_full(inst),
        Method::FixedStop => diagseq_search::fixed_stop(inst),
        Method::Exact if inst.n_faults() > EXACT_MAX_FAULTS => {
            return Err(exact_too_wide(inst.n_faults()));
        }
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
            let mut cfg = exact_config(ctl, opts, incumbent);
            cfg.improver = Some(rollout_improver());
            diagseq_exact::solve(inst, &cfg)
        }
        Method::Milp { state_graph } => run_milp(inst, state_graph, opts, ctl, start)?,
    };
    finish(out, inst, method, start)
}

/// The control of one run: the caller's, with its deadline the earlier of
/// the caller's and the time limit counted from `start`.
pub(crate) fn run_control(start: Instant, opts: &RunOptions) -> Control {
    let mut ctl = opts.control.clone();
    ctl.deadline = match (
        ctl.deadline,
        Control::deadline_after(start, opts.time_limit),
    ) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    };
    ctl
}

/// The exact search's improver: the rollout (`best`), stopped at the
/// deadline the search gives it.
fn rollout_improver() -> diagseq_exact::Improver {
    diagseq_exact::Improver(std::sync::Arc::new(|inst, until| {
        diagseq_search::rollout_until(inst, RolloutConfig::best(), until).tree
    }))
}

/// The exact solver's configuration of one run, with the incumbent tree
/// the runner handed over.
pub(crate) fn exact_config(
    control: Control,
    opts: &RunOptions,
    incumbent: Option<diagseq_core::PolicyTree>,
) -> ExactConfig {
    ExactConfig {
        control,
        memory_limit_bytes: opts.memory_limit_bytes,
        switches: opts.switches,
        incumbent,
        raise_after: None,
        // The portfolio of two threads (deterministic instances).
        threads: opts.threads as usize,
        improver: None,
    }
}

/// Stamps the run's time (the incumbent or warm start included) and
/// verifies the outcome with the evaluator; an optimal outcome without a
/// bound gets its value as the bound, and a bound a rounding above the
/// verified value (the solver's own sum against the evaluator's) is the
/// value.
pub(crate) fn finish(
    mut out: Outcome,
    inst: &Instance,
    method: Method,
    start: Instant,
) -> Result<Outcome, RunError> {
    out.time_s = start.elapsed().as_secs_f64();
    out.verify(inst, tolerance(method))?;
    if let Method::Rollout(_) = method {
        // The name asked for (`best` or `rollout`), as on uncertain
        // instances and in an experiment's rows.
        out.method = method.name().into();
    }
    if out.status == Status::Optimal && out.lower_bound.is_none() {
        out.lower_bound = out.value;
    }
    if let (Some(v), Some(lb)) = (out.value, out.lower_bound) {
        if lb > v {
            out.lower_bound = Some(v);
        }
    }
    Ok(out)
}

/// The relative tolerance between a method's own value and the evaluator's
/// (HiGHS works to 1e-6).
pub(crate) fn tolerance(method: Method) -> f64 {
    match method {
        Method::Milp { .. } => 1e-6,
        _ => VALUE_TOLERANCE,
    }
}

/// An instance with ambiguity groups is solved as its quotient (one fault
/// per group, see [`Instance::quotient`]) by any method; the tree is taken
/// back to the groups and checked by the evaluator on the instance itself.
fn run_on_quotient(
    inst: &Instance,
    method: Method,
    opts: &RunOptions,
) -> Result<Outcome, RunError> {
    let (q, reps) = inst.quotient().map_err(|e| RunError::Backend {
        method: method.name().into(),
        message: format!("the quotient of the ambiguity groups: {e}"),
    })?;
    let mut out = run(&q, method, opts)?;
    out.tree = out.tree.map(|t| t.map_leaves(&reps));
    out.verify(inst, tolerance(method))?;
    Ok(out)
}

/// An instance with poses is solved as its compiled instance (one task
/// per (task, pose) pair, see [`Instance::compile_poses`]) by any method;
/// the tree is taken back to the user's tasks and poses and checked by the
/// evaluator on the instance itself. A fixed sequence is checked on the
/// compiled instance and reported by the user's task names.
fn run_on_compiled(
    inst: &Instance,
    method: Method,
    opts: &RunOptions,
) -> Result<Outcome, RunError> {
    let (c, map) = inst.compile_poses().map_err(|e| RunError::Backend {
        method: method.name().into(),
        message: format!("the instance over (task, pose) pairs: {e}"),
    })?;
    let mut out = run(&c, method, opts)?;
    out.sequence = out
        .sequence
        .map(|s| s.iter().map(|&t| map.user_task(t)).collect());
    if let Some(t) = out.tree.take() {
        out.tree = Some(map.tree_back(&t));
        out.verify(inst, tolerance(method))?;
    }
    Ok(out)
}

/// Whether a stop (interrupt or deadline) ever left a solver run behind in
/// this process, still working on its own thread (HiGHS in a phase with no
/// time check; always false without the milp feature). Such a process
/// should end with `libc::_exit` after flushing its output.
pub fn solver_run_left_behind() -> bool {
    #[cfg(feature = "milp")]
    {
        diagseq_milp::ever_left_behind()
    }
    #[cfg(not(feature = "milp"))]
    {
        false
    }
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
        ..Default::default()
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
        let inst = generate(&GeneratorConfig::new(13, EXACT_MAX_FAULTS + 1, 1), 1).unwrap();
        let e = run(&inst, Method::Exact, &RunOptions::default()).unwrap_err();
        assert!(e.to_string().contains("4097"), "{e}");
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
