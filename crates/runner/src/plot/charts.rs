//! The charts of a result CSV, per size and method: median time, mean gap
//! to the proven optimum and the savings of the exact optimum over the
//! fixed sequences; and, through the `milp` module, the MILP charts.

use super::chart::{self, Chart, Marker, Point, Series, YAxis};
use super::common::PlotError;
use crate::experiment::Row;
use crate::summary::{self, InstanceRuns};
use std::path::{Path, PathBuf};

/// Instances per size, as [`summary::by_size`] gives them.
pub(crate) type Sizes<'a> = [((usize, usize), Vec<InstanceRuns<'a>>)];

/// What a hollow marker means on the per-size charts.
const SOME_AT_LIMIT: &str = "some runs of that size stopped\nat their time limit (limit)";

/// The smallest gap the gap chart resolves (%): a gap at or below it is
/// drawn on the bottom line, marked "0".
const GAP_FLOOR: f64 = 1e-3;

/// The x offset of series `i` of `n`, so equal values do not hide each
/// other.
fn dodge(i: usize, n: usize) -> f64 {
    if n <= 1 {
        0.0
    } else {
        (i as f64 - (n - 1) as f64 / 2.0) * (0.7 / n as f64).min(0.1)
    }
}

/// Per size with data: (x, the metric's samples, whether a run behind them
/// stopped at a limit).
fn per_size(
    sizes: &Sizes<'_>,
    method: &str,
    metric: impl Fn(&InstanceRuns<'_>) -> Option<f64>,
) -> Vec<(usize, Vec<f64>, bool)> {
    sizes
        .iter()
        .enumerate()
        .filter_map(|(x, (_, list))| {
            let with: Vec<&InstanceRuns<'_>> =
                list.iter().filter(|i| metric(i).is_some()).collect();
            let limited = with
                .iter()
                .any(|i| i.get(method).is_some_and(summary::hit_limit));
            let v: Vec<f64> = with.iter().filter_map(|i| metric(i)).collect();
            (!v.is_empty()).then_some((x, v, limited))
        })
        .collect()
}

/// One line per method over the sizes: `aggregate` of `metric` per size,
/// dodged apart when `dodged`, labelled by `name`.
fn lines(
    sizes: &Sizes<'_>,
    methods: &[&str],
    dodged: bool,
    metric: impl Fn(&InstanceRuns<'_>, &str) -> Option<f64>,
    aggregate: fn(&[f64]) -> Option<f64>,
    name: impl Fn(&str) -> String,
) -> Vec<Series> {
    let n = if dodged { methods.len() } else { 1 };
    methods
        .iter()
        .enumerate()
        .map(|(si, m)| {
            let pts: Vec<Point> = per_size(sizes, m, |i| metric(i, m))
                .into_iter()
                .filter_map(|(x, v, lim)| Some((x as f64 + dodge(si, n), aggregate(&v)?, lim)))
                .collect();
            Series::new(name(m), si, Marker::Line, pts)
        })
        .collect()
}

/// A per-size chart with the common x axis and limit legend.
fn per_size_chart(
    title: &str,
    y_desc: String,
    y: YAxis,
    y_fmt: fn(f64, usize) -> String,
    x_labels: &[String],
    series: Vec<Series>,
) -> Chart {
    Chart {
        title: title.into(),
        x_desc: "instance size (tasks x faults)".into(),
        y_desc,
        x_labels: x_labels.to_vec(),
        y,
        y_fmt,
        series,
        bars: Vec::new(),
        hollow: SOME_AT_LIMIT,
    }
}

fn time_chart(sizes: &Sizes<'_>, methods: &[&str], x_labels: &[String]) -> Chart {
    let time = |i: &InstanceRuns<'_>, m: &str| {
        i.get(m)
            .filter(|r| !summary::is_error(r))
            .map(|r| r.time_s.max(1e-7))
    };
    let series = lines(sizes, methods, true, time, summary::median, str::to_string);
    let y_desc = "median wall time per instance (log scale)".into();
    let y = YAxis::Log { floor: None };
    per_size_chart(
        "Median wall time per method and size",
        y_desc,
        y,
        chart::seconds_tick,
        x_labels,
        series,
    )
}

fn gap_chart(sizes: &Sizes<'_>, methods: &[&str], x_labels: &[String]) -> Chart {
    let heur: Vec<&str> = methods
        .iter()
        .copied()
        .filter(|m| *m != "exact" && !m.starts_with("fixed"))
        .collect();
    let gap = |i: &InstanceRuns<'_>, m: &str| i.gap_to_optimum(m).map(|g| 100.0 * g);
    let series = lines(sizes, &heur, true, gap, summary::mean, str::to_string);
    let y_desc = format!("mean (value - optimum) / optimum (log; 0 = below {GAP_FLOOR} %)");
    let y = YAxis::Log {
        floor: Some(GAP_FLOOR),
    };
    per_size_chart(
        "Mean gap to the proven optimum",
        y_desc,
        y,
        chart::percent_tick,
        x_labels,
        series,
    )
}

fn savings_chart(sizes: &Sizes<'_>, x_labels: &[String]) -> Chart {
    let save = |i: &InstanceRuns<'_>, base: &str| {
        summary::saving(i.value(base)?, i.optimum()?).map(|s| 100.0 * s)
    };
    let name = |base: &str| format!("exact optimum vs {base}");
    let series = lines(
        sizes,
        &["fixed-full", "fixed-stop"],
        false,
        save,
        summary::mean,
        name,
    );
    let title = "Expected duration the exact optimum saves over a fixed sequence";
    let y_desc = "mean (fixed - optimum) / fixed (%)".into();
    per_size_chart(
        title,
        y_desc,
        YAxis::Linear,
        chart::percent_tick,
        x_labels,
        series,
    )
}

