//! `diagseq pose-savings`: what choosing the pose saves and what software
//! tasks change, on instances with poses (see `diagseq_runner::poses_study`).

use crate::args;
use crate::commands::solve::method_parser;
use crate::output;
use anyhow::{Context, Result};
use clap::Args;
use diagseq_core::{json, Status};
use diagseq_runner::poses_study::{compare, groups, PoseRow};
use diagseq_runner::summary::median;
use diagseq_runner::{Method, RunOptions};
use std::path::PathBuf;
use std::time::Duration;

/// Arguments of `pose-savings`.
#[derive(Args)]
pub struct PoseSavingsArgs {
    /// Instances with poses (JSON with `poses`, optionally `stationary`).
    #[arg(value_name = "INSTANCE", required = true)]
    instances: Vec<PathBuf>,
    /// The method that solves all four instances (exact proves them optimal).
    #[arg(short, long, default_value = "exact", value_parser = method_parser, value_name = "METHOD")]
    method: Method,
    /// Wall-clock limit per solve, in seconds.
    #[arg(short, long, value_name = "SECONDS", value_parser = args::duration, allow_hyphen_values = true)]
    time_limit: Option<Duration>,
    /// Write one CSV row per instance to FILE.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Draw the chart DIR/pose-savings.svg and .png.
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
}

/// Compares the four optima on every instance; prints a table and the
/// medians per size.
pub fn run(a: PoseSavingsArgs) -> Result<()> {
    if let Some(p) = &a.csv {
        output::check_writable(p, "--csv")?;
    }
    let opts = RunOptions {
        time_limit: a.time_limit,
        ..RunOptions::default()
    };
    let mut rows = Vec::new();
    output::line(&format!(
        "{:<18} {:>5} {:>4} {:>9} {:>9} {:>9} {:>8} {:>9} {:>7} {:>7} {:>8} {:>7} {:>6}",
        "instance",
        "poses",
        "soft",
        "choose",
        "first",
        "fixed",
        "rule",
        "no soft",
        "vs 1st",
        "vs fix",
        "software",
        "P(soft)",
        "soft/k"
    ));
    for path in &a.instances {
        let text = json::read_text(path)?;
        let data = json::instance_data_from_str(&text, path)?;
        let row = compare(&data, a.method, &opts).with_context(|| format!("{}", path.display()))?;
        output::line(&format!(
            "{:<18} {:>5} {:>4} {:>9.3} {:>9.3} {:>9.3} {:>8} {:>9.3} {:>6.1}% {:>6.1}% {:>7.1}% {:>6.1}% {:>6.2}{}",
            row.instance,
            row.poses,
            row.stationary,
            row.value_choose,
            row.value_first,
            row.value_fixed,
            row.fixed_rule,
            row.value_no_stationary,
            100.0 * row.saving_first,
            100.0 * row.saving_fixed,
            100.0 * row.software_effect,
            100.0 * row.p_stationary,
            row.mean_stationary,
            not_proven(&row)
        ));
        rows.push(row);
    }
    print_medians(&rows);
    if let Some(p) = &a.csv {
        let mut w = csv::Writer::from_writer(Vec::new());
        for r in &rows {
            w.serialize(r)?;
        }
        let bytes = w.into_inner().map_err(|e| anyhow::anyhow!("{e}"))?;
        diagseq_core::write::write_atomic(p, &bytes)?;
    }
    if let Some(dir) = &a.plot {
        for f in diagseq_runner::plot::poses::chart(&rows, dir)? {
            eprintln!("wrote {}", f.display());
        }
    }
    Ok(())
}

/// `  (first: time_limit, ...)` for the solves not proven optimal.
fn not_proven(r: &PoseRow) -> String {
    let s: Vec<String> = [
        ("choose", r.status_choose),
        ("first", r.status_first),
        ("fixed", r.status_fixed),
        ("no soft", r.status_no_stationary),
    ]
    .iter()
    .filter(|(_, s)| *s != Status::Optimal)
    .map(|(w, s)| format!("{w}: {s}"))
    .collect();
    if s.is_empty() {
        String::new()
    } else {
        format!("  ({})", s.join(", "))
    }
}

/// Medians per size.
fn print_medians(rows: &[PoseRow]) {
    output::line("");
    output::line(&format!(
        "{:<12} {:>3} {:>7} {:>7} {:>8} {:>7} {:>6} {:>8} {:>7}",
        "medians", "n", "vs 1st", "vs fix", "software", "P(soft)", "soft/k", "proven", "time"
    ));
    for ((n, k, s), rs) in groups(rows) {
        let med = |f: fn(&PoseRow) -> f64| {
            median(&rs.iter().map(|r| f(r)).collect::<Vec<_>>()).unwrap_or(f64::NAN)
        };
        let proven = rs.iter().filter(|r| not_proven(r).is_empty()).count();
        output::line(&format!(
            "{:<12} {:>3} {:>6.1}% {:>6.1}% {:>7.1}% {:>6.1}% {:>6.2} {:>5}/{:<2} {:>6.2}s",
            format!("{n}x{k}+{s}"),
            rs.len(),
            100.0 * med(|r| r.saving_first),
            100.0 * med(|r| r.saving_fixed),
            100.0 * med(|r| r.software_effect),
            100.0 * med(|r| r.p_stationary),
            med(|r| r.mean_stationary),
            proven,
            rs.len(),
            med(|r| r.time_s),
        ));
    }
}
