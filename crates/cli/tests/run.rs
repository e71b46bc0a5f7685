//! `diagseq run` and `diagseq export` through the binary: every fault's
//! signature ends at its leaf with the tree's duration; contradicting
//! outcomes get the message and exit code 3; a whole JSON-lines session
//! round-trips (with undo); the exported table reproduces `run` on every
//! state; the interactive prompt works in a real pseudo-terminal.

mod common;

use serde_json::Value;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_diagseq"))
}

fn example(name: &str) -> String {
    format!("{}/../../examples/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// Runs diagseq with a closed stdin: an empty pipe rather than /dev/null,
/// which on some machines is a regular file holding what others wrote to it.
fn diagseq(args: &[&str]) -> Output {
    let mut child = Command::new(bin())
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdin.take());
    child.wait_with_output().unwrap()
}

fn ok_json(args: &[&str]) -> Value {
    let out = diagseq(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Random instances and a tree of each method for them: (instance, tree) paths.
fn random_trees(dir: &Path) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for (n, k, seed) in [("5", "7", "3"), ("8", "12", "11")] {
        let gen = diagseq(
            &[
                "generate", "--tasks", n, "--faults", k, "--seed", seed, "--count", "2", "--out",
            ]
            .iter()
            .copied()
            .chain([dir.to_str().unwrap()])
            .collect::<Vec<_>>(),
        );
        assert!(gen.status.success());
        for inst in String::from_utf8(gen.stdout).unwrap().lines() {
            for method in ["epc", "ls", "exact"] {
                let tree = format!("{inst}.{method}.tree.json");
                let s = diagseq(&["solve", inst, "--method", method, "--tree-out", &tree]);
                assert!(s.status.success(), "{}", String::from_utf8_lossy(&s.stderr));
                out.push((inst.to_string(), tree));
            }
        }
    }
    out
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0)
}

#[test]
fn every_faults_signature_ends_at_its_leaf_with_the_trees_path_duration() {
    let dir = tempfile::tempdir().unwrap();
    for (inst, tree) in random_trees(dir.path()) {
        let eval = ok_json(&["evaluate", &inst, &tree, "--json"]);
        let data: Value = serde_json::from_str(&std::fs::read_to_string(&inst).unwrap()).unwrap();
        let tasks: Vec<&str> = data["tasks"]
            .as_array()
            .unwrap()
            .iter()
            .map(|t| t.as_str().unwrap())
            .collect();
        for f in data["faults"].as_array().unwrap() {
            let (name, sig) = (
                f["name"].as_str().unwrap(),
                f["signature"].as_str().unwrap(),
            );
            // Every task's outcome, last task first: the walk takes what the tree asks.
            let named: Vec<String> = tasks
                .iter()
                .zip(sig.chars())
                .collect::<Vec<_>>()
                .into_iter()
                .rev()
                .map(|(t, c)| format!("{t}={}", if c == '1' { "fail" } else { "pass" }))
                .collect();
            let s = ok_json(&[
                "run",
                &inst,
                &tree,
                "--outcomes",
                &named.join(","),
                "--json",
            ]);
            assert_eq!(s["diagnosis"], name, "{inst} {tree}: {s}");
            let want = eval["durations"][name].as_f64().unwrap();
            assert!(
                close(s["elapsed"].as_f64().unwrap(), want),
                "{tree} {name}: {s} vs {want}"
            );
            assert_eq!(
                s["path"].as_array().unwrap().len() as u64,
                eval["tasks_executed"][name].as_u64().unwrap()
            );
            // The same path as a tree-order string gives the same answer.
            let order: String = s["path"]
                .as_array()
                .unwrap()
                .iter()
                .map(|o| if o["outcome"] == "fail" { 'f' } else { 'p' })
                .collect();
            let t = ok_json(&["run", &inst, &tree, "--outcomes", &order, "--json"]);
            assert_eq!(
                (&t["diagnosis"], &t["elapsed"]),
                (&s["diagnosis"], &s["elapsed"])
            );
        }
    }
}

#[test]
fn contradicting_outcomes_name_the_faults_each_rules_out_and_exit_3() {
    let (i, t) = (example("pcb4.json"), example("pcb4.tree.json"));
    // T1 fails only under the dead board F4, and F4 fails T4 too.
    let out = diagseq(&["run", &i, &t, "--outcomes", "T1=fail,T4=pass,T2=fail"]);
    assert_eq!(out.status.code(), Some(3));
    assert!(out.stdout.is_empty(), "no diagnosis is made up");
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.lines().count(), 1, "{err}");
    for part in [
        "no known fault explains the outcomes T1=fail,T4=pass",
        "T1=fail rules out F1 F2 F3",
        "T4=pass rules out F4",
        "only F4 remained",
        "the outcome after it was not used",
    ] {
        assert!(err.contains(part), "{part:?} not in {err}");
    }
    let out = diagseq(&["run", &i, &t, "--outcomes", "T4=pass,T1=fail", "--json"]);
    assert_eq!(out.status.code(), Some(3));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let each = &v["contradiction"]["outcomes"];
    assert_eq!(each[0]["task"], "T4");
    assert_eq!(each[0]["rules_out"], serde_json::json!(["F4"]));
    assert_eq!(each[1]["rules_out"], serde_json::json!(["F1", "F2", "F3"]));
    assert!(v.get("diagnosis").is_none());
}

