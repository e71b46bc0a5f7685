//! The anytime bound: the bounds are admissible (never above the brute-force
//! optimum, sparse and dense signatures, every bound switch), and the trace
//! of the bound raising never decreases and ends at the optimum.

use diagseq_core::generator::{generate, GeneratorConfig};
use diagseq_core::oracle::brute_force;
use diagseq_core::Status;
use diagseq_exact::{solve, solve_traced, ExactConfig, Switches};
use std::time::Duration;

/// Raising from the first expansion, no incumbent: the trace's first point
/// is the root's static bound, the later ones each root search's proof.
fn raising(sw: Switches) -> ExactConfig {
    ExactConfig {
        switches: Switches {
            incumbent: false,
            bound_raising: true,
            ..sw
        },
        raise_after: Some(Duration::ZERO),
        ..Default::default()
    }
}

#[test]
fn every_bound_is_at_most_the_brute_force_optimum_on_thousands_of_instances() {
    let mut checked = 0;
    for density in [0.1, 0.3, 0.5] {
        for seed in 0..700u64 {
            let n = 3 + (seed % 4) as usize;
            let k = 3 + (seed / 4 % 6) as usize;
            if k > 1 << n {
                continue;
            }
            let mut g = GeneratorConfig::new(n, k, seed);
            g.fail_density = density;
            let inst = generate(&g, 1).unwrap();
            let (bf, _) = brute_force(&inst).unwrap();
            for cover in [false, true] {
                let sw = Switches {
                    cover_bound: cover,
                    ..Default::default()
                };
                let (out, trace) = solve_traced(&inst, &raising(sw));
                assert_eq!(out.status, Status::Optimal);
                let v = out.value.unwrap();
                assert!((v - bf).abs() <= 1e-9 * bf.max(1.0), "{v} vs {bf}");
                for t in &trace {
                    assert!(
                        t.bound <= bf * (1.0 + 1e-9),
                        "n {n} k {k} seed {seed} density {density} cover {cover}: bound {} above the optimum {bf}",
                        t.bound
                    );
                }
            }
            checked += 1;
        }
    }
    assert!(checked > 1500, "{checked} instances");
}

/// Sets of 9 to 24 faults: the depth terms for 2^3 and 2^4 leaves count
/// (a bound that used the mass beyond the 4 largest priors for every depth
/// would be above the optimum here).
#[test]
fn the_depth_terms_are_admissible_on_sets_beyond_eight_faults() {
    for seed in 0..300u64 {
        let n = 5 + (seed % 2) as usize;
        let k = 9 + (seed / 2 % 16) as usize;
        if k > 1 << n {
            continue;
        }
        let mut g = GeneratorConfig::new(n, k, seed);
        g.fail_density = [0.1, 0.3, 0.5][(seed % 3) as usize];
        g.alpha = [0.3, 1.0, 5.0][(seed / 3 % 3) as usize];
        let inst = generate(&g, 1).unwrap();
        let (bf, _) = brute_force(&inst).unwrap();
        for split in [false, true] {
            let sw = Switches {
                split_bound: split,
                ..Default::default()
            };
            let (out, trace) = solve_traced(&inst, &raising(sw));
            let v = out.value.unwrap();
            assert!((v - bf).abs() <= 1e-9 * bf, "seed {seed}: {v} vs {bf}");
            assert!(
                trace[0].bound <= bf * (1.0 + 1e-9),
                "seed {seed} split {split}: root bound {} above the optimum {bf}",
                trace[0].bound
            );
        }
    }
}

#[test]
fn the_raised_bound_never_decreases_and_ends_at_the_optimum() {
    for (n, k, seed, density) in [(20, 40, 1, 0.1), (25, 40, 2, 0.3), (16, 30, 3, 0.2)] {
        let mut g = GeneratorConfig::new(n, k, seed);
        g.fail_density = density;
        let inst = generate(&g, 1).unwrap();
        let plain = solve(&inst, &ExactConfig::default()).value.unwrap();
        for cover in [false, true] {
            let sw = Switches {
                cover_bound: cover,
                ..Default::default()
            };
            let (mut out, trace) = solve_traced(&inst, &raising(sw));
            assert_eq!(out.status, Status::Optimal);
            out.verify(&inst, 1e-9).unwrap();
            let v = out.value.unwrap();
            assert!((v - plain).abs() <= 1e-9 * plain, "{v} vs {plain}");
            assert!(trace.len() >= 3, "{} root searches", trace.len());
            for w in trace.windows(2) {
                assert!(w[1].bound >= w[0].bound, "{:?}", w);
                assert!(w[1].time_s >= w[0].time_s);
            }
            assert!(trace.iter().all(|t| t.bound <= v * (1.0 + 1e-9)));
            let last = trace.last().unwrap();
            assert!((last.bound - v).abs() <= 1e-9 * v, "{last:?} vs {v}");
        }
    }
}

