//! The exact solver on generated instances (no incumbent); the medians over
//! 10 instances per size are printed by `diagseq bench --method exact`.
use criterion::{criterion_group, criterion_main, Criterion};
use diagseq_core::generator::{generate, GeneratorConfig};
use diagseq_exact::{solve, ExactConfig};

fn bench(c: &mut Criterion) {
    for (n, k) in [(10, 10), (25, 40)] {
        let inst = generate(&GeneratorConfig::new(n, k, 1), 1).unwrap();
        c.bench_function(&format!("exact {n}x{k}"), |b| {
            b.iter(|| solve(&inst, &ExactConfig::default()))
        });
    }
}

criterion_group! { name = benches; config = Criterion::default().sample_size(10); targets = bench }
criterion_main!(benches);
