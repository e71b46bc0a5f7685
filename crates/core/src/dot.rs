//! Graphviz DOT export of a policy tree, and the labels every picture of a
//! tree shares: tasks as boxes with the probability the robot runs them,
//! pass edges green and fail edges red (dashed), faults as circles with
//! their prior and their duration in seconds, and a title naming the
//! instance, the method and the expected duration.

use crate::instance::Instance;
use crate::tree::{evaluate, PolicyTree, Vertex};
use std::fmt::Write;

/// The legend of a tree picture.
pub const LEGEND: &str = "boxes: tasks (P = probability the robot runs the task); circles: faults (p = prior, t = duration of the diagnosis under that fault); green = pass, red = fail";

/// A probability for a label: three decimals, or two significant digits
/// below 0.001 (so a rare fault does not read as 0.000).
pub fn prob_label(p: f64) -> String {
    if p >= 0.001 || p == 0.0 {
        format!("{p:.3}")
    } else {
        format!("{p:.1e}")
    }
}

/// A duration in seconds for a label: "12.34 s".
pub fn seconds_label(t: f64) -> String {
    format!("{t:.2} s")
}

/// The title of a picture of `tree`: instance, method (when known), the
/// expected duration and the tree's size; without the duration for a tree
/// that does not fit the instance.
pub fn title(instance: &Instance, tree: &PolicyTree, method: &str) -> String {
    let who = if method.is_empty() {
        instance.name().to_string()
    } else {
        format!("{} — {method}", instance.name())
    };
    match evaluate(instance, tree) {
        Ok(e) => format!(
            "{who}: expected duration {:.4} s, {} task vertices, {}",
            e.expected_duration,
            tree.n_tests(),
            match instance.hypotheses_of() {
                Some(k) => format!("{} hypotheses of {k} faults", instance.n_faults()),
                None => format!("{} faults", instance.n_faults()),
            }
        ),
        Err(_) => who,
    }
}

/// Per vertex, the probability that the diagnosis reaches it: the prior
/// mass of the faults below it (0 for a fault index out of range).
pub fn reach_probabilities(instance: &Instance, tree: &PolicyTree) -> Vec<f64> {
    let n = tree.vertices().len();
    let mut order = Vec::with_capacity(n);
    let mut stack = vec![tree.root()];
    while let Some(id) = stack.pop() {
        if id >= n || order.len() > n {
            continue;
        }
        order.push(id);
        if let Some(Vertex::Test { pass, fail, .. }) = tree.get(id) {
            stack.push(*fail);
            stack.push(*pass);
        }
    }
    let mut mass = vec![0.0; n];
    for &id in order.iter().rev() {
        mass[id] = match tree.get(id) {
            Some(Vertex::Leaf { fault }) if *fault < instance.n_faults() => {
                instance.leaf_probability(*fault)
            }
            Some(Vertex::Leaf { .. }) => 0.0,
            Some(Vertex::Test { pass, fail, .. }) => {
                mass.get(*pass).unwrap_or(&0.0) + mass.get(*fail).unwrap_or(&0.0)
            }
            None => 0.0,
        };
    }
    mass
}

fn quote(s: &str) -> String {
    let s = s
        .replace('\\', "\\\\")
        .replace('"', "\\\"")
        .replace('\n', "\\n");
    format!("\"{s}\"")
}

/// The tree as a DOT digraph, titled with the instance and `method` (may
/// be empty). Leaf durations come from the evaluator; an invalid tree is
/// still drawn, without durations.
pub fn to_dot(instance: &Instance, tree: &PolicyTree, method: &str) -> String {
    let durations = evaluate(instance, tree).ok().map(|e| e.durations);
    let mass = reach_probabilities(instance, tree);
    let mut out = String::new();
    let label = format!("{}\n{LEGEND}", title(instance, tree, method));
    let _ = writeln!(out, "digraph policy {{");
    let _ = writeln!(out, "  label={}; labelloc=t;", quote(&label));
    let _ = writeln!(
        out,
        "  node [fontname=\"Helvetica\"]; edge [fontname=\"Helvetica\"];"
    );
    for (id, v) in tree.vertices().iter().enumerate() {
        match v {
            Vertex::Test { task, pass, fail } => {
                let name = instance.task_label(*task, tree.pose(id));
                let label = format!("{name}\nP={}", prob_label(mass[id]));
                let _ = writeln!(out, "  v{id} [shape=box, label={}];", quote(&label));
                let _ = writeln!(out, "  v{id} -> v{pass} [label=\"pass\", color=\"#008c3c\", fontcolor=\"#008c3c\"];");
                let _ = writeln!(out, "  v{id} -> v{fail} [label=\"fail\", style=dashed, color=\"#c81e1e\", fontcolor=\"#c81e1e\"];");
            }
            Vertex::Leaf { fault } => {
                let (name, p) = if *fault < instance.n_faults() {
                    (
                        instance.leaf_name(*fault),
                        instance.leaf_probability(*fault),
                    )
                } else {
                    ("?".to_string(), f64::NAN)
                };
                let t = durations
                    .as_ref()
                    .and_then(|d| d.get(*fault))
                    .map(|d| format!("\nt={}", seconds_label(*d)))
                    .unwrap_or_default();
                let label = format!("{name}\np={}{t}", prob_label(p));
                let _ = writeln!(out, "  v{id} [shape=circle, label={}];", quote(&label));
            }
        }
    }
    let _ = writeln!(out, "}}");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn probabilities_keep_two_digits_when_rare() {
        assert_eq!(prob_label(0.25), "0.250");
        assert_eq!(prob_label(0.00042), "4.2e-4");
        assert_eq!(prob_label(0.0), "0.000");
        assert_eq!(seconds_label(12.345), "12.35 s");
    }
}
