//! `diagseq run INSTANCE TREE`: step through a policy tree as the cell does.
//!
//! Three front ends over one [`Walk`]: an interactive prompt for an
//! operator (the default), JSON lines for a controller (`--jsonl`), and a
//! one-shot answer for scripts (`--outcomes`, or `--outcome` repeated). Exit codes: 0 a diagnosis
//! (or, with `--outcomes`, the next task), 1 bad input, 2 usage,
//! [`EXIT_CONTRADICTION`] outcomes no known fault explains,
//! [`EXIT_UNFINISHED`] the session ended before a diagnosis.

use anyhow::{Context, Result};
use clap::Args;
use diagseq_core::json;
use diagseq_core::walk::{outcomes_key, Named, Outcomes};
use diagseq_core::{
    Instance, Observation, PolicyTree, Position, TaskOutcome, ValidateOptions, Walk, WalkError,
};
use serde_json::{json, Value};
use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};

mod prompt;
mod protocol;

/// Exit code when no fault of the instance explains the outcomes.
pub const EXIT_CONTRADICTION: i32 = 3;
/// Exit code when the session ends (q, end of input) before a diagnosis.
pub const EXIT_UNFINISHED: i32 = 4;

/// Arguments of `diagseq run`.
#[derive(Args)]
pub struct RunArgs {
    /// The instance (JSON).
    instance: PathBuf,
    /// A policy tree for it (JSON, as `solve --tree-out` writes).
    tree: PathBuf,
    /// JSON lines on stdin and stdout, for a controller (the protocol is in
    /// the README).
    ///
    /// At the leaf, `diagnosis` is the fault's name (a string) for a single
    /// fault, and at an ambiguity group's leaf the list of its faults' names
    /// in file order, such as `["F3", "F7"]`; a group's state also has
    /// `possible`, each member's posterior (`[{"fault", "probability"}]`,
    /// most likely first).
    #[arg(long, conflicts_with = "one_shot")]
    jsonl: bool,
    /// One shot: the outcomes so far, `T3=fail,T1=pass` (any order) or a
    /// string such as `pfp` / `010` in tree order; prints the next task or
    /// the diagnosis. Each item is split at its last `=`; write a `,` in a
    /// task name as `\,` (and a `\` as `\\`), or use --outcome.
    #[arg(long, value_name = "OUTCOMES", group = "one_shot")]
    outcomes: Option<String>,
    /// One shot, one outcome per flag (repeat it): `--outcome T3=fail
    /// --outcome "Probe, left=pass"`. The task name is everything before
    /// the last `=`, as written, so any task name can be given.
    #[arg(long, value_name = "TASK=OUTCOME", group = "one_shot")]
    outcome: Vec<String>,
    /// With --outcomes or --outcome: print the state as one JSON object
    /// (a `--jsonl` state: `diagnosis` a name, or a list at a group leaf).
    #[arg(long, requires = "one_shot")]
    json: bool,
    /// Read a tree whose `instance` field names another instance.
    #[arg(long)]
    ignore_name: bool,
}

/// Reads the instance and the tree, naming the file of any error.
pub(crate) fn load_pair(
    ipath: &Path,
    tpath: &Path,
    ignore_name: bool,
) -> Result<(Instance, json::TreeFile)> {
    let (inst, _) = json::read_instance(ipath, ValidateOptions::default())?;
    if inst.uncertain().is_some() {
        anyhow::bail!(
            "{}: run and export do not support uncertain outcomes (misdiagnosis_cost) yet",
            ipath.display()
        );
    }
    let tf = json::read_tree_for(&inst, tpath, !ignore_name)?;
    Ok((inst, tf))
}

/// Starts a walk, naming the tree file if the tree is invalid.
pub(crate) fn start<'a>(
    inst: &'a Instance,
    tree: &'a PolicyTree,
    tpath: &Path,
) -> Result<Walk<'a>> {
    Walk::new(inst, tree).with_context(|| tpath.display().to_string())
}

/// Runs `diagseq run`. Ends the process with [`EXIT_CONTRADICTION`] or
/// [`EXIT_UNFINISHED`] where those apply (stdout flushed first).
pub fn run(a: RunArgs) -> Result<()> {
    let (inst, tf) = load_pair(&a.instance, &a.tree, a.ignore_name)?;
    let mut walk = start(&inst, &tf.tree, &a.tree)?;
    let code = if let Some(text) = &a.outcomes {
        let outcomes = Outcomes::parse(walk.instance(), text)
            .map_err(|e| outcomes_error("--outcomes", walk.instance(), e))?;
        one_shot(
            &mut walk,
            &outcomes,
            &format!("--outcomes {text:?}"),
            a.json,
        )?
    } else if !a.outcome.is_empty() {
        let outcomes = Outcomes::parse_each(walk.instance(), &a.outcome)
            .map_err(|e| outcomes_error("--outcome", walk.instance(), e))?;
        one_shot(&mut walk, &outcomes, "--outcome", a.json)?
    } else if a.jsonl {
        jsonl(
            &mut walk,
            std::io::stdin().lock(),
            &mut std::io::stdout().lock(),
        )?
    } else {
        let title = format!(
            "{}: policy tree by {}, expected duration {}",
            inst.name(),
            if tf.method.is_empty() {
                "?"
            } else {
                &tf.method
            },
            walk.expected_remaining().map_or("-".into(), secs)
        );
        prompt::interactive(&mut walk, &title)?
    };
    std::io::stdout().flush()?;
    if code != 0 {
        crate::interrupt::exit(code);
    }
    Ok(())
}

