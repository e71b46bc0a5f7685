//! The problem instance: tasks, faults with priors and signatures, and the
//! sequence-dependent duration matrix (SPEC section 1).
//!
//! An [`Instance`] exists only after validation ([`Instance::new`]), so every
//! solver may rely on: unique names, signatures of length N that are pairwise
//! distinct, finite probabilities >= 0 summing to 1, and an (N+1)x(N+1)
//! matrix of finite durations >= 0. The triangle inequality is *checked*
//! ([`Instance::triangle_violations`]) but never enforced: a violation is a
//! warning, and [`Instance::metric_closure`] repairs it only when asked.

use crate::error::ValidationError;
use crate::faultset::FaultSet;
use serde_json::{Map, Value};
use std::collections::HashMap;

/// The largest number of faults an instance may have. Fault sets are sized
/// at run time, so this is a sanity bound, not a width; a solver with fixed
/// widths (the exact solver: 1,024) refuses larger instances itself.
pub const MAX_FAULTS: usize = 100_000;
/// The largest number of tasks an instance may have (the duration matrix
/// is (N+1)^2 numbers: 3.2 GB at this bound).
pub const MAX_TASKS: usize = 20_000;
/// Probabilities must sum to 1 within this tolerance.
pub const PROBABILITY_TOLERANCE: f64 = 1e-6;

/// One fault: its name, prior and outcome signature.
#[derive(Debug, Clone, PartialEq)]
pub struct Fault {
    pub name: String,
    pub probability: f64,
    /// `signature[i]` is true when task `i` fails under this fault.
    pub signature: Vec<bool>,
}

impl Fault {
    /// The signature as the SPEC's string of '0'/'1'.
    pub fn signature_string(&self) -> String {
        self.signature
            .iter()
            .map(|&b| if b { '1' } else { '0' })
            .collect()
    }
}

/// The unvalidated content of an instance, as read from a file.
#[derive(Debug, Clone, Default)]
pub struct InstanceData {
    pub name: String,
    pub tasks: Vec<String>,
    /// (name, probability, signature string)
    pub faults: Vec<(String, f64, String)>,
    pub durations: Vec<Vec<f64>>,
    /// `ambiguity_groups`: faults with identical signatures are allowed (and
    /// form groups that a leaf names together).
    pub ambiguity_groups: bool,
    /// `max_faults`: up to this many faults at once, `probability` being
    /// each fault's marginal rate; the instance is then expanded into its
    /// hypotheses by [`crate::multifault::expand`].
    pub max_faults: Option<usize>,
    /// The uncertain-outcome fields (SPEC 7.5), empty when absent.
    pub uncertain: crate::uncertain::UncertainData,
    /// Fields the SPEC does not define (`description`, `generator`,
    /// `locations`, ...), kept so that a rewrite does not lose them.
    pub extra: Map<String, Value>,
}

/// How [`Instance::new`] treats probabilities that do not sum to 1.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ValidateOptions {
    /// Rescale the probabilities to sum to 1 (and say so in the notes).
    pub normalise: bool,
}

/// A violation of the triangle inequality: `t[from][to] > t[from][via] + t[via][to]`.
#[derive(Debug, Clone, PartialEq)]
pub struct TriangleViolation {
    pub from: usize,
    pub via: usize,
    pub to: usize,
    pub direct: f64,
    pub detour: f64,
}

/// A validated instance.
#[derive(Debug, Clone)]
pub struct Instance {
    name: String,
    tasks: Vec<String>,
    faults: Vec<Fault>,
    /// Row-major (N+1)x(N+1); position 0 is home, position i+1 is task i.
    durations: Vec<f64>,
    probabilities: Vec<f64>,
    /// `fail_sets[i]`: the faults under which task `i` fails.
    fail_sets: Vec<FaultSet>,
    /// Whether identical signatures are allowed.
    ambiguity_groups: bool,
    /// `representative[k]`: the first fault (in file order) with k's
    /// signature; k's ambiguity group is every fault with the same one.
    representative: Vec<usize>,
    /// Whether some group has two or more members.
    has_groups: bool,
    /// The uncertain model, where the instance has `misdiagnosis_cost`.
    uncertain: Option<crate::uncertain::Uncertain>,
    extra: Map<String, Value>,
}

