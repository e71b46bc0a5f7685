//! `experiment`, `merge`, `report` and `plot`: runs of a config into a
//! result CSV, and the tables and charts rendered from that CSV alone.

use crate::args;
use anyhow::{bail, Context, Result};
use clap::{Args, ValueEnum};
use diagseq_core::Status;
use diagseq_runner::experiment::{self, ExperimentOptions};
use std::path::PathBuf;

/// Arguments of `experiment`.
#[derive(Args)]
pub struct ExperimentArgs {
    /// The experiment config (TOML; see experiments/ and the README).
    #[arg(value_name = "CONFIG")]
    config: PathBuf,
    /// The folder of the results (runs.csv); created if missing. A folder
    /// holding runs of another config is refused.
    #[arg(short, long, value_name = "DIR", default_value = "results/run")]
    out: PathBuf,
    /// Runs at once, each single-threaded (0 = every core).
    #[arg(short, long, value_name = "N", default_value = "2", value_parser = args::jobs)]
    jobs: usize,
    /// Run only shard I of N (1-based), e.g. 2/8.
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// Override the config's MILP time limit, in seconds.
    #[arg(long, value_name = "SECONDS", value_parser = args::seconds, allow_hyphen_values = true)]
    milp_time_limit: Option<f64>,
    /// Override the config's exact-solver time limit, in seconds.
    #[arg(short, long, value_name = "SECONDS", value_parser = args::seconds, allow_hyphen_values = true)]
    time_limit: Option<f64>,
    /// Override the config's time limit of the other methods (EPC, the
    /// local searches, the rollout, best), in seconds.
    #[arg(long, value_name = "SECONDS", value_parser = args::seconds, allow_hyphen_values = true)]
    heuristic_time_limit: Option<f64>,
    /// Print nothing while running (only the summary at the end).
    #[arg(short, long)]
    quiet: bool,
}

fn parse_shard(s: &str) -> Result<(usize, usize)> {
    let parsed = s
        .split_once('/')
        .and_then(|(i, n)| Some((i.parse::<usize>().ok()?, n.parse::<usize>().ok()?)));
    match parsed {
        Some((i, n)) if n >= 1 && (1..=n).contains(&i) => Ok((i, n)),
        _ => Err(args::Usage(format!("--shard {s:?}: expected I/N with 1 <= I <= N")).into()),
    }
}

/// Runs (the rest of) an experiment.
pub fn experiment(a: ExperimentArgs) -> Result<()> {
    let cfg = experiment::read_config(&a.config)?;
    let shard = a.shard.as_deref().map(parse_shard).transpose()?;
    let opts = ExperimentOptions {
        out: a.out.clone(),
        jobs: a.jobs,
        shard,
        milp_time_limit: a.milp_time_limit,
        exact_time_limit: a.time_limit,
        heuristic_time_limit: a.heuristic_time_limit,
        progress: !a.quiet,
    };
    let rows = experiment::run_experiment(&cfg, &opts)?;
    let errors: Vec<_> = rows.iter().filter(|r| r.status == Status::Error).collect();
    eprintln!(
        "{}: {} rows ({} errors)",
        a.out.join("runs.csv").display(),
        rows.len(),
        errors.len()
    );
    for r in errors {
        eprintln!("error row: {} {}: {}", r.instance, r.method, r.message);
    }
    Ok(())
}

/// Arguments of `merge`.
#[derive(Args)]
pub struct MergeArgs {
    /// The result CSVs to join (e.g. shard*/runs.csv).
    #[arg(value_name = "RUNS.csv", required = true)]
    inputs: Vec<PathBuf>,
    /// The merged CSV to write (folder created if missing).
    #[arg(short, long, value_name = "FILE")]
    out: PathBuf,
}

/// Joins result CSVs; conflicting rows are an error naming both files.
pub fn merge(a: MergeArgs) -> Result<()> {
    crate::output::check_writable(&a.out, "--out")?;
    let rows = experiment::merge(&a.inputs)?;
    experiment::write_rows(&a.out, &rows)?;
    eprintln!("wrote {} ({} rows)", a.out.display(), rows.len());
    Ok(())
}

/// A table's text format.
#[derive(ValueEnum, Clone, Copy, Debug)]
pub enum FormatArg {
    /// Markdown.
    Md,
    /// LaTeX tabular.
    Latex,
    /// CSV.
    Csv,
}

/// Which table.
#[derive(ValueEnum, Clone, Copy, Debug)]
pub enum TableArg {
    /// The paper's Table 1 layout, with the exact optimum beside it.
    Table1,
    /// One line per size: medians and gaps per method.
    Sweep,
}

/// Arguments of `report`.
#[derive(Args)]
pub struct ReportArgs {
    /// The result CSV.
    #[arg(value_name = "RUNS.csv")]
    runs: PathBuf,
    /// The text format.
    #[arg(short, long, value_enum, default_value = "md")]
    format: FormatArg,
    /// The table.
    #[arg(long, value_enum, default_value = "table1")]
    table: TableArg,
    /// Sweep only: the methods to show, comma separated, in that order
    /// (default: every method in the CSV).
    #[arg(long, value_name = "M,M,...")]
    methods: Option<String>,
}

