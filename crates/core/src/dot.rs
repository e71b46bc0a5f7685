//! Graphviz DOT export of a policy tree: tasks as boxes, edges labelled by
//! outcome, leaves showing the fault, its prior and its duration.

use crate::instance::Instance;
use crate::tree::{evaluate, PolicyTree, Vertex};
use std::fmt::Write;

fn quote(s: &str) -> String {
    format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""))
}

/// The tree as a DOT digraph. Leaf durations come from the evaluator; an
/// invalid tree is still drawn, without durations.
pub fn to_dot(instance: &Instance, tree: &PolicyTree) -> String {
    let durations = evaluate(instance, tree).ok().map(|e| e.durations);
    let mut out = String::new();
    let title = match evaluate(instance, tree) {
        Ok(e) => format!(
            "{}: expected duration {:.4}",
            instance.name(),
            e.expected_duration
        ),
        Err(_) => instance.name().to_string(),
    };
    let _ = writeln!(out, "digraph policy {{");
    let _ = writeln!(out, "  label={}; labelloc=t;", quote(&title));
    let _ = writeln!(
        out,
        "  node [fontname=\"Helvetica\"]; edge [fontname=\"Helvetica\"];"
    );
    for (id, v) in tree.vertices().iter().enumerate() {
        match v {
            Vertex::Test { task, pass, fail } => {
                let name = instance
                    .tasks()
                    .get(*task)
                    .map(String::as_str)
                    .unwrap_or("?");
                let _ = writeln!(out, "  v{id} [shape=box, label={}];", quote(name));
                let _ = writeln!(out, "  v{id} -> v{pass} [label=\"pass\"];");
                let _ = writeln!(out, "  v{id} -> v{fail} [label=\"fail\", style=dashed];");
            }
            Vertex::Leaf { fault } => {
                let (name, p) = instance
                    .faults()
                    .get(*fault)
                    .map(|f| (f.name.as_str(), f.probability))
                    .unwrap_or(("?", f64::NAN));
                let d = durations
                    .as_ref()
                    .and_then(|d| d.get(*fault))
                    .map(|d| format!("\\nd = {d:.3}"))
                    .unwrap_or_default();
                let _ = writeln!(
                    out,
                    "  v{id} [shape=ellipse, label=\"{}\\np = {p:.4}{d}\"];",
                    name.replace('"', "\\\"")
                );
            }
        }
    }
    let _ = writeln!(out, "}}");
    out
}
