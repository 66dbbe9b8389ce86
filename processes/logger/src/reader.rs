//! Reading a log back: every closed segment of a stream, concatenated in
//! step order, column by column.

use std::fs::File;
use std::path::{Path, PathBuf};

use arrow::array::{Array, ArrayRef, BooleanArray, Float64Array, UInt32Array, UInt64Array};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::arrow::ProjectionMask;
use savgs_ipc_types::{ColumnType, Value};

use crate::schema::{column_type, type_name};
use crate::segment;
use crate::{DETERMINISTIC_KEY, STEP_COLUMN};

/// The values of one column.
#[derive(Debug, Clone, PartialEq)]
pub enum ColumnData {
    F64(Vec<f64>),
    U64(Vec<u64>),
    U32(Vec<u32>),
    Bool(Vec<bool>),
}

impl ColumnData {
    pub fn len(&self) -> usize {
        match self {
            ColumnData::F64(v) => v.len(),
            ColumnData::U64(v) => v.len(),
            ColumnData::U32(v) => v.len(),
            ColumnData::Bool(v) => v.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn ty(&self) -> ColumnType {
        match self {
            ColumnData::F64(_) => ColumnType::F64,
            ColumnData::U64(_) => ColumnType::U64,
            ColumnData::U32(_) => ColumnType::U32,
            ColumnData::Bool(_) => ColumnType::Bool,
        }
    }

    /// The value of row `i`.
    pub fn get(&self, i: usize) -> Option<Value> {
        match self {
            ColumnData::F64(v) => v.get(i).map(|x| Value::F64(*x)),
            ColumnData::U64(v) => v.get(i).map(|x| Value::U64(*x)),
            ColumnData::U32(v) => v.get(i).map(|x| Value::U32(*x)),
            ColumnData::Bool(v) => v.get(i).map(|x| Value::Bool(*x)),
        }
    }

    fn empty(ty: ColumnType) -> ColumnData {
        match ty {
            ColumnType::F64 => ColumnData::F64(Vec::new()),
            ColumnType::U64 => ColumnData::U64(Vec::new()),
            ColumnType::U32 => ColumnData::U32(Vec::new()),
            ColumnType::Bool => ColumnData::Bool(Vec::new()),
        }
    }

    /// Appends `array`, whose type the caller has matched; false if it holds nulls
    /// or has another type.
    fn extend(&mut self, array: &ArrayRef) -> bool {
        if array.null_count() > 0 {
            return false;
        }
        let any = array.as_any();
        match self {
            ColumnData::F64(v) => any.downcast_ref::<Float64Array>().map(|a| v.extend_from_slice(a.values())).is_some(),
            ColumnData::U64(v) => any.downcast_ref::<UInt64Array>().map(|a| v.extend_from_slice(a.values())).is_some(),
            ColumnData::U32(v) => any.downcast_ref::<UInt32Array>().map(|a| v.extend_from_slice(a.values())).is_some(),
            ColumnData::Bool(v) => any.downcast_ref::<BooleanArray>().map(|a| v.extend(a.values().iter())).is_some(),
        }
    }
}

/// A named column.
#[derive(Debug, Clone, PartialEq)]
pub struct TableColumn {
    pub name: String,
    /// Part of bit-for-bit comparisons (not a wall-clock value).
    pub deterministic: bool,
    pub data: ColumnData,
}

/// One stream, all of its closed segments in step order.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    pub stream: String,
    /// Segment files read, relative to the log directory.
    pub segments: Vec<String>,
    /// In the order of the sample's `Columns::columns()`. Empty when the
    /// stream has no closed segment.
    pub columns: Vec<TableColumn>,
}

impl Table {
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, |c| c.data.len())
    }

    pub fn column(&self, name: &str) -> Option<&TableColumn> {
        self.columns.iter().find(|c| c.name == name)
    }

    pub fn f64(&self, name: &str) -> Option<&[f64]> {
        match &self.column(name)?.data {
            ColumnData::F64(v) => Some(v),
            _ => None,
        }
    }

    pub fn u64(&self, name: &str) -> Option<&[u64]> {
        match &self.column(name)?.data {
            ColumnData::U64(v) => Some(v),
            _ => None,
        }
    }

    pub fn u32(&self, name: &str) -> Option<&[u32]> {
        match &self.column(name)?.data {
            ColumnData::U32(v) => Some(v),
            _ => None,
        }
    }

    pub fn bool(&self, name: &str) -> Option<&[bool]> {
        match &self.column(name)?.data {
            ColumnData::Bool(v) => Some(v),
            _ => None,
        }
    }

    /// The step of every row (empty for a stream without segments).
    pub fn steps(&self) -> &[u64] {
        self.u64(STEP_COLUMN).unwrap_or(&[])
    }
}

