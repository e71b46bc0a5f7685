//! `diagseq single-fault-cost`: what the single-fault assumption costs on
//! multi-fault instances (see `diagseq_runner::single_fault`).

use crate::args;
use crate::commands::solve::method_parser;
use crate::output;
use anyhow::{Context, Result};
use clap::Args;
use diagseq_core::json;
use diagseq_runner::single_fault::{compare, groups, SingleFaultRow};
use diagseq_runner::summary::median;
use diagseq_runner::{Method, RunOptions};
use std::path::PathBuf;
use std::time::Duration;

/// Arguments of `single-fault-cost`.
#[derive(Args)]
pub struct SingleFaultArgs {
    /// Multi-fault instances (JSON with `max_faults`).
    #[arg(value_name = "INSTANCE", required = true)]
    instances: Vec<PathBuf>,
    /// The method that builds both policies (exact proves them optimal).
    #[arg(short, long, default_value = "exact", value_parser = method_parser, value_name = "METHOD")]
    method: Method,
    /// Wall-clock limit per solve, in seconds.
    #[arg(short, long, value_name = "SECONDS", value_parser = args::duration, allow_hyphen_values = true)]
    time_limit: Option<Duration>,
    /// Write one CSV row per instance to FILE.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Draw the chart DIR/single-fault.svg and .png.
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
}

/// Compares both policies on every instance; prints a table and the
/// medians per size.
pub fn run(a: SingleFaultArgs) -> Result<()> {
    if let Some(p) = &a.csv {
        output::check_writable(p, "--csv")?;
    }
    let opts = RunOptions {
        time_limit: a.time_limit,
        ..RunOptions::default()
    };
    let mut rows = Vec::new();
    output::line(&format!(
        "{:<18} {:>6} {:>7} {:>8} {:>9} {:>9} {:>8} {:>8} {:>8} {:>9} {:>7}",
        "instance",
        "hyps",
        "P(>=2)",
        "assumed",
        "in world",
        "multi",
        "correct",
        "incompl",
        "wrong",
        "ambiguous",
        "extra"
    ));
    for path in &a.instances {
        let text = json::read_text(path)?;
        let data = json::instance_data_from_str(&text, path)?;
        let row = compare(&data, a.method, &opts).with_context(|| format!("{}", path.display()))?;
        output::line(&format!(
            "{:<18} {:>6} {:>6.1}% {:>8.3} {:>9.3} {:>9.3} {:>7.1}% {:>7.1}% {:>7.1}% {:>8.1}% {:>6.1}%{}",
            row.instance,
            row.hypotheses,
            100.0 * row.p_several,
            row.single_assumed,
            row.single_in_world,
            row.multi_value,
            100.0 * row.single_correct,
            100.0 * row.single_incomplete,
            100.0 * row.single_wrong,
            100.0 * row.multi_ambiguous,
            100.0 * row.extra_time,
            if row.multi_status == diagseq_core::Status::Optimal {
                String::new()
            } else {
                format!("  (multi: {})", row.multi_status)
            }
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
        for f in diagseq_runner::plot::single_fault::chart(&rows, dir)? {
            eprintln!("wrote {}", f.display());
        }
    }
    Ok(())
}

/// Medians per (tasks, faults, max_faults).
fn print_medians(rows: &[SingleFaultRow]) {
    let by = groups(rows);
    output::line("");
    output::line(&format!(
        "{:<20} {:>3} {:>8} {:>8} {:>8} {:>8} {:>9} {:>7}",
        "medians", "n", "P(>=2)", "correct", "incompl", "wrong", "ambiguous", "extra"
    ));
    for ((n, k, m, rate), rs) in by {
        let med = |f: fn(&SingleFaultRow) -> f64| {
            median(&rs.iter().map(|r| f(r)).collect::<Vec<_>>()).unwrap_or(f64::NAN) * 100.0
        };
        output::line(&format!(
            "{:<20} {:>3} {:>7.1}% {:>7.1}% {:>7.1}% {:>7.1}% {:>8.1}% {:>6.1}%",
            format!("{n}x{k} m={m} r={:.2}", rate as f64 / 100.0),
            rs.len(),
            med(|r| r.p_several),
            med(|r| r.single_correct),
            med(|r| r.single_incomplete),
            med(|r| r.single_wrong),
            med(|r| r.multi_ambiguous),
            med(|r| r.extra_time),
        ));
    }
}
