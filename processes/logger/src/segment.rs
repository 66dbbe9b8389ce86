//! One Parquet segment file: written as `<log>/.partial/<name>.parquet.partial`,
//! renamed to `<log>/<stream>/<name>.parquet` once its footer is complete and
//! on disk. The open segment lives outside the stream's directory because
//! pyarrow, pandas and polars read a directory as a dataset: any other file
//! in it (even a hidden one, for polars) makes the read fail. Its footer's
//! key-value metadata carries the segment's own accounting, so that a
//! restarted logger can rebuild its state from the closed segments alone.

use std::fs::{self, File};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow::datatypes::Schema;
use arrow::record_batch::RecordBatch;
use parquet::arrow::{parquet_to_arrow_schema, ArrowWriter};
use parquet::basic::Compression;
use parquet::file::metadata::{KeyValue, ParquetMetaDataReader};
use parquet::file::properties::{EnabledStatistics, WriterProperties};
use parquet::schema::types::ColumnPath;
use savgs_ipc_types::{Column, Value};
use serde_json::Value as Json;

use crate::accounting::Gap;
use crate::manifest::{gaps_from_json, gaps_to_json, Field, SegmentInfo};
use crate::schema::{self, Buffer};
use crate::writer::WriteError;

const KEY_STREAM: &str = "savgs.stream";
const KEY_RUN_ID: &str = "savgs.run_id";
const KEY_INDEX: &str = "savgs.segment";
const KEY_ROWS: &str = "savgs.rows";
const KEY_FIRST: &str = "savgs.first_step";
const KEY_LAST: &str = "savgs.last_step";
const KEY_INCARNATION: &str = "savgs.incarnation";
const KEY_GAPS: &str = "savgs.gaps";

/// Rows handed to the Parquet encoder at once; bounds the memory of the
/// row buffers independently of the segment size.
const BATCH_ROWS: usize = 1024;
/// Largest row group; a segment of up to this many rows is one row group.
const MAX_ROW_GROUP_ROWS: usize = 64 * 1024;

pub(crate) const PARTIAL_SUFFIX: &str = ".parquet.partial";
/// The log directory's subdirectory of open (and abandoned) segments.
pub(crate) const PARTIAL_DIR: &str = ".partial";

pub(crate) fn file_name(stream: &str, index: u32) -> String {
    format!("{stream}-{index:05}.parquet")
}

/// What a file in a stream's directory is.
pub(crate) enum Kind {
    Closed(u32),
    Partial(u32),
}

pub(crate) fn parse_name(stream: &str, name: &str) -> Option<Kind> {
    let rest = name.strip_prefix(stream)?.strip_prefix('-')?;
    let (digits, partial) = if let Some(d) = rest.strip_suffix(PARTIAL_SUFFIX) { (d, true) } else { (rest.strip_suffix(".parquet")?, false) };
    if digits.len() < 5 || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    let index = digits.parse().ok()?;
    Some(if partial { Kind::Partial(index) } else { Kind::Closed(index) })
}

/// The closed and the open or abandoned segments of one stream, in index order.
pub(crate) struct Listing {
    pub(crate) closed: Vec<(u32, PathBuf)>,
    pub(crate) partial: Vec<(u32, PathBuf)>,
}

fn scan(dir: &Path, stream: &str, closed: &mut Vec<(u32, PathBuf)>, partial: &mut Vec<(u32, PathBuf)>) -> std::io::Result<()> {
    if !dir.is_dir() {
        return Ok(());
    }
    for entry in fs::read_dir(dir)? {
        let entry = entry?;
        match entry.file_name().to_str().and_then(|n| parse_name(stream, n)) {
            Some(Kind::Closed(i)) => closed.push((i, entry.path())),
            Some(Kind::Partial(i)) => partial.push((i, entry.path())),
            None => {}
        }
    }
    Ok(())
}

/// The segments of `stream` in the log directory `log_dir`.
pub(crate) fn list(log_dir: &Path, stream: &str) -> std::io::Result<Listing> {
    let mut closed = Vec::new();
    let mut partial = Vec::new();
    let mut ignored = Vec::new();
    scan(&log_dir.join(stream), stream, &mut closed, &mut ignored)?;
    scan(&log_dir.join(PARTIAL_DIR), stream, &mut ignored, &mut partial)?;
    closed.sort();
    partial.sort();
    Ok(Listing { closed, partial })
}

/// The name of a file relative to the log directory (`plant/plant-00000.parquet`).
pub(crate) fn relative(log_dir: &Path, path: &Path) -> String {
    path.strip_prefix(log_dir).unwrap_or(path).to_string_lossy().into_owned()
}

