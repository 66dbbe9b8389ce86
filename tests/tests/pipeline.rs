//! The process pipeline end to end: the `savgs` binary launching the plant,
//! four drives, the supervisor and the logger.

mod common;

use common::*;
use std::io::Write;
use std::path::Path;
use std::time::Duration;

const LIMIT: Duration = Duration::from_secs(1800);

fn run_ok(args: &[&str], what: &str) {
    let mut child = Guarded::spawn(savgs(args), what);
    let status = child.wait(LIMIT);
    assert!(status.success(), "{what}: exit status {status}");
}

fn assert_all_recorded(summary: &Path) {
    let s = read_json(summary);
    let expected = s["samples_expected"].as_u64().unwrap();
    let recorded = s["samples_recorded"].as_u64().unwrap();
    assert!(expected > 0, "{}: nothing expected", summary.display());
    assert_eq!(recorded, expected, "{}: samples recorded != expected", summary.display());
}

fn bit_identical(pin: Option<&str>) {
    let _g = serial();
    let before = iox_entries();
    let a = TempDir::new("lockstep");
    let b = TempDir::new("inprocess");
    let out_a = a.path().to_str().unwrap();
    let out_b = b.path().to_str().unwrap();
    let mut args = vec!["run", "--suspension", "savgs", "--mode", "lockstep", "--quiet", "--out", out_a];
    if let Some(cpu) = pin {
        args.extend(["--pin-cpu", cpu]);
    }
    run_ok(&args, "savgs run (lockstep)");
    run_ok(&["run", "--suspension", "savgs", "--mode", "in-process", "--quiet", "--out", out_b], "savgs run (in-process)");
    if let Err(d) = savgs_logger::compare_logs(&a.path().join("savgs/log"), &b.path().join("savgs/log")) {
        panic!("lock-step and in-process logs differ: {d}");
    }
    assert_all_recorded(&a.path().join("savgs/summary.json"));
    assert_all_recorded(&b.path().join("savgs/summary.json"));
    assert_clean(&before, "bit-identical test");
}

#[test]
fn lockstep_is_bit_identical_to_in_process_unpinned() {
    bit_identical(None);
}

#[test]
fn lockstep_is_bit_identical_to_in_process_pinned_to_one_core() {
    bit_identical(Some("0"));
}

/// `--set` reaches every process: the processes load the run directory's
/// edited snapshot, so lock-step stays bit-identical to the in-process run
/// of the same override, and the override shows in the supervisor's log.
#[test]
fn a_set_override_reaches_every_process() {
    let _g = serial();
    let before = iox_entries();
    let a = TempDir::new("set-lockstep");
    let b = TempDir::new("set-inprocess");
    for (mode, out) in [("lockstep", a.path()), ("in-process", b.path())] {
        let out = out.to_str().unwrap();
        let args = [
            "run",
            "--suspension",
            "savgs-offset",
            "--duration",
            "1",
            "--mode",
            mode,
            "--set",
            "control.theta_offset_deg=60",
            "--quiet",
            "--out",
            out,
        ];
        run_ok(&args, &format!("savgs run --set ({mode})"));
    }
    if let Err(d) = savgs_logger::compare_logs(&a.path().join("savgs-offset/log"), &b.path().join("savgs-offset/log")) {
        panic!("lock-step and in-process logs differ under --set: {d}");
    }
    let control = std::fs::read_to_string(a.path().join("config/preset/control.toml")).unwrap();
    assert!(control.contains("theta_offset_deg = 60") && control.contains("# savgs: --set control.theta_offset_deg=60 applied to"), "{control}");
    // At rest, once the links have reached the offset, the blend of eq. (21a)
    // is theta_off: 60 deg here, against the preset's 90.
    let sup = savgs_logger::read_stream(&a.path().join("savgs-offset/log"), "supervisor").unwrap();
    let blend = sup.f64("blend_fl_rad").unwrap().last().copied().unwrap().to_degrees();
    assert!((blend - 60.0).abs() < 2.0, "blend {blend:.2} deg at the end, expected about 60 deg (theta_off)");
    assert!(std::fs::read_to_string(a.path().join("report.md")).unwrap().contains("`--set control.theta_offset_deg=60`"));
    assert_clean(&before, "--set override");
}

/// A `--set` the tool cannot apply is an exit-2 error naming the argument
/// and the key, before any run directory is made.
#[test]
fn a_bad_set_override_names_the_argument_and_writes_nothing() {
    let dir = TempDir::new("set-bad");
    let out = dir.path().join("run");
    for (arg, says) in [
        ("control.theta_mx_deg=150", "no key `theta_mx_deg`"),
        ("control.theta_max_deg=500", "theta_max_deg"),
        ("maneuver.brake_decel_g=fast", "brake_decel_g"),
        ("tyres.mu=1", "unknown file `tyres`"),
    ] {
        let o = savgs(&["run", "--set", arg, "--quiet", "--out", out.to_str().unwrap()]).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "--set {arg}: {err}");
        assert!(err.contains(arg.split('=').next().unwrap()) && err.contains(says), "--set {arg}: {err}");
        assert!(!err.contains("panicked"), "--set {arg}: {err}");
        assert!(!out.exists(), "--set {arg}: a run directory was made");
    }
}

