//! Two threads (the portfolio): the same optimum as one thread, a valid
//! bound and a monotone trace under a time limit, and the caller's
//! interrupt stops both.

use diagseq_core::generator::{generate, GeneratorConfig};
use diagseq_core::{Instance, Status};
use diagseq_exact::{solve, solve_traced, ExactConfig};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::{Duration, Instant};

fn instance(n: usize, k: usize, seed: u64, density: f64) -> Instance {
    let mut g = GeneratorConfig::new(n, k, seed);
    g.fail_density = density;
    generate(&g, 1).unwrap()
}

#[test]
fn two_threads_find_the_single_thread_optimum() {
    for (n, k, seed, density) in [(8, 10, 1, 0.3), (14, 24, 2, 0.1), (20, 40, 3, 0.3)] {
        let inst = instance(n, k, seed, density);
        let one = solve(&inst, &ExactConfig::default()).value.unwrap();
        let mut cfg = ExactConfig::with_time_limit(Duration::from_secs(120));
        cfg.threads = 2;
        let (mut out, trace) = solve_traced(&inst, &cfg);
        assert_eq!(out.status, Status::Optimal);
        out.verify(&inst, 1e-9).unwrap();
        let two = out.value.unwrap();
        assert!((two - one).abs() <= 1e-9 * one, "{n}x{k}: {two} vs {one}");
        let lb = out.lower_bound.unwrap();
        assert!((lb - two).abs() <= 1e-9 * two, "{lb} vs {two}");
        assert_eq!(out.stats.get("threads"), Some(&2.0));
        for w in trace.windows(2) {
            assert!(w[1].bound >= w[0].bound && w[1].time_s >= w[0].time_s);
        }
        assert!(trace.iter().all(|t| t.bound <= one * (1.0 + 1e-9)));
    }
}

#[test]
fn at_a_time_limit_the_better_tree_and_the_larger_bound_are_returned() {
    let inst = instance(40, 80, 9, 0.1);
    let mut cfg = ExactConfig::with_time_limit(Duration::from_millis(1500));
    cfg.threads = 2;
    let (mut out, trace) = solve_traced(&inst, &cfg);
    assert_eq!(out.status, Status::TimeLimit);
    out.verify(&inst, 1e-9).unwrap();
    let (v, lb) = (out.value.unwrap(), out.lower_bound.unwrap());
    assert!(lb > 0.0 && lb <= v);
    for w in trace.windows(2) {
        assert!(w[1].bound >= w[0].bound, "{w:?}");
    }
}

#[test]
fn the_callers_interrupt_stops_both_threads() {
    let inst = instance(40, 80, 9, 0.1);
    let flag = Arc::new(AtomicBool::new(true));
    let mut cfg = ExactConfig::default();
    cfg.control.interrupt = Some(flag);
    cfg.threads = 2;
    let t0 = Instant::now();
    let out = solve(&inst, &cfg);
    assert_eq!(out.status, Status::Interrupted);
    assert!(t0.elapsed() < Duration::from_secs(10));
    assert!(out.tree.is_some());
}
