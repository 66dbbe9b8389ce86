//! `savgs fault`: fault injection. One case runs through the processes
//! while the orchestrator kills (SIGKILL) or hangs (SIGSTOP) a drive or the
//! supervisor at a given simulated time; the same case runs fault-free in
//! process beside it. From the two logs: when the target last answered,
//! when the plant declared it lost (the fail-safe reversion: an unpowered
//! corner, or references no longer valid), when its next incarnation took
//! over, how far the link reverted meanwhile, and what the fault cost in
//! pitch. Outputs fault.md, fault.json and fig-fault.{png,svg}.

use crate::cli::{FaultArgs, Mode};
use crate::commands::{run_and_summarize, stop_flag, write_json, RunSetup};
use crate::error::Error;
use crate::paths;
use crate::plot::{self, Cell, Line, Panel, Style};
use crate::runner::{CaseOutcome, CaseSpec, Fault};
use crate::table::Table;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use savgs_exchange::SimFault;
use savgs_ipc_types::{SenderId, LINK_TORQUE, LINK_UNPOWERED};
use serde::Serialize;
use std::path::Path;
use std::sync::atomic::Ordering;

/// `--restart-after` by default [s]: a little longer than a drive
/// process's restart takes in wall-clock time (43 to 82 periods at 1 kHz
/// in real-time kills, docs/faults.md), so that the outage in simulated
/// time is a realistic one.
pub const DEFAULT_RESTART_AFTER_S: f64 = 0.1;

/// What the fault did, from the logs (fault.json).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct FaultReport {
    /// `drive RL`, `supervisor`.
    pub target: String,
    pub signal: String,
    pub mode: String,
    pub suspension: String,
    pub actuator_rate_hz: f64,
    /// `--at` [s].
    pub requested_at_s: f64,
    /// Lock-step and in-process: the outage in simulated time
    /// (`--restart-after`, in whole periods) [s]; None in real time, where
    /// the restart takes what it takes in wall-clock time.
    pub restart_after_s: Option<f64>,
    /// The plant's last reported step when the signal went out.
    pub signal_sent_after_step: u64,
    /// The last step the target's first incarnation answered.
    pub last_answer_step: u64,
    /// The first plant step that ran without it: the drive's corner
    /// unpowered, or (supervisor) the first step without a valid reference.
    pub lost_from_step: Option<u64>,
    /// lost_from_step - last_answer_step: how long the plant held on to the
    /// silent process's last output (1 is the normal next step).
    pub periods_to_loss: Option<u64>,
    /// The first plant step served by the next incarnation again (its
    /// torque applied, or a valid reference).
    pub back_from_step: Option<u64>,
    /// back_from_step - lost_from_step.
    pub lost_periods: Option<u64>,
    /// The same span in wall-clock time, from the plant's send times [ms]
    /// (in lock-step the plant does not wait for a lost process, so this is
    /// how fast the pipeline ran meanwhile, not simulated time).
    pub lost_wall_ms: Option<f64>,
    /// Drive faults: the target corner's link angle when it was lost and
    /// when it was taken back [deg]; the spring reverts it towards 0.
    pub link_angle_at_loss_deg: Option<f64>,
    pub link_angle_at_return_deg: Option<f64>,
    /// Drive faults: the most negative rotation of the target's link from
    /// the loss until it is taken back (or the end) [deg].
    pub link_min_after_loss_deg: Option<f64>,
    /// Drive faults: time from the loss until the link stays within 5 deg
    /// of rotation 0 while unpowered [s] (None: taken back, or the run
    /// ended, before it settled).
    pub settle_5deg_s: Option<f64>,
    /// The same, predicted by the design model of docs/safe-state.md from
    /// the corner's state at the loss (the link alone, released at rest).
    pub settle_predicted_s: Option<f64>,
    /// `actuator.toml` `safe_state` (with its resistance).
    pub safe_state: String,
    /// `--compare-safe-states`: the outage replayed in process without
    /// restart with each safe state.
    pub safe_state_comparison: Option<Vec<SafeStateRun>>,
    /// Largest |pitch(fault) - pitch(fault-free reference)| from the loss
    /// to the end, and when [deg, s]. In real time this holds what the
    /// run's deadline misses cost as well (the reference misses none).
    pub pitch_deviation_max_deg: f64,
    pub pitch_deviation_max_at_s: f64,
    /// The same from the loss until 0.5 s after the target serves again
    /// (to the end if it never does): what the outage itself cost [deg].
    pub pitch_deviation_outage_deg: f64,
    /// From the case's supervision.
    pub process_restarts: u64,
    pub processes_reset: u64,
    /// `--target` with several: the figures of the others (the ones above
    /// are the first target's; the pitch is the car's).
    pub also_targets: Vec<TargetFigures>,
}

