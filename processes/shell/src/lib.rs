//! Process plumbing shared by the SAVGS actor processes and the orchestrator.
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
//!
//! The conversions between the actor libraries' structs and the samples are
//! in `src/convert/{plant,drive,supervisor}.rs`. They cannot be modules of
//! this crate: the actor crates depend on savgs-shell (for their process
//! entries), so savgs-shell cannot depend on them (cargo rejects the cycle).
//! Each file is compiled where its library is visible, with
//! `#[path = ".../processes/shell/src/convert/plant.rs"] mod convert;`: by the
//! process entries, by the orchestrator's in-process runner, and by this
//! crate's tests, so every one of them runs the same code.

pub mod actors;
pub mod bus;
pub mod control;
pub mod launch;
pub mod process;
pub mod protocol;
pub mod rt;
pub mod run;

pub use actors::{DriveLoop, Outcome, PlantLoop, SupervisorLoop};
pub use bus::{Bus, IpcError};
pub use control::{RunControl, RunControlError};
pub use launch::{cleanup_run, ChildProcess, Launcher};
pub use process::{CommonArgs, DriveArgs, PlantArgs, ProcessError, Setup, SupervisorArgs};
pub use protocol::{initial_links, LinkCmd, ReferenceLine};
pub use run::RunId;
