//! Writing a log: [`StreamWriter`] for one stream, [`Log`] for all streams of
//! a run and their manifest.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use savgs_ipc_types::{Column, ColumnType, Columns, Value};

use crate::accounting::{self, Gap};
use crate::manifest::{ColumnInfo, Manifest, ManifestError, SegmentInfo, StreamManifest, FILE_NAME};
use crate::schema::{self, type_name, value_type};
use crate::segment::{self, OpenSegment};
use crate::STEP_COLUMN;

/// How a log is written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LogConfig {
    /// The run id, stored in every segment's footer and in the manifest.
    pub run_id: String,
    /// Rows per segment (`log_segment_rows` of the preset's sim.toml).
    pub segment_rows: u32,
    /// Steps of the run as declared by the orchestrator (steps
    /// `0..expected_steps`); `None` when unknown: each stream is then expected
    /// to cover only its first to its last recorded step.
    pub expected_steps: Option<u64>,
    /// This logger's incarnation: 1 for the first start, +1 per restart. It
    /// must be larger than that of every segment already in the directory.
    pub incarnation: u32,
}

/// Why a sample or a segment could not be written.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    /// A file or directory could not be created, written, synced or renamed.
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The Parquet encoder failed, or a closed segment could not be read back.
    #[error("{path}: parquet: {source}")]
    Parquet {
        path: PathBuf,
        #[source]
        source: parquet::errors::ParquetError,
    },
    /// A batch of rows did not match the segment's schema.
    #[error("{path}: arrow: {source}")]
    Arrow {
        path: PathBuf,
        #[source]
        source: arrow::error::ArrowError,
    },
    /// A closed segment's footer lacks the logger's accounting or contradicts it.
    #[error("{path}: segment footer: {problem}")]
    Footer { path: PathBuf, problem: String },
    /// A stream name is used as a directory and file name: only ASCII
    /// letters, digits, `-` and `_` are allowed.
    #[error("stream `{stream}`: invalid name (use ASCII letters, digits, `-`, `_`)")]
    InvalidName { stream: String },
    /// The same stream was added twice to a log.
    #[error("stream `{stream}`: added twice")]
    DuplicateStream { stream: String },
    /// The sample type has no `step` column of type u64.
    #[error("stream `{stream}`: no `{STEP_COLUMN}` column of type u64")]
    NoStepColumn { stream: String },
    /// A row has more or fewer values than the stream has columns.
    #[error("stream `{stream}`: a row of {got} values, the stream has {expected} columns")]
    RowLength { stream: String, expected: usize, got: usize },
    /// A value's type differs from its column's.
    #[error("stream `{stream}`: column `{column}` is {expected}, the value is {got}")]
    ValueType { stream: String, column: &'static str, expected: &'static str, got: &'static str },
    /// A sample of another type than the stream's was appended.
    #[error("stream `{stream}`: the sample's columns differ from the stream's")]
    SampleType { stream: String },
    /// The closed segments already in the directory have other columns than
    /// the stream being resumed.
    #[error("{path}: its columns differ from those of stream `{stream}`")]
    ColumnsChanged { stream: String, path: PathBuf },
    /// The directory holds segments of another run.
    #[error("{path}: written for run `{found}`, this log is run `{run_id}`")]
    OtherRun { path: PathBuf, found: String, run_id: String },
    /// The directory holds segments of this incarnation or a later one.
    #[error("stream `{stream}`: segments of incarnation {found} exist; this logger is incarnation {incarnation}")]
    StaleIncarnation { stream: String, found: u32, incarnation: u32 },
    /// Segments of the directory overlap in steps.
    #[error("{path}: its steps start at {first}, the previous segment ends at {previous_last}")]
    Overlap { path: PathBuf, first: u64, previous_last: u64 },
    /// Another live logger (or [`Log`]) holds the log directory.
    #[error("{path}: the log directory is in use by another logger")]
    Locked { path: PathBuf },
    /// The log has no stream with this id.
    #[error("no stream with id {0}")]
    NoStream(usize),
    /// The manifest could not be written.
    #[error(transparent)]
    Manifest(#[from] ManifestError),
}

/// What [`StreamWriter::append`] did with a sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Appended {
    /// The row is in the open segment.
    Recorded,
    /// The row completed the open segment, which is now closed on disk.
    SegmentClosed,
    /// The sample's step is not after the last recorded one (a duplicate, or
    /// a history replay after a restart): not written, counted in `dropped`.
    Dropped,
}

