//! Experiments through the `diagseq` binary: the same config gives the same
//! CSV bytes (times aside) with --jobs 1 and --jobs 2, run twice; merged
//! shards equal a single run; an experiment interrupted with SIGINT keeps a
//! valid CSV of its finished runs and the rerun completes the rest with no
//! duplicate rows; solved trees are byte-identical run to run.

use std::collections::BTreeSet;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_diagseq"))
}

const CONFIG: &str = r#"
name = "determinism"
seed = 7
methods = ["epc", "ls", "ls-dup", "ls-regen", "exact", "fixed-full", "fixed-stop", "milp-sg"]

[[instances]]
tasks = 4
faults = 5
count = 2
methods = ["milp", "milp-sg", "epc", "ls", "exact", "fixed-full", "fixed-stop"]

[[instances]]
tasks = 8
faults = 12
count = 3

[[instances]]
tasks = 15
faults = 20
count = 2
methods = ["epc", "ls", "exact", "fixed-stop"]
"#;

fn experiment(config: &Path, out: &Path, extra: &[&str]) {
    let o = Command::new(bin())
        .arg("experiment")
        .arg(config)
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "experiment failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// The CSV's lines with the time_s column blanked.
fn without_times(csv: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let t = header.iter().position(|h| *h == "time_s").unwrap();
    let mut out = vec![header.join(",")];
    for l in lines {
        let mut r = csv::ReaderBuilder::new()
            .has_headers(false)
            .from_reader(l.as_bytes());
        let rec = r.records().next().unwrap().unwrap();
        let fields: Vec<String> = rec
            .iter()
            .enumerate()
            .map(|(i, f)| if i == t { String::new() } else { f.to_string() })
            .collect();
        out.push(fields.join(","));
    }
    out
}

#[test]
fn same_bytes_with_one_or_two_jobs_twice_and_merged_shards_equal_a_single_run() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("c.toml");
    std::fs::write(&cfg, CONFIG).unwrap();
    let runs: Vec<(&str, Vec<&str>)> = vec![
        ("j1a", vec!["--jobs", "1"]),
        ("j1b", vec!["--jobs", "1"]),
        ("j2a", vec!["--jobs", "2"]),
        ("j2b", vec!["--jobs", "2"]),
    ];
    let mut tables = Vec::new();
    for (name, args) in &runs {
        let out = dir.path().join(name);
        experiment(&cfg, &out, args);
        tables.push(without_times(&out.join("runs.csv")));
    }
    // 2 x 7 + 3 x 8 + 2 x 4 runs, one row each.
    assert_eq!(tables[0].len(), 1 + 14 + 24 + 8);
    for (t, (name, _)) in tables.iter().zip(&runs) {
        assert_eq!(t, &tables[0], "{name} differs from j1a");
    }
    assert!(
        tables[0].iter().skip(1).all(|l| !l.contains(",error,")),
        "{:?}",
        tables[0]
    );

    let mut shard_csvs = Vec::new();
    for i in 1..=3 {
        let out = dir.path().join(format!("shard{i}"));
        experiment(&cfg, &out, &["--jobs", "1", "--shard", &format!("{i}/3")]);
        let rows = without_times(&out.join("runs.csv")).len() - 1;
        assert!(rows > 0 && rows < 46, "shard {i}: {rows} rows");
        shard_csvs.push(out.join("runs.csv"));
    }
    let merged = dir.path().join("merged.csv");
    let o = Command::new(bin())
        .arg("merge")
        .args(&shard_csvs)
        .arg("--out")
        .arg(&merged)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        without_times(&merged),
        tables[0],
        "merged shards != single run"
    );
}

#[test]
fn solved_trees_are_byte_identical_run_to_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = Command::new(bin())
        .args(["generate", "--tasks", "12", "--faults", "20", "--seed", "3"])
        .arg("--out")
        .arg(d)
        .output()
        .unwrap();
    assert!(o.status.success());
    let inst = d.join("diag12x20_1.json");
    for method in ["epc", "ls", "exact", "fixed-stop", "milp-sg"] {
        let mut bytes = Vec::new();
        for rep in 0..2 {
            let t = d.join(format!("{method}-{rep}.json"));
            let o = Command::new(bin())
                .arg("solve")
                .arg(&inst)
                .args(["--method", method, "--tree-out"])
                .arg(&t)
                .output()
                .unwrap();
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            bytes.push(std::fs::read(&t).unwrap());
        }
        assert_eq!(bytes[0], bytes[1], "{method}: trees differ between runs");
    }
}

