//! `--sched`: the scheduling policy of a real-time run, each role's
//! priority, locked memory and the timer slack, checked against what the
//! kernel allows before anything is written or started.
//!
//! The order of the priorities (docs/realtime-policy.md has the long form):
//! - the plant, highest (`PRIO`): it is the time master. Every period starts
//!   with its wake-up; anything that delays it delays every process of the
//!   period, and its lateness is what `savgs jitter` measures.
//! - the drives, `PRIO - 1`: each answers the plant's sample within the
//!   period it was published in, or the plant holds its last torque (a
//!   miss). They run only after the plant has published, so below it they
//!   never delay it, and above everything else they answer first.
//! - the supervisor, `PRIO - 2`: its reference reaches the drives
//!   `supervisor_delay_steps` periods later, so it has more slack than a
//!   drive's answer (none at a delay of 0, where it is still one level
//!   below: the drives wait for it within the step).
//! - the logger, `PRIO - 3`, lowest of the run but above every SCHED_OTHER
//!   process: it is throughput, not latency (its buffers hold seconds of
//!   samples), so it comes after every control process, which preempt its
//!   Parquet bursts at once. At SCHED_OTHER it shares the cores with the
//!   machine's load on equal terms: measured under `stress-ng --cpu 2
//!   --cpu-load 60` on the 2-core VM (with other builds running), it fell
//!   500 ms behind twice in a manoeuvre, was reset, and half the samples
//!   were lost.
//!
//! Every process of a real-time run, under every policy, sets its timer
//! slack to 1 ns (the default 50 us is most of a SCHED_OTHER wake-up's
//! lateness), pre-faults its stack and locks its memory (mlockall
//! MCL_CURRENT | MCL_FUTURE), where memory can be locked without a limit.
//!
//! Under a real-time policy the orchestrator also holds a CPU wake-up
//! latency request of 0 us (PM QoS, `/dev/cpu_dma_latency`) for as long as
//! it runs, as cyclictest does by default: an idle CPU then polls instead of
//! halting. Measured on the 2-vCPU VM (quiet, `savgs run --mode realtime
//! --sched fifo`), the plant's wake-up p50 / p99 went from 41-44 / 290 us
//! without it to 22 / 61 us with it, cyclictest's own 22 / 47 us. Under
//! SCHED_OTHER nothing is requested, and `savgs jitter` runs cyclictest with
//! `--laptop` so that its baseline makes no request either.

use crate::error::Error;
use crate::role::Role;
use savgs_shell::rt::{self, Policy, Sched};
use std::ffi::OsString;

/// The plant's priority when `--sched fifo` or `rr` names none: above the
/// kernel's threaded interrupts (50 on PREEMPT_RT), below its own per-CPU
/// threads at 99, as cyclictest is usually run.
pub const DEFAULT_PRIORITY: i32 = 80;

/// Timer slack of every process of a real-time run [ns].
pub const TIMER_SLACK_NS: u64 = 1;

/// The CPU wake-up latency requested under a real-time policy [us].
pub const CPU_WAKEUP_LATENCY_US: u32 = 0;

/// The request, held until the orchestrator exits (closing the file ends it).
static WAKEUP_LATENCY_REQUEST: std::sync::OnceLock<std::fs::File> = std::sync::OnceLock::new();

/// Makes the request once for this process; later calls keep the first.
fn hold_wakeup_latency(s: Sched) -> Result<(), Error> {
    if WAKEUP_LATENCY_REQUEST.get().is_some() {
        return Ok(());
    }
    let f = rt::request_cpu_wakeup_latency(CPU_WAKEUP_LATENCY_US as i32).map_err(|e| Error::Argument {
        arg: "--sched",
        message: format!(
            "{s}: cannot request a CPU wake-up latency of {CPU_WAKEUP_LATENCY_US} us from {} ({e}): a real-time policy runs with it \
             (without it an idle CPU halts, and a wake-up on this kind of VM comes some 20 us later). It needs write access to that \
             device (root, or a udev rule giving your group write access); or leave --sched out to run at SCHED_OTHER. Nothing was written or started",
            rt::CPU_DMA_LATENCY
        ),
    })?;
    let _ = WAKEUP_LATENCY_REQUEST.set(f);
    Ok(())
}

/// Parses `--sched`: other, fifo[:PRIO], rr[:PRIO] (PRIO: the plant's).
pub fn parse_sched(s: &str) -> Result<Sched, String> {
    let sched = Sched::parse(s, DEFAULT_PRIORITY)?;
    if sched.policy.is_realtime() && sched.priority < 4 {
        return Err(format!(
            "`{s}`: the plant's priority must be at least 4 (the drives run at PRIO-1, the supervisor at PRIO-2, the logger at PRIO-3)"
        ));
    }
    Ok(sched)
}

