//! `solve --trace FILE.csv`: the incumbent and the global lower bound over
//! time (exact, milp), for a gap-against-time plot (`diagseq plot
//! FILE.csv`). A row per progress report of the solver (about every
//! second), then a last row with the final result. Columns: `time_s` (wall
//! time since the solve started, the incumbent's local search included),
//! `incumbent`, `bound` (empty when not known yet) and `gap_percent`
//! (100 (incumbent - bound) / incumbent).

use diagseq_core::{Outcome, Progress, ProgressSink};
use std::fmt::Write as _;
use std::path::Path;
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// One row: (time_s, incumbent, bound).
type Row = (f64, Option<f64>, Option<f64>);

/// Collects the rows of a trace.
pub(crate) struct Recorder {
    start: Instant,
    rows: Arc<Mutex<Vec<Row>>>,
}

impl Recorder {
    /// A recorder whose clock starts now.
    pub(crate) fn new() -> Self {
        Recorder {
            start: Instant::now(),
            rows: Arc::new(Mutex::new(Vec::new())),
        }
    }

    /// A progress sink that records each report, then passes it to `inner`.
    pub(crate) fn sink(&self, inner: Option<ProgressSink>) -> ProgressSink {
        let (rows, start) = (Arc::clone(&self.rows), self.start);
        Arc::new(move |p: &Progress| {
            if let Ok(mut r) = rows.lock() {
                r.push((start.elapsed().as_secs_f64(), p.incumbent, p.bound));
            }
            if let Some(f) = &inner {
                f(p);
            }
        })
    }

    /// The CSV text: the recorded rows, then the final result's.
    pub(crate) fn csv(&self, out: &Outcome) -> String {
        let mut rows = self.rows.lock().map(|r| r.clone()).unwrap_or_default();
        rows.push((
            self.start.elapsed().as_secs_f64(),
            out.value,
            out.lower_bound,
        ));
        let num = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v:.9}"));
        let mut s = String::from("time_s,incumbent,bound,gap_percent\n");
        for (t, inc, lb) in rows {
            let gap = match (inc, lb) {
                (Some(i), Some(b)) if i > 0.0 => Some(100.0 * (i - b).max(0.0) / i),
                _ => None,
            };
            let _ = writeln!(s, "{t:.3},{},{},{}", num(inc), num(lb), num(gap));
        }
        s
    }

    /// Writes the trace to `path` (whole or not at all).
    pub(crate) fn write(&self, path: &Path, out: &Outcome) -> anyhow::Result<()> {
        diagseq_core::write::write_atomic(path, self.csv(out).as_bytes())?;
        eprintln!("wrote {}", path.display());
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use diagseq_core::{PolicyTree, Status};
    use std::time::Duration;

    #[test]
    fn the_csv_has_a_row_per_report_and_the_final_result() {
        let rec = Recorder::new();
        let sink = rec.sink(None);
        sink(&Progress {
            elapsed: Duration::from_secs(1),
            incumbent: Some(10.0),
            bound: Some(8.0),
            ..Default::default()
        });
        sink(&Progress::default());
        let mut out = Outcome::with_tree("exact", PolicyTree::leaf(0), 9.5, Status::TimeLimit);
        out.lower_bound = Some(9.0);
        let csv = rec.csv(&out);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines[0], "time_s,incumbent,bound,gap_percent");
        assert_eq!(lines.len(), 4, "{csv}");
        assert!(
            lines[1].ends_with(",10.000000000,8.000000000,20.000000000"),
            "{csv}"
        );
        assert!(lines[2].ends_with(",,,"), "{csv}");
        assert!(
            lines[3].ends_with(",9.500000000,9.000000000,5.263157895"),
            "{csv}"
        );
    }
}
