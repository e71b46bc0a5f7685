//! The cover bound's dual: feasible, no better than the cheapest hitting
//! set, at least the greedy dual.

use super::*;
use crate::engine::Engine;
use crate::Switches;
use diagseq_core::generator::{generate, GeneratorConfig};
use diagseq_core::Instance;

/// A small instance: single-fault at `density`, or its m = 2 expansion
/// (its quotient when hypotheses share a signature).
fn instance(n: usize, k: usize, seed: u64, density: f64, m2: bool) -> Instance {
    instance_with(n, k, seed, density, m2, 0)
}

/// [`instance`] with `stationary` software tasks.
pub(crate) fn instance_with(
    n: usize,
    k: usize,
    seed: u64,
    density: f64,
    m2: bool,
    stationary: usize,
) -> Instance {
    let mut g = GeneratorConfig::new(n, k, seed);
    g.fail_density = density;
    g.stationary = stationary;
    if m2 {
        let data = diagseq_core::multifault::generated(&g, 1, 2, 0.3).unwrap();
        let inst = Instance::new(data, Default::default()).unwrap().0;
        // Hypotheses of one signature: one fault of the quotient (as the
        // runner solves them).
        match inst.has_groups() {
            true => inst.quotient().unwrap().0,
            false => inst,
        }
    } else {
        generate(&g, 1).unwrap()
    }
}

/// W(F, j) by the plain recursion (no bounds, no store but its own).
pub(crate) fn plain_w(
    b: &Renumbered<1>,
    set: Bits<1>,
    j: usize,
    memo: &mut std::collections::HashMap<(Bits<1>, usize), f64>,
) -> f64 {
    if set.len() == 1 {
        return b.p[set.first()] * b.ret(j);
    }
    if let Some(&v) = memo.get(&(set, j)) {
        return v;
    }
    let mass = b.mass(&set);
    let mut best = f64::INFINITY;
    for i in 0..b.n {
        let fs = set.and(&b.fails[i]);
        if fs == Bits::EMPTY || fs == set {
            continue;
        }
        let q = b.after(j, i);
        let v =
            mass * b.cost(j, i) + plain_w(b, fs, q, memo) + plain_w(b, set.and_not(&fs), q, memo);
        best = best.min(v);
    }
    memo.insert((set, j), best);
    best
}

/// Random subsets of the faults (the full set first), from a fixed LCG.
pub(crate) fn subsets<const W: usize>(k: usize, seed: u64, count: usize) -> Vec<Bits<W>> {
    let mut x = seed.wrapping_mul(6364136223846793005).wrapping_add(1);
    let mut out = vec![Bits::<W>::full(k)];
    for _ in 1..count {
        let mut s = Bits::<W>::EMPTY;
        for f in 0..k {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            if !(x >> 33).is_multiple_of(3) {
                s.insert(f);
            }
        }
        if s.len() >= 3 {
            out.push(s);
        }
    }
    out
}

/// The cheapest hitting set of `s.sets` priced with `s.price`, by brute
/// force over the subsets of the tasks (n <= 16).
fn cheapest_hitting_set(s: &Scratch, nw: usize, n: usize) -> f64 {
    let m = s.sets.len() / nw;
    let mut best = f64::INFINITY;
    for pick in 0u64..1 << n {
        if (0..m).all(|c| s.sets[c * nw] & pick != 0) {
            let cost: f64 = (0..n)
                .filter(|&o| pick >> o & 1 == 1)
                .map(|o| s.price[o])
                .sum();
            best = best.min(cost);
        }
    }
    best
}