impl Instance {
    /// Validates `data` and builds the instance. Returns the notes of what was
    /// changed (only when `opts.normalise` rescaled the probabilities).
    pub fn new(
        data: InstanceData,
        opts: ValidateOptions,
    ) -> Result<(Instance, Vec<String>), ValidationError> {
        let data = match data.max_faults {
            Some(_) => crate::multifault::expand(&data)?,
            None => data,
        };
        let n = data.tasks.len();
        let k = data.faults.len();
        // Uncertain faults are told apart by their fail-probability vectors
        // (SPEC 7.5), which need not be 0/1: K may exceed 2^N.
        let by_vectors = data.uncertain.misdiagnosis_cost.is_some();
        check_sizes(n, k, data.ambiguity_groups || by_vectors)?;
        check_names("tasks", data.tasks.iter().map(|s| s.as_str()))?;
        check_names("faults", data.faults.iter().map(|f| f.0.as_str()))?;
        let uncertain = read_uncertain(&data)?;
        let (mut faults, representative) = match &uncertain {
            // The deterministic reading (each entry's likelier outcome)
            // fills the signatures; the model itself is `uncertain`.
            Some(u) => read_faults(&likelier_reading(&data, u), n, true)?,
            None => read_faults(&data.faults, n, data.ambiguity_groups)?,
        };
        // The uncertain model has no group leaves (a leaf names one fault),
        // whatever the likelier reading's signatures share.
        let representative = match &uncertain {
            Some(_) => (0..k).collect(),
            None => representative,
        };
        let has_groups = representative.iter().enumerate().any(|(i, &r)| r != i);
        let notes = check_probabilities(&mut faults, opts)?;
        let durations = read_durations(&data.durations, n)?;
        let fail_sets = (0..n)
            .map(|i| {
                FaultSet::from_iter_width(
                    k,
                    faults
                        .iter()
                        .enumerate()
                        .filter(|(_, f)| f.signature[i])
                        .map(|(j, _)| j),
                )
            })
            .collect();
        let probabilities = faults.iter().map(|f| f.probability).collect();
        Ok((
            Instance {
                name: data.name,
                tasks: data.tasks,
                faults,
                durations,
                probabilities,
                fail_sets,
                ambiguity_groups: data.ambiguity_groups,
                representative,
                has_groups: has_groups && uncertain.is_none(),
                uncertain,
                extra: data.extra,
            },
            notes,
        ))
    }

    /// The uncertain model (SPEC 7.5), where the instance has one.
    pub fn uncertain(&self) -> Option<&crate::uncertain::Uncertain> {
        self.uncertain.as_ref()
    }

    /// Whether the instance allows ambiguity groups (`ambiguity_groups`).
    pub fn ambiguity_groups(&self) -> bool {
        self.ambiguity_groups
    }

    /// Whether some faults share a signature (groups of two or more).
    pub fn has_groups(&self) -> bool {
        self.has_groups
    }

    /// The first fault (in file order) of `fault`'s ambiguity group.
    pub fn representative(&self, fault: usize) -> usize {
        self.representative[fault]
    }

    /// The ambiguity group of `fault`: every fault with its signature.
    pub fn group(&self, fault: usize) -> FaultSet {
        let r = self.representative[fault];
        FaultSet::from_iter_width(
            self.n_faults(),
            (0..self.n_faults()).filter(|&j| self.representative[j] == r),
        )
    }

    /// The quotient of an instance with ambiguity groups: one fault per
    /// group, with the group's mass and its (shared) signature, and the map
    /// from a quotient fault to its group's representative. The problem is
    /// the same: a policy stops at a group exactly where the quotient stops
    /// at its fault, every member's duration is the leaf's path, so a tree's
    /// expected duration is equal in both and every method solves the
    /// quotient; [`PolicyTree::map_leaves`](crate::PolicyTree::map_leaves)
    /// takes its tree back.
    pub fn quotient(&self) -> Result<(Instance, Vec<usize>), ValidationError> {
        let reps: Vec<usize> = (0..self.n_faults())
            .filter(|&k| self.representative[k] == k)
            .collect();
        let mut data = self.to_data();
        data.ambiguity_groups = false;
        data.faults = reps
            .iter()
            .map(|&r| {
                (
                    self.leaf_name(r),
                    self.leaf_probability(r),
                    self.faults[r].signature_string(),
                )
            })
            .collect();
        data.extra = Map::new();
        let (q, _) = Instance::new(data, ValidateOptions { normalise: false })?;
        Ok((q, reps))
    }