/// One more target's figures (see the fields of [`FaultReport`] of the
/// same names).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct TargetFigures {
    pub target: String,
    pub last_answer_step: u64,
    pub lost_from_step: Option<u64>,
    pub periods_to_loss: Option<u64>,
    pub back_from_step: Option<u64>,
    pub lost_periods: Option<u64>,
    pub link_angle_at_loss_deg: Option<f64>,
    pub link_angle_at_return_deg: Option<f64>,
    pub link_min_after_loss_deg: Option<f64>,
}

/// One safe state's reversion in `--compare-safe-states`.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct SafeStateRun {
    pub safe_state: String,
    pub link_min_after_loss_deg: f64,
    pub settle_5deg_s: Option<f64>,
    pub settle_predicted_s: Option<f64>,
    pub pitch_deviation_max_deg: f64,
}

/// Rows of a stream by step: the plant logs every step, so row k is step k
/// in lock-step; in real time a row is looked up by its step all the same.
pub(crate) struct Plant {
    pub(crate) steps: Vec<u64>,
    pub(crate) t: Vec<f64>,
    pub(crate) send_ns: Vec<u64>,
    pub(crate) pitch: Vec<f64>,
    pub(crate) link_angle: [Vec<f64>; 4],
    pub(crate) strut_force: [Vec<f64>; 4],
    pub(crate) wishbone_angle: [Vec<f64>; 4],
    pub(crate) link_drive: [Vec<u32>; 4],
    pub(crate) drive_incarnation: [Vec<u32>; 4],
    pub(crate) reference_valid: Vec<bool>,
}

fn log_err(path: &Path, message: String) -> Error {
    Error::Log { path: path.to_path_buf(), message }
}

pub(crate) fn read_plant(log: &Path) -> Result<Plant, Error> {
    let t = savgs_logger::read_stream(log, "plant").map_err(|e| log_err(log, format!("plant: {e}")))?;
    let col = |name: &str| log_err(log, format!("plant: no column {name}"));
    let f = |name: &str| t.f64(name).map(<[f64]>::to_vec).ok_or_else(|| col(name));
    let u = |name: &str| t.u32(name).map(<[u32]>::to_vec).ok_or_else(|| col(name));
    // One column per corner: `pattern` with {} the corner (fl fr rl rr).
    fn corners<T>(pattern: &str, read: impl Fn(&str) -> Result<Vec<T>, Error>) -> Result<[Vec<T>; 4], Error> {
        let [a, b, c, d] = ["fl", "fr", "rl", "rr"].map(|c| read(&pattern.replace("{}", c)));
        Ok([a?, b?, c?, d?])
    }
    Ok(Plant {
        steps: t.steps().to_vec(),
        t: f("sim_time_s")?,
        send_ns: t.u64("send_time_ns").map(<[u64]>::to_vec).ok_or_else(|| col("send_time_ns"))?,
        pitch: f("pitch_rad")?,
        link_angle: corners("link_angle_{}_rad", f)?,
        strut_force: corners("strut_force_{}_n", f)?,
        wishbone_angle: corners("wishbone_angle_{}_rad", f)?,
        link_drive: corners("link_drive_{}", u)?,
        drive_incarnation: corners("drive_incarnation_{}", u)?,
        reference_valid: t.bool("reference_valid").map(<[bool]>::to_vec).ok_or_else(|| col("reference_valid"))?,
    })
}

/// The last step `stream` sent as its first incarnation.
fn last_answer(log: &Path, stream: &str) -> Result<u64, Error> {
    let t = savgs_logger::read_stream(log, stream).map_err(|e| log_err(log, format!("{stream}: {e}")))?;
    let inc = t.u32("incarnation").ok_or_else(|| log_err(log, format!("{stream}: no column incarnation")))?;
    t.steps()
        .iter()
        .zip(inc)
        .filter(|(_, &i)| i == 1)
        .map(|(&k, _)| k)
        .max()
        .ok_or_else(|| log_err(log, format!("{stream}: its first incarnation sent nothing")))
}

/// How long after the target is served again the pitch deviation still
/// counts as the outage's own ([`FaultReport::pitch_deviation_outage_deg`]) [s]:
/// a few of the body's pitch periods (about 1.5 Hz).
const OUTAGE_TAIL_S: f64 = 0.5;

