//! The incremental local search against the straightforward one it
//! replaced (kept as `reference::local_search_reference`): the same moves,
//! so the same tree, the same value to the bit and the same counters, on
//! plain instances and on compiled pose and stationary instances.

mod common;

use common::{cases, compiled, user_data};
use diagseq_core::generator::{generate, GeneratorConfig};
use diagseq_core::Instance;
use diagseq_search::reference::local_search_reference;
use diagseq_search::{local_search, ls, Epc, Operators};

fn same(inst: &Instance, ops: Operators) {
    let mut e1 = Epc::new(inst);
    let (t1, _) = e1.tree();
    let (a, va, sa) = local_search(inst, t1, ops, &mut e1);
    let mut e2 = Epc::new(inst);
    let (t2, _) = e2.tree();
    let (b, vb, sb) = local_search_reference(inst, t2, ops, &mut e2);
    let name = format!("{} {}", inst.name(), ops.method_name());
    assert_eq!(a.canonical(), b.canonical(), "{name}: trees differ");
    assert_eq!(va.to_bits(), vb.to_bits(), "{name}: {va} vs {vb}");
    assert_eq!(sa, sb, "{name}: counters differ");
}

#[test]
fn same_local_optima_as_the_full_re_pricing_on_random_instances() {
    let all = ["duplication", "regeneration", "both"].map(|o| Operators::parse(o).unwrap());
    for (n, k, count) in [
        (4, 8, 10),
        (8, 8, 10),
        (10, 10, 10),
        (15, 25, 6),
        (25, 40, 4),
    ] {
        for index in 1..=count {
            let inst = generate(&GeneratorConfig::new(n, k, 77), index).unwrap();
            for ops in all {
                same(&inst, ops);
            }
        }
    }
}

#[test]
fn same_local_optima_beyond_128_faults_and_on_sparse_signatures() {
    for (n, k, density) in [(40, 80, 0.3), (30, 60, 0.1), (60, 150, 0.3), (30, 60, 0.6)] {
        let mut cfg = GeneratorConfig::new(n, k, 5);
        cfg.fail_density = density;
        let inst = generate(&cfg, 1).unwrap();
        same(&inst, Operators::default());
    }
}

#[test]
fn incremental_local_search_equals_the_full_re_pricing_with_poses_and_stationary_tasks() {
    let all = ["duplication", "regeneration", "both"].map(|o| Operators::parse(o).unwrap());
    let mut reposed = 0;
    for (n, st, poses, k, seed) in [(6, 2, 3, 12, 1), (8, 2, 3, 20, 2), (10, 3, 2, 30, 3)]
        .into_iter()
        .chain(
            cases(30)
                .into_iter()
                .map(|(n, s, p, k, seed)| (n, s, p, k, seed + 100)),
        )
    {
        let inst = compiled(&user_data(n, st, poses, k, seed));
        for ops in all {
            same(&inst, ops);
        }
        let out = ls(&inst, Operators::parse("regeneration").unwrap());
        reposed += out.stats.get("improvements_repose").copied().unwrap_or(0.0) as usize;
    }
    assert!(reposed > 0, "no re-pose move was ever taken");
}
