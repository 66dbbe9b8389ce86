//! Malformed configuration files are refused with an error that names the
//! offending key; every shipped preset and manoeuvre loads.

use savgs_config::actuator::Actuator;
use savgs_config::control::Supervisor;
use savgs_config::sim::Sim;
use savgs_config::vehicle::Vehicle;
use savgs_config::{parse_str, ConfigError, Maneuver, Preset, Validate};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

fn shipped(file: &str) -> String {
    std::fs::read_to_string(root().join("presets/sports-car").join(file)).unwrap()
}

/// Replaces exactly one occurrence of `from` (so a typo in the test fails it).
fn edit(text: &str, from: &str, to: &str) -> String {
    assert_eq!(text.matches(from).count(), 1, "`{from}` must occur once");
    text.replacen(from, to, 1)
}

fn expect_error<T: serde::de::DeserializeOwned + Validate + std::fmt::Debug>(case: &str, text: &str, key: &str) {
    let result = std::panic::catch_unwind(|| parse_str::<T>(text, Path::new("case.toml")));
    let result = result.unwrap_or_else(|_| panic!("{case}: the loader panicked"));
    let err: ConfigError = match result {
        Ok(v) => panic!("{case}: accepted: {v:?}"),
        Err(e) => e,
    };
    let msg = err.to_string();
    println!("{case}: {msg}");
    assert!(msg.contains(key), "{case}: the message does not name `{key}`: {msg}");
}

#[test]
fn malformed_vehicle_files_name_their_key() {
    let v = shipped("vehicle.toml");
    let cases: Vec<(&str, String, &str)> = vec![
        ("missing key", edit(&v, "total_mass_kg = 1525.0\n", ""), "total_mass_kg"),
        ("unknown key", format!("body_colour_rgb = 1.0\n{v}"), "body_colour_rgb"),
        ("wrong type", edit(&v, "wheelbase_mm = 2600.0", "wheelbase_mm = \"2600\""), "wheelbase_mm"),
        ("wrong unit key", edit(&v, "wheelbase_mm = 2600.0", "wheelbase_m = 2.6"), "wheelbase_m"),
        ("NaN", edit(&v, "com_height_mm = 424.0", "com_height_mm = nan"), "com_height_mm"),
        ("infinite", edit(&v, "pitch_inertia_kg_m2 = 1900.0", "pitch_inertia_kg_m2 = inf"), "pitch_inertia_kg_m2"),
        ("negative mass", edit(&v, "total_mass_kg = 1525.0", "total_mass_kg = -1525.0"), "total_mass_kg"),
        ("sprung mass above total", edit(&v, "sprung_mass_kg = 1325.0", "sprung_mass_kg = 1600.0"), "sprung_mass_kg"),
        ("unsprung masses do not add up", edit(&v, "unsprung_mass_kg = 47.5", "unsprung_mass_kg = 60.0"), "unsprung_mass_kg"),
        ("inertias violate the triangle inequality", edit(&v, "yaw_inertia_kg_m2 = 2070.0", "yaw_inertia_kg_m2 = 5000.0"), "yaw_inertia_kg_m2"),
        ("four-bar does not close over the travel", edit(&v, "upper_pivot_mm = [480.0, 140.0]", "upper_pivot_mm = [480.0, 600.0]"), "upper_pivot_mm"),
        ("strut too short for any link", edit(&v, "link_pivot_mm = [600.0, 280.0]", "link_pivot_mm = [640.0, -60.0]"), "link_pivot_mm"),
        ("strut eye beyond the wishbone", edit(&v, "strut_eye_along_mm = 230.93", "strut_eye_along_mm = 450.0"), "strut_eye_along_mm"),
        (
            "upper ball joint below the lower",
            edit(&v, "upper_ball_joint_mm = [760.0, 150.0]", "upper_ball_joint_mm = [760.0, -140.0]"),
            "upper_ball_joint_mm",
        ),
        ("hardpoint as a scalar", edit(&v, "lower_pivot_mm = [400.0, -95.0]", "lower_pivot_mm = 400.0"), "lower_pivot_mm"),
        ("negative tire radius", edit(&v, "tire_radius_mm = 323.6", "tire_radius_mm = -323.6"), "tire_radius_mm"),
        ("rolling radius above the tire radius", edit(&v, "rolling_radius_mm = 336.0", "rolling_radius_mm = 360.0"), "rolling_radius_mm"),
        ("negative damper", edit(&v, "damper_ns_per_mm = 6.1", "damper_ns_per_mm = -6.1"), "damper_ns_per_mm"),
        ("zero friction", edit(&v, "mu_x = 1.30", "mu_x = 0.0"), "mu_x"),
        ("side-view angle out of range", edit(&v, "side_view_angle_deg = 3.0", "side_view_angle_deg = 45.0"), "side_view_angle_deg"),
        ("brake split above 100 %", edit(&v, "front_percent = 62.0", "front_percent = 120.0"), "front_percent"),
        ("anti-lock window inverted", edit(&v, "abs_slip_end = 0.16", "abs_slip_end = 0.05"), "abs_slip_end"),
        ("missing key in a table", edit(&v, "drag_area_m2 = 0.663\n", ""), "drag_area_m2"),
        ("unknown key in a table", edit(&v, "[powertrain]\n", "[powertrain]\nturbo_boost_bar = 1.0\n"), "turbo_boost_bar"),
        ("efficiency above 1", edit(&v, "driveline_efficiency = 0.90", "driveline_efficiency = 1.5"), "driveline_efficiency"),
    ];
    assert!(cases.len() >= 20);
    for (case, text, key) in &cases {
        expect_error::<Vehicle>(case, text, key);
    }
}

