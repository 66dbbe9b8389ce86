//! The subcommands of `savgs`.

use crate::analysis::{self, RunData, Summary};
use crate::cli::{BenchArgs, CommonOut, Mode, RunArgs, StudyArgs, SweepArgs};
use crate::error::Error;
use crate::figures::{self, SweepPoint};
use crate::runner::{self, CaseSpec};
use crate::{paths, report, runlog};
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use savgs_config::{Maneuver, Override, Preset, Suspension};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};
use std::time::Instant;

/// Set by Ctrl-C (SIGINT) or SIGTERM; every runner polls it.
pub fn stop_flag() -> Arc<AtomicBool> {
    static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();
    FLAG.get_or_init(|| {
        let flag = Arc::new(AtomicBool::new(false));
        let f = flag.clone();
        // A second handler cannot be installed (tests call this repeatedly
        // through the library): the first one serves every run.
        let _ = ctrlc::set_handler(move || f.store(true, Ordering::SeqCst));
        flag
    })
    .clone()
}

/// The result of one case of a run.
#[derive(Debug, Clone)]
pub struct CaseResult {
    pub suspension: Suspension,
    pub case_dir: PathBuf,
    pub summary: Summary,
    pub data: RunData,
}

/// What `savgs run` produced.
#[derive(Debug, Clone)]
pub struct RunResult {
    pub run_dir: PathBuf,
    pub cases: Vec<CaseResult>,
}

fn bar_style() -> ProgressStyle {
    ProgressStyle::with_template("{prefix:>24} [{bar:30}] {pos}/{len} steps ({percent}%) {elapsed_precise} eta {eta} {msg}")
        .expect("valid template")
        .progress_chars("=> ")
}

pub(crate) fn dedup(s: &[Suspension]) -> Vec<Suspension> {
    let mut v: Vec<Suspension> = Vec::new();
    for x in s {
        if !v.contains(x) {
            v.push(*x);
        }
    }
    v
}

/// Steps of a case: the manoeuvre's duration, or `--duration`, at the
/// actuator rate.
pub(crate) fn steps_for(preset: &Preset, maneuver: &Maneuver, duration: Option<f64>) -> Result<u64, Error> {
    let seconds = match duration {
        Some(d) if !(d.is_finite() && d > 0.0) => {
            return Err(Error::Argument { arg: "--duration", message: format!("{d}: must be a positive number of seconds") })
        }
        Some(d) => d,
        None => maneuver.duration(),
    };
    Ok((seconds * preset.sim.actuator_rate_hz).round().max(1.0) as u64)
}

pub(crate) fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<(), Error> {
    let text = serde_json::to_string_pretty(value).map_err(|e| Error::Log { path: path.to_path_buf(), message: e.to_string() })?;
    std::fs::write(path, text + "\n").map_err(Error::io(path))
}

/// Everything a case needs that does not change between cases.
pub struct RunSetup {
    /// The preset directory as given (`--preset`) or the shipped one.
    pub source_preset_dir: PathBuf,
    /// Where the processes load the preset from: the run directory's
    /// snapshot once [`RunSetup::snapshot`] has run, so that `--set`
    /// overrides reach every process and the run directory holds what ran.
    pub preset_dir: PathBuf,
    pub preset: Preset,
    /// The text of each preset file after the overrides ([`savgs_config::PRESET_FILES`] order).
    pub preset_texts: [String; 4],
    pub source_maneuver_file: PathBuf,
    /// Like `preset_dir`: the snapshot's copy once [`RunSetup::snapshot`] has run.
    pub maneuver_file: PathBuf,
    pub maneuver: Maneuver,
    pub maneuver_text: String,
    /// The `--set` overrides applied, in the order given.
    pub overrides: Vec<Override>,
}

impl RunSetup {
    /// Loads the preset and the manoeuvre with the `--set` overrides of
    /// `common` applied. Every error (a bad file, key, value or override)
    /// comes before anything is written.
    pub fn load(common: &CommonOut, maneuver: &str) -> Result<RunSetup, Error> {
        let source_preset_dir = paths::preset_dir(common.preset.as_deref())?;
        let (preset, preset_texts) = Preset::load_with(&source_preset_dir, &common.set)?;
        let source_maneuver_file = paths::maneuver_file(maneuver)?;
        let (maneuver, maneuver_text) = Maneuver::load_with(&source_maneuver_file, &common.set)?;
        Ok(RunSetup {
            preset_dir: source_preset_dir.clone(),
            source_preset_dir,
            preset,
            preset_texts,
            maneuver_file: source_maneuver_file.clone(),
            source_maneuver_file,
            maneuver,
            maneuver_text,
            overrides: common.set.clone(),
        })
    }