/// `--pin-cpu` with a CPU the machine does not have is refused before
/// anything starts: exit 2, naming the argument and the CPUs there are,
/// and no run directory. The same for every command that takes it.
#[test]
fn a_cpu_the_machine_does_not_have_is_refused_before_anything_starts() {
    let _g = serial();
    let dir = TempDir::new("pin-bad");
    let out = dir.path().join("run");
    // The previous test's processes may still be ending and its entries
    // still going: start from a settled machine.
    let settled = || {
        let t0 = std::time::Instant::now();
        loop {
            let a = iox_entries();
            std::thread::sleep(std::time::Duration::from_millis(200));
            if savgs_processes().is_empty() && iox_entries() == a || t0.elapsed() > std::time::Duration::from_secs(10) {
                return a;
            }
        }
    };
    let before = settled();
    for cmd in ["run", "bench", "jitter", "fault"] {
        let o = savgs(&[cmd, "--pin-cpu", "999", "--out", out.to_str().unwrap()]).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "savgs {cmd} --pin-cpu 999: {err}");
        assert!(err.contains("--pin-cpu") && err.contains("CPU 999 is not available; the CPUs this process may run on: "), "savgs {cmd}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(!out.exists(), "savgs {cmd} --pin-cpu 999 made a run directory");
    }
    let after = settled();
    assert!(
        savgs_processes().is_empty() && after == before,
        "nothing was started: processes {:?}, entries before {before:?} after {after:?}",
        savgs_processes()
    );
}

/// `savgs bench`: bench.md has the three rows, each of the header's width.
#[test]
fn bench_writes_its_table() {
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new("bench");
    let mut cmd = savgs(&["bench", "--seconds", "0.3", "--out", dir.path().to_str().unwrap()]);
    cmd.stdout(std::process::Stdio::null()).stderr(std::process::Stdio::null());
    let mut child = Guarded::spawn(cmd, "savgs bench");
    let status = child.wait(LIMIT);
    assert!(status.success(), "savgs bench: {status}");
    let md = std::fs::read_to_string(dir.path().join("bench.md")).unwrap();
    let tables = assert_md_tables(&md, "bench.md");
    assert_eq!(tables[0].rows.len(), 3, "in-process, pipeline, IPC floor: {md}");
    assert!(dir.path().join("bench.json").is_file());
    assert_clean(&before, "savgs bench");
}

/// A real-time run's summary carries the plant's wake-up lateness.
#[test]
fn a_realtime_summary_has_the_wake_up_lateness() {
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new("rt-summary");
    run_ok(
        &["run", "--suspension", "savgs", "--mode", "realtime", "--duration", "1.5", "--quiet", "--out", dir.path().to_str().unwrap()],
        "savgs run realtime",
    );
    let s = read_json(&dir.path().join("savgs/summary.json"));
    assert_eq!(s["mode"], "realtime");
    let q: Vec<f64> =
        ["rt_wake_late_p50_us", "rt_wake_late_p99_us", "rt_wake_late_max_us"].iter().map(|k| s[*k].as_f64().unwrap_or(f64::NAN)).collect();
    assert!(q.iter().all(|v| v.is_finite() && *v >= 0.0) && q.windows(2).all(|w| w[0] <= w[1]), "{q:?} in {s}");
    let over = s["rt_wake_late_over_one_period"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&over), "{over}");
    assert_clean(&before, "realtime summary");
}

/// A drive that dies past `max_restarts` is not restarted: its corner stays
/// unpowered to the end, the run completes, and the summary says so.
#[test]
fn a_drive_dead_past_max_restarts_leaves_its_corner_unpowered_and_the_run_completes() {
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new("given-up");
    let mut child = run_and_signal(
        &dir,
        &["run", "--suspension", "savgs", "--set", "sim.max_restarts=0"],
        "savgs",
        &["savgs-drive", "--corner FR"],
        libc::SIGKILL,
    );
    let status = child.wait(LIMIT);
    assert!(status.success(), "the run failed after a drive was given up: {status}");
    let s = read_json(&dir.path().join("savgs/summary.json"));
    assert_eq!((s["process_restarts"].as_u64(), s["processes_given_up"].as_u64()), (Some(0), Some(1)), "{s}");
    let events = std::fs::read_to_string(dir.path().join("savgs/events.log")).unwrap();
    assert!(events.contains("drive FR") && events.contains("not restarted (max_restarts = 0 reached)"), "{events}");
    let table = savgs_logger::read_stream(&dir.path().join("savgs/log"), "plant").unwrap();
    let mode = table.u32("link_drive_fr").unwrap();
    let lost = mode.iter().position(|&m| m == savgs_ipc_types::LINK_UNPOWERED).expect("FR went unpowered");
    assert!(mode[lost..].iter().all(|&m| m == savgs_ipc_types::LINK_UNPOWERED), "FR came back without a restart");
    assert_eq!(table.steps().last().copied(), Some(s["steps"].as_u64().unwrap()), "the plant ran to the end");
    assert_clean(&before, "given-up drive");
}

/// A bin directory with every process binary but `savgs-drive`: the
/// passive case (plant and logger only) runs, every SAVGS case fails.
fn bin_dir_without_drive(dir: &Path) -> std::path::PathBuf {
    let bins = dir.join("bin");
    std::fs::create_dir_all(&bins).unwrap();
    for b in ["savgs-plant", "savgs-logger", "savgs-supervisor"] {
        std::os::unix::fs::symlink(bin(b), bins.join(b)).unwrap();
    }
    bins
}

/// [`bin_dir_without_drive`] with `script` as the drive.
fn bin_dir_with_drive_script(dir: &Path, script: &str) -> std::path::PathBuf {
    let bins = bin_dir_without_drive(dir);
    let fake = bins.join("savgs-drive");
    std::fs::write(&fake, script).unwrap();
    std::fs::set_permissions(&fake, std::os::unix::fs::PermissionsExt::from_mode(0o755)).unwrap();
    bins
}

