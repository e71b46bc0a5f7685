//! What choosing the pose saves, and what software tasks change (issue
//! #13's study), for an instance with poses (SPEC 7.1) and optionally
//! stationary tasks (SPEC 7.2), every value by one method (normally exact):
//!
//! - (a) the optimum choosing the pose per vertex (the instance as is);
//! - (b) the optimum when every task always runs from its first pose (the
//!   instance restricted to each task's first pose, [`restrict`]);
//! - (c) the best single pose per task fixed in advance: the best of three
//!   fixings, each solved as a restricted instance — every task's first
//!   pose (that is (b)), the pose the optimal tree (a) runs the task from
//!   with the largest probability mass (the first pose for a task (a) never
//!   runs), and the most central pose (least total time into it from home
//!   and every pose, plus back home). Since (b) is one of them and each
//!   restriction only removes choices, (a) <= (c) <= (b) holds wherever the
//!   solves are proven optimal;
//! - (d) the optimum without the stationary tasks ([`drop_stationary`]: the
//!   tasks and their signature columns removed; faults that become
//!   indistinguishable form ambiguity groups). Where no group forms, every
//!   tree of (d) is a tree of (a), so (a) <= (d); with groups (d) may be
//!   lower (it need not tell those faults apart).

use crate::methods::{run, Method, RunError, RunOptions};
use diagseq_core::{
    FaultSet, Instance, InstanceData, PolicyTree, Status, ValidateOptions, ValidationError, Vertex,
};
use serde::Serialize;
use std::collections::{BTreeMap, HashSet};

/// One instance's comparison; a CSV row.
#[derive(Debug, Clone, Serialize)]
pub struct PoseRow {
    pub instance: String,
    /// All tasks, stationary ones included.
    pub tasks: usize,
    pub faults: usize,
    /// M, the number of poses.
    pub poses: usize,
    /// The number of stationary tasks.
    pub stationary: usize,
    pub method: String,
    /// (a) choosing the pose per vertex.
    pub value_choose: f64,
    pub status_choose: Status,
    /// (b) always the first pose.
    pub value_first: f64,
    pub status_first: Status,
    /// (c) the best single pose per task fixed in advance.
    pub value_fixed: f64,
    pub status_fixed: Status,
    /// Which fixing gave (c): `first`, `mass` or `central`.
    pub fixed_rule: String,
    /// (d) without the stationary tasks.
    pub value_no_stationary: f64,
    pub status_no_stationary: Status,
    /// Faults of (d) that share their group with another fault.
    pub grouped_faults: usize,
    /// (b - a) / b.
    pub saving_first: f64,
    /// (c - a) / c.
    pub saving_fixed: f64,
    /// (d - a) / d: negative where the software tasks cost time.
    pub software_effect: f64,
    /// P(the optimal tree (a) runs a stationary task on the fault's path).
    pub p_stationary: f64,
    /// The mean number of stationary tasks on a fault's path in (a).
    pub mean_stationary: f64,
    /// Wall-clock seconds of all solves.
    pub time_s: f64,
}

/// A group of rows: (robotic tasks, faults, stationary tasks).
pub type GroupKey = (usize, usize, usize);

/// The rows grouped by size (robotic tasks, faults, stationary tasks).
pub fn groups(rows: &[PoseRow]) -> BTreeMap<GroupKey, Vec<&PoseRow>> {
    let mut by: BTreeMap<GroupKey, Vec<&PoseRow>> = BTreeMap::new();
    for r in rows {
        let robotic = r.tasks.saturating_sub(r.stationary);
        by.entry((robotic, r.faults, r.stationary))
            .or_default()
            .push(r);
    }
    by
}