    /// Writes the preset and the manoeuvre as loaded (overrides applied,
    /// comments kept; byte for byte the sources without overrides) into
    /// `<run>/config/`, and points the processes at that copy.
    pub fn snapshot(&mut self, run_dir: &Path) -> Result<(), Error> {
        let dst = run_dir.join("config");
        let preset = dst.join("preset");
        std::fs::create_dir_all(&preset).map_err(Error::io(&preset))?;
        for (f, text) in savgs_config::PRESET_FILES.iter().zip(&self.preset_texts) {
            let path = preset.join(f);
            std::fs::write(&path, text).map_err(Error::io(&path))?;
        }
        let name = self.source_maneuver_file.file_name().map(|s| s.to_os_string()).unwrap_or_else(|| "maneuver.toml".into());
        let maneuver = dst.join(name);
        std::fs::write(&maneuver, &self.maneuver_text).map_err(Error::io(&maneuver))?;
        self.preset_dir = preset;
        self.maneuver_file = maneuver;
        Ok(())
    }

    /// One line for reports: the source preset and the overrides, if any.
    pub fn describe_preset(&self) -> String {
        if self.overrides.is_empty() {
            self.source_preset_dir.display().to_string()
        } else {
            let sets: Vec<String> = self.overrides.iter().map(|o| format!("`--set {}`", o.arg)).collect();
            format!("{} with {}", self.source_preset_dir.display(), sets.join(", "))
        }
    }
}

/// Runs one case and summarises it from its log.
#[allow(clippy::too_many_arguments)]
fn run_one(
    setup: &RunSetup,
    maneuver: &Maneuver,
    maneuver_file: &Path,
    suspension: Suspension,
    mode: Mode,
    steps: u64,
    case_dir: PathBuf,
    pin_cpu: Option<usize>,
    rt: Option<&crate::sched::RtPlan>,
    external: &[savgs_ipc_types::SenderId],
    remote: Option<&crate::remote::RemoteRole>,
    bar: &ProgressBar,
) -> Result<CaseResult, Error> {
    let stop = stop_flag();
    // The passive case has no supervisor or drives to leave to anyone.
    let external = if suspension.is_active() { external.to_vec() } else { Vec::new() };
    let spec = CaseSpec {
        maneuver,
        maneuver_file,
        pin_cpu,
        rt: rt.cloned(),
        external,
        remote: remote.filter(|_| suspension.is_active()).cloned(),
        ..CaseSpec::of(setup, suspension, mode, steps, case_dir, bar, &stop)
    };
    let (outcome, result) = run_and_summarize(setup, &spec)?;
    figures::fig13_energy(&result.case_dir, &result.data, suspension)?;
    if outcome.interrupted {
        return Err(Error::Interrupted { run_dir: result.case_dir });
    }
    Ok(result)
}

/// Runs `spec` into its case directory, loads its log and writes its
/// summary.json (also when it was interrupted: what ran is summarised).
pub(crate) fn run_and_summarize(setup: &RunSetup, spec: &CaseSpec) -> Result<(runner::CaseOutcome, CaseResult), Error> {
    let case_dir = spec.case_dir.clone();
    std::fs::create_dir_all(&case_dir).map_err(Error::io(&case_dir))?;
    let outcome = runner::run_case(spec)?;
    let data = runlog::load(&outcome.log_dir, spec.suspension.is_active())?;
    let summary = analysis::summarize(spec.maneuver, spec.suspension.name(), &data, &outcome.meta, setup.preset.actuator.link_torque_continuous_nm);
    write_json(&case_dir.join("summary.json"), &summary)?;
    Ok((outcome, CaseResult { suspension: spec.suspension, case_dir, summary, data }))
}