/// Runs `cmd` with the binaries of `bins` to its end (at most 5 min); its
/// exit status and its stderr.
fn run_with_bins(mut cmd: std::process::Command, bins: &Path, what: &str) -> (std::process::ExitStatus, String) {
    cmd.env("SAVGS_BIN_DIR", bins).stdout(std::process::Stdio::null()).stderr(std::process::Stdio::piped());
    let mut child = Guarded::spawn(cmd, what);
    let status = child.wait(Duration::from_secs(300));
    let mut err = String::new();
    std::io::Read::read_to_string(child.child.stderr.as_mut().unwrap(), &mut err).unwrap();
    (status, err)
}

/// A process that exits before it is ready fails its case at once, named
/// with its exit status and last words, not after `startup_timeout_ms`
/// (set to 10 min here, beyond the test's own limit): the readiness
/// barrier watches the children while it waits.
#[test]
fn a_process_that_exits_at_startup_fails_the_case_at_once() {
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new("startup-exit");
    let bins = bin_dir_with_drive_script(dir.path(), "#!/bin/sh\necho 'drive: no bridge on this bench' >&2\nexit 3\n");
    let out = dir.path().join("run");
    let cmd = savgs(&[
        "run",
        "--suspension",
        "savgs",
        "--duration",
        "1.5",
        "--set",
        "sim.startup_timeout_ms=600000",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    let (status, err) = run_with_bins(cmd, &bins, "savgs run with a drive that exits");
    assert_eq!(status.code(), Some(1), "{err}");
    assert!(err.contains("readiness barrier: not ready: ") && !err.contains("not ready after"), "{err}");
    assert!(err.contains("exited with exit status: 3") && err.contains("no bridge on this bench"), "{err}");
    assert_clean(&before, "startup exit");
}

/// One case that cannot run does not cost the others: they run, report.md
/// and their summaries are written, and the exit is 1 naming the case.
#[test]
fn a_failed_case_keeps_the_others_and_names_itself() {
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new("failed-case");
    let out = dir.path().join("run");
    let mut cmd = savgs(&["run", "--suspension", "savgs,passive", "--duration", "1.5", "--quiet", "--out", out.to_str().unwrap()]);
    cmd.env("SAVGS_BIN_DIR", bin_dir_without_drive(dir.path())).stderr(std::process::Stdio::piped());
    let o = cmd.output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("case savgs") && err.contains("savgs-drive") && err.contains("report.md"), "{err}");
    assert_all_recorded(&out.join("passive/summary.json"));
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("| | passive |") && report.contains("## Failed cases") && report.contains("- savgs: "), "{report}");
    assert_clean(&before, "failed case");
}

/// A sweep with failed runs still writes sweep.json, Fig. 17 and report.md
/// for the runs that completed, lists each failure, and exits 1.
#[test]
fn a_sweep_with_failed_runs_keeps_the_others() {
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new("failed-sweep");
    let out = dir.path().join("sweep");
    let mut cmd = savgs(&["sweep", "m2", "--durations", "3", "--suspension", "passive,savgs", "--quiet", "--out", out.to_str().unwrap()]);
    cmd.env("SAVGS_BIN_DIR", bin_dir_without_drive(dir.path())).stdout(std::process::Stdio::null()).stderr(std::process::Stdio::piped());
    let o = cmd.output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("1 of 2 runs failed") && err.contains("ramp 3 s savgs"), "{err}");
    let sweep = read_json(&out.join("sweep.json"));
    assert_eq!(sweep["runs"].as_array().unwrap().len(), 1, "{sweep}");
    assert_eq!(sweep["runs"][0]["suspension"], "passive");
    assert_eq!(sweep["failed"][0]["suspension"], "savgs");
    assert!(sweep["failed"][0]["error"].as_str().unwrap().contains("savgs-drive"), "{sweep}");
    assert!(out.join("fig17-sweep.png").is_file() && out.join("fig17-sweep.svg").is_file());
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("## Incomplete sweep"), "{md}");
    assert_md_tables(&md, "the sweep's report.md");
    assert_clean(&before, "failed sweep");
}

