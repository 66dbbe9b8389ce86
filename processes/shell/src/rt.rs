//! Wall-clock pacing, CPU pinning and a process's real-time conditioning
//! (libc): scheduling policy and priority, locked memory, a pre-faulted
//! stack and the timer slack. Only the real-time mode and the pinned/unpinned
//! tests use them; nothing here decides a simulated value.

use std::time::Duration;

/// A Linux scheduling policy for a real-time run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Policy {
    /// SCHED_OTHER: the default time-sharing class (no privilege needed).
    Other,
    /// SCHED_FIFO: fixed priority, runs until it blocks or a higher one wakes.
    Fifo,
    /// SCHED_RR: SCHED_FIFO with a time slice among equal priorities.
    Rr,
}

impl Policy {
    pub fn name(self) -> &'static str {
        match self {
            Policy::Other => "other",
            Policy::Fifo => "fifo",
            Policy::Rr => "rr",
        }
    }

    /// The kernel's name, for messages: `SCHED_FIFO`.
    pub fn kernel_name(self) -> &'static str {
        match self {
            Policy::Other => "SCHED_OTHER",
            Policy::Fifo => "SCHED_FIFO",
            Policy::Rr => "SCHED_RR",
        }
    }

    fn libc(self) -> libc::c_int {
        match self {
            Policy::Other => libc::SCHED_OTHER,
            Policy::Fifo => libc::SCHED_FIFO,
            Policy::Rr => libc::SCHED_RR,
        }
    }

    pub fn is_realtime(self) -> bool {
        self != Policy::Other
    }
}

/// A policy and its static priority (0 for SCHED_OTHER, 1..=99 otherwise):
/// `other`, `fifo:80`, `rr:80`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Sched {
    pub policy: Policy,
    pub priority: i32,
}

/// Highest static priority Linux gives SCHED_FIFO and SCHED_RR.
pub const RT_PRIORITY_MAX: i32 = 99;

impl Sched {
    pub const OTHER: Sched = Sched { policy: Policy::Other, priority: 0 };

    /// Parses `other`, `fifo[:PRIO]`, `rr[:PRIO]`; a real-time policy
    /// without a priority gets `default_priority`.
    pub fn parse(s: &str, default_priority: i32) -> Result<Sched, String> {
        let (name, prio) = match s.split_once(':') {
            Some((n, p)) => (n, Some(p)),
            None => (s, None),
        };
        let policy = match name.to_ascii_lowercase().as_str() {
            "other" => Policy::Other,
            "fifo" => Policy::Fifo,
            "rr" => Policy::Rr,
            _ => return Err(format!("`{s}`: expected other, fifo[:PRIO] or rr[:PRIO]")),
        };
        let priority = match (policy, prio) {
            (Policy::Other, None) => 0,
            (Policy::Other, Some(_)) => return Err(format!("`{s}`: SCHED_OTHER takes no priority (give `other`)")),
            (_, None) => default_priority,
            (_, Some(p)) => p.trim().parse::<i32>().map_err(|_| format!("`{s}`: the priority `{p}` is not a whole number"))?,
        };
        if policy.is_realtime() && !(1..=RT_PRIORITY_MAX).contains(&priority) {
            return Err(format!("`{s}`: the priority must be in 1..={RT_PRIORITY_MAX}"));
        }
        Ok(Sched { policy, priority })
    }
}

impl std::fmt::Display for Sched {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.policy {
            Policy::Other => f.write_str("other"),
            p => write!(f, "{}:{}", p.name(), self.priority),
        }
    }
}

impl std::str::FromStr for Sched {
    type Err = String;
    fn from_str(s: &str) -> Result<Sched, String> {
        // A process is always given its priority explicitly.
        Sched::parse(s, 0).and_then(|x| if x.policy.is_realtime() && x.priority == 0 { Err(format!("`{s}`: give the priority")) } else { Ok(x) })
    }
}

/// Sets the calling thread's scheduling policy and priority (threads it
/// starts later inherit them).
pub fn set_sched(s: Sched) -> Result<(), std::io::Error> {
    let param = libc::sched_param { sched_priority: s.priority };
    // SAFETY: pid 0 is the calling thread; param is a valid sched_param.
    if unsafe { libc::sched_setscheduler(0, s.policy.libc(), &param) } != 0 {
        return Err(std::io::Error::last_os_error());
    }
    Ok(())
}

