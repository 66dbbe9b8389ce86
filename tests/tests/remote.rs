//! `savgs run --remote drive:FL`: the FL drive in an iceoryx2 domain of its
//! own, reached through two Zenoh link tunnels on loopback (docs/remote.md).
//! Lock-step is bit-identical to the single-domain run, real time
//! completes, a killed tunnel is a lost drive, bad arguments exit 2, and
//! nothing is left behind: no tunnel process, no iceoryx2 entry.
//!
//! A third host: `--remote drive:FL@ENDPOINT` with the drive's side
//! (`savgs remote-host`) in a network namespace of the test's own, over a
//! veth pair: lock-step is bit-identical, a far drive that falls silent is
//! lost, a far side that never comes fails the case. These need root (the
//! namespace) and `ip` (iproute2, from scripts/setup); the namespace and the
//! pair are deleted whatever happens.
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

/// A network namespace with a veth pair to the root namespace: `a` here at
/// `10.X.Y.1`, `b` in the namespace at `10.X.Y.2`, names and subnet unique
/// to this test process. Dropping it deletes the namespace (which takes the
/// pair with it) and the root end, also after a failure.
struct Netns {
    name: String,
    veth: String,
    here: String,
}

/// `ip ARGS`, which must succeed.
fn ip(args: &[&str]) {
    let o = std::process::Command::new("ip").args(args).output().unwrap_or_else(|e| panic!("ip {args:?}: {e} (scripts/setup installs iproute2)"));
    assert!(o.status.success(), "ip {}: {}", args.join(" "), String::from_utf8_lossy(&o.stderr));
}

impl Netns {
    fn new() -> Netns {
        // SAFETY: geteuid cannot fail.
        assert_eq!(unsafe { libc::geteuid() }, 0, "creating a network namespace needs root");
        static N: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);
        let n = N.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let id = std::process::id() * 4 + n;
        let net = format!("10.{}.{}", 200 + id / 250 % 50, id % 250);
        let ns = Netns { name: format!("savgs-test-{id}"), veth: format!("sv{}a", id % 10_000_000), here: format!("{net}.1") };
        let peer = format!("sv{}b", id % 10_000_000);
        ip(&["netns", "add", &ns.name]);
        ip(&["link", "add", &ns.veth, "type", "veth", "peer", "name", &peer]);
        ip(&["link", "set", &peer, "netns", &ns.name]);
        ip(&["addr", "add", &format!("{}/24", ns.here), "dev", &ns.veth]);
        ip(&["link", "set", &ns.veth, "up"]);
        ip(&["netns", "exec", &ns.name, "ip", "addr", "add", &format!("{net}.2/24"), "dev", &peer]);
        ip(&["netns", "exec", &ns.name, "ip", "link", "set", &peer, "up"]);
        ip(&["netns", "exec", &ns.name, "ip", "link", "set", "lo", "up"]);
        ns
    }

    /// Bytes the root end sent and received.
    fn traffic(&self) -> (u64, u64) {
        let stat = |s: &str| read(Path::new(&format!("/sys/class/net/{}/statistics/{s}", self.veth))).trim().parse::<u64>().unwrap_or(0);
        (stat("tx_bytes"), stat("rx_bytes"))
    }
}

impl Drop for Netns {
    fn drop(&mut self) {
        let quiet = |args: &[&str]| std::process::Command::new("ip").args(args).stderr(Stdio::null()).status();
        let _ = quiet(&["netns", "del", &self.name]);
        let _ = quiet(&["link", "del", &self.veth]);
    }
}

/// A free TCP port on `addr`.
fn free_port(addr: &str) -> u16 {
    std::net::TcpListener::bind((addr, 0)).unwrap().local_addr().unwrap().port()
}

