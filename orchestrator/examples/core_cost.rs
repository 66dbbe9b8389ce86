//! Where the in-process step's time goes: manoeuvre 1 with SAVGS-offset,
//! the actor libraries called in the lock-step order with no logging, and
//! the wall time of each actor summed over the run. The best of `--repeat`
//! runs (default 5) is printed, per step and as a real-time factor.
//!
//! `cargo run --release -p savgs-orchestrator --example core_cost [SECONDS] [REPEAT]`

use savgs_config::maneuver::Maneuver;
use savgs_config::{Corner, Preset};
use savgs_plant::LinkDrive;
use savgs_shell::convert::{drive::DriveActor, plant::PlantActor, supervisor::SupervisorActor};
use savgs_shell::protocol::{
    finish_drive_sample, finish_plant_sample, finish_reference_sample, DriveModel, PlantModel, ReferenceLine, SupervisorModel,
};
use std::path::Path;
use std::time::{Duration, Instant};

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().collect();
    let seconds: f64 = args.get(1).map_or(Ok(10.0), |s| s.parse()).map_err(|e| format!("SECONDS: {e}"))?;
    let repeat: usize = args.get(2).map_or(Ok(5), |s| s.parse()).map_err(|e| format!("REPEAT: {e}"))?;
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let preset = Preset::load(&root.join("config/presets/sports-car")).map_err(|e| e.to_string())?;
    let maneuver = Maneuver::load(&root.join("config/maneuvers/m1.toml")).map_err(|e| e.to_string())?;
    let rate = preset.sim.actuator_rate_hz;
    let steps = (seconds * rate).round() as u64;
    let mut best: Option<[Duration; 4]> = None;
    for _ in 0..repeat {
        let t = run(&preset, &maneuver, steps)?;
        if best.is_none_or(|b| t[3] < b[3]) {
            best = Some(t);
        }
    }
    let [plant, drives, supervisor, total] = best.expect("repeat >= 1");
    let per = |d: Duration| d.as_secs_f64() / steps as f64 * 1e6;
    println!("{steps} steps at {rate} Hz, best of {repeat}: {:.1}x real time", seconds / total.as_secs_f64());
    println!(
        "per step [us]: plant {:.2}  drives (4) {:.2}  supervisor {:.2}  rest {:.2}  total {:.2}",
        per(plant),
        per(drives),
        per(supervisor),
        per(total - plant - drives - supervisor),
        per(total)
    );
    Ok(())
}

/// One run; returns the time in the plant, the drives, the supervisor and in all.
fn run(preset: &Preset, maneuver: &Maneuver, steps: u64) -> Result<[Duration; 4], String> {
    let dt = 1.0 / preset.sim.actuator_rate_hz;
    let mut plant = PlantActor(savgs_plant::Plant::new(preset, maneuver).map_err(|e| e.to_string())?);
    let mut supervisor = SupervisorActor(savgs_supervisor::Supervisor::new(&preset.control, true, dt));
    let mut line = ReferenceLine::new(preset.sim.supervisor_delay_steps);
    let d = line.delay();
    let mut sample = plant.initial();
    let mut drives = Vec::new();
    for c in Corner::ALL {
        drives.push(DriveActor::new(preset, c, maneuver.actuator_envelope, &sample)?);
    }
    let mut links = [LinkDrive::Torque(0.0); 4];
    let mut inc = [1u32; 4];
    let (mut tp, mut td, mut ts) = (Duration::ZERO, Duration::ZERO, Duration::ZERO);
    let t0 = Instant::now();
    for k in 0..steps {
        finish_plant_sample(&mut sample, 1, &links, &inc, true);
        let a = Instant::now();
        let mut r = supervisor.step(&sample);
        finish_reference_sample(&mut r, &sample, 1);
        line.push(r);
        let b = Instant::now();
        for (i, drive) in drives.iter_mut().enumerate() {
            let reference = if d == 0 { line.get(k).map(|r| r.reference_rad[i]) } else { line.reference_for(k, i, true) };
            let mut out = drive.step(&sample, reference)?;
            finish_drive_sample(&mut out, &sample, i, 1, reference);
            links[i] = LinkDrive::Torque(out.period.link_torque_nm);
            inc[i] = out.header.incarnation;
        }
        let c = Instant::now();
        sample = std::hint::black_box(plant.step(&links)?);
        let e = Instant::now();
        ts += b - a;
        td += c - b;
        tp += e - c;
    }
    Ok([tp, td, ts, t0.elapsed()])
}
