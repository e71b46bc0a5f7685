//! The JSON objects `diagseq run` writes (`--jsonl`, `--outcomes --json`).
//!
//! Structs rather than maps so that the keys come in the documented order
//! (`next` first, `path` last), which a person reading a session log wants.

use diagseq_core::walk::Contradiction;
use diagseq_core::{Instance, Observation, Position, Walk};
use serde::Serialize;

/// The task asked for next; `pose` is null for instances without poses.
#[derive(Serialize)]
struct Next<'a> {
    task: &'a str,
    pose: Option<&'a str>,
}

/// One observation.
#[derive(Serialize)]
struct Obs<'a> {
    task: &'a str,
    outcome: &'static str,
}

/// A fault still possible and its posterior (null when undefined).
#[derive(Serialize)]
struct Possible<'a> {
    fault: &'a str,
    probability: Option<f64>,
}

#[derive(Serialize)]
struct Probabilities {
    pass: f64,
    fail: f64,
}

#[derive(Serialize)]
struct RuledOut<'a> {
    task: &'a str,
    outcome: &'static str,
    rules_out: Vec<String>,
}

#[derive(Serialize)]
struct ContradictionJson<'a> {
    message: String,
    outcomes: Vec<RuledOut<'a>>,
    possible_before_last: Vec<String>,
}

/// One line of `--jsonl` output.
#[derive(Serialize)]
#[serde(untagged)]
enum State<'a> {
    Next {
        next: Next<'a>,
        outcome_probability: Option<Probabilities>,
        possible: Vec<Possible<'a>>,
        elapsed: f64,
        expected_remaining: Option<f64>,
        path: Vec<Obs<'a>>,
        #[serde(skip_serializing_if = "Vec::is_empty")]
        off_path: Vec<Obs<'a>>,
    },
    Diagnosis {
        /// The fault's name; at a group leaf the list of its names.
        diagnosis: serde_json::Value,
        /// At a group leaf only: each member's posterior.
        #[serde(skip_serializing_if = "Option::is_none")]
        possible: Option<Vec<Possible<'a>>>,
        elapsed: f64,
        path: Vec<Obs<'a>>,
        #[serde(skip_serializing_if = "Vec::is_empty")]
        off_path: Vec<Obs<'a>>,
    },
    Contradiction {
        contradiction: ContradictionJson<'a>,
        path: Vec<Obs<'a>>,
        #[serde(skip_serializing_if = "Vec::is_empty")]
        off_path: Vec<Obs<'a>>,
    },
}

fn observations<'a>(inst: &'a Instance, obs: &[Observation]) -> Vec<Obs<'a>> {
    obs.iter()
        .map(|o| Obs {
            task: &inst.tasks()[o.task],
            outcome: o.outcome.as_str(),
        })
        .collect()
}

fn contradiction<'a>(inst: &'a Instance, c: &Contradiction) -> ContradictionJson<'a> {
    ContradictionJson {
        message: c.message(inst),
        outcomes: c
            .ruled_out
            .iter()
            .map(|(o, set)| RuledOut {
                task: &inst.tasks()[o.task],
                outcome: o.outcome.as_str(),
                rules_out: inst.fault_names(set),
            })
            .collect(),
        possible_before_last: inst.fault_names(&c.before_last),
    }
}

/// The state of a walk as one line of JSON.
pub(crate) fn state_line(walk: &Walk<'_>) -> String {
    let inst = walk.instance();
    let (path, off_path) = (
        observations(inst, walk.path()),
        observations(inst, walk.extra()),
    );
    let possible = || {
        walk.posterior()
            .into_iter()
            .map(|(k, probability)| Possible {
                fault: &inst.faults()[k].name,
                probability,
            })
            .collect()
    };
    let state = match walk.position() {
        Position::Next(n) => State::Next {
            next: Next {
                task: &inst.tasks()[n.task],
                pose: n.pose.and_then(|p| inst.pose_name(p)),
            },
            outcome_probability: walk
                .outcome_probabilities()
                .map(|(pass, fail)| Probabilities { pass, fail }),
            possible: possible(),
            elapsed: walk.elapsed(),
            expected_remaining: walk.expected_remaining(),
            path,
            off_path,
        },
        Position::Diagnosis(d) => State::Diagnosis {
            diagnosis: super::diagnosis_json(inst, &d.faults),
            possible: (d.faults.len() > 1).then(possible),
            elapsed: walk.elapsed(),
            path,
            off_path,
        },
        Position::Contradiction(c) => State::Contradiction {
            contradiction: contradiction(inst, &c),
            path,
            off_path,
        },
    };
    serde_json::to_string(&state).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
}
