//! `savgs-logger`: records a run's sample streams to `<out>/<stream>/*.parquet`
//! and `<out>/manifest.json` (see the savgs-logger library's documentation).
//!
//! Two threads, so that writing never holds up the control loop: this one
//! drains the iceoryx2 subscribers into a bounded crossbeam channel (never
//! blocking: a full channel drops the sample and the loss becomes a gap
//! with its reason), and a writer thread encodes Parquet. The subscribers
//! buffer `MAX_BUFFER` samples each (1 s at 1 kHz), the channel a further
//! `CHANNEL_CAPACITY` samples (about 2.7 s of all six streams).
//!
//! The logger reports Ready once its subscribers are open, and finishes
//! (closing every segment and writing the manifest) on the Stop command, on
//! SIGINT/SIGTERM, when its parent dies, or by itself once every expected
//! stream has delivered step `expected_steps - 1`, or a grace period
//! (twice the lock-step deadline + 1 s) after the plant delivered it: a
//! drive or supervisor that is dead at the end then leaves a gap at the end
//! of its stream instead of a logger that never exits.

use std::fmt::Debug;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::thread;
use std::time::{Duration, Instant};

use clap::Parser;
use crossbeam::channel::{self, Receiver, Sender};
use iceoryx2::prelude::ZeroCopySend;
use savgs_config::sim::Sim;
use savgs_config::{Corner, Suspension};
use savgs_ipc_types::{Columns, DriveSample, ErrorCode, PlantSample, ProcessState, ReferenceSample, SenderId};
use savgs_logger::{Log, LogConfig, Manifest, StreamId, WriteError, STREAM_DRIVES, STREAM_PLANT, STREAM_SUPERVISOR};
use savgs_shell::bus::{Bus, IpcError, Rx, MAX_BUFFER};
use savgs_shell::control::{ControlRx, StatusReporter};
use savgs_shell::process::{exit_code, install_stop_handler, stop_requested, CaseArg, ProcessError, StopReason};
use savgs_shell::RunId;

const WHO: &str = "logger";
/// Messages the writer may lag behind the subscribers.
const CHANNEL_CAPACITY: usize = 16 * 1024;
/// Pause between two drains. The logger is throughput, not latency: it
/// polls instead of listening to the plant's wake-ups, so that no step
/// notifies it (one wake-up fewer per step for the plant to send), and it
/// notifies nobody (the lock-step plant polls its progress while holding at
/// the back-pressure window). Its subscribers buffer `MAX_BUFFER` samples,
/// 500 times the pause at 1 kHz; a pause also bounds how late a stop is seen.
const BATCH_PAUSE: Duration = Duration::from_millis(2);
/// Write errors printed in full; later ones are only counted.
const ERRORS_PRINTED: u64 = 20;

/// Stream slots: plant, the four drives, the supervisor's references.
const PLANT: usize = 0;
const SUPERVISOR: usize = 5;
const SLOTS: usize = 6;

#[derive(Debug, Parser)]
#[command(name = "savgs-logger", about = "SAVGS logger process: records every sample stream of a run to Parquet")]
struct Args {
    /// Run id: ASCII letters, digits, '-', '_' (names every service of the run).
    #[arg(long)]
    run_id: String,
    /// Log directory (created; a restarted logger resumes in it).
    #[arg(long)]
    out: PathBuf,
    /// Preset directory; only sim.toml (`log_segment_rows`) is read.
    #[arg(long, default_value = savgs_config::DEFAULT_PRESET_DIR)]
    preset: PathBuf,
    /// passive: only the plant stream is recorded; savgs, savgs-offset: the
    /// plant, the four drives and the supervisor.
    #[arg(long, value_enum, default_value = "savgs")]
    case: CaseArg,
    /// Samples each stream should hold: steps 0..N-1 (N is the plant's last
    /// step plus 1). Without it, a stream is expected to cover only its first
    /// to its last recorded step, and the logger finishes only when told to.
    #[arg(long)]
    expected_steps: Option<u64>,
    /// Incarnation (1 for the first start, +1 per restart by the orchestrator).
    #[arg(long, default_value_t = 1)]
    incarnation: u32,
    /// Real-time conditioning (the orchestrator puts the logger lowest of the run).
    #[command(flatten)]
    rt: savgs_shell::rt::RtArgs,
}

