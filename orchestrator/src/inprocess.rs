//! The in-process reference run (mode 3): every actor library in this
//! process, called in the order of the lock-step exchange, through the same
//! conversions and protocol functions as the process loops
//! (`savgs_shell::protocol`, `processes/shell/src/convert/*.rs`). With no
//! sample lost, a lock-step run must match it bit for bit.

#[path = "../../processes/shell/src/convert/drive.rs"]
mod convert_drive;
#[path = "../../processes/shell/src/convert/plant.rs"]
mod convert_plant;
#[path = "../../processes/shell/src/convert/supervisor.rs"]
mod convert_supervisor;

use crate::analysis::RunMeta;
use crate::error::Error;
use crate::runner::{sample_counts, CaseOutcome, CaseSpec};
use convert_drive::DriveActor;
use convert_plant::PlantActor;
use convert_supervisor::SupervisorActor;
use savgs_config::Corner;
use savgs_ipc_types::{DriveSample, PlantSample, ReferenceSample};
use savgs_logger::{Log, LogConfig, StreamId, STREAM_DRIVES, STREAM_PLANT, STREAM_SUPERVISOR};
use savgs_shell::protocol::{
    finish_drive_sample, finish_plant_sample, finish_reference_sample, initial_links, DriveModel, LinkCmd, PlantModel, ReferenceLine, SupervisorModel,
};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// One period's samples, in the order the lock-step exchange makes them.
struct Batch {
    plant: PlantSample,
    supervisor: Option<ReferenceSample>,
    drives: [Option<DriveSample>; 4],
}

/// Periods in flight between the simulation and the writer thread: enough
/// to ride out a slow disk write of one segment, small in memory (~2 KB each).
const WRITER_QUEUE: usize = 4096;

/// The recording, on a thread of its own so that it stays off the
/// simulation's path (on the other core where there is one). Lossless: the
/// queue is bounded and the simulation waits when it is full. A write error
/// stops the writer and raises `failed`, which ends the run early; the error
/// comes back from `finish` with everything recorded before it.
struct Writer {
    tx: Option<crossbeam::channel::Sender<Vec<Batch>>>,
    /// Periods gathered before they are handed over together: one wake-up
    /// of the writer per chunk, not per period.
    chunk: Vec<Batch>,
    failed: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<Result<savgs_logger::Manifest, savgs_logger::WriteError>>>,
}

/// Periods per hand-over to the writer thread.
const WRITER_CHUNK: usize = 64;

impl Writer {
    fn spawn(mut log: Log, plant: StreamId, supervisor: Option<StreamId>, drives: Vec<StreamId>) -> Writer {
        let (tx, rx) = crossbeam::channel::bounded::<Vec<Batch>>(WRITER_QUEUE / WRITER_CHUNK);
        let failed = Arc::new(AtomicBool::new(false));
        let flag = failed.clone();
        let thread = std::thread::spawn(move || {
            let mut result: Result<(), savgs_logger::WriteError> = Ok(());
            for chunk in rx.iter() {
                for b in &chunk {
                    if result.is_ok() {
                        result = (|| {
                            log.append(plant, &b.plant)?;
                            if let (Some(id), Some(r)) = (supervisor, &b.supervisor) {
                                log.append(id, r)?;
                            }
                            for (id, d) in drives.iter().zip(&b.drives) {
                                if let Some(d) = d {
                                    log.append(*id, d)?;
                                }
                            }
                            Ok(())
                        })();
                        if result.is_err() {
                            flag.store(true, Ordering::SeqCst);
                        }
                    }
                }
            }
            result?;
            log.finish()
        });
        Writer { tx: Some(tx), chunk: Vec::with_capacity(WRITER_CHUNK), failed, thread: Some(thread) }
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
        let chunk = std::mem::replace(&mut self.chunk, Vec::with_capacity(WRITER_CHUNK));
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
    let mut supervisor = SupervisorActor(savgs_supervisor::Supervisor::new(&spec.preset.control, spec.suspension.uses_offset(), dt));
    let mut drives: [Option<DriveActor>; 4] = [None, None, None, None];
    let mut line = ReferenceLine::new(spec.preset.sim.supervisor_delay_steps);
    let d = line.delay();

    let mut writer = Writer::spawn(log, plant_stream, sup_stream, drive_streams);
    let mut links = initial_links(spec.suspension);
    let mut drive_inc = [0u32; 4];
    let mut sample = plant.initial();
    let mut interrupted = false;
    for k in 0..=spec.steps {
        // No sample is ever lost in-process: every reference is valid.
        finish_plant_sample(&mut sample, INCARNATION, &links, &drive_inc, true);
        let mut batch = Batch { plant: sample, supervisor: None, drives: [None; 4] };
        if active {
            let mut r = supervisor.step(&sample);
            finish_reference_sample(&mut r, &sample, INCARNATION);
            line.push(r);
            batch.supervisor = Some(r);
            for c in Corner::ALL {
                let i = c as usize;
                if spec.outage.is_some_and(|o| o.corner == i && k > o.last_answer_step) {
                    // The drive is silent: the plant finds no answer and
                    // runs the corner unpowered (its safe state).
                    links[i] = LinkCmd::Unpowered;
                    drive_inc[i] = 0;
                    continue;
                }
                if drives[i].is_none() {
                    drives[i] = Some(
                        DriveActor::new(spec.preset, c, spec.maneuver.actuator_envelope, &sample).map_err(|e| spec.err(format!("drive {c}: {e}")))?,
                    );
                }
                let reference = if d == 0 { line.get(k).map(|r| r.reference_rad[i]) } else { line.reference_for(k, i, true) };
                let drive = drives[i].as_mut().expect("made above");
                let mut out = drive.step(&sample, reference).map_err(|e| spec.err(format!("drive {c}: {e}")))?;
                finish_drive_sample(&mut out, &sample, i, INCARNATION, reference);
                batch.drives[i] = Some(out);
                links[i] = LinkCmd::Torque(out.link_torque_nm);
                drive_inc[i] = out.header.incarnation;
            }
        }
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
        },
    })
}
