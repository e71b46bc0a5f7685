//! The exact solver against the committed results: every optimum that a
//! committed `runs.csv` holds as proven (status optimal) is found again by
//! today's solver on the same instance, regenerated from the experiment's
//! config (and, where the row has one, with the same instance digest: the
//! heuristics' 48 rows; the older files have no digest column), to a
//! relative 1e-6; and the committed files agree with each other where they
//! hold the same instance. Instances are keyed by (seed, name): the name
//! gives the size, poses and stationary tasks, which is all a block sets.
//!
//! The test run checks the instances of at most 60 faults (the sweep's
//! 5x5 to 30x60, Table 1's 5x5 and 10x10, the heuristics' 10x10 to 30x60);
//! the ignored test checks every size up to 100 faults (40x80 and 50x100
//! take minutes):
//!
//! ```text
//! cargo test --release -p diagseq-runner --test committed -- --ignored
//! ```

use diagseq_core::{Instance, Status};
use diagseq_runner::experiment::{config_instances, instance_digest, read_config, read_rows, Row};
use diagseq_runner::{run, Method, RunOptions};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The committed result folders and the configs that made them.
const COMMITTED: [(&str, &str); 7] = [
    ("experiments/sweep.toml", "results/sweep/runs.csv"),
    ("experiments/heuristics.toml", "results/heuristics/runs.csv"),
    ("experiments/table1.toml", "results/table1-30s/runs.csv"),
    ("experiments/table1.toml", "results/table1-600s/runs.csv"),
    ("experiments/milp10-ls.toml", "results/milp10-ls/runs.csv"),
    (
        "experiments/milp-models.toml",
        "results/milp-models/before/runs.csv",
    ),
    (
        "experiments/milp-models.toml",
        "results/milp-models/after/runs.csv",
    ),
];

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The seed of a config and its instances by name, as the experiment
/// runner makes them.
fn instances(config: &str) -> (u64, HashMap<String, Instance>) {
    let cfg = read_config(&root().join(config)).unwrap();
    let mut out = HashMap::new();
    for inst in config_instances(&cfg).unwrap() {
        let name = inst.name().to_string();
        assert!(
            out.insert(name.clone(), inst).is_none(),
            "{config}: {name} twice"
        );
    }
    (cfg.seed, out)
}

/// The proven optima of a committed runs.csv.
fn proven(csv: &str) -> Vec<Row> {
    read_rows(&root().join(csv))
        .unwrap()
        .into_iter()
        .filter(|r| r.method == "exact" && r.status == Status::Optimal)
        .collect()
}

/// Solves every committed proven optimum of at most `max_faults` faults
/// again; returns how many were checked.
fn check(max_faults: usize) -> usize {
    let mut solved: HashMap<(u64, String), f64> = HashMap::new();
    let mut checked = 0;
    for (config, csv) in COMMITTED {
        let (seed, insts) = instances(config);
        for row in proven(csv) {
            let want = row.value.unwrap();
            let Some(inst) = insts.get(&row.instance) else {
                panic!("{csv}: {} is not an instance of {config}", row.instance);
            };
            assert_eq!(row.seed, seed, "{csv}: {}", row.instance);
            assert_eq!(row.faults, inst.faults().len(), "{csv}: {}", row.instance);
            assert_eq!(row.tasks, inst.tasks().len(), "{csv}: {}", row.instance);
            if !row.digest.is_empty() {
                assert_eq!(
                    row.digest,
                    instance_digest(inst),
                    "{csv}: {} is not the instance {config} makes",
                    row.instance
                );
            }
            if row.faults > max_faults {
                continue;
            }
            let key = (seed, row.instance.clone());
            let got = *solved.entry(key).or_insert_with(|| {
                let out = run(inst, Method::Exact, &RunOptions::default()).unwrap();
                assert_eq!(out.status, Status::Optimal, "{}", row.instance);
                out.value.unwrap()
            });
            assert!(
                (got - want).abs() <= 1e-6 * want,
                "{csv}: {}: the solver's optimum {got} against the committed {want}",
                row.instance
            );
            checked += 1;
        }
    }
    checked
}

#[test]
fn the_committed_proven_optima_are_found_again_up_to_60_faults() {
    let checked = check(60);
    // The sweep's 50 (5x5 to 30x60), the heuristics' 30 (10x10 to 30x60),
    // Table 1's 2 x 10, milp10-ls's 5 and milp-models' 2 x 10.
    assert_eq!(checked, 125, "{checked} rows checked");
}

#[test]
#[ignore = "minutes: every committed size up to 50x100"]
fn the_committed_proven_optima_are_found_again_at_every_size() {
    // The sweep's 70, the heuristics' 48 (two 50x100 runs hit their
    // limit), Table 1's 2 x 10, milp10-ls's 5 and milp-models' 2 x 10.
    let checked = check(100);
    assert_eq!(checked, 163, "{checked} rows checked");
}

#[test]
fn the_list_holds_every_committed_runs_csv() {
    fn walk(dir: &Path, out: &mut Vec<String>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(&path, out);
            } else if path.file_name().is_some_and(|n| n == "runs.csv") {
                let rel = path.strip_prefix(root()).unwrap();
                out.push(rel.to_string_lossy().replace('\\', "/"));
            }
        }
    }
    let mut found = Vec::new();
    walk(&root().join("results"), &mut found);
    found.sort();
    let mut listed: Vec<String> = COMMITTED.iter().map(|(_, c)| c.to_string()).collect();
    listed.sort();
    assert_eq!(
        found, listed,
        "add a new runs.csv to COMMITTED with its config"
    );
}

#[test]
fn the_committed_files_agree_on_every_instance_they_share() {
    let mut seen: HashMap<(u64, String), (f64, &str)> = HashMap::new();
    let mut shared = 0;
    for (_, csv) in COMMITTED {
        for row in proven(csv) {
            let v = row.value.unwrap();
            let key = (row.seed, row.instance.clone());
            match seen.get(&key) {
                Some(&(w, first)) => {
                    assert!(
                        (v - w).abs() <= 1e-9 * w,
                        "{}: {v} in {csv} against {w} in {first}",
                        row.instance
                    );
                    shared += 1;
                }
                None => {
                    seen.insert(key, (v, csv));
                }
            }
        }
    }
    // The bench's cached optima (the same seed-1 instances).
    let text = std::fs::read_to_string(root().join("results/bench/optima.csv")).unwrap();
    for line in text.lines().skip(1) {
        let (name, v) = line.split_once(',').unwrap();
        let v: f64 = v.parse().unwrap();
        let Some(&(w, first)) = seen.get(&(1, name.to_string())) else {
            panic!("optima.csv: {name} is in no committed runs.csv");
        };
        assert!(
            (v - w).abs() <= 1e-9 * w,
            "{name}: {v} in optima.csv against {w} in {first}"
        );
        shared += 1;
    }
    // 163 proven rows of 70 instances, and optima.csv's 50.
    assert_eq!(shared, 143, "{shared} shared rows");
}
