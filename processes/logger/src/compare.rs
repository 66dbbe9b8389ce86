//! Bit-for-bit comparison of two logs (a lock-step run against the
//! in-process reference run, or two runs of the same case).

use std::fmt;
use std::path::{Path, PathBuf};

use savgs_ipc_types::Value;

use crate::reader::{data_type_text, list_streams, read_stream, value_text, ColumnData, Table};

/// The first way in which two logs differ. Streams are visited in name
/// order; within a stream, the lowest step where a deterministic column
/// differs, and at that step the first such column in column order.
#[derive(Debug, Clone, PartialEq)]
pub enum Difference {
    /// A log or one of its streams could not be read.
    Unreadable { dir: PathBuf, error: String },
    /// A stream has closed segments in one log only.
    MissingStream { stream: String, missing_in: PathBuf },
    /// A deterministic column exists in one log only.
    MissingColumn { stream: String, column: String, missing_in: PathBuf },
    /// A column has different types in the two logs.
    ColumnType { stream: String, column: String, a: &'static str, b: &'static str },
    /// A step is recorded in one log only.
    MissingStep { stream: String, step: u64, missing_in: PathBuf },
    /// The values at a step differ (f64 compared by their bits, so -0.0 and
    /// 0.0 differ and equal NaNs are equal).
    Value { stream: String, column: String, step: u64, a: Value, b: Value },
}

impl fmt::Display for Difference {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Difference::Unreadable { dir, error } => write!(f, "{}: cannot read: {error}", dir.display()),
            Difference::MissingStream { stream, missing_in } => {
                write!(f, "stream `{stream}` is missing in {}", missing_in.display())
            }
            Difference::MissingColumn { stream, column, missing_in } => {
                write!(f, "stream `{stream}`: column `{column}` is missing in {}", missing_in.display())
            }
            Difference::ColumnType { stream, column, a, b } => {
                write!(f, "stream `{stream}`: column `{column}` is {a} in the first log, {b} in the second")
            }
            Difference::MissingStep { stream, step, missing_in } => {
                write!(f, "stream `{stream}`: step {step} is missing in {}", missing_in.display())
            }
            Difference::Value { stream, column, step, a, b } => {
                write!(f, "stream `{stream}`, column `{column}`, step {step}: {} vs {}", value_text(a), value_text(b))
            }
        }
    }
}

impl std::error::Error for Difference {}

fn same_at(a: &ColumnData, i: usize, b: &ColumnData, j: usize) -> bool {
    match (a, b) {
        (ColumnData::F64(a), ColumnData::F64(b)) => a[i].to_bits() == b[j].to_bits(),
        (ColumnData::U64(a), ColumnData::U64(b)) => a[i] == b[j],
        (ColumnData::U32(a), ColumnData::U32(b)) => a[i] == b[j],
        (ColumnData::Bool(a), ColumnData::Bool(b)) => a[i] == b[j],
        _ => false,
    }
}

fn read(dir: &Path, stream: &str) -> Result<Table, Difference> {
    read_stream(dir, stream).map_err(|e| Difference::Unreadable { dir: dir.to_path_buf(), error: e.to_string() })
}

/// Compares every deterministic column of every stream of the logs in
/// `dir_a` and `dir_b`, bit for bit, step by step.
pub fn compare_logs(dir_a: &Path, dir_b: &Path) -> Result<(), Difference> {
    let list = |dir: &Path| list_streams(dir).map_err(|e| Difference::Unreadable { dir: dir.to_path_buf(), error: e.to_string() });
    let streams_a = list(dir_a)?;
    let streams_b = list(dir_b)?;
    let mut all: Vec<&String> = streams_a.iter().chain(&streams_b).collect();
    all.sort();
    all.dedup();
    for stream in all {
        if !streams_b.contains(stream) {
            return Err(Difference::MissingStream { stream: stream.clone(), missing_in: dir_b.to_path_buf() });
        }
        if !streams_a.contains(stream) {
            return Err(Difference::MissingStream { stream: stream.clone(), missing_in: dir_a.to_path_buf() });
        }
        compare_tables(&read(dir_a, stream)?, dir_a, &read(dir_b, stream)?, dir_b)?;
    }
    Ok(())
}

/// Compares two tables of the same stream read from `dir_a` and `dir_b`.
pub fn compare_tables(a: &Table, dir_a: &Path, b: &Table, dir_b: &Path) -> Result<(), Difference> {
    let stream = &a.stream;
    let mut pairs = Vec::new();
    for ca in a.columns.iter().filter(|c| c.deterministic) {
        let Some(cb) = b.column(&ca.name) else {
            return Err(Difference::MissingColumn { stream: stream.clone(), column: ca.name.clone(), missing_in: dir_b.to_path_buf() });
        };
        if ca.data.ty() != cb.data.ty() {
            return Err(Difference::ColumnType {
                stream: stream.clone(),
                column: ca.name.clone(),
                a: data_type_text(ca.data.ty()),
                b: data_type_text(cb.data.ty()),
            });
        }
        pairs.push((ca, cb));
    }
    if let Some(cb) = b.columns.iter().find(|c| c.deterministic && a.column(&c.name).is_none()) {
        return Err(Difference::MissingColumn { stream: stream.clone(), column: cb.name.clone(), missing_in: dir_a.to_path_buf() });
    }
    let (sa, sb) = (a.steps(), b.steps());
    let (mut i, mut j) = (0, 0);
    while i < sa.len() && j < sb.len() {
        if sa[i] < sb[j] {
            return Err(Difference::MissingStep { stream: stream.clone(), step: sa[i], missing_in: dir_b.to_path_buf() });
        }
        if sb[j] < sa[i] {
            return Err(Difference::MissingStep { stream: stream.clone(), step: sb[j], missing_in: dir_a.to_path_buf() });
        }
        for (ca, cb) in &pairs {
            if !same_at(&ca.data, i, &cb.data, j) {
                return Err(Difference::Value {
                    stream: stream.clone(),
                    column: ca.name.clone(),
                    step: sa[i],
                    a: ca.data.get(i).unwrap_or(Value::Bool(false)),
                    b: cb.data.get(j).unwrap_or(Value::Bool(false)),
                });
            }
        }
        i += 1;
        j += 1;
    }
    if let Some(&step) = sa.get(i) {
        return Err(Difference::MissingStep { stream: stream.clone(), step, missing_in: dir_b.to_path_buf() });
    }
    if let Some(&step) = sb.get(j) {
        return Err(Difference::MissingStep { stream: stream.clone(), step, missing_in: dir_a.to_path_buf() });
    }
    Ok(())
}
