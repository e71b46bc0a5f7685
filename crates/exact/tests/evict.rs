//! The evicting store: under a time limit, a memory limit no longer stops
//! the search; the proof completes with the unlimited optimum, the bound
//! stays valid and never decreases, and with eviction off the same limit
//! stops as before.

use diagseq_core::generator::{generate, GeneratorConfig};
use diagseq_core::{Instance, Outcome, Status};
use diagseq_exact::{solve, solve_traced, ExactConfig, Switches, TracePoint};
use std::time::Duration;

fn instance(n: usize, k: usize, seed: u64, density: f64) -> Instance {
    let mut g = GeneratorConfig::new(n, k, seed);
    g.fail_density = density;
    generate(&g, 1).unwrap()
}

fn capped(inst: &Instance, bytes: u64, evict: bool) -> (Outcome, Vec<TracePoint>) {
    let mut cfg = ExactConfig::with_time_limit(Duration::from_secs(120));
    cfg.memory_limit_bytes = Some(bytes);
    cfg.switches = Switches {
        evict,
        ..Default::default()
    };
    solve_traced(inst, &cfg)
}

fn stat(out: &Outcome, name: &str) -> f64 {
    out.stats.get(name).copied().unwrap_or(f64::NAN)
}

#[test]
fn at_the_memory_limit_the_store_evicts_and_still_proves_the_optimum() {
    let cases = [
        (18, 36, 1, 0.1),
        (20, 40, 2, 0.1),
        (20, 40, 3, 0.3),
        (16, 48, 4, 0.2),
    ];
    for (n, k, seed, density) in cases {
        let inst = instance(n, k, seed, density);
        let free = solve(&inst, &ExactConfig::default());
        assert_eq!(free.status, Status::Optimal);
        let (v, bytes) = (free.value.unwrap(), stat(&free, "store_bytes"));
        // Well below what the unlimited search stores: half of it. (A
        // quarter was used until the similarity bound shrank the store:
        // on 18x36 seed 1 it then stored 2.1 MB, and 528 KB was too
        // little; 40 % until the information bound shrank it again: on
        // 20x40 seed 2 it stores 1.71 MB, was 2.11 MB, and 685 KB is too
        // little where 845 KB was enough.)
        let cap = (bytes * 0.5) as u64;
        let (mut out, trace) = capped(&inst, cap, true);
        let name = format!("{n}x{k} seed {seed} density {density}, cap {cap} B");
        assert_eq!(out.status, Status::Optimal, "{name}");
        out.verify(&inst, 1e-9).unwrap();
        let got = out.value.unwrap();
        assert!((got - v).abs() <= 1e-9 * v, "{name}: {got} vs {v}");
        assert!(stat(&out, "evictions") >= 1.0, "{name}: no eviction");
        assert!(stat(&out, "store_bytes") <= cap as f64, "{name}");
        for w in trace.windows(2) {
            assert!(w[1].bound >= w[0].bound, "{name}: {w:?}");
        }
        assert!(trace.iter().all(|t| t.bound <= v * (1.0 + 1e-9)), "{name}");
        // Eviction off: the same limit stops the search, as before.
        let (stopped, _) = capped(&inst, cap, false);
        assert_eq!(stopped.status, Status::MemoryLimit, "{name}");
        assert!(stopped.lower_bound.unwrap() <= v * (1.0 + 1e-9));
    }
}

#[test]
fn without_a_time_limit_the_memory_limit_still_stops_the_search() {
    let inst = instance(20, 40, 2, 0.1);
    let out = solve(
        &inst,
        &ExactConfig {
            memory_limit_bytes: Some(64 * 1024),
            ..Default::default()
        },
    );
    assert_eq!(out.status, Status::MemoryLimit);
    assert_eq!(stat(&out, "evictions"), 0.0);
}
