//! One case of a run, in any mode: the in-process reference run, or the
//! process pipeline (lock-step or real-time).

use crate::analysis::RunMeta;
use crate::cli::Mode;
use crate::error::Error;
use indicatif::ProgressBar;
use savgs_config::{Maneuver, Preset, Suspension};
use savgs_exchange::SimFault;
use savgs_logger::Manifest;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

/// What a case needs.
pub struct CaseSpec<'a> {
    pub preset: &'a Preset,
    pub preset_dir: &'a Path,
    pub maneuver: &'a Maneuver,
    /// The file the processes load (the same manoeuvre as `maneuver`).
    pub maneuver_file: &'a Path,
    pub suspension: Suspension,
    pub mode: Mode,
    /// Actuator periods; the streams hold steps 0..=steps.
    pub steps: u64,
    pub case_dir: PathBuf,
    pub pin_cpu: Option<usize>,
    /// BENCHMARK ONLY: the pipeline's exchange without physics (the IPC floor).
    pub null_model: bool,
    pub progress: &'a ProgressBar,
    pub stop: &'a AtomicBool,
    /// Pipeline modes: the faults to inject (`savgs fault`), one per target.
    pub faults: Vec<Fault>,
    /// In-process mode: the faults in simulated time to replay (`savgs
    /// fault --mode in-process`), one per target: the target silent after
    /// its last answer, its next incarnation from the rejoin step, as the
    /// lock-step processes run the same schedule (the exchange core,
    /// savgs-exchange, decides both).
    pub replay: Vec<SimFault>,
    /// Real time: the processes' policy, priorities, memory lock and timer
    /// slack, checked by [`crate::sched::RtPlan::resolve`] (None:
    /// SCHED_OTHER, [`crate::sched::RtPlan::other`]).
    pub rt: Option<crate::sched::RtPlan>,
    /// Pipeline modes: the roles left to processes the user starts
    /// (`--external`; the passive case has no supervisor or drive to leave).
    pub external: Vec<savgs_ipc_types::SenderId>,
    /// The drive that runs on another host, reached through the Zenoh link
    /// tunnel (`--remote`; docs/remote.md).
    pub remote: Option<crate::remote::RemoteRole>,
}

/// A signal sent by the orchestrator to one process of the case once the
/// plant has reported a step at or after `at_step`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Fault {
    /// A drive or the supervisor.
    pub target: savgs_ipc_types::SenderId,
    pub signal: crate::cli::FaultSignal,
    pub at_step: u64,
    /// Lock-step: the fault in simulated time (`--restart-after`): the
    /// target's last answer is step `at_step`, and it stays silent for this
    /// many periods before its next incarnation serves (if a restart is
    /// allowed by max_restarts). None: in wall-clock time (real time).
    pub restart_after_periods: Option<u64>,
}

impl Fault {
    /// The schedule the lock-step processes run (see
    /// [`SimFault`]); None for a wall-clock fault.
    pub fn sim_fault(&self, max_restarts: u32) -> Option<SimFault> {
        let n = self.restart_after_periods?;
        Some(SimFault { target: self.target, last_answer_step: self.at_step, rejoin_step: (max_restarts > 0).then_some(self.at_step + n + 1) })
    }
}

/// How a case ended.
#[derive(Debug, Clone)]
pub struct CaseOutcome {
    pub log_dir: PathBuf,
    pub meta: RunMeta,
    /// Stopped by Ctrl-C before its last step; the log is complete up to there.
    pub interrupted: bool,
    /// The plant's last reported step when the fault's signal was sent
    /// (None: no fault, or the run ended first).
    pub fault_sent_after_step: Option<u64>,
}

impl<'a> CaseSpec<'a> {
    /// A case of `setup`'s preset and manoeuvre, with the usual rest: not
    /// pinned, the real models, no fault. Change the others by struct
    /// update (`CaseSpec { pin_cpu, ..CaseSpec::of(...) }`).
    pub fn of(
        setup: &'a crate::commands::RunSetup,
        suspension: Suspension,
        mode: Mode,
        steps: u64,
        case_dir: PathBuf,
        progress: &'a ProgressBar,
        stop: &'a AtomicBool,
    ) -> CaseSpec<'a> {
        CaseSpec {
            preset: &setup.preset,
            preset_dir: &setup.preset_dir,
            maneuver: &setup.maneuver,
            maneuver_file: &setup.maneuver_file,
            suspension,
            mode,
            steps,
            case_dir,
            pin_cpu: None,
            null_model: false,
            progress,
            stop,
            faults: Vec::new(),
            replay: Vec::new(),
            rt: None,
            external: Vec::new(),
            remote: None,
        }
    }

    pub fn log_dir(&self) -> PathBuf {
        self.case_dir.join("log")
    }

    pub fn err(&self, message: impl std::fmt::Display) -> Error {
        Error::Case { case: self.suspension.name().to_string(), message: message.to_string() }
    }
}

/// Samples expected and recorded over every stream of a finished log.
pub fn sample_counts(m: &Manifest) -> (u64, u64) {
    m.streams.iter().fold((0, 0), |(e, r), s| (e + s.expected, r + s.recorded))
}

pub fn run_case(spec: &CaseSpec) -> Result<CaseOutcome, Error> {
    if let Some(cpu) = spec.pin_cpu {
        savgs_shell::rt::pin_process_to_cpu(0, cpu).map_err(|e| spec.err(format!("orchestrator: cannot pin to CPU {cpu}: {e}")))?;
    }
    match spec.mode {
        Mode::InProcess if spec.null_model => Err(spec.err("--null-model needs a pipeline mode")),
        Mode::InProcess if !spec.faults.is_empty() => Err(spec.err("fault injection needs a pipeline mode (lockstep or realtime)")),
        Mode::InProcess => crate::inprocess::run(spec),
        Mode::Lockstep | Mode::Realtime if !spec.replay.is_empty() => Err(spec.err("a fault replay needs the in-process mode")),
        Mode::Lockstep | Mode::Realtime => crate::pipeline::run(spec),
    }
}
