//! The process pipeline: spawn the logger, supervisor, four drives and the
//! plant for one case, hold a readiness barrier, start, supervise, stop, and
//! clean every iceoryx2 resource of the run.

use crate::analysis::RunMeta;
use crate::cli::Mode;
use crate::error::Error;
use crate::paths;
use crate::runner::{sample_counts, CaseOutcome, CaseSpec};
use savgs_config::Corner;
use savgs_ipc_types::{ProcessState, SenderId};
use savgs_logger::Manifest;
use savgs_shell::{cleanup_run, ChildProcess, Launcher, RunControl, RunId};
use std::ffi::OsString;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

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

/// All children of a case; killed on drop (a failure anywhere stops them all).
struct Children(Vec<(String, ChildProcess)>);

impl Children {
    /// The first child that exited unsuccessfully, with its status.
    fn failed(&mut self) -> Option<String> {
        for (name, child) in &mut self.0 {
            if let Ok(Some(status)) = child.try_wait() {
                if !status.success() {
                    return Some(format!("{name} exited with {status}"));
                }
            }
        }
        None
    }

    fn all_exited(&mut self) -> bool {
        self.0.iter_mut().all(|(_, c)| matches!(c.try_wait(), Ok(Some(_))))
    }

    /// SIGTERM to every child still running (each flushes and exits: the
    /// logger closes its open segment), SIGKILL to those still alive after
    /// `grace`.
    fn shutdown(&mut self, grace: Duration) {
        for (_, c) in &mut self.0 {
            if matches!(c.try_wait(), Ok(None)) {
                let _ = c.terminate();
            }
        }
        let t0 = Instant::now();
        for (_, c) in &mut self.0 {
            let left = grace.saturating_sub(t0.elapsed());
            if !matches!(c.wait_timeout(left), Ok(Some(_))) {
                let _ = c.kill();
            }
        }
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

/// Time a child gets to flush after SIGTERM before it is killed.
const GRACE: Duration = Duration::from_secs(5);

impl Drop for Children {
    fn drop(&mut self) {
        self.shutdown(GRACE);
    }
}

/// Runs the case through the processes (with `spec.null_model`: the
/// benchmark floor, the same exchange without physics).
pub fn run(spec: &CaseSpec) -> Result<CaseOutcome, Error> {
    let run = RunId::new(&paths::new_run_id(spec.suspension.name())).map_err(|e| spec.err(e))?;
    let result = run_inner(spec, &run);
    // Whatever happened, nothing of the run may outlive it.
    let cleanup = cleanup_run(&run);
    let outcome = result?;
    cleanup.map_err(|e| spec.err(format!("cleanup of run {}: {e}", run.as_str())))?;
    Ok(outcome)
}

fn run_inner(spec: &CaseSpec, run: &RunId) -> Result<CaseOutcome, Error> {
    let t0 = Instant::now();
    let log_dir = spec.log_dir();
    let launcher = Launcher::new().map_err(|e| spec.err(e))?;
    let mut control = RunControl::open(run).map_err(|e| spec.err(format!("orchestrator: {e}")))?;
    let mode = if spec.mode == Mode::Realtime { "realtime" } else { "lockstep" };
    let steps = spec.steps.to_string();
    // Every process: the run, the preset, the case.
    let base: Vec<OsString> = vec![
        "--run-id".into(),
        run.as_str().into(),
        "--preset".into(),
        spec.preset_dir.into(),
        "--case".into(),
        spec.suspension.name().into(),
    ];
    let roster = roster(spec);
    let mut children = Children(Vec::new());
    for (bin, _, corner) in &roster {
        let mut args = base.clone();
        if *bin == "savgs-logger" {
            // The logger records steps 0..=steps; it takes no --cpu (pinned below).
            args.extend(["--out".into(), log_dir.clone().into(), "--expected-steps".into(), (spec.steps + 1).to_string().into()]);
        } else {
            args.extend(["--maneuver".into(), spec.maneuver_file.into(), "--mode".into(), mode.into(), "--steps".into(), steps.clone().into()]);
            if let Some(cpu) = spec.pin_cpu {
                args.extend(["--cpu".into(), cpu.to_string().into()]);
            }
            if spec.null_model {
                args.push("--null-model".into());
            }
            if let Some(c) = corner {
                args.extend(["--corner".into(), c.name().into()]);
            }
        }
        let child = launcher.spawn(bin, &args).map_err(|e| spec.err(format!("{}: {e}", who(bin, *corner))))?;
        if let (Some(cpu), true, Some(pid)) = (spec.pin_cpu, *bin == "savgs-logger", child.pid()) {
            pin(pid as libc::pid_t, cpu).map_err(|e| spec.err(format!("logger: cannot pin to CPU {cpu}: {e}")))?;
        }
        children.0.push((who(bin, *corner), child));
    }
    let expected: Vec<SenderId> = roster.iter().map(|r| r.1).collect();
    let startup = Duration::from_secs_f64(spec.preset.sim.startup_timeout_s);
    control.wait_ready(&expected, startup).map_err(|e| {
        let exited = children.failed().map(|f| format!(" ({f})")).unwrap_or_default();
        spec.err(format!("readiness barrier: {e}{exited}"))
    })?;
    control.start().map_err(|e| spec.err(format!("start: {e}")))?;

    let mut interrupted = false;
    let mut stop_sent = false;
    loop {
        control.wait(Duration::from_millis(100)).map_err(|e| spec.err(format!("status: {e}")))?;
        if let Some(s) = control.latest(SenderId::Plant) {
            if s.last_step != u64::MAX {
                spec.progress.set_position(s.last_step);
            }
        }
        // Ctrl-C reaches every process of the terminal's group at once: once
        // it is seen, children exiting (some before others notice) is the
        // stop, not a failure.
        if spec.stop.load(Ordering::SeqCst) && !stop_sent {
            let plant_done = control.latest(SenderId::Plant).is_some_and(|s| s.state == ProcessState::Finished as u32);
            interrupted = !plant_done;
            let _ = control.stop();
            stop_sent = true;
        }
        if !stop_sent {
            if let Some(f) = children.failed() {
                let statuses: Vec<String> = control.statuses().map(savgs_shell::control::describe).collect();
                return Err(spec.err(format!("{f}; process states: {}; the log up to the failure is in {}", statuses.join("; "), log_dir.display())));
            }
        }
        if children.all_exited() {
            break;
        }
    }
    control.poll().map_err(|e| spec.err(format!("status: {e}")))?;
    let plant = control.latest(SenderId::Plant).copied();
    let mut deadline_misses = plant.map(|s| s.deadline_misses + s.lost_drive_samples.iter().sum::<u64>() + s.lost_reference_samples).unwrap_or(0);
    for c in Corner::ALL {
        if let Some(s) = control.latest(SenderId::drive(c as usize).expect("corner")) {
            deadline_misses += s.lost_reference_samples;
        }
    }
    let manifest = Manifest::read(&log_dir).map_err(|e| Error::Log { path: log_dir.clone(), message: e.to_string() })?;
    let (samples_expected, samples_recorded) = sample_counts(&manifest);
    if !interrupted && !manifest.finished {
        return Err(spec.err(format!("the logger did not finish its log in {}", log_dir.display())));
    }
    spec.progress.set_position(spec.steps);
    Ok(CaseOutcome {
        log_dir,
        interrupted,
        meta: RunMeta {
            mode: mode.into(),
            actuator_rate_hz: spec.preset.sim.actuator_rate_hz,
            wall_time_s: t0.elapsed().as_secs_f64(),
            samples_expected,
            samples_recorded,
            deadline_misses,
        },
    })
}
