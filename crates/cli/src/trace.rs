//! `solve --trace FILE.csv`: the incumbent and the global lower bound over
//! time (exact, milp), for a gap-against-time plot (`diagseq plot
//! FILE.csv`). A row per progress report of the solver (about every
//! second), then a last row with the final result. Columns: `time_s` (wall
//! time since the solve started, the incumbent's local search included),
//! `incumbent`, `bound` (empty when not known yet) and `gap_percent`
//! (100 (incumbent - bound) / incumbent).
//!
//! Unlike the other outputs, the trace is not written whole at the end: the
//! file is created when the solve starts and each row is written and
//! flushed as it arrives, so `tail -f` shows the progress and a run that is
//! killed or fails keeps the rows it reported (without the final row).

use anyhow::Context;
use diagseq_core::{Outcome, Progress, ProgressSink};
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// The header line of a trace.
const HEADER: &str = "time_s,incumbent,bound,gap_percent\n";

/// One row of a trace as a CSV line (with its newline).
fn line(t: f64, inc: Option<f64>, lb: Option<f64>) -> String {
    let num = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v:.9}"));
    let gap = match (inc, lb) {
        (Some(i), Some(b)) if i > 0.0 => Some(100.0 * (i - b).max(0.0) / i),
        _ => None,
    };
    format!("{t:.3},{},{},{}\n", num(inc), num(lb), num(gap))
}

/// The open trace file and the first write error (a sink cannot return one).
struct Output {
    file: File,
    error: Option<std::io::Error>,
}

impl Output {
    /// Writes `text` and flushes it, unless an earlier write failed.
    fn put(&mut self, text: &str) {
        if self.error.is_none() {
            if let Err(e) = self
                .file
                .write_all(text.as_bytes())
                .and_then(|()| self.file.flush())
            {
                self.error = Some(e);
            }
        }
    }
}

/// Writes the rows of a trace as they arrive.
pub(crate) struct Recorder {
    start: Instant,
    path: PathBuf,
    out: Arc<Mutex<Output>>,
}

impl Recorder {
    /// Creates (or truncates) `path` and writes the header; the clock
    /// starts now.
    pub(crate) fn create(path: &Path) -> anyhow::Result<Self> {
        crate::output::create_parent_dir(path)?;
        let mut file = File::create(path).with_context(|| format!("--trace {}", path.display()))?;
        file.write_all(HEADER.as_bytes())
            .and_then(|()| file.flush())
            .with_context(|| format!("--trace {}", path.display()))?;
        Ok(Recorder {
            start: Instant::now(),
            path: path.to_path_buf(),
            out: Arc::new(Mutex::new(Output { file, error: None })),
        })
    }

    /// A progress sink that writes each report as a row (flushed at
    /// once), then passes it to `inner`.
    pub(crate) fn sink(&self, inner: Option<ProgressSink>) -> ProgressSink {
        let (out, start) = (Arc::clone(&self.out), self.start);
        Arc::new(move |p: &Progress| {
            let row = line(start.elapsed().as_secs_f64(), p.incumbent, p.bound);
            if let Ok(mut o) = out.lock() {
                o.put(&row);
            }
            if let Some(f) = &inner {
                f(p);
            }
        })
    }

    /// Writes the final result's row; reports the first write error.
    pub(crate) fn finish(&self, result: &Outcome) -> anyhow::Result<()> {
        let row = line(
            self.start.elapsed().as_secs_f64(),
            result.value,
            result.lower_bound,
        );
        let mut o = self
            .out
            .lock()
            .map_err(|_| anyhow::anyhow!("--trace {}: the writer failed", self.path.display()))?;
        o.put(&row);
        if let Some(e) = o.error.take() {
            return Err(anyhow::Error::new(e).context(format!("--trace {}", self.path.display())));
        }
        eprintln!("wrote {}", self.path.display());
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use diagseq_core::{PolicyTree, Status};
    use std::time::Duration;

    #[test]
    fn each_report_is_in_the_file_before_the_next_and_the_result_ends_it() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sub/t.csv");
        let rec = Recorder::create(&path).unwrap();
        let read = || std::fs::read_to_string(&path).unwrap();
        assert_eq!(read(), HEADER, "the header as soon as the solve starts");
        let sink = rec.sink(None);
        sink(&Progress {
            elapsed: Duration::from_secs(1),
            incumbent: Some(10.0),
            bound: Some(8.0),
            ..Default::default()
        });
        let first = read();
        assert_eq!(first.lines().count(), 2, "{first}");
        assert!(
            first.ends_with(",10.000000000,8.000000000,20.000000000\n"),
            "{first}"
        );
        sink(&Progress::default());
        let second = read();
        assert!(
            second.starts_with(&first) && second.ends_with(",,,\n"),
            "{second}"
        );
        let mut out = Outcome::with_tree("exact", PolicyTree::leaf(0), 9.5, Status::TimeLimit);
        out.lower_bound = Some(9.0);
        rec.finish(&out).unwrap();
        let csv = read();
        assert!(csv.starts_with(&second), "{csv}");
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 4, "{csv}");
        assert!(
            lines[3].ends_with(",9.500000000,9.000000000,5.263157895"),
            "{csv}"
        );
    }
}