/// Why a stream could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// A directory or file could not be read.
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The log directory has no such stream.
    #[error("{dir}: no stream `{stream}`")]
    NoStream { dir: PathBuf, stream: String },
    /// A segment is not a readable Parquet file.
    #[error("{path}: parquet: {source}")]
    Parquet {
        path: PathBuf,
        #[source]
        source: parquet::errors::ParquetError,
    },
    /// A segment's record batches could not be decoded.
    #[error("{path}: arrow: {source}")]
    Arrow {
        path: PathBuf,
        #[source]
        source: arrow::error::ArrowError,
    },
    /// A column has a type the logger never writes.
    #[error("{path}: column `{column}` has type {ty}, not f64, u64, u32 or bool")]
    UnsupportedType { path: PathBuf, column: String, ty: String },
    /// A column holds nulls (the logger never writes any).
    #[error("{path}: column `{column}` holds nulls")]
    Nulls { path: PathBuf, column: String },
    /// A segment's columns differ from those of the stream's first segment.
    #[error("{path}: columns differ from those of {first}")]
    SchemaMismatch { path: PathBuf, first: PathBuf },
    /// A column asked for by name that the stream does not have.
    #[error("{path}: no column `{column}`")]
    NoColumn { path: PathBuf, column: String },
    /// The stream has no u64 `step` column.
    #[error("stream `{stream}`: no u64 `{STEP_COLUMN}` column")]
    NoStepColumn { stream: String },
    /// Steps do not increase from row to row.
    #[error("{path}: step {step} follows step {previous}")]
    StepOrder { path: PathBuf, step: u64, previous: u64 },
}

/// The streams of the log directory `dir` (subdirectories holding at least
/// one closed segment), in name order.
pub fn list_streams(dir: &Path) -> Result<Vec<String>, ReadError> {
    let io = |source| ReadError::Io { path: dir.to_path_buf(), source };
    let mut names = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io)? {
        let entry = entry.map_err(io)?;
        let Some(name) = entry.file_name().to_str().map(str::to_string) else { continue };
        if name.starts_with('.') || !entry.path().is_dir() {
            continue;
        }
        let listing = segment::list(dir, &name).map_err(io)?;
        if !listing.closed.is_empty() {
            names.push(name);
        }
    }
    names.sort();
    Ok(names)
}

/// Reads every closed segment of `stream` in `dir`, in index (= step) order.
/// Open segments (in `<dir>/.partial/`, or one a killed logger left) are
/// not read.
pub fn read_stream(dir: &Path, stream: &str) -> Result<Table, ReadError> {
    read(dir, stream, None)
}

/// [`read_stream`] for the named columns only (and `step`, always), in the
/// stream's column order: Parquet decodes only those, so a figure that
/// needs two of the plant's 150 columns does not pay for the others. A name
/// the stream does not have is [`ReadError::NoColumn`].
pub fn read_columns(dir: &Path, stream: &str, columns: &[&str]) -> Result<Table, ReadError> {
    read(dir, stream, Some(columns))
}