#[test]
fn malformed_other_files_name_their_key() {
    let a = shipped("actuator.toml");
    expect_error::<Actuator>("NaN link", &edit(&a, "link_length_front_mm = 15.0", "link_length_front_mm = nan"), "link_length_front_mm");
    expect_error::<Actuator>("wrong unit key", &edit(&a, "link_length_rear_mm = 11.0", "link_length_rear_m = 0.011"), "link_length_rear_m");
    let mode = "generating_limit_mode = \"overhauling-load\"";
    expect_error::<Actuator>("unknown limit mode", &edit(&a, mode, "generating_limit_mode = \"sometimes\""), "overhauling-load");
    expect_error::<Actuator>("missing limit mode", &edit(&a, &format!("{mode}\n"), ""), "generating_limit_mode");
    let s = shipped("sim.toml");
    expect_error::<Sim>("zero substeps", &edit(&s, "plant_substeps = 1", "plant_substeps = 0"), "plant_substeps");
    expect_error::<Sim>("negative substeps", &edit(&s, "plant_substeps = 1", "plant_substeps = -10"), "plant_substeps");
    expect_error::<Sim>(
        "watchdog under two periods",
        &edit(&s, "realtime_watchdog_ms = 20.0", "realtime_watchdog_ms = 1.5"),
        "at least two actuator periods",
    );
    expect_error::<Sim>("missing watchdog", &edit(&s, "realtime_watchdog_ms = 20.0\n", ""), "realtime_watchdog_ms");
    let c = shipped("control.toml");
    expect_error::<Supervisor>("theta_max above 180", &edit(&c, "theta_max_deg = 170.0", "theta_max_deg = 200.0"), "theta_max_deg");
    expect_error::<Supervisor>("negative a_x filter", &edit(&c, "ax_filter_ms = 0.0", "ax_filter_ms = -10.0"), "ax_filter_ms");
    let m = std::fs::read_to_string(root().join("maneuvers/m1.toml")).unwrap();
    expect_error::<Maneuver>("negative speed", &edit(&m, "cruise_speed_kmh = 100.0", "cruise_speed_kmh = -5.0"), "cruise_speed_kmh");
    expect_error::<Maneuver>("unknown key", &format!("{m}\nlaunch_control = true\n"), "launch_control");
}

/// A temporary copy of the shipped preset with one file edited.
fn preset_copy(tag: &str, file: &str, from: &str, to: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("savgs-malformed-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for f in savgs_config::PRESET_FILES {
        let text = shipped(f);
        let text = if f == file { edit(&text, from, to) } else { text };
        std::fs::write(dir.join(f), text).unwrap();
    }
    dir
}

#[test]
fn preset_load_on_a_temp_copy_names_file_and_key() {
    let dir = preset_copy("spring", "vehicle.toml", "spring_stiffness_n_per_mm = 158.0", "spring_stiffness_n_per_mm = -158.0");
    let err = Preset::load(&dir).unwrap_err().to_string();
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(err.contains("vehicle.toml") && err.contains("rear.spring_stiffness_n_per_mm"), "{err}");
    let dir = preset_copy("track", "vehicle.toml", "track_mm = 1669.0", "track_mm = \"wide\"");
    let err = Preset::load(&dir).unwrap_err().to_string();
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(err.contains("vehicle.toml") && err.contains("track_mm"), "{err}");
}

/// The plant takes the brakes implicitly, so the loader accepts any
/// positive fade band at any step; a band that is not positive is refused
/// with its key.
#[test]
fn any_positive_brake_band_loads_and_zero_is_refused() {
    let dir = preset_copy("brake-band", "vehicle.toml", "smoothing_rad_s = 0.2", "smoothing_rad_s = 0.002");
    let loaded = Preset::load(&dir);
    std::fs::remove_dir_all(&dir).unwrap();
    loaded.unwrap_or_else(|e| panic!("band 0.002 rad/s: {e}"));
    let dir = preset_copy("brake-band-zero", "vehicle.toml", "smoothing_rad_s = 0.2", "smoothing_rad_s = 0.0");
    let err = Preset::load(&dir).map(|_| ()).unwrap_err().to_string();
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(err.contains("vehicle.toml") && err.contains("smoothing_rad_s"), "{err}");
}

#[test]
fn every_shipped_preset_and_maneuver_loads() {
    let mut presets = 0;
    for entry in std::fs::read_dir(root().join("presets")).unwrap() {
        let dir = entry.unwrap().path();
        if dir.is_dir() {
            Preset::load(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
            presets += 1;
        }
    }
    assert!(presets >= 1);
    for entry in std::fs::read_dir(root().join("maneuvers")).unwrap() {
        let f = entry.unwrap().path();
        if f.extension().is_some_and(|e| e == "toml") {
            Maneuver::load(&f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        }
    }
}
