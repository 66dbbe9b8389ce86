//! The fault matrix beyond a single drive (tests/tests/pipeline.rs has a
//! drive killed and hung in both modes, a hung supervisor and a stalled
//! logger; tests/tests/fault_sim_time.rs the lock-step faults in simulated
//! time): the plant killed, the logger killed, the supervisor killed in
//! simulated time and in real time, in lock-step and in real time.

mod common;

use common::*;
use std::path::Path;

/// fault.json's simulated figures (less the wall-clock span).
fn simulated(j: &serde_json::Value) -> serde_json::Value {
    let mut j = j.clone();
    j.as_object_mut().unwrap().remove("lost_wall_ms");
    j
}

/// The plant killed mid-run: the run fails (exit 1) with an error that
/// names the plant as the time master, and the log up to the loss is
/// readable. Nothing is left behind.
#[test]
fn a_dead_plant_fails_the_run_by_name_and_leaves_a_readable_log() {
    let _g = serial();
    let before = iox_entries();
    for mode in ["lockstep", "realtime"] {
        let dir = TempDir::new(&format!("dead-plant-{mode}"));
        let stderr = dir.path().join("stderr.txt");
        let out = dir.path().join("run");
        let a = ["run", "--suspension", "savgs", "--mode", mode, "--duration", "8", "--quiet", "--out", out.to_str().unwrap()];
        let mut cmd = savgs(&a);
        cmd.stderr(std::fs::File::create(&stderr).unwrap());
        let mut child = Guarded::spawn(cmd, &format!("savgs run --mode {mode}"));
        wait_until_stepping(&mut child, &out.join("savgs/log"));
        let found = children_matching(child.pid(), &["savgs-plant"]);
        assert_eq!(found.len(), 1, "{mode}: the plant in this run: {found:?}");
        // SAFETY: kill(2) on a child of our child.
        unsafe {
            libc::kill(found[0], libc::SIGKILL);
        }
        let status = child.wait(FAULT_LIMIT);
        let err = std::fs::read_to_string(&stderr).unwrap();
        assert_eq!(status.code(), Some(1), "{mode}: exit status {status}: {err}");
        assert!(
            err.contains("plant exited with signal: 9 (SIGKILL)") && err.contains("the plant is the time master") && !err.contains("panicked"),
            "{mode}: {err}"
        );
        let log = out.join("savgs/log");
        let plant = savgs_logger::read_stream(&log, "plant").unwrap_or_else(|e| panic!("{mode}: the plant log is unreadable: {e}"));
        assert!(plant.rows() > 0, "{mode}: no plant row recorded before the loss");
        let steps = plant.steps();
        assert!(steps.windows(2).all(|w| w[0] < w[1]), "{mode}: plant steps out of order");
        for s in ["drive-FL", "supervisor"] {
            assert!(savgs_logger::read_stream(&log, s).is_ok_and(|t| t.rows() > 0), "{mode}: stream {s} unreadable or empty");
        }
        println!("dead plant, {mode}: the log holds plant steps {}..={}", steps[0], steps[steps.len() - 1]);
    }
    assert_clean(&before, "dead plant");
}

/// The deterministic values of every row of `stream` in `a` equal those of
/// the same step in `b` (which holds every step), bit for bit.
fn assert_rows_match(a: &Path, b: &Path, stream: &str, what: &str) -> usize {
    let (ta, tb) = (savgs_logger::read_stream(a, stream).unwrap(), savgs_logger::read_stream(b, stream).unwrap());
    let row_b: std::collections::HashMap<u64, usize> = tb.steps().iter().enumerate().map(|(i, &k)| (k, i)).collect();
    let mut compared = 0;
    for col in ta.columns.iter().filter(|c| c.deterministic) {
        let cb = tb.column(&col.name).unwrap_or_else(|| panic!("{what}: {stream}.{} missing in the reference", col.name));
        for (i, k) in ta.steps().iter().enumerate() {
            let j = *row_b.get(k).unwrap_or_else(|| panic!("{what}: step {k} missing in the reference"));
            let (va, vb) = (col.data.get(i), cb.data.get(j));
            let same = match (va, vb) {
                (Some(savgs_ipc_types::Value::F64(x)), Some(savgs_ipc_types::Value::F64(y))) => x.to_bits() == y.to_bits(),
                (x, y) => x == y,
            };
            assert!(same, "{what}: {stream}.{} at step {k}: {va:?} vs {vb:?} in the fault-free run", col.name);
        }
        compared += 1;
    }
    compared
}

