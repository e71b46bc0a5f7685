//! `diagseq solve`: one method on one instance, with the tree reported and
//! optionally saved. Every option is checked against the method before the
//! solve starts: an option that does not apply is an error naming the method.

use crate::args::{self, applies, ExactArgs, ModelArg, WarmStartArg};
use crate::commands::inspect::load_multi;
use crate::output;
use anyhow::{bail, Context, Result};
use clap::Args;
use diagseq_core::json::{self, json_f64};
use diagseq_core::write::write_atomic;
use diagseq_core::{Instance, Outcome};
use diagseq_runner::{Method, RunOptions, WarmStart};
use serde_json::{json, Map, Value};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// The `--method` parser: a name of the runner's table, or `rollout:PARAMS`.
pub fn method_parser(s: &str) -> Result<Method, String> {
    s.parse::<Method>()
}

/// Arguments of `solve`.
#[derive(Args)]
pub struct SolveArgs {
    /// The instance file (JSON).
    #[arg(value_name = "INSTANCE")]
    instance: PathBuf,
    /// The method: epc, ls, ls-dup, ls-regen (local search with one operator),
    /// rollout (or rollout:leaf=S,starts=M,kicks=K,alts=A,heavy=H,rounds=R,
    /// deep=D,cands=C,regen=G; see the README), best (the
    /// strongest heuristic), fixed-full, fixed-stop, exact, milp, milp-sg.
    #[arg(short, long, default_value = "ls", value_parser = method_parser, value_name = "METHOD")]
    method: Method,
    /// Local search operators: duplication, regeneration, or both (ls only).
    #[arg(long, value_name = "LIST")]
    operators: Option<String>,
    /// MILP model (milp only; default scenario).
    #[arg(long, value_enum)]
    model: Option<ModelArg>,
    /// Wall-clock limit for the whole solve (incumbent, model building, solving,
    /// extraction), in seconds; every method but the fixed sequences.
    #[arg(short, long, value_name = "SECONDS", value_parser = args::duration, allow_hyphen_values = true)]
    time_limit: Option<Duration>,
    /// Memory limit in MB: the exact search's state store; the MILP refuses a
    /// model estimated above it (exact, milp).
    #[arg(long, value_name = "MB", value_parser = args::megabytes, allow_hyphen_values = true)]
    memory_limit: Option<u64>,
    /// MIP start (milp only; default ls).
    #[arg(long, value_enum)]
    warm_start: Option<WarmStartArg>,
    /// Threads (default 1, for fair times): HiGHS's (milp); exact: 2 runs two
    /// searches side by side (a portfolio), more are refused.
    #[arg(long, value_name = "N", value_parser = args::positive, allow_hyphen_values = true)]
    threads: Option<usize>,
    /// HiGHS's random seed (milp only; default 0).
    #[arg(long)]
    seed: Option<u64>,
    /// Write the MILP to FILE.mps or FILE.lp (milp only).
    #[arg(long, value_name = "FILE")]
    write_model: Option<PathBuf>,
    /// Most states the state-graph model may build (milp --model state-graph).
    #[arg(long, value_name = "N", value_parser = args::positive, allow_hyphen_values = true)]
    state_cap: Option<usize>,
    #[command(flatten)]
    exact: ExactArgs,
    /// Write the tree to FILE (JSON; the format is in the README).
    #[arg(short = 'o', long, value_name = "FILE")]
    tree_out: Option<PathBuf>,
    /// Write the incumbent and the bound over time to FILE (CSV, about a
    /// row per second; exact, milp).
    #[arg(long, value_name = "FILE.csv")]
    trace: Option<PathBuf>,
    /// Print the result as one JSON object.
    #[arg(long)]
    json: bool,
    /// Rescale probabilities that do not sum to 1 (and say so).
    #[arg(long)]
    normalise: bool,
    /// Progress on stderr (exact, milp) even when stderr is not a terminal.
    #[arg(short, long, conflicts_with = "quiet")]
    verbose: bool,
    /// No progress lines.
    #[arg(short, long)]
    quiet: bool,
    /// Show HiGHS's own log (milp; HiGHS writes it to stdout).
    #[arg(long)]
    solver_log: bool,
}