/// `savgs jitter` measures the OS baseline (cyclictest) and the real-time
/// pipeline in one run, interleaved in slices (here 2 of 1 s), and writes
/// both side by side: the pooled figures and each slice's own. No time is
/// asserted: only that every figure is there, consistent, and nothing is
/// left behind.
#[test]
fn jitter_writes_the_pipeline_beside_the_os_baseline() {
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new("jitter");
    let cyclic_before: Vec<String> = std::fs::read_dir("/dev/shm").unwrap().flatten().map(|e| e.file_name().to_string_lossy().into_owned()).collect();
    run_ok(&["jitter", "--seconds", "2", "--slices", "2", "--out", dir.path().to_str().unwrap()], "savgs jitter");
    let j = read_json(&dir.path().join("jitter.json"));
    for source in ["os_baseline", "plant_wake"] {
        let l = &j[source];
        let samples = l["samples"].as_u64().unwrap();
        assert!(samples > 1000, "{source}: {samples} samples in 2 s at 1 kHz");
        let q: Vec<f64> = ["min_us", "p50_us", "p90_us", "p99_us", "p999_us", "max_us"].iter().map(|k| l[*k].as_f64().unwrap()).collect();
        assert!(q.windows(2).all(|w| w[0] <= w[1]) && q[0] >= 0.0, "{source}: percentiles out of order {q:?}");
    }
    assert_eq!(j["drive_answer"].as_array().unwrap().len(), 4, "{j}");
    assert!(j["ratio_p50"].as_f64().unwrap() > 0.0);
    assert!(j["processes_reset"].as_u64().is_some(), "{j}");
    assert_eq!((j["seconds"].as_f64(), j["slice_seconds"].as_f64()), (Some(2.0), Some(1.0)), "{j}");
    // The slices, in the order they ran, the baseline first in slice 0 and
    // the pipeline first in slice 1; the pooled counts are their sums.
    let slices = j["slices"].as_array().unwrap();
    assert_eq!(slices.len(), 2, "{j}");
    let sum = |f: &dyn Fn(&serde_json::Value) -> u64| slices.iter().map(f).sum::<u64>();
    for source in ["os_baseline", "plant_wake"] {
        assert_eq!(j[source]["samples"].as_u64().unwrap(), sum(&|s| s[source]["samples"].as_u64().unwrap()), "{source}: {j}");
        for s in slices {
            assert!(s[source]["max_us"].as_f64().unwrap() <= j[source]["max_us"].as_f64().unwrap(), "{source}: {s}");
            assert!(s[source]["p50_us"].as_f64().unwrap() <= s[source]["p99_us"].as_f64().unwrap(), "{source}: {s}");
        }
    }
    for key in ["deadline_misses", "processes_reset", "samples_expected", "samples_recorded"] {
        assert_eq!(j[key].as_u64().unwrap(), sum(&|s| s[key].as_u64().unwrap()), "{key}: {j}");
    }
    let held: u64 = j["drive_held_periods"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap()).sum();
    assert_eq!(held, sum(&|s| s["held_periods"].as_u64().unwrap()), "{j}");
    for (i, s) in slices.iter().enumerate() {
        assert_eq!(s["slice"], i as u64);
        assert_eq!(s["first"], ["baseline", "pipeline"][i], "{s}");
        assert_eq!(s["dir"], format!("savgs/slice-{i}"), "{s}");
        let slice_dir = dir.path().join("savgs").join(format!("slice-{i}"));
        assert!(slice_dir.join("log").join("manifest.json").is_file(), "{}: no log", slice_dir.display());
        let kept = std::fs::read_to_string(slice_dir.join("cyclictest.txt")).unwrap();
        assert!(kept.contains("# Max Latencies:") && !kept.lines().any(|l| l.ends_with(" 000000")), "slice {i}: cyclictest.txt");
    }
    let md = std::fs::read_to_string(dir.path().join("jitter.md")).unwrap();
    assert!(md.contains("OS baseline (cyclictest)") && md.contains("pipeline: plant wake-up") && md.contains("the orchestrator reset: "), "{md}");
    assert!(md.contains("interleaved in 2 slices of 1 s"), "{md}");
    let tables = assert_md_tables(&md, "jitter.md");
    assert_eq!(tables[0].rows.len(), 6, "the baseline, the plant and four drives: {md}");
    assert_eq!(tables[1].rows.len(), 2, "a row per slice: {md}");
    assert!(dir.path().join("fig-jitter.png").is_file() && dir.path().join("fig-jitter.svg").is_file());
    // cyclictest's own statistics file goes with it.
    let left: Vec<String> = std::fs::read_dir("/dev/shm")
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("cyclictest") && !cyclic_before.contains(n))
        .collect();
    assert!(left.is_empty(), "{left:?}");
    assert_clean(&before, "jitter");
}

/// A jitter slice that fails names itself and keeps the slices before it:
/// here every drive starting afresh after the first four (the second
/// slice's) exits at once.
#[test]
fn a_failed_jitter_slice_names_itself_and_keeps_the_earlier_ones() {
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new("jitter-slice-fails");
    let starts = dir.path().join("drive-starts");
    let script = format!(
        "#!/bin/sh\ncase \" $* \" in *\" --incarnation 1 \"*)\n  echo x >> '{starts}'\n  if [ \"$(wc -l < '{starts}')\" -gt 4 ]; then echo 'drive: no bridge in the second slice' >&2; exit 3; fi;;\nesac\nexec '{real}' \"$@\"\n",
        starts = starts.display(),
        real = bin("savgs-drive").display()
    );
    let bins = bin_dir_with_drive_script(dir.path(), &script);
    let out = dir.path().join("run");
    let cmd = savgs(&["jitter", "--seconds", "2", "--slices", "2", "--out", out.to_str().unwrap()]);
    let (status, err) = run_with_bins(cmd, &bins, "savgs jitter with a drive that fails in slice 1");
    assert_eq!(status.code(), Some(1), "{err}");
    assert!(err.contains("slice-1 of 2 slices (the pipeline)") && err.contains("no bridge in the second slice"), "{err}");
    assert!(err.contains(&format!("the slices before it are kept in {}", out.display())), "{err}");
    assert!(out.join("savgs/slice-0/log/manifest.json").is_file() && out.join("savgs/slice-0/cyclictest.txt").is_file(), "{err}");
    assert!(!out.join("jitter.json").exists(), "{err}");
    assert_clean(&before, "failed jitter slice");
}

