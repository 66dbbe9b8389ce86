//! The SAVGS processes: the plumbing shared by the actor processes and the
//! orchestrator, and the process binaries.
//!
//! - [`run`]: run ids and the names of a run's services (`savgs/<run-id>/...`).
//! - [`bus`]: the iceoryx2 node and services with the run's quality of service.
//! - [`protocol`]: what decides simulated values in the exchange (links,
//!   reference delay, sample finishing) and the actor interfaces, with the
//!   benchmark-only null models.
//! - [`actors`]: the plant, drive and supervisor loops (lock-step, real-time).
//! - [`control`]: readiness, status and commands; [`control::RunControl`] is
//!   the orchestrator's side.
//! - [`launch`]: spawning the process binaries, and [`launch::cleanup_run`].
//! - [`process`]: command lines, setup, stop flag, exit codes.
//! - [`rt`]: clock_nanosleep pacing and CPU pinning.
//! - [`convert`]: the actor libraries' port structs to and from samples,
//!   used by the process binaries and the orchestrator's in-process runner.
//!
//! The process binaries (`src/bin/`: savgs-plant, savgs-drive,
//! savgs-supervisor, savgs-logger) wrap the pure libraries of
//! processes/{plant,drive,supervisor,logger}, which depend on no IPC crate:
//! this crate depends on them, never the other way round.

//! # The orchestrator's side
//!
//! ```no_run
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! use savgs_ipc_types::SenderId;
//! use savgs_shell::{cleanup_run, Launcher, RunControl, RunId};
//! use std::time::Duration;
//! let run = RunId::new("example-1")?;
//! let mut control = RunControl::open(&run)?; // before spawning: no status is missed
//! let launcher = Launcher::new()?; // binaries next to the current executable
//! let args = ["--run-id", "example-1", "--maneuver", "config/maneuvers/m1.toml", "--case", "passive"];
//! let mut plant = launcher.spawn("savgs-plant", &args)?; // killed on drop
//! control.wait_ready(&[SenderId::Plant], Duration::from_secs(20))?;
//! control.start()?;
//! // Auto-stop: once the plant (and the logger, drives, supervisor that
//! // reported) are finished, `wait`/`poll` send Stop and the processes exit.
//! while plant.try_wait()?.is_none() {
//!     control.wait(Duration::from_millis(100))?;
//! }
//! drop(control);
//! cleanup_run(&run)?; // nothing of the run is left in /dev/shm or /tmp/iceoryx2
//! # Ok(())
//! # }
//! ```

pub mod actors;
pub mod bus;
pub mod control;
pub mod convert;
pub mod launch;
pub mod process;
pub mod protocol;
pub mod rt;
pub mod run;

pub use actors::{DriveLoop, Outcome, PlantLoop, SupervisorLoop};
pub use bus::{Bus, IpcError};
pub use control::{RunControl, RunControlError};
pub use launch::{cleanup_run, cleanup_stale_domains, ChildProcess, Launcher, StaleDomain};
pub use process::{CommonArgs, DriveArgs, PlantArgs, ProcessError, Setup, SupervisorArgs};
pub use protocol::{initial_links, ReferenceLine};
pub use run::RunId;
