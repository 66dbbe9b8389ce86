//! `savgs study link-length` (paper Fig. 7), `savgs maps` (Fig. 9) and the
//! torque-speed figure of a run over the gearbox envelopes (Fig. 16).

use crate::analysis::RunData;
use crate::cli::CommonOut;
use crate::error::Error;
use crate::paths;
use crate::plot::{self, Cell, Line, Panel, PlotError, Style};
use savgs_config::{Corner, Preset, Suspension};
use savgs_drive::maps::TorqueSpeedPoint;
use std::fmt::Write;
use std::path::{Path, PathBuf};

fn write(path: &Path, text: &str) -> Result<(), Error> {
    std::fs::write(path, text).map_err(Error::io(path))
}

/// The preset with the `--set` overrides applied; a command without a
/// manoeuvre rejects `--set maneuver.*`.
fn load_preset(common: &CommonOut) -> Result<(PathBuf, Preset), Error> {
    if let Some(o) = common.set.iter().find(|o| o.file == "maneuver") {
        return Err(savgs_config::ConfigError::Override { arg: o.arg.clone(), message: "this command runs no manoeuvre".into() }.into());
    }
    let dir = paths::preset_dir(common.preset.as_deref())?;
    let (preset, _) = Preset::load_with(&dir, &common.set)?;
    Ok((dir, preset))
}

/// `savgs study link-length`: link-length-study.csv and fig07-link-length.{png,svg}.
pub fn link_length_study(common: &CommonOut) -> Result<(), Error> {
    let (_, preset) = load_preset(common)?;
    let out = paths::create_run_dir(common.out.as_deref())?;
    let study = savgs_plant::link_length_study(&preset);
    let mut csv = String::from("length_ratio,length_mm,rotation_deg,df_norm,torque_norm,marker\n");
    let mut lines = Vec::new();
    for (i, c) in study.curves.iter().enumerate() {
        for p in &c.points {
            let marker = c.markers.iter().any(|m| m.rotation_deg == p.rotation_deg);
            let _ = writeln!(csv, "{},{},{},{},{},{}", c.length_ratio, c.length_m * 1e3, p.rotation_deg, p.df_norm, p.torque_norm, marker as u8);
        }
        let label = format!("l_SL = {:.2} l_ref", c.length_ratio);
        lines.push(Line::new(label, c.points.iter().map(|p| (p.df_norm, p.torque_norm)).collect(), i + 1, Style::Solid));
        lines.push(Line::new("", c.markers.iter().map(|p| (p.df_norm, p.torque_norm)).collect(), i + 1, Style::Points));
    }
    write(&out.join("link-length-study.csv"), &csv)?;
    let panel = Panel {
        title: format!(
            "Fig. 7: link length study ({} corner; markers at 45/90/135 deg; l_ref = {} mm)",
            study.corner,
            study.reference_length_m * 1e3
        ),
        x_label: "Normalised vertical tire force increment (-)".into(),
        y_label: "Normalised SAVGS torque (-)".into(),
        lines,
        ..Default::default()
    };
    let files = plot::save(&out.join("fig07-link-length"), &[panel], 900, 650)?;
    println!(
        "link-length study: reference maxima dF_tz = {:.0} N, torque = {:.1} N m; wrote {} and {}",
        study.df_max_ref_n,
        study.torque_max_ref_nm,
        out.join("link-length-study.csv").display(),
        files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>().join(", ")
    );
    Ok(())
}

fn pts(v: &[TorqueSpeedPoint]) -> Vec<(f64, f64)> {
    v.iter().map(|p| (p.link_speed_rad_s, p.link_torque_nm)).collect()
}

/// A colour for an efficiency in 10 % bands, pale to dark.
fn band_rgb(eff: f64) -> (u8, u8, u8) {
    let b = (eff * 10.0).floor().clamp(0.0, 9.0) as u8;
    let t = b as f64 / 9.0;
    let lerp = |a: f64, b: f64| (a + (b - a) * t) as u8;
    (lerp(250.0, 30.0), lerp(245.0, 110.0), lerp(235.0, 60.0))
}