fn valid_name(name: &str) -> bool {
    !name.is_empty() && name.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'_')
}

fn join_reasons(a: Option<String>, b: Option<String>) -> Option<String> {
    match (a, b) {
        (Some(a), Some(b)) => Some(format!("{a}; {b}")),
        (a, b) => a.or(b),
    }
}

/// One stream of a log: appends samples to segment files, closes a segment
/// every `segment_rows` rows, and keeps the stream's accounting.
///
/// Opening a stream whose directory already holds closed segments resumes
/// it: the accounting is rebuilt from their footers, the next segment gets a
/// new index, and the span between the last persisted step and the next
/// sample is recorded as a gap with the restart as its reason.
///
/// Dropping a writer without [`StreamWriter::finish`] leaves the open
/// segment in `<log>/.partial/` (what a killed process leaves).
pub struct StreamWriter {
    log_dir: PathBuf,
    name: String,
    columns: &'static [Column],
    step_col: usize,
    config: LogConfig,
    closed: Vec<SegmentInfo>,
    abandoned: Vec<String>,
    open: Option<OpenSegment>,
    next_index: u32,
    last_step: Option<u64>,
    dropped: u64,
    pending_reason: Option<String>,
    resume_reason: Option<String>,
    scratch: Vec<Value>,
    /// Another address of a column slice equal to `columns`, once seen.
    accepted: &'static [Column],
}

impl StreamWriter {
    /// Opens stream `name` of the log in `log_dir`, resuming it if segments
    /// exist. `resumed` says that the log directory was written before (by a
    /// previous incarnation), even if this stream holds no segment yet.
    pub fn open(log_dir: &Path, name: &str, columns: &'static [Column], config: &LogConfig, resumed: bool) -> Result<StreamWriter, WriteError> {
        if !valid_name(name) {
            return Err(WriteError::InvalidName { stream: name.to_string() });
        }
        let step_col = columns
            .iter()
            .position(|c| c.name == STEP_COLUMN && c.ty == ColumnType::U64)
            .ok_or_else(|| WriteError::NoStepColumn { stream: name.to_string() })?;
        let listing = segment::list(log_dir, name).map_err(|source| WriteError::Io { path: log_dir.join(name), source })?;
        let wanted = schema::schema(columns);
        let mut closed: Vec<SegmentInfo> = Vec::new();
        for (_, path) in &listing.closed {
            let footer = segment::read_footer(path, segment::relative(log_dir, path))?;
            let same = footer.schema.fields().len() == wanted.fields().len()
                && footer.schema.fields().iter().zip(wanted.fields()).all(|(a, b)| a.name() == b.name() && a.data_type() == b.data_type());
            if !same {
                return Err(WriteError::ColumnsChanged { stream: name.to_string(), path: path.clone() });
            }
            if footer.run_id != config.run_id {
                return Err(WriteError::OtherRun { path: path.clone(), found: footer.run_id, run_id: config.run_id.clone() });
            }
            if footer.info.incarnation >= config.incarnation {
                return Err(WriteError::StaleIncarnation {
                    stream: name.to_string(),
                    found: footer.info.incarnation,
                    incarnation: config.incarnation,
                });
            }
            if let Some(prev) = closed.last() {
                if footer.info.first_step <= prev.last_step {
                    return Err(WriteError::Overlap { path: path.clone(), first: footer.info.first_step, previous_last: prev.last_step });
                }
            }
            closed.push(footer.info);
        }
        let abandoned: Vec<String> = listing.partial.iter().map(|(_, p)| segment::relative(log_dir, p)).collect();
        let next_index = listing.closed.iter().chain(&listing.partial).map(|(i, _)| i + 1).max().unwrap_or(0);
        let last_step = closed.last().map(|s| s.last_step);
        let resumed = resumed || !listing.closed.is_empty() || !listing.partial.is_empty();
        let resume_reason = resumed.then(|| match last_step {
            Some(l) => format!("logger restarted (incarnation {}): steps after {l} were not persisted", config.incarnation),
            None => format!("logger restarted (incarnation {}): no step of this stream was persisted before", config.incarnation),
        });
        Ok(StreamWriter {
            log_dir: log_dir.to_path_buf(),
            name: name.to_string(),
            columns,
            step_col,
            config: config.clone(),
            closed,
            abandoned,
            open: None,
            next_index,
            last_step,
            dropped: 0,
            pending_reason: None,
            resume_reason,
            scratch: Vec::with_capacity(columns.len()),
            accepted: columns,
        })
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn columns(&self) -> &'static [Column] {
        self.columns
    }