    /// A leaf's label: its fault's name, or its group's names joined by ", ".
    pub fn leaf_name(&self, fault: usize) -> String {
        self.fault_names(&self.group(fault)).join(", ")
    }

    /// A leaf's probability: its fault's prior, or its group's mass.
    pub fn leaf_probability(&self, fault: usize) -> f64 {
        self.probability(&self.group(fault))
    }

    /// Whether `set` is one group (or one fault): no task splits it, so a
    /// policy stops there with a leaf.
    pub fn is_terminal(&self, set: &FaultSet) -> bool {
        let mut it = set.iter();
        match it.next() {
            None => false,
            Some(first) => {
                let r = self.representative[first];
                it.all(|j| self.representative[j] == r)
            }
        }
    }

    /// The instance back as raw data (the inverse of [`Instance::new`]).
    pub fn to_data(&self) -> InstanceData {
        let n1 = self.n_tasks() + 1;
        InstanceData {
            name: self.name.clone(),
            tasks: self.tasks.clone(),
            faults: self
                .faults
                .iter()
                .map(|f| (f.name.clone(), f.probability, f.signature_string()))
                .collect(),
            durations: self.durations.chunks(n1).map(|r| r.to_vec()).collect(),
            ambiguity_groups: self.ambiguity_groups,
            max_faults: None,
            uncertain: self
                .uncertain
                .as_ref()
                .map(|u| u.data.clone())
                .unwrap_or_default(),
            extra: self.extra.clone(),
        }
    }

    /// The instance's name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Task names, in order.
    pub fn tasks(&self) -> &[String] {
        &self.tasks
    }
    /// The faults, in order.
    pub fn faults(&self) -> &[Fault] {
        &self.faults
    }
    /// N, the number of tasks.
    pub fn n_tasks(&self) -> usize {
        self.tasks.len()
    }
    /// K, the number of faults.
    pub fn n_faults(&self) -> usize {
        self.faults.len()
    }
    /// The prior of each fault.
    pub fn probabilities(&self) -> &[f64] {
        &self.probabilities
    }
    /// Fields beyond the SPEC's, as read.
    pub fn extra(&self) -> &Map<String, Value> {
        &self.extra
    }

    /// `t[from][to]` by *position*: 0 is home, `i + 1` is task `i`.
    #[inline]
    pub fn t(&self, from: usize, to: usize) -> f64 {
        self.durations[from * (self.tasks.len() + 1) + to]
    }

    /// Number of robot positions: home (0) and one per robotic pose. Every
    /// method prices moves through [`Instance::cost`], [`Instance::after`]
    /// and [`Instance::return_cost`], never by assuming that task `i` is
    /// position `i + 1` (it is not once an instance has stationary tasks or
    /// poses, SPEC 7.1-7.2).
    #[inline]
    pub fn n_positions(&self) -> usize {
        self.tasks.len() + 1
    }

    /// Time to execute `task` right after being at position `pos`.
    #[inline]
    pub fn cost(&self, pos: usize, task: usize) -> f64 {
        self.t(pos, task + 1)
    }

    /// The robot's position after executing `task` from position `pos`
    /// (a stationary task leaves it where it was).
    #[inline]
    pub fn after(&self, _pos: usize, task: usize) -> usize {
        task + 1
    }

    /// Time to return home from position `pos`: 0 from home (a robot that
    /// never left returns at no cost).
    #[inline]
    pub fn return_cost(&self, pos: usize) -> f64 {
        if pos == 0 {
            0.0
        } else {
            self.t(pos, 0)
        }
    }

    /// The fixed position of a robotic task (`None` for a stationary task,
    /// which runs wherever the robot is).
    #[inline]
    pub fn position_of(&self, task: usize) -> Option<usize> {
        Some(task + 1)
    }

