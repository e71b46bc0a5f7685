//! `diagseq`: sequencing robotic diagnostic tasks with policy trees.
//!
//! Data goes to stdout, logs and errors to stderr; every error is one line
//! naming the file, field and value, with a non-zero exit.

mod bench;
mod interrupt;
mod progress;

use anyhow::{bail, Context, Result};
use clap::{Args, Parser, Subcommand};
use diagseq_core::generator::{generate, GeneratorConfig};
use diagseq_core::json::{self, json_f64};
use diagseq_core::write::write_atomic;
use diagseq_core::{evaluate, Instance, Outcome, ValidateOptions};
use diagseq_runner::{Method, RunOptions, WarmStart};
use serde_json::{json, Map, Value};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

#[derive(Parser)]
#[command(name = "diagseq", version, about = "Sequencing robotic diagnostic tasks: optimal policy trees by heuristics, exact search and MILP", long_about = None)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Generate seeded random instances DIR/diag{N}x{K}_{i}.json.
    #[command(
        after_help = "Example:\n  diagseq generate --tasks 10 --faults 10 --seed 1 --count 5 --out instances/"
    )]
    Generate(GenerateArgs),
    /// Check an instance and print a summary; non-zero exit if invalid.
    #[command(
        after_help = "Example:\n  diagseq validate examples/pcb4.json\n  diagseq validate bad.json --repair-out fixed.json   # metric closure"
    )]
    Validate {
        instance: PathBuf,
        /// Rescale probabilities that do not sum to 1 (and say so).
        #[arg(long)]
        normalise: bool,
        /// Write the metric closure of the durations to this file.
        #[arg(long)]
        repair_out: Option<PathBuf>,
        #[arg(long)]
        json: bool,
    },
    /// Evaluate a policy tree: expected duration and each fault's duration.
    #[command(
        after_help = "Example:\n  diagseq evaluate examples/pcb4.json examples/pcb4.tree.json --json"
    )]
    Evaluate {
        instance: PathBuf,
        tree: PathBuf,
        #[arg(long)]
        json: bool,
    },
    /// Convert an instance between JSON and the CSV pair (signatures + durations).
    #[command(
        after_help = "Examples:\n  diagseq convert examples/pcb4.json --signatures sig.csv --durations dur.csv\n  diagseq convert --signatures sig.csv --durations dur.csv --out pcb4.json --name pcb4"
    )]
    Convert {
        /// A JSON instance to convert to CSV; without it, CSV is read.
        input: Option<PathBuf>,
        #[arg(long)]
        signatures: PathBuf,
        #[arg(long)]
        durations: PathBuf,
        /// The JSON file to write (CSV to JSON).
        #[arg(long)]
        out: Option<PathBuf>,
        /// The instance name (CSV to JSON; default: the signature file's stem).
        #[arg(long)]
        name: Option<String>,
        #[arg(long)]
        normalise: bool,
    },
    /// Draw a policy tree as a picture (.svg or .png) or as Graphviz DOT (.dot).
    #[command(
        after_help = "Examples:\n  diagseq draw examples/pcb4.json examples/pcb4.tree.json --out tree.svg\n  diagseq solve inst.json --method exact --tree-out t.json && diagseq draw inst.json t.json --out t.png"
    )]
    Draw {
        instance: PathBuf,
        tree: PathBuf,
        #[arg(long)]
        out: PathBuf,
    },
    /// Solve an instance with one method and report (and optionally save) the tree.
    #[command(
        after_help = "Examples:\n  diagseq solve examples/pcb4.json --method ls\n  diagseq solve inst.json --method exact --time-limit 60 --json\n  diagseq solve inst.json --method milp --time-limit 30 --warm-start ls --tree-out t.json"
    )]
    Solve(SolveArgs),
    /// Run an experiment config: one CSV row per (instance, method), resumable.
    #[command(
        after_help = "Examples:\n  diagseq experiment experiments/table1.toml --out results/table1 --jobs 2\n  diagseq experiment experiments/sweep.toml --out shard1 --shard 1/4"
    )]
    Experiment {
        config: PathBuf,
        #[arg(long, default_value = "results/run")]
        out: PathBuf,
        #[arg(long, default_value_t = 2)]
        jobs: usize,
        /// Run only shard I of N (1-based), e.g. 2/8.
        #[arg(long)]
        shard: Option<String>,
        /// Override the MILP time limit (seconds).
        #[arg(long)]
        milp_time_limit: Option<f64>,
        /// Override the exact solver's time limit (seconds).
        #[arg(long)]
        time_limit: Option<f64>,
    },
    /// Render tables from a result CSV alone.
    #[command(
        after_help = "Examples:\n  diagseq report results/table1/runs.csv --format md\n  diagseq report results/sweep/runs.csv --table sweep --format latex"
    )]
    Report {
        runs: PathBuf,
        /// md, latex or csv.
        #[arg(long, default_value = "md")]
        format: String,
        /// table1 or sweep.
        #[arg(long, default_value = "table1")]
        table: String,
    },
    /// Draw the charts of a result CSV (SVG and PNG): time, gap to the
    /// optimum and savings per size and method, MILP bound against local search.
    #[command(
        after_help = "Example:\n  diagseq plot results/sweep/runs.csv --out results/sweep/plots"
    )]
    Plot {
        runs: PathBuf,
        #[arg(long)]
        out: PathBuf,
    },
    /// Join shard CSVs into one.
    #[command(
        after_help = "Example:\n  diagseq merge shard*/runs.csv --out results/sweep/runs.csv"
    )]
    Merge {
        inputs: Vec<PathBuf>,
        #[arg(long)]
        out: PathBuf,
    },
    /// Time a method over generated instances and print medians.
    #[command(
        after_help = "Example:\n  diagseq bench --method exact --sizes 10x10,25x40,30x60 --instances 10"
    )]
    Bench(bench::BenchArgs),
}

