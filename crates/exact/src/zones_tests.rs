//! The zone bound: zones found in the durations are the generator's
//! instruments; with any partition into zones, the cover floors plus the
//! zone terms stay below the exact cost of every candidate, and the
//! optimum stays the brute-force one.

use super::*;
use crate::cover::tests::{exact_w, instance_with, subsets};
use crate::engine::Engine;
use crate::Switches;
use diagseq_core::Instance;

/// A small instance with `stationary` software tasks (the cover tests').
fn instance(n: usize, k: usize, seed: u64, density: f64, m2: bool, stationary: usize) -> Instance {
    instance_with(n, k, seed, density, m2, stationary)
}

/// Zones for a test: the derived ones if any, else every robotic task's
/// index modulo `z` (any partition gives a valid bound).
fn force_zones<const W: usize>(b: &mut Renumbered<W>, z: usize, derived: bool) {
    if derived {
        b.derive_zones();
        if b.zones.is_some() {
            return;
        }
    }
    let of_task = (0..b.n)
        .map(|i| match b.robotic_pos(i) {
            Some(_) => (i % z) as u8,
            None => NO_ZONE,
        })
        .collect();
    b.zones = Some(Zones { of_task });
}

#[test]
fn the_zones_found_in_the_durations_are_the_generators_instruments() {
    for (seed, density, m2) in [(1, 0.1, false), (2, 0.3, true), (3, 0.1, false)] {
        let inst = instance(25, 40, seed, density, m2, 0);
        let mut b = Renumbered::<16>::new(&inst);
        b.derive_zones();
        let zones = b.zones.clone().expect("zones found");
        // The single-fault instance of the same draw has the locations.
        let plain = instance(25, 40, seed, density, false, 0);
        let locations = plain.extra()["locations"].as_array().unwrap();
        let instrument = |t: usize| locations[t]["instrument"].as_str().unwrap().to_string();
        // Two tasks share a zone iff they share an instrument.
        for a in 0..b.n {
            for c in 0..b.n {
                assert_eq!(
                    zones.of_task[a] == zones.of_task[c],
                    instrument(a) == instrument(c),
                    "seed {seed}: tasks {a} {c}"
                );
            }
        }
        let mut labels = zones.of_task.clone();
        labels.sort_unstable();
        labels.dedup();
        assert_eq!(labels.len(), 3);
    }
}

#[test]
fn cover_floors_plus_zone_terms_stay_below_every_candidates_exact_cost() {
    // Thousands of (set, candidate) pairs: sparse and dense, m = 2, with
    // stationary tasks, with derived and with arbitrary zones.
    let (mut checked, mut raised) = (0, 0);
    for seed in 0..160u64 {
        let density = [0.1, 0.3, 0.5][seed as usize % 3];
        let m2 = seed % 2 == 1;
        let stationary = (seed as usize / 2) % 3 % 2;
        let (n, k) = if m2 { (6, 5) } else { (7, 9) };
        let inst = instance(n, k, seed, density, m2, stationary);
        let mut b = Renumbered::<1>::new(&inst);
        force_zones(&mut b, 2 + seed as usize % 3, seed % 4 < 2);
        let sw = Switches::default();
        let mut zs = ZoneState::<1>::default();
        for set in subsets::<1>(b.p.len(), seed, 6) {
            let mut info = b.state_info(&set, &sw);
            b.cover_floors(&set, &mut info, &sw, &|| false);
            b.prepare_zones(&set, &info, &mut zs);
            for (x, &i) in info.split_tasks.iter().enumerate() {
                if b.stationary(i) {
                    continue;
                }
                let fails = &b.fails[i];
                let sides = [set.and_not(fails), set.and(fails)];
                let terms: f64 = sides
                    .iter()
                    .filter(|s| !s.is_single())
                    .map(|s| b.zone_term(s, Some(i), &mut zs))
                    .sum();
                let q = b.after(0, i);
                let c = exact_w(&b, sides[0], q) + exact_w(&b, sides[1], q);
                let bound = info.floor[x] + terms;
                assert!(
                    bound <= c * (1.0 + 1e-9) + 1e-12,
                    "seed {seed} m2 {m2} density {density}: floor {} + zones {terms} > C {c}",
                    info.floor[x]
                );
                raised += usize::from(terms > 1e-9);
                checked += 1;
            }
        }
    }
    assert!(checked > 2000, "{checked}");
    // The terms are no decoration: they add to the floor somewhere.
    assert!(raised > checked / 20, "{raised} of {checked}");
}

