//! Shared helpers of the plant's closed-loop tests.
#![allow(dead_code)]

use savgs_config::{Maneuver, Preset};
use savgs_plant::{LinkDrive, Plant, PlantInput, PlantOutput};
use std::path::{Path, PathBuf};

pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

pub fn preset() -> Preset {
    Preset::load(&root().join("config/presets/sports-car")).unwrap()
}

pub fn maneuver(name: &str) -> Maneuver {
    Maneuver::load(&root().join(format!("config/maneuvers/{name}.toml"))).unwrap()
}

/// Runs `seconds` of the manoeuvre with `drive(t)` on all links; returns every sample.
pub fn run(preset: &Preset, m: &Maneuver, seconds: f64, drive: impl Fn(f64) -> [LinkDrive; 4]) -> Vec<PlantOutput> {
    let mut plant = Plant::new(preset, m).unwrap();
    let n = (seconds * preset.sim.actuator_rate_hz).round() as usize;
    let mut out = Vec::with_capacity(n + 1);
    out.push(plant.output());
    for _ in 0..n {
        let t = out.last().unwrap().t_s;
        out.push(plant.step(&PlantInput { links: drive(t) }));
    }
    out
}

pub fn locked(_: f64) -> [LinkDrive; 4] {
    [LinkDrive::Locked; 4]
}

pub fn max_abs_error(samples: &[PlantOutput]) -> f64 {
    samples.iter().map(|o| o.energy.error_j.abs()).fold(0.0, f64::max)
}
