//! The process loops: the plant (time master, lock-step or real-time), a
//! drive, the supervisor. Generic over the actor models, so the real
//! libraries and the benchmark null models run the same exchange.
//!
//! Lock-step, step k (docs/architecture.md, "The modes"):
//! 1. the plant publishes PlantSample(k) and notifies `plant/wake`;
//! 2. the supervisor answers ReferenceSample(k) computed from PlantSample(k);
//! 3. each active drive answers DriveSample(k) computed from PlantSample(k)
//!    and the reference of step k - d (`Some(0.0)` for k < d, `None` if the
//!    plant declared it lost: `PlantSample::reference_valid`);
//! 4. the plant waits (on `plant/inbox`) until the supervisor's and every
//!    active drive's sample k are in, or that source's wall-clock deadline
//!    has passed; before declaring a loss it re-checks the queues once, and
//!    time during which the plant itself did not run (a VM stall) extends
//!    the deadlines. A lost drive's corner is Unpowered until a sample of a
//!    higher incarnation arrives; a lost supervisor is no longer waited for
//!    until one of a higher incarnation arrives;
//! 5. the plant steps to k+1 with the drives' torques.
//!
//! A fault in simulated time (`--sim-fault`, `savgs fault --restart-after`)
//! adds two holds, in wall-clock time only: before publishing the step after
//! the target's last answer, until the orchestrator reports the target gone;
//! and before publishing its rejoin step, until the next incarnation is
//! ready (its first answer then gets `startup_timeout_ms`). In between the
//! target is lost, as after a deadline.
//!
//! Real-time (mode 2): the plant publishes at t0 + k * period
//! (clock_nanosleep, TIMER_ABSTIME) and takes at t0 + (k+1) * period the
//! samples of step k that are in; a missing drive sample holds the previous
//! torque and counts a deadline miss; a drive that misses for
//! `realtime_watchdog_ms` (sim.toml), counted in periods the plant ran, is
//! lost (Unpowered) as in lock-step, and a supervisor that misses as long
//! is lost too (the drives ramp to rotation 0).

use crate::bus::{event_id, Bus, IpcError, Rx, Tx, WaitFor, Wake, ACTOR_BUFFER, MAX_BUFFER};
use crate::control::{ControlRx, StatusReporter};
use crate::process::{stop_requested, Mode, ProcessError, Setup, StopReason};
use crate::protocol::{
    finish_drive_sample, finish_plant_sample, finish_reference_sample, initial_links, DriveModel, PlantModel, ReferenceLine, SimFault,
    SupervisorModel, REFERENCE_RING,
};
use crate::rt::{sleep_until, MonoNs};
use savgs_config::Corner;
use savgs_ipc_types::{DriveSample, PlantSample, ProcessState, ReferenceSample, SenderId, StatusSample};
use savgs_plant::LinkDrive;
use std::collections::VecDeque;
use std::time::{Duration, Instant};

/// Longest single wait: bounds how late a stop request is seen.
const SLICE: Duration = Duration::from_millis(50);
/// A wake-up that found nothing new is followed by short waits for this
/// long: the sample may come just after its notification. Within one
/// domain it never does (a sample is published before it is notified),
/// but the Zenoh link tunnel forwards a domain's samples and events in
/// separate passes, so across it a notification can overtake its sample
/// (docs/remote.md).
const RECHECK_WINDOW: Duration = Duration::from_millis(20);
/// One short wait of [`RECHECK_WINDOW`].
const RECHECK_SLICE: Duration = Duration::from_millis(1);

/// The wait to ask for at most `slice`, shortened to [`RECHECK_SLICE`]
/// within the re-check window that started `since`.
fn recheck_slice(slice: Duration, since: Option<Instant>) -> Duration {
    match since {
        Some(t) if t.elapsed() < RECHECK_WINDOW => slice.min(RECHECK_SLICE),
        _ => slice,
    }
}

/// A wait that returns this much later than asked means the process itself
/// did not run (a VM stall): the excess extends the deadlines.
const STALL_SLACK: Duration = Duration::from_millis(10);
/// Status is published on every state change and every this many steps
/// (100 ms of simulated time at 1 kHz: how finely the orchestrator's
/// progress and `savgs fault --at` see the plant's step).
const STATUS_EVERY: u64 = 100;

/// Lock-step: how long the plant looks for the answers of a step, yielding
/// the CPU between looks, before it blocks on its inbox. A plant that
/// blocks is woken by each answer's notification, and on a VM each wake-up
/// of a halted CPU is an exit to the hypervisor; a plant that yields keeps
/// its CPU awake, lets the followers run on it, and takes the answers with
/// fewer wake-ups (BENCHMARKS.md, "The exchange, before and after").
/// Real time never spins: it sleeps to the period's end.
const SPIN: Duration = Duration::from_micros(200);

/// Lock-step: how long a drive or the supervisor, having answered, looks
/// for the next plant sample, yielding the CPU between looks, before it
/// blocks on `plant/wake`. The plant's next step usually comes within it:
/// the follower is then not woken, and the plant's notification finds no
/// one to wake. Yielding, not spinning: on two cores the plant and the other
/// followers need the CPU meanwhile. A sample found so leaves its
/// notification pending, on purpose: iceoryx2 sends an event's datagram
/// only when none is pending, so further notifications cost no system call
/// until the listener waits again (that wait then returns at once, a
/// wake-up that brings nothing, see [`RECHECK_WINDOW`]). The plant's
/// [`SPIN`] does the same with its inbox.
const FOLLOWER_SPIN: Duration = Duration::from_micros(100);

/// How a loop ended without an error.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Every step was exchanged.
    Finished,
    /// A Stop command or SIGINT/SIGTERM.
    Stopped,
}

/// A source the plant waits for (the supervisor, a drive).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Source {
    /// Not part of the case (passive corner: Locked).
    Off,
    /// Waited for; accepts samples of this incarnation or a higher one.
    Active(u32),
    /// Declared lost; only a higher incarnation brings it back.
    Lost(u32),
}

impl Source {
    fn accepts(self, incarnation: u32) -> bool {
        match self {
            Source::Off => false,
            Source::Active(i) => incarnation >= i,
            Source::Lost(i) => incarnation > i,
        }
    }
}