/// The method and its options, every flag checked against the method.
pub fn run_options(a: &SolveArgs) -> Result<(Method, RunOptions)> {
    let mut method = a.method;
    let m = method;
    let milp = matches!(m, Method::Milp { .. });
    // ls-dup and ls-regen name their operator set already; milp-sg its model.
    applies(
        a.operators.is_some(),
        "--operators",
        m == Method::Ls(diagseq_search::Operators::default()),
        m,
        "ls (ls-dup and ls-regen fix the operators)",
    )?;
    let sg = m == Method::Milp { state_graph: true };
    applies(
        a.model.is_some(),
        "--model",
        milp && !(sg && a.model == Some(ModelArg::Scenario)),
        m,
        "milp (milp-sg is the state-graph model)",
    )?;
    applies(
        a.time_limit.is_some(),
        "--time-limit",
        m.takes_time_limit(),
        m,
        "every method but the fixed sequences",
    )?;
    applies(
        a.memory_limit.is_some(),
        "--memory-limit",
        m == Method::Exact || milp,
        m,
        "exact and milp",
    )?;
    applies(a.solver_log, "--solver-log", milp, m, "milp")?;
    applies(
        a.threads.is_some(),
        "--threads",
        m == Method::Exact || milp,
        m,
        "exact and milp",
    )?;
    if m == Method::Exact && a.threads.is_some_and(|t| t > 2) {
        return Err(args::Usage(format!(
            "--threads {}: the exact solver uses 1 or 2 threads",
            a.threads.unwrap_or(0)
        ))
        .into());
    }
    applies(
        a.trace.is_some(),
        "--trace",
        m == Method::Exact || milp,
        m,
        "exact and milp",
    )?;
    if a.solver_log && a.json {
        return Err(args::Usage(
            "--solver-log: HiGHS writes its log to stdout, so it cannot be combined with --json"
                .into(),
        )
        .into());
    }
    for (given, flag) in [
        (a.warm_start.is_some(), "--warm-start"),
        (a.seed.is_some(), "--seed"),
        (a.write_model.is_some(), "--write-model"),
    ] {
        applies(given, flag, milp, m, "milp")?;
    }
    // The state-graph model: milp-sg, or milp with --model state-graph.
    let state_graph = sg || a.model == Some(ModelArg::StateGraph);
    applies(
        a.state_cap.is_some(),
        "--state-cap",
        milp && state_graph,
        m,
        "the state-graph model (milp-sg, or milp --model state-graph)",
    )?;
    applies(
        a.tree_out.is_some(),
        "--tree-out",
        m != Method::FixedFull,
        m,
        "methods that return a policy tree (fixed-full returns a task sequence)",
    )?;
    if let Some(flag) = a.exact.given().first() {
        applies(true, flag, m == Method::Exact, m, "exact")?;
    }
    if let Some(ops) = &a.operators {
        let o = diagseq_search::Operators::parse(ops)
            .map_err(|e| args::Usage(format!("--operators: {e}")))?;
        method = Method::Ls(o);
    }
    if let Some(model) = a.model {
        method = Method::Milp {
            state_graph: model == ModelArg::StateGraph,
        };
    }
    if let Some(path) = &a.write_model {
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        if ext != "mps" && ext != "lp" {
            return Err(args::Usage(format!(
                "--write-model {}: the file must end in .mps or .lp (the format HiGHS writes)",
                path.display()
            ))
            .into());
        }
        output::check_output(path, "--write-model", &[&a.instance])?;
    }
    let defaults = RunOptions::default();
    let opts = RunOptions {
        time_limit: a.time_limit,
        memory_limit_bytes: a.memory_limit.map(|mb| mb * 1024 * 1024),
        switches: a.exact.switches(),
        warm_start: a.warm_start.map_or(WarmStart::Ls, WarmStartArg::to_runner),
        threads: a.threads.map_or(1, |t| t as u32),
        seed: a.seed.unwrap_or(0),
        write_model: a.write_model.clone(),
        state_cap: a.state_cap.unwrap_or(defaults.state_cap),
        control: diagseq_core::Control::default(),
        solver_log: a.solver_log,
    };
    Ok((method, opts))
}

