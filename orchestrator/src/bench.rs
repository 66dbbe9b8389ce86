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
}

pub fn run(args: &BenchArgs) -> Result<(), Error> {
    if !(args.seconds.is_finite() && args.seconds > 0.0) {
        return Err(Error::Argument { arg: "--seconds", message: format!("{}: must be positive", args.seconds) });
    }
    let mut setup = RunSetup::load(&args.common, "m1")?;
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
        });
    }
    let mut t = Table::new(&["what", "steps", "wall time (s)", "steps/s", "real-time factor", "vs in-process"]);
    for r in &rows {
        t.row([
            r.what.clone(),
            r.steps.to_string(),
            num(r.wall_time_s),
            num(r.steps_per_s),
            num(r.real_time_factor),
            num(r.steps_per_s / rows[0].steps_per_s),
        ]);
    }
    let md = t.markdown();
    let json = serde_json::to_string_pretty(&rows).map_err(|e| Error::Log { path: dir.join("bench.json"), message: e.to_string() })?;
    std::fs::write(dir.join("bench.json"), json + "\n").map_err(Error::io(dir.join("bench.json")))?;
    std::fs::write(dir.join("bench.md"), &md).map_err(Error::io(dir.join("bench.md")))?;
    println!("{md}\nwrote {}", dir.join("bench.md").display());
    Ok(())
}
