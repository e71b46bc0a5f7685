//! What the single-fault assumption costs (issue #14's study): for a
//! multi-fault instance (SPEC 7.4, `max_faults: m`, marginal fault rates),
//! (a) the optimal policy of its single-fault reading (`max_faults: 1`:
//! priors proportional to p_k / (1 - p_k)) run in the world where up to m
//! faults occur — how often it names a wrong or incomplete diagnosis and its
//! expected time there (`diagseq_core::single_policy::judge`) — against
//! (b) the optimal policy of the world itself (over hypotheses, with the
//! ambiguity groups masking implies), which always names the present
//! hypothesis's group.

use crate::methods::{run, Method, RunError, RunOptions};
use diagseq_core::single_policy::{judge, JudgeError, WorldJudgement};
use diagseq_core::{Instance, InstanceData, Status, ValidateOptions, ValidationError};
use serde::Serialize;
use std::collections::BTreeMap;

/// One instance's comparison; a CSV row.
#[derive(Debug, Clone, Serialize)]
pub struct SingleFaultRow {
    pub instance: String,
    pub tasks: usize,
    /// Faults of the instance (not hypotheses).
    pub faults: usize,
    pub max_faults: usize,
    /// The sum of the marginal fault probabilities: the expected number of
    /// faults on a board (the generator's `--fault-rate`).
    pub fault_rate: f64,
    pub hypotheses: usize,
    /// P(two or more faults present | at least one).
    pub p_several: f64,
    pub method: String,
    /// The single-fault policy's expected time under its own assumption.
    pub single_assumed: f64,
    /// Its expected time in the multi-fault world.
    pub single_in_world: f64,
    pub single_correct: f64,
    pub single_incomplete: f64,
    pub single_wrong: f64,
    pub single_status: Status,
    /// The world's optimal policy's expected time.
    pub multi_value: f64,
    pub multi_status: Status,
    /// The world's lower bound (the value where proven).
    pub multi_lower_bound: Option<f64>,
    /// P(the multi-fault policy's leaf holds more than one hypothesis):
    /// masking no probe can undo.
    pub multi_ambiguous: f64,
    /// (multi_value - single_in_world) / single_in_world: what a correct
    /// diagnosis of several faults costs in time.
    pub extra_time: f64,
}

/// A group of rows: (tasks, faults, max_faults, fault rate in hundredths).
pub type GroupKey = (usize, usize, usize, u64);

/// The rows grouped by size, m and fault rate, in that order.
pub fn groups(rows: &[SingleFaultRow]) -> BTreeMap<GroupKey, Vec<&SingleFaultRow>> {
    let mut by: BTreeMap<GroupKey, Vec<&SingleFaultRow>> = BTreeMap::new();
    for r in rows {
        let rate = (r.fault_rate * 100.0).round() as u64;
        by.entry((r.tasks, r.faults, r.max_faults, rate))
            .or_default()
            .push(r);
    }
    by
}

