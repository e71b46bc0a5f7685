//! The exact solver against brute force, the Huffman case, its switches and
//! the heuristics.

use diagseq_core::generator::{generate, GeneratorConfig};
use diagseq_core::instance::build;
use diagseq_core::oracle::brute_force;
use diagseq_core::{evaluate, CheckError, Control, Instance, Status};
use diagseq_exact::{solve, ExactConfig, Switches};
use proptest::prelude::*;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::{Duration, Instant};

fn all_switch_combinations() -> Vec<Switches> {
    (0..1 << Switches::TOGGLES)
        .map(Switches::combination)
        .collect()
}

fn optimum(inst: &Instance, sw: Switches, ub: bool) -> f64 {
    let incumbent = ub.then(|| diagseq_search::ls(inst, Default::default()).tree.unwrap());
    let mut out = solve(
        inst,
        &ExactConfig {
            switches: sw,
            raise_after: sw.bound_raising.then_some(std::time::Duration::ZERO),
            incumbent,
            ..Default::default()
        },
    );
    assert_eq!(out.status, Status::Optimal);
    // The solver's own value (the DP's) against the evaluator's.
    out.verify(inst, 1e-9).unwrap();
    out.value.unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(80))]
    #[test]
    fn the_optimum_equals_brute_force_enumeration(n in 1usize..=6, k in 1usize..=6, seed in 0u64..10_000) {
        prop_assume!(k <= 1 << n);
        let inst = generate(&GeneratorConfig::new(n, k, seed), 1).unwrap();
        let (bf, _) = brute_force(&inst).unwrap();
        let v = optimum(&inst, Switches::default(), seed % 2 == 0);
        prop_assert!((v - bf).abs() <= 1e-9 * bf.max(1.0), "exact {v} vs brute force {bf}");
    }

    #[test]
    fn exact_is_at_most_local_search_which_is_at_most_epc(n in 3usize..=12, k in 3usize..=16, seed in 0u64..10_000) {
        prop_assume!(k <= 1 << n);
        let inst = generate(&GeneratorConfig::new(n, k, seed), 1).unwrap();
        let ex = optimum(&inst, Switches::default(), false);
        let ls = diagseq_search::ls(&inst, Default::default()).value.unwrap();
        let epc = diagseq_search::epc(&inst).value.unwrap();
        prop_assert!(ex <= ls + 1e-9 * ls && ls <= epc + 1e-9 * epc, "{ex} {ls} {epc}");
    }
}

#[test]
fn turning_any_switch_off_never_changes_the_optimum() {
    for (n, k, seed) in [(5, 5, 1), (6, 6, 2), (6, 8, 3), (4, 7, 4)] {
        let inst = generate(&GeneratorConfig::new(n, k, seed), 1).unwrap();
        let reference = optimum(&inst, Switches::default(), false);
        for sw in all_switch_combinations() {
            let v = optimum(&inst, sw, sw.incumbent);
            assert!(
                (v - reference).abs() <= 1e-9 * reference,
                "{sw:?}: {v} vs {reference}"
            );
        }
    }
    // Larger: every switch but the cache (exhaustive recursion is too slow).
    let inst = generate(&GeneratorConfig::new(12, 14, 5), 1).unwrap();
    let reference = optimum(&inst, Switches::default(), false);
    for sw in all_switch_combinations().into_iter().filter(|s| s.cache) {
        let v = optimum(&inst, sw, true);
        assert!((v - reference).abs() <= 1e-9 * reference, "{sw:?}");
    }
    // Sparse signatures, where the similarity bound runs (it is gated to
    // them: SIMILARITY_MAX_SPLIT).
    let mut cfg = GeneratorConfig::new(12, 14, 6);
    cfg.fail_density = 0.1;
    let inst = generate(&cfg, 1).unwrap();
    let reference = optimum(&inst, Switches::default(), false);
    for sw in all_switch_combinations().into_iter().filter(|s| s.cache) {
        let v = optimum(&inst, sw, true);
        assert!((v - reference).abs() <= 1e-9 * reference, "{sw:?}");
    }
}

/// The similarity bound acts on sparse signatures and is skipped on dense
/// ones, where its lookups cost more than they save.
#[test]
fn similarity_runs_on_sparse_signatures_only() {
    let raises = |density: f64| {
        let mut cfg = GeneratorConfig::new(20, 30, 1);
        cfg.fail_density = density;
        let inst = generate(&cfg, 1).unwrap();
        let out = solve(&inst, &ExactConfig::default());
        assert_eq!(out.status, Status::Optimal);
        out.stats["similarity_raises"]
    };
    assert!(raises(0.1) > 0.0, "no raise at density 0.1");
    assert!(raises(0.2) > 0.0, "no raise at density 0.2");
    assert_eq!(raises(0.3), 0.0, "similarity ran at density 0.3");
}

/// The proven optimum under `switches` and the statistic `stat`.
fn proven(inst: &Instance, switches: Switches, stat: &str) -> (f64, f64) {
    let out = solve(
        inst,
        &ExactConfig {
            switches,
            ..Default::default()
        },
    );
    assert_eq!(out.status, Status::Optimal);
    (out.value.unwrap(), out.stats[stat])
}

