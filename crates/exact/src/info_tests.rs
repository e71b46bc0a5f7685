//! The information floors: never above a candidate's exact cost (sparse,
//! dense and m = 2 sets, the bound forced on where it would not run), and
//! the optimum with them equal to brute force.

use crate::bits::Bits;
use crate::bounds::Renumbered;
use crate::cover::tests::{instance_with, subsets};
use crate::engine::{Answer, Engine};
use crate::{ExactConfig, Switches};

/// The exact W(F', j) by the engine without the information bound.
fn exact_plain<const W: usize>(b: &Renumbered<W>, set: Bits<W>, j: usize) -> f64 {
    let cfg = ExactConfig {
        switches: Switches {
            info_bound: false,
            ..Default::default()
        },
        ..Default::default()
    };
    let mut eng = Engine::<W>::new(b, &cfg, std::time::Instant::now(), set);
    match eng.solve(set, j, f64::INFINITY, 0) {
        Answer::Exact(v) => v,
        a => panic!("no exact value: {a:?}"),
    }
}

#[test]
fn every_information_floor_is_at_most_the_candidates_exact_cost() {
    // Thousands of (set, candidate) pairs: sparse, dense and m = 2, the
    // bound forced on everywhere (it runs on sparse signatures only).
    let (mut checked, mut raised) = (0usize, 0usize);
    let mut scratch = Default::default();
    let mut floors = Vec::new();
    for seed in 0..180u64 {
        let density = [0.1, 0.2, 0.3, 0.5][seed as usize % 4];
        let m2 = seed % 3 == 2;
        let (n, k) = if m2 { (6, 5) } else { (7, 10) };
        let inst = instance_with(n, k, seed, density, m2, 0);
        let mut b = Renumbered::<1>::new(&inst);
        b.info = true;
        b.info_min = 3;
        // Every other instance: every set priced by candidate (conditioned).
        if seed % 2 == 1 {
            b.info_cond_min = 3;
        }
        let plogp = crate::engine::plogp_of(&b.p);
        let sw = Switches::default();
        for set in subsets::<1>(b.p.len(), seed, 8) {
            let info = b.state_info(&set, &sw);
            let tasks: Vec<u16> = info.split_tasks.iter().map(|&i| i as u16).collect();
            b.info_floors(&set, &info, &tasks, &plogp, &mut scratch, &mut floors);
            assert_eq!(floors.len(), tasks.len());
            for (&i, &floor) in tasks.iter().zip(&floors) {
                let i = i as usize;
                let fails = &b.fails[i];
                let q = b.after(0, i);
                let c = exact_plain(&b, set.and_not(fails), q) + exact_plain(&b, set.and(fails), q);
                assert!(
                    floor <= c * (1.0 + 1e-9) + 1e-12,
                    "seed {seed} m2 {m2} density {density}: floor {floor} > C {c}"
                );
                let sb = b.child_lower_bound(&set.and_not(fails), i, &info, &sw, None)
                    + b.child_lower_bound(&set.and(fails), i, &info, &sw, None);
                raised += usize::from(floor > sb + 1e-9);
                checked += 1;
            }
        }
    }
    assert!(checked > 3000, "{checked}");
    // The floor is no decoration: it beats the static bound somewhere.
    assert!(raised > checked / 20, "{raised} of {checked}");
}

#[test]
fn with_the_information_bound_on_every_instance_the_optimum_is_the_brute_force_one() {
    let mut raises = 0;
    for seed in 0..160u64 {
        let density = [0.1, 0.2, 0.3, 0.5][seed as usize % 4];
        let m2 = seed % 3 == 2;
        let (n, k) = if m2 { (5, 4) } else { (6, 8) };
        let inst = instance_with(n, k, seed, density, m2, 0);
        let (bf, _) = diagseq_core::oracle::brute_force(&inst).unwrap();
        let mut b = Renumbered::<1>::new(&inst);
        b.info = true;
        b.info_min = 3;
        if seed % 2 == 1 {
            b.info_cond_min = 3;
        }
        let all = Bits::<1>::full(b.p.len());
        let cfg = ExactConfig::default();
        let mut eng = Engine::<1>::new(&b, &cfg, std::time::Instant::now(), all);
        let v = match eng.solve(all, 0, f64::INFINITY, 0) {
            Answer::Exact(v) => v,
            a => panic!("seed {seed}: no exact value: {a:?}"),
        };
        raises += eng.counters.info_raises;
        assert!(
            (v - bf).abs() <= 1e-9 * bf.max(1.0),
            "seed {seed} density {density} m2 {m2}: {v} vs brute force {bf}"
        );
    }
    assert!(raises > 0);
}