fn read(dir: &Path, stream: &str, only: Option<&[&str]>) -> Result<Table, ReadError> {
    let stream_dir = dir.join(stream);
    if !stream_dir.is_dir() {
        return Err(ReadError::NoStream { dir: dir.to_path_buf(), stream: stream.to_string() });
    }
    let listing = segment::list(dir, stream).map_err(|source| ReadError::Io { path: stream_dir.clone(), source })?;
    let mut table = Table { stream: stream.to_string(), segments: Vec::new(), columns: Vec::new() };
    let mut first_path: Option<PathBuf> = None;
    let mut last_step: Option<u64> = None;
    for (_, path) in &listing.closed {
        let pq = |source| ReadError::Parquet { path: path.clone(), source };
        let file = File::open(path).map_err(|source| ReadError::Io { path: path.clone(), source })?;
        let mut builder = ParquetRecordBatchReaderBuilder::try_new(file).map_err(pq)?;
        let mut schema = builder.schema().clone();
        if let Some(names) = only {
            if let Some(missing) = names.iter().find(|n| !schema.fields().iter().any(|f| f.name() == *n)) {
                return Err(ReadError::NoColumn { path: path.clone(), column: missing.to_string() });
            }
            let wanted = |name: &str| name == STEP_COLUMN || names.contains(&name);
            // The logger writes flat schemas: field i is leaf i.
            let keep: Vec<usize> = schema.fields().iter().enumerate().filter(|(_, f)| wanted(f.name())).map(|(i, _)| i).collect();
            let mask = ProjectionMask::roots(builder.parquet_schema(), keep);
            builder = builder.with_projection(mask);
            // The fields the batches will hold.
            let fields: Vec<_> = schema.fields().iter().filter(|f| wanted(f.name())).cloned().collect();
            schema = std::sync::Arc::new(arrow::datatypes::Schema::new(fields));
        }
        match &first_path {
            None => {
                for f in schema.fields() {
                    let ty = column_type(f.data_type()).ok_or_else(|| ReadError::UnsupportedType {
                        path: path.clone(),
                        column: f.name().clone(),
                        ty: f.data_type().to_string(),
                    })?;
                    let deterministic = f.metadata().get(DETERMINISTIC_KEY).is_none_or(|v| v != "false");
                    table.columns.push(TableColumn { name: f.name().clone(), deterministic, data: ColumnData::empty(ty) });
                }
                first_path = Some(path.clone());
            }
            Some(first) => {
                let same = schema.fields().len() == table.columns.len()
                    && schema
                        .fields()
                        .iter()
                        .zip(&table.columns)
                        .all(|(f, c)| f.name() == &c.name && column_type(f.data_type()) == Some(c.data.ty()));
                if !same {
                    return Err(ReadError::SchemaMismatch { path: path.clone(), first: first.clone() });
                }
            }
        }
        let step_col = table
            .columns
            .iter()
            .position(|c| c.name == STEP_COLUMN && c.data.ty() == ColumnType::U64)
            .ok_or_else(|| ReadError::NoStepColumn { stream: stream.to_string() })?;
        let reader = builder.with_batch_size(8192).build().map_err(pq)?;
        for batch in reader {
            let batch = batch.map_err(|source| ReadError::Arrow { path: path.clone(), source })?;
            if let Some(steps) = batch.column(step_col).as_any().downcast_ref::<UInt64Array>() {
                for &s in steps.values().iter() {
                    if let Some(p) = last_step {
                        if s <= p {
                            return Err(ReadError::StepOrder { path: path.clone(), step: s, previous: p });
                        }
                    }
                    last_step = Some(s);
                }
            }
            for (c, array) in table.columns.iter_mut().zip(batch.columns()) {
                if !c.data.extend(array) {
                    if array.null_count() > 0 {
                        return Err(ReadError::Nulls { path: path.clone(), column: c.name.clone() });
                    }
                    return Err(ReadError::UnsupportedType { path: path.clone(), column: c.name.clone(), ty: array.data_type().to_string() });
                }
            }
        }
        table.segments.push(segment::relative(dir, path));
    }
    Ok(table)
}

pub(crate) fn value_text(v: &Value) -> String {
    match v {
        Value::F64(x) => format!("{x:e} (bits {:#018x})", x.to_bits()),
        Value::U64(x) => format!("{x}"),
        Value::U32(x) => format!("{x}"),
        Value::Bool(x) => format!("{x}"),
    }
}

pub(crate) fn data_type_text(ty: ColumnType) -> &'static str {
    type_name(ty)
}
