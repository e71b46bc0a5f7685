//! `diagseq bench`: medians of a method's wall time over generated instances,
//! with one progress line per instance on stderr when it is not a terminal
//! (a log file, a Slurm job), and the largest gap of a run to its own bound
//! ("–" for a method without a bound).

use crate::args::applies;
use crate::model_args::ModelArgs;
use anyhow::Result;
use clap::Args;
use diagseq_runner::{report, summary, Method, RunOptions};
use std::io::IsTerminal;
use std::time::Instant;

#[derive(Args)]
pub(crate) struct BenchArgs {
    /// The method to time (ls includes its EPC start).
    #[arg(long, default_value = "ls")]
    method: String,
    /// Sizes as NxK, comma separated.
    #[arg(long, default_value = "10x10,25x40,40x80")]
    sizes: String,
    /// Instances per size.
    #[arg(long, default_value_t = 10, value_parser = crate::args::positive)]
    instances: usize,
    /// The generator's seed of the instances.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Repetitions per instance (the minimum is kept, to reduce noise).
    #[arg(long, default_value_t = 3, value_parser = crate::args::positive)]
    repeat: usize,
    /// Exact: do not hand over the local-search incumbent (exact only).
    #[arg(long)]
    no_incumbent: bool,
    /// Exact: under a time limit, do not ask the rollout for a better
    /// incumbent when the plain search has not finished at half the limit.
    #[arg(long)]
    no_improver: bool,
    /// How the instances are drawn (the flags of `generate`).
    #[command(flatten)]
    model: ModelArgs,
    /// A time limit per run, in seconds (not for the fixed sequences).
    #[arg(long, value_name = "SECONDS", value_parser = crate::args::seconds, allow_hyphen_values = true)]
    time_limit: Option<f64>,
    /// Exact: the state store's memory limit in MB (with a time limit the
    /// store evicts there instead of stopping); milp: the largest model
    /// built (its estimated memory). Refused for the other methods.
    #[arg(long, value_name = "MB", value_parser = crate::args::megabytes, allow_hyphen_values = true)]
    memory_limit: Option<u64>,
    /// Exact: 2 runs the two-thread portfolio (default 1); milp: HiGHS's
    /// threads. Refused for the other methods, which run on one thread.
    #[arg(long, value_name = "N", value_parser = crate::args::positive, allow_hyphen_values = true)]
    threads: Option<usize>,
}

pub(crate) fn peak_rss_mb() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

/// One size's measurements.
struct SizeResult {
    /// Per instance, the fastest of the repetitions (ms).
    times_ms: Vec<f64>,
    /// Instances whose runs proved optimality.
    optimal: usize,
    /// The largest bound gap (%) over the runs; `None` when no run has a
    /// bound (local search, EPC, the fixed sequences).
    max_gap: Option<f64>,
    /// Per instance, the last run's bound gap (for the median).
    gaps: Vec<f64>,
}

fn bench_size(
    a: &BenchArgs,
    method: Method,
    opts: &RunOptions,
    size: &str,
    n: usize,
    k: usize,
) -> Result<SizeResult> {
    let cfg = a.model.config(n, k, a.seed)?;
    let progress = !std::io::stderr().is_terminal();
    let mut r = SizeResult {
        times_ms: Vec::new(),
        optimal: 0,
        max_gap: None,
        gaps: Vec::new(),
    };
    for i in 1..=a.instances {
        let inst = a.model.instance(&cfg, i)?;
        let mut best = f64::INFINITY;
        let mut last = None;
        for _ in 0..a.repeat.max(1) {
            let t = Instant::now();
            let o = diagseq_runner::run(&inst, method, opts)?;
            best = best.min(t.elapsed().as_secs_f64());
            if let Some(g) = summary::bound_gap(o.value, o.lower_bound) {
                r.max_gap = Some(r.max_gap.map_or(g, |m: f64| m.max(g)));
            }
            last = Some(o);
        }
        if let Some(g) = last
            .as_ref()
            .and_then(|o| summary::bound_gap(o.value, o.lower_bound))
        {
            r.gaps.push(g);
        }
        if last
            .as_ref()
            .is_some_and(|o| o.status == diagseq_core::Status::Optimal)
        {
            r.optimal += 1;
        }
        if progress {
            let (value, status, bound) = last
                .map(|o| {
                    (
                        o.value.map_or("–".into(), |v| format!("{v:.4}")),
                        o.status.as_str(),
                        o.lower_bound.map_or("–".into(), |v| format!("{v:.4}")),
                    )
                })
                .unwrap_or(("–".into(), "–", "–".into()));
            eprintln!(
                "bench: {size} instance {i}/{}: {}, value {value}, bound {bound}, {status}",
                a.instances,
                report::duration(best)
            );
        }
        r.times_ms.push(best * 1e3);
    }
    Ok(r)
}

