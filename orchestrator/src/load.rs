//! `savgs jitter --load`: a background load (Debian's stress-ng) that runs
//! while the baseline and the pipeline are measured, so that both see the
//! same machine. One stress-ng for the whole interleaved measurement (every
//! slice's baseline and pipeline parts), stopped (its whole process group)
//! when the measurement ends, on an error, and when this process dies.

use crate::error::Error;
use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// What runs beside the measurement.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LoadKind {
    /// Nothing (an idle machine, as far as this tool is concerned).
    None,
    /// One CPU worker per core, each busy 60 % of the time: other work
    /// sharing the cores (the load of the measurement).
    Cpu,
    /// The CPU workers plus memory (a 256 MiB working set rewritten), file
    /// I/O (64 MiB) and context switches: caches, TLB, interrupts too.
    Mixed,
}

impl LoadKind {
    pub fn name(self) -> &'static str {
        match self {
            LoadKind::None => "none",
            LoadKind::Cpu => "cpu",
            LoadKind::Mixed => "mixed",
        }
    }

    /// The stress-ng command line for `cpus` cores (None for no load).
    /// `timeout_s` only bounds a load whose parent died unseen.
    pub fn command(self, cpus: usize, temp_dir: &Path, timeout_s: u64) -> Option<Vec<String>> {
        let mut a: Vec<String> = vec!["stress-ng".into(), "--cpu".into(), cpus.to_string(), "--cpu-load".into(), "60".into()];
        match self {
            LoadKind::None => return None,
            LoadKind::Cpu => {}
            LoadKind::Mixed => {
                a.extend(["--vm", "1", "--vm-bytes", "256M", "--hdd", "1", "--hdd-bytes", "64M", "--switch", "1"].map(String::from));
                a.extend(["--temp-path".into(), temp_dir.display().to_string()]);
            }
        }
        a.extend(["--timeout".into(), format!("{timeout_s}s")]);
        Some(a)
    }
}

/// Cores the load spreads over: those this process may run on.
pub fn cpus() -> usize {
    std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
}

/// Checks that stress-ng can be run (before anything is written).
pub fn check_available() -> Result<(), Error> {
    match Command::new("stress-ng").arg("--version").stdin(Stdio::null()).stdout(Stdio::null()).stderr(Stdio::null()).status() {
        Ok(s) if s.success() => Ok(()),
        Ok(s) => Err(Error::Tool { tool: "stress-ng", message: format!("`stress-ng --version` exited with {s}") }),
        Err(e) => Err(Error::Tool {
            tool: "stress-ng",
            message: format!("cannot run it ({e}); it is Debian's stress-ng (`apt-get install stress-ng`; scripts/setup installs it)"),
        }),
    }
}

/// A running load: its process group is stopped (SIGTERM, then SIGKILL
/// after 3 s) when this drops.
#[derive(Debug)]
pub struct Load {
    child: Option<Child>,
    command: Vec<String>,
}

impl Load {
    /// Starts `command` (from [`LoadKind::command`]) in a process group of
    /// its own, its output appended to `log`, and gives its workers `warmup`
    /// to start.
    pub fn start(command: &[String], log: &Path, warmup: Duration) -> Result<Load, Error> {
        let open = || std::fs::OpenOptions::new().create(true).append(true).open(log).map_err(Error::io(log));
        let mut cmd = Command::new(&command[0]);
        cmd.args(&command[1..]).stdin(Stdio::null()).stdout(open()?).stderr(open()?).process_group(0);
        // SAFETY: prctl is async-signal-safe; nothing else runs between fork and exec.
        unsafe {
            cmd.pre_exec(|| {
                // Stopped with this process, even by SIGKILL.
                libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM as libc::c_ulong, 0, 0, 0);
                Ok(())
            });
        }
        let child = cmd.spawn().map_err(|e| Error::Tool { tool: "stress-ng", message: format!("cannot start `{}`: {e}", command.join(" ")) })?;
        let mut load = Load { child: Some(child), command: command.to_vec() };
        std::thread::sleep(warmup);
        load.check_running()?;
        Ok(load)
    }

    pub fn pid(&self) -> Option<u32> {
        self.child.as_ref().map(Child::id)
    }

    /// An error if the load has ended: the measurement would not have been
    /// under load all along.
    pub fn check_running(&mut self) -> Result<(), Error> {
        let Some(c) = self.child.as_mut() else { return Ok(()) };
        match c.try_wait() {
            Ok(None) => Ok(()),
            Ok(Some(s)) => Err(Error::Tool { tool: "stress-ng", message: format!("the load `{}` ended early ({s})", self.command.join(" ")) }),
            Err(e) => Err(Error::Tool { tool: "stress-ng", message: format!("wait: {e}") }),
        }
    }

    /// Stops the load's whole process group and reaps it.
    pub fn stop(&mut self) {
        let Some(mut c) = self.child.take() else { return };
        let pgid = c.id() as libc::pid_t;
        // SAFETY: kill(2) on the process group this child leads.
        unsafe { libc::kill(-pgid, libc::SIGTERM) };
        let t0 = Instant::now();
        while matches!(c.try_wait(), Ok(None)) && t0.elapsed() < Duration::from_secs(3) {
            std::thread::sleep(Duration::from_millis(20));
        }
        // SAFETY: as above; the group may be gone already.
        unsafe { libc::kill(-pgid, libc::SIGKILL) };
        let _ = c.wait();
    }
}

impl Drop for Load {
    fn drop(&mut self) {
        self.stop();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn command_lines() {
        let tmp = Path::new("/tmp");
        assert_eq!(LoadKind::None.command(2, tmp, 60), None);
        assert_eq!(LoadKind::Cpu.command(2, tmp, 60).unwrap().join(" "), "stress-ng --cpu 2 --cpu-load 60 --timeout 60s");
        let mixed = LoadKind::Mixed.command(2, tmp, 60).unwrap().join(" ");
        assert!(mixed.starts_with("stress-ng --cpu 2 --cpu-load 60 --vm 1") && mixed.contains("--temp-path /tmp"), "{mixed}");
    }
}
