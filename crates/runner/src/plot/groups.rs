//! A chart of grouped study rows: one point per group and series, the
//! group's median or mean of a row field (in %), joined by lines. The
//! study charts (pose savings, the single-fault cost) are this chart with
//! their own fields and labels.

use super::chart::{self, Chart, Marker, Series, YAxis};
use super::charts::emit;
use super::common::PlotError;
use crate::summary;
use std::path::{Path, PathBuf};

/// How a group's values become its point.
#[derive(Clone, Copy)]
pub(crate) enum Statistic {
    /// The median over the group's rows.
    Median,
    /// The mean over the group's rows.
    Mean,
}

/// A row field drawn as a series (a fraction; drawn in %).
pub(crate) type Field<R> = fn(&R) -> f64;

/// What a grouped chart shows: its file name, texts and series.
pub(crate) struct GroupChart<'a, R> {
    /// The file stem (`DIR/{name}.svg` and `.png`).
    pub name: &'a str,
    /// The chart's title.
    pub title: &'a str,
    /// The description of the x axis (the groups).
    pub x_desc: &'a str,
    /// How a group's values are summarised (also names the y axis).
    pub statistic: Statistic,
    /// Per series, its legend and the row field (a fraction; drawn in %).
    pub series: Vec<(&'a str, Field<R>)>,
}

/// Draws `spec` over `groups` (label, rows) in their order; returns the
/// files written.
pub(crate) fn draw<R>(
    spec: &GroupChart<'_, R>,
    groups: &[(String, Vec<&R>)],
    dir: &Path,
) -> Result<Vec<PathBuf>, PlotError> {
    std::fs::create_dir_all(dir).map_err(|e| PlotError::Io {
        path: dir.to_path_buf(),
        message: e.to_string(),
    })?;
    let stat = |v: &[f64]| match spec.statistic {
        Statistic::Median => summary::median(v),
        Statistic::Mean => summary::mean(v),
    };
    let series = spec
        .series
        .iter()
        .enumerate()
        .map(|(i, (legend, field))| {
            let points = groups
                .iter()
                .enumerate()
                .filter_map(|(x, (_, rs))| {
                    let v: Vec<f64> = rs.iter().map(|r| 100.0 * field(r)).collect();
                    stat(&v).map(|m| (x as f64, m, false))
                })
                .collect();
            Series::new(*legend, i, Marker::Line, points)
        })
        .collect();
    let c = Chart {
        title: spec.title.into(),
        x_desc: spec.x_desc.into(),
        y_desc: match spec.statistic {
            Statistic::Median => "median over instances (%)",
            Statistic::Mean => "mean over instances (%)",
        }
        .into(),
        x_labels: groups.iter().map(|(l, _)| l.clone()).collect(),
        y: YAxis::Linear,
        y_fmt: chart::percent_tick,
        series,
        bars: Vec::new(),
        hollow: "",
    };
    let mut written = Vec::new();
    emit(&c, dir, spec.name, &mut written)?;
    Ok(written)
}
