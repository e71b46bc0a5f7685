//! Robot positions: poses (SPEC 7.1) and stationary tasks (SPEC 7.2).
//!
//! Positions are the rows and columns of the duration matrix: 0 is home,
//! then one per robotic *pose*. Without `poses`, every robotic task is its
//! own single pose and the positions are home and the robotic tasks in task
//! order (an instance without stationary tasks: task `i` at position
//! `i + 1`, today's meaning). With `poses`, position `j + 1` is `poses[j]`
//! in file order. A stationary task has no position: it runs where the
//! robot is, for its fixed duration, and leaves the robot there.
//!
//! This module validates the two fields and the matrix's size against them
//! (`read_layout`); [`crate::Instance`] keeps the result.

use crate::error::ValidationError;
use crate::instance::InstanceData;
use std::collections::HashSet;

/// The explicit poses of an instance (`poses`): pose `j` is position `j + 1`.
#[derive(Debug, Clone, PartialEq)]
pub struct Poses {
    names: Vec<String>,
    task: Vec<usize>,
    of_task: Vec<Vec<usize>>,
}

impl Poses {
    /// M, the number of poses.
    pub fn len(&self) -> usize {
        self.names.len()
    }
    /// Whether there is no pose (an instance whose tasks are all stationary).
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }
    /// The name of pose `j`.
    pub fn name(&self, j: usize) -> &str {
        &self.names[j]
    }
    /// The pose names in file order.
    pub fn names(&self) -> &[String] {
        &self.names
    }
    /// The task pose `j` executes.
    pub fn task(&self, j: usize) -> usize {
        self.task[j]
    }
    /// The poses of task `i` in file order (empty for a stationary task).
    pub fn of_task(&self, i: usize) -> &[usize] {
        self.of_task.get(i).map_or(&[], |v| v.as_slice())
    }
    /// The position of pose `j` (row and column of the duration matrix).
    pub fn position(&self, j: usize) -> usize {
        j + 1
    }
    /// The index of a pose by name.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }
}

/// The validated positions of an instance.
#[derive(Debug, Clone)]
pub(crate) struct Layout {
    /// Home plus one per pose (robotic task without `poses`).
    pub n_positions: usize,
    /// `position[i]`: task `i`'s position (its first pose), 0 if stationary.
    pub position: Vec<usize>,
    /// `duration[i]`: the fixed duration of stationary task `i`, 0 otherwise.
    pub duration: Vec<f64>,
    pub poses: Option<Poses>,
    /// Row-major `n_positions` x `n_positions`.
    pub durations: Vec<f64>,
}

/// Validates `stationary`, `poses` and the matrix's size against them.
pub(crate) fn read_layout(data: &InstanceData) -> Result<Layout, ValidationError> {
    let n = data.tasks.len();
    let duration = read_stationary(data)?;
    let stationary: Vec<bool> = (0..n)
        .map(|i| data.stationary.iter().any(|(t, _)| *t == data.tasks[i]))
        .collect();
    let poses = match &data.poses {
        Some(list) => Some(read_poses(data, list, &stationary)?),
        None => None,
    };
    let mut position = vec![0; n];
    match &poses {
        Some(p) => {
            for (i, slot) in position.iter_mut().enumerate() {
                *slot = p.of_task(i).first().map_or(0, |&j| p.position(j));
            }
        }
        None => {
            let mut next = 1;
            for (slot, &s) in position.iter_mut().zip(&stationary) {
                if !s {
                    *slot = next;
                    next += 1;
                }
            }
        }
    }
    let robotic = stationary.iter().filter(|&&s| !s).count();
    let n_positions = 1 + poses.as_ref().map_or(robotic, |p| p.len());
    check_rows(data, &stationary, poses.as_ref(), n_positions)?;
    let durations = read_matrix(&data.durations, n_positions)?;
    Ok(Layout {
        n_positions,
        position,
        duration,
        poses,
        durations,
    })
}

