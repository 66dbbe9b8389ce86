//! The plant's side of the exchange: whose answers count for a step, when
//! a source is lost and how it comes back, how each link is driven, the
//! real-time watchdog and the lock-step back-pressure on the logger.
//!
//! Time is the caller's: nanoseconds on any monotonic clock ([`Nanos`]).
//! The process loop passes its clock's readings, the in-process runner
//! never needs one (nothing is late there), and the tests pass simulated
//! times.

use crate::schedule::{initial_links, SimFault, REFERENCE_RING};
use savgs_config::Suspension;
use savgs_ipc_types::{DriveSample, ProcessState, ReferenceSample, SenderId, StatusSample};
use savgs_plant::LinkDrive;

/// Nanoseconds on the caller's monotonic clock.
pub type Nanos = u64;

/// The slot of the supervisor among the sources (0..4 are the drives FL FR
/// RL RR); bit `1 << slot` in a source mask.
pub const SUPERVISOR: usize = 4;

/// Lock-step: the plant publishes step k only while the logger has taken
/// plant step k - LOG_WINDOW or later, so that no subscriber buffer of the
/// logger can overflow however the two cores are shared. Simulated values
/// never depend on it; a logger that does not catch up within the lock-step
/// deadline is not waited for again until it moves (a dead logger costs one
/// deadline, and the restarted one records the lost span as a gap). Real
/// time never waits for the logger.
pub const LOG_WINDOW: u64 = 256;

/// A wait that returns this much later than asked means the process itself
/// did not run (a VM stall): the excess extends the deadlines.
pub const STALL_SLACK_NS: Nanos = 10_000_000;

/// A source the plant waits for (the supervisor, a drive).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// Not part of the case (passive corner: Locked).
    Off,
    /// Waited for; accepts samples of this incarnation or a higher one.
    Active(u32),
    /// Declared lost; only a higher incarnation brings it back.
    Lost(u32),
}

impl Source {
    /// Whether a sample of this incarnation counts.
    pub fn accepts(self, incarnation: u32) -> bool {
        match self {
            Source::Off => false,
            Source::Active(i) => incarnation >= i,
            Source::Lost(i) => incarnation > i,
        }
    }
}

/// How the exchange is timed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Timing {
    /// Every answer is waited for up to its deadline [ns]: the supervisor's
    /// `deadline`, a drive's the same, or twice it with no reference delay
    /// (the drives then wait for the supervisor within the step); a
    /// restarted fault target's first answer gets `first_answer`.
    Lockstep { deadline: Nanos, first_answer: Nanos },
    /// The plant takes what is in at the period's end; a source silent for
    /// `watchdog_periods` periods in a row is lost.
    Realtime { watchdog_periods: u64 },
    /// The in-process run: every answer is computed within the step, so
    /// nothing is late, there is no deadline and no watchdog, and only the
    /// schedule of faults loses a source.
    InProcess,
}

/// What the exchange of a run is given.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantRules {
    pub case: Suspension,
    /// `supervisor_delay_steps`.
    pub delay_steps: u64,
    pub timing: Timing,
    /// Faults in simulated time ([`SimFault`]).
    pub faults: Vec<SimFault>,
}

/// What the plant publishes at a step: how each link was driven during the
/// period that led to it (with the incarnation of the drive applied, 0 for
/// none), and whether the drives may use the reference of step k - d.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Publish {
    pub step: u64,
    pub links: [LinkDrive; 4],
    pub drive_incarnation: [u32; 4],
    pub reference_valid: bool,
}

/// A hold of a fault in simulated time before step k is published, in
/// wall-clock time only ([`PlantExchange::hold`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hold {
    /// The step after the target's last answer: hold until the target is
    /// reported gone ([`PlantExchange::gone`]), so that it answers nothing
    /// past its last step.
    UntilGone { slot: usize },
    /// The rejoin step: hold until an incarnation above `lost` is ready
    /// ([`PlantExchange::status`]) and [`PlantExchange::rejoin`] takes it,
    /// so that it takes this step's sample; one not ready within the
    /// startup timeout leaves the target lost.
    UntilReady { slot: usize, lost: u32 },
}