/// What the fault cost in pitch against the fault-free reference.
struct PitchCost {
    /// Largest deviation from the loss to the end, and when [deg, s].
    max_deg: f64,
    max_at_s: f64,
    /// Largest deviation from the loss to OUTAGE_TAIL_S after the return [deg].
    outage_deg: f64,
}

/// The fault's figures from the fault run's and the reference run's plant
/// logs. `last` is the target's last answer as its first incarnation.
fn measure(plant: &Plant, reference: &Plant, target: SenderId, last: u64, rate: f64) -> (Option<usize>, Option<usize>, PitchCost) {
    let first_row_after = |k: u64| plant.steps.iter().position(|&s| s > k);
    let start = first_row_after(last).unwrap_or(plant.steps.len());
    let (lost, back) = match target.corner_index() {
        Some(c) => {
            let lost = (start..plant.steps.len()).find(|&r| plant.link_drive[c][r] == LINK_UNPOWERED);
            let back =
                lost.and_then(|l| (l..plant.steps.len()).find(|&r| plant.link_drive[c][r] == LINK_TORQUE && plant.drive_incarnation[c][r] >= 2));
            (lost, back)
        }
        None => {
            let lost = (start..plant.steps.len()).find(|&r| !plant.reference_valid[r]);
            let back = lost.and_then(|l| (l..plant.steps.len()).find(|&r| plant.reference_valid[r]));
            (lost, back)
        }
    };
    // Pitch cost: against the reference run's step of the same index.
    let from = lost.unwrap_or(start);
    let tail_end = back.map_or(u64::MAX, |b| plant.steps[b] + (OUTAGE_TAIL_S * rate).round() as u64);
    let mut cost = PitchCost { max_deg: 0.0, max_at_s: f64::NAN, outage_deg: 0.0 };
    for r in from..plant.steps.len() {
        // The in-process reference logs every step: row k is step k.
        let q = plant.steps[r] as usize;
        if reference.steps.get(q) != Some(&plant.steps[r]) {
            continue;
        }
        let d = (plant.pitch[r] - reference.pitch[q]).abs().to_degrees();
        if d > cost.max_deg {
            (cost.max_deg, cost.max_at_s) = (d, plant.t[r]);
        }
        if plant.steps[r] <= tail_end {
            cost.outage_deg = cost.outage_deg.max(d);
        }
    }
    (lost, back, cost)
}

/// How an unpowered link reverted: its most negative rotation, when it
/// settled within 5 deg of 0, and the design model's prediction.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Reversion {
    min_deg: f64,
    settle_s: Option<f64>,
    predicted_s: Option<f64>,
}

/// The reversion of corner `c` lost at row `lost` and (maybe) taken back
/// at row `back`.
fn reversion(
    preset: &savgs_config::Preset,
    maneuver: &savgs_config::Maneuver,
    plant: &Plant,
    c: usize,
    lost: usize,
    back: Option<usize>,
) -> Result<Reversion, Error> {
    use savgs_plant::safe_state::{predicted_settle_s, settle_time, LinkAlone, SafeCircuit, SETTLE_BAND_RAD};
    let end = back.unwrap_or(plant.steps.len());
    let angles = &plant.link_angle[c][lost..end];
    let min_deg = angles.iter().copied().fold(f64::INFINITY, f64::min).to_degrees();
    // The loss is the last sample that still had the drive's torque applied
    // over its period: the link is unpowered from the row before `lost`.
    let from = lost.saturating_sub(1);
    let dt = 1.0 / preset.sim.actuator_rate_hz;
    let settle_s = settle_time(&plant.link_angle[c][from..end], dt, 0.0, SETTLE_BAND_RAD);
    let model_plant = savgs_plant::Plant::new(preset, maneuver).map_err(|e| Error::Case { case: "fault".into(), message: format!("plant: {e}") })?;
    let theta = plant.link_angle[c][from];
    let link = LinkAlone::from_model(model_plant.model(), c, plant.wishbone_angle[c][from], plant.strut_force[c][from]);
    let predicted_s = predicted_settle_s(&link, &SafeCircuit::from_actuator(&preset.actuator), theta);
    Ok(Reversion { min_deg, settle_s, predicted_s })
}

/// `braking-resistor 12 ohm`, `short-circuit`, `open-phases`.
pub(crate) fn safe_state_name(a: &savgs_config::actuator::Actuator) -> String {
    use savgs_config::actuator::SafeState;
    match a.safe_state {
        SafeState::OpenPhases => "open-phases".into(),
        SafeState::ShortCircuit => "short-circuit".into(),
        SafeState::BrakingResistor => format!("braking-resistor {} ohm", savgs_config::num(a.braking_resistance_ohm)),
    }
}