    /// The last step recorded (persisted or in the open segment).
    pub fn last_step(&self) -> Option<u64> {
        self.last_step
    }

    /// The reason of the next gap, if the next sample reveals one (a sender
    /// restart, samples dropped before they reached the writer). Forgotten
    /// at the next recorded sample whether a gap appears or not.
    /// The same reason noted again before the next sample is kept once.
    pub fn note_gap_reason(&mut self, reason: impl Into<String>) {
        let r = reason.into();
        if self.pending_reason.as_deref().is_some_and(|p| p.split("; ").any(|x| x == r)) {
            return;
        }
        self.pending_reason = join_reasons(self.pending_reason.take(), Some(r));
    }

    /// Appends a sample of the stream's type.
    pub fn append<T: Columns>(&mut self, sample: &T) -> Result<Appended, WriteError> {
        let cols = T::columns();
        // A const's slice may sit at another address in another crate: the
        // columns are compared in full once per address, not once per row.
        if !std::ptr::eq(cols, self.columns) && !std::ptr::eq(cols, self.accepted) {
            if cols != self.columns {
                return Err(WriteError::SampleType { stream: self.name.clone() });
            }
            self.accepted = cols;
        }
        let mut values = std::mem::take(&mut self.scratch);
        sample.values(&mut values);
        // `T`'s values have its columns' types by construction.
        let r = self.append_typed(&values);
        self.scratch = values;
        r
    }

    /// Appends a row given as values in column order.
    pub fn append_values(&mut self, values: &[Value]) -> Result<Appended, WriteError> {
        self.check_types(values)?;
        self.append_typed(values)
    }

    fn check_types(&self, values: &[Value]) -> Result<(), WriteError> {
        if values.len() != self.columns.len() {
            return Err(WriteError::RowLength { stream: self.name.clone(), expected: self.columns.len(), got: values.len() });
        }
        for (c, v) in self.columns.iter().zip(values) {
            if value_type(v) != c.ty {
                return Err(WriteError::ValueType {
                    stream: self.name.clone(),
                    column: c.name,
                    expected: type_name(c.ty),
                    got: type_name(value_type(v)),
                });
            }
        }
        Ok(())
    }

    /// Appends a row whose length and types match the columns.
    fn append_typed(&mut self, values: &[Value]) -> Result<Appended, WriteError> {
        let Value::U64(step) = values[self.step_col] else {
            return Err(WriteError::NoStepColumn { stream: self.name.clone() });
        };
        if self.last_step.is_some_and(|l| step <= l) {
            self.dropped += 1;
            return Ok(Appended::Dropped);
        }
        let open = match self.open {
            Some(ref mut open) => open,
            None => {
                let seg = OpenSegment::create(&self.log_dir, &self.name, self.next_index, self.columns, self.config.segment_rows)?;
                self.next_index += 1;
                self.open.insert(seg)
            }
        };
        let reason = join_reasons(self.resume_reason.take(), self.pending_reason.take());
        let gap = accounting::gap_before(self.last_step, step, self.config.expected_steps);
        if let Some((start, end)) = gap {
            open.gaps.push(Gap { start, end, reason });
        }
        if let Err(e) = open.push(values, step) {
            return Err(self.abandon_open(e));
        }
        self.last_step = Some(step);
        if open.rows >= u64::from(self.config.segment_rows) {
            self.close_open()?;
            return Ok(Appended::SegmentClosed);
        }
        Ok(Appended::Recorded)
    }

    /// A failed segment is given up: its rows become part of the next gap,
    /// whose reason names the failure.
    fn abandon_open(&mut self, e: WriteError) -> WriteError {
        if let Some(open) = self.open.take() {
            self.abandoned.push(open.partial_rel.clone());
        }
        self.last_step = self.closed.last().map(|s| s.last_step);
        self.note_gap_reason(format!("logger could not write stream `{}`: {e}", self.name));
        e
    }

