//! Solving a built model with HiGHS: options, MIP start, limits, and the
//! information good_lp does not expose (dual bound, node count).

use crate::callback::{solve_watched, Watch, Watched};
use crate::{Built, MilpConfig, MilpError, MilpStats, ModelSize};
use diagseq_core::Status;
use highs::{HighsModelStatus, HighsSolutionStatus};
use std::ffi::CString;
use std::time::Instant;

pub(crate) struct RunResult {
    pub status: Status,
    pub objective: Option<f64>,
    pub dual_bound: Option<f64>,
    pub columns: Option<Vec<f64>>,
    /// The objective coefficient of every column.
    pub costs: Vec<f64>,
    pub stats: MilpStats,
}

/// Limits beyond this many seconds are no limit (HiGHS's default is inf).
const UNLIMITED_S: f64 = 1e12;

/// HiGHS's relative and absolute MIP gap tolerances, as set here.
pub(crate) const MIP_REL_GAP: f64 = 1e-7;
pub(crate) const MIP_ABS_GAP: f64 = 1e-9;

fn opt_err(name: &str) -> MilpError {
    MilpError::Backend(format!("cannot set option {name}"))
}

/// Sets one HiGHS option (its type is checked by HiGHS).
fn set<V: highs::HighsOptionValue>(
    model: &mut highs::Model,
    name: &str,
    value: V,
) -> Result<(), MilpError> {
    model.try_set_option(name, value).map_err(|_| opt_err(name))
}

/// Solves `built` under `cfg`'s options and control; `t0` is when the
/// solve began (for progress), `build_s` the model building's seconds,
/// `size` the model's (for the time kept back from HiGHS for its overrun).
pub(crate) fn run(
    built: Built,
    cfg: &MilpConfig,
    t0: Instant,
    build_s: f64,
    size: &ModelSize,
) -> Result<RunResult, MilpError> {
    let Built {
        problem,
        start,
        costs,
        n_cols,
        n_rows,
        presolve,
    } = built;
    let mut model = problem
        .try_into_inner()
        .map_err(|e| MilpError::Backend(e.to_string()))?;
    set_options(&mut model, cfg, size, presolve)?;
    let used_start = set_start(&mut model, start.as_deref(), n_cols)?;
    if let Some(path) = &cfg.write_model {
        write_model(&mut model, path)?;
    }
    let watch = Watch::new(cfg.control.clone(), t0);
    let t = Instant::now();
    // The warm start's objective: HiGHS is left behind only when it holds
    // nothing better.
    let start_objective = start
        .as_deref()
        .filter(|_| used_start)
        .map(|s| costs.iter().zip(s).map(|(c, x)| c * x).sum::<f64>());
    let watched = solve_watched(model, watch, &cfg.control, cfg.stop_grace, start_objective)?;
    let mut stats = MilpStats {
        columns: n_cols as u64,
        rows: n_rows as u64,
        build_s,
        highs_s: t.elapsed().as_secs_f64(),
        mip_start: used_start,
        ..Default::default()
    };
    let ran = match watched {
        Watched::Ran(r) => r,
        Watched::LeftBehind => {
            // Stopped in a phase of HiGHS with no time check: no solution
            // from HiGHS, so the caller answers with the warm start.
            stats.highs_left_behind = true;
            let status = if cfg.control.interrupted() {
                Status::Interrupted
            } else {
                Status::TimeLimit
            };
            return Ok(RunResult {
                status,
                objective: None,
                dual_bound: None,
                columns: None,
                costs,
                stats,
            });
        }
    };
    ran.status
        .map_err(|e| MilpError::Backend(format!("solve failed: {e:?}")))?;
    let solved = Solved(&ran.model);
    let has_solution = matches!(
        solved.primal_solution_status()?,
        HighsSolutionStatus::Feasible
    );
    let status = status_of(solved.status()?, cfg.control.interrupted(), has_solution)?;
    let dual_bound = solved.double_info(c"mip_dual_bound");
    stats.nodes = solved.nodes();
    stats.highs_cpu_s = Some(ran.cpu_s);
    // The objective is recomputed from the solution and the model's costs:
    // HiGHS 1.16 reports 0 when a MIP start is proven optimal in presolve.
    let (objective, columns) = if has_solution {
        let cols = solved.columns()?;
        let obj: f64 = costs.iter().zip(&cols).map(|(c, x)| c * x).sum();
        stats.highs_objective = Some(solved.objective_value());
        (Some(obj), Some(cols))
    } else {
        (None, None)
    };
    stats.objective = objective;
    Ok(RunResult {
        status,
        objective,
        dual_bound,
        columns,
        costs,
        stats,
    })
}

/// HiGHS's options: log, threads, seed, gap tolerances, presolve and the
/// time limit (the time left less the margin for HiGHS's overrun).
fn set_options(
    model: &mut highs::Model,
    cfg: &MilpConfig,
    size: &ModelSize,
    presolve: bool,
) -> Result<(), MilpError> {
    if cfg.solver_log {
        set(model, "output_flag", true)?;
        set(model, "log_to_console", true)?;
    } else {
        model.make_quiet();
    }
    let threads = cfg.threads.max(1) as i32;
    let parallel = if threads > 1 { "on" } else { "off" };
    let seed = (cfg.seed % (i32::MAX as u64)) as i32;
    let presolve = if presolve { "choose" } else { "off" };
    set(model, "threads", threads)?;
    set(model, "parallel", parallel)?;
    set(model, "random_seed", seed)?;
    set(model, "mip_rel_gap", MIP_REL_GAP)?;
    set(model, "mip_abs_gap", MIP_ABS_GAP)?;
    set(model, "presolve", presolve)?;
    if let Some(left) = cfg.control.remaining() {
        let left = left.as_secs_f64();
        let secs = (left - size.highs_margin_seconds().min(0.25 * left)).min(UNLIMITED_S);
        set(model, "time_limit", secs)?;
    }
    Ok(())
}

