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
//! - the time-limit trick for interrupts ([`solve_watched`]): HiGHS runs on
//!   a thread of its own while the caller's thread polls the interrupt flag
//!   every 20 ms; when it is set, the caller's thread sets the running
//!   model's `time_limit` to 0. HiGHS's MIP solver reads that option from
//!   the model's live options at each of its time checks (presolve, each
//!   relaxation LP started, the B&B loop), so it stops at the next one and
//!   returns its incumbent. Writing the option while HiGHS reads it is a
//!   race on one aligned f64 (a plain store and load): the reader sees the
//!   old or the new value, either is harmless.
//! - a grace for the phases with no time check at all (presolve's
//!   enumeration of small rows' solutions runs 1.5 s at 15x30 without
//!   one): an interrupt, or a deadline, that HiGHS has not obeyed within
//!   [`GRACE`] leaves HiGHS behind on its thread, and the solve answers
//!   with the best tree known without it (the warm start). HiGHS stops at
//!   its next time check and frees its model; a process that exits does
//!   not wait for it.

use crate::MilpError;
use diagseq_core::{Control, Progress, PROGRESS_INTERVAL};
use std::os::raw::{c_char, c_int, c_void};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// What the callback reads and writes; it must outlive the solve.
pub(crate) struct Watch {
    control: Control,
    start: Instant,
    next_report: Instant,
}

impl Watch {
    /// A watch over `control`, with elapsed times counted from `start`.
    pub fn new(control: Control, start: Instant) -> Self {
        Watch {
            control,
            start,
            next_report: Instant::now() + PROGRESS_INTERVAL,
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
const STARTED: [c_int; 3] = [
    highs_sys::kHighsCallbackMipInterrupt,
    highs_sys::kHighsCallbackSimplexInterrupt,
    highs_sys::kHighsCallbackIpmInterrupt,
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
        if watch.check(out, kind == highs_sys::kHighsCallbackMipInterrupt) {
            unsafe { (*input).user_interrupt = 1 };
        }
    }));
}

/// Registers `watch` as the model's callback on the interrupt points.
///
/// # Safety
/// `watch` must stay alive and unmoved until the solve has returned.
unsafe fn install(model: &mut highs::Model, watch: &mut Watch) -> bool {
    let ptr = model.as_mut_ptr();
    // SAFETY: a valid model pointer and a callback with the C signature.
    let mut ok = unsafe {
        highs_sys::Highs_setCallback(ptr, Some(on_callback), watch as *mut Watch as *mut c_void)
    } >= 0;
    for kind in STARTED {
        ok &= unsafe { highs_sys::Highs_startCallback(ptr, kind) } >= 0;
    }
    ok
}

/// How often the interrupt flag is looked at while HiGHS runs.
const WATCH_EVERY: Duration = Duration::from_millis(20);

/// How long an interrupted solve waits for HiGHS to stop before it leaves
/// HiGHS behind (see [`solve_watched`]).
pub(crate) const GRACE: Duration = Duration::from_millis(300);

/// Stack of the thread that runs HiGHS (untouched pages cost no memory).
const HIGHS_STACK_BYTES: usize = 64 << 20;

/// What a watched solve came to.
pub(crate) enum Watched {
    /// HiGHS returned.
    Solved(Result<highs::SolvedModel, highs::HighsStatus>),
    /// Interrupted or past the deadline, and HiGHS did not stop within
    /// [`GRACE`]: it was left
    /// running on its own thread (it stops at its next time check and frees
    /// the model), and the caller answers without it.
    LeftBehind,
}

/// A model and its watch, moved together to the thread that solves.
struct Job {
    model: highs::Model,
    watch: Box<Watch>,
}
// SAFETY: a HiGHS object has no tie to the thread that made it: it is
// solved and dropped on the one thread it moves to, and HiGHS's scheduler
// is set up by the thread that calls run. The watch holds only Send data.
unsafe impl Send for Job {}

