//! The process loops: the plant (time master, lock-step or real-time), a
//! drive, the supervisor. Generic over the actor models, so the real
//! libraries and the benchmark null models run the same exchange.
//!
//! Each loop is the iceoryx2 adapter around the exchange core
//! (savgs-exchange, sans I/O): it receives samples, statuses and the
//! orchestrator's news, feeds them to the core with the clock's time, and
//! acts on what the core decides (publish, lose a source, hold, give up on
//! the logger). The rules below are the core's; waking, spinning, the
//! re-check window and pacing are this module's.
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
//! samples of step k that are in (after a period cut short by a late
//! publication or wake-up, those that come within the grace the core's
//! `late_answer_grace` gives back); a missing drive sample holds the previous
//! torque and counts a deadline miss; a drive that misses for
//! `realtime_watchdog_ms` (sim.toml), counted in periods the plant ran, is
//! lost (Unpowered) as in lock-step, and a supervisor that misses as long
//! is lost too (the drives ramp to rotation 0).

use crate::bus::{event_id, Bus, IpcError, Rx, Tx, WaitFor, Wake, ACTOR_BUFFER, MAX_BUFFER};
use crate::control::{ControlRx, StatusReporter};
use crate::process::{stop_requested, Mode, ProcessError, Setup, StopReason};
use crate::protocol::{finish_drive_sample, finish_plant_sample, finish_reference_sample, DriveModel, PlantModel, ReferenceLine, SupervisorModel};
use crate::rt::{sleep_until, MonoNs};
use savgs_config::Corner;
use savgs_exchange::{
    drive_reference, late_answer_grace, AnswerWait, FollowerQueue, Gate, Gone, Hold, Nanos, PlantExchange, PlantRules, Received, ReferenceChoice,
    SimFault, Timing, REFERENCE_RING, SUPERVISOR,
};
use savgs_ipc_types::{DriveSample, PlantSample, ProcessState, ReferenceSample, SenderId, StatusSample};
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

/// The orchestrator's news of dead processes (its last [`ControlRx::poll`]),
/// in the exchange core's terms.
fn gone(control: &ControlRx) -> Gone {
    let seen = control.seen();
    Gone { drives: seen.lost_drive, supervisor: seen.lost_supervisor }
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

/// The plant process's ports, around the exchange core
/// ([`savgs_exchange::PlantExchange`]): this loop receives, feeds the core
/// and acts on what it decides.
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
    /// The status service: the logger's progress (for lock-step
    /// back-pressure) and which incarnations are ready (for a rejoin).
    status_rx: Rx<StatusSample>,
}

/// The plant's back-pressure window fits the logger's subscriber buffers.
pub use savgs_exchange::LOG_WINDOW;
const _: () = assert!(LOG_WINDOW as usize <= MAX_BUFFER);
/// How often the plant, held at [`LOG_WINDOW`], looks at the logger's
/// progress (the logger drains every 2 ms).
const LOGGER_POLL: Duration = Duration::from_millis(1);

/// The monotonic clock's reading, in the exchange core's terms.
fn now_ns() -> Nanos {
    MonoNs::now().0
}

fn ns(d: Duration) -> Nanos {
    d.as_nanos().min(u64::MAX as u128) as u64
}

