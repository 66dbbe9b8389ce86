//! `savgs run --external ROLE`: a role of the case (the supervisor, a drive)
//! left to a process the user starts (docs/external-ecu.md).
//!
//! The orchestrator starts every other process, writes the join file (the
//! run id, the domain, the services and their settings, the case's
//! parameters) and prints one line to start the external process with. It
//! then treats that process like its own, less what it cannot do to a
//! process it did not start: it holds the readiness barrier for it, checks
//! its hello (protocol version and sample sizes), watches its pid, reports
//! its death to the plant (the same fail-safe as for its own), tells it to
//! stop at the end; it never restarts, resets or kills it.

use crate::runner::CaseSpec;
use savgs_config::Corner;
use savgs_ipc_types::{Described, HelloSample, SenderId, PROTOCOL_VERSION};
use savgs_shell::bus::{qos, EventQos, PubSubQos, EVENT_ID_MAX, MAX_BUFFER, MAX_NODES};
use savgs_shell::RunId;
use serde_json::{json, Value};
use std::ffi::OsString;
use std::path::{Path, PathBuf};

/// `--external` values: `supervisor`, `drive:FL` ... `drive:RR`.
pub fn parse_role(s: &str) -> Result<SenderId, String> {
    if s.eq_ignore_ascii_case("supervisor") {
        return Ok(SenderId::Supervisor);
    }
    if let Some(c) = s.strip_prefix("drive:").or_else(|| s.strip_prefix("DRIVE:")) {
        if let Some(corner) = Corner::ALL.iter().find(|k| k.name().eq_ignore_ascii_case(c)) {
            return Ok(SenderId::drive(*corner as usize).expect("corner"));
        }
    }
    Err(format!("unknown role `{s}`; expected `supervisor` or a drive as drive:FL, drive:FR, drive:RL or drive:RR"))
}

/// The role's name in files and messages: `supervisor`, `drive-FL`.
pub fn role_file_name(sender: SenderId) -> String {
    sender.name().replace(' ', "-")
}

/// The checkout the running `savgs` was built in (`<root>/target/release/savgs`),
/// if it has the Python example.
fn checkout_root() -> Option<PathBuf> {
    let exe = std::env::current_exe().ok()?;
    let mut dir = exe.parent()?.to_path_buf();
    if dir.file_name() == Some(std::ffi::OsStr::new("deps")) {
        dir.pop();
    }
    let root = dir.parent()?.parent()?.to_path_buf();
    root.join("examples/python/supervisor.py").is_file().then_some(root)
}

