//! Uncertain outcomes (SPEC section 7.5): don't-care signature entries
//! (`x`), per-pair fail probabilities, per-task false alarms and missed
//! detections, and the misdiagnosis cost that makes the model apply; the
//! validation of these fields and the evaluator of a tree under them.
//!
//! `q[k][i]` = P(task i fails | fault k): 1 for a '1' entry (1 - missed
//! detection of i where given), 0 for a '0' (the false alarm of i where
//! given), 0.5 for an 'x'; an explicit `fail_probability` pair overrides
//! all of these. Outcomes are independent given the fault.
//!
//! A tree's objective is `E[duration]` + c P(the diagnosis at the reached
//! leaf is not the present fault). The duration of a path is the same
//! under every fault (the robot's moves depend only on the outcomes), so
//! both expectations are sums over the leaves of P(leaf | k) times the
//! path's duration or the 0/1 misdiagnosis.

use crate::error::{TreeError, ValidationError};
use crate::instance::Instance;
use crate::tree::{PolicyTree, Vertex};

/// The uncertain fields as read from a file, names unresolved; pairs keep
/// the file's order and duplicates, so a pair given twice can be named.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct UncertainData {
    /// `misdiagnosis_cost`: required for the model to apply.
    pub misdiagnosis_cost: Option<f64>,
    /// `fail_probability`: fault -> (task -> P(fail | fault)).
    pub fail_probability: Vec<(String, Vec<(String, f64)>)>,
    /// `false_alarm`: task -> P(fail | a fault whose entry is 0).
    pub false_alarm: Vec<(String, f64)>,
    /// `missed_detection`: task -> P(pass | a fault whose entry is 1).
    pub missed_detection: Vec<(String, f64)>,
}

impl UncertainData {
    /// Whether any uncertain field is present.
    pub fn is_empty(&self) -> bool {
        self.misdiagnosis_cost.is_none()
            && self.fail_probability.is_empty()
            && self.false_alarm.is_empty()
            && self.missed_detection.is_empty()
    }
}

/// The validated uncertain model of an instance.
#[derive(Debug, Clone, PartialEq)]
pub struct Uncertain {
    /// The cost c of a wrong diagnosis.
    pub misdiagnosis_cost: f64,
    /// `q[k * N + i]` = P(task i fails | fault k).
    pub fail: Vec<f64>,
    /// The signatures as given (with `x`), for writing the file back.
    pub signatures: Vec<String>,
    /// The fields as given, for writing the file back.
    pub data: UncertainData,
}

impl Uncertain {
    /// The fail probabilities task-major, as the solvers read them:
    /// `[i * K + k]` = P(task i fails | fault k), for `n` tasks and `k`
    /// faults.
    pub fn fail_by_task(&self, n: usize, k: usize) -> Vec<f64> {
        let mut q = vec![0.0; n * k];
        for j in 0..k {
            for i in 0..n {
                q[i * k + j] = self.fail[j * n + i];
            }
        }
        q
    }
}

fn bad(field: String, value: f64) -> ValidationError {
    ValidationError::UncertainField {
        field,
        message: format!("{value} is not a probability in [0, 1]"),
    }
}

fn field_error(field: String, message: String) -> ValidationError {
    ValidationError::UncertainField { field, message }
}

/// The names of an instance, to resolve the fields' keys.
struct Names<'a> {
    tasks: &'a [String],
    faults: &'a [(String, f64, String)],
}

impl Names<'_> {
    fn task(&self, field: &str, name: &str) -> Result<usize, ValidationError> {
        self.tasks
            .iter()
            .position(|t| t == name)
            .ok_or_else(|| field_error(field.to_string(), format!("unknown task {name:?}")))
    }
    /// Whether some fault's entry for task `i` is `ch`.
    fn column_has(&self, i: usize, ch: char) -> bool {
        self.faults.iter().any(|f| f.2.chars().nth(i) == Some(ch))
    }
}

/// Applies a per-task shorthand (`false_alarm` to the '0' entries,
/// `missed_detection` to the '1' entries) to `q`.
fn apply_shorthand(
    names: &Names,
    q: &mut [f64],
    key: &str,
    entries: &[(String, f64)],
    on: char,
) -> Result<(), ValidationError> {
    let n = names.tasks.len();
    let mut seen = std::collections::HashSet::new();
    for (name, p) in entries {
        let i = names.task(key, name)?;
        let field = format!("{key}.{name}");
        if !(0.0..=1.0).contains(p) {
            return Err(bad(field, *p));
        }
        if !seen.insert(i) {
            return Err(field_error(field, "given twice".into()));
        }
        if !names.column_has(i, on) {
            let what = if on == '0' {
                format!(
                    "no fault passes {name} (its column has no 0): there is no false alarm to have"
                )
            } else {
                format!(
                    "no fault fails {name} (its column has no 1): there is no detection to miss"
                )
            };
            return Err(field_error(field, what));
        }
        for (k, f) in names.faults.iter().enumerate() {
            if f.2.chars().nth(i) == Some(on) {
                q[k * n + i] = if on == '0' { *p } else { 1.0 - *p };
            }
        }
    }
    Ok(())
}