/// Each role's policy and priority in a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct Roles {
    #[serde(serialize_with = "as_text")]
    pub plant: Sched,
    #[serde(serialize_with = "as_text")]
    pub drive: Sched,
    #[serde(serialize_with = "as_text")]
    pub supervisor: Sched,
    #[serde(serialize_with = "as_text")]
    pub logger: Sched,
}

fn as_text<S: serde::Serializer>(s: &Sched, ser: S) -> Result<S::Ok, S::Error> {
    ser.collect_str(s)
}

impl Roles {
    /// The order derived above, from the plant's priority.
    pub fn of(requested: Sched) -> Roles {
        let at =
            |d: i32| if requested.policy.is_realtime() { Sched { policy: requested.policy, priority: requested.priority - d } } else { Sched::OTHER };
        Roles { plant: at(0), drive: at(1), supervisor: at(2), logger: at(3) }
    }

    /// The policy and priority of a role's process.
    pub fn of_role(&self, role: Role) -> Sched {
        match role {
            Role::Plant => self.plant,
            Role::Drive(_) => self.drive,
            Role::Supervisor => self.supervisor,
            Role::Logger => self.logger,
        }
    }
}

/// How a real-time run's processes are conditioned (jitter.json and
/// summary.json key `realtime`).
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct RtPlan {
    /// `other`, `fifo` or `rr`.
    pub policy: String,
    /// `--sched` as resolved: `other`, `fifo:80`.
    pub sched: String,
    pub priorities: Roles,
    /// Every process locked its memory (mlockall MCL_CURRENT | MCL_FUTURE)
    /// after pre-faulting its stack.
    pub memory_locked: bool,
    /// Every process's timer slack [ns].
    pub timer_slack_ns: u64,
    /// The CPU wake-up latency held for the run (PM QoS,
    /// /dev/cpu_dma_latency) [us]; None: no request (SCHED_OTHER).
    pub cpu_wakeup_latency_us: Option<u32>,
    /// The CPU the plant, the drives and the supervisor share, and the
    /// logger stays off (preset
    /// `sim.realtime_placement = "one-cpu"`, see [`RtPlan::placed`]); None:
    /// where `--pin-cpu` or the kernel puts them.
    pub control_cpu: Option<usize>,
}

impl RtPlan {
    /// Checks `requested` against what the kernel allows this process and
    /// its children, without changing anything: a refused real-time policy
    /// or memory lock is an error naming `--sched`, the limit and how to
    /// grant it (exit 2). SCHED_OTHER always runs; its memory is locked
    /// where it can be, and said on stderr where it cannot.
    pub fn resolve(requested: Sched) -> Result<RtPlan, Error> {
        let lockable = rt::memory_lockable();
        if requested.policy.is_realtime() {
            if let Err(e) = rt::probe_sched(requested) {
                return Err(Error::Argument { arg: "--sched", message: refusal(requested, &e) });
            }
            if !lockable {
                return Err(Error::Argument { arg: "--sched", message: memlock_refusal(requested) });
            }
            hold_wakeup_latency(requested)?;
        } else if !lockable {
            eprintln!(
                "savgs: note: the processes' memory is not locked: {} (a real-time policy would refuse to run so; SCHED_OTHER runs unlocked, memory_locked = false in summary.json)",
                memlock_state()
            );
        }
        Ok(RtPlan::new(requested, lockable))
    }

    /// SCHED_OTHER without a check (commands without `--sched`): memory
    /// locked where it can be.
    pub fn other() -> RtPlan {
        RtPlan::new(Sched::OTHER, rt::memory_lockable())
    }

    fn new(requested: Sched, memory_locked: bool) -> RtPlan {
        RtPlan {
            policy: requested.policy.name().to_string(),
            sched: requested.to_string(),
            priorities: Roles::of(requested),
            memory_locked,
            timer_slack_ns: TIMER_SLACK_NS,
            cpu_wakeup_latency_us: requested.policy.is_realtime().then_some(CPU_WAKEUP_LATENCY_US),
            control_cpu: None,
        }
    }

