//! Runs a manoeuvre passively (all links Locked) and prints a summary
//! every 0.5 s: `cargo run --release -p savgs-plant --example run_maneuver -- m1`.

use savgs_config::{Maneuver, Preset};
use savgs_plant::{LinkDrive, Plant, PlantInput};
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let name = std::env::args().nth(1).unwrap_or_else(|| "m1".into());
    let preset = Preset::load(&root.join("config/presets/sports-car"))?;
    let m = Maneuver::load(&root.join(format!("config/maneuvers/{name}.toml")))?;
    let mut plant = Plant::new(&preset, &m)?;
    let input = PlantInput { links: [LinkDrive::Locked; 4] };
    let n = (m.duration() * preset.sim.actuator_rate_hz).round() as u64;
    let mut max_err: f64 = 0.0;
    let (mut cf, mut cr, mut pitch) = ((f64::MAX, f64::MIN), (f64::MAX, f64::MIN), (f64::MAX, f64::MIN));
    for k in 0..n {
        let o = plant.step(&input);
        max_err = max_err.max(o.energy.error_j.abs());
        cf = (cf.0.min(o.chassis.clearance_front_m), cf.1.max(o.chassis.clearance_front_m));
        cr = (cr.0.min(o.chassis.clearance_rear_m), cr.1.max(o.chassis.clearance_rear_m));
        pitch = (pitch.0.min(o.chassis.pitch_rad), pitch.1.max(o.chassis.pitch_rad));
        if (k + 1) % 500 == 0 {
            println!(
                "t {:5.2} v {:7.3} ref {:7.3} ax {:6.2} pitch {:6.3} deg heave {:6.1} mm thr {:.2} brk {:.2} Fz {:5.0} {:5.0} {:5.0} {:5.0} cl {:5.1} {:5.1} Ein {:8.0} err {:.2e}",
                o.t_s, o.chassis.speed_mps, o.chassis.speed_ref_mps, o.chassis.ax_mps2, o.chassis.pitch_rad.to_degrees(), o.chassis.heave_m * 1e3, o.chassis.throttle, o.chassis.brake,
                o.corners[0].tire_load_n, o.corners[1].tire_load_n, o.corners[2].tire_load_n, o.corners[3].tire_load_n,
                o.chassis.clearance_front_m * 1e3, o.chassis.clearance_rear_m * 1e3, o.energy.engine_in_j, o.energy.error_j
            );
        }
    }
    println!("max |E_err| {max_err:.3e} J");
    println!(
        "pitch {:.3} .. {:.3} deg; clearance variation front {:.1} mm, rear {:.1} mm",
        pitch.0.to_degrees(),
        pitch.1.to_degrees(),
        (cf.1 - cf.0) * 1e3,
        (cr.1 - cr.0) * 1e3
    );
    Ok(())
}