#[test]
fn main_job_writes_every_output() {
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new("main-job");
    let mut cmd = savgs(&["run", "--quiet", "--out", dir.path().to_str().unwrap()]);
    cmd.stdout(std::process::Stdio::piped());
    let mut child = Guarded::spawn(cmd, "savgs run");
    let mut stdout = child.child.stdout.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut stdout, &mut s).map(|_| s)
    });
    let status = child.wait(LIMIT);
    assert!(status.success(), "savgs run: exit status {status}");
    let terminal = reader.join().unwrap().unwrap();
    // The key figures, on the terminal and in report.md (with the paper's
    // comparison): every row has the header's columns, and the passive
    // car's power figures do not apply.
    let report = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    for (what, md) in [("the terminal", &terminal), ("report.md", &report)] {
        let tables = assert_md_tables(md, what);
        assert_eq!(passive_power_cells(&tables), Ok(3), "{what}: power peak, mean and regen peak of the passive car\n{md}");
    }
    assert!(report.contains("| max \\|E_err\\| (J) |") && report.contains("| energy input (kJ) |"), "{report}");
    for f in [
        "report.md",
        "fig12-speed.png",
        "fig12-speed.svg",
        "fig14-pitch.png",
        "fig15-power.svg",
        "fig15-peak-savgs.png",
        "fig15-peak-savgs-offset.svg",
        "fig16-torque-speed.png",
        "config/preset/vehicle.toml",
        "config/m1.toml",
    ] {
        assert!(dir.path().join(f).is_file(), "missing {f}");
    }
    let keys = [
        "maneuver",
        "suspension",
        "mode",
        "actuator_rate_hz",
        "sim_time_s",
        "wall_time_s",
        "steps",
        "pitch_max_deg",
        "pitch_min_deg",
        "pitch_accel_mean_deg",
        "pitch_brake_mean_deg",
        "pitch_brake_peak_deg",
        "clearance_variation_front_mm",
        "clearance_variation_rear_mm",
        "power_peak_w",
        "power_peak_regen_w",
        "power_peak_corners_w",
        "power_peak_link_angles_deg",
        "power_mean_w",
        "energy_input_j",
        "energy_error_max_j",
        "energy_error_sides_max_j",
        "samples_expected",
        "samples_recorded",
        "deadline_misses",
        "process_restarts",
        "processes_given_up",
        "processes_reset",
        "unnotified_samples",
    ];
    for case in ["passive", "savgs", "savgs-offset"] {
        let p = dir.path().join(case).join("summary.json");
        let s = read_json(&p);
        for k in keys {
            assert!(!s[k].is_null(), "{}: no key {k}", p.display());
        }
        assert_eq!(s["mode"], "lockstep");
        assert_eq!(s["suspension"], case);
        assert!(s["rt_wake_late_p50_us"].is_null() && s["rt_wake_late_max_us"].is_null(), "lock-step has no wake-up lateness: {s}");
        assert_all_recorded(&p);
        assert!(dir.path().join(case).join(format!("fig13-energy-{case}.png")).is_file());
    }
    assert_clean(&before, "main job");
}

#[test]
fn two_runs_at_once_do_not_interfere() {
    let _g = serial();
    let before = iox_entries();
    let a = TempDir::new("parallel-a");
    let b = TempDir::new("parallel-b");
    let args = |out: &str| -> Vec<String> {
        ["run", "--suspension", "savgs-offset", "--duration", "4", "--quiet", "--out", out].iter().map(|s| s.to_string()).collect()
    };
    let mut ca = Guarded::spawn(savgs(&args(a.path().to_str().unwrap()).iter().map(String::as_str).collect::<Vec<_>>()), "run A");
    let mut cb = Guarded::spawn(savgs(&args(b.path().to_str().unwrap()).iter().map(String::as_str).collect::<Vec<_>>()), "run B");
    assert!(ca.wait(LIMIT).success(), "run A failed");
    assert!(cb.wait(LIMIT).success(), "run B failed");
    // Same inputs, separate run ids: the two logs must be the same to the bit.
    if let Err(d) = savgs_logger::compare_logs(&a.path().join("savgs-offset/log"), &b.path().join("savgs-offset/log")) {
        panic!("two simultaneous runs differ: {d}");
    }
    assert_all_recorded(&a.path().join("savgs-offset/summary.json"));
    assert_all_recorded(&b.path().join("savgs-offset/summary.json"));
    assert_clean(&before, "two runs at once");
}

#[test]
fn ctrl_c_stops_every_process_and_leaves_a_readable_log() {
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new("ctrl-c");
    let mut child = Guarded::spawn(savgs(&["run", "--suspension", "savgs", "--quiet", "--out", dir.path().to_str().unwrap()]), "savgs run");
    wait_until_stepping(&mut child, &dir.path().join("savgs/log"));
    // As a terminal does: SIGINT to the whole foreground process group.
    unsafe {
        libc::kill(-child.pid(), libc::SIGINT);
    }
    let status = child.wait(Duration::from_secs(60));
    assert_eq!(status.code(), Some(130), "exit status {status}");
    let table = savgs_logger::read_stream(&dir.path().join("savgs/log"), "plant").expect("plant log readable after Ctrl-C");
    assert!(table.rows() > 0);
    let manifest = savgs_logger::Manifest::read(&dir.path().join("savgs/log")).expect("manifest readable after Ctrl-C");
    assert!(manifest.stream("plant").is_some());
    assert_clean(&before, "Ctrl-C");
}

#[test]
fn a_killed_drive_is_restarted_and_the_run_completes() {
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new("kill-drive");
    let mut child = run_and_signal(&dir, &["run", "--suspension", "savgs-offset"], "savgs-offset", &["savgs-drive", "--corner RL"], libc::SIGKILL);
    let status = child.wait(LIMIT);
    assert!(status.success(), "the run failed after a drive was killed: {status}");
    let s = read_json(&dir.path().join("savgs-offset/summary.json"));
    assert_eq!(s["process_restarts"], 1, "{s}");
    let events = std::fs::read_to_string(dir.path().join("savgs-offset/events.log")).unwrap();
    assert!(
        events
            .contains("case savgs-offset: drive RL exited with signal: 9 (SIGKILL); restarted as incarnation 2 (its corner runs unpowered meanwhile"),
        "{events}"
    );
    // The plant took the restarted drive back: its incarnation drove RL at the end.
    let table = savgs_logger::read_stream(&dir.path().join("savgs-offset/log"), "plant").unwrap();
    let inc = table.u32("drive_incarnation_rl").unwrap();
    assert_eq!(*inc.last().unwrap(), 2);
    // Fail-safe reversion in between: told by the orchestrator that the
    // drive died, the plant ran RL unpowered (no torque; the strut drives the
    // link towards rotation 0) until incarnation 2 answered, without waiting
    // for the lock-step deadline. Every other corner stayed driven.
    let mode = table.u32("link_drive_rl").unwrap();
    let first2 = inc.iter().position(|&i| i == 2).unwrap();
    let unpowered: Vec<usize> = (0..mode.len()).filter(|&k| mode[k] == savgs_ipc_types::LINK_UNPOWERED).collect();
    assert!(!unpowered.is_empty(), "RL was never unpowered between its incarnations");
    assert!(unpowered.iter().all(|&k| k < first2 && inc[k] == 0), "unpowered steps {unpowered:?}, incarnation 2 from step {first2}");
    assert!(inc[..unpowered[0]].iter().skip(1).all(|&i| i == 1), "incarnation 1 until the loss");
    for c in ["fl", "fr", "rr"] {
        assert!(table.u32(&format!("link_drive_{c}")).unwrap().iter().all(|&m| m == savgs_ipc_types::LINK_TORQUE), "{c} left torque mode");
    }
    assert_clean(&before, "killed drive");
}

