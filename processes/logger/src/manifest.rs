//! `manifest.json`: the accounting of every stream of a log directory.
//!
//! Written (atomically: a temporary file renamed over the old one) after each
//! closed segment and when the log finishes. Format `savgs-log/1`:
//!
//! ```json
//! {
//!   "format": "savgs-log/1",
//!   "run_id": "r1",
//!   "finished": true,              // false while running or after a kill
//!   "incarnations": [1, 2],        // logger incarnations that wrote segments
//!   "segment_rows": 2000,
//!   "expected_steps": 30000,       // declared by the orchestrator, or null
//!   "streams": {
//!     "plant": {
//!       "columns": [{"name": "step", "type": "u64", "deterministic": true}, ...],
//!       "segments": [{"file": "plant/plant-00000.parquet", "index": 0,
//!                     "rows": 2000, "first_step": 0, "last_step": 1999,
//!                     "incarnation": 1}, ...],
//!       "rows": 29000,             // rows in the closed segment files
//!       "recorded": 29000,         // distinct steps recorded (== rows)
//!       "expected": 30000,
//!       "missing": 1000,           // sum of the gaps' steps
//!       "first_step": 0, "last_step": 29999,
//!       "gaps": [{"start": 4000, "end": 4999, "steps": 1000,
//!                 "reason": "logger restarted (incarnation 2) ..."}],
//!       "dropped": 0,              // samples whose step was not after the last recorded
//!                                  // abandoned: open segments a killed logger left
//!       "abandoned": [".partial/plant-00002.parquet.partial"]
//!     }
//!   }
//! }
//! ```
//! `recorded + missing == expected` holds for every stream. While a log is
//! running, the manifest covers the closed segments only, and `expected`
//! runs up to their last step; when finished, up to the declared step count.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use savgs_ipc_types::ColumnType;
use serde_json::{json, Map, Value as Json};

use crate::accounting::Gap;
use crate::schema::{type_from_name, type_name};

pub const FORMAT: &str = "savgs-log/1";
pub const FILE_NAME: &str = "manifest.json";

/// A column of a stream, as recorded.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ColumnInfo {
    pub name: String,
    pub ty: ColumnType,
    pub deterministic: bool,
}

/// A closed segment.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SegmentInfo {
    /// Path relative to the log directory (`plant/plant-00000.parquet`).
    pub file: String,
    pub index: u32,
    pub rows: u64,
    pub first_step: u64,
    pub last_step: u64,
    /// Logger incarnation that wrote it.
    pub incarnation: u32,
    /// Gaps that end in this segment (detected while it was open).
    pub gaps: Vec<Gap>,
}

/// One stream's accounting.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StreamManifest {
    pub name: String,
    pub columns: Vec<ColumnInfo>,
    pub segments: Vec<SegmentInfo>,
    pub rows: u64,
    pub recorded: u64,
    pub expected: u64,
    pub missing: u64,
    pub first_step: Option<u64>,
    pub last_step: Option<u64>,
    pub gaps: Vec<Gap>,
    pub dropped: u64,
    pub abandoned: Vec<String>,
}

/// The whole manifest.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Manifest {
    pub run_id: String,
    pub finished: bool,
    pub incarnations: Vec<u32>,
    pub segment_rows: u32,
    pub expected_steps: Option<u64>,
    /// In the order the streams were added to the log.
    pub streams: Vec<StreamManifest>,
}

/// Why a manifest could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum ManifestError {
    /// The file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The file is not JSON.
    #[error("{path}: not JSON: {source}")]
    Json {
        path: PathBuf,
        #[source]
        source: serde_json::Error,
    },
    /// The JSON does not have the `savgs-log/1` shape.
    #[error("{path}: `{key}`: {problem}")]
    Shape { path: PathBuf, key: String, problem: String },
}

pub(crate) fn gap_to_json(g: &Gap) -> Json {
    json!({"start": g.start, "end": g.end, "steps": g.steps(), "reason": g.reason})
}

