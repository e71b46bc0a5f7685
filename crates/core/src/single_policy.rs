//! A single-fault policy run in a world where several faults occur (SPEC
//! 7.4): what the single-fault assumption costs a repair shop.
//!
//! The world is a multi-fault instance expanded to hypotheses (sets of 1..m
//! faults, OR signatures, [`crate::multifault::expand`]). A tree built for
//! the single-fault reading of the same faults (`max_faults: 1`) is followed
//! by each hypothesis's outcomes until it stops at a leaf naming one fault
//! (or a group of faults with one signature). The diagnosis is
//! - *correct* when the hypothesis is that one fault (or one member of the
//!   group leaf's faults);
//! - *incomplete* when the named fault (or a member of the group) is present
//!   but so is another one: the board is repaired once and fails again;
//! - *wrong* when no named fault is present.
//!
//! The duration of a hypothesis is its path's, priced exactly as the
//! evaluator prices it (through the position API), so the expected duration
//! is comparable with the multi-fault optimum's.

use crate::error::TreeError;
use crate::instance::Instance;
use crate::tree::{evaluate, PolicyTree, Vertex};

/// Why a single-fault policy cannot be judged in a world.
#[derive(Debug, thiserror::Error)]
pub enum JudgeError {
    /// The tree is not a valid tree of the single-fault instance.
    #[error("the single-fault tree: {0}")]
    Tree(#[from] TreeError),
    /// The two instances do not share tasks and durations.
    #[error("the single-fault instance has other tasks or positions than the multi-fault one")]
    OtherTasks,
}

/// How a single-fault policy fares in a multi-fault world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorldJudgement {
    /// Expected duration over the world's hypotheses.
    pub expected_duration: f64,
    /// Probability that the leaf names exactly the present fault.
    pub correct: f64,
    /// Probability that the leaf names a present fault while another one is
    /// present too.
    pub incomplete: f64,
    /// Probability that no fault the leaf names is present.
    pub wrong: f64,
}

