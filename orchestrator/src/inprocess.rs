//! The in-process reference run (mode 3): every actor library in this
//! process, driven by the same exchange core as the plant process
//! (savgs-exchange's `PlantExchange`: whose answers count, losses and
//! incarnations, the links, the reference validity), with the actor
//! libraries in place of the transport, and through the same conversions
//! and sample finishing (`savgs_shell::convert`, `savgs_shell::protocol`).
//! A lock-step run must match it bit for bit, a replayed fault schedule
//! (`savgs fault --mode in-process`) included.

use crate::analysis::RunMeta;
use crate::error::Error;
use crate::runner::{sample_counts, CaseOutcome, CaseSpec};
use savgs_config::Corner;
use savgs_exchange::{drive_reference, Gone, Hold, PlantExchange, PlantRules, ReferenceChoice, Timing, SUPERVISOR};
use savgs_ipc_types::StatusSample;
use savgs_ipc_types::{DriveSample, PlantSample, ReferenceSample};
use savgs_logger::{Log, LogConfig, StreamId, STREAM_DRIVES, STREAM_PLANT, STREAM_SUPERVISOR};
use savgs_shell::convert::{drive::DriveActor, plant::PlantActor, supervisor::SupervisorActor};
use savgs_shell::protocol::{
    finish_drive_sample, finish_plant_sample, finish_reference_sample, DriveModel, PlantModel, ReferenceLine, SupervisorModel,
};
use std::sync::atomic::{AtomicBool, AtomicU8, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// One period's samples, in the order the lock-step exchange makes them.
struct Batch {
    plant: PlantSample,
    supervisor: Option<ReferenceSample>,
    drives: [Option<DriveSample>; 4],
}

/// Periods in flight between the simulation and the writer thread: enough
/// to ride out a slow disk write of one segment, small in memory (~2 KB each).
const WRITER_QUEUE: usize = 4096;

/// Periods per hand-over to the writer thread.
const WRITER_CHUNK: usize = 64;

/// The corners whose drives the simulation offers to the second thread
/// each period; it steps the other two itself meanwhile.
const OFFLOADED: [usize; 2] = [2, 3];

/// How long the second thread keeps looking for work before it blocks
/// (a period's work offered arrives every ~20 us).
const SPIN: Duration = Duration::from_micros(200);

/// The drives of the run, each behind its own lock: a drive is stepped by
/// whichever thread runs its period (uncontended: one at a time).
type Drives = [Mutex<Option<DriveActor>>; 4];

/// Two drives' period offered to the second thread. Whoever claims it
/// first runs it: the second thread, or the simulation itself once it has
/// stepped its own drives. So the simulation never waits for a thread that
/// is busy recording or not running at all; it waits only for a period the
/// other thread has already begun (two drive periods, a few microseconds).
/// Which thread steps a drive changes nothing in its result.
struct Offer {
    /// IDLE, POSTED (in `job`, not claimed), CLAIMED, DONE.
    state: AtomicU8,
    job: Mutex<Job>,
}

const IDLE: u8 = 0;
const POSTED: u8 = 1;
const CLAIMED: u8 = 2;
const DONE: u8 = 3;

struct Job {
    sample: PlantSample,
    /// Per offloaded corner: its reference, or None if the corner is silent.
    references: [Option<Option<f64>>; 2],
    results: [Option<Result<DriveSample, String>>; 2],
}

/// One period of corner `i`'s drive.
fn step_drive(drives: &Drives, i: usize, sample: &PlantSample, reference: Option<f64>) -> Result<DriveSample, String> {
    match drives[i].lock().unwrap_or_else(|p| p.into_inner()).as_mut() {
        Some(d) => d.step(sample, reference),
        None => Err("the drive was not created".into()),
    }
}

impl Job {
    fn run(&mut self, drives: &Drives) {
        for ((&i, reference), result) in OFFLOADED.iter().zip(&self.references).zip(&mut self.results) {
            *result = reference.map(|reference| step_drive(drives, i, &self.sample, reference));
        }
    }
}

/// The recording, on a thread of its own so that it stays off the
/// simulation's path (on the other core where there is one); between
/// records that thread also takes the drive periods offered to it
/// ([`Offer`]). Lossless: the queue is bounded and the simulation waits
/// when it is full. A write error stops the writer and raises `failed`,
/// which ends the run early; the error comes back from `finish` with
/// everything recorded before it.
struct Writer {
    tx: Option<crossbeam::channel::Sender<Vec<Batch>>>,
    /// The writer's emptied chunks, back for reuse: no chunk is allocated
    /// (and its pages faulted in, and unmapped again on the other core)
    /// after the first few.
    spent: crossbeam::channel::Receiver<Vec<Batch>>,
    /// Periods gathered before they are handed over together: one wake-up
    /// of the writer per chunk, not per period.
    chunk: Vec<Batch>,
    failed: Arc<AtomicBool>,
    /// None where there is no second core to offload to.
    offer: Option<Arc<Offer>>,
    drives: Arc<Drives>,
    thread: Option<std::thread::JoinHandle<Result<savgs_logger::Manifest, savgs_logger::WriteError>>>,
}

impl Writer {
    fn spawn(mut log: Log, plant: StreamId, supervisor: Option<StreamId>, streams: Vec<StreamId>, drives: Arc<Drives>, offload: bool) -> Writer {
        let (tx, rx) = crossbeam::channel::bounded::<Vec<Batch>>(WRITER_QUEUE / WRITER_CHUNK);
        let (spent_tx, spent) = crossbeam::channel::bounded::<Vec<Batch>>(WRITER_QUEUE / WRITER_CHUNK + 2);
        let failed = Arc::new(AtomicBool::new(false));
        let offer = offload.then(|| {
            Arc::new(Offer {
                state: AtomicU8::new(IDLE),
                job: Mutex::new(Job { sample: PlantSample::default(), references: [None; 2], results: [None, None] }),
            })
        });
        let (flag, their_offer, their_drives) = (failed.clone(), offer.clone(), drives.clone());
        let thread = std::thread::spawn(move || {
            let mut result: Result<(), savgs_logger::WriteError> = Ok(());
            // Takes the offer if there is one; true if it did.
            let take_offer = || match &their_offer {
                Some(o)
                    if o.state.load(Ordering::Acquire) == POSTED
                        && o.state.compare_exchange(POSTED, CLAIMED, Ordering::AcqRel, Ordering::Acquire).is_ok() =>
                {
                    o.job.lock().unwrap_or_else(|p| p.into_inner()).run(&their_drives);
                    o.state.store(DONE, Ordering::Release);
                    true
                }
                _ => false,
            };
            let mut record = |b: &Batch| {
                if result.is_ok() {
                    // The streams' segments close at the same step: one
                    // manifest per period records them all. An offer is
                    // taken between two rows.
                    result = (|| {
                        log.append_deferred(plant, &b.plant)?;
                        take_offer();
                        if let (Some(id), Some(r)) = (supervisor, &b.supervisor) {
                            log.append_deferred(id, r)?;
                        }
                        for (id, d) in streams.iter().zip(&b.drives) {
                            take_offer();
                            if let Some(d) = d {
                                log.append_deferred(*id, d)?;
                            }
                        }
                        log.write_pending_manifest()
                    })();
                    if result.is_err() {
                        flag.store(true, Ordering::SeqCst);
                    }
                }
            };
            let mut chunk: Vec<Batch> = Vec::new();
            let mut next = 0;
            let mut idle_since: Option<Instant> = None;
            loop {
                if take_offer() {
                    idle_since = None;
                    continue;
                }
                // One period's records at a time, so that an offer waits
                // for at most one of them.
                if next < chunk.len() {
                    record(&chunk[next]);
                    next += 1;
                    idle_since = None;
                    continue;
                }
                if !chunk.is_empty() {
                    chunk.clear();
                    // The simulation may have finished and stopped taking them.
                    let _ = spent_tx.try_send(std::mem::take(&mut chunk));
                    next = 0;
                }
                let waited = idle_since.get_or_insert_with(Instant::now).elapsed();
                let got = if their_offer.is_none() || waited >= SPIN {
                    // Nothing offered for a while (or nothing ever is):
                    // block until the next chunk, looking for offers again
                    // every millisecond.
                    match rx.recv_timeout(Duration::from_millis(1)) {
                        Ok(c) => Ok(c),
                        Err(crossbeam::channel::RecvTimeoutError::Timeout) => Err(false),
                        Err(crossbeam::channel::RecvTimeoutError::Disconnected) => Err(true),
                    }
                } else {
                    match rx.try_recv() {
                        Ok(c) => Ok(c),
                        Err(crossbeam::channel::TryRecvError::Empty) => {
                            std::hint::spin_loop();
                            Err(false)
                        }
                        Err(crossbeam::channel::TryRecvError::Disconnected) => Err(true),
                    }
                };
                match got {
                    Ok(c) => {
                        chunk = c;
                        next = 0;
                    }
                    Err(true) => break,
                    Err(false) => {}
                }
            }
            result?;
            log.finish()
        });
        Writer { tx: Some(tx), spent, chunk: Vec::with_capacity(WRITER_CHUNK), failed, offer, drives, thread: Some(thread) }
    }

    /// Steps the drives of one period: corners `OFFLOADED` are offered to
    /// the second thread while this one steps the others. `references[i]`
    /// is corner i's reference, None for a silent corner.
    fn step_drives(&self, sample: &PlantSample, references: [Option<Option<f64>>; 4]) -> [Option<Result<DriveSample, String>>; 4] {
        let mut out: [Option<Result<DriveSample, String>>; 4] = [None, None, None, None];
        let offer = self.offer.as_ref().filter(|_| OFFLOADED.iter().any(|&i| references[i].is_some()));
        if let Some(o) = offer {
            let mut job = o.job.lock().unwrap_or_else(|p| p.into_inner());
            job.sample = *sample;
            job.references = OFFLOADED.map(|i| references[i]);
            job.results = [None, None];
            drop(job);
            o.state.store(POSTED, Ordering::Release);
        }
        for (i, reference) in references.iter().enumerate() {
            if offer.is_some() && OFFLOADED.contains(&i) {
                continue;
            }
            out[i] = reference.map(|reference| step_drive(&self.drives, i, sample, reference));
        }
        if let Some(o) = offer {
            if o.state.compare_exchange(POSTED, CLAIMED, Ordering::AcqRel, Ordering::Acquire).is_ok() {
                // Not taken: run it here.
                o.job.lock().unwrap_or_else(|p| p.into_inner()).run(&self.drives);
            } else {
                // Taken: the other thread is stepping them now.
                let mut spins = 0u32;
                while o.state.load(Ordering::Acquire) != DONE {
                    spins += 1;
                    if spins.is_multiple_of(1024) {
                        if self.thread.as_ref().is_none_or(|t| t.is_finished()) {
                            break;
                        }
                        // It may share this core: let it run.
                        std::thread::yield_now();
                    }
                    std::hint::spin_loop();
                }
            }
            let mut job = o.job.lock().unwrap_or_else(|p| p.into_inner());
            for (&i, r) in OFFLOADED.iter().zip(&mut job.results) {
                out[i] = r.take();
                if out[i].is_none() && references[i].is_some() {
                    out[i] = Some(Err("the recording thread stopped while stepping this drive".into()));
                }
            }
            o.state.store(IDLE, Ordering::Release);
        }
        out
    }

    /// Queues one period; false once the writer has failed.
    fn send(&mut self, batch: Batch) -> bool {
        self.chunk.push(batch);
        if self.chunk.len() == WRITER_CHUNK {
            return self.flush();
        }
        !self.failed.load(Ordering::SeqCst)
    }

    fn flush(&mut self) -> bool {
        let fresh = self.spent.try_recv().unwrap_or_else(|_| Vec::with_capacity(WRITER_CHUNK));
        let chunk = std::mem::replace(&mut self.chunk, fresh);
        !self.failed.load(Ordering::SeqCst) && self.tx.as_ref().is_some_and(|tx| chunk.is_empty() || tx.send(chunk).is_ok())
    }

    fn finish(mut self) -> Result<savgs_logger::Manifest, savgs_logger::WriteError> {
        self.flush();
        drop(self.tx.take());
        match self.thread.take().map(|t| t.join()) {
            Some(Ok(r)) => r,
            _ => Err(savgs_logger::WriteError::Io { path: "log writer thread".into(), source: std::io::Error::other("the writer thread panicked") }),
        }
    }
}

/// Every actor of the in-process run has incarnation 1, as a first start of
/// each process does.
const INCARNATION: u32 = 1;

pub fn run(spec: &CaseSpec) -> Result<CaseOutcome, Error> {
    let t0 = Instant::now();
    let active = spec.suspension.is_active();
    let log_dir = spec.log_dir();
    let werr = |e: savgs_logger::WriteError| Error::Log { path: log_dir.clone(), message: e.to_string() };
    let mut log = Log::open(
        &log_dir,
        LogConfig {
            run_id: format!("in-process-{}", spec.suspension.name()),
            segment_rows: spec.preset.sim.log_segment_rows,
            expected_steps: Some(spec.steps + 1),
            incarnation: INCARNATION,
        },
    )
    .map_err(werr)?;
    let plant_stream = log.add::<PlantSample>(STREAM_PLANT).map_err(werr)?;
    let mut drive_streams = Vec::new();
    let mut sup_stream = None;
    if active {
        for name in STREAM_DRIVES {
            drive_streams.push(log.add::<DriveSample>(name).map_err(werr)?);
        }
        sup_stream = Some(log.add::<ReferenceSample>(STREAM_SUPERVISOR).map_err(werr)?);
    }

    let plant = savgs_plant::Plant::new(spec.preset, spec.maneuver).map_err(|e| spec.err(format!("plant: {e}")))?;
    let mut plant = PlantActor(plant);
    let dt = 1.0 / spec.preset.sim.actuator_rate_hz;
    let new_supervisor = || SupervisorActor(savgs_supervisor::Supervisor::new(&spec.preset.control, spec.suspension.uses_offset(), dt));
    let mut supervisor = new_supervisor();
    let drives: Arc<Drives> = Arc::new(std::array::from_fn(|_| Mutex::new(None)));
    let mut line = ReferenceLine::new(spec.preset.sim.supervisor_delay_steps);
    let d = line.delay();

    // A second core takes half the drives; with one core the offer would
    // only be run by this thread after a needless hand-over.
    let offload = active && std::thread::available_parallelism().is_ok_and(|n| n.get() >= 2);
    let mut writer = Writer::spawn(log, plant_stream, sup_stream, drive_streams, drives.clone(), offload);
    // The exchange core, as the plant process runs it; here nothing is
    // late, so what it decides follows from the schedule alone.
    let mut x = PlantExchange::new(PlantRules { case: spec.suspension, delay_steps: d, timing: Timing::InProcess, faults: spec.replay.clone() });
    // The counters a plant process would report (losses of the replay).
    let mut st = StatusSample::default();
    // Each actor's incarnation (drives, then the supervisor): the next one
    // from a fault's rejoin step.
    let mut incarnation = [INCARNATION; 5];
    let mut sample = plant.initial();
    let mut interrupted = false;
    for k in 0..=spec.steps {
        x.begin(k);
        for f in &spec.replay {
            match x.hold(f) {
                None => {}
                // The target dies after its last answer; the orchestrator
                // reports it gone.
                Some(Hold::UntilGone { slot }) => {
                    x.gone(&Gone::one(slot, incarnation[slot]), &mut st);
                }
                // Its next incarnation starts from this step's sample, as a
                // restarted process does (a drive bumpless, from the
                // measured link angle).
                Some(Hold::UntilReady { slot, lost }) => {
                    incarnation[slot] = lost + 1;
                    x.ready(slot, incarnation[slot]);
                    x.rejoin(slot);
                    if slot == SUPERVISOR {
                        supervisor = new_supervisor();
                    } else {
                        *drives[slot].lock().unwrap_or_else(|p| p.into_inner()) = None;
                    }
                }
            }
        }
        let p = x.publish();
        finish_plant_sample(&mut sample, INCARNATION, &p.links, &p.drive_incarnation, p.reference_valid);
        let mut batch = Batch { plant: sample, supervisor: None, drives: [None; 4] };
        if x.awaits(SUPERVISOR) {
            let mut r = supervisor.step(&sample);
            finish_reference_sample(&mut r, &sample, incarnation[SUPERVISOR]);
            line.push(r);
            x.reference_sample(&r, &mut st);
            batch.supervisor = Some(r);
        }
        // Each drive the core waits for answers; a silent one's corner runs
        // unpowered (its safe state), as the core decides.
        let mut references = [None; 4];
        for c in Corner::ALL {
            let i = c as usize;
            if !x.awaits(i) {
                continue;
            }
            let mut slot = drives[i].lock().unwrap_or_else(|p| p.into_inner());
            if slot.is_none() {
                *slot =
                    Some(DriveActor::new(spec.preset, c, spec.maneuver.actuator_envelope, &sample).map_err(|e| spec.err(format!("drive {c}: {e}")))?);
            }
            // In process a valid reference is never late: one not in is lost.
            references[i] = Some(match drive_reference(&line, k, i, p.reference_valid) {
                ReferenceChoice::Use(r) => Some(r),
                ReferenceChoice::Await(_) | ReferenceChoice::Lost => None,
            });
        }
        let outs = writer.step_drives(&sample, references);
        for (c, out) in Corner::ALL.into_iter().zip(outs) {
            let i = c as usize;
            let (Some(out), Some(reference)) = (out, references[i]) else { continue };
            let mut out = out.map_err(|e| spec.err(format!("drive {c}: {e}")))?;
            finish_drive_sample(&mut out, &sample, i, incarnation[i], reference);
            x.drive_sample(i, &out, &mut st);
            batch.drives[i] = Some(out);
        }
        let links = x.end();
        if !writer.send(batch) {
            break;
        }
        if k % 100 == 0 {
            spec.progress.set_position(k);
        }
        if spec.stop.load(Ordering::SeqCst) {
            interrupted = k < spec.steps;
            break;
        }
        if k == spec.steps {
            break;
        }
        sample = plant.step(&links).map_err(|e| spec.err(format!("plant: {e}")))?;
    }
    spec.progress.set_position(spec.steps);
    let manifest = writer.finish().map_err(werr)?;
    let (samples_expected, samples_recorded) = sample_counts(&manifest);
    Ok(CaseOutcome {
        fault_sent_after_step: None,
        log_dir,
        interrupted,
        meta: RunMeta {
            mode: "in-process".into(),
            actuator_rate_hz: spec.preset.sim.actuator_rate_hz,
            wall_time_s: t0.elapsed().as_secs_f64(),
            samples_expected,
            samples_recorded,
            deadline_misses: 0,
            process_restarts: 0,
            processes_given_up: 0,
            processes_reset: 0,
            unnotified_samples: 0,
            rt: None,
            external: Vec::new(),
            supervisor_answer_us: None,
            drive_answer_us: Default::default(),
            remote: Vec::new(),
        },
    })
}
