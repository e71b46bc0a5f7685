//! The bad-input battery, through the `diagseq` binary: each case gets a
//! one-line error naming the problem, a non-zero exit, no panic, and no
//! output file left behind.

use std::path::Path;
use std::process::Command;

mod common;
use common::{bin, fails_cleanly, usage_error};

const GOOD: &str = r#"{"name": "g", "tasks": ["A", "B"],
 "faults": [{"name": "ok", "probability": 0.5, "signature": "00"},
            {"name": "x", "probability": 0.3, "signature": "01"},
            {"name": "dead", "probability": 0.2, "signature": "11"}],
 "durations": [[0, 1, 2], [1, 0, 1.5], [2, 1.5, 0]]}"#;

/// The path of an example file of the repository.
fn example(name: &str) -> String {
    format!("{}/../../examples/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// Writes GOOD into `dir` as g.json.
fn good_instance(dir: &Path) -> std::path::PathBuf {
    let inst = dir.join("g.json");
    std::fs::write(&inst, GOOD).unwrap();
    inst
}

fn run_bad(dir: &Path, name: &str, text: &str, expect: &str) {
    let inst = dir.join(format!("{name}.json"));
    std::fs::write(&inst, text).unwrap();
    let tree_out = dir.join(format!("{name}.tree.json"));
    let (i, t) = (inst.to_str().unwrap(), tree_out.to_str().unwrap());
    fails_cleanly(
        &["solve", i, "--method", "ls", "--tree-out", t],
        &[expect, i],
    );
    assert!(!tree_out.exists(), "{name}: output file left behind");
}

#[test]
fn every_kind_of_bad_instance_gets_a_one_line_error_and_a_non_zero_exit() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cases: Vec<(&str, String, &str)> = vec![
        ("malformed", "{\"name\": ".into(), "EOF while parsing"),
        ("missing", GOOD.replace("\"durations\"", "\"durationz\""), "durations"),
        ("wrong_type", GOOD.replace("\"probability\": 0.3", "\"probability\": \"0.3\""), "faults[1].probability"),
        ("infinite", GOOD.replace("[1, 0, 1.5]", "[1e999, 0, 1.5]"), "durations"),
        ("negative_duration", GOOD.replace("[1, 0, 1.5]", "[-1, 0, 1.5]"), "durations[1][0] = -1"),
        // finite, but sums of such moves overflow to inf
        ("huge_duration", GOOD.replace("[1, 0, 1.5]", "[1e308, 0, 1.5]"), "durations[1][0] = 1e308: must be a number from 0 to 1e12"),
        ("wrong_size", GOOD.replace(", [2, 1.5, 0]]", "]"), "durations: has 2 rows"),
        ("ragged", GOOD.replace("[1, 0, 1.5]", "[1, 0]"), "durations[1]: has 2 values"),
        ("sig_length", GOOD.replace("\"01\"", "\"011\""), "faults[1].signature"),
        ("sig_char", GOOD.replace("\"01\"", "\"0y\""), "expected '0' or '1'"),
        ("dup_task", GOOD.replace("[\"A\", \"B\"]", "[\"A\", \"A\"]"), "\"A\" is used twice"),
        ("dup_fault", GOOD.replace("\"name\": \"x\"", "\"name\": \"ok\""), "\"ok\" is used twice"),
        ("same_signature", GOOD.replace("\"01\"", "\"00\""), "\"ok\" and \"x\" have the same signature"),
        ("sum", GOOD.replace("0.3", "0.4"), "sum to 1.1"),
        ("negative_p", GOOD.replace("0.5", "-0.5").replace("0.3", "1.3"), "faults[0].probability = -0.5"),
        (
            "too_many_faults",
            r#"{"name": "t", "tasks": ["A"], "faults": [{"name": "a", "probability": 0.5, "signature": "0"},
               {"name": "b", "probability": 0.25, "signature": "1"}, {"name": "c", "probability": 0.25, "signature": "1"}],
               "durations": [[0, 1], [1, 0]]}"#
                .into(),
            "K <= 2^N",
        ),
        ("no_tasks", r#"{"name": "t", "tasks": [], "faults": [{"name": "a", "probability": 1, "signature": ""}], "durations": [[0]]}"#.into(), "tasks: the list is empty"),
        ("no_faults", r#"{"name": "t", "tasks": ["A"], "faults": [], "durations": [[0, 1], [1, 0]]}"#.into(), "faults: the list is empty"),
    ];
    for (name, text, expect) in &cases {
        run_bad(d, name, text, expect);
    }
    // A missing file.
    let out = Command::new(bin())
        .args(["validate", "/no/such/file.json"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("/no/such/file.json"));
}

#[test]
fn bad_trees_are_rejected_naming_the_vertex() {
    let dir = tempfile::tempdir().unwrap();
    let inst = good_instance(dir.path());
    let cases = [
        (
            r#"{"tree": {"task": "Z", "pass": {"fault": "ok"}, "fail": {"fault": "x"}}}"#,
            "unknown task \"Z\"",
        ),
        (
            r#"{"tree": {"task": "B", "pass": {"fault": "nope"}, "fail": {"fault": "x"}}}"#,
            "unknown fault \"nope\"",
        ),
        (
            r#"{"tree": {"task": "B", "pass": {"fault": "ok"}, "fail": {"task": "B", "pass": {"fault": "x"}, "fail": {"fault": "dead"}}}}"#,
            "repeats on its path",
        ),
        (
            r#"{"tree": {"task": "B", "pass": {"task": "A", "pass": {"fault": "ok"}, "fail": {"fault": "ok"}}, "fail": {"task": "A", "pass": {"fault": "x"}, "fail": {"fault": "dead"}}}}"#,
            "is redundant",
        ),
        (
            r#"{"tree": {"task": "B", "pass": {"fault": "ok"}, "fail": {"fault": "x"}}}"#,
            "a leaf is missing",
        ),
        (
            r#"{"tree": {"task": "B", "pass": {"fault": "ok"}}}"#,
            "has no \"fail\" child",
        ),
    ];
    for (i, (tree, expect)) in cases.iter().enumerate() {
        let t = dir.path().join(format!("t{i}.json"));
        std::fs::write(&t, tree).unwrap();
        let out = Command::new(bin())
            .args(["evaluate", inst.to_str().unwrap(), t.to_str().unwrap()])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "case {i}");
        assert!(
            err.contains(expect) && err.contains("tree"),
            "case {i}: {err}"
        );
        assert!(!err.contains("panicked"));
    }
}

#[test]
fn a_single_fault_is_solved_as_one_leaf_of_duration_zero() {
    let dir = tempfile::tempdir().unwrap();
    let inst = dir.path().join("one.json");
    std::fs::write(
        &inst,
        r#"{"name": "one", "tasks": ["A"], "faults": [{"name": "f", "probability": 1, "signature": "0"}], "durations": [[0, 1], [1, 0]]}"#,
    )
    .unwrap();
    for m in ["epc", "ls", "exact", "fixed-stop"] {
        let out = Command::new(bin())
            .args(["solve", inst.to_str().unwrap(), "--method", m, "--json"])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{m}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(v["value"], 0.0, "{m}");
        assert_eq!(v["tree"]["fault"], "f", "{m}");
    }
}

#[test]
fn generate_writes_identical_bytes_for_the_same_seed_and_evaluate_json_agrees_with_solve() {
    let dir = tempfile::tempdir().unwrap();
    for sub in ["a", "b"] {
        let out = Command::new(bin())
            .args([
                "generate", "--tasks", "6", "--faults", "7", "--seed", "42", "--count", "2",
                "--out",
            ])
            .arg(dir.path().join(sub))
            .output()
            .unwrap();
        assert!(out.status.success());
    }
    let a = std::fs::read(dir.path().join("a/diag6x7_2.json")).unwrap();
    let b = std::fs::read(dir.path().join("b/diag6x7_2.json")).unwrap();
    assert_eq!(a, b);
    let inst = dir.path().join("a/diag6x7_2.json");
    let tree = dir.path().join("t.json");
    let s = Command::new(bin())
        .args([
            "solve",
            inst.to_str().unwrap(),
            "--method",
            "exact",
            "--json",
            "--tree-out",
            tree.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let sv: serde_json::Value = serde_json::from_slice(&s.stdout).unwrap();
    let e = Command::new(bin())
        .args([
            "evaluate",
            inst.to_str().unwrap(),
            tree.to_str().unwrap(),
            "--json",
        ])
        .output()
        .unwrap();
    let ev: serde_json::Value = serde_json::from_slice(&e.stdout).unwrap();
    assert_eq!(sv["value"], ev["expected_duration"]);
    assert_eq!(sv["status"], "optimal");
}

#[test]
fn nan_literals_unreadable_paths_and_bad_csv_headers_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let s = |p: &Path| p.to_str().unwrap().to_string();
    // JSON has no NaN: the literal is a parse error at its position.
    let nan = d.join("nan.json");
    std::fs::write(&nan, GOOD.replace("[1, 0, 1.5]", "[NaN, 0, 1.5]")).unwrap();
    fails_cleanly(&["validate", &s(&nan)], &[&s(&nan), "line 5"]);
    // A directory where a file is expected.
    fails_cleanly(&["validate", &s(d)], &[&s(d)]);

    // The CSV pair: a signature table whose header lacks "probability".
    let sig = d.join("s.csv");
    let dur = d.join("d.csv");
    std::fs::write(&sig, "fault,prob,A,B\nok,0.5,0,0\nx,0.5,0,1\n").unwrap();
    std::fs::write(&dur, "from,home,A,B\nhome,0,1,2\nA,1,0,1\nB,2,1,0\n").unwrap();
    let out = d.join("out.json");
    let (sig_s, dur_s, out_s) = (s(&sig), s(&dur), s(&out));
    let convert = |expect: &[&str]| {
        let args = [
            "convert",
            "--signatures",
            &sig_s,
            "--durations",
            &dur_s,
            "--out",
            &out_s,
        ];
        fails_cleanly(&args, expect);
    };
    convert(&[&s(&sig), "probability"]);
    assert!(!out.exists(), "no output file left behind");
    // A duration matrix whose header names other tasks.
    std::fs::write(&sig, "fault,probability,A,B\nok,0.5,0,0\nx,0.5,0,1\n").unwrap();
    std::fs::write(&dur, "from,home,A,C\nhome,0,1,2\nA,1,0,1\nC,2,1,0\n").unwrap();
    convert(&[&s(&dur)]);
    assert!(!out.exists(), "no output file left behind");

    // A result CSV with a bad header, for report, plot and merge.
    let runs = d.join("runs.csv");
    std::fs::write(&runs, "instance,method,valu\nx,ls,1\n").unwrap();
    fails_cleanly(&["report", &s(&runs)], &[&s(&runs)]);
    let plots = d.join("plots");
    fails_cleanly(&["plot", &s(&runs), "--out", &s(&plots)], &[&s(&runs)]);
    let merged = d.join("merged.csv");
    fails_cleanly(&["merge", &s(&runs), "--out", &s(&merged)], &[&s(&runs)]);
    assert!(!merged.exists(), "no output file left behind");
    // A bad value: its line, column and value are named.
    std::fs::write(
        &runs,
        "instance,tasks,faults,seed,method,value,lower_bound,status,time_s\nx,3,3,1,ls,abc,,heuristic,0.1\n",
    )
    .unwrap();
    fails_cleanly(
        &["report", &s(&runs)],
        &[&s(&runs), "line 2", "column value = \"abc\""],
    );
}

#[test]
fn bad_experiment_configs_are_refused_before_any_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cases = [
        ("syntax", "name = \"x\"\nseed = \n", "TOML"),
        ("method", "name = \"x\"\nseed = 1\nmethods = [\"lss\"]\n[[instances]]\ntasks = 4\nfaults = 4\ncount = 1\n", "lss"),
        ("size", "name = \"x\"\nseed = 1\nmethods = [\"ls\"]\n[[instances]]\ntasks = 2\nfaults = 9\ncount = 1\n", "instances[0] (tasks = 2, faults = 9)"),
    ];
    for (name, text, expect) in cases {
        let cfg = d.join(format!("{name}.toml"));
        std::fs::write(&cfg, text).unwrap();
        let out = d.join(format!("out-{name}"));
        let args = [
            "experiment",
            cfg.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        fails_cleanly(&args, &[expect, cfg.to_str().unwrap()]);
        assert!(!out.join("runs.csv").exists(), "{name}: a CSV was started");
    }
}

#[test]
fn an_output_never_replaces_an_input_file() {
    let dir = tempfile::tempdir().unwrap();
    let inst = good_instance(dir.path());
    let i = inst.to_str().unwrap();
    // the same file under another spelling is caught too
    let other = dir.path().join(".").join("g.json");
    let o = other.to_str().unwrap();
    for args in [
        vec!["solve", i, "-m", "ls", "-o", o],
        vec!["solve", i, "-m", "exact", "--trace", i],
        vec!["validate", i, "--repair-out", o],
    ] {
        fails_cleanly(&args, &["is the input file"]);
        assert_eq!(std::fs::read_to_string(&inst).unwrap(), GOOD, "{args:?}");
    }
}

#[test]
fn options_that_contradict_the_method_are_usage_errors() {
    let dir = tempfile::tempdir().unwrap();
    let inst = good_instance(dir.path());
    let i = inst.to_str().unwrap();
    for (args, expect) in [
        (
            vec!["solve", i, "-m", "milp-sg", "--model", "scenario"],
            "--model does not apply to --method milp-sg",
        ),
        (
            vec!["solve", i, "-m", "ls-dup", "--operators", "regeneration"],
            "--operators does not apply to --method ls-dup",
        ),
        (
            vec!["solve", i, "-m", "rollout:leaf=7,leaf=3"],
            "rollout parameter leaf is given twice",
        ),
        (
            vec!["solve", i, "-m", "milp", "--state-cap", "1"],
            "--state-cap does not apply to --method milp",
        ),
    ] {
        usage_error(&args, &[expect]);
    }
    // The state-graph model takes it, by either name.
    for args in [
        vec!["solve", i, "-m", "milp-sg", "--state-cap", "1000", "-q"],
        vec![
            "solve",
            i,
            "-m",
            "milp",
            "--model",
            "state-graph",
            "--state-cap",
            "1000",
            "-q",
        ],
    ] {
        let o = Command::new(bin()).args(&args).output().unwrap();
        assert!(
            o.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
}

#[test]
fn an_output_path_that_cannot_be_a_file_is_refused_before_the_work() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let inst = good_instance(d);
    let i = inst.to_str().unwrap();
    let file = d.join("afile");
    std::fs::write(&file, "x").unwrap();
    let folder = format!("{}/", d.join("newdir").display());
    let under_file = d.join("afile").join("pp");
    let u = under_file.to_str().unwrap();
    // An instance the study accepts, so that only --plot can stop it.
    let poses = example("pcb-poses.json");
    for (args, expect) in [
        (
            vec!["solve", i, "-m", "ls", "-o", &folder],
            "names a folder, not a file",
        ),
        (
            vec!["expand", i, "--out", &folder],
            "names a folder, not a file",
        ),
        (vec!["pose-savings", &poses, "--plot", u], "--plot"),
    ] {
        let err = fails_cleanly(&args, &[expect]);
        // Refused before any work: nothing printed, nothing written.
        assert!(!err.contains("panicked"), "{err}");
        assert!(!d.join("newdir").exists(), "{args:?}");
    }
    let o = Command::new(bin())
        .args(["pose-savings", &poses, "--plot", u])
        .output()
        .unwrap();
    assert!(
        o.stdout.is_empty(),
        "the study printed before refusing its --plot"
    );
}

#[test]
fn generate_refuses_rates_that_make_outcomes_meaningless_and_convert_names_the_bad_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("u");
    let o = out.to_str().unwrap();
    let args = [
        "generate",
        "-n",
        "5",
        "-k",
        "5",
        "-s",
        "1",
        "--uncertain",
        "0.1",
        "--false-alarm",
        "0.5",
        "--missed-detection",
        "0.5",
        "-o",
        o,
    ];
    // a parameter out of range: a usage error, said once, on one line
    let err = usage_error(&args, &[]);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert_eq!(
        err.matches("--false-alarm 0.5 plus --missed-detection 0.5 must be below 1")
            .count(),
        1,
        "{err}"
    );
    assert!(!out.exists(), "a folder was left behind");
    // a bad duration is reported in the durations file, not the signatures
    let (s, d) = (dir.path().join("s.csv"), dir.path().join("d.csv"));
    std::fs::write(&s, "fault,probability,A\nok,0.5,0\nx,0.5,1\n").unwrap();
    std::fs::write(&d, "from,home,A\nhome,0,-2\nA,1,0\n").unwrap();
    let json = dir.path().join("back.json");
    let (ss, ds, js) = (
        s.to_str().unwrap(),
        d.to_str().unwrap(),
        json.to_str().unwrap(),
    );
    let err = fails_cleanly(
        &["convert", "--signatures", ss, "--durations", ds, "-o", js],
        &[ds, "= -2"],
    );
    assert!(!err.contains(ss), "{err}");
    assert!(!json.exists());
}

#[test]
fn a_tree_nested_one_level_per_task_of_a_large_instance_is_read_without_overflow() {
    // 15,000 levels: more than the main thread's stack held (about 12,000)
    let dir = tempfile::tempdir().unwrap();
    let inst = good_instance(dir.path());
    let depth = 15_000;
    let mut tree = String::from(r#"{"instance": "g", "tree": "#);
    for _ in 0..depth {
        tree.push_str(r#"{"task": "A", "pass": "#);
    }
    tree.push_str(r#"{"fault": "ok"}"#);
    for _ in 0..depth {
        tree.push_str(r#", "fail": {"fault": "x"}}"#);
    }
    tree.push('}');
    let t = dir.path().join("deep.json");
    std::fs::write(&t, tree).unwrap();
    fails_cleanly(
        &["evaluate", inst.to_str().unwrap(), t.to_str().unwrap()],
        &["repeats on its path"],
    );
}

#[test]
fn bench_and_the_studies_print_nothing_before_refusing_their_input() {
    let dir = tempfile::tempdir().unwrap();
    let inst = good_instance(dir.path());
    let i = inst.to_str().unwrap();
    // The pose example has a stationary task, which the MILPs refuse.
    let poses = example("pcb-poses.json");
    for (args, expect) in [
        (
            vec![
                "bench",
                "--method",
                "milp",
                "--uncertain",
                "0.2",
                "--sizes",
                "5x5",
            ],
            "does not support the instance field misdiagnosis_cost",
        ),
        (vec!["single-fault-cost", i], "has no max_faults field"),
        (vec!["pose-savings", i], "has no poses field"),
        (
            vec!["pose-savings", &poses, "-m", "milp"],
            "does not support the instance field stationary",
        ),
    ] {
        let out = Command::new(bin()).args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(expect), "{args:?}: {err}");
        assert!(
            out.stdout.is_empty(),
            "{args:?} printed {:?}",
            String::from_utf8_lossy(&out.stdout)
        );
    }
}

#[test]
fn validate_json_says_invalid_on_stdout_as_well() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.json");
    std::fs::write(&bad, GOOD.replace("\"durations\"", "\"durationz\"")).unwrap();
    let out = Command::new(bin())
        .args(["validate", bad.to_str().unwrap(), "--json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["valid"], false);
    let e = v["error"].as_str().unwrap();
    assert!(
        e.contains("bad.json") && e.contains("missing field `durations`"),
        "{e}"
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing field"));
    // A valid file: the same "file" and "valid" keys, with the summary.
    let good = dir.path().join("good.json");
    std::fs::write(&good, GOOD).unwrap();
    let out = Command::new(bin())
        .args(["validate", good.to_str().unwrap(), "--json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["valid"], true);
    assert_eq!(v["file"], good.to_str().unwrap());
}

#[test]
fn a_misspelt_field_that_makes_the_file_invalid_is_named_in_the_error() {
    let dir = tempfile::tempdir().unwrap();
    // Max_Fault for max_faults: the marginal rates then read as a prior
    // that does not sum to 1.
    let inst = dir.path().join("m.json");
    std::fs::write(
        &inst,
        GOOD.replacen(r#""name": "g","#, r#""name": "g", "Max_Fault": 2,"#, 1)
            .replace(r#"0.5, "signature": "00""#, r#"0.1, "signature": "00""#),
    )
    .unwrap();
    let p = inst.to_str().unwrap();
    fails_cleanly(
        &["validate", p],
        &[
            p,
            "sum to 0.6",
            r#""Max_Fault" is ignored (did you mean "max_faults"?)"#,
        ],
    );
    // A zero sum is said to be beyond rescaling, without suggesting it.
    let zero = dir.path().join("z.json");
    std::fs::write(
        &zero,
        GOOD.replace("0.5,", "0,")
            .replace("0.3,", "0,")
            .replace("0.2,", "0,"),
    )
    .unwrap();
    let err = fails_cleanly(
        &["validate", zero.to_str().unwrap()],
        &["cannot be normalised"],
    );
    assert!(!err.contains("--normalise"), "{err}");
}
