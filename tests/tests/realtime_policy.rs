//! `--sched`: a real-time policy for the processes, refused with exit 2
//! when the kernel would not grant it, and a whole manoeuvre under SCHED_FIFO
//! on a loaded machine. No time is asserted: only what was recorded, what
//! the kernel reports of each process, and that nothing is left behind.

mod common;

use common::*;
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

const LIMIT: Duration = Duration::from_secs(1800);

fn is_root() -> bool {
    // SAFETY: geteuid cannot fail.
    unsafe { libc::geteuid() == 0 }
}

/// `cmd` without the privilege to take a real-time policy: RLIMIT_RTPRIO
/// 0 (prlimit) and, for root, CAP_SYS_NICE out of the bounding set
/// (setpriv), since root's CAP_SYS_NICE overrides the limit.
fn unprivileged(args: &[&str]) -> Command {
    let mut c = Command::new("prlimit");
    c.arg("--rtprio=0");
    if is_root() {
        c.args(["setpriv", "--bounding-set=-sys_nice"]);
    }
    c.arg(bin("savgs")).args(args).current_dir(workspace());
    c
}

/// Processes of this session whose command name is `name` (as the kernel
/// keeps it: its first 15 bytes, `savgs-superviso`).
fn processes_named(name: &str) -> Vec<i32> {
    let name = &name[..name.len().min(15)];
    // SAFETY: getsid is harmless.
    let own = unsafe { libc::getsid(0) };
    let mut v = Vec::new();
    for e in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(pid) = e.file_name().to_string_lossy().parse::<i32>() else { continue };
        let comm = std::fs::read_to_string(format!("/proc/{pid}/comm")).unwrap_or_default();
        // SAFETY: as above.
        if comm.trim() == name && unsafe { libc::getsid(pid) } == own {
            v.push(pid);
        }
    }
    v
}

/// A refused `--sched fifo` (no CAP_SYS_NICE, RLIMIT_RTPRIO 0) exits 2
/// naming the option, the limit and how to grant it, before anything is
/// written or started, for each command that takes it.
#[test]
fn a_refused_policy_exits_2_writes_nothing_and_starts_nothing() {
    let _g = serial();
    // The drop of the privilege itself must work, or the test proves nothing.
    let probe = {
        let mut c = Command::new("prlimit");
        c.arg("--rtprio=0");
        if is_root() {
            c.args(["setpriv", "--bounding-set=-sys_nice"]);
        }
        c.args(["chrt", "-f", "10", "true"]).output().expect("prlimit, setpriv, chrt (util-linux) must be installed")
    };
    assert!(!probe.status.success(), "chrt -f 10 still works without CAP_SYS_NICE and with RLIMIT_RTPRIO 0: cannot test the refusal here");
    let before = iox_entries();
    let dir = TempDir::new("sched-refused");
    let out = dir.path().join("run");
    let o = out.to_str().unwrap();
    let cases: [&[&str]; 4] = [
        &["run", "--mode", "realtime", "--sched", "fifo", "--suspension", "savgs-offset", "--quiet", "--out", o],
        &["run", "--mode", "realtime", "--sched", "rr:20", "--suspension", "passive", "--quiet", "--out", o],
        &["jitter", "--sched", "fifo", "--load", "cpu", "--seconds", "2", "--out", o],
        &["fault", "--sched", "fifo:50", "--quiet", "--out", o],
    ];
    for args in cases {
        let r = unprivileged(args).output().unwrap();
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {err}");
        for says in ["--sched", "RLIMIT_RTPRIO is 0", "ulimit -r", "/etc/security/limits.conf", "rtprio", "Nothing was written or started"] {
            assert!(err.contains(says), "{args:?}: no `{says}` in: {err}");
        }
        if is_root() {
            assert!(err.contains("CAP_SYS_NICE"), "{args:?}: {err}");
        }
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?}: a run directory was made");
        for name in ["stress-ng", "cyclictest"] {
            assert!(processes_named(name).is_empty(), "{args:?}: {name} left running");
        }
        assert_clean(&before, &format!("{args:?}"));
    }
    // Memory that cannot be locked without a limit (no CAP_IPC_LOCK, a
    // finite RLIMIT_MEMLOCK) refuses a real-time policy the same way.
    if is_root() {
        let mut c = Command::new("prlimit");
        c.args(["--memlock=8388608", "setpriv", "--bounding-set=-ipc_lock"]).arg(bin("savgs"));
        c.args(["run", "--mode", "realtime", "--sched", "fifo", "--quiet", "--out", o]).current_dir(workspace());
        let r = c.output().unwrap();
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{err}");
        for says in
            ["--sched", "RLIMIT_MEMLOCK is 8192 KiB", "CAP_IPC_LOCK", "ulimit -l unlimited", "memlock unlimited", "Nothing was written or started"]
        {
            assert!(err.contains(says), "no `{says}` in: {err}");
        }
        assert!(!out.exists(), "a run directory was made");
        assert_clean(&before, "memlock refused");
    }
    // A policy outside real time is a bad argument too.
    let r = savgs(&["run", "--mode", "lockstep", "--sched", "fifo", "--quiet", "--out", o]).output().unwrap();
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "{err}");
    assert!(err.contains("--sched") && err.contains("--mode realtime"), "{err}");
    assert!(!out.exists());
}

