//! What every process entry shares: the command line, loading the preset and
//! manoeuvre, the stop flag (Stop command, SIGINT/SIGTERM, parent death), CPU
//! pinning, and the one-line error + exit code.

use crate::bus::IpcError;
use crate::run::{RunId, RunIdError};
use savgs_config::{Corner, Maneuver, Preset, Suspension};
use savgs_ipc_types::{ErrorCode, SenderId};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};
use std::time::Duration;

/// Environment variable through which the launcher passes its pid, so that a
/// child whose parent died before `PR_SET_PDEATHSIG` was armed notices.
pub const PARENT_PID_ENV: &str = "SAVGS_PARENT_PID";

/// Exit codes of the process binaries.
pub mod exit_code {
    /// Finished its steps, or stopped on request (Stop, SIGINT, SIGTERM).
    pub const OK: i32 = 0;
    /// Configuration, iceoryx2, model or protocol failure (message on stderr).
    pub const FAILED: i32 = 1;
    /// Bad command line (clap's code).
    pub const USAGE: i32 = 2;
    /// The plant's samples stopped arriving (drive, supervisor).
    pub const PLANT_LOST: i32 = 3;
    /// The parent process died.
    pub const PARENT_DIED: i32 = 4;
}

/// lock-step (simulated time, bit-identical) or real-time (wall-clock paced).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Mode {
    Lockstep,
    Realtime,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CaseArg {
    Passive,
    Savgs,
    SavgsOffset,
}

impl From<CaseArg> for Suspension {
    fn from(c: CaseArg) -> Suspension {
        match c {
            CaseArg::Passive => Suspension::Passive,
            CaseArg::Savgs => Suspension::Savgs,
            CaseArg::SavgsOffset => Suspension::SavgsOffset,
        }
    }
}

