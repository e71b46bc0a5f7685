//! Nothing silently reused, lost or overrun, through the `diagseq` binary:
//! generated files are not overwritten by another seed, experiment folders
//! of another config are refused, merge conflicts are errors, config typos
//! are errors, limits are validated at the edge, a closed pipe ends quietly,
//! outputs are checked before solving, and a tree of another instance is
//! named as such.

use std::io::Read;
use std::path::Path;
use std::process::{Command, Output, Stdio};

mod common;
use common::{bin, fails_cleanly};

fn run(args: &[&str]) -> Output {
    Command::new(bin()).args(args).output().unwrap()
}

fn s(p: &Path) -> String {
    p.to_str().unwrap().to_string()
}

/// A usage error: exit 2 (clap), the message naming the flag and value.
fn usage_error(args: &[&str], expect: &[&str]) {
    let err = common::usage_error(args, expect);
    assert!(
        !err.contains("'-- "),
        "{args:?}: clap's misleading tip: {err}"
    );
}

#[test]
fn generate_never_overwrites_another_seeds_instance_without_force() {
    let dir = tempfile::tempdir().unwrap();
    let out = s(&dir.path().join("gen"));
    let gen = |seed: &str, extra: &[&str]| {
        let mut a = vec![
            "generate", "-n", "6", "-k", "6", "--seed", seed, "--out", &out,
        ];
        a.extend_from_slice(extra);
        run(&a)
    };
    assert!(gen("1", &[]).status.success());
    let file = dir.path().join("gen/diag6x6_1.json");
    let first = std::fs::read(&file).unwrap();
    // The same seed again: identical bytes, fine.
    assert!(gen("1", &[]).status.success());
    // Another seed: refused, the file untouched.
    let o = gen("2", &[]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("diag6x6_1.json") && err.contains("--force"),
        "{err}"
    );
    assert_eq!(std::fs::read(&file).unwrap(), first);
    // Another generator setting is another instance too.
    assert_eq!(gen("1", &["--fail-density", "0.5"]).status.code(), Some(1));
    // --force replaces it.
    assert!(gen("2", &["--force"]).status.success());
    assert_ne!(std::fs::read(&file).unwrap(), first);
}

const CONFIG: &str = "name = \"t\"\nseed = SEED\nmethods = [\"epc\", \"ls\"]\nmilp_time_limit = 5\n\n[[instances]]\ntasks = 5\nfaults = 6\ncount = 2\n";