    /// The plan with its control CPU: under a real-time policy, with
    /// `placement` one-cpu, no `--pin-cpu` and more than one CPU allowed,
    /// the last CPU this process may use (a stall of one vCPU then stops
    /// the control loop together instead of splitting it; sim.toml has the
    /// measurement). Otherwise none. Idempotent.
    pub fn placed(mut self, pin_cpu: Option<usize>, placement: savgs_config::sim::RealtimePlacement) -> RtPlan {
        let cpus = crate::cli::available_cpus();
        self.control_cpu = match placement {
            savgs_config::sim::RealtimePlacement::OneCpu if self.priorities.plant.policy.is_realtime() && pin_cpu.is_none() && cpus.len() > 1 => {
                cpus.last().copied()
            }
            _ => None,
        };
        self
    }

    /// The plant's policy and priority (cyclictest's in `savgs jitter`).
    pub fn plant(&self) -> Sched {
        self.priorities.plant
    }

    /// The arguments that condition the process of `role`.
    pub fn process_args(&self, role: Role) -> Vec<OsString> {
        let mut a: Vec<OsString> = vec!["--sched".into(), self.priorities.of_role(role).to_string().into()];
        // The control processes on the control CPU; the logger (which takes
        // no --cpu) off it, on the others.
        if let Some(cpu) = self.control_cpu {
            let flag = if role == Role::Logger { "--avoid-cpu" } else { "--cpu" };
            a.extend([flag.into(), cpu.to_string().into()]);
        }
        a.extend(["--timer-slack-ns".into(), self.timer_slack_ns.to_string().into()]);
        if self.memory_locked {
            a.push("--lock-memory".into());
        }
        a
    }

    /// One line for reports: `SCHED_FIFO (plant 80, drives 79, supervisor 78, logger 77), memory locked, timer slack 1 ns`.
    pub fn describe(&self) -> String {
        let p = &self.priorities;
        let policy = if p.plant.policy == Policy::Other {
            "SCHED_OTHER (every process)".to_string()
        } else {
            format!(
                "{} (plant {}, drives {}, supervisor {}, logger {})",
                p.plant.policy.kernel_name(),
                p.plant.priority,
                p.drive.priority,
                p.supervisor.priority,
                p.logger.priority
            )
        };
        let latency = match self.cpu_wakeup_latency_us {
            Some(us) => format!(", CPU wake-up latency {us} us requested"),
            None => String::new(),
        };
        let placement = match self.control_cpu {
            Some(c) => format!(", plant, drives and supervisor on CPU {c}"),
            None => String::new(),
        };
        format!(
            "{policy}, memory {}, timer slack {} ns{latency}{placement}",
            if self.memory_locked { "locked" } else { "not locked" },
            self.timer_slack_ns
        )
    }
}

/// `--sched` of a command in `mode`: resolved (checked) in real time; an
/// error for a real-time policy in another mode; None for SCHED_OTHER
/// outside real time (nothing is conditioned there).
pub fn resolve_for(mode: crate::cli::Mode, requested: Sched) -> Result<Option<RtPlan>, Error> {
    match mode {
        crate::cli::Mode::Realtime => RtPlan::resolve(requested).map(Some),
        _ if requested.policy.is_realtime() => Err(Error::Argument {
            arg: "--sched",
            message: format!("{requested}: a scheduling policy is for --mode realtime; {} runs are not paced by the clock", mode.name()),
        }),
        _ => Ok(None),
    }
}

/// The user this process runs as, for the limits.conf line.
fn user() -> String {
    // SAFETY: getpwuid returns a pointer into static storage or null; the
    // name is copied out at once, on this one thread.
    let name = unsafe {
        let pw = libc::getpwuid(libc::geteuid());
        if pw.is_null() || (*pw).pw_name.is_null() {
            None
        } else {
            Some(std::ffi::CStr::from_ptr((*pw).pw_name).to_string_lossy().into_owned())
        }
    };
    name.or_else(|| std::env::var("USER").ok()).filter(|u| !u.is_empty()).unwrap_or_else(|| "USER".into())
}

fn memlock_state() -> String {
    format!(
        "RLIMIT_MEMLOCK is {} (`ulimit -l`) and this process does not hold CAP_IPC_LOCK",
        rt::soft_limit(libc::RLIMIT_MEMLOCK).map_or("unlimited".to_string(), |v| format!("{} KiB", v / 1024))
    )
}

