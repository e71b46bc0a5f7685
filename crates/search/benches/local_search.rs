//! Local search (with its EPC start) on generated instances; the medians over
//! 10 instances per size are printed by `diagseq bench --method ls`.
use criterion::{criterion_group, criterion_main, Criterion};
use diagseq_core::generator::{generate, GeneratorConfig};
use diagseq_search::{ls, Operators};

fn bench(c: &mut Criterion) {
    for (n, k) in [(10, 10), (25, 40), (40, 80)] {
        let inst = generate(&GeneratorConfig::new(n, k, 1), 1).unwrap();
        c.bench_function(&format!("ls {n}x{k}"), |b| {
            b.iter(|| ls(&inst, Operators::default()))
        });
    }
}

criterion_group! { name = benches; config = Criterion::default().sample_size(10); targets = bench }
criterion_main!(benches);