/// Follows `tree` (a tree of `single`, the single-fault reading) with every
/// hypothesis of `world` and judges each diagnosis (see the module docs).
/// The instances must have the same tasks and durations; hypotheses are
/// matched to faults by name (members joined with `+`). The tree is
/// validated against `single` first.
pub fn judge(
    world: &Instance,
    single: &Instance,
    tree: &PolicyTree,
) -> Result<WorldJudgement, JudgeError> {
    let same_durations = (0..world.n_positions())
        .all(|i| (0..world.n_positions()).all(|j| world.t(i, j) == single.t(i, j)));
    if world.tasks() != single.tasks()
        || world.n_positions() != single.n_positions()
        || !same_durations
    {
        return Err(JudgeError::OtherTasks);
    }
    evaluate(single, tree)?;
    let mut out = WorldJudgement {
        expected_duration: 0.0,
        correct: 0.0,
        incomplete: 0.0,
        wrong: 0.0,
    };
    for (h, hyp) in world.faults().iter().enumerate() {
        let mut pos = 0;
        let mut duration = 0.0;
        let mut id = tree.root();
        let mut steps = 0;
        let named = loop {
            match tree.get(id) {
                Some(Vertex::Test { task, pass, fail }) if *task < world.n_tasks() => {
                    duration += world.cost(pos, *task);
                    pos = world.after(pos, *task);
                    id = if world.fail_set(*task).contains(h) {
                        *fail
                    } else {
                        *pass
                    };
                }
                Some(Vertex::Leaf { fault }) if *fault < single.n_faults() => break *fault,
                // `evaluate` accepted the tree, so its vertices exist and
                // every path ends at a leaf; this arm is never taken.
                _ => return Err(JudgeError::OtherTasks),
            }
            steps += 1;
            if steps > tree.vertices().len() {
                return Err(JudgeError::OtherTasks);
            }
        };
        duration += world.return_cost(pos);
        let named: Vec<&str> = single
            .group(named)
            .iter()
            .map(|k| single.faults()[k].name.as_str())
            .collect();
        let present: Vec<&str> = hyp.name.split('+').collect();
        let p = world.probabilities()[h];
        out.expected_duration += p * duration;
        if present.len() == 1 && named.contains(&present[0]) {
            out.correct += p;
        } else if present.iter().any(|f| named.contains(f)) {
            out.incomplete += p;
        } else {
            out.wrong += p;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::instance::{InstanceData, ValidateOptions};

    /// The multi-fault module's fixture with F3 fault-free-looking (00)
    /// and durations that tell paths apart.
    fn data(m: usize) -> InstanceData {
        let mut d = crate::multifault::tests::data(m);
        d.faults[2] = ("F3".into(), 0.4, "00".into());
        d.durations = vec![
            vec![0.0, 1.0, 2.0],
            vec![1.0, 0.0, 1.0],
            vec![2.0, 1.0, 0.0],
        ];
        d
    }

    #[test]
    fn a_single_fault_policy_in_a_pair_world_is_judged_by_hand() {
        let (world, _) = Instance::new(data(2), ValidateOptions::default()).unwrap();
        let (single, _) = Instance::new(data(1), ValidateOptions::default()).unwrap();
        // A first: fail -> F1; pass -> B: fail -> F2, pass -> F3.
        let mut b = PolicyTree::builder();
        let (f1, f2, f3) = (b.leaf(0), b.leaf(1), b.leaf(2));
        let bv = b.test(1, f3, f2);
        let root = b.test(0, bv, f1);
        let tree = b.finish(root);
        let j = judge(&world, &single, &tree).unwrap();
        // Hypotheses F1 F2 F3 F1+F2 F1+F3 F2+F3 with weights the odds.
        let o = [0.1 / 0.9, 0.2 / 0.8, 0.4 / 0.6];
        let w = [o[0], o[1], o[2], o[0] * o[1], o[0] * o[2], o[1] * o[2]];
        let z: f64 = w.iter().sum();
        // Durations: F1 and every pair with F1 fail A: 1 + return 1 = 2.
        // F2, F2+F3 (signature 01): A, B, return: 1 + 1 + 2 = 4; F3: 4.
        let d = [2.0, 4.0, 4.0, 2.0, 2.0, 4.0];
        let expected: f64 = w.iter().zip(d).map(|(w, d)| w * d).sum::<f64>() / z;
        assert!((j.expected_duration - expected).abs() < 1e-12);
        // Correct: F1, F2, F3. Incomplete: F1+F2 (names F1), F1+F3 (F1),
        // F2+F3 (names F2). Wrong: none.
        assert!((j.correct - (w[0] + w[1] + w[2]) / z).abs() < 1e-12);
        assert!((j.incomplete - (w[3] + w[4] + w[5]) / z).abs() < 1e-12);
        assert_eq!(j.wrong, 0.0);
        let total = j.correct + j.incomplete + j.wrong;
        assert!((total - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_masked_pair_that_looks_like_a_third_fault_is_wrong() {
        // F1 fails A, F2 fails B, F3 fails both: F1+F2 looks like F3.
        let masked = |m| {
            let mut d = data(m);
            d.faults[2].2 = "11".into();
            d
        };
        let (world, _) = Instance::new(masked(2), ValidateOptions::default()).unwrap();
        let (single, _) = Instance::new(masked(1), ValidateOptions::default()).unwrap();
        let mut b = PolicyTree::builder();
        let (f1, f2, f3) = (b.leaf(0), b.leaf(1), b.leaf(2));
        let bv = b.test(1, f1, f3);
        let root = b.test(0, f2, bv);
        let tree = b.finish(root);
        let j = judge(&world, &single, &tree).unwrap();
        let o = [0.1 / 0.9, 0.2 / 0.8, 0.4 / 0.6];
        let w = [o[0], o[1], o[2], o[0] * o[1], o[0] * o[2], o[1] * o[2]];
        let z: f64 = w.iter().sum();
        assert!((j.wrong - w[3] / z).abs() < 1e-12, "{j:?}");
        assert!((j.incomplete - (w[4] + w[5]) / z).abs() < 1e-12);
        assert!((j.correct - (w[0] + w[1] + w[2]) / z).abs() < 1e-12);
    }
}
