//! The `savgs` command line.

use clap::{Args, Parser, Subcommand, ValueEnum};
use savgs_config::{ConfigError, Override, Suspension};
use std::path::PathBuf;

#[derive(Debug, Parser)]
#[command(
    name = "savgs",
    version,
    about = "SAVGS active-suspension simulator: a distributed-ECU pipeline of plant, drives, supervisor and logger over iceoryx2"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a manoeuvre for one or more suspensions (default: manoeuvre 1,
    /// passive + SAVGS + SAVGS with offset, lock-step across the processes).
    Run(RunArgs),
    /// Manoeuvre 2 for ramp times 3, 4, ..., 10 s, three suspensions each
    /// (paper Fig. 17), runs in parallel on the machine's cores.
    Sweep(SweepArgs),
    /// Static link-length study from the geometry equations (paper Fig. 7).
    Study(StudyArgs),
    /// Steady-state actuator envelopes and efficiency map (paper Fig. 9).
    Maps(CommonOut),
    /// Throughput side by side: in-process, lock-step pipeline and the bare
    /// IPC floor, in one run.
    Bench(BenchArgs),
    /// Timing jitter of the real-time pipeline against the OS baseline
    /// (cyclictest), side by side in one run.
    Jitter(JitterArgs),
    /// Fault injection: one case through the processes with a drive or the
    /// supervisor killed (SIGKILL) or hung (SIGSTOP) mid-run, beside a
    /// fault-free reference run; measures the fail-safe reversion and the
    /// recovery.
    Fault(FaultArgs),
    /// A parameter study: a manoeuvre (default 1) for each of several
    /// values of one preset or manoeuvre value, each suspension at each
    /// value, runs in parallel on the machine's cores.
    Vary(VaryArgs),
    /// The drive's side of a run whose plant runs on another machine: run
    /// the command that `savgs run --remote drive:FL@tcp/ADDRESS:PORT`
    /// prints there. Starts this machine's Zenoh link tunnel, answers the
    /// plant's probe, runs the drive, and stops both when it ends. See
    /// docs/remote.md.
    RemoteHost(RemoteHostArgs),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Mode {
    /// Simulated time; the plant steps when every sample of the step is in.
    Lockstep,
    /// Wall-clock paced at the actuator rate; late samples are counted.
    Realtime,
    /// All actors in this process: the reference run.
    InProcess,
}

impl Mode {
    pub fn name(self) -> &'static str {
        match self {
            Mode::Lockstep => "lockstep",
            Mode::Realtime => "realtime",
            Mode::InProcess => "in-process",
        }
    }
}

fn parse_suspension(s: &str) -> Result<Suspension, String> {
    Suspension::parse(s).ok_or_else(|| {
        let names: Vec<&str> = Suspension::ALL.iter().map(|s| s.name()).collect();
        format!("unknown suspension `{s}`; expected one of {}", names.join(", "))
    })
}

/// The CPUs this process may run on (its affinity mask), in order.
pub fn available_cpus() -> Vec<usize> {
    savgs_shell::rt::allowed_cpus()
}

/// `--pin-cpu N`: a CPU this process may run on, checked before anything
/// starts (clap then exits 2, naming the argument).
fn parse_cpu(s: &str) -> Result<usize, String> {
    let cpu: usize = s.trim().parse().map_err(|_| format!("`{s}` is not a CPU number"))?;
    let cpus = available_cpus();
    if cpus.contains(&cpu) {
        return Ok(cpu);
    }
    let list: Vec<String> = cpus.iter().map(|c| c.to_string()).collect();
    Err(format!(
        "CPU {cpu} is not available; the CPUs this process may run on: {}",
        if list.is_empty() { "none found".into() } else { list.join(", ") }
    ))
}

#[derive(Debug, Clone, Args)]
pub struct CommonOut {
    /// Preset directory (vehicle.toml, actuator.toml, control.toml, sim.toml).
    #[arg(long, value_name = "DIR")]
    pub preset: Option<PathBuf>,
    /// Run directory (default: runs/<UTC time>/).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Change one value of the preset or the manoeuvre for this run, without
    /// editing files: FILE.KEY=VALUE, FILE one of vehicle, actuator, control,
    /// sim, maneuver; repeatable. E.g. `--set control.theta_max_deg=150`,
    /// `--set maneuver.brake_decel_g=0.9`. The key must exist; the value is
    /// validated like the file's own. The run directory's config/ holds the
    /// edited files.
    #[arg(long = "set", value_name = "FILE.KEY=VALUE", value_parser = parse_override)]
    pub set: Vec<Override>,
}

