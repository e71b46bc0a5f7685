//! No panic is reachable from the command line: random argument lists over
//! every subcommand's flags and awkward values, with random and mutated
//! bytes as the instance, tree, config and result files. Every run must end
//! with exit 0, 1 (bad input) or 2 (usage), never 101 (a panic), and never
//! print a backtrace.

use proptest::prelude::*;
use proptest::sample::select;
use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_diagseq"))
}

const INSTANCE: &str = include_str!("../../../examples/pcb4.json");
const TREE: &str = include_str!("../../../examples/pcb4.tree.json");
const CONFIG: &str = "name = \"f\"\nseed = 1\nmethods = [\"epc\"]\n[[instances]]\ntasks = 3\nfaults = 3\ncount = 1\n";
const RUNS: &str = "instance,tasks,faults,seed,method,value,lower_bound,gap,status,time_s,message\nx,3,3,1,epc,1.5,,,heuristic,0.001,\n";

/// Commands that finish in milliseconds on tiny inputs (bench and a valid
/// experiment would run for seconds, and are tested elsewhere).
const COMMANDS: &[&str] = &[
    "generate",
    "validate",
    "evaluate",
    "convert",
    "draw",
    "solve",
    "experiment",
    "report",
    "plot",
    "merge",
    "expand",
    "run",
    "export",
];

const WORDS: &[&str] = &[
    "INST",
    "TREE",
    "CONF",
    "RUNS",
    "MISSING",
    "DIR",
    "OUTFILE",
    "OUTPNG",
    "OUTDOT",
    "--method",
    "-m",
    "epc",
    "ls",
    "exact",
    "milp",
    "milp-sg",
    "fixed-full",
    "fixed-stop",
    "ls-dup",
    "--time-limit",
    "-t",
    "--memory-limit",
    "--json",
    "--tree-out",
    "-o",
    "--out",
    "--model",
    "state-graph",
    "scenario",
    "--warm-start",
    "none",
    "--threads",
    "--seed",
    "--count",
    "-n",
    "-k",
    "--tasks",
    "--faults",
    "--fail-density",
    "--alpha",
    "--normalise",
    "--signatures",
    "--durations",
    "--format",
    "latex",
    "csv",
    "--table",
    "sweep",
    "--jobs",
    "-j",
    "--shard",
    "--no-cache",
    "--no-incumbent",
    "--operators",
    "duplication",
    "--repair-out",
    "--ignore-name",
    "--force",
    "--jsonl",
    "--outcomes",
    "pf",
    "T1=fail",
    "--layout",
    "compact",
    "json-table",
    "0",
    "1",
    "2",
    "3",
    "-1",
    "1e20",
    "nan",
    "inf",
    "0.5",
    "abc",
    "",
    "1/0",
    "2/1",
    "--",
    "-",
    "--help",
    "--version",
    "--write-model",
    "OUTLP",
];

/// A file's bytes: valid, mutated, truncated, or random.
fn content(valid: &'static str) -> impl Strategy<Value = Vec<u8>> {
    let n = valid.len();
    prop_oneof![
        Just(valid.as_bytes().to_vec()),
        (0..n).prop_map(move |cut| valid.as_bytes()[..cut].to_vec()),
        prop::collection::vec((0..n, any::<u8>()), 1..6).prop_map(move |edits| {
            let mut b = valid.as_bytes().to_vec();
            for (i, x) in edits {
                b[i] = x;
            }
            b
        }),
        prop::collection::vec(any::<u8>(), 0..64),
    ]
}

fn resolve(word: &str, d: &Path) -> String {
    let p = |name: &str| d.join(name).to_string_lossy().into_owned();
    match word {
        "INST" => p("inst.json"),
        "TREE" => p("tree.json"),
        "CONF" => p("conf.toml"),
        "RUNS" => p("runs.csv"),
        "MISSING" => p("missing.json"),
        "DIR" => d.to_string_lossy().into_owned(),
        "OUTFILE" => p("out/o.json"),
        "OUTPNG" => p("out/o.png"),
        "OUTDOT" => p("out/o.dot"),
        "OUTLP" => p("out/m.lp"),
        w => w.to_string(),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, failure_persistence: None, ..ProptestConfig::default() })]
    #[test]
    fn no_argument_list_or_file_content_makes_diagseq_panic(
        cmd in select(COMMANDS),
        words in prop::collection::vec(select(WORDS), 0..9),
        inst in content(INSTANCE),
        tree in content(TREE),
        conf in content(CONFIG),
        runs in content(RUNS),
    ) {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        std::fs::write(d.join("inst.json"), &inst).unwrap();
        std::fs::write(d.join("tree.json"), &tree).unwrap();
        std::fs::write(d.join("conf.toml"), &conf).unwrap();
        std::fs::write(d.join("runs.csv"), &runs).unwrap();
        let args: Vec<String> = std::iter::once(cmd.to_string())
            .chain(words.iter().map(|w| resolve(w, d)))
            .collect();
        // stdin an empty pipe, not /dev/null (a regular file on some
        // machines, holding what other tests wrote to it).
        let mut child = Command::new(bin())
            .args(&args)
            .current_dir(d)
            .stdin(std::process::Stdio::piped())
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdin.take());
        let o = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        prop_assert!(
            matches!(o.status.code(), Some(0..=2)),
            "{:?}: exit {:?}: {}", args, o.status.code(), err
        );
        prop_assert!(!err.contains("panicked"), "{:?}: {}", args, err);
    }
}