/// Declares a source lost: only a higher incarnation brings it back.
/// `samples` counts the loss; `incarnation` records which incarnation was
/// lost, so that the orchestrator can reset one that is still running
/// (hung). A source never heard from is incarnation 1: incarnations start
/// at 1, and 0 means "none".
fn lose(src: &mut Source, samples: &mut u64, incarnation: &mut u32) {
    if let Source::Active(i) = *src {
        *src = Source::Lost(i);
        *incarnation = i.max(1);
    }
    *samples += 1;
}

/// Drive `c` lost: its corner is Unpowered until a higher incarnation answers.
fn lose_drive(src: &mut Source, c: usize, status: &mut StatusSample) {
    lose(src, &mut status.lost_drive_samples[c], &mut status.lost_drive_incarnation[c]);
}

/// The supervisor lost: the drives get no valid reference until a higher
/// incarnation answers.
fn lose_supervisor(src: &mut Source, status: &mut StatusSample) {
    lose(src, &mut status.lost_reference_samples, &mut status.lost_supervisor_incarnation);
}

/// One period of a source's real-time watchdog: counts the consecutive
/// periods an active source's sample missed (each also a deadline miss);
/// true once they reach `limit`, when the source is to be declared lost.
fn watchdog_expired(src: Source, answered: bool, misses: &mut u64, limit: u64, deadline_misses: &mut u64) -> bool {
    if !matches!(src, Source::Active(_)) || answered {
        *misses = 0;
        return false;
    }
    *deadline_misses += 1;
    *misses += 1;
    *misses >= limit
}

fn check_stop(who: &'static str, control: &mut ControlRx, ipc: &impl Fn(IpcError) -> ProcessError) -> Result<Option<Outcome>, ProcessError> {
    match stop_requested() {
        Some(StopReason::ParentDied) => return Err(ProcessError::ParentDied { who }),
        Some(StopReason::Signal) => return Ok(Some(Outcome::Stopped)),
        None => {}
    }
    if control.poll().map_err(ipc)?.stopped {
        return Ok(Some(Outcome::Stopped));
    }
    Ok(None)
}

/// The orchestrator's news of dead processes (its last [`ControlRx::poll`]):
/// a drive or the supervisor that died is lost now, without waiting for its
/// deadline. Only a higher incarnation brings it back, as after a deadline.
fn apply_losses(control: &ControlRx, drive_src: &mut [Source; 4], sup_src: &mut Source, status: &mut StatusSample) -> bool {
    let seen = control.seen();
    let mut changed = false;
    for (c, (src, &dead)) in drive_src.iter_mut().zip(&seen.lost_drive).enumerate() {
        if let Source::Active(i) = *src {
            if dead > 0 && dead >= i {
                // The reported incarnation, which may be newer than the
                // last one heard from.
                *src = Source::Active(dead);
                lose_drive(src, c, status);
                changed = true;
            }
        }
    }
    if let Source::Active(i) = *sup_src {
        let dead = seen.lost_supervisor;
        if dead > 0 && dead >= i {
            *sup_src = Source::Active(dead);
            lose_supervisor(sup_src, status);
            changed = true;
        }
    }
    changed
}

/// Waits for Start (or Stop) on the control service; `listener` is the
/// event the orchestrator notifies after a control sample, `slice` the
/// longest sleep between two looks (should a notification be lost).
/// `running` tells a process (re)started mid-run that the run is on already
/// (the plant publishes only after Start).
fn wait_start(
    setup: &Setup,
    control: &mut ControlRx,
    listener: &WaitFor,
    slice: Duration,
    running: impl Fn() -> Result<bool, IpcError>,
) -> Result<Option<Outcome>, ProcessError> {
    let ipc = setup.ipc();
    loop {
        if let Some(o) = check_stop(setup.who, control, &ipc)? {
            return Ok(Some(o));
        }
        if control.poll().map_err(&ipc)?.started || running().map_err(&ipc)? {
            return Ok(None);
        }
        listener.wait(slice).map_err(&ipc)?;
    }
}

/// The longest a drive or the supervisor sleeps between two looks for a
/// plant sample. It wakes on the plant's notification, but iceoryx2 events
/// can be lost (eclipse-iceoryx/iceoryx2#925). In real time a follower that slept through a
/// lost notification for [`SLICE`] would be silent for 50 periods, past the
/// watchdog: there it looks again after one period at most. In lock-step the
/// plant waits for it, so a lost notification costs only time.
fn follower_slice(mode: Mode, period: Duration) -> Duration {
    match mode {
        Mode::Realtime => period.min(SLICE),
        Mode::Lockstep => SLICE,
    }
}

/// After Finished, a process keeps its ports open until the orchestrator's
/// Stop (or a signal, or the startup timeout): a subscriber can no longer
/// read the samples of a publisher that is gone, so the logger must be able
/// to drain the last steps first.
fn linger(setup: &Setup, control: &mut ControlRx, listener: &WaitFor) -> Result<(), ProcessError> {
    let t0 = Instant::now();
    let ipc = setup.ipc();
    while t0.elapsed() < setup.startup_timeout() {
        if check_stop(setup.who, control, &ipc)?.is_some() {
            return Ok(());
        }
        listener.wait(SLICE).map_err(&ipc)?;
    }
    Ok(())
}

/// Publishes the final state (Finished, or Failed with the error's code).
fn finish(status: &mut StatusReporter, r: Result<Outcome, ProcessError>, ipc: impl Fn(IpcError) -> ProcessError) -> Result<Outcome, ProcessError> {
    match r {
        Ok(o) => {
            status.set_state(ProcessState::Finished).map_err(ipc)?;
            Ok(o)
        }
        Err(e) => {
            status.fail(e.code());
            Err(e)
        }
    }
}

/// The plant process's ports.
pub struct PlantLoop {
    setup: Setup,
    bus: Bus,
    tx: Tx<PlantSample>,
    wake: Wake,
    inbox: WaitFor,
    drives: [Rx<DriveSample>; 4],
    refs: Rx<ReferenceSample>,
    status: StatusReporter,
    control: ControlRx,
    /// The logger's progress (its status samples), for lock-step
    /// back-pressure.
    logger_rx: Rx<StatusSample>,
    logger: LoggerProgress,
    /// The highest incarnation of each drive (0..4) and of the supervisor
    /// (4) seen ready or running on the status service: a fault in
    /// simulated time waits for it at the rejoin step.
    ready: [u32; 5],
}

