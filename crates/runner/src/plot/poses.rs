//! The chart of what choosing the pose saves: per size, the median saving
//! of choosing the pose per vertex over always the first pose and over the
//! best single pose per task fixed in advance, and the median effect of the
//! software tasks ((d - a) / d).

use super::common::PlotError;
use super::groups::{draw, GroupChart, Statistic};
use crate::poses_study::{self, PoseRow};
use std::path::{Path, PathBuf};

/// Writes `DIR/pose-savings.svg` and `.png`; returns the files written.
pub fn chart(rows: &[PoseRow], dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let groups: Vec<(String, Vec<&PoseRow>)> = poses_study::groups(rows)
        .into_iter()
        .map(|((n, k, s), rs)| (format!("{n}x{k}+{s}"), rs))
        .collect();
    let spec = GroupChart {
        name: "pose-savings",
        title: "What choosing the pose saves",
        x_desc: "instances (robotic tasks x faults + stationary tasks)",
        statistic: Statistic::Median,
        series: vec![
            ("saving over the first pose", |r: &PoseRow| r.saving_first),
            ("saving over the best fixed pose", |r: &PoseRow| {
                r.saving_fixed
            }),
            ("effect of the software tasks", |r: &PoseRow| {
                r.software_effect
            }),
        ],
    };
    draw(&spec, &groups, dir)
}
