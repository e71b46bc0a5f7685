//! What a reader sees, through the `diagseq` binary: Table 1's columns (the
//! paper's Gap without the exact solver, the gap to the optimum apart, every
//! column defined, left-out methods named, times with units), `report` of
//! an empty CSV, `bench`'s "–" for a method without a bound and its progress
//! lines, tree pictures (title, legend, units, layouts) and DOT, and the
//! charts' legends and axes.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_diagseq"))
}

fn run(args: &[&str]) -> Output {
    Command::new(bin()).args(args).output().unwrap()
}

fn ok(args: &[&str]) -> String {
    let o = run(args);
    assert!(
        o.status.success(),
        "{args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

const HEADER: &str =
    "instance,tasks,faults,seed,method,value,lower_bound,gap,status,time_s,message\n";

/// One 10x10 instance where local search is the best of the paper's three
/// methods (8.0) but the exact optimum is lower (7.6), a time-limited MILP,
/// and a milp-sg row Table 1 does not show.
fn write_runs(dir: &Path) -> PathBuf {
    let rows = "\
d_1,10,10,1,milp,9.0,4.0,0.5555,time_limit,600.0,
d_1,10,10,1,milp-sg,7.6,7.6,0.0,optimal,2.5,
d_1,10,10,1,epc,8.8,,,heuristic,0.0000347,
d_1,10,10,1,ls,8.0,,,local_optimum,0.000123,
d_1,10,10,1,exact,7.6,7.6,0.0,optimal,0.741,
d_1,10,10,1,fixed-full,12.0,,,heuristic,0.0001,
d_1,10,10,1,fixed-stop,10.0,,,heuristic,0.0001,
";
    let p = dir.join("runs.csv");
    std::fs::write(&p, format!("{HEADER}{rows}")).unwrap();
    p
}

fn cells<'a>(table: &'a str, row: &str) -> Vec<&'a str> {
    let line = table
        .lines()
        .find(|l| l.starts_with(&format!("| {row} ")))
        .unwrap();
    line.trim_matches('|').split('|').map(str::trim).collect()
}

#[test]
fn table1_has_the_papers_gap_and_the_gap_to_the_optimum_apart_with_definitions() {
    let dir = tempfile::tempdir().unwrap();
    let runs = write_runs(dir.path());
    let md = ok(&["report", runs.to_str().unwrap()]);
    let header = cells(&md, "Prob");
    let row = cells(&md, "d_1");
    let col = |name: &str, nth: usize| {
        let i = header
            .iter()
            .enumerate()
            .filter(|(_, h)| **h == name)
            .nth(nth)
            .unwrap()
            .0;
        row[i]
    };
    // The paper's Gap: relative to the best of MILP, EPC and LS (8.0).
    assert_eq!(
        col("Gap", 2),
        "0.00%",
        "LS is the best of the paper's methods"
    );
    assert_eq!(col("Gap", 0), "12.50%", "MILP 9.0 against 8.0");
    assert_eq!(col("Gap", 1), "10.00%", "EPC 8.8 against 8.0");
    // The gap to the optimum in its own columns.
    assert_eq!(col("LS gap to opt", 0), "5.26%");
    assert_eq!(col("Exact Sol", 0), "7.60");
    // Times in engineering units, the limit marked.
    assert_eq!(col("MILP time", 0), "600 s (limit)");
    assert_eq!(col("Exact time", 0), "741 ms");
    assert!(!md.contains("0.0000347"), "{md}");
    // Every column defined, the left-out methods named.
    for h in ["Gap", "MILP bound", "Exact Sol", "MILP time"] {
        assert!(md.contains(&format!("- **{h}**")), "{h} undefined:\n{md}");
    }
    assert!(
        md.contains("Not shown: the rows of milp-sg, fixed-full, fixed-stop"),
        "{md}"
    );
    let tex = ok(&["report", runs.to_str().unwrap(), "--format", "latex"]);
    assert!(
        tex.contains("\\textbf{Gap}") && tex.contains("741 ms"),
        "{tex}"
    );
    assert!(
        tex.contains("34.7 $\\mu$s") || tex.contains("Exact time"),
        "{tex}"
    );
}