#[derive(Args)]
struct GenerateArgs {
    #[arg(long)]
    tasks: usize,
    #[arg(long)]
    faults: usize,
    #[arg(long)]
    seed: u64,
    #[arg(long, default_value_t = 1)]
    count: usize,
    #[arg(long, default_value = ".")]
    out: PathBuf,
    /// Probability that a task fails under a random fault.
    #[arg(long, default_value_t = 0.3)]
    fail_density: f64,
    /// Dirichlet concentration of the priors.
    #[arg(long, default_value_t = 1.0)]
    alpha: f64,
    /// Do not include the fault-free (all pass) fault.
    #[arg(long)]
    no_fault_free: bool,
    /// Do not include the dead-board (all fail) fault.
    #[arg(long)]
    no_dead_board: bool,
}

#[derive(Args)]
pub(crate) struct SolveArgs {
    instance: PathBuf,
    /// epc, ls, ls-dup, ls-regen, fixed-full, fixed-stop, exact, milp (or milp-sg).
    #[arg(long, default_value = "ls")]
    method: String,
    /// Local search operators: duplication, regeneration, or both.
    #[arg(long)]
    operators: Option<String>,
    /// MILP model: scenario (the paper's) or state-graph.
    #[arg(long, default_value = "scenario")]
    model: String,
    /// Wall-clock limit in seconds for the whole solve (ls, exact, milp).
    #[arg(long)]
    time_limit: Option<f64>,
    /// Memory limit in MB: the exact search's state store; the MILP refuses a model estimated above it.
    #[arg(long)]
    memory_limit: Option<u64>,
    /// MIP start: epc, ls or none.
    #[arg(long, default_value = "ls")]
    warm_start: String,
    #[arg(long, default_value_t = 1)]
    threads: u32,
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Write the MILP to FILE.mps or FILE.lp.
    #[arg(long)]
    write_model: Option<PathBuf>,
    /// Most states of the state-graph model.
    #[arg(long, default_value_t = 200_000)]
    state_cap: usize,
    /// Exact: do not start from the local search incumbent.
    #[arg(long)]
    no_incumbent: bool,
    #[arg(long)]
    no_move_bound: bool,
    #[arg(long)]
    no_huffman_bound: bool,
    #[arg(long)]
    no_child_ordering: bool,
    #[arg(long)]
    no_cache: bool,
    #[arg(long)]
    no_terminal: bool,
    /// Write the tree in the SPEC's JSON format.
    #[arg(long)]
    tree_out: Option<PathBuf>,
    #[arg(long)]
    json: bool,
    #[arg(long)]
    normalise: bool,
    /// Progress on stderr (exact, milp) even when stderr is not a terminal.
    #[arg(short, long, conflicts_with = "quiet")]
    verbose: bool,
    /// No progress lines.
    #[arg(short, long)]
    quiet: bool,
    /// Show HiGHS's own log (milp).
    #[arg(long)]
    solver_log: bool,
}