/// The orchestrator's news of processes that died: the incarnation of each
/// drive and of the supervisor, 0 for none (`ControlRx::seen`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Gone {
    pub drives: [u32; 4],
    pub supervisor: u32,
}

impl Gone {
    /// The news that incarnation `incarnation` of the source `slot` died.
    pub fn one(slot: usize, incarnation: u32) -> Gone {
        let mut news = Gone::default();
        if slot == SUPERVISOR {
            news.supervisor = incarnation;
        } else {
            news.drives[slot] = incarnation;
        }
        news
    }
}

/// What the lock-step plant does about the logger before publishing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Gate {
    /// Publish.
    Go,
    /// The logger is more than [`LOG_WINDOW`] steps behind: look again soon.
    Wait,
    /// It stayed behind for a whole deadline: publish, and do not wait for
    /// it again until it moves (news for the orchestrator, who may reset it).
    GaveUp,
}

#[derive(Debug, Clone, Copy, Default)]
struct LoggerProgress {
    /// A logger status was seen: a run without a logger (the IPC floor
    /// benchmark, tests of the exchange) is never held.
    seen: bool,
    incarnation: u32,
    last_step: Option<u64>,
    /// The logger missed the deadline at this reported step: not waited
    /// for until it reports a later one.
    lagging_at: Option<Option<u64>>,
}

/// The slot of a sender among the sources.
pub fn slot_of(id: SenderId) -> Option<usize> {
    match id {
        SenderId::Supervisor => Some(SUPERVISOR),
        id => id.corner_index(),
    }
}

/// The plant's exchange: fed the samples, statuses and news it sees, it
/// decides what counts, who is lost, and how each link is driven. The
/// counters it keeps are the plant's status sample's.
#[derive(Debug, Clone)]
pub struct PlantExchange {
    rules: PlantRules,
    /// The drives (0..4) and the supervisor ([`SUPERVISOR`]).
    src: [Source; 5],
    ref_ok: [bool; REFERENCE_RING],
    links: [LinkDrive; 4],
    drive_inc: [u32; 4],
    step: u64,
    /// This step's answers: each drive's torque and incarnation, and
    /// whether the supervisor's reference came.
    got: [Option<(f64, u32)>; 4],
    got_ref: bool,
    /// Sources whose next incarnation answers its first step now.
    patient: u8,
    misses: [u64; 5],
    /// The highest incarnation of each source seen ready or running.
    ready: [u32; 5],
    logger: LoggerProgress,
}

impl PlantExchange {
    pub fn new(rules: PlantRules) -> PlantExchange {
        let active = rules.case.is_active();
        let s = if active { Source::Active(0) } else { Source::Off };
        PlantExchange {
            links: initial_links(rules.case),
            rules,
            src: [s; 5],
            ref_ok: [false; REFERENCE_RING],
            drive_inc: [0; 4],
            step: 0,
            got: [None; 4],
            got_ref: false,
            patient: 0,
            misses: [0; 5],
            ready: [0; 5],
            logger: LoggerProgress::default(),
        }
    }

    pub fn rules(&self) -> &PlantRules {
        &self.rules
    }

    /// The state of a source.
    pub fn source(&self, slot: usize) -> Source {
        self.src[slot]
    }

    /// Starts step `k`: no answer is in yet.
    pub fn begin(&mut self, k: u64) {
        self.step = k;
        self.got = [None; 4];
        self.got_ref = false;
        self.patient = 0;
    }

    /// The hold `fault` asks for before the current step is published, if
    /// any. An UntilGone hold ends when this returns None again.
    pub fn hold(&self, fault: &SimFault) -> Option<Hold> {
        let slot = slot_of(fault.target)?;
        let k = self.step;
        if k == fault.last_answer_step + 1 {
            return matches!(self.src[slot], Source::Active(_)).then_some(Hold::UntilGone { slot });
        }
        match (fault.rejoin_step == Some(k), self.src[slot]) {
            (true, Source::Lost(lost)) => Some(Hold::UntilReady { slot, lost }),
            _ => None,
        }
    }

