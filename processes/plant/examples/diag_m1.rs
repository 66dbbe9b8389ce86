use savgs_config::{Maneuver, Preset};
use savgs_plant::{LinkDrive, Plant, PlantInput};
use std::path::Path;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: u32 = args[1].parse().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut preset = Preset::load(&root.join("config/presets/sports-car")).unwrap();
    preset.sim.plant_substeps = n;
    let m = Maneuver::load(&root.join("config/maneuvers/m1.toml")).unwrap();
    let mut plant = Plant::new(&preset, &m).unwrap();
    let mut last = 0.0;
    let t0 = std::time::Instant::now();
    for k in 0..15075 {
        let o = plant.step(&PlantInput { links: [LinkDrive::Locked; 4] });
        let e = o.energy.error_j;
        if k % 250 == 0 || (e - last).abs() > 0.5 {
            println!(
                "{:.3} v={:.3} E_err={:.4} brake={:.3} thr={:.3} w0={:.3} pitch={:.4}",
                o.t_s,
                o.speed_mps,
                e,
                o.brake,
                o.throttle,
                o.corners[0].wheel_speed_rad_s,
                o.pitch_rad.to_degrees()
            );
            last = e;
        }
    }
    eprintln!("wall {:?}", t0.elapsed());
}
