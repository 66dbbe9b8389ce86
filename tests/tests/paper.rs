//! The paper's section-V results through the process pipeline:
//! manoeuvre 1 for the three suspensions and the manoeuvre-2 sweep, each run
//! once per test binary and shared by the assertions below.

mod common;

use common::*;
use savgs_orchestrator::paper::{self, m1};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::time::Duration;

const LIMIT: Duration = Duration::from_secs(2400);

/// Runs `savgs ARGS --out <dir>` once, under the process lock, checking
/// that nothing is left behind. The directory lives for the test binary and
/// is removed when it exits (kept if a test failed).
fn shared_run(cell: &'static OnceLock<PathBuf>, tag: &str, args: &[&str]) -> &'static Path {
    cell.get_or_init(|| {
        let _g = serial();
        let before = iox_entries();
        let dir = std::env::temp_dir().join(format!("savgs-paper-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        remove_at_exit(&dir);
        let mut all: Vec<&str> = args.to_vec();
        let out = dir.to_str().unwrap().to_string();
        all.extend(["--quiet", "--out", &out]);
        let mut child = Guarded::spawn(savgs(&all), tag);
        let status = child.wait(LIMIT);
        assert!(status.success(), "{tag}: exit status {status}; outputs in {}", dir.display());
        assert_clean(&before, tag);
        dir
    })
}

fn m1() -> &'static Path {
    static CELL: OnceLock<PathBuf> = OnceLock::new();
    shared_run(&CELL, "m1", &["run"])
}

fn m2_sweep() -> &'static Path {
    static CELL: OnceLock<PathBuf> = OnceLock::new();
    shared_run(&CELL, "m2-sweep", &["sweep", "m2"])
}

fn summary(case: &str) -> Value {
    read_json(&m1().join(case).join("summary.json"))
}

fn f(v: &Value, key: &str) -> f64 {
    v[key].as_f64().unwrap_or_else(|| panic!("no number `{key}` in {v}"))
}

/// The figures of manoeuvre 1 that the physics-core rework (a structured
/// mass matrix, implicit stiff terms, the 1 ms step) had to keep: those of
/// the dense 18 x 18 core at 10 RK4 substeps (2026-12-16). The lock-step
/// run must stay within 2 % of each (3 % for the power means).
#[test]
fn m1_figures_stay_within_2_percent_of_the_dense_core() {
    let reference = [
        ("passive", "pitch_brake_mean_deg", -1.5705, 0.02),
        ("passive", "pitch_brake_peak_deg", -1.8116, 0.02),
        ("passive", "pitch_accel_mean_deg", 0.6965, 0.02),
        ("savgs", "pitch_brake_mean_deg", -0.5592, 0.02),
        ("savgs", "pitch_brake_peak_deg", -1.2176, 0.02),
        ("savgs-offset", "pitch_brake_mean_deg", -0.5592, 0.02),
        ("savgs-offset", "pitch_brake_peak_deg", -0.6370, 0.02),
        ("savgs", "power_mean_w", 90.22, 0.03),
        ("savgs-offset", "power_mean_w", 151.06, 0.03),
    ];
    for (case, key, old, tol) in reference {
        let now = f(&summary(case), key);
        let rel = (now - old).abs() / old.abs();
        println!("{case} {key}: {now:.4} against {old} ({:.3} %)", 100.0 * rel);
        assert!(rel <= tol, "{case} {key}: {now:.4} is {:.2} % from the dense core's {old} (allowed {:.0} %)", 100.0 * rel, 100.0 * tol);
    }
}

#[test]
fn m1_savgs_holds_zero_steady_acceleration_pitch() {
    for case in ["savgs", "savgs-offset"] {
        let p = f(&summary(case), "pitch_accel_mean_deg");
        assert!(p.abs() <= 0.05, "{case}: steady acceleration pitch {p} deg, allowed |p| <= 0.05");
    }
}

#[test]
fn m1_savgs_halves_the_steady_braking_pitch() {
    let passive = f(&summary("passive"), "pitch_brake_mean_deg");
    for case in ["savgs", "savgs-offset"] {
        let p = f(&summary(case), "pitch_brake_mean_deg");
        let reduction = 1.0 - p.abs() / passive.abs();
        let paper = m1::BRAKE_PITCH_REDUCTION_PCT.value / 100.0;
        assert!(reduction >= paper, "{case}: steady braking pitch {p} vs passive {passive}: reduction {reduction:.3} < {paper}");
    }
}

#[test]
fn m1_braking_peak_cut_by_30_percent_and_the_offset_helps() {
    let passive = f(&summary("passive"), "pitch_brake_peak_deg");
    let without = f(&summary("savgs"), "pitch_brake_peak_deg");
    let with = f(&summary("savgs-offset"), "pitch_brake_peak_deg");
    for (case, p) in [("savgs", without), ("savgs-offset", with)] {
        let reduction = 1.0 - p.abs() / passive.abs();
        let paper = m1::TRANSIENT_REDUCTION_PCT[0] / 100.0;
        assert!(reduction >= paper, "{case}: braking peak {p} vs passive {passive}: reduction {reduction:.3} < {paper}");
    }
    assert!(with.abs() < without.abs(), "offset peak {with} not lower than without offset {without}");
}

fn power_within_a_factor_of_1_5(case: &str, key: &str, paper: paper::Stated) {
    let (v, paper) = (f(&summary(case), key), paper.value);
    assert!(paper::within_power_factor(v, paper), "{case}: {key} = {v:.1} W, paper {paper} W (allowed x/÷ {})", paper::POWER_FACTOR);
}

#[test]
fn m1_power_peak_with_offset_within_a_factor_of_1_5_of_the_paper() {
    power_within_a_factor_of_1_5("savgs-offset", "power_peak_w", m1::POWER_PEAK_OFFSET_W);
}

#[test]
fn m1_power_mean_with_offset_within_a_factor_of_1_5_of_the_paper() {
    power_within_a_factor_of_1_5("savgs-offset", "power_mean_w", m1::POWER_MEAN_OFFSET_W);
}

#[test]
fn m1_power_peak_without_offset_within_a_factor_of_1_5_of_the_paper() {
    power_within_a_factor_of_1_5("savgs", "power_peak_w", m1::POWER_PEAK_W);
}

/// Why the blend of eq. (21a) reads |a_x| (docs/validation.md, "The
/// no-offset power peak"), kept as a test so that it is re-measured whenever the model
/// changes: with the paper's literal signed a_x the no-offset power peak is
/// within its bound, but the steady braking pitch is no longer halved. If a
/// change ever makes both hold, this fails, and the default should be
/// revisited.
#[test]
fn m1_the_signed_ax_blend_trades_the_braking_result_for_the_power_peak() {
    static CELL: OnceLock<PathBuf> = OnceLock::new();
    let dir = shared_run(
        &CELL,
        "m1-signed-ax",
        &["run", "--suspension", "passive,savgs", "--mode", "in-process", "--set", "control.blend_uses_abs_ax=false"],
    );
    let s = read_json(&dir.join("savgs/summary.json"));
    let passive = read_json(&dir.join("passive/summary.json"));
    let peak = f(&s, "power_peak_w");
    let paper_peak = m1::POWER_PEAK_W.value;
    assert!(paper::within_power_factor(peak, paper_peak), "signed a_x: power peak {peak:.0} W, expected within x/÷ 1.5 of {paper_peak} W");
    let reduction = 1.0 - f(&s, "pitch_brake_mean_deg").abs() / f(&passive, "pitch_brake_mean_deg").abs();
    assert!(
        reduction < m1::BRAKE_PITCH_REDUCTION_PCT.value / 100.0,
        "signed a_x: steady braking pitch reduced {:.0} %: both bounds hold now; revisit blend_uses_abs_ax",
        100.0 * reduction
    );
}

#[test]
fn m1_power_mean_without_offset_within_a_factor_of_1_5_of_the_paper() {
    power_within_a_factor_of_1_5("savgs", "power_mean_w", m1::POWER_MEAN_W);
}

#[test]
fn m1_holding_the_offset_takes_20_to_60_w_per_actuator() {
    let hold = f(&summary("savgs-offset"), "power_hold_per_actuator_w");
    let paper = m1::HOLD_OFFSET_W.value;
    let (low, high) = (0.5 * paper, 1.5 * paper);
    assert!((low..=high).contains(&hold), "holding the offset: {hold:.1} W per actuator, allowed {low}-{high} W (the paper: {paper} W)");
}

#[test]
fn m1_torque_stays_in_the_continuous_envelope_below_1g() {
    for case in ["savgs", "savgs-offset"] {
        let over = f(&summary(case), "torque_over_continuous_below_1g_s");
        assert_eq!(over, 0.0, "{case}: link torque beyond the continuous rating for {over} s while |a_x| <= 1 g");
    }
}

/// The generating speed limit of eq. (23a) holds where the paper's Fig. 16
/// shows it: the links never generate at the motoring limit's speed. With
/// the literal reading of the mode (`generating_limit_mode =
/// "commanded-torque"`) the drives motored the raised links down, with
/// the strut, to w_m_max and then generated there: 8.5 rad/s.
#[test]
fn m1_links_generate_below_the_motoring_speed_limit() {
    let preset = savgs_config::Preset::load(&workspace().join("config/presets/sports-car")).expect("preset");
    let w_m = preset.actuator.motoring_speed_limit_rad_s / preset.actuator.gear_ratio;
    let w_g = preset.actuator.generating_speed_limit_rad_s / preset.actuator.gear_ratio;
    for case in ["savgs", "savgs-offset"] {
        let w = f(&summary(case), "link_speed_generating_max_rad_s");
        println!("{case}: generating up to {w:.2} rad/s (w_g_max {w_g:.2}, w_m_max {w_m:.2})");
        assert!(w > w_g, "{case}: {w:.2} rad/s: the generating limit was never reached");
        assert!(w < w_m, "{case}: links generated at {w:.2} rad/s, at or past w_m_max = {w_m:.2} rad/s");
    }
}

/// The brake's fade band is a regularisation, so the results must not
/// depend on it (docs/validation.md, "The brake's fade band"). Against a
/// band seven times narrower, stepped with 40 steps per period throughout,
/// the preset's run must give the same rebound after the stop and the same
/// mean power. A band of 1 rad/s gives a rebound 19 % short.
#[test]
fn m1_results_are_converged_in_the_brake_band() {
    static CELL: OnceLock<PathBuf> = OnceLock::new();
    let dir = shared_run(
        &CELL,
        "m1-narrow-brake-band",
        &[
            "run",
            "--suspension",
            "savgs",
            "--mode",
            "in-process",
            "--set",
            "vehicle.brakes.smoothing_rad_s=0.03",
            "--set",
            "sim.plant_substeps=40",
            "--set",
            "sim.plant_substeps_low_speed=40",
        ],
    );
    let narrow = read_json(&dir.join("savgs/summary.json"));
    let preset = summary("savgs");
    assert_eq!(preset["pitch_max_phase"], "lead-out", "the largest nose-up pitch is the rebound after the stop");
    assert_eq!(narrow["pitch_max_phase"], "lead-out");
    for (key, tolerance) in [("pitch_max_deg", 0.05), ("power_mean_w", 0.01), ("pitch_brake_mean_deg", 0.001)] {
        let (a, b) = (f(&preset, key), f(&narrow, key));
        let rel = (a - b).abs() / b.abs();
        println!("{key}: preset {a:.4}, narrow band {b:.4}: {:.2} %", 100.0 * rel);
        assert!(
            rel <= tolerance,
            "{key}: preset {a:.4} against {b:.4} with a 0.03 rad/s band: {:.1} % apart, allowed {:.1} %",
            100.0 * rel,
            100.0 * tolerance
        );
    }
    let err = f(&narrow, "energy_error_max_j");
    assert!(err < m1::ENERGY_ERROR_J.value, "narrow band: max |E_err| {err:.3} J: the 40 substeps do not resolve it");
}

/// The shipped step (1 ms, with the stiff terms implicit, and 100 us
/// explicit steps in the low-speed regime) against the fine-step
/// reference: 40 explicit RK4 steps of 25 us in every period, where no
/// term of the preset is stiff (|lambda| h <= 0.35). Every key figure of
/// every case agrees within 1 %.
#[test]
fn m1_shipped_step_matches_the_fine_step_reference() {
    static CELL: OnceLock<PathBuf> = OnceLock::new();
    let dir = shared_run(
        &CELL,
        "m1-fine-step",
        &["run", "--mode", "in-process", "--set", "sim.plant_substeps=40", "--set", "sim.plant_substeps_low_speed=40"],
    );
    let keys = [
        "pitch_brake_mean_deg",
        "pitch_brake_peak_deg",
        "pitch_accel_mean_deg",
        "pitch_max_deg",
        "clearance_variation_front_mm",
        "clearance_variation_rear_mm",
        "brake_mean_decel_g",
        "accel_time_s",
        "power_mean_w",
        "power_peak_w",
    ];
    for case in ["passive", "savgs", "savgs-offset"] {
        let fine = read_json(&dir.join(case).join("summary.json"));
        let shipped = summary(case);
        for key in keys {
            let (a, b) = (f(&shipped, key), f(&fine, key));
            if case == "passive" && key.starts_with("power") {
                continue;
            }
            let rel = (a - b).abs() / b.abs().max(1e-9);
            println!("{case} {key}: shipped {a:.5}, fine step {b:.5}: {:.3} %", 100.0 * rel);
            assert!(rel <= 0.01, "{case} {key}: shipped step {a:.5} against the fine-step reference {b:.5}: {:.2} % apart", 100.0 * rel);
        }
        let err = f(&shipped, "energy_error_max_j");
        assert!(err < 1.0, "{case}: max |E_err| {err:.3} J at the shipped step");
    }
}

#[test]
fn m1_energy_balance_through_the_pipeline() {
    for case in ["passive", "savgs", "savgs-offset"] {
        let s = summary(case);
        assert_eq!(s["mode"], "lockstep");
        let input = f(&s, "energy_input_j");
        let err = f(&s, "energy_error_max_j");
        let (min_input, max_err) = (m1::ENERGY_INPUT_KJ.value, m1::ENERGY_ERROR_J.value);
        assert!(input > min_input * 1e3, "{case}: energy input {input:.0} J <= {min_input} kJ");
        assert!(err < max_err, "{case}: max |E_err| {err:.3} J >= {max_err} J");
    }
}

fn sweep_runs() -> Vec<Value> {
    let v = read_json(&m2_sweep().join("sweep.json"));
    v["runs"].as_array().expect("runs").clone()
}

fn peak(v: &Value) -> f64 {
    f(v, "pitch_max_deg").abs().max(f(v, "pitch_min_deg").abs())
}

fn sweep_get(runs: &[Value], d: f64, case: &str) -> Value {
    runs.iter().find(|r| f(r, "phase_duration_s") == d && r["suspension"] == case).unwrap_or_else(|| panic!("no sweep run for {d} s {case}")).clone()
}

#[test]
fn m2_sweep_covers_24_runs_and_the_offset_wins_at_every_duration() {
    let runs = sweep_runs();
    assert_eq!(runs.len(), 24);
    for d in 3..=10 {
        let d = d as f64;
        let without = peak(&sweep_get(&runs, d, "savgs"));
        let with = peak(&sweep_get(&runs, d, "savgs-offset"));
        assert!(with < without, "{d} s: offset peak {with:.3} deg not below no-offset {without:.3} deg");
        for case in ["passive", "savgs", "savgs-offset"] {
            let r = sweep_get(&runs, d, case);
            assert_eq!(r["samples_recorded"], r["samples_expected"], "{d} s {case}: samples lost");
        }
    }
    assert!(m2_sweep().join("fig17-sweep.png").is_file());
    let md = std::fs::read_to_string(m2_sweep().join("report.md")).unwrap();
    let tables = assert_md_tables(&md, "the sweep's report.md");
    assert_eq!(tables[0].rows.len(), 8, "a row per ramp time: {md}");
}

#[test]
fn m2_3s_offset_cuts_peak_pitch_and_halves_clearance_variation() {
    let runs = sweep_runs();
    let passive = sweep_get(&runs, 3.0, "passive");
    let with = sweep_get(&runs, 3.0, "savgs-offset");
    let cut = peak(&passive) - peak(&with);
    assert!(cut >= 0.5, "3 s: offset cuts the peak pitch by {cut:.3} deg < 0.5 deg");
    for key in ["clearance_variation_front_mm", "clearance_variation_rear_mm"] {
        let (p, w) = (f(&passive, key), f(&with, key));
        assert!(w <= 0.5 * p, "3 s: {key} {w:.1} mm with offset vs passive {p:.1} mm: less than 50 % lower");
    }
}
