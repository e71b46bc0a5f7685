//! What the commands print and write: numbers a reader can use, the
//! outcome as JSON, the tree as indented text, and output paths checked
//! before any long work starts.

use crate::commands::inspect::MultiFault;
use anyhow::{Context, Result};
use diagseq_core::json::{self, json_f64};
use diagseq_core::{Instance, Outcome, PolicyTree, Vertex};
use serde_json::{json, Map, Value};
use std::path::Path;

/// `x` in `digits` significant digits, without trailing zeros.
pub fn sig(x: f64, digits: usize) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".into();
    }
    let mag = x.abs().log10().floor() as i32;
    let decimals = (digits as i32 - 1 - mag).max(0) as usize;
    let s = format!("{x:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// A duration in seconds in engineering units (µs, ms, s), 3 significant digits.
pub fn time(seconds: f64) -> String {
    let s = seconds.abs();
    if s == 0.0 {
        "0 s".into()
    } else if s < 1e-3 {
        format!("{} µs", sig(seconds * 1e6, 3))
    } else if s < 1.0 {
        format!("{} ms", sig(seconds * 1e3, 3))
    } else {
        format!("{} s", sig(seconds, 3))
    }
}

/// Whether a closed stdout drops the lines printed to it instead of
/// ending the process ([`outlive_closed_stdout`]).
static OUTLIVE_STDOUT: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// From now on, a closed stdout (`| head`) no longer ends the process: the
/// lines printed to it are dropped and the command goes on, for a command
/// whose output files matter more than its report (a study's `--csv` and
/// `--plot`, written at its end).
pub fn outlive_closed_stdout() {
    #[cfg(unix)]
    // SAFETY: changing SIGPIPE's disposition has no memory-safety
    // preconditions; writes to a closed pipe then fail with EPIPE, which
    // `line` ignores.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_IGN);
    }
    OUTLIVE_STDOUT.store(true, std::sync::atomic::Ordering::Relaxed);
}

/// Prints one line of data to stdout. A closed pipe (`| head`) ends the
/// process quietly: SIGPIPE has its default action (see `main`), unless
/// [`outlive_closed_stdout`] was called, when the line is dropped.
pub fn line(s: &str) {
    if OUTLIVE_STDOUT.load(std::sync::atomic::Ordering::Relaxed) {
        use std::io::Write;
        // A closed pipe: the report is lost, the command goes on.
        let _ = writeln!(std::io::stdout().lock(), "{s}");
    } else {
        println!("{s}");
    }
}

/// Prints one line of log to stderr. A closed stderr ends the process as
/// a closed stdout does, unless [`outlive_closed_stdout`] was called, when
/// the line is dropped (`eprintln!` would panic on the failed write).
pub fn note(s: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr().lock(), "{s}");
}

/// Creates the folder an output file goes into, if missing.
pub fn create_parent_dir(path: &Path) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("{}: cannot create the folder", dir.display()))?;
    }
    Ok(())
}

/// Checks, before any long work, that `path` can be written: creates its
/// folder and a probe file beside it (removed at once). An existing
/// directory at `path` is refused.
pub fn check_writable(path: &Path, what: &str) -> Result<()> {
    if path.is_dir() {
        anyhow::bail!("{what} {}: is a folder, not a file", path.display());
    }
    let raw = path.as_os_str().to_string_lossy();
    if raw.is_empty() || raw.ends_with(std::path::is_separator) || path.file_name().is_none() {
        anyhow::bail!(
            "{what} {:?}: names a folder, not a file; give a file name",
            raw
        );
    }
    create_parent_dir(path).with_context(|| format!("{what} {}", path.display()))?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    probe(dir, what, path)
}

/// Creates and removes a probe file in `dir`; an error names `shown`.
fn probe(dir: &Path, what: &str, shown: &Path) -> Result<()> {
    let probe = dir.join(format!(".diagseq-probe-{}", std::process::id()));
    std::fs::File::create(&probe)
        .with_context(|| format!("{what} {}: cannot write there", shown.display()))?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// Checks, before any long work, that files can be written into the
/// folder `dir`: creates it and a probe file in it (removed at once).
pub fn check_dir_writable(dir: &Path, what: &str) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        anyhow::bail!("{what} {}: is a file, not a folder", dir.display());
    }
    std::fs::create_dir_all(dir)
        .with_context(|| format!("{what} {}: cannot create the folder", dir.display()))?;
    probe(dir, what, dir)
}

/// [`check_writable`], after refusing an output that is one of the
/// command's input files (writing it would replace the input).
pub fn check_output(path: &Path, what: &str, inputs: &[&Path]) -> Result<()> {
    for input in inputs {
        if same_file(path, input) {
            anyhow::bail!(
                "{what} {}: is the input file {}; give another name",
                path.display(),
                input.display()
            );
        }
    }
    check_writable(path, what)
}

/// Whether two paths name one existing file (after resolving links, `..`).
fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}

/// The gap (value - bound) / value, clamped at 0, where there is a bound.
pub fn gap(value: Option<f64>, bound: Option<f64>) -> Option<f64> {
    diagseq_runner::summary::bound_gap(value, bound)
}

