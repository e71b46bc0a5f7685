//! Properties across every method, on random instances up to 8 tasks x 10
//! faults (the MILP on smaller ones): every method returns a valid tree
//! whose reported value is the evaluator's (checked inside `run`), exact
//! equals the brute-force optimum, exact <= local search <= EPC, an optimal
//! MILP equals exact, renaming or permuting tasks and faults leaves optimal
//! values unchanged, and scaling every duration by c scales every method's
//! value by c. Plus the numerical edge cases: priors down to 1e-12, zero
//! durations, durations up to 1e9, and many exact ties.

use diagseq_core::generator::{generate, GeneratorConfig};
use diagseq_core::{oracle, Instance, InstanceData, Status, ValidateOptions};
use diagseq_runner::{run, Method, RunOptions};
use proptest::prelude::*;

const HEURISTICS: [&str; 7] = [
    "epc",
    "ls",
    "ls-dup",
    "ls-regen",
    "fixed-full",
    "fixed-stop",
    "exact",
];

fn value(inst: &Instance, method: &str) -> f64 {
    let m = Method::parse(method).unwrap();
    let out = run(inst, m, &RunOptions::default())
        .unwrap_or_else(|e| panic!("{method} on {}: {e}", inst.name()));
    let v = out.value.unwrap();
    assert!(v.is_finite() && v >= 0.0, "{method}: value {v}");
    if let Some(lb) = out.lower_bound {
        assert!(
            lb.is_finite() && lb <= v * (1.0 + 1e-9) + 1e-12,
            "{method}: bound {lb} > {v}"
        );
    }
    // run() has checked the solver's own value against the evaluator's
    // (the tree's, or the sequence's for the full fixed sequence).
    if out.tree.is_none() {
        assert_eq!(method, "fixed-full", "every other method returns a tree");
        assert!(out.sequence.is_some());
    }
    v
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()).max(1e-300)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(40))]
    /// The check inside `run` can fail: an outcome whose tree is not the one
    /// its value was computed for (here EPC's tree under the optimum's
    /// value) is rejected with a value mismatch.
    #[test]
    fn verify_rejects_a_tree_swapped_for_another(inst in instance()) {
        let exact = run(&inst, Method::Exact, &RunOptions::default()).unwrap();
        let epc = run(&inst, Method::Epc, &RunOptions::default()).unwrap();
        let (ve, vp) = (exact.value.unwrap(), epc.value.unwrap());
        prop_assume!(!close(ve, vp, 1e-6));
        let mut forged = exact.clone();
        forged.tree = epc.tree.clone();
        let rejected = matches!(
            forged.verify(&inst, diagseq_runner::methods::VALUE_TOLERANCE),
            Err(diagseq_core::CheckError::ValueMismatch { .. })
        );
        prop_assert!(rejected);
    }
}

/// A random instance from the seeded generator, N x K with 2^N >= K.
fn instance() -> impl Strategy<Value = Instance> {
    (3usize..=8, 2usize..=10, 0u64..1_000_000, 1usize..4)
        .prop_filter("K <= 2^N", |(n, k, _, _)| *k <= 1 << *n)
        .prop_map(|(n, k, seed, i)| generate(&GeneratorConfig::new(n, k, seed), i).unwrap())
}

/// `inst` with its tasks and faults renamed and listed in another order.
fn permuted(inst: &Instance, task_perm: &[usize], fault_perm: &[usize]) -> Instance {
    let d = inst.to_data();
    let n = d.tasks.len();
    // Position 0 is home; task i is position i + 1.
    let pos = |p: usize| if p == 0 { 0 } else { task_perm[p - 1] + 1 };
    let durations = (0..=n)
        .map(|a| (0..=n).map(|b| d.durations[pos(a)][pos(b)]).collect())
        .collect();
    let faults = fault_perm
        .iter()
        .map(|&k| {
            let (_, p, sig) = &d.faults[k];
            let s: String = task_perm
                .iter()
                .map(|&t| sig.as_bytes()[t] as char)
                .collect();
            (format!("fault-{k}-renamed"), *p, s)
        })
        .collect();
    let data = InstanceData {
        name: format!("{}-permuted", d.name),
        tasks: task_perm.iter().map(|t| format!("probe {t}")).collect(),
        faults,
        durations,
        extra: d.extra.clone(),
        ..InstanceData::default()
    };
    Instance::new(data, ValidateOptions::default()).unwrap().0
}

