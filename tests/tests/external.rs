//! `savgs run --external supervisor` with the Python supervisor of
//! examples/python/supervisor.py: lock-step equality with the Rust
//! supervisor, real time, a killed external supervisor, one that never
//! joins, and the protocol handshake.
//!
//! These tests need the project's venv with iceoryx2 (scripts/setup makes
//! it); without it they fail and say so.

mod common;

use common::*;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const LIMIT: Duration = Duration::from_secs(1800);

/// The venv's Python with iceoryx2 0.10.0, or a failure that says how to get it.
fn python() -> PathBuf {
    let py = workspace().join(".venv/bin/python");
    let check = "import importlib.metadata as m, iceoryx2, sys; sys.exit(m.version('iceoryx2') != '0.10.0')";
    let ok = py.is_file() && Command::new(&py).args(["-c", check]).stderr(Stdio::null()).status().is_ok_and(|s| s.success());
    assert!(ok, "{} with iceoryx2 0.10.0 is missing: run scripts/setup (it installs python/requirements.txt into .venv/)", py.display());
    py
}

/// `savgs ARGS` with its stderr in `err`.
fn start_savgs(args: &[&str], err: &Path, what: &str) -> Guarded {
    let mut c = savgs(args);
    c.stdout(Stdio::null()).stderr(std::fs::File::create(err).unwrap());
    Guarded::spawn(c, what)
}

