//! Readiness, status and commands: the processes' side (status reporter,
//! control receiver) and the orchestrator's side ([`RunControl`]).

use crate::bus::{event_id, Bus, HelloTx, IpcError, Rx, Tx, WaitFor, Wake, MAX_BUFFER};
use crate::run::RunId;
use savgs_ipc_types::{Command, ControlSample, ErrorCode, Header, HelloSample, ProcessState, SenderId, StatusSample};
use std::collections::BTreeMap;
use std::time::{Duration, Instant};

/// How long a failing process keeps its status port open after reporting.
pub const FAIL_LINGER: Duration = Duration::from_millis(500);

/// A process's status on the run's status service.
pub struct StatusReporter {
    tx: Tx<StatusSample>,
    wake: Wake,
    /// This process's hello, published once before the status port opens.
    _hello: HelloTx,
    /// The status being kept; the loops update its counters in place.
    pub status: StatusSample,
}

impl StatusReporter {
    pub fn open(bus: &Bus, sender: SenderId, incarnation: u32) -> Result<StatusReporter, IpcError> {
        let hello = bus.hello_publisher()?;
        hello.send(&HelloSample::new(sender, incarnation))?;
        let tx = bus.publisher(&bus.status()?, "status")?;
        let wake = bus.notifier(&bus.status_event()?, "status")?;
        let status = StatusSample { header: Header::new(sender, incarnation, 0, 0.0), last_step: u64::MAX, ..StatusSample::default() };
        Ok(StatusReporter { tx, wake, _hello: hello, status })
    }

    /// Publishes the current status and signals the orchestrator.
    pub fn publish(&mut self) -> Result<(), IpcError> {
        self.tx.send(&self.status)?;
        self.wake.notify(event_id::STATUS)
    }

    pub fn set_state(&mut self, state: ProcessState) -> Result<(), IpcError> {
        self.status.state = state as u32;
        self.publish()
    }

    /// Reports Failed with `code`; errors while reporting are ignored (the
    /// process is failing already, and its exit code says so). The process
    /// is about to exit, and a subscriber cannot read a sample whose
    /// publisher is gone: the port stays open [`FAIL_LINGER`] so that the
    /// orchestrator (woken by the status event) takes it first.
    pub fn fail(&mut self, code: ErrorCode) {
        self.status.state = ProcessState::Failed as u32;
        self.status.error_code = code as u32;
        if self.publish().is_ok() {
            std::thread::sleep(FAIL_LINGER);
        }
    }

    /// Records step `k` as completed.
    pub fn completed(&mut self, k: u64, sim_time_s: f64) {
        self.status.last_step = k;
        self.status.steps_done += 1;
        self.status.header.step = k;
        self.status.header.sim_time_s = sim_time_s;
    }
}

/// The commands a process has received so far.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Commands {
    pub started: bool,
    pub stopped: bool,
    /// Per corner (FL FR RL RR), the highest drive incarnation reported
    /// dead by [`Command::SourceLost`]; 0 for none.
    pub lost_drive: [u32; 4],
    /// The highest supervisor incarnation reported dead; 0 for none.
    pub lost_supervisor: u32,
}

/// The control subscriber of a process.
pub struct ControlRx {
    rx: Rx<ControlSample>,
    seen: Commands,
}

impl ControlRx {
    pub fn open(bus: &Bus) -> Result<ControlRx, IpcError> {
        Ok(ControlRx { rx: bus.subscriber(&bus.control()?, 16, "control")?, seen: Commands::default() })
    }

    /// What the last [`ControlRx::poll`] left: every command seen so far.
    pub fn seen(&self) -> Commands {
        self.seen
    }

    /// Takes every pending command (no allocation).
    pub fn poll(&mut self) -> Result<Commands, IpcError> {
        let seen = &mut self.seen;
        self.rx.drain(|c| match Command::from_u32(c.command) {
            Some(Command::Start) => seen.started = true,
            Some(Command::Stop) => seen.stopped = true,
            Some(Command::SourceLost) => match SenderId::from_u32(c.source) {
                Some(SenderId::Supervisor) => seen.lost_supervisor = seen.lost_supervisor.max(c.source_incarnation),
                Some(s) => {
                    if let Some(corner) = s.corner_index() {
                        let l = &mut seen.lost_drive[corner];
                        *l = (*l).max(c.source_incarnation);
                    }
                }
                None => {}
            },
            None => {}
        })?;
        Ok(self.seen)
    }
}

