//! The chart of what the single-fault assumption costs: per group of
//! instances (size, m, fault rate), the mean probability that the
//! single-fault policy names an incomplete or a wrong diagnosis, and the
//! mean extra time a correct multi-fault diagnosis takes.

use super::chart::{self, Chart, Marker, Series, YAxis};
use super::charts::emit;
use super::common::PlotError;
use crate::single_fault::{self, SingleFaultRow};
use crate::summary;
use std::path::{Path, PathBuf};

/// Writes `DIR/single-fault.svg` and `.png`; returns the files written.
pub fn chart(rows: &[SingleFaultRow], dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    std::fs::create_dir_all(dir).map_err(|e| PlotError::Io {
        path: dir.to_path_buf(),
        message: e.to_string(),
    })?;
    // Groups in order of size, then m, then P(>= 2) (the fault rate).
    let groups = single_fault::groups(rows);
    let x_labels: Vec<String> = groups
        .iter()
        .map(|((n, k, m, _), rs)| {
            let p = summary::mean(&rs.iter().map(|r| r.p_several).collect::<Vec<_>>());
            format!("{n}x{k} m={m} P(>=2) {:.0}%", 100.0 * p.unwrap_or(0.0))
        })
        .collect();
    let field = |f: fn(&SingleFaultRow) -> f64| -> Vec<chart::Point> {
        groups
            .values()
            .enumerate()
            .filter_map(|(x, rs)| {
                let v: Vec<f64> = rs.iter().map(|r| 100.0 * f(r)).collect();
                summary::mean(&v).map(|m| (x as f64, m, false))
            })
            .collect()
    };
    let series = vec![
        Series::new(
            "incomplete diagnosis",
            0,
            Marker::Line,
            field(|r| r.single_incomplete),
        ),
        Series::new(
            "wrong diagnosis",
            1,
            Marker::Line,
            field(|r| r.single_wrong),
        ),
        Series::new(
            "extra time, multi-fault policy",
            2,
            Marker::Line,
            field(|r| r.extra_time),
        ),
    ];
    let c = Chart {
        title: "What the single-fault assumption costs".into(),
        x_desc: "instances (tasks x faults, at most m faults, P(two or more))".into(),
        y_desc: "mean over instances (%)".into(),
        x_labels,
        y: YAxis::Linear,
        y_fmt: chart::percent_tick,
        series,
        bars: Vec::new(),
        hollow: "",
    };
    let mut written = Vec::new();
    emit(&c, dir, "single-fault", &mut written)?;
    Ok(written)
}
