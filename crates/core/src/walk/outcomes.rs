//! Outcomes written down: the `--outcomes` syntax (`T3=fail,T1=pass` or a
//! tree-order string such as `pfp`) and the contradiction message.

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

impl Outcomes {
    /// Parses either form: with an `=` the named form, otherwise a string
    /// of `p`/`f`/`0`/`1` in tree order (empty: no outcome yet).
    pub fn parse(instance: &Instance, text: &str) -> Result<Outcomes, WalkError> {
        let text = text.trim();
        if !text.contains('=') {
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
        let mut out = Vec::new();
        for item in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let (name, value) = item.split_once('=').unwrap_or((item, ""));
            let (name, value) = (name.trim(), value.trim());
            let task = instance
                .task_index(name)
                .ok_or_else(|| WalkError::UnknownTask { name: name.into() })?;
            let outcome = TaskOutcome::parse(value).ok_or_else(|| WalkError::BadOutcome {
                value: item.to_string(),
            })?;
            out.push(Observation { task, outcome });
        }
        Ok(Outcomes::Named(out))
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

/// An observation as `T3=fail`.
pub struct Named<'a>(pub &'a Instance, pub Observation);

impl fmt::Display for Named<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = self.0.tasks().get(self.1.task).map_or("?", |s| s.as_str());
        write!(f, "{name}={}", self.1.outcome.as_str())
    }
}

/// Observations as `T3=fail,T1=pass` (the `--outcomes` syntax).
pub fn outcomes_key(instance: &Instance, obs: &[Observation]) -> String {
    obs.iter()
        .map(|&o| Named(instance, o).to_string())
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