/// `savgs run`.
pub fn run(args: &RunArgs) -> Result<RunResult, Error> {
    let mut setup = RunSetup::load(&args.common, &args.case.maneuver)?;
    let cases = dedup(&args.case.suspension);
    if cases.is_empty() {
        return Err(Error::Argument { arg: "--suspension", message: "give at least one of passive, savgs, savgs-offset".into() });
    }
    let steps = steps_for(&setup.preset, &setup.maneuver, args.case.duration)?;
    if !args.external.is_empty() && args.case.mode == Mode::InProcess {
        return Err(Error::Argument {
            arg: "--external",
            message: "a role left to an outside process needs a pipeline mode (--mode lockstep or realtime), not in-process".into(),
        });
    }
    if let Some(c) = args.remote.as_ref().map(|r| r.corner) {
        if args.case.mode == Mode::InProcess {
            return Err(Error::Argument {
                arg: "--remote",
                message: "a drive on another host needs a pipeline mode (--mode lockstep or realtime), not in-process".into(),
            });
        }
        if args.external.iter().any(|s| s.corner_index() == Some(c as usize)) {
            return Err(Error::Argument {
                arg: "--remote",
                message: format!("drive {c} is also given to --external: a role is either external or remote"),
            });
        }
        crate::remote::tunnel_binary().map_err(|message| Error::Tool { tool: crate::remote::TUNNEL_BIN, message })?;
    }
    // Before anything is written or started: a refused policy is an error.
    let rt = crate::sched::resolve_for(args.case.mode, args.processes.sched)?;
    let run_dir = paths::create_run_dir(args.common.out.as_deref())?;
    setup.snapshot(&run_dir)?;
    let multi = MultiProgress::with_draw_target(if args.quiet { ProgressDrawTarget::hidden() } else { ProgressDrawTarget::stderr() });
    for o in &setup.overrides {
        eprintln!("savgs run: --set {}", o.arg);
    }
    if let Some(rt) = &rt {
        eprintln!("savgs run: real time at {}", rt.describe());
    }
    eprintln!(
        "savgs run: {} ({}), {} steps at {} Hz, {} mode, cases {}; run directory {}",
        setup.maneuver.name,
        setup.source_maneuver_file.display(),
        steps,
        setup.preset.sim.actuator_rate_hz,
        args.case.mode.name(),
        cases.iter().map(|c| c.name()).collect::<Vec<_>>().join(", "),
        run_dir.display()
    );
    let mut results = Vec::new();
    let mut failures: Vec<(Suspension, String)> = Vec::new();
    for &case in &cases {
        if stop_flag().load(Ordering::SeqCst) {
            break;
        }
        let bar = multi.add(ProgressBar::new(steps));
        bar.set_style(bar_style());
        bar.set_prefix(format!("{} {}", setup.maneuver.name, case.name()));
        let r = run_one(
            &setup,
            &setup.maneuver,
            &setup.maneuver_file,
            case,
            args.case.mode,
            steps,
            run_dir.join(case.name()),
            args.processes.pin_cpu,
            rt.as_ref(),
            &args.external,
            args.remote.as_ref(),
            &bar,
        );
        bar.finish();
        match r {
            Ok(r) => results.push(r),
            // Whatever a stop request made fail (a readiness barrier cut
            // short, a process that saw its peers go), the run was interrupted.
            Err(_) if stop_flag().load(Ordering::SeqCst) => break,
            Err(e) => {
                let e = without_case(&e, case);
                multi.suspend(|| eprintln!("savgs run: case {}: {e}; going on with the other cases", case.name()));
                failures.push((case, e));
            }
        }
    }
    // The cases that completed are written up whatever happened to the others.
    if !results.is_empty() {
        write_run_outputs(&run_dir, &setup, &results, &failures)?;
    }
    if stop_flag().load(Ordering::SeqCst) {
        return Err(Error::Interrupted { run_dir });
    }
    if !failures.is_empty() {
        let names: Vec<&str> = failures.iter().map(|f| f.0.name()).collect();
        return Err(Error::Case {
            case: names.join(", "),
            message: format!(
                "{}{}",
                failures
                    .iter()
                    .map(|f| if failures.len() > 1 { format!("{}: {}", f.0.name(), f.1) } else { f.1.clone() })
                    .collect::<Vec<_>>()
                    .join("; "),
                if results.is_empty() { String::new() } else { format!("; report.md in {} holds the cases that completed", run_dir.display()) }
            ),
        });
    }
    Ok(RunResult { run_dir, cases: results })
}

/// An error's message without the `case <name>: ` it starts with when it
/// is listed under its case already.
pub(crate) fn without_case(e: &Error, case: Suspension) -> String {
    let msg = e.to_string();
    msg.strip_prefix(&format!("case {}: ", case.name())).map(str::to_string).unwrap_or(msg)
}

