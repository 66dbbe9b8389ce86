//! Times `Plant::step` on passive manoeuvre 1 at the preset's rate and
//! substeps; prints steps/s and the real-time factor.
//! `cargo bench -p savgs-plant`

use savgs_config::{Maneuver, Preset};
use savgs_plant::{LinkDrive, Plant, PlantInput};
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let preset = Preset::load(&root.join("config/presets/sports-car"))?;
    let m = Maneuver::load(&root.join("config/maneuvers/m1.toml"))?;
    let steps = (m.duration() * preset.sim.actuator_rate_hz).round() as u64;
    let rounds = 3;
    let mut best = f64::MAX;
    for round in 0..rounds {
        let mut plant = Plant::new(&preset, &m)?;
        let input = PlantInput { links: if round % 2 == 0 { [LinkDrive::Locked; 4] } else { [LinkDrive::Unpowered; 4] } };
        let start = Instant::now();
        for _ in 0..steps {
            black_box(plant.step(black_box(&input)));
        }
        let secs = start.elapsed().as_secs_f64();
        best = best.min(secs);
        println!(
            "round {round} ({}): {steps} steps in {secs:.3} s: {:.0} steps/s, real-time factor {:.2}",
            if round % 2 == 0 { "links Locked" } else { "links Unpowered" },
            steps as f64 / secs,
            m.duration() / secs
        );
    }
    println!(
        "plant_step: {} Hz x {} substeps (RK4): best {:.0} steps/s, real-time factor {:.2}",
        preset.sim.actuator_rate_hz,
        preset.sim.plant_substeps,
        steps as f64 / best,
        m.duration() / best
    );
    Ok(())
}