/// The command savgs printed for the external process (the part of its line
/// before the shell comment), once it has printed it.
fn printed_command(savgs: &mut Guarded, err: &Path) -> String {
    let t0 = Instant::now();
    loop {
        let text = std::fs::read_to_string(err).unwrap_or_default();
        if let Some(line) = text.lines().find(|l| l.contains("  # savgs: case ")) {
            return line.split("  # savgs: case ").next().unwrap().to_string();
        }
        assert!(savgs.child.try_wait().unwrap().is_none(), "savgs ended before it printed the external's command: {text}");
        assert!(t0.elapsed() < Duration::from_secs(120), "savgs printed no command for the external process: {text}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Runs the printed command as a user pasting it would (from the checkout,
/// `exec` so that the pid is Python's), its stderr in `err`.
fn start_external(command: &str, err: &Path, pythonpath: Option<&Path>) -> Guarded {
    python();
    let mut c = Command::new("sh");
    c.args(["-c", &format!("exec {command}")]).current_dir(workspace()).stdout(Stdio::null()).stderr(std::fs::File::create(err).unwrap());
    if let Some(p) = pythonpath {
        c.env("PYTHONPATH", p);
    }
    Guarded::spawn(c, "the Python supervisor")
}

/// A run with the Python supervisor: savgs's exit, Python's exit, their stderr.
fn run_with_python(args: &[&str], dir: &Path) -> (std::process::ExitStatus, std::process::ExitStatus, String, String) {
    let (e1, e2) = (dir.join("savgs.err"), dir.join("python.err"));
    let mut s = start_savgs(args, &e1, "savgs run --external supervisor");
    let command = printed_command(&mut s, &e1);
    assert!(command.contains("examples/python/supervisor.py") && command.contains("external-supervisor.json"), "{command}");
    let mut p = start_external(&command, &e2, None);
    let ps = p.wait(LIMIT);
    let ss = s.wait(LIMIT);
    (ss, ps, read(&e1), read(&e2))
}

/// Lock-step: the run with the Python supervisor is bit-identical, over
/// every deterministic column of every stream (the plant's, the drives', the
/// references), to the run with savgs's own Rust supervisor.
#[test]
fn lockstep_with_the_python_supervisor_is_bit_identical_to_the_rust_one() {
    python();
    let _g = serial();
    let before = iox_entries();
    let a = TempDir::new("ext-rust");
    let b = TempDir::new("ext-python");
    let mut rust = Guarded::spawn(
        savgs(&["run", "--suspension", "savgs-offset", "--mode", "lockstep", "--quiet", "--out", a.path().to_str().unwrap()]),
        "savgs run (Rust supervisor)",
    );
    assert!(rust.wait(LIMIT).success(), "the Rust supervisor's run failed");
    let out = b.path().join("run");
    let args = ["run", "--suspension", "savgs-offset", "--mode", "lockstep", "--external", "supervisor", "--quiet", "--out", out.to_str().unwrap()];
    let (ss, ps, e1, e2) = run_with_python(&args, b.path());
    assert!(ss.success() && ps.success(), "savgs {ss}, Python {ps}:\n{e1}\n{e2}");
    if let Err(d) = savgs_logger::compare_logs(&a.path().join("savgs-offset/log"), &out.join("savgs-offset/log")) {
        panic!("the Python supervisor's run differs from the Rust supervisor's: {d}");
    }
    let (sa, sb) = (read_json(&a.path().join("savgs-offset/summary.json")), read_json(&out.join("savgs-offset/summary.json")));
    assert_eq!(sb["external"], serde_json::json!(["supervisor"]), "{sb}");
    assert_eq!(sa["external"], serde_json::json!([]), "{sa}");
    for key in ["pitch_max_deg", "pitch_min_deg", "power_peak_w", "energy_input_j", "samples_recorded"] {
        assert_eq!(sa[key], sb[key], "summary.json {key}");
    }
    assert_eq!(sb["samples_recorded"], sb["samples_expected"], "{sb}");
    assert!(e2.contains("finished: ") && e2.contains("plant samples answered"), "{e2}");
    let report = read(&out.join("report.md"));
    assert!(
        report.contains("Played by processes the user started (`--external`, docs/external-ecu.md): supervisor in case savgs-offset."),
        "{report}"
    );
    let events = read(&out.join("savgs-offset/events.log"));
    assert!(events.contains("the supervisor is external (started by the user:"), "{events}");
    assert_clean(&before, "lock-step with the Python supervisor");
}

/// Real time: the run with the Python supervisor completes with every
/// sample recorded, and the Python side is told to stop at the end.
#[test]
fn realtime_with_the_python_supervisor_records_every_sample() {
    python();
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new("ext-realtime");
    let out = dir.path().join("run");
    let args = ["run", "--suspension", "savgs-offset", "--mode", "realtime", "--external", "supervisor", "--quiet", "--out", out.to_str().unwrap()];
    let (ss, ps, e1, e2) = run_with_python(&args, dir.path());
    assert!(ss.success() && ps.success(), "savgs {ss}, Python {ps}:\n{e1}\n{e2}");
    let s = read_json(&out.join("savgs-offset/summary.json"));
    assert_eq!(s["mode"], "realtime");
    assert_eq!(s["external"], serde_json::json!(["supervisor"]), "{s}");
    assert_every_plant_sample(&out.join("savgs-offset/log"), s["steps"].as_u64().unwrap());
    // Real time never waits: a late answer is a deadline miss, not a wait.
    let sup = savgs_logger::read_stream(&out.join("savgs-offset/log"), "supervisor").unwrap();
    let plant = savgs_logger::read_stream(&out.join("savgs-offset/log"), "plant").unwrap();
    assert!(sup.u64("step").unwrap().len() > plant.u64("step").unwrap().len() / 2, "the Python supervisor answered most periods");
    assert!(e2.contains("finished: "), "{e2}");
    assert_clean(&before, "real time with the Python supervisor");
}

/// The Python supervisor killed mid-run: the orchestrator tells the plant
/// at once, the drives ramp their references to rotation 0, the run
/// completes, and events.log says the external process is not restarted.
#[test]
fn a_killed_python_supervisor_ramps_the_drives_to_rotation_0_and_the_run_completes() {
    python();
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new("ext-killed");
    let out = dir.path().join("run");
    let (e1, e2) = (dir.path().join("savgs.err"), dir.path().join("python.err"));
    let args = ["run", "--suspension", "savgs-offset", "--external", "supervisor", "--quiet", "--out", out.to_str().unwrap()];
    let mut s = start_savgs(&args, &e1, "savgs run --external supervisor");
    let command = printed_command(&mut s, &e1);
    let mut p = start_external(&command, &e2, None);
    wait_until_stepping(&mut s, &out.join("savgs-offset/log"));
    p.signal(libc::SIGKILL);
    let _ = p.wait(Duration::from_secs(10));
    let status = s.wait(LIMIT);
    assert!(status.success(), "the run failed after the external supervisor died: {status}\n{}", read(&e1));
    let events = read(&out.join("savgs-offset/events.log"));
    assert!(events.contains(&format!("the external supervisor (pid {}) exited; not restarted or reset", p.pid())), "{events}");
    assert!(events.contains("the drives ramp to rotation 0 and hold without references for the rest of the run"), "{events}");
    let sm = read_json(&out.join("savgs-offset/summary.json"));
    assert_eq!((sm["processes_given_up"].as_u64(), sm["process_restarts"].as_u64()), (Some(1), Some(0)), "{sm}");
    assert_every_plant_sample(&out.join("savgs-offset/log"), sm["steps"].as_u64().unwrap());
    let plant = savgs_logger::read_stream(&out.join("savgs-offset/log"), "plant").unwrap();
    let valid = plant.bool("reference_valid").unwrap();
    let lost = valid.iter().position(|&v| !v).expect("the references were lost");
    assert!(valid[lost..].iter().all(|&v| !v), "the references came back without a supervisor");
    for c in ["fl", "fr", "rl", "rr"] {
        let angle = plant.f64(&format!("link_angle_{c}_rad")).unwrap();
        let at_loss = angle[lost].to_degrees();
        let end = angle.last().unwrap().to_degrees();
        assert!(at_loss > 20.0 && end.abs() < 1.0, "{c}: link at {at_loss:.1} deg when the supervisor was lost, {end:.3} deg at the end");
    }
    assert_clean(&before, "a killed external supervisor");
}

/// An external supervisor that never starts: exit 1 after the startup
/// timeout, with the command to run, and nothing left behind.
#[test]
fn an_external_supervisor_that_never_joins_fails_the_run_naming_the_command() {
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new("ext-never");
    let out = dir.path().join("run");
    let err = dir.path().join("savgs.err");
    let args = [
        "run",
        "--suspension",
        "savgs-offset",
        "--external",
        "supervisor",
        "--set",
        "sim.startup_timeout_ms=1500",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ];
    let mut s = start_savgs(&args, &err, "savgs run --external supervisor (never joined)");
    let t0 = Instant::now();
    let status = s.wait(Duration::from_secs(120));
    let text = read(&err);
    assert_eq!(status.code(), Some(1), "{text}");
    assert!(t0.elapsed() >= Duration::from_millis(1500), "exited before the startup timeout");
    assert!(
        text.contains("the external supervisor did not join within startup_timeout_ms = 1500: start it with `")
            && text.contains("examples/python/supervisor.py")
            && text.contains("external-supervisor.json"),
        "{text}"
    );
    assert_clean(&before, "an external supervisor that never joined");
}

/// A copy of python/savgs with `edit` applied to samples.py, for PYTHONPATH.
fn edited_samples(dir: &Path, edit: impl Fn(String) -> String) -> PathBuf {
    let pkg = dir.join("py/savgs");
    std::fs::create_dir_all(&pkg).unwrap();
    let src = workspace().join("python/savgs");
    std::fs::copy(src.join("__init__.py"), pkg.join("__init__.py")).unwrap();
    let text = std::fs::read_to_string(src.join("samples.py")).unwrap();
    let edited = edit(text.clone());
    assert_ne!(edited, text, "the edit changed nothing");
    std::fs::write(pkg.join("samples.py"), edited).unwrap();
    dir.join("py")
}

/// Runs a Python supervisor with `pythonpath`; both sides must refuse.
fn refused(tag: &str, pythonpath: impl Fn(&Path) -> PathBuf) -> (String, String) {
    python();
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new(tag);
    let out = dir.path().join("run");
    let (e1, e2) = (dir.path().join("savgs.err"), dir.path().join("python.err"));
    let args = ["run", "--suspension", "savgs-offset", "--external", "supervisor", "--quiet", "--out", out.to_str().unwrap()];
    let mut s = start_savgs(&args, &e1, "savgs run --external supervisor (refused)");
    let command = printed_command(&mut s, &e1);
    let mut p = start_external(&command, &e2, Some(&pythonpath(dir.path())));
    // No hang: both refuse well inside the startup timeout (20 s).
    let ps = p.wait(Duration::from_secs(60));
    let ss = s.wait(Duration::from_secs(60));
    let (t1, t2) = (read(&e1), read(&e2));
    assert_eq!(ps.code(), Some(1), "Python: {t2}");
    assert_eq!(ss.code(), Some(1), "savgs: {t1}");
    assert_clean(&before, tag);
    (t1, t2)
}

#[test]
fn a_python_supervisor_of_another_protocol_version_is_refused() {
    let ours = savgs_ipc_types::PROTOCOL_VERSION;
    let (t1, t2) = refused("ext-version", |d| {
        edited_samples(d, |t| t.replace(&format!("PROTOCOL_VERSION = {ours}\n"), &format!("PROTOCOL_VERSION = {}\n", ours + 90)))
    });
    assert!(
        t1.contains("supervisor (pid ") && t1.contains(&format!("refused: it speaks protocol version {} (this savgs: {ours})", ours + 90)),
        "{t1}"
    );
    assert!(t2.contains(&format!("protocol version {} here, {ours} in savgs", ours + 90)), "{t2}");
}

#[test]
fn a_python_supervisor_with_another_reference_layout_is_refused() {
    let size = std::mem::size_of::<savgs_ipc_types::ReferenceSample>();
    let (t1, t2) = refused("ext-layout", |d| {
        // One more f64 at the end of ReferenceSample: 8 bytes more.
        edited_samples(d, |t| t + "\n\nclass ReferenceSample(ReferenceSample):\n    _fields_ = [(\"extra_rad\", ctypes.c_double)]\n")
    });
    assert!(t1.contains(&format!("ReferenceSample {} bytes (this savgs: {size} bytes)", size + 8)), "{t1}");
    assert!(t2.contains(&format!("ReferenceSample {} bytes here, {size} bytes in savgs", size + 8)), "{t2}");
}

/// `--external drive:FL` with the line savgs prints (this build's own drive
/// binary, started from outside): the same mechanism, the same bits.
#[test]
fn an_external_drive_started_from_the_printed_line_gives_the_same_log() {
    let _g = serial();
    let before = iox_entries();
    let a = TempDir::new("ext-drive-ours");
    let b = TempDir::new("ext-drive");
    let out_a = a.path().to_str().unwrap();
    let out = b.path().join("run");
    let mut ours = Guarded::spawn(savgs(&["run", "--suspension", "savgs", "--duration", "2", "--quiet", "--out", out_a]), "savgs run (own drives)");
    assert!(ours.wait(LIMIT).success(), "the run with savgs's own drives failed");
    let (e1, e2) = (b.path().join("savgs.err"), b.path().join("drive.err"));
    let args = ["run", "--suspension", "savgs", "--duration", "2", "--external", "drive:FL", "--quiet", "--out", out.to_str().unwrap()];
    let mut s = start_savgs(&args, &e1, "savgs run --external drive:FL");
    let command = printed_command(&mut s, &e1);
    assert!(command.contains("savgs-drive") && command.contains("--corner FL") && command.contains("--incarnation 1"), "{command}");
    let mut c = Command::new("sh");
    c.args(["-c", &format!("exec {command}")]).current_dir(workspace()).stdout(Stdio::null()).stderr(std::fs::File::create(&e2).unwrap());
    let mut d = Guarded::spawn(c, "the external drive FL");
    let (ds, ss) = (d.wait(LIMIT), s.wait(LIMIT));
    assert!(ss.success() && ds.success(), "savgs {ss}, drive {ds}:\n{}\n{}", read(&e1), read(&e2));
    if let Err(diff) = savgs_logger::compare_logs(&a.path().join("savgs/log"), &out.join("savgs/log")) {
        panic!("the run with an external drive FL differs: {diff}");
    }
    assert_eq!(read_json(&out.join("savgs/summary.json"))["external"], serde_json::json!(["drive-FL"]));
    assert_clean(&before, "an external drive");
}

/// Bad `--external` arguments are exit-2 errors naming the argument.
#[test]
fn bad_external_arguments_are_refused_with_exit_2() {
    let dir = TempDir::new("ext-args");
    for (args, expect) in [
        (vec!["run", "--external", "plant"], "unknown role `plant`"),
        (vec!["run", "--external", "drive:XY"], "unknown role `drive:XY`"),
        (vec!["run", "--external", "supervisor", "--mode", "in-process"], "--external: a role left to an outside process needs a pipeline mode"),
    ] {
        let out = dir.path().join("out");
        let mut a = args.clone();
        a.extend(["--quiet", "--out", out.to_str().unwrap()]);
        let o = savgs(&a).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(expect), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?}: a run directory was made");
    }
}

/// A hung Python supervisor in lock-step: from plant step 2000 on it
/// stops answering (a `savgs` package ahead on PYTHONPATH makes its
/// reference send block for good; the process lives on). The plant
/// declares it lost at its deadline, the drives ramp to rotation 0, the run
/// completes; savgs neither resets nor restarts a process it did not start,
/// and leaves the run's domain to it while it holds it.
#[test]
fn a_hung_python_supervisor_is_declared_lost_and_left_alone() {
    python();
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new("ext-hung");
    let out = dir.path().join("run");
    let (e1, e2) = (dir.path().join("savgs.err"), dir.path().join("python.err"));
    let hang = "\nimport time as _time\nimport iceoryx2 as _iox\n_send = _iox.Publisher.send_copy\n\n\ndef _send_copy(self, t):\n    if type(t).__name__ == \"ReferenceSample\" and t.header.step >= 2000:\n        while True:\n            _time.sleep(3600)\n    return _send(self, t)\n\n\n_iox.Publisher.send_copy = _send_copy\n";
    let pkg = dir.path().join("py/savgs");
    std::fs::create_dir_all(&pkg).unwrap();
    let src = workspace().join("python/savgs");
    std::fs::write(pkg.join("__init__.py"), std::fs::read_to_string(src.join("__init__.py")).unwrap() + hang).unwrap();
    std::fs::copy(src.join("samples.py"), pkg.join("samples.py")).unwrap();
    let args = ["run", "--suspension", "savgs-offset", "--external", "supervisor", "--quiet", "--out", out.to_str().unwrap()];
    let mut s = start_savgs(&args, &e1, "savgs run --external supervisor");
    let command = printed_command(&mut s, &e1);
    let p = start_external(&command, &e2, Some(&dir.path().join("py")));
    let status = s.wait(LIMIT);
    assert!(status.success(), "the run failed after the external supervisor hung: {status}\n{}", read(&e1));
    let events = read(&out.join("savgs-offset/events.log"));
    assert!(
        events.contains(&format!(
            "the external supervisor (pid {}) was declared lost by the plant while still running (silent for lockstep_deadline_ms = 500); not restarted or reset",
            p.pid()
        )),
        "{events}"
    );
    assert!(events.contains("still running 5 s after the Stop: left alone"), "{events}");
    assert!(events.contains("the run's iceoryx2 domain") && events.contains("stays while the external process"), "{events}");
    let sm = read_json(&out.join("savgs-offset/summary.json"));
    assert_eq!((sm["processes_given_up"].as_u64(), sm["processes_reset"].as_u64()), (Some(1), Some(0)), "{sm}");
    let plant = savgs_logger::read_stream(&out.join("savgs-offset/log"), "plant").unwrap();
    let valid = plant.bool("reference_valid").unwrap();
    let lost = valid.iter().position(|&v| !v).expect("the references were lost");
    assert!(lost > 2000 && valid[lost..].iter().all(|&v| !v), "references lost from step {lost}, and never back");
    let end = plant.f64("link_angle_fl_rad").unwrap().last().unwrap().to_degrees();
    assert!(end.abs() < 1.0, "FL's link at {end:.3} deg at the end");
    // The hung process still holds the run's domain: savgs leaves it to the
    // next run, once the process has ended; here the test ends it.
    drop(p);
    let run_id = read(&e1).split("(run id ").nth(1).and_then(|r| r.split(')').next()).expect("the run id in the printed line").to_string();
    let t0 = Instant::now();
    while let Err(e) = savgs_shell::cleanup_run(&savgs_shell::RunId::new(&run_id).unwrap()) {
        assert!(t0.elapsed() < Duration::from_secs(10), "cannot clean up run {run_id}: {e}");
        std::thread::sleep(Duration::from_millis(100));
    }
    assert_clean(&before, "a hung external supervisor");
}