/// A closed segment's footer: its accounting and its Arrow schema.
pub(crate) struct Footer {
    pub(crate) info: SegmentInfo,
    pub(crate) schema: Schema,
    pub(crate) run_id: String,
}

fn parquet_err(path: &Path) -> impl Fn(parquet::errors::ParquetError) -> WriteError + '_ {
    move |source| WriteError::Parquet { path: path.to_path_buf(), source }
}

/// Reads the footer of the closed segment `path` (`rel` is its name
/// relative to the log directory) without reading its data.
pub(crate) fn read_footer(path: &Path, rel: String) -> Result<Footer, WriteError> {
    let file = File::open(path).map_err(|source| WriteError::Io { path: path.to_path_buf(), source })?;
    let meta = ParquetMetaDataReader::new().parse_and_finish(&file).map_err(parquet_err(path))?;
    let fm = meta.file_metadata();
    let kv = fm.key_value_metadata();
    let schema = parquet_to_arrow_schema(fm.schema_descr(), kv).map_err(parquet_err(path))?;
    let get = |key: &str| -> Result<&str, WriteError> {
        kv.and_then(|kv| kv.iter().find(|e| e.key == key))
            .and_then(|e| e.value.as_deref())
            .ok_or_else(|| WriteError::Footer { path: path.to_path_buf(), problem: format!("no `{key}`") })
    };
    let num = |key: &str| -> Result<u64, WriteError> {
        get(key)?.parse().map_err(|_| WriteError::Footer { path: path.to_path_buf(), problem: format!("`{key}` is not a number") })
    };
    let gaps_json: Json =
        serde_json::from_str(get(KEY_GAPS)?).map_err(|e| WriteError::Footer { path: path.to_path_buf(), problem: format!("`{KEY_GAPS}`: {e}") })?;
    let gaps = gaps_from_json(&Field::new(path, KEY_GAPS), &gaps_json)
        .map_err(|e| WriteError::Footer { path: path.to_path_buf(), problem: e.to_string() })?;
    let rows = num(KEY_ROWS)?;
    if rows != fm.num_rows() as u64 {
        return Err(WriteError::Footer {
            path: path.to_path_buf(),
            problem: format!("`{KEY_ROWS}` = {rows} but the file holds {} rows", fm.num_rows()),
        });
    }
    let small = |key: &str| -> Result<u32, WriteError> {
        u32::try_from(num(key)?).map_err(|_| WriteError::Footer { path: path.to_path_buf(), problem: format!("`{key}` out of range") })
    };
    let info = SegmentInfo {
        file: rel,
        index: small(KEY_INDEX)?,
        rows,
        first_step: num(KEY_FIRST)?,
        last_step: num(KEY_LAST)?,
        incarnation: small(KEY_INCARNATION)?,
        gaps,
    };
    Ok(Footer { info, schema, run_id: get(KEY_RUN_ID)?.to_string() })
}

/// The segment being written.
pub(crate) struct OpenSegment {
    pub(crate) index: u32,
    partial: PathBuf,
    /// The open file's name relative to the log directory.
    pub(crate) partial_rel: String,
    path: PathBuf,
    rel: String,
    schema: Arc<Schema>,
    writer: ArrowWriter<File>,
    buffers: Vec<Buffer>,
    buffered: usize,
    pub(crate) rows: u64,
    pub(crate) first_step: u64,
    pub(crate) last_step: u64,
    pub(crate) gaps: Vec<Gap>,
}

