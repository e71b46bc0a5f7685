//! Limits through the binary: the exact solver's memory limit holds for the
//! whole process (peak resident memory, read from /proc), and a
//! memory-limited run still returns a valid tree with a bound below it.

use std::path::PathBuf;
use std::process::Command;

/// The tests that measure wall time run one at a time (the others in this
/// file would otherwise share the two cores with them and inflate it).
static TIMING: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn timing() -> std::sync::MutexGuard<'static, ()> {
    TIMING.lock().unwrap_or_else(|p| p.into_inner())
}

fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_diagseq"))
}

/// What the process needs besides the solver's store: the binary, the
/// instance, the pair table (80 x 80 x 41 entries of 16 bytes, 4 MiB) and
/// the local search that supplies the incumbent. Measured at 15-18 MiB.
const BASELINE_MB: f64 = 24.0;

#[test]
fn the_exact_memory_limit_holds_for_the_process() {
    let _serial = timing();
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
    for limit in [4u64, 8] {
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

/// Generates the seeded instance `tasks` x `faults` into `dir`.
fn instance(dir: &std::path::Path, tasks: usize, faults: usize) -> PathBuf {
    let o = Command::new(bin())
        .args(["generate", "--seed", "1"])
        .args([
            "--tasks",
            &tasks.to_string(),
            "--faults",
            &faults.to_string(),
        ])
        .arg("--out")
        .arg(dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    dir.join(format!("diag{tasks}x{faults}_1.json"))
}

/// The stated slack of every time limit: 2 % + 0.5 s, for the whole process.
fn slack(limit_s: f64) -> f64 {
    limit_s * 1.02 + 0.5
}

/// The MILP's slack: HiGHS is left behind 0.3 s after the deadline if it
/// has not stopped (a phase of its presolve with no time check); up to
/// 0.35 s over a 3 s limit were seen at 15x30 on this machine (1.45 s
/// before that grace).
fn milp_slack(limit_s: f64) -> f64 {
    limit_s * 1.02 + 1.0
}

/// Runs `solve` with `args`; returns the JSON, stderr and the wall seconds.
fn timed_solve(inst: &std::path::Path, args: &[&str]) -> (serde_json::Value, String, f64) {
    let t = std::time::Instant::now();
    let o = Command::new(bin())
        .arg("solve")
        .arg(inst)
        .arg("--json")
        .args(args)
        .output()
        .unwrap();
    let wall = t.elapsed().as_secs_f64();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{err}");
    (serde_json::from_slice(&o.stdout).unwrap(), err, wall)
}

/// The local-search incumbent is inside the limit: before, it ran first and
/// 200x400 took 47.9 s under a 30 s limit.
#[test]
fn the_exact_time_limit_covers_the_incumbent_at_100x200_and_200x400() {
    let _serial = timing();
    let dir = tempfile::tempdir().unwrap();
    // The search starts after the incumbent's half of the limit and reports
    // a second later: progress is checked where it has time to show.
    for (n, k, limit, progress) in [(100, 200, 4.0, true), (200, 400, 2.0, false)] {
        let inst = instance(dir.path(), n, k);
        let (r, err, wall) = timed_solve(
            &inst,
            &[
                "--method",
                "exact",
                "--time-limit",
                &limit.to_string(),
                "-v",
            ],
        );
        assert!(
            wall <= slack(limit),
            "{n}x{k}: {wall} s for a {limit} s limit"
        );
        assert_eq!(r["status"], "time_limit", "{n}x{k}");
        assert!(r["tree"].is_object() && r["lower_bound"].as_f64().unwrap() > 0.0);
        if !progress {
            continue;
        }
        // -v: progress lines on stderr although it is not a terminal.
        let lines: Vec<&str> = err.lines().filter(|l| l.contains("incumbent")).collect();
        assert!(!lines.is_empty(), "no progress in {err:?}");
        assert!(
            lines[0].contains("bound") && lines[0].contains("gap"),
            "{}",
            lines[0]
        );
        assert!(
            lines[0].contains("states") && lines[0].contains("rss"),
            "{}",
            lines[0]
        );
    }
}

/// An experiment's `heuristic_time_limit` reaches the heuristics (not the
/// fixed sequence): each row says so in its settings and its status, and
/// the whole run keeps the limits. At 60x2000 `ls` and `best` take 6.7 s
/// and 7.7 s without one.
#[test]
fn an_experiment_heuristic_time_limit_stops_the_heuristics() {
    let _serial = timing();
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("big.toml");
    std::fs::write(
        &cfg,
        "name = \"big\"\nseed = 1\nmethods = [\"epc\", \"ls\", \"best\", \"fixed-full\"]\n\
         heuristic_time_limit = 1\n\n[[instances]]\ntasks = 60\nfaults = 2000\ncount = 1\n",
    )
    .unwrap();
    let out = dir.path().join("out");
    let t = std::time::Instant::now();
    let o = Command::new(bin())
        .arg("experiment")
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .args(["--jobs", "1", "-q"])
        .output()
        .unwrap();
    let wall = t.elapsed().as_secs_f64();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Two limited searches, the instance made once per run, EPC and the
    // fixed sequence in well under a second each.
    assert!(wall <= 2.0 * slack(1.0) + 3.0, "{wall} s");
    let text = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let h = r.headers().unwrap().clone();
    let col = |name: &str| h.iter().position(|x| x == name).unwrap();
    let (m, st, se, tm) = (col("method"), col("status"), col("settings"), col("time_s"));
    let mut seen = 0;
    for row in r.records() {
        let row = row.unwrap();
        let limited = row[m] != *"fixed-full";
        assert_eq!(
            row[se].starts_with("time_limit=1"),
            limited,
            "{}: settings {:?}",
            &row[m],
            &row[se]
        );
        if row[m] == *"ls" || row[m] == *"best" {
            assert_eq!(&row[st], "time_limit", "{}", &row[m]);
            let secs: f64 = row[tm].parse().unwrap();
            assert!(secs <= slack(1.0), "{}: {secs} s", &row[m]);
        }
        seen += 1;
    }
    assert_eq!(seen, 4);
}

/// Local search at 4,096 faults: pricing one vertex's tasks builds EPC
/// trees of thousands of faults, and its memo holds over a million sets.
/// Before the clock was read between a large vertex's tasks and the memo
/// freed on a thread of its own, `-t 5` took 5.6-6.2 s.
#[test]
fn local_search_keeps_its_time_limit_at_4096_faults() {
    let _serial = timing();
    let dir = tempfile::tempdir().unwrap();
    let inst = instance(dir.path(), 60, 4096);
    let limit = 5.0;
    let (r, _, _) = timed_solve(&inst, &["--method", "ls", "--time-limit", "5"]);
    let secs = r["time_s"].as_f64().unwrap();
    assert!(secs <= slack(limit), "{secs} s for a {limit} s limit");
    assert!(r["tree"].is_object());
}

#[test]
fn the_scenario_milp_time_limit_holds_at_30x60_and_15x30() {
    let _serial = timing();
    let dir = tempfile::tempdir().unwrap();
    // 30x60: 20 M nonzeros; the model cannot be built and set up by HiGHS in
    // 3 s, so it is not started and the warm start is the answer. 15x30: it
    // is built and HiGHS runs until the limit.
    for (n, k, built) in [(30, 60, 0.0), (15, 30, 1.0)] {
        let inst = instance(dir.path(), n, k);
        let (r, err, wall) = timed_solve(&inst, &["--method", "milp", "--time-limit", "3", "-q"]);
        assert!(wall <= milp_slack(3.0), "{n}x{k}: {wall} s for a 3 s limit");
        assert_eq!(r["status"], "time_limit", "{n}x{k}");
        assert_eq!(r["stats"]["model_built"], built, "{n}x{k}");
        assert!(r["tree"].is_object(), "{n}x{k}: the best tree so far");
        assert!(err.lines().all(|l| !l.contains("incumbent")), "-q: {err}");
    }
}

#[test]
fn a_milp_above_the_memory_limit_is_refused_with_a_clear_message() {
    let _serial = timing();
    let dir = tempfile::tempdir().unwrap();
    let inst = instance(dir.path(), 30, 60);
    let o = Command::new(bin())
        .arg("solve")
        .arg(&inst)
        .args(["--method", "milp", "--memory-limit", "1000"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("needs about") && err.contains("above the memory limit of 1000 MB"),
        "{err}"
    );
}

#[test]
fn a_time_limit_of_1e20_is_a_usage_error_not_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let inst = instance(dir.path(), 5, 6);
    for m in ["exact", "milp", "ls"] {
        let o = Command::new(bin())
            .arg("solve")
            .arg(&inst)
            .args(["--method", m, "--time-limit", "1e20"])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{m}: {err}");
        assert!(
            err.contains("at most 1e9") && !err.contains("panicked"),
            "{m}: {err}"
        );
    }
}

/// Starts `solve` with `args`, the child with SIGINT's default disposition
/// (a test harness or CI shell may ignore it) and stderr piped.
fn spawn_solve(inst: &std::path::Path, args: &[&str]) -> std::process::Child {
    use std::os::unix::process::CommandExt;
    let mut c = Command::new(bin());
    c.arg("solve").arg(inst).arg("--json").args(args);
    c.stdout(std::process::Stdio::piped());
    c.stderr(std::process::Stdio::piped());
    // SAFETY: signal() is async-signal-safe, called between fork and exec.
    unsafe {
        c.pre_exec(|| {
            libc::signal(libc::SIGINT, libc::SIG_DFL);
            Ok(())
        });
    }
    c.spawn().unwrap()
}

/// SIGINT to the child; the result must come within `within` seconds.
fn interrupt(child: std::process::Child, within: f64) -> (Option<i32>, serde_json::Value) {
    let t = std::time::Instant::now();
    // SAFETY: kill with a valid pid and signal.
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let out = child.wait_with_output().unwrap();
    let took = t.elapsed().as_secs_f64();
    assert!(took < within, "{took} s after SIGINT");
    let v = serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!("{e}: {}", String::from_utf8_lossy(&out.stdout));
    });
    (out.status.code(), v)
}

#[test]
fn ctrl_c_during_exact_reports_the_best_tree_as_interrupted_and_exits_130() {
    let _serial = timing();
    use std::io::BufRead;
    let dir = tempfile::tempdir().unwrap();
    let inst = instance(dir.path(), 100, 200);
    let mut child = spawn_solve(&inst, &["--method", "exact", "-v"]);
    // Wait for the search's first progress line: it is past the incumbent.
    let stderr = child.stderr.take().unwrap();
    let mut lines = std::io::BufReader::new(stderr).lines();
    let first = lines.find_map(|l| l.ok().filter(|l| l.contains("incumbent")));
    assert!(first.is_some(), "no progress line");
    std::thread::spawn(move || lines.for_each(drop));
    let (code, r) = interrupt(child, 2.0);
    assert_eq!(code, Some(130));
    assert_eq!(r["status"], "interrupted");
    let (v, lb) = (
        r["value"].as_f64().unwrap(),
        r["lower_bound"].as_f64().unwrap(),
    );
    assert!(r["tree"].is_object() && 0.0 < lb && lb <= v, "{lb} {v}");
}

#[test]
fn ctrl_c_during_the_milp_reports_the_incumbent_as_interrupted_and_exits_130() {
    let _serial = timing();
    let dir = tempfile::tempdir().unwrap();
    let inst = instance(dir.path(), 15, 30);
    // Past building (about 0.5 s), inside HiGHS's presolve: at 2.5 s in a
    // phase with time checks, at 3.5 s (here) in its enumeration, which has
    // none and ran 1.5 s; HiGHS is then left behind after a 0.3 s grace.
    for ms in [2500, 3500] {
        let child = spawn_solve(&inst, &["--method", "milp", "-q"]);
        std::thread::sleep(std::time::Duration::from_millis(ms));
        let (code, r) = interrupt(child, 1.5);
        assert_eq!(code, Some(130), "{ms} ms");
        assert_eq!(r["status"], "interrupted", "{ms} ms");
        assert!(r["tree"].is_object() && r["value"].is_number(), "{ms} ms");
    }
}

#[test]
fn solver_log_is_refused_where_it_does_not_apply() {
    let dir = tempfile::tempdir().unwrap();
    let inst = instance(dir.path(), 5, 6);
    for (args, says, code) in [
        (
            &["--method", "exact", "--solver-log"][..],
            "--method exact",
            2,
        ),
        (
            &["--method", "milp", "--solver-log", "--json"][..],
            "--json",
            2,
        ),
    ] {
        let o = Command::new(bin())
            .arg("solve")
            .arg(&inst)
            .args(args)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(code), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("--solver-log") && err.contains(says), "{err}");
    }
}