/// Hands HiGHS a full MIP start (one value per column); whether it did.
fn set_start(
    model: &mut highs::Model,
    start: Option<&[f64]>,
    n_cols: usize,
) -> Result<bool, MilpError> {
    match start {
        Some(s) if s.len() == n_cols => {
            model
                .try_set_solution(Some(s), None, None, None)
                .map_err(|e| MilpError::Backend(format!("MIP start rejected: {e:?}")))?;
            Ok(true)
        }
        _ => Ok(false),
    }
}

/// The run's status from HiGHS's model status; a status that is neither
/// optimal nor a limit (infeasible, unbounded, an error) is an error here.
fn status_of(
    hs: HighsModelStatus,
    interrupted: bool,
    has_solution: bool,
) -> Result<Status, MilpError> {
    match hs {
        HighsModelStatus::Optimal => Ok(Status::Optimal),
        HighsModelStatus::ReachedTimeLimit
        | HighsModelStatus::ReachedIterationLimit
        | HighsModelStatus::ReachedSolutionLimit
        | HighsModelStatus::ReachedInterrupt => Ok(match (interrupted, has_solution) {
            (true, _) => Status::Interrupted,
            (_, true) => Status::TimeLimit,
            (_, false) => Status::NoSolution,
        }),
        other => Err(MilpError::Backend(format!("model status {other:?}"))),
    }
}

/// What HiGHS left in a model it has run, read through the C API (the
/// model is run with `Highs_run` itself, see `callback::Ran`); the model
/// outlives every read.
struct Solved<'a>(&'a highs::Model);

impl Solved<'_> {
    fn ptr(&self) -> *const std::os::raw::c_void {
        self.0.as_ptr()
    }

    fn status(&self) -> Result<HighsModelStatus, MilpError> {
        // SAFETY: a valid model pointer (see the type's docs).
        let s = unsafe { highs_sys::Highs_getModelStatus(self.ptr()) };
        HighsModelStatus::try_from(s)
            .map_err(|_| MilpError::Backend(format!("unknown model status {s}")))
    }

    fn primal_solution_status(&self) -> Result<HighsSolutionStatus, MilpError> {
        let mut v: highs_sys::HighsInt = 0;
        // SAFETY: a valid model pointer, NUL-terminated key, out-pointer.
        unsafe {
            highs_sys::Highs_getIntInfoValue(self.ptr(), c"primal_solution_status".as_ptr(), &mut v)
        };
        HighsSolutionStatus::try_from(v)
            .map_err(|_| MilpError::Backend(format!("unknown solution status {v}")))
    }

    /// A double info value, None where HiGHS has none.
    fn double_info(&self, key: &std::ffi::CStr) -> Option<f64> {
        let mut v = 0.0;
        // SAFETY: a valid model pointer, NUL-terminated key, out-pointer.
        let rc = unsafe { highs_sys::Highs_getDoubleInfoValue(self.ptr(), key.as_ptr(), &mut v) };
        (rc != highs_sys::kHighsStatusError).then_some(v)
    }

    /// Branch-and-bound nodes explored (an int64 info).
    fn nodes(&self) -> u64 {
        let mut nodes: i64 = 0;
        // SAFETY: a valid model pointer, NUL-terminated key, out-pointer.
        unsafe {
            highs_sys::Highs_getInt64InfoValue(self.ptr(), c"mip_node_count".as_ptr(), &mut nodes)
        };
        nodes.max(0) as u64
    }

    fn objective_value(&self) -> f64 {
        // SAFETY: a valid model pointer.
        unsafe { highs_sys::Highs_getObjectiveValue(self.ptr()) }
    }

    /// The primal column values.
    fn columns(&self) -> Result<Vec<f64>, MilpError> {
        // SAFETY: a valid model pointer.
        let n = unsafe { highs_sys::Highs_getNumCol(self.ptr()) }.max(0) as usize;
        let mut cols = vec![0.0; n];
        // SAFETY: `cols` has one slot per column; null pointers are skipped.
        let rc = unsafe {
            highs_sys::Highs_getSolution(
                self.ptr(),
                cols.as_mut_ptr(),
                std::ptr::null_mut(),
                std::ptr::null_mut(),
                std::ptr::null_mut(),
            )
        };
        if rc == highs_sys::kHighsStatusError {
            return Err(MilpError::Backend("cannot read the solution".into()));
        }
        Ok(cols)
    }
}

/// Writes the model through HiGHS (its format follows the extension) under
/// a temporary name beside `path`, renamed when complete.
fn write_model(model: &mut highs::Model, path: &std::path::Path) -> Result<(), MilpError> {
    let err = |message: String| MilpError::WriteModel {
        path: path.to_path_buf(),
        message,
    };
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    if ext != "mps" && ext != "lp" {
        return Err(err("the file must end in .mps or .lp".into()));
    }
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("model");
    let tmp = path.with_file_name(format!(".{name}.{}.tmp.{ext}", std::process::id()));
    let c = CString::new(tmp.to_string_lossy().as_bytes())
        .map_err(|_| err("the path contains a NUL byte".into()))?;
    // SAFETY: the model pointer is valid for the model's lifetime and the
    // file name is a NUL-terminated string that outlives the call.
    let status = unsafe { highs_sys::Highs_writeModel(model.as_mut_ptr(), c.as_ptr()) };
    // kHighsStatusWarning (1) is a success with a message.
    if status < 0 || !tmp.exists() {
        let _ = std::fs::remove_file(&tmp);
        return Err(err(format!("HiGHS could not write it (status {status})")));
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        err(e.to_string())
    })
}
