//! Multiple faults through the binary: `expand` writes the hypotheses as a
//! plain instance that reads back with the same optimum; `solve` takes a
//! max_faults instance directly and names hypotheses; methods that do not
//! yet support ambiguity groups refuse such instances in one line.

mod common;
use common::{bin, fails_cleanly};
use std::process::Command;

const MF: &str = r#"{"name": "mf", "tasks": ["A", "B", "C"], "max_faults": 2,
 "faults": [{"name": "F1", "probability": 0.1, "signature": "100"},
            {"name": "F2", "probability": 0.2, "signature": "010"},
            {"name": "F3", "probability": 0.05, "signature": "001"}],
 "durations": [[0, 1, 2, 3], [1, 0, 1, 2], [2, 1, 0, 1], [3, 2, 1, 0]]}"#;

fn json(args: &[&str]) -> serde_json::Value {
    let o = Command::new(bin()).args(args).output().unwrap();
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn expand_writes_the_hypotheses_and_solving_either_file_agrees() {
    let dir = tempfile::tempdir().unwrap();
    let mf = dir.path().join("mf.json");
    std::fs::write(&mf, MF).unwrap();
    let out = dir.path().join("sub/mfx.json");
    let (mf_s, out_s) = (mf.to_str().unwrap(), out.to_str().unwrap());
    let o = Command::new(bin())
        .args(["expand", mf_s, "-o", out_s])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(!text.contains("max_faults") && text.contains("\"ambiguity_groups\": true"));
    for name in ["F1+F2", "F1+F3", "F2+F3"] {
        assert!(text.contains(name), "{name} missing");
    }
    let a = json(&["solve", mf_s, "-m", "exact", "--json"]);
    let b = json(&["solve", out_s, "-m", "exact", "--json"]);
    assert_eq!(a["value"], b["value"]);
    // `faults` counts the file's faults, as in `validate --json`; the
    // expanded file's faults are the six hypotheses.
    assert_eq!(
        (&a["faults"], &a["max_faults"], &a["hypotheses"]),
        (
            &serde_json::json!(3),
            &serde_json::json!(2),
            &serde_json::json!(6)
        )
    );
    assert_eq!(b["faults"], 6);
    assert!(b["max_faults"].is_null() && b["hypotheses"].is_null());
    assert!(a["tree"].to_string().contains("F1+F2"));
    // A plain instance has nothing to expand.
    let pcb = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/pcb4.json");
    fails_cleanly(&["expand", pcb, "-o", out_s], &["max_faults"]);
}

#[test]
fn every_method_solves_a_group_instance_and_names_the_group() {
    let dir = tempfile::tempdir().unwrap();
    // F2 and F3 share a signature: a group.
    let g = dir.path().join("g.json");
    std::fs::write(
        &g,
        MF.replace("\"max_faults\": 2,", "\"ambiguity_groups\": true,")
            .replace("\"001\"", "\"010\"")
            .replace("0.1,", "0.5,")
            .replace("0.2,", "0.3,")
            .replace("0.05,", "0.2,"),
    )
    .unwrap();
    let gs = g.to_str().unwrap();
    let exact = json(&["solve", gs, "-m", "exact", "--json"]);
    for m in ["epc", "ls", "best", "exact", "fixed-stop", "milp-sg"] {
        let o = json(&["solve", gs, "-m", m, "--json"]);
        assert!(
            o["value"].as_f64().unwrap() >= exact["value"].as_f64().unwrap() - 1e-9,
            "{m}"
        );
        assert!(
            o["tree"].to_string().contains(r#"{"faults":["F2","F3"]}"#),
            "{m}: {}",
            o["tree"]
        );
    }
    // Too many hypotheses (100 faults, 3 at once): the count is named.
    let big: Vec<String> = (0..100)
        .map(|i| format!(r#"{{"name": "F{i}", "probability": 0.01, "signature": "100"}}"#))
        .collect();
    let text = format!(
        r#"{{"name": "big", "tasks": ["A", "B", "C"], "max_faults": 3, "faults": [{}], "durations": [[0, 1, 2, 3], [1, 0, 1, 2], [2, 1, 0, 1], [3, 2, 1, 0]]}}"#,
        big.join(", ")
    );
    let b = dir.path().join("big.json");
    std::fs::write(&b, text).unwrap();
    fails_cleanly(&["validate", b.to_str().unwrap()], &["166750 hypotheses"]);
}

#[test]
fn generate_writes_multi_fault_instances_and_single_fault_cost_judges_them() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let gen = |out: &str| {
        let o = Command::new(bin())
            .args(["generate", "-n", "6", "-k", "6", "-s", "3", "-c", "2"])
            .args(["--max-faults", "2", "--fault-rate", "0.5", "-o", out])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    gen(d);
    let f = dir.path().join("diag6x6_1.json");
    let text = std::fs::read_to_string(&f).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["max_faults"], 2);
    // No fault-free fault; marginals sum to the fault rate (rounding aside).
    let faults = v["faults"].as_array().unwrap();
    assert!(faults.iter().all(|f| f["signature"] != "000000"));
    let rate: f64 = faults
        .iter()
        .map(|f| f["probability"].as_f64().unwrap())
        .sum();
    assert!((rate - 0.5).abs() < 1e-6, "{rate}");
    // Byte-identical per seed (a second run into another folder).
    let again = dir.path().join("again");
    gen(again.to_str().unwrap());
    assert_eq!(
        std::fs::read(again.join("diag6x6_1.json")).unwrap(),
        text.as_bytes()
    );
    // Solved directly: 6 + 15 hypotheses.
    let s = json(&["solve", f.to_str().unwrap(), "-m", "exact", "--json"]);
    assert_eq!(s["status"], "optimal");
    let csv = dir.path().join("cost.csv");
    let g2 = dir.path().join("diag6x6_2.json");
    let o = Command::new(bin())
        .args([
            "single-fault-cost",
            f.to_str().unwrap(),
            g2.to_str().unwrap(),
        ])
        .args(["--csv", csv.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut r = csv::Reader::from_path(&csv).unwrap();
    let heads = r.headers().unwrap().clone();
    let col = |name: &str| heads.iter().position(|h| h == name).unwrap();
    let rows: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
    assert_eq!(rows.len(), 2);
    for row in rows {
        let get = |name: &str| row[col(name)].parse::<f64>().unwrap();
        assert_eq!(get("hypotheses"), 21.0);
        let total = get("single_correct") + get("single_incomplete") + get("single_wrong");
        assert!((total - 1.0).abs() < 1e-9);
        // Exactly the single-fault hypotheses are diagnosed correctly.
        assert!((get("single_correct") - (1.0 - get("p_several"))).abs() < 1e-9);
        // The multi-fault optimum is the value `solve` gives the world.
        assert_eq!(&row[col("multi_status")], "optimal");
    }
    // A single-fault instance is refused in one line.
    let plain = dir.path().join("plain.json");
    std::fs::write(&plain, MF.replace("\"max_faults\": 2,", "")).unwrap();
    fails_cleanly(
        &["single-fault-cost", plain.to_str().unwrap()],
        &["no max_faults"],
    );
}

#[test]
fn reports_tell_hypotheses_from_faults_and_name_the_bound_in_effect() {
    let dir = tempfile::tempdir().unwrap();
    let mf = dir.path().join("mf.json");
    std::fs::write(&mf, MF).unwrap();
    let mf_s = mf.to_str().unwrap();
    let text = |args: &[&str]| {
        let o = Command::new(bin()).args(args).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8(o.stdout).unwrap()
    };
    let s = text(&["solve", mf_s, "-m", "exact"]);
    assert!(
        s.starts_with(
            "instance        mf (3 tasks, 6 hypotheses of 3 faults, at most 2 at once)\n"
        ),
        "{s}"
    );
    // max_faults above the number of faults: the bound in effect is K.
    let m50 = dir.path().join("m50.json");
    std::fs::write(&m50, MF.replace("\"max_faults\": 2", "\"max_faults\": 50")).unwrap();
    let m50_s = m50.to_str().unwrap();
    let v = text(&["validate", m50_s]);
    assert!(
        v.contains("faults        3 (max_faults 50, so at most 3 at once: 7 hypotheses, each a set of 1 to 3 faults)"),
        "{v}"
    );
    let s = text(&["solve", m50_s, "-m", "epc"]);
    assert!(
        s.contains("(3 tasks, 7 hypotheses of 3 faults, at most 3 at once)"),
        "{s}"
    );
    let v = json(&["validate", m50_s, "--json"]);
    assert_eq!(
        (&v["faults"], &v["max_faults"]),
        (&serde_json::json!(3), &serde_json::json!(50))
    );
    // A plain instance keeps its header.
    let pcb = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/pcb4.json");
    let s = text(&["solve", pcb, "-m", "epc"]);
    assert!(
        s.starts_with("instance        pcb4 (4 tasks, 4 faults)\n"),
        "{s}"
    );
    // generate writes max_faults as given, so it refuses one above K.
    let out = dir.path().join("gen");
    common::usage_error(
        &[
            "generate",
            "-n",
            "6",
            "-k",
            "5",
            "-s",
            "1",
            "--max-faults",
            "9",
            "-o",
            out.to_str().unwrap(),
        ],
        &[
            "--max-faults 9: above the 5 faults of each instance",
            "give --max-faults 5 or less",
        ],
    );
    assert!(!out.exists(), "nothing written");
    let o = Command::new(bin())
        .args([
            "generate",
            "-n",
            "6",
            "-k",
            "5",
            "-s",
            "1",
            "--max-faults",
            "5",
            "-o",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn single_fault_cost_refuses_before_its_table_and_reports_once() {
    let dir = tempfile::tempdir().unwrap();
    // 200 faults with m = 3: 1,333,500 hypotheses, past the supported 100,000.
    let faults: Vec<String> = (1..=200)
        .map(|k| {
            format!(
                r#"{{"name": "F{k}", "probability": 0.001, "signature": "{:03b}"}}"#,
                k % 8
            )
        })
        .collect();
    let big = format!(
        r#"{{"name": "big", "tasks": ["A", "B", "C"], "max_faults": 3, "faults": [{}],
 "durations": [[0, 1, 2, 3], [1, 0, 1, 2], [2, 1, 0, 1], [3, 2, 1, 0]]}}"#,
        faults.join(",")
    );
    let big_p = dir.path().join("big.json");
    std::fs::write(&big_p, big).unwrap();
    let mf = dir.path().join("mf.json");
    std::fs::write(&mf, MF).unwrap();
    let (big_s, mf_s) = (big_p.to_str().unwrap(), mf.to_str().unwrap());
    for (args, expect) in [
        (
            vec!["single-fault-cost", big_s],
            vec!["big.json", "1333500 hypotheses", "at most 100000"],
        ),
        (
            vec!["single-fault-cost", mf_s, "-m", "fixed-full"],
            vec!["fixed-full runs a fixed sequence"],
        ),
    ] {
        // One line (the cause not repeated after it), nothing on stdout.
        let err = fails_cleanly(&args, &expect);
        let last = expect[expect.len() - 1];
        assert_eq!(err.matches(last).count(), 1, "the cause repeated: {err}");
        let o = Command::new(bin()).args(&args).output().unwrap();
        assert!(
            o.stdout.is_empty(),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stdout)
        );
    }
    // Too wide for the exact solver (4,581 distinct signatures): refused
    // before the table too, the default method being exact.
    let gen = dir.path().join("wide");
    let o = Command::new(bin())
        .args([
            "generate",
            "-n",
            "20",
            "-k",
            "100",
            "-s",
            "1",
            "--max-faults",
            "2",
            "-o",
        ])
        .arg(&gen)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let wide = gen.join("diag20x100_1.json");
    let args = ["single-fault-cost", wide.to_str().unwrap()];
    fails_cleanly(&args, &["at most 4096 distinct signatures", "has 4581"]);
    let o = Command::new(bin()).args(args).output().unwrap();
    assert!(
        o.stdout.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    // Past 2^128 hypotheses, the count is written out, not a saturated one.
    let all = dir.path().join("all.json");
    std::fs::write(
        &all,
        std::fs::read_to_string(&big_p)
            .unwrap()
            .replace("\"max_faults\": 3", "\"max_faults\": 200"),
    )
    .unwrap();
    fails_cleanly(
        &["validate", all.to_str().unwrap()],
        &["about 1.607e60 hypotheses"],
    );
    // A picture of a multi-fault tree counts hypotheses.
    let tree = dir.path().join("t.json");
    let dot = dir.path().join("t.dot");
    let o = Command::new(bin())
        .args(["solve", mf_s, "-m", "exact", "-o", tree.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = Command::new(bin())
        .args([
            "draw",
            mf_s,
            tree.to_str().unwrap(),
            "-o",
            dot.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let d = std::fs::read_to_string(&dot).unwrap();
    assert!(d.contains("6 hypotheses of 3 faults"), "{d}");
}
