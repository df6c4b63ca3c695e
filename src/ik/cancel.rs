//! [`Cancel`]: a deadline and a cancel flag that long native work checks.
//!
//! Rhai's time limit counts script operations, so it never fired inside one native call: a
//! FABRIK solve on a 10,000-joint chain ran 16 s, and Ctrl-C did not stop the REPL's
//! `:compare` on a 60k-joint chain. A solve (and a bake, frame by frame) checks its
//! [`Cancel`] every [`CHECK_EVERY`] iterations and stops with
//! [`StopReason::Cancelled`](super::StopReason::Cancelled), keeping the best pose so far.
//!
//! The check is cheap: with neither a deadline nor a flag it is one branch; with them, an
//! atomic load and a clock read every few iterations.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Iterations between two checks of the clock.
pub const CHECK_EVERY: usize = 4;

/// When to give up: a deadline, a flag another thread (a Ctrl-C handler) sets, both or
/// neither (the default, which never cancels).
#[derive(Debug, Clone, Default)]
pub struct Cancel {
    deadline: Option<Instant>,
    flag: Option<Arc<AtomicBool>>,
}

impl Cancel {
    /// Never cancels.
    #[must_use]
    pub fn never() -> Self {
        Self::default()
    }

    /// Also cancels at `deadline`.
    #[must_use]
    pub fn with_deadline(mut self, deadline: Instant) -> Self {
        self.deadline = Some(self.deadline.map_or(deadline, |d| d.min(deadline)));
        self
    }

    /// Also cancels once `flag` is set.
    #[must_use]
    pub fn with_flag(mut self, flag: Arc<AtomicBool>) -> Self {
        self.flag = Some(flag);
        self
    }

    /// Whether this can ever cancel (a deadline or a flag is set).
    #[must_use]
    pub fn is_armed(&self) -> bool {
        self.deadline.is_some() || self.flag.is_some()
    }

    /// Whether the flag (not the deadline) is set: the user asked to stop.
    #[must_use]
    pub fn is_interrupted(&self) -> bool {
        self.flag
            .as_ref()
            .is_some_and(|f| f.load(Ordering::Relaxed))
    }

    /// Whether the work should stop now: the flag is set or the deadline has passed.
    #[must_use]
    pub fn is_cancelled(&self) -> bool {
        self.flag
            .as_ref()
            .is_some_and(|f| f.load(Ordering::Relaxed))
            || self.deadline.is_some_and(|d| Instant::now() >= d)
    }
}

/// Two cancels are equal when they have the same deadline and the same flag (the same
/// allocation, not the same value): options that carry one stay comparable.
impl PartialEq for Cancel {
    fn eq(&self, other: &Self) -> bool {
        self.deadline == other.deadline
            && match (&self.flag, &other.flag) {
                (None, None) => true,
                (Some(a), Some(b)) => Arc::ptr_eq(a, b),
                _ => false,
            }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn deadline_and_flag_cancel() {
        assert!(!Cancel::never().is_cancelled());
        assert!(!Cancel::never().is_armed());
        let past = Cancel::never().with_deadline(Instant::now());
        assert!(past.is_cancelled());
        let later = Cancel::never().with_deadline(Instant::now() + Duration::from_secs(60));
        assert!(!later.is_cancelled());
        let flag = Arc::new(AtomicBool::new(false));
        let c = later.with_flag(Arc::clone(&flag));
        assert!(!c.is_cancelled());
        flag.store(true, Ordering::Relaxed);
        assert!(c.is_cancelled());
    }
}
