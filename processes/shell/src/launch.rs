//! Starting the process binaries and removing a run's iceoryx2 resources.

use crate::bus::IpcError;
use crate::process::PARENT_PID_ENV;
use crate::run::RunId;
use iceoryx2::node::NodeView;
use iceoryx2::prelude::*;
use iceoryx2::service::static_config::messaging_pattern::MessagingPattern as StaticPattern;
use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// Overrides the directory the launcher finds the binaries in.
pub const BIN_DIR_ENV: &str = "SAVGS_BIN_DIR";

/// Why a process could not be started or waited for.
#[derive(Debug, thiserror::Error)]
pub enum LaunchError {
    /// The binary does not exist where the launcher looks.
    #[error("{name}: no binary at {path} (build with `cargo build --release`, or set {BIN_DIR_ENV})")]
    NotFound { name: String, path: PathBuf },
    /// The current executable's directory cannot be found.
    #[error("cannot locate the current executable: {0}")]
    CurrentExe(std::io::Error),
    /// spawn() failed.
    #[error("{name}: cannot start {path}: {source}")]
    Spawn { name: String, path: PathBuf, source: std::io::Error },
    /// waitpid/kill failed.
    #[error("{name}: {source}")]
    Wait { name: String, source: std::io::Error },
}

/// Finds the process binaries (`savgs-plant`, `savgs-drive`,
/// `savgs-supervisor`, `savgs-logger`, ...) and starts them.
#[derive(Debug, Clone)]
pub struct Launcher {
    dir: PathBuf,
}

impl Launcher {
    /// Binaries next to the current executable (target/release/; a test or
    /// bench executable in target/release/deps/ looks one level up), unless
    /// `SAVGS_BIN_DIR` names another directory.
    pub fn new() -> Result<Launcher, LaunchError> {
        if let Some(dir) = std::env::var_os(BIN_DIR_ENV) {
            return Ok(Launcher { dir: PathBuf::from(dir) });
        }
        let exe = std::env::current_exe().map_err(LaunchError::CurrentExe)?;
        let mut dir = exe.parent().map(Path::to_path_buf).unwrap_or_default();
        if dir.file_name() == Some(OsStr::new("deps")) {
            dir.pop();
        }
        Ok(Launcher { dir })
    }

