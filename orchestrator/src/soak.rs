//! `savgs fault --soak N --seed S`: N faults (the --signal) in one run, at
//! seeded random times and targets (the four drives and the supervisor),
//! each target restarted every time. In lock-step every fault runs in
//! simulated time (`--restart-after`). From the log: each fault's detection
//! latency (periods from the target's last answer to the first step the
//! plant ran without it) and rejoin time (periods until its next
//! incarnation served again), and their percentiles. Outputs fault.md and
//! fault.json.

use crate::cli::{FaultArgs, Mode};
use crate::commands::{write_json, RunSetup};
use crate::error::Error;
use crate::fault::{read_plant, run_one, safe_state_name, Plant, DEFAULT_RESTART_AFTER_S};
use crate::paths;
use crate::runner::Fault;
use crate::table::Table;
use indicatif::ProgressBar;
use rand::{RngExt, SeedableRng};
use savgs_ipc_types::{SenderId, LINK_TORQUE, LINK_UNPOWERED};
use serde::Serialize;
use std::path::Path;

/// The soak's targets.
const TARGETS: [SenderId; 5] = [SenderId::DriveFL, SenderId::DriveFR, SenderId::DriveRL, SenderId::DriveRR, SenderId::Supervisor];

/// The first and the last this long of the run get no fault [s].
const MARGIN_S: f64 = 0.5;

/// The shortest time between two faults [s]: a restart in real time takes
/// some 50-150 ms of wall-clock time on a 2-core machine (docs/faults.md),
/// more under load.
const MIN_SPACING_S: f64 = 0.5;

/// One fault of the soak.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct SoakFault {
    pub target: String,
    /// The fault's step (`--at` of a single fault) [s].
    pub at_s: f64,
    pub at_step: u64,
    /// The incarnation hit: the one that served at the fault's step.
    pub incarnation: u32,
    pub last_answer_step: Option<u64>,
    pub lost_from_step: Option<u64>,
    pub back_from_step: Option<u64>,
    /// lost_from_step - last_answer_step [periods].
    pub detection_periods: Option<u64>,
    /// back_from_step - lost_from_step [periods].
    pub rejoin_periods: Option<u64>,
    /// The same span in wall-clock time from the plant's send times [ms].
    pub rejoin_wall_ms: Option<f64>,
}

/// p50, p90 and the largest value (nearest rank).
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Percentiles {
    pub p50: f64,
    pub p90: f64,
    pub max: f64,
}

fn percentiles(mut v: Vec<f64>) -> Option<Percentiles> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let rank = |q: f64| v[((q * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1];
    Some(Percentiles { p50: rank(0.5), p90: rank(0.9), max: v[v.len() - 1] })
}

/// fault.json of a soak.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct SoakReport {
    pub mode: String,
    pub signal: String,
    pub suspension: String,
    pub actuator_rate_hz: f64,
    pub seed: u64,
    pub faults_requested: u32,
    /// Lock-step: the outage of each fault in simulated time [s].
    pub restart_after_s: Option<f64>,
    pub safe_state: String,
    pub faults: Vec<SoakFault>,
    /// Faults whose loss the plant log shows, and after which the next
    /// incarnation served again.
    pub detected: usize,
    pub rejoined: usize,
    pub detection_periods: Option<Percentiles>,
    pub detection_ms: Option<Percentiles>,
    pub rejoin_periods: Option<Percentiles>,
    pub rejoin_ms: Option<Percentiles>,
    pub rejoin_wall_ms: Option<Percentiles>,
    pub process_restarts: u64,
    pub processes_reset: u64,
    pub samples_expected: u64,
    pub samples_recorded: u64,
    /// Largest |pitch - pitch of the fault-free run| over the run [deg].
    pub pitch_deviation_max_deg: f64,
}