fn read_some_rows(path: &std::path::Path) -> Result<Vec<experiment::Row>> {
    if !path.exists() {
        bail!("{}: no such file", path.display());
    }
    let (rows, cut) = experiment::read_rows_noting_cut(path)?;
    if cut {
        eprintln!(
            "warning: {}: its last line has no newline (a run cut mid-write?) and is left out; \
             `diagseq experiment` on the same folder runs it again",
            path.display()
        );
    }
    if rows.is_empty() {
        bail!("{}: no rows", path.display());
    }
    Ok(rows)
}

/// Renders a table from the CSV alone.
pub fn report(a: ReportArgs) -> Result<()> {
    use diagseq_runner::report::{sweep, table1, Format};
    if matches!(a.table, TableArg::Table1) && a.methods.is_some() {
        return Err(crate::args::Usage(
            "--methods applies to --table sweep (table1 has the paper's columns)".into(),
        )
        .into());
    }
    let rows = read_some_rows(&a.runs)?;
    let f = match a.format {
        FormatArg::Md => Format::Markdown,
        FormatArg::Latex => Format::Latex,
        FormatArg::Csv => Format::Csv,
    };
    let methods: Option<Vec<String>> = a
        .methods
        .as_ref()
        .map(|m| m.split(',').map(|s| s.trim().to_string()).collect());
    let text = match a.table {
        TableArg::Table1 => table1(&rows, f),
        TableArg::Sweep => sweep(&rows, f, methods.as_deref()),
    }
    .map_err(|e| anyhow::anyhow!("{}: {e}", a.runs.display()))?;
    print!("{text}");
    Ok(())
}

/// Arguments of `plot`.
#[derive(Args)]
pub struct PlotArgs {
    /// The result CSV.
    #[arg(value_name = "RUNS.csv")]
    runs: PathBuf,
    /// The folder for the charts (created if missing).
    #[arg(short, long, value_name = "DIR")]
    out: PathBuf,
}

/// Whether `path` is an uncertain-outcome trade-off CSV (its header has
/// `misdiagnosis_cost` and `misdiagnosis_probability`) rather than a
/// result CSV.
fn is_tradeoff_csv(path: &std::path::Path) -> Result<bool> {
    let mut r =
        csv::Reader::from_path(path).with_context(|| format!("{}: cannot read", path.display()))?;
    let h = r
        .headers()
        .with_context(|| format!("{}: no CSV header", path.display()))?;
    Ok(h.iter().any(|c| c == "misdiagnosis_cost")
        && h.iter().any(|c| c == "misdiagnosis_probability"))
}

/// Whether `path` is a trace of `solve --trace` (its header has `time_s`,
/// `incumbent` and `bound`).
fn is_trace_csv(path: &std::path::Path) -> Result<bool> {
    let mut r =
        csv::Reader::from_path(path).with_context(|| format!("{}: cannot read", path.display()))?;
    let h = r
        .headers()
        .with_context(|| format!("{}: no CSV header", path.display()))?;
    Ok(["time_s", "incumbent", "bound"]
        .iter()
        .all(|c| h.iter().any(|x| x == *c)))
}

/// Draws the charts of a result CSV.
pub fn plot(a: PlotArgs) -> Result<()> {
    if a.out.exists() && !a.out.is_dir() {
        return Err(args::Usage(format!(
            "-o {}: a file; -o names the folder the charts are written into",
            a.out.display()
        ))
        .into());
    }
    let files = if is_trace_csv(&a.runs)? {
        let rows = diagseq_runner::plot::trace::read(&a.runs)?;
        let name = a
            .runs
            .file_stem()
            .map_or("trace".into(), |s| s.to_string_lossy().into_owned());
        let files = diagseq_runner::plot::trace::charts(&rows, &a.out, &name)?;
        let gap = format!("{name}-gap.svg");
        if !files.is_empty() && !files.iter().any(|f| f.ends_with(&gap)) {
            eprintln!(
                "note: {}: no incumbent and bound at a time, so there is no {name}-gap chart",
                a.runs.display()
            );
        }
        files
    } else if is_tradeoff_csv(&a.runs)? {
        let mut r = csv::Reader::from_path(&a.runs)
            .with_context(|| format!("{}: cannot read", a.runs.display()))?;
        let rows = r
            .deserialize()
            .collect::<Result<Vec<diagseq_runner::plot::tradeoff::TradeoffRow>, _>>()
            .with_context(|| format!("{}: not a trade-off CSV", a.runs.display()))?;
        diagseq_runner::plot::tradeoff::charts(&rows, &a.out)?
    } else {
        let rows = read_some_rows(&a.runs)?;
        diagseq_runner::plot::charts(&rows, &a.out)?
    };
    if files.is_empty() {
        bail!("{}: no rows to plot", a.runs.display());
    }
    for f in files {
        eprintln!("wrote {}", f.display());
    }
    Ok(())
}
