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
//! - the time-limit trick for interrupts ([`solve_watched`]): a watcher
//!   thread polls the interrupt flag every 20 ms during the solve and, when
//!   it is set, sets the running model's `time_limit` to 0. HiGHS's MIP
//!   solver reads that option from the model's live options at each of its
//!   time checks (presolve, each relaxation LP started, the B&B loop), so
//!   it stops at the next one and returns its incumbent. Writing the option
//!   while HiGHS reads it is a race on one aligned f64 (a plain store and
//!   load): the reader sees the old or the new value, either is harmless.

use diagseq_core::{Control, Progress, PROGRESS_INTERVAL};
use std::os::raw::{c_char, c_int, c_void};
use std::time::Instant;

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
pub(crate) unsafe fn install(model: &mut highs::Model, watch: &mut Watch) -> bool {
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

/// A model pointer that the watcher thread may use (see [`solve_watched`]).
struct ModelPtr(*mut c_void);
// SAFETY: only used to set one option while the model is alive (the scope
// in `solve_watched` joins the watcher before the model can be dropped).
unsafe impl Send for ModelPtr {}

/// How often the watcher looks at the interrupt flag.
const WATCH_EVERY: std::time::Duration = std::time::Duration::from_millis(20);

/// Runs HiGHS on `model`; an interrupt sets its time limit to 0 (the
/// time-limit trick of the module docs).
pub(crate) fn solve_watched(
    mut model: highs::Model,
    control: &Control,
) -> Result<highs::SolvedModel, highs::HighsStatus> {
    let Some(flag) = control.interrupt.clone() else {
        return model.try_solve();
    };
    let ptr = ModelPtr(model.as_mut_ptr());
    let done = std::sync::atomic::AtomicBool::new(false);
    std::thread::scope(|s| {
        let done = &done;
        s.spawn(move || {
            let ptr = ptr;
            while !done.load(std::sync::atomic::Ordering::Relaxed) {
                if flag.load(std::sync::atomic::Ordering::Relaxed) {
                    // SAFETY: the model is alive until this scope ends.
                    unsafe {
                        highs_sys::Highs_setDoubleOptionValue(ptr.0, c"time_limit".as_ptr(), 0.0)
                    };
                    return;
                }
                std::thread::park_timeout(WATCH_EVERY);
            }
        });
        let solved = model.try_solve();
        done.store(true, std::sync::atomic::Ordering::Relaxed);
        solved
    })
}