impl PlantLoop {
    /// Opens the plant's services and reports Ready.
    pub fn open(setup: Setup) -> Result<PlantLoop, ProcessError> {
        let ipc = setup.ipc();
        let bus = Bus::open_incarnation(&setup.run, "plant", setup.incarnation).map_err(&ipc)?;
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
        let status_rx = bus.subscriber(&bus.status().map_err(&ipc)?, MAX_BUFFER, "status").map_err(&ipc)?;
        status.set_state(ProcessState::Ready).map_err(&ipc)?;
        drop(ipc);
        Ok(PlantLoop { setup, bus, tx, wake, inbox, drives, refs, status, control, status_rx })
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

    /// The rules of this run's exchange.
    fn rules(&self) -> PlantRules {
        let s = &self.setup;
        let timing = match s.mode {
            Mode::Lockstep => Timing::Lockstep { deadline: ns(s.deadline()), first_answer: ns(s.startup_timeout()) },
            // The watchdog, in periods the plant ran.
            Mode::Realtime => Timing::Realtime { watchdog_periods: (s.preset.sim.realtime_watchdog_s / s.dt_s - 1e-9).ceil().max(1.0) as u64 },
        };
        PlantRules { case: s.case, delay_steps: s.preset.sim.supervisor_delay_steps as u64, timing, faults: s.sim_faults.clone() }
    }

    fn run_inner<M: PlantModel>(&mut self, mut model: M) -> Result<Outcome, ProcessError> {
        let who = self.setup.who;
        if let Some(o) = wait_start(&self.setup, &mut self.control, &self.inbox, SLICE, || Ok(false))? {
            return Ok(o);
        }
        self.status.set_state(ProcessState::Running).map_err(self.setup.ipc())?;
        let mut x = PlantExchange::new(self.rules());
        // The faults' schedule, once: the holds are looked up every step.
        let faults = x.rules().faults.clone();
        let mut sample = model.initial();
        if sample.header.step != 0 {
            return Err(ProcessError::Model { who, message: format!("initial state has step {}, not 0", sample.header.step) });
        }
        let period = self.setup.period();
        let realtime = self.setup.mode == Mode::Realtime;
        let mut t_next = MonoNs::now();
        let mut wake_late_ns = 0u64;
        for k in 0..=self.setup.steps {
            x.begin(k);
            // Faults in simulated time: held here, before step k is
            // published, in wall-clock time only.
            if let Some(o) = self.holds(&mut x, &faults)? {
                return Ok(o);
            }
            let p = x.publish();
            finish_plant_sample(&mut sample, self.setup.incarnation, &p.links, &p.drive_incarnation, p.reference_valid);
            sample.wake_late_ns = wake_late_ns;
            if realtime {
                sleep_until(t_next, || stop_requested().is_some());
            } else if let Some(o) = self.wait_logger(&mut x)? {
                return Ok(o);
            }
            self.tx.send(&sample).map_err(self.setup.ipc())?;
            self.wake.notify(event_id::SAMPLE).map_err(self.setup.ipc())?;
            let t_pub = Instant::now();
            if realtime {
                let published_late = MonoNs::now().0.saturating_sub(t_next.0);
                t_next = t_next + period;
                sleep_until(t_next, || stop_requested().is_some());
                // The next sample is published on this wake-up.
                wake_late_ns = MonoNs::now().0.saturating_sub(t_next.0);
                self.inbox.clear().map_err(self.setup.ipc())?;
                self.collect(&mut x)?;
                let grace = late_answer_grace(published_late, wake_late_ns, ns(period));
                if x.pending() != 0 && grace > 0 {
                    self.wait_late_answers(&mut x, t_next.0.saturating_add(grace))?;
                }
                if x.period_end(&mut self.status.status) {
                    // News for the orchestrator now, not at the next report.
                    self.status.publish().map_err(self.setup.ipc())?;
                }
            } else if let Some(o) = self.wait_answers(&mut x, now_ns())? {
                return Ok(o);
            }
            let waited = t_pub.elapsed().as_nanos() as u64;
            self.status.status.max_wait_ns = self.status.status.max_wait_ns.max(waited);
            let links = x.end();
            self.status.completed(k, sample.header.sim_time_s);
            if k % STATUS_EVERY == 0 {
                self.status.publish().map_err(self.setup.ipc())?;
            }
            if let Some(o) = self.check_news(&mut x)? {
                return Ok(o);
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

    /// Real time: takes the answers of the period that come in until `until`
    /// (the grace of [`late_answer_grace`]), woken by each answer's
    /// notification; never spins.
    fn wait_late_answers(&mut self, x: &mut PlantExchange, until: Nanos) -> Result<(), ProcessError> {
        loop {
            let now = now_ns();
            if x.pending() == 0 || now >= until {
                return Ok(());
            }
            self.inbox.wait(Duration::from_nanos(until - now)).map_err(self.setup.ipc())?;
            self.collect(x)?;
        }
    }

    /// A stop request (Some), or the orchestrator's news of dead processes
    /// fed to the core (a loss is published at once).
    fn check_news(&mut self, x: &mut PlantExchange) -> Result<Option<Outcome>, ProcessError> {
        if let Some(o) = check_stop(self.setup.who, &mut self.control, &self.setup.ipc())? {
            return Ok(Some(o));
        }
        if x.gone(&gone(&self.control), &mut self.status.status) {
            self.status.publish().map_err(self.setup.ipc())?;
        }
        Ok(None)
    }

    /// The holds of the faults in simulated time before the current step
    /// ([`Hold`]). Some on a stop.
    fn holds(&mut self, x: &mut PlantExchange, faults: &[SimFault]) -> Result<Option<Outcome>, ProcessError> {
        for f in faults {
            let held = match x.hold(f) {
                None => None,
                Some(Hold::UntilGone { .. }) => self.hold_until_gone(x, f)?,
                Some(Hold::UntilReady { slot, .. }) => self.hold_until_ready(x, slot)?,
            };
            if held.is_some() {
                return Ok(held);
            }
        }
        Ok(None)
    }

    /// Lock-step back-pressure (see [`LOG_WINDOW`]): returns once the core
    /// lets the step go, or a stop was asked for (Some).
    fn wait_logger(&mut self, x: &mut PlantExchange) -> Result<Option<Outcome>, ProcessError> {
        if !x.logger_may_hold() {
            return Ok(None);
        }
        let t0 = Instant::now();
        loop {
            self.drain_status(x)?;
            match x.logger_gate(ns(t0.elapsed()), &mut self.status.status) {
                Gate::Go => return Ok(None),
                Gate::GaveUp => {
                    self.status.publish().map_err(self.setup.ipc())?;
                    return Ok(None);
                }
                Gate::Wait => {}
            }
            // The logger notifies nobody: its progress is polled.
            self.inbox.wait(self.setup.deadline().saturating_sub(t0.elapsed()).min(LOGGER_POLL)).map_err(self.setup.ipc())?;
            if let Some(o) = check_stop(self.setup.who, &mut self.control, &self.setup.ipc())? {
                return Ok(Some(o));
            }
        }
    }

    /// Feeds the status samples to the core: the logger's progress, and
    /// which incarnations of the drives and the supervisor are ready.
    fn drain_status(&mut self, x: &mut PlantExchange) -> Result<(), ProcessError> {
        self.status_rx.drain(|s| x.status(&s)).map_err(self.setup.ipc())?;
        Ok(())
    }

    /// Before the first step after a fault target's last answer: holds
    /// until the orchestrator reports the target dead (or hung), so that it
    /// answers nothing past its last step. The plant's status (last step
    /// done: the last answer's) is the orchestrator's cue to send the
    /// signal.
    fn hold_until_gone(&mut self, x: &mut PlantExchange, f: &SimFault) -> Result<Option<Outcome>, ProcessError> {
        let t0 = Instant::now();
        self.status.publish().map_err(self.setup.ipc())?;
        loop {
            if let Some(o) = self.check_news(x)? {
                return Ok(Some(o));
            }
            if x.hold(f).is_none() {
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

    /// At a fault's rejoin step: holds until the target's next incarnation
    /// is ready (its ports open, so that it takes this step's sample); the
    /// core then gives its answer to this step startup_timeout_ms instead of
    /// the deadline. One not ready within startup_timeout_ms leaves the
    /// target lost.
    fn hold_until_ready(&mut self, x: &mut PlantExchange, slot: usize) -> Result<Option<Outcome>, ProcessError> {
        let t0 = Instant::now();
        loop {
            self.drain_status(x)?;
            if x.rejoin(slot) {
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

    /// Feeds every sample that is in to the core, which keeps those of the
    /// current step and counts the rest stale.
    fn collect(&mut self, x: &mut PlantExchange) -> Result<(), ProcessError> {
        let ipc = self.setup.ipc();
        let st = &mut self.status.status;
        for (c, rx) in self.drives.iter().enumerate() {
            rx.drain(|s| x.drive_sample(c, &s, st)).map_err(&ipc)?;
        }
        self.refs.drain(|s| x.reference_sample(&s, st)).map_err(&ipc)?;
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
            if m & (1 << SUPERVISOR) != 0 && self.refs.has_samples().map_err(&ipc)? {
                return Ok(true);
            }
            if t0.elapsed() >= SPIN {
                return Ok(false);
            }
            std::thread::yield_now();
        }
    }

    /// Lock-step wait for the answers to the current step, published at
    /// `t_pub`: until none is pending, losing those the core finds overdue
    /// (after one re-check: a stall of the whole VM may have delayed this
    /// process's view, not the source). Returns Some on a stop.
    fn wait_answers(&mut self, x: &mut PlantExchange, t_pub: Nanos) -> Result<Option<Outcome>, ProcessError> {
        let mut clock = AnswerWait::new(t_pub);
        // The last wait was ended by a notification, and since when a
        // notification has brought nothing new (see RECHECK_WINDOW).
        let mut woken = false;
        let mut empty_since: Option<Instant> = None;
        let mut before = u8::MAX;
        loop {
            self.collect(x)?;
            let m = x.pending();
            if m == 0 {
                return Ok(None);
            }
            if m != before {
                empty_since = None;
            } else if woken && empty_since.is_none() {
                empty_since = Some(Instant::now());
            }
            before = m;
            let now = now_ns();
            clock.observe(now);
            let earliest = x.earliest_deadline(&clock).unwrap_or(now);
            if now >= earliest {
                self.collect(x)?;
                if x.pending() != m {
                    self.status.status.stall_rechecks += 1;
                }
                x.lose(x.overdue(&clock, now), &mut self.status.status);
                // A loss is news for the orchestrator now, not at the next
                // period report; a killed process's node is cleaned now.
                self.status.publish().map_err(self.setup.ipc())?;
                self.bus.node().try_cleanup_dead_nodes();
                clock.restart(now_ns());
                continue;
            }
            let asked = recheck_slice(Duration::from_nanos(earliest - now).min(SLICE), empty_since);
            clock.asks(ns(asked));
            if self.spin_for_answers(m)? {
                woken = true;
                clock.asks(0);
                continue;
            }
            woken = self.inbox.wait(asked).map_err(self.setup.ipc())?;
            if let Some(o) = self.check_news(x)? {
                return Ok(Some(o));
            }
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
    /// The exchange core's rule of which plant sample to answer next.
    queue: FollowerQueue,
    last_plant: Instant,
}

impl Follower {
    fn open(setup: &Setup, node: &str, sender: SenderId) -> Result<(Follower, Bus), ProcessError> {
        let ipc = setup.ipc();
        let bus = Bus::open_incarnation(&setup.run, node, setup.incarnation).map_err(&ipc)?;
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
            queue: FollowerQueue::new(setup.incarnation, setup.first_step(), ACTOR_BUFFER),
            last_plant: Instant::now(),
        };
        Ok((f, bus))
    }

    /// The plant sample to answer next ([`FollowerQueue::next_to_answer`]), if any,
    /// and every reference into `line`. A follower that woke late (a stall
    /// of the machine) answers every sample it missed, in order; the plant
    /// holds the torque of a period whose answer came too late.
    fn take(&mut self, setup: &Setup, line: Option<&mut ReferenceLine>) -> Result<Option<PlantSample>, ProcessError> {
        let ipc = setup.ipc();
        let mut early = false;
        let mut arrived = false;
        let queue = &mut self.queue;
        self.plant_rx
            .drain(|s| match queue.receive(&s) {
                Received::Fresh => arrived = true,
                Received::Early => early = true,
                Received::Old => {}
            })
            .map_err(&ipc)?;
        let (next, skipped) = self.queue.next_to_answer();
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
        let last_step = self.queue.last_answered();
        let limit = if last_step.is_none() { setup.startup_timeout() } else { setup.plant_deadline() };
        let waited = self.last_plant.elapsed();
        if waited > limit {
            return Err(ProcessError::PlantLost { who: setup.who, waited, last_step });
        }
        if setup.mode == Mode::Lockstep && last_step.is_some() && self.spin_for_plant(setup)? {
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
        self.queue.answered(plant.header.step);
        self.last_plant = Instant::now();
        self.status.completed(plant.header.step, plant.header.sim_time_s);
        if plant.header.step.is_multiple_of(STATUS_EVERY) {
            self.status.publish().map_err(setup.ipc())?;
        }
        Ok(())
    }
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
                let reference = match drive_reference(&line, k, c, plant.reference_valid != 0) {
                    ReferenceChoice::Use(r) => Some(r),
                    // With no delay the reference of step k comes within the
                    // step. With a delay the plant has the reference of step
                    // j (it says so), this drive not yet; it was published
                    // before the plant sample, so it is on its way: wait for
                    // it, half the deadline (the plant waits the whole of it
                    // for this drive's answer).
                    ReferenceChoice::Await(j) => {
                        let deadline = if d == 0 { self.setup.deadline() } else { self.setup.deadline() / 2 };
                        self.wait_reference(&mut line, j, deadline)?
                    }
                    ReferenceChoice::Lost => {
                        self.f.status.status.lost_reference_samples += 1;
                        None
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
}
