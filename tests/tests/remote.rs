//! `savgs run --remote drive:FL`: the FL drive in an iceoryx2 domain of its
//! own, reached through two Zenoh link tunnels on loopback (docs/remote.md).
//! Lock-step is bit-identical to the single-domain run, real time
//! completes, a killed tunnel is a lost drive, bad arguments exit 2, and
//! nothing is left behind: no tunnel process, no iceoryx2 entry.
//!
//! These tests need the tunnel binary that scripts/setup installs; without
//! it they fail and say so.

mod common;

use common::*;
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant};

const LIMIT: Duration = Duration::from_secs(1800);

/// The tunnel's binary, or a failure that says how to get it.
fn tunnel_installed() {
    let mut dirs: Vec<PathBuf> = std::env::var_os("PATH").map(|p| std::env::split_paths(&p).collect()).unwrap_or_default();
    if let Some(h) = std::env::var_os("HOME") {
        dirs.push(PathBuf::from(h).join(".cargo/bin"));
    }
    let found = std::env::var_os("SAVGS_TUNNEL_BIN").is_some() || dirs.iter().any(|d| d.join("iox2-link-tunnel-zenoh").is_file());
    assert!(found, "iox2-link-tunnel-zenoh is not installed: run scripts/setup (it runs cargo install --locked --version 0.10.0 iceoryx2-integrations-zenoh-link-tunnel-cli)");
}

/// The tunnel processes of our session (their command name, cut to 15
/// characters by the kernel, is `iox2-link-tunne`), with their parent pid.
fn tunnel_processes() -> Vec<(i32, i32)> {
    let own_sid = unsafe { libc::getsid(0) };
    let mut v = Vec::new();
    for e in std::fs::read_dir("/proc").into_iter().flatten().flatten() {
        let Ok(pid) = e.file_name().to_string_lossy().parse::<i32>() else { continue };
        let Ok(comm) = std::fs::read_to_string(format!("/proc/{pid}/comm")) else { continue };
        // SAFETY: getsid on any pid is harmless.
        if comm.trim().starts_with("iox2-link-tunn") && unsafe { libc::getsid(pid) } == own_sid {
            let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap_or_default();
            let ppid = stat.rsplit(')').next().and_then(|r| r.split_whitespace().nth(1)).and_then(|p| p.parse().ok()).unwrap_or(0);
            v.push((pid, ppid));
        }
    }
    v
}