impl From<Suspension> for CaseArg {
    fn from(c: Suspension) -> CaseArg {
        match c {
            Suspension::Passive => CaseArg::Passive,
            Suspension::Savgs => CaseArg::Savgs,
            Suspension::SavgsOffset => CaseArg::SavgsOffset,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum OnOff {
    On,
    Off,
}

/// Arguments every process takes.
#[derive(Debug, Clone, clap::Args)]
pub struct CommonArgs {
    /// Run id: ASCII letters, digits, '-', '_' (names every service of the run).
    #[arg(long)]
    pub run_id: String,
    /// Join the run from another host's iceoryx2 domain (a drive reached
    /// through the Zenoh link tunnel; docs/remote.md). Letters, digits, '-', '_'.
    #[arg(long)]
    pub host: Option<String>,
    /// Preset directory (vehicle.toml, actuator.toml, control.toml, sim.toml).
    #[arg(long, default_value = savgs_config::DEFAULT_PRESET_DIR)]
    pub preset: PathBuf,
    /// Manoeuvre file.
    #[arg(long)]
    pub maneuver: PathBuf,
    #[arg(long, value_enum, default_value = "lockstep")]
    pub mode: Mode,
    #[arg(long, value_enum, default_value = "savgs")]
    pub case: CaseArg,
    /// Pin the process to this CPU.
    #[arg(long)]
    pub cpu: Option<usize>,
    /// Actuator periods to run (default: the manoeuvre's duration times the rate).
    #[arg(long)]
    pub steps: Option<u64>,
    /// Incarnation of the process (the orchestrator counts restarts from 1).
    #[arg(long, default_value_t = 1)]
    pub incarnation: u32,
    /// BENCHMARK MODE: same samples, events and waits, no physics (inputs
    /// are copied to outputs). For measuring the IPC floor only.
    #[arg(long)]
    pub null_model: bool,
    /// Lock-step only: a fault scheduled in simulated time,
    /// TARGET:LAST_ANSWER_STEP:REJOIN_STEP|none (`savgs fault
    /// --restart-after`; repeatable). The plant runs the schedule; a
    /// restarted target answers from the rejoin step on.
    #[arg(long = "sim-fault", value_name = "TARGET:LAST:REJOIN", value_parser = crate::protocol::SimFault::parse)]
    pub sim_faults: Vec<crate::protocol::SimFault>,
    /// Real-time conditioning: policy, memory lock, timer slack.
    #[command(flatten)]
    pub rt: crate::rt::RtArgs,
}

/// `savgs-plant`: the vehicle, time master of the run.
#[derive(Debug, Clone, clap::Parser)]
#[command(name = "savgs-plant", about = "SAVGS plant process (time master)")]
pub struct PlantArgs {
    #[command(flatten)]
    pub common: CommonArgs,
}

/// `savgs-drive`: one corner's actuator drive.
#[derive(Debug, Clone, clap::Parser)]
#[command(name = "savgs-drive", about = "SAVGS actuator drive process (one corner)")]
pub struct DriveArgs {
    /// FL, FR, RL or RR.
    #[arg(long, value_parser = parse_corner)]
    pub corner: Corner,
    #[command(flatten)]
    pub common: CommonArgs,
}

/// `savgs-supervisor`: the supervisory pitch controller.
#[derive(Debug, Clone, clap::Parser)]
#[command(name = "savgs-supervisor", about = "SAVGS supervisory pitch controller process")]
pub struct SupervisorArgs {
    /// The offset term of the blend (default: on for --case savgs-offset).
    #[arg(long, value_enum)]
    pub offset: Option<OnOff>,
    #[command(flatten)]
    pub common: CommonArgs,
}

fn parse_corner(s: &str) -> Result<Corner, String> {
    Corner::parse(s).ok_or_else(|| format!("`{s}` is not a corner: FL, FR, RL or RR"))
}

macro_rules! from_env {
    ($($t:ty),*) => {$(
        impl $t {
            /// Parses the process's command line; on a bad one prints clap's
            /// message and exits with [`exit_code::USAGE`].
            pub fn from_env() -> $t {
                <$t as clap::Parser>::parse()
            }
            /// Parses `args` (the first is the program name).
            pub fn try_from_args<I: IntoIterator<Item = String>>(args: I) -> Result<$t, clap::Error> {
                <$t as clap::Parser>::try_parse_from(args)
            }
        }
    )*};
}
from_env!(PlantArgs, DriveArgs, SupervisorArgs);

/// Why a process stopped with an error. Displayed as one line naming the
/// process: `drive RL: ...`.
#[derive(Debug, thiserror::Error)]
pub enum ProcessError {
    /// Bad run id.
    #[error("{who}: {source}")]
    RunId { who: &'static str, source: RunIdError },
    /// The preset or manoeuvre could not be loaded.
    #[error("{who}: {source}")]
    Config { who: &'static str, source: savgs_config::ConfigError },
    /// Arguments that parse but do not fit together.
    #[error("{who}: {message}")]
    Args { who: &'static str, message: String },
    /// An iceoryx2 operation failed.
    #[error("{who}: {source}")]
    Ipc { who: &'static str, source: IpcError },
    /// The actor library rejected its parameters or failed to step.
    #[error("{who}: model: {message}")]
    Model { who: &'static str, message: String },
    /// The plant's samples stopped arriving.
    #[error("{who}: no plant sample for {waited:?} (last step {last_step:?}): plant lost, bridge off")]
    PlantLost { who: &'static str, waited: Duration, last_step: Option<u64> },
    /// The parent (orchestrator) died.
    #[error("{who}: parent process died")]
    ParentDied { who: &'static str },
    /// Pinning to a CPU failed.
    #[error("{who}: cannot pin to CPU {cpu}: {message}")]
    Pin { who: &'static str, cpu: usize, message: String },
    /// The scheduling policy, memory lock or timer slack was refused.
    #[error("{who}: {message}")]
    Realtime { who: &'static str, message: String },
}

impl ProcessError {
    pub fn code(&self) -> ErrorCode {
        match self {
            ProcessError::RunId { .. }
            | ProcessError::Config { .. }
            | ProcessError::Args { .. }
            | ProcessError::Pin { .. }
            | ProcessError::Realtime { .. } => ErrorCode::Config,
            ProcessError::Ipc { .. } => ErrorCode::Ipc,
            ProcessError::Model { .. } => ErrorCode::Model,
            ProcessError::PlantLost { .. } => ErrorCode::PlantLost,
            ProcessError::ParentDied { .. } => ErrorCode::ParentDied,
        }
    }

    pub fn exit_code(&self) -> i32 {
        match self {
            ProcessError::PlantLost { .. } => exit_code::PLANT_LOST,
            ProcessError::ParentDied { .. } => exit_code::PARENT_DIED,
            _ => exit_code::FAILED,
        }
    }
}

/// Everything a process loads before opening its services.
#[derive(Debug, Clone)]
pub struct Setup {
    /// `plant`, `drive RL`, `supervisor`: the name in messages.
    pub who: &'static str,
    pub sender: SenderId,
    pub run: RunId,
    pub preset: Preset,
    pub maneuver: Maneuver,
    pub mode: Mode,
    pub case: Suspension,
    pub incarnation: u32,
    /// The last step: samples 0..=steps are exchanged, `steps` periods stepped.
    pub steps: u64,
    pub null_model: bool,
    /// Lock-step faults scheduled in simulated time (`--sim-fault`).
    pub sim_faults: Vec<crate::protocol::SimFault>,
    /// One actuator period [s].
    pub dt_s: f64,
}

impl Setup {
    /// Validates the run id, loads the preset and manoeuvre, pins the
    /// process if `--cpu` is given, and conditions it for real time
    /// (`--timer-slack-ns`, `--lock-memory`, `--sched`).
    pub fn load(who: &'static str, sender: SenderId, args: &CommonArgs) -> Result<Setup, ProcessError> {
        let run = run_of(args).map_err(|source| ProcessError::RunId { who, source })?;
        let preset = Preset::load(&args.preset).map_err(|source| ProcessError::Config { who, source })?;
        let maneuver = Maneuver::load(&args.maneuver).map_err(|source| ProcessError::Config { who, source })?;
        if args.incarnation == 0 {
            return Err(ProcessError::Args { who, message: "--incarnation starts at 1".into() });
        }
        let rate = preset.sim.actuator_rate_hz;
        let steps = match args.steps {
            Some(n) => n,
            None => (maneuver.duration() * rate).round() as u64,
        };
        if steps == 0 {
            return Err(ProcessError::Args { who, message: "the run has 0 steps".into() });
        }
        if !args.sim_faults.is_empty() && args.mode != Mode::Lockstep {
            return Err(ProcessError::Args { who, message: "--sim-fault: faults in simulated time need --mode lockstep".into() });
        }
        if let Some(cpu) = args.cpu {
            crate::rt::pin_to_cpu(cpu).map_err(|message| ProcessError::Pin { who, cpu, message })?;
        }
        args.rt.conditioning().apply().map_err(|message| ProcessError::Realtime { who, message })?;
        Ok(Setup {
            who,
            sender,
            run,
            mode: args.mode,
            case: args.case.into(),
            incarnation: args.incarnation,
            steps,
            null_model: args.null_model,
            sim_faults: args.sim_faults.clone(),
            dt_s: 1.0 / rate,
            preset,
            maneuver,
        })
    }

    /// Lock-step deadline on the samples of one step.
    pub fn deadline(&self) -> Duration {
        Duration::from_secs_f64(self.preset.sim.lockstep_deadline_s)
    }

    /// How long a drive or the supervisor waits for the next plant sample
    /// before it declares the plant lost: the plant may itself wait up to two
    /// deadlines (supervisor, then drives) within one step.
    pub fn plant_deadline(&self) -> Duration {
        let d = self.deadline() * 4 + Duration::from_secs(1);
        // With faults in simulated time the plant may also hold the
        // exchange while the target dies and while its next incarnation
        // starts (each up to startup_timeout_ms).
        if self.sim_faults.is_empty() {
            d
        } else {
            d + self.startup_timeout() * 2
        }
    }

    /// A restarted target of a fault in simulated time answers nothing
    /// before its rejoin step (the plant waits for it there): incarnation
    /// n + 1 is the one that rejoins after the n-th fault of this target.
    pub fn first_step(&self) -> Option<u64> {
        let mut mine: Vec<&crate::protocol::SimFault> = self.sim_faults.iter().filter(|f| f.target == self.sender).collect();
        mine.sort_by_key(|f| f.last_answer_step);
        let n = (self.incarnation as usize).checked_sub(2)?;
        mine.get(n).and_then(|f| f.rejoin_step)
    }

    pub fn startup_timeout(&self) -> Duration {
        Duration::from_secs_f64(self.preset.sim.startup_timeout_s)
    }

    pub fn period(&self) -> Duration {
        Duration::from_secs_f64(self.dt_s)
    }

    pub fn ipc(&self) -> impl Fn(IpcError) -> ProcessError + '_ {
        move |source| ProcessError::Ipc { who: self.who, source }
    }
}

static STOP: AtomicBool = AtomicBool::new(false);
static PARENT: AtomicI32 = AtomicI32::new(0);

/// Why a process loop should end early.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// SIGINT or SIGTERM.
    Signal,
    /// The parent died.
    ParentDied,
}

/// Arms the stop flag: SIGINT/SIGTERM (ctrlc, `termination` feature) and
/// the parent's death (`PR_SET_PDEATHSIG` = SIGTERM, plus a getppid check
/// against the launcher's pid for a parent that died before it was armed).
/// Call once, first thing in main.
pub fn install_stop_handler(who: &'static str) -> Result<(), ProcessError> {
    ctrlc::set_handler(|| STOP.store(true, Ordering::SeqCst))
        .map_err(|e| ProcessError::Args { who, message: format!("cannot install the signal handler: {e}") })?;
    // SAFETY: prctl with PR_SET_PDEATHSIG and a signal number has no memory effects.
    unsafe {
        libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM as libc::c_ulong, 0, 0, 0);
    }
    if let Some(ppid) = std::env::var(PARENT_PID_ENV).ok().and_then(|v| v.parse::<i32>().ok()) {
        PARENT.store(ppid, Ordering::SeqCst);
    }
    if parent_died() {
        return Err(ProcessError::ParentDied { who });
    }
    Ok(())
}

fn parent_died() -> bool {
    let expected = PARENT.load(Ordering::Relaxed);
    // SAFETY: getppid cannot fail.
    expected != 0 && unsafe { libc::getppid() } != expected
}

/// Checked by the loops at every wake-up and timeout (two atomic loads and a
/// getppid: no allocation).
pub fn stop_requested() -> Option<StopReason> {
    if parent_died() {
        Some(StopReason::ParentDied)
    } else if STOP.load(Ordering::Relaxed) {
        Some(StopReason::Signal)
    } else {
        None
    }
}

/// Runs a process entry: prints an error as one line on stderr and returns
/// the exit code for `std::process::exit`.
pub fn exit_with(result: Result<(), ProcessError>) -> i32 {
    match result {
        Ok(()) => exit_code::OK,
        Err(e) => {
            eprintln!("{}", one_line(&e.to_string()));
            e.exit_code()
        }
    }
}

/// Best effort, for an error before the process's loop opened its ports
/// (bad preset, model construction): publishes Failed with the error's code
/// on the run's status service, so that the orchestrator's readiness wait
/// fails at once instead of timing out. Nothing happens for a bad run id.
pub fn report_failure(args: &CommonArgs, sender: SenderId, incarnation: u32, e: &ProcessError) {
    let Ok(run) = run_of(args) else { return };
    let who = format!("{}-failed", sender.name().replace(' ', "-"));
    if let Ok(bus) = crate::bus::Bus::open(&run, &who) {
        if let Ok(mut status) = crate::control::StatusReporter::open(&bus, sender, incarnation) {
            status.fail(e.code());
        }
    }
}

/// The run, in the domain of `--host` if given.
fn run_of(args: &CommonArgs) -> Result<RunId, RunIdError> {
    let run = RunId::new(&args.run_id)?;
    match &args.host {
        Some(h) => run.on_host(h),
        None => Ok(run),
    }
}

/// [`exit_with`], after [`report_failure`] on an error (not for a parent
/// that died: nobody is listening).
pub fn exit_reporting(result: Result<(), ProcessError>, args: &CommonArgs, sender: SenderId) -> i32 {
    if let Err(e) = &result {
        if !matches!(e, ProcessError::ParentDied { .. }) {
            report_failure(args, sender, args.incarnation, e);
        }
    }
    exit_with(result)
}

/// A message on one line: the TOML parser's messages show the offending line
/// over several lines; the orchestrator and the logs want one.
pub fn one_line(message: &str) -> String {
    message.split_whitespace().collect::<Vec<_>>().join(" ")
}
