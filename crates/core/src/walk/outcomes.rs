//! Outcomes written down: the `--outcomes` syntax (`T3=fail,T1=pass` or a
//! tree-order string such as `pfp`) and the contradiction message.
//!
//! Every valid task name can be written: an item is split at its *last*
//! unescaped `=` (outcomes never contain one, so a name may), items at
//! unescaped commas, and `\,`, `\=` and `\\` stand for `,`, `=` and `\` in
//! a name (any other backslash is itself). [`outcomes_key`] writes names
//! that way, so a key read back gives the same outcomes; [`diagnosis_key`]
//! writes a diagnosis's fault names by the same rule. A name is looked
//! up as written, then with the spaces around it trimmed, so
//! `T1=pass, T2=fail` reads as it looks.

use super::{Contradiction, Observation, Position, TaskOutcome, Walk, WalkError};
use crate::instance::Instance;
use std::fmt;

/// Outcomes given in one piece, for scripts.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcomes {
    /// `pfp` or `010`: the outcomes of the tasks the tree asks, in order.
    TreeOrder(Vec<TaskOutcome>),
    /// `T3=fail,T1=pass`: outcomes of named tasks, in any order.
    Named(Vec<Observation>),
}

/// Splits `text` at the unescaped occurrences of `sep` (escapes kept).
fn split_unescaped(text: &str, sep: char) -> Vec<&str> {
    let mut parts = Vec::new();
    let (mut start, mut escaped) = (0, false);
    for (i, c) in text.char_indices() {
        if escaped {
            escaped = false;
        } else if c == '\\' {
            escaped = true;
        } else if c == sep {
            parts.push(&text[start..i]);
            start = i + c.len_utf8();
        }
    }
    parts.push(&text[start..]);
    parts
}

/// `text` with `\,`, `\=` and `\\` read as `,`, `=` and `\`.
fn unescape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, chars.peek()) {
            ('\\', Some(&n)) if matches!(n, ',' | '=' | '\\') => {
                out.push(n);
                chars.next();
            }
            _ => out.push(c),
        }
    }
    out
}

/// A task name as the `--outcomes` syntax writes it (`,`, `=` and `\`
/// escaped with `\`).
pub fn escape_task_name(name: &str) -> String {
    let mut out = String::with_capacity(name.len());
    for c in name.chars() {
        if matches!(c, ',' | '=' | '\\') {
            out.push('\\');
        }
        out.push(c);
    }
    out
}

/// The task named `name` (as written, else trimmed).
fn find_task(instance: &Instance, name: &str) -> Result<usize, WalkError> {
    instance
        .task_index(name)
        .or_else(|| instance.task_index(name.trim()))
        .ok_or_else(|| WalkError::UnknownTask {
            name: name.trim().to_string(),
        })
}

/// One `TASK=OUTCOME` (the name unescaped, split at the last unescaped
/// `=`), as `--outcomes` items, `run --outcome` and the prompt read it.
pub fn parse_named(instance: &Instance, item: &str) -> Result<Observation, WalkError> {
    let parts = split_unescaped(item, '=');
    if parts.len() < 2 {
        return Err(WalkError::MissingOutcome {
            item: item.trim().to_string(),
        });
    }
    let value = parts[parts.len() - 1];
    let name = &item[..item.len() - value.len() - 1];
    let task = find_task(instance, &unescape(name))?;
    let outcome = TaskOutcome::parse(value).ok_or_else(|| WalkError::BadOutcome {
        value: item.trim().to_string(),
    })?;
    Ok(Observation { task, outcome })
}

impl Outcomes {
    /// Parses either form: with an `=` the named form, otherwise a string
    /// of `p`/`f`/`0`/`1` in tree order (empty: no outcome yet).
    pub fn parse(instance: &Instance, text: &str) -> Result<Outcomes, WalkError> {
        if !text.contains('=') {
            let text = text.trim();
            if !text
                .chars()
                .all(|c| c.is_whitespace() || "pPfF01".contains(c))
            {
                return Err(WalkError::NotOutcomes { text: text.into() });
            }
            return text
                .chars()
                .filter(|c| !c.is_whitespace())
                .map(|c| {
                    TaskOutcome::parse(&c.to_string()).ok_or_else(|| WalkError::BadOutcome {
                        value: c.to_string(),
                    })
                })
                .collect::<Result<_, _>>()
                .map(Outcomes::TreeOrder);
        }
        split_unescaped(text, ',')
            .into_iter()
            .filter(|s| !s.trim().is_empty())
            .map(|item| parse_named(instance, item))
            .collect::<Result<_, _>>()
            .map(Outcomes::Named)
    }

