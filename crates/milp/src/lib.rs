//! # diagseq-milp
//!
//! The deterministic-equivalent MILP of the diagnostic sequencing problem,
//! built with good_lp and solved by HiGHS — the only crate that links C++.
//!
//! Two models ([`Model`]):
//!
//! - [`scenario`] (default): a scenario MILP (SPEC reconstruction: the
//!   paper compares with a MILP but publishes none), a scenario per fault,
//!   positions 1..R with R = min(N, K-1), binaries `x[k,i,r]` and
//!   non-anticipativity between undistinguished scenarios (SPEC section 4),
//!   plus the constraints that every executed task splits the scenario's
//!   current set (without them a non-splitting task can serve as a cheaper
//!   waypoint when the matrix breaks the triangle inequality; see
//!   paper/milp.md).
//! - [`stategraph`] (beyond the paper): one binary per reachable state
//!   (ambiguity set, robot position) and task that splits its set, with flow
//!   conservation over the AND/OR state graph. Its LP relaxation is far
//!   tighter (see paper/milp.md), and HiGHS solves it without presolve
//!   (which cost seconds and removed almost nothing; see the module).
//!
//! Extensions (SPEC 7.1-7.2): both models see poses as an instance whose
//! tasks are the (task, pose) pairs, so the scenario model's `x[k,i,r]` are
//! over poses (R counts user tasks: two poses of one task never share a
//! path) and the state graph's states are (F, position). Stationary tasks
//! are priced by the state graph; the scenario model refuses them
//! ([`MilpError::Unsupported`] names the field), its move costs joining
//! consecutive tasks of a path.
//!
//! Either way the solution is turned back into a policy tree. The reported
//! value is the model's own: the objective, recomputed from the solution and
//! the model's costs (HiGHS 1.16 reports 0 when a MIP start is proven
//! optimal in presolve; its own figure is kept as `highs_objective`), or,
//! below a limit, the model's cost of the extracted tree, which skips any
//! task that no longer splits and may be cheaper than the incumbent's
//! objective (a dearer tree, or any disagreement at a proven optimum, is an
//! error here). The caller's `Outcome::verify` compares that value with the
//! evaluator's.
//!
//! Limits ([`MilpConfig::control`]): the deadline covers building (checked
//! between constraint families), HiGHS (its `time_limit` is the time left
//! less a margin for its overrun, and an interrupt callback enforces it)
//! and extraction. HiGHS's setup before its first time check is not
//! interruptible (16-21 s at 30x60), so a model that could not be built and
//! set up in the time left ([`ModelSize::build_seconds`],
//! [`ModelSize::setup_seconds`]) is not started: the warm start is then the
//! answer (status `time_limit`, statistic `model_built` 0). The interrupt
//! flag stops HiGHS through the callback and a time-limit trick (status
//! `interrupted`); after an interrupt or the deadline, a phase of HiGHS
//! with no time check is not waited for more than 0.3 s (statistic
//! `highs_left_behind`; see the `callback` module). A model whose estimated
//! memory ([`ModelSize::bytes`]) exceeds [`MilpConfig::memory_limit_bytes`]
//! is refused before it is built.
//! The lower bound is HiGHS's dual bound (at least 0), and at a proven
//! optimum at least the value less HiGHS's gap tolerance (1e-7 relative).
//! A heuristic tree may be given as a full MIP start. HiGHS runs
//! single-threaded by default (`threads = 1`, `parallel = off`) so that times
//! compare fairly.

mod callback;
pub use callback::{ever_left_behind, left_running, GRACE};
pub mod highs_run;
pub mod scenario;
pub mod size;
pub mod stategraph;

use diagseq_core::{evaluate, values_agree, Control, Instance, Outcome, PolicyTree, Status};
use std::path::PathBuf;
use std::time::Instant;

pub use size::ModelSize;

/// Which formulation to build.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Model {
    #[default]
    Scenario,
    StateGraph,
}

