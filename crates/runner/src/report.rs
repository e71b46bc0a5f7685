//! Tables rendered from a result CSV alone.
//!
//! - [`table1`]: the paper's Table 1 layout — Prob | MILP Sol, Gap, Time |
//!   Initial Sol, Gap | Local search Sol, Gap — with Gap as the paper defines
//!   it (relative to the best value any algorithm delivered on the instance),
//!   plus what the paper could not show: the exact optimum and its time, the
//!   MILP's bound, and local search's gap to the proven optimum.
//! - [`sweep`]: per size and method, the count of runs that proved their
//!   value optimal ("Optimal") and of runs whose value is the proven optimum
//!   (to 1e-9, "At the optimum"), the mean and max gap to the optimum, the
//!   median time; and the savings of the policy tree over the fixed-sequence
//!   baselines.

use crate::experiment::Row;
use diagseq_core::Status;
use std::collections::BTreeMap;
use std::fmt::Write;

/// Output format of a table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Markdown,
    Latex,
    Csv,
}

impl Format {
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

fn render(format: Format, header: &[&str], rows: &[Vec<String>]) -> String {
    let mut s = String::new();
    match format {
        Format::Markdown => {
            let _ = writeln!(s, "| {} |", header.join(" | "));
            let _ = writeln!(
                s,
                "|{}|",
                header.iter().map(|_| "---").collect::<Vec<_>>().join("|")
            );
            for r in rows {
                let _ = writeln!(s, "| {} |", r.join(" | "));
            }
        }
        Format::Latex => {
            let _ = writeln!(s, "\\begin{{tabular}}{{l{}}}", "r".repeat(header.len() - 1));
            let _ = writeln!(s, "\\hline");
            let _ = writeln!(
                s,
                "{} \\\\",
                header.join(" & ").replace('%', "\\%").replace('_', "\\_")
            );
            let _ = writeln!(s, "\\hline");
            for r in rows {
                let _ = writeln!(
                    s,
                    "{} \\\\",
                    r.join(" & ").replace('%', "\\%").replace('_', "\\_")
                );
            }
            let _ = writeln!(s, "\\hline\n\\end{{tabular}}");
        }
        Format::Csv => {
            let mut w = csv::Writer::from_writer(Vec::new());
            let _ = w.write_record(header);
            for r in rows {
                let _ = w.write_record(r);
            }
            s = String::from_utf8_lossy(&w.into_inner().unwrap_or_default()).into_owned();
        }
    }
    s
}

fn pct(x: Option<f64>) -> String {
    x.map(|g| format!("{:.2}%", 100.0 * g))
        .unwrap_or_else(|| "–".into())
}
/// A time in seconds to three significant digits (600, 0.741, 0.000128).
fn secs(t: f64) -> String {
    if t.is_nan() || t <= 0.0 || t.is_infinite() {
        return format!("{t}");
    }
    let d = (2 - t.log10().floor() as i32).max(0) as usize;
    format!("{t:.d$}")
}

fn num(x: Option<f64>, d: usize) -> String {
    x.map(|v| format!("{v:.d$}")).unwrap_or_else(|| "–".into())
}

fn by_instance(rows: &[Row]) -> Vec<(String, BTreeMap<String, &Row>)> {
    let mut out: Vec<(String, BTreeMap<String, &Row>)> = Vec::new();
    for r in rows {
        if out.last().is_none_or(|(n, _)| n != &r.instance) {
            out.push((r.instance.clone(), BTreeMap::new()));
        }
        if let Some(last) = out.last_mut() {
            last.1.insert(r.method.clone(), r);
        }
    }
    out
}

fn ok_value(r: Option<&&Row>) -> Option<f64> {
    r.filter(|r| r.status != Status::Error)
        .and_then(|r| r.value)
}

/// The paper's Table 1, extended with the proven optimum.
pub fn table1(rows: &[Row], format: Format) -> String {
    let header = [
        "Prob",
        "MILP Sol",
        "Gap",
        "Time (s)",
        "MILP bound",
        "Initial Sol",
        "Gap",
        "Local search Sol",
        "Gap",
        "Exact Sol",
        "Time (s)",
        "LS gap to opt",
        "Initial gap to opt",
    ];
    let mut out = Vec::new();
    for (name, m) in by_instance(rows) {
        let vals: Vec<f64> = ["milp", "epc", "ls", "exact"]
            .iter()
            .filter_map(|k| ok_value(m.get(*k)))
            .collect();
        let best = vals.iter().copied().fold(f64::INFINITY, f64::min);
        let gap_best =
            |k: &str| ok_value(m.get(k)).map(|v| if best > 0.0 { (v - best) / best } else { 0.0 });
        let opt = m
            .get("exact")
            .filter(|r| r.status == Status::Optimal)
            .and_then(|r| r.value);
        let gap_opt = |k: &str| match (ok_value(m.get(k)), opt) {
            (Some(v), Some(o)) if o > 0.0 => Some((v - o) / o),
            (Some(_), Some(_)) => Some(0.0),
            _ => None,
        };
        let time = |k: &str| {
            m.get(k)
                .map(|r| secs(r.time_s))
                .unwrap_or_else(|| "–".into())
        };
        let milp_status = m
            .get("milp")
            .map(|r| {
                if r.status == Status::Optimal {
                    ""
                } else {
                    " (limit)"
                }
            })
            .unwrap_or("");
        out.push(vec![
            name.clone(),
            num(ok_value(m.get("milp")), 2),
            pct(gap_best("milp")),
            format!("{}{}", time("milp"), milp_status),
            num(m.get("milp").and_then(|r| r.lower_bound), 2),
            num(ok_value(m.get("epc")), 2),
            pct(gap_best("epc")),
            num(ok_value(m.get("ls")), 2),
            pct(gap_best("ls")),
            num(opt, 2),
            time("exact"),
            pct(gap_opt("ls")),
            pct(gap_opt("epc")),
        ]);
    }
    render(format, &header, &out)
}

/// The median of a sample (mean of the middle two for an even count).
pub(crate) fn median(v: &mut [f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    })
}

