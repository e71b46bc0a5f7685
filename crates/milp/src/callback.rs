//! Stopping HiGHS from outside and hearing from it: a C callback
//! (`Highs_setCallback`) on the MIP, simplex and IPM interrupt points that
//! sets `user_interrupt` when the caller's interrupt flag is set or the
//! deadline has passed, and hands a [`Progress`] to the caller's sink about
//! every second (incumbent, dual bound, nodes).
//!
//! HiGHS calls these interrupt points only between phases of the MIP; its
//! presolve (probing can run for a minute at 20x30) and the LP solves of
//! the relaxation never call them. Two more measures cover those phases:
//!
//! - the deadline is also HiGHS's own `time_limit` (the time left when the
//!   solve starts), which presolve and every LP solve honour;
//! - the time-limit trick ([`solve_watched`]): with an interrupt flag or a
//!   deadline, HiGHS runs on a thread of its own while the caller's thread
//!   looks at the flag and the clock every 20 ms; once a stop is due, the
//!   caller's thread sets the running model's `time_limit` to 0. HiGHS's
//!   MIP solver reads that option from the model's live options at each of
//!   its time checks (presolve, each relaxation LP started, the B&B loop),
//!   so it stops at the next one and returns its incumbent. Writing the
//!   option while HiGHS reads it is a race on one aligned f64 (a plain store
//!   and load): the reader sees the old or the new value, either is
//!   harmless. (HiGHS's `optionChangeAction` also runs: it clears an IIS,
//!   which no solve here computes, so it only reads a false flag.)
//! - a grace for the phases with no time check at all (presolve's
//!   enumeration of small rows' solutions runs 1.5 s at 15x30 without
//!   one): a stop that HiGHS has not obeyed within the grace
//!   ([`GRACE`], 0.3 s of wall time by default) leaves HiGHS behind on its
//!   thread, and the solve answers with the best tree known without it
//!   (the warm start), but only when HiGHS holds nothing better: its best
//!   objective so far (from the improving-solution and MIP callbacks) is no
//!   lower than the warm start's, or with no warm start it has no solution
//!   ([`nothing_to_lose`]); otherwise the solve waits for HiGHS. HiGHS
//!   stops at its next time check and frees its model; a process that
//!   exits does not wait for it (and should exit with `_exit`, see
//!   [`ever_left_behind`]). A process that runs more solves after one was
//!   left behind shares the machine with it until it stops.
//!
//! HiGHS is run with `Highs_run` directly ([`Ran`]): the highs crate's
//! `try_solve` frees the model when the run fails, which would leave the
//! caller's thread a dangling pointer.

use crate::MilpError;
use diagseq_core::{Control, Progress, PROGRESS_INTERVAL};
use std::os::raw::{c_char, c_int, c_void};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicU8, AtomicUsize, Ordering};
use std::sync::mpsc;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// What the callback reads and writes; it must outlive the solve.
pub(crate) struct Watch {
    control: Control,
    start: Instant,
    next_report: Instant,
    /// The objective of HiGHS's best solution so far (f64 bits; +inf while
    /// it has none), for the waiting thread.
    incumbent: Arc<AtomicU64>,
}

impl Watch {
    /// A watch over `control`, with elapsed times counted from `start`.
    pub fn new(control: Control, start: Instant) -> Self {
        Watch {
            control,
            start,
            next_report: Instant::now() + PROGRESS_INTERVAL,
            incumbent: Arc::new(AtomicU64::new(f64::INFINITY.to_bits())),
        }
    }

    /// Records a solution objective HiGHS reported (only HiGHS's thread
    /// writes).
    fn saw(&self, objective: f64) {
        let best = f64::from_bits(self.incumbent.load(Ordering::Relaxed));
        if objective.is_finite() && objective < best {
            self.incumbent.store(objective.to_bits(), Ordering::Relaxed);
        }
    }

    fn check(&mut self, out: Option<&highs_sys::HighsCallbackDataOut>, mip: bool) -> bool {
        if self.control.interrupted() || self.control.past_deadline() {
            return true;
        }
        let now = Instant::now();
        if mip && self.control.progress.is_some() && now >= self.next_report {
            self.next_report = now + PROGRESS_INTERVAL;
            if let Some(o) = out {
                let finite = |x: f64| x.is_finite().then_some(x);
                self.control.report(&Progress {
                    elapsed: now - self.start,
                    incumbent: finite(o.mip_primal_bound),
                    bound: finite(o.mip_dual_bound).map(|b| b.max(0.0)),
                    nodes: u64::try_from(o.mip_node_count).ok(),
                    ..Default::default()
                });
            }
        }
        false
    }
}