fn parse_override(s: &str) -> Result<Override, String> {
    s.parse::<Override>().map_err(|e| match e {
        // clap names the argument and its value already.
        ConfigError::Override { message, .. } => message,
        other => other.to_string(),
    })
}

/// What a run-like command runs: a manoeuvre, or its first seconds, for
/// each of several suspensions, in one mode.
#[derive(Debug, Clone, Args)]
pub struct CaseArgs {
    /// A shipped manoeuvre (m1, m2) or a path to a manoeuvre file.
    #[arg(long, default_value = "m1", value_name = "m1|m2|PATH")]
    pub maneuver: String,
    /// Simulate only the first S seconds of the manoeuvre.
    #[arg(long, value_name = "S")]
    pub duration: Option<f64>,
    /// Suspensions to run, comma separated.
    #[arg(long, value_delimiter = ',', value_parser = parse_suspension, default_value = "passive,savgs,savgs-offset")]
    pub suspension: Vec<Suspension>,
    #[arg(long, value_enum, default_value = "lockstep")]
    pub mode: Mode,
}

/// Where and how the processes of a pipeline run are scheduled.
#[derive(Debug, Clone, Args)]
pub struct ProcessArgs {
    /// Pin every process of the run to this CPU.
    #[arg(long, value_name = "N", value_parser = parse_cpu)]
    pub pin_cpu: Option<usize>,
    /// Real-time scheduling policy: other (default, no privilege needed),
    /// fifo[:PRIO] or rr[:PRIO] (PRIO: the plant's priority, default 80;
    /// the drives run at PRIO-1, the supervisor at PRIO-2, the logger at
    /// PRIO-3). Needs CAP_SYS_NICE or RLIMIT_RTPRIO >= PRIO, and
    /// lockable memory; refused with exit 2 otherwise. Only with --mode
    /// realtime. See docs/realtime-policy.md.
    #[arg(long, value_name = "other|fifo[:PRIO]|rr[:PRIO]", default_value = "other", value_parser = crate::sched::parse_sched)]
    pub sched: savgs_shell::rt::Sched,
}

#[derive(Debug, Clone, Args)]
pub struct RunArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    #[command(flatten)]
    pub common: CommonOut,
    #[command(flatten)]
    pub processes: ProcessArgs,
    /// Leave a role to a process you start yourself: `supervisor` or a drive
    /// (`drive:FL` ... `drive:RR`); repeatable or comma separated. Each
    /// active case prints the line to start it with and waits for it up to
    /// startup_timeout_ms. Lock-step and real time only. See
    /// docs/external-ecu.md.
    #[arg(long, value_name = "ROLE", value_delimiter = ',', value_parser = crate::external::parse_role)]
    pub external: Vec<savgs_ipc_types::SenderId>,
    /// Run one drive (`drive:FL` ... `drive:RR`) on another "host": in an
    /// iceoryx2 domain of its own, reached through two Zenoh link tunnels on
    /// loopback that savgs starts and stops (installed by scripts/setup).
    /// With `@tcp/ADDRESS:PORT` (`drive:FL@tcp/192.0.2.10:7447`) the drive
    /// runs on another machine: savgs starts only this side's tunnel,
    /// listening there, and prints the `savgs remote-host` command to run
    /// on that machine. Lock-step and real time only. See docs/remote.md.
    #[arg(long, value_name = "ROLE[@tcp/ADDRESS:PORT]", value_parser = crate::remote::parse_remote)]
    pub remote: Option<crate::remote::RemoteRole>,
    /// No progress bars.
    #[arg(long)]
    pub quiet: bool,
}

#[derive(Debug, Clone, Args)]
pub struct SweepArgs {
    /// The manoeuvre to sweep (m2 or a path).
    #[arg(default_value = "m2", value_name = "m2|PATH")]
    pub maneuver: String,
    /// Ramp times to run [s].
    #[arg(long, value_delimiter = ',', default_value = "3,4,5,6,7,8,9,10")]
    pub durations: Vec<f64>,
    #[arg(long, value_delimiter = ',', value_parser = parse_suspension, default_value = "passive,savgs,savgs-offset")]
    pub suspension: Vec<Suspension>,
    #[arg(long, value_enum, default_value = "lockstep")]
    pub mode: Mode,
    #[command(flatten)]
    pub batch: BatchArgs,
}

