//! Two threads ([`crate::ExactConfig::threads`] = 2; 1 stays the default,
//! for fair times): a portfolio of two searches with their own stores.
//!
//! Thread A runs the configuration as given (the depth-first proof, then
//! the bound raising under a time limit); thread B raises the root bound
//! from its first expansion (the anytime bound). Each answers on its own:
//! the first to prove the optimum stops the other; at a limit the better
//! tree of the two is returned with the larger of the two lower bounds
//! (both are valid, so their maximum is). The memory limit is split
//! between the two stores. The trace merges both: at each point the best
//! tree and the largest bound known by then. Only thread A reports
//! progress. Statistics are thread A's (but `spliced_subtrees`, the
//! winner's), with `threads` and `winner` (0: A, 1: B, the thread whose
//! tree is returned).

use crate::{solve_traced, ExactConfig, TracePoint};
use diagseq_core::{Instance, Outcome, Status};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

/// How often the watcher passes the caller's interrupt on to both threads.
const WATCH: Duration = Duration::from_millis(10);

/// The second search thread's stack (address space; pages are taken as
/// the recursion reaches them).
const SEARCH_STACK_BYTES: usize = 1 << 30;

/// The portfolio solve (module docs).
pub(crate) fn solve_two(inst: &Instance, cfg: &ExactConfig) -> (Outcome, Vec<TracePoint>) {
    let stop = Arc::new(AtomicBool::new(false));
    let done = AtomicBool::new(false);
    let user = cfg.control.interrupt.clone();
    let thread_cfg = |raise_from_start: bool| {
        let mut c = cfg.clone();
        c.threads = 1;
        c.control.interrupt = Some(Arc::clone(&stop));
        c.memory_limit_bytes = cfg.memory_limit_bytes.map(|m| m / 2);
        if raise_from_start {
            c.control.progress = None;
            c.raise_after = Some(Duration::ZERO);
            c.switches.bound_raising = true;
        }
        c
    };
    let (ca, cb) = (thread_cfg(false), thread_cfg(true));
    let run = |c: &ExactConfig| {
        let r = solve_traced(inst, c);
        if r.0.status == Status::Optimal {
            stop.store(true, Ordering::Relaxed);
        }
        r
    };
    let ((a, ta), (b, tb)) = std::thread::scope(|s| {
        let watcher = s.spawn(|| {
            while !done.load(Ordering::Relaxed) {
                if user.as_ref().is_some_and(|f| f.load(Ordering::Relaxed)) {
                    stop.store(true, Ordering::Relaxed);
                }
                std::thread::sleep(WATCH);
            }
        });
        // The second search on a stack as large as the command thread's
        // (its pages are only taken as used): the search recurses once per
        // level of the tree, with sets of up to 64 words in each frame.
        let hb = std::thread::Builder::new()
            .stack_size(SEARCH_STACK_BYTES)
            .spawn_scoped(s, || run(&cb));
        let ra = run(&ca);
        // A panic in a thread is a bug of the solver, not of the input.
        // Should the thread not start, the second search runs after the first.
        let rb = match hb {
            Ok(h) => h.join().expect("the second exact thread panicked"),
            Err(_) => run(&cb),
        };
        done.store(true, Ordering::Relaxed);
        let _ = watcher.join();
        (ra, rb)
    });
    let interrupted = user.as_ref().is_some_and(|f| f.load(Ordering::Relaxed));
    (merge(a, b, interrupted), merge_traces(&ta, &tb))
}

/// The answer of the two threads (module docs).
fn merge(a: Outcome, b: Outcome, interrupted: bool) -> Outcome {
    let better_b = a.status != Status::Optimal
        && (b.status == Status::Optimal
            || b.value.unwrap_or(f64::INFINITY) < a.value.unwrap_or(f64::INFINITY));
    let lb = a
        .lower_bound
        .unwrap_or(0.0)
        .max(b.lower_bound.unwrap_or(0.0));
    let status = if a.status == Status::Optimal || b.status == Status::Optimal {
        Status::Optimal
    } else if interrupted {
        Status::Interrupted
    } else {
        // The thread that stopped at the caller's limit names it.
        a.status
    };
    let time_s = a.time_s.max(b.time_s);
    let mut stats = a.stats.clone();
    let (mut out, winner) = if better_b { (b, 1.0) } else { (a, 0.0) };
    // Whether the returned tree is a mended incumbent is the winner's.
    if let Some(&n) = out.stats.get("spliced_subtrees") {
        stats.insert("spliced_subtrees".into(), n);
    }
    if let Some(v) = out.value {
        out.lower_bound = Some(if status == Status::Optimal {
            v
        } else {
            lb.min(v)
        });
    }
    out.status = status;
    out.time_s = time_s;
    stats.insert("threads".into(), 2.0);
    stats.insert("winner".into(), winner);
    out.stats = stats;
    out
}

/// Both traces in time order, each point with the largest bound and the
/// best incumbent of either thread by then.
fn merge_traces(a: &[TracePoint], b: &[TracePoint]) -> Vec<TracePoint> {
    let mut all: Vec<TracePoint> = a.iter().chain(b).copied().collect();
    all.sort_by(|x, y| x.time_s.total_cmp(&y.time_s));
    let (mut bound, mut inc): (f64, Option<f64>) = (0.0, None);
    for p in &mut all {
        bound = bound.max(p.bound);
        inc = match (inc, p.incumbent) {
            (Some(x), Some(y)) => Some(x.min(y)),
            (x, y) => x.or(y),
        };
        p.bound = inc.map_or(bound, |v| bound.min(v));
        p.incumbent = inc;
    }
    all
}