pub(crate) fn gaps_to_json(gaps: &[Gap]) -> Json {
    Json::Array(gaps.iter().map(gap_to_json).collect())
}

/// Reads JSON values with errors that name the key.
pub(crate) struct Field<'a> {
    pub(crate) path: &'a Path,
    pub(crate) key: String,
}

impl<'a> Field<'a> {
    pub(crate) fn new(path: &'a Path, key: impl Into<String>) -> Self {
        Field { path, key: key.into() }
    }
    pub(crate) fn sub(&self, key: &str) -> Field<'a> {
        let key = if self.key.is_empty() { key.to_string() } else { format!("{}.{}", self.key, key) };
        Field { path: self.path, key }
    }
    pub(crate) fn err(&self, problem: impl Into<String>) -> ManifestError {
        ManifestError::Shape { path: self.path.to_path_buf(), key: self.key.clone(), problem: problem.into() }
    }
    fn get<'v>(&self, v: &'v Json, key: &str) -> Result<&'v Json, ManifestError> {
        v.get(key).ok_or_else(|| self.sub(key).err("missing"))
    }
    pub(crate) fn u64(&self, v: &Json, key: &str) -> Result<u64, ManifestError> {
        self.get(v, key)?.as_u64().ok_or_else(|| self.sub(key).err("not an unsigned integer"))
    }
    fn opt_u64(&self, v: &Json, key: &str) -> Result<Option<u64>, ManifestError> {
        match self.get(v, key)? {
            Json::Null => Ok(None),
            x => x.as_u64().map(Some).ok_or_else(|| self.sub(key).err("not an unsigned integer or null")),
        }
    }
    fn u32(&self, v: &Json, key: &str) -> Result<u32, ManifestError> {
        u32::try_from(self.u64(v, key)?).map_err(|_| self.sub(key).err("out of range for u32"))
    }
    fn str<'v>(&self, v: &'v Json, key: &str) -> Result<&'v str, ManifestError> {
        self.get(v, key)?.as_str().ok_or_else(|| self.sub(key).err("not a string"))
    }
    fn bool(&self, v: &Json, key: &str) -> Result<bool, ManifestError> {
        self.get(v, key)?.as_bool().ok_or_else(|| self.sub(key).err("not a boolean"))
    }
    fn array<'v>(&self, v: &'v Json, key: &str) -> Result<&'v Vec<Json>, ManifestError> {
        self.get(v, key)?.as_array().ok_or_else(|| self.sub(key).err("not an array"))
    }
}

pub(crate) fn gap_from_json(f: &Field, v: &Json) -> Result<Gap, ManifestError> {
    let start = f.u64(v, "start")?;
    let end = f.u64(v, "end")?;
    if end < start {
        return Err(f.err(format!("end {end} before start {start}")));
    }
    let reason = match v.get("reason") {
        None | Some(Json::Null) => None,
        Some(Json::String(s)) => Some(s.clone()),
        Some(_) => return Err(f.sub("reason").err("not a string or null")),
    };
    Ok(Gap { start, end, reason })
}

pub(crate) fn gaps_from_json(f: &Field, v: &Json) -> Result<Vec<Gap>, ManifestError> {
    let arr = v.as_array().ok_or_else(|| f.err("not an array"))?;
    arr.iter().enumerate().map(|(i, g)| gap_from_json(&f.sub(&i.to_string()), g)).collect()
}

impl SegmentInfo {
    fn to_json(&self) -> Json {
        json!({
            "file": self.file, "index": self.index, "rows": self.rows,
            "first_step": self.first_step, "last_step": self.last_step,
            "incarnation": self.incarnation,
        })
    }
}

