//! Every search method on small instances with poses and stationary tasks
//! (SPEC 7.1-7.2), run on the compiled instance as the runner does, against
//! core's brute force on the user's instance: never below the optimum,
//! rollout with exact subtrees of every size equal to it, the full tour the
//! best one-pose-per-task tour. (The incremental local search against the
//! straightforward one on these instances: same_optima.rs.)

mod common;

use common::{cases, compiled, user, user_data};
use diagseq_core::oracle::brute_force;
use diagseq_core::tree::full_sequence_duration;
use diagseq_core::Instance;
use diagseq_search::{epc, fixed_full, fixed_stop, ls, rollout, Operators, RolloutConfig};

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0)
}

#[test]
fn every_heuristic_is_valid_and_never_below_the_optimum() {
    let (mut posed, mut soft) = (0, 0);
    for (n, st, poses, k, seed) in cases(80) {
        let data = user_data(n, st, poses, k, seed);
        let (opt, _) = brute_force(&user(&data)).unwrap();
        let inst = compiled(&data);
        posed += usize::from(inst.n_tasks() > n);
        soft += usize::from(inst.has_stationary());
        let e = epc(&inst);
        let mut outs = vec![e.clone(), fixed_stop(&inst)];
        for ops in ["duplication", "regeneration", "both"] {
            outs.push(ls(&inst, Operators::parse(ops).unwrap()));
        }
        for leaf in [1, 3] {
            let cfg = RolloutConfig {
                leaf_size: leaf,
                ..RolloutConfig::default()
            };
            outs.push(rollout(&inst, cfg));
        }
        for mut out in outs {
            out.verify(&inst, 1e-9).unwrap();
            let v = out.value.unwrap();
            let name = format!("{} {}", inst.name(), out.method);
            assert!(
                v >= opt - 1e-9 * opt.max(1.0),
                "{name}: {v} < optimum {opt}"
            );
            if out.method.starts_with("ls") || out.method == "rollout" {
                assert!(v <= e.value.unwrap() + 1e-9, "{name}: worse than EPC");
            }
        }
    }
    assert!(
        posed > 25 && soft > 25,
        "too few cases: {posed} posed, {soft} stationary"
    );
}

#[test]
fn rollout_with_exact_subtrees_of_every_size_is_the_optimum() {
    for (n, st, poses, k, seed) in cases(60) {
        let data = user_data(n, st, poses, k, seed);
        let (opt, _) = brute_force(&user(&data)).unwrap();
        let inst = compiled(&data);
        let cfg = RolloutConfig {
            leaf_size: k,
            ..RolloutConfig::default()
        };
        let v = rollout(&inst, cfg).value.unwrap();
        assert!(close(v, opt), "{}: {v} vs optimum {opt}", inst.name());
    }
}

/// The best tour by enumeration: every order of the classes, every pose.
fn best_tour(inst: &Instance) -> f64 {
    let n = inst.n_tasks();
    let classes: Vec<usize> = {
        let mut c: Vec<usize> = (0..n).map(|i| inst.task_class(i)).collect();
        c.sort_unstable();
        c.dedup();
        c
    };
    fn go(inst: &Instance, classes: &[usize], order: &mut Vec<usize>, best: &mut f64) {
        if order.len() == classes.len() {
            *best = best.min(full_sequence_duration(inst, order));
            return;
        }
        for i in 0..inst.n_tasks() {
            let c = inst.task_class(i);
            if order.iter().any(|&j| inst.task_class(j) == c) {
                continue;
            }
            order.push(i);
            go(inst, classes, order, best);
            order.pop();
        }
    }
    let mut best = f64::INFINITY;
    go(inst, &classes, &mut Vec::new(), &mut best);
    best
}

#[test]
fn the_full_tour_runs_each_task_once_in_its_best_pose() {
    for (n, st, poses, k, seed) in cases(40) {
        let inst = compiled(&user_data(n, st, poses, k, seed));
        let mut out = fixed_full(&inst);
        out.verify(&inst, 1e-12).unwrap();
        let order = out.sequence.clone().unwrap();
        let mut seen: Vec<usize> = order.iter().map(|&i| inst.task_class(i)).collect();
        seen.sort_unstable();
        assert!(seen.windows(2).all(|w| w[0] != w[1]), "a class twice");
        assert_eq!(seen.len(), n, "{}: not every task", inst.name());
        let v = out.value.unwrap();
        assert!(close(v, best_tour(&inst)), "{}: {v}", inst.name());
    }
}

#[test]
fn beyond_the_exact_tours_reach_the_tour_still_runs_each_task_once() {
    let data = user_data(16, 3, 3, 40, 9);
    let inst = compiled(&data);
    let mut out = fixed_full(&inst);
    out.verify(&inst, 1e-12).unwrap();
    let order = out.sequence.clone().unwrap();
    let mut seen: Vec<usize> = order.iter().map(|&i| inst.task_class(i)).collect();
    seen.sort_unstable();
    seen.dedup();
    assert_eq!((seen.len(), order.len()), (16, 16));
    // Never worse than the tasks in index order, each in its first pose.
    let mut first: Vec<usize> = Vec::new();
    for i in 0..inst.n_tasks() {
        if !first
            .iter()
            .any(|&j| inst.task_class(j) == inst.task_class(i))
        {
            first.push(i);
        }
    }
    assert!(out.value.unwrap() <= full_sequence_duration(&inst, &first) + 1e-9);
}