/// The interrupt callback types started on the model.
const STARTED: [c_int; 4] = [
    highs_sys::kHighsCallbackMipInterrupt,
    highs_sys::kHighsCallbackSimplexInterrupt,
    highs_sys::kHighsCallbackIpmInterrupt,
    highs_sys::kHighsCallbackMipImprovingSolution,
];

unsafe extern "C" fn on_callback(
    kind: c_int,
    _message: *const c_char,
    out: *const highs_sys::HighsCallbackDataOut,
    input: *mut highs_sys::HighsCallbackDataIn,
    data: *mut c_void,
) {
    if data.is_null() || input.is_null() {
        return;
    }
    // A panic must not unwind into C++: treat it as "go on".
    let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        // SAFETY: `data` is the `Watch` registered in `install`, alive and
        // not otherwise borrowed while HiGHS runs; `out`/`input` are valid
        // for this call as HiGHS documents.
        let watch = unsafe { &mut *(data as *mut Watch) };
        let out = unsafe { out.as_ref() };
        if kind == highs_sys::kHighsCallbackMipImprovingSolution {
            // Only recorded: HiGHS asserts that this one never interrupts.
            if let Some(o) = out {
                watch.saw(o.objective_function_value);
            }
            return;
        }
        if kind == highs_sys::kHighsCallbackMipInterrupt {
            if let Some(o) = out {
                watch.saw(o.mip_primal_bound);
            }
        }
        if watch.check(out, kind == highs_sys::kHighsCallbackMipInterrupt) {
            unsafe { (*input).user_interrupt = 1 };
        }
    }));
}

/// Registers `watch` as the model's callback on the interrupt points.
///
/// # Safety
/// `watch` must stay valid until the run has returned and the callback has
/// been cleared.
unsafe fn install(model: &mut highs::Model, watch: *mut Watch) -> bool {
    let ptr = model.as_mut_ptr();
    // SAFETY: a valid model pointer and a callback with the C signature.
    let mut ok =
        unsafe { highs_sys::Highs_setCallback(ptr, Some(on_callback), watch as *mut c_void) } >= 0;
    for kind in STARTED {
        ok &= unsafe { highs_sys::Highs_startCallback(ptr, kind) } >= 0;
    }
    ok
}

/// How often the interrupt flag and the clock are looked at while HiGHS
/// runs on its own thread.
const WATCH_EVERY: Duration = Duration::from_millis(20);

/// How long a stopped solve waits by default for HiGHS to return before it
/// leaves HiGHS behind ([`MilpConfig::stop_grace`](crate::MilpConfig)).
pub const GRACE: Duration = Duration::from_millis(300);

/// Stack of the thread that runs HiGHS (untouched pages cost no memory).
const HIGHS_STACK_BYTES: usize = 64 << 20;

/// A model that `Highs_run` has run, with its status and the CPU seconds
/// of the thread that ran it. The model is never freed inside a run (the
/// highs crate's `try_solve` frees it on an error), so a pointer to it stays
/// valid for as long as this value lives.
pub(crate) struct Ran {
    pub model: highs::Model,
    pub status: Result<(), highs::HighsStatus>,
    pub cpu_s: f64,
}

/// What a watched solve came to.
pub(crate) enum Watched {
    /// HiGHS returned.
    Ran(Ran),
    /// Interrupted or past the deadline, and HiGHS did not return within
    /// the grace: it was left running on its own thread (it stops at its
    /// next time check and frees the model), and the caller answers
    /// without it.
    LeftBehind,
}

/// The boxed watch, owned through a raw pointer (HiGHS holds a copy of it
/// as the callback's data): freed on drop, which comes after the model's
/// callback has been cleared or the model destroyed (field order below).
struct WatchBox(*mut Watch);
impl Drop for WatchBox {
    fn drop(&mut self) {
        // SAFETY: made by Box::into_raw in `solve_watched`, freed once here.
        drop(unsafe { Box::from_raw(self.0) });
    }
}