impl StreamManifest {
    fn to_json(&self) -> Json {
        let columns: Vec<Json> =
            self.columns.iter().map(|c| json!({"name": c.name, "type": type_name(c.ty), "deterministic": c.deterministic})).collect();
        json!({
            "columns": columns,
            "segments": self.segments.iter().map(SegmentInfo::to_json).collect::<Vec<_>>(),
            "rows": self.rows,
            "recorded": self.recorded,
            "expected": self.expected,
            "missing": self.missing,
            "first_step": self.first_step,
            "last_step": self.last_step,
            "gaps": gaps_to_json(&self.gaps),
            "dropped": self.dropped,
            "abandoned": self.abandoned,
        })
    }

    fn from_json(f: &Field, name: &str, v: &Json) -> Result<StreamManifest, ManifestError> {
        let mut columns = Vec::new();
        for (i, c) in f.array(v, "columns")?.iter().enumerate() {
            let cf = f.sub("columns").sub(&i.to_string());
            let ty = cf.str(c, "type")?;
            columns.push(ColumnInfo {
                name: cf.str(c, "name")?.to_string(),
                ty: type_from_name(ty).ok_or_else(|| cf.sub("type").err(format!("unknown type `{ty}`")))?,
                deterministic: cf.bool(c, "deterministic")?,
            });
        }
        let mut segments = Vec::new();
        for (i, s) in f.array(v, "segments")?.iter().enumerate() {
            let sf = f.sub("segments").sub(&i.to_string());
            segments.push(SegmentInfo {
                file: sf.str(s, "file")?.to_string(),
                index: sf.u32(s, "index")?,
                rows: sf.u64(s, "rows")?,
                first_step: sf.u64(s, "first_step")?,
                last_step: sf.u64(s, "last_step")?,
                incarnation: sf.u32(s, "incarnation")?,
                gaps: Vec::new(),
            });
        }
        let abandoned = f
            .array(v, "abandoned")?
            .iter()
            .map(|a| a.as_str().map(str::to_string).ok_or_else(|| f.sub("abandoned").err("not a string")))
            .collect::<Result<_, _>>()?;
        Ok(StreamManifest {
            name: name.to_string(),
            columns,
            segments,
            rows: f.u64(v, "rows")?,
            recorded: f.u64(v, "recorded")?,
            expected: f.u64(v, "expected")?,
            missing: f.u64(v, "missing")?,
            first_step: f.opt_u64(v, "first_step")?,
            last_step: f.opt_u64(v, "last_step")?,
            gaps: gaps_from_json(&f.sub("gaps"), f.get(v, "gaps")?)?,
            dropped: f.u64(v, "dropped")?,
            abandoned,
        })
    }
}

impl Manifest {
    /// The manifest as JSON text.
    pub fn to_json_string(&self) -> String {
        let mut streams = Map::new();
        for s in &self.streams {
            streams.insert(s.name.clone(), s.to_json());
        }
        let v = json!({
            "format": FORMAT,
            "run_id": self.run_id,
            "finished": self.finished,
            "incarnations": self.incarnations,
            "segment_rows": self.segment_rows,
            "expected_steps": self.expected_steps,
            "streams": Json::Object(streams),
        });
        // Serialising a Value built from plain numbers and strings cannot fail.
        serde_json::to_string_pretty(&v).unwrap_or_default()
    }

    /// Writes `<dir>/manifest.json` atomically.
    pub fn write(&self, dir: &Path) -> Result<(), ManifestError> {
        let path = dir.join(FILE_NAME);
        let tmp = dir.join(format!("{FILE_NAME}.tmp"));
        let io = |source| ManifestError::Io { path: path.clone(), source };
        let mut f = fs::File::create(&tmp).map_err(io)?;
        f.write_all(self.to_json_string().as_bytes()).map_err(io)?;
        f.write_all(b"\n").map_err(io)?;
        f.sync_all().map_err(io)?;
        fs::rename(&tmp, &path).map_err(io)?;
        Ok(())
    }

