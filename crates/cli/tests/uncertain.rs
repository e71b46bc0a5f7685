//! Uncertain outcomes end to end: the generator's option, `solve --json`
//! reporting the objective, the refusal of the methods without support.

mod common;

use common::{bin, fails_cleanly};
use std::process::Command;

fn run(args: &[&str]) -> String {
    let out = Command::new(bin()).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn generated_uncertain_instances_are_solved_and_valued_by_their_objective() {
    let dir = tempfile::tempdir().unwrap();
    let plain = dir.path().join("plain");
    let unc = dir.path().join("unc");
    let (p, u) = (plain.to_str().unwrap(), unc.to_str().unwrap());
    run(&["generate", "-n", "6", "-k", "8", "-s", "3", "-o", p]);
    run(&[
        "generate",
        "-n",
        "6",
        "-k",
        "8",
        "-s",
        "3",
        "-o",
        u,
        "--uncertain",
        "0.3",
        "--false-alarm",
        "0.05",
        "--misdiagnosis-cost",
        "40",
    ]);
    let file = unc.join("diag6x8_1.json");
    let text = std::fs::read_to_string(&file).unwrap();
    assert!(text.contains("\"misdiagnosis_cost\"") && text.contains('x'));
    let f = file.to_str().unwrap();
    let tree = dir.path().join("t.json");
    let out = run(&[
        "solve",
        "-m",
        "exact",
        "--json",
        "-q",
        f,
        "-o",
        tree.to_str().unwrap(),
    ]);
    let solved: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(solved["status"], "optimal");
    let ev = run(&["evaluate", "--json", f, tree.to_str().unwrap()]);
    let ev: serde_json::Value = serde_json::from_str(&ev).unwrap();
    let (v, obj) = (
        solved["value"].as_f64().unwrap(),
        ev["objective"].as_f64().unwrap(),
    );
    assert!((v - obj).abs() <= 1e-9 * obj, "solve {v} vs evaluate {obj}");
    for m in ["epc", "ls", "best", "fixed-stop", "fixed-full"] {
        let out = run(&["solve", "-m", m, "--json", "-q", f]);
        let o: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert!(
            o["value"].as_f64().unwrap() >= v - 1e-9 * v,
            "{m} below the optimum"
        );
    }
}

#[test]
fn methods_without_the_model_refuse_it_in_one_line_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    run(&[
        "generate",
        "-n",
        "5",
        "-k",
        "6",
        "-s",
        "1",
        "-o",
        d,
        "--uncertain",
        "0.2",
    ]);
    let f = dir.path().join("diag5x6_1.json");
    for m in ["milp", "milp-sg", "rollout"] {
        fails_cleanly(
            &["solve", "-m", m, "-q", f.to_str().unwrap()],
            &["misdiagnosis_cost", m],
        );
    }
}
