//! The process pipeline: spawn the logger, supervisor, four drives and the
//! plant for one case, hold a readiness barrier, start, supervise, stop, and
//! clean every iceoryx2 resource of the run.
//!
//! Supervision (docs/architecture.md, "Supervision"): a drive, the supervisor or the
//! logger that dies is restarted with the next incarnation, at most
//! `max_restarts` (sim.toml) times each; past that a drive's corner stays
//! unpowered and the supervisor's references stop for the rest of the run,
//! and a logger fails the run. Meanwhile the plant runs the dead drive's
//! corner passive (the link reverts to rotation 0) and the drives ramp to 0
//! without references; the restarted process joins the running exchange
//! (bumpless: a drive starts from the measured link angle). The logger
//! records the lost span as a gap. A dead plant ends the run with an error
//! and the log up to the loss.

use crate::analysis::RunMeta;
use crate::cli::Mode;
use crate::error::Error;
use crate::paths;
use crate::runner::{sample_counts, CaseOutcome, CaseSpec, Fault};
use savgs_config::Corner;
use savgs_ipc_types::{ProcessState, SenderId};
use savgs_logger::Manifest;
use savgs_shell::{cleanup_run, cleanup_stale_domains, ChildProcess, Launcher, RunControl, RunControlError, RunId};
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::ExitStatus;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

/// Time a child gets to flush after SIGTERM before it is killed.
const GRACE: Duration = Duration::from_secs(5);

/// One process of the case.
struct Proc {
    /// `plant`, `drive RL`, ...: names it in messages and in its log file.
    who: String,
    bin: &'static str,
    sender: SenderId,
    /// Arguments less `--incarnation`.
    args: Vec<OsString>,
    log: PathBuf,
    incarnation: u32,
    restarts: u32,
    child: ChildProcess,
    /// Set once it exited and was dealt with.
    done: Option<ExitStatus>,
}

impl Proc {
    fn spawn(launcher: &Launcher, bin: &str, args: &[OsString], incarnation: u32, log: &Path) -> Result<ChildProcess, String> {
        let mut a = args.to_vec();
        a.extend(["--incarnation".into(), incarnation.to_string().into()]);
        launcher.spawn_logged(bin, &a, log).map_err(|e| e.to_string())
    }

    /// The last lines the process wrote.
    fn tail(&self) -> String {
        let text = std::fs::read_to_string(&self.log).unwrap_or_default();
        let lines: Vec<&str> = text.lines().rev().take(3).collect();
        lines.into_iter().rev().collect::<Vec<_>>().join(" / ")
    }
}

/// All processes of a case; on drop every one still running gets SIGTERM,
/// then SIGKILL after [`GRACE`] (the logger closes its open segment).
struct Procs(Vec<Proc>);

impl Procs {
    fn all_exited(&mut self) -> bool {
        self.0.iter_mut().all(|p| p.done.is_some() || matches!(p.child.try_wait(), Ok(Some(_))))
    }

    fn shutdown(&mut self, grace: Duration) {
        for p in &mut self.0 {
            if matches!(p.child.try_wait(), Ok(None)) {
                let _ = p.child.terminate();
            }
        }
        let t0 = Instant::now();
        for p in &mut self.0 {
            let left = grace.saturating_sub(t0.elapsed());
            if !matches!(p.child.wait_timeout(left), Ok(Some(_))) {
                let _ = p.child.kill();
            }
        }
    }
}

impl Drop for Procs {
    fn drop(&mut self) {
        self.shutdown(GRACE);
    }
}

/// The processes of a case, in start order (the logger first, so that it
/// subscribes before any sample exists; the plant, time master, last).
fn roster(spec: &CaseSpec) -> Vec<(&'static str, SenderId, Option<Corner>)> {
    let mut v = vec![("savgs-logger", SenderId::Logger, None)];
    if spec.suspension.is_active() {
        v.push(("savgs-supervisor", SenderId::Supervisor, None));
        for c in Corner::ALL {
            v.push(("savgs-drive", SenderId::drive(c as usize).expect("corner"), Some(c)));
        }
    }
    v.push(("savgs-plant", SenderId::Plant, None));
    v
}

fn who(name: &str, corner: Option<Corner>) -> String {
    match corner {
        Some(c) => format!("drive {c}"),
        None => name.trim_start_matches("savgs-").to_string(),
    }
}

/// Pins process `pid` (0: this one) to `cpu`.
pub(crate) fn pin(pid: libc::pid_t, cpu: usize) -> std::io::Result<()> {
    // SAFETY: a zeroed cpu_set_t is the empty set; CPU_SET and
    // sched_setaffinity only read and write that local set.
    unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        libc::CPU_SET(cpu, &mut set);
        if libc::sched_setaffinity(pid, std::mem::size_of::<libc::cpu_set_t>(), &set) != 0 {
            return Err(std::io::Error::last_os_error());
        }
    }
    Ok(())
}

/// Once per orchestrator: removes what runs whose orchestrator was killed
/// left of their iceoryx2 domains (docs/architecture.md, "Domains and
/// cleanup"). Domains changed within the last minute are
/// left alone: they may belong to a run that is starting.
fn remove_stale_domains_once() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| match cleanup_stale_domains(Duration::from_secs(60)) {
        Ok(v) if !v.is_empty() => {
            let list: Vec<String> = v.iter().map(|d| d.to_string()).collect();
            eprintln!("savgs: removed the iceoryx2 leftovers of {} earlier run(s) that did not end cleanly: {}", v.len(), list.join("; "));
        }
        Ok(_) => {}
        Err(e) => eprintln!("savgs: could not check for leftovers of earlier runs: {e}"),
    });
}

