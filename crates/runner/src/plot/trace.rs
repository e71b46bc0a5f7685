//! The gap against time of one solve (`diagseq solve --trace FILE.csv`):
//! the incumbent and the global lower bound sampled at evenly spaced times
//! (the last row's value at or before each), and the gap between them.

use super::chart::{self, Chart, Marker, Series, YAxis};
use super::charts::emit;
use super::common::PlotError;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// One row of a trace CSV.
#[derive(Debug, Clone, Deserialize)]
pub struct TraceRow {
    /// Seconds since the solve started.
    pub time_s: f64,
    /// The best tree's value by then (None before there is one).
    pub incumbent: Option<f64>,
    /// The proven lower bound by then (None before there is one).
    pub bound: Option<f64>,
}

/// A step of 1, 2 or 5 times a power of ten giving at most `n` steps to `t`.
fn step(t: f64, n: usize) -> f64 {
    let raw = (t / n as f64).max(1e-3);
    let p = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * p)
        .find(|&s| s >= raw)
        .unwrap_or(10.0 * p)
}

/// The sample times: 0, s, 2s, ... up to half a step before the last
/// row's time, then it.
fn samples(rows: &[TraceRow]) -> Vec<f64> {
    let end = rows.iter().map(|r| r.time_s).fold(0.0, f64::max);
    let s = step(end, 12);
    let mut t: Vec<f64> = (0..)
        .map(|j| j as f64 * s)
        .take_while(|&x| x < end - s / 2.0)
        .collect();
    t.push(end);
    t
}

/// The last value of `f` at or before time `t`.
fn at(rows: &[TraceRow], t: f64, f: impl Fn(&TraceRow) -> Option<f64>) -> Option<f64> {
    rows.iter()
        .filter(|r| r.time_s <= t + 1e-9)
        .filter_map(f)
        .next_back()
}

/// Reads a trace CSV (`solve --trace`), refusing what no solve writes,
/// each error naming the line and the column: a cell that is not a number,
/// a time or value that is not finite and >= 0, a time before the row
/// above, a bound above the incumbent.
pub fn read(path: &Path) -> Result<Vec<TraceRow>, PlotError> {
    let io = |message: String| PlotError::Io {
        path: path.to_path_buf(),
        message,
    };
    let bytes = std::fs::read(path).map_err(|e| io(e.to_string()))?;
    let line_at = |p: &csv::Position| diagseq_core::csvform::record_line(&bytes, p);
    let mut r = csv::Reader::from_reader(bytes.as_slice());
    let headers = r.headers().map_err(|e| io(e.to_string()))?.clone();
    let mut rows: Vec<TraceRow> = Vec::new();
    for (i, rec) in r.records().enumerate() {
        let guess = i as u64 + 2;
        let rec = rec.map_err(|e| {
            let line = e.position().map_or(guess, line_at);
            io(format!("line {line}: {e}"))
        })?;
        let line = rec.position().map_or(guess, line_at);
        let bad = |m: String| io(format!("line {line}: {m}"));
        let row: TraceRow =
            diagseq_core::csvform::deserialize_record(&rec, &headers).map_err(bad)?;
        diagseq_core::csvform::non_negative_cells(&[
            ("time_s", Some(row.time_s)),
            ("incumbent", row.incumbent),
            ("bound", row.bound),
        ])
        .map_err(bad)?;
        if let Some(prev) = rows.last().filter(|p| row.time_s < p.time_s) {
            return Err(bad(format!(
                "time_s = {} is before the row above ({})",
                row.time_s, prev.time_s
            )));
        }
        if let (Some(inc), Some(lb)) = (row.incumbent, row.bound) {
            if lb > inc * (1.0 + 1e-6) + 1e-9 {
                return Err(bad(format!("bound = {lb} is above incumbent = {inc}")));
            }
        }
        rows.push(row);
    }
    Ok(rows)
}

/// Writes `DIR/NAME.svg/.png` (incumbent and bound over time) and
/// `DIR/NAME-gap.svg/.png` (the gap in percent of the incumbent).
pub fn charts(rows: &[TraceRow], dir: &Path, name: &str) -> Result<Vec<PathBuf>, PlotError> {
    std::fs::create_dir_all(dir).map_err(|e| PlotError::Io {
        path: dir.to_path_buf(),
        message: e.to_string(),
    })?;
    let times = samples(rows);
    let labels: Vec<String> = times
        .iter()
        .map(|t| {
            let l = format!("{t:.1}");
            l.strip_suffix(".0").map_or(l.clone(), str::to_string)
        })
        .collect();
    let series_of = |f: &dyn Fn(f64) -> Option<f64>| -> Vec<(f64, f64, bool)> {
        times
            .iter()
            .enumerate()
            .filter_map(|(x, &t)| Some((x as f64, f(t)?, false)))
            .collect()
    };
    let inc = |t: f64| at(rows, t, |r| r.incumbent);
    let lb = |t: f64| at(rows, t, |r| r.bound);
    let gap = |t: f64| {
        let (i, b) = (inc(t)?, lb(t)?);
        (i > 0.0).then(|| 100.0 * (i - b).max(0.0) / i)
    };
    let values = Chart {
        title: format!("Incumbent and lower bound over time: {name}"),
        x_desc: "time (s)".into(),
        y_desc: "expected duration (s)".into(),
        x_labels: labels.clone(),
        y: YAxis::Linear,
        y_fmt: chart::number_tick,
        series: vec![
            Series::new("incumbent", 3, Marker::Line, series_of(&inc)),
            Series::new("lower bound", 0, Marker::Line, series_of(&lb)),
        ],
        bars: Vec::new(),
        hollow: "",
    };
    let gaps = Chart {
        title: format!("Gap between incumbent and bound over time: {name}"),
        x_desc: "time (s)".into(),
        y_desc: "gap (% of the incumbent)".into(),
        x_labels: labels,
        y: YAxis::Linear,
        y_fmt: chart::percent_tick,
        series: vec![Series::new("gap", 1, Marker::Line, series_of(&gap))],
        bars: Vec::new(),
        hollow: "",
    };
    let mut written = Vec::new();
    emit(&values, dir, name, &mut written)?;
    emit(&gaps, dir, &format!("{name}-gap"), &mut written)?;
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(t: f64, i: Option<f64>, b: Option<f64>) -> TraceRow {
        TraceRow {
            time_s: t,
            incumbent: i,
            bound: b,
        }
    }

    #[test]
    fn samples_carry_the_last_value_forward_and_end_at_the_last_row() {
        let rows = vec![
            row(0.5, None, None),
            row(1.5, Some(10.0), Some(6.0)),
            row(30.0, Some(9.0), Some(8.0)),
            row(61.0, Some(9.0), Some(8.5)),
        ];
        let t = samples(&rows);
        assert_eq!(t.first(), Some(&0.0));
        assert_eq!(t.last(), Some(&61.0));
        assert!(t.len() <= 14, "{t:?}");
        assert_eq!(at(&rows, 1.0, |r| r.bound), None);
        assert_eq!(at(&rows, 29.0, |r| r.bound), Some(6.0));
        assert_eq!(at(&rows, 61.0, |r| r.incumbent), Some(9.0));
        let dir = tempfile::tempdir().unwrap();
        let files = charts(&rows, dir.path(), "t").unwrap();
        assert_eq!(files.len(), 4);
        let svg = std::fs::read_to_string(dir.path().join("t.svg")).unwrap();
        assert!(svg.contains("lower bound") && svg.contains("61"));
    }
}