fn load(path: &Path, normalise: bool) -> Result<Instance> {
    let (inst, notes) = json::read_instance(path, ValidateOptions { normalise })?;
    for n in notes {
        eprintln!("note: {}: {n}", path.display());
    }
    Ok(inst)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<()> {
    match cli.cmd {
        Cmd::Generate(a) => cmd_generate(a),
        Cmd::Validate {
            instance,
            normalise,
            repair_out,
            json,
        } => cmd_validate(&instance, normalise, repair_out.as_deref(), json),
        Cmd::Evaluate {
            instance,
            tree,
            json,
        } => cmd_evaluate(&instance, &tree, json),
        Cmd::Convert {
            input,
            signatures,
            durations,
            out,
            name,
            normalise,
        } => cmd_convert(
            input.as_deref(),
            &signatures,
            &durations,
            out.as_deref(),
            name,
            normalise,
        ),
        Cmd::Draw {
            instance,
            tree,
            out,
        } => {
            let inst = load(&instance, false)?;
            let tf = json::read_tree(&inst, &tree)?;
            evaluate(&inst, &tf.tree).map_err(|e| diagseq_core::Error::Tree {
                path: tree.clone(),
                error: e,
            })?;
            let ext = out.extension().and_then(|e| e.to_str()).unwrap_or("");
            match ext.to_ascii_lowercase().as_str() {
                "dot" | "gv" => {
                    write_atomic(&out, diagseq_core::dot::to_dot(&inst, &tf.tree).as_bytes())?
                }
                "svg" | "png" => {
                    let title = tree
                        .file_name()
                        .map(|n| n.to_string_lossy().into_owned())
                        .unwrap_or_default();
                    diagseq_runner::plot::tree(&inst, &tf.tree, &title, &out)?
                }
                _ => bail!(
                    "{}: unsupported picture format {ext:?}: use .svg, .png or .dot",
                    out.display()
                ),
            }
            eprintln!("wrote {}", out.display());
            Ok(())
        }
        Cmd::Solve(a) => cmd_solve(a),
        Cmd::Bench(a) => bench::run(a),
        Cmd::Experiment {
            config,
            out,
            jobs,
            shard,
            milp_time_limit,
            time_limit,
        } => {
            use diagseq_runner::experiment::*;
            let cfg = read_config(&config)?;
            let shard = match shard {
                None => None,
                Some(s) => {
                    let parsed = s.split_once('/').and_then(|(i, n)| {
                        Some((i.parse::<usize>().ok()?, n.parse::<usize>().ok()?))
                    });
                    match parsed {
                        Some((i, n)) if n >= 1 && (1..=n).contains(&i) => Some((i, n)),
                        _ => bail!("--shard {s:?}: expected I/N with 1 <= I <= N"),
                    }
                }
            };
            for (name, v) in [
                ("--milp-time-limit", milp_time_limit),
                ("--time-limit", time_limit),
            ] {
                if let Some(t) = v {
                    if !(t.is_finite() && t > 0.0) {
                        bail!("{name} {t}: must be a positive number of seconds");
                    }
                }
            }
            let opts = ExperimentOptions {
                out: out.clone(),
                jobs,
                shard,
                milp_time_limit,
                exact_time_limit: time_limit,
                progress: true,
            };
            let rows = run_experiment(&cfg, &opts)?;
            let errors = rows.iter().filter(|r| r.status == "error").count();
            eprintln!(
                "{}: {} rows ({} errors)",
                out.join("runs.csv").display(),
                rows.len(),
                errors
            );
            for r in rows.iter().filter(|r| r.status == "error") {
                eprintln!("error row: {} {}: {}", r.instance, r.method, r.message);
            }
            Ok(())
        }
        Cmd::Plot { runs, out } => {
            if !runs.exists() {
                bail!("{}: no such file", runs.display());
            }
            let rows = diagseq_runner::experiment::read_rows(&runs)?;
            let files = diagseq_runner::plot::charts(&rows, &out)?;
            if files.is_empty() {
                bail!("{}: no rows to plot", runs.display());
            }
            for f in files {
                eprintln!("wrote {}", f.display());
            }
            Ok(())
        }
        Cmd::Report {
            runs,
            format,
            table,
        } => {
            use diagseq_runner::report::*;
            let f = Format::parse(&format).map_err(|e| anyhow::anyhow!("--format: {e}"))?;
            if !runs.exists() {
                bail!("{}: no such file", runs.display());
            }
            let rows = diagseq_runner::experiment::read_rows(&runs)?;
            let text = match table.as_str() {
                "table1" => table1(&rows, f),
                "sweep" => sweep(&rows, f),
                other => bail!("--table {other:?}: expected table1 or sweep"),
            };
            print!("{text}");
            Ok(())
        }
        Cmd::Merge { inputs, out } => {
            if inputs.is_empty() {
                bail!("merge: give at least one CSV");
            }
            let rows = diagseq_runner::experiment::merge(&inputs)?;
            diagseq_runner::experiment::write_rows(&out, &rows)?;
            eprintln!("wrote {} ({} rows)", out.display(), rows.len());
            Ok(())
        }
    }
}

fn cmd_generate(a: GenerateArgs) -> Result<()> {
    let mut cfg = GeneratorConfig::new(a.tasks, a.faults, a.seed);
    cfg.fail_density = a.fail_density;
    cfg.alpha = a.alpha;
    cfg.fault_free = !a.no_fault_free;
    cfg.dead_board = !a.no_dead_board;
    if a.count == 0 {
        bail!("--count must be at least 1");
    }
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("{}: cannot create the folder", a.out.display()))?;
    for i in 1..=a.count {
        let inst = generate(&cfg, i)?;
        let path = a.out.join(format!("{}.json", inst.name()));
        write_atomic(&path, json::instance_to_string(&inst).as_bytes())?;
        println!("{}", path.display());
    }
    Ok(())
}