/// The seeded schedule: fault i in the i-th of n equal slots of the run
/// less its margins, at a random step of the slot's first half, at a
/// random target.
pub fn schedule(n: u32, seed: u64, duration_s: f64, rate: f64) -> Result<Vec<(SenderId, u64)>, String> {
    let slot = (duration_s - 2.0 * MARGIN_S) / n as f64;
    // Two faults are at least half a slot apart.
    if n == 0 || slot < 2.0 * MIN_SPACING_S {
        return Err(format!(
            "{n} faults in {} s: at least one, and at most one per {MIN_SPACING_S} s after the first and before the last {MARGIN_S} s (raise --duration)",
            savgs_config::num(duration_s)
        ));
    }
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    Ok((0..n)
        .map(|i| {
            let t = MARGIN_S + slot * (i as f64 + rng.random_range(0.0..0.5));
            (TARGETS[rng.random_range(0..TARGETS.len())], (t * rate).round() as u64)
        })
        .collect())
}

/// The figures of the fault at step `at` of `target`, from the logs.
fn measure(plant: &Plant, log: &Path, target: SenderId, at: u64, rate: f64) -> Result<SoakFault, Error> {
    let stream = match target.corner_index() {
        Some(c) => format!("drive-{}", savgs_config::Corner::ALL[c].name()),
        None => "supervisor".to_string(),
    };
    let t = savgs_logger::read_stream(log, &stream).map_err(|e| Error::Log { path: log.to_path_buf(), message: format!("{stream}: {e}") })?;
    let inc = t.u32("incarnation").ok_or_else(|| Error::Log { path: log.to_path_buf(), message: format!("{stream}: no column incarnation") })?;
    let steps = t.steps();
    // The incarnation that served at the fault's step, and its last answer.
    let row = steps.iter().rposition(|&k| k <= at);
    let incarnation = row.map_or(0, |r| inc[r]);
    let last = steps.iter().zip(inc).filter(|(_, &i)| i == incarnation).map(|(&k, _)| k).max();
    let (mut lost, mut back) = (None, None);
    if let Some(last) = last {
        let start = plant.steps.iter().position(|&s| s > last).unwrap_or(plant.steps.len());
        let n = plant.steps.len();
        match target.corner_index() {
            Some(c) => {
                lost = (start..n).find(|&r| plant.link_drive[c][r] == LINK_UNPOWERED);
                back = lost.and_then(|l| (l..n).find(|&r| plant.link_drive[c][r] == LINK_TORQUE && plant.drive_incarnation[c][r] > incarnation));
            }
            None => {
                lost = (start..n).find(|&r| !plant.reference_valid[r]);
                back = lost.and_then(|l| (l..n).find(|&r| plant.reference_valid[r]));
            }
        }
    }
    let step = |r: Option<usize>| r.map(|r| plant.steps[r]);
    Ok(SoakFault {
        target: target.name().into(),
        at_s: at as f64 / rate,
        at_step: at,
        incarnation,
        last_answer_step: last,
        lost_from_step: step(lost),
        back_from_step: step(back),
        detection_periods: step(lost).zip(last).map(|(l, k)| l - k),
        rejoin_periods: step(lost).zip(step(back)).map(|(l, b)| b - l),
        rejoin_wall_ms: lost.zip(back).map(|(l, b)| plant.send_ns[b].saturating_sub(plant.send_ns[l]) as f64 * 1e-6),
    })
}