/// The calling thread's policy and priority as the kernel has them.
pub fn current_sched() -> Result<Sched, std::io::Error> {
    // SAFETY: pid 0 is the calling thread; param is written by the kernel.
    let policy = unsafe { libc::sched_getscheduler(0) };
    if policy < 0 {
        return Err(std::io::Error::last_os_error());
    }
    let mut param = libc::sched_param { sched_priority: 0 };
    // SAFETY: as above.
    if unsafe { libc::sched_getparam(0, &mut param) } != 0 {
        return Err(std::io::Error::last_os_error());
    }
    let policy = match policy & !libc::SCHED_RESET_ON_FORK {
        libc::SCHED_FIFO => Policy::Fifo,
        libc::SCHED_RR => Policy::Rr,
        _ => Policy::Other,
    };
    Ok(Sched { policy, priority: param.sched_priority })
}

/// Whether the kernel lets this process take `s`: tried on a short-lived
/// thread of its own, so that nothing of this process changes. The kernel
/// decides (CAP_SYS_NICE, or a priority within RLIMIT_RTPRIO, and an RT
/// group budget if the cgroup has one); this only asks it.
pub fn probe_sched(s: Sched) -> Result<(), std::io::Error> {
    std::thread::spawn(move || set_sched(s)).join().unwrap_or_else(|_| Err(std::io::Error::other("probe thread panicked")))
}

/// A resource limit's soft value (None: unlimited).
pub fn soft_limit(resource: libc::__rlimit_resource_t) -> Option<u64> {
    let mut r = libc::rlimit { rlim_cur: 0, rlim_max: 0 };
    // SAFETY: r is a valid rlimit to write to.
    if unsafe { libc::getrlimit(resource, &mut r) } != 0 || r.rlim_cur == libc::RLIM_INFINITY {
        return None;
    }
    Some(r.rlim_cur)
}

/// Whether the calling thread's effective capability set holds `cap` (from
/// /proc/self/status; false if it cannot be read).
pub fn has_capability(cap: u32) -> bool {
    let Ok(text) = std::fs::read_to_string("/proc/thread-self/status").or_else(|_| std::fs::read_to_string("/proc/self/status")) else {
        return false;
    };
    text.lines()
        .find_map(|l| l.strip_prefix("CapEff:"))
        .and_then(|v| u64::from_str_radix(v.trim(), 16).ok())
        .is_some_and(|mask| cap < 64 && mask & (1u64 << cap) != 0)
}

/// CAP_IPC_LOCK (linux/capability.h).
pub const CAP_IPC_LOCK: u32 = 14;
/// CAP_SYS_NICE (linux/capability.h).
pub const CAP_SYS_NICE: u32 = 23;

/// Whether all of this process's memory, present and future, can be locked
/// without a limit to run into: CAP_IPC_LOCK, or an unlimited
/// RLIMIT_MEMLOCK. A finite limit is not enough: with MCL_FUTURE every later
/// allocation past it would fail.
pub fn memory_lockable() -> bool {
    has_capability(CAP_IPC_LOCK) || soft_limit(libc::RLIMIT_MEMLOCK).is_none()
}

/// The kernel's PM QoS device for the CPUs' wake-up latency.
pub const CPU_DMA_LATENCY: &str = "/dev/cpu_dma_latency";

/// Asks the kernel to keep every CPU's wake-up latency at or below `us`
/// microseconds (PM QoS, `/dev/cpu_dma_latency`) for as long as the returned
/// file stays open: with 0 an idle CPU polls instead of halting, so a timer
/// wakes its thread without the exit from a halt (on this VM's `haltpoll`
/// idle driver a halted vCPU adds some 20 us to every wake-up). cyclictest
/// makes the same request unless given `--laptop`. Root only by default.
pub fn request_cpu_wakeup_latency(us: i32) -> std::io::Result<std::fs::File> {
    use std::io::Write;
    let mut f = std::fs::OpenOptions::new().write(true).open(CPU_DMA_LATENCY)?;
    f.write_all(&us.to_ne_bytes())?;
    Ok(f)
}

/// The CPUs this process may run on (its affinity mask), ascending.
pub fn allowed_cpus() -> Vec<usize> {
    // SAFETY: a zeroed cpu_set_t is a valid empty set; sched_getaffinity
    // writes at most its size.
    unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        if libc::sched_getaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &mut set) != 0 {
            return Vec::new();
        }
        (0..libc::CPU_SETSIZE as usize).filter(|&c| libc::CPU_ISSET(c, &set)).collect()
    }
}

/// Bytes of stack touched by [`prefault_stack`]: far more than the control
/// loops use (they do not recurse), little against the 8 MiB main stack.
pub const PREFAULT_STACK_BYTES: usize = 512 * 1024;

