//! `diagseq pose-savings`: what choosing the pose saves and what software
//! tasks change, on instances with poses (see `diagseq_runner::poses_study`).

use crate::commands::study::{self, Study, StudyArgs};
use crate::output;
use anyhow::Result;
use clap::Args;
use diagseq_core::{InstanceData, Status};
use diagseq_runner::poses_study::{compare, groups, PoseRow};
use diagseq_runner::summary::median;
use diagseq_runner::{Method, RunOptions};
use std::path::{Path, PathBuf};

/// Arguments of `pose-savings`.
///
/// Instances with poses (JSON with `poses`, optionally `stationary`): compares four optima
/// (choosing the pose, always the first pose, the best fixed pose per task, without software
/// tasks); the chart is DIR/pose-savings.svg and .png.
#[derive(Args)]
pub struct PoseSavingsArgs {
    /// The instances, the method, the outputs.
    #[command(flatten)]
    study: StudyArgs,
}

/// The study behind `pose-savings`.
struct This;

impl Study for This {
    type Row = PoseRow;

    fn check(&self, data: &InstanceData, method: Method) -> Result<()> {
        Ok(diagseq_runner::poses_study::check(data, method)?)
    }

    fn header(&self) -> String {
        format!(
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
        )
    }

    fn compare(&self, data: &InstanceData, method: Method, opts: &RunOptions) -> Result<PoseRow> {
        Ok(compare(data, method, opts)?)
    }

    fn line(&self, row: &PoseRow) -> String {
        format!(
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
            not_proven(row)
        )
    }

    fn print_medians(&self, rows: &[PoseRow]) {
        print_medians(rows)
    }

    fn chart(&self, rows: &[PoseRow], dir: &Path) -> Result<Vec<PathBuf>> {
        Ok(diagseq_runner::plot::poses::chart(rows, dir)?)
    }
}

/// Compares the variants on every instance; prints a table and the
/// medians per size.
pub fn run(a: PoseSavingsArgs) -> Result<()> {
    study::run(&This, &a.study)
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
