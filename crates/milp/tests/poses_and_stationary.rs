//! Both MILP models on small instances with poses and stationary tasks
//! (SPEC 7.1-7.2), solved on the compiled instance as the runner does,
//! against core's brute force on the user's instance.

#[path = "../../search/tests/common/mod.rs"]
mod common;

use common::{cases, compiled, user, user_data};
use diagseq_core::oracle::brute_force;
use diagseq_core::Status;
use diagseq_milp::{solve, MilpConfig, MilpError, Model};

fn optimum(model: Model, stationary: bool, count: u64) {
    let mut tried = 0;
    for (n, st, poses, k, seed) in cases(count) {
        let st = if stationary { st } else { 0 };
        let data = user_data(n, st, poses, k, seed);
        let (opt, _) = brute_force(&user(&data)).unwrap();
        let inst = compiled(&data);
        let cfg = MilpConfig {
            model,
            ..Default::default()
        };
        let mut out = solve(&inst, &cfg).unwrap();
        assert_eq!(out.status, Status::Optimal, "{model:?} {}", inst.name());
        out.verify(&inst, 1e-6).unwrap();
        let v = out.value.unwrap();
        assert!(
            (v - opt).abs() <= 1e-6 * opt.max(1.0),
            "{model:?} {}: {v} vs optimum {opt}",
            inst.name()
        );
        tried += 1;
    }
    assert_eq!(tried, count);
}

#[test]
fn the_state_graph_model_reaches_the_optimum_with_poses_and_stationary_tasks() {
    optimum(Model::StateGraph, true, 25);
}

#[test]
fn the_scenario_model_reaches_the_optimum_with_poses() {
    optimum(Model::Scenario, false, 12);
}

#[test]
fn the_scenario_model_refuses_stationary_tasks_naming_the_field() {
    let inst = compiled(&user_data(4, 1, 2, 5, 3));
    let err = solve(&inst, &MilpConfig::default()).unwrap_err();
    assert!(matches!(
        err,
        MilpError::Unsupported {
            field: "stationary"
        }
    ));
    let text = err.to_string();
    assert!(
        text.contains("`stationary`") && text.contains("milp-sg"),
        "{text}"
    );
}