/// Touches `PREFAULT_STACK_BYTES` of the stack below the caller, so that
/// its pages are present (and, after mlockall, locked) before the loop runs:
/// no page fault on a deeper call later.
#[inline(never)]
pub fn prefault_stack() {
    let mut buf = [0u8; PREFAULT_STACK_BYTES];
    for i in (0..PREFAULT_STACK_BYTES).step_by(4096) {
        // SAFETY: i is inside buf; a volatile write keeps the loop.
        unsafe { std::ptr::write_volatile(buf.as_mut_ptr().add(i), 1) };
    }
    std::hint::black_box(&buf);
}

/// How a process conditions itself for a real-time run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Conditioning {
    pub sched: Sched,
    /// mlockall(MCL_CURRENT | MCL_FUTURE), after pre-faulting the stack.
    pub lock_memory: bool,
    /// PR_SET_TIMERSLACK [ns]; None keeps the inherited slack (50 us by
    /// default). Real-time policies have none whatever is set.
    pub timer_slack_ns: Option<u64>,
    /// A CPU to stay off (the control loop's, for the logger), if the
    /// process may run on others.
    pub avoid_cpu: Option<usize>,
}

impl Conditioning {
    /// Applies it to the calling thread (and the process's memory): first
    /// the timer slack, then the stack and the memory lock, then the policy.
    pub fn apply(&self) -> Result<(), String> {
        if let Some(ns) = self.timer_slack_ns {
            // SAFETY: prctl with PR_SET_TIMERSLACK and a value has no memory effects.
            if unsafe { libc::prctl(libc::PR_SET_TIMERSLACK, ns as libc::c_ulong, 0, 0, 0) } != 0 {
                return Err(format!("cannot set the timer slack to {ns} ns: {}", std::io::Error::last_os_error()));
            }
        }
        if self.lock_memory {
            prefault_stack();
            // SAFETY: mlockall with valid flags has no memory-safety effects.
            if unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) } != 0 {
                let e = std::io::Error::last_os_error();
                return Err(format!(
                    "cannot lock its memory (mlockall): {e}; RLIMIT_MEMLOCK is {} (`ulimit -l`), CAP_IPC_LOCK {}",
                    soft_limit(libc::RLIMIT_MEMLOCK).map_or("unlimited".to_string(), |v| format!("{} KiB", v / 1024)),
                    if has_capability(CAP_IPC_LOCK) { "held" } else { "not held" }
                ));
            }
        }
        if let Some(cpu) = self.avoid_cpu {
            avoid_cpu(cpu)?;
        }
        if self.sched != Sched::OTHER {
            set_sched(self.sched).map_err(|e| format!("cannot take {} priority {}: {e}", self.sched.policy.kernel_name(), self.sched.priority))?;
        }
        Ok(())
    }
}

/// Takes `cpu` out of the calling thread's affinity, if another CPU is
/// left in it (otherwise nothing changes).
pub fn avoid_cpu(cpu: usize) -> Result<(), String> {
    let others: Vec<usize> = allowed_cpus().into_iter().filter(|&c| c != cpu).collect();
    if others.is_empty() {
        return Ok(());
    }
    // SAFETY: a zeroed cpu_set_t is a valid empty set; CPU_SET stays inside
    // it for CPUs below CPU_SETSIZE, which sched_getaffinity reported.
    unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        for c in others {
            libc::CPU_SET(c, &mut set);
        }
        if libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set) != 0 {
            return Err(format!("cannot leave CPU {cpu}: {}", std::io::Error::last_os_error()));
        }
    }
    Ok(())
}

/// `--sched`, `--lock-memory`, `--timer-slack-ns`: how the orchestrator
/// tells a process to condition itself for a real-time run.
#[derive(Debug, Clone, clap::Args)]
pub struct RtArgs {
    /// Scheduling policy and priority of this process: other, fifo:PRIO, rr:PRIO.
    #[arg(long, default_value = "other")]
    pub sched: Sched,
    /// mlockall(MCL_CURRENT | MCL_FUTURE) after pre-faulting the stack.
    #[arg(long)]
    pub lock_memory: bool,
    /// Timer slack [ns] (prctl PR_SET_TIMERSLACK); default: inherited.
    #[arg(long, value_name = "NS")]
    pub timer_slack_ns: Option<u64>,
    /// Stay off this CPU (the control loop's), where others are allowed.
    #[arg(long, value_name = "CPU")]
    pub avoid_cpu: Option<usize>,
}

