//! Sample types exchanged by the SAVGS processes over iceoryx2.
//!
//! Every type is `#[repr(C)]`, `Copy`, fixed size, without pointers,
//! `ZeroCopySend`, with a stable `#[type_name("savgs::...")]` so that every
//! crate that links this one connects to the same services. Every sample
//! starts with a [`Header`].
//!
//! Every sample also implements [`Columns`]: a flat, named list of its
//! values, which the logger writes as Parquet columns and the tests compare
//! bit for bit.

use iceoryx2::prelude::ZeroCopySend;

/// Bumped whenever the layout or meaning of any sample changes.
pub const PROTOCOL_VERSION: u32 = 1;

/// Who sent a sample.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("savgs::Header")]
pub struct Header {
    /// [`PROTOCOL_VERSION`] of the sender.
    pub protocol_version: u32,
    /// [`SenderId`] as u32.
    pub sender: u32,
    /// Starts at 1 and grows by one each time the orchestrator restarts the
    /// sending process; a sample from an old incarnation is ignored.
    pub incarnation: u32,
    pub _pad: u32,
    /// Actuator-period index the sample belongs to.
    pub step: u64,
    /// Simulated time of `step` [s].
    pub sim_time_s: f64,
    /// Wall-clock send time [ns since the Unix epoch]. Not a simulated value:
    /// it differs between runs and is left out of bit-for-bit comparisons.
    pub send_time_ns: u64,
}

/// The actor that sent a sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum SenderId {
    Plant = 1,
    DriveFL = 10,
    DriveFR = 11,
    DriveRL = 12,
    DriveRR = 13,
    Supervisor = 20,
    Logger = 30,
    Orchestrator = 40,
}

/// One value of a flattened sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    F64(f64),
    U64(u64),
    U32(u32),
    Bool(bool),
}

/// The Parquet/Arrow type of a column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColumnType {
    F64,
    U64,
    U32,
    Bool,
}

/// A column of a flattened sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Column {
    /// snake_case name with its unit where not obvious (`pitch_rad`).
    pub name: &'static str,
    pub ty: ColumnType,
    /// False for wall-clock columns (`send_time_ns`): they differ between
    /// runs of the same simulation and are left out of bit-for-bit checks.
    pub deterministic: bool,
}

/// A sample as a flat row of named columns.
pub trait Columns {
    /// The column list; the same for every sample of the type.
    fn columns() -> &'static [Column];
    /// The values, in the order of [`Columns::columns`]. `out` is cleared first.
    fn values(&self, out: &mut Vec<Value>);
}
