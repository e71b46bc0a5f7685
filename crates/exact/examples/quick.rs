use diagseq_core::generator::{generate, GeneratorConfig};
use diagseq_exact::{solve, ExactConfig};
fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    let (n, k, c) = (args[0], args[1], args[2]);
    let mut times = vec![];
    for i in 1..=c {
        let inst = generate(&GeneratorConfig::new(n, k, 1), i).unwrap();
        let t = std::time::Instant::now();
        let o = solve(&inst, &ExactConfig::default());
        let dt = t.elapsed().as_secs_f64();
        times.push(dt);
        println!(
            "{} {:?} v={:.4} lb={:.4} {:.4}s exp={} stored={}",
            inst.name(),
            o.status,
            o.value.unwrap(),
            o.lower_bound.unwrap(),
            dt,
            o.stats["states_expanded"],
            o.stats["states_stored"]
        );
    }
    times.sort_by(|a, b| a.total_cmp(b));
    println!("median {:.5}", times[times.len() / 2]);
}