    fn close_open(&mut self) -> Result<(), WriteError> {
        let Some(open) = self.open.take() else { return Ok(()) };
        let partial_rel = open.partial_rel.clone();
        match open.close(&self.name, &self.config.run_id, self.config.incarnation) {
            Ok(info) => {
                self.closed.push(info);
                Ok(())
            }
            Err(e) => {
                self.abandoned.push(partial_rel);
                self.last_step = self.closed.last().map(|s| s.last_step);
                self.note_gap_reason(format!("logger could not write stream `{}`: {e}", self.name));
                Err(e)
            }
        }
    }

    /// The accounting of the closed segments; `finished` extends the
    /// expectation to the declared step count (see [`crate::manifest`]).
    pub fn summary(&self, finished: bool) -> StreamManifest {
        let rows: u64 = self.closed.iter().map(|s| s.rows).sum();
        let first = self.closed.first().map(|s| s.first_step);
        let last = self.closed.last().map(|s| s.last_step);
        let mut gaps: Vec<Gap> = self.closed.iter().flat_map(|s| s.gaps.iter().cloned()).collect();
        if finished {
            if let Some((start, end)) = accounting::gap_at_end(last, self.config.expected_steps) {
                let reason = join_reasons(self.resume_reason.clone(), self.pending_reason.clone());
                gaps.push(Gap { start, end, reason });
            }
        }
        StreamManifest {
            name: self.name.clone(),
            columns: self.columns.iter().map(|c| ColumnInfo { name: c.name.to_string(), ty: c.ty, deterministic: c.deterministic }).collect(),
            segments: self.closed.clone(),
            rows,
            recorded: rows,
            expected: accounting::expected(first, last, self.config.expected_steps, finished),
            missing: gaps.iter().map(Gap::steps).sum(),
            first_step: first,
            last_step: last,
            gaps,
            dropped: self.dropped,
            abandoned: self.abandoned.clone(),
        }
    }

    /// Closes the open segment.
    pub fn finish(&mut self) -> Result<StreamManifest, WriteError> {
        self.close_open()?;
        Ok(self.summary(true))
    }

    fn incarnations(&self) -> impl Iterator<Item = u32> + '_ {
        self.closed.iter().map(|s| s.incarnation)
    }
}

/// A stream of a [`Log`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct StreamId(pub usize);

/// Name of the lock file of a log directory.
pub const LOCK_FILE: &str = ".lock";

/// All streams of a run in one directory, and their manifest, written after
/// each closed segment and by [`Log::finish`].
///
/// A `Log` holds an exclusive lock (flock) on `<dir>/.lock` for its
/// lifetime, so that a restarted logger cannot write next to one that is
/// still alive; the kernel releases it when the process dies, however it dies.
pub struct Log {
    dir: PathBuf,
    config: LogConfig,
    resumed: bool,
    streams: Vec<StreamWriter>,
    /// A segment closed by [`Log::append_deferred`] that no manifest lists yet.
    manifest_pending: bool,
    _lock: std::fs::File,
}

