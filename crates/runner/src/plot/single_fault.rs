//! The chart of what the single-fault assumption costs: per group of
//! instances (size, m, fault rate), the mean probability that the
//! single-fault policy names an incomplete or a wrong diagnosis, and the
//! mean extra time a correct multi-fault diagnosis takes.

use super::common::PlotError;
use super::groups::{draw, GroupChart, Statistic};
use crate::single_fault::{self, SingleFaultRow};
use crate::summary;
use std::path::{Path, PathBuf};

/// Writes `DIR/single-fault.svg` and `.png`; returns the files written.
pub fn chart(rows: &[SingleFaultRow], dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    // Groups in order of size, then m, then P(>= 2) (the fault rate).
    let groups: Vec<(String, Vec<&SingleFaultRow>)> = single_fault::groups(rows)
        .into_iter()
        .map(|((n, k, m, _), rs)| {
            let p = summary::mean(&rs.iter().map(|r| r.p_several).collect::<Vec<_>>());
            let label = format!("{n}x{k} m={m} P(>=2) {:.0}%", 100.0 * p.unwrap_or(0.0));
            (label, rs)
        })
        .collect();
    let spec = GroupChart {
        name: "single-fault",
        title: "What the single-fault assumption costs",
        x_desc: "instances (tasks x faults, at most m faults, P(two or more))",
        statistic: Statistic::Mean,
        series: vec![
            ("incomplete diagnosis", |r: &SingleFaultRow| {
                r.single_incomplete
            }),
            ("wrong diagnosis", |r: &SingleFaultRow| r.single_wrong),
            ("extra time, multi-fault policy", |r: &SingleFaultRow| {
                r.extra_time
            }),
        ],
    };
    draw(&spec, &groups, dir)
}