fn shuffled(len: usize, seed: u64) -> Vec<usize> {
    use rand::seq::SliceRandom;
    use rand::SeedableRng;
    let mut v: Vec<usize> = (0..len).collect();
    v.shuffle(&mut rand_chacha::ChaCha8Rng::seed_from_u64(seed));
    v
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 40, ..ProptestConfig::default() })]

    #[test]
    fn every_method_valid_and_ordered(inst in instance()) {
        let v: Vec<f64> = HEURISTICS.iter().map(|m| value(&inst, m)).collect();
        let (epc, ls, exact) = (v[0], v[1], v[6]);
        for (m, x) in HEURISTICS.iter().zip(&v) {
            prop_assert!(*x >= exact * (1.0 - 1e-9), "{} {} below exact {}", m, x, exact);
        }
        prop_assert!(ls <= epc * (1.0 + 1e-9), "ls {} > epc {}", ls, epc);
        {
            let brute = oracle::brute_force(&inst).unwrap().0;
            prop_assert!(close(exact, brute, 1e-9), "exact {} brute {}", exact, brute);
        }
    }

    #[test]
    fn renaming_and_permuting_keeps_optimal_values(inst in instance(), seed in 0u64..1000) {
        let tp = shuffled(inst.n_tasks(), seed);
        let fp = shuffled(inst.n_faults(), seed + 1);
        let other = permuted(&inst, &tp, &fp);
        for m in ["exact", "milp-sg"] {
            let (a, b) = (value(&inst, m), value(&other, m));
            prop_assert!(close(a, b, 1e-9), "{}: {} vs permuted {}", m, a, b);
        }
    }

    /// Scaling every duration by c scales the optimum by c. With c a power
    /// of two the scaling is exact in floating point, so every method makes
    /// the same choices and its value scales too; with other factors the
    /// rounding can break a heuristic's near-tie the other way (a 7x4 case
    /// this test found: ls-dup 6.8394 x 3 against 21.489), so there the
    /// heuristics' trees need only stay valid, no better than the optimum.
    #[test]
    fn scaling_durations_scales_every_value(
        inst in instance(),
        c in prop_oneof![Just(0.001), Just(0.5), Just(3.0), Just(1000.0), Just(0.25), Just(1024.0)],
    ) {
        let scaled = inst.scaled(c);
        let power_of_two = c.log2().fract() == 0.0;
        let values: Vec<(f64, f64)> =
            HEURISTICS.iter().map(|m| (value(&inst, m), value(&scaled, m))).collect();
        let optimum = values[6].1;
        for (m, &(a, b)) in HEURISTICS.iter().zip(&values) {
            if power_of_two || *m == "exact" {
                prop_assert!(close(a * c, b, 1e-9), "{}: {} * {} != {}", m, a, c, b);
            } else {
                prop_assert!(b >= optimum * (1.0 - 1e-9), "{}: {} below the optimum {}", m, b, optimum);
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    /// The scenario MILP, proven optimal, equals exact (N, K <= 5 so that
    /// HiGHS proves it within seconds).
    #[test]
    fn milp_optimal_equals_exact(n in 3usize..=5, k in 2usize..=5, seed in 0u64..100_000) {
        let inst = generate(&GeneratorConfig::new(n, k, seed), 1).unwrap();
        let exact = value(&inst, "exact");
        for m in ["milp", "milp-sg"] {
            let out = run(&inst, Method::parse(m).unwrap(), &RunOptions::default()).unwrap();
            prop_assert_eq!(out.status, Status::Optimal);
            let v = out.value.unwrap();
            prop_assert!(close(v, exact, 1e-6), "{}: {} vs exact {}", m, v, exact);
            prop_assert!(out.lower_bound.unwrap() <= exact * (1.0 + 1e-6));
        }
    }
}

/// Every method on one instance; the MILPs too when `milp`.
fn all_methods(inst: &Instance, milp: bool) -> Vec<(String, f64)> {
    let mut ms: Vec<&str> = HEURISTICS.to_vec();
    if milp {
        ms.extend(["milp", "milp-sg"]);
    }
    ms.iter().map(|m| (m.to_string(), value(inst, m))).collect()
}

fn check_consistent(inst: &Instance, milp: bool) {
    let vals = all_methods(inst, milp);
    let exact = vals.iter().find(|(m, _)| m == "exact").unwrap().1;
    let brute = oracle::brute_force(inst).unwrap().0;
    assert!(
        close(exact, brute, 1e-9),
        "{}: exact {exact} brute {brute}",
        inst.name()
    );
    for (m, v) in &vals {
        assert!(!v.is_nan(), "{m}: NaN");
        assert!(
            *v >= exact * (1.0 - 1e-6),
            "{}: {m} {v} below exact {exact}",
            inst.name()
        );
        if m.starts_with("milp") {
            assert!(
                close(*v, exact, 1e-6),
                "{}: {m} {v} vs exact {exact}",
                inst.name()
            );
        }
    }
}

fn edge_instance(name: &str, probs: &[f64], durations: Vec<Vec<f64>>) -> Instance {
    let sigs = ["00000", "10000", "01100", "00110", "11011", "11111"];
    let sigs: Vec<&str> = sigs[..probs.len()].to_vec();
    diagseq_core::instance::build::instance(name, &sigs, probs, durations).unwrap()
}

fn varied(n: usize, scale: f64) -> Vec<Vec<f64>> {
    diagseq_core::instance::build::patterned_durations(n, scale, scale)
}

#[test]
fn tiny_priors_down_to_1e_12() {
    let p = [1e-12, 0.5 - 1e-12, 0.2, 0.2, 1e-12, 0.1 - 1e-12];
    check_consistent(&edge_instance("tiny", &p, varied(5, 1.0)), true);
}

#[test]
fn zero_durations_give_zero() {
    let p = [0.3, 0.2, 0.2, 0.2, 0.1];
    let inst = edge_instance(
        "zero",
        &p,
        diagseq_core::instance::build::uniform_durations(5, 0.0),
    );
    for (m, v) in all_methods(&inst, true) {
        assert_eq!(v, 0.0, "{m}");
    }
    // Only some moves free.
    let mut d = varied(5, 1.0);
    d[0][2] = 0.0;
    d[2][3] = 0.0;
    d[3][0] = 0.0;
    check_consistent(&edge_instance("some-zero", &p, d), true);
}

#[test]
fn durations_up_to_1e9() {
    let p = [0.3, 0.2, 0.2, 0.2, 0.1];
    let inst = edge_instance("huge", &p, varied(5, 2e8));
    check_consistent(&inst, true);
    let small = edge_instance("unit", &p, varied(5, 1.0));
    let (a, b) = (value(&small, "exact"), value(&inst, "exact"));
    assert!(close(a * 2e8, b, 1e-9), "{a} * 2e8 vs {b}");
}

#[test]
fn many_exact_ties_are_broken_the_same_way_every_time() {
    // Equal priors, equal moves: a great many optimal trees.
    let p = [0.2; 5];
    let inst = edge_instance(
        "ties",
        &p,
        diagseq_core::instance::build::uniform_durations(5, 1.0),
    );
    check_consistent(&inst, true);
    for m in HEURISTICS {
        let run_once = || {
            let o = run(&inst, Method::parse(m).unwrap(), &RunOptions::default()).unwrap();
            let Some(tree) = o.tree else {
                return format!("{:?}", o.sequence);
            };
            diagseq_core::json::tree_file_to_string(
                &inst,
                m,
                o.value.unwrap(),
                &Default::default(),
                &tree,
            )
        };
        assert_eq!(run_once(), run_once(), "{m}: the same tree twice");
    }
}
