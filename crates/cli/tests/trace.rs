//! `solve --trace` and its plot, `--threads 2` for exact and the bench's
//! new columns, through the binary.

mod common;

use common::bin;
use std::process::Command;

fn generate(dir: &std::path::Path, n: &str, k: &str, seed: &str) -> std::path::PathBuf {
    let o = Command::new(bin())
        .args(["generate", "--tasks", n, "--faults", k, "--seed", seed])
        .arg("--out")
        .arg(dir)
        .output()
        .unwrap();
    assert!(o.status.success());
    dir.join(format!("diag{n}x{k}_1.json"))
}

#[test]
fn a_trace_ends_at_the_result_and_plots_as_two_charts() {
    let dir = tempfile::tempdir().unwrap();
    let inst = generate(dir.path(), "40", "80", "9");
    let trace = dir.path().join("t.csv");
    let o = Command::new(bin())
        .arg("solve")
        .arg(&inst)
        .args(["-m", "exact", "-t", "3", "--json", "-q", "--trace"])
        .arg(&trace)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let csv = std::fs::read_to_string(&trace).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "time_s,incumbent,bound,gap_percent");
    // About a row per second of the exact search, then the result's.
    assert!(lines.len() >= 2, "{csv}");
    let last: Vec<f64> = lines[lines.len() - 1]
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    let (v, lb) = (
        r["value"].as_f64().unwrap(),
        r["lower_bound"].as_f64().unwrap(),
    );
    assert!(
        (last[1] - v).abs() <= 1e-6 * v && (last[2] - lb).abs() <= 1e-6 * v,
        "{csv}"
    );
    // The bound column never decreases.
    let bounds: Vec<f64> = lines[1..]
        .iter()
        .filter_map(|l| l.split(',').nth(2)?.parse().ok())
        .collect();
    assert!(bounds.windows(2).all(|w| w[1] >= w[0] - 1e-9), "{csv}");
    let out = dir.path().join("plots");
    let o = Command::new(bin())
        .arg("plot")
        .arg(&trace)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let svg = std::fs::read_to_string(out.join("t.svg")).unwrap();
    assert!(svg.contains("incumbent") && svg.contains("lower bound"));
    assert!(out.join("t-gap.png").exists());
}

