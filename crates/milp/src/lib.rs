//! # diagseq-milp
//!
//! The deterministic-equivalent MILP of the diagnostic sequencing problem,
//! built with good_lp and solved by HiGHS — the only crate that links C++.
//!
//! Two models ([`Model`]):
//!
//! - [`scenario`] (default, the paper's comparison): a scenario per fault,
//!   positions 1..R with R = min(N, K-1), binaries x[k,i,r] and
//!   non-anticipativity between undistinguished scenarios (SPEC section 4),
//!   plus the constraints that every executed task splits the scenario's
//!   current set (without them a non-splitting task can serve as a cheaper
//!   waypoint when the matrix breaks the triangle inequality; see
//!   paper/milp.md).
//! - [`stategraph`] (beyond the paper): one binary per reachable
//!   (ambiguity set, last task, next task) with flow conservation over the
//!   AND/OR state graph. Its LP relaxation is far tighter (see paper/milp.md).
//!
//! Either way the solution is turned back into a policy tree and re-evaluated
//! by the core evaluator; the reported value is the evaluator's. The
//! objective is recomputed from the solution and the model's costs (HiGHS
//! 1.16 reports 0 when a MIP start is proven optimal in presolve; its own
//! figure is kept as the `highs_objective` statistic). At a proven optimum it
//! must agree with the evaluated tree to 1e-6 (relative), and a tree dearer
//! than the objective is always an error; the extraction skips any task that
//! no longer splits, so a tree may be cheaper than an incumbent's objective.
//! The lower bound is HiGHS's dual bound (at least 0), and at a proven
//! optimum at least the value less HiGHS's gap tolerance (1e-7 relative).
//! A heuristic tree may be given as a full MIP start. HiGHS runs
//! single-threaded by default (`threads = 1`, `parallel = off`) so that times
//! compare fairly.

pub mod highs_run;
pub mod scenario;
pub mod stategraph;

use diagseq_core::{evaluate, values_agree, Instance, Outcome, PolicyTree, Status};
use std::path::PathBuf;
use std::time::{Duration, Instant};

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
    /// HiGHS's time limit (model building is timed separately).
    pub time_limit: Option<Duration>,
    pub threads: u32,
    pub seed: u64,
    /// A heuristic tree, translated into a full MIP start.
    pub warm_start: Option<PolicyTree>,
    /// Write the model (.mps or .lp) before solving.
    pub write_model: Option<PathBuf>,
    /// Most states the state-graph model may enumerate.
    pub state_cap: usize,
}

impl Default for MilpConfig {
    fn default() -> Self {
        MilpConfig {
            model: Model::Scenario,
            time_limit: None,
            threads: 1,
            seed: 0,
            warm_start: None,
            write_model: None,
            state_cap: 200_000,
        }
    }
}

/// Errors of the MILP crate.
#[derive(Debug, thiserror::Error)]
pub enum MilpError {
    #[error(
        "the state graph has more than {cap} states (raise --state-cap, or use the scenario model)"
    )]
    StateCap { cap: usize },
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
}

/// Solves the MILP of `cfg.model` for `inst`.
pub fn solve(inst: &Instance, cfg: &MilpConfig) -> Result<Outcome, MilpError> {
    let t0 = Instant::now();
    let method = match cfg.model {
        Model::Scenario => "milp",
        Model::StateGraph => "milp-sg",
    };
    if inst.n_faults() == 1 {
        let mut o = Outcome::with_tree(method, PolicyTree::leaf(0), 0.0, Status::Optimal);
        o.lower_bound = Some(0.0);
        return Ok(o);
    }
    let (result, tree) = match cfg.model {
        Model::Scenario => {
            let m = scenario::ScenarioModel::new(inst);
            let built = m.build(inst, cfg.warm_start.as_ref());
            let build_s = t0.elapsed().as_secs_f64();
            let r = highs_run::run(built, cfg, build_s)?;
            let tree = r.columns.as_ref().map(|c| m.extract(inst, c)).transpose()?;
            (r, tree)
        }
        Model::StateGraph => {
            let g = stategraph::StateGraph::new(inst, cfg.state_cap)?;
            let built = g.build(inst, cfg.warm_start.as_ref());
            let build_s = t0.elapsed().as_secs_f64();
            let r = highs_run::run(built, cfg, build_s)?;
            let tree = r.columns.as_ref().map(|c| g.extract(inst, c)).transpose()?;
            (r, tree)
        }
    };
    let mut out = Outcome {
        method: method.to_string(),
        tree: None,
        value: None,
        // Durations are >= 0, so 0 is a valid bound when HiGHS stopped before
        // it had one (a dual bound of -infinity).
        lower_bound: Some(
            result
                .dual_bound
                .filter(|b| !b.is_nan())
                .unwrap_or(0.0)
                .max(0.0),
        ),
        status: result.status,
        time_s: t0.elapsed().as_secs_f64(),
        stats: result.stats,
        sequence: None,
    };
    if let Some(tree) = tree {
        let e = evaluate(inst, &tree).map_err(|e| MilpError::Extraction(e.to_string()))?;
        if let Some(obj) = result.objective {
            // An incumbent stopped by the time limit may still run tasks that
            // no longer split (they only add cost): the extracted tree drops
            // them and is then cheaper than HiGHS's objective. That is fine;
            // a tree *dearer* than the objective, or any disagreement at a
            // proven optimum, is a bug and reported as one.
            if !values_agree(obj, e.expected_duration, 1e-6)
                && (result.status == Status::Optimal || e.expected_duration > obj)
            {
                return Err(MilpError::Mismatch {
                    objective: obj,
                    evaluated: e.expected_duration,
                });
            }
        }
        out.value = Some(e.expected_duration);
        out.tree = Some(tree);
        if out.status == Status::Optimal {
            // HiGHS proved the gap closed to its tolerance (relative 1e-7,
            // absolute 1e-9), so the value less that tolerance is a bound even
            // where HiGHS's reported dual bound is stale (as after a start
            // that presolve alone proves optimal).
            let v = e.expected_duration;
            let proven = v - (highs_run::MIP_REL_GAP * v.abs()).max(highs_run::MIP_ABS_GAP);
            out.lower_bound = Some(out.lower_bound.map_or(v, |b| b.max(proven).min(v)));
        }
        if let Some(lb) = out.lower_bound {
            out.stats.insert(
                "gap".into(),
                if e.expected_duration > 0.0 {
                    (e.expected_duration - lb).max(0.0) / e.expected_duration
                } else {
                    0.0
                },
            );
        }
    } else if out.status != Status::Optimal {
        out.status = Status::NoSolution;
    }
    Ok(out)
}
