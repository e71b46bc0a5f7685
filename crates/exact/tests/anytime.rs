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