/// How a batch of runs (a sweep, a study) runs, and where it writes.
#[derive(Debug, Clone, Args)]
pub struct BatchArgs {
    /// Runs at once (default: the number of cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    #[command(flatten)]
    pub common: CommonOut,
    /// No progress bars.
    #[arg(long)]
    pub quiet: bool,
}

/// The value a study varies and the values it runs: `FILE.KEY=V1,V2,...`.
#[derive(Debug, Clone)]
pub struct Variation {
    /// `FILE.KEY`, as given.
    pub target: String,
    /// One override per value, in the order given.
    pub values: Vec<Override>,
}

impl Variation {
    /// Each value as given (`0.85`, `commanded-torque`).
    pub fn value_texts(&self) -> Vec<String> {
        self.values.iter().map(|o| o.arg.split_once('=').map(|(_, v)| v.trim().to_string()).unwrap_or_default()).collect()
    }
}

fn parse_variation(s: &str) -> Result<Variation, String> {
    let (target, values) =
        s.split_once('=').ok_or_else(|| "expected FILE.KEY=V1,V2,... (e.g. actuator.rotor_inertia_kg_cm2=0.8,1.2,1.6)".to_string())?;
    let target = target.trim();
    let mut texts: Vec<&str> = Vec::new();
    for v in values.split(',').map(str::trim) {
        if v.is_empty() {
            return Err(format!("`{values}`: an empty value; give the values separated by commas, e.g. {target}=0.8,1.2"));
        }
        if texts.contains(&v) {
            return Err(format!("`{v}` is given twice"));
        }
        texts.push(v);
    }
    let values = texts.iter().map(|v| parse_override(&format!("{target}={v}"))).collect::<Result<Vec<_>, _>>()?;
    Ok(Variation { target: target.to_string(), values })
}

#[derive(Debug, Clone, Args)]
#[command(
    mut_arg("suspension", |a| a.help("Suspensions to run at each value, comma separated")),
    mut_arg("mode", |a| a.default_value("in-process").help("How each run executes; in-process by default (bit-identical to lock-step, and the fastest)"))
)]
pub struct VaryArgs {
    /// The value to vary and the values to run it at: FILE.KEY=V1,V2,...
    /// (FILE and KEY as for --set; scalar values), e.g.
    /// `actuator.rotor_inertia_kg_cm2=0.8,1.2,1.6`.
    #[arg(value_name = "FILE.KEY=V1,V2,...", value_parser = parse_variation)]
    pub variation: Variation,
    // Its help and default of --suspension and --mode: above.
    #[command(flatten)]
    pub case: CaseArgs,
    #[command(flatten)]
    pub batch: BatchArgs,
}