#[test]
fn trace_rows_reach_the_file_while_the_solve_runs() {
    let dir = tempfile::tempdir().unwrap();
    let inst = generate(dir.path(), "40", "80", "9");
    let trace = dir.path().join("live.csv");
    let mut child = Command::new(bin())
        .arg("solve")
        .arg(&inst)
        .args(["-m", "exact", "-t", "4", "-q", "--trace"])
        .arg(&trace)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // The header and at least one progress row, read while the solve runs.
    let mut seen = None;
    let begun = std::time::Instant::now();
    while begun.elapsed() < std::time::Duration::from_secs(60) {
        let running = child.try_wait().unwrap().is_none();
        let text = std::fs::read_to_string(&trace).unwrap_or_default();
        if !running {
            break;
        }
        if text.lines().count() >= 2 && text.ends_with('\n') {
            seen = Some(text);
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let status = child.wait().unwrap();
    assert!(status.success());
    let seen = seen.expect("no trace row was in the file before the solve ended");
    assert!(
        seen.starts_with("time_s,incumbent,bound,gap_percent\n"),
        "{seen}"
    );
    let last = std::fs::read_to_string(&trace).unwrap();
    assert!(
        last.starts_with(&seen),
        "{seen}\nis not a prefix of\n{last}"
    );
    assert!(last.lines().count() > seen.lines().count(), "{last}");
}

/// A usage error: exit 2 (as clap's), one line naming the flag, no panic.
fn refused(args: &[&str], expect: &[&str]) {
    let err = common::usage_error(args, expect);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
}

#[test]
fn trace_and_threads_are_refused_where_they_do_not_apply() {
    let dir = tempfile::tempdir().unwrap();
    let inst = generate(dir.path(), "6", "6", "1");
    let i = inst.to_str().unwrap();
    let t = dir.path().join("t.csv");
    refused(
        &["solve", i, "-m", "ls", "--trace", t.to_str().unwrap()],
        &["--trace", "exact and milp"],
    );
    assert!(!t.exists(), "no trace file after a refusal");
    refused(
        &["solve", i, "-m", "exact", "--threads", "3"],
        &["--threads 3", "1 or 2"],
    );
    let m = dir.path().join("m.txt");
    refused(
        &[
            "solve",
            i,
            "-m",
            "milp",
            "--write-model",
            m.to_str().unwrap(),
        ],
        &["--write-model", "m.txt", ".mps or .lp"],
    );
    assert!(!m.exists());
}

/// A method that refuses the instance leaves an old trace as it was.
#[test]
fn a_refused_instance_leaves_an_old_trace_untouched() {
    let dir = tempfile::tempdir().unwrap();
    let examples = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let t = dir.path().join("old.csv");
    let old = "time_s,incumbent,bound,gap_percent\n0.000,8.0,7.0,12.5\n";
    std::fs::write(&t, old).unwrap();
    // The scenario MILP has no stationary tasks (pcb-poses has one).
    common::fails_cleanly(
        &[
            "solve",
            examples.join("pcb-poses.json").to_str().unwrap(),
            "-m",
            "milp",
            "--trace",
            t.to_str().unwrap(),
        ],
        &["does not support", "stationary"],
    );
    assert_eq!(std::fs::read_to_string(&t).unwrap(), old);
}

#[test]
fn bench_refuses_a_flag_its_method_ignores_naming_both() {
    for (method, flag, value, to) in [
        ("epc", "--threads", Some("2"), "exact and milp"),
        ("ls", "--memory-limit", Some("100"), "exact and milp"),
        ("rollout", "--no-incumbent", None, "exact"),
        ("fixed-full", "--time-limit", Some("1"), "fixed sequences"),
    ] {
        let mut args = vec![
            "bench",
            "--method",
            method,
            "--sizes",
            "5x5",
            "--instances",
            "1",
            flag,
        ];
        args.extend(value);
        let o = Command::new(bin()).args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        let want = format!("{flag} does not apply to --method {method}");
        assert!(err.contains(&want) && err.contains(to), "{args:?}: {err}");
        assert!(o.stdout.is_empty(), "nothing printed before the refusal");
    }
    // Where the flag applies, it runs.
    let o = Command::new(bin())
        .args([
            "bench",
            "--method",
            "exact",
            "--sizes",
            "5x5",
            "--instances",
            "1",
        ])
        .args(["--repeat", "1", "--threads", "2", "--no-incumbent"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn two_exact_threads_give_the_single_thread_optimum() {
    let dir = tempfile::tempdir().unwrap();
    let inst = generate(dir.path(), "12", "20", "2");
    let solve = |threads: &str| -> serde_json::Value {
        let o = Command::new(bin())
            .arg("solve")
            .arg(&inst)
            .args(["-m", "exact", "--json", "-q", "--threads", threads])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let (one, two) = (solve("1"), solve("2"));
    assert_eq!(two["status"], "optimal");
    let (a, b) = (
        one["value"].as_f64().unwrap(),
        two["value"].as_f64().unwrap(),
    );
    assert!((a - b).abs() <= 1e-9 * a, "{a} vs {b}");
    assert_eq!(two["stats"]["threads"], 2.0);
}

#[test]
fn bench_prints_the_median_gap_of_a_time_limited_exact_run() {
    let o = Command::new(bin())
        .args([
            "bench",
            "--method",
            "exact",
            "--sizes",
            "30x60",
            "--instances",
            "2",
        ])
        .args([
            "--repeat",
            "1",
            "--time-limit",
            "0.5",
            "--fail-density",
            "0.1",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.lines().any(|l| l.trim_end().ends_with("median_gap_%")),
        "{out}"
    );
    let row = out
        .lines()
        .find(|l| l.trim_start().starts_with("30x60"))
        .unwrap();
    let cols: Vec<&str> = row.split_whitespace().collect();
    let (max, median): (f64, f64) = (cols[5].parse().unwrap(), cols[7].parse().unwrap());
    assert!(median > 0.0 && median <= max, "{row}");
}
