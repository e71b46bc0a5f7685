//! The MILP against brute force, limits and MIP starts.

use diagseq_core::generator::{generate, GeneratorConfig};
use diagseq_core::oracle::brute_force;
use diagseq_core::{evaluate, Status};
use diagseq_milp::{solve, MilpConfig, Model};
use std::time::{Duration, Instant};

#[test]
fn both_models_reach_the_brute_force_optimum_on_small_instances() {
    for (n, k, seed) in [
        (3, 4, 1),
        (4, 4, 2),
        (4, 5, 3),
        (5, 5, 4),
        (5, 3, 5),
        (3, 2, 6),
    ] {
        let inst = generate(&GeneratorConfig::new(n, k, seed), 1).unwrap();
        let (bf, _) = brute_force(&inst).unwrap();
        for model in [Model::Scenario, Model::StateGraph] {
            let out = solve(
                &inst,
                &MilpConfig {
                    model,
                    ..Default::default()
                },
            )
            .unwrap();
            assert_eq!(out.status, Status::Optimal, "{model:?} {n}x{k}");
            let tree = out.tree.as_ref().unwrap();
            let e = evaluate(&inst, tree).unwrap();
            assert!((e.expected_duration - out.value.unwrap()).abs() < 1e-12);
            assert!(
                (e.expected_duration - bf).abs() <= 1e-6 * bf,
                "{model:?} {n}x{k}: {} vs {bf}",
                e.expected_duration
            );
            assert!(out.lower_bound.unwrap() <= e.expected_duration + 1e-9);
        }
    }
}

#[test]
fn a_time_limited_10x10_run_returns_a_tree_and_a_bound_within_the_limit() {
    let inst = generate(&GeneratorConfig::new(10, 10, 1), 2).unwrap();
    let start_tree = diagseq_search::ls(&inst, Default::default()).tree.unwrap();
    let limit = Duration::from_secs(2);
    let t = Instant::now();
    let out = solve(
        &inst,
        &MilpConfig {
            time_limit: Some(limit),
            warm_start: Some(start_tree),
            ..Default::default()
        },
    )
    .unwrap();
    // Stated slack: 1.5 s for model building and HiGHS's shutdown.
    assert!(
        t.elapsed() < limit + Duration::from_millis(1500),
        "{:?}",
        t.elapsed()
    );
    assert_eq!(out.status, Status::TimeLimit);
    let e = evaluate(&inst, out.tree.as_ref().unwrap()).unwrap();
    assert!(out.lower_bound.unwrap() <= e.expected_duration);
}

#[test]
fn a_mip_start_is_used_the_incumbent_is_no_worse_than_the_start() {
    let inst = generate(&GeneratorConfig::new(10, 10, 1), 3).unwrap();
    let epc = diagseq_search::epc(&inst);
    let out = solve(
        &inst,
        &MilpConfig {
            time_limit: Some(Duration::from_millis(300)),
            warm_start: epc.tree.clone(),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(out.stats["mip_start"], 1.0);
    assert!(
        out.value.unwrap() <= epc.value.unwrap() + 1e-9,
        "{:?} vs {:?}",
        out.value,
        epc.value
    );
}

#[test]
fn the_state_graph_cap_is_a_clear_error() {
    let inst = generate(&GeneratorConfig::new(10, 10, 1), 1).unwrap();
    let e = solve(
        &inst,
        &MilpConfig {
            model: Model::StateGraph,
            state_cap: 10,
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("more than 10 states"), "{e}");
}
