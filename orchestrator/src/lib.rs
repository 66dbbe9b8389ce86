//! The `savgs` orchestrator as a library: the command line's building
//! blocks, so that the integration tests drive exactly what a user runs.
//!
//! - [`cli`], [`commands`]: the command line and its subcommands.
//! - [`runner`]: one case in any mode; [`inprocess`] (mode 3, the
//!   reference run) and [`pipeline`] (modes 1 and 2, the processes), with
//!   [`role`] (the processes' roles) and [`supervision`] (the restart and
//!   reset policy, pure).
//! - [`runlog`]: a run's log as time series, with the whole-system energy
//!   audit; [`analysis`]: summary.json from them.
//! - [`plot`]: PNG + SVG figures; [`figures`], [`maps`]: the paper's figures.
//! - [`report`]: report.md against the paper ([`paper`]: its values); [`table`]: the one
//!   formatting of every table.
//! - [`paths`]: the shipped config, run directories, run ids.
//! - [`bench`], [`jitter`]: throughput and timing jitter side by side.
//! - [`remote`], [`remote_host`]: a drive on another host, across the
//!   Zenoh link tunnel.
//! - [`vary`]: a parameter study, one value of the preset at several values.
//! - [`sched`]: `--sched`, the real-time policy and priorities; [`load`]:
//!   `savgs jitter --load`.

pub mod analysis;
pub mod bench;
pub mod cli;
pub mod commands;
pub mod error;
pub mod external;
pub mod fault;
pub mod figures;
pub mod inprocess;
pub mod jitter;
pub mod load;
pub mod maps;
pub mod paper;
pub mod paths;
pub mod pipeline;
pub mod plot;
pub mod remote;
pub mod remote_host;
pub mod report;
pub mod role;
pub mod runlog;
pub mod runner;
pub mod sched;
pub mod soak;
pub mod supervision;
pub mod table;
pub mod vary;