/// The walk bound's Kraft relaxation runs on dense signatures without
/// poses (it raises bounds there and the optimum stays) and is skipped on
/// sparse ones and with poses, where it cost more than it pruned.
#[test]
fn the_kraft_relaxation_runs_on_dense_signatures_without_poses_only() {
    let run = |density: f64, poses: usize, kraft_bound: bool| {
        let mut cfg = GeneratorConfig::new(20, 30, 1);
        cfg.fail_density = density;
        if poses > 1 {
            cfg.pose_model = Some(diagseq_core::generator::extend::PoseModel::new(poses));
        }
        let user = generate(&cfg, 1).unwrap();
        let inst = if poses > 1 {
            user.compile_poses().unwrap().0
        } else {
            user
        };
        let switches = Switches {
            kraft_bound,
            ..Default::default()
        };
        proven(&inst, switches, "kraft_raises")
    };
    let (on, raises) = run(0.3, 1, true);
    let (off, none) = run(0.3, 1, false);
    assert!(raises > 0.0, "no Kraft raise at density 0.3");
    assert_eq!(none, 0.0);
    assert!((on - off).abs() <= 1e-9 * off, "{on} vs {off}");
    assert_eq!(run(0.1, 1, true).1, 0.0, "it ran at density 0.1");
    assert_eq!(run(0.3, 3, true).1, 0.0, "it ran with poses");
}

/// The information bound acts on sparse signatures (it raises candidates;
/// the optimum stays) and is skipped on dense ones.
#[test]
fn the_information_bound_runs_on_sparse_signatures_only() {
    let run = |density: f64, info_bound: bool| {
        let mut cfg = GeneratorConfig::new(20, 30, 1);
        cfg.fail_density = density;
        let inst = generate(&cfg, 1).unwrap();
        let switches = Switches {
            info_bound,
            ..Default::default()
        };
        proven(&inst, switches, "info_raises")
    };
    for density in [0.1, 0.2] {
        let (v, raises) = run(density, true);
        let (v0, _) = run(density, false);
        assert!(
            (v - v0).abs() <= 1e-9 * v0,
            "density {density}: {v} vs {v0}"
        );
        assert!(raises > 0.0, "no raise at density {density}");
    }
    assert_eq!(
        run(0.3, true).1,
        0.0,
        "the information bound ran at density 0.3"
    );
}

/// Every bipartition of the faults is a task and every move costs c: the
/// optimum is c * (expected Huffman code length + 1).
#[test]
fn with_every_bipartition_a_task_the_optimum_is_the_huffman_bound() {
    for (k, probs) in [
        (4, vec![0.4, 0.3, 0.2, 0.1]),
        (5, vec![0.35, 0.25, 0.2, 0.15, 0.05]),
        (6, vec![0.3, 0.2, 0.2, 0.1, 0.1, 0.1]),
    ] {
        // Tasks: all bipartitions {S, complement} with fault 0 passing.
        let n = (1usize << (k - 1)) - 1;
        let sigs: Vec<String> = (0..k)
            .map(|f| {
                (1..=n)
                    .map(|m| {
                        if f > 0 && (m >> (f - 1)) & 1 == 1 {
                            '1'
                        } else {
                            '0'
                        }
                    })
                    .collect()
            })
            .collect();
        let sig_refs: Vec<&str> = sigs.iter().map(String::as_str).collect();
        let c = 1.5;
        let inst =
            build::instance("huff", &sig_refs, &probs, build::uniform_durations(n, c)).unwrap();
        let mut q = probs.clone();
        let mut huffman = 0.0;
        while q.len() > 1 {
            q.sort_by(|a, b| b.total_cmp(a));
            let (a, b) = (q.pop().unwrap(), q.pop().unwrap());
            huffman += a + b;
            q.push(a + b);
        }
        let v = optimum(&inst, Switches::default(), false);
        let expected = c * (huffman + 1.0);
        assert!((v - expected).abs() < 1e-9, "K={k}: {v} vs {expected}");
    }
}

#[test]
fn a_time_limited_run_returns_a_valid_tree_and_a_bound_within_the_limit() {
    let inst = generate(&GeneratorConfig::new(50, 100, 9), 1).unwrap();
    let limit = Duration::from_millis(300);
    let t = Instant::now();
    let mut out = solve(&inst, &ExactConfig::with_time_limit(limit));
    let wall = t.elapsed();
    // Stated slack: 0.5 s (building the tree and one state's expansion).
    assert!(wall < limit + Duration::from_millis(500), "{wall:?}");
    if out.status != Status::Optimal {
        assert_eq!(out.status, Status::TimeLimit);
    }
    out.verify(&inst, 1e-9).unwrap();
    let e = evaluate(&inst, out.tree.as_ref().unwrap()).unwrap();
    assert!(out.lower_bound.unwrap() <= e.expected_duration + 1e-9);
    assert!(out.lower_bound.unwrap() > 0.0);
}