    /// Reads `<dir>/manifest.json`. The streams come in name order (JSON
    /// objects carry no order); per-segment gaps are not in the manifest
    /// (they are in each segment's footer) and come back empty.
    pub fn read(dir: &Path) -> Result<Manifest, ManifestError> {
        let path = dir.join(FILE_NAME);
        let text = fs::read_to_string(&path).map_err(|source| ManifestError::Io { path: path.clone(), source })?;
        let v: Json = serde_json::from_str(&text).map_err(|source| ManifestError::Json { path: path.clone(), source })?;
        let f = Field::new(&path, "");
        let format = f.str(&v, "format")?;
        if format != FORMAT {
            return Err(f.sub("format").err(format!("`{format}`, expected `{FORMAT}`")));
        }
        let incarnations = f
            .array(&v, "incarnations")?
            .iter()
            .map(|x| x.as_u64().and_then(|x| u32::try_from(x).ok()).ok_or_else(|| f.sub("incarnations").err("not a u32")))
            .collect::<Result<_, _>>()?;
        let streams_json = f.get(&v, "streams")?.as_object().ok_or_else(|| f.sub("streams").err("not an object"))?;
        let mut streams = Vec::new();
        for (name, s) in streams_json {
            streams.push(StreamManifest::from_json(&f.sub("streams").sub(name), name, s)?);
        }
        Ok(Manifest {
            run_id: f.str(&v, "run_id")?.to_string(),
            finished: f.bool(&v, "finished")?,
            incarnations,
            segment_rows: f.u32(&v, "segment_rows")?,
            expected_steps: f.opt_u64(&v, "expected_steps")?,
            streams,
        })
    }

    /// The stream named `name`.
    pub fn stream(&self, name: &str) -> Option<&StreamManifest> {
        self.streams.iter().find(|s| s.name == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Manifest {
        Manifest {
            run_id: "r1".into(),
            finished: true,
            incarnations: vec![1, 2],
            segment_rows: 100,
            expected_steps: Some(300),
            streams: vec![StreamManifest {
                name: "plant".into(),
                columns: vec![
                    ColumnInfo { name: "step".into(), ty: ColumnType::U64, deterministic: true },
                    ColumnInfo { name: "send_time_ns".into(), ty: ColumnType::U64, deterministic: false },
                ],
                segments: vec![SegmentInfo {
                    file: "plant/plant-00000.parquet".into(),
                    index: 0,
                    rows: 100,
                    first_step: 0,
                    last_step: 99,
                    incarnation: 1,
                    gaps: Vec::new(),
                }],
                rows: 100,
                recorded: 100,
                expected: 300,
                missing: 200,
                first_step: Some(0),
                last_step: Some(99),
                gaps: vec![Gap { start: 100, end: 299, reason: Some("logger restarted".into()) }],
                dropped: 3,
                abandoned: vec![".partial/plant-00001.parquet.partial".into()],
            }],
        }
    }

    #[test]
    fn written_manifest_reads_back_equal() {
        let dir = std::env::temp_dir().join(format!("savgs-logger-manifest-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let m = sample();
        let written = m.write(&dir);
        let read = Manifest::read(&dir);
        let _ = fs::remove_dir_all(&dir);
        written.unwrap();
        assert_eq!(read.unwrap(), m);
    }

    #[test]
    fn a_bad_manifest_names_the_key() {
        let mut v: Json = serde_json::from_str(&sample().to_json_string()).unwrap();
        v["streams"]["plant"]["gaps"][0]["end"] = json!(5);
        let dir = std::env::temp_dir().join(format!("savgs-logger-manifest-bad-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        fs::write(dir.join(FILE_NAME), v.to_string()).unwrap();
        let r = Manifest::read(&dir);
        let _ = fs::remove_dir_all(&dir);
        let e = r.unwrap_err().to_string();
        assert!(e.contains("streams.plant.gaps.0") && e.contains("end 5 before start 100"), "{e}");
    }
}