/// The run-level figures and report.md, and the table on stdout.
fn write_run_outputs(run_dir: &Path, setup: &RunSetup, results: &[CaseResult], failures: &[(Suspension, String)]) -> Result<(), Error> {
    let pairs: Vec<(Suspension, &RunData)> = results.iter().map(|r| (r.suspension, &r.data)).collect();
    if let Some(first) = results.first() {
        figures::fig12_speed(run_dir, &first.data)?;
    }
    figures::fig14_pitch(run_dir, &pairs)?;
    if results.iter().any(|r| r.suspension.is_active()) {
        figures::fig15_power(run_dir, &pairs)?;
        for (case, data) in pairs.iter().filter(|(c, _)| c.is_active()) {
            figures::fig15_peak(run_dir, *case, data)?;
        }
        if let Some(r) =
            results.iter().find(|r| r.suspension == Suspension::SavgsOffset).or_else(|| results.iter().find(|r| r.suspension.is_active()))
        {
            crate::maps::fig16_torque_speed(run_dir, &setup.preset, &r.data, r.suspension)?;
        }
    }
    let summaries: Vec<Summary> = results.iter().map(|r| r.summary.clone()).collect();
    let table = report::key_figures(&summaries);
    let mut md = format!(
        "# SAVGS run: {}\n\nManoeuvre: {} ({}). Preset: {}.\nPitch is positive nose-up. Ground clearance is measured at the front and rear ends of the underbody (and below the axles, `_axle`).\n\n## Key figures\n\n{}\n",
        run_dir.display(),
        setup.maneuver.name,
        setup.maneuver.description,
        setup.describe_preset(),
        table
    );
    let external: Vec<String> =
        summaries.iter().filter(|s| !s.external.is_empty()).map(|s| format!("{} in case {}", s.external.join(", "), s.suspension)).collect();
    if !external.is_empty() {
        md += &format!("\nPlayed by processes the user started (`--external`, docs/external-ecu.md): {}.\n", external.join("; "));
    }
    if setup.maneuver.name == "m1" {
        md += &format!("\n## Against the paper (section V, manoeuvre 1)\n\n{}\n", report::table(&report::m1_rows(&summaries)));
        let ctx = report::NoteContext {
            brake_end_s: setup.maneuver.phase_bounds(savgs_config::maneuver::Phase::Brake).1,
            power_limit_w: setup.preset.actuator.power_limit_w,
            blend_uses_abs_ax: setup.preset.control.blend_uses_abs_ax,
            theta_max_deg: setup.preset.control.theta_max_rad.to_degrees(),
            generating_limit_mode: setup.preset.actuator.generating_limit_mode,
        };
        let notes = report::m1_deviations(&summaries, &ctx);
        if !notes.is_empty() {
            md += "\n## Where this tool differs from the paper beyond the bounds, and why\n\n";
            for n in notes {
                md += &format!("- {n}\n");
            }
        }
    }
    if !failures.is_empty() {
        md += "\n## Failed cases\n\n";
        for (case, e) in failures {
            md += &format!("- {}: {e}\n", case.name());
        }
    }
    md += "\nFigures: fig12-speed, fig13-energy-<case>, fig14-pitch, fig15-power, fig15-peak-<case> (each drive around the power peak), fig16-torque-speed (PNG and SVG). Each case directory holds summary.json and its log (Parquet).\n";
    std::fs::write(run_dir.join("report.md"), &md).map_err(Error::io(run_dir.join("report.md")))?;
    println!("{table}");
    println!("run directory: {}", run_dir.display());
    Ok(())
}

/// One entry of sweep.json.
#[derive(Debug, Clone, serde::Serialize)]
pub struct SweepEntry {
    pub phase_duration_s: f64,
    #[serde(flatten)]
    pub summary: Summary,
}

/// sweep.json.
#[derive(Debug, Clone, serde::Serialize)]
pub struct SweepFile {
    pub maneuver: String,
    /// The preset, with the `--set` overrides if any.
    pub preset: String,
    pub jobs: usize,
    pub wall_time_s: f64,
    /// Sum of the runs' own wall times [s]: the sweep's wall time divided by
    /// this is its parallel efficiency measure (< 0.6 on two cores).
    pub runs_wall_time_sum_s: f64,
    pub wall_time_ratio: f64,
    pub runs: Vec<SweepEntry>,
    /// Runs that failed, each with its error; the other runs are complete.
    pub failed: Vec<SweepFailure>,
    /// Runs not started because of Ctrl-C.
    pub not_run: usize,
}