/// The logger killed mid-run, in lock-step and in real time: it is
/// restarted, the manifest's gaps are exactly the steps a stream does not
/// hold (in real time, where a drive or the supervisor may skip a sample it
/// fell behind on, the gaps are all missing), and the run completes. In lock-step every row recorded is bit-identical
/// to the fault-free in-process run's: the logger is not in the control
/// loop, so control is unaffected.
#[test]
fn a_killed_logger_leaves_an_exact_gap_and_control_unaffected() {
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new("killed-logger");
    let reference = dir.path().join("reference");
    let mut r = Guarded::spawn(
        savgs(&["run", "--suspension", "savgs", "--mode", "in-process", "--duration", "6", "--quiet", "--out", reference.to_str().unwrap()]),
        "reference",
    );
    assert!(r.wait(FAULT_LIMIT).success(), "the in-process reference failed");
    for mode in ["lockstep", "realtime"] {
        let d = TempDir::new(&format!("killed-logger-{mode}"));
        let args = ["run", "--suspension", "savgs", "--mode", mode, "--duration", "6"];
        let mut child = run_and_signal(&d, &args, "savgs", &["savgs-logger"], libc::SIGKILL);
        let status = child.wait(FAULT_LIMIT);
        assert!(status.success(), "{mode}: the run failed after the logger was killed: {status}");
        let s = read_json(&d.path().join("savgs/summary.json"));
        assert!(s["process_restarts"].as_u64() >= Some(1), "{mode}: {s}");
        let events = std::fs::read_to_string(d.path().join("savgs/events.log")).unwrap();
        assert!(events.contains("logger exited with signal: 9 (SIGKILL); restarted as incarnation 2"), "{mode}: {events}");
        let log = d.path().join("savgs/log");
        let last = s["steps"].as_u64().unwrap();
        let mut gaps = Vec::new();
        for stream in ["plant", "drive-FL", "drive-FR", "drive-RL", "drive-RR", "supervisor"] {
            gaps.push((stream, assert_gaps_exact(&log, stream, last, mode == "lockstep" || stream == "plant", mode)));
        }
        assert!(gaps[0].1 > 0, "{mode}: the plant stream has no gap: the kill cost nothing?");
        if mode == "lockstep" {
            for stream in ["plant", "drive-FL", "drive-RR", "supervisor"] {
                assert_rows_match(&log, &reference.join("savgs/log"), stream, mode);
            }
        }
        println!("killed logger, {mode}: steps missing per stream: {gaps:?}");
    }
    assert_clean(&before, "killed logger");
}