/// Applies the explicit `fail_probability` pairs, which override the rest.
fn apply_pairs(names: &Names, q: &mut [f64], data: &UncertainData) -> Result<(), ValidationError> {
    let n = names.tasks.len();
    let mut pairs = std::collections::HashSet::new();
    for (fname, row) in &data.fail_probability {
        let k = names
            .faults
            .iter()
            .position(|f| &f.0 == fname)
            .ok_or_else(|| {
                field_error(
                    "fail_probability".into(),
                    format!("unknown fault {fname:?}"),
                )
            })?;
        for (tname, p) in row {
            let i = names.task(&format!("fail_probability.{fname}"), tname)?;
            let field = format!("fail_probability.{fname}.{tname}");
            if !(0.0..=1.0).contains(p) {
                return Err(bad(field, *p));
            }
            if !pairs.insert((k, i)) {
                return Err(field_error(
                    field,
                    "this fault-task pair is given twice".into(),
                ));
            }
            q[k * n + i] = *p;
        }
    }
    Ok(())
}

/// Two faults with the same fail probabilities can never be told apart.
fn check_distinct(names: &Names, q: &[f64]) -> Result<(), ValidationError> {
    let (n, faults) = (names.tasks.len(), names.faults);
    for a in 0..faults.len() {
        for b in a + 1..faults.len() {
            if q[a * n..(a + 1) * n] == q[b * n..(b + 1) * n] {
                return Err(field_error(
                    "faults".into(),
                    format!(
                        "{:?} and {:?} have the same fail probability for every task: they can never be told apart (set \"ambiguity_groups\": true to allow it)",
                        faults[a].0, faults[b].0
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Builds the fail-probability matrix from the signatures (as strings of
/// '0', '1', 'x', already length-checked) and the fields.
pub fn build(
    tasks: &[String],
    faults: &[(String, f64, String)],
    data: &UncertainData,
    groups: bool,
) -> Result<Uncertain, ValidationError> {
    let n = tasks.len();
    let Some(c) = data.misdiagnosis_cost else {
        return Err(ValidationError::MissingMisdiagnosisCost);
    };
    if !(0.0..=crate::instance::MAX_DURATION).contains(&c) {
        return Err(field_error(
            "misdiagnosis_cost".into(),
            format!("{c} must be a number from 0 to 1e12 (seconds)"),
        ));
    }
    let names = Names { tasks, faults };
    let mut q = vec![0.0; faults.len() * n];
    for (k, f) in faults.iter().enumerate() {
        for (i, ch) in f.2.chars().enumerate().take(n) {
            q[k * n + i] = match ch {
                '1' => 1.0,
                'x' => 0.5,
                _ => 0.0,
            };
        }
    }
    apply_shorthand(&names, &mut q, "false_alarm", &data.false_alarm, '0')?;
    apply_shorthand(
        &names,
        &mut q,
        "missed_detection",
        &data.missed_detection,
        '1',
    )?;
    apply_pairs(&names, &mut q, data)?;
    if !groups {
        check_distinct(&names, &q)?;
    }
    Ok(Uncertain {
        misdiagnosis_cost: c,
        fail: q,
        signatures: faults.iter().map(|f| f.2.clone()).collect(),
        data: data.clone(),
    })
}

/// A tree judged under the uncertain model.
#[derive(Debug, Clone, PartialEq)]
pub struct UncertainEvaluation {
    /// `E[duration]`, over the prior and the outcomes.
    pub expected_duration: f64,
    /// P(the diagnosis is not the present fault).
    pub misdiagnosis_probability: f64,
    /// expected_duration + c * misdiagnosis_probability.
    pub objective: f64,
    /// `confusion[k][d]` = P(diagnosis d | fault k present).
    pub confusion: Vec<Vec<f64>>,
    /// `durations[k]` = `E[duration | fault k]`.
    pub durations: Vec<f64>,
}

/// One vertex to visit: the probability of reaching it under each fault.
struct Frame {
    id: usize,
    reach: Vec<f64>,
    last: usize,
    time: f64,
    used: Vec<bool>,
    depth: usize,
    at: String,
}

/// Validates `tree` under the uncertain model of `inst` (both outcomes
/// possible at every task vertex, no task repeated, leaves name one fault)
/// and computes its objective.
pub fn evaluate(
    inst: &Instance,
    u: &Uncertain,
    tree: &PolicyTree,
) -> Result<UncertainEvaluation, TreeError> {
    let (n, k) = (inst.n_tasks(), inst.n_faults());
    let prior = inst.probabilities();
    let mut confusion = vec![vec![0.0; k]; k];
    let mut durations = vec![0.0; k];
    let mut stack = vec![Frame {
        id: tree.root(),
        reach: vec![1.0; k],
        last: 0,
        time: 0.0,
        used: vec![false; n],
        depth: 0,
        at: "tree".into(),
    }];
    while let Some(f) = stack.pop() {
        let v = tree.get(f.id).ok_or(TreeError::DanglingVertex {
            at: f.at.clone(),
            id: f.id,
        })?;
        match *v {
            Vertex::Leaf { fault } => {
                if fault >= k {
                    return Err(TreeError::UnknownFault {
                        at: f.at,
                        name: format!("#{fault}"),
                    });
                }
                let d = if f.depth == 0 {
                    0.0
                } else {
                    f.time + inst.return_cost(f.last)
                };
                for j in 0..k {
                    confusion[j][fault] += f.reach[j];
                    durations[j] += f.reach[j] * d;
                }
            }
            Vertex::Test { task, pass, fail } => {
                if task >= n {
                    return Err(TreeError::UnknownTask {
                        at: f.at,
                        name: format!("#{task}"),
                    });
                }
                if f.used[task] {
                    return Err(TreeError::RepeatedTask {
                        at: f.at,
                        task: inst.tasks()[task].clone(),
                    });
                }
                let q = |j: usize| u.fail[j * n + task];
                let p_fail: f64 = (0..k).map(|j| prior[j] * f.reach[j] * q(j)).sum();
                let p_pass: f64 = (0..k).map(|j| prior[j] * f.reach[j] * (1.0 - q(j))).sum();
                if p_fail <= 0.0 || p_pass <= 0.0 {
                    return Err(TreeError::ImpossibleOutcome {
                        at: f.at,
                        task: inst.tasks()[task].clone(),
                        outcome: if p_fail <= 0.0 { "fail" } else { "pass" },
                    });
                }
                let mut used = f.used.clone();
                used[task] = true;
                let (cost, next) = crate::tree::vertex_move(inst, tree, f.id, task, f.last, &f.at)?;
                let time = f.time + cost;
                let child = |id, side: &str, fails: bool| Frame {
                    id,
                    reach: (0..k)
                        .map(|j| f.reach[j] * if fails { q(j) } else { 1.0 - q(j) })
                        .collect(),
                    last: next,
                    time,
                    used: used.clone(),
                    depth: f.depth + 1,
                    at: format!("{}.{side}", f.at),
                };
                stack.push(child(fail, "fail", true));
                stack.push(child(pass, "pass", false));
            }
        }
    }
    let expected_duration: f64 = (0..k).map(|j| prior[j] * durations[j]).sum();
    let misdiagnosis_probability: f64 = (0..k)
        .map(|j| prior[j] * (1.0 - confusion[j][j]).max(0.0))
        .sum();
    Ok(UncertainEvaluation {
        expected_duration,
        misdiagnosis_probability,
        objective: expected_duration + u.misdiagnosis_cost * misdiagnosis_probability,
        confusion,
        durations,
    })
}

pub mod brute;
pub mod generate;

/// The most outcome combinations [`full_sequence_objective`] enumerates.
pub const FULL_SEQUENCE_MAX_BRANCHES: usize = 1 << 22;

/// The objective of the `fixed-full` baseline under uncertain outcomes:
/// every task of `order` runs whatever the outcomes (the tour's duration
/// for every board), then the most probable fault given all the outcomes
/// is diagnosed (c times the probability that it is wrong). The outcome
/// combinations of positive probability are enumerated (a branch with one
/// fault left is complete); `None` beyond [`FULL_SEQUENCE_MAX_BRANCHES`].
pub fn full_sequence_objective(inst: &Instance, u: &Uncertain, order: &[usize]) -> Option<f64> {
    let n = inst.n_tasks();
    let mut branches = 0usize;
    let mut wrong = 0.0;
    // (masses, next index in order)
    let mut stack = vec![(inst.probabilities().to_vec(), 0usize)];
    while let Some((m, at)) = stack.pop() {
        let live = m.iter().filter(|&&x| x > 0.0).count();
        if live <= 1 || at == order.len() {
            let mass: f64 = m.iter().sum();
            let best = m.iter().cloned().fold(0.0, f64::max);
            wrong += mass - best;
            continue;
        }
        let i = order[at];
        let fail: Vec<f64> = m
            .iter()
            .enumerate()
            .map(|(k, x)| x * u.fail[k * n + i])
            .collect();
        let pass: Vec<f64> = m
            .iter()
            .enumerate()
            .map(|(k, x)| x * (1.0 - u.fail[k * n + i]))
            .collect();
        let (pf, pp): (f64, f64) = (fail.iter().sum(), pass.iter().sum());
        if pf > 0.0 && pp > 0.0 {
            branches += 1;
            if branches > FULL_SEQUENCE_MAX_BRANCHES {
                return None;
            }
        }
        if pf > 0.0 {
            stack.push((fail, at + 1));
        }
        if pp > 0.0 {
            stack.push((pass, at + 1));
        }
    }
    Some(crate::tree::full_sequence_duration(inst, order) + u.misdiagnosis_cost * wrong)
}