/// One failed run of a sweep.
#[derive(Debug, Clone, serde::Serialize)]
pub struct SweepFailure {
    pub phase_duration_s: f64,
    pub suspension: String,
    pub error: String,
}

/// One run of a batch (a sweep or a study): a case of one setup.
pub(crate) struct Job<'a> {
    pub setup: &'a RunSetup,
    pub maneuver: Maneuver,
    pub maneuver_file: PathBuf,
    pub suspension: Suspension,
    pub steps: u64,
    /// The case directory.
    pub dir: PathBuf,
    /// What the progress bar and the messages call the run (`ramp 3 s savgs`).
    pub label: String,
}

/// Runs a batch on `workers` threads, each run with its own progress bar
/// under an overall one. A run that fails is reported on stderr and the
/// batch goes on; after Ctrl-C no new run starts. Returns, in job order,
/// each started job's index, case and result (a job never started is
/// missing).
pub(crate) fn run_batch(
    batch: Vec<Job>,
    workers: usize,
    mode: Mode,
    multi: &MultiProgress,
    what: &str,
) -> Vec<(usize, Suspension, Result<CaseResult, Error>)> {
    let overall = multi.add(ProgressBar::new(batch.len() as u64));
    overall.set_style(ProgressStyle::with_template("{prefix:>24} [{bar:30}] {pos}/{len} runs {elapsed_precise} eta {eta}").expect("valid template"));
    overall.set_prefix(what.to_string());
    let queue = crossbeam::queue::SegQueue::new();
    for (i, job) in batch.into_iter().enumerate() {
        queue.push((i, job));
    }
    let results = std::sync::Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..workers.max(1) {
            s.spawn(|| {
                while let Some((i, job)) = queue.pop() {
                    if stop_flag().load(Ordering::SeqCst) {
                        break;
                    }
                    let bar = multi.add(ProgressBar::new(job.steps));
                    bar.set_style(bar_style());
                    bar.set_prefix(job.label.clone());
                    let c = job.suspension;
                    let r = run_one(job.setup, &job.maneuver, &job.maneuver_file, c, mode, job.steps, job.dir, None, None, &[], None, &bar);
                    bar.finish_and_clear();
                    overall.inc(1);
                    if let Err(e) = &r {
                        if !stop_flag().load(Ordering::SeqCst) {
                            multi.suspend(|| eprintln!("savgs {what}: {}: {}; the {what} goes on", job.label, without_case(e, c)));
                        }
                    }
                    results.lock().unwrap_or_else(|p| p.into_inner()).push((i, c, r));
                }
            });
        }
    });
    overall.finish();
    let mut results = results.into_inner().unwrap_or_else(|p| p.into_inner());
    results.sort_by_key(|r| r.0);
    results
}

/// Runs at once: `--jobs`, or the number of cores; no more than the
/// batch's `runs`, and at least one.
pub(crate) fn with_jobs(jobs: Option<usize>, runs: usize) -> usize {
    jobs.unwrap_or_else(|| std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)).min(runs).max(1)
}

