//! The uncertain exact solver (SPEC 7.5) against brute force, with every
//! switch combination; the deterministic limit of SPEC 7.6; its limits.

use diagseq_core::generator::{generate, GeneratorConfig};
use diagseq_core::uncertain::brute::brute_force;
use diagseq_core::uncertain::generate::{make_uncertain, UncertainGenerator};
use diagseq_core::{Instance, Status};
use diagseq_exact::{solve, solve_uncertain, ExactConfig, Switches};
use proptest::prelude::*;
use std::time::Duration;

fn uncertain(n: usize, k: usize, seed: u64, g: UncertainGenerator) -> Instance {
    let inst = generate(&GeneratorConfig::new(n, k, seed), 1).unwrap();
    make_uncertain(&inst, &g, seed, 1).unwrap()
}

fn noisy(dont_care: f64, fa: f64, md: f64, c: f64) -> UncertainGenerator {
    UncertainGenerator {
        dont_care,
        false_alarm: fa,
        missed_detection: md,
        misdiagnosis_cost: c,
    }
}

/// The deterministic search's first six switches (incumbent .. terminal);
/// the uncertain solver reads no others.
fn all_switch_combinations() -> Vec<Switches> {
    (0..64).map(Switches::combination).collect()
}

/// The optimum under `sw`, checked by the evaluator (tree valid, the
/// solver's value equal to the evaluator's objective).
fn optimum(inst: &Instance, sw: Switches) -> f64 {
    let cfg = ExactConfig {
        switches: sw,
        ..Default::default()
    };
    let mut out = solve_uncertain(inst, &cfg);
    assert_eq!(out.status, Status::Optimal);
    out.verify(inst, 1e-9).unwrap();
    let (v, lb) = (out.value.unwrap(), out.lower_bound.unwrap());
    assert!(
        (v - lb).abs() <= 1e-9 * v.max(1.0),
        "bound {lb} vs value {v}"
    );
    out.value.unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, max_global_rejects: 20000, ..ProptestConfig::default() })]
    #[test]
    fn the_uncertain_optimum_equals_brute_force_enumeration(
        n in 1usize..=4, k in 2usize..=5, seed in 0u64..10_000,
        dc in 0.0f64..0.6, fa in prop_oneof![Just(0.0), 0.0f64..0.3],
        md in prop_oneof![Just(0.0), 0.0f64..0.3], c in 0.0f64..60.0,
    ) {
        prop_assume!(k <= 1 << n);
        let inst = uncertain(n, k, seed, noisy(dc, fa, md, c));
        let (bf, tree) = brute_force(&inst).unwrap();
        let e = diagseq_core::evaluate(&inst, &tree).unwrap();
        prop_assert!((e.objective() - bf).abs() <= 1e-9 * bf.max(1.0));
        let sw = all_switch_combinations()[(seed % 64) as usize];
        let v = optimum(&inst, sw);
        prop_assert!((v - bf).abs() <= 1e-9 * bf.max(1.0), "exact {v} vs brute force {bf}");
    }
}

#[test]
fn without_the_triangle_inequality_the_optimum_still_equals_brute_force() {
    for seed in 0..30u64 {
        let inst = uncertain(4, 5, seed, noisy(0.3, 0.1, 0.1, 30.0));
        // Returns home from T1 and T2 cost five times more: a detour
        // through another task can be a shortcut home.
        let mut data = inst.to_data();
        // to_data writes the likelier reading; the file's signatures (with
        // their x) are kept in the uncertain model.
        let sigs = inst.uncertain().unwrap().signatures.clone();
        for (f, s) in data.faults.iter_mut().zip(sigs) {
            f.2 = s;
        }
        for row in 1..=2 {
            data.durations[row][0] *= 5.0;
        }
        let (inst, _) = Instance::new(data, Default::default()).unwrap();
        assert!(!inst.triangle_violations().is_empty());
        let (bf, _) = brute_force(&inst).unwrap();
        for sw in [
            Switches::default(),
            all_switch_combinations()[(seed % 64) as usize],
        ] {
            let v = optimum(&inst, sw);
            assert!(
                (v - bf).abs() <= 1e-9 * bf.max(1.0),
                "seed {seed}: exact {v} vs brute force {bf}"
            );
        }
    }
}

#[test]
fn every_switch_combination_gives_the_same_optimum() {
    for seed in 0..4 {
        let inst = uncertain(6, 8, seed, noisy(0.25, 0.05, 0.05, 40.0));
        let want = optimum(&inst, Switches::default());
        for sw in all_switch_combinations() {
            let v = optimum(&inst, sw);
            assert!((v - want).abs() <= 1e-9 * want, "{sw:?}: {v} vs {want}");
        }
    }
}

