//! `savgs jitter`: the pipeline's timing jitter against the OS baseline, in
//! one run on one machine.
//!
//! 1. OS baseline: `cyclictest` (Debian's rt-tests) with one thread at the
//!    actuator period, the plant's scheduling policy and priority (`--sched`;
//!    memory locked, `-m`, when the processes lock theirs; the same 1 ns
//!    timer slack), for the same time, pinned where the pipeline is: how
//!    late a bare thread wakes from clock_nanosleep(TIMER_ABSTIME).
//! 2. The pipeline: a real-time run of manoeuvre 1 through every process
//!    (longer than its 15 s: with the car at rest after it, its lead-out
//!    extended);
//!    the plant's wake-up lateness for each period (`wake_late_ns` of the
//!    plant log, the same quantity), and each drive's answer latency (its
//!    sample's send time less the plant sample's, same step).
//!
//! The two are interleaved in slices (`--slices N`, default one per
//! [`DEFAULT_SLICE_S`]): slice i runs a baseline part and a pipeline part
//! of `--seconds`/N each, back to back, the baseline first in even slices
//! and the pipeline first in odd ones, so that both sides sample the same
//! disturbances of the machine. The figures pool the slices; jitter.json
//! and jitter.md also give each slice's own. Each slice has its directory,
//! `<case>/slice-<i>/` (the pipeline's log, cyclictest's output).
//!
//! With `--load cpu|mixed` one stress-ng load runs from before the first
//! slice to the end of the last.
//!
//! Outputs: jitter.json, jitter.md (percentiles side by side, ratios to the
//! baseline), fig-jitter.{png,svg} (the distributions) and
//! fig-jitter-histogram.{png,svg} (the counts on log axes: the tails).

use crate::cli::{JitterArgs, Mode};
use crate::commands::{stop_flag, RunSetup};
use crate::error::Error;
use crate::load::{Load, LoadKind};
use crate::paths;
use crate::plot::{self, Line, Panel, Style};
use crate::runner::{run_case, CaseSpec};
use crate::sched::RtPlan;
use crate::table::{num, Table};
use indicatif::ProgressBar;
use savgs_config::Corner;
use savgs_shell::rt::Sched;
use std::fmt::Write;
use std::path::Path;
use std::process::{Command, Stdio};

/// Latency figures of one source [us].
#[derive(Debug, Clone, serde::Serialize, PartialEq)]
pub struct Latencies {
    pub what: String,
    pub samples: u64,
    pub min_us: f64,
    pub p50_us: f64,
    pub p90_us: f64,
    pub p99_us: f64,
    pub p999_us: f64,
    pub max_us: f64,
    /// Share of samples later than one actuator period.
    pub over_one_period: f64,
    /// The distribution for the figure: (latency us, share of samples at
    /// or below it), at most a few hundred points.
    #[serde(skip)]
    pub cdf: Vec<(f64, f64)>,
    /// The occupied buckets (us, count), and the samples beyond the last
    /// bucket, for the histogram figure.
    #[serde(skip)]
    pub buckets: Vec<(f64, u64)>,
    #[serde(skip)]
    pub overflow: u64,
}

impl Latencies {
    /// From a histogram of (bucket us, count) with buckets in ascending
    /// order; `overflow` samples lie beyond the last bucket, up to `max_us`.
    pub fn from_histogram(what: &str, buckets: &[(f64, u64)], overflow: u64, max_us: f64, period_us: f64) -> Option<Latencies> {
        let n: u64 = buckets.iter().map(|b| b.1).sum::<u64>() + overflow;
        if n == 0 {
            return None;
        }
        let quantile = |q: f64| {
            let target = (q * n as f64).ceil().max(1.0) as u64;
            let mut seen = 0u64;
            for &(us, c) in buckets {
                seen += c;
                if seen >= target {
                    return us;
                }
            }
            max_us
        };
        let min_us = buckets.iter().find(|b| b.1 > 0).map_or(max_us, |b| b.0);
        let over: u64 = buckets.iter().filter(|b| b.0 > period_us).map(|b| b.1).sum::<u64>() + overflow;
        // A point wherever the share has grown by 1/400 since the last one,
        // and at the last occupied bucket: the steep parts keep their shape.
        let mut cdf: Vec<(f64, f64)> = Vec::new();
        let mut seen = 0u64;
        let mut last_share = -1.0;
        let in_buckets = n - overflow;
        for &(us, c) in buckets {
            if c == 0 {
                continue;
            }
            if cdf.is_empty() {
                cdf.push((us, 0.0));
            }
            seen += c;
            let share = seen as f64 / n as f64;
            if share - last_share >= 1.0 / 400.0 || seen == in_buckets {
                cdf.push((us, share));
                last_share = share;
            }
        }
        Some(Latencies {
            what: what.to_string(),
            samples: n,
            min_us,
            p50_us: quantile(0.5),
            p90_us: quantile(0.9),
            p99_us: quantile(0.99),
            p999_us: quantile(0.999),
            max_us: max_us.max(min_us),
            over_one_period: over as f64 / n as f64,
            cdf,
            buckets: buckets.iter().copied().filter(|b| b.1 > 0).collect(),
            overflow,
        })
    }

    /// From individual samples [us], in 1 us buckets like cyclictest's.
    pub fn from_samples(what: &str, samples_us: &[f64], period_us: f64) -> Option<Latencies> {
        let max = samples_us.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if samples_us.is_empty() || !max.is_finite() {
            return None;
        }
        let top = (max.max(0.0).floor() as usize).min(1_000_000);
        let mut counts = vec![0u64; top + 1];
        for &s in samples_us {
            counts[(s.max(0.0).floor() as usize).min(top)] += 1;
        }
        let buckets: Vec<(f64, u64)> = counts.iter().enumerate().map(|(us, &c)| (us as f64, c)).collect();
        Latencies::from_histogram(what, &buckets, 0, max, period_us)
    }

    /// Measurements of one source pooled (the slices of `savgs jitter`):
    /// the buckets summed, the overflows summed, the largest maximum.
    pub fn pooled(what: &str, parts: &[Latencies], period_us: f64) -> Option<Latencies> {
        let buckets = merge_buckets(parts.iter().map(|l| l.buckets.as_slice()));
        let overflow = parts.iter().map(|l| l.overflow).sum();
        let max_us = parts.iter().map(|l| l.max_us).fold(f64::NEG_INFINITY, f64::max);
        Latencies::from_histogram(what, &buckets, overflow, max_us, period_us)
    }
}

