//! Key figures of one run (summary.json) from its time series.
//!
//! The series come from the run's log (both modes write the same log), so a
//! pipeline run and an in-process run are summarised by the same code.

use savgs_config::maneuver::Phase;
use savgs_config::Maneuver;
use serde::Serialize;

/// The time series of one run, one entry per plant sample (step k at t_k).
/// Drive quantities at index k are those of the period [t_k, t_k+1].
#[derive(Debug, Clone, Default)]
pub struct RunData {
    pub t: Vec<f64>,
    pub speed: Vec<f64>,
    pub speed_ref: Vec<f64>,
    pub ax: Vec<f64>,
    pub pitch: Vec<f64>,
    pub clearance_front: Vec<f64>,
    pub clearance_rear: Vec<f64>,
    pub clearance_front_axle: Vec<f64>,
    pub clearance_rear_axle: Vec<f64>,
    pub link_angle: [Vec<f64>; 4],
    pub link_speed: [Vec<f64>; 4],
    pub link_torque: [Vec<f64>; 4],
    /// DC power of each drive over the period [W] (empty when passive).
    pub dc_power: [Vec<f64>; 4],
    /// Eq. (26) terms of the whole system, plant and drives together [J].
    pub energy_in: Vec<f64>,
    pub energy_out: Vec<f64>,
    pub energy_sys_delta: Vec<f64>,
    pub energy_error: Vec<f64>,
    /// Link-port coupling residual [J]: the work the drives booked (torque
    /// times their extrapolated link speed) minus the work the plant
    /// received (torque times the angle it turned). Part of energy_error.
    pub port_residual: Vec<f64>,
    /// Real-time mode: how late the plant woke for each step [us] (plant
    /// column `wake_late_ns`; 0 in lock-step, empty in-process).
    pub wake_late_us: Vec<f64>,
}

impl RunData {
    pub fn len(&self) -> usize {
        self.t.len()
    }

    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Total DC power of the four drives at index k [W].
    pub fn total_dc_power(&self, k: usize) -> f64 {
        self.dc_power.iter().filter(|p| !p.is_empty()).map(|p| p[k]).sum()
    }

    pub fn has_drives(&self) -> bool {
        self.dc_power.iter().any(|p| !p.is_empty())
    }
}

/// Bookkeeping of the run that is not in the time series.
#[derive(Debug, Clone, Default)]
pub struct RunMeta {
    pub mode: String,
    pub actuator_rate_hz: f64,
    pub wall_time_s: f64,
    pub samples_expected: u64,
    pub samples_recorded: u64,
    pub deadline_misses: u64,
    /// Processes the orchestrator restarted after they died.
    pub process_restarts: u64,
    /// Drives or supervisors that died past `max_restarts` and were left
    /// out for the rest of the run (fail-safe).
    pub processes_given_up: u64,
    /// Drives or supervisors the plant declared lost while they still ran
    /// (hung or too slow): killed and restarted by the orchestrator.
    pub processes_reset: u64,
    /// Plant samples the drives and the supervisor found only after their
    /// own wait timed out: the plant's wake-up notification was lost or
    /// late (as last reported by each).
    pub unnotified_samples: u64,
    /// Real time: how the processes were conditioned (policy, priorities,
    /// memory lock, timer slack).
    pub rt: Option<crate::sched::RtPlan>,
    /// The roles left to processes the user started (`--external`).
    pub external: Vec<String>,
    /// Pipeline modes: the supervisor's answer latency over the run, each
    /// reference sample's send time less its plant sample's, p50, p99 and
    /// max [us]; None without a supervisor (in-process, passive).
    pub supervisor_answer_us: Option<[f64; 3]>,
    /// Pipeline modes: each drive's answer latency, its sample's send time
    /// less that of the plant sample it answers, p50, p99 and max [us], by
    /// corner (`FL` ...); empty without drives.
    pub drive_answer_us: std::collections::BTreeMap<String, [f64; 3]>,
    /// The drives run on another host through the Zenoh link tunnel
    /// (`--remote`): `drive-FL`.
    pub remote: Vec<String>,
}

