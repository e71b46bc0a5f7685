//! Poses and stationary tasks through the `diagseq` binary: bad fields and
//! bad pose trees get one-line errors naming the file and the field, the
//! CSV pair carries both fields, `solve` prints and writes each vertex's
//! pose, and `run` and `export` tell the robot the pose.

use std::path::{Path, PathBuf};
use std::process::Command;

mod common;
use common::{bin, fails_cleanly};

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

fn ok(args: &[&str]) -> String {
    let o = Command::new(bin()).args(args).output().unwrap();
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

#[test]
fn bad_pose_fields_and_pose_trees_get_one_line_errors_naming_file_and_field() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(examples().join("pcb-poses.json")).unwrap();
    let cases = [
        (
            "\"task\": \"T4\"}",
            "\"task\": \"T9\"}",
            "poses[4].task = \"T9\"",
        ),
        (
            "{\"POWER_CYCLE\": 4.0}",
            "{\"POWER_CYCLE\": -4}",
            "stationary.POWER_CYCLE = -4",
        ),
        (
            "{\"name\": \"P4\", \"task\": \"T4\"}",
            "{\"name\": \"P4\", \"task\": \"T3\"}",
            "task \"T4\" has no pose",
        ),
    ];
    for (i, (from, to, want)) in cases.iter().enumerate() {
        let path = dir.path().join(format!("bad{i}.json"));
        std::fs::write(&path, text.replace(from, to)).unwrap();
        let p = path.to_str().unwrap();
        fails_cleanly(&["validate", p], &[want, p]);
    }
    let inst = examples().join("pcb-poses.json");
    let tree = std::fs::read_to_string(examples().join("pcb-poses.tree.json")).unwrap();
    for (from, to, want) in [
        (
            "\"pose\": \"P2b\"",
            "\"pose\": \"P3\"",
            "tree.pass: pose \"P3\" (a pose of \"T3\") of task \"T2\"",
        ),
        (
            "\"pose\": \"P2b\",",
            "",
            "tree.pass: task \"T2\" has no \"pose\"",
        ),
        (
            "\"pose\": \"P2b\"",
            "\"pose\": \"P7\"",
            "unknown pose \"P7\"",
        ),
    ] {
        let path = dir.path().join("t.json");
        std::fs::write(&path, tree.replace(from, to)).unwrap();
        fails_cleanly(
            &["evaluate", inst.to_str().unwrap(), path.to_str().unwrap()],
            &[want],
        );
    }
}

/// Converts `inst` to the CSV pair at `s` and `d`; the durations file's text.
fn csv_pair(inst: &Path, s: &str, d: &str) -> String {
    ok(&[
        "convert",
        inst.to_str().unwrap(),
        "--signatures",
        s,
        "--durations",
        d,
    ]);
    std::fs::read_to_string(d).unwrap()
}

#[test]
fn the_csv_pair_carries_poses_and_stationary_tasks() {
    let dir = tempfile::tempdir().unwrap();
    let d = |n: &str| dir.path().join(n).to_str().unwrap().to_string();
    let inst = examples().join("pcb-poses.json");
    let durations = csv_pair(&inst, &d("s.csv"), &d("d.csv"));
    assert!(durations.starts_with("from,home,P1,P2a,P2b,P3,P4\ntask,,T1,T2,T2,T3,T4\n"));
    assert!(
        durations.ends_with("stationary,POWER_CYCLE,4\n"),
        "{durations}"
    );
    ok(&[
        "convert",
        "--signatures",
        &d("s.csv"),
        "--durations",
        &d("d.csv"),
        "--name",
        "pcb-poses",
        "-o",
        &d("back.json"),
    ]);
    let a = ok(&[
        "evaluate",
        inst.to_str().unwrap(),
        examples().join("pcb-poses.tree.json").to_str().unwrap(),
    ]);
    let b = ok(&[
        "evaluate",
        &d("back.json"),
        examples().join("pcb-poses.tree.json").to_str().unwrap(),
    ]);
    assert_eq!(a, b);
    assert!(a.contains("expected duration 8.2"), "{a}");
}

