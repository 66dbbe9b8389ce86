//! A run's log (the Parquet streams of savgs-logger) as [`RunData`].
//!
//! The whole-system energy audit of eq. (26) is assembled here from the
//! plant's and the drives' ledgers. The drive sample of step k covers the
//! period [t_k, t_k+1], so its ledger belongs to the plant sample k+1; the
//! link port enters from both sides (the work the drives deliver and the
//! work the plant receives), so any mismatch between them shows in E_err
//! instead of cancelling out of sight.

use crate::analysis::RunData;
use crate::error::Error;
use savgs_config::Corner;
use savgs_logger::{read_stream, Table, STREAM_DRIVES, STREAM_PLANT};
use std::path::Path;

const PLANT_OUT: [&str; 9] = [
    "energy_aero_out_j",
    "energy_tire_slip_out_j",
    "energy_strut_damper_out_j",
    "energy_tire_radial_damping_out_j",
    "energy_differential_out_j",
    "energy_brakes_out_j",
    "energy_unpowered_link_friction_out_j",
    "energy_tire_rolling_out_j",
    "energy_link_lock_out_j",
];
const PLANT_SYS: [&str; 3] = ["energy_kinetic_j", "energy_gravitational_j", "energy_spring_j"];
const DRIVE_OUT: [&str; 6] = [
    "energy_bridge_loss_j",
    "energy_copper_loss_j",
    "energy_core_loss_j",
    "energy_stray_loss_j",
    "energy_mechanical_loss_j",
    "energy_gearbox_loss_j",
];

fn col<'a>(t: &'a Table, dir: &Path, name: &str) -> Result<&'a [f64], Error> {
    t.f64(name).ok_or_else(|| Error::Log { path: dir.join(&t.stream), message: format!("no f64 column `{name}`") })
}

fn corner_col(t: &Table, dir: &Path, stem: &str, c: Corner, unit: &str) -> Result<Vec<f64>, Error> {
    Ok(col(t, dir, &format!("{stem}_{}{unit}", c.name().to_ascii_lowercase()))?.to_vec())
}

/// A cumulative ledger column of a stream whose sender may have restarted:
/// each new incarnation's ledger starts at 0, so the previous incarnation's
/// last total is carried over.
fn carry_over(v: &[f64], incarnation: &[u32]) -> Vec<f64> {
    let mut out = Vec::with_capacity(v.len());
    let mut offset = 0.0;
    for i in 0..v.len() {
        if i > 0 && incarnation[i] != incarnation[i - 1] {
            offset += v[i - 1];
        }
        out.push(offset + v[i]);
    }
    out
}