/// Why the logger stopped with an error; each message starts with `logger:`.
#[derive(Debug, thiserror::Error)]
enum LoggerError {
    /// Bad arguments, or the preset's sim.toml could not be used.
    #[error("logger: {0}")]
    Setup(String),
    /// Stop handler, parent death: the shell's message names the process.
    #[error(transparent)]
    Process(#[from] ProcessError),
    /// An iceoryx2 node, service or port failed.
    #[error("logger: {0}")]
    Ipc(#[from] IpcError),
    /// The log could not be opened, or finished with an error.
    #[error("logger: {0}")]
    Log(#[from] WriteError),
    /// The writer thread panicked (a bug): the log is incomplete.
    #[error("logger: the writer thread panicked; segments closed so far are intact")]
    WriterPanicked,
}

impl LoggerError {
    fn code(&self) -> ErrorCode {
        match self {
            LoggerError::Setup(_) => ErrorCode::Config,
            LoggerError::Process(e) => e.code(),
            LoggerError::Ipc(_) => ErrorCode::Ipc,
            // ipc-types has no code for a file error; Failed + stderr say it.
            LoggerError::Log(_) | LoggerError::WriterPanicked => ErrorCode::None,
        }
    }
}

/// A sample on its way to the writer. The samples travel by value (no
/// allocation per sample), so every message is as large as a plant sample.
#[allow(clippy::large_enum_variant)]
enum Msg {
    Plant(PlantSample),
    Drive(usize, DriveSample),
    Reference(ReferenceSample),
    /// The reason of the next gap of stream slot `.0`.
    Note(usize, String),
}

fn slot_name(slot: usize) -> &'static str {
    match slot {
        PLANT => STREAM_PLANT,
        SUPERVISOR => STREAM_SUPERVISOR,
        c => STREAM_DRIVES[c - 1],
    }
}

/// The subscriber side: hands samples to the channel without ever blocking.
struct Drain {
    tx: Sender<Msg>,
    /// Samples dropped on a full channel and not yet reported to the writer.
    dropped: [u64; SLOTS],
    /// Last step received per slot.
    last_step: [Option<u64>; SLOTS],
}

impl Drain {
    fn send(&mut self, slot: usize, step: u64, msg: Msg) {
        self.last_step[slot] = Some(step);
        if self.dropped[slot] > 0 {
            let note = Msg::Note(slot, format!("logger backlog: {} samples dropped before the writer (channel full)", self.dropped[slot]));
            if self.tx.try_send(note).is_err() {
                self.dropped[slot] += 1;
                return;
            }
            self.dropped[slot] = 0;
        }
        if self.tx.try_send(msg).is_err() {
            self.dropped[slot] += 1;
        }
    }

    /// A drain that took a whole buffer may have followed an overflow, in
    /// which iceoryx2 overwrote the oldest samples.
    fn check_overflow(&mut self, slot: usize, drained: usize) {
        if drained >= MAX_BUFFER {
            let note = format!("subscriber buffer full ({MAX_BUFFER} samples): the oldest may have been overwritten");
            let _ = self.tx.try_send(Msg::Note(slot, note));
        }
    }
}

/// The logger's ports.
struct Ports {
    plant: Rx<PlantSample>,
    drives: Vec<(usize, Rx<DriveSample>)>,
    reference: Option<Rx<ReferenceSample>>,
    control: ControlRx,
    status: StatusReporter,
    receive_errors: [u64; SLOTS],
    /// 1 + the last plant step the writer thread has written (0: none yet).
    written: Arc<AtomicU64>,
    /// `written` as last reported on the status service.
    reported: u64,
}

impl Ports {
    fn open(bus: &Bus, case: Suspension, incarnation: u32, written: Arc<AtomicU64>) -> Result<Ports, IpcError> {
        let plant = bus.subscriber(&bus.plant_state()?, MAX_BUFFER, "plant/state")?;
        let mut drives = Vec::new();
        let mut reference = None;
        if case.is_active() {
            for c in Corner::ALL {
                let what = format!("drive/{}/state", c.name());
                drives.push((1 + c as usize, bus.subscriber(&bus.drive_state(c)?, MAX_BUFFER, &what)?));
            }
            reference = Some(bus.subscriber(&bus.reference()?, MAX_BUFFER, "supervisor/reference")?);
        }
        let control = ControlRx::open(bus)?;
        let status = StatusReporter::open(bus, SenderId::Logger, incarnation)?;
        Ok(Ports { plant, drives, reference, control, status, receive_errors: [0; SLOTS], written, reported: 0 })
    }

    /// Takes every buffered sample; returns how many.
    fn drain(&mut self, d: &mut Drain) -> Result<usize, IpcError> {
        let status = &mut self.status;
        let errors = &mut self.receive_errors;
        let mut plant_new = false;
        let mut total = drain_one(&self.plant, PLANT, d, &mut errors[PLANT], |d, s: PlantSample| {
            status.completed(s.header.step, s.header.sim_time_s);
            plant_new = true;
            d.send(PLANT, s.header.step, Msg::Plant(s));
        });
        for (slot, rx) in &self.drives {
            let slot = *slot;
            total += drain_one(rx, slot, d, &mut errors[slot], |d, s: DriveSample| d.send(slot, s.header.step, Msg::Drive(slot, s)));
        }
        if let Some(rx) = &self.reference {
            total +=
                drain_one(rx, SUPERVISOR, d, &mut errors[SUPERVISOR], |d, s: ReferenceSample| d.send(SUPERVISOR, s.header.step, Msg::Reference(s)));
        }
        // The logger's progress is the last plant step its writer has
        // written (the writer, not the draining, is what can fall behind
        // when the cores are busy); the lock-step plant keeps within a
        // window of it. Reported whenever it moves or new samples came.
        let written = self.written.load(Ordering::Acquire);
        if plant_new || written != self.reported {
            self.status.status.last_step = written.checked_sub(1).unwrap_or(u64::MAX);
            self.status.publish()?;
            self.reported = written;
        }
        Ok(total)
    }
}

/// Drains one subscriber. A receive error (iceoryx2 could not connect to a
/// publisher, e.g. a restarted drive's new one) ends this stream's drain for
/// this round only: the logger goes on recording, and the samples it could
/// not take show as a gap whose reason is the error.
fn drain_one<T: Debug + ZeroCopySend + Copy>(rx: &Rx<T>, slot: usize, d: &mut Drain, errors: &mut u64, mut f: impl FnMut(&mut Drain, T)) -> usize {
    let mut n = 0;
    let r = rx.drain(|s| {
        f(d, s);
        n += 1;
    });
    if let Err(e) = r {
        *errors += 1;
        if *errors <= ERRORS_PRINTED {
            eprintln!("{WHO}: stream `{}`: {e}", slot_name(slot));
        }
        let _ = d.tx.try_send(Msg::Note(slot, format!("receive failed: {e}")));
    }
    d.check_overflow(slot, n);
    n
}

/// Appends `sample` to slot `slot`, naming a sender restart as the reason of
/// the gap it may reveal; samples of an older incarnation are ignored.
fn append<T: Columns>(log: &mut Log, id: Option<StreamId>, incarnation: &mut u32, sample_incarnation: u32, sample: &T) -> Result<(), WriteError> {
    let Some(id) = id else { return Ok(()) };
    if sample_incarnation < *incarnation {
        return Ok(());
    }
    if *incarnation != 0 && sample_incarnation != *incarnation {
        log.note_gap_reason(id, format!("sender restarted (incarnation {} -> {sample_incarnation})", *incarnation))?;
    }
    *incarnation = sample_incarnation;
    log.append_deferred(id, sample).map(|_| ())
}

/// Messages the writer takes after a segment closed before it writes the
/// manifest even though more are waiting.
const MANIFEST_LAG: u32 = 64;

/// The writer thread: every message into the log, then finish it.
fn write_all(mut log: Log, ids: [Option<StreamId>; SLOTS], rx: Receiver<Msg>, written: Arc<AtomicU64>) -> Result<Manifest, WriteError> {
    let mut incarnation = [0u32; SLOTS];
    let mut errors = 0u64;
    let mut since_close = 0u32;
    for msg in rx.iter() {
        let r = match msg {
            Msg::Plant(s) => {
                let r = append(&mut log, ids[PLANT], &mut incarnation[PLANT], s.header.incarnation, &s);
                written.fetch_max(s.header.step + 1, Ordering::Release);
                r
            }
            Msg::Drive(slot, s) => append(&mut log, ids[slot], &mut incarnation[slot], s.header.incarnation, &s),
            Msg::Reference(s) => append(&mut log, ids[SUPERVISOR], &mut incarnation[SUPERVISOR], s.header.incarnation, &s),
            Msg::Note(slot, reason) => match ids[slot] {
                Some(id) => log.note_gap_reason(id, reason),
                None => Ok(()),
            },
        };
        // The streams' segments close at the same step: one manifest once
        // the writer has caught up (or MANIFEST_LAG messages later) records
        // them all, instead of one per stream, each synced to disk.
        let r = r.and_then(|()| {
            if log.manifest_pending() {
                since_close += 1;
                if rx.is_empty() || since_close >= MANIFEST_LAG {
                    since_close = 0;
                    return log.write_pending_manifest();
                }
            }
            Ok(())
        });
        // A failed write gives up its segment; the library records the lost
        // rows as a gap naming the error, and the next samples go on.
        if let Err(e) = r {
            errors += 1;
            if errors <= ERRORS_PRINTED {
                eprintln!("{WHO}: {e}");
            }
        }
    }
    if errors > ERRORS_PRINTED {
        eprintln!("{WHO}: {errors} write errors in all");
    }
    log.finish()
}

fn load_sim(args: &Args) -> Result<Sim, LoggerError> {
    savgs_config::load_file::<Sim>(&args.preset.join("sim.toml")).map_err(|e| LoggerError::Setup(e.to_string()))
}

/// Why the recording loop ended.
enum End {
    Stopped,
    Complete,
    Signal,
    ParentDied,
}

/// On an error, the status reporter (once open) comes back with it, boxed
/// (it is large), so that `main` reports Failed.
fn run(args: Args) -> Result<End, (LoggerError, Option<Box<StatusReporter>>)> {
    install_stop_handler(WHO).map_err(|e| (e.into(), None))?;
    // Before the writer thread starts, so that it inherits the policy.
    args.rt.conditioning().apply().map_err(|m| (LoggerError::Setup(m), None))?;
    let fail = |e: LoggerError| (e, None);
    let run = RunId::new(&args.run_id).map_err(|e| fail(LoggerError::Setup(e.to_string())))?;
    if args.incarnation == 0 {
        return Err(fail(LoggerError::Setup("--incarnation starts at 1".into())));
    }
    if args.expected_steps == Some(0) {
        return Err(fail(LoggerError::Setup("--expected-steps must be at least 1".into())));
    }
    let sim = load_sim(&args).map_err(fail)?;
    let case: Suspension = args.case.into();
    let config = LogConfig {
        run_id: run.as_str().to_string(),
        segment_rows: sim.log_segment_rows,
        expected_steps: args.expected_steps,
        incarnation: args.incarnation,
    };
    let mut log = Log::open(&args.out, config).map_err(|e| fail(e.into()))?;
    let mut ids = [None; SLOTS];
    let slots: &[usize] = if case.is_active() { &[0, 1, 2, 3, 4, 5] } else { &[PLANT] };
    for &slot in slots {
        let name = slot_name(slot);
        let id = match slot {
            PLANT => log.add::<PlantSample>(name),
            SUPERVISOR => log.add::<ReferenceSample>(name),
            _ => log.add::<DriveSample>(name),
        };
        ids[slot] = Some(id.map_err(|e| fail(e.into()))?);
    }
    // Write the manifest at once: a log killed before its first segment
    // still says which streams it expected.
    log.write_manifest().map_err(|e| fail(e.into()))?;

    let bus = Bus::open_incarnation(&run, WHO, args.incarnation).map_err(|e| fail(e.into()))?;
    let written = Arc::new(AtomicU64::new(0));
    let mut ports = Ports::open(&bus, case, args.incarnation, written.clone()).map_err(|e| fail(e.into()))?;
    let (tx, rx) = channel::bounded(CHANNEL_CAPACITY);
    let writer = thread::Builder::new()
        .name("savgs-logger-writer".into())
        .spawn(move || write_all(log, ids, rx, written))
        .map_err(|e| fail(LoggerError::Setup(format!("cannot start the writer thread: {e}"))))?;
    let mut drain = Drain { tx, dropped: [0; SLOTS], last_step: [None; SLOTS] };

    let grace = Duration::from_secs_f64(2.0 * sim.lockstep_deadline_s) + Duration::from_secs(1);
    let recorded = record(&mut ports, &mut drain, slots, args.expected_steps, grace);
    // Whatever ended the loop, everything received goes to disk.
    drop(drain);
    let written = match writer.join() {
        Ok(r) => r.map_err(LoggerError::from),
        Err(_) => Err(LoggerError::WriterPanicked),
    };
    let status = ports.status;
    match (recorded, written) {
        (Err(e), _) => Err((e, Some(Box::new(status)))),
        (Ok(_), Err(e)) => Err((e, Some(Box::new(status)))),
        (Ok(end), Ok(manifest)) => {
            let mut status = status;
            for s in &manifest.streams {
                println!(
                    "{WHO}: {}: {} of {} steps recorded, {} in {} gaps, {} segments",
                    s.name,
                    s.recorded,
                    s.expected,
                    s.missing,
                    s.gaps.len(),
                    s.segments.len()
                );
            }
            let _ = status.set_state(ProcessState::Finished);
            Ok(end)
        }
    }
}

/// Drains the subscribers until told to stop, or until every expected
/// stream is complete (or `grace` after the plant's stream is).
fn record(ports: &mut Ports, drain: &mut Drain, slots: &[usize], expected: Option<u64>, grace: Duration) -> Result<End, LoggerError> {
    ports.status.set_state(ProcessState::Ready)?;
    let mut running = false;
    let done = |d: &Drain, slot: usize| expected.is_some_and(|n| d.last_step[slot].is_some_and(|l| l + 1 >= n));
    let mut plant_done_at: Option<Instant> = None;
    loop {
        let n = ports.drain(drain)?;
        let commands = ports.control.poll()?;
        if !running && (commands.started || n > 0) {
            ports.status.set_state(ProcessState::Running)?;
            running = true;
        }
        if commands.stopped {
            ports.drain(drain)?;
            return Ok(End::Stopped);
        }
        match stop_requested() {
            Some(StopReason::Signal) => {
                ports.drain(drain)?;
                return Ok(End::Signal);
            }
            Some(StopReason::ParentDied) => {
                ports.drain(drain)?;
                return Ok(End::ParentDied);
            }
            None => {}
        }
        if slots.iter().all(|&s| done(drain, s)) {
            return Ok(End::Complete);
        }
        if done(drain, PLANT) {
            let t = *plant_done_at.get_or_insert_with(Instant::now);
            if t.elapsed() >= grace {
                return Ok(End::Complete);
            }
        }
        // A stop (command, signal, parent gone) is seen within one pause.
        thread::sleep(BATCH_PAUSE);
    }
}

fn main() {
    let args = Args::parse();
    // iceoryx2's notices (no config file: defaults used) are not errors of
    // the run; its errors still show.
    iceoryx2::prelude::set_log_level(iceoryx2::prelude::LogLevel::Error);
    let code = match run(args) {
        Ok(End::Stopped | End::Complete | End::Signal) => exit_code::OK,
        Ok(End::ParentDied) => exit_code::PARENT_DIED,
        Err((e, status)) => {
            eprintln!("{e}");
            if let Some(mut s) = status {
                s.fail(e.code());
            }
            match e {
                LoggerError::Process(p) => p.exit_code(),
                _ => exit_code::FAILED,
            }
        }
    };
    std::process::exit(code);
}