    /// The duration of a stationary task, `None` for a robotic one.
    #[inline]
    pub fn stationary_duration(&self, _task: usize) -> Option<f64> {
        None
    }

    /// The task of the user's instance that `task` stands for. Equal to
    /// `task` except in an instance compiled from poses, where each
    /// (task, pose) pair is a task of its own; a fixed sequence visits each
    /// class once.
    #[inline]
    pub fn task_class(&self, task: usize) -> usize {
        task
    }

    /// The faults under which task `task` fails.
    #[inline]
    pub fn fail_set(&self, task: usize) -> &FaultSet {
        &self.fail_sets[task]
    }

    /// All faults.
    pub fn all_faults(&self) -> FaultSet {
        FaultSet::full(self.n_faults())
    }

    /// Splits `set` by the outcome of `task`: (pass, fail).
    #[inline]
    pub fn split(&self, set: &FaultSet, task: usize) -> (FaultSet, FaultSet) {
        let fs = &self.fail_sets[task];
        (set.difference(fs), set.intersection(fs))
    }

    /// Whether `task` splits `set` (some of its faults pass, some fail).
    #[inline]
    pub fn splits(&self, set: &FaultSet, task: usize) -> bool {
        let fs = &self.fail_sets[task];
        set.intersects(fs) && !set.is_subset(fs)
    }

    /// P(set), the prior mass of a set of faults (summed in index order).
    #[inline]
    pub fn probability(&self, set: &FaultSet) -> f64 {
        set.iter().map(|k| self.probabilities[k]).sum()
    }

    /// Fault names of a set, for messages.
    pub fn fault_names(&self, set: &FaultSet) -> Vec<String> {
        set.iter().map(|k| self.faults[k].name.clone()).collect()
    }

    /// Index of a task by name.
    pub fn task_index(&self, name: &str) -> Option<usize> {
        self.tasks.iter().position(|t| t == name)
    }
    /// Index of a fault by name.
    pub fn fault_index(&self, name: &str) -> Option<usize> {
        self.faults.iter().position(|f| f.name == name)
    }

    /// Name of a position: "home" for 0, the task's name otherwise.
    pub fn position_name(&self, pos: usize) -> &str {
        if pos == 0 {
            "home"
        } else {
            &self.tasks[pos - 1]
        }
    }

    /// Every triple with `t[i][k] > t[i][j] + t[j][k]` beyond a relative
    /// tolerance of 1e-9 (floating-point sums of exact data).
    pub fn triangle_violations(&self) -> Vec<TriangleViolation> {
        let n1 = self.n_tasks() + 1;
        let mut out = Vec::new();
        for i in 0..n1 {
            for j in 0..n1 {
                if j == i {
                    continue;
                }
                for k in 0..n1 {
                    if k == j || k == i {
                        continue;
                    }
                    let direct = self.t(i, k);
                    let detour = self.t(i, j) + self.t(j, k);
                    if direct > detour + 1e-9 * detour.max(1.0) {
                        out.push(TriangleViolation {
                            from: i,
                            via: j,
                            to: k,
                            direct,
                            detour,
                        });
                    }
                }
            }
        }
        out
    }

    /// A copy whose durations are the shortest-path (metric) closure of these:
    /// `t'[i][k] = min over paths`. Only ever applied on request.
    pub fn metric_closure(&self) -> Instance {
        let n1 = self.n_tasks() + 1;
        let mut d = self.durations.clone();
        for j in 0..n1 {
            for i in 0..n1 {
                for k in 0..n1 {
                    if i == k || i == j || j == k {
                        continue;
                    }
                    let via = d[i * n1 + j] + d[j * n1 + k];
                    if via < d[i * n1 + k] {
                        d[i * n1 + k] = via;
                    }
                }
            }
        }
        let mut out = self.clone();
        out.durations = d;
        out
    }

    /// A copy with every duration multiplied by `c` (finite, >= 0).
    pub fn scaled(&self, c: f64) -> Instance {
        let mut out = self.clone();
        for d in &mut out.durations {
            *d *= c;
        }
        out
    }
}