/// Runs the case through the processes (with `spec.null_model`: the
/// benchmark floor, the same exchange without physics).
pub fn run(spec: &CaseSpec) -> Result<CaseOutcome, Error> {
    remove_stale_domains_once();
    let run = RunId::new(&paths::new_run_id(spec.suspension.name())).map_err(|e| spec.err(e))?;
    let mut external_pids = Vec::new();
    let mut control = RunControl::open(&run).map_err(|e| spec.err(format!("orchestrator: {e}")))?;
    // A drive on another host: its domain and the tunnels (docs/remote.md).
    let mut remote = None;
    // On another machine (`drive:FL@ENDPOINT`) the drive's domain is that
    // machine's, cleaned up there by `savgs remote-host`.
    let remote_run = spec.remote.as_ref().filter(|r| r.listen.is_none()).and_then(|r| run.on_host(crate::remote::host_of(r.corner)).ok());
    let result = match spec.remote.as_ref().map(|r| crate::remote::Remote::start(spec, &run, r)).transpose() {
        Ok(r) => {
            remote = r;
            run_inner(spec, &run, &mut control, &mut external_pids, remote.as_mut())
        }
        Err(e) => Err(e),
    };
    if result.is_err() && !external_pids.is_empty() {
        // A case that failed tells an external process to stop too.
        let _ = control.stop();
    }
    drop(control);
    // The tunnels stop and the held services close before both domains go.
    drop(remote);
    let remote_cleanup = remote_run.as_ref().map(cleanup_run);
    // An external process that joined closes its ports first: its node
    // would otherwise re-create what the cleanup removes.
    let t0 = Instant::now();
    while external_pids.iter().any(|&pid| crate::external::alive(pid)) && t0.elapsed() < GRACE {
        std::thread::sleep(Duration::from_millis(20));
    }
    // Whatever happened, nothing of the run may outlive it; but the domain
    // of an external process that still runs (hung, or ignoring the Stop)
    // is its own to hold: it goes with the next savgs run once that
    // process has ended (see `remove_stale_domains_once`).
    let cleanup = cleanup_run(&run);
    let outcome = result?;
    if let (Some(r), Some(c)) = (&remote_run, remote_cleanup) {
        c.map_err(|e| spec.err(format!("cleanup of run {} on host {}: {e}", r.as_str(), r.host().unwrap_or("?"))))?;
    }
    match cleanup {
        Err(savgs_shell::launch::CleanupError::StillRunning { .. }) if external_pids.iter().any(|&pid| crate::external::alive(pid)) => {
            let pids: Vec<String> = external_pids.iter().filter(|&&pid| crate::external::alive(pid)).map(|p| p.to_string()).collect();
            announce(
                spec,
                format!(
                    "case {}: the run's iceoryx2 domain (/dev/shm/{}*, {}) stays while the external process (pid {}) holds it; the next savgs run removes it once that process has ended",
                    spec.suspension.name(),
                    run.shm_prefix(),
                    run.iox_root().display(),
                    pids.join(", ")
                ),
            );
        }
        r => {
            r.map_err(|e| spec.err(format!("cleanup of run {}: {e}", run.as_str())))?;
        }
    }
    Ok(outcome)
}

