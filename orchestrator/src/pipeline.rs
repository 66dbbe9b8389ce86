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
//! and the log up to the loss. The policy itself is [`crate::supervision`];
//! this module does what it decides.

use crate::analysis::RunMeta;
use crate::cli::Mode;
use crate::error::Error;
use crate::paths;
use crate::role::Role;
use crate::runner::{sample_counts, CaseOutcome, CaseSpec, Fault};
use crate::sched::RtPlan;
use crate::supervision::{lost_incarnation, Failure, Grace, Next, Policy, Silence, StallWatch};
use savgs_config::Corner;
use savgs_ipc_types::{ProcessState, SenderId, StatusSample};
use savgs_logger::Manifest;
use savgs_shell::protocol::SimFault;
use savgs_shell::{cleanup_run, cleanup_stale_domains, ChildProcess, Launcher, RunControl, RunControlError, RunId};
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::ExitStatus;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

/// Time a child gets to flush after SIGTERM before it is killed.
const GRACE: Duration = Duration::from_secs(5);
/// How often a run that is over looks for its processes' exits (an exit
/// sends no status to wake the wait; the logger's last segment and the
/// processes' ends take some 10-50 ms).
const EXIT_POLL: Duration = Duration::from_millis(1);

/// One process of the case.
struct Proc {
    role: Role,
    /// `plant`, `drive RL`, ...: names it in messages and in its log file.
    who: &'static str,
    /// Arguments less `--incarnation`.
    args: Vec<OsString>,
    log: PathBuf,
    incarnation: u32,
    child: ChildProcess,
    /// Set once it exited and was dealt with.
    done: Option<ExitStatus>,
}

impl Proc {
    fn spawn(launcher: &Launcher, role: Role, args: &[OsString], incarnation: u32, log: &Path) -> Result<ChildProcess, String> {
        let mut a = args.to_vec();
        a.extend(["--incarnation".into(), incarnation.to_string().into()]);
        launcher.spawn_logged(role.bin(), &a, log).map_err(|e| e.to_string())
    }

    /// The last lines the process wrote.
    fn tail(&self) -> String {
        let text = std::fs::read_to_string(&self.log).unwrap_or_default();
        let lines: Vec<&str> = text.lines().rev().take(3).collect();
        lines.into_iter().rev().collect::<Vec<_>>().join(" / ")
    }