/// The sweep report: per size and method.
pub fn sweep(rows: &[Row], format: Format) -> String {
    let inst = by_instance(rows);
    let mut sizes: BTreeMap<(usize, usize), Vec<&BTreeMap<String, &Row>>> = BTreeMap::new();
    for (_, m) in &inst {
        if let Some(r) = m.values().next() {
            sizes.entry((r.tasks, r.faults)).or_default().push(m);
        }
    }
    let header = [
        "Size",
        "Method",
        "Runs",
        "Optimal",
        "At the optimum",
        "Mean gap to opt",
        "Max gap to opt",
        "Median time (s)",
        "Errors",
    ];
    let mut out = Vec::new();
    let mut savings = Vec::new();
    for ((n, k), list) in &sizes {
        let mut methods: Vec<String> = list.iter().flat_map(|m| m.keys().cloned()).collect();
        methods.sort_by_key(|m| crate::experiment::method_rank(m));
        methods.dedup();
        for meth in &methods {
            let (mut gaps, mut times, mut runs, mut optimal, mut errors) =
                (Vec::new(), Vec::new(), 0, 0, 0);
            let mut at_opt = 0;
            for m in list {
                let Some(r) = m.get(meth) else { continue };
                runs += 1;
                if r.status == Status::Error {
                    errors += 1;
                    continue;
                }
                times.push(r.time_s);
                if r.status == Status::Optimal {
                    optimal += 1;
                }
                let opt = m
                    .get("exact")
                    .filter(|e| e.status == Status::Optimal)
                    .and_then(|e| e.value);
                if let (Some(v), Some(o)) = (r.value, opt) {
                    gaps.push(if o > 0.0 { (v - o) / o } else { 0.0 });
                    if v <= o * (1.0 + 1e-9) + 1e-12 {
                        at_opt += 1;
                    }
                }
            }
            let mean = (!gaps.is_empty()).then(|| gaps.iter().sum::<f64>() / gaps.len() as f64);
            let max = gaps
                .iter()
                .copied()
                .fold(None, |a: Option<f64>, g| Some(a.map_or(g, |a| a.max(g))));
            out.push(vec![
                format!("{n}x{k}"),
                meth.clone(),
                runs.to_string(),
                optimal.to_string(),
                at_opt.to_string(),
                pct(mean),
                pct(max),
                median(&mut times).map(secs).unwrap_or_else(|| "–".into()),
                errors.to_string(),
            ]);
        }
        let save = |base: &str| {
            let v: Vec<f64> = list
                .iter()
                .filter_map(|m| {
                    match (
                        ok_value(m.get(base)),
                        ok_value(m.get("exact")).or(ok_value(m.get("ls"))),
                    ) {
                        (Some(b), Some(t)) if b > 0.0 => Some((b - t) / b),
                        _ => None,
                    }
                })
                .collect();
            (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
        };
        savings.push(vec![
            format!("{n}x{k}"),
            pct(save("fixed-full")),
            pct(save("fixed-stop")),
        ]);
    }
    let mut s = render(format, &header, &out);
    s.push('\n');
    s.push_str(&render(
        format,
        &[
            "Size",
            "Policy tree saves vs fixed-full (mean)",
            "vs fixed-stop (mean)",
        ],
        &savings,
    ));
    s
}
