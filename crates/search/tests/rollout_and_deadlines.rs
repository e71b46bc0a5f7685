//! The rollout method against EPC and the brute-force optimum, its
//! determinism, and every heuristic's deadline.

use diagseq_core::generator::{generate, GeneratorConfig};
use diagseq_core::oracle::brute_force;
use diagseq_core::{Outcome, Status};
use diagseq_search::{
    epc, epc_until, ls, ls_until, rollout, rollout_until, Operators, RolloutConfig,
};
use proptest::prelude::*;
use std::time::{Duration, Instant};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(60))]
    #[test]
    fn rollout_is_never_worse_than_epc_or_ls_and_never_below_the_optimum(
        n in 2usize..=6, k in 2usize..=6, seed in 0u64..1000, leaf in 1usize..=4,
        cands in 0usize..=3, regen in 0usize..=3
    ) {
        prop_assume!(k <= 1 << n);
        let inst = generate(&GeneratorConfig::new(n, k, seed), 1).unwrap();
        let (opt, _) = brute_force(&inst).unwrap();
        // cands, regen = 0: every splitting task looked ahead, regenerated;
        // 1 to 3: the best by EPC.
        let cfg = RolloutConfig { leaf_size: leaf, cands, regen, ..RolloutConfig::default() };
        let mut out = rollout(&inst, cfg);
        out.verify(&inst, 1e-9).unwrap();
        let v = out.value.unwrap();
        prop_assert!(v >= opt - 1e-9 * opt.max(1.0), "{v} < optimum {opt}");
        prop_assert!(v <= epc(&inst).value.unwrap() + 1e-12, "worse than EPC");
        prop_assert!(v <= ls(&inst, Operators::default()).value.unwrap() + 1e-12, "worse than LS");
        prop_assert_eq!(out.status, Status::Heuristic);
    }
}

#[test]
fn rollout_solves_small_instances_exactly_when_every_subtree_is_small() {
    // leaf = K: the base heuristic is the exact dynamic program.
    for seed in 0..20 {
        let inst = generate(&GeneratorConfig::new(6, 6, seed), 1).unwrap();
        let (opt, _) = brute_force(&inst).unwrap();
        let cfg = RolloutConfig {
            leaf_size: 6,
            ..RolloutConfig::default()
        };
        let v = rollout(&inst, cfg).value.unwrap();
        assert!((v - opt).abs() <= 1e-9 * opt, "seed {seed}: {v} vs {opt}");
    }
}

#[test]
fn the_best_settings_are_the_defaults_up_to_the_work_bound_and_light_above() {
    use diagseq_search::rollout::{settings_for, LIGHT_ABOVE};
    let small = generate(&GeneratorConfig::new(20, 40, 6), 1).unwrap();
    let a = rollout(&small, RolloutConfig::best());
    let b = rollout(&small, RolloutConfig::default());
    assert_eq!(a.tree, b.tree);
    // 120 faults, 60 tasks: 0.86 M units, the defaults (light before).
    let mid = generate(&GeneratorConfig::new(60, 120, 6), 1).unwrap();
    assert_eq!(
        settings_for(&mid, RolloutConfig::best()),
        RolloutConfig::best()
    );
    // 600 faults, 300 tasks: 108 M units, light; the plain defaults stay.
    let big = generate(&GeneratorConfig::new(300, 600, 6), 1).unwrap();
    let units = (big.n_faults() * big.n_faults() * big.n_tasks()) as u64;
    assert!(units > LIGHT_ABOVE, "{units}");
    assert_eq!(
        settings_for(&big, RolloutConfig::best()),
        RolloutConfig::light()
    );
    assert_eq!(
        settings_for(&big, RolloutConfig::default()),
        RolloutConfig::default()
    );
    let a = rollout(&mid, RolloutConfig::best());
    assert!(a.value.unwrap() <= ls(&mid, Operators::default()).value.unwrap());
}

#[test]
fn kicks_never_make_the_tree_worse_and_improve_some() {
    // The same start, with and without kicks: the kicks keep only
    // improvements, and on some of these instances they find one.
    let mut improved = 0;
    for seed in 0..8 {
        let inst = generate(&GeneratorConfig::new(20, 40, seed), 1).unwrap();
        let with = rollout(&inst, RolloutConfig::default()).value.unwrap();
        let cfg = RolloutConfig {
            kicks: 0,
            ..RolloutConfig::default()
        };
        let without = rollout(&inst, cfg).value.unwrap();
        assert!(with <= without, "seed {seed}: {with} > {without}");
        improved += usize::from(with < without * (1.0 - 1e-12));
    }
    assert!(improved >= 1, "no kick improved any of 8 instances");
}

#[test]
fn rollout_is_deterministic() {
    let inst = generate(&GeneratorConfig::new(25, 40, 3), 2).unwrap();
    let a = rollout(&inst, RolloutConfig::default());
    let b = rollout(&inst, RolloutConfig::default());
    assert_eq!(a.tree.unwrap().canonical(), b.tree.unwrap().canonical());
    assert_eq!(a.value.unwrap().to_bits(), b.value.unwrap().to_bits());
}