/// Solves, prints the outcome (text or `--json`) and writes `--tree-out`.
pub fn run(a: SolveArgs) -> Result<()> {
    let (method, opts) = run_options(&a)?;
    if let Some(path) = &a.tree_out {
        output::check_output(path, "--tree-out", &[&a.instance])?;
    }
    if let Some(path) = &a.trace {
        output::check_output(path, "--trace", &[&a.instance])?;
    }
    let (inst, multi) = load_multi(&a.instance, a.normalise)?;
    let mut opts = opts;
    opts.control.interrupt = Some(crate::interrupt::install()?);
    opts.control.progress = crate::progress::sink(a.verbose, a.quiet);
    // A method that refuses the instance does so before the trace file is
    // touched (an old trace stays as it was).
    diagseq_runner::methods::check_supported(&inst, method)
        .and_then(|()| diagseq_runner::methods::check_width(&inst, method))
        .with_context(|| a.instance.display().to_string())?;
    // The trace file is written as the solve goes (rows flushed as they come).
    let recorder = a
        .trace
        .as_deref()
        .map(crate::trace::Recorder::create)
        .transpose()?;
    if let Some(r) = &recorder {
        opts.control.progress = Some(r.sink(opts.control.progress.take()));
    }
    let mut o = diagseq_runner::run(&inst, method, &opts)
        .with_context(|| a.instance.display().to_string())?;
    // The process's peak resident memory (Linux), to check memory limits.
    if let Some(mb) = crate::bench::peak_rss_mb() {
        o.stats.insert("peak_rss_mb".into(), mb);
    }
    // The files are written before the report is printed: a closed stdout
    // (`| head`) ends the process at the first line it cannot print, and
    // must not cost the tree or the trace's last row. A failing write is
    // reported after the report, so the answer is never lost either.
    let written = match &a.tree_out {
        Some(path) => write_tree(&a, path, &inst, &o),
        None => Ok(()),
    };
    let traced = recorder.as_ref().map_or(Ok(()), |r| r.finish(&o));
    if a.json {
        output::line(&output::outcome_json(&inst, multi, &o).to_string());
    } else {
        output::print_outcome(&inst, multi, &o);
    }
    written?;
    traced?;
    // After Ctrl-C the best tree so far is printed and saved, then exit 130.
    crate::interrupt::exit_if_interrupted(&o);
    Ok(())
}

/// Writes the outcome's tree to `path` (`--tree-out`), whole or not at all.
fn write_tree(a: &SolveArgs, path: &Path, inst: &Instance, o: &Outcome) -> Result<()> {
    let (Some(t), Some(v)) = (&o.tree, o.value) else {
        bail!(
            "{}: {} returns a task sequence, not a policy tree: nothing to write to {}",
            a.instance.display(),
            o.method,
            path.display()
        );
    };
    let mut extra = Map::new();
    // Uncertain outcomes: the file's expected_duration is the duration
    // alone, the value (the objective) beside it.
    let v = match diagseq_core::evaluate(inst, t)
        .ok()
        .and_then(|e| e.uncertain)
    {
        Some(u) => {
            extra.insert("objective".into(), json_f64(u.objective));
            extra.insert(
                "misdiagnosis_probability".into(),
                json_f64(u.misdiagnosis_probability),
            );
            u.expected_duration
        }
        None => v,
    };
    extra.insert("status".into(), json!(o.status.as_str()));
    extra.insert(
        "lower_bound".into(),
        o.lower_bound.map(json_f64).unwrap_or(Value::Null),
    );
    write_atomic(
        path,
        json::tree_file_to_string(inst, &o.method, v, &extra, t).as_bytes(),
    )?;
    eprintln!("wrote {}", path.display());
    Ok(())
}
