//! `savgs bench`: throughput side by side, in one run on one machine: the
//! in-process reference run, the lock-step pipeline, and the bare IPC floor
//! (the pipeline's exact exchange with `--null-model`: no physics).

use crate::cli::{BenchArgs, Mode};
use crate::commands::{stop_flag, RunSetup};
use crate::error::Error;
use crate::paths;
use crate::runner::{run_case, CaseSpec};
use crate::table::{num, Table};
use indicatif::ProgressBar;
use savgs_config::Suspension;

#[derive(Debug, Clone, serde::Serialize)]
pub struct BenchRow {
    pub what: String,
    pub steps: u64,
    pub wall_time_s: f64,
    pub steps_per_s: f64,
    /// Simulated seconds per wall-clock second.
    pub real_time_factor: f64,
    /// Actuator rate of the measurement [Hz].
    pub rate_hz: f64,
    /// Peak resident set size [MB]: of this process for the in-process
    /// case; of the largest process of the run for a pipeline case.
    pub peak_rss_mb: f64,
}

/// getrusage's peak resident set size [MB] of this process (`RUSAGE_SELF`)
/// or of its largest waited-for child (`RUSAGE_CHILDREN`).
fn peak_rss_mb(who: libc::c_int) -> f64 {
    // SAFETY: getrusage fills the struct it is given; zeroed is a valid rusage.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    if unsafe { libc::getrusage(who, &mut u) } != 0 {
        return f64::NAN;
    }
    u.ru_maxrss as f64 / 1024.0
}

pub fn run(args: &BenchArgs) -> Result<(), Error> {
    if !(args.seconds.is_finite() && args.seconds > 0.0) {
        return Err(Error::Argument { arg: "--seconds", message: format!("{}: must be positive", args.seconds) });
    }
    let mut common = args.common.clone();
    if let Some(hz) = args.rate {
        let o = format!("sim.actuator_rate_hz={hz}")
            .parse()
            .map_err(|e: savgs_config::ConfigError| Error::Argument { arg: "--rate", message: format!("{hz}: {e}") })?;
        common.set.push(o);
    }
    let mut setup = RunSetup::load(&common, "m1")?;
    let rate = setup.preset.sim.actuator_rate_hz;
    let steps = (args.seconds * rate).round() as u64;
    let dir = paths::create_run_dir(args.common.out.as_deref())?;
    setup.snapshot(&dir)?;
    let stop = stop_flag();
    let bar = ProgressBar::hidden();
    let mut rows = Vec::new();
    let cases: [(&str, Mode, bool); 3] = [
        ("in-process (savgs)", Mode::InProcess, false),
        ("lock-step pipeline (savgs)", Mode::Lockstep, false),
        ("IPC floor (lock-step, --null-model)", Mode::Lockstep, true),
    ];
    for (i, (what, mode, null)) in cases.iter().enumerate() {
        let case_dir = dir.join(format!("case-{i}"));
        std::fs::create_dir_all(&case_dir).map_err(Error::io(&case_dir))?;
        let spec =
            CaseSpec { pin_cpu: args.pin_cpu, null_model: *null, ..CaseSpec::of(&setup, Suspension::Savgs, *mode, steps, case_dir, &bar, &stop) };
        eprintln!("savgs bench: {what}, {steps} steps ...");
        let outcome = run_case(&spec)?;
        let wall = outcome.meta.wall_time_s;
        rows.push(BenchRow {
            what: what.to_string(),
            steps,
            wall_time_s: wall,
            steps_per_s: steps as f64 / wall,
            real_time_factor: steps as f64 / rate / wall,
            rate_hz: rate,
            peak_rss_mb: peak_rss_mb(if *mode == Mode::InProcess { libc::RUSAGE_SELF } else { libc::RUSAGE_CHILDREN }),
        });
    }
    let mut t = Table::new(&["what", "rate (Hz)", "steps", "wall time (s)", "steps/s", "real-time factor", "vs in-process", "peak RSS (MB)"]);
    for r in &rows {
        t.row([
            r.what.clone(),
            num(r.rate_hz),
            r.steps.to_string(),
            num(r.wall_time_s),
            num(r.steps_per_s),
            num(r.real_time_factor),
            num(r.steps_per_s / rows[0].steps_per_s),
            num(r.peak_rss_mb),
        ]);
    }
    let md = t.markdown();
    let json = serde_json::to_string_pretty(&rows).map_err(|e| Error::Log { path: dir.join("bench.json"), message: e.to_string() })?;
    std::fs::write(dir.join("bench.json"), json + "\n").map_err(Error::io(dir.join("bench.json")))?;
    std::fs::write(dir.join("bench.md"), &md).map_err(Error::io(dir.join("bench.md")))?;
    println!("{md}\nwrote {}", dir.join("bench.md").display());
    Ok(())
}
