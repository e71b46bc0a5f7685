//! `diagseq export INSTANCE TREE`: the policy as a flat lookup table, one
//! row per reachable state, for controllers that cannot walk a tree.
//!
//! A row's key is the outcomes so far, in the `--outcomes` syntax of
//! `diagseq run` (`T1=pass,T2=fail`, empty at the root) and as a tree-order
//! string (`pf`); its value is the next task (and pose) or the diagnosis
//! (in the CSV, fault names escaped by the key's rule and a group leaf's
//! joined by `,`: [`diagnosis_key`]).
//! `pass` and `fail` give the row reached by each outcome, so the table is
//! also a state machine.

use crate::run::{diagnosis_json, load_pair, start};
use anyhow::Result;
use clap::{Args, ValueEnum};
use diagseq_core::walk::{diagnosis_key, lookup_table, outcomes_key, TableRow};
use diagseq_core::write::write_atomic;
use diagseq_core::{Instance, Position, TaskOutcome};
use serde::Serialize;
use serde_json::json;
use std::path::PathBuf;

/// The table's file format.
#[derive(Clone, Copy, ValueEnum)]
enum Format {
    /// One header line and one line per state.
    Csv,
    /// A JSON object with one object per state under "rows".
    JsonTable,
}

/// Arguments of `diagseq export`.
#[derive(Args)]
pub struct ExportArgs {
    /// The instance (JSON).
    instance: PathBuf,
    /// A policy tree for it (JSON).
    tree: PathBuf,
    /// The table's format.
    #[arg(short, long, value_enum, default_value = "csv")]
    format: Format,
    /// Write the table to FILE (default: stdout; folder created if missing).
    #[arg(short, long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Read a tree whose `instance` field names another instance.
    #[arg(long)]
    ignore_name: bool,
}

/// The CSV columns, in order.
pub const COLUMNS: [&str; 12] = [
    "id",
    "outcomes",
    "tree_order",
    "depth",
    "next_task",
    "pose",
    "diagnosis",
    "pass",
    "fail",
    "probability",
    "elapsed",
    "expected_remaining",
];

/// Runs `diagseq export`.
pub fn export(a: ExportArgs) -> Result<()> {
    if let Some(path) = &a.out {
        crate::output::check_output(path, "--out", &[&a.instance, &a.tree])?;
    }
    let (inst, tf) = load_pair(&a.instance, &a.tree, a.ignore_name)?;
    let mut walk = start(&inst, &tf.tree, &a.tree)?;
    let rows = lookup_table(&mut walk)?;
    let text = match a.format {
        Format::Csv => csv_text(&inst, &rows)?,
        Format::JsonTable => json_text(&inst, &tf.method, &rows),
    };
    match &a.out {
        Some(path) => {
            write_atomic(path, text.as_bytes())?;
            eprintln!("wrote {} ({} states)", path.display(), rows.len());
        }
        None => print!("{text}"),
    }
    Ok(())
}

fn tree_order(row: &TableRow) -> String {
    row.path
        .iter()
        .map(|o| match o.outcome {
            TaskOutcome::Pass => 'p',
            TaskOutcome::Fail => 'f',
        })
        .collect()
}

/// (next task, its pose, diagnosis) names of a row; the task or the
/// diagnosis is empty, the pose too without poses.
fn action(inst: &Instance, row: &TableRow) -> (String, String, String) {
    match &row.position {
        Position::Next(n) => (
            inst.tasks()[n.task].clone(),
            n.pose
                .and_then(|p| inst.pose_name(p))
                .unwrap_or_default()
                .to_string(),
            String::new(),
        ),
        Position::Diagnosis(d) => (String::new(), String::new(), diagnosis_key(inst, &d.faults)),
        // A valid tree walked by its own outcomes never contradicts itself.
        Position::Contradiction(_) => (String::new(), String::new(), String::new()),
    }
}

fn opt<T: ToString>(x: Option<T>) -> String {
    x.map(|v| v.to_string()).unwrap_or_default()
}

fn csv_text(inst: &Instance, rows: &[TableRow]) -> Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(COLUMNS)?;
    for r in rows {
        let (next, pose, diagnosis) = action(inst, r);
        w.write_record([
            r.id.to_string(),
            outcomes_key(inst, &r.path),
            tree_order(r),
            r.path.len().to_string(),
            next,
            pose,
            diagnosis,
            opt(r.pass),
            opt(r.fail),
            r.probability.to_string(),
            r.elapsed.to_string(),
            opt(r.expected_remaining),
        ])?;
    }
    Ok(String::from_utf8(
        w.into_inner().map_err(|e| anyhow::anyhow!("{e}"))?,
    )?)
}

/// The task of a row's next step; `pose` is null without poses.
#[derive(Serialize)]
struct NextJson<'a> {
    task: &'a str,
    pose: Option<&'a str>,
}

/// One row of the JSON table, keys in the CSV's order.
#[derive(Serialize)]
struct RowJson<'a> {
    id: usize,
    outcomes: String,
    tree_order: String,
    depth: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    next: Option<NextJson<'a>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    diagnosis: Option<serde_json::Value>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pass: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    fail: Option<usize>,
    probability: f64,
    elapsed: f64,
    expected_remaining: Option<f64>,
}

fn row_json<'a>(inst: &'a Instance, r: &TableRow) -> RowJson<'a> {
    let (next, diagnosis) = match &r.position {
        Position::Next(n) => (
            Some(NextJson {
                task: &inst.tasks()[n.task],
                pose: n.pose.and_then(|p| inst.pose_name(p)),
            }),
            None,
        ),
        Position::Diagnosis(d) => (None, Some(diagnosis_json(inst, &d.faults))),
        Position::Contradiction(_) => (None, None),
    };
    RowJson {
        id: r.id,
        outcomes: outcomes_key(inst, &r.path),
        tree_order: tree_order(r),
        depth: r.path.len(),
        next,
        diagnosis,
        pass: r.pass,
        fail: r.fail,
        probability: r.probability,
        elapsed: r.elapsed,
        expected_remaining: r.expected_remaining,
    }
}

/// The JSON table: a header object with one row per line.
fn json_text(inst: &Instance, method: &str, rows: &[TableRow]) -> String {
    let lines: Vec<String> = rows
        .iter()
        .map(|r| {
            format!(
                "    {}",
                serde_json::to_string(&row_json(inst, r)).unwrap_or_default()
            )
        })
        .collect();
    format!(
        "{{\n  \"instance\": {},\n  \"method\": {},\n  \"rows\": [\n{}\n  ]\n}}\n",
        json!(inst.name()),
        json!(method),
        lines.join(",\n")
    )
}