/// `external_pids`: the processes of external roles that said hello, for
/// [`run`] to wait for before the cleanup.
fn run_inner(
    spec: &CaseSpec,
    run: &RunId,
    control: &mut RunControl,
    external_pids: &mut Vec<u32>,
    mut remote: Option<&mut crate::remote::Remote>,
) -> Result<CaseOutcome, Error> {
    let t0 = Instant::now();
    let log_dir = spec.log_dir();
    let launcher = Launcher::new().map_err(|e| spec.err(e))?;
    let mode = if spec.mode == Mode::Realtime { "realtime" } else { "lockstep" };
    // Real time: every process conditioned for it (policy, memory, slack).
    let rt = (spec.mode == Mode::Realtime)
        .then(|| spec.rt.clone().unwrap_or_else(crate::sched::RtPlan::other).placed(spec.pin_cpu, spec.preset.sim.realtime_placement));
    // Every process: the run, the preset, the case.
    let base: Vec<OsString> =
        vec!["--run-id".into(), run.as_str().into(), "--preset".into(), spec.preset_dir.into(), "--case".into(), spec.suspension.name().into()];
    // Each process's stdout and stderr: <case>/processes/<who>.log.
    let proc_dir = spec.case_dir.join("processes");
    std::fs::create_dir_all(&proc_dir).map_err(Error::io(&proc_dir))?;
    let mut procs = Procs(Vec::new());
    let mut externals: Vec<External> = Vec::new();
    // Lock-step: a fault in simulated time, run by the plant.
    let sim_faults: Vec<savgs_shell::protocol::SimFault> = match spec.mode {
        Mode::Lockstep => spec.faults.iter().filter_map(|f| f.sim_fault(spec.preset.sim.max_restarts)).collect(),
        _ => Vec::new(),
    };
    let remote_drive = remote.as_ref().map(|r| (r.corner, r.host()));
    let args_of = |bin: &str, corner: Option<Corner>| -> Vec<OsString> {
        let mut args = base.clone();
        if bin == "savgs-logger" {
            // The logger records steps 0..=steps; it takes no --cpu (pinned below).
            args.extend(["--out".into(), log_dir.clone().into(), "--expected-steps".into(), (spec.steps + 1).to_string().into()]);
        } else {
            args.extend([
                "--maneuver".into(),
                spec.maneuver_file.into(),
                "--mode".into(),
                mode.into(),
                "--steps".into(),
                spec.steps.to_string().into(),
            ]);
            if let Some(cpu) = spec.pin_cpu {
                args.extend(["--cpu".into(), cpu.to_string().into()]);
            }
            if spec.null_model {
                args.push("--null-model".into());
            }
            if let Some(c) = corner {
                args.extend(["--corner".into(), c.name().into()]);
                if let Some((_, host)) = remote_drive.filter(|&(rc, _)| rc == c) {
                    args.extend(["--host".into(), host.into()]);
                }
            }
            for f in &sim_faults {
                args.extend(["--sim-fault".into(), f.to_arg().into()]);
            }
        }
        if let Some(rt) = &rt {
            args.extend(rt.process_args(bin));
        }
        args
    };
    // A drive on another machine: its side answers the probe before any
    // process here starts (they wait for Start only startup_timeout_ms).
    let mut far_drive = None;
    if let Some(r) = remote.as_deref_mut().filter(|r| r.is_far()) {
        let c = r.corner;
        let command = r.await_far_host(spec, launcher.dir(), &args_of("savgs-drive", Some(c)))?;
        far_drive = Some((c, command, r.endpoint().to_string()));
    }
    for (bin, sender, corner) in roster(spec) {
        let args = args_of(bin, corner);
        let who = who(bin, corner);
        if spec.external.contains(&sender) {
            externals.push(External::announce(spec, run, sender, &launcher, &args, mode)?);
            continue;
        }
        if let Some((_, command, endpoint)) = far_drive.as_ref().filter(|(c, ..)| corner == Some(*c)) {
            externals.push(External::far(spec, sender, command, endpoint));
            continue;
        }
        let log = proc_dir.join(format!("{}.log", who.replace(' ', "-")));
        let child = Proc::spawn(&launcher, bin, &args, 1, &log).map_err(|e| spec.err(format!("{who}: {e}")))?;
        let p = Proc { who, bin, sender, args, log, incarnation: 1, restarts: 0, child, done: None };
        p.pin_logger(spec)?;
        procs.0.push(p);
    }
    let mut expected: Vec<SenderId> = procs.0.iter().map(|p| p.sender).collect();
    expected.extend(externals.iter().map(|x| x.sender));
    let startup = Duration::from_secs_f64(spec.preset.sim.startup_timeout_s);
    // In slices, so that a process that exits before it is ready (a bad
    // argument, a log directory it refuses) fails the case now, not at the
    // end of startup_timeout_ms.
    let t_ready = Instant::now();
    loop {
        let slice = startup.saturating_sub(t_ready.elapsed()).min(Duration::from_millis(100));
        let r = control.wait_ready(&expected, slice);
        note_external_pids(&externals, control, external_pids);
        let mut exited: Vec<String> = procs
            .0
            .iter_mut()
            .filter_map(|p| match p.child.try_wait() {
                Ok(Some(s)) => Some(format!("{} exited with {s}: {}", p.who, p.tail())),
                _ => None,
            })
            .collect();
        // An external process that said hello and ended before it was ready.
        for x in &externals {
            if let Some(pid) = x.pid(control).filter(|&pid| !crate::external::alive(pid)) {
                if control.latest(x.sender).is_none_or(|s| s.state == 0) {
                    exited.push(format!("the external {} (pid {pid}) ended before it was ready (see its own output)", x.who));
                }
            }
        }
        match r {
            Ok(()) => break,
            Err(RunControlError::NotReady { .. }) if exited.is_empty() && t_ready.elapsed() < startup => continue,
            Err(e) => {
                // An external process still waiting for Start leaves now.
                let _ = control.stop();
                let not_joined: Vec<&External> = externals.iter().filter(|x| control.latest(x.sender).is_none_or(|s| s.state == 0)).collect();
                let e = match e {
                    RunControlError::NotReady { missing, .. } if !exited.is_empty() => format!("not ready: {missing}"),
                    RunControlError::NotReady { .. } if exited.is_empty() && !not_joined.is_empty() => {
                        let x = not_joined[0];
                        if let Some(endpoint) = &x.far {
                            return Err(spec.err(format!(
                                "the {} answered the tunnel probe on {endpoint} but was not ready within startup_timeout_ms = {}: see the drive's log there (savgs remote-host names it)",
                                x.who,
                                savgs_config::num(startup.as_secs_f64() * 1e3),
                            )));
                        }
                        return Err(spec.err(format!(
                            "the external {} did not join within startup_timeout_ms = {}: start it with `{}` (its join file: {})",
                            x.who,
                            savgs_config::num(startup.as_secs_f64() * 1e3),
                            x.command,
                            x.join_file.display()
                        )));
                    }
                    RunControlError::NotReady { missing, .. } => {
                        format!("not ready after {}: {missing}", savgs_config::num(startup.as_secs_f64()) + " s")
                    }
                    e => e.to_string(),
                };
                return Err(spec
                    .err(format!("readiness barrier: {e}{}", if exited.is_empty() { String::new() } else { format!(" ({})", exited.join("; ")) })));
            }
        }
    }
    control.start().map_err(|e| spec.err(format!("start: {e}")))?;

    let mut interrupted = false;
    let mut stop_sent = false;
    let mut restarts = 0u64;
    let mut given_up = 0u64;
    let mut resets = 0u64;
    let mut faults: Vec<Fault> = spec.faults.clone();
    let mut fault_sent_after_step = None;
    let mut over_since: Option<Instant> = None;
    // Real time: the logger's last reported step and when it last moved.
    let mut logger_moved: Option<(u64, Instant)> = None;
    // How long a process may stay silent before it is reset, for the events.
    let deadline = format!("lockstep_deadline_ms = {}", savgs_config::num(spec.preset.sim.lockstep_deadline_s * 1e3));
    let watchdog = if spec.mode == Mode::Realtime {
        format!("realtime_watchdog_ms = {}", savgs_config::num(spec.preset.sim.realtime_watchdog_s * 1e3))
    } else {
        deadline.clone()
    };
    loop {
        // 20 ms: how soon a dead process is seen, and the plant told (below).
        control.wait(Duration::from_millis(20)).map_err(|e| spec.err(format!("status: {e}")))?;
        // The plant's status as of this wait: every check below reads it.
        let plant_status = control.latest(SenderId::Plant).copied();
        if let Some(s) = plant_status {
            if s.last_step != u64::MAX {
                spec.progress.set_position(s.last_step);
            }
        }
        let run_over = plant_status.is_some_and(|s| s.state == ProcessState::Finished as u32);
        // Ctrl-C reaches every process of the terminal's group at once: once
        // it is seen, children exiting (some before others notice) is the
        // stop, not a failure.
        if spec.stop.load(Ordering::SeqCst) && !stop_sent {
            interrupted = !run_over;
            let _ = control.stop();
            stop_sent = true;
        }
        // `savgs fault`: the signal, once the plant reports the fault's step.
        let due: Vec<Fault> = match plant_status {
            Some(ps) if !stop_sent && !run_over && ps.last_step != u64::MAX => faults.iter().copied().filter(|f| ps.last_step >= f.at_step).collect(),
            _ => Vec::new(),
        };
        faults.retain(|f| !due.contains(f));
        for f in due {
            if let Some(ps) = plant_status {
                if let Some(p) = procs.0.iter_mut().find(|p| p.sender == f.target && p.done.is_none()) {
                    p.child.signal(f.signal.signo()).map_err(|e| spec.err(format!("fault: cannot signal {}: {e}", p.who)))?;
                    fault_sent_after_step = fault_sent_after_step.or(Some(ps.last_step));
                    if !sim_faults.is_empty() && f.signal == crate::cli::FaultSignal::Stop {
                        // The plant holds until the target is gone: a hung
                        // one is reported once it is seen stopped (a killed
                        // one when its exit is seen, below).
                        wait_stopped(p).map_err(|e| spec.err(format!("fault: {}: {e}", p.who)))?;
                        control.source_lost(p.sender, p.incarnation).map_err(|e| spec.err(format!("telling the plant that {} hangs: {e}", p.who)))?;
                    }
                    announce(
                        spec,
                        format!(
                            "case {}: fault injected: {} to {} (incarnation {}) after plant step {}",
                            spec.suspension.name(),
                            f.signal.name(),
                            p.who,
                            p.incarnation,
                            ps.last_step
                        ),
                    );
                }
            }
        }
        // A drive or the supervisor that the plant declared lost (deadline
        // or real-time watchdog) while its process still runs is hung or
        // too slow; the plant ignores it until a higher incarnation
        // answers. Reset it, as a watchdog resets an ECU: SIGKILL here, and
        // the loop below restarts it like any process that died.
        //
        // The logger likewise. In lock-step the plant reports the logger it
        // waited a whole deadline for in vain. In real time the plant never
        // waits for it, so this loop watches it: a logger whose progress
        // has not moved for lockstep_deadline_ms while the plant ran more
        // than the back-pressure window ahead of it is stalled.
        let mut logger_stalled = false;
        if spec.mode == Mode::Realtime && !stop_sent && !run_over {
            if let (Some(ls), Some(ps)) = (control.latest(SenderId::Logger).copied(), plant_status) {
                let now = Instant::now();
                if logger_moved.is_none_or(|(s, _)| s != ls.last_step) {
                    logger_moved = Some((ls.last_step, now));
                }
                let (s, since) = logger_moved.expect("set above");
                let ahead = ps.last_step != u64::MAX && (s == u64::MAX || ps.last_step > s + savgs_shell::actors::LOG_WINDOW);
                if ahead && now - since > Duration::from_secs_f64(spec.preset.sim.lockstep_deadline_s) {
                    logger_stalled = procs.0.iter().any(|p| p.sender == SenderId::Logger && p.incarnation == ls.header.incarnation);
                    logger_moved = None;
                }
            }
        }
        if !stop_sent && !run_over {
            if let Some(ps) = plant_status {
                for p in &mut procs.0 {
                    // The incarnation the plant last gave up on, per role.
                    let lost = match p.sender {
                        SenderId::Supervisor => ps.lost_supervisor_incarnation,
                        SenderId::Logger => ps.logger_stalled_incarnation,
                        s => s.corner_index().map_or(0, |c| ps.lost_drive_incarnation[c]),
                    };
                    let why = if p.sender == SenderId::Logger && (lost == p.incarnation || logger_stalled) {
                        format!("stalled while still running (no progress for {deadline})")
                    } else if p.sender != SenderId::Logger && lost == p.incarnation {
                        format!("was declared lost by the plant while still running (silent for {watchdog})")
                    } else {
                        continue;
                    };
                    if p.done.is_some() || !matches!(p.child.try_wait(), Ok(None)) {
                        continue;
                    }
                    resets += 1;
                    let last = last_status(control.latest(p.sender), p.incarnation);
                    announce(
                        spec,
                        format!("case {}: {} (incarnation {}) {why}{last}: killed, to be restarted", spec.suspension.name(), p.who, p.incarnation),
                    );
                    p.child.kill().map_err(|e| spec.err(format!("{}: reset: {e}", p.who)))?;
                }
            }
        }
        if let Some(r) = remote.as_deref_mut() {
            if let Some((event, cut_off)) = tunnel_lost(spec, r, control, &mut procs.0, stop_sent || run_over)? {
                given_up += u64::from(cut_off);
                announce(spec, event);
                // A drive on another machine, cut off: lost for good.
                if cut_off && r.is_far() {
                    externals.iter_mut().filter(|x| x.far.is_some()).for_each(|x| x.gone = true);
                }
            }
        }
        for x in &mut externals {
            if x.gone || stop_sent || run_over {
                continue;
            }
            let lost_by_plant = plant_status.is_some_and(|ps| match x.sender {
                SenderId::Supervisor => ps.lost_supervisor_incarnation == 1,
                s => s.corner_index().is_some_and(|c| ps.lost_drive_incarnation[c] == 1),
            });
            let dead = match x.far {
                Some(_) => x.ended(control),
                None => x.pid(control).is_some_and(|pid| !crate::external::alive(pid)),
            };
            if !(dead || lost_by_plant) {
                continue;
            }
            x.gone = true;
            given_up += 1;
            let what = if x.sender == SenderId::Supervisor {
                "the drives ramp to rotation 0 and hold without references"
            } else {
                "its corner stays unpowered"
            };
            let how = if dead {
                // A dead process makes no samples: the plant takes it as lost now.
                control.source_lost(x.sender, 1).map_err(|e| spec.err(format!("telling the plant that {} died: {e}", x.who)))?;
                "exited".to_string()
            } else {
                format!("was declared lost by the plant while still running (silent for {watchdog})")
            };
            if let Some(endpoint) = &x.far {
                let how = if dead {
                    "reported that it ended".to_string()
                } else {
                    format!("fell silent for {watchdog} and was declared lost by the plant")
                };
                announce(
                    spec,
                    format!(
                        "case {}: the {} (through the Zenoh link tunnel listening on {endpoint}) {how}; not restarted or reset (it runs on another machine): its corner stays unpowered for the rest of the run",
                        spec.suspension.name(),
                        x.who
                    ),
                );
                continue;
            }
            let pid = x.pid(control).map_or("unknown".to_string(), |p| p.to_string());
            announce(
                spec,
                format!(
                    "case {}: the external {} (pid {pid}) {how}; not restarted or reset (savgs did not start it, so it cannot start it again): {what} for the rest of the run",
                    spec.suspension.name(),
                    x.who
                ),
            );
        }
        for p in &mut procs.0 {
            if p.done.is_some() {
                continue;
            }
            let Ok(Some(status)) = p.child.try_wait() else { continue };
            p.done = Some(status);
            if status.success() || stop_sent || run_over {
                continue;
            }
            let tail = p.tail();
            // A dead drive makes no torque and a dead supervisor no
            // references: the plant takes them as lost now, not at the deadline.
            if matches!(p.bin, "savgs-drive" | "savgs-supervisor") {
                control.source_lost(p.sender, p.incarnation).map_err(|e| spec.err(format!("telling the plant that {} died: {e}", p.who)))?;
            }
            let exhausted = p.restarts >= spec.preset.sim.max_restarts;
            if exhausted && matches!(p.bin, "savgs-drive" | "savgs-supervisor") {
                // Fail-safe for the rest of the run: the plant has it as lost.
                given_up += 1;
                let what =
                    if p.bin == "savgs-drive" { "its corner stays unpowered" } else { "the drives ramp to rotation 0 and hold without references" };
                let event = format!(
                    "case {}: {} exited with {status}; not restarted (max_restarts = {} reached): {what} for the rest of the run (see {})",
                    spec.suspension.name(),
                    p.who,
                    spec.preset.sim.max_restarts,
                    p.log.display()
                );
                announce(spec, event);
                continue;
            }
            if p.bin == "savgs-plant" || exhausted {
                let why = if p.bin == "savgs-plant" {
                    "the plant is the time master".to_string()
                } else {
                    format!("max_restarts = {} reached; the recording would be incomplete", spec.preset.sim.max_restarts)
                };
                let statuses: Vec<String> = control.statuses().map(savgs_shell::control::describe).collect();
                return Err(spec.err(format!(
                    "{} exited with {status}: {tail} ({why}; its log: {}); process states: {}; the log up to the failure is in {}",
                    p.who,
                    p.log.display(),
                    statuses.join("; "),
                    log_dir.display()
                )));
            }
            p.restarts += 1;
            p.incarnation += 1;
            restarts += 1;
            p.child = Proc::spawn(&launcher, p.bin, &p.args, p.incarnation, &p.log).map_err(|e| spec.err(format!("{}: restart: {e}", p.who)))?;
            p.done = None;
            p.pin_logger(spec)?;
            let meanwhile = match p.bin {
                "savgs-drive" => "its corner runs unpowered meanwhile",
                "savgs-supervisor" => "the drives ramp towards rotation 0 meanwhile",
                _ => "the logger records the lost span as a gap",
            };
            let event = format!(
                "case {}: {} exited with {status}; restarted as incarnation {} ({meanwhile}; see {})",
                spec.suspension.name(),
                p.who,
                p.incarnation,
                p.log.display()
            );
            announce(spec, event);
        }
        // A far drive given up on is not waited for: its side ends it.
        let externals_exited = externals.iter().all(|x| x.ended(control) || (x.far.is_some() && x.gone));
        if procs.all_exited() && externals_exited {
            break;
        }
        // Once the run is over (the plant finished, or a stop was sent),
        // every process has GRACE to exit. One that does not (hung, or
        // SIGSTOPped after the plant's last step) is stopped: SIGTERM, then
        // SIGKILL after another GRACE, so that the case never waits forever.
        if run_over || stop_sent {
            let since = *over_since.get_or_insert_with(Instant::now);
            if since.elapsed() > GRACE {
                for p in procs.0.iter_mut() {
                    if p.done.is_none() && matches!(p.child.try_wait(), Ok(None)) {
                        announce(
                            spec,
                            format!("case {}: {} still running {} s after the run ended: stopped", spec.suspension.name(), p.who, GRACE.as_secs()),
                        );
                    }
                }
                for x in externals.iter().filter(|x| x.far.is_some() && !x.gone && !x.ended(control)) {
                    announce(
                        spec,
                        format!(
                            "case {}: the {} has not reported its end {} s after the run ended (its savgs remote-host ends it once the plant falls silent)",
                            spec.suspension.name(),
                            x.who,
                            GRACE.as_secs()
                        ),
                    );
                }
                for x in &externals {
                    if let Some(pid) = x.pid(control).filter(|&pid| crate::external::alive(pid)) {
                        announce(
                            spec,
                            format!(
                                "case {}: the external {} (pid {pid}) still running {} s after the Stop: left alone (savgs does not stop a process it did not start)",
                                spec.suspension.name(),
                                x.who,
                                GRACE.as_secs()
                            ),
                        );
                    }
                }
                procs.shutdown(GRACE);
                break;
            }
        }
    }
    control.poll().map_err(|e| spec.err(format!("status: {e}")))?;
    let plant = control.latest(SenderId::Plant).copied();
    // A plant that stopped before its last step was stopped: by Ctrl-C
    // (its SIGINT reaches the children too, and they may all have exited
    // before this process's handler ran) or by a signal from elsewhere.
    let plant_last = plant.map(|s| s.last_step).filter(|&l| l != u64::MAX);
    if plant_last.is_none_or(|l| l < spec.steps) && !interrupted {
        let t = Instant::now();
        while !spec.stop.load(Ordering::SeqCst) && t.elapsed() < Duration::from_millis(500) {
            std::thread::sleep(Duration::from_millis(10));
        }
        if !spec.stop.load(Ordering::SeqCst) {
            return Err(spec.err(format!(
                "the plant stopped at step {} of {} without a stop request from here (a signal from outside?); the log up to there is in {}",
                plant_last.map_or("none".to_string(), |l| l.to_string()),
                spec.steps,
                log_dir.display()
            )));
        }
        interrupted = true;
    }
    let mut deadline_misses = plant
        .map(|s| s.deadline_misses + s.lost_drive_samples.iter().sum::<u64>() + s.lost_reference_samples + s.logger_waits_timed_out)
        .unwrap_or(0);
    let mut unnotified_samples = 0;
    for c in Corner::ALL {
        if let Some(s) = control.latest(SenderId::drive(c as usize).expect("corner")) {
            deadline_misses += s.lost_reference_samples;
            unnotified_samples += s.unnotified_samples;
        }
    }
    unnotified_samples += control.latest(SenderId::Supervisor).map_or(0, |s| s.unnotified_samples);
    let manifest = Manifest::read(&log_dir).map_err(|e| Error::Log { path: log_dir.clone(), message: e.to_string() })?;
    let (samples_expected, samples_recorded) = sample_counts(&manifest);
    if !interrupted && !manifest.finished {
        return Err(spec.err(format!("the logger did not finish its log in {}", log_dir.display())));
    }
    spec.progress.set_position(spec.steps);
    let supervisor_answer_us = if spec.suspension.is_active() { answer_us(&log_dir, "supervisor")? } else { None };
    let mut drive_answer_us = std::collections::BTreeMap::new();
    if spec.suspension.is_active() {
        for c in Corner::ALL {
            if let Some(a) = answer_us(&log_dir, &format!("drive-{}", c.name()))? {
                drive_answer_us.insert(c.name().to_string(), a);
            }
        }
    }
    Ok(CaseOutcome {
        fault_sent_after_step,
        log_dir,
        interrupted,
        meta: RunMeta {
            mode: mode.into(),
            actuator_rate_hz: spec.preset.sim.actuator_rate_hz,
            wall_time_s: t0.elapsed().as_secs_f64(),
            samples_expected,
            samples_recorded,
            deadline_misses,
            process_restarts: restarts,
            processes_given_up: given_up,
            processes_reset: resets,
            unnotified_samples,
            rt,
            external: externals.iter().map(|x| crate::external::role_file_name(x.sender)).collect(),
            supervisor_answer_us,
            drive_answer_us,
            remote: spec.remote.as_ref().map(|r| format!("drive-{}", r.corner.name())).into_iter().collect(),
        },
    })
}