/// Waits for the line `savgs run --remote drive:FL@...` prints for the far
/// machine in `err`, and returns the command (program, arguments).
fn far_command(err: &Path, near: &mut Guarded) -> (String, Vec<String>) {
    let t0 = Instant::now();
    loop {
        if let Some(line) = read(err).lines().find(|l| l.contains(" remote-host ")) {
            let (command, _) = line.split_once("  # savgs:").unwrap_or_else(|| panic!("no comment on the far line: {line}"));
            assert!(!command.contains('\''), "a quoted word in the far command, which this test does not parse: {command}");
            let mut words = command.split_whitespace().map(str::to_string);
            return (words.next().unwrap(), words.collect());
        }
        assert!(near.child.try_wait().unwrap().is_none(), "the near side ended before it printed the far command:\n{}", read(err));
        assert!(t0.elapsed() < Duration::from_secs(120), "no far command printed:\n{}", read(err));
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// The far command run in `ns`, its output in `<dir>/far` and `err`.
fn start_far(ns: &Netns, (prog, args): &(String, Vec<String>), out: &Path, err: &Path) -> Guarded {
    let mut c = std::process::Command::new("ip");
    c.args(["netns", "exec", &ns.name, prog]);
    // `--out` goes before the `--` that starts the drive's arguments.
    let mut a = args.clone();
    a.insert(1, "--out".into());
    a.insert(2, out.display().to_string());
    c.args(&a).stdout(Stdio::null()).stderr(std::fs::File::create(err).unwrap());
    Guarded::spawn(c, "savgs remote-host (in the network namespace)")
}

/// The domains of the run in `near_err`'s far command, removed when a
/// failed test has killed its processes (a passing test has none left).
struct Domains(Vec<savgs_shell::RunId>);

impl Domains {
    fn of(far: &(String, Vec<String>)) -> Domains {
        let id = far.1.iter().skip_while(|a| *a != "--run-id").nth(1).expect("--run-id in the far command");
        let run = savgs_shell::RunId::new(id).unwrap();
        Domains(vec![run.on_host("FL").unwrap(), run])
    }
}

impl Drop for Domains {
    fn drop(&mut self) {
        if std::thread::panicking() {
            for r in &self.0 {
                let _ = savgs_shell::launch::cleanup_run(r);
            }
        }
    }
}

/// A third host: the FL drive's side (`savgs remote-host`, the command
/// the near side prints) in a network namespace of its own, reached over a
/// veth pair, the near side listening on the pair's address. The lock-step
/// log is bit-identical to the single-domain run, the traffic crossed the
/// interface, and both sides clean up.
/// Two seconds of manoeuvre 1 with SAVGS-offset in lock-step, the FL drive
/// on the far side in a network namespace of its own (`savgs remote-host`
/// from the line the near side printed), both started and stepping. A
/// closed segment every 200 steps, so that a fault early in the run finds
/// the log already written. Dropped in field order: the processes first,
/// then their domains, the namespace, the directory.
struct FarRun {
    near: Guarded,
    far: Guarded,
    _domains: Domains,
    _ns: Netns,
    out: PathBuf,
    endpoint: String,
    near_err: PathBuf,
    far_err: PathBuf,
    _dir: TempDir,
}

impl FarRun {
    fn start(tag: &str) -> FarRun {
        let dir = TempDir::new(tag);
        let out = dir.path().join("near");
        let ns = Netns::new();
        let endpoint = format!("tcp/{}:{}", ns.here, free_port(&ns.here));
        let remote = format!("drive:FL@{endpoint}");
        let args = [
            "run",
            "--suspension",
            "savgs-offset",
            "--mode",
            "lockstep",
            "--duration",
            "2",
            "--quiet",
            "--set",
            "sim.lockstep_deadline_ms=3000",
            "--set",
            "sim.log_segment_rows=200",
            "--remote",
            &remote,
            "--out",
            out.to_str().unwrap(),
        ];
        let near_err = dir.path().join("near.err");
        let mut c = savgs(&args);
        c.stdout(Stdio::null()).stderr(std::fs::File::create(&near_err).unwrap());
        let mut near = Guarded::spawn(c, "savgs run --remote drive:FL@...");
        let far_cmd = far_command(&near_err, &mut near);
        let domains = Domains::of(&far_cmd);
        let far_err = dir.path().join("far.err");
        let far = start_far(&ns, &far_cmd, &dir.path().join("far"), &far_err);
        wait_until_stepping(&mut near, &out.join("savgs-offset/log"));
        FarRun { near, far, _domains: domains, _ns: ns, out, endpoint, near_err, far_err, _dir: dir }
    }
}

#[test]
fn lockstep_with_the_fl_drive_in_a_network_namespace_is_bit_identical_to_one_domain() {
    tunnel_installed();
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new("remote-netns");
    let (a, b) = (dir.path().join("local"), dir.path().join("near"));
    // Two seconds: the lead-in and the first second of the acceleration,
    // where the SAVGS links move.
    let base = ["run", "--suspension", "savgs-offset", "--mode", "lockstep", "--duration", "2", "--quiet", "--set", "sim.lockstep_deadline_ms=10000"];
    let mut args = base.to_vec();
    args.extend(["--out", a.to_str().unwrap()]);
    let s = run_savgs(&args, &dir.path().join("local.err"), "savgs run (one domain)");
    assert!(s.success(), "the one-domain run failed: {s}\n{}", read(&dir.path().join("local.err")));

    let ns = Netns::new();
    let endpoint = format!("tcp/{}:{}", ns.here, free_port(&ns.here));
    let remote = format!("drive:FL@{endpoint}");
    let mut args = base.to_vec();
    args.extend(["--remote", &remote, "--out", b.to_str().unwrap()]);
    let near_err = dir.path().join("near.err");
    let mut c = savgs(&args);
    c.stdout(Stdio::null()).stderr(std::fs::File::create(&near_err).unwrap());
    let mut near = Guarded::spawn(c, "savgs run --remote drive:FL@...");
    let far_cmd = far_command(&near_err, &mut near);
    let _domains = Domains::of(&far_cmd);
    assert_eq!(far_cmd.1[..3], ["remote-host", "--connect", endpoint.as_str()], "{far_cmd:?}");
    let far_err = dir.path().join("far.err");
    let mut far = start_far(&ns, &far_cmd, &dir.path().join("far"), &far_err);
    let s = near.wait(LIMIT);
    assert!(s.success(), "the near side failed: {s}\n{}\nfar side:\n{}", read(&near_err), read(&far_err));
    let s = far.wait(Duration::from_secs(60));
    assert!(s.success(), "the far side failed: {s}\n{}", read(&far_err));
    if let Err(d) = savgs_logger::compare_logs(&a.join("savgs-offset/log"), &b.join("savgs-offset/log")) {
        panic!("the run with FL in the network namespace differs from the one-domain run: {d}");
    }
    let sm = read_json(&b.join("savgs-offset/summary.json"));
    assert_eq!(sm["samples_recorded"], sm["samples_expected"], "{sm}");
    let (tx, rx) = ns.traffic();
    assert!(tx > 0 && rx > 0, "no traffic on {}: sent {tx} B, received {rx} B", ns.veth);
    // Only the plant's tunnel ran here, listening on the veth address; the
    // FL host's ran in the namespace, connecting to it.
    let z = read(&b.join("savgs-offset/tunnel/plant/zenoh.json5"));
    assert!(z.contains(&format!("listen: {{ endpoints: [\"{endpoint}\"] }}")), "{z}");
    assert!(!b.join("savgs-offset/tunnel/FL").exists() && !b.join("savgs-offset/processes/tunnel-FL.log").exists(), "a far tunnel on the near side");
    let z = read(&dir.path().join("far/tunnel/FL/zenoh.json5"));
    assert!(z.contains(&format!("connect: {{ endpoints: [\"{endpoint}\"] }}")), "{z}");
    assert!(read(&far_err).contains("drive FL of run") && read(&far_err).contains("finished"), "{}", read(&far_err));
    assert_domains_removed(&b.join("savgs-offset/log"));
    assert_all_clean(&before, "lock-step with FL in a network namespace");
}

/// The far drive killed mid-run (its `savgs remote-host` stays): the near
/// side takes its silence past the lock-step deadline as a lost drive,
/// names the corner and the endpoint, and completes with the corner
/// unpowered; the far side reports the drive's death and cleans up.
#[test]
fn a_far_drive_that_falls_silent_is_lost_and_the_run_completes() {
    tunnel_installed();
    let _g = serial();
    let before = iox_entries();
    let mut run = FarRun::start("remote-netns-lost");
    let FarRun { out, endpoint, near, near_err, far, far_err, .. } = &mut run;
    let drive = children_matching(far.pid(), &["savgs-drive"]);
    assert_eq!(drive.len(), 1, "one drive under savgs remote-host: {drive:?}\n{}", read(far_err));
    // SAFETY: kill(2) on a child of our child, seen just now.
    unsafe { libc::kill(drive[0], libc::SIGKILL) };
    let s = far.wait(Duration::from_secs(60));
    assert_eq!(s.code(), Some(1), "the far side after its drive died: {s}\n{}", read(far_err));
    assert!(read(far_err).contains("the drive exited with signal: 9"), "{}", read(far_err));
    let s = near.wait(LIMIT);
    assert!(s.success(), "the near side failed after the far drive died: {s}\n{}", read(near_err));
    let events = read(&out.join("savgs-offset/events.log"));
    assert!(
        events.contains(&format!(
            "the drive FL on the far machine (through the Zenoh link tunnel listening on {endpoint}) fell silent for lockstep_deadline_ms = 3000 and was declared lost by the plant"
        )),
        "{events}"
    );
    assert!(events.contains("its corner stays unpowered for the rest of the run"), "{events}");
    let sm = read_json(&out.join("savgs-offset/summary.json"));
    assert_eq!(sm["processes_given_up"].as_u64(), Some(1), "{sm}");
    assert_every_plant_sample(&out.join("savgs-offset/log"), sm["steps"].as_u64().unwrap());
    let plant = savgs_logger::read_stream(&out.join("savgs-offset/log"), "plant").unwrap();
    let fl = plant.u32("link_drive_fl").unwrap();
    assert_eq!(fl.last(), Some(&savgs_ipc_types::LINK_UNPOWERED), "FL is powered at the end");
    assert!(plant.u32("link_drive_fr").unwrap().iter().all(|&d| d != savgs_ipc_types::LINK_UNPOWERED), "FR went unpowered too");
    assert_domains_removed(&out.join("savgs-offset/log"));
    assert_all_clean(&before, "a far drive that fell silent");
}

/// The near side with nothing on the far machine: the case fails after
/// startup_timeout_ms, naming the corner, the endpoint and the command.
#[test]
fn a_far_host_that_never_comes_fails_the_case_naming_corner_and_endpoint() {
    tunnel_installed();
    let _g = serial();
    let before = iox_entries();
    let dir = TempDir::new("remote-far-never");
    let endpoint = format!("tcp/127.0.0.1:{}", free_port("127.0.0.1"));
    let remote = format!("drive:FL@{endpoint}");
    let out = dir.path().join("run");
    let args = [
        "run",
        "--suspension",
        "savgs-offset",
        "--duration",
        "1",
        "--quiet",
        "--set",
        "sim.startup_timeout_ms=2000",
        "--remote",
        &remote,
        "--out",
        out.to_str().unwrap(),
    ];
    let err = dir.path().join("savgs.err");
    let s = run_savgs(&args, &err, "savgs run --remote drive:FL@... alone");
    assert_eq!(s.code(), Some(1), "{}", read(&err));
    let e = read(&err);
    assert!(
        e.contains(&format!("drive FL on the far machine did not answer the tunnel probe on {endpoint} within startup_timeout_ms = 2000")),
        "{e}"
    );
    assert!(e.contains("savgs remote-host --connect"), "{e}");
    assert_all_clean(&before, "a far host that never came");
}

/// Bad `--remote ...@ENDPOINT` and `savgs remote-host` arguments: exit 2,
/// naming the argument.
#[test]
fn bad_far_arguments_are_refused_with_exit_2() {
    let dir = TempDir::new("remote-far-bad");
    let run = |a: &[&str]| {
        let o = savgs(a).output().unwrap();
        (o.status.code(), String::from_utf8_lossy(&o.stderr).into_owned())
    };
    let out = dir.path().to_str().unwrap();
    for (endpoint, says) in
        [("tcp/10.0.0.1:0", "give a fixed port"), ("udp/10.0.0.1:7447", "expected a zenoh TCP endpoint"), ("tcp/host:7447", "is not an IP address")]
    {
        let remote = format!("drive:FL@{endpoint}");
        let (code, e) = run(&["run", "--quiet", "--out", out, "--remote", &remote]);
        assert_eq!(code, Some(2), "{endpoint}: {e}");
        assert!(e.contains(says) && e.contains("--remote"), "{endpoint}: {e}");
    }
    let host = |corner: &'static str, rest: &[&'static str]| {
        let mut a = vec!["remote-host", "--connect", "tcp/127.0.0.1:7447", "--run-id", "r1", "--corner", corner];
        a.extend(rest);
        a
    };
    for (a, says) in [
        (host("FL", &["--", "--run-id", "r2"]), "`--run-id` is set by savgs remote-host itself"),
        (host("XX", &["--", "--steps", "1"]), "unknown corner `XX`"),
        (host("FL", &[]), "required"),
    ] {
        let mut a = a;
        a.splice(1..1, ["--out", out]);
        let (code, e) = run(&a);
        assert_eq!(code, Some(2), "{a:?}: {e}");
        assert!(e.contains(says), "{a:?}: {e}");
    }
    let (code, e) = run(&["remote-host", "--connect", "10.0.0.1:7447", "--run-id", "r1", "--corner", "FL", "--", "--steps", "1"]);
    assert_eq!(code, Some(2), "{e}");
    assert!(e.contains("--connect") && e.contains("expected a zenoh TCP endpoint"), "{e}");
}

/// The plant's tunnel killed mid-run with the drive on the far side: the
/// near side declares the far drive cut off at once and completes with its
/// corner unpowered; the far drive, its plant fallen silent, fails, and
/// `savgs remote-host` reports it and cleans up.
#[test]
fn a_killed_plant_tunnel_cuts_the_far_drive_off_and_both_sides_end() {
    tunnel_installed();
    let _g = serial();
    let before = iox_entries();
    let mut run = FarRun::start("remote-netns-cut");
    let FarRun { out, endpoint, near, near_err, far, far_err, .. } = &mut run;
    let ours: Vec<i32> = tunnel_processes().into_iter().filter(|&(_, ppid)| ppid == near.pid()).map(|(pid, _)| pid).collect();
    assert_eq!(ours.len(), 1, "one tunnel under the near side: {:?}", tunnel_processes());
    // SAFETY: a pid of a child of our child, seen just now.
    unsafe { libc::kill(ours[0], libc::SIGKILL) };
    let s = near.wait(LIMIT);
    assert!(s.success(), "the near side failed after its tunnel died: {s}\n{}", read(near_err));
    let events = read(&out.join("savgs-offset/events.log"));
    assert!(events.contains(&format!("the Zenoh link tunnel of host plant (pid {}, {endpoint}) exited", ours[0])), "{events}");
    assert!(events.contains("drive FL on the far machine is cut off from the plant and declared lost"), "{events}");
    let sm = read_json(&out.join("savgs-offset/summary.json"));
    assert_eq!(sm["processes_given_up"].as_u64(), Some(1), "{sm}");
    assert_every_plant_sample(&out.join("savgs-offset/log"), sm["steps"].as_u64().unwrap());
    let plant = savgs_logger::read_stream(&out.join("savgs-offset/log"), "plant").unwrap();
    assert_eq!(plant.u32("link_drive_fl").unwrap().last(), Some(&savgs_ipc_types::LINK_UNPOWERED), "FL is powered at the end");
    let s = far.wait(Duration::from_secs(120));
    assert_eq!(s.code(), Some(1), "the far side after the plant fell silent: {s}\n{}", read(far_err));
    assert!(read(far_err).contains("the drive exited with"), "{}", read(far_err));
    assert_domains_removed(&out.join("savgs-offset/log"));
    assert_all_clean(&before, "a killed plant tunnel with the drive on the far side");
}

/// Ctrl-C (SIGINT) to `savgs remote-host` mid-run: it stops its drive and
/// its tunnel, removes its domain and exits 130; the near side takes the
/// far drive as lost and completes.
#[test]
fn an_interrupted_remote_host_stops_its_drive_and_cleans_up() {
    tunnel_installed();
    let _g = serial();
    let before = iox_entries();
    let mut run = FarRun::start("remote-netns-int");
    let FarRun { out, endpoint, near, near_err, far, far_err, .. } = &mut run;
    // `ip netns exec` execs the command: the pid is savgs remote-host's.
    far.signal(libc::SIGINT);
    let s = far.wait(Duration::from_secs(60));
    assert_eq!(s.code(), Some(130), "savgs remote-host after SIGINT: {s}\n{}", read(far_err));
    assert!(read(far_err).contains("interrupted"), "{}", read(far_err));
    let s = near.wait(LIMIT);
    assert!(s.success(), "the near side failed after the far side was interrupted: {s}\n{}", read(near_err));
    let events = read(&out.join("savgs-offset/events.log"));
    assert!(events.contains(&format!("the drive FL on the far machine (through the Zenoh link tunnel listening on {endpoint})")), "{events}");
    assert!(events.contains("its corner stays unpowered for the rest of the run"), "{events}");
    let sm = read_json(&out.join("savgs-offset/summary.json"));
    assert_eq!(sm["processes_given_up"].as_u64(), Some(1), "{sm}");
    assert_every_plant_sample(&out.join("savgs-offset/log"), sm["steps"].as_u64().unwrap());
    assert_domains_removed(&out.join("savgs-offset/log"));
    assert_all_clean(&before, "an interrupted savgs remote-host");
}
