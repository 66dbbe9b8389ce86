//! What every process-starting test needs: the binaries, a unique output
//! directory, a child that is killed on drop, a timeout, and a check that
//! the run left no process and no iceoryx2 entry behind.

#![allow(dead_code)]

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::{Mutex, MutexGuard};
use std::time::{Duration, Instant};

/// Tests of one binary run on parallel threads; the ones that start
/// processes take this lock so that the leftover check sees only their own
/// entries.
pub fn serial() -> MutexGuard<'static, ()> {
    static LOCK: Mutex<()> = Mutex::new(());
    LOCK.lock().unwrap_or_else(|e| e.into_inner())
}

pub fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_path_buf()
}

/// The release binaries (scripts/setup builds them before the tests).
pub fn bin(name: &str) -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR").map(PathBuf::from).unwrap_or_else(|| workspace().join("target"));
    let p = target.join("release").join(name);
    assert!(p.is_file(), "{} not built: run `cargo build --release --workspace --bins` (scripts/setup does)", p.display());
    p
}

/// A fresh directory under the system temp dir, removed on drop unless the
/// test failed (then it is kept and named, for inspection).
pub struct TempDir(pub PathBuf);

impl TempDir {
    pub fn new(tag: &str) -> TempDir {
        static N: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);
        let n = N.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let p = std::env::temp_dir().join(format!("savgs-test-{tag}-{}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap();
        TempDir(p)
    }
    pub fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        if std::thread::panicking() {
            eprintln!("kept for inspection: {}", self.0.display());
        } else {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

/// A child process killed (with its process group) on drop.
pub struct Guarded {
    pub child: Child,
    pub what: String,
}

impl Guarded {
    pub fn spawn(mut cmd: Command, what: &str) -> Guarded {
        use std::os::unix::process::CommandExt;
        cmd.stdin(Stdio::null()).process_group(0);
        let child = cmd.spawn().unwrap_or_else(|e| panic!("{what}: cannot start: {e}"));
        Guarded { child, what: what.to_string() }
    }

    /// Waits at most `limit`; on time-out kills the group and panics.
    pub fn wait(&mut self, limit: Duration) -> ExitStatus {
        let t0 = Instant::now();
        loop {
            if let Some(s) = self.child.try_wait().unwrap() {
                return s;
            }
            if t0.elapsed() > limit {
                self.kill();
                panic!("{} did not finish within {:?}", self.what, limit);
            }
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    pub fn pid(&self) -> i32 {
        self.child.id() as i32
    }

    pub fn signal(&self, sig: i32) {
        // SAFETY: plain kill(2) on our own child.
        unsafe {
            libc::kill(self.pid(), sig);
        }
    }

    fn kill(&mut self) {
        // SAFETY: kill(2) on the child's own process group.
        unsafe {
            libc::kill(-self.pid(), libc::SIGKILL);
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Drop for Guarded {
    fn drop(&mut self) {
        if let Ok(None) = self.child.try_wait() {
            self.kill();
        }
    }
}

/// A CPU load on every core: `stress-ng --cpu N --cpu-load 60` (N the
/// CPUs this process may use; scripts/setup installs Debian's stress-ng),
/// killed with its process group on drop, whatever the test does.
pub fn cpu_load() -> Guarded {
    let cpus = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1).to_string();
    let mut cmd = Command::new("stress-ng");
    cmd.args(["--cpu", &cpus, "--cpu-load", "60", "--timeout", "1800s"]).stdout(Stdio::null());
    let mut load = Guarded::spawn(cmd, "stress-ng (scripts/setup installs Debian's stress-ng)");
    std::thread::sleep(Duration::from_secs(1));
    assert!(load.child.try_wait().unwrap().is_none(), "stress-ng ended at once");
    load
}

/// Fails (with how to grant it) unless this process may take SCHED_FIFO.
pub fn assert_fifo_privilege() {
    let probe = Command::new("chrt").args(["-f", "10", "true"]).status().expect("chrt (util-linux)");
    assert!(probe.success(), "this test needs the privilege to take SCHED_FIFO (root, or RLIMIT_RTPRIO >= 80 with `ulimit -r 80`)");
}

/// The iceoryx2 entries on the machine: /dev/shm/iox2_* (iceoryx2's default
/// domain) and /dev/shm/sv<tag>_* (a run's own domain), /tmp/iceoryx2 and
/// every savgs-<tag> root (in /dev/shm, or /tmp before), with everything
/// under them.
pub fn iox_entries() -> BTreeSet<String> {
    let mut set = BTreeSet::new();
    if let Ok(rd) = std::fs::read_dir("/dev/shm") {
        for e in rd.flatten() {
            let n = e.file_name().to_string_lossy().into_owned();
            // iceoryx2's default domain (`iox2_`, its node counter included)
            // and the runs' own domains (`sv<tag>_`).
            if n.starts_with("iox2") || savgs_shell::run::shm_domain_tag(&n).is_some() {
                set.insert(format!("/dev/shm/{n}"));
            }
        }
    }
    fn walk(p: &Path, set: &mut BTreeSet<String>) {
        if !p.exists() {
            return;
        }
        set.insert(p.display().to_string());
        if let Ok(rd) = std::fs::read_dir(p) {
            for e in rd.flatten() {
                walk(&e.path(), set);
            }
        }
    }
    walk(Path::new("/tmp/iceoryx2"), &mut set);
    // The runs' roots, and those of earlier versions, which kept them in /tmp.
    for parent in [savgs_shell::run::DOMAIN_ROOT_PARENT, "/tmp"] {
        if let Ok(rd) = std::fs::read_dir(parent) {
            for e in rd.flatten() {
                let n = e.file_name().to_string_lossy().into_owned();
                if savgs_shell::run::root_domain_tag(&n).is_some() {
                    walk(&e.path(), &mut set);
                }
            }
        }
    }
    set
}

/// Directories that live as long as the test binary (runs shared by several
/// tests): removed when it exits, unless a test panicked (then kept and
/// named, for inspection).
pub fn remove_at_exit(dir: &Path) {
    static DIRS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
    static PANICKED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);
    static INSTALL: std::sync::Once = std::sync::Once::new();
    extern "C" fn at_exit() {
        let dirs = std::mem::take(&mut *DIRS.lock().unwrap_or_else(|e| e.into_inner()));
        for d in dirs {
            if PANICKED.load(std::sync::atomic::Ordering::SeqCst) {
                eprintln!("kept for inspection: {}", d.display());
            } else {
                let _ = std::fs::remove_dir_all(&d);
            }
        }
    }
    INSTALL.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            PANICKED.store(true, std::sync::atomic::Ordering::SeqCst);
            previous(info);
        }));
        // SAFETY: at_exit is a plain function that only touches statics.
        unsafe {
            libc::atexit(at_exit);
        }
    });
    DIRS.lock().unwrap_or_else(|e| e.into_inner()).push(dir.to_path_buf());
}

/// Process ids whose command name starts with `savgs` (the run's binaries
/// are `savgs-*`; cargo's test harnesses of the crates, `savgs_*`, are not)
/// and whose session is ours (a user's own run elsewhere does not count).
pub fn savgs_processes() -> Vec<(i32, String)> {
    let mut v = Vec::new();
    let own_sid = unsafe { libc::getsid(0) };
    if let Ok(rd) = std::fs::read_dir("/proc") {
        for e in rd.flatten() {
            let Ok(pid) = e.file_name().to_string_lossy().parse::<i32>() else { continue };
            let Ok(comm) = std::fs::read_to_string(format!("/proc/{pid}/comm")) else { continue };
            let comm = comm.trim().to_string();
            if comm.starts_with("savgs") && !comm.starts_with("savgs_") {
                // SAFETY: getsid on any pid is harmless.
                if unsafe { libc::getsid(pid) } == own_sid {
                    v.push((pid, comm));
                }
            }
        }
    }
    v
}

/// Whether iceoryx2 entry `path` (of [`iox_entries`]) is of a run domain
/// that a live node uses.
fn in_live_domain(path: &str) -> bool {
    let p = Path::new(path);
    // The first name under /dev/shm or /tmp: a shared-memory file of a run
    // domain (`sv<tag>_...`) or a domain's root directory (`savgs-<tag>`).
    let first = ["/dev/shm", "/tmp"]
        .iter()
        .find_map(|parent| p.strip_prefix(parent).ok())
        .and_then(|r| r.components().next())
        .and_then(|c| c.as_os_str().to_str());
    let tag = first.and_then(|n| savgs_shell::run::shm_domain_tag(n).or_else(|| savgs_shell::run::root_domain_tag(n))).map(str::to_string);
    tag.is_some_and(|t| savgs_shell::launch::domain_in_use(&t).unwrap_or(false))
}

/// Asserts that nothing of a run outlived it: no savgs process and no new
/// iceoryx2 entry relative to `before`, other than those of a run domain
/// still in use (by another savgs on this machine).
pub fn assert_clean(before: &BTreeSet<String>, what: &str) {
    // Children exit right after the orchestrator; give them a moment.
    let t0 = Instant::now();
    loop {
        let procs = savgs_processes();
        let after = iox_entries();
        // A domain with a live node belongs to a run still going: another
        // savgs on this machine (not one of this test's processes, which
        // are all gone once `procs` is empty).
        let new: Vec<&String> = after.difference(before).filter(|e| !in_live_domain(e)).collect();
        if procs.is_empty() && new.is_empty() {
            return;
        }
        if t0.elapsed() > Duration::from_secs(5) {
            panic!("{what}: left behind processes {procs:?} and iceoryx2 entries {new:?}");
        }
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// `savgs ARGS`, guarded, from the workspace root.
pub fn savgs(args: &[&str]) -> Command {
    let mut c = Command::new(bin("savgs"));
    c.args(args).current_dir(workspace());
    c
}

/// A text file's contents, empty if it cannot be read (a process's stderr
/// that may not exist yet).
pub fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_default()
}

/// The plant's stream of the log holds every step 0..=steps.
pub fn assert_every_plant_sample(log: &Path, steps: u64) {
    let m = savgs_logger::Manifest::read(log).unwrap();
    let plant = m.streams.iter().find(|s| s.name == "plant").expect("a plant stream");
    assert_eq!((plant.recorded, plant.expected, plant.missing), (steps + 1, steps + 1, 0), "plant samples recorded, expected, missing");
}

/// Longest a `savgs fault` command of a test may take.
pub const FAULT_LIMIT: Duration = Duration::from_secs(1800);

/// `savgs fault --quiet --out dir/name ARGS`, which must succeed: its
/// fault.json and the case's log.
pub fn savgs_fault(dir: &TempDir, name: &str, args: &[&str]) -> (serde_json::Value, PathBuf) {
    let out = dir.path().join(name);
    let mut a = vec!["fault", "--quiet", "--out", out.to_str().unwrap()];
    a.extend_from_slice(args);
    let what = format!("savgs fault {a:?}");
    let mut child = Guarded::spawn(savgs(&a), &what);
    let status = child.wait(FAULT_LIMIT);
    assert!(status.success(), "{what}: exit status {status}");
    let j = read_json(&out.join("fault.json"));
    let case = j["suspension"].as_str().unwrap().to_string();
    (j, out.join(case).join("log"))
}

pub fn read_json(p: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// Waits until the run of `child` is stepping: its log in `log_dir` holds a
/// closed plant segment. Panics if the run ends first or takes over 2 min.
pub fn wait_until_stepping(child: &mut Guarded, log_dir: &Path) {
    let plant = log_dir.join("plant");
    let t0 = Instant::now();
    let has_segment =
        || std::fs::read_dir(&plant).map(|rd| rd.flatten().any(|e| e.path().extension().is_some_and(|x| x == "parquet"))).unwrap_or(false);
    while !has_segment() {
        assert!(t0.elapsed() < Duration::from_secs(120), "{}: the run never wrote a segment", child.what);
        assert!(child.child.try_wait().unwrap().is_none(), "{}: the run ended before it was stepping", child.what);
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// The children of `parent` whose command line contains every one of `words`.
pub fn children_matching(parent: i32, words: &[&str]) -> Vec<i32> {
    let mut v = Vec::new();
    for e in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(pid) = e.file_name().to_string_lossy().parse::<i32>() else { continue };
        let Ok(stat) = std::fs::read_to_string(format!("/proc/{pid}/stat")) else { continue };
        // Fields after the parenthesised command: state, ppid, ...
        let Some(rest) = stat.rsplit(')').next() else { continue };
        let ppid: i32 = rest.split_whitespace().nth(1).and_then(|s| s.parse().ok()).unwrap_or(0);
        if ppid != parent {
            continue;
        }
        let cmd = std::fs::read(format!("/proc/{pid}/cmdline")).unwrap_or_default();
        let cmd = String::from_utf8_lossy(&cmd).replace('\0', " ");
        if words.iter().all(|w| cmd.contains(w)) {
            v.push(pid);
        }
    }
    v
}

/// Starts `savgs run` with `args` and `--quiet --out dir`, waits until
/// `case` is stepping, and sends `sig` to the one child of the run whose
/// command line holds every one of `words` (a drive, the supervisor).
/// Guarded's drop kills the run's whole process group, so a stopped child
/// never outlives a failed test.
pub fn run_and_signal(dir: &TempDir, args: &[&str], case: &str, words: &[&str], sig: i32) -> Guarded {
    let mut a = args.to_vec();
    a.extend(["--quiet", "--out", dir.path().to_str().unwrap()]);
    let mut child = Guarded::spawn(savgs(&a), "savgs run");
    wait_until_stepping(&mut child, &dir.path().join(case).join("log"));
    let found = children_matching(child.pid(), words);
    assert_eq!(found.len(), 1, "{words:?} in this run: {found:?}");
    // SAFETY: kill(2) on a child of our child.
    unsafe {
        libc::kill(found[0], sig);
    }
    child
}

/// The steps 0..=last that `stream` of `log` does not hold, and those its
/// manifest lists in gaps. `exact`: the two must be the same set. Else
/// (a real-time drive or supervisor stream, whose process may skip a plant
/// sample it fell behind on: a sample never made, not one lost) every
/// listed step must be missing, and the stream may miss more. Returns the
/// steps missing.
pub fn assert_gaps_exact(log: &Path, stream: &str, last: u64, exact: bool, what: &str) -> u64 {
    let t = savgs_logger::read_stream(log, stream).unwrap();
    let held: std::collections::BTreeSet<u64> = t.steps().iter().copied().collect();
    let missing: std::collections::BTreeSet<u64> = (0..=last).filter(|k| !held.contains(k)).collect();
    let m = savgs_logger::Manifest::read(log).unwrap();
    let listed: std::collections::BTreeSet<u64> = m.stream(stream).unwrap().gaps.iter().flat_map(|g| g.start..=g.end).collect();
    if exact {
        assert_eq!(missing, listed, "{what}: stream {stream}: the steps missing and the manifest's gaps differ");
    } else {
        let listed_held: Vec<&u64> = listed.difference(&missing).collect();
        assert!(listed_held.is_empty(), "{what}: stream {stream}: steps listed in gaps but recorded: {listed_held:?}");
        let unlisted = missing.difference(&listed).count();
        if unlisted > 0 {
            println!("{what}: stream {stream}: {unlisted} steps missing outside the gaps (samples its process never made)");
        }
    }
    missing.len() as u64
}

/// One Markdown table: its header cells and its rows' cells, as written
/// (escaped pipes kept as `\|`).
#[derive(Debug, Clone, PartialEq)]
pub struct MdTable {
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

/// The cells of one table line: split at every `|` that is not escaped.
fn md_cells(line: &str) -> Vec<String> {
    let mut cells = Vec::new();
    let mut cell = String::new();
    let mut prev = '\0';
    for ch in line.trim().chars() {
        if ch == '|' && prev != '\\' {
            cells.push(cell.trim().to_string());
            cell.clear();
        } else {
            cell.push(ch);
        }
        prev = ch;
    }
    cells.push(cell.trim().to_string());
    // The line's leading and trailing pipes leave an empty first and last.
    if cells.first().is_some_and(|c| c.is_empty()) {
        cells.remove(0);
    }
    if cells.last().is_some_and(|c| c.is_empty()) {
        cells.pop();
    }
    cells
}

/// Every Markdown table in `md` (a run of lines starting with `|`, the
/// second a `|---|` separator), or an error naming the first line whose
/// cell count differs from its header's.
pub fn md_tables(md: &str) -> Result<Vec<MdTable>, String> {
    let lines: Vec<&str> = md.lines().collect();
    let mut tables = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        if !lines[i].trim_start().starts_with('|') {
            i += 1;
            continue;
        }
        let start = i;
        while i < lines.len() && lines[i].trim_start().starts_with('|') {
            i += 1;
        }
        let block = &lines[start..i];
        let header = md_cells(block[0]);
        let Some(sep) = block.get(1) else { return Err(format!("line {}: a table with no separator line: {}", start + 1, block[0])) };
        let sep_cells = md_cells(sep);
        if !sep_cells.iter().all(|c| !c.is_empty() && c.chars().all(|ch| ch == '-' || ch == ':')) {
            return Err(format!("line {}: the table's second line is not a separator: {sep}", start + 2));
        }
        let mut rows = Vec::new();
        for (k, line) in block.iter().enumerate().skip(1) {
            let cells = md_cells(line);
            if cells.len() != header.len() {
                return Err(format!("line {}: {} cells under a header of {}: {line}", start + k + 1, cells.len(), header.len()));
            }
            if k > 1 {
                rows.push(cells);
            }
        }
        tables.push(MdTable { header, rows });
    }
    Ok(tables)
}

/// Every table of `md` (what `what` wrote) is well formed, and there is at
/// least one; returns them.
pub fn assert_md_tables(md: &str, what: &str) -> Vec<MdTable> {
    let tables = md_tables(md).unwrap_or_else(|e| panic!("{what}: {e}\n{md}"));
    assert!(!tables.is_empty(), "{what}: no table\n{md}");
    tables
}

/// The passive car's power cells (rows `power ...` and `regen ...` in a
/// column headed `passive`) in `tables`: each is `-`. Returns how many.
pub fn passive_power_cells(tables: &[MdTable]) -> Result<usize, String> {
    let mut n = 0;
    for t in tables {
        let Some(col) = t.header.iter().position(|h| h == "passive") else { continue };
        for r in &t.rows {
            if r[0].starts_with("power") || r[0].starts_with("regen") {
                if r[col] != "-" {
                    return Err(format!("passive {}: `{}`, expected `-`", r[0], r[col]));
                }
                n += 1;
            }
        }
    }
    Ok(n)
}
