//! Times `Drive::step`: N actuator periods (each B once, 40 electrical
//! substeps) against a spring-inertia link, a moving reference. Prints ns
//! per period and periods per second. `cargo bench -p savgs-drive`.

use savgs_config::maneuver::ActuatorEnvelope;
use savgs_config::{Corner, Preset};
use savgs_drive::{Drive, DriveInput};
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

fn main() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/presets/sports-car");
    let preset = Preset::load(&dir).expect("preset");
    let a = &preset.actuator;
    let j = a.link_inertia_kgm2 + (a.rotor_inertia_kgm2 + a.gearbox_inertia_kgm2) * a.gear_ratio * a.gear_ratio;
    let (k, dt) = (40.0, 1.0 / preset.sim.actuator_rate_hz);
    let mut drive = Drive::new(&preset, Corner::FrontLeft, 0.0).expect("drive");
    let (mut th, mut w, mut torque) = (0.0f64, 0.0f64, 0.0f64);
    let n: usize = std::env::args().filter_map(|s| s.parse().ok()).next().unwrap_or(200_000);
    let mut run = |periods: usize, drive: &mut Drive| {
        for i in 0..periods {
            // A 2 Hz square wave of the reference between 0.4 and 1.6 rad.
            let reference = if (i / 250) % 2 == 0 { 0.4 } else { 1.6 };
            let acc = (torque - k * th) / j;
            let input = DriveInput {
                link_angle_rad: th,
                link_speed_rad_s: w,
                link_accel_rad_s2: acc,
                reference_rad: Some(reference),
                ax_mps2: 0.0,
                envelope: ActuatorEnvelope::Continuous,
            };
            let out = drive.step(black_box(&input));
            torque = out.period.link_torque_nm;
            // Semi-implicit Euler: the bench's cost stays negligible.
            w += (torque - k * th) / j * dt;
            th += w * dt;
        }
    };
    run(n / 10, &mut drive);
    let t0 = Instant::now();
    run(n, &mut drive);
    let elapsed = t0.elapsed();
    let ns = elapsed.as_nanos() as f64 / n as f64;
    println!(
        "drive_step: {n} periods ({} substeps each) in {:.3} s: {ns:.0} ns per period, {:.0} periods/s ({:.1} ns per substep)",
        drive.substeps_per_period(),
        elapsed.as_secs_f64(),
        1e9 / ns,
        ns / drive.substeps_per_period() as f64
    );
    black_box(drive.substeps());
}