fn report_md(r: &SoakReport) -> String {
    let opt = |v: Option<u64>| v.map_or("-".to_string(), |v| v.to_string());
    let mut s = format!(
        "# Fault soak: {} faults ({}), seed {}\n\nCase {} in {} mode; each target restarted every time{}; a fault-free in-process run of the same case is the reference.\n\n",
        r.faults_requested,
        r.signal,
        r.seed,
        r.suspension,
        r.mode,
        r.restart_after_s.map_or(String::new(), |s| format!(", after {} s of simulated time (`--restart-after`)", savgs_config::num(s)))
    );
    let mut t = Table::new(&[
        "target",
        "fault at step",
        "incarnation hit",
        "last answer",
        "lost from",
        "served again from",
        "detection [periods]",
        "rejoin [periods]",
    ]);
    for f in &r.faults {
        t.row([
            f.target.clone(),
            f.at_step.to_string(),
            f.incarnation.to_string(),
            opt(f.last_answer_step),
            opt(f.lost_from_step),
            opt(f.back_from_step),
            opt(f.detection_periods),
            opt(f.rejoin_periods),
        ]);
    }
    s += &t.markdown();
    let p = |v: Option<Percentiles>| v.map_or("- | - | -".to_string(), |p| format!("{:.1} | {:.1} | {:.1}", p.p50, p.p90, p.max));
    s += &format!(
        "\nDetected {} of {}, rejoined {} of {}.\n\n| | p50 | p90 | max |\n|---|---|---|---|\n| detection latency [ms of simulated time] | {} |\n| rejoin time [ms of simulated time] | {} |\n| rejoin time [ms of wall-clock time] | {} |\n\n",
        r.detected,
        r.faults.len(),
        r.rejoined,
        r.faults.len(),
        p(r.detection_ms),
        p(r.rejoin_ms),
        p(r.rejoin_wall_ms)
    );
    s += &format!(
        "Samples recorded {} of {} (the rest are the gaps the manifest lists). Largest pitch deviation from the fault-free run: {:.3} deg. Process restarts: {}; resets: {}.\n",
        r.samples_recorded, r.samples_expected, r.pitch_deviation_max_deg, r.process_restarts, r.processes_reset
    );
    s
}