    /// The logger takes no --cpu: with --pin-cpu it is pinned from here.
    fn pin_logger(&self, spec: &CaseSpec) -> Result<(), Error> {
        if let (Some(cpu), Role::Logger, Some(pid)) = (spec.pin_cpu, self.role, self.child.pid()) {
            savgs_shell::rt::pin_process_to_cpu(pid as libc::pid_t, cpu).map_err(|e| spec.err(format!("logger: cannot pin to CPU {cpu}: {e}")))?;
        }
        Ok(())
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
    let launcher = Launcher::new().map_err(|e| spec.err(e))?;
    let lines = CommandLines::new(spec, run, remote.as_deref());
    // A drive on another machine: its side answers the probe before any
    // process here starts (they wait for Start only startup_timeout_ms).
    let mut far_drive = None;
    if let Some(r) = remote.as_deref_mut().filter(|r| r.is_far()) {
        let c = r.corner;
        let command = r.await_far_host(spec, launcher.dir(), &lines.args(Role::Drive(c)))?;
        far_drive = Some(FarDrive { corner: c, command, endpoint: r.endpoint().to_string() });
    }
    let (procs, externals) = launch(spec, run, &launcher, &lines, far_drive.as_ref())?;
    let mut case = Running::new(spec, &launcher, &lines, procs, externals);
    case.barrier(control, external_pids)?;
    control.start().map_err(|e| spec.err(format!("start: {e}")))?;
    case.supervise(control, remote)?;
    case.outcome(control, t0)
}

/// The command lines of a case's processes.
struct CommandLines<'a> {
    spec: &'a CaseSpec<'a>,
    /// `lockstep` or `realtime`, as the processes take it.
    mode: &'static str,
    /// Real time: every process conditioned for it (policy, memory, slack).
    rt: Option<RtPlan>,
    /// Lock-step: the faults in simulated time, run by the plant.
    sim_faults: Vec<SimFault>,
    /// Every process: the run, the preset, the case.
    base: Vec<OsString>,
    /// The remote drive's corner and host.
    remote: Option<(Corner, &'static str)>,
    /// The remote drive runs on another machine (`drive:FL@ENDPOINT`).
    far: bool,
}

impl<'a> CommandLines<'a> {
    fn new(spec: &'a CaseSpec<'a>, run: &RunId, remote: Option<&crate::remote::Remote>) -> CommandLines<'a> {
        let realtime = spec.mode == Mode::Realtime;
        CommandLines {
            spec,
            mode: if realtime { "realtime" } else { "lockstep" },
            rt: realtime.then(|| spec.rt.clone().unwrap_or_else(RtPlan::other).placed(spec.pin_cpu, spec.preset.sim.realtime_placement)),
            sim_faults: match spec.mode {
                Mode::Lockstep => spec.faults.iter().filter_map(|f| f.sim_fault(spec.preset.sim.max_restarts)).collect(),
                _ => Vec::new(),
            },
            base: vec![
                "--run-id".into(),
                run.as_str().into(),
                "--preset".into(),
                spec.preset_dir.into(),
                "--case".into(),
                spec.suspension.name().into(),
            ],
            remote: remote.map(|r| (r.corner, r.host())),
            far: remote.is_some_and(|r| r.is_far()),
        }
    }

    /// The arguments of `role`'s process, less `--incarnation`.
    fn args(&self, role: Role) -> Vec<OsString> {
        let spec = self.spec;
        let mut args = self.base.clone();
        if role == Role::Logger {
            // The logger records steps 0..=steps; it takes no --cpu (pinned from here).
            args.extend(["--out".into(), spec.log_dir().into(), "--expected-steps".into(), (spec.steps + 1).to_string().into()]);
        } else {
            args.extend([
                "--maneuver".into(),
                spec.maneuver_file.into(),
                "--mode".into(),
                self.mode.into(),
                "--steps".into(),
                spec.steps.to_string().into(),
            ]);
            if let Some(cpu) = spec.pin_cpu {
                args.extend(["--cpu".into(), cpu.to_string().into()]);
            }
            if spec.null_model {
                args.push("--null-model".into());
            }
            if let Some(c) = role.corner() {
                args.extend(["--corner".into(), c.name().into()]);
                if let Some((_, host)) = self.remote.filter(|&(r, _)| r == c) {
                    args.extend(["--host".into(), host.into()]);
                }
            }
            for f in &self.sim_faults {
                args.extend(["--sim-fault".into(), f.to_arg().into()]);
            }
        }
        if let Some(rt) = &self.rt {
            // A drive on another machine is not pinned to a CPU of this one.
            let far = self.far && self.remote.is_some_and(|(c, _)| role.corner() == Some(c));
            let rt = if far { RtPlan { control_cpu: None, ..rt.clone() } } else { rt.clone() };
            args.extend(rt.process_args(role));
        }
        args
    }
}

/// Starts each process of the case as incarnation 1, in start order, and
/// announces each role left to the user (`--external`).
/// The drive on another machine, whose `savgs remote-host` answered the
/// probe through the tunnel listening on `endpoint`.
struct FarDrive {
    corner: Corner,
    /// The command line printed for that machine.
    command: String,
    endpoint: String,
}

