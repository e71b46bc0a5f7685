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

/// The instance of `seed` (density and m = 2 by seed, as the tests vary
/// them) with the information bound forced on from three faults, every set
/// priced by candidate too on odd seeds; `zero`: with the moves into one
/// task at -0.0 (valid input). Its renumbering and p log2 p table.
fn forced(seed: u64, zero: bool) -> (Renumbered<1>, Vec<f64>, f64, bool) {
    let density = [0.1, 0.2, 0.3, 0.5][seed as usize % 4];
    let m2 = seed % 3 == 2;
    let (n, k) = if m2 { (6, 5) } else { (7, 10) };
    let mut inst = instance_with(n, k, seed, density, m2, 0);
    if zero {
        let mut data = inst.to_data();
        let t = 1 + seed as usize % n;
        for (q, row) in data.durations.iter_mut().enumerate() {
            if q != t {
                row[t] = -0.0;
            }
        }
        inst = diagseq_core::Instance::new(data, Default::default())
            .unwrap()
            .0;
    }
    let mut b = Renumbered::<1>::new(&inst);
    b.info = true;
    b.info_min = 3;
    if seed % 2 == 1 {
        b.info_cond_min = 3;
    }
    let plogp = crate::engine::plogp_of(&b.p);
    (b, plogp, density, m2)
}

#[test]
fn every_information_floor_is_at_most_the_candidates_exact_cost() {
    // Thousands of (set, candidate) pairs: sparse, dense and m = 2, the
    // bound forced on everywhere (it runs on sparse signatures only).
    let (mut checked, mut raised) = (0usize, 0usize);
    let mut scratch = Default::default();
    let mut floors = Vec::new();
    for seed in 0..180u64 {
        let (b, plogp, density, m2) = forced(seed, false);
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

/// The relaxation the floors price, computed plainly (module docs): exact
/// logs, the partitions by each member's outcomes, the splitting tasks by
/// entry (compared as numbers), and for a conditioned candidate the
/// partition started from its split.
fn relaxed(
    b: &Renumbered<1>,
    set: &Bits<1>,
    info: &crate::bounds::StateInfo,
    i: usize,
    conditioned: bool,
) -> f64 {
    let members: Vec<usize> = (0..b.p.len()).filter(|&k| set.contains(k)).collect();
    let total: f64 = members.iter().map(|&k| b.p[k]).sum();
    // P H(the partition of the set by the outcomes of `tasks`).
    let learnt = |tasks: &[usize]| -> f64 {
        let mut cells: Vec<(Vec<bool>, f64)> = Vec::new();
        for &k in &members {
            let key: Vec<bool> = tasks.iter().map(|&t| b.fails[t].contains(k)).collect();
            match cells.iter_mut().find(|c| c.0 == key) {
                Some(c) => c.1 += b.p[k],
                None => cells.push((key, b.p[k])),
            }
        }
        cells.iter().map(|c| -c.1 * (c.1 / total).log2()).sum()
    };
    let whole: f64 = members
        .iter()
        .map(|&k| -b.p[k] * (b.p[k] / total).log2())
        .sum();
    let mut want = whole - learnt(&[i]);
    let mut order: Vec<(f64, usize)> = info
        .entry
        .iter()
        .copied()
        .zip(info.split_tasks.iter().copied())
        .collect();
    order.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap().then(a.1.cmp(&b.1)));
    let mut chosen = if conditioned { vec![i] } else { Vec::new() };
    let mut before = learnt(&chosen);
    let mut cost = 0.0;
    for (e, t) in order {
        if want <= 0.0 {
            break;
        }
        chosen.push(t);
        let now = learnt(&chosen);
        let take = (now - before).max(0.0).min(want);
        before = now;
        cost += take * e;
        want -= take;
    }
    total * info.ret + cost
}

#[test]
fn the_floors_are_the_greedy_relaxation_priced_plainly() {
    // Against an independent computation of the same relaxation: from
    // below (the safe side of the logs' rounding) and within 1e-4 of it,
    // so a wrong order or a lost piece shows. Every fifth instance has the
    // moves into one task at -0.0 (valid input).
    let (mut checked, mut zeros, mut conditioned_sets) = (0usize, 0usize, 0usize);
    let mut scratch = Default::default();
    let mut floors = Vec::new();
    for seed in 0..120u64 {
        let zero = seed % 5 == 0;
        zeros += usize::from(zero);
        // Odd seeds: every set priced by candidate too (else only the sets
        // of at least 90 % of the faults).
        let (b, plogp, density, m2) = forced(seed, zero);
        let sw = Switches::default();
        for set in subsets::<1>(b.p.len(), seed, 8) {
            let info = b.state_info(&set, &sw);
            let tasks: Vec<u16> = info.split_tasks.iter().map(|&i| i as u16).collect();
            b.info_floors(&set, &info, &tasks, &plogp, &mut scratch, &mut floors);
            let conditioned = set.len() as usize >= b.info_cond_min;
            conditioned_sets += usize::from(conditioned);
            for (&i, &floor) in tasks.iter().zip(&floors) {
                let plain = relaxed(&b, &set, &info, i as usize, false);
                let r = if conditioned {
                    plain.max(relaxed(&b, &set, &info, i as usize, true))
                } else {
                    plain
                };
                let at = format!("seed {seed} density {density} m2 {m2} task {i}");
                assert!(floor <= r * (1.0 + 1e-12) + 1e-12, "{at}: {floor} > {r}");
                assert!(floor >= r * (1.0 - 1e-4) - 1e-12, "{at}: {floor} << {r}");
                checked += 1;
            }
        }
    }
    assert!(checked > 2000 && zeros > 0, "{checked} {zeros}");
    assert!(conditioned_sets > 100, "{conditioned_sets}");
}
