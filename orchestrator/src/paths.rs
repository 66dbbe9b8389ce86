//! Where things are: the shipped config, run directories and run ids.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{SystemTime, UNIX_EPOCH};

#[derive(Debug, thiserror::Error)]
pub enum PathError {
    #[error("cannot find the shipped `{what}` (looked in {looked}); run from the savgs checkout or pass {flag}")]
    NotFound { what: String, looked: String, flag: &'static str },
    #[error("--maneuver {arg}: no such shipped manoeuvre ({known}) and no such file")]
    UnknownManeuver { arg: String, known: String },
    #[error(
        "--out {}: the directory already holds {entries}; give a new or empty directory (an earlier run's results are never overwritten)",
        path.display()
    )]
    OutNotEmpty { path: PathBuf, entries: String },
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

/// The checkout's root: the current directory if it holds `config/`, else
/// the ancestor of the running executable that does (target/release/savgs).
pub fn workspace_root() -> Option<PathBuf> {
    let has_config = |p: &Path| p.join(savgs_config::DEFAULT_PRESET_DIR).is_dir();
    if let Ok(cwd) = std::env::current_dir() {
        if has_config(&cwd) {
            return Some(cwd);
        }
    }
    let exe = std::env::current_exe().ok()?;
    exe.ancestors().skip(1).find(|p| has_config(p)).map(Path::to_path_buf)
}

/// The preset directory: `--preset` as given, or the shipped default.
pub fn preset_dir(arg: Option<&Path>) -> Result<PathBuf, PathError> {
    if let Some(p) = arg {
        return Ok(p.to_path_buf());
    }
    let root = workspace_root().ok_or_else(|| PathError::NotFound {
        what: savgs_config::DEFAULT_PRESET_DIR.into(),
        looked: "the current directory and the executable's ancestors".into(),
        flag: "--preset DIR",
    })?;
    Ok(root.join(savgs_config::DEFAULT_PRESET_DIR))
}

/// `--maneuver m1|m2|PATH`: a shipped manoeuvre by name, or a file.
pub fn maneuver_file(arg: &str) -> Result<PathBuf, PathError> {
    let as_path = PathBuf::from(arg);
    if arg.ends_with(".toml") || arg.contains('/') {
        return Ok(as_path);
    }
    if let Some(root) = workspace_root() {
        let dir = root.join(savgs_config::MANEUVER_DIR);
        let shipped = dir.join(format!("{arg}.toml"));
        if shipped.is_file() {
            return Ok(shipped);
        }
        let known: Vec<String> = std::fs::read_dir(&dir)
            .map(|rd| {
                let mut v: Vec<String> =
                    rd.filter_map(|e| e.ok()).filter_map(|e| e.path().file_stem().map(|s| s.to_string_lossy().into_owned())).collect();
                v.sort();
                v
            })
            .unwrap_or_default();
        return Err(PathError::UnknownManeuver { arg: arg.into(), known: known.join(", ") });
    }
    Ok(as_path)
}

/// UTC date and time as `YYYYMMDD-HHMMSS`.
pub fn utc_stamp() -> String {
    let secs = SystemTime::now().duration_since(UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0) as libc::time_t;
    // SAFETY: gmtime_r writes into the zeroed tm we own; secs is a valid time_t.
    let tm = unsafe {
        let mut tm: libc::tm = std::mem::zeroed();
        libc::gmtime_r(&secs, &mut tm);
        tm
    };
    format!("{:04}{:02}{:02}-{:02}{:02}{:02}", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec)
}

/// A run id unique on this machine: time, process id and a counter, so runs
/// started at the same second by different processes never share services.
pub fn new_run_id(tag: &str) -> String {
    static COUNTER: AtomicU32 = AtomicU32::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let tag: String = tag.chars().filter(|c| c.is_ascii_alphanumeric() || *c == '-').take(16).collect();
    format!("{}-{}-{}-{}", utc_stamp(), std::process::id(), n, tag)
}

/// Creates the run directory: `--out` as given, or `runs/<UTC stamp>/` (with
/// a suffix if that exists already). An `--out` that exists must be empty:
/// a run never writes over an earlier run's log, config snapshot or report.
pub fn create_run_dir(out: Option<&Path>) -> Result<PathBuf, PathError> {
    let dir = match out {
        Some(p) => {
            if p.exists() {
                let rd = std::fs::read_dir(p).map_err(|source| PathError::Io { path: p.to_path_buf(), source })?;
                let mut names: Vec<String> = rd.filter_map(|e| e.ok()).map(|e| e.file_name().to_string_lossy().into_owned()).collect();
                if !names.is_empty() {
                    names.sort();
                    let n = names.len();
                    let shown: Vec<&str> = names.iter().take(4).map(String::as_str).collect();
                    let entries = if n > 4 { format!("{n} entries ({}, ...)", shown.join(", ")) } else { shown.join(", ") };
                    return Err(PathError::OutNotEmpty { path: p.to_path_buf(), entries });
                }
            }
            p.to_path_buf()
        }
        None => {
            let base = workspace_root().unwrap_or_else(|| PathBuf::from(".")).join("runs");
            let stamp = utc_stamp();
            let mut dir = base.join(&stamp);
            let mut i = 1;
            while dir.exists() {
                dir = base.join(format!("{stamp}-{i}"));
                i += 1;
            }
            dir
        }
    };
    std::fs::create_dir_all(&dir).map_err(|source| PathError::Io { path: dir.clone(), source })?;
    Ok(dir)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_out_directory_that_holds_files_is_refused() {
        let dir = std::env::temp_dir().join(format!("savgs-paths-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        // New, and existing but empty: both taken.
        assert_eq!(create_run_dir(Some(&dir)).unwrap(), dir);
        assert_eq!(create_run_dir(Some(&dir)).unwrap(), dir);
        std::fs::write(dir.join("report.md"), "an earlier run").unwrap();
        let err = create_run_dir(Some(&dir)).unwrap_err().to_string();
        assert!(err.starts_with(&format!("--out {}", dir.display())) && err.contains("report.md"), "{err}");
        assert_eq!(std::fs::read_to_string(dir.join("report.md")).unwrap(), "an earlier run");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn run_ids_are_unique_and_valid() {
        let a = new_run_id("m1 passive!");
        let b = new_run_id("m1 passive!");
        assert_ne!(a, b);
        assert!(a.chars().all(|c| c.is_ascii_alphanumeric() || c == '-'), "{a}");
    }

    #[test]
    fn utc_stamp_has_the_documented_shape() {
        let s = utc_stamp();
        assert_eq!(s.len(), 15);
        assert_eq!(&s[8..9], "-");
        assert!(s.starts_with("20"));
    }

    #[test]
    fn shipped_maneuvers_resolve_and_unknown_ones_are_named() {
        let m1 = maneuver_file("m1").unwrap();
        assert!(m1.ends_with("config/maneuvers/m1.toml"));
        let err = maneuver_file("m9").unwrap_err().to_string();
        assert!(err.contains("m9") && err.contains("m1") && err.contains("m2"), "{err}");
    }
}
