//! What a stream was expected to hold, what it holds, and what is missing.
//!
//! Steps are the actuator-period indices of the samples' headers. A stream
//! is expected to hold every step of `0..declared` when the orchestrator
//! declared the run's step count, otherwise every step from the first to the
//! last one recorded. Every expected step that is not recorded lies in
//! exactly one [`Gap`], so for a finished stream
//! `recorded + missing == expected` always holds.

/// A run of consecutive steps that a stream does not hold.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Gap {
    /// First missing step.
    pub start: u64,
    /// Last missing step (inclusive).
    pub end: u64,
    /// Why the steps are missing, when the logger knows it (a logger restart,
    /// a sender restart, a backlog in the logger process); `None` when the
    /// samples simply never arrived.
    pub reason: Option<String>,
}

impl Gap {
    /// Number of missing steps.
    pub fn steps(&self) -> u64 {
        self.end - self.start + 1
    }
}

/// The gap that the arrival of `step` after `last` (the last step recorded,
/// `None` before the first) reveals. Before the first step, steps from 0 are
/// expected only when the run's step count is declared.
pub(crate) fn gap_before(last: Option<u64>, step: u64, declared: Option<u64>) -> Option<(u64, u64)> {
    let expected_next = match last {
        Some(l) => l + 1,
        None if declared.is_some() => 0,
        None => step,
    };
    (step > expected_next).then(|| (expected_next, step - 1))
}

/// The gap after the last recorded step of a finished stream: the declared
/// steps that never arrived.
pub(crate) fn gap_at_end(last: Option<u64>, declared: Option<u64>) -> Option<(u64, u64)> {
    let n = declared?;
    let next = last.map_or(0, |l| l + 1);
    (n > next).then(|| (next, n - 1))
}

/// The number of steps expected from a stream whose first and last recorded
/// steps are `first` and `last`. A finished stream is expected to cover every
/// declared step; a running one only up to its last recorded step. A step
/// past the declared count is still recorded and extends the expectation.
pub(crate) fn expected(first: Option<u64>, last: Option<u64>, declared: Option<u64>, finished: bool) -> u64 {
    match (declared, first, last) {
        (Some(n), _, Some(l)) if finished => n.max(l + 1),
        (Some(n), _, None) if finished => n,
        (Some(_), _, Some(l)) => l + 1,
        (None, Some(f), Some(l)) => l - f + 1,
        _ => 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gap_before_first_step_only_when_declared() {
        assert_eq!(gap_before(None, 5, Some(100)), Some((0, 4)));
        assert_eq!(gap_before(None, 5, None), None);
        assert_eq!(gap_before(None, 0, Some(100)), None);
    }

    #[test]
    fn gap_between_steps() {
        assert_eq!(gap_before(Some(9), 10, None), None);
        assert_eq!(gap_before(Some(9), 12, None), Some((10, 11)));
        assert_eq!(gap_before(Some(9), 9, None), None);
    }

    #[test]
    fn gap_at_end_of_declared_run() {
        assert_eq!(gap_at_end(Some(97), Some(100)), Some((98, 99)));
        assert_eq!(gap_at_end(Some(99), Some(100)), None);
        assert_eq!(gap_at_end(None, Some(100)), Some((0, 99)));
        assert_eq!(gap_at_end(Some(5), None), None);
    }

    #[test]
    fn expected_counts() {
        assert_eq!(expected(Some(3), Some(9), Some(100), true), 100);
        assert_eq!(expected(Some(3), Some(9), Some(100), false), 10);
        assert_eq!(expected(Some(3), Some(9), None, true), 7);
        assert_eq!(expected(Some(0), Some(120), Some(100), true), 121);
        assert_eq!(expected(None, None, Some(100), true), 100);
        assert_eq!(expected(None, None, None, true), 0);
    }
}