fn launch(spec: &CaseSpec, run: &RunId, launcher: &Launcher, lines: &CommandLines, far: Option<&FarDrive>) -> Result<(Procs, Vec<External>), Error> {
    // Each process's stdout and stderr: <case>/processes/<who>.log.
    let proc_dir = spec.case_dir.join("processes");
    std::fs::create_dir_all(&proc_dir).map_err(Error::io(&proc_dir))?;
    let mut procs = Procs(Vec::new());
    let mut externals = Vec::new();
    for role in Role::roster(spec.suspension.is_active()) {
        let args = lines.args(role);
        if spec.external.contains(&role.sender()) {
            externals.push(External::announce(spec, run, role.sender(), launcher, &args, lines.mode)?);
            continue;
        }
        if let Some(f) = far.filter(|f| role.corner() == Some(f.corner)) {
            externals.push(External::far(spec, role.sender(), &f.command, &f.endpoint));
            continue;
        }
        let who = role.who();
        let log = proc_dir.join(format!("{}.log", who.replace(' ', "-")));
        let child = Proc::spawn(launcher, role, &args, 1, &log).map_err(|e| spec.err(format!("{who}: {e}")))?;
        let p = Proc { role, who, args, log, incarnation: 1, child, done: None };
        p.pin_logger(spec)?;
        procs.0.push(p);
    }
    Ok((procs, externals))
}

/// A started case, from its readiness barrier to its outcome.
struct Running<'a> {
    spec: &'a CaseSpec<'a>,
    launcher: &'a Launcher,
    lines: &'a CommandLines<'a>,
    procs: Procs,
    externals: Vec<External>,
    policy: Policy,
    stall: StallWatch,
    /// The `savgs fault` signals still to send.
    faults: Vec<Fault>,
    fault_sent_after_step: Option<u64>,
    interrupted: bool,
    stop_sent: bool,
    grace: Grace,
    /// How long a process may stay silent before it is reset, for the
    /// events: the lock-step deadline, and the watchdog of the mode.
    deadline: String,
    watchdog: String,
}