/// Why the comparison could not be made.
#[derive(Debug, thiserror::Error)]
pub enum PoseStudyError {
    #[error("the instance has no poses field: pose-savings needs an instance with poses (SPEC 7.1; `diagseq generate --poses P`)")]
    NoPoses,
    #[error("the instance has uncertain outcomes (misdiagnosis_cost): pose-savings supports certain outcomes only")]
    Uncertain,
    #[error("fixing: task {task} has no pose {pose}")]
    BadFixing { task: String, pose: usize },
    #[error("{0}")]
    Invalid(#[from] ValidationError),
    #[error("{0}")]
    Run(#[from] RunError),
    #[error("{method} returned no tree for the {which} instance (status {status})")]
    NoTree {
        method: String,
        which: &'static str,
        status: Status,
    },
}

/// The instance restricted to the poses `keep` (indices into its `poses`,
/// in any order): the other poses and their matrix rows and columns are
/// removed (the matrix stays over home and the kept poses, in file order).
/// Validate the result with [`Instance::new`] (a robotic task left without
/// a pose is an error there).
pub fn restrict(data: &InstanceData, keep: &[usize]) -> Result<InstanceData, PoseStudyError> {
    let poses = data.poses.as_ref().ok_or(PoseStudyError::NoPoses)?;
    let mut kept: Vec<usize> = keep.iter().copied().filter(|&j| j < poses.len()).collect();
    kept.sort_unstable();
    kept.dedup();
    let positions: Vec<usize> = std::iter::once(0)
        .chain(kept.iter().map(|j| j + 1))
        .collect();
    let durations = positions
        .iter()
        .map(|&p| {
            positions
                .iter()
                .map(|&q| data.durations.get(p).and_then(|r| r.get(q)).copied())
                .collect::<Option<Vec<f64>>>()
        })
        .collect::<Option<Vec<_>>>()
        .unwrap_or_default();
    Ok(InstanceData {
        poses: Some(kept.iter().map(|&j| poses[j].clone()).collect()),
        durations,
        ..data.clone()
    })
}

/// The instance without its stationary tasks: their names, signature
/// columns and `stationary` entries removed; `ambiguity_groups` is set where
/// faults become indistinguishable. Returns the instance and whether it has
/// groups.
pub fn drop_stationary(data: &InstanceData) -> (InstanceData, bool) {
    let soft: HashSet<&str> = data.stationary.iter().map(|(n, _)| n.as_str()).collect();
    let keep: Vec<bool> = data
        .tasks
        .iter()
        .map(|t| !soft.contains(t.as_str()))
        .collect();
    let faults: Vec<(String, f64, String)> = data
        .faults
        .iter()
        .map(|(n, p, s)| {
            let sig: String = s
                .chars()
                .zip(&keep)
                .filter(|(_, k)| **k)
                .map(|(c, _)| c)
                .collect();
            (n.clone(), *p, sig)
        })
        .collect();
    let mut seen = HashSet::new();
    let grouped = !faults.iter().all(|f| seen.insert(f.2.clone()));
    let out = InstanceData {
        tasks: data
            .tasks
            .iter()
            .filter(|t| !soft.contains(t.as_str()))
            .cloned()
            .collect(),
        faults,
        stationary: Vec::new(),
        ambiguity_groups: data.ambiguity_groups || grouped,
        ..data.clone()
    };
    (out, grouped)
}

/// Per vertex of `tree`, the probability mass reaching it; and the tree's
/// P(a stationary task on the path) and mean number of them on a path.
fn masses(inst: &Instance, tree: &PolicyTree) -> (Vec<f64>, f64, f64) {
    let mut mass = vec![0.0; tree.vertices().len()];
    let (mut p_any, mut mean) = (0.0, 0.0);
    let mut stack: Vec<(usize, FaultSet, usize)> = vec![(tree.root(), inst.all_faults(), 0)];
    while let Some((id, set, soft)) = stack.pop() {
        let p = inst.probability(&set);
        if let Some(m) = mass.get_mut(id) {
            *m = p;
        }
        match tree.get(id) {
            Some(Vertex::Test { task, pass, fail }) => {
                let (ps, fs) = inst.split(&set, *task);
                let s = soft + usize::from(inst.is_stationary(*task));
                stack.push((*pass, ps, s));
                stack.push((*fail, fs, s));
            }
            Some(Vertex::Leaf { .. }) => {
                mean += p * soft as f64;
                if soft > 0 {
                    p_any += p;
                }
            }
            None => {}
        }
    }
    (mass, p_any, mean)
}

/// One pose per robotic task (task order), by the rule named.
fn fixing(inst: &Instance, tree: &PolicyTree, mass: &[f64], rule: &str) -> Vec<usize> {
    let Some(poses) = inst.poses() else {
        return Vec::new();
    };
    let mut per_pose = vec![0.0; poses.len()];
    for (id, v) in tree.vertices().iter().enumerate() {
        if let (Vertex::Test { .. }, Some(j)) = (v, tree.pose(id)) {
            if let Some(slot) = per_pose.get_mut(j) {
                *slot += mass.get(id).copied().unwrap_or(0.0);
            }
        }
    }
    let central = |j: usize| -> f64 {
        let q = poses.position(j);
        (0..inst.n_positions()).map(|p| inst.t(p, q)).sum::<f64>() + inst.t(q, 0)
    };
    let mut out = Vec::new();
    for i in 0..inst.n_tasks() {
        let of = poses.of_task(i);
        let Some(&first) = of.first() else { continue };
        let pick =
            match rule {
                "mass" => of.iter().copied().fold(first, |best, j| {
                    if per_pose[j] > per_pose[best] {
                        j
                    } else {
                        best
                    }
                }),
                "central" => of.iter().copied().fold(first, |best, j| {
                    if central(j) < central(best) {
                        j
                    } else {
                        best
                    }
                }),
                _ => first,
            };
        out.push(pick);
    }
    out
}

/// Solves `data` with `method`; (value, status, tree).
fn solve(
    data: InstanceData,
    method: Method,
    opts: &RunOptions,
    which: &'static str,
) -> Result<(f64, Status, Option<PolicyTree>, Instance), PoseStudyError> {
    let (inst, _) = Instance::new(data, ValidateOptions::default())?;
    let out = run(&inst, method, opts)?;
    let value = out.value.ok_or_else(|| PoseStudyError::NoTree {
        method: method.to_string(),
        which,
        status: out.status,
    })?;
    Ok((value, out.status, out.tree, inst))
}

/// Refuses an instance the study cannot compare (no poses, uncertain
/// outcomes, or stationary tasks that `method` does not take), before
/// anything is solved.
pub fn check(data: &InstanceData, method: Method) -> Result<(), PoseStudyError> {
    if data.poses.is_none() {
        return Err(PoseStudyError::NoPoses);
    }
    if !data.uncertain.is_empty() {
        return Err(PoseStudyError::Uncertain);
    }
    // The refusal `compare` would meet at the first solve, said before any.
    Ok(crate::methods::check_stationary(
        !data.stationary.is_empty(),
        method,
    )?)
}

/// Compares (a)-(d) for the pose instance `data` with `method`.
pub fn compare(
    data: &InstanceData,
    method: Method,
    opts: &RunOptions,
) -> Result<PoseRow, PoseStudyError> {
    check(data, method)?;
    let start = std::time::Instant::now();
    let (a, status_a, tree, inst) = solve(data.clone(), method, opts, "given")?;
    let tree = tree.ok_or_else(|| PoseStudyError::NoTree {
        method: method.to_string(),
        which: "given",
        status: status_a,
    })?;
    let (mass, p_stationary, mean_stationary) = masses(&inst, &tree);
    let first = fixing(&inst, &tree, &mass, "first");
    let (b, status_b, _, _) = solve(restrict(data, &first)?, method, opts, "first-pose")?;
    let (mut c, mut status_c, mut rule) = (b, status_b, "first");
    let mut tried = vec![first];
    for r in ["mass", "central"] {
        let fix = fixing(&inst, &tree, &mass, r);
        if tried.contains(&fix) {
            continue;
        }
        let (v, s, _, _) = solve(restrict(data, &fix)?, method, opts, "fixed-pose")?;
        if v < c {
            (c, status_c, rule) = (v, s, r);
        }
        tried.push(fix);
    }
    let (plain, _) = drop_stationary(data);
    let (d, status_d, _, dinst) = solve(plain, method, opts, "no-stationary")?;
    let grouped_faults = (0..dinst.n_faults())
        .filter(|&k| dinst.group(k).len() > 1)
        .count();
    Ok(PoseRow {
        instance: data.name.clone(),
        tasks: data.tasks.len(),
        faults: data.faults.len(),
        poses: inst.poses().map_or(0, |p| p.len()),
        stationary: data.stationary.len(),
        method: method.to_string(),
        value_choose: a,
        status_choose: status_a,
        value_first: b,
        status_first: status_b,
        value_fixed: c,
        status_fixed: status_c,
        fixed_rule: rule.to_string(),
        value_no_stationary: d,
        status_no_stationary: status_d,
        grouped_faults,
        saving_first: (b - a) / b,
        saving_fixed: (c - a) / c,
        software_effect: (d - a) / d,
        p_stationary,
        mean_stationary,
        time_s: start.elapsed().as_secs_f64(),
    })
}

#[cfg(test)]
mod tests;