/// Lock-step: the plant publishes step k only while the logger has taken
/// plant step k - LOG_WINDOW or later, so that no subscriber buffer of the
/// logger (MAX_BUFFER samples) can overflow however the two cores are
/// shared. Simulated values never depend on it; a logger that does not
/// catch up within the lock-step deadline is not waited for again until it
/// moves (a dead logger costs one deadline, and the restarted one records
/// the lost span as a gap). Real-time mode never waits for the logger.
pub const LOG_WINDOW: u64 = 256;
/// How often the plant, held at [`LOG_WINDOW`], looks at the logger's
/// progress (the logger drains every 2 ms).
const LOGGER_POLL: Duration = Duration::from_millis(1);

#[derive(Debug, Clone, Copy, Default)]
struct LoggerProgress {
    /// A logger status was seen: a run without a logger (the IPC floor
    /// benchmark, tests of the exchange) is never held.
    seen: bool,
    incarnation: u32,
    /// Last plant step the logger reported taking.
    last_step: Option<u64>,
    /// The logger missed the deadline at this reported step: not waited for
    /// until it reports a later one.
    lagging_at: Option<Option<u64>>,
}

impl PlantLoop {
    /// Opens the plant's services and reports Ready.
    pub fn open(setup: Setup) -> Result<PlantLoop, ProcessError> {
        let ipc = setup.ipc();
        let bus = Bus::open(&setup.run, "plant").map_err(&ipc)?;
        let tx = bus.publisher(&bus.plant_state().map_err(&ipc)?, "plant/state").map_err(&ipc)?;
        let wake = bus.notifier(&bus.wake().map_err(&ipc)?, "plant/wake").map_err(&ipc)?;
        let inbox = bus.listener(&bus.inbox().map_err(&ipc)?, "plant/inbox").map_err(&ipc)?;
        let mut drives = Vec::with_capacity(4);
        for c in Corner::ALL {
            let f = bus.drive_state(c).map_err(&ipc)?;
            drives.push(bus.subscriber(&f, ACTOR_BUFFER, &format!("drive/{c}/state")).map_err(&ipc)?);
        }
        let drives: [Rx<DriveSample>; 4] = drives.try_into().unwrap_or_else(|_| unreachable!("four corners"));
        let refs = bus.subscriber(&bus.reference().map_err(&ipc)?, ACTOR_BUFFER, "supervisor/reference").map_err(&ipc)?;
        let mut status = StatusReporter::open(&bus, SenderId::Plant, setup.incarnation).map_err(&ipc)?;
        let control = ControlRx::open(&bus).map_err(&ipc)?;
        let logger_rx = bus.subscriber(&bus.status().map_err(&ipc)?, MAX_BUFFER, "status").map_err(&ipc)?;
        status.set_state(ProcessState::Ready).map_err(&ipc)?;
        drop(ipc);
        Ok(PlantLoop { setup, bus, tx, wake, inbox, drives, refs, status, control, logger_rx, logger: LoggerProgress::default(), ready: [0; 5] })
    }

    /// Waits for Start, runs every step, reports Finished (or Failed).
    pub fn run<M: PlantModel>(mut self, model: M) -> Result<Outcome, ProcessError> {
        let r = self.run_inner(model);
        let ipc = self.setup.ipc();
        let o = finish(&mut self.status, r, ipc)?;
        if o == Outcome::Finished {
            linger(&self.setup, &mut self.control, &self.inbox)?;
        }
        Ok(o)
    }