/// summary.json: the keys documented in docs/outputs.md.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Summary {
    pub maneuver: String,
    pub suspension: String,
    pub mode: String,
    pub actuator_rate_hz: f64,
    pub sim_time_s: f64,
    pub wall_time_s: f64,
    pub steps: u64,
    pub pitch_max_deg: f64,
    pub pitch_min_deg: f64,
    /// When the extremes of the manoeuvre proper occur [s], and in which
    /// phase (`Phase::name`): a "cruise" extreme is the transient just
    /// after a ramp ends.
    pub pitch_max_time_s: f64,
    pub pitch_min_time_s: f64,
    pub pitch_max_phase: Option<String>,
    pub pitch_min_phase: Option<String>,
    pub pitch_accel_mean_deg: f64,
    pub pitch_brake_mean_deg: f64,
    pub pitch_brake_peak_deg: f64,
    pub pitch_accel_peak_deg: f64,
    pub clearance_variation_front_mm: f64,
    pub clearance_variation_rear_mm: f64,
    pub clearance_variation_front_axle_mm: f64,
    pub clearance_variation_rear_axle_mm: f64,
    pub power_peak_w: f64,
    pub power_peak_regen_w: f64,
    /// When the peak power was drawn [s].
    pub power_peak_time_s: f64,
    /// The peak leaving out 0.25 s either side of the end of braking (the
    /// car coming to rest) [W].
    pub power_peak_away_from_stop_w: f64,
    /// Each drive's DC power at the peak, FL FR RL RR [W].
    pub power_peak_corners_w: [f64; 4],
    /// Each link's angle at the peak, FL FR RL RR [deg].
    pub power_peak_link_angles_deg: [f64; 4],
    pub power_mean_w: f64,
    /// Mean DC power per actuator over the lead-in's last half, when the
    /// links hold their reference at rest (the offset's holding power) [W].
    pub power_hold_per_actuator_w: f64,
    pub energy_input_j: f64,
    pub energy_error_max_j: f64,
    /// Largest |link-port coupling residual| (part of E_err) [J].
    pub energy_port_residual_max_j: f64,
    /// Largest |E_err - port residual|: the balance of the plant and of the
    /// drives, each on its own side of the link port [J]. In real time a
    /// held torque (a late drive sample) adds to the coupling residual, not
    /// to this.
    pub energy_error_sides_max_j: f64,
    pub accel_time_s: f64,
    pub brake_mean_decel_g: f64,
    pub link_torque_peak_nm: f64,
    /// Time any link torque spent beyond the gearbox's continuous rating
    /// T_lss,cont [s], in all, and while |a_x| <= 1 g (the paper allows the
    /// excursion only above 1 g: an exceptional event).
    pub torque_over_continuous_s: f64,
    pub torque_over_continuous_below_1g_s: f64,
    /// The highest |link speed| at which any link generated, returning
    /// more than [`GENERATING_MIN_W`] to its drive (the generating speed
    /// limit of eq. 23a, ~5 rad/s in the paper's Fig. 16) [rad/s].
    pub link_speed_generating_max_rad_s: f64,
    pub samples_expected: u64,
    pub samples_recorded: u64,
    pub deadline_misses: u64,
    pub process_restarts: u64,
    pub processes_given_up: u64,
    pub processes_reset: u64,
    pub unnotified_samples: u64,
    /// Real-time runs: the plant's wake-up lateness over the run, p50, p99
    /// and max [us], and the share of periods it woke more than one period
    /// late; null in the other modes (`savgs jitter` sets them beside the
    /// OS baseline).
    pub rt_wake_late_p50_us: f64,
    pub rt_wake_late_p99_us: f64,
    pub rt_wake_late_max_us: f64,
    pub rt_wake_late_over_one_period: f64,
    /// Real-time runs: the scheduling policy, each role's priority, whether
    /// memory was locked and the timer slack; null in the other modes.
    pub realtime: Option<crate::sched::RtPlan>,
    /// The roles played by processes the user started (`savgs run
    /// --external`): `supervisor`, `drive-FL` ...; empty when savgs started
    /// every process.
    pub external: Vec<String>,
    /// Pipeline modes: how long the supervisor took to answer, each
    /// reference sample's send time less that of the plant sample it
    /// answers, p50, p99 and max over the run [us]; null in-process and for
    /// the passive car. Wall-clock figures: they differ between runs.
    pub supervisor_answer_p50_us: f64,
    pub supervisor_answer_p99_us: f64,
    pub supervisor_answer_max_us: f64,
    /// Pipeline modes: each drive's answer latency, its sample's send time
    /// less that of the plant sample it answers, [p50, p99, max] over the
    /// run [us], by corner; empty in-process and for the passive car.
    /// Wall-clock figures.
    pub drive_answer_us: std::collections::BTreeMap<String, [f64; 3]>,
    /// The drives run on another host, reached through the Zenoh link
    /// tunnel (`savgs run --remote`): `drive-FL`; empty otherwise.
    pub remote: Vec<String>,
}