impl OpenSegment {
    pub(crate) fn create(log_dir: &Path, stream: &str, index: u32, columns: &[Column], segment_rows: u32) -> Result<OpenSegment, WriteError> {
        let dir = log_dir.join(stream);
        let staging = log_dir.join(PARTIAL_DIR);
        for d in [&dir, &staging] {
            fs::create_dir_all(d).map_err(|source| WriteError::Io { path: d.clone(), source })?;
        }
        let name = file_name(stream, index);
        let path = dir.join(&name);
        let partial = staging.join(format!("{name}.partial"));
        let file = File::create(&partial).map_err(|source| WriteError::Io { path: partial.clone(), source })?;
        let props = WriterProperties::builder()
            .set_compression(Compression::SNAPPY)
            // Simulated signals rarely repeat exactly: dictionaries cost time
            // and fall back to plain encoding anyway.
            .set_dictionary_enabled(false)
            // Min/max statistics of every f64 column cost three quarters of
            // the encoding time (measured with benches/write_rate.rs); the
            // step column keeps them, so readers can still select a step
            // range without decoding the other columns.
            .set_statistics_enabled(EnabledStatistics::None)
            .set_column_statistics_enabled(ColumnPath::from(crate::STEP_COLUMN), EnabledStatistics::Page)
            .set_max_row_group_size((segment_rows as usize).min(MAX_ROW_GROUP_ROWS))
            .build();
        let schema = schema::schema(columns);
        let writer = ArrowWriter::try_new(file, schema.clone(), Some(props)).map_err(parquet_err(&partial))?;
        let cap = (segment_rows as usize).min(BATCH_ROWS);
        Ok(OpenSegment {
            index,
            rel: format!("{stream}/{name}"),
            partial_rel: format!("{PARTIAL_DIR}/{name}.partial"),
            partial,
            path,
            schema,
            writer,
            buffers: columns.iter().map(|c| Buffer::new(c.ty, cap)).collect(),
            buffered: 0,
            rows: 0,
            first_step: 0,
            last_step: 0,
            gaps: Vec::new(),
        })
    }

    /// Appends one row whose types the caller has checked against the columns.
    pub(crate) fn push(&mut self, values: &[Value], step: u64) -> Result<(), WriteError> {
        for (b, v) in self.buffers.iter_mut().zip(values) {
            b.push(*v);
        }
        if self.rows == 0 {
            self.first_step = step;
        }
        self.last_step = step;
        self.rows += 1;
        self.buffered += 1;
        if self.buffered >= BATCH_ROWS {
            self.encode()?;
        }
        Ok(())
    }

    fn encode(&mut self) -> Result<(), WriteError> {
        if self.buffered == 0 {
            return Ok(());
        }
        let arrays = self.buffers.iter_mut().map(Buffer::take_array).collect();
        self.buffered = 0;
        let batch = RecordBatch::try_new(self.schema.clone(), arrays).map_err(|source| WriteError::Arrow { path: self.partial.clone(), source })?;
        self.writer.write(&batch).map_err(parquet_err(&self.partial))
    }

    /// Completes the footer, syncs the file and renames it to its final name.
    pub(crate) fn close(mut self, stream: &str, run_id: &str, incarnation: u32) -> Result<SegmentInfo, WriteError> {
        self.encode()?;
        let kv = [
            (KEY_STREAM, stream.to_string()),
            (KEY_RUN_ID, run_id.to_string()),
            (KEY_INDEX, self.index.to_string()),
            (KEY_ROWS, self.rows.to_string()),
            (KEY_FIRST, self.first_step.to_string()),
            (KEY_LAST, self.last_step.to_string()),
            (KEY_INCARNATION, incarnation.to_string()),
            (KEY_GAPS, gaps_to_json(&self.gaps).to_string()),
        ];
        for (k, v) in kv {
            self.writer.append_key_value_metadata(KeyValue::new(k.to_string(), v));
        }
        self.writer.finish().map_err(parquet_err(&self.partial))?;
        let io = |path: &Path| {
            let path = path.to_path_buf();
            move |source| WriteError::Io { path, source }
        };
        self.writer.inner().sync_all().map_err(io(&self.partial))?;
        fs::rename(&self.partial, &self.path).map_err(io(&self.path))?;
        // The rename is durable only once the directory entry is on disk.
        if let Some(dir) = self.path.parent() {
            File::open(dir).and_then(|d| d.sync_all()).map_err(io(dir))?;
        }
        Ok(SegmentInfo {
            file: self.rel,
            index: self.index,
            rows: self.rows,
            first_step: self.first_step,
            last_step: self.last_step,
            incarnation,
            gaps: self.gaps,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_back_and_other_streams_do_not_match() {
        assert_eq!(file_name("drive-FL", 7), "drive-FL-00007.parquet");
        assert!(matches!(parse_name("drive-FL", "drive-FL-00007.parquet"), Some(Kind::Closed(7))));
        assert!(matches!(parse_name("drive-FL", "drive-FL-00007.parquet.partial"), Some(Kind::Partial(7))));
        assert!(matches!(parse_name("plant", "plant-123456.parquet"), Some(Kind::Closed(123456))));
        // A stream whose name is a prefix of another's never takes its files.
        assert!(parse_name("drive", "drive-FL-00007.parquet").is_none());
        assert!(parse_name("plant", "plant-0001.parquet").is_none());
        assert!(parse_name("plant", "plant-00001.parquet.tmp").is_none());
        assert!(parse_name("plant", "plant-0000x.parquet").is_none());
    }
}
