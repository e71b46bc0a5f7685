//! Every method on instances with ambiguity groups (SPEC 7.3) and on
//! multi-fault instances (7.4), against brute force: the exact solver and
//! the MILPs equal it, the heuristics are never below it, every tree is
//! valid for the instance with its groups and its value is the evaluator's.

use diagseq_core::oracle::brute_force;
use diagseq_core::{evaluate, Instance, InstanceData, ValidateOptions};
use diagseq_runner::{run, Method, RunOptions};
use rand::{Rng, SeedableRng};

/// A random instance with N tasks and K faults of which some share a
/// signature; `max_faults` makes it a multi-fault instance instead.
fn random(seed: u64, n: usize, k: usize, max_faults: Option<usize>) -> Option<Instance> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let distinct = (k / 2).max(2);
    let sigs: Vec<String> = (0..distinct)
        .map(|_| {
            (0..n)
                .map(|_| if rng.gen_bool(0.4) { '1' } else { '0' })
                .collect()
        })
        .collect();
    let mut weights: Vec<f64> = (0..k).map(|_| rng.gen_range(0.05..1.0)).collect();
    let total: f64 = weights.iter().sum();
    if max_faults.is_some() {
        // Marginal rates in (0, 1), no sum constraint.
        weights.iter_mut().for_each(|w| *w = (*w / total).min(0.9));
    } else {
        weights.iter_mut().for_each(|w| *w /= total);
    }
    let durations = diagseq_core::instance::build::patterned_durations(n, 1.0, 0.5);
    let data = InstanceData {
        name: format!("g{seed}"),
        tasks: (1..=n).map(|i| format!("T{i}")).collect(),
        faults: (0..k)
            .map(|j| (format!("F{j}"), weights[j], sigs[j % distinct].clone()))
            .collect(),
        durations,
        ambiguity_groups: true,
        max_faults,
        ..InstanceData::default()
    };
    Instance::new(data, ValidateOptions::default())
        .ok()
        .map(|x| x.0)
}

fn check(inst: &Instance, methods: &[&str]) {
    let (best, _) = brute_force(inst).unwrap();
    for m in methods {
        let method = Method::parse(m).unwrap();
        let o = run(inst, method, &RunOptions::default()).unwrap_or_else(|e| panic!("{m}: {e}"));
        let v = o.value.unwrap();
        if let Some(t) = &o.tree {
            let e = evaluate(inst, t).unwrap_or_else(|e| panic!("{m}: invalid tree: {e}"));
            assert!((e.expected_duration - v).abs() <= 1e-9 * v.max(1.0), "{m}");
        }
        assert!(
            v >= best * (1.0 - 1e-9),
            "{m}: {v} below the optimum {best}"
        );
        if matches!(*m, "exact" | "milp" | "milp-sg") {
            assert!(
                (v - best).abs() <= 1e-6 * best.max(1.0),
                "{m}: {v} vs optimum {best}"
            );
        }
    }
}

#[test]
fn every_method_solves_instances_with_ambiguity_groups() {
    let mut tested = 0;
    for seed in 0..40u64 {
        let (n, k) = (3 + (seed % 3) as usize, 4 + (seed % 4) as usize);
        let Some(inst) = random(seed, n, k, None) else {
            continue;
        };
        if !inst.has_groups() {
            continue;
        }
        let mut methods = vec![
            "epc",
            "ls",
            "ls-dup",
            "rollout",
            "best",
            "exact",
            "fixed-stop",
            "milp-sg",
        ];
        if seed % 5 == 0 && n <= 4 {
            methods.push("milp");
        }
        check(&inst, &methods);
        tested += 1;
    }
    assert!(tested >= 20, "only {tested} group instances");
}

#[test]
fn multi_fault_instances_solve_directly_and_match_brute_force() {
    let mut tested = 0;
    for seed in 100..120u64 {
        let Some(inst) = random(seed, 4, 4, Some(2)) else {
            continue;
        };
        assert_eq!(inst.n_faults(), 10);
        check(&inst, &["epc", "ls", "best", "exact", "milp-sg"]);
        tested += 1;
    }
    assert!(tested >= 10, "only {tested} multi-fault instances");
}