/// The answer latency of the supervisor or a drive (`stream`) from the log:
/// each of its samples' send time less that of the plant sample of its
/// step, p50, p99 and max [us]; None when it answered no step.
fn answer_us(log_dir: &Path, stream: &str) -> Result<Option<[f64; 3]>, Error> {
    let (plant_steps, [plant_sent]) = crate::jitter::read_u64(log_dir, "plant", ["send_time_ns"])?;
    let sent: std::collections::HashMap<u64, u64> = plant_steps.into_iter().zip(plant_sent).collect();
    let (steps, [answered]) = crate::jitter::read_u64(log_dir, stream, ["send_time_ns"])?;
    let mut us: Vec<f64> = steps.iter().zip(&answered).filter_map(|(k, &t)| sent.get(k).map(|&p| t.saturating_sub(p) as f64 * 1e-3)).collect();
    if us.is_empty() {
        return Ok(None);
    }
    us.sort_by(f64::total_cmp);
    let at = |q: f64| us[((us.len() - 1) as f64 * q).round() as usize];
    Ok(Some([at(0.5), at(0.99), us[us.len() - 1]]))
}

/// A tunnel to the remote drive's host that exited mid-run: the drive is
/// unreachable, a lost source like a dead drive. The plant is told at once
/// (its corner goes unpowered), and the drive, whose plant samples no longer
/// come, is stopped and not restarted (a restart would be as cut off). The
/// event to announce and whether a running drive was cut off; None while
/// the tunnels run or once the run is `over`.
fn tunnel_lost(
    spec: &CaseSpec,
    remote: &mut crate::remote::Remote,
    control: &RunControl,
    procs: &mut [Proc],
    over: bool,
) -> Result<Option<(String, bool)>, Error> {
    let Some(what) = remote.exited_tunnel() else { return Ok(None) };
    if over {
        note_event(&spec.case_dir, &format!("case {}: after the run: {what}", spec.suspension.name()));
        return Ok(None);
    }
    let sender = SenderId::drive(remote.corner as usize).expect("corner");
    if remote.is_far() {
        // The drive on the other machine cannot be stopped from here; its
        // `savgs remote-host` sees the plant fall silent and stops it.
        control.source_lost(sender, 1).map_err(|e| spec.err(format!("telling the plant that {} is cut off: {e}", sender.name())))?;
        let event = format!(
            "case {}: {what}: {} on the far machine is cut off from the plant and declared lost; not restarted: its corner stays unpowered for the rest of the run",
            spec.suspension.name(),
            sender.name()
        );
        return Ok(Some((event, true)));
    }
    let Some(p) = procs.iter_mut().find(|p| p.sender == sender && p.done.is_none()) else {
        return Ok(Some((format!("case {}: {what}", spec.suspension.name()), false)));
    };
    control.source_lost(sender, p.incarnation).map_err(|e| spec.err(format!("telling the plant that {} is cut off: {e}", p.who)))?;
    let status = p.child.kill().map_err(|e| spec.err(format!("{}: stop: {e}", p.who)))?;
    p.done = status;
    let event = format!(
        "case {}: {what}: {} on host {} (incarnation {}) is cut off from the plant, declared lost and stopped; not restarted: its corner stays unpowered for the rest of the run",
        spec.suspension.name(),
        p.who,
        remote.host(),
        p.incarnation
    );
    Ok(Some((event, true)))
}

