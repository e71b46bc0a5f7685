//! Tables rendered from a result CSV alone, each followed by the definition
//! of every column (Markdown and LaTeX) and by the methods it leaves out.
//!
//! - [`table1`]: the paper's Table 1 layout — Prob | MILP Sol, Gap, Time |
//!   Initial Sol, Gap | Local search Sol, Gap — with Gap as the paper defines
//!   it (relative to the best of the MILP, the initial solution and local
//!   search; [`crate::summary::InstanceRuns::paper_gap`]), plus what the
//!   paper could not show: the MILP's bound, the exact optimum and its time,
//!   and each method's gap to that optimum.
//! - [`sweep`]: per size and method, the count of runs that proved their
//!   value optimal and of runs at the proven optimum, the mean and max gap to
//!   the optimum, the median time; then the savings of the optimal policy
//!   tree over the fixed-sequence baselines.
//!
//! The metrics are [`crate::summary`]'s; this module only lays them out.

use crate::experiment::Row;
use crate::summary::{self, InstanceRuns};
use std::fmt::Write;

/// Output format of a table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// A Markdown pipe table, definitions as a list below it.
    Markdown,
    /// A LaTeX `tabular`, definitions as a paragraph below it.
    Latex,
    /// CSV: the header and the cells only.
    Csv,
}

impl Format {
    /// Parses `md`/`markdown`, `latex`/`tex` or `csv`.
    pub fn parse(s: &str) -> Result<Format, String> {
        match s {
            "md" | "markdown" => Ok(Format::Markdown),
            "latex" | "tex" => Ok(Format::Latex),
            "csv" => Ok(Format::Csv),
            other => Err(format!(
                "unknown format {other:?}: expected md, latex or csv"
            )),
        }
    }
}

/// A table that cannot be made.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The CSV has no rows.
    #[error("no rows to report")]
    Empty,
    /// `--methods` names a method the CSV has no row of.
    #[error("--methods: no row of method {0:?} in the CSV")]
    UnknownMethod(String),
    /// `--methods` names a method twice.
    #[error("--methods: method {0:?} is listed twice")]
    RepeatedMethod(String),
}

