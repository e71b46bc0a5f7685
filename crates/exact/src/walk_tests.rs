//! The walk bound: never above the exact cost of a set below a task (the
//! plain recursion of the crate docs, memoised), on sparse, dense, m = 2
//! and pose instances, and well above the per-move bound where the
//! positions lie in a plane.

use crate::bits::Bits;
use crate::bounds::Renumbered;
use crate::cover::tests::{instance_with, plain_w, subsets};
use crate::Switches;
use diagseq_core::generator::{generate, GeneratorConfig};

/// The most faults any task splitting `set` puts on its smaller side.
fn peel_of(b: &Renumbered<1>, set: &Bits<1>) -> usize {
    let n = set.len();
    (0..b.n)
        .map(|i| {
            let f = set.and(&b.fails[i]).len();
            if f == 0 || f == n {
                0
            } else {
                f.min(n - f) as usize
            }
        })
        .max()
        .unwrap_or(0)
}

/// Checks, for every set S of `sets` and task q splitting S, both sides g
/// of S below q (children): the walk bound, and g's static bound below q
/// with it, at most the DP value of g from q's position. Returns (pairs,
/// pairs where the walk bound raised the child's static bound).
fn check(b: &Renumbered<1>, sets: &[Bits<1>], label: &str) -> (usize, usize) {
    let sw = Switches::default();
    let off = Switches {
        walk_bound: false,
        ..sw
    };
    let mut memo = std::collections::HashMap::new();
    let (mut pairs, mut above) = (0, 0);
    for &parent in sets {
        let info = b.state_info(&parent, &off);
        for q in 0..b.n {
            let Some(pos) = b.robotic_pos(q) else {
                continue;
            };
            let fails = parent.and(&b.fails[q]);
            if fails == Bits::EMPTY || fails == parent {
                continue;
            }
            for g in [fails, parent.and_not(&fails)] {
                let n = g.len() as usize;
                if n < 2 {
                    continue;
                }
                let v = plain_w(b, g, pos, &mut memo);
                for p in [usize::MAX, peel_of(b, &g)] {
                    let w = b.walk_bound(&g, n, p, &sw, q);
                    assert!(
                        w <= v * (1.0 + 1e-12),
                        "{label}: set {g:?} below task {q} (peel {p}): walk {w} > exact {v}"
                    );
                }
                let before = b.child_lower_bound(&g, q, &info, &off, None);
                let after = b.child_lower_bound(&g, q, &info, &sw, None);
                assert!(
                    after >= before && after <= v * (1.0 + 1e-12),
                    "{label}: set {g:?} below task {q}: {before} {after} {v}"
                );
                if after > before * (1.0 + 1e-9) {
                    above += 1;
                }
                pairs += 1;
            }
        }
    }
    (pairs, above)
}

#[test]
fn every_walk_bound_is_at_most_the_exact_cost_below_its_task() {
    let mut total = 0;
    for seed in 0..48u64 {
        let density = [0.1, 0.2, 0.3, 0.5][seed as usize % 4];
        let m2 = seed % 5 == 4;
        let (n, k) = if m2 { (6, 5) } else { (7, 10) };
        let inst = instance_with(n, k, seed, density, m2, 0);
        let b = Renumbered::<1>::new(&inst);
        assert!(
            b.walk.is_some(),
            "seed {seed}: no walk table without stationary tasks"
        );
        let sets = subsets::<1>(inst.n_faults(), seed, 20);
        let (pairs, _) = check(&b, &sets, &format!("seed {seed} density {density} m2 {m2}"));
        total += pairs;
    }
    assert!(total > 5000, "only {total} pairs checked");
}

#[test]
fn the_walk_bound_is_admissible_on_compiled_poses() {
    let mut total = 0;
    for seed in 0..24u64 {
        let mut g = GeneratorConfig::new(4 + (seed % 3) as usize, 8, seed);
        g.pose_model = Some(diagseq_core::generator::extend::PoseModel::new(
            1 + (seed % 3) as usize,
        ));
        let (compiled, _) = generate(&g, 1).unwrap().compile_poses().unwrap();
        let b = Renumbered::<1>::new(&compiled);
        let sets = subsets::<1>(compiled.n_faults(), seed, 20);
        let (pairs, _) = check(&b, &sets, &format!("poses seed {seed}"));
        total += pairs;
    }
    assert!(total > 2000, "only {total} pairs checked");
}

#[test]
fn the_walk_bound_is_admissible_with_stationary_tasks() {
    // Software tasks on the path: a fixed duration each, the robot stays.
    let (mut total, mut above) = (0, 0);
    for seed in 0..32u64 {
        let density = [0.1, 0.3, 0.5][seed as usize % 3];
        let inst = instance_with(6, 9, seed, density, false, 1 + (seed % 3) as usize);
        let b = Renumbered::<1>::new(&inst);
        assert!(b.has_stationary);
        let sets = subsets::<1>(inst.n_faults(), seed, 20);
        let (pairs, a) = check(&b, &sets, &format!("stationary seed {seed}"));
        total += pairs;
        above += a;
    }
    assert!(total > 2000, "only {total} pairs checked");
    // It acts there too.
    assert!(above * 4 >= total, "raised {above} of {total}");
}