/// A model and its watch, moved together to the thread that solves. The
/// fields drop in this order: the model (after which HiGHS can no longer
/// call back), then the watch.
struct Job {
    model: highs::Model,
    watch: WatchBox,
}
// SAFETY: a HiGHS object has no tie to the thread that made it: it is run
// on the one thread it moves to (HiGHS's scheduler is set up by the thread
// that calls run) and read afterwards by the thread it is sent back to.
// The watch holds only Send data (a Control: Arcs and an Instant).
unsafe impl Send for Job {}

/// A run's states, shared by the solving and the waiting thread: whichever
/// moves it out of RUNNING first decides whether the answer is sent back
/// (FINISHED) or dropped by the solving thread (ABANDONED).
const RUNNING: u8 = 0;
const FINISHED: u8 = 1;
const ABANDONED: u8 = 2;

/// HiGHS runs left behind that have not ended yet (see [`left_running`]).
static LEFT_RUNNING: AtomicUsize = AtomicUsize::new(0);
/// Whether any run was ever left behind in this process.
static EVER_LEFT: AtomicBool = AtomicBool::new(false);

/// How many HiGHS runs a stop left behind are still working on their own
/// threads.
pub fn left_running() -> usize {
    LEFT_RUNNING.load(Ordering::SeqCst)
}

/// Whether a stop ever left a HiGHS run behind in this process. A process
/// for which this is true should end without running its exit handlers
/// (`libc::_exit`, after flushing its output): C++ static destructors must
/// not run under HiGHS, nor under the thread-local clean-up of a HiGHS
/// thread that has just finished.
pub fn ever_left_behind() -> bool {
    EVER_LEFT.load(Ordering::SeqCst)
}

/// The calling thread's CPU seconds (user + system).
fn thread_cpu_s() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: a valid clock id and out-pointer.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    if rc != 0 {
        return 0.0;
    }
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// Runs HiGHS on `job`'s model on this thread, then clears the callback
/// (so the watch may go before the model).
fn run_job(job: Job) -> (Ran, WatchBox) {
    let Job { mut model, watch } = job;
    let cpu0 = thread_cpu_s();
    let ptr = model.as_mut_ptr();
    // SAFETY: a valid model pointer; the model outlives the call.
    let rc = unsafe { highs_sys::Highs_run(ptr) };
    let cpu_s = thread_cpu_s() - cpu0;
    // SAFETY: as above; a null callback clears it.
    unsafe { highs_sys::Highs_setCallback(ptr, None, std::ptr::null_mut()) };
    // OK and warning are success (as in the highs crate); anything else
    // is an error.
    let ok = rc == highs_sys::kHighsStatusOk || rc == highs_sys::kHighsStatusWarning;
    let status = if ok {
        Ok(())
    } else {
        Err(highs::HighsStatus::Error)
    };
    (
        Ran {
            model,
            status,
            cpu_s,
        },
        watch,
    )
}

/// Whether leaving HiGHS behind loses nothing: HiGHS's best objective so
/// far (+inf: none) is no better than the warm start's (None: no warm
/// start, and then HiGHS must have no solution either).
pub(crate) fn nothing_to_lose(highs_best: f64, start_objective: Option<f64>) -> bool {
    match start_objective {
        Some(s) => highs_best >= s - 1e-9 * s.abs().max(1.0),
        None => !highs_best.is_finite(),
    }
}