fn keys(csv: &Path) -> Vec<(String, String)> {
    let mut r = csv::Reader::from_path(csv).unwrap();
    r.records()
        .map(|x| {
            let x = x.unwrap();
            (x[0].to_string(), x[4].to_string())
        })
        .collect()
}

#[test]
fn an_interrupted_experiment_keeps_its_rows_and_the_rerun_completes_without_duplicates() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("slow.toml");
    // Each MILP run takes its whole 1 s limit at 10x10: 6 runs, 1 job.
    std::fs::write(
        &cfg,
        "name = \"slow\"\nseed = 2\nmethods = [\"milp\", \"epc\"]\nmilp_time_limit = 1\n\
         milp_warm_start = \"none\"\n[[instances]]\ntasks = 10\nfaults = 10\ncount = 3\n",
    )
    .unwrap();
    let out = dir.path().join("out");
    let mut cmd = Command::new(bin());
    cmd.arg("experiment")
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .args(["--jobs", "1"])
        .stdout(Stdio::null())
        .stderr(Stdio::null());
    // A shell without job control starts background jobs with SIGINT
    // ignored, and the child would inherit that (CI runs tests so): give
    // it the default disposition a user's Ctrl-C meets.
    // SAFETY: signal(2) is async-signal-safe, as pre_exec requires.
    unsafe {
        cmd.pre_exec(|| {
            libc::signal(libc::SIGINT, libc::SIG_DFL);
            Ok(())
        });
    }
    let mut child = cmd.spawn().unwrap();
    let csv = out.join("runs.csv");
    // Interrupt once at least one row is in, well before all six are.
    let t0 = Instant::now();
    loop {
        std::thread::sleep(Duration::from_millis(50));
        if csv.exists() && !keys(&csv).is_empty() {
            break;
        }
        assert!(t0.elapsed() < Duration::from_secs(60), "no row after 60 s");
    }
    // SAFETY: kill(2) on the pid of a child this test spawned and has not
    // yet waited for, so the pid cannot have been reused.
    let sent = unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) };
    assert_eq!(sent, 0, "kill(SIGINT) failed");
    let status = child.wait().unwrap();
    assert!(!status.success(), "the interrupted run exited 0");
    let before = keys(&csv);
    assert!(
        !before.is_empty() && before.len() < 6,
        "{} rows after the interrupt",
        before.len()
    );
    let first_rows: BTreeSet<String> = without_times(&csv).into_iter().skip(1).collect();

    experiment(&cfg, &out, &["--jobs", "1"]);
    let after = keys(&csv);
    assert_eq!(after.len(), 6, "{after:?}");
    let unique: BTreeSet<_> = after.iter().cloned().collect();
    assert_eq!(unique.len(), 6, "duplicate rows: {after:?}");
    let final_rows: BTreeSet<String> = without_times(&csv).into_iter().skip(1).collect();
    assert!(
        first_rows.is_subset(&final_rows),
        "rows finished before the interrupt were changed"
    );
}

#[test]
fn a_cut_last_row_is_dropped_and_rerun() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("c.toml");
    std::fs::write(
        &cfg,
        "name = \"cut\"\nseed = 1\nmethods = [\"epc\", \"ls\"]\n[[instances]]\ntasks = 6\nfaults = 6\ncount = 2\n",
    )
    .unwrap();
    let out = dir.path().join("out");
    experiment(&cfg, &out, &["--jobs", "1"]);
    let csv = out.join("runs.csv");
    let full = without_times(&csv);
    // Simulate a crash in the middle of writing the last row.
    let text = std::fs::read_to_string(&csv).unwrap();
    let cut = &text[..text.trim_end().len() - 12];
    std::fs::write(&csv, cut).unwrap();
    experiment(&cfg, &out, &["--jobs", "1"]);
    assert_eq!(without_times(&csv), full);
}