/// The instance's size for a report's header: `(6 tasks, 4 faults)`, or
/// for a `max_faults` instance, which is solved over its hypotheses,
/// `(6 tasks, 21 hypotheses of 6 faults, at most 2 at once)`.
pub fn instance_size(inst: &Instance, multi: Option<MultiFault>) -> String {
    match multi {
        Some(m) => format!(
            "({} tasks, {} hypotheses of {} faults, at most {} at once)",
            inst.n_tasks(),
            inst.n_faults(),
            m.faults,
            m.effective()
        ),
        None => format!("({} tasks, {} faults)", inst.n_tasks(), inst.n_faults()),
    }
}

/// The JSON object of one outcome (`solve --json`). `faults` counts the
/// file's faults, as `validate --json` does; a `max_faults` instance also
/// has `max_faults` and `hypotheses` (null otherwise).
pub fn outcome_json(inst: &Instance, multi: Option<MultiFault>, o: &Outcome) -> Value {
    let mut m = Map::new();
    m.insert("instance".into(), json!(inst.name()));
    m.insert("tasks".into(), json!(inst.n_tasks()));
    m.insert(
        "faults".into(),
        json!(multi.map_or(inst.n_faults(), |mf| mf.faults)),
    );
    m.insert("max_faults".into(), json!(multi.map(|mf| mf.max_faults)));
    m.insert("hypotheses".into(), json!(multi.map(|_| inst.n_faults())));
    m.insert("method".into(), json!(o.method));
    m.insert("value".into(), o.value.map(json_f64).unwrap_or(Value::Null));
    m.insert(
        "lower_bound".into(),
        o.lower_bound.map(json_f64).unwrap_or(Value::Null),
    );
    m.insert(
        "gap".into(),
        gap(o.value, o.lower_bound)
            .map(json_f64)
            .unwrap_or(Value::Null),
    );
    m.insert("status".into(), json!(o.status.as_str()));
    m.insert("time_s".into(), json_f64(o.time_s));
    m.insert(
        "stats".into(),
        Value::Object(
            o.stats
                .iter()
                .map(|(k, v)| (k.clone(), json_f64(*v)))
                .collect(),
        ),
    );
    if let Some(seq) = &o.sequence {
        let names: Vec<&str> = seq.iter().map(|&i| inst.tasks()[i].as_str()).collect();
        m.insert("sequence".into(), json!(names));
    }
    if let Some(t) = &o.tree {
        m.insert("tree".into(), json::tree_to_value(inst, t));
    }
    Value::Object(m)
}

/// The human-readable report of one outcome (`solve` without `--json`).
pub fn print_outcome(inst: &Instance, multi: Option<MultiFault>, o: &Outcome) {
    line(&format!(
        "instance        {} {}",
        inst.name(),
        instance_size(inst, multi)
    ));
    line(&format!("method          {}", o.method));
    // Under uncertain outcomes the value is the objective (SPEC 7.5).
    let label = if inst.uncertain().is_some() {
        "objective      "
    } else {
        "expected       "
    };
    match o.value {
        Some(v) => line(&format!("{label} {v:.6} s")),
        None => line(&format!("{label} (no solution)")),
    }
    if let Some(lb) = o.lower_bound {
        line(&format!("lower bound     {lb:.6} s"));
    }
    if let Some(g) = gap(o.value, o.lower_bound) {
        // Below 1e-9 the gap is the rounding of two sums, not a gap.
        let g = if g < 1e-9 { 0.0 } else { g };
        line(&format!("gap             {} %", sig(100.0 * g, 3)));
    }
    line(&format!("status          {}", o.status));
    line(&format!("time            {}", time(o.time_s)));
    if let Some(seq) = &o.sequence {
        let names: Vec<&str> = seq.iter().map(|&i| inst.tasks()[i].as_str()).collect();
        line(&format!("sequence        {}", names.join(" ")));
    }
    if let Some(t) = &o.tree {
        line(&format!(
            "tree            {} task vertices, {} leaves",
            t.n_tests(),
            t.n_tests() + 1
        ));
        print_tree(inst, t, t.root(), 0, "");
    }
    if !o.stats.is_empty() {
        line("statistics");
        for (k, v) in &o.stats {
            let shown = if v.fract() == 0.0 && v.abs() < 1e15 {
                format!("{v:.0}")
            } else {
                sig(*v, 6)
            };
            line(&format!("  {k:<26} {shown}"));
        }
    }
}

/// The tree as indented text, pass before fail.
pub fn print_tree(inst: &Instance, t: &PolicyTree, id: usize, depth: usize, label: &str) {
    let pad = "  ".repeat(depth + 1);
    match t.get(id) {
        Some(&Vertex::Test { task, pass, fail }) => {
            line(&format!(
                "{pad}{label}{}?",
                inst.task_label(task, t.pose(id))
            ));
            print_tree(inst, t, pass, depth + 1, "pass: ");
            print_tree(inst, t, fail, depth + 1, "fail: ");
        }
        Some(&Vertex::Leaf { fault }) => line(&format!("{pad}{label}=> {}", inst.leaf_name(fault))),
        None => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_print_in_significant_digits_and_engineering_units() {
        assert_eq!(sig(12.341862753000001, 6), "12.3419");
        assert_eq!(sig(10.48046875, 4), "10.48");
        assert_eq!(sig(0.5, 3), "0.5");
        assert_eq!(time(3.44e-6), "3.44 µs");
        assert_eq!(time(0.0285), "28.5 ms");
        assert_eq!(time(21.43), "21.4 s");
        assert_eq!(time(0.0), "0 s");
    }
}
