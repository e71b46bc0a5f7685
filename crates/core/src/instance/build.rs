//! Builders for small instances in tests, benches and docs.

use super::*;

/// The tests' 4-task, 4-fault example: fault-free (F1), two broken
/// parts, a dead board (F4); tasks on a line, one unit apart.
pub fn sample() -> Instance {
    instance(
        "sample",
        &["0000", "0110", "0100", "1111"],
        &[0.4, 0.3, 0.2, 0.1],
        // Home one unit before T1: |i - j| between tasks, j + 1 from home.
        (0..=4)
            .map(|i: usize| {
                (0..=4usize)
                    .map(|j| match (i, j) {
                        (0, 0) => 0.0,
                        (0, t) | (t, 0) => (t + 1) as f64,
                        (a, b) => a.abs_diff(b) as f64,
                    })
                    .collect()
            })
            .collect(),
    )
    .expect("a valid instance")
}

/// `examples/pcb4.json`: the README's worked example (optimum 6.375).
pub fn pcb4() -> Instance {
    instance(
        "pcb4",
        &["0000", "0110", "0100", "1111"],
        &[0.40, 0.25, 0.20, 0.15],
        vec![
            vec![0.0, 2.0, 3.0, 3.5, 4.0],
            vec![2.0, 0.0, 1.5, 2.0, 2.5],
            vec![2.5, 1.5, 0.0, 1.0, 2.0],
            vec![3.0, 2.0, 1.0, 0.0, 1.5],
            vec![3.5, 2.5, 2.0, 1.5, 0.0],
        ],
    )
    .expect("a valid instance")
}

/// An instance with tasks `T1..TN`, faults `F1..FK`, the given
/// signatures and probabilities, and the given (N+1)x(N+1) matrix.
pub fn instance(
    name: &str,
    signatures: &[&str],
    probabilities: &[f64],
    durations: Vec<Vec<f64>>,
) -> Result<Instance, ValidationError> {
    let n = signatures.first().map(|s| s.len()).unwrap_or(0);
    let data = InstanceData {
        name: name.to_string(),
        tasks: (1..=n).map(|i| format!("T{i}")).collect(),
        faults: signatures
            .iter()
            .zip(probabilities)
            .enumerate()
            .map(|(k, (s, &p))| (format!("F{}", k + 1), p, s.to_string()))
            .collect(),
        durations,
        extra: Map::new(),
        ..InstanceData::default()
    };
    Instance::new(data, ValidateOptions::default()).map(|(i, _)| i)
}

/// A matrix with every move costing `c` (and 0 on the diagonal).
pub fn uniform_durations(n: usize, c: f64) -> Vec<Vec<f64>> {
    (0..=n)
        .map(|i| (0..=n).map(|j| if i == j { 0.0 } else { c }).collect())
        .collect()
}

/// An asymmetric matrix of moves costing `base + step x ((7i + 3j) mod 5)`
/// (0 on the diagonal): five distinct costs, so that the order of the tasks
/// matters in tests.
pub fn patterned_durations(n: usize, base: f64, step: f64) -> Vec<Vec<f64>> {
    (0..=n)
        .map(|i| {
            (0..=n)
                .map(|j| {
                    if i == j {
                        0.0
                    } else {
                        base + step * ((i * 7 + j * 3) % 5) as f64
                    }
                })
                .collect()
        })
        .collect()
}