/// The supervisor killed, in simulated time (lock-step, twice: the same
/// figures and the same log) and in real time, and hung in real time: the
/// drives run without valid references for the outage, and the next
/// incarnation's references are valid again.
#[test]
fn a_killed_supervisor_in_simulated_time_is_reproducible_and_in_real_time_comes_back() {
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new("killed-supervisor");
    let args = ["--target", "supervisor", "--at", "2", "--duration", "3", "--suspension", "savgs"];
    let mut lockstep = args.to_vec();
    lockstep.extend(["--mode", "lockstep"]);
    let (a, log_a) = savgs_fault(&dir, "a", &lockstep);
    let (b, log_b) = savgs_fault(&dir, "b", &lockstep);
    assert_eq!(simulated(&a), simulated(&b), "two identical lock-step supervisor faults");
    if let Err(d) = savgs_logger::compare_logs(&log_a, &log_b) {
        panic!("two identical lock-step supervisor faults differ: {d}");
    }
    let u = |j: &serde_json::Value, k: &str| j[k].as_u64().unwrap_or_else(|| panic!("{k} in {j}"));
    assert_eq!(u(&a, "last_answer_step"), 2000, "{a}");
    assert_eq!(u(&a, "lost_periods"), 100, "the default --restart-after at 1 kHz: {a}");
    let sup = savgs_logger::read_stream(&log_a, "supervisor").unwrap();
    let inc = sup.u32("incarnation").unwrap();
    let first2 = sup.steps()[inc.iter().position(|&i| i == 2).expect("incarnation 2 answered")];
    assert_eq!(first2, 2101, "incarnation 2 answers from the rejoin step: {a}");
    let (rt, _) = savgs_fault(&dir, "rt", &[&args[..], &["--mode", "realtime"]].concat());
    assert!(u(&rt, "back_from_step") > u(&rt, "lost_from_step"), "{rt}");
    // Hung in real time: lost at the 20-period watchdog, reset, back.
    let (hung, _) = savgs_fault(&dir, "rt-hung", &[&args[..], &["--mode", "realtime", "--signal", "stop"]].concat());
    assert!(u(&hung, "back_from_step") > u(&hung, "lost_from_step"), "{hung}");
    assert!(u(&hung, "processes_reset") >= 1, "the hung supervisor was reset: {hung}");
    println!(
        "hung supervisor, real time: lost {} periods after its last answer, for {} periods",
        u(&hung, "periods_to_loss"),
        u(&hung, "lost_periods")
    );
    println!(
        "killed supervisor: lock-step lost {} periods (pitch {:.4} deg from the fault-free run); real time lost {} periods, {} after the last answer (pitch {:.4} deg over the outage)",
        u(&a, "lost_periods"),
        a["pitch_deviation_max_deg"].as_f64().unwrap(),
        u(&rt, "lost_periods"),
        u(&rt, "periods_to_loss"),
        rt["pitch_deviation_outage_deg"].as_f64().unwrap()
    );
    assert_clean(&before, "killed supervisor");
}

/// Two drives killed at once (`--target FL,RR`): in lock-step both are
/// lost and served again on the schedule, and the in-process replay of the
/// two outages is bit-identical; in real time both come back.
#[test]
fn two_drives_killed_at_once_follow_the_schedule_and_come_back_in_real_time() {
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new("two-drives");
    let args = ["--target", "FL,RR", "--at", "2", "--duration", "3", "--suspension", "savgs"];
    let (a, log_a) = savgs_fault(&dir, "lockstep", &[&args[..], &["--mode", "lockstep"]].concat());
    let (r, replay) = savgs_fault(&dir, "replay", &[&args[..], &["--mode", "in-process"]].concat());
    if let Err(d) = savgs_logger::compare_logs(&log_a, &replay) {
        panic!("two drives killed in lock-step and their in-process replay differ: {d}");
    }
    let u = |j: &serde_json::Value, k: &str| j[k].as_u64().unwrap_or_else(|| panic!("{k} in {j}"));
    let rr = &a["also_targets"][0];
    assert_eq!((a["target"].as_str(), rr["target"].as_str()), (Some("drive FL"), Some("drive RR")), "{a}");
    for t in [&a, rr] {
        assert_eq!((u(t, "last_answer_step"), u(t, "periods_to_loss"), u(t, "lost_periods")), (2000, 2, 100), "{t}");
    }
    assert_eq!(u(&a, "process_restarts"), 2, "{a}");
    assert_eq!(a["also_targets"], r["also_targets"], "lock-step {a}, replay {r}");
    let (rt, _) = savgs_fault(&dir, "rt", &[&args[..], &["--mode", "realtime"]].concat());
    let rt_rr = &rt["also_targets"][0];
    for t in [&rt, rt_rr] {
        assert!(u(t, "back_from_step") > u(t, "lost_from_step"), "{t}");
    }
    println!(
        "FL and RR killed at once: lock-step pitch {:.4} deg from the fault-free run; real time lost {} and {} periods (pitch {:.4} deg over the outage)",
        a["pitch_deviation_max_deg"].as_f64().unwrap(),
        u(&rt, "lost_periods"),
        u(rt_rr, "lost_periods"),
        rt["pitch_deviation_outage_deg"].as_f64().unwrap()
    );
    assert_clean(&before, "two drives at once");
}