    /// At a rejoin hold: the incarnation above the lost one that is ready
    /// becomes the source, and its first answer gets the `first_answer`
    /// deadline. True if it did.
    pub fn rejoin(&mut self, slot: usize) -> bool {
        match self.src[slot] {
            Source::Lost(lost) if self.ready[slot] > lost => {
                self.src[slot] = Source::Active(self.ready[slot]);
                self.patient |= 1 << slot;
                true
            }
            _ => false,
        }
    }

    /// What the current step's sample says.
    pub fn publish(&self) -> Publish {
        let (k, d) = (self.step, self.rules.delay_steps);
        let reference_valid = d == 0 || k < d || self.ref_ok[((k - d) % REFERENCE_RING as u64) as usize];
        Publish { step: k, links: self.links, drive_incarnation: self.drive_inc, reference_valid }
    }

    /// A drive's sample: it counts if it answers this step, from its corner,
    /// of an incarnation the source accepts (a higher one brings a lost
    /// drive back); anything else is stale.
    pub fn drive_sample(&mut self, corner: usize, s: &DriveSample, st: &mut StatusSample) {
        let inc = s.header.incarnation;
        if corner < 4 && s.header.step == self.step && s.corner as usize == corner && self.src[corner].accepts(inc) {
            self.src[corner] = Source::Active(inc);
            self.got[corner] = Some((s.period.link_torque_nm, inc));
        } else {
            st.stale_samples += 1;
        }
    }

    /// The supervisor's sample: as [`PlantExchange::drive_sample`].
    pub fn reference_sample(&mut self, s: &ReferenceSample, st: &mut StatusSample) {
        let inc = s.header.incarnation;
        if s.header.step == self.step && self.src[SUPERVISOR].accepts(inc) {
            self.src[SUPERVISOR] = Source::Active(inc);
            self.got_ref = true;
        } else {
            st.stale_samples += 1;
        }
    }

    /// The sources whose answer to this step is still awaited, as a mask.
    pub fn pending(&self) -> u8 {
        let mut m = 0u8;
        for c in 0..4 {
            if matches!(self.src[c], Source::Active(_)) && self.got[c].is_none() {
                m |= 1 << c;
            }
        }
        if matches!(self.src[SUPERVISOR], Source::Active(_)) && !self.got_ref {
            m |= 1 << SUPERVISOR;
        }
        m
    }

    /// Whether a source is to answer this step (in process: whether the
    /// actor runs).
    pub fn awaits(&self, slot: usize) -> bool {
        self.pending() & (1 << slot) != 0
    }

    /// Declares the sources of `mask` lost: only a higher incarnation
    /// brings them back. A drive's corner is Unpowered meanwhile; without
    /// the supervisor the drives get no valid reference. The loss is
    /// counted, with the incarnation lost (1 for one never heard from:
    /// incarnations start at 1, and 0 means "none"), so that the
    /// orchestrator can reset one that is still running (hung).
    pub fn lose(&mut self, mask: u8, st: &mut StatusSample) {
        for slot in 0..5 {
            if mask & (1 << slot) == 0 {
                continue;
            }
            let (samples, incarnation) = if slot == SUPERVISOR {
                (&mut st.lost_reference_samples, &mut st.lost_supervisor_incarnation)
            } else {
                (&mut st.lost_drive_samples[slot], &mut st.lost_drive_incarnation[slot])
            };
            if let Source::Active(i) = self.src[slot] {
                self.src[slot] = Source::Lost(i);
                *incarnation = i.max(1);
            }
            *samples += 1;
        }
    }

    /// The orchestrator's news of dead processes: a drive or the supervisor
    /// that died is lost now, without waiting for its deadline. True if a
    /// source was lost (news to publish).
    pub fn gone(&mut self, news: &Gone, st: &mut StatusSample) -> bool {
        let mut changed = false;
        for slot in 0..5 {
            let dead = if slot == SUPERVISOR { news.supervisor } else { news.drives[slot] };
            if let Source::Active(i) = self.src[slot] {
                if dead > 0 && dead >= i {
                    // The reported incarnation, which may be newer than the
                    // last one heard from.
                    self.src[slot] = Source::Active(dead);
                    self.lose(1 << slot, st);
                    changed = true;
                }
            }
        }
        changed
    }