/// Adds the pids of the external processes that said hello to `pids`.
fn note_external_pids(externals: &[External], control: &RunControl, pids: &mut Vec<u32>) {
    for pid in externals.iter().filter_map(|x| x.pid(control)) {
        if !pids.contains(&pid) {
            pids.push(pid);
        }
    }
}

/// A role of the case left to a process the user starts (`--external`).
struct External {
    /// `supervisor`, `drive FL`.
    who: String,
    sender: SenderId,
    /// What to start it with (printed, and named on a time-out).
    command: String,
    join_file: PathBuf,
    /// Declared lost or dead (announced once; never restarted).
    gone: bool,
    /// A drive on another machine (`--remote drive:FL@ENDPOINT`): the
    /// endpoint the plant's tunnel listens on. Its pid is that machine's:
    /// it is watched only through the plant (its silence) and the tunnel.
    far: Option<String>,
}

impl External {
    /// Writes the join file and prints the line to start the process with.
    fn announce(spec: &CaseSpec, run: &RunId, sender: SenderId, launcher: &Launcher, args: &[OsString], mode: &str) -> Result<External, Error> {
        let who = sender.name().to_string();
        let join_file = spec.case_dir.join(format!("external-{}.json", crate::external::role_file_name(sender)));
        let doc = crate::external::join_document(spec, run, sender, mode);
        crate::commands::write_json(&join_file, &doc)?;
        let command = crate::external::command(sender, &join_file, launcher.dir(), args);
        let line = format!(
            "{command}  # savgs: case {} (run id {}) waits up to startup_timeout_ms = {} for the external {who}: start it in another terminal",
            spec.suspension.name(),
            run.as_str(),
            savgs_config::num(spec.preset.sim.startup_timeout_s * 1e3)
        );
        if spec.progress.is_hidden() {
            eprintln!("{line}");
        } else {
            spec.progress.println(line);
        }
        note_event(&spec.case_dir, &format!("case {}: the {who} is external (started by the user: `{command}`)", spec.suspension.name()));
        Ok(External { who, sender, command, join_file, gone: false, far: None })
    }