/// Options of a MILP solve.
#[derive(Debug, Clone)]
pub struct MilpConfig {
    pub model: Model,
    /// The deadline covers building, solving and extraction; the interrupt
    /// flag stops HiGHS through its callback; progress about every second.
    pub control: Control,
    /// Refuse to build a model whose estimated peak memory exceeds this.
    pub memory_limit_bytes: Option<u64>,
    pub threads: u32,
    pub seed: u64,
    /// A heuristic tree, translated into a full MIP start.
    pub warm_start: Option<PolicyTree>,
    /// Write the model (.mps or .lp) before solving.
    pub write_model: Option<PathBuf>,
    /// Most states the state-graph model may enumerate.
    pub state_cap: usize,
    /// Let HiGHS print its own log (to stdout, HiGHS's choice).
    pub solver_log: bool,
    /// How long to wait for HiGHS to return once the interrupt flag is set
    /// or the deadline has passed; then, if HiGHS holds no better tree than
    /// the warm start, HiGHS is left behind and the warm start is the
    /// answer (statistic `highs_left_behind`). Default [`GRACE`], 0.3 s.
    pub stop_grace: std::time::Duration,
}

impl Default for MilpConfig {
    fn default() -> Self {
        MilpConfig {
            model: Model::Scenario,
            control: Control::default(),
            memory_limit_bytes: None,
            threads: 1,
            seed: 0,
            warm_start: None,
            write_model: None,
            state_cap: 200_000,
            solver_log: false,
            stop_grace: GRACE,
        }
    }
}

/// The MILP's statistics (flattened into [`diagseq_core::Outcome::stats`]).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MilpStats {
    /// Columns and rows of the model.
    pub columns: u64,
    pub rows: u64,
    /// Constraint-matrix nonzeros, as estimated before building.
    pub nonzeros: u64,
    /// The estimated peak memory of building and solving, MB.
    pub estimated_mb: f64,
    /// False when the model was not built: it and HiGHS's setup would not
    /// have been ready before the deadline ([`ModelSize::build_seconds`],
    /// [`ModelSize::setup_seconds`]), or an interrupt came first.
    pub model_built: bool,
    /// Branch-and-bound nodes HiGHS explored.
    pub nodes: u64,
    /// Seconds spent building the model and inside HiGHS.
    pub build_s: f64,
    pub highs_s: f64,
    /// Whether HiGHS was given a full MIP start.
    pub mip_start: bool,
    /// True when HiGHS had not returned within [`MilpConfig::stop_grace`]
    /// after an interrupt or the deadline (a phase of its presolve with no
    /// time check, say) while it held no better tree than the warm start,
    /// and the answer came without it (the warm start).
    pub highs_left_behind: bool,
    /// CPU seconds of the thread that ran HiGHS; None (no statistic) when
    /// it was left behind, as its thread still runs and its total is not
    /// known.
    pub highs_cpu_s: Option<f64>,
    /// The incumbent's objective, recomputed from the model's costs.
    pub objective: Option<f64>,
    /// HiGHS's own figure (0 when presolve proves a MIP start optimal).
    pub highs_objective: Option<f64>,
}

/// Errors of the MILP crate.
#[derive(Debug, thiserror::Error)]
pub enum MilpError {
    #[error(
        "the state graph has more than {cap} states (raise --state-cap, or use the scenario model)"
    )]
    StateCap { cap: usize },
    #[error("the {model} model ({columns} columns, {nonzeros} nonzeros) needs about {estimate_mb:.0} MB, above the memory limit of {limit_mb:.0} MB: not built")]
    MemoryLimit {
        model: &'static str,
        columns: u64,
        nonzeros: u64,
        estimate_mb: f64,
        limit_mb: f64,
    },
    #[error("the scenario model does not support the instance field `{field}` (its moves join consecutive tasks of a path): use --method milp-sg or exact")]
    Unsupported { field: &'static str },
    #[error("HiGHS: {0}")]
    Backend(String),
    #[error("the model's solution does not form a valid tree: {0}")]
    Extraction(String),
    #[error("HiGHS's objective {objective} disagrees with the evaluated tree {evaluated}")]
    Mismatch { objective: f64, evaluated: f64 },
    #[error("{}: cannot write the model: {message}", path.display())]
    WriteModel { path: PathBuf, message: String },
}

/// What a model hands to HiGHS and how to read a solution back.
pub(crate) struct Built {
    pub problem: good_lp::solvers::highs::HighsProblem,
    pub start: Option<Vec<f64>>,
    /// The objective coefficient of every column.
    pub costs: Vec<f64>,
    pub n_cols: usize,
    pub n_rows: usize,
    /// Whether HiGHS's presolve runs ("choose") or not ("off").
    pub presolve: bool,
}