fn check_names<'a>(
    field: &'static str,
    names: impl Iterator<Item = &'a str>,
) -> Result<(), ValidationError> {
    let mut seen = std::collections::HashSet::new();
    for (i, name) in names.enumerate() {
        if name.trim().is_empty() {
            return Err(ValidationError::EmptyName {
                field: format!("{field}[{i}]"),
            });
        }
        if !seen.insert(name) {
            return Err(ValidationError::DuplicateName {
                field,
                name: name.to_string(),
            });
        }
    }
    Ok(())
}

/// The uncertain model, where the data has an uncertain field or an `x`.
fn read_uncertain(
    data: &InstanceData,
) -> Result<Option<crate::uncertain::Uncertain>, ValidationError> {
    let has_x = data.faults.iter().any(|f| f.2.contains('x'));
    if !has_x && data.uncertain.is_empty() {
        return Ok(None);
    }
    let n = data.tasks.len();
    for (index, (_, _, sig)) in data.faults.iter().enumerate() {
        // Length and characters first, with '0', '1' and 'x' allowed.
        read_signature(index, &sig.replace('x', "0"), n)?;
    }
    crate::uncertain::build(
        &data.tasks,
        &data.faults,
        &data.uncertain,
        data.ambiguity_groups,
    )
    .map(Some)
}

/// The faults with each signature entry read as its likelier outcome.
fn likelier_reading(
    data: &InstanceData,
    u: &crate::uncertain::Uncertain,
) -> Vec<(String, f64, String)> {
    let n = data.tasks.len();
    data.faults
        .iter()
        .enumerate()
        .map(|(k, (name, p, _))| {
            let sig = (0..n)
                .map(|i| if u.fail[k * n + i] > 0.5 { '1' } else { '0' })
                .collect();
            (name.clone(), *p, sig)
        })
        .collect()
}

/// The sizes: at least one task and one fault, within the limits, K <= 2^N.
fn check_sizes(n: usize, k: usize, groups: bool) -> Result<(), ValidationError> {
    if n == 0 {
        return Err(ValidationError::NoTasks);
    }
    if k == 0 {
        return Err(ValidationError::NoFaults);
    }
    if n > MAX_TASKS {
        return Err(ValidationError::TaskLimit {
            tasks: n,
            max: MAX_TASKS,
        });
    }
    if k > MAX_FAULTS {
        return Err(ValidationError::FaultLimit {
            faults: k,
            max: MAX_FAULTS,
        });
    }
    if !groups && n < 63 && k as u64 > (1u64 << n) {
        return Err(ValidationError::TooManyFaults {
            faults: k,
            tasks: n,
        });
    }
    Ok(())
}

/// One signature string as outcomes (`true` = fail).
fn read_signature(index: usize, sig: &str, n: usize) -> Result<Vec<bool>, ValidationError> {
    let len = sig.chars().count();
    if len != n {
        return Err(ValidationError::SignatureLength {
            index,
            value: sig.to_string(),
            len,
            expected: n,
        });
    }
    sig.chars()
        .enumerate()
        .map(|(position, c)| match c {
            '0' => Ok(false),
            '1' => Ok(true),
            found => Err(ValidationError::SignatureCharacter {
                index,
                value: sig.to_string(),
                position,
                found,
            }),
        })
        .collect()
}

/// The faults: signatures of N outcomes, pairwise distinct unless `groups`
/// allows identical ones, priors finite and non-negative; with each fault's
/// group representative.
fn read_faults(
    raw: &[(String, f64, String)],
    n: usize,
    groups: bool,
) -> Result<(Vec<Fault>, Vec<usize>), ValidationError> {
    let mut faults = Vec::with_capacity(raw.len());
    let mut representative = Vec::with_capacity(raw.len());
    let mut seen: HashMap<&str, usize> = HashMap::new();
    for (index, (name, p, sig)) in raw.iter().enumerate() {
        let signature = read_signature(index, sig, n)?;
        match seen.get(sig.as_str()) {
            Some(&other) if !groups => {
                return Err(ValidationError::SameSignature {
                    first: raw[other].0.clone(),
                    second: name.clone(),
                    signature: sig.clone(),
                })
            }
            Some(&other) => representative.push(other),
            None => {
                seen.insert(sig.as_str(), index);
                representative.push(index);
            }
        }
        if !p.is_finite() || *p < 0.0 {
            return Err(ValidationError::BadProbability { index, value: *p });
        }
        faults.push(Fault {
            name: name.clone(),
            probability: *p,
            signature,
        });
    }
    Ok((faults, representative))
}