/// The resets of a real-time run. `target` (the process the test hung, as
/// events.log names it, e.g. "drive FL (incarnation 1)") was reset exactly
/// once, and every reset the run counted (`counted`: the summary's
/// `processes_reset`) is one that events.log announces. Real time on a
/// 2-core VM promises no scheduling: a live process can miss the 20-period
/// watchdog too (docs/realtime.md, "Lost wake-ups and starved processes").
/// Such a reset is the watchdog doing its job, not a fault of the target,
/// so it is allowed when it is a watchdog's (or the logger-stall check's)
/// and is printed.
fn assert_realtime_resets(events: &str, counted: u64, target: &str, what: &str) {
    let resets: Vec<&str> = events.lines().filter(|l| l.contains(": killed, to be restarted")).collect();
    let of_target = resets.iter().filter(|l| l.contains(target)).count();
    assert_eq!(of_target, 1, "{what}: {target} reset {of_target} times: {events}");
    assert_eq!(resets.len() as u64, counted, "{what}: {counted} resets counted, {} announced: {events}", resets.len());
    for l in resets.iter().filter(|l| !l.contains(target)) {
        assert!(
            l.contains("(silent for realtime_watchdog_ms = ") || l.contains("stalled while still running (no progress for "),
            "{what}: a reset that is not a watchdog's: {l}"
        );
        // Straight to stderr: eprintln! in a passing test is captured by the
        // test harness, and this should show in a CI log.
        let _ = writeln!(std::io::stderr(), "{what}: besides {target}, the real-time watchdog reset another process: {l}");
    }
}

/// The last step drive `corner` (e.g. "FL") answered as `incarnation`.
fn last_answer(log: &Path, corner: &str, incarnation: u32) -> u64 {
    let t = savgs_logger::read_stream(log, &format!("drive-{corner}")).unwrap();
    let inc = t.u32("incarnation").unwrap();
    t.steps().iter().zip(inc).filter(|(_, &i)| i == incarnation).map(|(&k, _)| k).max().expect("the drive answered")
}

/// A drive that hangs (SIGSTOP: alive, silent) in lock-step: the plant
/// declares it lost at the deadline and runs its corner unpowered; the
/// orchestrator, seeing a lost drive whose process still runs, kills it
/// and restarts it, and incarnation 2 drives the corner to the end.
#[test]
fn a_hung_drive_is_declared_lost_then_reset_and_restarted() {
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new("hung-drive");
    let mut child = run_and_signal(&dir, &["run", "--suspension", "savgs-offset"], "savgs-offset", &["savgs-drive", "--corner RL"], libc::SIGSTOP);
    let log = dir.path().join("savgs-offset/log");
    let status = child.wait(LIMIT);
    assert!(status.success(), "the run failed after a drive hung: {status}");
    let s = read_json(&dir.path().join("savgs-offset/summary.json"));
    assert_eq!((s["processes_reset"].as_u64(), s["process_restarts"].as_u64()), (Some(1), Some(1)), "{s}");
    let events = std::fs::read_to_string(dir.path().join("savgs-offset/events.log")).unwrap();
    assert!(
        events.contains("drive RL (incarnation 1) was declared lost by the plant while still running (silent for lockstep_deadline_ms = 500)")
            && events.contains("restarted as incarnation 2"),
        "{events}"
    );
    let table = savgs_logger::read_stream(&log, "plant").unwrap();
    let inc = table.u32("drive_incarnation_rl").unwrap();
    let mode = table.u32("link_drive_rl").unwrap();
    assert_eq!(*inc.last().unwrap(), 2, "incarnation 2 drove RL at the end");
    // Lock-step: the plant sample after the hung drive's last answer (step
    // k1) carries that answer's torque; from the next one the corner is
    // unpowered (simulated time does not run while the plant waits) until
    // incarnation 2 answers.
    let k1 = last_answer(&log, "RL", 1) as usize;
    let first2 = inc.iter().position(|&i| i == 2).unwrap();
    assert!(mode[1..=k1 + 1].iter().all(|&m| m == savgs_ipc_types::LINK_TORQUE), "RL driven until its last answer at step {k1}");
    assert!(first2 > k1 + 2, "the corner was never unpowered: incarnation 2 from {first2}, last answer {k1}");
    assert!(
        mode[k1 + 2..first2].iter().all(|&m| m == savgs_ipc_types::LINK_UNPOWERED),
        "RL unpowered from step {} to incarnation 2 at {first2}: {:?}",
        k1 + 2,
        &mode[k1..first2.min(k1 + 12)]
    );
    assert_clean(&before, "hung drive");
}

