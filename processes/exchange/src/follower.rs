//! A follower's side (a drive, the supervisor): which plant samples it
//! answers, in which order.

use savgs_ipc_types::PlantSample;
use std::collections::VecDeque;

/// What a received plant sample was to a follower.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Received {
    /// New: queued to be answered.
    Fresh,
    /// Before the first step a restarted target of a fault in simulated
    /// time serves: not its own to answer, but news that the plant runs.
    Early,
    /// Already queued or answered.
    Old,
}

/// The plant samples a follower received and has not answered yet, oldest
/// first, and the rule of which it answers next ([`FollowerQueue::next_to_answer`]).
#[derive(Debug, Clone)]
pub struct FollowerQueue {
    pending: VecDeque<PlantSample>,
    last_answered: Option<u64>,
    /// A restarted target of a fault in simulated time: the first step it
    /// answers.
    first_step: Option<u64>,
    /// This process's incarnation: above 1 it joins a running case.
    incarnation: u32,
    /// Most samples kept (the subscriber's buffer).
    capacity: usize,
}

impl FollowerQueue {
    pub fn new(incarnation: u32, first_step: Option<u64>, capacity: usize) -> FollowerQueue {
        FollowerQueue { pending: VecDeque::with_capacity(2 * capacity + 1), last_answered: None, first_step, incarnation, capacity: capacity.max(1) }
    }

    /// Takes one received sample in.
    pub fn receive(&mut self, s: &PlantSample) -> Received {
        let k = s.header.step;
        if self.first_step.is_some_and(|f| k < f) {
            return Received::Early;
        }
        let newest = self.pending.back().map(|s| s.header.step).or(self.last_answered);
        if newest.is_some_and(|l| k <= l) {
            return Received::Old;
        }
        self.pending.push_back(*s);
        Received::Fresh
    }

    /// The sample to answer next, and how many it skips (counted stale).
    /// A follower that joins a running case (a restarted incarnation,
    /// before its first answer) starts from the newest and skips the older
    /// ones: they are the past of a run it joins. Otherwise (the first
    /// incarnation from step 0 on, or after its first answer) it answers
    /// every sample in order, so that its stream has every step and its own
    /// state (integrators, the motor's currents) steps through each period,
    /// keeping at most `capacity` of them: past that it is so far behind
    /// that the plant's watchdog has given it up, and the oldest go.
    pub fn next_to_answer(&mut self) -> (Option<PlantSample>, u64) {
        let joining = self.last_answered.is_none() && self.incarnation > 1;
        let keep = if joining { 1 } else { self.capacity };
        let mut skipped = 0u64;
        while self.pending.len() > keep {
            self.pending.pop_front();
            skipped += 1;
        }
        (self.pending.pop_front(), skipped)
    }

    /// The follower answered plant step `k`.
    pub fn answered(&mut self, k: u64) {
        self.last_answered = Some(k);
    }

    /// The last step answered, None before the first answer.
    pub fn last_answered(&self) -> Option<u64> {
        self.last_answered
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(k: u64) -> PlantSample {
        let mut s = PlantSample::default();
        s.header.step = k;
        s
    }

    fn fill(q: &mut FollowerQueue, steps: std::ops::Range<u64>) {
        for k in steps {
            assert_eq!(q.receive(&sample(k)), Received::Fresh, "step {k}");
        }
    }

    fn answer(q: &mut FollowerQueue) -> (Option<u64>, u64) {
        let (s, skipped) = q.next_to_answer();
        if let Some(s) = s {
            q.answered(s.header.step);
        }
        (s.map(|s| s.header.step), skipped)
    }

    #[test]
    fn a_follower_that_woke_late_answers_every_missed_sample_in_order() {
        let mut q = FollowerQueue::new(1, None, 32);
        fill(&mut q, 10..18);
        for k in 10..18 {
            assert_eq!(answer(&mut q), (Some(k), 0));
        }
        assert_eq!(answer(&mut q), (None, 0));
        // A sample seen again (a re-read) is not answered twice.
        assert_eq!(q.receive(&sample(17)), Received::Old);
    }

    #[test]
    fn a_joining_follower_starts_from_the_newest_sample() {
        let mut q = FollowerQueue::new(2, None, 32);
        fill(&mut q, 0..5);
        assert_eq!(answer(&mut q), (Some(4), 4));
        // After its first answer it answers every step.
        fill(&mut q, 5..7);
        assert_eq!(answer(&mut q), (Some(5), 0));
    }

    #[test]
    fn a_first_incarnation_answers_from_step_zero_even_if_it_woke_late() {
        let mut q = FollowerQueue::new(1, None, 32);
        fill(&mut q, 0..3);
        assert_eq!(answer(&mut q), (Some(0), 0));
    }

    #[test]
    fn a_follower_far_behind_keeps_the_newest_buffer_full() {
        let mut q = FollowerQueue::new(1, None, 8);
        fill(&mut q, 0..15);
        assert_eq!(answer(&mut q), (Some(7), 7));
        assert_eq!(q.pending.len(), 7);
    }

    #[test]
    fn a_restarted_fault_target_ignores_the_steps_before_its_rejoin() {
        let mut q = FollowerQueue::new(2, Some(100), 32);
        assert_eq!(q.receive(&sample(99)), Received::Early);
        assert_eq!(answer(&mut q), (None, 0));
        fill(&mut q, 100..101);
        assert_eq!(answer(&mut q), (Some(100), 0));
    }
}