/// Reads the plant stream (and the four drive streams if `with_drives`).
pub fn load(dir: &Path, with_drives: bool) -> Result<RunData, Error> {
    let read = |s: &str| read_stream(dir, s).map_err(|e| Error::Log { path: dir.join(s), message: e.to_string() });
    let p = read(STREAM_PLANT)?;
    let n = p.rows();
    let steps = p.steps().to_vec();
    let mut d = RunData {
        t: col(&p, dir, "sim_time_s")?.to_vec(),
        speed: col(&p, dir, "speed_mps")?.to_vec(),
        speed_ref: col(&p, dir, "speed_ref_mps")?.to_vec(),
        ax: col(&p, dir, "ax_mps2")?.to_vec(),
        pitch: col(&p, dir, "pitch_rad")?.to_vec(),
        clearance_front: col(&p, dir, "clearance_front_m")?.to_vec(),
        clearance_rear: col(&p, dir, "clearance_rear_m")?.to_vec(),
        clearance_front_axle: col(&p, dir, "clearance_front_axle_m")?.to_vec(),
        clearance_rear_axle: col(&p, dir, "clearance_rear_axle_m")?.to_vec(),
        wake_late_us: p.u64("wake_late_ns").map(|v| v.iter().map(|&ns| ns as f64 * 1e-3).collect()).unwrap_or_default(),
        ..RunData::default()
    };
    for c in Corner::ALL {
        let i = c as usize;
        d.link_angle[i] = corner_col(&p, dir, "link_angle", c, "_rad")?;
        d.link_speed[i] = corner_col(&p, dir, "link_speed", c, "_rad_s")?;
        d.link_torque[i] = corner_col(&p, dir, "link_torque", c, "_nm")?;
    }
    let sum_cols = |t: &Table, names: &[&str]| -> Result<Vec<f64>, Error> {
        let mut acc = vec![0.0; t.rows()];
        for name in names {
            for (a, v) in acc.iter_mut().zip(col(t, dir, name)?) {
                *a += v;
            }
        }
        Ok(acc)
    };
    let engine = col(&p, dir, "energy_engine_in_j")?;
    let plant_out = sum_cols(&p, &PLANT_OUT)?;
    let plant_sys = sum_cols(&p, &PLANT_SYS)?;
    let mut e_in: Vec<f64> = engine.to_vec();
    let mut e_out = plant_out;
    let mut e_sys: Vec<f64> = plant_sys.iter().map(|e| e - plant_sys.first().copied().unwrap_or(0.0)).collect();
    // Work the drives say they delivered minus work the plant received.
    let mut port: Vec<f64> = col(&p, dir, "energy_link_port_in_j")?.iter().map(|w| -w).collect();
    // Plant rows for which some drive logged no sample of the step before
    // (a gap in its stream: a restarted logger, or a real-time skip). Its
    // cumulative energies there are those of an older step, so the balance
    // of such a row mixes two instants; it is left out (NaN), not reported
    // as an error.
    let mut stale = vec![false; n];
    if with_drives {
        for (i, name) in STREAM_DRIVES.iter().enumerate() {
            let t = read(name)?;
            let dsteps = t.steps();
            let incarnation =
                t.u32("incarnation").ok_or_else(|| Error::Log { path: dir.join(name), message: "no u32 column `incarnation`".into() })?;
            let dc = carry_over(col(&t, dir, "energy_dc_in_j")?, incarnation);
            let losses = carry_over(&sum_cols(&t, &DRIVE_OUT)?, incarnation);
            let magnetic = col(&t, dir, "energy_magnetic_j")?;
            let link_out = carry_over(col(&t, dir, "energy_link_work_out_j")?, incarnation);
            let power = col(&t, dir, "dc_power_w")?;
            // Drive sample with step s belongs to plant index s + 1.
            let mut pos = vec![None; n];
            for (j, &s) in dsteps.iter().enumerate() {
                if let Ok(k) = steps.binary_search(&(s + 1)) {
                    pos[k] = Some(j);
                }
            }
            let mut p_w = vec![0.0; n];
            let mut last = None;
            for k in 0..n {
                if let Some(j) = pos[k] {
                    last = Some(j);
                    p_w[k] = power[j];
                } else if steps[k] > 0 {
                    stale[k] = true;
                }
                if let Some(j) = last {
                    e_in[k] += dc[j];
                    e_out[k] += losses[j];
                    e_sys[k] += magnetic[j];
                    port[k] += link_out[j];
                }
            }
            d.dc_power[i] = p_w;
        }
    }
    d.energy_error = (0..n).map(|k| if stale[k] { f64::NAN } else { e_in[k] - e_out[k] - e_sys[k] }).collect();
    d.port_residual = if with_drives { (0..n).map(|k| if stale[k] { f64::NAN } else { port[k] }).collect() } else { vec![0.0; n] };
    d.energy_in = e_in;
    d.energy_out = e_out;
    d.energy_sys_delta = e_sys;
    Ok(d)
}

#[cfg(test)]
mod tests {
    use super::carry_over;

    #[test]
    fn a_restarted_ledger_continues_from_the_last_total() {
        let v = [1.0, 2.0, 3.0, 0.5, 1.5];
        let inc = [1, 1, 1, 2, 2];
        assert_eq!(carry_over(&v, &inc), vec![1.0, 2.0, 3.0, 3.5, 4.5]);
    }
}