/// A rendered table: header, cells, column definitions and notes.
struct Table {
    header: Vec<&'static str>,
    rows: Vec<Vec<String>>,
    /// (column, definition), printed under the table.
    defs: Vec<(&'static str, String)>,
    /// Further sentences printed under the definitions.
    notes: Vec<String>,
}

fn latex_escape(s: &str) -> String {
    s.replace('\\', "\\textbackslash{}")
        .replace('%', "\\%")
        .replace('_', "\\_")
        .replace('&', "\\&")
        .replace('#', "\\#")
        .replace('µ', "$\\mu$")
        .replace('`', "")
        .replace('–', "--")
        .replace('−', "$-$")
}

fn render_markdown(t: &Table, s: &mut String) {
    let _ = writeln!(s, "| {} |", t.header.join(" | "));
    let _ = writeln!(s, "|{}|", vec!["---"; t.header.len()].join("|"));
    for r in &t.rows {
        let _ = writeln!(s, "| {} |", r.join(" | "));
    }
    if !t.defs.is_empty() {
        s.push('\n');
        for (col, def) in &t.defs {
            let _ = writeln!(s, "- **{col}**: {def}");
        }
    }
    for n in &t.notes {
        let _ = writeln!(s, "\n{n}");
    }
}

fn render_latex(t: &Table, s: &mut String) {
    let line = |cells: Vec<String>| {
        cells
            .iter()
            .map(|c| latex_escape(c))
            .collect::<Vec<_>>()
            .join(" & ")
    };
    let _ = writeln!(
        s,
        "\\begin{{tabular}}{{l{}}}",
        "r".repeat(t.header.len() - 1)
    );
    let _ = writeln!(s, "\\hline");
    let head = t.header.iter().map(|h| h.to_string()).collect();
    let _ = writeln!(s, "{} \\\\\n\\hline", line(head));
    for r in &t.rows {
        let _ = writeln!(s, "{} \\\\", line(r.clone()));
    }
    let _ = writeln!(s, "\\hline\n\\end{{tabular}}");
    if !t.defs.is_empty() {
        let _ = writeln!(s, "\n\\par\\smallskip\\noindent{{\\footnotesize");
        for (col, def) in &t.defs {
            let _ = writeln!(
                s,
                "\\textbf{{{}}}: {}.\\\\",
                latex_escape(col),
                latex_escape(def.trim_end_matches('.'))
            );
        }
        for n in &t.notes {
            let _ = writeln!(s, "{}", latex_escape(n));
        }
        let _ = writeln!(s, "}}");
    }
}

fn render_csv(t: &Table, s: &mut String) {
    let mut w = csv::Writer::from_writer(Vec::new());
    let _ = w.write_record(&t.header);
    for r in &t.rows {
        let _ = w.write_record(r);
    }
    s.push_str(&String::from_utf8_lossy(
        &w.into_inner().unwrap_or_default(),
    ));
}

fn render(format: Format, t: &Table) -> String {
    let mut s = String::new();
    match format {
        Format::Markdown => render_markdown(t, &mut s),
        Format::Latex => render_latex(t, &mut s),
        Format::Csv => render_csv(t, &mut s),
    }
    s
}

/// A fraction as a percentage with two decimals; "–" when undefined.
pub fn pct(x: Option<f64>) -> String {
    x.map(|g| format!("{:.2}%", 100.0 * g))
        .unwrap_or_else(|| "–".into())
}

/// A number to three significant digits (at least the units digit).
fn sig3(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let d = (2 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.d$}")
}

/// A positive duration in seconds rounded to three significant digits,
/// scaled to the unit it reads best in: (34.7, "µs"), (741, "ms"), (600, "s").
pub fn engineering(t: f64) -> (f64, &'static str) {
    let e = 10f64.powi((t.abs().log10().floor() as i32 - 2).min(0));
    let r = (t / e).round() * e;
    if r < 1e-3 {
        (r * 1e6, "µs")
    } else if r < 1.0 {
        (r * 1e3, "ms")
    } else {
        (r, "s")
    }
}

/// A duration in seconds in engineering units with three significant
/// digits: "34.7 µs", "741 ms", "600 s".
pub fn duration(t: f64) -> String {
    if !t.is_finite() || t <= 0.0 {
        return format!("{t} s");
    }
    let (v, unit) = engineering(t);
    format!("{} {unit}", sig3(v))
}

fn num(x: Option<f64>) -> String {
    x.map(|v| format!("{v:.2}")).unwrap_or_else(|| "–".into())
}

/// The methods present in `rows` that a table does not show.
fn left_out(rows: &[Row], shown: &[&str], hint: &str) -> Option<String> {
    let out: Vec<String> = summary::methods(rows)
        .into_iter()
        .filter(|m| !shown.contains(&m.as_str()))
        .collect();
    (!out.is_empty()).then(|| format!("Not shown: the rows of {} ({hint}).", out.join(", ")))
}

fn table1_defs() -> Vec<(&'static str, String)> {
    vec![
        ("Prob", "the instance (N tasks x K faults, index).".into()),
        ("Sol", "the expected duration (s) of the method's policy tree: MILP = the scenario MILP's incumbent, Initial = the entropy-per-cost (EPC) construction, Local search = EPC improved by insertion local search.".into()),
        ("Gap", "the paper's gap: (Sol - best) / best, where best is the lowest Sol of MILP, Initial and Local search on that instance (the exact solver is not among them).".into()),
        ("MILP time", "the MILP's wall time; \"(limit)\" marks a run stopped at its time limit, whose Sol is an incumbent and not proven.".into()),
        ("MILP bound", "the MILP's dual (lower) bound on the optimum.".into()),
        ("Exact Sol", "the proven optimum (the exact solver's value, or an optimal MILP's); \"–\" when no run proved one.".into()),
        ("Exact time", "the exact solver's wall time.".into()),
        ("MILP / Initial / LS gap to opt", "(Sol - Exact Sol) / Exact Sol, the gap to the proven optimum.".into()),
    ]
}

/// The paper's Table 1, extended with the proven optimum; an error for no
/// rows.
pub fn table1(rows: &[Row], format: Format) -> Result<String, ReportError> {
    if rows.is_empty() {
        return Err(ReportError::Empty);
    }
    let header = vec![
        "Prob",
        "MILP Sol",
        "Gap",
        "MILP time",
        "MILP bound",
        "Initial Sol",
        "Gap",
        "Local search Sol",
        "Gap",
        "Exact Sol",
        "Exact time",
        "MILP gap to opt",
        "Initial gap to opt",
        "LS gap to opt",
    ];
    let time = |i: &InstanceRuns<'_>, k: &str| match i.get(k) {
        Some(r) if summary::hit_limit(r) => format!("{} (limit)", duration(r.time_s)),
        Some(r) => duration(r.time_s),
        None => "–".into(),
    };
    let out = summary::by_instance(rows)
        .iter()
        .map(|i| {
            vec![
                i.name.to_string(),
                num(i.value("milp")),
                pct(i.paper_gap("milp")),
                time(i, "milp"),
                num(i.get("milp").and_then(|r| r.lower_bound)),
                num(i.value("epc")),
                pct(i.paper_gap("epc")),
                num(i.value("ls")),
                pct(i.paper_gap("ls")),
                num(i.optimum()),
                time(i, "exact"),
                pct(i.gap_to_optimum("milp")),
                pct(i.gap_to_optimum("epc")),
                pct(i.gap_to_optimum("ls")),
            ]
        })
        .collect();
    let notes = left_out(
        rows,
        &["milp", "epc", "ls", "exact"],
        "`diagseq report --table sweep` shows every method",
    )
    .into_iter()
    .collect();
    Ok(render(
        format,
        &Table {
            header,
            rows: out,
            defs: table1_defs(),
            notes,
        },
    ))
}