fn report_md(r: &FaultReport) -> String {
    let opt = |v: Option<u64>| v.map_or("-".to_string(), |v| v.to_string());
    let ms = |v: Option<u64>| v.map_or("-".to_string(), |v| format!("{:.1}", v as f64 * 1e3 / r.actuator_rate_hz));
    let deg = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.1}"));
    let what_lost = if r.target == "supervisor" {
        "references not valid (the drives ramp towards rotation 0)"
    } else {
        "corner unpowered (the spring reverts the link)"
    };
    let mut s = format!(
        "# Fault injection: {} to {}\n\nCase {} in {} mode; the signal was sent after plant step {} (requested at {} s); a fault-free in-process run of the same case is the reference.\n\n",
        r.signal, r.target, r.suspension, r.mode, r.signal_sent_after_step, r.requested_at_s
    );
    if let Some(after) = r.restart_after_s {
        s += &format!(
            "The fault ran in simulated time (`--restart-after {}`: {} periods): the target's last answer was the step of --at, and the plant waited in wall-clock time, at no simulated time, for the kill and for the next incarnation.\n\n",
            savgs_config::num(after),
            (after * r.actuator_rate_hz).round()
        );
    }
    let mut t = Table::new(&["", "step", "simulated time after the last answer"]);
    t.row(["last answer of incarnation 1".to_string(), r.last_answer_step.to_string(), "0 ms".into()]);
    t.row([format!("{what_lost} from"), opt(r.lost_from_step), format!("{} ms ({} periods)", ms(r.periods_to_loss), opt(r.periods_to_loss))]);
    let back_after = r.back_from_step.map(|b| b - r.last_answer_step);
    t.row(["incarnation 2 takes over from".to_string(), opt(r.back_from_step), format!("{} ms", ms(back_after))]);
    s += &t.markdown();
    if !r.also_targets.is_empty() {
        s += "\nHit at the same step:\n\n";
        let mut t = Table::new(&["target", "last answer", "lost from", "served again from", "lost periods"]);
        for x in &r.also_targets {
            t.row([x.target.clone(), x.last_answer_step.to_string(), opt(x.lost_from_step), opt(x.back_from_step), opt(x.lost_periods)]);
        }
        s += &t.markdown();
    }
    s += &format!(
        "\nLost for {} periods ({} ms of simulated time, {} ms of wall-clock time).\n",
        opt(r.lost_periods),
        ms(r.lost_periods),
        r.lost_wall_ms.map_or("-".to_string(), |v| format!("{v:.1}"))
    );
    if r.link_angle_at_loss_deg.is_some() {
        s += &format!(
            "The link turned from {} deg at the loss to {} deg when it was taken back.\n",
            deg(r.link_angle_at_loss_deg),
            deg(r.link_angle_at_return_deg)
        );
        let secs = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.3}"));
        s += &format!(
            "Safe state {}: the link's most negative rotation while unpowered {} deg; within 5 deg of 0 from {} s after the loss on (design model: {} s).\n",
            r.safe_state,
            deg(r.link_min_after_loss_deg),
            secs(r.settle_5deg_s),
            secs(r.settle_predicted_s)
        );
    }
    if let Some(runs) = &r.safe_state_comparison {
        let secs = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.3}"));
        s += "\nThe outage replayed in process without restart, by safe state (fig-safe-states):\n\n| safe state | most negative rotation [deg] | within 5 deg of 0 after [s] | design model [s] | largest pitch deviation [deg] |\n|---|---|---|---|---|\n";
        for x in runs {
            s += &format!(
                "| {} | {:.1} | {} | {} | {:.3} |\n",
                x.safe_state,
                x.link_min_after_loss_deg,
                secs(x.settle_5deg_s),
                secs(x.settle_predicted_s),
                x.pitch_deviation_max_deg
            );
        }
        s += "\n";
    }
    s += &format!(
        "Largest pitch deviation from the fault-free run: {:.3} deg at t = {:.3} s; over the outage (from the loss until 0.5 s after the return): {:.3} deg.\nProcess restarts: {}; of them resets of a lost process that still ran: {}.\n\nFigure: fig-fault.png / fig-fault.svg. The case's log and events.log are in {}/.\n",
        r.pitch_deviation_max_deg, r.pitch_deviation_max_at_s, r.pitch_deviation_outage_deg, r.process_restarts, r.processes_reset, r.suspension
    );
    s
}