/// In real time a hung drive's last torque is held only for
/// `realtime_watchdog_ms` (20 periods of the preset), counted in periods
/// the plant ran; then its corner is unpowered, and the orchestrator resets
/// the drive as in lock-step.
#[test]
fn a_hung_drive_in_real_time_is_unpowered_after_the_watchdog() {
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new("hung-drive-rt");
    let args = ["run", "--suspension", "savgs", "--mode", "realtime", "--duration", "5"];
    let mut child = run_and_signal(&dir, &args, "savgs", &["savgs-drive", "--corner FL"], libc::SIGSTOP);
    let log = dir.path().join("savgs/log");
    let status = child.wait(LIMIT);
    assert!(status.success(), "the run failed after a drive hung: {status}");
    let s = read_json(&dir.path().join("savgs/summary.json"));
    let events = std::fs::read_to_string(dir.path().join("savgs/events.log")).unwrap();
    assert!(
        events.contains("drive FL (incarnation 1) was declared lost by the plant while still running (silent for realtime_watchdog_ms = 20)"),
        "{events}"
    );
    assert_realtime_resets(&events, s["processes_reset"].as_u64().unwrap(), "drive FL (incarnation 1)", "hung drive, real time");
    let table = savgs_logger::read_stream(&log, "plant").unwrap();
    let steps = table.steps();
    let mode = table.u32("link_drive_fl").unwrap();
    let k1 = last_answer(&log, "FL", 1);
    let row = |k: u64| steps.iter().position(|&s| s == k).expect("the plant logged the step");
    let unpowered = (row(k1)..mode.len()).find(|&r| mode[r] == savgs_ipc_types::LINK_UNPOWERED).expect("FL went unpowered");
    let held = steps[unpowered] - k1;
    // 20 periods of misses; a period or two either way for where the last
    // answer fell, and the step at which the plant logs the loss.
    assert!((17..=23).contains(&held), "FL's torque was held for {held} periods after its last answer (step {k1})");
    assert_clean(&before, "hung drive, real time");
}

/// A hung supervisor in lock-step: declared lost at the deadline (the drives
/// get no valid reference and ramp towards rotation 0), reset by the
/// orchestrator, and the references of incarnation 2 are valid to the end.
#[test]
fn a_hung_supervisor_is_declared_lost_then_reset_and_restarted() {
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new("hung-supervisor");
    let mut child = run_and_signal(&dir, &["run", "--suspension", "savgs-offset"], "savgs-offset", &["savgs-supervisor"], libc::SIGSTOP);
    let log = dir.path().join("savgs-offset/log");
    let status = child.wait(LIMIT);
    assert!(status.success(), "the run failed after the supervisor hung: {status}");
    let s = read_json(&dir.path().join("savgs-offset/summary.json"));
    assert_eq!((s["processes_reset"].as_u64(), s["process_restarts"].as_u64()), (Some(1), Some(1)), "{s}");
    let events = std::fs::read_to_string(dir.path().join("savgs-offset/events.log")).unwrap();
    assert!(
        events.contains("supervisor (incarnation 1) was declared lost by the plant while still running")
            && events.contains("restarted as incarnation 2"),
        "{events}"
    );
    let table = savgs_logger::read_stream(&log, "plant").unwrap();
    let valid = table.bool("reference_valid").unwrap();
    let gap = valid.iter().position(|&v| !v).expect("the references were lost for a while");
    let back = gap + valid[gap..].iter().position(|&v| v).expect("the references came back");
    assert!(valid[back..].iter().all(|&v| v), "valid again from step {back} to the end");
    let sup_log = savgs_logger::read_stream(&log, "supervisor").unwrap();
    assert_eq!(sup_log.u32("incarnation").unwrap().last().copied(), Some(2));
    assert_clean(&before, "hung supervisor");
}

/// `savgs fault`: a drive killed in lock-step and one hung in real time,
/// each beside a fault-free run; fault.json measures the reversion and the
/// recovery from the logs, and bad arguments are refused by name.
#[test]
fn fault_injection_measures_the_reversion_and_the_recovery() {
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new("fault-cmd");
    let run = |name: &str, args: &[&str]| -> serde_json::Value {
        let out = dir.path().join(name);
        let mut a = vec!["fault", "--quiet", "--out", out.to_str().unwrap()];
        a.extend_from_slice(args);
        run_ok(&a, &format!("savgs fault {args:?}"));
        for f in ["fault.md", "fig-fault.png", "fig-fault.svg", "reference/summary.json", "savgs-offset/summary.json"] {
            assert!(out.join(f).is_file(), "{name}: no {f}");
        }
        assert_md_tables(&std::fs::read_to_string(out.join("fault.md")).unwrap(), &format!("{name}: fault.md"));
        read_json(&out.join("fault.json"))
    };
    let u = |v: &serde_json::Value, k: &str| v[k].as_u64().unwrap_or_else(|| panic!("{k} in {v}"));
    // Killed in lock-step: the orchestrator tells the plant at once, so the
    // step after the last answer's own is the first unpowered one.
    let kill = run("kill", &["--target", "FL", "--mode", "lockstep", "--at", "2", "--duration", "3"]);
    assert_eq!((kill["target"].as_str(), kill["signal"].as_str()), (Some("drive FL"), Some("SIGKILL")), "{kill}");
    assert_eq!(u(&kill, "periods_to_loss"), 2, "{kill}");
    assert!(u(&kill, "back_from_step") > u(&kill, "lost_from_step"), "{kill}");
    assert_eq!((u(&kill, "process_restarts"), u(&kill, "processes_reset")), (1, 0), "{kill}");
    assert!(kill["pitch_deviation_max_deg"].as_f64().unwrap() > 0.0, "{kill}");
    // Hung in real time: held for the 20-period watchdog, then reset.
    let stop = run("stop", &["--target", "RR", "--signal", "stop", "--mode", "realtime", "--at", "2", "--duration", "3.5"]);
    let held = u(&stop, "periods_to_loss");
    assert!((18..=24).contains(&held), "{stop}");
    assert!(u(&stop, "back_from_step") > u(&stop, "lost_from_step"), "{stop}");
    let events = std::fs::read_to_string(dir.path().join("stop/savgs-offset/events.log")).unwrap();
    assert_realtime_resets(&events, u(&stop, "processes_reset"), "drive RR (incarnation 1)", "savgs fault --signal stop");
    // Refused by name, before anything runs.
    for (args, says) in [
        (vec!["--compare-safe-states", "--target", "supervisor"], "--compare-safe-states"),
        (vec!["--suspension", "passive"], "--suspension"),
        (vec!["--target", "XX"], "--target"),
        (vec!["--at", "20"], "--duration"),
    ] {
        let out = dir.path().join("refused");
        let mut a = vec!["fault", "--quiet", "--out", out.to_str().unwrap()];
        a.extend_from_slice(&args);
        let o = savgs(&a).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says) && !err.contains("panicked"), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?}: a run directory was made");
    }
    assert_clean(&before, "savgs fault");
}

