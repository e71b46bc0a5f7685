use diagseq_core::generator::{generate, GeneratorConfig};
use diagseq_search::{epc, ls, Operators};
fn main() {
    for (n, k, count) in [(10, 10, 10), (25, 40, 10), (40, 80, 10), (50, 100, 10), (100, 200, 10), (200, 400, 3)] {
        for i in 1..=count {
            let inst = generate(&GeneratorConfig::new(n, k, 1), i).unwrap();
            let e = epc(&inst);
            for ops in ["duplication", "regeneration", "both"] {
                if n >= 100 && ops != "both" { continue; }
                let o = ls(&inst, Operators::parse(ops).unwrap());
                let t = o.tree.unwrap().canonical();
                println!("{} {} epc={:?} ls={:?} iters={} tree={:?}", inst.name(), ops, e.value.unwrap(), o.value.unwrap(), o.stats["iterations"], t.vertices().iter().map(|v| format!("{v:?}")).collect::<Vec<_>>().join(";").len());
            }
        }
    }
}
