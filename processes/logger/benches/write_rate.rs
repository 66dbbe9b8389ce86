//! Rows per second that the logger writes for one stream of PlantSample
//! rows (the widest sample), including the Parquet encoding, segment closes
//! (footer, fsync, rename) and manifest writes of a 2000-row segment size.
//!
//! Run: `cargo bench -p savgs-logger` (prints the figure; asserts nothing).

use std::time::Instant;

use savgs_ipc_types::{Columns, Header, PlantSample, SenderId};
use savgs_logger::{Log, LogConfig};

fn sample(step: u64) -> PlantSample {
    let mut s = PlantSample { header: Header::new(SenderId::Plant, 1, step, step as f64 * 1e-3), ..Default::default() };
    // Vary every f64 field so that the encoder sees realistic, non-constant data.
    let t = step as f64 * 1e-3;
    s.speed_mps = 20.0 + t.sin();
    s.pitch_rad = 0.01 * (3.0 * t).sin();
    s.ax_mps2 = (7.0 * t).cos();
    for i in 0..4 {
        s.link_angle_rad[i] = 0.1 * (t + i as f64).sin();
        s.strut_force_n[i] = 3000.0 + 100.0 * (t * 5.0 + i as f64).cos();
        s.tire_load_n[i] = 4000.0 + 50.0 * (t * 11.0).sin();
    }
    s
}

fn main() {
    let rows: u64 = std::env::var("SAVGS_BENCH_ROWS").ok().and_then(|v| v.parse().ok()).unwrap_or(200_000);
    let dir = std::env::temp_dir().join(format!("savgs-logger-bench-{}", std::process::id()));
    let config = LogConfig { run_id: "bench".into(), segment_rows: 2000, expected_steps: Some(rows), incarnation: 1 };
    let samples: Vec<PlantSample> = (0..rows).map(sample).collect();
    let mut log = Log::open(&dir, config).expect("open log");
    let id = log.add::<PlantSample>("plant").expect("add stream");
    let start = Instant::now();
    for s in &samples {
        log.append(id, s).expect("append");
    }
    let manifest = log.finish().expect("finish");
    let secs = start.elapsed().as_secs_f64();
    let bytes: u64 = std::fs::read_dir(dir.join("plant"))
        .map(|d| d.filter_map(|e| e.ok()?.metadata().ok()).map(|m| m.len()).sum())
        .unwrap_or(0);
    let _ = std::fs::remove_dir_all(&dir);
    let cols = PlantSample::columns().len();
    println!(
        "write_rate: {rows} PlantSample rows ({cols} columns), {} segments of 2000 rows: {:.3} s, {:.0} rows/s ({:.1}x the 1 kHz of one stream), {:.1} bytes/row on disk",
        manifest.streams[0].segments.len(),
        secs,
        rows as f64 / secs,
        rows as f64 / secs / 1000.0,
        bytes as f64 / rows as f64,
    );
}