/// `savgs maps`: actuator-envelopes.csv, actuator-efficiency.csv,
/// actuator-speeds.csv and fig09-actuator.{png,svg}.
pub fn actuator_maps(common: &CommonOut) -> Result<(), Error> {
    let (_, preset) = load_preset(common)?;
    let out = paths::create_run_dir(common.out.as_deref())?;
    let m = savgs_drive::actuator_maps(&preset);
    let mut csv = String::from("curve,link_speed_rad_s,link_torque_nm\n");
    for (name, curve) in [
        ("pmsm_continuous", &m.pmsm_continuous),
        ("pmsm_peak", &m.pmsm_peak),
        ("gearbox_continuous", &m.gearbox_continuous),
        ("gearbox_peak", &m.gearbox_peak),
    ] {
        for p in curve {
            let _ = writeln!(csv, "{name},{},{}", p.link_speed_rad_s, p.link_torque_nm);
        }
    }
    write(&out.join("actuator-envelopes.csv"), &csv)?;
    let mut eff = String::from("link_speed_rad_s,link_torque_nm,efficiency\n");
    let e = &m.efficiency;
    let mut cells = Vec::new();
    let (ns, nt) = (e.link_speeds_rad_s.len(), e.link_torques_nm.len());
    for i in 0..nt {
        for j in 0..ns {
            let v = e.at(i, j);
            let _ = writeln!(eff, "{},{},{}", e.link_speeds_rad_s[j], e.link_torques_nm[i], v);
            if v.is_finite() && i + 1 < nt && j + 1 < ns {
                cells.push(Cell {
                    x: (e.link_speeds_rad_s[j], e.link_speeds_rad_s[j + 1]),
                    y: (e.link_torques_nm[i], e.link_torques_nm[i + 1]),
                    rgb: band_rgb(v),
                });
            }
        }
    }
    write(&out.join("actuator-efficiency.csv"), &eff)?;
    let mut speeds = String::from("dc_bus_voltage_v,rotor_speed_rad_s,rotor_speed_rpm,link_speed_rad_s\n");
    for s in &m.no_load {
        let _ = writeln!(
            speeds,
            "{},{},{},{}",
            s.dc_bus_voltage_v,
            s.rotor_speed_rad_s,
            s.rotor_speed_rad_s * 30.0 / std::f64::consts::PI,
            s.link_speed_rad_s
        );
    }
    let r = &m.rated;
    let _ = writeln!(
        speeds,
        "# rated at {} V: {} W, {} rad/s rotor, {} N m shaft, {} rad/s and {} N m at the link",
        r.dc_bus_voltage_v, r.shaft_power_w, r.rotor_speed_rad_s, r.shaft_torque_nm, r.link_speed_rad_s, r.link_torque_nm
    );
    write(&out.join("actuator-speeds.csv"), &speeds)?;
    let lines = vec![
        Line::new("Gbx. cont.", pts(&m.gearbox_continuous), 1, Style::Solid),
        Line::new("Gbx. peak", pts(&m.gearbox_peak), 1, Style::Dashed),
        Line::new("PMSM cont.", pts(&m.pmsm_continuous), 2, Style::Solid),
        Line::new("PMSM peak", pts(&m.pmsm_peak), 2, Style::Dashed),
        Line::new("no-load speed at 70/160/320 V", m.no_load.iter().map(|s| (s.link_speed_rad_s, 0.0)).collect(), 5, Style::Points),
        Line::new(format!("rated at {} V", r.dc_bus_voltage_v), vec![(r.link_speed_rad_s, r.link_torque_nm)], 0, Style::Points),
    ];
    let panel = Panel {
        title: format!("Fig. 9: actuator envelopes at {} V; shading: efficiency in 10 % bands (darker = higher)", m.dc_bus_voltage_v),
        x_label: "Single-link speed, w_lss (rad/s)".into(),
        y_label: "Output torque, T_lss (N m)".into(),
        lines,
        cells,
        ..Default::default()
    };
    let files = plot::save(&out.join("fig09-actuator"), &[panel], 1000, 650)?;
    println!(
        "actuator maps: no-load link speeds {}; rated {:.0} W at {:.1} rad/s, {:.1} N m (link); wrote CSVs and {}",
        m.no_load.iter().map(|s| format!("{:.1} rad/s at {} V", s.link_speed_rad_s, s.dc_bus_voltage_v)).collect::<Vec<_>>().join(", "),
        r.shaft_power_w,
        r.link_speed_rad_s,
        r.link_torque_nm,
        files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>().join(", ")
    );
    Ok(())
}

/// The four-quadrant outline of an envelope given in the first quadrant.
fn four_quadrants(v: &[TorqueSpeedPoint]) -> Vec<Vec<(f64, f64)>> {
    [(1.0, 1.0), (-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)]
        .iter()
        .map(|(sx, sy)| v.iter().map(|p| (sx * p.link_speed_rad_s, sy * p.link_torque_nm)).collect())
        .collect()
}

/// Fig. 16: link torque against link speed for one front (FL) and one rear
/// (RL) actuator over the gearbox's continuous and peak envelopes.
pub fn fig16_torque_speed(dir: &Path, preset: &Preset, d: &RunData, case: Suspension) -> Result<Vec<PathBuf>, PlotError> {
    let m = savgs_drive::actuator_maps(preset);
    let mut lines = Vec::new();
    for (name, env, style) in [("Gbx. cont.", &m.gearbox_continuous, Style::Solid), ("Gbx. peak", &m.gearbox_peak, Style::Dashed)] {
        for (q, pts) in four_quadrants(env).into_iter().enumerate() {
            lines.push(Line::new(if q == 0 { name } else { "" }, pts, 7, style));
        }
    }
    for (c, color, style) in [(Corner::FrontLeft, 1, Style::Thin), (Corner::RearLeft, 3, Style::Thin)] {
        let i = c as usize;
        let n = d.len();
        // Torque of the period ending at t_k against the speed at t_k.
        let stride = (n / 4000).max(1);
        let p: Vec<(f64, f64)> = (1..n).step_by(stride).map(|k| (d.link_speed[i][k], d.link_torque[i][k])).collect();
        lines.push(Line::new(format!("{} actuator ({c})", if c.is_front() { "front" } else { "rear" }), p, color, style));
    }
    let panel = Panel {
        title: format!("Fig. 16: output torque vs single-link speed ({})", case.label()),
        x_label: "Single-link speed, w_lss (rad/s)".into(),
        y_label: "Output torque, T_lss (N m)".into(),
        lines,
        ..Default::default()
    };
    plot::save(&dir.join("fig16-torque-speed"), &[panel], 900, 600)
}
