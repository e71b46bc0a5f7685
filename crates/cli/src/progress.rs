//! Progress lines on stderr for long solves (exact search, MILP): about
//! every second the incumbent, the global bound, the gap, states stored or
//! MILP nodes, memory and the elapsed time. On by default when stderr is a
//! terminal, with `-v/--verbose` otherwise; `-q/--quiet` silences it.

use diagseq_core::{Progress, ProgressSink};
use std::io::IsTerminal;
use std::sync::Arc;

/// The sink for the solve's configuration, or None when progress is off.
pub(crate) fn sink(verbose: bool, quiet: bool) -> Option<ProgressSink> {
    let on = !quiet && (verbose || std::io::stderr().is_terminal());
    on.then(|| Arc::new(|p: &Progress| eprintln!("{}", line(p, rss_mb()))) as ProgressSink)
}

/// The process's resident memory now, MB (Linux; None elsewhere).
fn rss_mb() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmRSS:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

/// A count in engineering notation: 950, 12.3k, 4.56M.
fn count(n: u64) -> String {
    match n {
        0..=9_999 => n.to_string(),
        10_000..=9_999_999 => format!("{:.1}k", n as f64 / 1e3),
        _ => format!("{:.2}M", n as f64 / 1e6),
    }
}

/// One progress line.
pub(crate) fn line(p: &Progress, rss_mb: Option<f64>) -> String {
    let num = |x: Option<f64>| x.map_or("–".to_string(), |v| format!("{v:.6}"));
    let mut s = format!(
        "[{:>7.1} s] incumbent {}  bound {}  gap {}",
        p.elapsed.as_secs_f64(),
        num(p.incumbent),
        num(p.bound),
        p.gap()
            .map_or("–".to_string(), |g| format!("{:.2} %", 100.0 * g)),
    );
    if let Some(n) = p.states {
        s += &format!("  states {}", count(n));
    }
    if let Some(n) = p.nodes {
        s += &format!("  nodes {}", count(n));
    }
    if let Some(b) = p.store_bytes {
        s += &format!("  store {:.0} MB", b as f64 / (1024.0 * 1024.0));
    }
    if let Some(m) = rss_mb {
        s += &format!("  rss {m:.0} MB");
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn a_line_shows_incumbent_bound_gap_and_sizes() {
        let p = Progress {
            elapsed: Duration::from_millis(12_340),
            incumbent: Some(10.0),
            bound: Some(9.0),
            states: Some(123_456),
            store_bytes: Some(64 << 20),
            ..Default::default()
        };
        let l = line(&p, Some(80.2));
        assert_eq!(
            l,
            "[   12.3 s] incumbent 10.000000  bound 9.000000  gap 10.00 %  states 123.5k  store 64 MB  rss 80 MB"
        );
        let none = line(&Progress::default(), None);
        assert!(none.contains("incumbent –  bound –  gap –"), "{none}");
    }
}