/// Either formulation, built or about to be.
enum Formulation {
    Scenario(scenario::ScenarioModel),
    StateGraph(stategraph::StateGraph),
}

impl Formulation {
    fn size(&self, inst: &Instance) -> ModelSize {
        match self {
            Formulation::Scenario(m) => m.size(inst),
            Formulation::StateGraph(g) => g.model_size(),
        }
    }
    fn build(
        &self,
        inst: &Instance,
        start: Option<&PolicyTree>,
        stop: &dyn Fn() -> bool,
    ) -> Option<Built> {
        match self {
            Formulation::Scenario(m) => m.build(inst, start, stop),
            Formulation::StateGraph(g) => g.build(inst, start, stop),
        }
    }
    fn extract(&self, inst: &Instance, cols: &[f64]) -> Result<PolicyTree, MilpError> {
        match self {
            Formulation::Scenario(m) => m.extract(inst, cols),
            Formulation::StateGraph(g) => g.extract(inst, cols),
        }
    }
    /// The model's cost of a tree: its columns priced by the objective.
    fn tree_cost(&self, inst: &Instance, tree: &PolicyTree, costs: &[f64]) -> Option<f64> {
        let cols = match self {
            Formulation::Scenario(m) => Some(m.encode(inst, tree)),
            Formulation::StateGraph(g) => g.encode(inst, tree),
        }?;
        Some(costs.iter().zip(&cols).map(|(c, x)| c * x).sum())
    }
}

/// Solves the MILP of `cfg.model` for `inst`.
pub fn solve(inst: &Instance, cfg: &MilpConfig) -> Result<Outcome, MilpError> {
    let t0 = Instant::now();
    let method = match cfg.model {
        Model::Scenario => "milp",
        Model::StateGraph => "milp-sg",
    };
    if cfg.model == Model::Scenario && (0..inst.n_tasks()).any(|i| inst.position_of(i).is_none()) {
        return Err(MilpError::Unsupported {
            field: "stationary",
        });
    }
    if inst.n_faults() == 1 {
        let mut o = Outcome::with_tree(method, PolicyTree::leaf(0), 0.0, Status::Optimal);
        o.lower_bound = Some(0.0);
        return Ok(o);
    }
    let stop = || cfg.control.interrupted() || cfg.control.past_deadline();
    let form = match cfg.model {
        Model::Scenario => Formulation::Scenario(scenario::ScenarioModel::new(inst)),
        Model::StateGraph => {
            match stategraph::StateGraph::new(inst, cfg.state_cap, &stop)? {
                Some(g) => Formulation::StateGraph(g),
                // Stopped while counting the states: the warm start, if
                // any, is the answer (as for a model too large to build).
                None => return Ok(fallback(inst, method, cfg, MilpStats::default(), t0)),
            }
        }
    };
    let size = form.size(inst);
    let mut stats = MilpStats {
        columns: size.columns,
        rows: size.rows,
        nonzeros: size.nonzeros,
        estimated_mb: size.bytes() / MB,
        ..Default::default()
    };
    if let Some(limit) = cfg.memory_limit_bytes {
        if size.bytes() > limit as f64 {
            return Err(MilpError::MemoryLimit {
                model: if cfg.model == Model::Scenario {
                    "scenario"
                } else {
                    "state-graph"
                },
                columns: size.columns,
                nonzeros: size.nonzeros,
                estimate_mb: size.bytes() / MB,
                limit_mb: limit as f64 / MB,
            });
        }
    }
    // A model that cannot be built and set up by HiGHS in the time left is
    // not started (HiGHS's setup would overrun the limit): the warm start,
    // if any, is the answer (status time_limit).
    let left = cfg.control.remaining().map(|d| d.as_secs_f64());
    let needs = size.build_seconds() + size.setup_seconds();
    if left.is_some_and(|l| needs > l) || cfg.control.interrupted() {
        return Ok(fallback(inst, method, cfg, stats, t0));
    }
    stats.model_built = true;
    let Some(built) = form.build(inst, cfg.warm_start.as_ref(), &stop) else {
        stats.build_s = t0.elapsed().as_secs_f64();
        return Ok(fallback(inst, method, cfg, stats, t0));
    };
    stats.build_s = t0.elapsed().as_secs_f64();
    let result = highs_run::run(built, cfg, t0, stats.build_s, &size)?;
    stats = MilpStats {
        nonzeros: stats.nonzeros,
        estimated_mb: stats.estimated_mb,
        model_built: true,
        ..result.stats.clone()
    };
    let Some(cols) = &result.columns else {
        return Ok(if result.status == Status::Optimal {
            outcome(method, None, None, Some(0.0), Status::Optimal, &stats, t0)
        } else {
            let mut o = fallback(inst, method, cfg, stats, t0);
            o.status = match result.status {
                Status::Interrupted => Status::Interrupted,
                _ => o.status,
            };
            o
        });
    };
    let tree = form.extract(inst, cols)?;
    finish(inst, method, &form, tree, &result, stats, t0)
}

