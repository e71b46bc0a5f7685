//! The trade-off charts of uncertain outcomes (SPEC 7.5): as the
//! misdiagnosis cost c grows, the probability of a wrong diagnosis and the
//! expected duration of each method's tree, from the rows of
//! `results/uncertain/tradeoff.csv` (`scripts/uncertain-tradeoff.py`).

use super::chart::{self, Chart, Marker, Series, YAxis};
use super::charts::emit;
use super::common::PlotError;
use crate::summary;
use serde::Deserialize;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// One (instance, c, method) evaluation.
#[derive(Debug, Clone, Deserialize)]
pub struct TradeoffRow {
    pub instance: String,
    pub misdiagnosis_cost: f64,
    pub method: String,
    pub objective: f64,
    pub expected_duration: f64,
    pub misdiagnosis_probability: f64,
}

/// Writes `DIR/tradeoff-misdiagnosis` and `DIR/tradeoff-duration` (SVG and
/// PNG): per c, the mean over the instances every method has at that c.
pub fn charts(rows: &[TradeoffRow], dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    std::fs::create_dir_all(dir).map_err(|e| PlotError::Io {
        path: dir.to_path_buf(),
        message: e.to_string(),
    })?;
    // c in hundredths as the key, so equal costs group exactly.
    let key = |c: f64| (c * 100.0).round() as i64;
    let costs: BTreeSet<i64> = rows.iter().map(|r| key(r.misdiagnosis_cost)).collect();
    let mut methods: Vec<&str> = Vec::new();
    for r in rows {
        if !methods.contains(&r.method.as_str()) {
            methods.push(&r.method);
        }
    }
    let x_labels: Vec<String> = costs
        .iter()
        .map(|&c| format!("c = {}", c as f64 / 100.0))
        .collect();
    // Per c: the instances that every method has.
    let mut by: BTreeMap<(i64, &str), BTreeMap<&str, &TradeoffRow>> = BTreeMap::new();
    for r in rows {
        by.entry((key(r.misdiagnosis_cost), r.method.as_str()))
            .or_default()
            .insert(&r.instance, r);
    }
    let common = |c: i64| -> BTreeSet<&str> {
        let mut it = methods.iter().filter_map(|m| by.get(&(c, *m)));
        let first: BTreeSet<&str> = it
            .next()
            .map(|m| m.keys().copied().collect())
            .unwrap_or_default();
        it.fold(first, |acc, m| {
            acc.into_iter().filter(|i| m.contains_key(i)).collect()
        })
    };
    let series = |f: fn(&TradeoffRow) -> f64| -> Vec<Series> {
        methods
            .iter()
            .enumerate()
            .map(|(i, m)| {
                let points = costs
                    .iter()
                    .enumerate()
                    .filter_map(|(x, &c)| {
                        let rs = by.get(&(c, *m))?;
                        let v: Vec<f64> = common(c)
                            .iter()
                            .filter_map(|k| rs.get(k))
                            .map(|r| f(r))
                            .collect();
                        summary::mean(&v).map(|y| (x as f64, y, false))
                    })
                    .collect();
                Series::new(*m, i, Marker::Line, points)
            })
            .collect()
    };
    let mis = Chart {
        title: "Wrong diagnoses as the misdiagnosis cost grows".into(),
        x_desc: "misdiagnosis cost c (s)".into(),
        y_desc: "mean P(wrong diagnosis) (%)".into(),
        x_labels: x_labels.clone(),
        y: YAxis::Linear,
        y_fmt: chart::percent_tick,
        series: series(|r| 100.0 * r.misdiagnosis_probability),
        bars: Vec::new(),
        hollow: "",
    };
    let dur = Chart {
        title: "Expected duration as the misdiagnosis cost grows".into(),
        x_desc: "misdiagnosis cost c (s)".into(),
        y_desc: "mean expected duration (s)".into(),
        x_labels,
        y: YAxis::Linear,
        y_fmt: chart::number_tick,
        series: series(|r| r.expected_duration),
        bars: Vec::new(),
        hollow: "",
    };
    let mut written = Vec::new();
    emit(&mis, dir, "tradeoff-misdiagnosis", &mut written)?;
    emit(&dur, dir, "tradeoff-duration", &mut written)?;
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(i: &str, c: f64, m: &str, p: f64) -> TradeoffRow {
        TradeoffRow {
            instance: i.into(),
            misdiagnosis_cost: c,
            method: m.into(),
            objective: 1.0 + c * p,
            expected_duration: 1.0,
            misdiagnosis_probability: p,
        }
    }

    #[test]
    fn both_charts_are_drawn_with_every_cost_and_method() {
        let dir = tempfile::tempdir().unwrap();
        let rows = vec![
            row("a", 0.0, "exact", 0.8),
            row("a", 0.0, "epc", 0.8),
            row("a", 10.0, "exact", 0.1),
            row("a", 10.0, "epc", 0.2),
            // Only one method has "b": it is not in the means.
            row("b", 10.0, "exact", 0.9),
        ];
        let files = charts(&rows, dir.path()).unwrap();
        assert_eq!(files.len(), 4);
        assert!(files.iter().all(|f| f.exists()));
        let svg = std::fs::read_to_string(dir.path().join("tradeoff-misdiagnosis.svg")).unwrap();
        assert!(svg.contains("c = 10") && svg.contains("epc"));
    }
}