/// `savgs fault --soak N`.
pub fn run(args: &FaultArgs, n: u32) -> Result<(), Error> {
    if args.mode == Mode::InProcess {
        return Err(Error::Argument { arg: "--soak", message: "a soak needs the processes: --mode lockstep or realtime".into() });
    }
    if args.compare_safe_states {
        return Err(Error::Argument { arg: "--compare-safe-states", message: "not with --soak".into() });
    }
    if !args.suspension.is_active() {
        return Err(Error::Argument {
            arg: "--suspension",
            message: "passive: no drives and no supervisor to fault; use savgs or savgs-offset".into(),
        });
    }
    let mut setup = RunSetup::load(&args.common, &args.maneuver)?;
    let rate = setup.preset.sim.actuator_rate_hz;
    let total = setup.maneuver.duration();
    let duration = args.duration.unwrap_or(total).min(total);
    let plan = schedule(n, args.seed, duration, rate).map_err(|message| Error::Argument { arg: "--soak", message })?;
    for t in TARGETS {
        let hits = plan.iter().filter(|(x, _)| *x == t).count() as u32;
        if hits > setup.preset.sim.max_restarts {
            return Err(Error::Argument {
                arg: "--soak",
                message: format!(
                    "seed {}: {} is hit {hits} times, past sim.max_restarts = {}: add --set sim.max_restarts={n}",
                    args.seed,
                    t.name(),
                    setup.preset.sim.max_restarts
                ),
            });
        }
    }
    let restart_after = args.restart_after.unwrap_or(DEFAULT_RESTART_AFTER_S);
    let restart_periods = (restart_after * rate).round();
    if !(restart_after.is_finite() && restart_periods >= 1.0 && restart_after < MIN_SPACING_S) {
        return Err(Error::Argument {
            arg: "--restart-after",
            message: format!("{restart_after}: must be at least one period (1/{} s) and below {MIN_SPACING_S} s in a soak", savgs_config::num(rate)),
        });
    }
    let steps = (duration * rate).round() as u64;
    let rt = crate::sched::resolve_for(args.mode, args.processes.sched)?;
    let dir = paths::create_run_dir(args.common.out.as_deref())?;
    setup.snapshot(&dir)?;
    eprintln!(
        "savgs fault --soak {n} --seed {}: {} faults ({}) in {} mode ({}, {steps} steps), beside a fault-free run; run directory {}",
        args.seed,
        n,
        args.signal.name(),
        args.mode.name(),
        args.suspension.name(),
        dir.display()
    );
    let hidden = ProgressBar::hidden();
    let reference = run_one(&setup, args, Mode::InProcess, steps, dir.join("reference"), Vec::new(), None, &hidden)?;
    let faults: Vec<Fault> = plan
        .iter()
        .map(|&(target, at_step)| Fault {
            target,
            signal: args.signal,
            at_step,
            restart_after_periods: (args.mode == Mode::Lockstep).then_some(restart_periods as u64),
        })
        .collect();
    let outcome = run_one(&setup, args, args.mode, steps, dir.join(args.suspension.name()), faults, rt.as_ref(), &hidden)?;
    let plant = read_plant(&outcome.log_dir)?;
    let refp = read_plant(&reference.log_dir)?;
    let mut measured = Vec::new();
    for &(target, at) in &plan {
        measured.push(measure(&plant, &outcome.log_dir, target, at, rate)?);
    }
    let pitch_deviation_max_deg = (0..plant.steps.len())
        .filter_map(|r| refp.steps.get(plant.steps[r] as usize).filter(|&&s| s == plant.steps[r]).map(|&s| (r, s as usize)))
        .map(|(r, q)| (plant.pitch[r] - refp.pitch[q]).abs().to_degrees())
        .fold(0.0, f64::max);
    let ms = 1e3 / rate;
    let of = |f: &dyn Fn(&SoakFault) -> Option<f64>| percentiles(measured.iter().filter_map(f).collect());
    let report = SoakReport {
        mode: args.mode.name().into(),
        signal: args.signal.name().into(),
        suspension: args.suspension.name().into(),
        actuator_rate_hz: rate,
        seed: args.seed,
        faults_requested: n,
        restart_after_s: (args.mode == Mode::Lockstep).then_some(restart_periods / rate),
        safe_state: safe_state_name(&setup.preset.actuator),
        detected: measured.iter().filter(|f| f.lost_from_step.is_some()).count(),
        rejoined: measured.iter().filter(|f| f.back_from_step.is_some()).count(),
        detection_periods: of(&|f| f.detection_periods.map(|v| v as f64)),
        detection_ms: of(&|f| f.detection_periods.map(|v| v as f64 * ms)),
        rejoin_periods: of(&|f| f.rejoin_periods.map(|v| v as f64)),
        rejoin_ms: of(&|f| f.rejoin_periods.map(|v| v as f64 * ms)),
        rejoin_wall_ms: of(&|f| f.rejoin_wall_ms),
        faults: measured,
        process_restarts: outcome.meta.process_restarts,
        processes_reset: outcome.meta.processes_reset,
        samples_expected: outcome.meta.samples_expected,
        samples_recorded: outcome.meta.samples_recorded,
        pitch_deviation_max_deg,
    };
    write_json(&dir.join("fault.json"), &report)?;
    let md = report_md(&report);
    std::fs::write(dir.join("fault.md"), &md).map_err(Error::io(dir.join("fault.md")))?;
    println!("{md}");
    println!("run directory: {}", dir.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_schedule_is_seeded_spaced_and_refuses_a_crowd() {
        let a = schedule(10, 7, 13.5, 1000.0).unwrap();
        assert_eq!(a, schedule(10, 7, 13.5, 1000.0).unwrap(), "the same seed, the same schedule");
        assert_ne!(a, schedule(10, 8, 13.5, 1000.0).unwrap());
        assert!(a.windows(2).all(|w| w[1].1 >= w[0].1 + 500), "{a:?}");
        assert!(a.first().unwrap().1 >= 500 && a.last().unwrap().1 <= 13000, "{a:?}");
        assert!(schedule(30, 7, 13.5, 1000.0).is_err());
        assert!(schedule(0, 7, 13.5, 1000.0).is_err());
    }

    #[test]
    fn nearest_rank_percentiles() {
        let p = percentiles((1..=10).map(f64::from).collect()).unwrap();
        assert_eq!((p.p50, p.p90, p.max), (5.0, 9.0, 10.0));
        assert_eq!(percentiles(Vec::new()), None);
    }
}