/// Why the orchestrator's wait failed.
#[derive(Debug, thiserror::Error)]
pub enum RunControlError {
    /// An iceoryx2 operation failed.
    #[error(transparent)]
    Ipc(#[from] IpcError),
    /// Not every expected process reported ready in time.
    #[error("not ready after {timeout:?}: {missing}")]
    NotReady { timeout: Duration, missing: String },
    /// A process reported Failed.
    #[error("{who} failed (error code {code:?}, last step {last_step})")]
    Failed { who: &'static str, code: Option<ErrorCode>, last_step: u64 },
    /// Not every expected process reported Finished in time.
    #[error("not finished after {timeout:?}: {missing}")]
    NotFinished { timeout: Duration, missing: String },
    /// A process's hello does not match this build's protocol.
    #[error("{who} (pid {pid}) refused: it speaks {}", differences.join(", "))]
    Refused { who: &'static str, pid: u32, differences: Vec<String> },
}

/// The orchestrator's handle on a run: publishes Start/Stop, collects every
/// process's latest status. Open it before spawning the processes so that no
/// status is missed.
pub struct RunControl {
    bus: Bus,
    control: Tx<ControlSample>,
    status_rx: Rx<StatusSample>,
    status_wait: WaitFor,
    wake: Wake,
    inbox: Wake,
    latest: BTreeMap<u32, StatusSample>,
    hello_tx: HelloTx,
    hello_rx: Rx<HelloSample>,
    /// Every process's latest hello (highest incarnation), by sender.
    hellos: BTreeMap<u32, HelloSample>,
    auto_stop: bool,
    stop_sent: bool,
}

fn sender_name(id: u32) -> &'static str {
    SenderId::from_u32(id).map(|s| s.name()).unwrap_or("unknown sender")
}

impl RunControl {
    pub fn open(run: &RunId) -> Result<RunControl, IpcError> {
        let bus = Bus::open(run, "orchestrator")?;
        let hello_tx = bus.hello_publisher()?;
        hello_tx.send(&HelloSample::new(SenderId::Orchestrator, 1))?;
        let hello_rx = bus.subscriber(&bus.hello()?, MAX_BUFFER, "hello")?;
        let control = bus.publisher(&bus.control()?, "control")?;
        let status_rx = bus.subscriber(&bus.status()?, MAX_BUFFER, "status")?;
        let status_wait = bus.listener(&bus.status_event()?, "status")?;
        let wake = bus.notifier(&bus.wake()?, "plant/wake")?;
        let inbox = bus.notifier(&bus.inbox()?, "plant/inbox")?;
        Ok(RunControl {
            bus,
            control,
            status_rx,
            status_wait,
            wake,
            inbox,
            latest: BTreeMap::new(),
            hello_tx,
            hello_rx,
            hellos: BTreeMap::new(),
            auto_stop: true,
            stop_sent: false,
        })
    }

    pub fn bus(&self) -> &Bus {
        &self.bus
    }

    fn send(&self, command: Command) -> Result<(), IpcError> {
        self.send_sample(command, 0, 0)
    }

    fn send_sample(&self, command: Command, source: u32, source_incarnation: u32) -> Result<(), IpcError> {
        let s =
            ControlSample { header: Header::new(SenderId::Orchestrator, 1, 0, 0.0), command: command as u32, source, source_incarnation, _pad: 0 };
        self.control.send(&s)?;
        self.wake.notify(event_id::CONTROL)?;
        self.inbox.notify(event_id::CONTROL)
    }

    /// Tells the plant that process `who` of `incarnation` has died (a drive
    /// or the supervisor), so that it takes the corner or the references as
    /// lost now rather than at the deadline: a dead actuator unit makes no
    /// torque. The plant accepts the next incarnation as usual.
    pub fn source_lost(&self, who: SenderId, incarnation: u32) -> Result<(), IpcError> {
        self.send_sample(Command::SourceLost, who as u32, incarnation)
    }

    /// Tells every process to begin stepping.
    pub fn start(&self) -> Result<(), IpcError> {
        self.send(Command::Start)
    }

    /// Tells every process to stop; each reports Finished and exits 0.
    /// A process that has finished its steps keeps its ports open until
    /// Stop (so that the logger can read its last samples), see
    /// [`RunControl::set_auto_stop`].
    pub fn stop(&mut self) -> Result<(), IpcError> {
        self.stop_sent = true;
        self.send(Command::Stop)
    }

    /// On by default: [`RunControl::poll`] sends Stop once the run is over,
    /// i.e. the plant has Finished, the logger (if one reported) has Finished
    /// or Failed, and every drive and the supervisor has Finished or Failed
    /// or was declared lost by the plant. Turn it off to send Stop yourself.
    pub fn set_auto_stop(&mut self, on: bool) {
        self.auto_stop = on;
    }

    /// Whether the run is over in the sense of [`RunControl::set_auto_stop`].
    pub fn run_over(&self) -> bool {
        let done = |s: &StatusSample| s.state == ProcessState::Finished as u32 || s.state == ProcessState::Failed as u32;
        let Some(plant) = self.latest(SenderId::Plant) else { return false };
        if plant.state != ProcessState::Finished as u32 {
            return false;
        }
        self.latest.values().all(|s| match SenderId::from_u32(s.header.sender) {
            Some(SenderId::Plant) | Some(SenderId::Orchestrator) | None => true,
            Some(SenderId::Supervisor) => done(s) || plant.lost_reference_samples > 0,
            Some(id) => match id.corner_index() {
                Some(c) => done(s) || plant.lost_drive_samples[c] > 0,
                None => done(s),
            },
        })
    }

    /// Takes the statuses that arrived; returns how many. Also delivers the
    /// control history (the last Start) to processes started since.
    pub fn poll(&mut self) -> Result<usize, IpcError> {
        self.control.update_connections()?;
        self.hello_tx.update_connections()?;
        let hellos = &mut self.hellos;
        self.hello_rx.drain(|h| {
            if hellos.get(&h.sender).is_none_or(|old| h.incarnation >= old.incarnation) {
                hellos.insert(h.sender, h);
            }
        })?;
        let latest = &mut self.latest;
        let n = self.status_rx.drain(|s| {
            let keep = latest.get(&s.header.sender).is_none_or(|old| s.header.incarnation >= old.header.incarnation);
            if keep {
                latest.insert(s.header.sender, s);
            }
        })?;
        if self.auto_stop && !self.stop_sent && self.run_over() {
            self.stop()?;
        }
        Ok(n)
    }

    /// Waits up to `timeout` for a status to arrive, then takes them all.
    pub fn wait(&mut self, timeout: Duration) -> Result<usize, IpcError> {
        let n = self.poll()?;
        if n > 0 {
            return Ok(n);
        }
        self.status_wait.wait(timeout)?;
        self.poll()
    }

    /// The latest status of `who` (highest incarnation).
    pub fn latest(&self, who: SenderId) -> Option<&StatusSample> {
        self.latest.get(&(who as u32))
    }

    /// Every process's latest status.
    pub fn statuses(&self) -> impl Iterator<Item = &StatusSample> {
        self.latest.values()
    }

    /// The latest hello of `who` (highest incarnation).
    pub fn hello(&self, who: SenderId) -> Option<&HelloSample> {
        self.hellos.get(&(who as u32))
    }

    /// The first of `expected` whose hello differs from this build's
    /// protocol (version or a sample's size), naming both values.
    pub fn refused(&self, expected: &[SenderId]) -> Option<RunControlError> {
        let ours = HelloSample::new(SenderId::Orchestrator, 1);
        expected.iter().find_map(|w| {
            let h = self.hello(*w)?;
            let differences = h.mismatches(&ours);
            (!differences.is_empty()).then(|| RunControlError::Refused { who: w.name(), pid: h.pid, differences })
        })
    }

    fn failed(&self, expected: &[SenderId]) -> Option<RunControlError> {
        expected.iter().find_map(|w| {
            self.latest(*w).filter(|s| s.state == ProcessState::Failed as u32).map(|s| RunControlError::Failed {
                who: w.name(),
                code: ErrorCode::from_u32(s.error_code),
                last_step: s.last_step,
            })
        })
    }

    fn wait_for(
        &mut self,
        expected: &[SenderId],
        timeout: Duration,
        done: impl Fn(&StatusSample) -> bool,
    ) -> Result<Result<(), String>, RunControlError> {
        let t0 = Instant::now();
        loop {
            self.poll()?;
            if let Some(e) = self.refused(expected).or_else(|| self.failed(expected)) {
                return Err(e);
            }
            let missing: Vec<&str> = expected.iter().filter(|w| !self.latest(**w).is_some_and(&done)).map(|w| w.name()).collect();
            if missing.is_empty() {
                return Ok(Ok(()));
            }
            let elapsed = t0.elapsed();
            if elapsed >= timeout {
                return Ok(Err(missing.join(", ")));
            }
            self.status_wait.wait((timeout - elapsed).min(Duration::from_millis(50)))?;
        }
    }

    /// Waits until every process in `expected` has reported Ready (or a later
    /// state). Fails at once if one reports Failed.
    pub fn wait_ready(&mut self, expected: &[SenderId], timeout: Duration) -> Result<(), RunControlError> {
        self.wait_for(expected, timeout, |s| s.state != 0)?.map_err(|missing| RunControlError::NotReady { timeout, missing })
    }

    /// Waits until every process in `expected` has reported Finished.
    pub fn wait_finished(&mut self, expected: &[SenderId], timeout: Duration) -> Result<(), RunControlError> {
        self.wait_for(expected, timeout, |s| s.state == ProcessState::Finished as u32)?
            .map_err(|missing| RunControlError::NotFinished { timeout, missing })
    }
}

/// A status line for reports: `drive RL: finished, last step 999, lost 0`.
pub fn describe(s: &StatusSample) -> String {
    let state = ProcessState::name_of(s.state);
    format!(
        "{}: {state}, last step {}, steps {}, lost drive samples {:?}, lost references {}, deadline misses {}, stale {}, stall re-checks {}, unnotified {}",
        sender_name(s.header.sender),
        s.last_step as i64,
        s.steps_done,
        s.lost_drive_samples,
        s.lost_reference_samples,
        s.deadline_misses,
        s.stale_samples,
        s.stall_rechecks,
        s.unnotified_samples
    )
}