/// fig-fault: for each target, its link angle with the fault and in the
/// fault-free run (a corner's; the front and rear left for the
/// supervisor), its lost span shaded; below, the pitch of both runs with
/// every target's span shaded.
fn figure(dir: &Path, plant: &Plant, reference: &Plant, targets: &[(SenderId, OutageRows)], rate: f64) -> Result<(), Error> {
    let n = plant.steps.len();
    let rate_rows = |s: f64| (s * rate) as usize;
    let lo = targets.iter().map(|(_, (last, _, _))| last.saturating_sub(rate_rows(0.3))).min().unwrap_or(0);
    let hi = targets.iter().map(|(_, (last, lost, back))| back.or(*lost).unwrap_or(*last).saturating_add(rate_rows(1.5)).min(n)).max().unwrap_or(n);
    let window = |p: &Plant, ys: &dyn Fn(&Plant, usize) -> f64| -> Vec<(f64, f64)> {
        (0..p.steps.len()).filter(|&r| p.t[r] >= plant.t[lo] && p.t[r] <= plant.t[hi.saturating_sub(1)]).map(|r| (p.t[r], ys(p, r))).collect()
    };
    let range = |lines: &[Line]| {
        let (mut a, mut b) = (f64::INFINITY, f64::NEG_INFINITY);
        for l in lines {
            for &(_, y) in &l.points {
                a = a.min(y);
                b = b.max(y);
            }
        }
        let m = ((b - a) * 0.08).max(0.05);
        (a - m, b + m)
    };
    let shade = |rows: &OutageRows, y: (f64, f64)| -> Option<Cell> {
        let (_, lost, back) = *rows;
        lost.map(|l| Cell { x: (plant.t[l], plant.t[back.unwrap_or(hi.saturating_sub(1))]), y, rgb: (255, 224, 224) })
    };
    let names = ["FL", "FR", "RL", "RR"];
    let mut panels = Vec::new();
    for (target, rows) in targets {
        let corners: Vec<usize> = match target.corner_index() {
            Some(c) => vec![c],
            None => vec![0, 2],
        };
        let mut angle_lines = Vec::new();
        for (i, &c) in corners.iter().enumerate() {
            angle_lines.push(Line::new(
                format!("link {} with the fault", names[c]),
                window(plant, &|p, r| p.link_angle[c][r].to_degrees()),
                1 + 2 * i,
                Style::Solid,
            ));
            angle_lines.push(Line::new(
                format!("link {} fault-free", names[c]),
                window(reference, &|p, r| p.link_angle[c][r].to_degrees()),
                2 + 2 * i,
                Style::Dashed,
            ));
        }
        let what = if target.corner_index().is_some() { "unpowered" } else { "without valid references" };
        let ya = range(&angle_lines);
        panels.push(Panel {
            title: format!("{}: link angle (shaded: {what})", target.name()),
            x_label: "Time (s)".into(),
            y_label: "Link rotation (deg)".into(),
            lines: angle_lines,
            y_range: Some(ya),
            cells: shade(rows, ya).into_iter().collect(),
        });
    }
    let pitch_lines = vec![
        Line::new("with the fault", window(plant, &|p, r| p.pitch[r].to_degrees()), 1, Style::Solid),
        Line::new("fault-free", window(reference, &|p, r| p.pitch[r].to_degrees()), 2, Style::Dashed),
    ];
    let yp = range(&pitch_lines);
    panels.push(Panel {
        title: "Pitch angle (positive nose-up)".into(),
        x_label: "Time (s)".into(),
        y_label: "Pitch (deg)".into(),
        lines: pitch_lines,
        y_range: Some(yp),
        cells: targets.iter().filter_map(|(_, rows)| shade(rows, yp)).collect(),
    });
    plot::save(&dir.join("fig-fault"), &panels, 900, 360)?;
    Ok(())
}

/// A target's rows in the plant log: its last answer, the first row
/// without it, the first row its next incarnation served.
type OutageRows = (usize, Option<usize>, Option<usize>);