#[test]
fn an_empty_csv_is_an_error_for_report_as_for_plot() {
    let dir = tempfile::tempdir().unwrap();
    let runs = dir.path().join("empty.csv");
    std::fs::write(&runs, HEADER).unwrap();
    for table in ["table1", "sweep"] {
        let o = run(&["report", runs.to_str().unwrap(), "--table", table]);
        assert_eq!(o.status.code(), Some(1));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains("empty.csv") && err.contains("no rows"),
            "{err}"
        );
        assert!(o.stdout.is_empty());
    }
}

/// What no run writes is refused, naming the file, the line and the
/// column: a run with two results, an impossible value; a last line cut
/// mid-write is left out with a warning; a method listed twice is refused.
#[test]
fn report_refuses_conflicting_and_impossible_rows_and_warns_of_a_cut_line() {
    let dir = tempfile::tempdir().unwrap();
    let good = std::fs::read_to_string(write_runs(dir.path())).unwrap();
    let refused = |name: &str, text: &str, want: &[&str]| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        for args in [
            vec!["report", p.to_str().unwrap()],
            vec![
                "plot",
                p.to_str().unwrap(),
                "-o",
                dir.path().to_str().unwrap(),
            ],
        ] {
            let o = run(&args);
            assert_eq!(o.status.code(), Some(1), "{args:?}");
            let err = String::from_utf8_lossy(&o.stderr);
            assert!(err.contains(name), "{err}");
            for w in want {
                assert!(err.contains(w), "{args:?}: {w:?} not in {err}");
            }
            assert!(o.stdout.is_empty());
        }
    };
    // The exact run again, with another value.
    refused(
        "conflict.csv",
        &format!("{good}d_1,10,10,1,exact,9.0,9.0,0.0,optimal,0.8,\n"),
        &["line 9", "d_1 exact", "value 9", "value 7.6", "line 6"],
    );
    // A blank line is a line of the file.
    refused(
        "negative.csv",
        &good
            .replace("ls,8.0,", "ls,-8.0,")
            .replacen('\n', "\n\n", 1),
        &["line 6", "column value = -8"],
    );
    refused(
        "nan.csv",
        &good.replace("exact,7.6,7.6", "exact,7.6,NaN"),
        &["line 6", "column lower_bound = NaN"],
    );
    // The same row twice is one run.
    let twice = dir.path().join("twice.csv");
    std::fs::write(
        &twice,
        format!("{good}d_1,10,10,1,ls,8.0,,,local_optimum,0.0002,\n"),
    )
    .unwrap();
    let t = twice.to_str().unwrap();
    let once = ok(&[
        "report",
        write_runs(dir.path()).to_str().unwrap(),
        "--table",
        "sweep",
    ]);
    assert_eq!(ok(&["report", t, "--table", "sweep"]), once);
    // A cut last line: left out, with a warning.
    let cut = dir.path().join("cut.csv");
    std::fs::write(&cut, format!("{good}d_1,10,10,1,rollout,7.9")).unwrap();
    let o = run(&["report", cut.to_str().unwrap(), "--table", "sweep"]);
    assert!(o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("cut.csv") && err.contains("no newline"),
        "{err}"
    );
    assert_eq!(String::from_utf8_lossy(&o.stdout), once);
    let o = run(&["report", t, "--table", "sweep", "--methods", "ls,exact,ls"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("\"ls\" is listed twice"));
}

