//! Local search (with its EPC start), EPC at scale and rollout on generated
//! instances; the medians over 10 instances per size are printed by
//! `diagseq bench --method ls|epc|rollout`.
use criterion::{criterion_group, criterion_main, Criterion};
use diagseq_core::generator::{generate, GeneratorConfig};
use diagseq_search::{epc, ls, rollout, Operators, RolloutConfig};

fn bench(c: &mut Criterion) {
    for (n, k) in [(10, 10), (25, 40), (40, 80), (100, 200)] {
        let inst = generate(&GeneratorConfig::new(n, k, 1), 1).unwrap();
        c.bench_function(&format!("ls {n}x{k}"), |b| {
            b.iter(|| ls(&inst, Operators::default()))
        });
    }
    for (n, k) in [(100, 200), (1000, 2000)] {
        let inst = generate(&GeneratorConfig::new(n, k, 1), 1).unwrap();
        c.bench_function(&format!("epc {n}x{k}"), |b| b.iter(|| epc(&inst)));
    }
    for (n, k) in [(10, 10), (25, 40)] {
        let inst = generate(&GeneratorConfig::new(n, k, 1), 1).unwrap();
        c.bench_function(&format!("rollout {n}x{k}"), |b| {
            b.iter(|| rollout(&inst, RolloutConfig::default()))
        });
    }
}

criterion_group! { name = benches; config = Criterion::default().sample_size(10); targets = bench }
criterion_main!(benches);
