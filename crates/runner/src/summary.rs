//! The one place for result metrics: how a row's value is read, the gap
//! definitions, median and mean, the proven optimum of an instance and the
//! best value of a set of methods. Tables ([`crate::report`]), charts
//! ([`crate::plot`]), `bench` and the CLI use these, so they agree by
//! construction.
//!
//! Definitions (every gap is a fraction; tables print it as a percentage):
//!
//! - a row's **value** is its expected duration, unless the run failed
//!   (status `error`), when it has none ([`value`]);
//! - the **proven optimum** of an instance is the value of a run whose status
//!   is `optimal` (the exact solver, or a MILP that closed its gap); when
//!   several exist, the lowest ([`InstanceRuns::optimum`]);
//! - the **paper's gap** of a method is `(value - best) / best`, where `best`
//!   is the lowest value delivered by the paper's algorithms
//!   ([`PAPER_METHODS`]: the MILP, the initial EPC solution, local search) on
//!   that instance; the exact solver is not among them
//!   ([`InstanceRuns::paper_gap`]);
//! - the **gap to the optimum** is `(value - optimum) / optimum`
//!   ([`InstanceRuns::gap_to_optimum`]);
//! - the **bound gap** of a run is `(value - lower_bound) / value`, the
//!   result CSV's `gap` column ([`bound_gap`]); a method without a bound has
//!   none;
//! - the **saving** of a policy tree over a baseline is
//!   `(baseline - tree) / baseline` ([`saving`]).
//!
//! A reference value of 0 makes a relative gap 0 when the value is 0 too,
//! and undefined otherwise.

use crate::experiment::Row;
use std::collections::BTreeMap;

/// The methods of the paper's Table 1 whose best value is the reference of
/// the paper's Gap: the MILP, the initial (EPC) solution and local search.
pub const PAPER_METHODS: [&str; 3] = ["milp", "epc", "ls"];

/// Relative tolerance under which a value counts as equal to the optimum.
pub const AT_OPTIMUM_TOLERANCE: f64 = 1e-9;

/// True when the run failed (its value, if any, is not to be used).
pub fn is_error(r: &Row) -> bool {
    r.status == diagseq_core::Status::Error
}

/// True when the run proved its value optimal.
pub fn is_optimal(r: &Row) -> bool {
    r.status == diagseq_core::Status::Optimal
}

/// True when the run stopped at a time or memory limit (or was
/// interrupted) rather than finishing: its value is an incumbent.
pub fn hit_limit(r: &Row) -> bool {
    matches!(
        r.status.as_str(),
        "time_limit" | "memory_limit" | "interrupted"
    )
}

/// The value of a row that did not fail.
pub fn value(r: &Row) -> Option<f64> {
    if is_error(r) {
        None
    } else {
        r.value
    }
}

/// `(value - reference) / reference`; 0 when both are 0, `None` when only
/// the reference is 0 or either is not finite.
pub fn relative_gap(value: f64, reference: f64) -> Option<f64> {
    if !value.is_finite() || !reference.is_finite() {
        None
    } else if reference == 0.0 {
        (value == 0.0).then_some(0.0)
    } else {
        Some((value - reference) / reference)
    }
}

/// The gap of a run to its own lower bound, `(value - lower_bound) / value`
/// (never negative); `None` without a bound.
pub fn bound_gap(value: Option<f64>, lower_bound: Option<f64>) -> Option<f64> {
    let (v, lb) = (value?, lower_bound?);
    if !v.is_finite() || !lb.is_finite() {
        None
    } else if v == 0.0 {
        Some(0.0)
    } else {
        Some(((v - lb) / v).max(0.0))
    }
}

/// The saving of `tree` over `baseline`, `(baseline - tree) / baseline`;
/// `None` for a baseline that is not positive.
pub fn saving(baseline: f64, tree: f64) -> Option<f64> {
    (baseline > 0.0 && tree.is_finite()).then(|| (baseline - tree) / baseline)
}

/// The median of a sample: the middle value, or the mean of the middle two
/// for an even count; `None` when empty.
pub fn median(sample: &[f64]) -> Option<f64> {
    let mut v = sample.to_vec();
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(v[n / 2]),
        _ => Some((v[n / 2 - 1] + v[n / 2]) / 2.0),
    }
}