    fn run_inner<M: PlantModel>(&mut self, mut model: M) -> Result<Outcome, ProcessError> {
        let who = self.setup.who;
        if let Some(o) = wait_start(&self.setup, &mut self.control, &self.inbox, SLICE, || Ok(false))? {
            return Ok(o);
        }
        self.status.set_state(ProcessState::Running).map_err(self.setup.ipc())?;
        let active = self.setup.case.is_active();
        let mut drive_src = [if active { Source::Active(0) } else { Source::Off }; 4];
        let mut sup_src = if active { Source::Active(0) } else { Source::Off };
        let d = self.setup.preset.sim.supervisor_delay_steps as u64;
        let mut ref_ok = [false; REFERENCE_RING];
        let mut links = initial_links(self.setup.case);
        let mut drive_inc = [0u32; 4];
        let mut sample = model.initial();
        if sample.header.step != 0 {
            return Err(ProcessError::Model { who, message: format!("initial state has step {}, not 0", sample.header.step) });
        }
        let deadline_sup = self.setup.deadline();
        // With no delay the drives wait for the supervisor within the step.
        let deadline_drive = if d == 0 { 2 * deadline_sup } else { deadline_sup };
        let period = self.setup.period();
        let realtime = self.setup.mode == Mode::Realtime;
        // The real-time watchdog, in periods the plant ran.
        let miss_limit = (self.setup.preset.sim.realtime_watchdog_s / self.setup.dt_s - 1e-9).ceil().max(1.0) as u64;
        let mut misses = [0u64; 4];
        let mut sup_misses = 0u64;
        let mut t_next = MonoNs::now();
        let mut wake_late_ns = 0u64;
        let faults = self.setup.sim_faults.clone();
        for k in 0..=self.setup.steps {
            // Faults in simulated time: held here, before step k is
            // published, in wall-clock time only.
            let mut patient = 0u8;
            for f in &faults {
                let held = if k == f.last_answer_step + 1 {
                    self.hold_for_loss(f, &mut drive_src, &mut sup_src)?
                } else if f.rejoin_step == Some(k) {
                    self.hold_for_rejoin(f, &mut drive_src, &mut sup_src, &mut patient)?
                } else {
                    None
                };
                if let Some(o) = held {
                    return Ok(o);
                }
            }
            let valid = d == 0 || k < d || ref_ok[((k - d) % REFERENCE_RING as u64) as usize];
            finish_plant_sample(&mut sample, self.setup.incarnation, &links, &drive_inc, valid);
            sample.wake_late_ns = wake_late_ns;
            if realtime {
                sleep_until(t_next, || stop_requested().is_some());
            } else if let Some(o) = self.wait_logger(k)? {
                return Ok(o);
            }
            self.tx.send(&sample).map_err(self.setup.ipc())?;
            self.wake.notify(event_id::SAMPLE).map_err(self.setup.ipc())?;
            let t_pub = Instant::now();

            let mut got: [Option<DriveSample>; 4] = [None; 4];
            let mut got_ref = false;
            if realtime {
                t_next = t_next + period;
                sleep_until(t_next, || stop_requested().is_some());
                // The next sample is published on this wake-up.
                wake_late_ns = MonoNs::now().0.saturating_sub(t_next.0);
                self.inbox.clear().map_err(self.setup.ipc())?;
                self.collect(k, &mut drive_src, &mut sup_src, &mut got, &mut got_ref)?;
                let mut lost = false;
                let st = &mut self.status.status;
                for c in 0..4 {
                    if watchdog_expired(drive_src[c], got[c].is_some(), &mut misses[c], miss_limit, &mut st.deadline_misses) {
                        lose_drive(&mut drive_src[c], c, st);
                        lost = true;
                    }
                }
                if watchdog_expired(sup_src, got_ref, &mut sup_misses, miss_limit, &mut st.deadline_misses) {
                    lose_supervisor(&mut sup_src, st);
                    lost = true;
                }
                if lost {
                    // News for the orchestrator now, not at the next report.
                    self.status.publish().map_err(self.setup.ipc())?;
                }
            } else {
                let deadlines = Deadlines { sup: deadline_sup, drive: deadline_drive, patient, first_answer: self.setup.startup_timeout() };
                let stop = self.wait_answers(k, t_pub, deadlines, &mut drive_src, &mut sup_src, &mut got, &mut got_ref)?;
                if let Some(o) = stop {
                    return Ok(o);
                }
            }
            let waited = t_pub.elapsed().as_nanos() as u64;
            self.status.status.max_wait_ns = self.status.status.max_wait_ns.max(waited);
            ref_ok[(k % REFERENCE_RING as u64) as usize] = got_ref;
            for c in 0..4 {
                (links[c], drive_inc[c]) = match (drive_src[c], got[c]) {
                    (Source::Off, _) => (LinkDrive::Locked, 0),
                    (Source::Lost(_), _) => (LinkDrive::Unpowered, 0),
                    (Source::Active(_), Some(s)) => (LinkDrive::Torque(s.period.link_torque_nm), s.header.incarnation),
                    // Real-time only: the previous torque is held.
                    (Source::Active(_), None) => (links[c], drive_inc[c]),
                };
            }
            self.status.completed(k, sample.header.sim_time_s);
            if k % STATUS_EVERY == 0 {
                self.status.publish().map_err(self.setup.ipc())?;
            }
            if let Some(o) = check_stop(who, &mut self.control, &self.setup.ipc())? {
                return Ok(o);
            }
            if apply_losses(&self.control, &mut drive_src, &mut sup_src, &mut self.status.status) {
                self.status.publish().map_err(self.setup.ipc())?;
            }
            if k == self.setup.steps {
                break;
            }
            sample = model.step(&links).map_err(|message| ProcessError::Model { who, message })?;
            if sample.header.step != k + 1 {
                return Err(ProcessError::Model { who, message: format!("stepped from {k} to step {}", sample.header.step) });
            }
            if realtime {
                let now = MonoNs::now();
                if now.saturating_sub(t_next) > period {
                    self.status.status.overruns += 1;
                    t_next = now;
                }
            }
        }
        Ok(Outcome::Finished)
    }

    /// Lock-step back-pressure (see [`LOG_WINDOW`]): returns once the logger
    /// is within the window of step `k`, has missed the deadline, or a stop
    /// was asked for (Some).
    fn wait_logger(&mut self, k: u64) -> Result<Option<Outcome>, ProcessError> {
        if k <= LOG_WINDOW {
            return Ok(None);
        }
        let t0 = Instant::now();
        let deadline = self.setup.deadline();
        loop {
            self.drain_status()?;
            if !self.logger.seen {
                return Ok(None);
            }
            if let Some(at) = self.logger.lagging_at {
                if self.logger.last_step == at {
                    return Ok(None);
                }
                self.logger.lagging_at = None;
            }
            if self.logger.last_step.is_some_and(|l| l + LOG_WINDOW >= k) {
                return Ok(None);
            }
            let waited = t0.elapsed();
            if waited >= deadline {
                self.logger.lagging_at = Some(self.logger.last_step);
                self.status.status.logger_waits_timed_out += 1;
                // Incarnations start at 1; 0 means "none" to the orchestrator.
                self.status.status.logger_stalled_incarnation = self.logger.incarnation.max(1);
                self.status.publish().map_err(self.setup.ipc())?;
                return Ok(None);
            }
            // The logger notifies nobody: its progress is polled.
            self.inbox.wait((deadline - waited).min(LOGGER_POLL)).map_err(self.setup.ipc())?;
            if let Some(o) = check_stop(self.setup.who, &mut self.control, &self.setup.ipc())? {
                return Ok(Some(o));
            }
        }
    }

    /// Takes the status samples in: the logger's progress, and which
    /// incarnations of the drives and the supervisor are ready.
    fn drain_status(&mut self) -> Result<(), ProcessError> {
        let lp = &mut self.logger;
        let ready = &mut self.ready;
        self.logger_rx
            .drain(|s| {
                if s.header.sender == SenderId::Logger as u32 && s.header.incarnation >= lp.incarnation {
                    lp.seen = true;
                    lp.incarnation = s.header.incarnation;
                    if s.last_step != u64::MAX {
                        lp.last_step = Some(lp.last_step.map_or(s.last_step, |l| l.max(s.last_step)));
                    }
                }
                let slot = match SenderId::from_u32(s.header.sender) {
                    Some(SenderId::Supervisor) => Some(4),
                    Some(id) => id.corner_index(),
                    None => None,
                };
                let up = s.state == ProcessState::Ready as u32 || s.state == ProcessState::Running as u32;
                if let (Some(i), true) = (slot, up) {
                    ready[i] = ready[i].max(s.header.incarnation);
                }
            })
            .map_err(self.setup.ipc())?;
        Ok(())
    }