#[test]
fn under_a_time_limit_the_raising_takes_over_and_the_bound_is_valid() {
    let mut g = GeneratorConfig::new(40, 80, 9);
    g.fail_density = 0.1;
    let inst = generate(&g, 1).unwrap();
    let cfg = ExactConfig::with_time_limit(Duration::from_millis(1500));
    let (mut out, trace) = solve_traced(&inst, &cfg);
    out.verify(&inst, 1e-9).unwrap();
    let (v, lb) = (out.value.unwrap(), out.lower_bound.unwrap());
    assert!(lb <= v && lb > 0.0);
    for w in trace.windows(2) {
        assert!(w[1].bound >= w[0].bound, "{:?}", w);
    }
    assert!((trace.last().unwrap().bound - lb).abs() <= 1e-9 * lb);
}

/// Thousands of faults (fault sets of 32 words): the search keeps its time
/// limit (the cover floors of a 2,000-fault set, about 2 s of set
/// differences, give up at the deadline; they kept a 1 s limit 7 s over
/// before) and returns a verified tree with a valid, positive bound.
#[test]
fn a_time_limit_is_kept_on_two_thousand_faults() {
    let mut g = GeneratorConfig::new(60, 2000, 3);
    g.fail_density = 0.2;
    let inst = generate(&g, 1).unwrap();
    let limit = Duration::from_millis(1000);
    let cfg = ExactConfig::with_time_limit(limit);
    let start = std::time::Instant::now();
    let (mut out, trace) = solve_traced(&inst, &cfg);
    let took = start.elapsed();
    assert!(took < limit * 3, "a limit of {limit:?} took {took:?}");
    assert_eq!(out.status, Status::TimeLimit);
    out.verify(&inst, 1e-9).unwrap();
    let (v, lb) = (out.value.unwrap(), out.lower_bound.unwrap());
    assert!(lb > 0.0 && lb <= v, "bound {lb}, tree {v}");
    for w in trace.windows(2) {
        assert!(w[1].bound >= w[0].bound, "{:?}", w);
    }
}

/// A chain (task i fails under fault i + 1 alone; F1 passes everything):
/// every set splits on all its tasks and an expansion costs a fraction of
/// a second, so a look at the clock every 256 expansions overran a 5 s
/// limit by a minute at 1,500 x 1,500. The checks now adapt to the cost
/// of an expansion.
#[test]
fn a_time_limit_is_kept_when_each_expansion_is_slow() {
    use diagseq_core::{Instance, InstanceData, ValidateOptions};
    let n = 900;
    let faults = (0..=n)
        .map(|j| {
            let sig: String = (0..n).map(|i| if j == i + 1 { '1' } else { '0' }).collect();
            (format!("F{}", j + 1), 1.0 / (n + 1) as f64, sig)
        })
        .collect();
    let durations = (0..=n)
        .map(|a| {
            (0..=n)
                .map(|b| {
                    if a == b {
                        0.0
                    } else {
                        1.0 + ((a * 7 + b * 13) % 10) as f64 * 0.1
                    }
                })
                .collect()
        })
        .collect();
    let data = InstanceData {
        name: "chain".into(),
        tasks: (1..=n).map(|i| format!("T{i}")).collect(),
        faults,
        durations,
        ..InstanceData::default()
    };
    let (inst, _) = Instance::new(data, ValidateOptions::default()).unwrap();
    let limit = Duration::from_millis(1500);
    let mut cfg = ExactConfig::with_time_limit(limit);
    // EPC's tree as the incumbent, as the runner gives local search's.
    cfg.incumbent = diagseq_search::epc(&inst).tree;
    let start = std::time::Instant::now();
    let mut out = solve(&inst, &cfg);
    let took = start.elapsed();
    assert!(took < limit * 2, "a limit of {limit:?} took {took:?}");
    assert_eq!(out.status, Status::TimeLimit);
    out.verify(&inst, 1e-9).unwrap();
}