#[derive(Debug, Clone, Args)]
pub struct StudyArgs {
    /// Which study: `link-length` (paper Fig. 7).
    #[arg(value_enum, default_value = "link-length")]
    pub which: Study,
    #[command(flatten)]
    pub common: CommonOut,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Study {
    LinkLength,
}

#[derive(Debug, Clone, Args)]
pub struct JitterArgs {
    /// Seconds of each of the two measurements, the OS baseline and the
    /// pipeline, in total over the slices (a pipeline slice runs manoeuvre
    /// 1 from its start for its share; past its 15 s the car stays at
    /// rest, its lead-out extended).
    #[arg(long, default_value = "15")]
    pub seconds: f64,
    /// Interleave the two measurements in N slices of SECONDS/N each (at
    /// least 1 s): slice i is a baseline part and a pipeline part, the
    /// baseline first in even slices and the pipeline first in odd ones;
    /// the figures pool every slice. Default: one slice per 5 s (at least
    /// one): a VM's host disturbs it in episodes of tens of seconds, and
    /// both sides must sample the same episodes to be compared, while each
    /// slice starts the processes afresh. 1: the baseline, then the
    /// pipeline. See docs/realtime.md.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub slices: Option<u32>,
    /// The case the pipeline runs.
    #[arg(long, value_parser = parse_suspension, default_value = "savgs")]
    pub suspension: Suspension,
    #[command(flatten)]
    pub common: CommonOut,
    /// Pin cyclictest and every process to this CPU (default: unpinned).
    #[arg(long, value_name = "N", value_parser = parse_cpu)]
    pub pin_cpu: Option<usize>,
    /// Scheduling policy of the pipeline, and of cyclictest at the plant's
    /// priority: other (default), fifo[:PRIO] or rr[:PRIO] (PRIO: the
    /// plant's, default 80; drives PRIO-1, supervisor PRIO-2, logger
    /// PRIO-3). Refused with exit 2 without the privilege. See
    /// docs/realtime-policy.md.
    #[arg(long, value_name = "other|fifo[:PRIO]|rr[:PRIO]", default_value = "other", value_parser = crate::sched::parse_sched)]
    pub sched: savgs_shell::rt::Sched,
    /// Background load (stress-ng) during both the baseline and the
    /// pipeline: none, cpu (a worker per core at 60 %), mixed (cpu plus
    /// memory, file I/O and context switches).
    #[arg(long, value_enum, default_value = "none")]
    pub load: crate::load::LoadKind,
}

#[derive(Debug, Clone, Args)]
pub struct BenchArgs {
    /// Simulated seconds of manoeuvre 1 per measurement.
    #[arg(long, default_value = "3")]
    pub seconds: f64,
    /// Actuator rate [Hz] to measure at (default: the preset's); the same as
    /// `--set sim.actuator_rate_hz=HZ`, validated like it.
    #[arg(long, value_name = "HZ")]
    pub rate: Option<f64>,
    #[command(flatten)]
    pub common: CommonOut,
    /// Pin every process to this CPU (default: unpinned).
    #[arg(long, value_name = "N", value_parser = parse_cpu)]
    pub pin_cpu: Option<usize>,
}

/// What `savgs fault` does to its target.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FaultSignal {
    /// SIGKILL: the process dies (a unit that loses power).
    Kill,
    /// SIGSTOP: the process lives but falls silent (a hung unit).
    Stop,
}

impl FaultSignal {
    pub fn signo(self) -> i32 {
        match self {
            FaultSignal::Kill => libc::SIGKILL,
            FaultSignal::Stop => libc::SIGSTOP,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            FaultSignal::Kill => "SIGKILL",
            FaultSignal::Stop => "SIGSTOP",
        }
    }
}

fn parse_target(s: &str) -> Result<savgs_ipc_types::SenderId, String> {
    if s.eq_ignore_ascii_case("supervisor") {
        return Ok(savgs_ipc_types::SenderId::Supervisor);
    }
    savgs_config::Corner::ALL
        .iter()
        .find(|c| c.name().eq_ignore_ascii_case(s))
        .and_then(|c| savgs_ipc_types::SenderId::drive(*c as usize))
        .ok_or_else(|| format!("unknown target `{s}`; expected a drive's corner (FL, FR, RL, RR) or `supervisor`"))
}