#[test]
fn the_dual_is_feasible_below_the_cheapest_hitting_set_and_above_the_greedy() {
    let mut checked = 0;
    for seed in 0..24u64 {
        let density = [0.1, 0.3, 0.5][seed as usize % 3];
        let inst = instance(9, 7, seed, density, seed % 2 == 0);
        let b = Renumbered::<1>::new(&inst);
        let sw = Switches {
            cover_bound: true,
            ..Default::default()
        };
        for set in subsets::<1>(b.p.len(), seed, 12) {
            let mut info = b.state_info(&set, &sw);
            let mut s = std::mem::take(&mut info.cover);
            s.price = vec![0.0; b.n];
            for (x, &i) in info.split_tasks.iter().enumerate() {
                s.price[i] = info.entry[x];
            }
            s.members.clear();
            set.for_each(|k| s.members.push(k));
            for x in 0..s.members.len() {
                let k = s.members[x];
                b.minimal_sets(k, &info.split_mask, &mut s);
                // Minimal: no kept set holds another.
                let m = s.sets.len();
                for a in 0..m {
                    for c in 0..m {
                        assert!(a == c || !subset(&s.sets[a..a + 1], &s.sets[c..c + 1]));
                    }
                }
                let lb = dual(&mut s, 1, b.n);
                let mut load = vec![0.0; b.n];
                for c in 0..m {
                    assert!(s.y[c] >= 0.0);
                    for_tasks(&s.sets, 1, c, |o| load[o] += s.y[c]);
                }
                for (o, (l, p)) in load.iter().zip(&s.price).enumerate() {
                    assert!(l <= p, "task {o}: load {l} > price {p}");
                }
                let hs = cheapest_hitting_set(&s, 1, b.n);
                assert!(
                    lb <= hs * (1.0 + 1e-12) + 1e-12,
                    "dual {lb} above the hitting set {hs}"
                );
                let y = s.y.clone();
                s.y.iter_mut().for_each(|v| *v = 0.0);
                greedy(&mut s, 1);
                let g: f64 = s.y.iter().sum();
                assert!(lb >= g * (1.0 - 1e-9) - 1e-12, "LP {lb} below greedy {g}");
                s.y = y;
                checked += 1;
            }
            info.cover = s;
        }
    }
    assert!(checked > 1000, "{checked}");
}

/// The exact W(F', j) by the engine with the cover bound off.
pub(crate) fn exact_w<const W: usize>(b: &Renumbered<W>, set: Bits<W>, j: usize) -> f64 {
    let cfg = crate::ExactConfig::default();
    let mut eng = Engine::<W>::new(b, &cfg, std::time::Instant::now(), set);
    match eng.solve(set, j, f64::INFINITY, 0) {
        crate::engine::Answer::Exact(v) => v,
        a => panic!("no exact value: {a:?}"),
    }
}

#[test]
fn every_cover_floor_is_at_most_the_candidates_exact_cost() {
    // Thousands of (set, candidate) pairs: sparse, dense, and m = 2.
    let mut checked = 0;
    let mut raised = 0;
    for seed in 0..150u64 {
        let density = [0.1, 0.3, 0.5][seed as usize % 3];
        let m2 = seed % 2 == 1;
        let (n, k) = if m2 { (6, 5) } else { (7, 9) };
        let inst = instance(n, k, seed, density, m2);
        let b = Renumbered::<1>::new(&inst);
        let sw = Switches {
            cover_bound: true,
            ..Default::default()
        };
        for set in subsets::<1>(b.p.len(), seed, 6) {
            let mut info = b.state_info(&set, &sw);
            b.cover_floors(&set, &mut info, &sw, &|| false);
            let static_sw = Switches::default();
            let plain = b.state_info(&set, &static_sw);
            for (x, &i) in info.split_tasks.iter().enumerate() {
                if b.stationary(i) {
                    continue;
                }
                let fails = &b.fails[i];
                let q = b.after(0, i);
                let c = exact_w(&b, set.and_not(fails), q) + exact_w(&b, set.and(fails), q);
                let floor = info.floor[x];
                assert!(
                    floor <= c * (1.0 + 1e-9) + 1e-12,
                    "seed {seed} m2 {m2} density {density}: floor {floor} > C {c}"
                );
                let sb = b.child_lower_bound(&set.and_not(fails), i, &plain, &static_sw, None)
                    + b.child_lower_bound(&set.and(fails), i, &plain, &static_sw, None);
                raised += usize::from(floor > sb + 1e-9);
                checked += 1;
            }
        }
    }
    assert!(checked > 2000, "{checked}");
    // The floor is no decoration: it beats the static bound somewhere.
    assert!(raised > checked / 20, "{raised} of {checked}");
}