#[test]
fn with_certain_outcomes_and_a_high_cost_the_optimum_is_the_deterministic_one() {
    for (n, k, seed) in [(5, 6, 1), (7, 9, 2), (8, 12, 3)] {
        let det = generate(&GeneratorConfig::new(n, k, seed), 1).unwrap();
        let full = diagseq_core::tree::full_sequence_duration(&det, &(0..n).collect::<Vec<_>>());
        let pmin = det
            .probabilities()
            .iter()
            .cloned()
            .fold(f64::INFINITY, f64::min);
        // c * min p above the (any order) full sequence's value.
        let c = 2.0 * full / pmin;
        let inst = make_uncertain(&det, &noisy(0.0, 0.0, 0.0, c), seed, 1).unwrap();
        assert!(inst.uncertain().is_some());
        let mut d = solve(&det, &ExactConfig::default());
        d.verify(&det, 1e-9).unwrap();
        let u = optimum(&inst, Switches::default());
        let dv = d.value.unwrap();
        assert!(
            (u - dv).abs() <= 1e-9 * dv,
            "uncertain {u} vs deterministic {dv}"
        );
    }
}

#[test]
fn a_time_limit_returns_a_valid_tree_and_bound() {
    let inst = uncertain(20, 30, 5, noisy(0.3, 0.05, 0.05, 200.0));
    let cfg = ExactConfig::with_time_limit(Duration::from_millis(50));
    let mut out = solve_uncertain(&inst, &cfg);
    assert_eq!(out.status, Status::TimeLimit);
    out.verify(&inst, 1e-9).unwrap();
    assert!(out.lower_bound.unwrap() <= out.value.unwrap());
    assert!(out.time_s < 1.0, "{}", out.time_s);
}

#[test]
fn a_memory_limit_stops_with_a_valid_tree_and_bound() {
    let inst = uncertain(20, 30, 6, noisy(0.3, 0.05, 0.05, 200.0));
    let cfg = ExactConfig {
        memory_limit_bytes: Some(1 << 20),
        ..Default::default()
    };
    let mut out = solve_uncertain(&inst, &cfg);
    assert_eq!(out.status, Status::MemoryLimit);
    out.verify(&inst, 1e-9).unwrap();
    assert!(out.stats["store_bytes"] <= (1 << 20) as f64);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(40))]
    #[test]
    fn the_heuristics_and_baselines_are_valid_and_never_below_the_optimum(
        n in 2usize..=8, k in 2usize..=10, seed in 0u64..10_000,
        dc in 0.0f64..0.4, fa in prop_oneof![Just(0.0), 0.0f64..0.1], c in 1.0f64..200.0,
    ) {
        prop_assume!(k <= 1 << n);
        let inst = uncertain(n, k, seed, noisy(dc, fa, fa / 2.0, c));
        let opt = optimum(&inst, Switches::default());
        let tol = 1e-9 * opt.max(1.0);
        let mut epc = diagseq_search::epc_uncertain(&inst);
        epc.verify(&inst, 1e-9).unwrap();
        let mut ls = diagseq_search::ls_uncertain(&inst, Default::default(), None);
        ls.verify(&inst, 1e-9).unwrap();
        let mut stop = diagseq_search::fixed_stop_uncertain(&inst);
        stop.verify(&inst, 1e-9).unwrap();
        let mut full = diagseq_search::fixed_full_uncertain(&inst);
        full.verify(&inst, 1e-9).unwrap();
        let (e, l) = (epc.value.unwrap(), ls.value.unwrap());
        prop_assert!(l <= e + tol, "ls {l} above its start epc {e}");
        prop_assert!(opt <= l + tol, "ls {l} below the optimum {opt}");
        prop_assert!(opt <= stop.value.unwrap() + tol);
        prop_assert!(opt <= full.value.unwrap() + tol);
    }
}

#[test]
fn the_heuristics_are_deterministic() {
    let inst = uncertain(12, 20, 9, noisy(0.2, 0.02, 0.02, 100.0));
    let a = diagseq_search::ls_uncertain(&inst, Default::default(), None);
    let b = diagseq_search::ls_uncertain(&inst, Default::default(), None);
    assert_eq!(a.tree, b.tree);
    assert_eq!(a.value, b.value);
    let inst = uncertain(10, 14, 9, noisy(0.2, 0.0, 0.0, 100.0));
    let x = solve_uncertain(&inst, &ExactConfig::default());
    let y = solve_uncertain(&inst, &ExactConfig::default());
    assert_eq!(x.tree, y.tree);
}

/// A case proptest found (CI, 2026-12-25): on a tie, a sum of a cost and
/// a child's bound fell an ulp below the budget and passed for an exact
/// value; the solver reported the optimum, 17.915, with a tree the
/// evaluator prices at 24.278 (a subtree left out).
#[test]
fn regression_n2_k4_seed8146() {
    let inst = uncertain(
        2,
        4,
        8146,
        noisy(
            0.21632043917020818,
            0.17772945604628096,
            0.007335776316193354,
            50.848463167151486,
        ),
    );
    let (bf, _) = brute_force(&inst).unwrap();
    for sw in all_switch_combinations() {
        let v = optimum(&inst, sw);
        assert!(
            (v - bf).abs() <= 1e-9 * bf.max(1.0),
            "{sw:?}: exact {v} vs brute force {bf}"
        );
    }
}