#[test]
fn on_the_generators_plane_the_walk_bound_raises_most_child_bounds() {
    // Dense 12x16 instances (tasks in a plane, instrument changeovers):
    // the walk raises most children's static bounds, never above the DP.
    let (mut pairs, mut above) = (0, 0);
    for seed in 0..6u64 {
        let inst = generate(&GeneratorConfig::new(12, 16, seed), 1).unwrap();
        let b = Renumbered::<1>::new(&inst);
        let sets = subsets::<1>(16, seed, 10);
        let (p, a) = check(&b, &sets, &format!("12x16 seed {seed}"));
        pairs += p;
        above += a;
    }
    assert!(pairs > 500 && above * 2 >= pairs, "{above} of {pairs}");
}

#[test]
fn priors_over_thirty_orders_of_magnitude_do_not_round_the_bound_above_the_cost() {
    // Three faults of prior 1e-30 beside 0.1, 0.2 and 0.7, moves of 0 on
    // one chain and 1e6 elsewhere (a review's counterexample): with each
    // L_t taken as the mass less the largest priors, the walk bound below
    // task q came to 1.1e-10 against an exact cost of 8e-24.
    let c = 1e6;
    // Tasks q, v, w1, w2, s1, s2; faults e, a, b, c, x, y, z.
    let sigs = [
        "100000", "000010", "000001", "000000", "011000", "010000", "000100",
    ];
    let p = [0.0, 1e-30, 1e-30, 1e-30, 0.1, 0.2, 0.7];
    let mut d = vec![vec![c; 7]; 7];
    for (i, row) in d.iter_mut().enumerate() {
        row[i] = 0.0;
    }
    d[1][2] = 0.0; // q -> v
    d[2][3] = 0.0; // v -> w1
    d[2][4] = 0.0; // v -> w2
    for t in [2, 3, 4] {
        d[t][0] = 0.0; // home from v, w1, w2
    }
    let inst = diagseq_core::instance::build::instance("spread", &sigs, &p, d).unwrap();
    let b = Renumbered::<1>::new(&inst);
    let (pairs, _) = check(&b, &[Bits::<1>::full(7)], "spread priors");
    assert!(pairs >= 6, "{pairs}");
}

/// The least sum_k p_k f(d_k) over depth vectors of a binary tree (d_k >=
/// 1, Kraft) with at most `cap(t)` faults at depth <= t, by a DP over
/// (faults placed, free slots) level by level; `desc`: the priors,
/// descending; f(d) = f1 + incr[0] + ... + incr[d - 2], constant past the
/// increments given.
fn kraft_dp(desc: &[f64], f1: f64, incr: &[f64], cap: impl Fn(usize) -> usize) -> f64 {
    let n = desc.len();
    let w = n + 1;
    let mut s = vec![0.0; w];
    for i in 0..n {
        s[i + 1] = s[i] + desc[i];
    }
    let inf = f64::INFINITY;
    let mut cur = vec![inf; w * w];
    cur[2.min(n)] = 0.0;
    let (mut best, mut fd) = (inf, f1);
    for d in 1..n {
        if d == n - 1 {
            // The deepest level: every fault left ends here.
            for i in 0..n {
                for a in 1..=n - i {
                    best = best.min(cur[i * w + a] + (s[n] - s[i]) * fd);
                }
            }
            break;
        }
        // Leaves at level d, one at a time: (i, a) -> (i + 1, a - 1).
        for i in 1..=n {
            for a in 0..=n - i {
                let v = cur[(i - 1) * w + a + 1] + desc[i - 1] * fd;
                if v < cur[i * w + a] {
                    cur[i * w + a] = v;
                }
            }
        }
        if n <= cap(d) {
            best = best.min(cur[n * w]);
        }
        let mut next = vec![inf; w * w];
        for i in 0..n.min(cap(d) + 1) {
            for a in 1..=n - i {
                let na = (2 * a).min(n - i);
                next[i * w + na] = next[i * w + na].min(cur[i * w + a]);
            }
        }
        cur = next;
        fd += incr.get(d - 1).copied().unwrap_or(0.0);
    }
    best
}