/// Nothing left: no savgs or tunnel process, no new iceoryx2 entry.
fn assert_all_clean(before: &std::collections::BTreeSet<String>, what: &str) {
    assert_clean(before, what);
    let t0 = Instant::now();
    while !tunnel_processes().is_empty() {
        assert!(t0.elapsed() < Duration::from_secs(5), "{what}: tunnel processes left behind: {:?}", tunnel_processes());
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// Nothing of the run in `log` is left in either of its domains (the
/// plant's and host FL's), whatever other runs on the machine do.
fn assert_domains_removed(log: &Path) {
    let m = savgs_logger::Manifest::read(log).unwrap();
    let run = savgs_shell::RunId::new(&m.run_id).unwrap();
    for r in [run.clone(), run.on_host("FL").unwrap()] {
        assert!(!r.iox_root().exists(), "{} is left", r.iox_root().display());
        let prefix = r.shm_prefix();
        let left: Vec<String> = std::fs::read_dir("/dev/shm")
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with(&prefix))
            .collect();
        assert!(left.is_empty(), "domain of host {:?} left in /dev/shm: {left:?}", r.host());
    }
}

/// `savgs ARGS` with its stderr in `err`, run to the end.
fn run_savgs(args: &[&str], err: &Path, what: &str) -> std::process::ExitStatus {
    let mut c = savgs(args);
    c.stdout(Stdio::null()).stderr(std::fs::File::create(err).unwrap());
    Guarded::spawn(c, what).wait(LIMIT)
}

/// Lock-step: manoeuvre 1 with SAVGS-offset and the FL drive across the
/// tunnel gives a log bit-identical, over every deterministic column of every
/// stream, to the run with every process in one domain.
#[test]
fn lockstep_with_the_fl_drive_across_the_tunnel_is_bit_identical_to_one_domain() {
    tunnel_installed();
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new("remote-lockstep");
    let (a, b) = (dir.path().join("local"), dir.path().join("remote"));
    // Lock-step waits for order, not time: the hung-process deadline is
    // raised for both runs, so that a loaded machine's stall of the tunnel
    // is not taken for a lost drive (docs/remote.md).
    let base = ["run", "--suspension", "savgs-offset", "--mode", "lockstep", "--quiet", "--set", "sim.lockstep_deadline_ms=10000"];
    let mut args = base.to_vec();
    args.extend(["--out", a.to_str().unwrap()]);
    let s = run_savgs(&args, &dir.path().join("local.err"), "savgs run (one domain)");
    assert!(s.success(), "the one-domain run failed: {s}\n{}", read(&dir.path().join("local.err")));
    let mut args = base.to_vec();
    args.extend(["--remote", "drive:FL", "--out", b.to_str().unwrap()]);
    let s = run_savgs(&args, &dir.path().join("remote.err"), "savgs run --remote drive:FL");
    assert!(s.success(), "the run across the tunnel failed: {s}\n{}", read(&dir.path().join("remote.err")));
    if let Err(d) = savgs_logger::compare_logs(&a.join("savgs-offset/log"), &b.join("savgs-offset/log")) {
        panic!("the run with FL across the tunnel differs from the one-domain run: {d}");
    }
    let sm = read_json(&b.join("savgs-offset/summary.json"));
    assert_eq!(sm["samples_recorded"], sm["samples_expected"], "{sm}");
    assert_eq!(sm["remote"], serde_json::json!(["drive-FL"]), "{sm}");
    // Both tunnels ran, each with its own iceoryx2 config and zenoh config.
    for host in ["plant", "FL"] {
        let z = read(&b.join(format!("savgs-offset/tunnel/{host}/zenoh.json5")));
        assert!(z.contains("tcp/127.0.0.1:") && z.contains("multicast: { enabled: false }"), "{host}: {z}");
        assert!(b.join(format!("savgs-offset/processes/tunnel-{host}.log")).is_file(), "{host}: no tunnel log");
    }
    assert_domains_removed(&b.join("savgs-offset/log"));
    assert_all_clean(&before, "lock-step across the tunnel");
}

/// Real time: the same case completes with every plant sample recorded, and
/// summary.json has the answer latency of every drive, the remote one too.
#[test]
fn realtime_with_the_fl_drive_across_the_tunnel_completes() {
    tunnel_installed();
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new("remote-realtime");
    let out = dir.path().join("run");
    let err = dir.path().join("savgs.err");
    let args = ["run", "--suspension", "savgs-offset", "--mode", "realtime", "--remote", "drive:FL", "--quiet", "--out", out.to_str().unwrap()];
    let s = run_savgs(&args, &err, "savgs run --mode realtime --remote drive:FL");
    assert!(s.success(), "the real-time run across the tunnel failed: {s}\n{}", read(&err));
    let sm = read_json(&out.join("savgs-offset/summary.json"));
    assert_eq!(sm["mode"], "realtime");
    // Completed, with a finished log (on a loaded machine the logger may be
    // reset and leave gaps: real time never waits, so how many samples are
    // recorded is a benchmark, not a pass mark).
    let m = savgs_logger::Manifest::read(&out.join("savgs-offset/log")).unwrap();
    assert!(m.finished, "the log was not finished");
    assert!(sm["samples_recorded"].as_u64().unwrap() > 0, "{sm}");
    let lat = &sm["drive_answer_us"];
    for c in ["FL", "FR", "RL", "RR"] {
        let v = lat[c].as_array().unwrap_or_else(|| panic!("drive_answer_us.{c} in {sm}"));
        let (p50, p99, max) = (v[0].as_f64().unwrap(), v[1].as_f64().unwrap(), v[2].as_f64().unwrap());
        assert!(0.0 < p50 && p50 <= p99 && p99 <= max, "{c}: {v:?}");
    }
    // The FL drive answered across the tunnel (in real time it answers the
    // newest plant sample it has, so not every period: see BENCHMARKS.md).
    let fl = savgs_logger::read_stream(&out.join("savgs-offset/log"), "drive-FL").unwrap();
    assert!(!fl.steps().is_empty(), "the remote FL drive never answered");
    assert_domains_removed(&out.join("savgs-offset/log"));
    assert_all_clean(&before, "real time across the tunnel");
}

/// A tunnel killed mid-run: the FL drive is cut off, declared lost and
/// stopped, its corner goes unpowered for the rest of the run, the run
/// completes, and events.log names the tunnel.
#[test]
fn a_killed_tunnel_unpowers_the_remote_corner_and_the_run_completes() {
    tunnel_installed();
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new("remote-killed");
    let out = dir.path().join("run");
    let err = dir.path().join("savgs.err");
    let args = [
        "run",
        "--suspension",
        "savgs-offset",
        "--mode",
        "lockstep",
        "--duration",
        "3",
        "--set",
        "sim.lockstep_deadline_ms=10000",
        "--remote",
        "drive:FL",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ];
    let mut c = savgs(&args);
    c.stdout(Stdio::null()).stderr(std::fs::File::create(&err).unwrap());
    let mut s = Guarded::spawn(c, "savgs run --remote drive:FL");
    wait_until_stepping(&mut s, &out.join("savgs-offset/log"));
    let ours: Vec<i32> = tunnel_processes().into_iter().filter(|&(_, ppid)| ppid == s.pid()).map(|(pid, _)| pid).collect();
    assert_eq!(ours.len(), 2, "two tunnels under savgs: {:?}", tunnel_processes());
    // The second one started is the FL host's.
    let victim = *ours.iter().max().unwrap();
    // SAFETY: a pid of a child of our child, seen just now.
    unsafe { libc::kill(victim, libc::SIGKILL) };
    let status = s.wait(LIMIT);
    assert!(status.success(), "the run failed after the tunnel died: {status}\n{}", read(&err));
    let events = read(&out.join("savgs-offset/events.log"));
    assert!(events.contains(&format!("the Zenoh link tunnel of host FL (pid {victim}")), "{events}");
    assert!(events.contains("drive FL on host FL (incarnation 1) is cut off from the plant"), "{events}");
    assert!(events.contains("its corner stays unpowered for the rest of the run"), "{events}");
    let sm = read_json(&out.join("savgs-offset/summary.json"));
    assert_eq!((sm["processes_given_up"].as_u64(), sm["process_restarts"].as_u64()), (Some(1), Some(0)), "{sm}");
    assert_every_plant_sample(&out.join("savgs-offset/log"), sm["steps"].as_u64().unwrap());
    let plant = savgs_logger::read_stream(&out.join("savgs-offset/log"), "plant").unwrap();
    let drive = plant.u32("link_drive_fl").unwrap();
    let lost = drive.iter().position(|&d| d == savgs_ipc_types::LINK_UNPOWERED).expect("the FL link went unpowered");
    assert!(drive[lost..].iter().all(|&d| d == savgs_ipc_types::LINK_UNPOWERED), "FL came back without its drive");
    for other in ["link_drive_fr", "link_drive_rl", "link_drive_rr"] {
        assert!(plant.u32(other).unwrap().iter().all(|&d| d != savgs_ipc_types::LINK_UNPOWERED), "{other} went unpowered too");
    }
    let angle = plant.f64("link_angle_fl_rad").unwrap();
    let end = angle.last().unwrap().to_degrees();
    assert!(end.abs() < 1.0, "the unpowered FL link is at {end:.3} deg at the end, not back at 0");
    assert_domains_removed(&out.join("savgs-offset/log"));
    assert_all_clean(&before, "a killed tunnel");
}

/// Bad --remote arguments: exit 2, naming the argument.
#[test]
fn bad_remote_arguments_are_refused_with_exit_2() {
    let dir = TempDir::new("remote-bad");
    for (args, says) in [
        (vec!["--remote", "supervisor"], "only a drive can run on another host"),
        (vec!["--remote", "drive:XX"], "unknown role"),
        (vec!["--remote", "drive:FL", "--mode", "in-process"], "needs a pipeline mode"),
        (vec!["--remote", "drive:FL", "--external", "drive:FL"], "either external or remote"),
    ] {
        let mut a = vec!["run", "--quiet", "--out", dir.path().to_str().unwrap()];
        a.extend(&args);
        let o = savgs(&a).output().unwrap();
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains(says) && e.contains("--remote"), "{args:?}: {e}");
    }
}
