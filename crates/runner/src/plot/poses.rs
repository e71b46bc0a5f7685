//! The chart of what choosing the pose saves: per size, the median saving
//! of choosing the pose per vertex over always the first pose and over the
//! best single pose per task fixed in advance, and the median effect of the
//! software tasks ((d - a) / d).

use super::chart::{self, Chart, Marker, Series, YAxis};
use super::charts::emit;
use super::common::PlotError;
use crate::poses_study::{self, PoseRow};
use crate::summary;
use std::path::{Path, PathBuf};

/// Writes `DIR/pose-savings.svg` and `.png`; returns the files written.
pub fn chart(rows: &[PoseRow], dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    std::fs::create_dir_all(dir).map_err(|e| PlotError::Io {
        path: dir.to_path_buf(),
        message: e.to_string(),
    })?;
    let groups = poses_study::groups(rows);
    let x_labels: Vec<String> = groups
        .keys()
        .map(|(n, k, s)| format!("{n}x{k}+{s}"))
        .collect();
    let field = |f: fn(&PoseRow) -> f64| -> Vec<chart::Point> {
        groups
            .values()
            .enumerate()
            .filter_map(|(x, rs)| {
                let v: Vec<f64> = rs.iter().map(|r| 100.0 * f(r)).collect();
                summary::median(&v).map(|m| (x as f64, m, false))
            })
            .collect()
    };
    let series = vec![
        Series::new(
            "saving over the first pose",
            0,
            Marker::Line,
            field(|r| r.saving_first),
        ),
        Series::new(
            "saving over the best fixed pose",
            1,
            Marker::Line,
            field(|r| r.saving_fixed),
        ),
        Series::new(
            "effect of the software tasks",
            2,
            Marker::Line,
            field(|r| r.software_effect),
        ),
    ];
    let c = Chart {
        title: "What choosing the pose saves".into(),
        x_desc: "instances (robotic tasks x faults + stationary tasks)".into(),
        y_desc: "median over instances (%)".into(),
        x_labels,
        y: YAxis::Linear,
        y_fmt: chart::percent_tick,
        series,
        bars: Vec::new(),
        hollow: "",
    };
    let mut written = Vec::new();
    emit(&c, dir, "pose-savings", &mut written)?;
    Ok(written)
}