impl Log {
    /// Opens (creates, or resumes) the log directory `dir`.
    pub fn open(dir: &Path, config: LogConfig) -> Result<Log, WriteError> {
        std::fs::create_dir_all(dir).map_err(|source| WriteError::Io { path: dir.to_path_buf(), source })?;
        let lock_path = dir.join(LOCK_FILE);
        let lock = std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&lock_path)
            .map_err(|source| WriteError::Io { path: lock_path.clone(), source })?;
        match lock.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => return Err(WriteError::Locked { path: dir.to_path_buf() }),
            Err(std::fs::TryLockError::Error(source)) => return Err(WriteError::Io { path: lock_path, source }),
        }
        let resumed = dir.join(FILE_NAME).exists();
        Ok(Log { dir: dir.to_path_buf(), config, resumed, streams: Vec::new(), manifest_pending: false, _lock: lock })
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    pub fn config(&self) -> &LogConfig {
        &self.config
    }

    /// Adds a stream with the columns of `columns`, resuming its segments if
    /// any exist.
    pub fn add_stream(&mut self, name: &str, columns: &'static [Column]) -> Result<StreamId, WriteError> {
        if self.stream_id(name).is_some() {
            return Err(WriteError::DuplicateStream { stream: name.to_string() });
        }
        let w = StreamWriter::open(&self.dir, name, columns, &self.config, self.resumed)?;
        self.streams.push(w);
        Ok(StreamId(self.streams.len() - 1))
    }

    /// Adds a stream of samples of type `T`.
    pub fn add<T: Columns>(&mut self, name: &str) -> Result<StreamId, WriteError> {
        self.add_stream(name, T::columns())
    }

    pub fn stream_id(&self, name: &str) -> Option<StreamId> {
        self.streams.iter().position(|s| s.name == name).map(StreamId)
    }

    pub fn stream(&self, id: StreamId) -> Option<&StreamWriter> {
        self.streams.get(id.0)
    }

    fn stream_mut(&mut self, id: StreamId) -> Result<&mut StreamWriter, WriteError> {
        self.streams.get_mut(id.0).ok_or(WriteError::NoStream(id.0))
    }

    /// Appends a sample to stream `id`; writes the manifest when this closes
    /// a segment.
    pub fn append<T: Columns>(&mut self, id: StreamId, sample: &T) -> Result<Appended, WriteError> {
        let r = self.append_deferred(id, sample)?;
        self.write_pending_manifest()?;
        Ok(r)
    }

    /// [`Log::append`] without writing the manifest: a closed segment is
    /// noted, and [`Log::write_pending_manifest`] then writes one manifest
    /// for every segment closed since. For a caller that appends a row to
    /// each of several streams per step, whose segments close at the same
    /// step: one manifest for all of them, not one per stream (the manifest
    /// lists every column of every stream, ~40 KB for a run).
    pub fn append_deferred<T: Columns>(&mut self, id: StreamId, sample: &T) -> Result<Appended, WriteError> {
        let r = self.stream_mut(id)?.append(sample)?;
        if r == Appended::SegmentClosed {
            self.manifest_pending = true;
        }
        Ok(r)
    }

    /// Whether [`Log::append_deferred`] closed a segment that no manifest
    /// records yet.
    pub fn manifest_pending(&self) -> bool {
        self.manifest_pending
    }

    /// Writes the manifest if [`Log::append_deferred`] closed a segment
    /// since it was last written.
    pub fn write_pending_manifest(&mut self) -> Result<(), WriteError> {
        if self.manifest_pending {
            self.write_manifest()?;
            self.manifest_pending = false;
        }
        Ok(())
    }

    /// Appends a row of values (in column order) to stream `id`.
    pub fn append_values(&mut self, id: StreamId, values: &[Value]) -> Result<Appended, WriteError> {
        let r = self.stream_mut(id)?.append_values(values)?;
        if r == Appended::SegmentClosed {
            self.write_manifest()?;
        }
        Ok(r)
    }

    /// See [`StreamWriter::note_gap_reason`].
    pub fn note_gap_reason(&mut self, id: StreamId, reason: impl Into<String>) -> Result<(), WriteError> {
        self.stream_mut(id)?.note_gap_reason(reason);
        Ok(())
    }

    fn build_manifest(&self, finished: bool) -> Manifest {
        let mut inc: BTreeSet<u32> = self.streams.iter().flat_map(StreamWriter::incarnations).collect();
        inc.insert(self.config.incarnation);
        Manifest {
            run_id: self.config.run_id.clone(),
            finished,
            incarnations: inc.into_iter().collect(),
            segment_rows: self.config.segment_rows,
            expected_steps: self.config.expected_steps,
            streams: self.streams.iter().map(|s| s.summary(finished)).collect(),
        }
    }

    /// The manifest of the closed segments so far.
    pub fn manifest(&self) -> Manifest {
        self.build_manifest(false)
    }

    /// Writes the manifest of the closed segments so far.
    pub fn write_manifest(&self) -> Result<(), WriteError> {
        Ok(self.manifest().write(&self.dir)?)
    }

    /// Closes every open segment and writes the finished manifest. Every
    /// stream is closed even if another fails; the first error is returned
    /// after the manifest is written.
    pub fn finish(mut self) -> Result<Manifest, WriteError> {
        let mut first_err = None;
        for s in &mut self.streams {
            if let Err(e) = s.close_open() {
                first_err.get_or_insert(e);
            }
        }
        let m = self.build_manifest(true);
        m.write(&self.dir)?;
        match first_err {
            Some(e) => Err(e),
            None => Ok(m),
        }
    }
}