#[test]
fn an_experiment_folder_of_another_config_is_refused_not_mixed() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let out = s(&d.join("out"));
    let cfg = |name: &str, text: String| {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        s(&p)
    };
    let c3 = cfg("seed3.toml", CONFIG.replace("SEED", "3"));
    let c4 = cfg("seed4.toml", CONFIG.replace("SEED", "4"));
    // Off a terminal (a Slurm log), one line per finished run.
    let o = run(&["experiment", &c3, "--out", &out, "--jobs", "0"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    for i in 1..=4 {
        assert!(
            err.contains(&format!("[{i}/4] diag5x6_")),
            "no line for run {i}: {err}"
        );
    }
    assert!(
        err.contains(" epc: value ") && err.contains(", heuristic, "),
        "{err}"
    );
    let csv = d.join("out/runs.csv");
    let before = std::fs::read(&csv).unwrap();
    // The same config again: everything is done, nothing rerun.
    let o = run(&["experiment", &c3, "--out", &out]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("0 to go"));
    // Another seed into the same folder: refused, the CSV untouched.
    fails_cleanly(
        &["experiment", &c4, "--out", &out],
        &["runs.csv", "another config"],
    );
    assert_eq!(std::fs::read(&csv).unwrap(), before);
    // Another exact time limit is another run of exact: refused likewise.
    let ce = cfg(
        "exact.toml",
        CONFIG
            .replace("SEED", "3")
            .replace("\"ls\"]", "\"ls\", \"exact\"]"),
    );
    let oe = s(&d.join("oe"));
    assert!(run(&["experiment", &ce, "--out", &oe, "-q"])
        .status
        .success());
    fails_cleanly(
        &["experiment", &ce, "--out", &oe, "--time-limit", "30"],
        &["another config"],
    );
    // So is a heuristics' time limit for the local search.
    fails_cleanly(
        &[
            "experiment",
            &c3,
            "--out",
            &out,
            "--heuristic-time-limit",
            "30",
        ],
        &["another config"],
    );
    assert_eq!(std::fs::read(&csv).unwrap(), before);
}

#[test]
fn merge_refuses_conflicting_rows_and_joins_identical_ones() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cfgp = d.join("c.toml");
    std::fs::write(&cfgp, CONFIG.replace("SEED", "5")).unwrap();
    let out = d.join("a");
    assert!(run(&["experiment", &s(&cfgp), "--out", &s(&out), "-q"])
        .status
        .success());
    let a = out.join("runs.csv");
    let text = std::fs::read_to_string(&a).unwrap();
    // The same rows with other times merge into one copy.
    let b = d.join("b.csv");
    std::fs::write(&b, &text).unwrap();
    let merged = d.join("m.csv");
    let o = run(&["merge", &s(&a), &s(&b), "--out", &s(&merged)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        std::fs::read_to_string(&merged).unwrap().lines().count(),
        text.lines().count()
    );
    // A row whose value differs is a conflict naming both files.
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let header: Vec<&str> = lines[0].split(',').collect();
    let vi = header.iter().position(|&h| h == "value").unwrap();
    let mut cells: Vec<String> = lines[1].split(',').map(String::from).collect();
    cells[vi] = "1234.5".into();
    lines[1] = cells.join(",");
    let c = d.join("c.csv");
    std::fs::write(&c, lines.join("\n") + "\n").unwrap();
    let merged2 = d.join("m2.csv");
    fails_cleanly(
        &["merge", &s(&a), &s(&c), "--out", &s(&merged2)],
        &[&s(&a), &s(&c), "conflicting"],
    );
    assert!(!merged2.exists());
}

#[test]
fn config_typos_and_bad_limits_are_refused_naming_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cases = [
        (
            "typo",
            CONFIG.replace("milp_time_limit", "milp_time_limt"),
            "milp_time_limt",
        ),
        (
            "negative",
            CONFIG.replace("milp_time_limit = 5", "milp_time_limit = -5"),
            "milp_time_limit = -5",
        ),
        (
            "huge",
            CONFIG.replace("milp_time_limit = 5", "milp_time_limit = 1e20"),
            "milp_time_limit",
        ),
        (
            "exact0",
            CONFIG.replace("milp_time_limit = 5", "exact_time_limit = 0"),
            "exact_time_limit = 0",
        ),
        (
            "heuristic0",
            CONFIG.replace("milp_time_limit = 5", "heuristic_time_limit = 0"),
            "heuristic_time_limit = 0",
        ),
        (
            "block_typo",
            CONFIG.replace("count = 2", "count = 2\ncuont = 3"),
            "cuont",
        ),
        (
            "warm",
            CONFIG.replace("milp_time_limit = 5", "milp_warm_start = \"lss\""),
            "lss",
        ),
    ];
    for (name, text, expect) in cases {
        let cfg = d.join(format!("{name}.toml"));
        std::fs::write(&cfg, text.replace("SEED", "1")).unwrap();
        let out = d.join(format!("out-{name}"));
        fails_cleanly(&["experiment", &s(&cfg), "--out", &s(&out)], &[expect]);
        assert!(!out.join("runs.csv").exists(), "{name}: a CSV was started");
    }
}

