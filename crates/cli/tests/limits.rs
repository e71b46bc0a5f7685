//! Limits through the binary: the exact solver's memory limit holds for the
//! whole process (peak resident memory, read from /proc), and a
//! memory-limited run still returns a valid tree with a bound below it.

use std::path::PathBuf;
use std::process::Command;

fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_diagseq"))
}

/// What the process needs besides the solver's store: the binary, the
/// instance, the pair table (80 x 80 x 41 entries of 16 bytes, 4 MiB) and
/// the local search that supplies the incumbent. Measured at 15-18 MiB.
const BASELINE_MB: f64 = 24.0;

#[test]
fn the_exact_memory_limit_holds_for_the_process() {
    let dir = tempfile::tempdir().unwrap();
    let o = Command::new(bin())
        .args(["generate", "--tasks", "40", "--faults", "80", "--seed", "1"])
        .arg("--out")
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(o.status.success());
    let inst = dir.path().join("diag40x80_1.json");
    let solve = |limit: Option<u64>| -> serde_json::Value {
        let mut c = Command::new(bin());
        c.arg("solve")
            .arg(&inst)
            .args(["--method", "exact", "--json"]);
        if let Some(l) = limit {
            c.args(["--memory-limit", &l.to_string()]);
        }
        let o = c.output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let free = solve(None);
    assert_eq!(free["status"], "optimal");
    let free_rss = free["stats"]["peak_rss_mb"].as_f64().unwrap();
    let optimum = free["value"].as_f64().unwrap();
    for limit in [8u64, 32] {
        let r = solve(Some(limit));
        assert_eq!(r["status"], "memory_limit", "limit {limit} MiB");
        let rss = r["stats"]["peak_rss_mb"].as_f64().unwrap();
        assert!(
            rss <= limit as f64 + BASELINE_MB,
            "limit {limit} MiB: peak RSS {rss} MiB"
        );
        assert!(rss < free_rss, "{rss} MiB limited vs {free_rss} MiB free");
        let (v, lb) = (
            r["value"].as_f64().unwrap(),
            r["lower_bound"].as_f64().unwrap(),
        );
        assert!(
            lb <= optimum * (1.0 + 1e-9) && optimum <= v * (1.0 + 1e-9),
            "{lb} {optimum} {v}"
        );
        assert!(
            r["tree"].is_object(),
            "a memory-limited run still returns its tree"
        );
    }
}