    /// A fault in simulated time, before the first step after the target's
    /// last answer: holds until the orchestrator reports the target dead
    /// (or hung), so that it answers nothing past its last step. The
    /// plant's status (last step done: the last answer's) is the
    /// orchestrator's cue to send the signal.
    fn hold_for_loss(&mut self, f: &SimFault, drive_src: &mut [Source; 4], sup_src: &mut Source) -> Result<Option<Outcome>, ProcessError> {
        let t0 = Instant::now();
        self.status.publish().map_err(self.setup.ipc())?;
        loop {
            if let Some(o) = check_stop(self.setup.who, &mut self.control, &self.setup.ipc())? {
                return Ok(Some(o));
            }
            if apply_losses(&self.control, drive_src, sup_src, &mut self.status.status) {
                self.status.publish().map_err(self.setup.ipc())?;
            }
            let src = match f.target.corner_index() {
                Some(c) => drive_src[c],
                None => *sup_src,
            };
            if !matches!(src, Source::Active(_)) {
                return Ok(None);
            }
            if t0.elapsed() > self.setup.startup_timeout() {
                return Err(ProcessError::Args {
                    who: self.setup.who,
                    message: format!(
                        "--sim-fault {}: {} was not reported gone within startup_timeout_ms after its last answer (step {})",
                        f.to_arg(),
                        f.target.name(),
                        f.last_answer_step
                    ),
                });
            }
            self.inbox.wait(SLICE).map_err(self.setup.ipc())?;
        }
    }

    /// A fault in simulated time, at the rejoin step: holds until the
    /// target's next incarnation is ready (its ports open, so that it takes
    /// this step's sample), then waits for its answer to this step up to
    /// startup_timeout_ms instead of the deadline. A next incarnation that
    /// is not ready within startup_timeout_ms leaves the target lost.
    fn hold_for_rejoin(
        &mut self,
        f: &SimFault,
        drive_src: &mut [Source; 4],
        sup_src: &mut Source,
        patient: &mut u8,
    ) -> Result<Option<Outcome>, ProcessError> {
        let (slot, bit) = match f.target.corner_index() {
            Some(c) => (c, 1u8 << c),
            None => (4, 1u8 << 4),
        };
        let src = if slot == 4 { sup_src } else { &mut drive_src[slot] };
        let Source::Lost(lost) = *src else { return Ok(None) };
        let t0 = Instant::now();
        loop {
            self.drain_status()?;
            if self.ready[slot] > lost {
                *src = Source::Active(self.ready[slot]);
                *patient |= bit;
                return Ok(None);
            }
            if check_stop(self.setup.who, &mut self.control, &self.setup.ipc())?.is_some() {
                return Ok(Some(Outcome::Stopped));
            }
            if t0.elapsed() > self.setup.startup_timeout() {
                return Ok(None);
            }
            // Statuses do not wake the plant: look again soon.
            self.inbox.wait(Duration::from_millis(2)).map_err(self.setup.ipc())?;
        }
    }

    /// Takes the samples of step `k` that are in; everything else is stale.
    fn collect(
        &mut self,
        k: u64,
        drive_src: &mut [Source; 4],
        sup_src: &mut Source,
        got: &mut [Option<DriveSample>; 4],
        got_ref: &mut bool,
    ) -> Result<(), ProcessError> {
        let ipc = self.setup.ipc();
        let mut stale = 0u64;
        for c in 0..4 {
            let src = &mut drive_src[c];
            let slot = &mut got[c];
            self.drives[c]
                .drain(|s| {
                    if s.header.step == k && s.corner as usize == c && src.accepts(s.header.incarnation) {
                        *src = Source::Active(s.header.incarnation);
                        *slot = Some(s);
                    } else {
                        stale += 1;
                    }
                })
                .map_err(&ipc)?;
        }
        self.refs
            .drain(|s| {
                if s.header.step == k && sup_src.accepts(s.header.incarnation) {
                    *sup_src = Source::Active(s.header.incarnation);
                    *got_ref = true;
                } else {
                    stale += 1;
                }
            })
            .map_err(&ipc)?;
        self.status.status.stale_samples += stale;
        Ok(())
    }

    /// Looks for a sample of a pending source (`m`: bit c drive c, bit 4
    /// the supervisor) for up to [`SPIN`], yielding the CPU between looks;
    /// true if one came. See [`SPIN`].
    fn spin_for_answers(&self, m: u8) -> Result<bool, ProcessError> {
        let t0 = Instant::now();
        let ipc = self.setup.ipc();
        loop {
            for c in 0..4 {
                if m & (1 << c) != 0 && self.drives[c].has_samples().map_err(&ipc)? {
                    return Ok(true);
                }
            }
            if m & (1 << 4) != 0 && self.refs.has_samples().map_err(&ipc)? {
                return Ok(true);
            }
            if t0.elapsed() >= SPIN {
                return Ok(false);
            }
            std::thread::yield_now();
        }
    }

    /// Lock-step wait for the answers to step `k`. Returns Some on a stop.
    #[allow(clippy::too_many_arguments)]
    fn wait_answers(
        &mut self,
        k: u64,
        t_pub: Instant,
        deadlines: Deadlines,
        drive_src: &mut [Source; 4],
        sup_src: &mut Source,
        got: &mut [Option<DriveSample>; 4],
        got_ref: &mut bool,
    ) -> Result<Option<Outcome>, ProcessError> {
        // Pending sources as a bit set: bit c for drive c, bit 4 the supervisor.
        let pending = |drive_src: &[Source; 4], sup_src: &Source, got: &[Option<DriveSample>; 4], got_ref: bool| {
            let mut m = 0u8;
            for c in 0..4 {
                if matches!(drive_src[c], Source::Active(_)) && got[c].is_none() {
                    m |= 1 << c;
                }
            }
            if matches!(sup_src, Source::Active(_)) && !got_ref {
                m |= 1 << 4;
            }
            m
        };
        let mut stalled = Duration::ZERO;
        let mut asked = Duration::ZERO;
        let mut last = t_pub;
        // The last wait was ended by a notification, and since when a
        // notification has brought nothing new (see RECHECK_WINDOW).
        let mut woken = false;
        let mut empty_since: Option<Instant> = None;
        let mut before = u8::MAX;
        loop {
            self.collect(k, drive_src, sup_src, got, got_ref)?;
            let m = pending(drive_src, sup_src, got, *got_ref);
            if m == 0 {
                return Ok(None);
            }
            if m != before {
                empty_since = None;
            } else if woken && empty_since.is_none() {
                empty_since = Some(Instant::now());
            }
            before = m;
            let now = Instant::now();
            let gap = now - last;
            if gap > asked + STALL_SLACK {
                stalled += gap - asked;
            }
            last = now;
            let dl = |bit: u8| t_pub + stalled + deadlines.of(bit);
            let earliest = (0..5u8).filter(|b| m & (1 << b) != 0).map(dl).min().unwrap_or(now);
            if now >= earliest {
                // Re-check once: a stall of the whole VM may have delayed
                // this process's view, not the source.
                self.collect(k, drive_src, sup_src, got, got_ref)?;
                let after = pending(drive_src, sup_src, got, *got_ref);
                if after != m {
                    self.status.status.stall_rechecks += 1;
                }
                for b in 0..5u8 {
                    if after & (1 << b) != 0 && dl(b) <= now {
                        if b == 4 {
                            lose_supervisor(sup_src, &mut self.status.status);
                        } else {
                            lose_drive(&mut drive_src[b as usize], b as usize, &mut self.status.status);
                        }
                    }
                }
                // A loss is news for the orchestrator now, not at the next
                // period report; a killed process's node is cleaned now.
                self.status.publish().map_err(self.setup.ipc())?;
                self.bus.node().try_cleanup_dead_nodes();
                asked = Duration::ZERO;
                last = Instant::now();
                continue;
            }
            asked = recheck_slice((earliest - now).min(SLICE), empty_since);
            if self.spin_for_answers(m)? {
                woken = true;
                asked = Duration::ZERO;
                continue;
            }
            woken = self.inbox.wait(asked).map_err(self.setup.ipc())?;
            if let Some(o) = check_stop(self.setup.who, &mut self.control, &self.setup.ipc())? {
                return Ok(Some(o));
            }
            if apply_losses(&self.control, drive_src, sup_src, &mut self.status.status) {
                self.status.publish().map_err(self.setup.ipc())?;
            }
        }
    }
}

