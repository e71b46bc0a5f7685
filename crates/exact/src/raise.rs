//! The step of the bound raising ([`crate::Switches::bound_raising`]):
//! how far above the current global bound the next root search aims.
//!
//! A fixed fifth of the gap is too coarse on large instances: at 100x200 a
//! root search that must lift every root candidate by a fifth of a 30 %
//! gap does not finish in the time left, and the bound then does not move
//! at all. The step adapts instead: it starts at 2 % of the gap, doubles
//! (up to a fifth) after a root search that took less than 1/40 of the
//! time left and halves (down to 0.5 %) after one that took more than 1/8.
//! Every target is above the bound, so each finished search still raises
//! it; the step only changes how often. A search that has not finished
//! after a quarter of the time left stops (what it learnt stays in the
//! store, all of it valid bounds) and the next one aims a quarter as far:
//! before, at 100x200 one overlong step could take the last 30 s and leave
//! the bound where it was (seed 1, instance 1, 60 s: bound 7.73, now 8.11).

use std::time::Instant;

// The step as a share of the gap to the incumbent: the first, the largest,
// the smallest; at least MIN_STEP of the bound, and UNBOUNDED_STEP of it
// without an incumbent. A root search quicker than 1/QUICK of the time
// left widens the step, one slower than 1/SLOW narrows it.
pub(crate) const FIRST_SHARE: f64 = 0.02;
const MAX_SHARE: f64 = 0.2;
pub(crate) const MIN_SHARE: f64 = 0.005;
const MIN_STEP: f64 = 0.001;
const UNBOUNDED_STEP: f64 = 0.05;
const QUICK: u32 = 40;
const SLOW: u32 = 8;
/// A root search stops after 1/STEP_SLICE of the time left (then the
/// step is quartered and the next search starts from what it learnt).
pub(crate) const STEP_SLICE: u32 = 4;

/// The adaptive step (module docs).
pub(crate) struct Stepper {
    frac: f64,
    last: Instant,
}

impl Stepper {
    /// A stepper whose first search starts now.
    #[cfg(test)]
    pub(crate) fn new() -> Self {
        Self::starting_at(FIRST_SHARE)
    }

    /// A stepper whose first step is `share` of the gap (clamped to the
    /// smallest and largest shares), its first search starting now.
    pub(crate) fn starting_at(share: f64) -> Self {
        Stepper {
            frac: share.clamp(MIN_SHARE, MAX_SHARE),
            last: Instant::now(),
        }
    }

    /// A root search overran its share of the time: the next step is a
    /// quarter (at least the smallest share).
    pub(crate) fn overran(&mut self) {
        self.frac = (self.frac * 0.25).max(MIN_SHARE);
    }

    /// The next step above `lb` towards `ub`, after a root search that
    /// ended now (`deadline`: the solve's, if any).
    pub(crate) fn step(&mut self, lb: f64, ub: f64, deadline: Option<Instant>) -> f64 {
        let now = Instant::now();
        let took = now.saturating_duration_since(self.last);
        self.last = now;
        if let Some(d) = deadline {
            let left = d.saturating_duration_since(now);
            if took < left / QUICK {
                self.frac = (self.frac * 2.0).min(MAX_SHARE);
            } else if took > left / SLOW {
                self.frac = (self.frac * 0.5).max(MIN_SHARE);
            }
        }
        if ub.is_finite() {
            ((ub - lb) * self.frac).max(lb * MIN_STEP)
        } else {
            lb * UNBOUNDED_STEP
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn quick_searches_widen_the_step_and_slow_ones_narrow_it() {
        let mut s = Stepper::new();
        let far = Some(Instant::now() + Duration::from_secs(3600));
        let first = s.step(10.0, 20.0, far);
        assert!((first - 0.4).abs() < 1e-12, "{first}");
        for _ in 0..10 {
            s.step(10.0, 20.0, far);
        }
        assert!((s.step(10.0, 20.0, far) - 2.0).abs() < 1e-12);
        // The deadline has passed: every search is slow.
        let past = Some(Instant::now());
        std::thread::sleep(Duration::from_millis(2));
        for _ in 0..10 {
            s.step(10.0, 20.0, past);
        }
        assert!((s.step(10.0, 20.0, past) - 0.05).abs() < 1e-12);
        // A search that overran its slice: a quarter, down to the least.
        let mut s = Stepper::starting_at(0.2);
        s.overran();
        let far = Some(Instant::now() + Duration::from_secs(3600));
        assert!((s.step(10.0, 20.0, far) - 10.0 * 0.05 * 2.0).abs() < 1e-12);
        for _ in 0..5 {
            s.overran();
        }
        assert_eq!(s.frac, MIN_SHARE);
        let mut s = Stepper::new();
        // Without an upper bound: 5 % of the bound.
        assert!((s.step(10.0, f64::INFINITY, None) - 0.5).abs() < 1e-12);
    }
}