/// The window of a phase taken as its steady part: the phase less its first
/// 30 % (the pitch transient) and its last 15 % (the driver's hand-over to
/// the next phase).
pub fn steady_window(m: &Maneuver, phase: Phase) -> (f64, f64) {
    let (a, b) = m.phase_bounds(phase);
    (a + 0.30 * (b - a), b - 0.15 * (b - a))
}

fn indices(t: &[f64], window: (f64, f64)) -> impl Iterator<Item = usize> + '_ {
    t.iter().enumerate().filter(move |(_, &x)| x >= window.0 && x <= window.1).map(|(i, _)| i)
}

fn mean_over(t: &[f64], v: &[f64], window: (f64, f64)) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for i in indices(t, window) {
        s += v[i];
        n += 1;
    }
    if n == 0 {
        f64::NAN
    } else {
        s / n as f64
    }
}

/// The smallest value in the window; NaN (null in summary.json, "-" in the
/// tables) if the run did not reach it (`--duration`).
fn min_over(t: &[f64], v: &[f64], window: (f64, f64)) -> f64 {
    indices(t, window).map(|i| v[i]).reduce(f64::min).unwrap_or(f64::NAN)
}

/// The largest value in the window; NaN if the run did not reach it.
fn max_over(t: &[f64], v: &[f64], window: (f64, f64)) -> f64 {
    indices(t, window).map(|i| v[i]).reduce(f64::max).unwrap_or(f64::NAN)
}

/// A window that holds every sample.
pub const ALL_TIME: (f64, f64) = (f64::NEG_INFINITY, f64::INFINITY);

/// Where the extreme of `v` in the window lies: the first sample of the
/// largest value (`largest`) or of the smallest; `None` if the run did not
/// reach the window.
pub fn extreme_at(t: &[f64], v: &[f64], window: (f64, f64), largest: bool) -> Option<usize> {
    indices(t, window).reduce(|a, i| {
        let better = if largest { v[i] > v[a] } else { v[i] < v[a] };
        if better {
            i
        } else {
            a
        }
    })
}

fn range_over(t: &[f64], v: &[f64], window: (f64, f64)) -> f64 {
    max_over(t, v, window) - min_over(t, v, window)
}

/// The manoeuvre proper: from the start of the acceleration ramp to the
/// end. The lead-in is left out of the extremes and clearance variations:
/// in it the links move to their offset and the car settles at that ride
/// height, which is where the manoeuvre starts from.
pub fn event_window(m: &Maneuver) -> (f64, f64) {
    (m.phase_bounds(Phase::Accelerate).0, f64::INFINITY)
}

