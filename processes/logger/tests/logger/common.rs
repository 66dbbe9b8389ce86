//! Test helpers: a unique temporary directory that removes itself, and a
//! synthetic sample type whose values cover every bit pattern.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU32, Ordering};

use savgs_ipc_types::{Column, ColumnType, Columns, Header, PlantSample, SenderId, Value};
use savgs_logger::LogConfig;

/// A directory under the system temp dir, unique per process and call,
/// removed on drop (also when the test fails).
pub struct TempDir(PathBuf);

impl TempDir {
    pub fn new(tag: &str) -> TempDir {
        static N: AtomicU32 = AtomicU32::new(0);
        let n = N.fetch_add(1, Ordering::Relaxed);
        let p = std::env::temp_dir().join(format!("savgs-logger-test-{tag}-{}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).expect("create temp dir");
        TempDir(p)
    }

    pub fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

pub fn config(segment_rows: u32, expected_steps: Option<u64>, incarnation: u32) -> LogConfig {
    LogConfig { run_id: "test-run".into(), segment_rows, expected_steps, incarnation }
}

/// splitmix64: a fixed pseudo-random bit pattern per (step, k).
pub fn bits(step: u64, k: u64) -> u64 {
    let mut z = step.wrapping_mul(0x9e37_79b9_7f4a_7c15).wrapping_add(k.wrapping_mul(0xbf58_476d_1ce4_e5b9));
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A sample with every column type; its f64 values are arbitrary bit
/// patterns (NaNs with payloads, infinities, -0.0, subnormals included).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Synthetic {
    pub step: u64,
    pub x: [f64; 4],
    pub count: u64,
    pub code: u32,
    pub flag: bool,
    pub wall_ns: u64,
}

pub static SYNTHETIC_COLUMNS: [Column; 9] = [
    Column { name: "step", ty: ColumnType::U64, deterministic: true },
    Column { name: "x0", ty: ColumnType::F64, deterministic: true },
    Column { name: "x1", ty: ColumnType::F64, deterministic: true },
    Column { name: "x2", ty: ColumnType::F64, deterministic: true },
    Column { name: "x3", ty: ColumnType::F64, deterministic: true },
    Column { name: "count", ty: ColumnType::U64, deterministic: true },
    Column { name: "code", ty: ColumnType::U32, deterministic: true },
    Column { name: "flag", ty: ColumnType::Bool, deterministic: true },
    Column { name: "wall_ns", ty: ColumnType::U64, deterministic: false },
];

impl Columns for Synthetic {
    fn columns() -> &'static [Column] {
        &SYNTHETIC_COLUMNS
    }
    fn values(&self, out: &mut Vec<Value>) {
        out.clear();
        out.push(Value::U64(self.step));
        out.extend(self.x.iter().map(|x| Value::F64(*x)));
        out.push(Value::U64(self.count));
        out.push(Value::U32(self.code));
        out.push(Value::Bool(self.flag));
        out.push(Value::U64(self.wall_ns));
    }
}

pub const SPECIAL: [f64; 8] = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -0.0, 0.0, f64::MIN_POSITIVE / 3.0, f64::MAX, -f64::EPSILON];

pub fn synthetic(step: u64) -> Synthetic {
    let mut x = [0.0; 4];
    for (k, v) in x.iter_mut().enumerate() {
        *v = f64::from_bits(bits(step, k as u64));
    }
    x[3] = SPECIAL[(step % 8) as usize];
    Synthetic { step, x, count: bits(step, 10), code: bits(step, 11) as u32, flag: bits(step, 12) & 1 == 1, wall_ns: bits(step, 13) }
}

/// A plant sample with many fields set from the step.
pub fn plant(step: u64) -> PlantSample {
    let mut s = PlantSample { header: Header::new(SenderId::Plant, 1, step, step as f64 * 1e-3), ..Default::default() };
    s.header.send_time_ns = bits(step, 99);
    s.chassis.speed_mps = f64::from_bits(bits(step, 1) >> 2);
    s.chassis.pitch_rad = (step as f64 * 1e-3).sin() * 0.01;
    s.chassis.ax_mps2 = -(step as f64) * 1e-4;
    for i in 0..4 {
        s.link_angle_rad[i] = f64::from_bits(bits(step, 20 + i as u64) >> 2);
        s.tire_load_n[i] = 4000.0 + i as f64 + step as f64 * 1e-6;
        s.link_drive[i] = (bits(step, 30 + i as u64) % 3) as u32;
    }
    s.energy.error_j = 1e-12 * step as f64;
    s
}

/// Names of the files of a directory, sorted.
pub fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).map(|d| d.filter_map(|e| e.ok()?.file_name().to_str().map(str::to_string)).collect()).unwrap_or_default();
    v.sort();
    v
}