/// A logger that stalls (SIGSTOP) is reset like a hung drive, in lock-step
/// (the plant reports that it waited a whole deadline for it) and in real
/// time (the orchestrator sees its progress stop while the plant runs
/// ahead). The run completes; the log has a gap where nobody recorded, and
/// the energy balance holds over the rows that every stream has.
#[test]
fn a_stalled_logger_is_reset_and_the_log_keeps_a_gap() {
    let _g = serial();
    let before = iox_entries();
    for (mode, duration) in [("lockstep", "6"), ("realtime", "5")] {
        let dir = TempDir::new(&format!("stalled-logger-{mode}"));
        let args = ["run", "--suspension", "savgs", "--mode", mode, "--duration", duration];
        let mut child = run_and_signal(&dir, &args, "savgs", &["savgs-logger"], libc::SIGSTOP);
        let status = child.wait(LIMIT);
        assert!(status.success(), "{mode}: the run failed after the logger stalled: {status}");
        let s = read_json(&dir.path().join("savgs/summary.json"));
        let events = std::fs::read_to_string(dir.path().join("savgs/events.log")).unwrap();
        let (resets, restarts) = (s["processes_reset"].as_u64().unwrap(), s["process_restarts"].as_u64().unwrap());
        if mode == "realtime" {
            assert_realtime_resets(&events, resets, "logger (incarnation 1)", "stalled logger, real time");
            assert_eq!(restarts, resets, "{mode}: every reset process restarted, nothing else: {s}");
        } else {
            assert_eq!((resets, restarts), (1, 1), "{mode}: {s}");
        }
        assert!(
            events.lines().any(|l| l.contains("logger (incarnation 1) stalled while still running (no progress for lockstep_deadline_ms = 500); it last reported running, last step reported done: ") && l.ends_with(": killed, to be restarted"))
                && events.contains("restarted as incarnation 2 (the logger records the lost span as a gap"),
            "{mode}: {events}"
        );
        assert!(s["samples_recorded"].as_u64() < s["samples_expected"].as_u64(), "{mode}: no gap? {s}");
        let manifest = savgs_logger::Manifest::read(&dir.path().join("savgs/log")).unwrap();
        assert!(!manifest.stream("plant").expect("plant stream").gaps.is_empty(), "{mode}: the plant stream lists no gap");
        // Over the rows every stream has, the plant and the drives each close
        // their own balance, across the gap and the logger's restart. In
        // lock-step E_err as a whole holds too, which also shows that no row
        // kept mixes two instants (that would show in the coupling
        // residual). In real time the drive samples that came late (the
        // plant held the torque before) add to the coupling residual by as
        // much as the scheduling made them, measured 0.5-3.7 J over 5 s, so
        // there E_err is printed, not bounded, and the mixing check is the
        // lock-step arm's.
        let f = |k: &str| s[k].as_f64().unwrap_or(f64::NAN);
        let (e, sides, port) = (f("energy_error_max_j"), f("energy_error_sides_max_j"), f("energy_port_residual_max_j"));
        assert!(sides < 0.01, "{mode}: |E_err - coupling residual| {sides} J over the rows every stream has: {s}");
        if mode == "lockstep" {
            assert!(e < 3.0, "{mode}: |E_err| {e} J over the rows every stream has");
        }
        eprintln!("stalled logger, {mode}: |E_err| {e:.3} J, of which coupling residual {port:.3} J, sides {sides:.2e} J");
    }
    assert_clean(&before, "stalled logger");
}

/// Ctrl-C while a process hangs: the stopped supervisor cannot act on the
/// SIGINT, so once the run is over the orchestrator gives every process
/// its grace, then stops the one left, says so, and exits 130 instead of
/// waiting for it for ever.
#[test]
fn ctrl_c_with_a_hung_process_still_ends_the_run() {
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new("ctrl-c-hung");
    let mut child = run_and_signal(&dir, &["run", "--suspension", "savgs"], "savgs", &["savgs-supervisor"], libc::SIGSTOP);
    // SAFETY: as a terminal does, SIGINT to the run's process group.
    unsafe {
        libc::kill(-child.pid(), libc::SIGINT);
    }
    // Two grace periods of 5 s and the write-up: a hang fails here.
    let status = child.wait(Duration::from_secs(120));
    assert_eq!(status.code(), Some(130), "exit status {status}");
    let events = std::fs::read_to_string(dir.path().join("savgs/events.log")).unwrap();
    assert!(events.contains("supervisor still running 5 s after the run ended: stopped"), "{events}");
    let table = savgs_logger::read_stream(&dir.path().join("savgs/log"), "plant").expect("plant log readable after Ctrl-C");
    assert!(table.rows() > 0);
    assert_clean(&before, "Ctrl-C with a hung process");
}
