//! Rows per second that the logger writes for one stream of PlantSample
//! rows (the widest sample), including the Parquet encoding, segment closes
//! (footer, fsync, rename) and manifest writes of a 2000-row segment size.
//!
//! Run: `cargo bench -p savgs-logger` (prints the figure; asserts nothing).

use std::time::Instant;

use savgs_ipc_types::{Columns, Header, PlantSample, SenderId};
use savgs_logger::{Log, LogConfig};

/// A plant sample whose every f64 field moves smoothly with time, each at
/// its own frequency, like simulated signals (a constant or zero column
/// would compress to nothing and flatter the figure).
fn sample(step: u64) -> PlantSample {
    let t = step as f64 * 1e-3;
    let mut k = 0.0;
    let mut v = || {
        k += 1.0;
        1e3 * (k * 0.37) + (t * (1.0 + 0.13 * k)).sin() * 10.0_f64.powf(k % 5.0 - 2.0)
    };
    let mut s = PlantSample { header: Header::new(SenderId::Plant, 1, step, t), ..Default::default() };
    s.header.send_time_ns = 1_700_000_000_000_000_000 + step * 1_000_123;
    s.chassis.speed_mps = v();
    s.chassis.speed_ref_mps = v();
    s.chassis.ax_mps2 = v();
    s.chassis.pitch_rad = v();
    s.chassis.pitch_rate_rad_s = v();
    s.chassis.roll_rad = v();
    s.chassis.heave_m = v();
    s.chassis.clearance_front_m = v();
    s.chassis.clearance_rear_m = v();
    s.chassis.clearance_front_axle_m = v();
    s.chassis.clearance_rear_axle_m = v();
    s.chassis.throttle = v();
    s.chassis.brake = v();
    s.energy.engine_in_j = v();
    s.energy.link_port_in_j = v();
    s.energy.aero_out_j = v();
    s.energy.tire_slip_out_j = v();
    s.energy.strut_damper_out_j = v();
    s.energy.tire_radial_damping_out_j = v();
    s.energy.differential_out_j = v();
    s.energy.brakes_out_j = v();
    s.energy.unpowered_link_friction_out_j = v();
    s.energy.tire_rolling_out_j = v();
    s.energy.link_lock_out_j = v();
    s.energy.kinetic_j = v();
    s.energy.gravitational_j = v();
    s.energy.spring_j = v();
    s.energy.error_j = v();
    for i in 0..4 {
        s.link_angle_rad[i] = v();
        s.link_speed_rad_s[i] = v();
        s.link_accel_rad_s2[i] = v();
        s.strut_force_n[i] = v();
        s.strut_length_m[i] = v();
        s.tire_load_n[i] = v();
        s.wishbone_angle_rad[i] = v();
        s.wheel_speed_rad_s[i] = v();
        s.tire_fx_n[i] = v();
        s.installation_ratio[i] = v();
        s.link_port_work_j[i] = v();
        s.link_torque_nm[i] = v();
        s.link_drive[i] = 1;
        s.drive_incarnation[i] = 1;
    }
    s.reference_valid = 1;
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
    let bytes: u64 = std::fs::read_dir(dir.join("plant")).map(|d| d.filter_map(|e| e.ok()?.metadata().ok()).map(|m| m.len()).sum()).unwrap_or(0);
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