fn check_stopped(
    mut out: Outcome,
    inst: &diagseq_core::Instance,
    started: Instant,
    limit: Duration,
) {
    assert_eq!(out.status, Status::TimeLimit, "{}", out.method);
    out.verify(inst, 1e-9).unwrap();
    // A valid tree, well within the limit plus the time to finish a tree.
    assert!(
        started.elapsed() < limit + Duration::from_secs(2),
        "{}",
        out.method
    );
}

#[test]
fn every_heuristic_returns_a_valid_tree_with_status_time_limit_at_its_deadline() {
    let inst = generate(&GeneratorConfig::new(150, 300, 1), 1).unwrap();
    let limit = Duration::from_millis(30);
    // EPC takes a few ms here: only a passed deadline stops it.
    let t = Instant::now();
    check_stopped(epc_until(&inst, Some(t)), &inst, t, Duration::ZERO);
    let t = Instant::now();
    check_stopped(
        ls_until(&inst, Operators::default(), Some(t + limit)),
        &inst,
        t,
        limit,
    );
    let t = Instant::now();
    check_stopped(
        rollout_until(&inst, RolloutConfig::default(), Some(t + limit)),
        &inst,
        t,
        limit,
    );
    // An already-passed deadline still gives a valid tree.
    let t = Instant::now();
    check_stopped(
        ls_until(&inst, Operators::default(), Some(t)),
        &inst,
        t,
        Duration::ZERO,
    );
}

/// Thousands of faults: each root task's rollout is a whole base-heuristic
/// tree, so past the deadline no more root tasks are rolled out (at
/// 60x20000 `best` under a 0.5 s limit took 6.2 s before; its light
/// settings apply at this size).
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "a timing test of the release build (scripts/test.sh runs --release)"
)]
fn rollout_keeps_its_deadline_on_twenty_thousand_faults() {
    let inst = generate(&GeneratorConfig::new(60, 20_000, 1), 1).unwrap();
    let limit = Duration::from_millis(500);
    let t = Instant::now();
    let out = rollout_until(&inst, RolloutConfig::best(), Some(t + limit));
    let took = t.elapsed();
    assert!(took < limit * 3, "a limit of {limit:?} took {took:?}");
    assert_eq!(out.status, Status::TimeLimit);
    let mut out = out;
    out.verify(&inst, 1e-9).unwrap();
}

#[test]
fn without_a_deadline_ls_until_is_ls() {
    let inst = generate(&GeneratorConfig::new(20, 30, 4), 1).unwrap();
    let a = ls(&inst, Operators::default());
    let b = ls_until(&inst, Operators::default(), None);
    assert_eq!(a.tree, b.tree);
    assert_eq!(a.status, Status::LocalOptimum);
    assert_eq!(b.status, Status::LocalOptimum);
}

#[test]
fn rollout_parameters_are_parsed_and_bad_ones_named() {
    let c = RolloutConfig::parse("leaf=4,starts=2,deep").unwrap();
    assert_eq!((c.leaf_size, c.starts, c.deep), (4, 2, usize::MAX));
    assert_eq!(RolloutConfig::parse("deep=12").unwrap().deep, 12);
    assert_eq!(RolloutConfig::parse("cands=8").unwrap().cands, 8);
    assert_eq!(RolloutConfig::parse("regen=0").unwrap().regen, 0);
    let c = RolloutConfig::parse("heavy=3,alts=2,kicks=5").unwrap();
    assert_eq!((c.heavy, c.alts, c.kicks), (3, 2, 5));
    assert!(RolloutConfig::parse("heavy=0")
        .unwrap_err()
        .contains("heavy"));
    let e = RolloutConfig::parse("cands=-1").unwrap_err();
    assert!(e.contains("cands") && e.contains("\"-1\""), "{e}");
    assert_eq!(RolloutConfig::parse("").unwrap(), RolloutConfig::default());
    let e = RolloutConfig::parse("leaf=40").unwrap_err();
    assert!(e.contains("leaf") && e.contains("\"40\""), "{e}");
    assert!(RolloutConfig::parse("width=3")
        .unwrap_err()
        .contains("width=3"));
}

#[test]
fn an_interrupt_stops_local_search_with_a_valid_tree_and_status_interrupted() {
    use diagseq_search::{ls_stopped, Stop};
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::Arc;
    // LS takes well over a second here; the flag is set after 50 ms.
    let inst = generate(&GeneratorConfig::new(150, 300, 2), 1).unwrap();
    let flag = Arc::new(AtomicBool::new(false));
    let setter = {
        let flag = flag.clone();
        std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(50));
            flag.store(true, Ordering::Relaxed);
        })
    };
    let t = Instant::now();
    let stop = Stop {
        deadline: None,
        interrupt: Some(flag),
    };
    let mut out = ls_stopped(&inst, Operators::default(), stop);
    setter.join().unwrap();
    assert_eq!(out.status, Status::Interrupted);
    out.verify(&inst, 1e-9).unwrap();
    assert!(t.elapsed() < Duration::from_secs(2));
    // The best tree so far: never worse than EPC's, short of the optimum.
    assert!(out.value.unwrap() <= epc(&inst).value.unwrap() + 1e-9);
    let full = ls(&inst, Operators::default());
    assert!(out.stats["iterations"] < full.stats["iterations"]);
}
