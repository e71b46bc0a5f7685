//! The problem instance: tasks, faults with priors and signatures, and the
//! sequence-dependent duration matrix (SPEC section 1).
//!
//! An [`Instance`] exists only after validation ([`Instance::new`]), so every
//! solver may rely on: unique names, signatures of length N that are pairwise
//! distinct, finite probabilities >= 0 summing to 1, and a square matrix of
//! finite durations >= 0 over the robot's positions: home and the N tasks,
//! or, with stationary tasks and poses (SPEC 7.1-7.2, [`crate::positions`]),
//! home and the robotic tasks or the poses. Methods price moves through
//! [`Instance::cost`], [`Instance::after`] and [`Instance::return_cost`]. The triangle inequality is *checked*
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
/// The largest duration (and misdiagnosis cost) an instance may hold, in
/// seconds (about 31,700 years): a path of MAX_TASKS such moves still sums
/// to a finite number, so no expected duration overflows.
pub const MAX_DURATION: f64 = 1e12;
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
    /// `poses` (SPEC 7.1): (pose name, task name) in file order; `None`
    /// when absent (every robotic task is its own single pose).
    pub poses: Option<Vec<(String, String)>>,
    /// `stationary` (SPEC 7.2): (task name, fixed duration) in file order.
    pub stationary: Vec<(String, f64)>,
    /// Not a file field: `classes[i]` is the user's task that task `i` of an
    /// instance compiled from poses stands for ([`Instance::compile_poses`]);
    /// empty otherwise (every task is its own class).
    pub classes: Vec<usize>,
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
    /// Row-major over positions (see [`crate::positions`]): 0 is home.
    durations: Vec<f64>,
    /// The number of positions (home + poses, or home + robotic tasks).
    n_positions: usize,
    /// No stationary task and no pose: task `i` is position `i + 1`.
    plain: bool,
    /// `position[i]`: task `i`'s position (its first pose), 0 if stationary.
    position: Vec<usize>,
    /// `stationary_duration[i]`: 0 for a robotic task.
    stationary_duration: Vec<f64>,
    /// `stationary` as given (file order).
    stationary: Vec<(String, f64)>,
    /// The explicit poses, where the instance has them.
    poses: Option<crate::positions::Poses>,
    /// The user's task of each task (empty: each its own).
    classes: Vec<usize>,
    probabilities: Vec<f64>,
    /// `fail_sets[i]`: the faults under which task `i` fails.
    fail_sets: Vec<FaultSet>,
    /// Whether identical signatures are allowed.
    ambiguity_groups: bool,
    /// `representative[k]`: the first fault (in file order) with k's
    /// signature; k's ambiguity group is every fault with the same one.
    representative: Vec<usize>,
    /// `group_next[k]`: the next fault (in file order) of k's group, or
    /// `usize::MAX` after its last, so that [`Instance::group`] costs the
    /// group's size and not K.
    group_next: Vec<usize>,
    /// Whether some group has two or more members.
    has_groups: bool,
    /// The uncertain model, where the instance has `misdiagnosis_cost`.
    uncertain: Option<crate::uncertain::Uncertain>,
    /// For a file with `max_faults`: its number of faults (the instance's
    /// faults are then its hypotheses).
    hypotheses_of: Option<usize>,
    extra: Map<String, Value>,
}