/// `stationary`: known tasks, each once, durations finite and >= 0.
fn read_stationary(data: &InstanceData) -> Result<Vec<f64>, ValidationError> {
    let mut duration = vec![0.0; data.tasks.len()];
    let mut seen = HashSet::new();
    for (task, value) in &data.stationary {
        let i = data
            .tasks
            .iter()
            .position(|t| t == task)
            .ok_or_else(|| ValidationError::StationaryUnknownTask { task: task.clone() })?;
        if !seen.insert(i) {
            return Err(ValidationError::DuplicateName {
                field: "stationary",
                name: task.clone(),
            });
        }
        if !(0.0..=crate::instance::MAX_DURATION).contains(value) {
            return Err(ValidationError::BadStationaryDuration {
                task: task.clone(),
                value: *value,
            });
        }
        duration[i] = *value;
    }
    Ok(duration)
}

/// `poses`: unique names, each for a known robotic task, every robotic
/// task with at least one.
fn read_poses(
    data: &InstanceData,
    list: &[(String, String)],
    stationary: &[bool],
) -> Result<Poses, ValidationError> {
    crate::instance::check_names("poses", list.iter().map(|p| p.0.as_str()))?;
    let n = data.tasks.len();
    let mut task = Vec::with_capacity(list.len());
    let mut of_task = vec![Vec::new(); n];
    for (index, (pose, t)) in list.iter().enumerate() {
        let i = data.tasks.iter().position(|x| x == t).ok_or_else(|| {
            ValidationError::PoseUnknownTask {
                index,
                pose: pose.clone(),
                task: t.clone(),
            }
        })?;
        if stationary[i] {
            return Err(ValidationError::StationaryWithPose {
                index,
                pose: pose.clone(),
                task: t.clone(),
            });
        }
        task.push(i);
        of_task[i].push(index);
    }
    if let Some(i) = (0..n).find(|&i| !stationary[i] && of_task[i].is_empty()) {
        return Err(ValidationError::TaskWithoutPose {
            task: data.tasks[i].clone(),
        });
    }
    Ok(Poses {
        names: list.iter().map(|p| p.0.clone()).collect(),
        task,
        of_task,
    })
}

/// The number of rows, with the reason of the expected size in the error.
fn check_rows(
    data: &InstanceData,
    stationary: &[bool],
    poses: Option<&Poses>,
    expected: usize,
) -> Result<(), ValidationError> {
    let rows = data.durations.len();
    if rows == expected {
        return Ok(());
    }
    let n = data.tasks.len();
    let names: Vec<String> = (0..n)
        .filter(|&i| stationary[i])
        .map(|i| data.tasks[i].clone())
        .collect();
    if poses.is_none() && !names.is_empty() && rows == n + 1 {
        return Err(ValidationError::StationaryInDurations {
            rows,
            expected,
            tasks: names,
        });
    }
    let why = match poses {
        Some(p) => format!("home + the {} poses in file order", p.len()),
        None if names.is_empty() => format!("N+1 with N = {n} tasks"),
        None => format!(
            "home + the {} robotic tasks in task order; the {} stationary tasks have no row",
            expected - 1,
            names.len()
        ),
    };
    Err(ValidationError::DurationRows {
        rows,
        expected,
        why,
    })
}

/// The square matrix, row-major, every entry finite and >= 0.
fn read_matrix(rows: &[Vec<f64>], n1: usize) -> Result<Vec<f64>, ValidationError> {
    let mut durations = Vec::with_capacity(n1 * n1);
    for (row, r) in rows.iter().enumerate() {
        if r.len() != n1 {
            return Err(ValidationError::DurationRowLength {
                row,
                len: r.len(),
                expected: n1,
            });
        }
        for (col, &value) in r.iter().enumerate() {
            if !(0.0..=crate::instance::MAX_DURATION).contains(&value) {
                return Err(ValidationError::BadDuration { row, col, value });
            }
            durations.push(value);
        }
    }
    Ok(durations)
}