/// HiGHS's answer and the watch, moved back from the solving thread. The
/// fields drop in this order: the model (after which HiGHS can no longer
/// call back), then the watch.
struct Done {
    solved: Result<highs::SolvedModel, highs::HighsStatus>,
    _watch: Box<Watch>,
}
// SAFETY: as for `Job`.
unsafe impl Send for Done {}

/// HiGHS runs left behind that have not ended yet (see [`left_running`]).
static LEFT_RUNNING: AtomicUsize = AtomicUsize::new(0);

/// How many HiGHS runs a stop left behind are still working on their own
/// threads. A process that ends while one runs should end without running
/// its exit handlers (`libc::_exit`): C++ static destructors would run
/// under HiGHS.
pub fn left_running() -> usize {
    LEFT_RUNNING.load(Ordering::SeqCst)
}

/// A model pointer for setting one option from the waiting thread.
struct ModelPtr(*mut c_void);

/// Runs HiGHS on `model` with `watch` as its callback.
///
/// Without an interrupt flag or a deadline HiGHS runs on this thread. With
/// either, HiGHS runs on a thread of its own and this thread looks every
/// 20 ms at the flag and the clock; once the flag is set or the deadline
/// has passed, this thread sets the running model's `time_limit` to 0 (the
/// time-limit trick of the module docs) and waits up to [`GRACE`] for
/// HiGHS to return. Some phases of HiGHS's presolve (the enumeration of
/// small rows' solutions, 1.5 s at 15x30) never look at the clock; a stop
/// that lands in one returns [`Watched::LeftBehind`] after the grace.
pub(crate) fn solve_watched(
    mut model: highs::Model,
    watch: Watch,
    control: &Control,
) -> Result<Watched, MilpError> {
    let mut watch = Box::new(watch);
    // SAFETY: the watch is boxed, and the box travels with the model and is
    // dropped after it (`Done`'s field order, or this frame's locals).
    if !unsafe { install(&mut model, &mut watch) } {
        return Err(MilpError::Backend(
            "cannot install the interrupt callback".into(),
        ));
    }
    if control.interrupt.is_none() && control.deadline.is_none() {
        let solved = model.try_solve();
        drop(watch);
        return Ok(Watched::Solved(solved));
    }
    let ptr = ModelPtr(model.as_mut_ptr());
    let (tx, rx) = mpsc::channel::<Done>();
    let job = Job { model, watch };
    std::thread::Builder::new()
        .name("highs".into())
        .stack_size(HIGHS_STACK_BYTES)
        .spawn(move || {
            // The whole job moves in (not its fields, which are not Send).
            let job: Job = job;
            let Job { model, watch } = job;
            let solved = model.try_solve();
            // When the receiver has gone (left behind), the answer drops
            // here: the model, then the watch.
            let sent = tx.send(Done {
                solved,
                _watch: watch,
            });
            if let Err(unsent) = sent {
                drop(unsent);
                // Counted up before the receiver went (below).
                LEFT_RUNNING.fetch_sub(1, Ordering::SeqCst);
            }
        })
        .map_err(|e| MilpError::Backend(format!("cannot start HiGHS's thread: {e}")))?;
    let mut asked: Option<Instant> = None;
    loop {
        match rx.recv_timeout(WATCH_EVERY) {
            Ok(done) => return Ok(Watched::Solved(done.solved)),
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
                // SAFETY: the model is alive: it is dropped on the solving
                // thread only after `rx` is gone, and `rx` lives on this
                // frame; a model already sent back lives in the channel.
                unsafe {
                    highs_sys::Highs_setDoubleOptionValue(ptr.0, c"time_limit".as_ptr(), 0.0)
                };
                asked = Some(Instant::now());
            }
            Some(t) if t.elapsed() >= GRACE => {
                // Before `rx` drops, so before the thread can count down.
                LEFT_RUNNING.fetch_add(1, Ordering::SeqCst);
                return Ok(Watched::LeftBehind);
            }
            Some(_) => {}
        }
    }
}
