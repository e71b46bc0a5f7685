//! When a heuristic must stop: a deadline (`--time-limit`) and an interrupt
//! flag (Ctrl-C in `solve`), either of which makes it return the best tree
//! found so far.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// A deadline and an interrupt flag; the default never stops.
#[derive(Debug, Clone, Default)]
pub struct Stop {
    /// Stop at this instant (`--time-limit`).
    pub deadline: Option<Instant>,
    /// Stop as soon as this becomes true (Ctrl-C).
    pub interrupt: Option<Arc<AtomicBool>>,
}

impl Stop {
    /// Whether the deadline has passed or the flag is set.
    #[inline]
    pub fn now(&self) -> bool {
        self.interrupted() || self.deadline.is_some_and(|d| Instant::now() >= d)
    }

    /// Whether the interrupt flag is set.
    #[inline]
    pub fn interrupted(&self) -> bool {
        self.interrupt
            .as_ref()
            .is_some_and(|f| f.load(Ordering::Relaxed))
    }
}

impl From<Option<Instant>> for Stop {
    fn from(deadline: Option<Instant>) -> Stop {
        Stop {
            deadline,
            interrupt: None,
        }
    }
}

impl From<&diagseq_core::Control> for Stop {
    fn from(c: &diagseq_core::Control) -> Stop {
        Stop {
            deadline: c.deadline,
            interrupt: c.interrupt.clone(),
        }
    }
}
