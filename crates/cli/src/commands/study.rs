//! What the study commands (`single-fault-cost`, `pose-savings`) share:
//! their arguments, and the loop that solves every instance file, prints a
//! line per instance, writes the CSV and draws the chart.

use crate::args;
use crate::commands::solve::method_parser;
use crate::output;
use anyhow::{Context, Result};
use clap::Args;
use diagseq_core::{json, InstanceData};
use diagseq_runner::{Method, RunOptions};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// The arguments every study takes.
#[derive(Args)]
pub struct StudyArgs {
    /// The instance files (JSON).
    #[arg(value_name = "INSTANCE", required = true)]
    instances: Vec<PathBuf>,
    /// The method that solves every variant (exact proves them optimal).
    #[arg(short, long, default_value = "exact", value_parser = method_parser, value_name = "METHOD")]
    method: Method,
    /// Wall-clock limit per solve, in seconds.
    #[arg(short, long, value_name = "SECONDS", value_parser = args::duration, allow_hyphen_values = true)]
    time_limit: Option<Duration>,
    /// Write one CSV row per instance to FILE.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Draw the study's chart into DIR (SVG and PNG).
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
}

/// One study: how it compares an instance and how it prints and draws
/// the rows.
pub(crate) trait Study {
    /// One instance's measurements (a CSV row).
    type Row: Serialize;
    /// The table's header line.
    fn header(&self) -> String;
    /// Refuses an instance the study cannot compare with `method` (checked
    /// for every instance before the header is printed).
    fn check(&self, data: &InstanceData, method: Method) -> Result<()>;
    /// Refuses a method the study cannot use (before any instance is read).
    fn check_method(&self, _method: Method) -> Result<()> {
        Ok(())
    }
    /// Solves and compares the variants of one instance.
    fn compare(&self, data: &InstanceData, method: Method, opts: &RunOptions) -> Result<Self::Row>;
    /// The table's line of one row.
    fn line(&self, row: &Self::Row) -> String;
    /// The medians table, printed after the rows.
    fn print_medians(&self, rows: &[Self::Row]);
    /// Draws the chart into `dir`; returns the files written.
    fn chart(&self, rows: &[Self::Row], dir: &Path) -> Result<Vec<PathBuf>>;
}

/// Runs `study` on every instance of `a`: a table line per instance, the
/// medians, then the CSV and the chart when asked for.
pub(crate) fn run<S: Study>(study: &S, a: &StudyArgs) -> Result<()> {
    study.check_method(a.method)?;
    if let Some(p) = &a.csv {
        output::check_writable(p, "--csv")?;
    }
    if a.csv.is_some() || a.plot.is_some() {
        // Its files are written at the end: a reader of the table that
        // stops early (`| head`) must not lose them.
        output::outlive_closed_stdout();
    }
    let opts = RunOptions {
        time_limit: a.time_limit,
        ..RunOptions::default()
    };
    // Every instance is read and checked before anything is printed.
    let mut datas = Vec::new();
    for path in &a.instances {
        let text = json::read_text(path)?;
        let data = json::instance_data_from_str(&text, path)?;
        study
            .check(&data, a.method)
            .with_context(|| format!("{}", path.display()))?;
        datas.push(data);
    }
    // After the instances' checks (a refused study leaves no folder),
    // before any work.
    if let Some(dir) = &a.plot {
        output::check_dir_writable(dir, "--plot")?;
    }
    let mut rows = Vec::new();
    output::line(&study.header());
    for (path, data) in a.instances.iter().zip(&datas) {
        let row = study
            .compare(data, a.method, &opts)
            .with_context(|| format!("{}", path.display()))?;
        output::line(&study.line(&row));
        rows.push(row);
    }
    study.print_medians(&rows);
    if let Some(p) = &a.csv {
        let mut w = csv::Writer::from_writer(Vec::new());
        for r in &rows {
            w.serialize(r)?;
        }
        let bytes = w.into_inner().map_err(|e| anyhow::anyhow!("{e}"))?;
        diagseq_core::write::write_atomic(p, &bytes)?;
    }
    if let Some(dir) = &a.plot {
        for f in study.chart(&rows, dir)? {
            output::note(&format!("wrote {}", f.display()));
        }
    }
    Ok(())
}