/// Time from the start of the acceleration ramp until the speed first
/// reaches the cruise speed (less 0.05 km/h) [s]; NaN if it never does.
pub fn accel_time(m: &Maneuver, d: &RunData) -> f64 {
    let (start, _) = m.phase_bounds(Phase::Accelerate);
    let target = m.cruise_speed_mps - 0.05 / 3.6;
    d.t.iter().zip(&d.speed).find(|(&t, &v)| t >= start && v >= target).map(|(&t, _)| t - start).unwrap_or(f64::NAN)
}

/// Mean deceleration from the start of braking until the car first reaches
/// the end speed (plus 0.05 km/h) [g].
pub fn brake_mean_decel_g(m: &Maneuver, d: &RunData) -> f64 {
    let (start, _) = m.phase_bounds(Phase::Brake);
    let Some(i0) = d.t.iter().position(|&t| t >= start) else { return f64::NAN };
    let target = m.end_speed_mps + 0.05 / 3.6;
    let Some(i1) = (i0..d.len()).find(|&i| d.speed[i] <= target) else { return f64::NAN };
    let dt = d.t[i1] - d.t[i0];
    if dt <= 0.0 {
        return f64::NAN;
    }
    (d.speed[i0] - d.speed[i1]) / dt / 9.80665
}

/// A link counts as generating when the strut drives it against its
/// drive's torque with more than this power [W]. Below it, a link held at
/// rest jitters between the modes (the preset's P_th of eq. 7 is 20 W too).
pub const GENERATING_MIN_W: f64 = 20.0;

/// The highest |link speed| at which any link returned more than
/// [`GENERATING_MIN_W`] [rad/s]: torque held over the period ending at t_k
/// times the speed at t_k; 0 if none did (passive, or no regeneration).
pub fn generating_speed_max(d: &RunData) -> f64 {
    let mut w_max = 0.0f64;
    for (torque, speed) in d.link_torque.iter().zip(&d.link_speed) {
        for (t, w) in torque.iter().zip(speed) {
            if t * w < -GENERATING_MIN_W {
                w_max = w_max.max(w.abs());
            }
        }
    }
    w_max
}

/// Seconds during which any corner's |link torque| exceeded `t_cont`
/// [N m]: (in all, while |a_x| <= 1 g). The torque at index k is the one
/// held over the period ending at t_k, decided by the drives from the
/// sample at t_k-1: its a_x is the one the limits saw.
pub fn torque_over(d: &RunData, t_cont: f64) -> (f64, f64) {
    let (mut all, mut low) = (0.0, 0.0);
    for k in 1..d.len() {
        let dt = d.t[k] - d.t[k - 1];
        if d.link_torque.iter().any(|v| !v.is_empty() && v[k].abs() > t_cont) {
            all += dt;
            if d.ax[k - 1].abs() <= 9.80665 {
                low += dt;
            }
        }
    }
    (all, low)
}

