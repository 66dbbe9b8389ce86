//! Fail-safe reversion with the preset's safe state (docs/safe-state.md):
//! a drive lost and not restarted, its link reverting from where the drive
//! held it. The outages are replayed in process (`savgs fault --mode
//! in-process`, the drive silent from the step after --at) for the physics;
//! one lock-step run kills the real process.

mod common;

use common::*;
use std::path::{Path, PathBuf};
use std::time::Duration;

const LIMIT: Duration = Duration::from_secs(1800);

fn run_ok(args: &[&str], what: &str) {
    let mut child = Guarded::spawn(savgs(args), what);
    let status = child.wait(LIMIT);
    assert!(status.success(), "{what}: exit status {status}");
}

/// `savgs fault ARGS --set sim.max_restarts=0` into `dir/name`: fault.json
/// and the case's log directory.
fn fault(dir: &TempDir, name: &str, args: &[&str]) -> (serde_json::Value, PathBuf) {
    let out = dir.path().join(name);
    let mut a = vec!["fault", "--quiet", "--out", out.to_str().unwrap(), "--set", "sim.max_restarts=0"];
    a.extend_from_slice(args);
    run_ok(&a, &format!("savgs fault {a:?}"));
    let j = read_json(&out.join("fault.json"));
    let case = j["suspension"].as_str().unwrap().to_string();
    (j, out.join(case).join("log"))
}

fn column(log: &Path, name: &str) -> Vec<f64> {
    let t = savgs_logger::read_stream(log, "plant").unwrap();
    t.f64(name).unwrap_or_else(|| panic!("no column {name}")).to_vec()
}

/// The passive car's largest |pitch| over manoeuvre 1 [rad].
fn passive_pitch_bound(dir: &TempDir) -> f64 {
    let out = dir.path().join("passive");
    run_ok(&["run", "--quiet", "--mode", "in-process", "--suspension", "passive", "--out", out.to_str().unwrap()], "savgs run passive");
    column(&out.join("passive/log"), "pitch_rad").iter().fold(0.0f64, |m, p| m.max(p.abs()))
}

/// The Done-when checks of one reversion without restart.
fn assert_reverts(j: &serde_json::Value, log: &Path, pitch_bound: f64, what: &str) {
    let f = |k: &str| j[k].as_f64().unwrap_or_else(|| panic!("{what}: {k} in {j}"));
    let (at_loss, min, settle, predicted) = (f("link_angle_at_loss_deg"), f("link_min_after_loss_deg"), f("settle_5deg_s"), f("settle_predicted_s"));
    let lost = j["lost_from_step"].as_u64().unwrap() as usize;
    let pitch = column(log, "pitch_rad");
    let pitch_max = pitch[lost..].iter().fold(0.0f64, |m, p| m.max(p.abs()));
    let e_err = column(log, "energy_error_j").iter().fold(0.0f64, |m, e| m.max(e.abs()));
    println!(
        "{what}: safe state {}, link {at_loss:.1} deg at the loss, min {min:.2} deg, settled within 5 deg after {settle:.3} s (predicted {predicted:.3} s, {:+.1} %), |pitch| after the loss {:.3} deg (passive bound {:.3} deg), max |E_err| {e_err:.2e} J",
        j["safe_state"],
        100.0 * (settle - predicted) / predicted,
        pitch_max.to_degrees(),
        pitch_bound.to_degrees()
    );
    assert!(at_loss.abs() > 30.0, "{what}: the link was only at {at_loss} deg when lost; the case tests nothing");
    assert!(min > -10.0, "{what}: the link swung to {min} deg");
    assert!(settle <= 0.6, "{what}: within 5 deg of 0 only {settle} s after the loss");
    assert!((settle - predicted).abs() <= 0.2 * predicted, "{what}: settled in {settle} s, the design model predicts {predicted} s");
    assert!(pitch_max <= 1.1 * pitch_bound, "{what}: |pitch| {pitch_max} rad beyond the passive car's {pitch_bound} rad + 10 %");
    assert!(e_err < 3.0, "{what}: E_err reached {e_err} J");
}

/// FL lost in manoeuvre 1's 1.1 g braking, held at Sat A; RL lost in the
/// acceleration without the offset, and at its offset in the cruise.
#[test]
fn unpowered_links_revert_without_swinging_through_zero() {
    let dir = TempDir::new("safe-state");
    let bound = passive_pitch_bound(&dir);
    for (name, args) in [
        ("fl-braking", ["--target", "FL", "--at", "10.5", "--duration", "12.5", "--suspension", "savgs-offset"]),
        ("rl-acceleration", ["--target", "RL", "--at", "3.0", "--duration", "5.0", "--suspension", "savgs"]),
        ("rl-offset", ["--target", "RL", "--at", "8.5", "--duration", "10.0", "--suspension", "savgs-offset"]),
    ] {
        let mut a = vec!["--mode", "in-process"];
        a.extend_from_slice(&args);
        let (j, log) = fault(&dir, name, &a);
        assert_eq!(j["periods_to_loss"].as_u64(), Some(2), "{name}: {j}");
        assert_reverts(&j, &log, bound, name);
    }
}

/// The same FL loss with the real process killed in lock-step gives the
/// same reversion, and its in-process replay is bit-identical to it.
#[test]
fn a_drive_killed_in_lockstep_reverts_without_swinging_through_zero() {
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new("safe-state-kill");
    let bound = passive_pitch_bound(&dir);
    let (j, log) = fault(&dir, "kill", &["--target", "FL", "--mode", "lockstep", "--at", "10.5", "--duration", "12.5"]);
    assert_eq!(j["periods_to_loss"].as_u64(), Some(2), "{j}");
    assert_reverts(&j, &log, bound, "FL killed in lock-step");
    // The in-process replay of the same outage (the drive's last answer
    // where the killed process gave it) is bit-identical to the kill.
    let last = j["last_answer_step"].as_u64().unwrap();
    let at = format!("{}", last as f64 / j["actuator_rate_hz"].as_f64().unwrap());
    let (r, replay) = fault(&dir, "replay", &["--target", "FL", "--mode", "in-process", "--at", &at, "--duration", "12.5"]);
    assert_eq!(r["last_answer_step"].as_u64(), Some(last), "{r}");
    if let Err(d) = savgs_logger::compare_logs(&log, &replay) {
        panic!("the lock-step kill and its in-process replay differ: {d}");
    }
    for k in ["lost_from_step", "link_min_after_loss_deg", "settle_5deg_s", "settle_predicted_s", "pitch_deviation_max_deg"] {
        assert_eq!(j[k], r[k], "{k}: lock-step {j}, replay {r}");
    }
    assert_clean(&before, "safe state, lock-step kill");
}
