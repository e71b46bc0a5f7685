//! The depth terms of the Huffman bound against a direct computation.

use super::*;
use diagseq_core::generator::{generate, GeneratorConfig};

/// L_t = the mass of all but the `cap(t)` largest priors, straight from
/// the definition (priors sorted descending).
fn reference(priors: &[f64], incr: &[f64], cap: impl Fn(usize) -> usize) -> (f64, f64) {
    let mut p = priors.to_vec();
    p.sort_by(|a, b| b.total_cmp(a));
    let (mut extra, mut sum_l) = (0.0, 0.0);
    for t in 1..62 {
        let c = cap(t);
        if c >= p.len() {
            break;
        }
        let l: f64 = p[c..].iter().sum();
        sum_l += l;
        if t >= 2 {
            extra += incr.get(t - 2).copied().unwrap_or(0.0) * l;
        }
    }
    (extra, sum_l)
}

#[test]
fn the_depth_terms_use_the_mass_beyond_the_largest_priors_at_each_depth() {
    for seed in 0..40u64 {
        let k = 9 + (seed as usize * 7) % 100;
        let mut g = GeneratorConfig::new(12, k, seed);
        g.fail_density = 0.2;
        let inst = generate(&g, 1).unwrap();
        let b = Renumbered::<2>::new(&inst);
        let all = Bits::<2>::full(k);
        let incr: Vec<f64> = (0..8).map(|m| 0.1 * (m + 1) as f64).collect();
        for peel in [usize::MAX, 1, 3, 7] {
            let (mass, h, extra) = b.huffman(&all, &incr, peel);
            // The split-size caps where the set has more than
            // SPLIT_MIN_RATIO faults per peeled fault, else Kraft's.
            let split = peel.saturating_mul(SPLIT_MIN_RATIO) < k;
            let cap = |t: usize| {
                let shed: usize = (0..t).map(|v| peel.min(1 << v)).sum();
                if split {
                    (shed + 1).min(1 << t)
                } else {
                    1 << t
                }
            };
            let (want, sum_l) = reference(&b.p, &incr, cap);
            assert!((mass - 1.0).abs() < 1e-9);
            assert!(
                (extra - want).abs() < 1e-9,
                "k {k} peel {peel}: {extra} vs {want}"
            );
            assert!(h + 1e-12 >= mass + sum_l, "k {k} peel {peel}");
        }
    }
}

#[test]
fn the_three_fault_huffman_shortcut_equals_the_queue_merge() {
    let mut g = GeneratorConfig::new(10, 30, 7);
    g.alpha = 0.3;
    let inst = generate(&g, 1).unwrap();
    let b = Renumbered::<1>::new(&inst);
    let incr = [0.5, 0.25];
    for x in 0..30 {
        for y in x + 1..30 {
            for z in y + 1..30 {
                let mut set = Bits::<1>::EMPTY;
                for k in [x, y, z] {
                    set.insert(k);
                }
                for peel in [1, 2, usize::MAX] {
                    let queues = b.huffman_queues(&set, &incr, peel);
                    assert_eq!(b.huffman3(&set), queues, "{x} {y} {z} peel {peel}");
                }
            }
        }
    }
}

/// The similarity bound runs up to a mean split share of 0.26 on at most
/// 128 faults, and up to 0.15 above (SIMILARITY_MAX_FAULTS).
#[test]
fn the_similarity_threshold_is_narrower_above_128_faults() {
    let runs = |k: usize, density: f64| {
        let mut cfg = GeneratorConfig::new(30, k, 1);
        cfg.fail_density = density;
        let inst = generate(&cfg, 1).unwrap();
        Renumbered::<3>::new(&inst).similarity
    };
    assert!(runs(100, 0.2), "no similarity at density 0.2, 100 faults");
    assert!(runs(150, 0.1), "no similarity at density 0.1, 150 faults");
    assert!(!runs(150, 0.2), "similarity at density 0.2, 150 faults");
    assert!(!runs(100, 0.3), "similarity at density 0.3, 100 faults");
}
