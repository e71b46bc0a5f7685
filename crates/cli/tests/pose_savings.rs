//! `diagseq pose-savings` end to end: a generated instance with poses and
//! stationary tasks gets one CSV row whose optimum choosing the pose is
//! `solve --method exact`'s value and never above the fixed-pose optima; an
//! instance without poses is refused in one line.

mod common;
use common::{bin, fails_cleanly};
use std::process::Command;

#[test]
fn a_generated_pose_instance_gets_a_consistent_row_and_a_chart() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = Command::new(bin())
        .args(["generate", "-n", "7", "-k", "8", "-s", "3", "-c", "1"])
        .args(["--poses", "3", "--stationary", "2", "-o"])
        .arg(d)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let inst = d.join("diag7x8p3s2_1.json");
    let (csv, plots) = (d.join("s.csv"), d.join("plots"));
    let o = Command::new(bin())
        .arg("pose-savings")
        .arg(&inst)
        .arg("--csv")
        .arg(&csv)
        .arg("--plot")
        .arg(&plots)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(
        table.contains("medians") && table.contains("7x8+2"),
        "{table}"
    );
    assert!(plots.join("pose-savings.svg").exists());
    let mut r = csv::Reader::from_path(&csv).unwrap();
    let head = r.headers().unwrap().clone();
    let rows: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
    assert_eq!(rows.len(), 1);
    let get = |name: &str| -> &str {
        let i = head.iter().position(|h| h == name).unwrap();
        rows[0].get(i).unwrap()
    };
    let num = |name: &str| -> f64 { get(name).parse().unwrap() };
    for s in ["status_choose", "status_first", "status_fixed"] {
        assert_eq!(get(s), "optimal", "{s}");
    }
    let (a, b, c) = (num("value_choose"), num("value_first"), num("value_fixed"));
    assert!(a <= c + 1e-9 && c <= b + 1e-9, "{a} {c} {b}");
    assert_eq!(num("stationary"), 2.0);
    assert!((num("saving_first") - (b - a) / b).abs() < 1e-9);
    // (a) is the instance's own optimum.
    let o = Command::new(bin())
        .args(["solve", "-m", "exact", "--json"])
        .arg(&inst)
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!((v["value"].as_f64().unwrap() - a).abs() < 1e-9);
}

#[test]
fn an_instance_without_poses_is_refused_in_one_line() {
    let pcb = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/pcb4.json");
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("s.csv");
    fails_cleanly(
        &["pose-savings", pcb, "--csv", csv.to_str().unwrap()],
        &["pcb4.json", "no poses field"],
    );
    assert!(!csv.exists());
}