/// The improver: called once when the bound raising takes over, never on a
/// search without a time limit; its tree, if cheaper, is the incumbent the
/// raising aims at and the tree returned (here proven optimal: the search
/// finds nothing below it), and a dearer tree changes nothing.
#[test]
fn the_improvers_cheaper_tree_becomes_the_incumbent_and_a_dearer_one_is_ignored() {
    use diagseq_core::evaluate;
    use diagseq_exact::Improver;
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::sync::Arc;
    let mut checked = 0;
    for seed in 0..12u64 {
        let inst = generate(&GeneratorConfig::new(7, 10, seed), 1).unwrap();
        let opt = solve(&inst, &ExactConfig::default());
        let (opt_tree, opt_v) = (opt.tree.clone().unwrap(), opt.value.unwrap());
        let poor = diagseq_search::epc(&inst).tree.unwrap();
        let poor_v = evaluate(&inst, &poor).unwrap().expected_duration;
        if poor_v <= opt_v * (1.0 + 1e-6) {
            continue;
        }
        let calls = Arc::new(AtomicUsize::new(0));
        let improver = |tree: diagseq_core::PolicyTree| {
            let calls = calls.clone();
            Improver(Arc::new(move |_, until| {
                assert!(until.is_some());
                calls.fetch_add(1, Ordering::SeqCst);
                Some(tree.clone())
            }))
        };
        let config = |incumbent: &diagseq_core::PolicyTree, imp: Improver| {
            let mut cfg = ExactConfig::with_time_limit(Duration::from_secs(60));
            cfg.incumbent = Some(incumbent.clone());
            cfg.raise_after = Some(Duration::ZERO);
            cfg.improver = Some(imp);
            cfg
        };
        // A cheaper tree (the optimum) against a poor incumbent.
        let mut out = solve(&inst, &config(&poor, improver(opt_tree.clone())));
        assert_eq!(out.status, Status::Optimal, "seed {seed}");
        out.verify(&inst, 1e-9).unwrap();
        let v = evaluate(&inst, out.tree.as_ref().unwrap())
            .unwrap()
            .expected_duration;
        assert!(
            (v - opt_v).abs() <= 1e-9 * opt_v,
            "seed {seed}: {v} vs {opt_v}"
        );
        assert_eq!(out.stats.get("improver_value").copied(), Some(v));
        assert!((out.stats["incumbent_value"] - poor_v).abs() <= 1e-12 * poor_v);
        assert_eq!(calls.load(Ordering::SeqCst), 1);
        // A dearer tree against the optimal incumbent: the incumbent stays.
        let out = solve(&inst, &config(&opt_tree, improver(poor.clone())));
        assert_eq!(out.status, Status::Optimal);
        assert!((out.value.unwrap() - opt_v).abs() <= 1e-9 * opt_v);
        assert!((out.stats["improver_value"] - poor_v).abs() <= 1e-12 * poor_v);
        assert_eq!(calls.load(Ordering::SeqCst), 2);
        // Without a time limit the plain search runs to the end: no call.
        let mut cfg = config(&poor, improver(opt_tree.clone()));
        cfg.control.deadline = None;
        cfg.raise_after = None;
        let out = solve(&inst, &cfg);
        assert_eq!(out.status, Status::Optimal);
        assert!(!out.stats.contains_key("improver_value"));
        assert_eq!(calls.load(Ordering::SeqCst), 2);
        checked += 1;
    }
    assert!(checked >= 6, "{checked} instances with a dearer EPC tree");
}

/// A search stopped by its time limit returns the improver's tree (or a
/// cheaper one) when it beat the caller's incumbent.
#[test]
fn a_stopped_search_returns_the_improvers_tree_when_it_beat_the_incumbent() {
    use diagseq_core::evaluate;
    use diagseq_exact::Improver;
    use std::sync::Arc;
    let mut g = GeneratorConfig::new(40, 80, 1);
    g.fail_density = 0.1;
    let inst = generate(&g, 1).unwrap();
    let epc = diagseq_search::epc(&inst).tree.unwrap();
    let epc_v = evaluate(&inst, &epc).unwrap().expected_duration;
    let ls = diagseq_search::ls(&inst, Default::default()).tree.unwrap();
    let ls_v = evaluate(&inst, &ls).unwrap().expected_duration;
    assert!(ls_v < epc_v * (1.0 - 1e-3), "{ls_v} vs {epc_v}");
    let mut cfg = ExactConfig::with_time_limit(Duration::from_millis(300));
    cfg.incumbent = Some(epc);
    cfg.raise_after = Some(Duration::ZERO);
    cfg.improver = Some(Improver(Arc::new(move |_, _| Some(ls.clone()))));
    let mut out = solve(&inst, &cfg);
    assert_eq!(out.status, Status::TimeLimit);
    out.verify(&inst, 1e-9).unwrap();
    let v = out.value.unwrap();
    assert!(v <= ls_v * (1.0 + 1e-12), "{v} above the improver's {ls_v}");
    assert!(out.lower_bound.unwrap() <= v);
}
