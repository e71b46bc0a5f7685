//! `diagseq bench`: medians of a method's wall time over generated instances.

use anyhow::{bail, Result};
use clap::Args;
use diagseq_core::generator::{generate, GeneratorConfig};
use diagseq_runner::{Method, RunOptions};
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
    /// Exact: do not hand over the local-search incumbent.
    #[arg(long)]
    no_incumbent: bool,
    /// A time limit per run, in seconds.
    #[arg(long, value_name = "SECONDS", value_parser = crate::args::seconds, allow_hyphen_values = true)]
    time_limit: Option<f64>,
}

pub(crate) fn peak_rss_mb() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

pub(crate) fn run(a: BenchArgs) -> Result<()> {
    let method = Method::parse(&a.method).map_err(anyhow::Error::msg)?;
    let mut opts = RunOptions::default();
    opts.switches.incumbent = !a.no_incumbent;
    opts.time_limit = a.time_limit.map(std::time::Duration::from_secs_f64);
    println!(
        "method {} seed {} instances {} (minimum of {} runs each)",
        method.name(),
        a.seed,
        a.instances,
        a.repeat.max(1)
    );
    println!(
        "{:>8} {:>12} {:>12} {:>12} {:>10} {:>12} {:>12}",
        "size", "median_ms", "min_ms", "max_ms", "optimal", "max_gap_%", "peak_rss_mb"
    );
    for size in a.sizes.split(',') {
        let Some((n, k)) = size.split_once('x') else {
            bail!("--sizes: {size:?} is not NxK")
        };
        let (n, k): (usize, usize) = (n.trim().parse()?, k.trim().parse()?);
        let cfg = GeneratorConfig::new(n, k, a.seed);
        let mut times = Vec::new();
        let mut optimal = 0;
        let mut max_gap: f64 = 0.0;
        for i in 1..=a.instances {
            let inst = generate(&cfg, i)?;
            let mut best = f64::INFINITY;
            for _ in 0..a.repeat.max(1) {
                let t = Instant::now();
                let o = diagseq_runner::run(&inst, method, &opts)?;
                best = best.min(t.elapsed().as_secs_f64());
                if o.status == diagseq_core::Status::Optimal {
                    optimal += 1;
                }
                if let (Some(v), Some(lb)) = (o.value, o.lower_bound) {
                    if v > 0.0 {
                        max_gap = max_gap.max(100.0 * (v - lb).max(0.0) / v);
                    }
                }
            }
            times.push(best * 1e3);
        }
        times.sort_by(|x, y| x.total_cmp(y));
        let median = if times.len() % 2 == 1 {
            times[times.len() / 2]
        } else {
            (times[times.len() / 2 - 1] + times[times.len() / 2]) / 2.0
        };
        println!(
            "{:>8} {:>12.3} {:>12.3} {:>12.3} {:>10} {:>12.4} {:>12.0}",
            size,
            median,
            times[0],
            times[times.len() - 1],
            optimal / a.repeat.max(1),
            max_gap,
            peak_rss_mb().unwrap_or(f64::NAN)
        );
    }
    Ok(())
}
