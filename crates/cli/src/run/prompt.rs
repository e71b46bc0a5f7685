//! The operator's front end of `diagseq run`: a line prompt on the terminal.
//!
//! Lines, not raw keystrokes: the terminal's own line editing and echo
//! work, a typo can be corrected before Enter, and the same loop serves a
//! pipe. Commands: `p`/`f` (also `pass`/`fail`, `0`/`1`), `u` undo, `q`
//! quit, `TASK=p|f` the outcome of a task the tree did not ask for, `?`.

use super::{exit_code, key_or_dash, named, secs, EXIT_UNFINISHED};
use anyhow::{Context, Result};
use diagseq_core::walk::{diagnosis_key, parse_named};
use diagseq_core::{Instance, Position, TaskOutcome, Walk};
use std::fmt::Write as _;
use std::io::{BufRead, Write};

/// The most faults listed in a state; the rest are counted.
const SHOWN: usize = 8;

const HELP: &str = "p pass, f fail (also 0/1), u undo the last outcome, q quit;\n\
TASK=p|f records a task the tree did not ask for; ? shows this";

fn probability(p: Option<f64>) -> String {
    match p {
        None => "-".into(),
        Some(p) if p == 0.0 || p >= 0.001 => format!("{p:.3}"),
        Some(p) => format!("{p:.1e}"),
    }
}

/// The state of a walk as the operator reads it (several lines).
pub(super) fn state_text(walk: &Walk<'_>) -> String {
    let inst = walk.instance();
    let mut s = String::new();
    match walk.position() {
        Position::Next(n) => {
            let from = inst.position_name(n.from);
            let _ = writeln!(
                s,
                "step {}: run {} (from {from}: {} s)",
                walk.path().len() + 1,
                inst.task_label(n.task, n.pose),
                secs(n.step_time)
            );
            // Unknown (`-`) where every fault still possible has prior 0.
            let (p, f) = walk.outcome_probabilities().unzip();
            let _ = writeln!(
                s,
                "  outcome     pass {}  fail {}",
                probability(p),
                probability(f)
            );
            let _ = writeln!(s, "  possible    {}", possible_text(walk));
            let rem = walk
                .expected_remaining()
                .map_or("-".into(), |r| format!("{} s", secs(r)));
            let _ = writeln!(
                s,
                "  elapsed     {} s, expected remaining {rem}",
                secs(walk.elapsed())
            );
        }
        Position::Diagnosis(d) => {
            let names = diagnosis_key(inst, &d.faults);
            if d.faults.len() > 1 {
                // A group leaf: its names as the export writes them, and
                // the members' posteriors.
                let _ = writeln!(
                    s,
                    "diagnosis     {names} (an ambiguity group: one of these {}, no probe tells them apart)",
                    d.faults.len()
                );
                let _ = writeln!(s, "  possible    {}", possible_text(walk));
            } else {
                let _ = writeln!(s, "diagnosis     {names}");
            }
            let _ = writeln!(s, "  elapsed     {} s planned", secs(walk.elapsed()));
        }
        Position::Contradiction(c) => {
            let all: Vec<String> = c.ruled_out.iter().map(|(o, _)| named(inst, *o)).collect();
            let _ = writeln!(
                s,
                "contradiction: no known fault explains {} (an unmodelled fault or a wrong probe?)",
                all.join(",")
            );
            let _ = writeln!(
                s,
                "  before {} only {} remained",
                all.last().map_or("", |x| x.as_str()),
                inst.fault_names(&c.before_last).join(" ")
            );
            for (o, set) in &c.ruled_out {
                let names = inst.fault_names(set);
                let names = if names.is_empty() {
                    "none".into()
                } else {
                    names.join(" ")
                };
                let _ = writeln!(s, "  {} rules out {names}", named(inst, *o));
            }
        }
    }
    let _ = writeln!(s, "  path        {}", key_or_dash(inst, walk.path()));
    if !walk.extra().is_empty() {
        let _ = writeln!(s, "  off path    {}", key_or_dash(inst, walk.extra()));
    }
    s
}