/// Writes `c` as `DIR/NAME.svg` and `DIR/NAME.png` unless it is empty.
pub(crate) fn emit(
    c: &Chart,
    dir: &Path,
    name: &str,
    written: &mut Vec<PathBuf>,
) -> Result<(), PlotError> {
    if c.is_empty() {
        return Ok(());
    }
    for ext in ["svg", "png"] {
        let p = dir.join(format!("{name}.{ext}"));
        chart::draw(c, &p)?;
        written.push(p);
    }
    Ok(())
}

/// The charts of a result CSV, each as `DIR/NAME.svg` and `DIR/NAME.png`,
/// for the ones the rows have data for: `time` (median time per method and
/// size, log scale), `gap` (mean gap to the proven optimum, log scale),
/// `savings` (the exact optimum against the fixed sequences) and
/// `milp-NxK` (per instance up to 10x10: the MILP's incumbent and bound,
/// local search and the optimum). A median or mean over runs of which some
/// stopped at their time limit is drawn hollow. Returns the files written.
pub fn charts(rows: &[Row], dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    std::fs::create_dir_all(dir).map_err(|e| PlotError::Io {
        path: dir.to_path_buf(),
        message: e.to_string(),
    })?;
    let sizes = summary::by_size(rows);
    let x_labels: Vec<String> = sizes.iter().map(|((n, k), _)| format!("{n}x{k}")).collect();
    let methods = summary::methods(rows);
    let methods: Vec<&str> = methods.iter().map(String::as_str).collect();
    let mut written = Vec::new();
    emit(
        &time_chart(&sizes, &methods, &x_labels),
        dir,
        "time",
        &mut written,
    )?;
    emit(
        &gap_chart(&sizes, &methods, &x_labels),
        dir,
        "gap",
        &mut written,
    )?;
    emit(
        &savings_chart(&sizes, &x_labels),
        dir,
        "savings",
        &mut written,
    )?;
    for ((n, k), list) in &sizes {
        if *n <= 10 && list.iter().any(|i| i.get("milp").is_some()) {
            let c = super::milp::chart(*n, *k, list);
            emit(&c, dir, &format!("milp-{n}x{k}"), &mut written)?;
        }
    }
    Ok(written)
}