#[test]
fn limits_and_options_are_checked_at_the_edge_without_a_panic() {
    let pcb = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/pcb4.json");
    for v in ["1e20", "-1", "0", "nan", "inf", "abc"] {
        usage_error(
            &["solve", pcb, "-m", "exact", "--time-limit", v],
            &["--time-limit", v],
        );
        usage_error(
            &["solve", pcb, "-m", "milp", "--time-limit", v],
            &["--time-limit", v],
        );
    }
    usage_error(
        &["experiment", "x.toml", "--milp-time-limit", "1e20"],
        &["1e20"],
    );
    usage_error(
        &["solve", pcb, "-m", "exact", "--memory-limit", "-3"],
        &["-3"],
    );
    usage_error(&["solve", pcb, "-m", "lss"], &["lss", "expected one of"]);
    // Generator settings out of range are usage errors too, before any file.
    for (flag, v) in [
        ("--fail-density", "0"),
        ("--fail-density", "1"),
        ("--fault-rate", "0"),
        ("--fault-rate", "1.5"),
        ("--max-faults", "0"),
    ] {
        let mut a = vec![
            "generate",
            "-n",
            "5",
            "-k",
            "5",
            "-s",
            "1",
            "-o",
            "/nonexistent/x",
        ];
        a.extend([flag, v]);
        if flag == "--fault-rate" {
            a.extend(["--max-faults", "2"]);
        }
        usage_error(&a, &[flag, v]);
    }
    usage_error(
        &["solve", pcb, "-m", "milp", "--model", "scenaro"],
        &["scenaro"],
    );
    // Options that do not apply to the method are errors naming it.
    for (method, flag, value) in [
        ("exact", "--model", Some("scenario")),
        ("exact", "--write-model", Some("m.lp")),
        ("fixed-full", "--time-limit", Some("5")),
        ("epc", "--no-cache", None),
        ("exact", "--warm-start", Some("ls")),
        ("milp", "--operators", Some("duplication")),
    ] {
        let mut a = vec!["solve", pcb, "-m", method, flag];
        a.extend(value);
        usage_error(&a, &[flag, method]);
    }
}

#[test]
fn a_closed_pipe_ends_the_program_quietly() {
    let pcb = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/pcb4.json");
    let tree = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/pcb4.tree.json");
    for args in [
        vec!["solve", pcb, "-m", "exact"],
        vec!["evaluate", pcb, tree],
    ] {
        let (err, status) = with_closed_stdout(&args);
        assert!(
            !err.contains("panicked") && !err.contains("Broken pipe"),
            "{args:?}: {err}"
        );
        assert_ne!(status.code(), Some(101), "{args:?}");
    }
}