    /// A status sample on the bus: which incarnations are ready (for a
    /// rejoin hold) and the logger's progress (for the back-pressure).
    pub fn status(&mut self, s: &StatusSample) {
        let lp = &mut self.logger;
        if s.header.sender == SenderId::Logger as u32 && s.header.incarnation >= lp.incarnation {
            lp.seen = true;
            lp.incarnation = s.header.incarnation;
            if s.last_step != u64::MAX {
                lp.last_step = Some(lp.last_step.map_or(s.last_step, |l| l.max(s.last_step)));
            }
        }
        let up = s.state == ProcessState::Ready as u32 || s.state == ProcessState::Running as u32;
        if let (Some(slot), true) = (SenderId::from_u32(s.header.sender).and_then(slot_of), up) {
            self.ready(slot, s.header.incarnation);
        }
    }

    /// Incarnation `incarnation` of a source is ready (or running).
    pub fn ready(&mut self, slot: usize, incarnation: u32) {
        self.ready[slot] = self.ready[slot].max(incarnation);
    }

    /// Whether the logger's progress can hold the current step (lock-step,
    /// past the first window): the caller need not read the statuses
    /// before [`PlantExchange::logger_gate`] otherwise.
    pub fn logger_may_hold(&self) -> bool {
        matches!(self.rules.timing, Timing::Lockstep { .. }) && self.step > LOG_WINDOW
    }

    /// Lock-step back-pressure (see [`LOG_WINDOW`]) before the current step
    /// is published, after `waited` of waiting for the logger at this step.
    pub fn logger_gate(&mut self, waited: Nanos, st: &mut StatusSample) -> Gate {
        let k = self.step;
        if !self.logger_may_hold() || !self.logger.seen {
            return Gate::Go;
        }
        let lp = &mut self.logger;
        if let Some(at) = lp.lagging_at {
            if lp.last_step == at {
                return Gate::Go;
            }
            lp.lagging_at = None;
        }
        if lp.last_step.is_some_and(|l| l + LOG_WINDOW >= k) {
            return Gate::Go;
        }
        let Timing::Lockstep { deadline, .. } = self.rules.timing else { return Gate::Go };
        if waited < deadline {
            return Gate::Wait;
        }
        lp.lagging_at = Some(lp.last_step);
        st.logger_waits_timed_out += 1;
        st.logger_stalled_incarnation = lp.incarnation.max(1);
        Gate::GaveUp
    }

    /// Lock-step: how long the answer of a source may take from the
    /// publication of the step.
    pub fn deadline_of(&self, slot: usize) -> Nanos {
        let Timing::Lockstep { deadline, first_answer } = self.rules.timing else { return Nanos::MAX };
        if self.patient & (1 << slot) != 0 {
            first_answer
        } else if slot == SUPERVISOR || self.rules.delay_steps > 0 {
            deadline
        } else {
            // With no delay the drives wait for the supervisor within the step.
            2 * deadline
        }
    }

    /// Lock-step: the earliest deadline of the pending sources, on the
    /// caller's clock (None when nothing is pending).
    pub fn earliest_deadline(&self, wait: &AnswerWait) -> Option<Nanos> {
        let m = self.pending();
        (0..5).filter(|s| m & (1 << s) != 0).map(|s| wait.deadline(self.deadline_of(s))).min()
    }

    /// Lock-step: the pending sources whose deadline has passed at `now`.
    pub fn overdue(&self, wait: &AnswerWait, now: Nanos) -> u8 {
        let m = self.pending();
        (0..5).filter(|&s| m & (1 << s) != 0 && wait.deadline(self.deadline_of(s)) <= now).fold(0, |a, s| a | (1 << s))
    }