/// The drive's outage replayed in process without restart, once with each
/// safe state; the target's link and the pitch of the three in
/// fig-safe-states.
fn compare_safe_states(
    setup: &RunSetup,
    args: &FaultArgs,
    steps: u64,
    dir: &Path,
    corner: usize,
    at_step: u64,
    reference: &Plant,
) -> Result<Vec<SafeStateRun>, Error> {
    use savgs_config::actuator::SafeState;
    let hidden = ProgressBar::hidden();
    let mut runs = Vec::new();
    let mut link_lines = Vec::new();
    let mut pitch_lines = Vec::new();
    let rate = setup.preset.sim.actuator_rate_hz;
    let t_lo = at_step as f64 / rate - 0.2;
    for (i, s) in [SafeState::OpenPhases, SafeState::ShortCircuit, SafeState::BrakingResistor].into_iter().enumerate() {
        let mut preset = setup.preset.clone();
        preset.actuator.safe_state = s;
        let name = safe_state_name(&preset.actuator);
        let stop = stop_flag();
        let case_dir = dir.join("safe-states").join(name.split(' ').next().unwrap_or("safe-state"));
        let spec = CaseSpec {
            preset: &preset,
            replay: vec![SimFault { target: args.target[0], last_answer_step: at_step, rejoin_step: None }],
            ..CaseSpec::of(setup, args.suspension, Mode::InProcess, steps, case_dir, &hidden, &stop)
        };
        let (outcome, result) = run_and_summarize(setup, &spec)?;
        if outcome.interrupted || stop.load(Ordering::SeqCst) {
            return Err(Error::Interrupted { run_dir: result.case_dir });
        }
        let plant = read_plant(&outcome.log_dir)?;
        let target = args.target[0];
        let (lost, _, cost) = measure(&plant, reference, target, at_step, rate);
        let dev = cost.max_deg;
        let lost = lost.ok_or_else(|| Error::Case { case: name.clone(), message: "the replayed outage left the corner powered".into() })?;
        let r = reversion(&preset, &setup.maneuver, &plant, corner, lost, None)?;
        runs.push(SafeStateRun {
            safe_state: name.clone(),
            link_min_after_loss_deg: r.min_deg,
            settle_5deg_s: r.settle_s,
            settle_predicted_s: r.predicted_s,
            pitch_deviation_max_deg: dev,
        });
        let pts = |ys: &[f64], scale: f64| -> Vec<(f64, f64)> {
            plant.t.iter().zip(ys).filter(|(&t, _)| t >= t_lo).map(|(&t, &y)| (t, y * scale)).collect()
        };
        let deg = 180.0 / std::f64::consts::PI;
        link_lines.push(Line::new(name.clone(), pts(&plant.link_angle[corner], deg), 1 + i, Style::Solid));
        pitch_lines.push(Line::new(name, pts(&plant.pitch, deg), 1 + i, Style::Solid));
    }
    let ref_pitch: Vec<(f64, f64)> =
        reference.t.iter().zip(&reference.pitch).filter(|(&t, _)| t >= t_lo).map(|(&t, &p)| (t, p.to_degrees())).collect();
    pitch_lines.push(Line::new("fault-free", ref_pitch, 4, Style::Dashed));
    let panels = [
        Panel {
            title: format!("{}: link angle, unpowered from {} s without restart, by safe state", args.target[0].name(), savgs_config::num(args.at)),
            x_label: "Time (s)".into(),
            y_label: "Link rotation (deg)".into(),
            lines: link_lines,
            y_range: None,
            cells: Vec::new(),
        },
        Panel {
            title: "Pitch angle (positive nose-up)".into(),
            x_label: "Time (s)".into(),
            y_label: "Pitch (deg)".into(),
            lines: pitch_lines,
            y_range: None,
            cells: Vec::new(),
        },
    ];
    plot::save(&dir.join("fig-safe-states"), &panels, 900, 360)?;
    Ok(runs)
}

#[allow(clippy::too_many_arguments)]
pub(crate) fn run_one(
    setup: &RunSetup,
    args: &FaultArgs,
    mode: Mode,
    steps: u64,
    case_dir: std::path::PathBuf,
    faults: Vec<Fault>,
    rt: Option<&crate::sched::RtPlan>,
    bar: &ProgressBar,
) -> Result<CaseOutcome, Error> {
    let stop = stop_flag();
    let spec = CaseSpec {
        pin_cpu: args.processes.pin_cpu,
        faults,
        rt: rt.cloned(),
        ..CaseSpec::of(setup, args.suspension, mode, steps, case_dir, bar, &stop)
    };
    let (outcome, result) = run_and_summarize(setup, &spec)?;
    if outcome.interrupted || stop.load(Ordering::SeqCst) {
        return Err(Error::Interrupted { run_dir: result.case_dir });
    }
    Ok(outcome)
}

