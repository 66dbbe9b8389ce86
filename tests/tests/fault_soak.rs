//! `savgs fault --soak N --seed S`: N kills at seeded random times and
//! targets in one run, each restarted. In lock-step (faults in simulated
//! time) the soak is reproducible bit for bit; in real time every kill is
//! still detected and every restart rejoins.
//! Either way the log is complete except for the gaps its manifest lists,
//! and nothing of the run is left behind.

mod common;

use common::*;
use std::path::PathBuf;

const STREAMS: [&str; 6] = ["plant", "drive-FL", "drive-FR", "drive-RL", "drive-RR", "supervisor"];

/// `savgs fault --soak 10 ARGS` into `dir/name`: fault.json and the log.
fn soak(dir: &TempDir, name: &str, args: &[&str]) -> (serde_json::Value, PathBuf) {
    let mut a = vec!["--soak", "10", "--suspension", "savgs"];
    a.extend_from_slice(args);
    savgs_fault(dir, name, &a)
}

/// Every fault detected and rejoined; the log complete but for its gaps.
fn assert_soak(j: &serde_json::Value, log: &std::path::Path, what: &str) {
    let faults = j["faults"].as_array().unwrap();
    assert_eq!(faults.len(), 10, "{what}: {j}");
    assert_eq!((j["detected"].as_u64(), j["rejoined"].as_u64()), (Some(10), Some(10)), "{what}: {j}");
    let last = savgs_logger::Manifest::read(log).unwrap().expected_steps.expect("the run's steps") - 1;
    let exact = |s: &str| j["mode"] == "lockstep" || s == "plant";
    let missing: u64 = STREAMS.iter().map(|s| assert_gaps_exact(log, s, last, exact(s), what)).sum();
    let (expected, recorded) = (j["samples_expected"].as_u64().unwrap(), j["samples_recorded"].as_u64().unwrap());
    assert_eq!(expected - recorded, missing, "{what}: the samples not recorded are the ones missing: {j}");
    let p = |k: &str| format!("p50 {} / p90 {} / max {}", j[k]["p50"], j[k]["p90"], j[k]["max"]);
    println!(
        "soak, {what}: detection latency [ms] {}, rejoin time [ms of simulated time] {}, [ms of wall-clock time] {}; {} samples in gaps of {expected}; restarts {}, resets {}",
        p("detection_ms"),
        p("rejoin_ms"),
        p("rejoin_wall_ms"),
        missing,
        j["process_restarts"],
        j["processes_reset"]
    );
}

#[test]
fn a_lockstep_soak_is_reproducible_and_every_kill_rejoins_on_schedule() {
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new("soak-lockstep");
    // Seed 2 hits the supervisor 3 times and the drives 7 (at most 3 each:
    // within the preset's max_restarts).
    let args = ["--mode", "lockstep", "--seed", "2"];
    let (a, log_a) = soak(&dir, "a", &args);
    assert_soak(&a, &log_a, "lock-step");
    let targets: Vec<&str> = a["faults"].as_array().unwrap().iter().map(|f| f["target"].as_str().unwrap()).collect();
    assert!(targets.contains(&"supervisor") && targets.iter().filter(|t| t.starts_with("drive")).count() >= 5, "{targets:?}");
    for f in a["faults"].as_array().unwrap() {
        assert_eq!(f["last_answer_step"], f["at_step"], "{f}");
        assert_eq!((f["rejoin_periods"].as_u64()), Some(100), "{f}");
        if f["target"] != "supervisor" {
            assert_eq!(f["detection_periods"].as_u64(), Some(2), "{f}");
        }
    }
    let (b, log_b) = soak(&dir, "b", &args);
    // The wall-clock span is the one figure that differs.
    let simulated = |j: &serde_json::Value| {
        let mut v = j["faults"].clone();
        v.as_array_mut().unwrap().iter_mut().for_each(|f| f["rejoin_wall_ms"] = serde_json::Value::Null);
        v
    };
    assert_eq!(simulated(&a), simulated(&b), "two identical lock-step soaks");
    if let Err(d) = savgs_logger::compare_logs(&log_a, &log_b) {
        panic!("two identical lock-step soaks differ: {d}");
    }
    assert_clean(&before, "lock-step soak");
}

/// Real time under load: a stress-ng CPU load on both cores (started and
/// stopped here) beside the machine's own, the pipeline at SCHED_FIFO. At
/// SCHED_OTHER that load starves the logger (measured on the 2-core VM: it
/// was reset again and again, 24000 of 90456 samples recorded) and with it
/// what the soak measures; `--sched fifo` (docs/realtime-policy.md) is
/// what a loaded real-time bench runs with.
#[test]
fn a_realtime_soak_under_load_detects_every_kill_and_rejoins_every_restart() {
    let _g = serial();
    assert_fifo_privilege();
    let before = iox_entries();
    let dir = TempDir::new("soak-realtime");
    let mut load = cpu_load();
    let (j, log) = soak(&dir, "rt", &["--mode", "realtime", "--sched", "fifo", "--seed", "2"]);
    assert!(load.child.try_wait().unwrap().is_none(), "the load ended before the soak did");
    drop(load);
    assert_soak(&j, &log, "real time under load, SCHED_FIFO");
    assert_eq!(j["processes_reset"], 0, "no live process reset under SCHED_FIFO: {j}");
    assert_clean(&before, "real-time soak under load");
}
