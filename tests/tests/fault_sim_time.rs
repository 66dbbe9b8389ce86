//! Faults in simulated time (`savgs fault --restart-after`, lock-step): the
//! plant runs the schedule, so that a fault study is as reproducible as the
//! rest of lock-step; its in-process replay is bit-identical to it; and a
//! kill and restart, in lock-step and in real time, costs the pitch less
//! than 0.1 deg.

mod common;

use common::*;

/// The fault-free run's pitch and a kill and restart's may differ by this
/// much (issue 17's Done-when) [deg].
const PITCH_TOLERANCE_DEG: f64 = 0.1;

/// FL killed in manoeuvre 1's 1.1 g braking, its link at Sat A: the
/// hardest drive fault of the manoeuvre.
const BRAKING: [&str; 8] = ["--target", "FL", "--at", "10.5", "--duration", "12.5", "--suspension", "savgs-offset"];

/// fault.json less what is measured in wall-clock time (`lost_wall_ms`) or
/// names the mode: the simulated figures.
fn simulated(j: &serde_json::Value) -> serde_json::Value {
    let mut j = j.clone();
    let m = j.as_object_mut().unwrap();
    m.remove("lost_wall_ms");
    m.remove("mode");
    j
}

/// A lock-step fault (`what`, its fault.json and log) and its in-process
/// replay: bit-identical logs, and the same simulated figures but for the
/// process restarts and resets, which in process are none.
fn assert_replayed((what, a, log_a): (&str, &serde_json::Value, &std::path::Path), (r, replay): (&serde_json::Value, &std::path::Path)) {
    if let Err(d) = savgs_logger::compare_logs(log_a, replay) {
        panic!("{what} and its in-process replay differ: {d}");
    }
    let (mut sa, mut sr) = (simulated(a), simulated(r));
    for k in ["process_restarts", "processes_reset"] {
        sa.as_object_mut().unwrap().remove(k);
        sr.as_object_mut().unwrap().remove(k);
    }
    assert_eq!(sa, sr, "{what} and its in-process replay");
}

fn with(args: &[&str], more: &[&str]) -> Vec<String> {
    args.iter().chain(more).map(|s| s.to_string()).collect()
}

fn strs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

/// Two identical lock-step fault commands give the same simulated figures
/// and bit-identical logs over every deterministic column; the in-process
/// replay of the same schedule (the restart included) is bit-identical to
/// them. The kill and restart (the default --restart-after) unpowers the
/// corner within 2 periods of the last answer, incarnation 2 serves after
/// exactly the outage, and the pitch stays within 0.1 deg of the
/// fault-free run.
#[test]
fn a_lockstep_fault_in_simulated_time_is_reproducible_and_replayed_in_process() {
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new("fault-sim-time");
    let lockstep = with(&BRAKING, &["--mode", "lockstep"]);
    let (a, log_a) = savgs_fault(&dir, "a", &strs(&lockstep));
    let (b, log_b) = savgs_fault(&dir, "b", &strs(&lockstep));
    assert_eq!(simulated(&a), simulated(&b), "two identical lock-step fault commands");
    if let Err(d) = savgs_logger::compare_logs(&log_a, &log_b) {
        panic!("two identical lock-step fault commands differ: {d}");
    }
    let u = |j: &serde_json::Value, k: &str| j[k].as_u64().unwrap_or_else(|| panic!("{k} in {j}"));
    let rate = a["actuator_rate_hz"].as_f64().unwrap();
    let outage = (a["restart_after_s"].as_f64().expect("restart_after_s in lock-step") * rate).round() as u64;
    assert_eq!(outage, 100, "the default --restart-after is 0.1 s at 1 kHz: {a}");
    let last = u(&a, "last_answer_step");
    assert_eq!(last, (10.5 * rate).round() as u64, "the last answer is the step of --at exactly: {a}");
    assert_eq!(u(&a, "periods_to_loss"), 2, "unpowered from the period after the last answer's: {a}");
    assert_eq!(u(&a, "lost_periods"), outage, "{a}");
    assert_eq!(u(&a, "back_from_step"), last + outage + 2, "incarnation 2 answers the rejoin step: {a}");
    assert_eq!((u(&a, "process_restarts"), u(&a, "processes_reset")), (1, 0), "{a}");
    let dev = a["pitch_deviation_max_deg"].as_f64().unwrap();
    assert!(a["pitch_deviation_outage_deg"].as_f64().unwrap() <= dev, "{a}");
    println!(
        "lock-step kill and restart of FL at 10.5 s after {outage} periods: pitch within {dev:.4} deg of the fault-free run (link {:.1} deg at the loss, {:.1} deg when taken back)",
        a["link_angle_at_loss_deg"].as_f64().unwrap(),
        a["link_angle_at_return_deg"].as_f64().unwrap()
    );
    assert!(dev > 0.0 && dev < PITCH_TOLERANCE_DEG, "pitch deviation {dev} deg: {a}");
    // The in-process replay: the drive silent over the same steps, its next
    // incarnation built from the rejoin step's plant sample.
    let (r, replay) = savgs_fault(&dir, "replay", &strs(&with(&BRAKING, &["--mode", "in-process"])));
    assert_replayed(("the lock-step fault", &a, &log_a), (&r, &replay));
    assert_clean(&before, "fault in simulated time");
}

