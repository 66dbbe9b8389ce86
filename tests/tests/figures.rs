//! The figure subcommands of `savgs` (paper Figs. 7 and 9): one command
//! each, CSV data plus PNG and SVG.

mod common;

use common::*;
use std::time::Duration;

fn run(args: &[&str]) {
    let mut child = Guarded::spawn(savgs(args), "savgs");
    let status = child.wait(Duration::from_secs(300));
    assert!(status.success(), "savgs {args:?}: {status}");
}

fn nonempty(p: &std::path::Path) {
    let len = std::fs::metadata(p).unwrap_or_else(|e| panic!("{}: {e}", p.display())).len();
    assert!(len > 1000, "{} has only {len} bytes", p.display());
}

#[test]
fn link_length_study_writes_fig7_data_and_figures() {
    let dir = TempDir::new("fig7");
    run(&["study", "link-length", "--out", dir.path().to_str().unwrap()]);
    let csv = std::fs::read_to_string(dir.path().join("link-length-study.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    // Seven link lengths, 0..180 deg in 1 deg steps.
    assert_eq!(rows.len(), 7 * 181);
    assert_eq!(rows.iter().filter(|r| r.ends_with(",1")).count(), 7 * 3, "three markers per curve");
    // The 28 mm reference link reaches 1 on both normalised axes.
    let reference: Vec<Vec<f64>> =
        rows.iter().map(|r| r.split(',').map(|x| x.parse().unwrap()).collect::<Vec<f64>>()).filter(|v| v[0] == 1.0).collect();
    let max_df = reference.iter().map(|v| v[3]).fold(0.0, f64::max);
    let max_t = reference.iter().map(|v| v[4]).fold(0.0, f64::max);
    assert!((max_df - 1.0).abs() < 1e-9 && (max_t - 1.0).abs() < 1e-9, "{max_df} {max_t}");
    nonempty(&dir.path().join("fig07-link-length.png"));
    nonempty(&dir.path().join("fig07-link-length.svg"));
}

#[test]
fn actuator_maps_write_fig9_data_and_figures() {
    let dir = TempDir::new("fig9");
    run(&["maps", "--out", dir.path().to_str().unwrap()]);
    let speeds = std::fs::read_to_string(dir.path().join("actuator-speeds.csv")).unwrap();
    let volts: Vec<f64> = speeds.lines().skip(1).filter(|l| !l.starts_with('#')).map(|l| l.split(',').next().unwrap().parse().unwrap()).collect();
    assert_eq!(volts, vec![70.0, 160.0, 320.0]);
    let env = std::fs::read_to_string(dir.path().join("actuator-envelopes.csv")).unwrap();
    for curve in ["pmsm_continuous", "pmsm_peak", "gearbox_continuous", "gearbox_peak"] {
        assert!(env.lines().any(|l| l.starts_with(curve)), "no {curve} in the envelopes");
    }
    nonempty(&dir.path().join("actuator-efficiency.csv"));
    nonempty(&dir.path().join("fig09-actuator.png"));
    nonempty(&dir.path().join("fig09-actuator.svg"));
}

#[test]
fn a_bad_preset_is_an_error_naming_the_file_and_key() {
    let dir = TempDir::new("bad-preset");
    let preset = dir.path().join("preset");
    std::fs::create_dir_all(&preset).unwrap();
    for f in ["vehicle.toml", "actuator.toml", "control.toml", "sim.toml"] {
        std::fs::copy(workspace().join("config/presets/sports-car").join(f), preset.join(f)).unwrap();
    }
    let sim = std::fs::read_to_string(preset.join("sim.toml")).unwrap().replace("actuator_rate_hz = 1000.0", "actuator_rate_hz = -5.0");
    std::fs::write(preset.join("sim.toml"), sim).unwrap();
    let out = savgs(&["run", "--preset", preset.to_str().unwrap(), "--out", dir.path().join("run").to_str().unwrap()]).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("sim.toml") && err.contains("actuator_rate_hz") && err.contains("-5"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}
