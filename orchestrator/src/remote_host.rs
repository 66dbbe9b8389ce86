//! `savgs remote-host`: the drive's side of a run whose plant runs on
//! another machine. `savgs run --remote drive:FL@tcp/ADDRESS:PORT` on the
//! plant's machine starts only the plant's tunnel, listening there, and
//! prints the `savgs remote-host` command to run on the drive's machine
//! (docs/remote.md, "Two machines").
//!
//! On this machine it does what `savgs run --remote drive:FL` does for the
//! drive's host on one machine: opens the bridged services in the domain of
//! `<run-id>@FL` with the run's settings and holds them, starts the tunnel
//! connecting to the plant's endpoint, answers the plant's probe, and only
//! then starts the drive (its hello and Ready would otherwise go out before
//! the tunnel bridges). It ends with the drive: the drive's exit status is
//! its own (0 once the run is over), after which the tunnel is stopped and
//! the domain removed. A tunnel that dies stops the drive (cut off, it would
//! only wait for the plant's deadline); Ctrl-C or SIGTERM stops both.

use crate::cli::RemoteHostArgs;
use crate::error::Error;
use crate::remote::{host_of, probe_answer, tunnel_binary, Held, Tunnel, TUNNEL_BIN};
use savgs_config::Corner;
use savgs_shell::{ChildProcess, Launcher, RunId};
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::ExitStatus;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

/// How long a process gets to stop on SIGTERM before SIGKILL.
const GRACE: Duration = Duration::from_secs(5);
/// After the drive exits, how long the tunnel keeps running so that the
/// drive's last status report (Finished) reaches the plant's machine.
const LINGER: Duration = Duration::from_secs(1);

/// The arguments `savgs remote-host` sets for the drive itself.
const OWN_ARGS: [&str; 4] = ["--run-id", "--corner", "--host", "--incarnation"];

/// `--corner`: FL, FR, RL or RR.
pub fn parse_corner(s: &str) -> Result<Corner, String> {
    Corner::ALL.iter().copied().find(|c| c.name().eq_ignore_ascii_case(s)).ok_or_else(|| format!("unknown corner `{s}`; expected FL, FR, RL or RR"))
}

/// `savgs remote-host`.
pub fn run(args: &RemoteHostArgs) -> Result<(), Error> {
    let corner = args.corner;
    let host = host_of(corner);
    let run = RunId::new(&args.run_id).map_err(|e| Error::Argument { arg: "--run-id", message: e.to_string() })?;
    let far = run.on_host(host).map_err(|e| Error::Argument { arg: "--run-id", message: e.to_string() })?;
    if let Some(a) = args.drive_args.iter().find(|a| OWN_ARGS.contains(&a.as_str())) {
        return Err(Error::Argument {
            arg: "--",
            message: format!("`{a}` is set by savgs remote-host itself (from --run-id and --corner); leave it out of the drive's arguments"),
        });
    }
    if !(args.wait_s.is_finite() && args.wait_s > 0.0) {
        return Err(Error::Argument { arg: "--wait-s", message: format!("`{}`: give a positive number of seconds", args.wait_s) });
    }
    let launcher = Launcher::new().map_err(|e| Error::Tool { tool: "savgs-drive", message: e.to_string() })?;
    let drive_bin = launcher.binary("savgs-drive");
    if !drive_bin.is_file() {
        return Err(Error::Tool {
            tool: "savgs-drive",
            message: format!("{}: not built (cargo build --release --workspace --bins)", drive_bin.display()),
        });
    }
    tunnel_binary().map_err(|message| Error::Tool { tool: TUNNEL_BIN, message })?;
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from(format!("runs/remote-host-{}-{host}", run.as_str())));
    std::fs::create_dir_all(&out).map_err(Error::io(&out))?;
    let out = out.canonicalize().map_err(Error::io(&out))?;
    let fail = |message: String| Error::Host { host: host.to_string(), run: run.as_str().to_string(), message };
    let stop = crate::commands::stop_flag();
    let result = host_side(args, &launcher, &out, &far, &stop);
    // Whatever happened: the held services and the tunnel are gone by now.
    let cleanup = savgs_shell::launch::cleanup_run(&far);
    let status = result.map_err(|e| match e {
        Served::Interrupted => Error::Interrupted { run_dir: out.clone() },
        Served::Failed(m) => fail(m),
    })?;
    cleanup.map_err(|e| fail(format!("cleanup of the domain of host {host}: {e}")))?;
    if status.success() {
        eprintln!("savgs remote-host: drive {host} of run {} finished", run.as_str());
        Ok(())
    } else {
        let log = out.join("processes").join(format!("drive-{host}.log"));
        Err(fail(format!("the drive exited with {status}: {} (its log: {})", tail(&log), log.display())))
    }
}