/// The fractional knapsack the Kraft relaxation prices, solved exactly by
/// sorting its items: (fault k at depth <= t) for t = 1..d-1 saves r_t p_k
/// at Kraft weight 2^-(t+1).
fn kraft_lp_sorted(desc: &[f64], incr: &[f64], cap: impl Fn(usize) -> usize) -> f64 {
    let n = desc.len();
    let d = (n - 1).min(incr.len() + 1);
    let mass: f64 = desc.iter().sum();
    let mut v: f64 = incr[..d - 1].iter().map(|r| r * mass).sum();
    let mut items = vec![];
    for t in 1..d {
        for &p in desc.iter().take(cap(t).min(n)) {
            let wgt = 0.5f64.powi(t as i32 + 1);
            items.push((incr[t - 1] * p / wgt, incr[t - 1] * p, wgt));
        }
    }
    items.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut budget = 1.0 - n as f64 * 0.5f64.powi(n as i32 - 1);
    for (_, sav, wgt) in items {
        let take = (budget / wgt).clamp(0.0, 1.0);
        v -= sav * take;
        budget -= wgt * take;
    }
    v
}

/// The Kraft relaxation's inputs for increments `incr`: the row of
/// [`Walk::lp_row`] (g', cumulative r') of a one-task table.
fn lp_row_of(incr: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let s = incr.len().min(super::LP_LEVELS);
    let mut g = vec![0.0; s];
    let mut m = f64::INFINITY;
    for t in (1..=s).rev() {
        m = m.min(incr[t - 1] / super::pow2_neg(t + 1));
        g[t - 1] = m;
    }
    let mut cum = vec![0.0; s + 1];
    for t in 1..=s {
        cum[t] = cum[t - 1] + g[t - 1] * super::pow2_neg(t + 1);
    }
    (g, cum)
}

#[test]
fn the_kraft_relaxation_is_at_most_the_best_depth_profile_and_near_its_lp() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let (mut cases, mut near) = (0, 0);
    for case in 0..3000 {
        let n = rng.gen_range(4..=28usize);
        let mut asc: Vec<f64> = (0..n).map(|_| rng.gen::<f64>().powi(3) + 1e-3).collect();
        asc.sort_by(f64::total_cmp);
        let mass: f64 = asc.iter().sum();
        let desc: Vec<f64> = asc.iter().rev().copied().collect();
        // Half the cases: increments that may fall by more than half from
        // one level to the next (the relaxation then lowers them).
        let wild = case % 2 == 0;
        let mut incr = vec![];
        let mut r: f64 = rng.gen_range(0.2..2.0);
        for _ in 0..rng.gen_range(1..n + 3) {
            incr.push(r);
            r = if wild {
                rng.gen_range(0.0..3.0)
            } else {
                (r * rng.gen_range(0.6..1.6)).max(0.05)
            };
        }
        let peel = rng.gen_range(1..=n / 2);
        let kraft = case % 3 != 0 || peel * 6 >= n;
        // The caps N_t of the Huffman terms (module bounds).
        let mut caps = vec![];
        let mut shed = 0usize;
        for t in 1..63usize {
            shed += peel.min(1 << (t - 1));
            let c = (shed + 1).min(1 << t);
            if c >= n {
                break;
            }
            caps.push(c);
        }
        let cap = |t: usize| -> usize {
            if kraft {
                1usize << t.min(62)
            } else {
                caps.get(t - 1).copied().unwrap_or(usize::MAX)
            }
        };
        let (g, cum) = lp_row_of(&incr);
        let row = (&g[..], &cum[..]);
        let got = super::kraft_term(&asc, mass, row, &caps, kraft, f64::NEG_INFINITY, 4);
        // With a floor the steps stop once the relaxation cannot pass it:
        // the larger of the two is then still at least the full value.
        let floor = got * rng.gen_range(0.5..1.5);
        let cut = super::kraft_term(&asc, mass, row, &caps, kraft, floor, 4);
        assert!(
            cut <= got + 1e-12 * got.abs() && cut.max(floor) >= got,
            "case {case}"
        );
        // The search's setting (the first guess only): at most the steps'.
        let first = super::kraft_term(
            &asc,
            mass,
            row,
            &caps,
            kraft,
            f64::NEG_INFINITY,
            super::LP_STEPS,
        );
        assert!(
            first <= got + 1e-12 * got.abs(),
            "case {case}: {first} above {got}"
        );
        let dp = kraft_dp(&desc, 0.0, &incr, cap);
        let lp = kraft_lp_sorted(&desc, &incr, cap);
        assert!(
            got <= lp + 1e-12 * lp.max(1.0) && lp <= dp + 1e-9 * dp.max(1.0),
            "case {case}: relaxation {got}, its LP {lp}, best profile {dp}"
        );
        if !wild {
            cases += 1;
            if got >= lp * (1.0 - 0.01) {
                near += 1;
            }
        }
    }
    // Four cutting-plane steps reach the LP within 1 % on almost every set
    // (1,497 of these 1,500).
    assert!(near * 100 >= cases * 99, "{near} of {cases} within 1 %");
}
