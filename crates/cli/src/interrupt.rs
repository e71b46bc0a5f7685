//! Ctrl-C during `solve`: the first SIGINT sets a flag that the solvers
//! poll (the exact search every 256 states, HiGHS through its callback and
//! the time-limit trick of diagseq-milp); the solve then returns its best
//! tree and bound with status `interrupted`, the CLI prints them and exits
//! with 130. A second SIGINT exits at once with 130.
//!
//! signal-hook rather than ctrlc: `flag::register` stores into an
//! AtomicBool inside the handler (async-signal-safe, no extra thread), and
//! `register_conditional_shutdown` gives the second-press exit in one line;
//! both are the crate's documented pattern.

use anyhow::{Context, Result};
use diagseq_core::{Outcome, Status};
use signal_hook::consts::SIGINT;
use std::io::Write;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// The exit code after an interrupt (128 + SIGINT, as shells report it).
pub(crate) const EXIT_INTERRUPTED: i32 = 130;

/// Installs the SIGINT handlers; returns the flag the first SIGINT sets.
pub(crate) fn install() -> Result<Arc<AtomicBool>> {
    let flag = Arc::new(AtomicBool::new(false));
    // The order matters: the shutdown fires only when the flag is already
    // set, that is on the second SIGINT.
    signal_hook::flag::register_conditional_shutdown(SIGINT, EXIT_INTERRUPTED, flag.clone())
        .context("cannot install the SIGINT handler")?;
    signal_hook::flag::register(SIGINT, flag.clone())
        .context("cannot install the SIGINT handler")?;
    Ok(flag)
}

/// After the result is printed: exit with 130 when the run was interrupted.
pub(crate) fn exit_if_interrupted(o: &Outcome) {
    if o.status == Status::Interrupted {
        exit(EXIT_INTERRUPTED);
    }
}

/// Ends the process with `code` after flushing stdout and stderr. Once a
/// stop has left a HiGHS run behind (it may still be working on its own
/// thread), the process ends without its exit handlers (`_exit`): C++
/// static destructors must not run under HiGHS.
pub(crate) fn exit(code: i32) -> ! {
    let _ = std::io::stdout().flush();
    let _ = std::io::stderr().flush();
    if diagseq_runner::methods::solver_run_left_behind() {
        // SAFETY: _exit ends the process at once; the output is flushed.
        unsafe { libc::_exit(code) }
    }
    std::process::exit(code)
}