/// `link_torque_continuous_nm`: the gearbox's continuous rating (Fig. 16).
pub fn summarize(m: &Maneuver, suspension: &str, d: &RunData, meta: &RunMeta, link_torque_continuous_nm: f64) -> Summary {
    let deg = |v: f64| v.to_degrees();
    let t_end = d.t.last().copied().unwrap_or(0.0);
    let event = event_window(m);
    let accel = steady_window(m, Phase::Accelerate);
    let brake = steady_window(m, Phase::Brake);
    let (b0, b1) = m.phase_bounds(Phase::Brake);
    // The dive peaks during braking or just after the stop (the rebound).
    let brake_peak_window = (b0, b1 + 1.0);
    let (a0, a1) = m.phase_bounds(Phase::Accelerate);
    let power: Vec<f64> = (0..d.len()).map(|k| d.total_dc_power(k)).collect();
    let stop = m.phase_bounds(Phase::Brake).1;
    // One pass over the total DC power of the drives for every power figure.
    let (power_peak, peak_time, peak_away, power_regen, power_mean, hold) = if d.has_drives() && !power.is_empty() {
        let k = extreme_at(&d.t, &power, ALL_TIME, true).unwrap_or(0);
        let away = (0..power.len()).filter(|&k| (d.t[k] - stop).abs() > 0.25).map(|k| power[k]).fold(f64::NEG_INFINITY, f64::max);
        let regen = -power.iter().copied().fold(f64::INFINITY, f64::min);
        let mean = power.iter().sum::<f64>() / power.len() as f64;
        let (l0, l1) = m.phase_bounds(Phase::LeadIn);
        let hold = mean_over(&d.t, &power, (l0 + 0.5 * (l1 - l0), l1)) / 4.0;
        (power[k], (k, d.t[k]), away, regen.max(0.0), mean, hold)
    } else {
        (0.0, (0, 0.0), 0.0, 0.0, 0.0, 0.0)
    };
    let (peak_k, peak_time) = peak_time;
    let at_peak = |v: &[Vec<f64>; 4], scale: f64| std::array::from_fn(|i| v[i].get(peak_k).map_or(0.0, |x| x * scale));
    let power_peak_corners_w = at_peak(&d.dc_power, 1.0);
    let power_peak_link_angles_deg = at_peak(&d.link_angle, 180.0 / std::f64::consts::PI);
    let (over_all, over_low) = torque_over(d, link_torque_continuous_nm);
    let pitch_max_at = extreme_at(&d.t, &d.pitch, event, true);
    let pitch_min_at = extreme_at(&d.t, &d.pitch, event, false);
    // Step 0 is published at t0 itself: no wake-up to measure.
    let rt = if meta.mode == "realtime" && d.wake_late_us.len() > 1 {
        crate::jitter::Latencies::from_samples("plant wake-up", &d.wake_late_us[1..], 1e6 / meta.actuator_rate_hz)
    } else {
        None
    };
    let link_torque_peak = d.link_torque.iter().flat_map(|v| v.iter()).fold(0.0f64, |a, &b| a.max(b.abs()));
    Summary {
        maneuver: m.name.clone(),
        suspension: suspension.to_string(),
        mode: meta.mode.clone(),
        actuator_rate_hz: meta.actuator_rate_hz,
        sim_time_s: t_end,
        wall_time_s: meta.wall_time_s,
        steps: d.len().saturating_sub(1) as u64,
        pitch_max_deg: pitch_max_at.map_or(f64::NAN, |k| deg(d.pitch[k])),
        pitch_min_deg: pitch_min_at.map_or(f64::NAN, |k| deg(d.pitch[k])),
        pitch_max_time_s: pitch_max_at.map_or(f64::NAN, |k| d.t[k]),
        pitch_min_time_s: pitch_min_at.map_or(f64::NAN, |k| d.t[k]),
        pitch_max_phase: pitch_max_at.and_then(|k| m.phase_at(d.t[k])).map(|p| p.name().to_string()),
        pitch_min_phase: pitch_min_at.and_then(|k| m.phase_at(d.t[k])).map(|p| p.name().to_string()),
        pitch_accel_mean_deg: deg(mean_over(&d.t, &d.pitch, accel)),
        pitch_brake_mean_deg: deg(mean_over(&d.t, &d.pitch, brake)),
        pitch_brake_peak_deg: deg(min_over(&d.t, &d.pitch, brake_peak_window)),
        pitch_accel_peak_deg: deg(max_over(&d.t, &d.pitch, (a0, a1))),
        clearance_variation_front_mm: range_over(&d.t, &d.clearance_front, event) * 1e3,
        clearance_variation_rear_mm: range_over(&d.t, &d.clearance_rear, event) * 1e3,
        clearance_variation_front_axle_mm: range_over(&d.t, &d.clearance_front_axle, event) * 1e3,
        clearance_variation_rear_axle_mm: range_over(&d.t, &d.clearance_rear_axle, event) * 1e3,
        power_peak_w: power_peak,
        power_peak_regen_w: power_regen,
        power_peak_time_s: peak_time,
        power_peak_away_from_stop_w: peak_away,
        power_peak_corners_w,
        power_peak_link_angles_deg,
        power_mean_w: power_mean,
        power_hold_per_actuator_w: hold,
        energy_input_j: d.energy_in.last().copied().unwrap_or(0.0),
        energy_error_max_j: d.energy_error.iter().fold(0.0f64, |a, &b| a.max(b.abs())),
        energy_port_residual_max_j: d.port_residual.iter().fold(0.0f64, |a, &b| a.max(b.abs())),
        energy_error_sides_max_j: d
            .energy_error
            .iter()
            .enumerate()
            .map(|(k, &e)| e - d.port_residual.get(k).copied().unwrap_or(0.0))
            .fold(0.0f64, |a, b| a.max(b.abs())),
        accel_time_s: accel_time(m, d),
        brake_mean_decel_g: brake_mean_decel_g(m, d),
        link_torque_peak_nm: link_torque_peak,
        torque_over_continuous_s: over_all,
        torque_over_continuous_below_1g_s: over_low,
        link_speed_generating_max_rad_s: generating_speed_max(d),
        samples_expected: meta.samples_expected,
        samples_recorded: meta.samples_recorded,
        deadline_misses: meta.deadline_misses,
        process_restarts: meta.process_restarts,
        processes_given_up: meta.processes_given_up,
        processes_reset: meta.processes_reset,
        unnotified_samples: meta.unnotified_samples,
        rt_wake_late_p50_us: rt.as_ref().map_or(f64::NAN, |l| l.p50_us),
        rt_wake_late_p99_us: rt.as_ref().map_or(f64::NAN, |l| l.p99_us),
        rt_wake_late_max_us: rt.as_ref().map_or(f64::NAN, |l| l.max_us),
        rt_wake_late_over_one_period: rt.as_ref().map_or(f64::NAN, |l| l.over_one_period),
        realtime: meta.rt.clone(),
        external: meta.external.clone(),
        supervisor_answer_p50_us: meta.supervisor_answer_us.map_or(f64::NAN, |a| a[0]),
        supervisor_answer_p99_us: meta.supervisor_answer_us.map_or(f64::NAN, |a| a[1]),
        supervisor_answer_max_us: meta.supervisor_answer_us.map_or(f64::NAN, |a| a[2]),
        drive_answer_us: meta.drive_answer_us.clone(),
        remote: meta.remote.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m1() -> Maneuver {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../config/maneuvers/m1.toml");
        Maneuver::load(&path).unwrap()
    }

    /// A run that follows the reference exactly, with a known pitch shape.
    fn ideal(m: &Maneuver) -> RunData {
        let mut d = RunData::default();
        let n = (m.duration() * 100.0) as usize;
        for k in 0..=n {
            let t = k as f64 * 0.01;
            let r = m.reference(t);
            d.t.push(t);
            d.speed.push(r.speed_mps);
            d.speed_ref.push(r.speed_mps);
            d.ax.push(r.accel_mps2);
            d.pitch.push(0.001 * r.accel_mps2);
            d.clearance_front.push(0.1 + 0.001 * r.accel_mps2);
            d.clearance_rear.push(0.1);
            d.clearance_front_axle.push(0.1);
            d.clearance_rear_axle.push(0.1);
            d.energy_in.push(t);
            d.energy_out.push(0.0);
            d.energy_sys_delta.push(t);
            d.energy_error.push(if k == 10 { -2.5 } else { 0.0 });
        }
        d
    }

    /// E_err splits into the coupling residual and the sides' own balance.
    #[test]
    fn the_coupling_residual_is_taken_out_of_the_sides_balance() {
        let m = m1();
        let mut d = ideal(&m);
        d.energy_error = d.t.iter().map(|t| 0.5 * t + if *t == 1.0 { 0.25 } else { 0.0 }).collect();
        d.port_residual = d.t.iter().map(|t| 0.5 * t).collect();
        let s = summarize(&m, "savgs", &d, &RunMeta::default(), 93.0);
        let t_end = *d.t.last().unwrap();
        assert!((s.energy_error_max_j - 0.5 * t_end).abs() < 1e-9, "{}", s.energy_error_max_j);
        assert!((s.energy_port_residual_max_j - 0.5 * t_end).abs() < 1e-9);
        assert!((s.energy_error_sides_max_j - 0.25).abs() < 1e-9, "{}", s.energy_error_sides_max_j);
    }

    #[test]
    fn summary_of_an_ideal_run() {
        let m = m1();
        let d = ideal(&m);
        let s = summarize(&m, "passive", &d, &RunMeta::default(), 93.0);
        assert!((s.accel_time_s - 6.5).abs() < 0.02, "{}", s.accel_time_s);
        assert!((s.brake_mean_decel_g - 1.1).abs() < 0.01, "{}", s.brake_mean_decel_g);
        let a_up: f64 = (100.0 / 3.6) / 6.5;
        assert!((s.pitch_accel_mean_deg - (0.001 * a_up).to_degrees()).abs() < 1e-9);
        assert!((s.pitch_brake_mean_deg - (-0.001 * 1.1 * 9.80665f64).to_degrees()).abs() < 1e-9);
        assert_eq!(s.energy_error_max_j, 2.5);
        // No coupling residual: all of E_err is the sides' own.
        assert_eq!(s.energy_error_sides_max_j, 2.5);
        assert!((s.clearance_variation_front_mm - 0.001 * (a_up + 1.1 * 9.80665) * 1e3).abs() < 1e-6);
        assert_eq!(s.power_peak_w, 0.0);
        // Pitch follows a_x: its largest value is the first sample of the
        // acceleration ramp (t = 1.0 s), its smallest the first of braking.
        let (b0, _) = m.phase_bounds(Phase::Brake);
        assert!((s.pitch_max_time_s - 1.0).abs() < 0.011, "{}", s.pitch_max_time_s);
        assert!((s.pitch_min_time_s - b0).abs() < 0.011, "{} vs {b0}", s.pitch_min_time_s);
        assert_eq!(s.pitch_max_phase.as_deref(), Some("accelerate"));
        assert_eq!(s.pitch_min_phase.as_deref(), Some("brake"));
    }

    #[test]
    fn an_extreme_in_the_cruise_is_placed_there() {
        let m = m1();
        let mut d = ideal(&m);
        let (c0, c1) = m.phase_bounds(Phase::Cruise);
        let k = d.t.iter().position(|&t| t >= 0.5 * (c0 + c1)).unwrap();
        d.pitch[k] = -1.0;
        let s = summarize(&m, "passive", &d, &RunMeta::default(), 93.0);
        assert_eq!(s.pitch_min_time_s, d.t[k]);
        assert_eq!(s.pitch_min_phase.as_deref(), Some("cruise"));
        // A run cut short of the manoeuvre proper has no extremes at all.
        let short = RunData { t: vec![0.0, 0.5], pitch: vec![0.0, 0.1], ..Default::default() };
        let s = summarize(&m, "passive", &short, &RunMeta::default(), 93.0);
        assert!(s.pitch_max_time_s.is_nan() && s.pitch_max_phase.is_none());
    }

    #[test]
    fn torque_over_the_continuous_rating_is_timed_and_split_at_1g() {
        let mut d = RunData::default();
        for k in 0..11 {
            d.t.push(k as f64 * 0.1);
            // Above 1 g from k = 8 on: decides the torques from k = 9 on.
            d.ax.push(if k >= 8 { -10.5 } else { -5.0 });
        }
        d.link_torque[2] = (0..11).map(|k| if k == 3 || k == 9 { -120.0 } else { 50.0 }).collect();
        let (all, low) = torque_over(&d, 93.0);
        assert!((all - 0.2).abs() < 1e-12 && (low - 0.1).abs() < 1e-12, "{all} {low}");
    }

    #[test]
    fn steady_windows_sit_inside_their_phases() {
        let m = m1();
        for p in [Phase::Accelerate, Phase::Brake] {
            let (a, b) = m.phase_bounds(p);
            let (wa, wb) = steady_window(&m, p);
            assert!(a < wa && wa < wb && wb < b);
        }
    }
}