/// The lock-step deadlines of one step's answers.
#[derive(Debug, Clone, Copy)]
struct Deadlines {
    sup: Duration,
    drive: Duration,
    /// Sources (bit c: drive c, bit 4: the supervisor) whose next
    /// incarnation answers its first step now: they get `first_answer`.
    patient: u8,
    first_answer: Duration,
}

impl Deadlines {
    fn of(&self, bit: u8) -> Duration {
        if self.patient & (1 << bit) != 0 {
            self.first_answer
        } else if bit == 4 {
            self.sup
        } else {
            self.drive
        }
    }
}

/// Ports shared by the drive and supervisor loops: they wait on the plant.
struct Follower {
    wake_wait: WaitFor,
    /// See [`follower_slice`].
    slice: Duration,
    /// The last wait ended by its timeout, not by a notification.
    timed_out: bool,
    /// Since when notifications have brought no plant sample (see
    /// RECHECK_WINDOW).
    empty_since: Option<Instant>,
    inbox: Wake,
    plant_rx: Rx<PlantSample>,
    ref_rx: Rx<ReferenceSample>,
    status: StatusReporter,
    control: ControlRx,
    last_step: Option<u64>,
    /// Plant samples received and not yet answered, oldest first (at most
    /// [`ACTOR_BUFFER`]).
    pending: VecDeque<PlantSample>,
    last_plant: Instant,
    /// A restarted target of a fault in simulated time: the first step it
    /// answers (earlier samples are not its own to answer).
    first_step: Option<u64>,
    /// This process's incarnation: above 1 it joins a running case.
    incarnation: u32,
}

impl Follower {
    fn open(setup: &Setup, node: &str, sender: SenderId) -> Result<(Follower, Bus), ProcessError> {
        let ipc = setup.ipc();
        let bus = Bus::open(&setup.run, node).map_err(&ipc)?;
        let wake_wait = bus.listener(&bus.wake().map_err(&ipc)?, "plant/wake").map_err(&ipc)?;
        let inbox = bus.notifier(&bus.inbox().map_err(&ipc)?, "plant/inbox").map_err(&ipc)?;
        let plant_rx = bus.subscriber(&bus.plant_state().map_err(&ipc)?, ACTOR_BUFFER, "plant/state").map_err(&ipc)?;
        let ref_rx = bus.subscriber(&bus.reference().map_err(&ipc)?, REFERENCE_RING, "supervisor/reference").map_err(&ipc)?;
        let status = StatusReporter::open(&bus, sender, setup.incarnation).map_err(&ipc)?;
        let control = ControlRx::open(&bus).map_err(&ipc)?;
        let f = Follower {
            wake_wait,
            slice: follower_slice(setup.mode, setup.period()),
            timed_out: false,
            empty_since: None,
            inbox,
            plant_rx,
            ref_rx,
            status,
            control,
            last_step: None,
            pending: VecDeque::with_capacity(2 * ACTOR_BUFFER + 1),
            last_plant: Instant::now(),
            first_step: setup.first_step(),
            incarnation: setup.incarnation,
        };
        Ok((f, bus))
    }

    /// The oldest plant sample not yet answered, if any, and every reference
    /// into `line`. A follower that woke late (a stall of the machine)
    /// answers every sample it missed, in order, so that its stream has
    /// every step and its own state (integrators, the motor's currents)
    /// steps through each period; the plant holds the torque of a period
    /// whose answer came too late. See [`next_to_answer`].
    fn take(&mut self, setup: &Setup, line: Option<&mut ReferenceLine>) -> Result<Option<PlantSample>, ProcessError> {
        let ipc = setup.ipc();
        let first = self.first_step;
        let mut early = false;
        let mut arrived = false;
        let mut newest = self.pending.back().map(|s| s.header.step).or(self.last_step);
        let pending = &mut self.pending;
        self.plant_rx
            .drain(|s| {
                early |= first.is_some_and(|f| s.header.step < f);
                let fresh = newest.is_none_or(|l| s.header.step > l) && first.is_none_or(|f| s.header.step >= f);
                if fresh {
                    newest = Some(s.header.step);
                    pending.push_back(s);
                    arrived = true;
                }
            })
            .map_err(&ipc)?;
        let joining = self.last_step.is_none() && self.incarnation > 1;
        let (next, skipped) = next_to_answer(&mut self.pending, joining);
        self.status.status.stale_samples += skipped;
        if early {
            // The plant runs on before the rejoin step: it is alive.
            self.last_plant = Instant::now();
        }
        if arrived && self.timed_out {
            self.status.status.unnotified_samples += 1;
        }
        if arrived {
            self.empty_since = None;
        } else if !self.timed_out && self.empty_since.is_none() {
            self.empty_since = Some(Instant::now());
        }
        self.timed_out = false;
        if let Some(line) = line {
            self.ref_rx.drain(|r| line.push(r)).map_err(&ipc)?;
        }
        Ok(next)
    }