#[test]
fn a_closed_stdout_never_costs_the_tree_file_or_the_trace() {
    let dir = tempfile::tempdir().unwrap();
    let gen = s(&dir.path().join("mf"));
    let o = run(&[
        "generate",
        "-n",
        "6",
        "-k",
        "6",
        "-s",
        "3",
        "--max-faults",
        "2",
        "-o",
        &gen,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let inst = format!("{gen}/diag6x6_1.json");
    for json in [false, true] {
        let tree = dir.path().join(format!("out/t{json}.json"));
        let trace = dir.path().join(format!("out/t{json}.csv"));
        let mut args = vec![
            "solve".to_string(),
            inst.clone(),
            "-m".into(),
            "exact".into(),
            "-o".into(),
            s(&tree),
            "--trace".into(),
            s(&trace),
        ];
        if json {
            args.push("--json".into());
        }
        // The report is lost (exit by SIGPIPE), the files must not be.
        let (err, _) = with_closed_stdout(&args);
        assert!(!err.contains("panicked"), "{err}");
        assert!(tree.exists(), "--json {json}: no tree file: {err}");
        let e = run(&["evaluate", &inst, &s(&tree), "--json"]);
        assert!(e.status.success(), "{}", String::from_utf8_lossy(&e.stderr));
        let csv = std::fs::read_to_string(&trace).unwrap();
        let last = csv.lines().last().unwrap();
        assert!(
            csv.lines().count() >= 2 && !last.contains(",,"),
            "the final row is missing: {csv}"
        );
    }
    // A study's CSV and chart, written at its end, outlive a reader that
    // stopped early: the table is dropped, the study goes on.
    let csv = dir.path().join("out/study.csv");
    let plots = dir.path().join("out/plots");
    let args = [
        "single-fault-cost",
        &inst,
        "--csv",
        &s(&csv),
        "--plot",
        &s(&plots),
    ];
    let (err, status) = with_closed_stdout(&args);
    assert!(status.success(), "{status:?}: {err}");
    // stderr closed too: its "wrote" lines dropped, no panic.
    std::fs::remove_file(&csv).unwrap();
    let mut child = spawn_piped(&args);
    drop(child.stdout.take());
    drop(child.stderr.take());
    let status = child.wait().unwrap();
    assert!(status.success(), "{status:?}");
    let rows = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(rows.lines().count(), 2, "header and one row: {rows}");
    assert!(rows.contains("diag6x6_1"), "{rows}");
    assert!(std::fs::read_dir(&plots).unwrap().count() >= 1);
    // validate --repair-out, the same way.
    let pcb = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/pcb4.json");
    let fixed = dir.path().join("out/closure.json");
    let mut child = Command::new(bin())
        .args(["validate", pcb, "--repair-out", &s(&fixed)])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    child.wait().unwrap();
    let v = run(&["validate", &s(&fixed)]);
    assert!(v.status.success(), "{}", String::from_utf8_lossy(&v.stderr));
}

#[test]
fn outputs_are_checked_before_solving_and_nothing_is_half_written() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let pcb = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/pcb4.json");
    // A missing folder is created (as for every command) and the result printed.
    let t = d.join("new/dir/t.json");
    let o = run(&["solve", pcb, "-m", "exact", "--tree-out", &s(&t)]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).contains("6.375"));
    assert!(t.exists());
    // A path under a regular file cannot be written: refused before solving.
    let file = d.join("afile");
    std::fs::write(&file, "x").unwrap();
    let bad = s(&file.join("t.json"));
    fails_cleanly(&["solve", pcb, "-m", "exact", "--tree-out", &bad], &[&bad]);
    usage_error(
        &[
            "solve",
            pcb,
            "-m",
            "fixed-full",
            "--tree-out",
            &s(&d.join("f.json")),
        ],
        &["fixed-full"],
    );
    assert!(!d.join("f.json").exists());
    // convert: the second output is unwritable, so the first is not written.
    let sig = d.join("a.csv");
    fails_cleanly(
        &[
            "convert",
            pcb,
            "--signatures",
            &s(&sig),
            "--durations",
            &bad,
        ],
        &[&bad],
    );
    assert!(!sig.exists(), "convert wrote the signatures before failing");
    let png = d.join("x/t.png");
    let tree = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/pcb4.tree.json");
    assert!(run(&["draw", pcb, tree, "--out", &s(&png)])
        .status
        .success());
    fails_cleanly(
        &["draw", pcb, tree, "--out", &s(&file.join("t.png"))],
        &["t.png"],
    );
}

#[test]
fn a_tree_of_another_instance_is_named_as_such() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let gen = s(&d.join("g"));
    assert!(
        run(&["generate", "-n", "5", "-k", "5", "--seed", "1", "-c", "2", "--out", &gen])
            .status
            .success()
    );
    let (i1, i2) = (
        format!("{gen}/diag5x5_1.json"),
        format!("{gen}/diag5x5_2.json"),
    );
    let t1 = s(&d.join("t1.json"));
    assert!(run(&["solve", &i1, "-m", "ls", "-o", &t1]).status.success());
    fails_cleanly(
        &["evaluate", &i2, &t1],
        &["diag5x5_1", "diag5x5_2", "--ignore-name"],
    );
    assert!(run(&["evaluate", &i1, &t1]).status.success());
}

#[test]
fn report_of_an_empty_csv_is_an_error_like_plot() {
    let dir = tempfile::tempdir().unwrap();
    let empty = dir.path().join("empty.csv");
    std::fs::write(&empty, "").unwrap();
    fails_cleanly(&["report", &s(&empty)], &["no rows"]);
    fails_cleanly(
        &["plot", &s(&empty), "--out", &s(&dir.path().join("p"))],
        &["no rows"],
    );
}

/// Runs the binary with `args`, its stdout closed before the first line
/// (as `| head -0` does): its stderr and exit status.
fn with_closed_stdout<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> (String, std::process::ExitStatus) {
    let mut child = spawn_piped(args);
    drop(child.stdout.take());
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    (err, child.wait().unwrap())
}

/// Starts the binary with `args`, its stdout and stderr piped to the test.
fn spawn_piped<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> std::process::Child {
    Command::new(bin())
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}