/// The arithmetic mean of a sample; `None` when empty.
pub fn mean(sample: &[f64]) -> Option<f64> {
    (!sample.is_empty()).then(|| sample.iter().sum::<f64>() / sample.len() as f64)
}

/// The largest value of a sample; `None` when empty.
pub fn max(sample: &[f64]) -> Option<f64> {
    sample.iter().copied().reduce(f64::max)
}

/// The runs of one instance, keyed by method name.
#[derive(Debug, Clone)]
pub struct InstanceRuns<'a> {
    /// The instance name.
    pub name: &'a str,
    /// N, the number of tasks.
    pub tasks: usize,
    /// K, the number of faults.
    pub faults: usize,
    /// Method name -> its row (the last one read, should there be two).
    pub rows: BTreeMap<&'a str, &'a Row>,
}

impl<'a> InstanceRuns<'a> {
    /// The row of `method`, if it ran.
    pub fn get(&self, method: &str) -> Option<&'a Row> {
        self.rows.get(method).copied()
    }

    /// The value of `method` (see [`value`]).
    pub fn value(&self, method: &str) -> Option<f64> {
        self.get(method).and_then(value)
    }

    /// The proven optimum: the lowest value of a run with status `optimal`.
    pub fn optimum(&self) -> Option<f64> {
        self.rows
            .values()
            .filter(|r| is_optimal(r))
            .filter_map(|r| value(r))
            .reduce(f64::min)
    }

    /// The lowest value delivered by any of `methods`.
    pub fn best_of(&self, methods: &[&str]) -> Option<f64> {
        methods
            .iter()
            .filter_map(|m| self.value(m))
            .reduce(f64::min)
    }

    /// The paper's Gap of `method`: relative to the best value of
    /// [`PAPER_METHODS`] on this instance.
    pub fn paper_gap(&self, method: &str) -> Option<f64> {
        relative_gap(self.value(method)?, self.best_of(&PAPER_METHODS)?)
    }

    /// The gap of `method` to the proven optimum.
    pub fn gap_to_optimum(&self, method: &str) -> Option<f64> {
        relative_gap(self.value(method)?, self.optimum()?)
    }

    /// Whether `method`'s value is the proven optimum (within
    /// [`AT_OPTIMUM_TOLERANCE`]); `None` without both.
    pub fn at_optimum(&self, method: &str) -> Option<bool> {
        let (v, o) = (self.value(method)?, self.optimum()?);
        Some(v <= o * (1.0 + AT_OPTIMUM_TOLERANCE) + 1e-12)
    }
}

/// The rows grouped per instance, in the order instances first appear.
pub fn by_instance(rows: &[Row]) -> Vec<InstanceRuns<'_>> {
    let mut out: Vec<InstanceRuns<'_>> = Vec::new();
    let mut index: BTreeMap<&str, usize> = BTreeMap::new();
    for r in rows {
        let i = *index.entry(r.instance.as_str()).or_insert_with(|| {
            out.push(InstanceRuns {
                name: r.instance.as_str(),
                tasks: r.tasks,
                faults: r.faults,
                rows: BTreeMap::new(),
            });
            out.len() - 1
        });
        out[i].rows.insert(r.method.as_str(), r);
    }
    out
}

/// The instances grouped per size (tasks, faults), sizes in increasing
/// order of N then K, instances in the order they first appear.
pub fn by_size(rows: &[Row]) -> Vec<((usize, usize), Vec<InstanceRuns<'_>>)> {
    let mut sizes: BTreeMap<(usize, usize), Vec<InstanceRuns<'_>>> = BTreeMap::new();
    for i in by_instance(rows) {
        sizes.entry((i.tasks, i.faults)).or_default().push(i);
    }
    sizes.into_iter().collect()
}