    /// The drive on another machine, whose `savgs remote-host` has answered
    /// the probe through the tunnel listening on `endpoint`.
    fn far(spec: &CaseSpec, sender: SenderId, command: &str, endpoint: &str) -> External {
        let who = format!("{} on the far machine", sender.name());
        note_event(
            &spec.case_dir,
            &format!(
                "case {}: the {who}, through the Zenoh link tunnel listening on {endpoint} (started there: `{command}`)",
                spec.suspension.name()
            ),
        );
        External { who, sender, command: command.to_string(), join_file: spec.case_dir.join("tunnel"), gone: false, far: Some(endpoint.to_string()) }
    }

    /// Its pid on this machine, from its hello (None for one on another
    /// machine: its pid is no process here).
    fn pid(&self, control: &RunControl) -> Option<u32> {
        control.hello(self.sender).filter(|_| self.far.is_none()).map(|h| h.pid)
    }

    /// Whether it has ended: its process is gone, or, on another machine,
    /// it has reported Finished or Failed.
    fn ended(&self, control: &RunControl) -> bool {
        match self.far {
            Some(_) => control.latest(self.sender).is_some_and(|s| s.state >= ProcessState::Finished as u32),
            None => self.pid(control).is_none_or(|pid| !crate::external::alive(pid)),
        }
    }
}