/// `savgs sweep`.
pub fn sweep(args: &SweepArgs) -> Result<(), Error> {
    let mut setup = RunSetup::load(&args.batch.common, &args.maneuver)?;
    let cases = dedup(&args.suspension);
    if cases.is_empty() || args.durations.is_empty() {
        return Err(Error::Argument { arg: "--suspension/--durations", message: "give at least one suspension and one duration".into() });
    }
    for &d in &args.durations {
        if !(d.is_finite() && (0.1..=600.0).contains(&d)) {
            return Err(Error::Argument { arg: "--durations", message: format!("{d}: each ramp time must be in [0.1, 600] s") });
        }
    }
    let run_dir = paths::create_run_dir(args.batch.common.out.as_deref())?;
    setup.snapshot(&run_dir)?;
    for o in &setup.overrides {
        eprintln!("savgs sweep: --set {}", o.arg);
    }
    let mut work = Vec::new();
    for &d in &args.durations {
        let m = setup.maneuver.with_phase_duration(d);
        let dir = run_dir.join(format!("ramp-{d}s"));
        std::fs::create_dir_all(&dir).map_err(Error::io(&dir))?;
        let file = dir.join(format!("{}.toml", m.name));
        std::fs::write(&file, m.to_toml_string()).map_err(Error::io(&file))?;
        let steps = steps_for(&setup.preset, &m, None)?;
        for &c in &cases {
            let label = format!("ramp {d} s {}", c.name());
            work.push((
                d,
                Job { setup: &setup, maneuver: m.clone(), maneuver_file: file.clone(), suspension: c, steps, dir: dir.join(c.name()), label },
            ));
        }
    }
    let multi = MultiProgress::with_draw_target(if args.batch.quiet { ProgressDrawTarget::hidden() } else { ProgressDrawTarget::stderr() });
    let jobs = with_jobs(args.batch.jobs, work.len());
    eprintln!("savgs sweep: {} run(s), {} at a time; run directory {}", work.len(), jobs, run_dir.display());
    let t0 = Instant::now();
    let total = work.len();
    let (durations, batch): (Vec<f64>, Vec<Job>) = work.into_iter().unzip();
    let results = run_batch(batch, jobs, args.mode, &multi, "sweep");
    let wall = t0.elapsed().as_secs_f64();
    let results: Vec<(usize, f64, Suspension, Result<CaseResult, Error>)> = results.into_iter().map(|(i, c, r)| (i, durations[i], c, r)).collect();
    let interrupted = stop_flag().load(Ordering::SeqCst);
    let mut entries = Vec::new();
    let mut points = Vec::new();
    let mut failed = Vec::new();
    for (_, d, c, r) in results {
        match r {
            Ok(r) => {
                points.push(SweepPoint {
                    phase_duration_s: d,
                    suspension: r.suspension,
                    pitch_max_rad: r.summary.pitch_max_deg.to_radians(),
                    pitch_min_rad: r.summary.pitch_min_deg.to_radians(),
                });
                entries.push(SweepEntry { phase_duration_s: d, summary: r.summary });
            }
            // A run cut short by Ctrl-C did not fail: it counts as not run.
            Err(_) if interrupted => {}
            Err(e) => failed.push(SweepFailure { phase_duration_s: d, suspension: c.name().to_string(), error: without_case(&e, c) }),
        }
    }
    let not_run = total - entries.len() - failed.len();
    // Whatever failed or was interrupted, the runs that completed are
    // written up: sweep.json, Fig. 17 and report.md, marked incomplete.
    let sum: f64 = entries.iter().map(|e| e.summary.wall_time_s).sum();
    let file = SweepFile {
        maneuver: setup.maneuver.name.clone(),
        preset: setup.describe_preset(),
        jobs,
        wall_time_s: wall,
        runs_wall_time_sum_s: sum,
        wall_time_ratio: if sum > 0.0 { wall / sum } else { f64::NAN },
        runs: entries,
        failed,
        not_run,
    };
    write_json(&run_dir.join("sweep.json"), &file)?;
    if !points.is_empty() {
        figures::fig17_sweep(&run_dir, &points)?;
    }
    let md = crate::report::sweep_report(&file);
    std::fs::write(run_dir.join("report.md"), &md).map_err(Error::io(run_dir.join("report.md")))?;
    let which: Vec<String> = file.failed.iter().map(|f| format!("ramp {} s {}", f.phase_duration_s, f.suspension)).collect();
    finish_batch(run_dir, &md, interrupted, "sweep", &which, total, file.runs.len(), "sweep.json, fig17 and report.md")
}

/// The end of a batch (a sweep or a study) once its files are written:
/// after Ctrl-C an interruption; else the report on stdout, and, if runs
/// failed, the error that names them and says where the others are.
#[allow(clippy::too_many_arguments)]
pub(crate) fn finish_batch(
    run_dir: PathBuf,
    md: &str,
    interrupted: bool,
    what: &str,
    failed: &[String],
    total: usize,
    completed: usize,
    outputs: &str,
) -> Result<(), Error> {
    if interrupted {
        return Err(Error::Interrupted { run_dir });
    }
    println!("{md}");
    println!("run directory: {}", run_dir.display());
    if failed.is_empty() {
        return Ok(());
    }
    Err(Error::Case {
        case: what.into(),
        message: format!(
            "{} of {total} runs failed ({}); {outputs} in {} hold the other {completed} and each failure's error",
            failed.len(),
            failed.join(", "),
            run_dir.display(),
        ),
    })
}

/// `savgs study link-length`.
pub fn study(args: &StudyArgs) -> Result<(), Error> {
    crate::maps::link_length_study(&args.common)
}

/// `savgs maps`.
pub fn maps(args: &CommonOut) -> Result<(), Error> {
    crate::maps::actuator_maps(args)
}

/// `savgs bench`.
pub fn bench(args: &BenchArgs) -> Result<(), Error> {
    crate::bench::run(args)
}