/// The priors sum to 1 within the tolerance, or are rescaled when
/// `opts.normalise` says so (returned as a note).
fn check_probabilities(
    faults: &mut [Fault],
    opts: ValidateOptions,
) -> Result<Vec<String>, ValidationError> {
    let sum: f64 = faults.iter().map(|f| f.probability).sum();
    if (sum - 1.0).abs() <= PROBABILITY_TOLERANCE {
        return Ok(Vec::new());
    }
    if !opts.normalise {
        return Err(ValidationError::ProbabilitySum { sum });
    }
    if !(sum > 0.0 && sum.is_finite()) {
        return Err(ValidationError::CannotNormalise { sum });
    }
    for f in faults.iter_mut() {
        f.probability /= sum;
    }
    Ok(vec![format!(
        "probabilities summed to {}; rescaled to sum to 1 (--normalise)",
        crate::error::sig(&sum)
    )])
}

/// The (N+1) x (N+1) duration matrix, row-major, every entry finite and >= 0.
fn read_durations(rows: &[Vec<f64>], n: usize) -> Result<Vec<f64>, ValidationError> {
    if rows.len() != n + 1 {
        return Err(ValidationError::DurationRows {
            rows: rows.len(),
            expected: n + 1,
            tasks: n,
        });
    }
    let mut durations = Vec::with_capacity((n + 1) * (n + 1));
    for (row, r) in rows.iter().enumerate() {
        if r.len() != n + 1 {
            return Err(ValidationError::DurationRowLength {
                row,
                len: r.len(),
                expected: n + 1,
            });
        }
        for (col, &value) in r.iter().enumerate() {
            if !value.is_finite() || value < 0.0 {
                return Err(ValidationError::BadDuration { row, col, value });
            }
            durations.push(value);
        }
    }
    Ok(durations)
}

/// Builders for small instances in tests, benches and docs.
pub mod build {
    use super::*;