/// Holds the bridged services in the domain `far`, starts the tunnel and
/// serves ([`serve`]); stops the tunnel and closes the services whatever
/// happened.
fn host_side(
    args: &RemoteHostArgs,
    launcher: &Launcher,
    out: &Path,
    far: &RunId,
    stop: &std::sync::atomic::AtomicBool,
) -> Result<ExitStatus, Served> {
    let host = host_of(args.corner);
    let held = Held::open(far, args.corner).map_err(|e| Served::Failed(format!("the iceoryx2 domain of host {host}: {e}")))?;
    let mut tunnel =
        Tunnel::start(&out.join("tunnel").join(host), &out.join("processes"), far, args.corner, false, &args.connect).map_err(Served::Failed)?;
    eprintln!(
        "savgs remote-host: drive {host} of run {}: {} connects to the plant's machine; waiting up to {} s for its probe (logs in {})",
        args.run_id,
        tunnel.describe(),
        savgs_config::num(args.wait_s),
        out.display()
    );
    let result = serve(args, launcher, out, &held, &mut tunnel, stop);
    tunnel.stop(GRACE);
    drop(held);
    result
}

enum Served {
    Interrupted,
    Failed(String),
}

/// Answers the plant's probe; starts the drive once the first probe came;
/// returns the drive's exit status.
fn serve(
    args: &RemoteHostArgs,
    launcher: &Launcher,
    out: &Path,
    held: &Held,
    tunnel: &mut Tunnel,
    stop: &std::sync::atomic::AtomicBool,
) -> Result<ExitStatus, Served> {
    let t0 = Instant::now();
    let wait = Duration::from_secs_f64(args.wait_s);
    let host = host_of(args.corner);
    let log = out.join("processes").join(format!("drive-{host}.log"));
    let mut drive: Option<ChildProcess> = None;
    let stop_drive = |d: &mut Option<ChildProcess>| {
        if let Some(d) = d.as_mut() {
            let _ = d.terminate();
            if !matches!(d.wait_timeout(GRACE), Ok(Some(_))) {
                let _ = d.kill();
            }
        }
    };
    loop {
        if stop.load(Ordering::SeqCst) {
            stop_drive(&mut drive);
            return Err(Served::Interrupted);
        }
        if let Ok(Some(s)) = tunnel.child.try_wait() {
            stop_drive(&mut drive);
            return Err(Served::Failed(format!(
                "{} exited with {s}: {} (its log: {}); the drive, cut off from the plant, was stopped",
                tunnel.describe(),
                tunnel.tail(),
                tunnel.log.display()
            )));
        }
        let mut probed = false;
        for v in held.take().map_err(Served::Failed)? {
            if let Some(a) = probe_answer(v) {
                held.send(a).map_err(Served::Failed)?;
                probed = true;
            }
        }
        match drive.as_mut() {
            None if probed => {
                let mut a: Vec<OsString> = args.drive_args.iter().map(OsString::from).collect();
                a.extend(["--run-id", args.run_id.as_str(), "--corner", host, "--host", host, "--incarnation", "1"].into_iter().map(OsString::from));
                let child = launcher.spawn_logged("savgs-drive", &a, &log).map_err(|e| Served::Failed(format!("drive: {e}")))?;
                eprintln!(
                    "savgs remote-host: the plant's probe came through after {} s: drive {host} started (pid {}, its log: {})",
                    savgs_config::num((t0.elapsed().as_secs_f64() * 10.0).round() / 10.0),
                    child.pid().map_or("?".into(), |p| p.to_string()),
                    log.display()
                );
                drive = Some(child);
            }
            None if t0.elapsed() > wait => {
                return Err(Served::Failed(format!(
                    "no probe from the plant's machine through {} within --wait-s {}: is `savgs run --remote drive:{host}@...` running there, listening on that endpoint, and is its TCP port reachable from here? ({})",
                    args.connect,
                    savgs_config::num(args.wait_s),
                    tunnel.tail()
                )));
            }
            None => {}
            Some(d) => {
                if let Ok(Some(status)) = d.try_wait() {
                    // The drive's last status report still crosses.
                    std::thread::sleep(LINGER);
                    return Ok(status);
                }
            }
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// The last lines of a log, for an error message.
fn tail(log: &Path) -> String {
    let text = std::fs::read_to_string(log).unwrap_or_default();
    let lines: Vec<&str> = text.lines().rev().take(3).collect();
    lines.into_iter().rev().collect::<Vec<_>>().join(" / ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corners() {
        assert_eq!(parse_corner("fl"), Ok(Corner::FrontLeft));
        assert!(parse_corner("XX").unwrap_err().contains("`XX`"));
    }
}