    /// Waits for the next wake-up; fails when the plant has been silent
    /// past its deadline.
    fn wait(&mut self, setup: &Setup) -> Result<Option<Outcome>, ProcessError> {
        let limit = if self.last_step.is_none() { setup.startup_timeout() } else { setup.plant_deadline() };
        let waited = self.last_plant.elapsed();
        if waited > limit {
            return Err(ProcessError::PlantLost { who: setup.who, waited, last_step: self.last_step });
        }
        if setup.mode == Mode::Lockstep && self.last_step.is_some() && self.spin_for_plant(setup)? {
            self.timed_out = false;
            return check_stop(setup.who, &mut self.control, &setup.ipc());
        }
        let woken = self.wake_wait.wait(recheck_slice(self.slice, self.empty_since).min(limit - waited)).map_err(setup.ipc())?;
        self.timed_out = !woken;
        check_stop(setup.who, &mut self.control, &setup.ipc())
    }

    /// Lock-step, after the first answer: looks for the next plant sample
    /// for up to [`FOLLOWER_SPIN`], yielding the CPU between looks; true if
    /// one came. See [`FOLLOWER_SPIN`] on the notification left pending.
    fn spin_for_plant(&self, setup: &Setup) -> Result<bool, ProcessError> {
        let t0 = Instant::now();
        loop {
            if self.plant_rx.has_samples().map_err(setup.ipc())? {
                return Ok(true);
            }
            if t0.elapsed() >= FOLLOWER_SPIN {
                return Ok(false);
            }
            std::thread::yield_now();
        }
    }

    fn answered(&mut self, setup: &Setup, plant: &PlantSample) -> Result<(), ProcessError> {
        self.inbox.notify(event_id::SAMPLE).map_err(setup.ipc())?;
        self.last_step = Some(plant.header.step);
        self.last_plant = Instant::now();
        self.status.completed(plant.header.step, plant.header.sim_time_s);
        if plant.header.step.is_multiple_of(STATUS_EVERY) {
            self.status.publish().map_err(setup.ipc())?;
        }
        Ok(())
    }
}

/// The plant sample a follower answers next, from `pending` (received, not
/// yet answered, oldest first), and how many it skips (counted stale).
/// A follower that joins a running case (`joining`: a restarted
/// incarnation, before its first answer) starts from the newest and skips
/// the older ones: they are the past of a run it joins. Otherwise (the
/// first incarnation from step 0 on, or after its first answer) it answers
/// every sample in order, keeping at most [`ACTOR_BUFFER`] of them: past
/// that it is so far behind that the plant's watchdog has given it up, and
/// the oldest are dropped.
fn next_to_answer(pending: &mut VecDeque<PlantSample>, joining: bool) -> (Option<PlantSample>, u64) {
    let keep = if joining { 1 } else { ACTOR_BUFFER };
    let mut skipped = 0u64;
    while pending.len() > keep {
        pending.pop_front();
        skipped += 1;
    }
    (pending.pop_front(), skipped)
}

/// A drive process's ports.
pub struct DriveLoop {
    setup: Setup,
    corner: Corner,
    f: Follower,
    tx: Tx<DriveSample>,
    _node: Bus,
}

impl DriveLoop {
    /// Opens the drive's services and reports Ready.
    pub fn open(setup: Setup, corner: Corner) -> Result<DriveLoop, ProcessError> {
        let sender = SenderId::drive(corner as usize).expect("corner index 0..4");
        let (mut f, bus) = Follower::open(&setup, &format!("drive-{corner}"), sender)?;
        let ipc = setup.ipc();
        let tx = bus.publisher(&bus.drive_state(corner).map_err(&ipc)?, &format!("drive/{corner}/state")).map_err(&ipc)?;
        f.status.set_state(ProcessState::Ready).map_err(&ipc)?;
        drop(ipc);
        Ok(DriveLoop { setup, corner, f, tx, _node: bus })
    }

    /// Waits for Start, answers every plant sample up to the last step.
    /// `make` builds the drive from the first plant sample it sees (a
    /// restarted drive starts bumpless from the measured link angle).
    pub fn run<D: DriveModel>(mut self, make: impl FnOnce(&PlantSample) -> Result<D, String>) -> Result<Outcome, ProcessError> {
        let r = self.run_inner(make);
        let ipc = self.setup.ipc();
        let o = finish(&mut self.f.status, r, ipc)?;
        if o == Outcome::Finished {
            linger(&self.setup, &mut self.f.control, &self.f.wake_wait)?;
        }
        Ok(o)
    }

    fn run_inner<D: DriveModel>(&mut self, make: impl FnOnce(&PlantSample) -> Result<D, String>) -> Result<Outcome, ProcessError> {
        let who = self.setup.who;
        let c = self.corner as usize;
        let plant_rx = &self.f.plant_rx;
        if let Some(o) = wait_start(&self.setup, &mut self.f.control, &self.f.wake_wait, self.f.slice, || plant_rx.has_samples())? {
            return Ok(o);
        }
        self.f.status.set_state(ProcessState::Running).map_err(self.setup.ipc())?;
        self.f.last_plant = Instant::now();
        let mut line = ReferenceLine::new(self.setup.preset.sim.supervisor_delay_steps);
        let d = line.delay();
        let mut make = Some(make);
        let mut model: Option<D> = None;
        loop {
            if let Some(plant) = self.f.take(&self.setup, Some(&mut line))? {
                let k = plant.header.step;
                if model.is_none() {
                    let mk = make.take().expect("made once");
                    model = Some(mk(&plant).map_err(|message| ProcessError::Model { who, message })?);
                }
                let reference = if d == 0 {
                    self.wait_reference(&mut line, k, self.setup.deadline())?
                } else {
                    let valid = plant.reference_valid != 0;
                    match (line.reference_for(k, c, valid), line.source_step(k)) {
                        (Some(r), _) => Some(r),
                        // The plant has the reference of step j (it says so),
                        // this drive not yet. It was published before the
                        // plant sample, so it is on its way: wait for it, up
                        // to the deadline. Half the deadline: the plant waits
                        // the whole of it for this drive's answer.
                        (None, Some(j)) if valid => self.wait_reference(&mut line, j, self.setup.deadline() / 2)?,
                        (None, _) => {
                            self.f.status.status.lost_reference_samples += 1;
                            None
                        }
                    }
                };
                let model = model.as_mut().expect("made above");
                let mut out = model.step(&plant, reference).map_err(|message| ProcessError::Model { who, message })?;
                finish_drive_sample(&mut out, &plant, c, self.setup.incarnation, reference);
                self.tx.send(&out).map_err(self.setup.ipc())?;
                self.f.answered(&self.setup, &plant)?;
                if k >= self.setup.steps {
                    return Ok(Outcome::Finished);
                }
                continue;
            }
            if let Some(o) = self.f.wait(&self.setup)? {
                return Ok(o);
            }
        }
    }