    /// The tests' 4-task, 4-fault example: fault-free (F1), two broken
    /// parts, a dead board (F4); tasks on a line, one unit apart.
    pub fn sample() -> Instance {
        instance(
            "sample",
            &["0000", "0110", "0100", "1111"],
            &[0.4, 0.3, 0.2, 0.1],
            vec![
                vec![0.0, 2.0, 3.0, 4.0, 5.0],
                vec![2.0, 0.0, 1.0, 2.0, 3.0],
                vec![3.0, 1.0, 0.0, 1.0, 2.0],
                vec![4.0, 2.0, 1.0, 0.0, 1.0],
                vec![5.0, 3.0, 2.0, 1.0, 0.0],
            ],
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
}

#[cfg(test)]
mod tests {
    use super::build::*;
    use super::*;

    fn data() -> InstanceData {
        InstanceData {
            name: "x".into(),
            tasks: vec!["A".into(), "B".into()],
            faults: vec![
                ("F1".into(), 0.5, "00".into()),
                ("F2".into(), 0.3, "01".into()),
                ("F3".into(), 0.2, "11".into()),
            ],
            durations: uniform_durations(2, 1.0),
            extra: Map::new(),
            ..InstanceData::default()
        }
    }

    fn err(d: InstanceData) -> ValidationError {
        Instance::new(d, ValidateOptions::default()).unwrap_err()
    }

    #[test]
    fn a_valid_instance_is_accepted_and_splits_by_signature() {
        let (inst, notes) = Instance::new(data(), ValidateOptions::default()).unwrap();
        assert!(notes.is_empty());
        let all = inst.all_faults();
        let (pass, fail) = inst.split(&all, 1);
        assert_eq!(pass.iter().collect::<Vec<_>>(), vec![0]);
        assert_eq!(fail.iter().collect::<Vec<_>>(), vec![1, 2]);
        assert!(inst.splits(&all, 0));
        assert!(!inst.splits(&fail, 1));
        assert!((inst.probability(&fail) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn every_validation_error_kind_is_reported() {
        let mut d = data();
        d.tasks.clear();
        assert_eq!(err(d), ValidationError::NoTasks);
        let mut d = data();
        d.faults.clear();
        assert_eq!(err(d), ValidationError::NoFaults);
        let mut d = data();
        d.tasks[1] = "A".into();
        assert!(matches!(
            err(d),
            ValidationError::DuplicateName { field: "tasks", .. }
        ));
        let mut d = data();
        d.faults[2].0 = "F1".into();
        assert!(matches!(
            err(d),
            ValidationError::DuplicateName {
                field: "faults",
                ..
            }
        ));
        let mut d = data();
        d.tasks[0] = " ".into();
        assert!(matches!(err(d), ValidationError::EmptyName { .. }));
        let mut d = data();
        d.faults[1].2 = "011".into();
        assert!(matches!(
            err(d),
            ValidationError::SignatureLength {
                index: 1,
                len: 3,
                ..
            }
        ));
        let mut d = data();
        d.faults[1].2 = "0y".into();
        assert!(matches!(
            err(d),
            ValidationError::SignatureCharacter {
                found: 'y',
                position: 1,
                ..
            }
        ));
        let mut d = data();
        d.faults[2].2 = "01".into();
        let e = err(d);
        assert!(e.to_string().contains("\"F2\"") && e.to_string().contains("\"F3\""));
        let mut d = data();
        d.faults[0].1 = f64::NAN;
        assert!(matches!(
            err(d),
            ValidationError::BadProbability { index: 0, .. }
        ));
        let mut d = data();
        d.faults[0].1 = -0.5;
        assert!(matches!(err(d), ValidationError::BadProbability { .. }));
        let mut d = data();
        d.faults[0].1 = 0.6;
        assert!(matches!(err(d), ValidationError::ProbabilitySum { .. }));
        let mut d = data();
        d.durations.pop();
        assert!(matches!(
            err(d),
            ValidationError::DurationRows { rows: 2, .. }
        ));
        let mut d = data();
        d.durations[1].pop();
        assert!(matches!(
            err(d),
            ValidationError::DurationRowLength { row: 1, .. }
        ));
        let mut d = data();
        d.durations[1][2] = -1.0;
        assert!(matches!(
            err(d),
            ValidationError::BadDuration { row: 1, col: 2, .. }
        ));
        let mut d = data();
        d.durations[0][1] = f64::INFINITY;
        assert!(matches!(err(d), ValidationError::BadDuration { .. }));
        let mut d = data();
        d.tasks.pop();
        d.durations = uniform_durations(1, 1.0);
        for f in &mut d.faults {
            f.2.pop();
        }
        assert!(matches!(
            err(d),
            ValidationError::TooManyFaults {
                faults: 3,
                tasks: 1
            }
        ));
    }

    #[test]
    fn normalise_rescales_and_says_so() {
        let mut d = data();
        d.faults[0].1 = 1.5;
        let (inst, notes) = Instance::new(d, ValidateOptions { normalise: true }).unwrap();
        assert_eq!(notes.len(), 1);
        let s: f64 = inst.probabilities().iter().sum();
        assert!((s - 1.0).abs() < 1e-12);
        let mut d = data();
        for f in &mut d.faults {
            f.1 = 0.0;
        }
        assert!(matches!(
            Instance::new(d, ValidateOptions { normalise: true }).unwrap_err(),
            ValidationError::CannotNormalise { .. }
        ));
    }

    #[test]
    fn triangle_violations_are_listed_and_closure_repairs_them_on_request() {
        let mut d = data();
        d.durations[0][2] = 5.0; // home->B 5 > home->A 1 + A->B 1
        let (inst, _) = Instance::new(d, ValidateOptions::default()).unwrap();
        let v = inst.triangle_violations();
        assert!(v
            .iter()
            .any(|v| v.from == 0 && v.to == 2 && v.direct == 5.0));
        assert_eq!(inst.t(0, 2), 5.0, "data is never changed silently");
        let fixed = inst.metric_closure();
        assert!(fixed.triangle_violations().is_empty());
        assert_eq!(fixed.t(0, 2), 2.0);
    }
}