/// A one-shot's parse error, with a hint where a task name has a comma
/// (the likely cause of an unknown name in `--outcomes`).
fn outcomes_error(flag: &str, inst: &Instance, e: WalkError) -> anyhow::Error {
    let hint = match &e {
        WalkError::UnknownTask { .. } | WalkError::MissingOutcome { .. }
            if flag == "--outcomes" && inst.tasks().iter().any(|t| t.contains(',')) =>
        {
            " (a ',' in a task name is written '\\,', or give each outcome with --outcome TASK=OUTCOME)"
        }
        _ => "",
    };
    anyhow::anyhow!("{flag}: {e}{hint}")
}

fn one_shot(walk: &mut Walk<'_>, outcomes: &Outcomes, what: &str, as_json: bool) -> Result<i32> {
    let used = outcomes.apply(walk).with_context(|| what.to_string())?;
    let mut out = std::io::stdout().lock();
    if as_json {
        writeln!(out, "{}", protocol::state_line(walk))?;
    } else if !matches!(walk.position(), Position::Contradiction(_)) {
        write!(out, "{}", prompt::state_text(walk))?;
    }
    if let Position::Contradiction(c) = walk.position() {
        let rest = outcomes.len() - used;
        let unused = match rest {
            0 => String::new(),
            1 => "; the outcome after it was not used".into(),
            n => format!("; the {n} outcomes after it were not used"),
        };
        let flag = what.split(' ').next().unwrap_or(what);
        eprintln!("error: {flag}: {}{unused}", c.message(walk.instance()));
        return Ok(EXIT_CONTRADICTION);
    }
    Ok(0)
}

/// A diagnosis in JSON: the fault's name, or the list of a group leaf's names.
pub(crate) fn diagnosis_json(inst: &Instance, faults: &[usize]) -> Value {
    match faults {
        [k] => json!(inst.faults()[*k].name),
        many => json!(many
            .iter()
            .map(|&k| &inst.faults()[k].name)
            .collect::<Vec<_>>()),
    }
}

/// One line of the `--jsonl` input, applied to the walk.
fn apply_jsonl(walk: &mut Walk<'_>, line: &str) -> Result<(), String> {
    let v: Value = serde_json::from_str(line).map_err(|e| format!("invalid JSON: {e}"))?;
    let obj = v.as_object().ok_or_else(|| {
        format!("expected an object such as {{\"outcome\": \"pass\"}}, found {v}")
    })?;
    if obj.get("undo") == Some(&Value::Bool(true)) {
        return if walk.undo() {
            Ok(())
        } else {
            Err("undo: no outcome to undo".into())
        };
    }
    let outcome = match obj.get("outcome") {
        Some(Value::String(s)) => TaskOutcome::parse(s),
        Some(Value::Number(n)) => n.as_u64().and_then(|n| TaskOutcome::parse(&n.to_string())),
        _ => None,
    }
    .ok_or_else(|| {
        format!("expected {{\"outcome\": \"pass\"|\"fail\"}} (optionally with \"task\") or {{\"undo\": true}}, found {v}")
    })?;
    let inst = walk.instance();
    let result = match obj.get("task") {
        None => walk.record(outcome),
        Some(Value::String(t)) => match inst.task_index(t) {
            Some(i) => walk.record_task(i, outcome),
            None => return Err(format!("task: unknown task {t:?}")),
        },
        Some(other) => return Err(format!("task: expected a task name, found {other}")),
    };
    result.map_err(|e| e.to_string())
}

/// The controller protocol: a state per line out, an outcome per line in.
/// Ends at the diagnosis (exit 0) or at the end of input.
pub(crate) fn jsonl(walk: &mut Walk<'_>, input: impl BufRead, out: &mut impl Write) -> Result<i32> {
    writeln!(out, "{}", protocol::state_line(walk))?;
    out.flush()?;
    for (i, line) in input.lines().enumerate() {
        let line = line.context("stdin")?;
        if line.trim().is_empty() {
            continue;
        }
        match apply_jsonl(walk, &line) {
            Ok(()) => writeln!(out, "{}", protocol::state_line(walk))?,
            Err(e) => writeln!(out, "{}", json!({"error": format!("line {}: {e}", i + 1)}))?,
        }
        out.flush()?;
        if let Position::Diagnosis(_) = walk.position() {
            return Ok(0);
        }
    }
    Ok(exit_code(walk))
}

/// The exit code of a session that stops where `walk` stands.
pub(crate) fn exit_code(walk: &Walk<'_>) -> i32 {
    match walk.position() {
        Position::Diagnosis(_) => 0,
        Position::Contradiction(_) => EXIT_CONTRADICTION,
        Position::Next(_) => EXIT_UNFINISHED,
    }
}

/// A time in seconds with three decimals.
pub(crate) fn secs(x: f64) -> String {
    format!("{x:.3}")
}

/// Observations as `T1=pass,T2=fail` (or `-` for none).
pub(crate) fn key_or_dash(inst: &Instance, obs: &[Observation]) -> String {
    if obs.is_empty() {
        "-".into()
    } else {
        outcomes_key(inst, obs)
    }
}

/// `T3=fail` for messages.
pub(crate) fn named(inst: &Instance, o: Observation) -> String {
    Named(inst, o).to_string()
}
