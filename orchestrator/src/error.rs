//! The orchestrator's errors: each names the file, argument, process or
//! corner concerned.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error(transparent)]
    Config(#[from] savgs_config::ConfigError),
    #[error(transparent)]
    Path(#[from] crate::paths::PathError),
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
    #[error("{arg}: {message}")]
    Argument { arg: &'static str, message: String },
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("case {case}: {message}")]
    Case { case: String, message: String },
    #[error("log {path}: {message}")]
    Log { path: PathBuf, message: String },
    /// An external tool the command needs is missing or failed.
    #[error("{tool}: {message}")]
    Tool { tool: &'static str, message: String },
    /// `savgs remote-host`: the drive's side of a run on another machine.
    #[error("host {host} of run {run}: {message}")]
    Host { host: String, run: String, message: String },
    /// `savgs jitter`: one slice of the interleaved measurement failed
    /// (`part`: the OS baseline or the pipeline); the slices before it
    /// stay in the run directory.
    #[error("slice-{slice} of {slices} slices ({part}): {error}; the slices before it are kept in {run_dir}")]
    Slice { slice: usize, slices: usize, part: &'static str, run_dir: PathBuf, error: Box<Error> },
    #[error("interrupted (Ctrl-C): every process was stopped; the logs written so far are complete and readable in {run_dir}")]
    Interrupted { run_dir: PathBuf },
}

impl Error {
    /// 2 for bad input, 130 for Ctrl-C, 1 for everything else.
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::Config(_) | Error::Path(_) | Error::Argument { .. } => 2,
            Error::Interrupted { .. } => 130,
            Error::Slice { error, .. } => error.exit_code(),
            _ => 1,
        }
    }

    pub fn io(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> Error {
        let path = path.into();
        move |source| Error::Io { path, source }
    }
}