    /// Real time, at the period's end (after the samples that are in were
    /// given): each active source that did not answer counts a deadline
    /// miss, and one silent for the watchdog's periods in a row is lost.
    /// True if a source was lost (news to publish).
    pub fn period_end(&mut self, st: &mut StatusSample) -> bool {
        let Timing::Realtime { watchdog_periods } = self.rules.timing else { return false };
        let m = self.pending();
        let mut expired = 0u8;
        for slot in 0..5 {
            if !matches!(self.src[slot], Source::Active(_)) || m & (1 << slot) == 0 {
                self.misses[slot] = 0;
                continue;
            }
            st.deadline_misses += 1;
            self.misses[slot] += 1;
            if self.misses[slot] >= watchdog_periods.max(1) {
                expired |= 1 << slot;
            }
        }
        self.lose(expired, st);
        expired != 0
    }

    /// Ends the step: records whether its reference came, and how each link
    /// is driven over the next period: Locked off the case, Unpowered for a
    /// lost drive, the answer's torque, or (real time, no answer) the
    /// previous torque held.
    pub fn end(&mut self) -> [LinkDrive; 4] {
        self.ref_ok[(self.step % REFERENCE_RING as u64) as usize] = self.got_ref;
        for c in 0..4 {
            (self.links[c], self.drive_inc[c]) = match (self.src[c], self.got[c]) {
                (Source::Off, _) => (LinkDrive::Locked, 0),
                (Source::Lost(_), _) => (LinkDrive::Unpowered, 0),
                (Source::Active(_), Some((torque, inc))) => (LinkDrive::Torque(torque), inc),
                (Source::Active(_), None) => (self.links[c], self.drive_inc[c]),
            };
        }
        self.links
    }
}

/// Real time: how long past the period's end the plant still takes the
/// answers of the period that are not in, when the period was short for
/// them: the sample went out `published_late` after its scheduled time (the
/// plant's previous step or a stall of its CPU ate into the period), and
/// the plant woke `wake_late` after the period's end (its CPU, which the
/// drives and the supervisor share under the one-CPU placement, did not run
/// meanwhile). The answers get back that time, at most half a period, so
/// that a stall of the machine does not cost a held torque; the schedule
/// itself stays anchored (the next sample goes out that much later, as
/// after any late wake-up).
pub fn late_answer_grace(published_late: Nanos, wake_late: Nanos, period: Nanos) -> Nanos {
    published_late.saturating_add(wake_late).min(period / 2)
}

/// Lock-step: the clock of one step's wait for its answers. Time during
/// which the plant itself did not run (a wait that returned more than
/// [`STALL_SLACK_NS`] later than asked: a VM stall) extends the deadlines,
/// so that a stall of the whole machine does not lose a healthy source.
#[derive(Debug, Clone, Copy)]
pub struct AnswerWait {
    published: Nanos,
    stalled: Nanos,
    asked: Nanos,
    last: Nanos,
}

impl AnswerWait {
    /// The step was published at `published`.
    pub fn new(published: Nanos) -> AnswerWait {
        AnswerWait { published, stalled: 0, asked: 0, last: published }
    }

    /// The plant looks at `now`, after a wait of at most what it last asked.
    pub fn observe(&mut self, now: Nanos) {
        let gap = now.saturating_sub(self.last);
        if gap > self.asked + STALL_SLACK_NS {
            self.stalled += gap - self.asked;
        }
        self.last = now;
    }

    /// The plant is about to wait for up to `asked` (0: it looks again at once).
    pub fn asks(&mut self, asked: Nanos) {
        self.asked = asked;
    }

    /// After losses were declared at `now`: the next look counts from here.
    pub fn restart(&mut self, now: Nanos) {
        self.asked = 0;
        self.last = now;
    }

    /// The time a deadline of `after` from publication falls at.
    pub fn deadline(&self, after: Nanos) -> Nanos {
        self.published.saturating_add(self.stalled).saturating_add(after)
    }

    /// Time that did not count (stalls) so far.
    pub fn stalled(&self) -> Nanos {
        self.stalled
    }
}