    pub fn with_dir(dir: impl Into<PathBuf>) -> Launcher {
        Launcher { dir: dir.into() }
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    pub fn binary(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }

    /// Starts `name` with `args`. The child inherits stdout/stderr, gets this
    /// process's pid in `SAVGS_PARENT_PID` (it arms PR_SET_PDEATHSIG and
    /// checks getppid against it), and is killed when the handle drops.
    ///
    /// PR_SET_PDEATHSIG fires when the *thread* that spawned the child
    /// exits: spawn from a thread that lives as long as the run.
    pub fn spawn<S: AsRef<OsStr>>(&self, name: &str, args: &[S]) -> Result<ChildProcess, LaunchError> {
        self.spawn_inner(name, args, None)
    }

    /// As [`Launcher::spawn`], with the child's stdout and stderr appended
    /// to `log` (created), so that a run keeps each process's messages.
    pub fn spawn_logged<S: AsRef<OsStr>>(&self, name: &str, args: &[S], log: &Path) -> Result<ChildProcess, LaunchError> {
        let open = || std::fs::OpenOptions::new().create(true).append(true).open(log);
        let spawn_err = |source| LaunchError::Spawn { name: name.to_string(), path: log.to_path_buf(), source };
        let out = open().map_err(spawn_err)?;
        let err = open().map_err(spawn_err)?;
        self.spawn_inner(name, args, Some((out, err)))
    }

    fn spawn_inner<S: AsRef<OsStr>>(&self, name: &str, args: &[S], log: Option<(std::fs::File, std::fs::File)>) -> Result<ChildProcess, LaunchError> {
        let path = self.binary(name);
        if !path.is_file() {
            return Err(LaunchError::NotFound { name: name.to_string(), path });
        }
        let mut cmd = Command::new(&path);
        cmd.args(args).env(PARENT_PID_ENV, std::process::id().to_string()).stdin(Stdio::null());
        if let Some((out, err)) = log {
            cmd.stdout(out).stderr(err);
        }
        let child = cmd.spawn().map_err(|source| LaunchError::Spawn { name: name.to_string(), path: path.clone(), source })?;
        Ok(ChildProcess { child: Some(child), name: name.to_string() })
    }
}

/// Starts a program that is not one of the run's binaries (the Zenoh link
/// tunnel) at `path`, in directory `cwd`, its stdout and stderr appended to
/// `log`. It gets SIGTERM when the thread that started it ends
/// (PR_SET_PDEATHSIG, armed before exec: the program knows nothing of
/// `SAVGS_PARENT_PID`), and is killed when the handle drops.
pub fn spawn_program<S: AsRef<OsStr>>(name: &str, path: &Path, args: &[S], cwd: &Path, log: &Path) -> Result<ChildProcess, LaunchError> {
    use std::os::unix::process::CommandExt;
    let open = || std::fs::OpenOptions::new().create(true).append(true).open(log);
    let spawn_err = |source| LaunchError::Spawn { name: name.to_string(), path: log.to_path_buf(), source };
    let out = open().map_err(spawn_err)?;
    let err = open().map_err(spawn_err)?;
    let mut cmd = Command::new(path);
    cmd.args(args).current_dir(cwd).stdin(Stdio::null()).stdout(out).stderr(err);
    // SAFETY: prctl is async-signal-safe and touches no memory of the parent.
    unsafe {
        cmd.pre_exec(|| {
            if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let child = cmd.spawn().map_err(|source| LaunchError::Spawn { name: name.to_string(), path: path.to_path_buf(), source })?;
    Ok(ChildProcess { child: Some(child), name: name.to_string() })
}

/// A started process; killed (SIGKILL) and reaped when dropped unless it
/// has been waited for.
#[derive(Debug)]
pub struct ChildProcess {
    child: Option<Child>,
    name: String,
}

impl ChildProcess {
    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn pid(&self) -> Option<u32> {
        self.child.as_ref().map(Child::id)
    }

    /// The exit status if the process has ended.
    pub fn try_wait(&mut self) -> Result<Option<ExitStatus>, LaunchError> {
        let name = &self.name;
        match self.child.as_mut() {
            None => Ok(None),
            Some(c) => c.try_wait().map_err(|source| LaunchError::Wait { name: name.clone(), source }),
        }
    }

    /// Waits up to `timeout` for the process to end (polls every 5 ms: this
    /// is supervision, not the hot loop).
    pub fn wait_timeout(&mut self, timeout: Duration) -> Result<Option<ExitStatus>, LaunchError> {
        let t0 = Instant::now();
        loop {
            if let Some(s) = self.try_wait()? {
                return Ok(Some(s));
            }
            if t0.elapsed() >= timeout {
                return Ok(None);
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    /// Sends SIGTERM (the process stops cleanly and exits 0).
    pub fn terminate(&mut self) -> Result<(), LaunchError> {
        self.signal(libc::SIGTERM)
    }

    /// Sends `sig` to the process (a fault injected on purpose, SIGTERM);
    /// nothing once it has been reaped.
    pub fn signal(&self, sig: libc::c_int) -> Result<(), LaunchError> {
        if let Some(c) = self.child.as_ref() {
            // SAFETY: kill with a pid we own (not yet reaped) and a valid signal.
            if unsafe { libc::kill(c.id() as libc::pid_t, sig) } != 0 {
                return Err(LaunchError::Wait { name: self.name.clone(), source: std::io::Error::last_os_error() });
            }
        }
        Ok(())
    }

    /// SIGKILL and reap (a dead actuator unit: its iceoryx2 node is left
    /// stale, for the next node or [`cleanup_run`] to clean).
    pub fn kill(&mut self) -> Result<Option<ExitStatus>, LaunchError> {
        match self.child.as_mut() {
            None => Ok(None),
            Some(c) => {
                let name = self.name.clone();
                let _ = c.kill();
                c.wait().map(Some).map_err(|source| LaunchError::Wait { name, source })
            }
        }
    }
}

impl Drop for ChildProcess {
    fn drop(&mut self) {
        if let Some(mut c) = self.child.take() {
            if matches!(c.try_wait(), Ok(None)) {
                let _ = c.kill();
            }
            let _ = c.wait();
        }
    }
}

/// Why a run's resources could not be removed.
#[derive(Debug, thiserror::Error)]
pub enum CleanupError {
    #[error(transparent)]
    Ipc(#[from] IpcError),
    /// Nodes of the run are still alive: stop the processes first.
    #[error("run {run}: nodes still alive: {nodes}")]
    StillRunning { run: String, nodes: String },
    /// A file or directory of the run's iceoryx2 domain could not be removed.
    #[error("cannot remove {path}: {source}")]
    Remove { path: PathBuf, source: std::io::Error },
}

/// What [`cleanup_run`] removed.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct CleanupReport {
    /// Dead nodes (of any run) cleaned by iceoryx2's own cleanup.
    pub dead_nodes_cleaned: u64,
    /// Services of the run that no node owned any more and were removed.
    pub services_removed: Vec<String>,
    /// What was left of the run's iceoryx2 domain once iceoryx2 had cleaned
    /// up (its node counter in /dev/shm, the empty root directory), removed.
    pub domain_entries_removed: Vec<PathBuf>,
}

fn node_name_of(state: &NodeState<ipc::Service>) -> Option<String> {
    match state {
        NodeState::Alive(v) => v.details().as_ref().map(|d| d.name().as_str().to_string()),
        NodeState::Dead(v) => v.details().as_ref().map(|d| d.name().as_str().to_string()),
        _ => None,
    }
}

/// Removes every iceoryx2 resource of the run: the stale resources of dead
/// nodes (iceoryx2's own cleanup, which keeps its files and directories
/// consistent), then any service of the run left without a live node, then
/// what is left of the run's own domain ([`RunId::iox_config`]): its node
/// counter in /dev/shm and its root directory. Fails, removing nothing of
/// the domain, if a node of the run is still alive. Safe to call when
/// nothing is left.
pub fn cleanup_run(run: &RunId) -> Result<CleanupReport, CleanupError> {
    let mut report = cleanup_services(run)?;
    // No node of the run is alive and the cleaner's node is gone: the domain
    // is the run's alone, so whatever iceoryx2 keeps of it can go.
    let tag = run.domain_tag();
    let shm = shm_files_by_domain().remove(&tag).unwrap_or_default();
    let root_removed = remove_domain(&tag, &shm)?;
    report.domain_entries_removed = shm;
    if root_removed {
        report.domain_entries_removed.push(run.iox_root());
    }
    Ok(report)
}

/// The files of every run domain in /dev/shm, by domain tag.
fn shm_files_by_domain() -> std::collections::BTreeMap<String, Vec<PathBuf>> {
    let mut by_tag: std::collections::BTreeMap<String, Vec<PathBuf>> = Default::default();
    if let Ok(entries) = std::fs::read_dir("/dev/shm") {
        for e in entries.flatten() {
            if let Some(tag) = crate::run::shm_domain_tag(&e.file_name().to_string_lossy()) {
                by_tag.entry(tag.to_string()).or_default().push(e.path());
            }
        }
    }
    by_tag
}

/// Removes a run domain: its files `shm` in /dev/shm and its root directory.
/// Returns whether the root existed.
fn remove_domain(tag: &str, shm: &[PathBuf]) -> Result<bool, CleanupError> {
    for p in shm {
        std::fs::remove_file(p).map_err(|source| CleanupError::Remove { path: p.clone(), source })?;
    }
    let root = crate::run::domain_root(tag);
    let existed = root.exists();
    if existed {
        std::fs::remove_dir_all(&root).map_err(|source| CleanupError::Remove { path: root.clone(), source })?;
    }
    Ok(existed)
}

/// Removes the run domains on this machine that no live process uses any
/// more: those of runs whose orchestrator was killed before it could clean
/// up (docs/architecture.md, "Domains and cleanup"). A domain is stale when none of its nodes is alive and it has
/// not changed for `min_age` (a run that is starting has files before its
/// first node). Returns what was removed, one entry per domain.
pub fn cleanup_stale_domains(min_age: Duration) -> Result<Vec<StaleDomain>, CleanupError> {
    let old_enough = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok().and_then(|t| t.elapsed().ok()).is_some_and(|age| age >= min_age);
    let mut shm_by_tag = shm_files_by_domain();
    let mut tags: std::collections::BTreeSet<String> = shm_by_tag.keys().cloned().collect();
    if let Ok(entries) = std::fs::read_dir(crate::run::DOMAIN_ROOT_PARENT) {
        for e in entries.flatten() {
            if let Some(tag) = crate::run::root_domain_tag(&e.file_name().to_string_lossy()) {
                tags.insert(tag.to_string());
            }
        }
    }
    let mut removed = Vec::new();
    for tag in tags {
        let root = crate::run::domain_root(&tag);
        let shm = shm_by_tag.remove(&tag).unwrap_or_default();
        let recent = [root.clone(), root.join("nodes")].iter().chain(shm.iter()).any(|p| p.exists() && !old_enough(p));
        if recent {
            continue;
        }
        if domain_in_use(&tag)? {
            continue;
        }
        let root_removed = remove_domain(&tag, &shm)?;
        removed.push(StaleDomain { root, root_removed, shm_prefix: crate::run::domain_shm_prefix(&tag), shm_files: shm.len() });
    }
    Ok(removed)
}

/// Whether a node of run domain `tag` is alive (a run of this or another
/// orchestrator uses it). False when the domain has no root directory.
pub fn domain_in_use(tag: &str) -> Result<bool, CleanupError> {
    let root = crate::run::domain_root(tag);
    if !root.exists() {
        return Ok(false);
    }
    let config = crate::run::domain_config(tag)?;
    let mut alive = false;
    Node::<ipc::Service>::list(&config, |s| {
        if matches!(s, NodeState::Alive(_)) {
            alive = true;
            return CallbackProgression::Stop;
        }
        CallbackProgression::Continue
    })
    .map_err(|e| IpcError::new(format!("list nodes of {}", root.display()), e))?;
    Ok(alive)
}

/// One run domain [`cleanup_stale_domains`] removed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StaleDomain {
    /// `/dev/shm/savgs-<tag>`.
    pub root: PathBuf,
    /// Whether the root directory existed (and was removed).
    pub root_removed: bool,
    /// `sv<tag>_`.
    pub shm_prefix: String,
    /// Files `/dev/shm/sv<tag>_*` removed.
    pub shm_files: usize,
}

impl std::fmt::Display for StaleDomain {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.root_removed {
            write!(f, "{} and ", self.root.display())?;
        }
        write!(f, "{} files /dev/shm/{}*", self.shm_files, self.shm_prefix)
    }
}

fn cleanup_services(run: &RunId) -> Result<CleanupReport, CleanupError> {
    let prefix = run.prefix();
    let mut report = CleanupReport::default();
    let cleaner_name = run.node("cleanup");
    let node = NodeBuilder::new()
        .name(&NodeName::new(&cleaner_name).map_err(|e| IpcError::new("node name", e))?)
        .config(&run.iox_config()?)
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<ipc::Service>()
        .map_err(|e| IpcError::new(format!("create node {cleaner_name}"), e))?;
    let state = node.try_cleanup_dead_nodes();
    report.dead_nodes_cleaned = state.cleanups;

    let mut alive = Vec::new();
    let mut dead = Vec::new();
    Node::<ipc::Service>::list(node.config(), |s| {
        if let Some(name) = node_name_of(&s) {
            if name.starts_with(&prefix) && s.node_id() != node.id() {
                match s {
                    NodeState::Alive(_) => alive.push(name),
                    NodeState::Dead(v) => dead.push(v),
                    _ => {}
                }
            }
        }
        CallbackProgression::Continue
    })
    .map_err(|e| IpcError::new("list nodes", e))?;
    for v in dead {
        if v.try_remove_stale_resources().is_ok() {
            report.dead_nodes_cleaned += 1;
        }
    }
    if !alive.is_empty() {
        return Err(CleanupError::StillRunning { run: run.to_string(), nodes: alive.join(", ") });
    }

    let mut left = Vec::new();
    ipc::Service::list(node.config(), |s| {
        let name = s.static_details.name().as_str();
        if name.starts_with(&prefix) {
            let pattern = match s.static_details.messaging_pattern() {
                StaticPattern::PublishSubscribe(_) => MessagingPattern::PublishSubscribe,
                StaticPattern::Event(_) => MessagingPattern::Event,
                StaticPattern::RequestResponse(_) => MessagingPattern::RequestResponse,
                StaticPattern::Blackboard(_) => MessagingPattern::Blackboard,
                _ => return CallbackProgression::Continue,
            };
            left.push((name.to_string(), pattern));
        }
        CallbackProgression::Continue
    })
    .map_err(|e| IpcError::new("list services", e))?;
    for (name, pattern) in left {
        let service_name = ServiceName::new(&name).map_err(|e| IpcError::new("service name", e))?;
        // SAFETY: no node of the run is alive (checked above), so nothing
        // uses the service any more.
        let removed = unsafe { node.force_remove_service(&service_name, pattern) }.map_err(|e| IpcError::new(format!("remove service {name}"), e))?;
        if removed {
            report.services_removed.push(name);
        }
    }
    Ok(report)
}

/// The identifiers of a run's iceoryx2 resources, taken while it runs, to
/// check afterwards that nothing of it is left in /dev/shm or /tmp/iceoryx2.
#[derive(Debug, Clone, Default)]
pub struct RunResources {
    /// (service name, hash used in its file names).
    pub services: Vec<(String, String)>,
    /// (node name, node id used in its directory name).
    pub nodes: Vec<(String, String)>,
    /// The processes of those nodes (this process excepted: it may hold the
    /// nodes of other runs, e.g. parallel tests). iceoryx2 ids carry the
    /// creator's pid, and every port's file in /dev/shm is named by one.
    pub pids: Vec<u32>,
    /// The start of the name of the run's files in /dev/shm.
    pub shm_prefix: String,
    /// The run's iceoryx2 root directory.
    pub root: PathBuf,
}

/// The pid inside an iceoryx2 unique id (`UniqueSystemId`: seconds,
/// nanoseconds, pid, counter as four u32, little end first).
fn pid_of_id(id: u128) -> u32 {
    (id >> 64) as u32
}

impl RunResources {
    /// Lists the run's services and nodes now.
    pub fn snapshot(run: &RunId) -> Result<RunResources, IpcError> {
        let prefix = run.prefix();
        let config = &run.iox_config()?;
        let mut r = RunResources { shm_prefix: run.shm_prefix(), root: run.iox_root(), ..RunResources::default() };
        ipc::Service::list(config, |s| {
            let name = s.static_details.name().as_str();
            if name.starts_with(&prefix) {
                r.services.push((name.to_string(), s.static_details.service_hash().as_str().to_string()));
            }
            CallbackProgression::Continue
        })
        .map_err(|e| IpcError::new("list services", e))?;
        Node::<ipc::Service>::list(config, |s| {
            if let Some(name) = node_name_of(&s) {
                if name.starts_with(&prefix) {
                    let pid = pid_of_id(s.node_id().value());
                    if pid != std::process::id() && !r.pids.contains(&pid) {
                        r.pids.push(pid);
                    }
                    r.nodes.push((name, s.node_id().value().to_string()));
                }
            }
            CallbackProgression::Continue
        })
        .map_err(|e| IpcError::new("list nodes", e))?;
        Ok(r)
    }

    /// Adds what `later` lists (e.g. a process restarted since).
    pub fn merge(&mut self, later: RunResources) {
        for s in later.services {
            if !self.services.contains(&s) {
                self.services.push(s);
            }
        }
        for n in later.nodes {
            if !self.nodes.contains(&n) {
                self.nodes.push(n);
            }
        }
        for p in later.pids {
            if !self.pids.contains(&p) {
                self.pids.push(p);
            }
        }
    }

    /// Everything of the run that is still there: its root directory, every
    /// file in /dev/shm named with its prefix, and every file or directory
    /// under /dev/shm and iceoryx2's default root (/tmp/iceoryx2) whose name
    /// holds one of the run's service hashes or node ids, or an iceoryx2 id
    /// created by one of the run's processes.
    pub fn leftovers(&self) -> Vec<PathBuf> {
        let keys: Vec<&str> = self.services.iter().map(|s| s.1.as_str()).chain(self.nodes.iter().map(|n| n.1.as_str())).collect();
        let default_root = PathBuf::from(Config::global_config().global.root_path().to_string());
        let mut found = Vec::new();
        if self.root.exists() {
            found.push(self.root.clone());
        }
        for dir in [PathBuf::from("/dev/shm"), self.root.clone(), default_root] {
            walk(&dir, &mut |p| {
                let name = p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
                let by_pid = name
                    .split(|c: char| !c.is_ascii_digit())
                    .filter(|d| d.len() >= 20)
                    .filter_map(|d| d.parse::<u128>().ok())
                    .any(|id| self.pids.contains(&pid_of_id(id)));
                let by_prefix = !self.shm_prefix.is_empty() && name.starts_with(&self.shm_prefix);
                if by_pid || by_prefix || keys.iter().any(|k| name.contains(k)) {
                    found.push(p.to_path_buf());
                }
            });
        }
        found
    }
}

fn walk(dir: &Path, f: &mut impl FnMut(&Path)) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for e in entries.flatten() {
        let p = e.path();
        f(&p);
        if e.file_type().map(|t| t.is_dir()).unwrap_or(false) {
            walk(&p, f);
        }
    }
}