/// A hang (SIGSTOP) in simulated time: the plant takes the drive as lost at
/// the step after its last answer, the orchestrator resets the hung
/// process, and the schedule and the log are those of a kill, bit for bit.
#[test]
fn a_hang_in_simulated_time_follows_the_schedule_of_a_kill() {
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new("fault-sim-time-hang");
    let args = ["--target", "RR", "--mode", "lockstep", "--at", "2", "--duration", "3", "--restart-after", "0.05"];
    let (kill, kill_log) = savgs_fault(&dir, "kill", &args);
    let (hang, hang_log) = savgs_fault(&dir, "hang", &strs(&with(&args, &["--signal", "stop"])));
    if let Err(d) = savgs_logger::compare_logs(&kill_log, &hang_log) {
        panic!("a hang and a kill in simulated time differ: {d}");
    }
    let (mut k, mut h) = (simulated(&kill), simulated(&hang));
    for j in [&mut k, &mut h] {
        j.as_object_mut().unwrap().remove("signal");
        j.as_object_mut().unwrap().remove("processes_reset");
    }
    assert_eq!(k, h, "a hang and a kill in simulated time");
    assert_eq!(hang["processes_reset"].as_u64(), Some(1), "the hung drive was reset: {hang}");
    assert_eq!(hang["lost_periods"].as_u64(), Some(50), "{hang}");
    assert_clean(&before, "hang in simulated time");
}

/// The same kill in real time: the restart takes what it takes in
/// wall-clock time, the corner is unpowered within the watchdog (the
/// orchestrator tells the plant of the death), incarnation 2 serves, and
/// the pitch stays within 0.1 deg of the fault-free run.
#[test]
fn a_kill_and_restart_in_real_time_keeps_the_pitch() {
    let _g = serial();
    assert_fifo_privilege();
    let before = iox_entries();
    let dir = TempDir::new("fault-real-time");
    // SCHED_FIFO, as a real-time bench runs (docs/realtime-policy.md): at
    // SCHED_OTHER on a shared machine the run's own deadline misses, fault
    // or not, are what the comparison would measure.
    let (j, _) = savgs_fault(&dir, "rt", &strs(&with(&BRAKING, &["--mode", "realtime", "--sched", "fifo"])));
    let u = |k: &str| j[k].as_u64().unwrap_or_else(|| panic!("{k} in {j}"));
    assert!(j["restart_after_s"].is_null(), "{j}");
    let rate = j["actuator_rate_hz"].as_f64().unwrap();
    let watchdog_periods = 20;
    assert!(u("periods_to_loss") <= watchdog_periods + 1, "unpowered only {} periods after the last answer: {j}", u("periods_to_loss"));
    assert!(u("back_from_step") > u("lost_from_step"), "{j}");
    let outage = j["pitch_deviation_outage_deg"].as_f64().unwrap();
    let whole = j["pitch_deviation_max_deg"].as_f64().unwrap();
    let summary = read_json(&dir.path().join("rt/savgs-offset/summary.json"));
    println!(
        "real-time kill and restart of FL at 10.5 s: unpowered {} periods after the last answer, lost for {} periods ({:.1} ms of simulated time), pitch within {whole:.4} deg of the fault-free run over the whole run ({outage:.4} deg over the outage), with {} deadline misses in it",
        u("periods_to_loss"),
        u("lost_periods"),
        u("lost_periods") as f64 * 1e3 / rate,
        summary["deadline_misses"]
    );
    assert!(
        whole < PITCH_TOLERANCE_DEG && outage <= whole,
        "pitch deviation {whole} deg over the run (at {} s), {outage} deg over the outage, after {} lost periods: {j}",
        j["pitch_deviation_max_at_s"],
        u("lost_periods")
    );
    assert_clean(&before, "real-time kill and restart");
}

/// Bad --restart-after values, and --restart-after in real time, are
/// refused by name with exit 2 before anything runs.
#[test]
fn a_bad_restart_after_is_refused_by_name() {
    let dir = TempDir::new("fault-restart-after-refused");
    for args in [
        vec!["--mode", "lockstep", "--restart-after", "0"],
        vec!["--mode", "lockstep", "--restart-after", "nan"],
        vec!["--mode", "realtime", "--restart-after", "0.1"],
    ] {
        let out = dir.path().join("refused");
        let mut a = vec!["fault", "--quiet", "--out", out.to_str().unwrap()];
        a.extend_from_slice(&args);
        let o = savgs(&a).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("--restart-after") && !err.contains("panicked"), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?}: a run directory was made");
    }
}

/// The supervisor killed in simulated time and restarted: the drives run
/// without a valid reference over the outage, the next incarnation serves
/// from the rejoin step, and the in-process replay of the schedule (driven
/// by the same exchange core) is bit-identical to the lock-step run.
#[test]
fn a_supervisor_fault_in_simulated_time_is_replayed_in_process_bit_for_bit() {
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new("fault-sim-time-supervisor");
    let args = ["--target", "supervisor", "--at", "2", "--duration", "3", "--restart-after", "0.05", "--suspension", "savgs-offset"];
    let (a, log_a) = savgs_fault(&dir, "lockstep", &strs(&with(&args, &["--mode", "lockstep"])));
    let (r, replay) = savgs_fault(&dir, "replay", &strs(&with(&args, &["--mode", "in-process"])));
    assert_replayed(("the lock-step supervisor fault", &a, &log_a), (&r, &replay));
    assert_eq!(a["lost_periods"].as_u64(), Some(50), "{a}");
    assert_eq!(a["process_restarts"].as_u64(), Some(1), "{a}");
    assert_clean(&before, "supervisor fault in simulated time");
}