impl<'a> Running<'a> {
    fn new(spec: &'a CaseSpec<'a>, launcher: &'a Launcher, lines: &'a CommandLines<'a>, procs: Procs, externals: Vec<External>) -> Running<'a> {
        let sim = &spec.preset.sim;
        let roles = procs.0.iter().map(|p| (p.role, false)).chain(externals.iter().filter_map(|x| Role::of_sender(x.sender)).map(|r| (r, true)));
        let policy = Policy::new(sim.max_restarts, roles.collect::<Vec<_>>());
        let deadline = format!("lockstep_deadline_ms = {}", savgs_config::num(sim.lockstep_deadline_s * 1e3));
        let watchdog = if spec.mode == Mode::Realtime {
            format!("realtime_watchdog_ms = {}", savgs_config::num(sim.realtime_watchdog_s * 1e3))
        } else {
            deadline.clone()
        };
        Running {
            spec,
            launcher,
            lines,
            procs,
            externals,
            policy,
            stall: StallWatch::new(Duration::from_secs_f64(sim.lockstep_deadline_s), savgs_shell::actors::LOG_WINDOW),
            faults: spec.faults.clone(),
            fault_sent_after_step: None,
            interrupted: false,
            stop_sent: false,
            grace: Grace::new(GRACE),
            deadline,
            watchdog,
        }
    }

    /// The readiness barrier: waits until every process of the case reports
    /// ready, up to startup_timeout_ms. In slices, so that a process that
    /// exits before it is ready (a bad argument, a log directory it
    /// refuses) fails the case now, not at the end of the timeout.
    fn barrier(&mut self, control: &mut RunControl, external_pids: &mut Vec<u32>) -> Result<(), Error> {
        let mut expected: Vec<SenderId> = self.procs.0.iter().map(|p| p.role.sender()).collect();
        expected.extend(self.externals.iter().map(|x| x.sender));
        let startup = Duration::from_secs_f64(self.spec.preset.sim.startup_timeout_s);
        let t_ready = Instant::now();
        loop {
            let slice = startup.saturating_sub(t_ready.elapsed()).min(Duration::from_millis(100));
            let r = control.wait_ready(&expected, slice);
            note_external_pids(&self.externals, control, external_pids);
            let exited = self.exited_before_ready(control);
            match r {
                Ok(()) => return Ok(()),
                Err(RunControlError::NotReady { .. }) if exited.is_empty() && t_ready.elapsed() < startup => continue,
                Err(e) => return Err(self.not_ready(control, e, &exited, startup)),
            }
        }
    }

    /// The processes that ended before the barrier was passed, each with
    /// what it last wrote.
    fn exited_before_ready(&mut self, control: &RunControl) -> Vec<String> {
        let mut exited: Vec<String> = self
            .procs
            .0
            .iter_mut()
            .filter_map(|p| match p.child.try_wait() {
                Ok(Some(s)) => Some(format!("{} exited with {s}: {}", p.who, p.tail())),
                _ => None,
            })
            .collect();
        // An external process that said hello and ended before it was ready.
        for x in &self.externals {
            if let Some(pid) = x.pid(control).filter(|&pid| !crate::external::alive(pid)) {
                if control.latest(x.sender).is_none_or(|s| s.state == 0) {
                    exited.push(format!("the external {} (pid {pid}) ended before it was ready (see its own output)", x.who));
                }
            }
        }
        exited
    }

    /// The error of a barrier that was not passed.
    fn not_ready(&self, control: &mut RunControl, e: RunControlError, exited: &[String], startup: Duration) -> Error {
        let spec = self.spec;
        // An external process still waiting for Start leaves now.
        let _ = control.stop();
        let not_joined: Vec<&External> = self.externals.iter().filter(|x| control.latest(x.sender).is_none_or(|s| s.state == 0)).collect();
        let e = match e {
            RunControlError::NotReady { missing, .. } if !exited.is_empty() => format!("not ready: {missing}"),
            RunControlError::NotReady { .. } if exited.is_empty() && !not_joined.is_empty() => {
                let x = not_joined[0];
                if let Some(endpoint) = &x.far {
                    return spec.err(format!(
                        "the {} answered the tunnel probe on {endpoint} but was not ready within startup_timeout_ms = {}: see the drive's log there (savgs remote-host names it)",
                        x.who,
                        savgs_config::num(startup.as_secs_f64() * 1e3),
                    ));
                }
                return spec.err(format!(
                    "the external {} did not join within startup_timeout_ms = {}: start it with `{}` (its join file: {})",
                    x.who,
                    savgs_config::num(startup.as_secs_f64() * 1e3),
                    x.command,
                    x.join_file.display()
                ));
            }
            RunControlError::NotReady { missing, .. } => {
                format!("not ready after {}: {missing}", savgs_config::num(startup.as_secs_f64()) + " s")
            }
            e => e.to_string(),
        };
        spec.err(format!("readiness barrier: {e}{}", if exited.is_empty() { String::new() } else { format!(" ({})", exited.join("; ")) }))
    }

    /// Supervises the started case until every process has exited, or the
    /// grace period after the end of the run is spent.
    fn supervise(&mut self, control: &mut RunControl, mut remote: Option<&mut crate::remote::Remote>) -> Result<(), Error> {
        let mut over = false;
        loop {
            // 20 ms: how soon a dead process is seen, and the plant told
            // (below). Once the run is over, the processes' exits are all
            // that is left to see, and they come without a status: 1 ms.
            let slice = if over { EXIT_POLL } else { Duration::from_millis(20) };
            control.wait(slice).map_err(|e| self.spec.err(format!("status: {e}")))?;
            // The plant's status as of this wait: every check below reads it.
            let plant = control.latest(SenderId::Plant).copied();
            if let Some(s) = plant.filter(|s| s.last_step != u64::MAX) {
                self.spec.progress.set_position(s.last_step);
            }
            let run_over = plant.is_some_and(|s| s.state == ProcessState::Finished as u32);
            self.pass_on_a_stop(control, run_over);
            over = run_over || self.stop_sent;
            if over {
                self.policy.over();
            } else if let Some(ps) = &plant {
                self.inject_due_faults(control, ps)?;
                self.reset_silent(control, ps)?;
            }
            if let Some(r) = remote.as_deref_mut() {
                if let Some((event, cut_off)) = tunnel_lost(self.spec, r, control, &mut self.procs.0, over)? {
                    if cut_off {
                        self.policy.cut_off(Role::Drive(r.corner));
                    }
                    announce(self.spec, event);
                }
            }
            self.watch_externals(control, plant.as_ref())?;
            self.handle_exits(control)?;
            // A far drive given up on is not waited for: its side ends it.
            let externals_exited = self
                .externals
                .iter()
                .all(|x| x.ended(control) || (x.far.is_some() && Role::of_sender(x.sender).is_some_and(|r| self.policy.is_gone(r))));
            if self.procs.all_exited() && externals_exited {
                return Ok(());
            }
            if over && self.grace_spent(control) {
                return Ok(());
            }
        }
    }

    /// Ctrl-C reaches every process of the terminal's group at once: once
    /// it is seen, children exiting (some before others notice) is the
    /// stop, not a failure.
    fn pass_on_a_stop(&mut self, control: &mut RunControl, run_over: bool) {
        if self.spec.stop.load(Ordering::SeqCst) && !self.stop_sent {
            self.interrupted = !run_over;
            let _ = control.stop();
            self.stop_sent = true;
        }
    }

    /// `savgs fault`: the signal, once the plant reports the fault's step.
    fn inject_due_faults(&mut self, control: &RunControl, ps: &StatusSample) -> Result<(), Error> {
        if ps.last_step == u64::MAX {
            return Ok(());
        }
        let spec = self.spec;
        let due: Vec<Fault> = self.faults.iter().copied().filter(|f| ps.last_step >= f.at_step).collect();
        self.faults.retain(|f| !due.contains(f));
        for f in due {
            let Some(p) = self.procs.0.iter_mut().find(|p| p.role.sender() == f.target && p.done.is_none()) else { continue };
            p.child.signal(f.signal.signo()).map_err(|e| spec.err(format!("fault: cannot signal {}: {e}", p.who)))?;
            self.fault_sent_after_step = self.fault_sent_after_step.or(Some(ps.last_step));
            if !self.lines.sim_faults.is_empty() && f.signal == crate::cli::FaultSignal::Stop {
                // The plant holds until the target is gone: a hung one is
                // reported once it is seen stopped (a killed one when its
                // exit is seen, in `handle_exits`).
                wait_stopped(p).map_err(|e| spec.err(format!("fault: {}: {e}", p.who)))?;
                control.source_lost(p.role.sender(), p.incarnation).map_err(|e| spec.err(format!("telling the plant that {} hangs: {e}", p.who)))?;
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
        Ok(())
    }

    /// A drive or the supervisor that the plant declared lost (deadline or
    /// real-time watchdog) while its process still runs is hung or too
    /// slow; the plant ignores it until a higher incarnation answers. Reset
    /// it, as a watchdog resets an ECU: SIGKILL here, and `handle_exits`
    /// restarts it like any process that died.
    ///
    /// The logger likewise. In lock-step the plant reports the logger it
    /// waited a whole deadline for in vain. In real time the plant never
    /// waits for it, so [`StallWatch`] watches it here.
    fn reset_silent(&mut self, control: &RunControl, ps: &StatusSample) -> Result<(), Error> {
        let spec = self.spec;
        let logger_stalled = match control.latest(SenderId::Logger) {
            Some(ls) if spec.mode == Mode::Realtime => {
                self.stall.observe(ls.last_step, ps.last_step, Instant::now()).then_some(ls.header.incarnation)
            }
            _ => None,
        };
        for p in &mut self.procs.0 {
            if p.done.is_some() || !matches!(p.child.try_wait(), Ok(None)) {
                continue;
            }
            let mut reset = self.policy.declared_lost(p.role, lost_incarnation(p.role, ps));
            if let (None, Role::Logger, Some(incarnation)) = (reset, p.role, logger_stalled) {
                reset = self.policy.logger_stalled(incarnation);
            }
            let Some(reset) = reset else { continue };
            let why = match reset.why {
                Silence::Stalled => format!("stalled while still running (no progress for {})", self.deadline),
                Silence::DeclaredLost => format!("was declared lost by the plant while still running (silent for {})", self.watchdog),
            };
            let last = last_status(control.latest(p.role.sender()), p.incarnation);
            announce(
                spec,
                format!("case {}: {} (incarnation {}) {why}{last}: killed, to be restarted", spec.suspension.name(), p.who, p.incarnation),
            );
            p.child.kill().map_err(|e| spec.err(format!("{}: reset: {e}", p.who)))?;
        }
        Ok(())
    }

    /// An external process that died or that the plant declared lost is
    /// given up: savgs did not start it, so it cannot start it again.
    fn watch_externals(&mut self, control: &RunControl, plant: Option<&StatusSample>) -> Result<(), Error> {
        let spec = self.spec;
        for x in &self.externals {
            let Some(role) = Role::of_sender(x.sender) else { continue };
            let lost_by_plant = plant.is_some_and(|ps| lost_incarnation(role, ps) == 1);
            let dead = match x.far {
                Some(_) => x.ended(control),
                None => x.pid(control).is_some_and(|pid| !crate::external::alive(pid)),
            };
            if !(dead || lost_by_plant) {
                continue;
            }
            let Some(gone) = self.policy.external_gone(role, dead) else { continue };
            let how = match gone.tell_plant_lost {
                Some(incarnation) => {
                    // A dead process makes no samples: the plant takes it as lost now.
                    control.source_lost(x.sender, incarnation).map_err(|e| spec.err(format!("telling the plant that {} died: {e}", x.who)))?;
                    "exited".to_string()
                }
                None => format!("was declared lost by the plant while still running (silent for {})", self.watchdog),
            };
            if let Some(endpoint) = &x.far {
                let how = if dead {
                    "reported that it ended".to_string()
                } else {
                    format!("fell silent for {} and was declared lost by the plant", self.watchdog)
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
                    "case {}: the external {} (pid {pid}) {how}; not restarted or reset (savgs did not start it, so it cannot start it again): {} for the rest of the run",
                    spec.suspension.name(),
                    x.who,
                    role.fail_safe()
                ),
            );
        }
        Ok(())
    }

    /// Each process that exited since the last look: as the policy says,
    /// the plant told, and the process restarted, given up or the run
    /// failed.
    fn handle_exits(&mut self, control: &RunControl) -> Result<(), Error> {
        let spec = self.spec;
        let max_restarts = spec.preset.sim.max_restarts;
        for p in &mut self.procs.0 {
            if p.done.is_some() {
                continue;
            }
            let Ok(Some(status)) = p.child.try_wait() else { continue };
            p.done = Some(status);
            let exited = format!("case {}: {} exited with {status}", spec.suspension.name(), p.who);
            let on_exit = self.policy.exited(p.role, status.success());
            if let Some(incarnation) = on_exit.tell_plant_lost {
                // A dead drive makes no torque and a dead supervisor no
                // references: the plant takes them as lost now, not at the deadline.
                control.source_lost(p.role.sender(), incarnation).map_err(|e| spec.err(format!("telling the plant that {} died: {e}", p.who)))?;
            }
            match on_exit.next {
                Next::Nothing => {}
                Next::GiveUp => announce(
                    spec,
                    format!(
                        "{exited}; not restarted (max_restarts = {max_restarts} reached): {} for the rest of the run (see {})",
                        p.role.fail_safe(),
                        p.log.display()
                    ),
                ),
                Next::Fail(why) => {
                    let why = match why {
                        Failure::TimeMaster => "the plant is the time master".to_string(),
                        Failure::Exhausted => format!("max_restarts = {max_restarts} reached; the recording would be incomplete"),
                    };
                    let statuses: Vec<String> = control.statuses().map(savgs_shell::control::describe).collect();
                    return Err(spec.err(format!(
                        "{} exited with {status}: {} ({why}; its log: {}); process states: {}; the log up to the failure is in {}",
                        p.who,
                        p.tail(),
                        p.log.display(),
                        statuses.join("; "),
                        spec.log_dir().display()
                    )));
                }
                Next::Restart { incarnation } => {
                    p.incarnation = incarnation;
                    p.child =
                        Proc::spawn(self.launcher, p.role, &p.args, incarnation, &p.log).map_err(|e| spec.err(format!("{}: restart: {e}", p.who)))?;
                    p.done = None;
                    p.pin_logger(spec)?;
                    announce(spec, format!("{exited}; restarted as incarnation {incarnation} ({}; see {})", p.role.meanwhile(), p.log.display()));
                }
            }
        }
        Ok(())
    }

    /// Once the run is over (the plant finished, or a stop was sent),
    /// every process has GRACE to exit. One that does not (hung, or
    /// SIGSTOPped after the plant's last step) is stopped: SIGTERM, then
    /// SIGKILL after another GRACE, so that the case never waits forever.
    /// True once that was done.
    fn grace_spent(&mut self, control: &RunControl) -> bool {
        let spec = self.spec;
        if !self.grace.spent(Instant::now()) {
            return false;
        }
        for p in self.procs.0.iter_mut() {
            if p.done.is_none() && matches!(p.child.try_wait(), Ok(None)) {
                announce(
                    spec,
                    format!("case {}: {} still running {} s after the run ended: stopped", spec.suspension.name(), p.who, GRACE.as_secs()),
                );
            }
        }
        for x in self.externals.iter().filter(|x| x.far.is_some() && !x.ended(control)) {
            if Role::of_sender(x.sender).is_some_and(|r| self.policy.is_gone(r)) {
                continue;
            }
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
        for x in &self.externals {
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
        self.procs.shutdown(GRACE);
        true
    }

    /// The case's outcome, once every process has ended: the plant's last
    /// step checked, the log's manifest read, the counts and latencies.
    fn outcome(mut self, control: &mut RunControl, t0: Instant) -> Result<CaseOutcome, Error> {
        let spec = self.spec;
        let log_dir = spec.log_dir();
        control.poll().map_err(|e| spec.err(format!("status: {e}")))?;
        let plant = control.latest(SenderId::Plant).copied();
        self.check_plant_end(plant.as_ref())?;
        let (deadline_misses, unnotified_samples) = misses(control, plant.as_ref());
        let manifest = Manifest::read(&log_dir).map_err(|e| Error::Log { path: log_dir.clone(), message: e.to_string() })?;
        let (samples_expected, samples_recorded) = sample_counts(&manifest);
        if !self.interrupted && !manifest.finished {
            return Err(spec.err(format!("the logger did not finish its log in {}", log_dir.display())));
        }
        spec.progress.set_position(spec.steps);
        let (supervisor_answer_us, drive_answer_us) =
            if spec.suspension.is_active() { answer_latencies(&log_dir)? } else { (None, Default::default()) };
        let counts = self.policy.counts();
        Ok(CaseOutcome {
            fault_sent_after_step: self.fault_sent_after_step,
            log_dir,
            interrupted: self.interrupted,
            meta: RunMeta {
                mode: self.lines.mode.into(),
                actuator_rate_hz: spec.preset.sim.actuator_rate_hz,
                wall_time_s: t0.elapsed().as_secs_f64(),
                samples_expected,
                samples_recorded,
                deadline_misses,
                process_restarts: counts.restarts,
                processes_given_up: counts.given_up,
                processes_reset: counts.resets,
                unnotified_samples,
                rt: self.lines.rt.clone(),
                external: self.externals.iter().map(|x| crate::external::role_file_name(x.sender)).collect(),
                supervisor_answer_us,
                drive_answer_us,
                remote: spec.remote.as_ref().map(|r| format!("drive-{}", r.corner.name())).into_iter().collect(),
            },
        })
    }

    /// A plant that stopped before its last step was stopped: by Ctrl-C
    /// (its SIGINT reaches the children too, and they may all have exited
    /// before this process's handler ran; the run is then interrupted) or
    /// by a signal from elsewhere (an error).
    fn check_plant_end(&mut self, plant: Option<&StatusSample>) -> Result<(), Error> {
        let spec = self.spec;
        let plant_last = plant.map(|s| s.last_step).filter(|&l| l != u64::MAX);
        if plant_last.is_some_and(|l| l >= spec.steps) || self.interrupted {
            return Ok(());
        }
        let t = Instant::now();
        while !spec.stop.load(Ordering::SeqCst) && t.elapsed() < Duration::from_millis(500) {
            std::thread::sleep(Duration::from_millis(10));
        }
        if !spec.stop.load(Ordering::SeqCst) {
            return Err(spec.err(format!(
                "the plant stopped at step {} of {} without a stop request from here (a signal from outside?); the log up to there is in {}",
                plant_last.map_or("none".to_string(), |l| l.to_string()),
                spec.steps,
                spec.log_dir().display()
            )));
        }
        self.interrupted = true;
        Ok(())
    }
}

/// The run's deadline misses (every late or lost sample the plant and the
/// drives counted) and its samples found only after a wait's timeout.
fn misses(control: &RunControl, plant: Option<&StatusSample>) -> (u64, u64) {
    let mut deadline_misses = plant
        .map(|s| s.deadline_misses + s.lost_drive_samples.iter().sum::<u64>() + s.lost_reference_samples + s.logger_waits_timed_out)
        .unwrap_or(0);
    let mut unnotified_samples = 0;
    for c in Corner::ALL {
        if let Some(s) = control.latest(Role::Drive(c).sender()) {
            deadline_misses += s.lost_reference_samples;
            unnotified_samples += s.unnotified_samples;
        }
    }
    unnotified_samples += control.latest(SenderId::Supervisor).map_or(0, |s| s.unnotified_samples);
    (deadline_misses, unnotified_samples)
}

/// p50, p99 and max of an answer latency [us].
type Latency = [f64; 3];

/// The answer latencies of the supervisor and of each drive that answered.
fn answer_latencies(log_dir: &Path) -> Result<(Option<Latency>, std::collections::BTreeMap<String, Latency>), Error> {
    let (plant_steps, [plant_sent]) = crate::jitter::read_u64(log_dir, "plant", ["send_time_ns"])?;
    let sent: std::collections::HashMap<u64, u64> = plant_steps.into_iter().zip(plant_sent).collect();
    let supervisor = answer_us(log_dir, "supervisor", &sent)?;
    let mut drives = std::collections::BTreeMap::new();
    for c in Corner::ALL {
        if let Some(a) = answer_us(log_dir, &format!("drive-{}", c.name()), &sent)? {
            drives.insert(c.name().to_string(), a);
        }
    }
    Ok((supervisor, drives))
}

/// The answer latency of the supervisor or a drive (`stream`) from the log
/// ([`crate::jitter::answer_delays_us`]): p50, p99 and max [us]; None when
/// it answered no step.
fn answer_us(log_dir: &Path, stream: &str, sent: &std::collections::HashMap<u64, u64>) -> Result<Option<[f64; 3]>, Error> {
    let mut us = crate::jitter::answer_delays_us(log_dir, stream, sent)?;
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
    let Some(p) = procs.iter_mut().find(|p| p.role.sender() == sender && p.done.is_none()) else {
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
        Ok(External { who, sender, command, join_file, far: None })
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
        External { who, sender, command: command.to_string(), join_file: spec.case_dir.join("tunnel"), far: Some(endpoint.to_string()) }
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