impl RtArgs {
    pub fn conditioning(&self) -> Conditioning {
        Conditioning { sched: self.sched, lock_memory: self.lock_memory, timer_slack_ns: self.timer_slack_ns, avoid_cpu: self.avoid_cpu }
    }
}

/// Pins the calling process (all its future threads) to `cpu`.
pub fn pin_to_cpu(cpu: usize) -> Result<(), String> {
    pin_process_to_cpu(0, cpu).map_err(|e| e.to_string())
}

/// Pins process `pid` (0: the calling one) to `cpu`.
pub fn pin_process_to_cpu(pid: libc::pid_t, cpu: usize) -> std::io::Result<()> {
    if cpu >= libc::CPU_SETSIZE as usize {
        return Err(std::io::Error::new(std::io::ErrorKind::InvalidInput, format!("CPU index out of range (CPU_SETSIZE {})", libc::CPU_SETSIZE)));
    }
    // SAFETY: the cpu_set_t is zeroed then filled by the libc macros; the
    // pointer and size passed to sched_setaffinity describe it exactly.
    unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        libc::CPU_ZERO(&mut set);
        libc::CPU_SET(cpu, &mut set);
        if libc::sched_setaffinity(pid, std::mem::size_of::<libc::cpu_set_t>(), &set) != 0 {
            return Err(std::io::Error::last_os_error());
        }
    }
    Ok(())
}

/// A CLOCK_MONOTONIC instant [ns].
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct MonoNs(pub u64);

impl MonoNs {
    pub fn now() -> MonoNs {
        let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
        // SAFETY: ts is a valid timespec to write to.
        unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
        MonoNs(ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64)
    }

    pub fn saturating_sub(self, earlier: MonoNs) -> Duration {
        Duration::from_nanos(self.0.saturating_sub(earlier.0))
    }
}

impl std::ops::Add<Duration> for MonoNs {
    type Output = MonoNs;

    fn add(self, d: Duration) -> MonoNs {
        MonoNs(self.0 + d.as_nanos() as u64)
    }
}

/// Sleeps until `t` with clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME),
/// resuming after signals until `t` has passed or `interrupted()` says stop.
pub fn sleep_until(t: MonoNs, mut interrupted: impl FnMut() -> bool) {
    let ts = libc::timespec { tv_sec: (t.0 / 1_000_000_000) as libc::time_t, tv_nsec: (t.0 % 1_000_000_000) as libc::c_long };
    loop {
        // SAFETY: ts is a valid timespec; the remaining-time pointer may be null with TIMER_ABSTIME.
        let rc = unsafe { libc::clock_nanosleep(libc::CLOCK_MONOTONIC, libc::TIMER_ABSTIME, &ts, std::ptr::null_mut()) };
        if rc != libc::EINTR || interrupted() {
            return;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sleep_until_reaches_the_instant() {
        let t = MonoNs::now() + Duration::from_millis(2);
        sleep_until(t, || false);
        assert!(MonoNs::now() >= t);
    }

    #[test]
    fn sched_parses_and_prints() {
        assert_eq!(Sched::parse("other", 80), Ok(Sched::OTHER));
        assert_eq!(Sched::parse("fifo", 80), Ok(Sched { policy: Policy::Fifo, priority: 80 }));
        assert_eq!(Sched::parse("RR:7", 80), Ok(Sched { policy: Policy::Rr, priority: 7 }));
        for bad in ["fifo:0", "fifo:100", "fifo:x", "other:3", "deadline", ""] {
            assert!(Sched::parse(bad, 80).is_err(), "{bad}");
        }
        let s: Sched = "fifo:79".parse().unwrap();
        assert_eq!(s.to_string(), "fifo:79");
        assert!("fifo".parse::<Sched>().is_err(), "a process is given its priority");
    }

    #[test]
    fn other_with_slack_applies_without_privilege() {
        // On a thread of its own: the slack is per thread.
        let r = std::thread::spawn(|| {
            Conditioning { sched: Sched::OTHER, lock_memory: false, timer_slack_ns: Some(1), avoid_cpu: None }.apply()?;
            // SAFETY: PR_GET_TIMERSLACK returns the slack.
            Ok::<i32, String>(unsafe { libc::prctl(libc::PR_GET_TIMERSLACK, 0, 0, 0, 0) })
        })
        .join()
        .unwrap();
        assert_eq!(r, Ok(1));
        assert_eq!(current_sched().unwrap(), Sched::OTHER);
    }

    #[test]
    fn bad_cpu_is_an_error() {
        assert!(pin_to_cpu(libc::CPU_SETSIZE as usize + 1).is_err());
    }
}