/// (policy, rt priority) of a process from /proc/PID/stat (fields 41, 40).
fn sched_of(pid: i32) -> Option<(u32, u32)> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The command name may hold spaces: split after its closing parenthesis.
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    // rest starts at field 3 (state): field n is f[n - 3].
    Some((f.get(38)?.parse().ok()?, f.get(37)?.parse().ok()?))
}

fn locked_kib(pid: i32) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    status.lines().find_map(|l| l.strip_prefix("VmLck:")).and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
}

fn timer_slack_ns(pid: i32) -> Option<u64> {
    std::fs::read_to_string(format!("/proc/{pid}/timerslack_ns")).ok()?.trim().parse().ok()
}

/// Waits until every process of `run` is seen as `want` says: (name,
/// how many, (policy, priority) from /proc/PID/stat, timer slack [ns]),
/// each with locked memory; panics with what was last seen if the run ends
/// (or 2 min pass) first.
fn watch_conditioning(run: &mut Guarded, want: &[(&str, usize, (u32, u32), u64)]) {
    let t0 = Instant::now();
    let mut last = String::new();
    while t0.elapsed() < Duration::from_secs(120) && run.child.try_wait().unwrap().is_none() {
        let mut state = Vec::new();
        let mut ok = true;
        for &(name, count, policy, slack) in want {
            let pids = processes_named(name);
            ok &= pids.len() == count;
            for p in pids {
                let got = (sched_of(p), locked_kib(p), timer_slack_ns(p));
                ok &= got.0 == Some(policy) && got.1.is_some_and(|k| k > 0) && got.2 == Some(slack);
                state.push(format!("{name} {p}: (policy, priority) {:?}, VmLck {:?} kB, timer slack {:?} ns", got.0, got.1, got.2));
            }
        }
        if ok {
            return;
        }
        if !state.is_empty() {
            last = state.join("; ");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    panic!(
        "the run's processes were never all seen at their role's policy with locked memory and their timer slack; want {want:?}, last seen: {last}"
    );
}

/// A real-time run at the default SCHED_OTHER: every process with a 1 ns
/// timer slack and locked memory (as root), and summary.json says so.
#[test]
fn other_policy_processes_get_a_1_ns_slack_and_locked_memory() {
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new("sched-other");
    let out = dir.path().to_str().unwrap();
    let mut run = Guarded::spawn(
        savgs(&["run", "--mode", "realtime", "--suspension", "savgs", "--duration", "4", "--quiet", "--out", out]),
        "savgs run realtime other",
    );
    if is_root() {
        watch_conditioning(
            &mut run,
            &[("savgs-plant", 1, (0, 0), 1), ("savgs-drive", 4, (0, 0), 1), ("savgs-supervisor", 1, (0, 0), 1), ("savgs-logger", 1, (0, 0), 1)],
        );
    }
    let status = run.wait(LIMIT);
    assert!(status.success(), "exit status {status}");
    let s = read_json(&Path::new(out).join("savgs/summary.json"));
    let rt = &s["realtime"];
    assert_eq!(rt["policy"], "other", "{rt}");
    assert_eq!(rt["priorities"]["plant"], "other", "{rt}");
    assert_eq!(rt["timer_slack_ns"], 1, "{rt}");
    if is_root() {
        assert_eq!(rt["memory_locked"], true, "{rt}");
    }
    assert_clean(&before, "realtime other");
}

/// Manoeuvre 1 with SAVGS-offset in real time under SCHED_FIFO, with a
/// stress-ng load on every core started (and stopped) here: every sample
/// is recorded, the energy balance holds (max |E_err| < 3 J, as in
/// lock-step), no watchdog reset; and each process runs at its role's
/// policy and priority with its memory locked and a 1 ns timer slack.
#[test]
fn fifo_under_load_records_every_sample_of_a_whole_manoeuvre() {
    let _g = serial();
    assert_fifo_privilege();
    let before = iox_entries();
    let dir = TempDir::new("sched-fifo-load");
    let mut load = cpu_load();

    let out = dir.path().to_str().unwrap();
    let mut run = Guarded::spawn(
        savgs(&["run", "--mode", "realtime", "--sched", "fifo", "--suspension", "savgs-offset", "--quiet", "--out", out]),
        "savgs run --sched fifo under load",
    );
    // While it runs: what the kernel has of each process. A real-time
    // thread's timer slack reads 0 (the kernel gives it none).
    watch_conditioning(
        &mut run,
        &[("savgs-plant", 1, (1, 80), 0), ("savgs-drive", 4, (1, 79), 0), ("savgs-supervisor", 1, (1, 78), 0), ("savgs-logger", 1, (1, 77), 0)],
    );
    let status = run.wait(LIMIT);
    assert!(status.success(), "exit status {status}");
    assert!(load.child.try_wait().unwrap().is_none(), "the load ended before the run did");
    drop(load);

    let s = read_json(&Path::new(out).join("savgs-offset/summary.json"));
    let (expected, recorded) = (s["samples_expected"].as_u64().unwrap(), s["samples_recorded"].as_u64().unwrap());
    assert!(expected > 0);
    let e_err = s["energy_error_max_j"].as_f64().unwrap();
    let resets = s["processes_reset"].as_u64().unwrap();
    // All three at once, so that a failure shows every figure.
    assert!(
        recorded == expected && e_err < 3.0 && resets == 0,
        "samples recorded {recorded} of {expected} (want all), max |E_err| {e_err} J (want < 3), watchdog resets {resets} (want 0); \
         deadline misses {}, plant wake-up p99 {} us, max {} us; the run is kept in {}",
        s["deadline_misses"],
        s["rt_wake_late_p99_us"],
        s["rt_wake_late_max_us"],
        out
    );
    let rt = &s["realtime"];
    assert_eq!(rt["policy"], "fifo", "{rt}");
    assert_eq!(rt["priorities"]["plant"], "fifo:80", "{rt}");
    assert_eq!(rt["priorities"]["logger"], "fifo:77", "{rt}");
    assert_eq!(rt["memory_locked"], true, "{rt}");
    assert_eq!(rt["timer_slack_ns"], 1, "{rt}");
    assert_eq!(rt["cpu_wakeup_latency_us"], 0, "{rt}");
    // The control loop on one CPU (sim.realtime_placement = "one-cpu").
    let cpus = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    assert_eq!(rt["control_cpu"].is_u64(), cpus > 1, "{rt}");
    assert_clean(&before, "fifo under load");
}

/// `savgs jitter --sched fifo --load cpu`: cyclictest at the plant's policy
/// and priority with locked memory, the load's command line in jitter.json
/// and jitter.md, the histogram figure, and no load left running.
#[test]
fn jitter_records_the_policy_and_the_load() {
    let _g = serial();
    assert_fifo_privilege();
    let before = iox_entries();
    let dir = TempDir::new("sched-jitter");
    let mut child =
        Guarded::spawn(savgs(&["jitter", "--sched", "fifo", "--load", "cpu", "--seconds", "2", "--out", dir.path().to_str().unwrap()]), "jitter");
    let status = child.wait(LIMIT);
    assert!(status.success(), "exit status {status}");
    let j = read_json(&dir.path().join("jitter.json"));
    assert_eq!(j["realtime"]["sched"], "fifo:80", "{j}");
    assert_eq!(j["realtime"]["priorities"]["drive"], "fifo:79", "{j}");
    assert_eq!(j["realtime"]["timer_slack_ns"], 1, "{j}");
    assert_eq!(j["baseline_sched"], "fifo:80");
    let base = j["baseline_command"].as_str().unwrap();
    assert!(base.contains("--policy=fifo") && base.contains("-p80") && base.contains(" -m "), "{base}");
    // Both hold the same CPU wake-up latency request (cyclictest's default).
    assert!(!base.contains("--laptop"), "{base}");
    assert_eq!(j["realtime"]["cpu_wakeup_latency_us"], 0, "{j}");
    assert_eq!(j["load"], "cpu");
    let load = j["load_command"].as_str().unwrap();
    assert!(load.starts_with("stress-ng --cpu "), "{load}");
    assert_eq!(j["drive_longest_held_run"].as_array().unwrap().len(), 4, "{j}");
    let md = std::fs::read_to_string(dir.path().join("jitter.md")).unwrap();
    assert!(md.contains(load) && md.contains("SCHED_FIFO (plant 80, drives 79, supervisor 78, logger 77)"), "{md}");
    for f in ["fig-jitter-histogram.png", "fig-jitter-histogram.svg", "fig-jitter.png"] {
        assert!(dir.path().join(f).is_file(), "{f}");
    }
    assert!(processes_named("stress-ng").is_empty(), "stress-ng left running");
    assert_clean(&before, "jitter fifo cpu");
}