/// Runs HiGHS on `model` with `watch` as its callback.
///
/// Without an interrupt flag or a deadline HiGHS runs on this thread. With
/// either, HiGHS runs on a thread of its own and this thread looks every
/// 20 ms at the flag and the clock; once the flag is set or the deadline
/// has passed, this thread sets the running model's `time_limit` to 0 (the
/// time-limit trick of the module docs) and waits up to `grace` for HiGHS
/// to return. Some phases of HiGHS's presolve (the enumeration of small
/// rows' solutions, 1.5 s at 15x30) never look at the clock; a stop that
/// lands in one returns [`Watched::LeftBehind`] after the grace.
pub(crate) fn solve_watched(
    model: highs::Model,
    watch: Watch,
    control: &Control,
    grace: Duration,
    start_objective: Option<f64>,
) -> Result<Watched, MilpError> {
    let incumbent = watch.incumbent.clone();
    // The model goes into the job first, so that every way out drops it
    // before the watch (the job's field order).
    let mut job = Job {
        model,
        watch: WatchBox(Box::into_raw(Box::new(watch))),
    };
    // SAFETY: the watch lives until after the run (it travels with the
    // model in `Job` and is dropped after the callback is cleared).
    if !unsafe { install(&mut job.model, job.watch.0) } {
        return Err(MilpError::Backend(
            "cannot install the interrupt callback".into(),
        ));
    }
    if control.interrupt.is_none() && control.deadline.is_none() {
        return Ok(Watched::Ran(run_job(job).0));
    }
    // For setting one option from this thread while HiGHS runs.
    let ptr = job.model.as_mut_ptr();
    let state = Arc::new(AtomicU8::new(RUNNING));
    let thread_state = state.clone();
    let (tx, rx) = mpsc::channel::<Sent>();
    std::thread::Builder::new()
        .name("highs".into())
        .stack_size(HIGHS_STACK_BYTES)
        .spawn(move || {
            // The whole job moves in (not its fields, which are not Send).
            let job: Job = job;
            let (ran, watch) = run_job(job);
            let done = Sent(ran, watch);
            let finished = thread_state
                .compare_exchange(RUNNING, FINISHED, Ordering::SeqCst, Ordering::SeqCst)
                .is_ok();
            if finished {
                let _ = tx.send(done);
            } else {
                // Abandoned: the waiting thread counted this run up first.
                drop(done);
                LEFT_RUNNING.fetch_sub(1, Ordering::SeqCst);
            }
        })
        .map_err(|e| MilpError::Backend(format!("cannot start HiGHS's thread: {e}")))?;
    let mut asked: Option<Instant> = None;
    loop {
        match rx.recv_timeout(WATCH_EVERY) {
            Ok(Sent(ran, _watch)) => return Ok(Watched::Ran(ran)),
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                return Err(MilpError::Backend(
                    "HiGHS's thread ended without an answer".into(),
                ))
            }
            Err(mpsc::RecvTimeoutError::Timeout) => {}
        }
        if !control.interrupted() && !control.past_deadline() {
            continue;
        }
        match asked {
            None => {
                // SAFETY: the model is alive: Highs_run never frees it, the
                // solving thread drops it only once this thread has moved
                // the state to ABANDONED (after which it no longer uses the
                // pointer), and a model sent back lives in the channel
                // until this frame ends.
                unsafe { highs_sys::Highs_setDoubleOptionValue(ptr, c"time_limit".as_ptr(), 0.0) };
                asked = Some(Instant::now());
            }
            Some(t) if t.elapsed() >= grace => {
                let highs_best = f64::from_bits(incumbent.load(Ordering::Relaxed));
                if !nothing_to_lose(highs_best, start_objective) {
                    // HiGHS holds a better tree than the warm start: wait.
                    continue;
                }
                // Counted up before the state changes, so that the solving
                // thread's count-down always follows.
                LEFT_RUNNING.fetch_add(1, Ordering::SeqCst);
                let abandoned = state
                    .compare_exchange(RUNNING, ABANDONED, Ordering::SeqCst, Ordering::SeqCst)
                    .is_ok();
                if abandoned {
                    EVER_LEFT.store(true, Ordering::SeqCst);
                    return Ok(Watched::LeftBehind);
                }
                // HiGHS finished meanwhile: its answer is on its way (the
                // next look receives it).
                LEFT_RUNNING.fetch_sub(1, Ordering::SeqCst);
            }
            Some(_) => {}
        }
    }
}

/// A run's answer sent back to the waiting thread (the model, then the
/// watch, drop in this order).
struct Sent(Ran, WatchBox);
// SAFETY: as for `Job`.
unsafe impl Send for Sent {}

#[cfg(test)]
mod tests {
    use super::nothing_to_lose;

    #[test]
    fn highs_is_left_behind_only_when_its_best_is_no_better_than_the_warm_start() {
        // No solution from HiGHS: nothing to lose, with or without a start.
        assert!(nothing_to_lose(f64::INFINITY, Some(10.0)));
        assert!(nothing_to_lose(f64::INFINITY, None));
        // HiGHS holds the start itself (or a worse tree): nothing to lose.
        assert!(nothing_to_lose(10.0, Some(10.0)));
        assert!(nothing_to_lose(10.0 - 1e-12, Some(10.0)));
        assert!(nothing_to_lose(11.0, Some(10.0)));
        // A better tree, or any tree without a start: wait for HiGHS.
        assert!(!nothing_to_lose(9.9, Some(10.0)));
        assert!(!nothing_to_lose(9.0, None));
    }
}