/// Histograms of (bucket us, count) summed bucket by bucket, in ascending
/// order of the buckets.
pub fn merge_buckets<'a>(parts: impl IntoIterator<Item = &'a [(f64, u64)]>) -> Vec<(f64, u64)> {
    let mut all: Vec<(f64, u64)> = parts.into_iter().flatten().copied().collect();
    all.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut merged: Vec<(f64, u64)> = Vec::with_capacity(all.len());
    for (us, c) in all {
        match merged.last_mut() {
            Some(last) if last.0 == us => last.1 += c,
            _ => merged.push((us, c)),
        }
    }
    merged
}

/// The length of a slice when `--slices` is not given [s]. The host of
/// this kind of VM disturbs it in episodes of tens of seconds (a run's
/// late wake-ups came in bursts for 24 s and then stopped, BENCHMARKS.md):
/// a baseline part and a pipeline part of 5 s each, back to back, mostly
/// fall in the same episode, and a 30 s measurement alternates six
/// times. Shorter slices would start the processes more often (each start
/// costs wall time, and its step 0 has no wake-up to measure).
pub const DEFAULT_SLICE_S: f64 = 5.0;

/// The slices of a `seconds` measurement without `--slices`: one per
/// [`DEFAULT_SLICE_S`], at least one.
pub fn default_slices(seconds: f64) -> usize {
    ((seconds / DEFAULT_SLICE_S).round() as usize).max(1)
}

/// The two parts of a slice.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Part {
    /// cyclictest.
    Baseline,
    /// A real-time run of the case.
    Pipeline,
}

impl Part {
    pub fn name(self) -> &'static str {
        match self {
            Part::Baseline => "the OS baseline",
            Part::Pipeline => "the pipeline",
        }
    }
}

/// The order of slice `i`'s parts: the baseline first in even slices, the
/// pipeline first in odd ones, so that neither always comes first (right
/// after the load's start, or right after the other).
pub fn slice_order(i: usize) -> [Part; 2] {
    if i.is_multiple_of(2) {
        [Part::Baseline, Part::Pipeline]
    } else {
        [Part::Pipeline, Part::Baseline]
    }
}

/// One source's figures in one slice [us].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SliceLatency {
    pub samples: u64,
    pub p50_us: f64,
    pub p99_us: f64,
    pub max_us: f64,
}

impl SliceLatency {
    pub fn of(l: &Latencies) -> SliceLatency {
        SliceLatency { samples: l.samples, p50_us: l.p50_us, p99_us: l.p99_us, max_us: l.max_us }
    }
}

/// jitter.json `slices`: one slice's own figures (the pooled ones are the
/// file's top level).
#[derive(Debug, Clone, serde::Serialize)]
pub struct Slice {
    /// 0, 1, ...: the directory `<case>/slice-<i>`.
    pub slice: usize,
    /// The part that ran first (`baseline` or `pipeline`).
    pub first: Part,
    /// The slice's directory in the run directory: the pipeline's run
    /// (its log/) and cyclictest.txt, cyclictest's output.
    pub dir: String,
    pub os_baseline: SliceLatency,
    pub plant_wake: SliceLatency,
    /// The plant's p99 over the baseline's, in this slice.
    pub ratio_p99: f64,
    pub deadline_misses: u64,
    pub processes_reset: u64,
    pub samples_expected: u64,
    pub samples_recorded: u64,
    /// Held periods, all drives together.
    pub held_periods: u64,
    pub steal_ms_baseline: Option<f64>,
    pub steal_ms_pipeline: Option<f64>,
}

/// Parses `cyclictest -q -h N` output: the histogram lines `UUUUUU CCCCCC`,
/// `# Histogram Overflows: N`, `# Max Latencies: N`.
pub fn parse_cyclictest(text: &str, period_us: f64) -> Result<Latencies, String> {
    let mut buckets = Vec::new();
    let mut overflow = 0u64;
    let mut max = None;
    for line in text.lines() {
        let line = line.trim();
        if let Some(rest) = line.strip_prefix("# Histogram Overflows:") {
            overflow = rest.split_whitespace().next().and_then(|v| v.parse().ok()).ok_or_else(|| format!("bad line `{line}`"))?;
        } else if let Some(rest) = line.strip_prefix("# Max Latencies:") {
            max = rest.split_whitespace().next().and_then(|v| v.parse::<f64>().ok());
        } else if !line.starts_with('#') && !line.is_empty() {
            let mut it = line.split_whitespace();
            if let (Some(a), Some(b), None) = (it.next(), it.next(), it.next()) {
                if let (Ok(us), Ok(c)) = (a.parse::<f64>(), b.parse::<u64>()) {
                    buckets.push((us, c));
                }
            }
        }
    }
    let max = max.ok_or("no `# Max Latencies` line (was -q -h given?)")?;
    Latencies::from_histogram("OS baseline (cyclictest)", &buckets, overflow, max, period_us).ok_or_else(|| "no samples in the histogram".to_string())
}

/// cyclictest's arguments: one thread at `period_us` for `seconds` (as
/// many loops, `-l`, as the pipeline has periods in that time; `-D` counts
/// whole seconds only), at the plant's policy and priority, memory locked if `lock_memory`, and a CPU
/// wake-up latency request of 0 us (cyclictest's default) only if the
/// pipeline holds one too (`latency_request`; otherwise `--laptop`): the
/// baseline sees the CPUs' idle states as the pipeline does.
pub fn cyclictest_args(
    period_us: f64,
    seconds: f64,
    cpu: Option<usize>,
    hist_us: u64,
    sched: Sched,
    lock_memory: bool,
    latency_request: bool,
) -> Vec<String> {
    let mut a: Vec<String> = vec!["-q".into()];
    if lock_memory {
        a.push("-m".into());
    }
    if !latency_request {
        a.push("--laptop".into());
    }
    a.extend(["-t".into(), "1".into(), format!("--policy={}", sched.policy.name()), format!("-p{}", sched.priority)]);
    let loops = (seconds * 1e6 / period_us).round() as u64;
    a.extend([format!("-i{}", period_us.round() as u64), format!("-l{loops}"), format!("-h{hist_us}")]);
    if let Some(c) = cpu {
        a.push(format!("-a{c}"));
    }
    a
}