/// Why the comparison could not be made.
#[derive(Debug, thiserror::Error)]
pub enum SingleFaultError {
    #[error("the instance has no max_faults field: it is not a multi-fault instance (SPEC 7.4)")]
    NotMultiFault,
    #[error(transparent)]
    Invalid(#[from] ValidationError),
    #[error(transparent)]
    Run(#[from] RunError),
    #[error(transparent)]
    Judge(#[from] JudgeError),
    #[error("{method} runs a fixed sequence, not a policy tree: the study needs a tree to run in the multi-fault world")]
    NoTreeMethod { method: String },
    #[error("{method} returned no tree for the {which} instance (status {status})")]
    NoTree {
        method: String,
        which: &'static str,
        status: Status,
    },
}

/// Refuses an instance the study cannot compare with `method` (no
/// max_faults, one that does not validate, such as an expansion past the
/// supported number of hypotheses, or one too wide for the exact solver),
/// before anything is solved.
pub fn check(data: &InstanceData, method: Method) -> Result<(), SingleFaultError> {
    data.max_faults.ok_or(SingleFaultError::NotMultiFault)?;
    let (world, _) = Instance::new(data.clone(), ValidateOptions::default())?;
    crate::methods::check_width(&world, method)?;
    Ok(())
}

/// Refuses a method whose answer is no policy tree (`fixed-full`), before
/// anything is solved: the single-fault tree is run in the multi-fault world.
pub fn check_method(method: Method) -> Result<(), SingleFaultError> {
    match method {
        Method::FixedFull => Err(SingleFaultError::NoTreeMethod {
            method: method.to_string(),
        }),
        _ => Ok(()),
    }
}

/// Compares (a) and (b) for the multi-fault instance `data` with `method`
/// (normally `exact`).
pub fn compare(
    data: &InstanceData,
    method: Method,
    opts: &RunOptions,
) -> Result<SingleFaultRow, SingleFaultError> {
    let m = data.max_faults.ok_or(SingleFaultError::NotMultiFault)?;
    let (world, _) = Instance::new(data.clone(), ValidateOptions::default())?;
    let mut single_data = data.clone();
    single_data.max_faults = Some(1);
    let (single, _) = Instance::new(single_data, ValidateOptions::default())?;
    let a = run(&single, method, opts)?;
    let tree = a.tree.as_ref().ok_or_else(|| SingleFaultError::NoTree {
        method: method.to_string(),
        which: "single-fault",
        status: a.status,
    })?;
    let WorldJudgement {
        expected_duration,
        correct,
        incomplete,
        wrong,
    } = judge(&world, &single, tree)?;
    let b = run(&world, method, opts)?;
    let multi_value = b.value.ok_or_else(|| SingleFaultError::NoTree {
        method: method.to_string(),
        which: "multi-fault",
        status: b.status,
    })?;
    let several: f64 = world
        .faults()
        .iter()
        .filter(|h| h.name.contains('+'))
        .map(|h| h.probability)
        // From +0: an empty f64 sum is -0.0, which reads "-0.0%".
        .fold(0.0, |a, p| a + p);
    let multi_ambiguous = match &b.tree {
        Some(t) => ambiguous_mass(&world, t),
        None => 0.0,
    };
    Ok(SingleFaultRow {
        instance: data.name.clone(),
        tasks: world.n_tasks(),
        faults: data.faults.len(),
        max_faults: m,
        fault_rate: data.faults.iter().map(|f| f.1).sum(),
        hypotheses: world.n_faults(),
        p_several: several,
        method: method.to_string(),
        single_assumed: a.value.unwrap_or(f64::NAN),
        single_in_world: expected_duration,
        single_correct: correct,
        single_incomplete: incomplete,
        single_wrong: wrong,
        single_status: a.status,
        multi_value,
        multi_status: b.status,
        multi_lower_bound: b.lower_bound,
        multi_ambiguous,
        extra_time: (multi_value - expected_duration) / expected_duration,
    })
}

/// The mass of the hypotheses whose leaf in `tree` holds a group of two or
/// more.
fn ambiguous_mass(world: &Instance, tree: &diagseq_core::PolicyTree) -> f64 {
    tree.vertices()
        .iter()
        .filter_map(|v| match v {
            diagseq_core::Vertex::Leaf { fault } if *fault < world.n_faults() => {
                let g = world.group(*fault);
                (g.len() > 1).then(|| world.probability(&g))
            }
            _ => None,
        })
        .fold(0.0, |a, p| a + p)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data() -> InstanceData {
        InstanceData {
            name: "mf".into(),
            tasks: vec!["A".into(), "B".into(), "C".into()],
            faults: vec![
                ("F1".into(), 0.05, "100".into()),
                ("F2".into(), 0.10, "010".into()),
                ("F3".into(), 0.20, "001".into()),
                ("F4".into(), 0.15, "110".into()),
            ],
            durations: vec![
                vec![0.0, 1.0, 2.0, 3.0],
                vec![1.0, 0.0, 1.0, 2.0],
                vec![2.0, 1.0, 0.0, 1.0],
                vec![3.0, 2.0, 1.0, 0.0],
            ],
            max_faults: Some(2),
            ..InstanceData::default()
        }
    }

    #[test]
    fn both_policies_are_judged_and_a_single_fault_world_costs_nothing() {
        let row = compare(&data(), Method::Exact, &RunOptions::default()).unwrap();
        assert_eq!(row.hypotheses, 10);
        assert_eq!(row.single_status, Status::Optimal);
        assert_eq!(row.multi_status, Status::Optimal);
        let total = row.single_correct + row.single_incomplete + row.single_wrong;
        assert!((total - 1.0).abs() < 1e-12);
        // Pairs occur, and the single-fault policy misses some of them.
        assert!(row.p_several > 0.0 && row.single_correct < 1.0);
        // F1+F2 (110) is masked by F4: the world has an ambiguous group.
        assert!(row.multi_ambiguous > 0.0);
        // A world of single faults is the single-fault problem itself:
        // always correct, the same time, no extra time.
        let one = compare(
            &InstanceData {
                max_faults: Some(1),
                ..data()
            },
            Method::Exact,
            &RunOptions::default(),
        )
        .unwrap();
        assert_eq!((one.single_correct, one.p_several), (1.0, 0.0));
        assert!((one.single_in_world - one.single_assumed).abs() < 1e-12);
        assert!((one.multi_value - one.single_assumed).abs() < 1e-9);
        assert!(compare(
            &InstanceData {
                max_faults: None,
                ..data()
            },
            Method::Exact,
            &RunOptions::default()
        )
        .is_err());
    }
}