pub(crate) fn quote(s: &str) -> String {
    if !s.is_empty() && s.bytes().all(|b| b.is_ascii_alphanumeric() || b"/._-:=+,".contains(&b)) {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

/// The shell command that starts the external process: the Python example
/// for the supervisor (with the checkout's venv from scripts/setup), this
/// build's own drive binary for a drive (any process that speaks the
/// protocol may take its place).
pub fn command(sender: SenderId, join_file: &Path, bin_dir: &Path, args: &[OsString]) -> String {
    let join = join_file.canonicalize().unwrap_or_else(|_| join_file.to_path_buf());
    if sender == SenderId::Supervisor {
        let (python, script) = match checkout_root() {
            Some(root) => (root.join(".venv/bin/python").display().to_string(), root.join("examples/python/supervisor.py").display().to_string()),
            None => (".venv/bin/python".to_string(), "examples/python/supervisor.py".to_string()),
        };
        return format!("{} {} {}", quote(&python), quote(&script), quote(&join.display().to_string()));
    }
    let mut parts = vec![quote(&bin_dir.join("savgs-drive").display().to_string())];
    parts.extend(args.iter().map(|a| quote(&a.to_string_lossy())));
    parts.extend(["--incarnation".to_string(), "1".to_string()]);
    parts.join(" ")
}

fn pubsub(name: String, payload: &savgs_ipc_types::Layout, q: PubSubQos) -> Value {
    json!({
        "name": name,
        "type_name": payload.type_name,
        "payload_size": payload.size,
        "payload_align": payload.align,
        "max_publishers": q.max_publishers,
        "max_subscribers": q.max_subscribers,
        "history_size": q.history,
    })
}

fn event(name: String, q: EventQos) -> Value {
    json!({ "name": name, "max_notifiers": q.max_notifiers, "max_listeners": q.max_listeners })
}

/// The join file's content: everything an external process needs to take
/// `sender`'s place in the case's run `run`.
pub fn join_document(spec: &CaseSpec, run: &RunId, sender: SenderId, mode: &str) -> Value {
    use savgs_ipc_types::{ControlSample, DriveSample, PlantSample, ReferenceSample, StatusSample};
    let sim = &spec.preset.sim;
    let c = &spec.preset.control;
    let corner_services: Vec<Value> = Corner::ALL.iter().map(|k| pubsub(run.drive_state(*k), &DriveSample::LAYOUT, qos::DRIVE_STATE)).collect();
    let ours = HelloSample::new(SenderId::Orchestrator, 1);
    json!({
        "role": role_file_name(sender),
        "sender": sender as u32,
        "incarnation": 1,
        "run_id": run.as_str(),
        "case": spec.suspension.name(),
        "mode": mode,
        "protocol_version": PROTOCOL_VERSION,
        "sample_sizes": {
            "Header": ours.header_size,
            "PlantSample": ours.plant_sample_size,
            "DriveSample": ours.drive_sample_size,
            "ReferenceSample": ours.reference_sample_size,
            "StatusSample": ours.status_sample_size,
            "ControlSample": ours.control_sample_size,
        },
        "domain": {
            "tag": run.domain_tag(),
            "shm_prefix": run.shm_prefix(),
            "root_path": format!("{}/", run.iox_root().display()),
        },
        "node": run.node(&role_file_name(sender)),
        "service_defaults": {
            "max_nodes": MAX_NODES,
            "subscriber_max_buffer_size": MAX_BUFFER,
            "subscriber_max_borrowed_samples": 2,
            "enable_safe_overflow": true,
            "event_id_max_value": EVENT_ID_MAX,
        },
        "services": {
            "hello": pubsub(run.hello(), &HelloSample::LAYOUT, qos::HELLO),
            "plant_state": pubsub(run.plant_state(), &PlantSample::LAYOUT, qos::PLANT_STATE),
            "drive_state": corner_services,
            "reference": pubsub(run.reference(), &ReferenceSample::LAYOUT, qos::REFERENCE),
            "status": pubsub(run.status(), &StatusSample::LAYOUT, qos::STATUS),
            "control": pubsub(run.control(), &ControlSample::LAYOUT, qos::CONTROL),
            "status_event": event(run.status(), qos::STATUS_EVENT),
            "wake": event(run.wake(), qos::WAKE),
            "inbox": event(run.inbox(), qos::INBOX),
        },
        "steps": spec.steps,
        "dt_s": 1.0 / sim.actuator_rate_hz,
        "supervisor_delay_steps": sim.supervisor_delay_steps,
        "startup_timeout_s": sim.startup_timeout_s,
        "lockstep_deadline_s": sim.lockstep_deadline_s,
        "realtime_watchdog_s": sim.realtime_watchdog_s,
        "supervisor": {
            "offset": spec.suspension.uses_offset(),
            "front": { "kp": c.front.kp, "ki": c.front.ki, "kd": c.front.kd },
            "rear": { "kp": c.rear.kp, "ki": c.rear.ki, "kd": c.rear.kd },
            "pitch_reference_rad": c.pitch_reference_rad,
            "theta_offset_rad": c.theta_offset_rad,
            "theta_max_rad": c.theta_max_rad,
            "ax_th1_s2_per_m": c.ax_th1_s2_per_m,
            "ax_th2_mps2": c.ax_th2_mps2,
            "blend_uses_abs_ax": c.blend_uses_abs_ax,
            "ax_filter_s": c.ax_filter_s,
        },
    })
}

/// Whether process `pid` exists (signal 0: no signal is sent).
pub fn alive(pid: u32) -> bool {
    let Ok(pid) = libc::pid_t::try_from(pid) else { return false };
    if pid <= 0 {
        return false;
    }
    // SAFETY: kill with signal 0 only checks that the process exists.
    let r = unsafe { libc::kill(pid, 0) };
    r == 0 || std::io::Error::last_os_error().raw_os_error() != Some(libc::ESRCH)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roles() {
        assert_eq!(parse_role("supervisor"), Ok(SenderId::Supervisor));
        assert_eq!(parse_role("drive:rl"), Ok(SenderId::DriveRL));
        assert!(parse_role("plant").unwrap_err().contains("`plant`"));
        assert!(parse_role("drive:XX").is_err());
        assert_eq!(role_file_name(SenderId::DriveFR), "drive-FR");
    }

    #[test]
    fn quoting() {
        assert_eq!(quote("/a/b.json"), "/a/b.json");
        assert_eq!(quote("a b"), "'a b'");
        assert_eq!(quote("it's"), "'it'\\''s'");
    }

    #[test]
    fn this_process_is_alive() {
        assert!(alive(std::process::id()));
        assert!(!alive(0));
    }
}