/// Runs cyclictest with `args`; its output.
fn cyclictest(args: &[String], timer_slack_ns: u64) -> Result<String, Error> {
    use std::os::unix::process::CommandExt;
    let mut cmd = Command::new("cyclictest");
    cmd.args(args).stdin(Stdio::null()).stdout(Stdio::piped()).stderr(Stdio::piped());
    // The processes' timer slack (inherited across exec; a real-time policy
    // has none anyway).
    // SAFETY: prctl is async-signal-safe; nothing else runs between fork and exec.
    unsafe {
        cmd.pre_exec(move || {
            libc::prctl(libc::PR_SET_TIMERSLACK, timer_slack_ns as libc::c_ulong, 0, 0, 0);
            Ok(())
        });
    }
    let tool_err = |message: String| Error::Tool { tool: "cyclictest", message };
    let mut child = cmd
        .spawn()
        .map_err(|e| tool_err(format!("cannot run it ({e}); it is Debian's rt-tests (`apt-get install rt-tests`; scripts/setup installs it)")))?;
    // Its output (the histogram, about 1 MB) is read while it runs, so that
    // a full pipe never blocks it; a stop request kills it.
    let mut stdout = child.stdout.take().expect("piped");
    let reader = std::thread::spawn(move || {
        let mut text = String::new();
        let _ = std::io::Read::read_to_string(&mut stdout, &mut text);
        text
    });
    let stop = stop_flag();
    let status = loop {
        if let Some(st) = child.try_wait().map_err(|e| tool_err(format!("wait: {e}")))? {
            break st;
        }
        if stop.load(std::sync::atomic::Ordering::SeqCst) {
            stop_cyclictest(&mut child);
            return Err(tool_err("stopped by Ctrl-C".into()));
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    };
    remove_cyclictest_shm(child.id());
    let text = reader.join().unwrap_or_default();
    if !status.success() {
        let mut err = String::new();
        if let Some(mut e) = child.stderr.take() {
            let _ = std::io::Read::read_to_string(&mut e, &mut err);
        }
        return Err(tool_err(format!("exited with {status}: {}", err.trim())));
    }
    Ok(text)
}

/// A slice's baseline: cyclictest's figures, its output kept (without
/// the empty buckets) in `<slice_dir>/cyclictest.txt`.
fn baseline_part(args: &[String], timer_slack_ns: u64, period_us: f64, slice_dir: &Path) -> Result<Latencies, Error> {
    let text = cyclictest(args, timer_slack_ns)?;
    let kept: String = text.lines().filter(|l| !is_empty_bucket(l)).flat_map(|l| [l, "\n"]).collect();
    let path = slice_dir.join("cyclictest.txt");
    std::fs::write(&path, kept).map_err(Error::io(&path))?;
    parse_cyclictest(&text, period_us).map_err(|message| Error::Tool { tool: "cyclictest", message })
}

/// A histogram line `UUUUUU 000000` of cyclictest's output.
fn is_empty_bucket(line: &str) -> bool {
    let mut it = line.split_whitespace();
    matches!((it.next(), it.next(), it.next()), (Some(a), Some(b), None) if a.parse::<u64>().is_ok() && b.parse::<u64>() == Ok(0))
}

/// cyclictest keeps its statistics in /dev/shm/cyclictest<pid> and removes
/// the file when it ends on SIGINT or SIGTERM, not on SIGKILL: ask first,
/// kill only if it does not go within a second, and remove what is left.
fn stop_cyclictest(child: &mut std::process::Child) {
    // SAFETY: kill(2) on our own child's pid.
    unsafe {
        libc::kill(child.id() as libc::pid_t, libc::SIGTERM);
    }
    let t0 = std::time::Instant::now();
    while matches!(child.try_wait(), Ok(None)) && t0.elapsed() < std::time::Duration::from_secs(1) {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let _ = child.kill();
    let _ = child.wait();
    remove_cyclictest_shm(child.id());
}

fn remove_cyclictest_shm(pid: u32) {
    let _ = std::fs::remove_file(format!("/dev/shm/cyclictest{pid}"));
}

/// jitter.json. The figures pool every slice: the baseline's histograms
/// summed, the plant's and the drives' samples concatenated, the counts
/// (misses, resets, samples, held periods, steal) summed, the longest held
/// run the longest of any slice.
#[derive(Debug, Clone, serde::Serialize)]
pub struct JitterFile {
    /// Seconds of each side, over every slice.
    pub seconds: f64,
    /// Seconds of each part of a slice (`seconds` / the slices).
    pub slice_seconds: f64,
    pub period_us: f64,
    pub pin_cpu: Option<usize>,
    /// The pipeline's policy, each role's priority, memory lock, timer slack.
    pub realtime: RtPlan,
    /// cyclictest's policy and priority (the plant's) and its command line.
    pub baseline_sched: String,
    pub baseline_command: String,
    /// `--load`, and the stress-ng command line run during each measurement
    /// (null without a load).
    pub load: LoadKind,
    pub load_command: Option<String>,
    pub os_baseline: Latencies,
    pub plant_wake: Latencies,
    /// The plant's wake-up lateness over the baseline's, per figure.
    pub ratio_p50: f64,
    pub ratio_p99: f64,
    pub ratio_max: f64,
    pub drive_answer: Vec<Latencies>,
    /// Per drive (FL FR RL RR): periods whose torque the plant held because
    /// the drive's answer was not in (from the logs: the torque applied over
    /// period k is not the drive's answer to sample k), and the longest run
    /// of such periods in a row, which `realtime_watchdog_ms` must exceed.
    pub drive_held_periods: Vec<u64>,
    pub drive_longest_held_run: Vec<u64>,
    /// Real-time misses of the pipeline slices (summary key `deadline_misses`).
    pub deadline_misses: u64,
    /// Drives or the supervisor the real-time watchdog declared lost while
    /// they ran, reset by the orchestrator (summary key `processes_reset`).
    pub processes_reset: u64,
    pub samples_expected: u64,
    pub samples_recorded: u64,
    /// CPU time the hypervisor ran something else on this machine's vCPUs
    /// while they had work (steal, all CPUs, /proc/stat) during the
    /// baseline parts and during the pipeline parts [ms]; null where the kernel
    /// does not count it. A stolen stretch stops every thread on that vCPU,
    /// whatever its policy.
    pub steal_ms_baseline: Option<f64>,
    pub steal_ms_pipeline: Option<f64>,
    /// Each slice's own figures, in the order they ran.
    pub slices: Vec<Slice>,
}

/// The machine's steal time so far, all CPUs [ms] (/proc/stat, the `cpu`
/// line's eighth value, in clock ticks).
pub fn steal_ms() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/stat").ok()?;
    let line = stat.lines().find(|l| l.starts_with("cpu "))?;
    let ticks: f64 = line.split_whitespace().nth(8)?.parse().ok()?;
    // SAFETY: sysconf has no memory effects.
    let hz = unsafe { libc::sysconf(libc::_SC_CLK_TCK) };
    (hz > 0).then(|| ticks * 1e3 / hz as f64)
}

fn steal_since(start: Option<f64>) -> Option<f64> {
    Some(steal_ms()? - start?)
}

/// How long after the plant sample of its step each sample of `stream`
/// (the supervisor or a drive) was sent [us]: its `send_time_ns` less the
/// plant's (`plant_sent`: the plant's send time by step), in its order;
/// a sample of a step the plant did not log is left out.
pub(crate) fn answer_delays_us(log: &Path, stream: &str, plant_sent: &std::collections::HashMap<u64, u64>) -> Result<Vec<f64>, Error> {
    let (steps, [send]) = read_u64(log, stream, ["send_time_ns"])?;
    Ok(steps.iter().zip(&send).filter_map(|(k, &t)| plant_sent.get(k).map(|&p| t.saturating_sub(p) as f64 * 1e-3)).collect())
}

/// The steps of a stream and its u64 columns `cols`, from one read of the stream.
pub(crate) fn read_u64<const N: usize>(log: &Path, stream: &str, cols: [&str; N]) -> Result<(Vec<u64>, [Vec<u64>; N]), Error> {
    let err = |message: String| Error::Log { path: log.to_path_buf(), message };
    let t = savgs_logger::read_columns(log, stream, &cols).map_err(|e| err(format!("{stream}: {e}")))?;
    let mut out: [Vec<u64>; N] = std::array::from_fn(|_| Vec::new());
    for (o, col) in out.iter_mut().zip(cols) {
        *o = t.u64(col).ok_or_else(|| err(format!("{stream}: no column {col}")))?.to_vec();
    }
    Ok((t.steps().to_vec(), out))
}

/// Per drive: periods whose torque the plant held, and the longest run of
/// them in a row. The plant's sample k+1 carries the torque applied over
/// period k (`link_torque_<c>_nm`, `link_drive_<c>` = torque): the drive's
/// answer to sample k if it was in, else the one held from before. An
/// answer equal to the previous one, bit for bit, cannot be told from a
/// held one and counts as in; a sample the drive never answered (it skips
/// to the newest when late) counts as held.
pub fn held_periods(log: &Path) -> Result<(Vec<u64>, Vec<u64>), Error> {
    let err = |message: String| Error::Log { path: log.to_path_buf(), message };
    let names: Vec<String> = Corner::ALL
        .iter()
        .flat_map(|c| {
            let lc = c.name().to_ascii_lowercase();
            [format!("link_torque_{lc}_nm"), format!("link_drive_{lc}")]
        })
        .collect();
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let plant = savgs_logger::read_columns(log, "plant", &names).map_err(|e| err(format!("plant: {e}")))?;
    let (mut held, mut longest) = (Vec::new(), Vec::new());
    for c in Corner::ALL {
        let lc = c.name().to_ascii_lowercase();
        let applied = plant.f64(&format!("link_torque_{lc}_nm")).ok_or_else(|| err(format!("plant: no column link_torque_{lc}_nm")))?;
        let how = plant.u32(&format!("link_drive_{lc}")).ok_or_else(|| err(format!("plant: no column link_drive_{lc}")))?;
        let stream = format!("drive-{}", c.name());
        let d = savgs_logger::read_columns(log, &stream, &["link_torque_nm"]).map_err(|e| err(format!("{stream}: {e}")))?;
        let torque = d.f64("link_torque_nm").ok_or_else(|| err(format!("{stream}: no column link_torque_nm")))?;
        let answer: std::collections::HashMap<u64, u64> = d.steps().iter().zip(torque).map(|(&k, t)| (k, t.to_bits())).collect();
        let (mut n, mut run, mut worst) = (0u64, 0u64, 0u64);
        for (r, &k1) in plant.steps().iter().enumerate() {
            // Row r is step k1 = k + 1: the period after sample k.
            if k1 == 0 || how[r] != savgs_ipc_types::LINK_TORQUE {
                run = 0;
                continue;
            }
            // No answer at all (the drive skipped the sample, late) is held too.
            if answer.get(&(k1 - 1)) == Some(&applied[r].to_bits()) {
                run = 0;
            } else {
                n += 1;
                run += 1;
                worst = worst.max(run);
            }
        }
        held.push(n);
        longest.push(worst);
    }
    Ok((held, longest))
}

/// Starts the load of `kind` (none: nothing), logging to `<dir>/load.log`.
fn start_load(command: &Option<Vec<String>>, dir: &Path) -> Result<Option<Load>, Error> {
    match command {
        None => Ok(None),
        Some(c) => {
            eprintln!("savgs jitter: load: {}", c.join(" "));
            Load::start(c, &dir.join("load.log"), std::time::Duration::from_secs(1)).map(Some)
        }
    }
}

/// What one pipeline slice measured, from its log.
struct PipelineLog {
    /// The plant's wake-up lateness for steps 1.. [us] (step 0 is
    /// published at t0 itself: no wake-up to measure).
    late_us: Vec<f64>,
    /// Per drive (FL FR RL RR; none for the passive case): its send time
    /// less the plant sample's, same step [us].
    answers_us: Vec<Vec<f64>>,
    /// Per drive: held periods, and the longest run of them ([`held_periods`]).
    held: Vec<u64>,
    longest: Vec<u64>,
}

fn read_pipeline_log(log: &Path, active: bool) -> Result<PipelineLog, Error> {
    let (plant_steps, [late, plant_send]) = read_u64(log, "plant", ["wake_late_ns", "send_time_ns"])?;
    let late_us: Vec<f64> = plant_steps.iter().zip(&late).filter(|(k, _)| **k > 0).map(|(_, &ns)| ns as f64 * 1e-3).collect();
    let sent: std::collections::HashMap<u64, u64> = plant_steps.iter().copied().zip(plant_send).collect();
    let mut answers_us = Vec::new();
    let (mut held, mut longest) = (Vec::new(), Vec::new());
    if active {
        for c in Corner::ALL {
            answers_us.push(answer_delays_us(log, &format!("drive-{}", c.name()), &sent)?);
        }
        (held, longest) = held_periods(log)?;
    }
    Ok(PipelineLog { late_us, answers_us, held, longest })
}

/// The sum of two steal figures; None if either is unknown.
fn add_steal(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    Some(a? + b?)
}

/// `savgs jitter`.
pub fn run(args: &JitterArgs) -> Result<(), Error> {
    if !(args.seconds.is_finite() && (1.0..=3600.0).contains(&args.seconds)) {
        return Err(Error::Argument { arg: "--seconds", message: format!("{}: must be in [1, 3600]", args.seconds) });
    }
    let n = args.slices.map_or_else(|| default_slices(args.seconds), |s| s as usize);
    let slice_s = args.seconds / n as f64;
    if slice_s < 1.0 {
        return Err(Error::Argument {
            arg: "--slices",
            message: format!(
                "{n}: slices of {} s; each must be at least 1 s (--seconds {} gives at most {})",
                num(slice_s),
                args.seconds,
                args.seconds.floor()
            ),
        });
    }
    // The Ctrl-C handler, before any child: a stop ends cyclictest too.
    let stop = stop_flag();
    let mut setup = RunSetup::load(&args.common, "m1")?;
    // A slice longer than manoeuvre 1: the car stays at rest for the rest
    // (its lead-out extended; the run's config/ snapshot holds the file
    // that ran).
    let m1_s = setup.maneuver.duration();
    if slice_s > m1_s {
        let lead_out = setup.maneuver.lead_out_s + (slice_s - m1_s);
        let mut common = args.common.clone();
        let extend = format!("maneuver.lead_out_s={lead_out}");
        common.set.push(extend.parse().map_err(|e: savgs_config::ConfigError| Error::Argument { arg: "--seconds", message: e.to_string() })?);
        setup = RunSetup::load(&common, "m1")?;
    }
    let rate = setup.preset.sim.actuator_rate_hz;
    let period_us = 1e6 / rate;
    let slice_s = slice_s.min(setup.maneuver.duration());
    let steps = (slice_s * rate).round() as u64;
    // Before anything is written or started: a refused policy, or a load
    // that cannot run, is an error.
    let rt = RtPlan::resolve(args.sched)?.placed(args.pin_cpu, setup.preset.sim.realtime_placement);
    if args.load != LoadKind::None {
        crate::load::check_available()?;
    }
    let dir = paths::create_run_dir(args.common.out.as_deref())?;
    setup.snapshot(&dir)?;
    // A bound for a load whose parent died unseen (it gets SIGTERM then):
    // both sides, and time for each slice's processes to start and stop.
    let load_timeout = (2.0 * args.seconds) as u64 + 120 + 30 * n as u64;
    let load_command = args.load.command(crate::load::cpus(), &dir, load_timeout);

    let base_args = cyclictest_args(
        period_us,
        slice_s,
        // The baseline thread on the plant's CPU, wherever that is.
        args.pin_cpu.or(rt.control_cpu),
        100_000,
        rt.plant(),
        rt.memory_locked,
        rt.cpu_wakeup_latency_us.is_some(),
    );
    eprintln!("savgs jitter: real time at {}", rt.describe());
    eprintln!(
        "savgs jitter: {n} slice(s) of {slice_s} s, each the OS baseline (cyclictest {}) and the pipeline ({}, {steps} steps)",
        base_args.join(" "),
        args.suspension.name()
    );
    let bar = ProgressBar::hidden();
    let case_dir = dir.join(args.suspension.name());
    let active = args.suspension.is_active();
    // One load for the whole interleaved measurement (docs/realtime.md).
    let mut load = start_load(&load_command, &dir)?;
    let mut os_parts = Vec::with_capacity(n);
    let mut late_us = Vec::new();
    let mut answers_us: Vec<Vec<f64>> = Vec::new();
    let (mut held, mut longest) = (Vec::new(), Vec::new());
    let (mut misses, mut resets, mut expected, mut recorded) = (0u64, 0u64, 0u64, 0u64);
    let (mut steal_baseline, mut steal_pipeline) = (Some(0.0), Some(0.0));
    let mut slices = Vec::with_capacity(n);
    for i in 0..n {
        let slice_dir = case_dir.join(format!("slice-{i}"));
        let fail = |part: Part, error: Error| Error::Slice { slice: i, slices: n, part: part.name(), run_dir: dir.clone(), error: Box::new(error) };
        std::fs::create_dir_all(&slice_dir).map_err(|e| fail(slice_order(i)[0], Error::io(&slice_dir)(e)))?;
        let (mut os, mut outcome) = (None, None);
        let (mut steal_b, mut steal_p) = (None, None);
        // Both parts back to back; the logs are read after them.
        for part in slice_order(i) {
            eprintln!("savgs jitter: slice {i} of {n}: {} ...", part.name());
            let steal0 = steal_ms();
            let result = match part {
                Part::Baseline => baseline_part(&base_args, rt.timer_slack_ns, period_us, &slice_dir).map(|l| {
                    steal_b = steal_since(steal0);
                    os = Some(l);
                }),
                Part::Pipeline => {
                    let spec = CaseSpec {
                        pin_cpu: args.pin_cpu,
                        rt: Some(rt.clone()),
                        ..CaseSpec::of(&setup, args.suspension, Mode::Realtime, steps, slice_dir.clone(), &bar, &stop)
                    };
                    run_case(&spec).map(|o| {
                        steal_p = steal_since(steal0);
                        outcome = Some(o);
                    })
                }
            };
            // Ctrl-C: nothing more is measured.
            if stop.load(std::sync::atomic::Ordering::SeqCst) || outcome.as_ref().is_some_and(|o| o.interrupted) {
                return Err(fail(part, Error::Interrupted { run_dir: dir.clone() }));
            }
            result.map_err(|e| fail(part, e))?;
            if let Some(l) = load.as_mut() {
                l.check_running().map_err(|e| fail(part, e))?;
            }
        }
        let (Some(os), Some(outcome)) = (os, outcome) else { unreachable!("slice_order gives both parts") };
        let log = read_pipeline_log(&outcome.log_dir, active).map_err(|e| fail(Part::Pipeline, e))?;
        let plant = Latencies::from_samples("pipeline: plant wake-up", &log.late_us, period_us)
            .ok_or_else(|| fail(Part::Pipeline, Error::Log { path: outcome.log_dir.clone(), message: "plant: no real-time samples".into() }))?;
        slices.push(Slice {
            slice: i,
            first: slice_order(i)[0],
            dir: slice_dir.strip_prefix(&dir).unwrap_or(&slice_dir).display().to_string(),
            os_baseline: SliceLatency::of(&os),
            plant_wake: SliceLatency::of(&plant),
            ratio_p99: ratio(plant.p99_us, os.p99_us),
            deadline_misses: outcome.meta.deadline_misses,
            processes_reset: outcome.meta.processes_reset,
            samples_expected: outcome.meta.samples_expected,
            samples_recorded: outcome.meta.samples_recorded,
            held_periods: log.held.iter().sum(),
            steal_ms_baseline: steal_b,
            steal_ms_pipeline: steal_p,
        });
        os_parts.push(os);
        late_us.extend(log.late_us);
        answers_us.resize_with(log.answers_us.len(), Vec::new);
        for (all, a) in answers_us.iter_mut().zip(log.answers_us) {
            all.extend(a);
        }
        held.resize(log.held.len(), 0);
        longest.resize(log.longest.len(), 0);
        for (j, (h, l)) in log.held.iter().zip(&log.longest).enumerate() {
            held[j] += h;
            longest[j] = longest[j].max(*l);
        }
        misses += outcome.meta.deadline_misses;
        resets += outcome.meta.processes_reset;
        expected += outcome.meta.samples_expected;
        recorded += outcome.meta.samples_recorded;
        steal_baseline = add_steal(steal_baseline, steal_b);
        steal_pipeline = add_steal(steal_pipeline, steal_p);
    }
    drop(load);

    let os = Latencies::pooled("OS baseline (cyclictest)", &os_parts, period_us).expect("every slice's baseline has samples");
    let plant = Latencies::from_samples("pipeline: plant wake-up", &late_us, period_us).expect("every slice's plant has samples");
    let drives: Vec<Latencies> = Corner::ALL
        .iter()
        .zip(&answers_us)
        .filter_map(|(c, a)| Latencies::from_samples(&format!("drive {c} answer (its send - the plant's)"), a, period_us))
        .collect();
    let file = JitterFile {
        seconds: slice_s * n as f64,
        slice_seconds: slice_s,
        period_us,
        pin_cpu: args.pin_cpu,
        baseline_sched: rt.plant().to_string(),
        baseline_command: format!("cyclictest {}", base_args.join(" ")),
        realtime: rt,
        load: args.load,
        load_command: load_command.map(|c| c.join(" ")),
        ratio_p50: ratio(plant.p50_us, os.p50_us),
        ratio_p99: ratio(plant.p99_us, os.p99_us),
        ratio_max: ratio(plant.max_us, os.max_us),
        os_baseline: os,
        plant_wake: plant,
        drive_answer: drives,
        drive_held_periods: held,
        drive_longest_held_run: longest,
        deadline_misses: misses,
        processes_reset: resets,
        samples_expected: expected,
        samples_recorded: recorded,
        steal_ms_baseline: steal_baseline,
        steal_ms_pipeline: steal_pipeline,
        slices,
    };
    let json = serde_json::to_string_pretty(&file).map_err(|e| Error::Log { path: dir.join("jitter.json"), message: e.to_string() })?;
    std::fs::write(dir.join("jitter.json"), json + "\n").map_err(Error::io(dir.join("jitter.json")))?;
    let md = report(&file);
    std::fs::write(dir.join("jitter.md"), &md).map_err(Error::io(dir.join("jitter.md")))?;
    figure(&dir, &file)?;
    histogram_figure(&dir, &file)?;
    println!("{md}");
    println!("run directory: {}", dir.display());
    Ok(())
}

fn ratio(a: f64, b: f64) -> f64 {
    if b > 0.0 {
        a / b
    } else {
        f64::NAN
    }
}

/// jitter.md.
pub fn report(f: &JitterFile) -> String {
    let mut md = format!(
        "# Timing jitter: the pipeline against the OS baseline\n\n{} s of each at a {} us period, {}, {}. The pipeline at {}; the baseline at the plant's {} \
         (`{}`). Load: {}. \
         Latency: how late a wake-up from clock_nanosleep(TIMER_ABSTIME) came (the plant: also a period its previous step overran). \
         The table pools the slices (the baseline's histograms summed, the plant's and the drives' samples together); each slice's own figures follow it.\n\n",
        f.seconds,
        f.period_us,
        match f.slices.len() {
            1 => "in one slice (the baseline, then the pipeline)".to_string(),
            n => format!(
                "interleaved in {n} slices of {} s (a baseline part and a pipeline part each, back to back; the baseline first in even slices, the pipeline first in odd ones)",
                f.slice_seconds
            ),
        },
        match (f.pin_cpu, f.realtime.control_cpu) {
            (Some(c), _) => format!("every process and cyclictest on CPU {c}"),
            (None, Some(c)) => format!("the control processes and cyclictest on CPU {c}, the logger and the load anywhere"),
            (None, None) => "unpinned".to_string(),
        },
        f.realtime.describe(),
        f.baseline_sched,
        f.baseline_command,
        f.load_command.as_ref().map_or("none".to_string(), |c| format!(
            "`{c}`, one for the whole measurement, from a second before the first slice to the end of the last: every part of every slice runs under the same load, \
             with no restart of its workers between the parts"
        )),
    );
    let mut t = Table::new(&["source", "samples", "min (us)", "p50 (us)", "p90 (us)", "p99 (us)", "p99.9 (us)", "max (us)", "later than one period"]);
    for l in std::iter::once(&f.os_baseline).chain(std::iter::once(&f.plant_wake)).chain(&f.drive_answer) {
        let q = [l.min_us, l.p50_us, l.p90_us, l.p99_us, l.p999_us, l.max_us];
        let mut cells = vec![l.what.clone(), l.samples.to_string()];
        cells.extend(q.iter().map(|&v| num(v)));
        cells.push(format!("{} %", num(100.0 * l.over_one_period)));
        t.row(cells);
    }
    md += &t.markdown();
    let _ = write!(
        md,
        "\nPlant wake-up over the OS baseline: p50 x{:.2}, p99 x{:.2}, max x{:.2}.\nReal-time misses of the pipeline parts: {}; samples recorded {} of {}; processes the watchdog declared lost and the orchestrator reset: {}.\n",
        f.ratio_p50, f.ratio_p99, f.ratio_max, f.deadline_misses, f.samples_recorded, f.samples_expected, f.processes_reset
    );
    if !f.drive_held_periods.is_empty() {
        let list = |v: &[u64]| v.iter().map(u64::to_string).collect::<Vec<_>>().join(" / ");
        let _ = writeln!(
            md,
            "Periods whose torque the plant held (the answer was not in), FL / FR / RL / RR: {}; the longest run of them in a row: {} (the watchdog trips at realtime_watchdog_ms).",
            list(&f.drive_held_periods),
            list(&f.drive_longest_held_run)
        );
    }
    if let (Some(b), Some(p)) = (f.steal_ms_baseline, f.steal_ms_pipeline) {
        let _ = writeln!(
            md,
            "CPU time the hypervisor took from this machine's vCPUs while they had work (steal, /proc/stat): {} ms during the baseline parts, {} ms during the pipeline parts.",
            num(b),
            num(p)
        );
    }
    md += &slice_table(f);
    md
}

/// jitter.md's table of the slices, each with its own figures.
fn slice_table(f: &JitterFile) -> String {
    let mut t = Table::new(&[
        "slice",
        "first",
        "baseline p50 / p99 / max (us)",
        "plant p50 / p99 / max (us)",
        "p99 plant / baseline",
        "misses",
        "held periods",
        "resets",
        "samples recorded",
        "steal baseline / pipeline (ms)",
    ]);
    let q = |l: &SliceLatency| format!("{} / {} / {}", num(l.p50_us), num(l.p99_us), num(l.max_us));
    let steal = |v: Option<f64>| v.map_or("-".to_string(), num);
    for s in &f.slices {
        t.row(vec![
            format!("{} (`{}`)", s.slice, s.dir),
            match s.first {
                Part::Baseline => "baseline".to_string(),
                Part::Pipeline => "pipeline".to_string(),
            },
            q(&s.os_baseline),
            q(&s.plant_wake),
            format!("{:.2}", s.ratio_p99),
            s.deadline_misses.to_string(),
            if f.drive_held_periods.is_empty() { "-".to_string() } else { s.held_periods.to_string() },
            s.processes_reset.to_string(),
            format!("{} of {}", s.samples_recorded, s.samples_expected),
            format!("{} / {}", steal(s.steal_ms_baseline), steal(s.steal_ms_pipeline)),
        ]);
    }
    format!("\n## Per slice\n\n{}", t.markdown())
}

fn figure(dir: &Path, f: &JitterFile) -> Result<(), Error> {
    let mut lines = vec![
        Line::new(&f.os_baseline.what, f.os_baseline.cdf.clone(), 0, Style::Solid),
        Line::new(&f.plant_wake.what, f.plant_wake.cdf.clone(), 1, Style::Solid),
    ];
    if let Some(d) = f.drive_answer.first() {
        lines.push(Line::new(&d.what, d.cdf.clone(), 2, Style::Dashed));
    }
    // Up to the slowest p99.9: the tail beyond is in the table.
    let x_max = [f.os_baseline.p999_us, f.plant_wake.p999_us].into_iter().fold(1.0f64, f64::max) * 1.2;
    for l in &mut lines {
        l.points.retain(|p| p.0 <= x_max);
    }
    let panel = Panel {
        title: "Wake-up latency: share of periods at or below".into(),
        x_label: "latency (us)".into(),
        y_label: "share of samples (-)".into(),
        lines,
        y_range: Some((0.0, 1.0)),
        cells: Vec::new(),
    };
    plot::save(&dir.join("fig-jitter"), &[panel], 900, 500)?;
    Ok(())
}

/// Bins per decade of the histogram figure.
const BINS_PER_DECADE: f64 = 20.0;

/// Counts in log-spaced bins (BINS_PER_DECADE per decade from 1 us), from
/// 1 us buckets: (bin low, bin high, count); the samples below 1 us fall
/// in the first bin, the overflow in the bin of `max_us`.
pub fn log_bins(buckets: &[(f64, u64)], overflow: u64, max_us: f64) -> Vec<(f64, f64, u64)> {
    let bin = |us: f64| (us.max(1.0).log10() * BINS_PER_DECADE).floor() as usize;
    let top = bin(buckets.iter().map(|b| b.0).fold(max_us, f64::max));
    let mut counts = vec![0u64; top + 1];
    for &(us, c) in buckets {
        counts[bin(us)] += c;
    }
    counts[bin(max_us).min(top)] += overflow;
    let edge = |i: usize| 10f64.powf(i as f64 / BINS_PER_DECADE);
    counts.iter().enumerate().map(|(i, &c)| (edge(i), edge(i + 1), c)).collect()
}

/// fig-jitter-histogram: the counts of the baseline, the plant's wake-ups
/// and the drives' answers (all four) on log-log axes, where the tails that
/// decide misses are seen.
fn histogram_figure(dir: &Path, f: &JitterFile) -> Result<(), Error> {
    let mut series = vec![
        plot::Histogram {
            label: f.os_baseline.what.clone(),
            color: 0,
            bins: log_bins(&f.os_baseline.buckets, f.os_baseline.overflow, f.os_baseline.max_us),
        },
        plot::Histogram {
            label: f.plant_wake.what.clone(),
            color: 1,
            bins: log_bins(&f.plant_wake.buckets, f.plant_wake.overflow, f.plant_wake.max_us),
        },
    ];
    if !f.drive_answer.is_empty() {
        let buckets = merge_buckets(f.drive_answer.iter().map(|d| d.buckets.as_slice()));
        let max = f.drive_answer.iter().map(|d| d.max_us).fold(0.0, f64::max);
        series.push(plot::Histogram { label: "pipeline: drive answers (all four)".into(), color: 2, bins: log_bins(&buckets, 0, max) });
    }
    let title = format!("Latency histogram ({}, load {})", f.realtime.sched, f.load.name());
    plot::save_log_histogram(&dir.join("fig-jitter-histogram"), &title, "latency (us)", "samples per bin (log)", &series, 900, 500)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_from_a_histogram() {
        // 100 samples: 50 at 10 us, 40 at 20 us, 9 at 30 us, 1 overflow at 5000 us.
        let b = [(10.0, 50), (20.0, 40), (30.0, 9)];
        let l = Latencies::from_histogram("x", &b, 1, 5000.0, 1000.0).unwrap();
        assert_eq!((l.samples, l.min_us, l.p50_us, l.p90_us, l.p99_us), (100, 10.0, 10.0, 20.0, 30.0));
        assert_eq!((l.p999_us, l.max_us), (5000.0, 5000.0));
        assert!((l.over_one_period - 0.01).abs() < 1e-12);
        assert!(Latencies::from_histogram("x", &[], 0, 0.0, 1000.0).is_none());
    }

    #[test]
    fn samples_bucket_like_cyclictest() {
        let s: Vec<f64> = (0..1000).map(|i| i as f64 * 0.5).collect();
        let l = Latencies::from_samples("x", &s, 100.0).unwrap();
        assert_eq!(l.samples, 1000);
        assert_eq!(l.p50_us, 249.0);
        assert_eq!(l.max_us, 499.5);
        assert!((l.over_one_period - 0.798).abs() < 1e-9, "{}", l.over_one_period);
    }

    #[test]
    fn log_bins_keep_every_sample() {
        let b = [(0.0, 5), (1.0, 3), (9.0, 2), (10.0, 4), (250.0, 1)];
        let bins = log_bins(&b, 2, 5000.0);
        assert_eq!(bins.iter().map(|x| x.2).sum::<u64>(), 17);
        let at = |us: f64| bins.iter().find(|x| x.0 <= us && us < x.1).unwrap().2;
        assert_eq!(at(1.0), 8, "below 1 us and 1 us share the first bin");
        assert_eq!(at(10.0), 4);
        assert_eq!(at(5000.0), 2, "the overflow sits at the maximum");
    }

    #[test]
    fn cyclictest_gets_the_plants_policy() {
        let s = Sched { policy: savgs_shell::rt::Policy::Fifo, priority: 80 };
        assert_eq!(cyclictest_args(1000.0, 30.0, None, 100, s, true, true).join(" "), "-q -m -t 1 --policy=fifo -p80 -i1000 -l30000 -h100");
        assert_eq!(
            cyclictest_args(500.0, 2.5, Some(1), 100, Sched::OTHER, false, false).join(" "),
            "-q --laptop -t 1 --policy=other -p0 -i500 -l5000 -h100 -a1"
        );
    }

    #[test]
    fn pooled_histograms_sum_buckets_and_overflow_and_keep_the_largest_max() {
        // Two slices: 60 samples at 10 us and 30 at 20 us with 1 overflow
        // at 4000 us; 20 at 20 us, 8 at 30 us, 1 overflow at 9000 us.
        let a = Latencies::from_histogram("a", &[(10.0, 60), (20.0, 30)], 1, 4000.0, 1000.0).unwrap();
        let b = Latencies::from_histogram("b", &[(20.0, 20), (30.0, 8), (40.0, 0)], 1, 9000.0, 1000.0).unwrap();
        let p = Latencies::pooled("both", &[a, b], 1000.0).unwrap();
        assert_eq!(p.buckets, vec![(10.0, 60), (20.0, 50), (30.0, 8)]);
        assert_eq!((p.samples, p.overflow, p.max_us, p.min_us), (120, 2, 9000.0, 10.0));
        // p50: the 60th sample, at 10 us; p90: the 108th, at 20 us (60 + 50
        // = 110); p99: the 119th, beyond the 118 in the buckets: the overflow.
        assert_eq!((p.p50_us, p.p90_us, p.p99_us), (10.0, 20.0, 9000.0));
        assert!((p.over_one_period - 2.0 / 120.0).abs() < 1e-12);
        assert_eq!(p.what, "both");
        assert!(Latencies::pooled("none", &[], 1000.0).is_none());
    }

    #[test]
    fn pooled_slices_are_the_concatenated_samples() {
        let first: Vec<f64> = (0..700).map(|i| (i % 97) as f64 * 1.3).collect();
        let second: Vec<f64> = (0..300).map(|i| 50.0 + (i % 13) as f64 * 40.0).collect();
        let all: Vec<f64> = first.iter().chain(&second).copied().collect();
        let slices = [Latencies::from_samples("x", &first, 1000.0).unwrap(), Latencies::from_samples("x", &second, 1000.0).unwrap()];
        let pooled = Latencies::pooled("x", &slices, 1000.0).unwrap();
        assert_eq!(pooled, Latencies::from_samples("x", &all, 1000.0).unwrap());
        // The second slice's tail sets the pooled p99 and max.
        assert_eq!((pooled.samples, pooled.max_us, pooled.p99_us), (1000, 530.0, 530.0));
        assert!(slices[0].p99_us < 530.0);
    }

    #[test]
    fn slices_alternate_which_part_comes_first() {
        assert_eq!(slice_order(0), [Part::Baseline, Part::Pipeline]);
        assert_eq!(slice_order(1), [Part::Pipeline, Part::Baseline]);
        let firsts: Vec<Part> = (0..6).map(|i| slice_order(i)[0]).collect();
        assert_eq!(firsts.iter().filter(|p| **p == Part::Baseline).count(), 3);
        assert!(firsts.windows(2).all(|w| w[0] != w[1]), "{firsts:?}");
        for i in 0..6 {
            let o = slice_order(i);
            assert!(o.contains(&Part::Baseline) && o.contains(&Part::Pipeline), "slice {i}: {o:?}");
        }
    }

    #[test]
    fn default_slices_are_about_five_seconds() {
        assert_eq!([1.0, 2.0, 7.0, 15.0, 30.0, 600.0].map(default_slices), [1, 1, 1, 3, 6, 120]);
    }

    #[test]
    fn the_kept_cyclictest_output_parses_as_the_whole() {
        let text = "000000 000000\n000001 000000\n000025 000003\n000026 000001\n000027 000000\n# Total: 000000005\n# Max Latencies: 01706\n# Histogram Overflows: 00001\n";
        let kept: Vec<&str> = text.lines().filter(|l| !is_empty_bucket(l)).collect();
        assert_eq!(kept, ["000025 000003", "000026 000001", "# Total: 000000005", "# Max Latencies: 01706", "# Histogram Overflows: 00001"]);
        assert_eq!(parse_cyclictest(&kept.join("\n"), 1000.0).unwrap(), parse_cyclictest(text, 1000.0).unwrap());
    }

    #[test]
    fn the_report_has_a_row_per_slice() {
        let l = |us: f64| Latencies::from_samples("x", &[us, 2.0 * us], 1000.0).unwrap();
        let slice = |i: usize, b: f64, p: f64| Slice {
            slice: i,
            first: slice_order(i)[0],
            dir: format!("savgs/slice-{i}"),
            os_baseline: SliceLatency::of(&l(b)),
            plant_wake: SliceLatency::of(&l(p)),
            ratio_p99: p / b,
            deadline_misses: i as u64,
            processes_reset: 0,
            samples_expected: 10,
            samples_recorded: 10,
            held_periods: 2,
            steal_ms_baseline: Some(1.0),
            steal_ms_pipeline: None,
        };
        let f = JitterFile {
            seconds: 10.0,
            slice_seconds: 5.0,
            period_us: 1000.0,
            pin_cpu: None,
            realtime: RtPlan::other(),
            baseline_sched: "other".into(),
            baseline_command: "cyclictest -q".into(),
            load: LoadKind::None,
            load_command: None,
            os_baseline: l(10.0),
            plant_wake: l(20.0),
            ratio_p50: 2.0,
            ratio_p99: 2.0,
            ratio_max: 2.0,
            drive_answer: Vec::new(),
            drive_held_periods: vec![1, 1, 1, 1],
            drive_longest_held_run: vec![1, 1, 1, 1],
            deadline_misses: 1,
            processes_reset: 0,
            samples_expected: 20,
            samples_recorded: 20,
            steal_ms_baseline: Some(2.0),
            steal_ms_pipeline: None,
            slices: vec![slice(0, 10.0, 30.0), slice(1, 40.0, 20.0)],
        };
        let md = report(&f);
        assert!(md.contains("interleaved in 2 slices of 5 s"), "{md}");
        let per_slice = md.split("## Per slice").nth(1).unwrap();
        let rows: Vec<&str> = per_slice.lines().filter(|r| r.starts_with("| ") && !r.starts_with("| slice")).collect();
        assert_eq!(rows.len(), 2, "{per_slice}");
        assert!(rows[0].starts_with("| 0 (`savgs/slice-0`) | baseline | 10.0 / 20.0 / 20.0 | 30.0 / 60.0 / 60.0 | 3.00 |"), "{}", rows[0]);
        assert!(
            rows[1].starts_with("| 1 (`savgs/slice-1`) | pipeline |") && rows[1].contains("| 0.50 |") && rows[1].ends_with("| 1.00 / - |"),
            "{}",
            rows[1]
        );
    }

    #[test]
    fn parses_cyclictest_output() {
        let text = "000000 000000\n000025 000003\n000026 000001\n# Total: 000000005\n# Min Latencies: 00025\n# Avg Latencies: 00072\n# Max Latencies: 01706\n# Histogram Overflows: 00001\n# Histogram Overflow at cycle number:\n# Thread 0: 00004\n";
        let l = parse_cyclictest(text, 1000.0).unwrap();
        assert_eq!((l.samples, l.min_us, l.p50_us, l.max_us), (5, 25.0, 25.0, 1706.0));
        assert!((l.over_one_period - 0.2).abs() < 1e-12);
        assert!(parse_cyclictest("garbage", 1000.0).is_err());
    }
}