impl Instance {
    /// Validates `data` and builds the instance. Returns the notes: what was
    /// changed (when `opts.normalise` rescaled the probabilities), and the
    /// unknown fields that look like misspelt model fields
    /// ([`misspelt_fields`]; a caller that gets an error may want them too).
    pub fn new(
        data: InstanceData,
        opts: ValidateOptions,
    ) -> Result<(Instance, Vec<String>), ValidationError> {
        let hypotheses_of = data.max_faults.map(|_| data.faults.len());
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
        let mut notes = check_probabilities(&mut faults, opts)?;
        notes.extend(misspelt_fields(&data.extra));
        let layout = crate::positions::read_layout(&data)?;
        let plain = data.stationary.is_empty() && layout.poses.is_none();
        let classes = if data.classes.len() == n {
            data.classes
        } else {
            Vec::new()
        };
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
                durations: layout.durations,
                n_positions: layout.n_positions,
                plain,
                position: layout.position,
                stationary_duration: layout.duration,
                stationary: data.stationary,
                poses: layout.poses,
                classes,
                probabilities,
                fail_sets,
                ambiguity_groups: data.ambiguity_groups,
                group_next: group_links(&representative),
                representative,
                has_groups: has_groups && uncertain.is_none(),
                uncertain,
                hypotheses_of,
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

    /// For an instance read from a file with `max_faults`: the file's
    /// number of faults (the instance's faults are its hypotheses).
    pub fn hypotheses_of(&self) -> Option<usize> {
        self.hypotheses_of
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
        let next = &self.group_next;
        let members = std::iter::successors(Some(self.representative[fault]), |&j| {
            Some(next[j]).filter(|&n| n != usize::MAX)
        });
        FaultSet::from_iter_width(self.n_faults(), members)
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
        let n1 = self.n_positions;
        InstanceData {
            name: self.name.clone(),
            tasks: self.tasks.clone(),
            // The signatures as given: with uncertain outcomes, their `x`
            // entries (the validated ones are the likelier reading).
            faults: self
                .faults
                .iter()
                .enumerate()
                .map(|(k, f)| {
                    let sig = match &self.uncertain {
                        Some(u) => u.signatures[k].clone(),
                        None => f.signature_string(),
                    };
                    (f.name.clone(), f.probability, sig)
                })
                .collect(),
            durations: self.durations.chunks(n1).map(|r| r.to_vec()).collect(),
            ambiguity_groups: self.ambiguity_groups,
            max_faults: None,
            uncertain: self
                .uncertain
                .as_ref()
                .map(|u| u.data.clone())
                .unwrap_or_default(),
            poses: self.poses.as_ref().map(|p| {
                (0..p.len())
                    .map(|j| (p.name(j).to_string(), self.tasks[p.task(j)].clone()))
                    .collect()
            }),
            stationary: self.stationary.clone(),
            classes: self.classes.clone(),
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

    /// `t[from][to]` by *position* (see [`crate::positions`]): 0 is home;
    /// without poses and stationary tasks, `i + 1` is task `i`.
    #[inline]
    pub fn t(&self, from: usize, to: usize) -> f64 {
        self.durations[from * self.n_positions + to]
    }

    /// Number of robot positions: home (0) and one per robotic pose. Every
    /// method prices moves through [`Instance::cost`], [`Instance::after`]
    /// and [`Instance::return_cost`], never by assuming that task `i` is
    /// position `i + 1` (it is not once an instance has stationary tasks or
    /// poses, SPEC 7.1-7.2).
    #[inline]
    pub fn n_positions(&self) -> usize {
        self.n_positions
    }

    /// Time to execute `task` right after being at position `pos`: the
    /// matrix entry into the task's position, or a stationary task's fixed
    /// duration. On an instance with explicit poses a task's position is its
    /// first pose; methods run on [`Instance::compile_poses`]'s instance,
    /// where each (task, pose) pair is a task.
    #[inline]
    pub fn cost(&self, pos: usize, task: usize) -> f64 {
        if self.plain {
            return self.durations[pos * self.n_positions + task + 1];
        }
        match self.position[task] {
            0 => self.stationary_duration[task],
            q => self.durations[pos * self.n_positions + q],
        }
    }

    /// The robot's position after executing `task` from position `pos`
    /// (a stationary task leaves it where it was).
    #[inline]
    pub fn after(&self, pos: usize, task: usize) -> usize {
        if self.plain {
            return task + 1;
        }
        match self.position[task] {
            0 => pos,
            q => q,
        }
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
    /// which runs wherever the robot is; a task's first pose where the
    /// instance has explicit poses).
    #[inline]
    pub fn position_of(&self, task: usize) -> Option<usize> {
        if self.plain {
            return Some(task + 1);
        }
        match self.position[task] {
            0 => None,
            q => Some(q),
        }
    }

    /// The duration of a stationary task, `None` for a robotic one.
    #[inline]
    pub fn stationary_duration(&self, task: usize) -> Option<f64> {
        if self.plain || self.position[task] != 0 {
            None
        } else {
            Some(self.stationary_duration[task])
        }
    }

    /// Whether `task` is stationary (SPEC 7.2).
    #[inline]
    pub fn is_stationary(&self, task: usize) -> bool {
        self.stationary_duration(task).is_some()
    }

    /// Whether the instance has stationary tasks.
    pub fn has_stationary(&self) -> bool {
        !self.stationary.is_empty()
    }

    /// The `stationary` field as given: (task name, duration) in file order.
    pub fn stationary(&self) -> &[(String, f64)] {
        &self.stationary
    }

    /// Whether the instance lists explicit poses (SPEC 7.1). Methods never
    /// see one: the runner solves [`Instance::compile_poses`]'s instance.
    pub fn has_poses(&self) -> bool {
        self.poses.is_some()
    }

    /// The explicit poses, where the instance has them.
    pub fn poses(&self) -> Option<&crate::positions::Poses> {
        self.poses.as_ref()
    }

    /// The name of pose `pose`, if the instance has it.
    pub fn pose_name(&self, pose: usize) -> Option<&str> {
        self.poses
            .as_ref()
            .and_then(|p| p.names().get(pose))
            .map(|s| s.as_str())
    }

    /// A task vertex's label: the task, with ` @ POSE` where it names one.
    pub fn task_label(&self, task: usize, pose: Option<usize>) -> String {
        let name = self.tasks.get(task).map_or("?", |s| s.as_str());
        match pose.and_then(|p| self.pose_name(p)) {
            Some(p) => format!("{name} @ {p}"),
            None => name.to_string(),
        }
    }

    /// The task of the user's instance that `task` stands for. Equal to
    /// `task` except in an instance compiled from poses, where each
    /// (task, pose) pair is a task of its own; a fixed sequence visits each
    /// class once.
    #[inline]
    pub fn task_class(&self, task: usize) -> usize {
        self.classes.get(task).copied().unwrap_or(task)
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
        // From +0.0: an empty set's mass prints as 0, not -0 (a float
        // `sum` starts from -0.0); a non-empty sum is the same either way.
        set.iter()
            .map(|k| self.probabilities[k])
            .fold(0.0, |a, b| a + b)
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

    /// Name of a position: "home" for 0, the pose's name where the
    /// instance has poses, the robotic task's name otherwise.
    pub fn position_name(&self, pos: usize) -> &str {
        if pos == 0 {
            return "home";
        }
        if let Some(p) = &self.poses {
            return p.names().get(pos - 1).map_or("?", |s| s.as_str());
        }
        if self.plain {
            return self.tasks.get(pos - 1).map_or("?", |s| s.as_str());
        }
        self.position
            .iter()
            .position(|&q| q == pos)
            .map_or("?", |i| self.tasks[i].as_str())
    }

    /// Every triple with `t[i][k] > t[i][j] + t[j][k]` beyond a relative
    /// tolerance of 1e-9 (floating-point sums of exact data).
    pub fn triangle_violations(&self) -> Vec<TriangleViolation> {
        let n1 = self.n_positions;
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
        let n1 = self.n_positions;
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

/// Names are non-empty and unique (`field` names the list in errors).
pub(crate) fn check_names<'a>(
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
        read_signature(index, &sig.replace('x', "0"), n).map_err(|e| e.quoting_signature(sig))?;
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

/// The model fields an instance file may have at its top level.
const FIELDS: [&str; 12] = [
    "name",
    "tasks",
    "faults",
    "durations",
    "ambiguity_groups",
    "max_faults",
    "misdiagnosis_cost",
    "fail_probability",
    "false_alarm",
    "missed_detection",
    "poses",
    "stationary",
];

/// The fields every instance file has.
const REQUIRED: [&str; 4] = ["name", "tasks", "faults", "durations"];

/// Notes on the unknown top-level fields that look like a misspelt model
/// field (readers ignore unknown fields, SPEC 3, so `"false_alarms"` would
/// otherwise leave the model silently without its false alarms): equal to
/// a field's name but for case, `-` or `_`, or within one edit of it (two
/// for names of 7 characters or more), or an optional field's first word
/// alone (`"misdiagnosis"`) or an optional field with words added
/// (`"stationary_tasks"`), where that word or field has 5 characters or
/// more (not `name`, `tasks`, `faults`, `durations`, which every instance
/// has: `"tasks_order"` is another field, not a misspelling).
pub fn misspelt_fields(extra: &Map<String, Value>) -> Vec<String> {
    let fold = |s: &str| s.to_lowercase().replace('-', "_");
    extra
        .keys()
        .filter_map(|key| {
            let folded = fold(key);
            let near = FIELDS.iter().find(|f| {
                let reach = if f.len() >= 7 { 2 } else { 1 };
                let first_word = f.split('_').next().unwrap_or(f);
                let optional = !REQUIRED.contains(f);
                folded == **f
                    || edit_distance(&folded, f) <= reach
                    || (optional && first_word.len() >= 5 && folded == first_word)
                    || (optional
                        && f.len() >= 5
                        && folded
                            .strip_prefix(**f)
                            .is_some_and(|rest| rest.starts_with('_')))
            })?;
            Some(format!(
                "the unknown field {key:?} is ignored (did you mean {near:?}?)"
            ))
        })
        .collect()
}

/// The Levenshtein distance between `a` and `b` (characters).
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diag = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let next = (row[j + 1] + 1)
                .min(row[j] + 1)
                .min(diag + usize::from(ca != cb));
            diag = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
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
    // A sum that no rescaling mends is said so, with or without
    // --normalise (the error would otherwise suggest it).
    if !(sum > 0.0 && sum.is_finite()) {
        return Err(ValidationError::CannotNormalise { sum });
    }
    if !opts.normalise {
        return Err(ValidationError::ProbabilitySum { sum });
    }
    for f in faults.iter_mut() {
        f.probability /= sum;
    }
    Ok(vec![format!(
        "probabilities summed to {}; rescaled to sum to 1 (--normalise)",
        crate::error::sig(&sum)
    )])
}

/// Builders for small instances in tests, benches and docs.
pub mod build;

/// Each fault's next fault of its group in file order (`usize::MAX` after
/// the last), from each fault's representative (the group's first).
fn group_links(representative: &[usize]) -> Vec<usize> {
    let mut next = vec![usize::MAX; representative.len()];
    let mut last: Vec<usize> = (0..representative.len()).collect();
    for (k, &r) in representative.iter().enumerate() {
        if r != k {
            next[last[r]] = k;
            last[r] = k;
        }
    }
    next
}

#[cfg(test)]
mod tests;