#[test]
fn a_memory_limited_run_stops_with_status_memory_limit() {
    let inst = generate(&GeneratorConfig::new(30, 60, 9), 1).unwrap();
    let mut out = solve(
        &inst,
        &ExactConfig {
            memory_limit_bytes: Some(64 * 1024),
            ..Default::default()
        },
    );
    assert_eq!(out.status, Status::MemoryLimit);
    out.verify(&inst, 1e-9).unwrap();
    assert!(out.lower_bound.unwrap() <= out.value.unwrap());
}

/// Wide fault sets: K beyond 128 (two to sixteen words per set) against
/// brute force at 8 tasks, and every bitset width the solver dispatches to.
#[test]
fn wide_fault_sets_beyond_128_faults_are_solved_exactly() {
    for (k, seed) in [(130, 1), (200, 2), (256, 3)] {
        let inst = generate(&GeneratorConfig::new(8, k, seed), 1).unwrap();
        let v = optimum(&inst, Switches::default(), true);
        let (brute, _) = brute_force(&inst).unwrap();
        assert!(
            (v - brute).abs() <= 1e-9 * brute,
            "K = {k}: exact {v}, brute force {brute}"
        );
    }
    // 3-4, 5-8 and 9-16 words.
    for k in [300, 600, 1000] {
        let inst = generate(&GeneratorConfig::new(10, k, 5), 1).unwrap();
        let v = optimum(&inst, Switches::default(), true);
        let ls = diagseq_search::ls(&inst, Default::default()).value.unwrap();
        assert!(v <= ls * (1.0 + 1e-9), "K = {k}: exact {v} > ls {ls}");
    }
}

/// A bug in rebuilding the tree would be caught: swap the solver's tree for
/// another (the EPC tree, dearer here) and verify must fail.
#[test]
fn verify_rejects_a_tree_that_is_not_the_one_the_solver_priced() {
    let inst = generate(&GeneratorConfig::new(12, 20, 3), 1).unwrap();
    let mut out = solve(&inst, &ExactConfig::default());
    let epc = diagseq_search::epc(&inst);
    let wrong = epc.tree.unwrap();
    assert!(epc.value.unwrap() > out.value.unwrap() * (1.0 + 1e-6));
    out.tree = Some(wrong);
    match out.verify(&inst, 1e-9) {
        Err(CheckError::ValueMismatch { .. }) => {}
        other => panic!("expected a value mismatch, got {other:?}"),
    }
}

#[test]
fn a_set_interrupt_flag_stops_the_search_with_status_interrupted() {
    let inst = generate(&GeneratorConfig::new(60, 120, 9), 1).unwrap();
    let flag = Arc::new(AtomicBool::new(true));
    let incumbent = diagseq_search::epc(&inst).tree;
    let t = Instant::now();
    let mut out = solve(
        &inst,
        &ExactConfig {
            control: Control {
                interrupt: Some(flag),
                ..Default::default()
            },
            incumbent,
            ..Default::default()
        },
    );
    assert!(t.elapsed() < Duration::from_secs(2), "{:?}", t.elapsed());
    assert_eq!(out.status, Status::Interrupted);
    out.verify(&inst, 1e-9).unwrap();
    assert!(out.lower_bound.unwrap() <= out.value.unwrap());
}

#[test]
fn progress_is_reported_about_every_second_with_a_bound_below_the_incumbent() {
    let inst = generate(&GeneratorConfig::new(60, 120, 9), 1).unwrap();
    let seen = Arc::new(std::sync::Mutex::new(Vec::new()));
    let sink = seen.clone();
    let mut cfg = ExactConfig::with_time_limit(Duration::from_millis(2500));
    cfg.incumbent = diagseq_search::epc(&inst).tree;
    cfg.control.progress = Some(Arc::new(move |p: &diagseq_core::Progress| {
        sink.lock().unwrap().push(p.clone())
    }));
    let out = solve(&inst, &cfg);
    let seen = seen.lock().unwrap();
    if out.status == Status::Optimal && seen.is_empty() {
        return; // solved within the first second: nothing to report
    }
    assert!((1..=3).contains(&seen.len()), "{} reports", seen.len());
    for p in seen.iter() {
        let (v, lb) = (p.incumbent.unwrap(), p.bound.unwrap());
        assert!(lb <= v && p.states.unwrap() > 0, "{p:?}");
    }
}

/// An instance wider than the solver's sets is answered with status Error
/// and no tree, on one thread or two, never a panic.
#[test]
fn an_instance_past_the_widest_sets_is_an_error_not_a_panic() {
    let inst = generate(
        &GeneratorConfig::new(13, diagseq_exact::MAX_FAULTS + 1, 1),
        1,
    )
    .unwrap();
    for threads in [1, 2] {
        let cfg = ExactConfig {
            threads,
            ..ExactConfig::default()
        };
        let out = solve(&inst, &cfg);
        assert_eq!(out.status, Status::Error, "threads {threads}");
        assert!(out.tree.is_none() && out.value.is_none());
    }
}