fn cmd_validate(path: &Path, normalise: bool, repair: Option<&Path>, as_json: bool) -> Result<()> {
    let inst = load(path, normalise)?;
    let v = inst.triangle_violations();
    let mass: f64 = inst.probabilities().iter().sum();
    if as_json {
        let out = json!({
            "instance": inst.name(), "tasks": inst.n_tasks(), "faults": inst.n_faults(),
            "probability_mass": mass, "triangle_violations": v.len(), "valid": true,
        });
        println!("{out}");
    } else {
        println!("{}: valid", path.display());
        println!("  instance      {}", inst.name());
        println!("  tasks         {}", inst.n_tasks());
        println!("  faults        {}", inst.n_faults());
        println!("  probability   {mass:.9} (sum of priors)");
        if v.is_empty() {
            println!("  triangle      ok (every t[i][k] <= t[i][j] + t[j][k])");
        } else {
            println!("  triangle      {} violations (warning; --repair-out FILE writes the metric closure)", v.len());
            for x in v.iter().take(10) {
                println!(
                    "    t[{}][{}] = {} > t[{}][{}] + t[{}][{}] = {}",
                    inst.position_name(x.from),
                    inst.position_name(x.to),
                    x.direct,
                    inst.position_name(x.from),
                    inst.position_name(x.via),
                    inst.position_name(x.via),
                    inst.position_name(x.to),
                    x.detour
                );
            }
        }
    }
    if !v.is_empty() {
        eprintln!(
            "warning: {}: {} triangle-inequality violations",
            path.display(),
            v.len()
        );
    }
    if let Some(out) = repair {
        let fixed = inst.metric_closure();
        write_atomic(out, json::instance_to_string(&fixed).as_bytes())?;
        eprintln!("wrote the metric closure to {}", out.display());
    }
    Ok(())
}

fn cmd_evaluate(ipath: &Path, tpath: &Path, as_json: bool) -> Result<()> {
    let inst = load(ipath, false)?;
    let tf = json::read_tree(&inst, tpath)?;
    let e = evaluate(&inst, &tf.tree).map_err(|source| diagseq_core::Error::Tree {
        path: tpath.to_path_buf(),
        error: source,
    })?;
    if as_json {
        let per: Map<String, Value> = inst
            .faults()
            .iter()
            .zip(&e.durations)
            .map(|(f, d)| (f.name.clone(), json_f64(*d)))
            .collect();
        println!(
            "{}",
            json!({"instance": inst.name(), "expected_duration": json_f64(e.expected_duration), "durations": per, "tasks_executed": inst.faults().iter().zip(&e.depths).map(|(f, d)| (f.name.clone(), json!(d))).collect::<Map<_,_>>()})
        );
    } else {
        println!("expected duration {:.6}", e.expected_duration);
        println!(
            "{:<16} {:>12} {:>12} {:>6}",
            "fault", "probability", "duration", "tasks"
        );
        for (k, f) in inst.faults().iter().enumerate() {
            println!(
                "{:<16} {:>12.6} {:>12.6} {:>6}",
                f.name, f.probability, e.durations[k], e.depths[k]
            );
        }
    }
    Ok(())
}