/// `savgs fault`.
pub fn run(args: &FaultArgs) -> Result<(), Error> {
    if let Some(n) = args.soak {
        return crate::soak::run(args, n);
    }
    let in_process = args.mode == Mode::InProcess;
    if args.mode == Mode::Realtime && args.restart_after.is_some() {
        return Err(Error::Argument {
            arg: "--restart-after",
            message:
                "a real-time fault restarts in wall-clock time (as long as the restart takes); use --mode lockstep for an outage in simulated time"
                    .into(),
        });
    }
    for (i, t) in args.target.iter().enumerate() {
        if args.target[..i].contains(t) {
            return Err(Error::Argument { arg: "--target", message: format!("{} named twice", t.name()) });
        }
    }
    if args.compare_safe_states && args.target.len() > 1 {
        return Err(Error::Argument { arg: "--compare-safe-states", message: "replays one drive's outage: give one --target".into() });
    }
    if args.compare_safe_states && args.target.iter().any(|t| t.corner_index().is_none()) {
        return Err(Error::Argument {
            arg: "--compare-safe-states",
            message: "compares the drive's safe states: the target must be a drive (FL FR RL RR), not the supervisor".into(),
        });
    }
    let names: Vec<&str> = args.target.iter().map(|t| t.name()).collect();
    let names = names.join(" and ");
    if !args.suspension.is_active() {
        return Err(Error::Argument {
            arg: "--suspension",
            message: "passive: no drives and no supervisor to fault; use savgs or savgs-offset".into(),
        });
    }
    let mut setup = RunSetup::load(&args.common, &args.maneuver)?;
    let rate = setup.preset.sim.actuator_rate_hz;
    let restart_after = args.restart_after.unwrap_or(DEFAULT_RESTART_AFTER_S);
    let restart_periods = (restart_after * rate).round();
    if !(restart_after.is_finite() && restart_periods >= 1.0) {
        return Err(Error::Argument {
            arg: "--restart-after",
            message: format!("{restart_after}: must be a number of seconds of at least one period (1/{} s)", savgs_config::num(rate)),
        });
    }
    let restart_periods = restart_periods as u64;
    let total = setup.maneuver.duration();
    let duration = args.duration.unwrap_or(args.at + 3.0).min(total);
    if !(args.at.is_finite() && args.at > 0.0) {
        return Err(Error::Argument { arg: "--at", message: format!("{}: must be a positive number of seconds", args.at) });
    }
    if !(duration.is_finite() && duration > args.at + 0.5) {
        return Err(Error::Argument {
            arg: "--duration",
            message: format!(
                "{duration} s: must end at least 0.5 s after the fault (--at {}; the manoeuvre lasts {} s)",
                args.at,
                savgs_config::num(total)
            ),
        });
    }
    let steps = (duration * rate).round() as u64;
    // Before anything is written or started: a refused policy is an error.
    let rt = crate::sched::resolve_for(args.mode, args.processes.sched)?;
    let dir = paths::create_run_dir(args.common.out.as_deref())?;
    setup.snapshot(&dir)?;
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        let b = ProgressBar::with_draw_target(Some(steps), ProgressDrawTarget::stderr());
        b.set_style(ProgressStyle::with_template("{msg:>24} [{bar:40}] {pos}/{len} steps ({elapsed})").expect("template").progress_chars("=> "));
        b
    };
    eprintln!(
        "savgs fault: {} to {} at {} s in {} mode ({}, {steps} steps), beside a fault-free run; run directory {}",
        args.signal.name(),
        names,
        args.at,
        args.mode.name(),
        args.suspension.name(),
        dir.display()
    );
    bar.set_message("fault-free reference");
    let hidden = ProgressBar::hidden();
    let reference = run_one(&setup, args, Mode::InProcess, steps, dir.join("reference"), Vec::new(), None, &hidden)?;
    bar.set_message(format!("{} to {names}", args.signal.name()));
    let at_step = (args.at * rate).round() as u64;
    let faults: Vec<Fault> = args
        .target
        .iter()
        .map(|&target| Fault {
            target,
            signal: args.signal,
            at_step,
            restart_after_periods: (args.mode != Mode::Realtime).then_some(restart_periods),
        })
        .collect();
    let case_dir = dir.join(args.suspension.name());
    let outcome = if in_process {
        let replay = faults.iter().filter_map(|f| f.sim_fault(setup.preset.sim.max_restarts)).collect();
        let stop = stop_flag();
        let spec = CaseSpec { replay, ..CaseSpec::of(&setup, args.suspension, Mode::InProcess, steps, case_dir.clone(), &bar, &stop) };
        let (outcome, result) = run_and_summarize(&setup, &spec)?;
        if outcome.interrupted || stop.load(Ordering::SeqCst) {
            return Err(Error::Interrupted { run_dir: result.case_dir });
        }
        CaseOutcome { fault_sent_after_step: Some(at_step), ..outcome }
    } else {
        run_one(&setup, args, args.mode, steps, case_dir.clone(), faults.clone(), rt.as_ref(), &bar)?
    };
    bar.finish_and_clear();
    let sent = outcome.fault_sent_after_step.ok_or_else(|| Error::Case {
        case: args.suspension.name().into(),
        message: format!(
            "the run ended before the fault's step {at_step} was reported; nothing was injected (the log is in {})",
            outcome.log_dir.display()
        ),
    })?;
    let plant = read_plant(&outcome.log_dir)?;
    let refp = read_plant(&reference.log_dir)?;
    // Each target's figures; the first's fill the report's own fields.
    let mut figures = Vec::new();
    for &target in &args.target {
        let stream = match target.corner_index() {
            Some(c) => format!("drive-{}", savgs_config::Corner::ALL[c].name()),
            None => "supervisor".to_string(),
        };
        let last = last_answer(&outcome.log_dir, &stream)?;
        let (lost, back, cost) = measure(&plant, &refp, target, last, rate);
        let corner = target.corner_index();
        let reversion = match (corner, lost) {
            (Some(c), Some(l)) => Some(reversion(&setup.preset, &setup.maneuver, &plant, c, l, back)?),
            _ => None,
        };
        figures.push((target, last, lost, back, cost, reversion));
    }
    let step = |r: Option<usize>| r.map(|r| plant.steps[r]);
    let also_targets = figures[1..]
        .iter()
        .map(|(target, last, lost, back, _, reversion)| {
            let corner = target.corner_index();
            TargetFigures {
                target: target.name().into(),
                last_answer_step: *last,
                lost_from_step: step(*lost),
                periods_to_loss: step(*lost).map(|l| l - last),
                back_from_step: step(*back),
                lost_periods: step(*lost).zip(step(*back)).map(|(l, b)| b - l),
                link_angle_at_loss_deg: corner.zip(*lost).map(|(c, l)| plant.link_angle[c][l].to_degrees()),
                link_angle_at_return_deg: corner.zip(*back).map(|(c, b)| plant.link_angle[c][b].to_degrees()),
                link_min_after_loss_deg: reversion.map(|r| r.min_deg),
            }
        })
        .collect();
    let last_row_of = |last: u64| plant.steps.iter().position(|&s| s >= last).unwrap_or(0);
    let fig_targets: Vec<(SenderId, OutageRows)> =
        figures.iter().map(|(target, last, lost, back, _, _)| (*target, (last_row_of(*last), *lost, *back))).collect();
    let (target, last, lost, back, cost, reversion) = figures.swap_remove(0);
    let corner = target.corner_index();
    let report = FaultReport {
        target: target.name().into(),
        signal: args.signal.name().into(),
        mode: args.mode.name().into(),
        suspension: args.suspension.name().into(),
        actuator_rate_hz: rate,
        requested_at_s: args.at,
        restart_after_s: faults[0].restart_after_periods.map(|n| n as f64 / rate),
        signal_sent_after_step: sent,
        last_answer_step: last,
        lost_from_step: step(lost),
        periods_to_loss: step(lost).map(|l| l - last),
        back_from_step: step(back),
        lost_periods: step(lost).zip(step(back)).map(|(l, b)| b - l),
        lost_wall_ms: lost.zip(back).map(|(l, b)| plant.send_ns[b].saturating_sub(plant.send_ns[l]) as f64 * 1e-6),
        link_angle_at_loss_deg: corner.zip(lost).map(|(c, l)| plant.link_angle[c][l].to_degrees()),
        link_angle_at_return_deg: corner.zip(back).map(|(c, b)| plant.link_angle[c][b].to_degrees()),
        link_min_after_loss_deg: reversion.map(|r| r.min_deg),
        settle_5deg_s: reversion.and_then(|r| r.settle_s),
        settle_predicted_s: reversion.and_then(|r| r.predicted_s),
        safe_state: safe_state_name(&setup.preset.actuator),
        safe_state_comparison: None,
        pitch_deviation_max_deg: cost.max_deg,
        pitch_deviation_max_at_s: cost.max_at_s,
        pitch_deviation_outage_deg: cost.outage_deg,
        process_restarts: outcome.meta.process_restarts,
        processes_reset: outcome.meta.processes_reset,
        also_targets,
    };
    let mut report = report;
    if let (true, Some(c)) = (args.compare_safe_states, corner) {
        let runs = compare_safe_states(&setup, args, steps, &dir, c, at_step, &refp)?;
        report.safe_state_comparison = Some(runs);
    }
    write_json(&dir.join("fault.json"), &report)?;
    let md = report_md(&report);
    std::fs::write(dir.join("fault.md"), &md).map_err(Error::io(dir.join("fault.md")))?;
    figure(&dir, &plant, &refp, &fig_targets, rate)?;
    println!("{md}");
    println!("run directory: {}", dir.display());
    Ok(())
}