const MB: f64 = 1024.0 * 1024.0;

/// The outcome of a solve that produced a solution: the reported value is
/// the model's own cost of the extracted tree (the objective at a proven
/// optimum), for `Outcome::verify` to compare with the evaluator's.
fn finish(
    inst: &Instance,
    method: &str,
    form: &Formulation,
    tree: PolicyTree,
    result: &highs_run::RunResult,
    stats: MilpStats,
    t0: Instant,
) -> Result<Outcome, MilpError> {
    let objective = result.objective.unwrap_or(f64::INFINITY);
    let tree_cost = form.tree_cost(inst, &tree, &result.costs);
    // An incumbent stopped by a limit may still run tasks that no longer
    // split (they only add cost): the extracted tree drops them and is then
    // cheaper than the objective. A tree *dearer* than the objective, or any
    // disagreement at a proven optimum, is a bug and reported as one.
    if let Some(c) = tree_cost {
        if !values_agree(objective, c, 1e-6) && (result.status == Status::Optimal || c > objective)
        {
            return Err(MilpError::Mismatch {
                objective,
                evaluated: c,
            });
        }
    }
    let value = match (result.status, tree_cost) {
        (Status::Optimal, _) | (_, None) => objective,
        (_, Some(c)) => c,
    };
    // Durations are >= 0, so 0 is a valid bound when HiGHS stopped before
    // it had one (a dual bound of -infinity).
    let mut lb = result
        .dual_bound
        .filter(|b| !b.is_nan())
        .unwrap_or(0.0)
        .max(0.0);
    if result.status == Status::Optimal {
        // HiGHS proved the gap closed to its tolerance (relative 1e-7,
        // absolute 1e-9), so the value less that tolerance is a bound even
        // where HiGHS's reported dual bound is stale (as after a start that
        // presolve alone proves optimal).
        let proven = value - (highs_run::MIP_REL_GAP * value.abs()).max(highs_run::MIP_ABS_GAP);
        lb = lb.max(proven).min(value);
    }
    Ok(outcome(
        method,
        Some(tree),
        Some(value),
        Some(lb),
        result.status,
        &stats,
        t0,
    ))
}

/// Stopped before HiGHS had a solution: the warm start, if any, is the best
/// tree known (valued by the evaluator), else no solution.
fn fallback(
    inst: &Instance,
    method: &str,
    cfg: &MilpConfig,
    stats: MilpStats,
    t0: Instant,
) -> Outcome {
    let status = if cfg.control.interrupted() {
        Status::Interrupted
    } else {
        Status::NoSolution
    };
    let start = cfg.warm_start.as_ref().and_then(|t| {
        evaluate(inst, t)
            .ok()
            .map(|e| (t.clone(), e.expected_duration))
    });
    match start {
        Some((t, v)) => {
            let status = if status == Status::Interrupted {
                status
            } else {
                Status::TimeLimit
            };
            outcome(method, Some(t), Some(v), Some(0.0), status, &stats, t0)
        }
        None => outcome(method, None, None, None, status, &stats, t0),
    }
}

fn outcome(
    method: &str,
    tree: Option<PolicyTree>,
    value: Option<f64>,
    lower_bound: Option<f64>,
    status: Status,
    stats: &MilpStats,
    t0: Instant,
) -> Outcome {
    Outcome {
        method: method.to_string(),
        tree,
        value,
        lower_bound,
        status,
        time_s: t0.elapsed().as_secs_f64(),
        stats: diagseq_core::flatten_stats(stats),
        sequence: None,
    }
}