/// Refuses a flag the method does not take, as `solve` does (exit 2, the
/// flag and the method named), before anything is generated or printed.
fn check_flags(a: &BenchArgs, method: Method) -> Result<()> {
    let (exact, milp) = (
        method == Method::Exact,
        matches!(method, Method::Milp { .. }),
    );
    applies(
        a.time_limit.is_some(),
        "--time-limit",
        method.takes_time_limit(),
        method,
        "every method but the fixed sequences",
    )?;
    applies(
        a.memory_limit.is_some(),
        "--memory-limit",
        exact || milp,
        method,
        "exact and milp",
    )?;
    applies(
        a.threads.is_some(),
        "--threads",
        exact || milp,
        method,
        "exact and milp",
    )?;
    applies(a.no_incumbent, "--no-incumbent", exact, method, "exact")?;
    applies(a.no_improver, "--no-improver", exact, method, "exact")
}

pub(crate) fn run(a: BenchArgs) -> Result<()> {
    let method =
        Method::parse(&a.method).map_err(|e| crate::args::Usage(format!("--method: {e}")))?;
    check_flags(&a, method)?;
    // Every size is read before anything is printed.
    let mut sizes = Vec::new();
    for size in a.sizes.split(',') {
        let parsed = size.split_once('x').and_then(|(n, k)| {
            Some((
                n.trim().parse::<usize>().ok()?,
                k.trim().parse::<usize>().ok()?,
            ))
        });
        match parsed {
            Some((n, k)) => sizes.push((size, n, k)),
            None => {
                return Err(crate::args::Usage(format!(
                    "--sizes: {size:?} is not NxK (e.g. 10x10)"
                ))
                .into())
            }
        }
    }
    // Every size's model is checked before anything is printed, and the
    // method against the model (the first size's first instance: every
    // instance of a bench has the same model fields).
    for (_, n, k) in &sizes {
        a.model.config(*n, *k, a.seed)?;
    }
    if let Some((_, n, k)) = sizes.first() {
        let inst = a.model.instance(&a.model.config(*n, *k, a.seed)?, 1)?;
        diagseq_runner::methods::check_supported(&inst, method)?;
    }
    let mut opts = RunOptions::default();
    opts.switches.incumbent = !a.no_incumbent;
    opts.switches.improver = !a.no_improver;
    // Validated at the edge (crate::args::seconds).
    opts.time_limit = a.time_limit.map(std::time::Duration::from_secs_f64);
    opts.memory_limit_bytes = a.memory_limit.map(|mb| mb * 1024 * 1024);
    if let Some(t) = a.threads {
        if method == Method::Exact && t > 2 {
            return Err(crate::args::Usage(format!(
                "--threads {t}: the exact solver uses 1 or 2 threads"
            ))
            .into());
        }
        opts.threads = t as u32;
    }
    println!(
        "method {} seed {} instances {} (minimum of {} runs each){}",
        method.name(),
        a.seed,
        a.instances,
        a.repeat.max(1),
        a.model.describe(),
    );
    println!(
        "{:>8} {:>12} {:>12} {:>12} {:>10} {:>12} {:>12} {:>12}",
        "size",
        "median_ms",
        "min_ms",
        "max_ms",
        "optimal",
        "max_gap_%",
        "peak_rss_mb",
        "median_gap_%"
    );
    for (size, n, k) in sizes {
        let r = bench_size(&a, method, &opts, size, n, k)?;
        let t = &r.times_ms;
        println!(
            "{:>8} {:>12.3} {:>12.3} {:>12.3} {:>10} {:>12} {:>12.0} {:>12}",
            size,
            summary::median(t).unwrap_or(f64::NAN),
            t.iter().copied().reduce(f64::min).unwrap_or(f64::NAN),
            summary::max(t).unwrap_or(f64::NAN),
            r.optimal,
            r.max_gap
                .map_or("–".to_string(), |g| format!("{:.4}", 100.0 * g)),
            peak_rss_mb().unwrap_or(f64::NAN),
            summary::median(&r.gaps).map_or("–".to_string(), |g| format!("{:.4}", 100.0 * g)),
        );
    }
    Ok(())
}