/// One row of the sweep table: `meth` over the instances of one size.
fn sweep_row(size: &str, meth: &str, list: &[InstanceRuns<'_>]) -> Vec<String> {
    let rows: Vec<(&InstanceRuns<'_>, &Row)> = list
        .iter()
        .filter_map(|i| Some((i, i.get(meth)?)))
        .collect();
    let fine: Vec<_> = rows.iter().filter(|(_, r)| !summary::is_error(r)).collect();
    let gaps: Vec<f64> = fine
        .iter()
        .filter_map(|(i, _)| i.gap_to_optimum(meth))
        .collect();
    let times: Vec<f64> = fine.iter().map(|(_, r)| r.time_s).collect();
    let count = |f: &dyn Fn(&InstanceRuns<'_>, &Row) -> bool| {
        fine.iter().filter(|(i, r)| f(i, r)).count().to_string()
    };
    vec![
        size.to_string(),
        meth.to_string(),
        rows.len().to_string(),
        count(&|_, r| summary::is_optimal(r)),
        count(&|_, r| summary::hit_limit(r)),
        count(&|i, _| i.at_optimum(meth) == Some(true)),
        pct(summary::mean(&gaps)),
        pct(summary::max(&gaps)),
        summary::median(&times)
            .map(duration)
            .unwrap_or_else(|| "–".into()),
        (rows.len() - fine.len()).to_string(),
    ]
}

fn sweep_defs() -> Vec<(&'static str, String)> {
    vec![
        (
            "Runs",
            "the instances of that size the method ran on.".into(),
        ),
        ("Optimal", "runs that proved their value optimal.".into()),
        (
            "Limit",
            "runs stopped at a time or memory limit (their value is an incumbent).".into(),
        ),
        (
            "At the optimum",
            format!(
                "runs whose value is the proven optimum (within a relative {:e}).",
                summary::AT_OPTIMUM_TOLERANCE
            ),
        ),
        (
            "Mean / Max gap to opt",
            "over the instances with a proven optimum, (value - optimum) / optimum.".into(),
        ),
        (
            "Median time",
            "the median wall time of the runs that did not fail.".into(),
        ),
        ("Errors", "runs that failed (no value).".into()),
    ]
}

/// The savings table: per size, the mean saving of the proven optimum over
/// each fixed-sequence baseline; `None` when no row has a baseline.
fn savings(sizes: &[((usize, usize), Vec<InstanceRuns<'_>>)]) -> Option<Table> {
    let bases = ["fixed-full", "fixed-stop"];
    let mean_saving = |list: &[InstanceRuns<'_>], base: &str| {
        let v: Vec<f64> = list
            .iter()
            .filter_map(|i| summary::saving(i.value(base)?, i.optimum()?))
            .collect();
        summary::mean(&v)
    };
    let rows: Vec<Vec<String>> = sizes
        .iter()
        .map(|((n, k), list)| {
            let mut r = vec![format!("{n}x{k}")];
            r.extend(bases.iter().map(|b| pct(mean_saving(list, b))));
            r
        })
        .collect();
    rows.iter().any(|r| r[1..].iter().any(|c| c != "–")).then(|| Table {
        header: vec!["Size", "Saving vs fixed-full", "Saving vs fixed-stop"],
        rows,
        defs: vec![
            ("Saving vs B", "the mean over the size's instances of (B - optimum) / B: the expected duration the optimal policy tree (the exact optimum) saves over baseline B.".into()),
            ("fixed-full", "every task whatever the outcomes, in a short tour order: the shortest for N <= 12, so that no fixed full sequence is faster (the paper's cell uses an expert's order).".into()),
            ("fixed-stop", "one task order for every board, skipping tasks that tell nothing and stopping once the fault is identified (ours, not the paper's).".into()),
        ],
        notes: Vec::new(),
    })
}

/// The sweep report: per size and method (all methods, or `methods` in
/// that order), then the savings over the fixed sequences; an error for no
/// rows or a method the rows do not have.
pub fn sweep(
    rows: &[Row],
    format: Format,
    methods: Option<&[String]>,
) -> Result<String, ReportError> {
    if rows.is_empty() {
        return Err(ReportError::Empty);
    }
    let present = summary::methods(rows);
    let chosen: Vec<String> = match methods {
        Some(list) => {
            if let Some(m) = list.iter().find(|m| !present.contains(m)) {
                return Err(ReportError::UnknownMethod(m.clone()));
            }
            let repeated = list
                .iter()
                .enumerate()
                .find(|&(i, m)| list[..i].contains(m));
            if let Some((_, m)) = repeated {
                return Err(ReportError::RepeatedMethod(m.clone()));
            }
            list.to_vec()
        }
        None => present,
    };
    let sizes = summary::by_size(rows);
    let mut out = Vec::new();
    for ((n, k), list) in &sizes {
        for meth in &chosen {
            if list.iter().any(|i| i.get(meth).is_some()) {
                out.push(sweep_row(&format!("{n}x{k}"), meth, list));
            }
        }
    }
    let shown: Vec<&str> = chosen.iter().map(String::as_str).collect();
    let header = vec![
        "Size",
        "Method",
        "Runs",
        "Optimal",
        "Limit",
        "At the optimum",
        "Mean gap to opt",
        "Max gap to opt",
        "Median time",
        "Errors",
    ];
    let main = Table {
        header,
        rows: out,
        defs: sweep_defs(),
        notes: left_out(rows, &shown, "left out by `--methods`")
            .into_iter()
            .collect(),
    };
    let mut s = render(format, &main);
    if let Some(t) = savings(&sizes) {
        s.push('\n');
        s.push_str(&render(format, &t));
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations_in_engineering_units() {
        assert_eq!(duration(0.0000347), "34.7 µs");
        assert_eq!(duration(0.741), "741 ms");
        assert_eq!(duration(600.0), "600 s");
        assert_eq!(duration(1.5), "1.50 s");
        assert_eq!(duration(0.0009999), "1.00 ms");
        assert_eq!(duration(1234.0), "1234 s");
    }

    #[test]
    fn latex_escapes_what_latex_would_choke_on() {
        assert_eq!(latex_escape("a_1 & 5% µs"), "a\\_1 \\& 5\\% $\\mu$s");
    }
}