/// Why the kernel refused `s`, and how to grant it.
fn refusal(s: Sched, e: &std::io::Error) -> String {
    let limit = rt::soft_limit(libc::RLIMIT_RTPRIO);
    let limit_text = limit.map_or("unlimited".to_string(), |v| v.to_string());
    let why = if rt::has_capability(rt::CAP_SYS_NICE) {
        "although this process holds CAP_SYS_NICE: its cgroup may have no real-time budget (cpu.rt_runtime_us of 0 with CONFIG_RT_GROUP_SCHED)"
            .to_string()
    } else {
        format!("this process does not hold CAP_SYS_NICE and its RLIMIT_RTPRIO is {limit_text} (`ulimit -r`), which must be at least the plant's priority {}", s.priority)
    };
    format!(
        "{s}: the kernel refused {} at priority {} ({e}): {why}. Grant it: `ulimit -r {}` in the shell that runs savgs (up to the hard limit, `ulimit -Hr`), \
         or for good a line `{} - rtprio {}` in /etc/security/limits.conf (then log in again), or run as root; \
         or leave --sched out to run at SCHED_OTHER. Nothing was written or started",
        s.policy.kernel_name(),
        s.priority,
        s.priority,
        user(),
        s.priority
    )
}

fn memlock_refusal(s: Sched) -> String {
    format!(
        "{s}: the processes' memory cannot be locked: {}; a real-time policy runs with every process's memory locked \
         (mlockall with MCL_FUTURE, which a finite limit would make fail later). Grant it: `ulimit -l unlimited` in the shell that runs savgs, \
         or for good a line `{} - memlock unlimited` in /etc/security/limits.conf (then log in again), or run as root. Nothing was written or started",
        memlock_state(),
        user()
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roles_in_the_derived_order() {
        let r = Roles::of(parse_sched("fifo").unwrap());
        assert_eq!((r.plant.priority, r.drive.priority, r.supervisor.priority), (DEFAULT_PRIORITY, DEFAULT_PRIORITY - 1, DEFAULT_PRIORITY - 2));
        assert_eq!(r.logger.priority, DEFAULT_PRIORITY - 3);
        assert_eq!(r.of_role(Role::Drive(savgs_config::Corner::RearLeft)), r.drive);
        let o = Roles::of(Sched::OTHER);
        assert!([o.plant, o.drive, o.supervisor, o.logger].iter().all(|s| *s == Sched::OTHER));
        assert!(parse_sched("rr:3").is_err());
        assert_eq!(parse_sched("rr:4").unwrap().priority, 4);
    }

    #[test]
    fn plan_arguments_and_json() {
        let plan = RtPlan::new(parse_sched("fifo:60").unwrap(), true);
        let args: Vec<String> = plan.process_args(Role::Supervisor).iter().map(|a| a.to_string_lossy().into_owned()).collect();
        assert_eq!(args, ["--sched", "fifo:58", "--timer-slack-ns", "1", "--lock-memory"]);
        let json = serde_json::to_value(&plan).unwrap();
        assert_eq!(json["priorities"]["plant"], "fifo:60");
        assert_eq!(json["priorities"]["logger"], "fifo:57");
        assert_eq!(json["timer_slack_ns"], 1);
        assert_eq!(json["cpu_wakeup_latency_us"], 0);
        assert!(plan.describe().ends_with("CPU wake-up latency 0 us requested"), "{}", plan.describe());
        let other = serde_json::to_value(RtPlan::new(Sched::OTHER, true)).unwrap();
        assert!(other["cpu_wakeup_latency_us"].is_null());
        // Placement: only under a real-time policy, one-cpu, and no --pin-cpu.
        use savgs_config::sim::RealtimePlacement::{OneCpu, Spread};
        let several = crate::cli::available_cpus().len() > 1;
        let p = RtPlan::new(parse_sched("fifo:60").unwrap(), true).placed(None, OneCpu);
        assert_eq!(p.control_cpu.is_some(), several);
        if let Some(c) = p.control_cpu {
            let a: Vec<String> =
                p.process_args(Role::Drive(savgs_config::Corner::FrontLeft)).iter().map(|a| a.to_string_lossy().into_owned()).collect();
            assert_eq!(a[2..4], ["--cpu".to_string(), c.to_string()]);
            let l: Vec<String> = p.process_args(Role::Logger).iter().map(|a| a.to_string_lossy().into_owned()).collect();
            assert!(!l.iter().any(|a| a == "--cpu"), "{l:?}");
            assert_eq!(l[2..4], ["--avoid-cpu".to_string(), c.to_string()]);
            assert!(p.describe().ends_with(&format!("on CPU {c}")), "{}", p.describe());
        }
        assert_eq!(p.clone().placed(None, OneCpu), p, "idempotent");
        assert_eq!(RtPlan::new(parse_sched("fifo:60").unwrap(), true).placed(Some(0), OneCpu).control_cpu, None);
        assert_eq!(RtPlan::new(parse_sched("fifo:60").unwrap(), true).placed(None, Spread).control_cpu, None);
        assert_eq!(RtPlan::new(Sched::OTHER, true).placed(None, OneCpu).control_cpu, None);
    }
}