#[test]
fn with_cover_floors_on_every_set_the_optimum_is_the_brute_force_one() {
    for seed in 0..120u64 {
        let density = [0.1, 0.3, 0.5][seed as usize % 3];
        let m2 = seed % 2 == 1;
        let (n, k) = if m2 { (5, 4) } else { (6, 7) };
        let inst = instance(n, k, seed, density, m2);
        let (bf, _) = diagseq_core::oracle::brute_force(&inst).unwrap();
        let b = Renumbered::<1>::new(&inst);
        let all = Bits::<1>::full(b.p.len());
        for mask in [0u32, 1 << 2, 1 << 8] {
            // The cover on, the others as the default but for `mask`.
            let mut sw = Switches {
                cover_bound: true,
                ..Default::default()
            };
            sw.huffman_bound ^= mask & (1 << 2) != 0;
            sw.split_bound ^= mask & (1 << 8) != 0;
            let cfg = crate::ExactConfig {
                switches: sw,
                ..Default::default()
            };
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
}

#[test]
fn with_the_bound_raising_the_floors_act_on_the_top_states_and_keep_the_optimum() {
    for seed in 1..4u64 {
        // 12 x 14 with m = 2: 105 hypotheses before the quotient.
        let inst = instance(12, 14, seed, 0.3, true);
        assert!(inst.n_faults() >= 64, "{}", inst.n_faults());
        let run = |cover: bool| {
            let cfg = crate::ExactConfig {
                switches: Switches {
                    cover_bound: cover,
                    incumbent: false,
                    ..Default::default()
                },
                raise_after: Some(std::time::Duration::ZERO),
                ..Default::default()
            };
            let (out, trace) = crate::solve_traced(&inst, &cfg);
            assert_eq!(out.status, diagseq_core::Status::Optimal);
            let raises = out.stats.get("cover_raises").copied().unwrap_or(0.0);
            (out.value.unwrap(), trace, raises)
        };
        let (off, _, none) = run(false);
        let (on, trace, raises) = run(true);
        assert_eq!(none, 0.0);
        assert!(raises > 0.0, "seed {seed}: no floor raised a candidate");
        assert!((on - off).abs() <= 1e-9 * off, "seed {seed}: {on} vs {off}");
        assert!(trace.windows(2).all(|w| w[0].bound <= w[1].bound));
        assert!(trace.iter().all(|t| t.bound <= on * (1.0 + 1e-9)));
    }
}

/// Root values for the record (`cargo test -p diagseq-exact --release
/// root_cover_values -- --ignored --nocapture`).
#[test]
#[ignore]
fn root_cover_values() {
    for (n, k, d, m2) in [
        (25, 40, 0.3, true),
        (25, 40, 0.1, false),
        (25, 40, 0.3, false),
    ] {
        let inst = instance(n, k, 1, d, m2);
        let kk = inst.n_faults();
        let b = Renumbered::<16>::new(&inst);
        let sw = Switches {
            cover_bound: true,
            ..Default::default()
        };
        let all = Bits::<16>::full(kk);
        let mut info = b.state_info(&all, &sw);
        let t = std::time::Instant::now();
        b.cover_floors(&all, &mut info, &sw, &|| false);
        let el = t.elapsed();
        let lo = info
            .split_tasks
            .iter()
            .zip(&info.floor)
            .map(|(&i, f)| b.cost(0, i) + f)
            .fold(f64::INFINITY, f64::min);
        let (mass, h, extra) = b.huffman(&all, &info.incr, info.peel);
        let stat = crate::bounds::combine(mass, h, extra, info.arr, info.ret, info.arr);
        eprintln!("{n}x{k} d {d} m2 {m2}: K {kk} root cover bound {lo:.4} ({el:?}); huffman-ish {stat:.4}");
    }
}

/// Cheapest hitting set by branch and bound: branch on the tasks of the
/// uncovered set with the fewest tasks (nw = 1).
fn bb(sets: &[u64], price: &[f64], picked: u64, cost: f64, best: &mut f64, nodes: &mut u64) {
    *nodes += 1;
    if cost >= *best || *nodes > 2_000_000 {
        return;
    }
    let open = sets
        .iter()
        .filter(|&&s| s & picked == 0)
        .min_by_key(|s| s.count_ones());
    let Some(&s) = open else {
        *best = cost;
        return;
    };
    let mut d = s;
    while d != 0 {
        let o = d.trailing_zeros() as usize;
        bb(sets, price, picked | 1 << o, cost + price[o], best, nodes);
        d &= d - 1;
    }
}

#[test]
#[ignore]
fn root_integer_cover_values() {
    let inst = instance(25, 40, 1, 0.3, true);
    let b = Renumbered::<16>::new(&inst);
    let sw = Switches {
        cover_bound: true,
        ..Default::default()
    };
    let all = Bits::<16>::full(b.p.len());
    let mut info = b.state_info(&all, &sw);
    let mut s = std::mem::take(&mut info.cover);
    s.price = vec![0.0; b.n];
    for (x, &i) in info.split_tasks.iter().enumerate() {
        s.price[i] = info.entry[x];
    }
    s.members.clear();
    all.for_each(|k| s.members.push(k));
    let (mut lp, mut ip, mut mass) = (0.0, 0.0, 0.0);
    let t = std::time::Instant::now();
    let mut nodes = 0;
    for x in (0..s.members.len()).rev().take(60) {
        let k = s.members[x];
        b.minimal_sets(k, &info.split_mask, &mut s);
        let l = dual(&mut s, 1, b.n);
        let mut best = f64::INFINITY;
        let mut nd = 0;
        bb(&s.sets, &s.price, 0, 0.0, &mut best, &mut nd);
        nodes += nd;
        lp += b.p[k] * l;
        ip += b.p[k] * best;
        mass += b.p[k];
        if x > s.members.len() - 6 {
            eprintln!(
                "k {k} p {:.4} sets {} lp {l:.3} ip {best:.3} nodes {nd}",
                b.p[k],
                s.sets.len() / b.nw
            );
        }
    }
    eprintln!(
        "top 60: mass {mass:.3} lp {lp:.3} ip {ip:.3} nodes {nodes} {:?}; ret {}",
        t.elapsed(),
        info.ret
    );
}

/// The trial (`TRIAL_SETS`): once the root is searched again, floors that
/// raised no candidate on the first sets are given up, and floors that
/// raised one are kept on; the optimum is the same either way.
#[test]
fn floors_that_raise_nothing_on_the_first_sets_are_given_up() {
    // The first gives up after three sets, the second pays on the fifth
    // of its first eleven sets.
    let mut gave_up = 0;
    for (n, density, seed) in [(60, 0.3, 1u64), (60, 0.5, 2)] {
        let inst = instance(n, 70, seed, density, false);
        let b = Renumbered::<2>::new(&inst);
        let all = Bits::<2>::full(inst.n_faults());
        let cfg = crate::ExactConfig {
            switches: Switches {
                incumbent: false,
                ..Default::default()
            },
            ..Default::default()
        };
        let plain = Engine::<2>::new(&b, &cfg, std::time::Instant::now(), all)
            .solve(all, 0, f64::INFINITY, 0)
            .value();
        let mut eng = Engine::<2>::new(&b, &cfg, std::time::Instant::now(), all);
        // As the bound raising does: a trace point, then floors (on the
        // top sets).
        eng.cover_min = 30;
        eng.mark(0.0);
        let v = eng.solve(all, 0, f64::INFINITY, 0).value();
        assert!((v - plain).abs() <= 1e-9 * plain, "{v} vs {plain}");
        assert!(eng.cover_tried >= TRIAL_SETS);
        if eng.cover_paid == 0 {
            assert_eq!(eng.cover_tried, TRIAL_SETS, "density {density} seed {seed}");
            assert_eq!(eng.covered.len() as u64, TRIAL_SETS);
            gave_up += 1;
        } else {
            assert!(
                eng.cover_tried > TRIAL_SETS,
                "density {density} seed {seed}"
            );
        }
    }
    assert_eq!(gave_up, 1);
}