    /// Named outcomes given one per item (`run --outcome NAME=VALUE`,
    /// repeated): the name is everything before the item's last `=`, as
    /// written (no escapes, no comma splits it), else trimmed.
    pub fn parse_each<S: AsRef<str>>(
        instance: &Instance,
        items: &[S],
    ) -> Result<Outcomes, WalkError> {
        items
            .iter()
            .map(|item| {
                let item = item.as_ref();
                let (name, value) =
                    item.rsplit_once('=')
                        .ok_or_else(|| WalkError::MissingOutcome {
                            item: item.trim().to_string(),
                        })?;
                let task = find_task(instance, name)?;
                let outcome = TaskOutcome::parse(value).ok_or_else(|| WalkError::BadOutcome {
                    value: item.trim().to_string(),
                })?;
                Ok(Observation { task, outcome })
            })
            .collect::<Result<_, _>>()
            .map(Outcomes::Named)
    }

    /// The number of outcomes.
    pub fn len(&self) -> usize {
        match self {
            Outcomes::TreeOrder(v) => v.len(),
            Outcomes::Named(v) => v.len(),
        }
    }

    /// Whether there is none (the root state).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Records these outcomes on `walk`, stopping at the first error or at
    /// the first contradiction (reported at once: the outcomes after it are
    /// not recorded). Returns how many were recorded.
    pub fn apply(&self, walk: &mut Walk<'_>) -> Result<usize, WalkError> {
        let n = self.len();
        for i in 0..n {
            if let Position::Contradiction(_) = walk.position() {
                return Ok(i);
            }
            match self {
                Outcomes::TreeOrder(v) => walk.record(v[i])?,
                Outcomes::Named(v) => walk.record_task(v[i].task, v[i].outcome)?,
            }
        }
        Ok(n)
    }
}

/// An observation as `T3=fail`, in the `--outcomes` syntax (a `,`, `=`
/// or `\` in the task's name escaped with `\`).
pub struct Named<'a>(pub &'a Instance, pub Observation);

impl fmt::Display for Named<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = self.0.tasks().get(self.1.task).map_or("?", |s| s.as_str());
        write!(f, "{}={}", escape_task_name(name), self.1.outcome.as_str())
    }
}

/// Observations as `T3=fail,T1=pass` (the `--outcomes` syntax).
pub fn outcomes_key(instance: &Instance, obs: &[Observation]) -> String {
    obs.iter()
        .map(|&o| Named(instance, o).to_string())
        .collect::<Vec<_>>()
        .join(",")
}

/// A diagnosis written with the same rule as [`outcomes_key`]: each fault's
/// name with `,`, `=` and `\` escaped by `\`, a group leaf's names joined
/// by `,` (in file order). So a group {`A`, `B or C`} (`A,B or C`), a group
/// {`A or B`, `C`} (`A or B,C`) and a single fault `A,B` (`A\,B`) read
/// apart, and splitting at the unescaped commas gives the names back.
pub fn diagnosis_key(instance: &Instance, faults: &[usize]) -> String {
    faults
        .iter()
        .map(|&k| escape_task_name(instance.faults().get(k).map_or("?", |f| f.name.as_str())))
        .collect::<Vec<_>>()
        .join(",")
}

impl Contradiction {
    /// One line: the observations, what each rules out, what was left.
    pub fn message(&self, instance: &Instance) -> String {
        let all: Vec<String> = self
            .ruled_out
            .iter()
            .map(|(o, _)| Named(instance, *o).to_string())
            .collect();
        let each: Vec<String> = self
            .ruled_out
            .iter()
            .map(|(o, set)| {
                let names = instance.fault_names(set);
                let names = if names.is_empty() {
                    "none".to_string()
                } else {
                    names.join(" ")
                };
                format!("{} rules out {names}", Named(instance, *o))
            })
            .collect();
        let left = instance.fault_names(&self.before_last).join(" ");
        let last = all.last().cloned().unwrap_or_default();
        format!(
            "no known fault explains the outcomes {} (an unmodelled fault or a wrong probe?): \
             before {last} only {left} remained; {}",
            all.join(","),
            each.join("; ")
        )
    }
}
