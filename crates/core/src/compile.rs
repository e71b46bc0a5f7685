//! The compile step of poses (SPEC 7.1): an instance with explicit poses
//! becomes an instance whose tasks are the (task, pose) pairs, which every
//! method solves unchanged, and [`PoseMap`] takes its trees back.
//!
//! The compiled instance's tasks are the robotic pairs in pose (file)
//! order, so pair `j` is task `j` at position `j + 1`, named `TASK@POSE`;
//! the stationary tasks follow in the user's task order. Each pair has its
//! task's signature column (and uncertain-outcome entries), the duration
//! matrix is the user's (over home and the poses), and
//! [`Instance::task_class`] gives the user's task of each pair. Two pairs
//! of one task never both split on a path (the second sees a set the first
//! already split), so a compiled tree is a pose tree of the user's
//! instance with the same value. Ambiguity groups and multi-fault
//! expansion compose: the compiled instance keeps `ambiguity_groups` and
//! the (already expanded) hypotheses, so its quotient is taken as usual.

use crate::error::ValidationError;
use crate::instance::{Instance, InstanceData, ValidateOptions};
use crate::tree::{PolicyTree, Vertex};
use serde_json::Map;

/// Takes a compiled instance's tasks (and trees) back to the user's
/// instance: the user's task and pose of each compiled task.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseMap {
    task: Vec<usize>,
    pose: Vec<Option<usize>>,
}

impl PoseMap {
    /// The user's task that compiled task `c` stands for.
    pub fn user_task(&self, c: usize) -> usize {
        self.task.get(c).copied().unwrap_or(c)
    }
    /// The pose of compiled task `c` (`None` for a stationary task).
    pub fn pose(&self, c: usize) -> Option<usize> {
        self.pose.get(c).copied().flatten()
    }
    /// A compiled instance's tree as a pose tree of the user's instance:
    /// each vertex names the user's task and the pair's pose.
    pub fn tree_back(&self, tree: &PolicyTree) -> PolicyTree {
        let mut poses = vec![None; tree.vertices().len()];
        let vertices = tree
            .vertices()
            .iter()
            .enumerate()
            .map(|(id, v)| match *v {
                Vertex::Test { task, pass, fail } => {
                    poses[id] = self.pose(task);
                    Vertex::Test {
                        task: self.user_task(task),
                        pass,
                        fail,
                    }
                }
                leaf => leaf,
            })
            .collect();
        PolicyTree::from_parts(vertices, tree.root()).with_poses(poses)
    }
}

impl Instance {
    /// The instance over (task, pose) pairs and the map back (see the
    /// module docs); an instance without poses compiles to itself with the
    /// identity map.
    pub fn compile_poses(&self) -> Result<(Instance, PoseMap), ValidationError> {
        let Some(poses) = self.poses() else {
            let n = self.n_tasks();
            let map = PoseMap {
                task: (0..n).collect(),
                pose: vec![None; n],
            };
            return Ok((self.clone(), map));
        };
        let mut task: Vec<usize> = (0..poses.len()).map(|j| poses.task(j)).collect();
        let mut pose: Vec<Option<usize>> = (0..poses.len()).map(Some).collect();
        let mut names: Vec<String> = (0..poses.len())
            .map(|j| format!("{}@{}", self.tasks()[poses.task(j)], poses.name(j)))
            .collect();
        for i in (0..self.n_tasks()).filter(|&i| self.is_stationary(i)) {
            task.push(i);
            pose.push(None);
            names.push(self.tasks()[i].clone());
        }
        let mut data = self.to_data();
        let column = |sig: &str| -> String {
            let chars: Vec<char> = sig.chars().collect();
            task.iter()
                .map(|&i| chars.get(i).copied().unwrap_or('0'))
                .collect()
        };
        for (k, f) in data.faults.iter_mut().enumerate() {
            let given = self.uncertain().and_then(|u| u.signatures.get(k));
            f.2 = column(given.map_or(f.2.as_str(), |s| s.as_str()));
        }
        remap_uncertain(&mut data, self, &names, &task);
        data.tasks = names;
        data.poses = None;
        data.classes = task.clone();
        data.extra = Map::new();
        let (compiled, _) = Instance::new(data, ValidateOptions { normalise: false })?;
        Ok((compiled, PoseMap { task, pose }))
    }
}

/// The uncertain-outcome entries of a task, given for each of its pairs.
fn remap_uncertain(data: &mut InstanceData, inst: &Instance, names: &[String], task: &[usize]) {
    let expand = |pairs: &[(String, f64)]| -> Vec<(String, f64)> {
        let mut out = Vec::new();
        for (name, p) in pairs {
            match inst.task_index(name) {
                Some(i) => out.extend(
                    (0..task.len())
                        .filter(|&c| task[c] == i)
                        .map(|c| (names[c].clone(), *p)),
                ),
                None => out.push((name.clone(), *p)),
            }
        }
        out
    };
    let u = &mut data.uncertain;
    u.false_alarm = expand(&u.false_alarm);
    u.missed_detection = expand(&u.missed_detection);
    for (_, row) in u.fail_probability.iter_mut() {
        *row = expand(row);
    }
}