/// An error in what the durations file holds (poses, stationary tasks)
/// names the durations file and its line; a name the CSV pair would trim is refused
/// before anything is written.
#[test]
fn convert_blames_the_durations_file_and_refuses_names_csv_would_trim() {
    let dir = tempfile::tempdir().unwrap();
    let d = |n: &str| dir.path().join(n).to_str().unwrap().to_string();
    let inst = examples().join("pcb-poses.json");
    let durations = csv_pair(&inst, &d("s.csv"), &d("d.csv"));
    for (from, to, want) in [
        ("task,,T1,", "task,,T9,", "line 2: poses[0].task = \"T9\""),
        (
            "stationary,POWER_CYCLE,4",
            "stationary,POWER_CYCLE,-4",
            "line 9: stationary.POWER_CYCLE = -4",
        ),
        (
            "stationary,POWER_CYCLE,4\n",
            "",
            "line 2: poses: task \"POWER_CYCLE\"",
        ),
        (
            "stationary,POWER_CYCLE,4\n",
            "stationary,POWER_CYCLE,4\nstationary,POWER_CYCLE,4\n",
            "line 10: stationary: name \"POWER_CYCLE\" is used twice",
        ),
    ] {
        assert!(durations.contains(from), "{from}");
        std::fs::write(d("bad.csv"), durations.replace(from, to)).unwrap();
        let err = fails_cleanly(
            &[
                "convert",
                "--signatures",
                &d("s.csv"),
                "--durations",
                &d("bad.csv"),
                "-o",
                &d("x.json"),
            ],
            &["bad.csv", want],
        );
        assert!(!err.contains("s.csv:"), "{err}");
        assert!(!Path::new(&d("x.json")).exists());
    }
    let text = std::fs::read_to_string(&inst).unwrap();
    for (from, to) in [("\"T1\"", "\" T1\""), ("\"F2\"", "\"F2 \"")] {
        assert!(text.contains(from), "{from}");
        std::fs::write(d("spaced.json"), text.replace(from, to)).unwrap();
        let name = to.trim_matches('"');
        fails_cleanly(
            &[
                "convert",
                &d("spaced.json"),
                "--signatures",
                &d("s2.csv"),
                "--durations",
                &d("d2.csv"),
            ],
            &["spaced.json", &format!("{name:?}"), "trims"],
        );
        assert!(!Path::new(&d("s2.csv")).exists() && !Path::new(&d("d2.csv")).exists());
    }
}

#[test]
fn solve_writes_the_pose_of_each_vertex_and_run_and_export_tell_it() {
    let dir = tempfile::tempdir().unwrap();
    let inst = dir.path().join("p.json");
    // pcb-poses without the power cycle: every method solves it.
    let text = std::fs::read_to_string(examples().join("pcb-poses.json"))
        .unwrap()
        .replace("\"T4\", \"POWER_CYCLE\"]", "\"T4\"]")
        .replace("  \"stationary\": {\"POWER_CYCLE\": 4.0},\n", "")
        .replace(
            "0.35, \"signature\": \"00000\"",
            "0.50, \"signature\": \"0000\"",
        )
        .replace("\"signature\": \"01100\"", "\"signature\": \"0110\"")
        .replace("\"signature\": \"01000\"", "\"signature\": \"0100\"")
        .replace("\"signature\": \"11111\"", "\"signature\": \"1111\"")
        .replace(
            ",\n    {\"name\": \"F5\", \"probability\": 0.15, \"signature\": \"00001\"}",
            "",
        );
    std::fs::write(&inst, text).unwrap();
    let (i, t) = (inst.to_str().unwrap(), dir.path().join("t.json"));
    let printed = ok(&[
        "solve",
        i,
        "--method",
        "exact",
        "--tree-out",
        t.to_str().unwrap(),
    ]);
    assert!(
        printed.contains("T1 @ P1?") && printed.contains("T2 @ P2b?"),
        "{printed}"
    );
    let tree = std::fs::read_to_string(&t).unwrap();
    assert!(tree.contains("\"pose\": \"P2b\""), "{tree}");
    let t = t.to_str().unwrap();
    let next = ok(&["run", i, t, "--outcomes", "p", "--json"]);
    assert!(next.contains("\"pose\":\"P2b\""), "{next}");
    let table = ok(&["export", i, t, "--format", "csv"]);
    assert!(table.lines().any(|l| l.contains(",T2,P2b,")), "{table}");
    // The scenario MILP takes poses too, and reaches the same optimum.
    let value = |m: &str| -> f64 {
        let out = ok(&["solve", i, "--method", m, "--json"]);
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        v["value"].as_f64().unwrap()
    };
    assert!((value("milp") - value("exact")).abs() < 1e-6);
}