    /// The reference computed from step k: with delay 0 it comes within the
    /// step; with a delay, when the plant has it and this drive not yet.
    /// Waits up to `deadline` (the supervisor notifies `plant/wake` too).
    fn wait_reference(&mut self, line: &mut ReferenceLine, k: u64, deadline: Duration) -> Result<Option<f64>, ProcessError> {
        let c = self.corner as usize;
        let t0 = Instant::now();
        let ipc = self.setup.ipc();
        loop {
            self.f.ref_rx.drain(|r| line.push(r)).map_err(&ipc)?;
            if let Some(r) = line.get(k) {
                return Ok(Some(r.reference_rad[c]));
            }
            let waited = t0.elapsed();
            if waited >= deadline {
                self.f.status.status.lost_reference_samples += 1;
                return Ok(None);
            }
            // Short waits first: across the tunnel the reference's
            // notification may have come before it (RECHECK_WINDOW).
            self.f.wake_wait.wait((deadline - waited).min(recheck_slice(self.f.slice, Some(t0)))).map_err(&ipc)?;
        }
    }
}

/// The supervisor process's ports.
pub struct SupervisorLoop {
    setup: Setup,
    f: Follower,
    tx: Tx<ReferenceSample>,
    wake: Option<Wake>,
    _node: Bus,
}

impl SupervisorLoop {
    /// Opens the supervisor's services and reports Ready.
    pub fn open(setup: Setup) -> Result<SupervisorLoop, ProcessError> {
        let (mut f, bus) = Follower::open(&setup, "supervisor", SenderId::Supervisor)?;
        let ipc = setup.ipc();
        let tx = bus.publisher(&bus.reference().map_err(&ipc)?, "supervisor/reference").map_err(&ipc)?;
        // With no delay the drives wait for the reference within the step.
        let wake = if setup.preset.sim.supervisor_delay_steps == 0 {
            Some(bus.notifier(&bus.wake().map_err(&ipc)?, "plant/wake").map_err(&ipc)?)
        } else {
            None
        };
        f.status.set_state(ProcessState::Ready).map_err(&ipc)?;
        drop(ipc);
        Ok(SupervisorLoop { setup, f, tx, wake, _node: bus })
    }

    pub fn run<S: SupervisorModel>(mut self, model: S) -> Result<Outcome, ProcessError> {
        let r = self.run_inner(model);
        let ipc = self.setup.ipc();
        let o = finish(&mut self.f.status, r, ipc)?;
        if o == Outcome::Finished {
            linger(&self.setup, &mut self.f.control, &self.f.wake_wait)?;
        }
        Ok(o)
    }

    fn run_inner<S: SupervisorModel>(&mut self, mut model: S) -> Result<Outcome, ProcessError> {
        let plant_rx = &self.f.plant_rx;
        if let Some(o) = wait_start(&self.setup, &mut self.f.control, &self.f.wake_wait, self.f.slice, || plant_rx.has_samples())? {
            return Ok(o);
        }
        self.f.status.set_state(ProcessState::Running).map_err(self.setup.ipc())?;
        self.f.last_plant = Instant::now();
        loop {
            if let Some(plant) = self.f.take(&self.setup, None)? {
                let mut out = model.step(&plant);
                finish_reference_sample(&mut out, &plant, self.setup.incarnation);
                self.tx.send(&out).map_err(self.setup.ipc())?;
                if let Some(w) = &self.wake {
                    w.notify(event_id::SAMPLE).map_err(self.setup.ipc())?;
                }
                self.f.answered(&self.setup, &plant)?;
                if plant.header.step >= self.setup.steps {
                    return Ok(Outcome::Finished);
                }
                continue;
            }
            if let Some(o) = self.f.wait(&self.setup)? {
                return Ok(o);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_real_time_follower_never_sleeps_past_one_period() {
        let ms = Duration::from_millis;
        assert_eq!(follower_slice(Mode::Realtime, ms(1)), ms(1));
        assert_eq!(follower_slice(Mode::Realtime, Duration::from_micros(250)), Duration::from_micros(250));
        // A slow rate is still bounded by the stop-request slice.
        assert_eq!(follower_slice(Mode::Realtime, ms(200)), SLICE);
        assert_eq!(follower_slice(Mode::Lockstep, ms(1)), SLICE);
    }

    fn queue(steps: std::ops::Range<u64>) -> VecDeque<PlantSample> {
        steps
            .map(|k| {
                let mut s = PlantSample::default();
                s.header.step = k;
                s
            })
            .collect()
    }

    #[test]
    fn a_follower_that_woke_late_answers_every_missed_sample_in_order() {
        let mut q = queue(10..18);
        for k in 10..18 {
            let (next, skipped) = next_to_answer(&mut q, false);
            assert_eq!((next.map(|s| s.header.step), skipped), (Some(k), 0));
        }
        assert_eq!(next_to_answer(&mut q, false).0.map(|s| s.header.step), None);
    }

    #[test]
    fn a_joining_follower_starts_from_the_newest_sample() {
        let mut q = queue(0..5);
        let (next, skipped) = next_to_answer(&mut q, true);
        assert_eq!((next.map(|s| s.header.step), skipped, q.len()), (Some(4), 4, 0));
    }

    #[test]
    fn a_follower_far_behind_keeps_the_newest_buffer_full() {
        let n = ACTOR_BUFFER as u64 + 7;
        let mut q = queue(0..n);
        let (next, skipped) = next_to_answer(&mut q, false);
        assert_eq!((next.map(|s| s.header.step), skipped), (Some(7), 7));
        assert_eq!(q.len(), ACTOR_BUFFER - 1);
    }
}