#[test]
fn with_zoned_cover_floors_on_every_set_the_optimum_is_the_brute_force_one() {
    for seed in 0..90u64 {
        let density = [0.1, 0.3, 0.5][seed as usize % 3];
        let m2 = seed % 2 == 1;
        let stationary = (seed as usize / 2) % 2;
        let (n, k) = if m2 { (5, 4) } else { (6, 7) };
        let inst = instance(n, k, seed, density, m2, stationary);
        let (bf, _) = diagseq_core::oracle::brute_force(&inst).unwrap();
        let mut b = Renumbered::<1>::new(&inst);
        force_zones(&mut b, 2 + seed as usize % 2, seed % 3 == 0);
        let all = Bits::<1>::full(b.p.len());
        let cfg = crate::ExactConfig::default();
        let mut eng = Engine::<1>::new(&b, &cfg, std::time::Instant::now(), all);
        eng.cover_min = 0;
        eng.cover_from_start = true;
        // Budgets below the optimum: the bound proven stays below it.
        for f in [0.5, 0.9, 0.99] {
            let lb = eng.solve(all, 0, bf * f, 0).value();
            assert!(
                lb <= bf * (1.0 + 1e-9),
                "seed {seed}: bound {lb} above {bf}"
            );
        }
        let v = eng.solve(all, 0, f64::INFINITY, 0).value();
        assert!(
            (v - bf).abs() <= 1e-9 * bf.max(1.0),
            "seed {seed} m2 {m2}: {v} vs {bf}"
        );
    }
}

#[test]
fn with_the_bound_raising_the_zone_terms_raise_floors_and_keep_the_optimum() {
    for seed in 1..4u64 {
        // 12 x 14 with m = 2: about 100 hypotheses, so the floors and the
        // zones are on.
        let inst = instance(12, 14, seed, 0.3, true, 0);
        assert!(inst.n_faults() >= 64, "{}", inst.n_faults());
        let run = |zones: bool| {
            let cfg = crate::ExactConfig {
                switches: Switches {
                    zone_bound: zones,
                    incumbent: false,
                    ..Default::default()
                },
                raise_after: Some(std::time::Duration::ZERO),
                ..Default::default()
            };
            let (out, trace) = crate::solve_traced(&inst, &cfg);
            assert_eq!(out.status, diagseq_core::Status::Optimal);
            let raises = out.stats.get("zone_raises").copied().unwrap_or(0.0);
            (out.value.unwrap(), trace, raises)
        };
        let (off, _, none) = run(false);
        let (on, trace, raises) = run(true);
        assert_eq!(none, 0.0);
        assert!(raises > 0.0, "seed {seed}: no zone term raised a floor");
        assert!((on - off).abs() <= 1e-9 * off, "seed {seed}: {on} vs {off}");
        assert!(trace.windows(2).all(|w| w[0].bound <= w[1].bound));
        assert!(trace.iter().all(|t| t.bound <= on * (1.0 + 1e-9)));
    }
}

#[test]
fn the_zone_terms_raise_the_root_cover_bound_of_a_multi_fault_instance() {
    // 25 x 40, m = 2 (820 hypotheses): the least root candidate's cover
    // floor, with and without the zone terms.
    let inst = instance(25, 40, 1, 0.3, true, 0);
    let b = Renumbered::<16>::new(&inst);
    assert!(b.zones.is_some());
    let sw = Switches::default();
    let all = Bits::<16>::full(inst.n_faults());
    let mut info = b.state_info(&all, &sw);
    b.cover_floors(&all, &mut info, &sw, &|| false);
    let mut zs = ZoneState::<16>::default();
    b.prepare_zones(&all, &info, &mut zs);
    let (mut plain, mut zoned) = (f64::INFINITY, f64::INFINITY);
    for (x, &i) in info.split_tasks.iter().enumerate() {
        let fails = &b.fails[i];
        let terms: f64 = [all.and_not(fails), all.and(fails)]
            .iter()
            .map(|s| b.zone_term(s, Some(i), &mut zs))
            .sum();
        let first = info.mass * b.cost(0, i);
        plain = plain.min(first + info.floor[x]);
        zoned = zoned.min(first + info.floor[x] + terms);
    }
    // Measured: 9.97 and 11.5 (the LS tree: 18.09).
    assert!(zoned > plain + 1.0, "{plain} -> {zoned}");
}