/// A supervision event: appended to `<case>/events.log` and shown (above
/// the progress bar, or on stderr without one).
fn announce(spec: &CaseSpec, event: String) {
    note_event(&spec.case_dir, &event);
    if spec.progress.is_hidden() {
        eprintln!("savgs: {event}");
    } else {
        spec.progress.println(event);
    }
}

/// Appends a supervision event to `<case>/events.log`: a restart is part
/// of the run's record, not only of the terminal's.
fn note_event(case_dir: &Path, event: &str) {
    use std::io::Write;
    if let Ok(mut f) = std::fs::OpenOptions::new().create(true).append(true).open(case_dir.join("events.log")) {
        let _ = writeln!(f, "{} {event}", paths::utc_stamp());
    }
}

impl Proc {
    /// The logger takes no --cpu: with --pin-cpu it is pinned from here.
    fn pin_logger(&self, spec: &CaseSpec) -> Result<(), Error> {
        if let (Some(cpu), true, Some(pid)) = (spec.pin_cpu, self.bin == "savgs-logger", self.child.pid()) {
            pin(pid as libc::pid_t, cpu).map_err(|e| spec.err(format!("logger: cannot pin to CPU {cpu}: {e}")))?;
        }
        Ok(())
    }
}

/// Waits (up to [`GRACE`]) until `p` is seen stopped by its SIGSTOP.
fn wait_stopped(p: &mut Proc) -> Result<(), String> {
    let pid = p.child.pid().ok_or("no pid")?;
    let t0 = Instant::now();
    loop {
        // /proc/<pid>/stat: "pid (comm) S ...", S the state (T: stopped).
        let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).map_err(|e| format!("/proc/{pid}/stat: {e}"))?;
        let state = stat.rsplit_once(')').and_then(|(_, rest)| rest.split_whitespace().next());
        if matches!(state, Some("T" | "t")) {
            return Ok(());
        }
        if t0.elapsed() > GRACE {
            return Err(format!("not stopped {} s after SIGSTOP (state {})", GRACE.as_secs(), state.unwrap_or("unknown")));
        }
        std::thread::sleep(Duration::from_millis(1));
    }
}

/// What a process about to be reset last said of itself, for the event
/// line: whether it ever left ready, and the last step it reported done
/// (status reports come every 100 steps and on each change of state), so
/// that a reset tells a process stuck before its first step from one that
/// stopped mid-run. Empty when it never reported as this incarnation.
fn last_status(latest: Option<&savgs_ipc_types::StatusSample>, incarnation: u32) -> String {
    let Some(s) = latest.filter(|s| s.header.incarnation == incarnation) else { return String::new() };
    let state = ProcessState::name_of(s.state);
    let step = if s.last_step == u64::MAX { "none".to_string() } else { s.last_step.to_string() };
    format!("; it last reported {state}, last step reported done: {step}")
}