fn cmd_convert(
    input: Option<&Path>,
    sig: &Path,
    dur: &Path,
    out: Option<&Path>,
    name: Option<String>,
    normalise: bool,
) -> Result<()> {
    match input {
        Some(src) => {
            let inst = load(src, normalise)?;
            let (s, d) = diagseq_core::csvform::instance_to_csv(&inst);
            write_atomic(sig, s.as_bytes())?;
            write_atomic(dur, d.as_bytes())?;
            eprintln!("wrote {} and {}", sig.display(), dur.display());
        }
        None => {
            let Some(out) = out else {
                bail!("convert: give a JSON INPUT to write CSV, or --out FILE.json to read CSV");
            };
            let name = name.unwrap_or_else(|| {
                sig.file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_else(|| "instance".into())
            });
            let (inst, notes) = diagseq_core::csvform::read_instance_csv(
                &name,
                sig,
                dur,
                ValidateOptions { normalise },
            )?;
            for n in notes {
                eprintln!("note: {n}");
            }
            write_atomic(out, json::instance_to_string(&inst).as_bytes())?;
            eprintln!("wrote {}", out.display());
        }
    }
    Ok(())
}

pub(crate) fn run_options(a: &SolveArgs) -> Result<(Method, RunOptions)> {
    let mut method = Method::parse(&a.method).map_err(anyhow::Error::msg)?;
    if let Some(ops) = &a.operators {
        let o = diagseq_search::Operators::parse(ops)
            .map_err(|e| anyhow::anyhow!("--operators: {e}"))?;
        match method {
            Method::Ls(_) => method = Method::Ls(o),
            _ => bail!("--operators applies to --method ls only"),
        }
    }
    if let Method::Milp { .. } = method {
        method = match a.model.as_str() {
            "scenario" => Method::Milp {
                state_graph: a.method == "milp-sg",
            },
            "state-graph" => Method::Milp { state_graph: true },
            other => bail!("--model {other:?}: expected scenario or state-graph"),
        };
    }
    let time_limit = match a.time_limit {
        Some(t) if !(t.is_finite() && t > 0.0) => {
            bail!("--time-limit {t}: must be a positive number of seconds")
        }
        // Beyond Duration's range (1e20 s): no limit.
        Some(t) => Duration::try_from_secs_f64(t).ok(),
        None => None,
    };
    if a.threads == 0 {
        bail!("--threads 0: must be at least 1");
    }
    if a.solver_log && !matches!(method, Method::Milp { .. }) {
        bail!(
            "--solver-log applies to --method milp only, not {}",
            method.name()
        );
    }
    if a.solver_log && a.json {
        bail!("--solver-log: HiGHS writes its log to stdout, so it cannot be combined with --json");
    }
    let sw = diagseq_exact::Switches {
        incumbent: !a.no_incumbent,
        move_bound: !a.no_move_bound,
        huffman_bound: !a.no_huffman_bound,
        child_ordering: !a.no_child_ordering,
        cache: !a.no_cache,
        terminal: !a.no_terminal,
    };
    let opts = RunOptions {
        time_limit,
        memory_limit_bytes: a.memory_limit.map(|mb| mb * 1024 * 1024),
        switches: sw,
        warm_start: WarmStart::parse(&a.warm_start)
            .map_err(|e| anyhow::anyhow!("--warm-start: {e}"))?,
        threads: a.threads,
        seed: a.seed,
        write_model: a.write_model.clone(),
        state_cap: a.state_cap,
        control: diagseq_core::Control::default(),
        solver_log: a.solver_log,
    };
    Ok((method, opts))
}