fn possible_text(walk: &Walk<'_>) -> String {
    let inst = walk.instance();
    let post = walk.posterior();
    let mut parts: Vec<String> = post
        .iter()
        .take(SHOWN)
        .map(|(k, p)| format!("{} {}", inst.faults()[*k].name, probability(*p)))
        .collect();
    if post.len() > SHOWN {
        parts.push(format!("and {} more", post.len() - SHOWN));
    }
    parts.join("  ")
}

fn prompt(walk: &Walk<'_>) -> String {
    match walk.position() {
        Position::Next(n) => format!(
            "{} outcome? [p]ass [f]ail [u]ndo [q]uit > ",
            walk.instance().task_label(n.task, n.pose)
        ),
        Position::Diagnosis(_) => "[u]ndo the last outcome, or Enter to finish > ".into(),
        Position::Contradiction(_) => "[u]ndo the last outcome or [q]uit > ".into(),
    }
}

/// What one line asks for.
enum Command {
    Undo,
    Quit,
    Help,
    Finish,
    Record(Option<usize>, TaskOutcome),
    Unknown(String),
}

fn parse(inst: &Instance, line: &str) -> Command {
    let l = line.trim();
    match l.to_ascii_lowercase().as_str() {
        "u" | "undo" => return Command::Undo,
        "q" | "quit" | "exit" => return Command::Quit,
        "?" | "h" | "help" => return Command::Help,
        "" => return Command::Finish,
        _ => {}
    }
    if let Some(o) = TaskOutcome::parse(l) {
        return Command::Record(None, o);
    }
    // `--outcomes`'s item syntax: split at the last `=`, `\,` for a comma.
    if l.contains('=') {
        return match parse_named(inst, line.trim_end_matches(['\n', '\r'])) {
            Ok(o) => Command::Record(Some(o.task), o.outcome),
            Err(e) => Command::Unknown(e.to_string()),
        };
    }
    Command::Unknown(format!("{l:?} is not a command"))
}

/// Runs the prompt on stdin and stdout; returns the exit code.
pub(super) fn interactive(walk: &mut Walk<'_>, title: &str) -> Result<i32> {
    let stdin = std::io::stdin();
    let mut input = stdin.lock();
    let mut out = std::io::stdout().lock();
    writeln!(out, "{title}")?;
    writeln!(out, "{HELP}")?;
    let mut show = true;
    loop {
        if show {
            write!(out, "\n{}", state_text(walk))?;
        }
        write!(out, "{}", prompt(walk))?;
        out.flush()?;
        let mut line = String::new();
        if input.read_line(&mut line).context("stdin")? == 0 {
            writeln!(out)?;
            break;
        }
        show = true;
        let done = matches!(walk.position(), Position::Diagnosis(_));
        match parse(walk.instance(), &line) {
            Command::Quit => break,
            Command::Finish if done => break,
            Command::Finish => show = false,
            Command::Help => {
                writeln!(out, "{HELP}")?;
                show = false;
            }
            Command::Undo => {
                if !walk.undo() {
                    writeln!(out, "nothing to undo")?;
                    show = false;
                }
            }
            Command::Record(task, o) => {
                let r = match task {
                    None => walk.record(o),
                    Some(i) => walk.record_task(i, o),
                };
                if let Err(e) = r {
                    writeln!(out, "{e}")?;
                    show = false;
                }
            }
            Command::Unknown(msg) => {
                writeln!(out, "{msg} (? for help)")?;
                show = false;
            }
        }
    }
    let code = exit_code(walk);
    if code == EXIT_UNFINISHED {
        writeln!(
            out,
            "stopped before a diagnosis; the outcomes so far: {}",
            key_or_dash(walk.instance(), walk.recorded())
        )?;
    }
    Ok(code)
}
