//! `diagseq single-fault-cost`: what the single-fault assumption costs on
//! multi-fault instances (see `diagseq_runner::single_fault`).

use crate::commands::study::{self, Study, StudyArgs};
use crate::output;
use anyhow::Result;
use clap::Args;
use diagseq_core::InstanceData;
use diagseq_runner::single_fault::{compare, groups, SingleFaultRow};
use diagseq_runner::summary::median;
use diagseq_runner::{Method, RunOptions};
use std::path::{Path, PathBuf};

/// Arguments of `single-fault-cost`.
///
/// Multi-fault instances (JSON with `max_faults`): compares the single-fault optimal policy run
/// where several faults occur with the multi-fault optimum; the chart is DIR/single-fault.svg and
/// .png.
#[derive(Args)]
pub struct SingleFaultArgs {
    /// The instances, the method, the outputs.
    #[command(flatten)]
    study: StudyArgs,
}

/// The study behind `single-fault-cost`.
struct This;

impl Study for This {
    type Row = SingleFaultRow;

    fn check(&self, data: &InstanceData, method: Method) -> Result<()> {
        Ok(diagseq_runner::single_fault::check(data, method)?)
    }

    fn check_method(&self, method: Method) -> Result<()> {
        Ok(diagseq_runner::single_fault::check_method(method)?)
    }

    fn header(&self) -> String {
        format!(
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
        )
    }

    fn compare(
        &self,
        data: &InstanceData,
        method: Method,
        opts: &RunOptions,
    ) -> Result<SingleFaultRow> {
        Ok(compare(data, method, opts)?)
    }

    fn line(&self, row: &SingleFaultRow) -> String {
        format!(
            "{:<18} {:>6} {:>6.1}% {:>8.3} {:>9.3} {:>9.3} {:>7.1}% {:>7.1}% {:>7.1}% {:>8.1}% {:>6.1}%{}",
            row.instance,
            row.hypotheses,
            pct(row.p_several),
            row.single_assumed,
            row.single_in_world,
            row.multi_value,
            pct(row.single_correct),
            pct(row.single_incomplete),
            pct(row.single_wrong),
            pct(row.multi_ambiguous),
            pct(row.extra_time),
            if row.multi_status == diagseq_core::Status::Optimal {
                String::new()
            } else {
                format!("  (multi: {})", row.multi_status)
            }
        )
    }

    fn print_medians(&self, rows: &[SingleFaultRow]) {
        print_medians(rows)
    }

    fn chart(&self, rows: &[SingleFaultRow], dir: &Path) -> Result<Vec<PathBuf>> {
        Ok(diagseq_runner::plot::single_fault::chart(rows, dir)?)
    }
}

/// Compares the variants on every instance; prints a table and the
/// medians per size.
pub fn run(a: SingleFaultArgs) -> Result<()> {
    study::run(&This, &a.study)
}

/// A share in percent for the table: what rounds to 0.0 shows as 0.0, not
/// -0.0 (an extra time of -1e-16 between equal values, say).
fn pct(x: f64) -> f64 {
    let v = 100.0 * x;
    if v.abs() < 0.05 {
        0.0
    } else {
        v
    }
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
            pct(median(&rs.iter().map(|r| f(r)).collect::<Vec<_>>()).unwrap_or(f64::NAN))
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