/// The method names present in `rows`, in table order
/// ([`crate::experiment::method_rank`], then by name).
pub fn methods(rows: &[Row]) -> Vec<String> {
    let mut v: Vec<String> = rows.iter().map(|r| r.method.clone()).collect();
    v.sort_by_key(|m| (crate::experiment::method_rank(m), m.clone()));
    v.dedup();
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(instance: &str, method: &str, value: f64, status: &str) -> Row {
        Row {
            instance: instance.into(),
            tasks: 5,
            faults: 5,
            seed: 1,
            method: method.into(),
            value: Some(value),
            lower_bound: None,
            gap: None,
            status: status.parse().unwrap(),
            time_s: 0.1,
            message: String::new(),
            digest: String::new(),
            settings: String::new(),
        }
    }

    #[test]
    fn paper_gap_ignores_the_exact_solver_and_gap_to_optimum_uses_it() {
        let rows = vec![
            row("a", "milp", 12.0, "time_limit"),
            row("a", "epc", 11.0, "heuristic"),
            row("a", "ls", 10.0, "local_optimum"),
            row("a", "exact", 8.0, "optimal"),
        ];
        let i = &by_instance(&rows)[0];
        assert_eq!(i.best_of(&PAPER_METHODS), Some(10.0));
        assert_eq!(i.paper_gap("ls"), Some(0.0));
        assert!((i.paper_gap("milp").unwrap() - 0.2).abs() < 1e-12);
        assert_eq!(i.optimum(), Some(8.0));
        assert!((i.gap_to_optimum("ls").unwrap() - 0.25).abs() < 1e-12);
        assert_eq!(i.at_optimum("ls"), Some(false));
        assert_eq!(i.at_optimum("exact"), Some(true));
    }

    #[test]
    fn failed_runs_have_no_value_and_no_optimum() {
        let rows = vec![
            row("a", "exact", 1.0, "error"),
            row("a", "ls", 3.0, "local_optimum"),
        ];
        let i = &by_instance(&rows)[0];
        assert_eq!(i.value("exact"), None);
        assert_eq!(i.optimum(), None);
        assert_eq!(i.gap_to_optimum("ls"), None);
        assert_eq!(i.paper_gap("ls"), Some(0.0));
    }

    #[test]
    fn an_optimal_milp_proves_the_optimum_too() {
        let rows = vec![
            row("a", "milp", 4.0, "optimal"),
            row("a", "epc", 5.0, "heuristic"),
        ];
        let i = &by_instance(&rows)[0];
        assert_eq!(i.optimum(), Some(4.0));
        assert!((i.gap_to_optimum("epc").unwrap() - 0.25).abs() < 1e-12);
    }

    #[test]
    fn relative_gaps_at_zero() {
        assert_eq!(relative_gap(0.0, 0.0), Some(0.0));
        assert_eq!(relative_gap(1.0, 0.0), None);
        assert_eq!(relative_gap(f64::NAN, 1.0), None);
        assert_eq!(bound_gap(Some(4.0), Some(3.0)), Some(0.25));
        assert_eq!(bound_gap(Some(4.0), Some(5.0)), Some(0.0));
        assert_eq!(bound_gap(Some(4.0), None), None);
        assert_eq!(saving(10.0, 6.0), Some(0.4));
        assert_eq!(saving(0.0, 6.0), None);
    }

    #[test]
    fn median_mean_and_max() {
        assert_eq!(median(&[]), None);
        assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), Some(2.5));
        assert_eq!(mean(&[1.0, 2.0, 6.0]), Some(3.0));
        assert_eq!(mean(&[]), None);
        assert_eq!(max(&[1.0, 7.0, 2.0]), Some(7.0));
        assert_eq!(max(&[]), None);
    }

    #[test]
    fn instances_group_by_size_in_size_order() {
        let mut big = row("b", "ls", 1.0, "local_optimum");
        big.tasks = 10;
        let rows = vec![
            big,
            row("a", "ls", 2.0, "local_optimum"),
            row("a", "epc", 2.0, "heuristic"),
        ];
        let s = by_size(&rows);
        assert_eq!(s.len(), 2);
        assert_eq!(s[0].0, (5, 5));
        assert_eq!(s[0].1[0].rows.len(), 2);
        assert_eq!(s[1].1[0].name, "b");
        assert_eq!(methods(&rows), vec!["epc".to_string(), "ls".to_string()]);
    }
}