/// The JSON object of one outcome.
pub(crate) fn outcome_json(inst: &Instance, o: &Outcome) -> Value {
    let mut m = Map::new();
    m.insert("instance".into(), json!(inst.name()));
    m.insert("tasks".into(), json!(inst.n_tasks()));
    m.insert("faults".into(), json!(inst.n_faults()));
    m.insert("method".into(), json!(o.method));
    m.insert("value".into(), o.value.map(json_f64).unwrap_or(Value::Null));
    m.insert(
        "lower_bound".into(),
        o.lower_bound.map(json_f64).unwrap_or(Value::Null),
    );
    let gap = match (o.value, o.lower_bound) {
        (Some(v), Some(lb)) if v > 0.0 => json_f64(((v - lb) / v).max(0.0)),
        (Some(_), Some(_)) => json!(0.0),
        _ => Value::Null,
    };
    m.insert("gap".into(), gap);
    m.insert("status".into(), json!(o.status.as_str()));
    m.insert("time_s".into(), json_f64(o.time_s));
    m.insert(
        "stats".into(),
        Value::Object(
            o.stats
                .iter()
                .map(|(k, v)| (k.clone(), json_f64(*v)))
                .collect(),
        ),
    );
    if let Some(seq) = &o.sequence {
        m.insert(
            "sequence".into(),
            json!(seq
                .iter()
                .map(|&i| inst.tasks()[i].clone())
                .collect::<Vec<_>>()),
        );
    }
    if let Some(t) = &o.tree {
        m.insert("tree".into(), json::tree_to_value(inst, t));
    }
    Value::Object(m)
}

fn cmd_solve(a: SolveArgs) -> Result<()> {
    let inst = load(&a.instance, a.normalise)?;
    let (method, mut opts) = run_options(&a)?;
    opts.control.interrupt = Some(interrupt::install()?);
    opts.control.progress = progress::sink(a.verbose, a.quiet);
    let mut o = diagseq_runner::run(&inst, method, &opts)
        .with_context(|| a.instance.display().to_string())?;
    // The process's peak resident memory (Linux), to check memory limits.
    if let Some(mb) = bench::peak_rss_mb() {
        o.stats.insert("peak_rss_mb".into(), mb);
    }
    if let Some(path) = &a.tree_out {
        match (&o.tree, o.value) {
            (Some(t), Some(v)) => {
                let mut extra = Map::new();
                extra.insert("status".into(), json!(o.status.as_str()));
                extra.insert(
                    "lower_bound".into(),
                    o.lower_bound.map(json_f64).unwrap_or(Value::Null),
                );
                write_atomic(
                    path,
                    json::tree_file_to_string(&inst, &o.method, v, &extra, t).as_bytes(),
                )?;
                eprintln!("wrote {}", path.display());
            }
            _ => bail!(
                "{}: {} returns a task sequence, not a policy tree: nothing to write to {}",
                a.instance.display(),
                o.method,
                path.display()
            ),
        }
    }
    if a.json {
        println!("{}", outcome_json(&inst, &o));
        interrupt::exit_if_interrupted(&o);
        return Ok(());
    }
    println!(
        "instance        {} ({} tasks, {} faults)",
        inst.name(),
        inst.n_tasks(),
        inst.n_faults()
    );
    println!("method          {}", o.method);
    match o.value {
        Some(v) => println!("expected        {v:.6}"),
        None => println!("expected        (no solution)"),
    }
    if let Some(lb) = o.lower_bound {
        println!("lower bound     {lb:.6}");
    }
    println!("status          {}", o.status);
    println!("time            {:.4} s", o.time_s);
    if let Some(seq) = &o.sequence {
        let names: Vec<&str> = seq.iter().map(|&i| inst.tasks()[i].as_str()).collect();
        println!("sequence        {}", names.join(" "));
    }
    if let Some(t) = &o.tree {
        println!(
            "tree            {} task vertices, {} leaves",
            t.n_tests(),
            inst.n_faults()
        );
        print_tree(&inst, t, t.root(), 0, "");
    }
    for (k, v) in &o.stats {
        println!("  {k:<26} {v}");
    }
    interrupt::exit_if_interrupted(&o);
    Ok(())
}

fn print_tree(inst: &Instance, t: &diagseq_core::PolicyTree, id: usize, depth: usize, label: &str) {
    let pad = "  ".repeat(depth + 1);
    match t.get(id) {
        Some(&diagseq_core::Vertex::Test { task, pass, fail }) => {
            println!("{pad}{label}{}?", inst.tasks()[task]);
            print_tree(inst, t, pass, depth + 1, "pass: ");
            print_tree(inst, t, fail, depth + 1, "fail: ");
        }
        Some(&diagseq_core::Vertex::Leaf { fault }) => {
            println!("{pad}{label}=> {}", inst.faults()[fault].name)
        }
        None => {}
    }
}
