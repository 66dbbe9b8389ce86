//! The SAVGS logger: records every sample stream of a run to Parquet, with
//! exact accounting of what was expected, what was recorded and what is
//! missing.
//!
//! This library holds no IPC and reads no clock: it takes samples (anything
//! that implements [`savgs_ipc_types::Columns`]) and writes files. The
//! `savgs-logger` process (savgs-shell's `src/bin/savgs-logger.rs`) feeds it
//! from iceoryx2; the orchestrator's in-process runner feeds it directly.
//!
//! # Files
//! ```text
//! <dir>/manifest.json                              accounting of every stream
//! <dir>/<stream>/<stream>-00000.parquet            closed segments (complete footer)
//! <dir>/.partial/<stream>-00001.parquet.partial    the open segment
//! ```
//! A segment holds at most `log_segment_rows` rows. The open segment is
//! written under the `.partial` name and renamed into the stream's directory
//! when its footer is complete and synced, so a logger killed mid-run leaves
//! only readable `.parquet` files there: `pandas.read_parquet("<dir>/plant")`,
//! `polars.read_parquet("<dir>/plant")` or `"<dir>/plant/*.parquet"` read a
//! stream as it is, finished or not. (The open segment stays out of the
//! stream's directory because a dataset reader fails on any other file in
//! it; polars even on a hidden one.) Each
//! closed segment carries its own accounting (first and last step, rows,
//! the gaps that end in it) in its footer's key-value metadata, so a restarted
//! logger rebuilds its state from the segments alone and records the span it
//! lost as a gap.
//!
//! # Tests
//! `cargo test --release -p savgs-logger`: unit tests next to the code;
//! `tests/logger/` (one module per scenario: round trip, gaps, kill and
//! restart, compare, errors, python). savgs-shell's `tests/logger_process.rs`
//! runs the `savgs-logger` binary against a test publisher on real iceoryx2
//! services (`cargo test --release -p savgs-shell --test logger_process`).
//! The python test reads the segments with pyarrow, pandas and polars
//! (`pip install pyarrow pandas polars`); it prints `SKIPPED` and its reason
//! when python3 or pyarrow is missing. `cargo bench -p savgs-logger` prints
//! the write rate; `cargo run --release -p savgs-logger --example compare --
//! LOG_A LOG_B` compares two logs from the command line.
//!
//! # Modules
//! - [`writer`]: [`Log`] (all streams of a run, the manifest) and
//!   [`StreamWriter`] (one stream, its segments and accounting).
//! - [`accounting`]: steps expected, recorded, and the gaps.
//! - [`manifest`][]: `manifest.json`.
//! - [`reader`]: [`read_stream`] into a [`Table`].
//! - [`compare`]: [`compare_logs`], bit for bit.

pub mod accounting;
pub mod compare;
pub mod manifest;
pub mod reader;
mod schema;
mod segment;
pub mod writer;

pub use accounting::Gap;
pub use compare::{compare_logs, Difference};
pub use manifest::{Manifest, ManifestError, SegmentInfo, StreamManifest};
pub use reader::{list_streams, read_columns, read_stream, ColumnData, ReadError, Table, TableColumn};
pub use writer::{Appended, Log, LogConfig, StreamId, StreamWriter, WriteError};

/// The name of the column that holds a sample's step index (from the
/// sample's header). Every stream must have it, as an unsigned integer.
pub const STEP_COLUMN: &str = "step";

/// Stream names, in the order the manifest lists them.
pub const STREAM_PLANT: &str = "plant";
pub const STREAM_DRIVES: [&str; 4] = ["drive-FL", "drive-FR", "drive-RL", "drive-RR"];
pub const STREAM_SUPERVISOR: &str = "supervisor";

/// Name of the Arrow field metadata key that marks a column as part of
/// bit-for-bit comparisons ("true") or not ("false").
pub const DETERMINISTIC_KEY: &str = "savgs.deterministic";
