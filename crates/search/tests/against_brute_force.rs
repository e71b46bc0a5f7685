//! Local search against the brute-force optimum on small random instances.

use diagseq_core::generator::{generate, GeneratorConfig};
use diagseq_core::oracle::brute_force;
use diagseq_search::{epc, ls, Operators};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(60))]
    #[test]
    fn local_search_is_never_below_the_optimum_and_never_worse_than_its_start(
        n in 2usize..=6, k in 2usize..=6, seed in 0u64..1000
    ) {
        prop_assume!(k <= 1 << n);
        let inst = generate(&GeneratorConfig::new(n, k, seed), 1).unwrap();
        let (opt, _) = brute_force(&inst).unwrap();
        let e = epc(&inst);
        for ops in ["duplication", "regeneration", "both"] {
            let mut out = ls(&inst, Operators::parse(ops).unwrap());
            out.verify(&inst, 1e-9).unwrap();
            let v = out.value.unwrap();
            prop_assert!(v >= opt - 1e-9 * opt.max(1.0), "{ops}: {v} < optimum {opt}");
            prop_assert!(v <= e.value.unwrap() + 1e-9, "{ops}: {v} worse than EPC");
        }
    }
}