#[derive(Debug, Clone, Args)]
pub struct FaultArgs {
    /// The process to hit: a drive by its corner (FL, FR, RL, RR) or
    /// `supervisor`; several at once comma separated (`FL,RR`), all hit
    /// at the same step.
    #[arg(long, default_value = "RL", value_delimiter = ',', value_parser = parse_target, value_name = "FL|FR|RL|RR|supervisor[,...]")]
    pub target: Vec<savgs_ipc_types::SenderId>,
    #[arg(long, value_enum, default_value = "kill")]
    pub signal: FaultSignal,
    /// Simulated time of the fault [s]. Lock-step: the target's last answer
    /// is the step of this time exactly (the plant holds the exchange
    /// there until the target is gone). Real time: the signal goes out at
    /// the first plant status report at or after it (every 100 periods).
    #[arg(long, default_value = "3", value_name = "S")]
    pub at: f64,
    /// Lock-step: the outage in simulated seconds (default 0.1 s): the
    /// corner runs unpowered (or the drives without references) for
    /// exactly round(S * actuator_rate_hz) periods after the last answer,
    /// then the plant waits, costing no simulated time, until the next
    /// incarnation is ready, and it serves from there. With
    /// sim.max_restarts=0 the target stays lost. Not with --mode realtime,
    /// where the restart takes what it takes in wall-clock time.
    #[arg(long, value_name = "S")]
    pub restart_after: Option<f64>,
    /// A soak: N faults (the --signal) in one run, at seeded random times
    /// and targets (the four drives and the supervisor), each restarted;
    /// fault.json reports each one and the percentiles of detection latency
    /// and rejoin time. --target and --at do not apply; --duration defaults
    /// to the manoeuvre's. Needs sim.max_restarts at least the hits of any
    /// target.
    #[arg(long, value_name = "N")]
    pub soak: Option<u32>,
    /// The soak's seed: the same seed, the same schedule.
    #[arg(long, default_value_t = 1, value_name = "S")]
    pub seed: u64,
    /// A shipped manoeuvre (m1, m2) or a path to a manoeuvre file.
    #[arg(long, default_value = "m1", value_name = "m1|m2|PATH")]
    pub maneuver: String,
    /// Simulated seconds in all (default: the fault time + 3 s, at most the
    /// manoeuvre).
    #[arg(long, value_name = "S")]
    pub duration: Option<f64>,
    #[arg(long, value_parser = parse_suspension, default_value = "savgs-offset")]
    pub suspension: Suspension,
    /// lockstep or realtime (a fault needs the processes); in-process
    /// replays the outage as lock-step runs it in simulated time: the
    /// target answers up to the step of --at, it is silent from the next
    /// step on for --restart-after (a drive's corner unpowered, or no valid
    /// reference for the drives), and its next incarnation serves from
    /// there (no restart with --set sim.max_restarts=0).
    #[arg(long, value_enum, default_value = "realtime")]
    pub mode: Mode,
    #[command(flatten)]
    pub common: CommonOut,
    #[command(flatten)]
    pub processes: ProcessArgs,
    /// Drive faults: also replay the drive's outage in process, without
    /// restart, once with each safe state of actuator.toml (open phases,
    /// short circuit, braking resistor): fig-safe-states and fault.json's
    /// `safe_state_comparison`.
    #[arg(long)]
    pub compare_safe_states: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

#[derive(Debug, Clone, Args)]
pub struct RemoteHostArgs {
    /// The zenoh endpoint of the plant's machine: what `savgs run --remote
    /// drive:FL@tcp/ADDRESS:PORT` listens on there.
    #[arg(long, value_name = "tcp/HOST:PORT", value_parser = crate::remote::parse_connect_endpoint)]
    pub connect: String,
    /// The run id that the plant's machine printed.
    #[arg(long, value_name = "ID")]
    pub run_id: String,
    /// The drive's corner: FL, FR, RL or RR.
    #[arg(long, value_parser = crate::remote_host::parse_corner, value_name = "FL|FR|RL|RR")]
    pub corner: savgs_config::Corner,
    /// Where the tunnel's configuration and the logs go (default:
    /// runs/remote-host-<run id>-<corner>/).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// How long to wait for the plant's probe through the tunnel [s].
    #[arg(long, default_value = "60", value_name = "S")]
    pub wait_s: f64,
    /// The drive's arguments, after `--`, as the plant's machine printed
    /// them (the run id, corner and host are set from the options above).
    #[arg(last = true, required = true, value_name = "DRIVE ARGS")]
    pub drive_args: Vec<String>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    /// The help and the default of an option of a subcommand.
    fn option(sub: &str, id: &str) -> (String, Vec<String>) {
        let cli = Cli::command();
        let cmd = cli.find_subcommand(sub).expect("subcommand");
        let a = cmd.get_arguments().find(|a| a.get_id() == id).expect("option");
        let help = a.get_help().map(|h| h.to_string()).unwrap_or_default();
        (help, a.get_default_values().iter().map(|v| v.to_string_lossy().into_owned()).collect())
    }

    #[test]
    fn the_shared_case_options_keep_each_subcommands_help_and_default() {
        assert_eq!(option("run", "suspension").0, "Suspensions to run, comma separated");
        assert_eq!(option("vary", "suspension").0, "Suspensions to run at each value, comma separated");
        assert_eq!(option("run", "mode").1, ["lockstep"]);
        assert_eq!(
            option("vary", "mode"),
            ("How each run executes; in-process by default (bit-identical to lock-step, and the fastest)".into(), vec!["in-process".into()])
        );
        assert_eq!(option("sweep", "quiet").0, option("vary", "quiet").0);
        assert_eq!(option("fault", "sched"), option("run", "sched"));
    }
}