/// A trace CSV that no solve writes is refused, naming the line and the
/// column; `-o` naming a file is a usage error.
#[test]
fn plot_refuses_a_trace_no_solve_writes() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("charts");
    let head = "time_s,incumbent,bound,gap_percent\n0.1,5,4,20\n";
    for (rows, want) in [
        (
            "0.05,5,4,20\n",
            "line 3: time_s = 0.05 is before the row above (0.1)",
        ),
        ("0.2,-3,,\n", "line 3: column incumbent = -3"),
        ("0.2,x,4,1\n", "line 3: column incumbent = \"x\""),
        ("0.2,5,6,\n", "line 3: bound = 6 is above incumbent = 5"),
    ] {
        let p = dir.path().join("t.csv");
        std::fs::write(&p, format!("{head}{rows}")).unwrap();
        let o = run(&["plot", p.to_str().unwrap(), "-o", out.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(1), "{rows}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("t.csv") && err.contains(want), "{err}");
        assert!(!out.exists(), "no chart for a refused trace");
    }
    let p = dir.path().join("t.csv");
    std::fs::write(&p, format!("{head}0.3,5,4.5,10\n")).unwrap();
    ok(&["plot", p.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert!(out.join("t-gap.svg").exists());
    // Without a bound there is no gap chart, and the user is told.
    let nb = dir.path().join("nb.csv");
    std::fs::write(&nb, "time_s,incumbent,bound,gap_percent\n0.1,5,,\n").unwrap();
    let o = run(&["plot", nb.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("no nb-gap chart"));
    assert!(out.join("nb.svg").exists() && !out.join("nb-gap.svg").exists());
    let o = run(&["plot", p.to_str().unwrap(), "-o", p.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("names the folder"));
}

#[test]
fn sweep_methods_select_and_unknown_ones_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let runs = write_runs(dir.path());
    let r = runs.to_str().unwrap();
    let md = ok(&["report", r, "--table", "sweep", "--methods", "exact,ls"]);
    let methods: Vec<&str> = md
        .lines()
        .filter(|l| l.starts_with("| 10x10"))
        .map(|l| cells(l, "10x10")[1])
        .collect();
    assert_eq!(methods[..2], ["exact", "ls"]);
    assert!(md.contains("left out by `--methods`") && md.contains("Saving vs fixed-full"));
    // (12 - 7.6) / 12 = 36.67 %
    assert!(md.contains("36.67%"), "{md}");
    let o = run(&["report", r, "--table", "sweep", "--methods", "lss"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("\"lss\""));
}

#[test]
fn bench_shows_no_gap_for_local_search_and_a_line_per_instance() {
    let o = run(&[
        "bench",
        "--method",
        "ls",
        "--sizes",
        "5x5",
        "--instances",
        "3",
        "--repeat",
        "1",
    ]);
    assert!(o.status.success());
    let out = String::from_utf8_lossy(&o.stdout);
    let row = out
        .lines()
        .find(|l| l.trim_start().starts_with("5x5"))
        .unwrap();
    assert_eq!(row.split_whitespace().nth(5), Some("–"), "{out}");
    let err = String::from_utf8_lossy(&o.stderr);
    let lines: Vec<&str> = err
        .lines()
        .filter(|l| l.starts_with("bench: 5x5 instance"))
        .collect();
    assert_eq!(lines.len(), 3, "{err}");
    assert!(
        lines[2].contains("3/3") && lines[2].contains("local_optimum"),
        "{err}"
    );
}

#[test]
fn bench_refuses_a_negative_time_limit_in_one_line() {
    let o = run(&[
        "bench",
        "--time-limit",
        "-1",
        "--sizes",
        "5x5",
        "--instances",
        "1",
    ]);
    // A value out of range is a usage error (exit 2), as for every command.
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--time-limit") && err.contains("-1: must be a positive number"),
        "{err}"
    );
}

fn png_size(p: &Path) -> (u32, u32) {
    let b = std::fs::read(p).unwrap();
    assert_eq!(&b[1..4], b"PNG");
    let be = |i: usize| u32::from_be_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
    (be(16), be(20))
}

#[test]
fn tree_pictures_name_instance_and_method_use_units_and_fit_a_page() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let s = |p: &Path| p.to_str().unwrap().to_string();
    ok(&[
        "generate",
        "--tasks",
        "30",
        "--faults",
        "60",
        "--seed",
        "1",
        "--out",
        &s(d),
    ]);
    let inst = std::fs::read_dir(d)
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let tree = d.join("t.json");
    ok(&[
        "solve",
        &s(&inst),
        "--method",
        "ls",
        "--tree-out",
        &s(&tree),
    ]);
    let svg = d.join("t.svg");
    ok(&["draw", &s(&inst), &s(&tree), "--out", &s(&svg)]);
    let text = std::fs::read_to_string(&svg)
        .unwrap()
        .replace("\n</text>", "</text>");
    let name = inst.file_stem().unwrap().to_str().unwrap();
    assert!(
        text.contains(&format!("{name} — ls: expected duration")),
        "title"
    );
    assert!(text.contains("circles: faults") && !text.contains("ovals"));
    assert!(text.contains(" s</text>"), "durations carry their unit");
    // 60 leaves: auto picks the compact layout, which fits a page.
    let (auto, tidy) = (d.join("a.png"), d.join("b.png"));
    ok(&["draw", &s(&inst), &s(&tree), "--out", &s(&auto)]);
    ok(&[
        "draw",
        &s(&inst),
        &s(&tree),
        "--out",
        &s(&tidy),
        "--layout",
        "tidy",
    ]);
    let (w, h) = png_size(&auto);
    assert!(w <= 2600 && h <= 2600, "compact {w}x{h}");
    assert!(png_size(&tidy).0 > 6000, "tidy is one slot per leaf");
    let dot = d.join("t.dot");
    ok(&["draw", &s(&inst), &s(&tree), "--out", &s(&dot)]);
    let text = std::fs::read_to_string(&dot).unwrap();
    assert!(
        text.contains(&format!("{name} — ls")) && text.contains("P=1.000") && text.contains(" s\"")
    );
    let o = run(&[
        "draw",
        &s(&inst),
        &s(&tree),
        "--out",
        &s(&dot),
        "--layout",
        "tidy",
    ]);
    assert_eq!(o.status.code(), Some(2), "--layout does not apply to DOT");
    assert!(String::from_utf8_lossy(&o.stderr).contains("--layout"));
    let o = run(&[
        "draw",
        &s(&inst),
        &s(&tree),
        "--out",
        &s(&svg),
        "--layout",
        "wide",
    ]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "an unknown layout is a usage error"
    );
}

#[test]
fn charts_mark_limits_in_the_legend_and_label_axes_with_units() {
    let dir = tempfile::tempdir().unwrap();
    let runs = write_runs(dir.path());
    let plots = dir.path().join("plots");
    let o = run(&[
        "plot",
        runs.to_str().unwrap(),
        "--out",
        plots.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let read = |n: &str| {
        std::fs::read_to_string(plots.join(n))
            .unwrap()
            .replace("\n</text>", "</text>")
    };
    let time = read("time.svg");
    assert!(time.contains("(limit)"), "the hollow-marker legend entry");
    assert!(
        time.contains(" ms</text>") || time.contains(" s</text>"),
        "seconds ticks"
    );
    let exponent = time
        .as_bytes()
        .windows(3)
        .any(|w| w[0].is_ascii_digit() && w[1] == b'e' && (w[2] == b'-' || w[2].is_ascii_digit()));
    assert!(!exponent, "no exponent ticks");
    assert!(read("savings.svg").contains("exact optimum vs fixed-full"));
    assert!(read("gap.svg").contains(" %</text>"));
    let milp = read("milp-10x10.svg");
    assert!(milp.contains("expected duration (s)") && milp.contains("time limit"));
}

#[test]
fn a_pose_tree_is_drawn_with_its_poses_in_every_format() {
    let dir = tempfile::tempdir().unwrap();
    let ex = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let (inst, tree) = (ex.join("pcb-poses.json"), ex.join("pcb-poses.tree.json"));
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let (svg, png, dot) = (
        dir.path().join("t.svg"),
        dir.path().join("t.png"),
        dir.path().join("t.dot"),
    );
    for out in [&svg, &png, &dot] {
        ok(&["draw", &s(&inst), &s(&tree), "--out", &s(out)]);
    }
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.contains("T2 @ P2b") && text.contains("T1 @ P1"),
        "poses in the SVG"
    );
    assert!(text.contains("POWER_CYCLE") && !text.contains("POWER_CYCLE @"));
    let (w, h) = png_size(&png);
    assert!(w > 200 && h > 200, "{w}x{h}");
    let text = std::fs::read_to_string(&dot).unwrap();
    assert!(text.contains("T2 @ P2b"), "{text}");
}