/// A controller's side of a `--jsonl` session.
struct Session {
    child: std::process::Child,
    out: BufReader<std::process::ChildStdout>,
}

impl Session {
    fn start(inst: &str, tree: &str) -> (Session, Value) {
        let mut child = Command::new(bin())
            .args(["run", inst, tree, "--jsonl"])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .unwrap();
        let out = BufReader::new(child.stdout.take().unwrap());
        let mut s = Session { child, out };
        let first = s.read();
        (s, first)
    }
    fn read(&mut self) -> Value {
        let mut line = String::new();
        self.out.read_line(&mut line).unwrap();
        serde_json::from_str(&line).unwrap_or_else(|e| panic!("{e}: {line:?}"))
    }
    fn send(&mut self, msg: &str) -> Value {
        let stdin = self.child.stdin.as_mut().unwrap();
        writeln!(stdin, "{msg}").unwrap();
        stdin.flush().unwrap();
        self.read()
    }
}

fn outcome(fails: bool) -> String {
    format!(
        r#"{{"outcome": "{}"}}"#,
        if fails { "fail" } else { "pass" }
    )
}

#[test]
fn a_json_lines_session_round_trips_with_undo_and_errors() {
    let dir = tempfile::tempdir().unwrap();
    for (inst, tree) in random_trees(dir.path()).iter().step_by(4) {
        let eval = ok_json(&["evaluate", inst, tree, "--json"]);
        let data: Value = serde_json::from_str(&std::fs::read_to_string(inst).unwrap()).unwrap();
        let tasks: Vec<String> = serde_json::from_value(data["tasks"].clone()).unwrap();
        for f in data["faults"].as_array().unwrap() {
            let (name, sig) = (
                f["name"].as_str().unwrap(),
                f["signature"].as_str().unwrap(),
            );
            let (mut s, mut state) = Session::start(inst, tree);
            assert!(close(
                state["expected_remaining"].as_f64().unwrap(),
                eval["expected_duration"].as_f64().unwrap()
            ));
            let bad = s.send(r#"{"outcome": "maybe"}"#);
            assert!(
                bad["error"]
                    .as_str()
                    .unwrap()
                    .starts_with("line 1: expected"),
                "{bad}"
            );
            let mut steps = 0;
            while let Some(task) = state["next"]["task"].as_str() {
                let i = tasks.iter().position(|t| t == task).unwrap();
                let fails = sig.as_bytes()[i] == b'1';
                let possible = state["possible"].as_array().unwrap();
                assert!(possible.iter().any(|p| p["fault"] == name), "{state}");
                let p: f64 = possible
                    .iter()
                    .map(|p| p["probability"].as_f64().unwrap())
                    .sum();
                assert!(close(p, 1.0), "posteriors sum to {p}");
                let next = s.send(&outcome(fails));
                steps += 1;
                if next.get("next").is_some() {
                    // Undo gives the state back exactly; redoing gives the same next state.
                    assert_eq!(s.send(r#"{"undo": true}"#), state);
                    assert_eq!(s.send(&outcome(fails)), next);
                }
                state = next;
            }
            assert_eq!(state["diagnosis"], name, "{state}");
            assert_eq!(state["path"].as_array().unwrap().len(), steps);
            let want = eval["durations"][name].as_f64().unwrap();
            assert!(close(state["elapsed"].as_f64().unwrap(), want));
            // The session ends at the diagnosis: nothing more is written, exit 0.
            let mut rest = String::new();
            s.out.read_line(&mut rest).unwrap();
            assert_eq!(rest, "");
            assert!(s.child.wait().unwrap().success());
        }
    }
}

#[test]
fn a_json_lines_contradiction_is_reported_at_once_and_undone() {
    let (i, t) = (example("pcb4.json"), example("pcb4.tree.json"));
    let (mut s, _) = Session::start(&i, &t);
    // T4 fails only under F4; the tree still asks T1, and a pass there rules F4 out.
    let st = s.send(r#"{"task": "T4", "outcome": "fail"}"#);
    assert_eq!(st["next"]["task"], "T1");
    assert_eq!(st["possible"][0]["fault"], "F4");
    let c = s.send(r#"{"outcome": "pass"}"#);
    let msg = c["contradiction"]["message"].as_str().unwrap();
    assert!(
        msg.contains("T4=fail,T1=pass") && msg.contains("T1=pass rules out F4"),
        "{msg}"
    );
    let refused = s.send(r#"{"outcome": "fail"}"#);
    assert!(
        refused["error"].as_str().unwrap().contains("undo"),
        "{refused}"
    );
    drop(s.child.stdin.take());
    assert_eq!(s.child.wait().unwrap().code(), Some(3));

    let (mut s, first) = Session::start(&i, &t);
    s.send(r#"{"task": "T4", "outcome": "fail"}"#);
    s.send(r#"{"outcome": "pass"}"#);
    s.send(r#"{"undo": true}"#);
    let back = s.send(r#"{"undo": true}"#);
    assert_eq!(back, first);
    drop(s.child.stdin.take());
    assert_eq!(
        s.child.wait().unwrap().code(),
        Some(4),
        "ended before a diagnosis"
    );
}

fn csv_rows(text: &str) -> Vec<std::collections::HashMap<String, String>> {
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let head: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    r.records()
        .map(|rec| {
            head.iter()
                .cloned()
                .zip(rec.unwrap().iter().map(String::from))
                .collect()
        })
        .collect()
}

#[test]
fn the_exported_table_reproduces_run_on_every_reachable_state() {
    let dir = tempfile::tempdir().unwrap();
    for (inst, tree) in random_trees(dir.path()).iter().step_by(2) {
        let k = serde_json::from_str::<Value>(&std::fs::read_to_string(inst).unwrap()).unwrap()
            ["faults"]
            .as_array()
            .unwrap()
            .len();
        let out = diagseq(&["export", inst, tree, "--format", "csv"]);
        assert!(out.status.success());
        let rows = csv_rows(&String::from_utf8(out.stdout).unwrap());
        let table = ok_json(&["export", inst, tree, "--format", "json-table"]);
        let jrows = table["rows"].as_array().unwrap();
        assert_eq!(rows.len(), 2 * k - 1, "one row per tree vertex");
        assert_eq!(jrows.len(), rows.len());
        for (row, j) in rows.iter().zip(jrows) {
            for key in [&row["outcomes"], &row["tree_order"]] {
                let s = ok_json(&["run", inst, tree, "--outcomes", key, "--json"]);
                assert_eq!(s["next"]["task"].as_str().unwrap_or(""), row["next_task"]);
                assert_eq!(s["diagnosis"].as_str().unwrap_or(""), row["diagnosis"]);
                let elapsed: f64 = row["elapsed"].parse().unwrap();
                assert!(close(s["elapsed"].as_f64().unwrap(), elapsed), "{key}");
                let rem: f64 = row["expected_remaining"].parse().unwrap();
                assert!(
                    close(s["expected_remaining"].as_f64().unwrap_or(0.0), rem),
                    "{key}"
                );
            }
            assert_eq!(j["outcomes"].as_str().unwrap(), row["outcomes"]);
            assert_eq!(j["next"]["task"].as_str().unwrap_or(""), row["next_task"]);
            assert_eq!(j["diagnosis"].as_str().unwrap_or(""), row["diagnosis"]);
            // The pass and fail links lead to the rows one outcome further.
            for link in ["pass", "fail"] {
                if let Ok(child) = row[link].parse::<usize>() {
                    let c = &rows[child]["tree_order"];
                    assert_eq!(c, &format!("{}{}", row["tree_order"], &link[..1]));
                }
            }
        }
    }
}

/// pcb4 and its optimal tree with the tasks renamed `Probe, left`, `V=5`,
/// `back\` and `T4`: valid names that the `--outcomes` syntax must escape.
fn odd_names(dir: &Path) -> (String, String) {
    let rename = |text: String| {
        text.replace("\"T1\"", "\"Probe, left\"")
            .replace("\"T2\"", "\"V=5\"")
            .replace("\"T3\"", "\"back\\\\\"")
            .replace("\"pcb4\"", "\"odd\"")
    };
    let (i, t) = (dir.join("odd.json"), dir.join("odd.tree.json"));
    for (from, to) in [("pcb4.json", &i), ("pcb4.tree.json", &t)] {
        let text = std::fs::read_to_string(example(from)).unwrap();
        std::fs::write(to, rename(text)).unwrap();
    }
    (i.display().to_string(), t.display().to_string())
}

#[test]
fn task_names_with_commas_and_equals_signs_can_be_given_and_exported_keys_read_back() {
    let dir = tempfile::tempdir().unwrap();
    let (i, t) = odd_names(dir.path());
    let (i, t) = (i.as_str(), t.as_str());
    // One outcome per --outcome: the name is all before the last '='.
    let s = ok_json(&[
        "run",
        i,
        t,
        "--outcome",
        "Probe, left=pass",
        "--outcome",
        "V=5=fail",
        "--json",
    ]);
    assert_eq!(s["next"]["task"], "back\\");
    let s = ok_json(&[
        "run",
        i,
        t,
        "--outcome",
        "Probe, left=pass",
        "--outcome",
        "V=5=fail",
        "--outcome",
        "back\\=fail",
        "--json",
    ]);
    assert_eq!(s["diagnosis"], "F2");
    // --outcomes with the comma escaped gives the same state.
    let s = ok_json(&[
        "run",
        i,
        t,
        "--outcomes",
        r"Probe\, left=pass,V=5=fail,back\\=1",
        "--json",
    ]);
    assert_eq!(s["diagnosis"], "F2");
    // Every exported key reads back as its own state.
    let out = diagseq(&["export", i, t]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows = csv_rows(&String::from_utf8(out.stdout).unwrap());
    assert_eq!(rows.len(), 7);
    assert_eq!(rows[2]["outcomes"], r"Probe\, left=pass,V\=5=pass");
    for row in &rows {
        let s = ok_json(&["run", i, t, "--outcomes", &row["outcomes"], "--json"]);
        assert_eq!(s["next"]["task"].as_str().unwrap_or(""), row["next_task"]);
        assert_eq!(s["diagnosis"].as_str().unwrap_or(""), row["diagnosis"]);
        let depth: usize = row["depth"].parse().unwrap();
        assert_eq!(s["path"].as_array().unwrap().len(), depth);
    }
    // An unknown name: one line naming it, exit 1; the comma hint in --outcomes.
    for (args, want) in [
        (
            vec!["--outcome", "Probe=pass"],
            "--outcome: unknown task \"Probe\"",
        ),
        (
            vec!["--outcome", "Probe, left"],
            "\"Probe, left\": expected TASK=pass or TASK=fail",
        ),
        (vec!["--outcomes", "Probe, left=pass"], "'\\,'"),
        (
            vec!["--outcomes", "Probe\\, right=pass"],
            "unknown task \"Probe, right\"",
        ),
    ] {
        let mut all = vec!["run", i, t];
        all.extend(args);
        common::fails_cleanly(&all, &[want]);
    }
    common::usage_error(
        &["run", i, t, "--jsonl", "--outcome", "V=5=pass"],
        &["--outcome"],
    );
    common::usage_error(
        &["run", i, t, "--outcomes", "p", "--outcome", "V=5=pass"],
        &["--outcome"],
    );
}

#[test]
fn a_leaf_of_probability_zero_exports_no_time_to_come() {
    let dir = tempfile::tempdir().unwrap();
    let inst = dir.path().join("z.json");
    std::fs::write(
        &inst,
        r#"{"name": "z", "tasks": ["T1", "T2"],
            "faults": [{"name": "F1", "probability": 1.0, "signature": "00"},
                       {"name": "F2", "probability": 0.0, "signature": "10"}],
            "durations": [[0, 1, 1], [1, 0, 1], [1, 1, 0]]}"#,
    )
    .unwrap();
    let tree = dir.path().join("z.tree.json");
    std::fs::write(
        &tree,
        r#"{"instance": "z", "tree": {"task": "T1", "pass": {"fault": "F1"}, "fail": {"fault": "F2"}}}"#,
    )
    .unwrap();
    let (i, t) = (inst.to_str().unwrap(), tree.to_str().unwrap());
    let out = diagseq(&["export", i, t]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows = csv_rows(&String::from_utf8(out.stdout).unwrap());
    let f2 = rows.iter().find(|r| r["diagnosis"] == "F2").unwrap();
    assert_eq!(f2["probability"], "0");
    assert_eq!(f2["expected_remaining"], "0");
    let table = ok_json(&["export", i, t, "--format", "json-table"]);
    let rows = table["rows"].as_array().unwrap();
    let f2 = rows.iter().find(|r| r["diagnosis"] == "F2").unwrap();
    assert_eq!(f2["expected_remaining"], 0.0);
}

#[test]
fn where_every_possible_fault_has_prior_zero_the_probabilities_are_unknown() {
    let dir = tempfile::tempdir().unwrap();
    let inst = dir.path().join("z3.json");
    // pcb4 with all the mass on F1: after T1 pass, T2 fail only F2 and F3
    // (prior 0) are possible, and T3 comes next.
    let mut v: Value =
        serde_json::from_str(&std::fs::read_to_string(example("pcb4.json")).unwrap()).unwrap();
    for (k, f) in v["faults"].as_array_mut().unwrap().iter_mut().enumerate() {
        f["probability"] = Value::from(if k == 0 { 1.0 } else { 0.0 });
    }
    std::fs::write(&inst, v.to_string()).unwrap();
    let (i, t) = (
        inst.to_str().unwrap().to_string(),
        example("pcb4.tree.json"),
    );
    let out = diagseq(&["run", &i, &t, "--outcomes", "T1=pass,T2=fail"]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("run T3"), "{text}");
    assert!(text.contains("outcome     pass -  fail -"), "{text}");
    assert!(
        text.contains("expected remaining -\n") || text.contains("expected remaining -\r"),
        "{text}"
    );
    assert!(!text.contains("NaN") && !text.contains("- s"), "{text}");
    let j = ok_json(&["run", &i, &t, "--outcomes", "T1=pass,T2=fail", "--json"]);
    assert!(j["outcome_probability"].is_null(), "{j}");
    assert!(j["expected_remaining"].is_null(), "{j}");
    assert!(
        j["possible"]
            .as_array()
            .unwrap()
            .iter()
            .all(|p| p["probability"].is_null()),
        "{j}"
    );
    // Off the tree's path only F1 is left, which passes T1: the fail
    // branch has probability 0, not -0 (an empty sum).
    let pcb4 = example("pcb4.json");
    let j = ok_json(&["run", &pcb4, &t, "--outcomes", "T3=pass,T2=pass", "--json"]);
    assert_eq!(j["outcome_probability"]["fail"].to_string(), "0.0", "{j}");
}

#[test]
fn bad_outcomes_and_bad_trees_get_one_line_errors_and_exit_1() {
    let dir = tempfile::tempdir().unwrap();
    let (i, t) = (example("pcb4.json"), example("pcb4.tree.json"));
    let cases: [(&[&str], &str); 5] = [
        (&["--outcomes", "T9=pass"], "unknown task \"T9\""),
        (
            &["--outcomes", "T1=maybe"],
            "\"T1=maybe\": expected pass or fail",
        ),
        (&["--outcomes", "pfpp"], "the diagnosis \"F3\" is reached"),
        (
            &["--outcomes", "T1=pass,T1=fail"],
            "\"T1\" already has the outcome pass",
        ),
        (
            &["--outcomes", "pz"],
            "\"pz\": expected outcomes in tree order",
        ),
    ];
    for (extra, want) in cases {
        let mut args = vec!["run", i.as_str(), t.as_str()];
        args.extend_from_slice(extra);
        let out = diagseq(&args);
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(out.status.code(), Some(1), "{extra:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(want), "{want:?} not in {err}");
    }
    let bad = dir.path().join("bad.tree.json");
    std::fs::write(&bad, r#"{"tree": {"fault": "F1"}}"#).unwrap();
    let b = bad.to_str().unwrap();
    let table = dir.path().join("t.csv");
    for args in [
        vec!["run", &i, b, "--outcomes", ""],
        vec!["export", &i, b, "--out", table.to_str().unwrap()],
    ] {
        let out = diagseq(&args);
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(out.status.code(), Some(1));
        assert!(err.contains("bad.tree.json") && err.contains("F1"), "{err}");
    }
    assert!(!table.exists(), "no table written from a bad tree");
    let usage = diagseq(&["run", &i, &t, "--jsonl", "--outcomes", "p"]);
    assert_eq!(usage.status.code(), Some(2));
}

/// The operator's prompt in a real pseudo-terminal, undo included.
#[cfg(unix)]
#[test]
fn the_interactive_prompt_works_in_a_terminal_with_undo() {
    use rexpect::process::WaitStatus;
    let (i, t) = (example("pcb4.json"), example("pcb4.tree.json"));
    let mut cmd = Command::new(bin());
    cmd.args(["run", &i, &t]);
    let mut p = rexpect::session::spawn_command(cmd, Some(20_000)).unwrap();
    p.exp_string("expected duration 6.375").unwrap();
    p.exp_string("step 1: run T1").unwrap();
    p.exp_string("F1 0.400  F2 0.250  F3 0.200  F4 0.150")
        .unwrap();
    p.exp_string("T1 outcome?").unwrap();
    p.send_line("p").unwrap();
    p.exp_string("step 2: run T2 (from T1: 1.500 s)").unwrap();
    p.exp_string("T2 outcome?").unwrap();
    p.send_line("f").unwrap();
    p.exp_string("possible    F2 0.556  F3 0.444").unwrap();
    p.exp_string("T3 outcome?").unwrap();
    p.send_line("u").unwrap();
    p.exp_string("step 2: run T2").unwrap();
    p.exp_string("path        T1=pass\r\n").unwrap();
    p.exp_string("T2 outcome?").unwrap();
    p.send_line("0").unwrap();
    p.exp_string("diagnosis     F1").unwrap();
    p.exp_string("elapsed     6.000 s planned").unwrap();
    p.exp_string("path        T1=pass,T2=pass").unwrap();
    p.exp_string("Enter to finish").unwrap();
    p.send_line("").unwrap();
    p.exp_eof().unwrap();
    assert!(matches!(
        p.process().wait().unwrap(),
        WaitStatus::Exited(_, 0)
    ));

    // Quitting before a diagnosis: exit 4, and the outcomes so far are shown.
    let mut cmd = Command::new(bin());
    cmd.args(["run", &i, &t]);
    let mut p = rexpect::session::spawn_command(cmd, Some(20_000)).unwrap();
    p.exp_string("T1 outcome?").unwrap();
    p.send_line("pass").unwrap();
    p.exp_string("T2 outcome?").unwrap();
    // An outcome the tree did not ask for, then one that contradicts it; undo.
    p.send_line("T3=f").unwrap(); // only F2 fails T3
    p.exp_string("possible    F2 1.000").unwrap();
    p.exp_string("off path    T3=fail").unwrap();
    p.exp_string("T2 outcome?").unwrap();
    p.send_line("p").unwrap(); // but F2 fails T2
    p.exp_string("contradiction: no known fault explains T1=pass,T3=fail,T2=pass")
        .unwrap();
    p.exp_string("before T2=pass only F2 remained").unwrap();
    p.exp_string("T2=pass rules out F2 F3 F4").unwrap();
    p.exp_string("[u]ndo the last outcome or [q]uit").unwrap();
    p.send_line("p").unwrap();
    p.exp_string("undo one first").unwrap();
    p.send_line("u").unwrap();
    p.exp_string("T2 outcome?").unwrap();
    p.send_line("q").unwrap();
    p.exp_string("stopped before a diagnosis; the outcomes so far: T1=pass,T3=fail")
        .unwrap();
    p.exp_eof().unwrap();
    assert!(matches!(
        p.process().wait().unwrap(),
        WaitStatus::Exited(_, 4)
    ));
}

/// Two groups, {A, "B or C"} and {"A or B", C}, and the single faults
/// "X or Y" and "P,Q": names that " or " would run together.
const OR_NAMES: &str = r#"{"name": "ors", "tasks": ["T1", "T2"], "ambiguity_groups": true,
 "faults": [{"name": "A", "probability": 0.2, "signature": "01"},
            {"name": "B or C", "probability": 0.2, "signature": "01"},
            {"name": "A or B", "probability": 0.2, "signature": "10"},
            {"name": "C", "probability": 0.2, "signature": "10"},
            {"name": "X or Y", "probability": 0.1, "signature": "11"},
            {"name": "P,Q", "probability": 0.1, "signature": "00"}],
 "durations": [[0, 1, 2], [1, 0, 1.5], [2, 1.5, 0]]}"#;

const OR_TREE: &str = r#"{"instance": "ors", "tree": {"task": "T1",
 "pass": {"task": "T2", "pass": {"fault": "P,Q"}, "fail": {"faults": ["A", "B or C"]}},
 "fail": {"task": "T2", "pass": {"faults": ["C", "A or B"]}, "fail": {"fault": "X or Y"}}}}"#;

#[test]
fn a_group_diagnosis_is_written_unambiguously_with_the_outcomes_rule() {
    let dir = tempfile::tempdir().unwrap();
    let (i, t) = (
        dir.path().join("ors.json"),
        dir.path().join("ors.tree.json"),
    );
    std::fs::write(&i, OR_NAMES).unwrap();
    std::fs::write(&t, OR_TREE).unwrap();
    let (i, t) = (i.to_str().unwrap(), t.to_str().unwrap());
    let out = diagseq(&["export", i, t, "--format", "csv"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows = csv_rows(&String::from_utf8(out.stdout).unwrap());
    let by_key = |key: &str| {
        rows.iter()
            .find(|r| r["tree_order"] == key)
            .map(|r| r["diagnosis"].clone())
            .unwrap()
    };
    // Names escaped as task names are in `outcomes` (`,` `=` `\` by `\`),
    // a group's joined by `,` in file order.
    assert_eq!(by_key("pp"), r"P\,Q");
    assert_eq!(by_key("pf"), "A,B or C");
    assert_eq!(by_key("fp"), "A or B,C");
    assert_eq!(by_key("ff"), "X or Y");
    // The json-table keeps its lists.
    let table = ok_json(&["export", i, t, "--format", "json-table"]);
    let pf = table["rows"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["tree_order"] == "pf")
        .unwrap();
    assert_eq!(pf["diagnosis"], serde_json::json!(["A", "B or C"]));
    // run's text names the group the same way, with the posteriors.
    let out = diagseq(&["run", i, t, "--outcomes", "fp"]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("diagnosis     A or B,C (an ambiguity group: one of these 2")
            && text.contains("possible    A or B 0.500  C 0.500"),
        "{text}"
    );
    let out = diagseq(&["run", i, t, "--outcomes", "ff"]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.starts_with("diagnosis     X or Y\n"), "{text}");
}

#[test]
fn a_group_diagnosis_in_json_is_the_list_of_its_names_with_their_posteriors() {
    let dir = tempfile::tempdir().unwrap();
    let (i, t) = (
        dir.path().join("ors.json"),
        dir.path().join("ors.tree.json"),
    );
    // Unequal priors within the group {A or B, C}, so the order shows.
    std::fs::write(
        &i,
        OR_NAMES
            .replace(
                r#""A or B", "probability": 0.2"#,
                r#""A or B", "probability": 0.1"#,
            )
            .replace(
                r#""X or Y", "probability": 0.1"#,
                r#""X or Y", "probability": 0.2"#,
            ),
    )
    .unwrap();
    std::fs::write(&t, OR_TREE).unwrap();
    let (i, t) = (i.to_str().unwrap(), t.to_str().unwrap());
    let s = ok_json(&["run", i, t, "--outcomes", "fp", "--json"]);
    assert_eq!(s["diagnosis"], serde_json::json!(["A or B", "C"]));
    let possible = s["possible"].as_array().unwrap();
    assert_eq!(possible.len(), 2, "{s}");
    assert_eq!(possible[0]["fault"], "C");
    assert_eq!(possible[1]["fault"], "A or B");
    let (c, ab) = (
        possible[0]["probability"].as_f64().unwrap(),
        possible[1]["probability"].as_f64().unwrap(),
    );
    assert!(close(c, 2.0 / 3.0) && close(ab, 1.0 / 3.0), "{s}");
    // A single fault: a string, and no `possible` (the protocol as it was).
    let s = ok_json(&["run", i, t, "--outcomes", "ff", "--json"]);
    assert_eq!(s["diagnosis"], "X or Y");
    assert!(s.get("possible").is_none(), "{s}");
    // The same objects in a --jsonl session.
    let mut child = Command::new(bin())
        .args(["run", i, t, "--jsonl"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(b"{\"outcome\": \"fail\"}\n{\"outcome\": \"pass\"}\n")
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success());
    let last: Value = serde_json::from_str(
        String::from_utf8(out.stdout)
            .unwrap()
            .lines()
            .last()
            .unwrap(),
    )
    .unwrap();
    assert_eq!(last["diagnosis"], serde_json::json!(["A or B", "C"]));
    assert_eq!(last["possible"][0]["fault"], "C");
}
