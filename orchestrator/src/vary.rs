//! `savgs vary`: a parameter study. One value of the preset or the
//! manoeuvre (`FILE.KEY`, as for `--set`) at several values, each
//! suspension at each value, the runs in parallel; then vary.json (every
//! run's summary), report.md (one table per suspension, a row per value)
//! and fig-vary (the power, the pitch extremes and the steady pitch against
//! the value).
//!
//! Every value is loaded and validated before anything is written, so a bad
//! key or value is an exit-2 error naming it. Each value has its own
//! directory `<FILE.KEY>=<value>/` with its `config/` snapshot (what ran)
//! and a case directory per suspension, as `savgs run` writes them.

use crate::analysis::Summary;
use crate::cli::{CommonOut, VaryArgs};
use crate::commands::{dedup, finish_batch, run_batch, steps_for, with_jobs, without_case, write_json, Job, RunSetup};
use crate::error::Error;
use crate::figures::color;
use crate::paths;
use crate::plot::{self, Line, Panel, PlotError, Style};
use crate::report::{in_phase, incomplete_section, reduction, wall_time_line};
use crate::table::{num, Table};
use indicatif::{MultiProgress, ProgressDrawTarget};
use savgs_config::Suspension;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;
use std::time::Instant;

/// One run of a study.
#[derive(Debug, Clone, serde::Serialize)]
pub struct VaryEntry {
    /// The value as given on the command line.
    pub value: String,
    #[serde(flatten)]
    pub summary: Summary,
}

/// One failed run of a study.
#[derive(Debug, Clone, serde::Serialize)]
pub struct VaryFailure {
    pub value: String,
    pub suspension: String,
    pub error: String,
}

/// vary.json.
#[derive(Debug, Clone, serde::Serialize)]
pub struct VaryFile {
    /// `FILE.KEY`.
    pub key: String,
    /// The values, in the order given.
    pub values: Vec<String>,
    pub maneuver: String,
    /// The preset, with the `--set` overrides common to every value.
    pub preset: String,
    pub mode: String,
    pub jobs: usize,
    pub wall_time_s: f64,
    /// Sum of the runs' own wall times [s].
    pub runs_wall_time_sum_s: f64,
    /// `wall_time_s / runs_wall_time_sum_s`: below 1 when the runs overlap.
    pub wall_time_ratio: f64,
    pub runs: Vec<VaryEntry>,
    pub failed: Vec<VaryFailure>,
    /// Runs not started because of Ctrl-C.
    pub not_run: usize,
}

/// A value's directory name: `FILE.KEY=VALUE`, with anything that cannot
/// be a file name replaced.
fn value_dir_name(key: &str, value: &str) -> String {
    let v: String = value.chars().map(|c| if c == '/' || c == '\0' || c.is_whitespace() { '_' } else { c }).collect();
    format!("{key}={v}")
}

/// Each value needs a directory of its own.
/// Returns each value's directory name.
fn check_value_dirs(key: &str, texts: &[String]) -> Result<Vec<String>, Error> {
    let dirs: Vec<String> = texts.iter().map(|t| value_dir_name(key, t)).collect();
    for i in 0..dirs.len() {
        if let Some(j) = (i + 1..dirs.len()).find(|&j| dirs[j] == dirs[i]) {
            return Err(Error::Argument {
                arg: "FILE.KEY=V1,V2,...",
                message: format!(
                    "`{}` and `{}` would share the directory {}; give values that differ in more than spaces or slashes",
                    texts[i], texts[j], dirs[i]
                ),
            });
        }
    }
    Ok(dirs)
}

/// `savgs vary`.
pub fn run(args: &VaryArgs) -> Result<(), Error> {
    let key = args.variation.target.clone();
    let texts = args.variation.value_texts();
    let target_path = |o: &savgs_config::Override| format!("{}.{}", o.file, o.key_path());
    let varied = target_path(&args.variation.values[0]);
    if let Some(o) = args.batch.common.set.iter().find(|o| target_path(o) == varied) {
        return Err(Error::Argument {
            arg: "--set",
            message: format!("`{}` sets the value the study varies ({key}); leave it out, or vary another value", o.arg),
        });
    }
    let cases = dedup(&args.case.suspension);
    if cases.is_empty() {
        return Err(Error::Argument { arg: "--suspension", message: "give at least one of passive, savgs, savgs-offset".into() });
    }
    let dirs = check_value_dirs(&key, &texts)?;
    // The preset and the common --set first (their errors are theirs), then
    // every value: all validated before anything is written.
    RunSetup::load(&args.batch.common, &args.case.maneuver)?;
    let mut setups = Vec::new();
    for o in &args.variation.values {
        let mut common: CommonOut = args.batch.common.clone();
        common.set.push(o.clone());
        // A config error names the file and the key; say it is the study's value.
        let setup = RunSetup::load(&common, &args.case.maneuver).map_err(|e| match e {
            Error::Config(c) => Error::Argument { arg: "FILE.KEY=V1,V2,...", message: format!("the study's value `{}`: {c}", o.arg) },
            other => other,
        })?;
        let steps = steps_for(&setup.preset, &setup.maneuver, args.case.duration)?;
        setups.push((setup, steps));
    }
    let run_dir = paths::create_run_dir(args.batch.common.out.as_deref())?;
    for o in &args.batch.common.set {
        eprintln!("savgs vary: --set {}", o.arg);
    }
    for ((setup, _), name) in setups.iter_mut().zip(&dirs) {
        let dir = run_dir.join(name);
        std::fs::create_dir_all(&dir).map_err(Error::io(&dir))?;
        setup.snapshot(&dir)?;
    }
    let mut batch = Vec::new();
    let mut values = Vec::new();
    for (((setup, steps), text), name) in setups.iter().zip(&texts).zip(&dirs) {
        let dir = run_dir.join(name);
        for &c in &cases {
            values.push(text.clone());
            batch.push(Job {
                setup,
                maneuver: setup.maneuver.clone(),
                maneuver_file: setup.maneuver_file.clone(),
                suspension: c,
                steps: *steps,
                dir: dir.join(c.name()),
                label: format!("{text} {}", c.name()),
            });
        }
    }
    let total = batch.len();
    let jobs = with_jobs(args.batch.jobs, total);
    eprintln!(
        "savgs vary: {key} at {} value(s) ({}), {} run(s), {} at a time, {} mode; run directory {}",
        texts.len(),
        texts.join(", "),
        total,
        jobs,
        args.case.mode.name(),
        run_dir.display()
    );
    let multi = MultiProgress::with_draw_target(if args.batch.quiet { ProgressDrawTarget::hidden() } else { ProgressDrawTarget::stderr() });
    let t0 = Instant::now();
    let results = run_batch(batch, jobs, args.case.mode, &multi, "vary");
    let wall = t0.elapsed().as_secs_f64();
    let interrupted = crate::commands::stop_flag().load(Ordering::SeqCst);
    let mut runs = Vec::new();
    let mut failed = Vec::new();
    for (i, c, r) in results {
        match r {
            Ok(r) => runs.push(VaryEntry { value: values[i].clone(), summary: r.summary }),
            // A run cut short by Ctrl-C did not fail: it counts as not run.
            Err(_) if interrupted => {}
            Err(e) => failed.push(VaryFailure { value: values[i].clone(), suspension: c.name().to_string(), error: without_case(&e, c) }),
        }
    }
    let sum: f64 = runs.iter().map(|e| e.summary.wall_time_s).sum();
    let file = VaryFile {
        key: key.clone(),
        values: texts,
        maneuver: setups[0].0.maneuver.name.clone(),
        preset: setups[0].0.source_preset_dir.display().to_string()
            + &args.batch.common.set.iter().map(|o| format!(" with `--set {}`", o.arg)).collect::<String>(),
        mode: args.case.mode.name().to_string(),
        jobs,
        wall_time_s: wall,
        runs_wall_time_sum_s: sum,
        wall_time_ratio: if sum > 0.0 { wall / sum } else { f64::NAN },
        not_run: total - runs.len() - failed.len(),
        runs,
        failed,
    };
    // Whatever failed or was interrupted, what completed is written up.
    write_json(&run_dir.join("vary.json"), &file)?;
    if !file.runs.is_empty() {
        fig_vary(&run_dir, &file)?;
    }
    let md = report(&file);
    std::fs::write(run_dir.join("report.md"), &md).map_err(Error::io(run_dir.join("report.md")))?;
    let which: Vec<String> = file.failed.iter().map(|f| format!("{key}={} {}", f.value, f.suspension)).collect();
    finish_batch(run_dir, &md, interrupted, "vary", &which, total, file.runs.len(), "vary.json, fig-vary and report.md")
}

fn get<'a>(file: &'a VaryFile, value: &str, s: Suspension) -> Option<&'a Summary> {
    file.runs.iter().find(|e| e.value == value && e.summary.suspension == s.name()).map(|e| &e.summary)
}

/// The x coordinate of each value: the value itself when every value is a
/// number, else its position in the list (the report names them).
fn x_positions(values: &[String]) -> (Vec<f64>, bool) {
    let numbers: Option<Vec<f64>> = values.iter().map(|v| v.parse::<f64>().ok().filter(|x| x.is_finite())).collect();
    match numbers {
        Some(xs) => (xs, true),
        None => ((0..values.len()).map(|i| i as f64).collect(), false),
    }
}

/// report.md of a study: one table per suspension, a row per value. The
/// reductions are against the passive car at the same value.
pub fn report(file: &VaryFile) -> String {
    let mut md = format!(
        "# SAVGS study: {}\n\nManoeuvre: {}. Preset: {}. Mode: {}.\nValues: {}.\n\
         Pitch positive nose-up. Beside each extreme, the phase it falls in. \
         A reduction is against the passive car at the same value.\n",
        file.key,
        file.maneuver,
        file.preset,
        file.mode,
        file.values.join(", ")
    );
    for s in Suspension::ALL {
        if !file.runs.iter().any(|e| e.summary.suspension == s.name()) {
            continue;
        }
        let _ = write!(md, "\n## {} ({})\n\n", s.label(), s.name());
        let mut t = if s.is_active() {
            Table::new(&[
                "value",
                "power peak (W)",
                "power mean (W)",
                "regen peak (W)",
                "steady accel pitch (deg)",
                "steady brake pitch (deg), reduction",
                "brake peak pitch (deg), reduction",
                "pitch max (deg)",
                "hold per actuator (W)",
                "max |E_err| (J)",
            ])
        } else {
            Table::new(&[
                "value",
                "pitch max (deg)",
                "pitch min (deg)",
                "steady accel pitch (deg)",
                "steady brake pitch (deg)",
                "clearance var. front / rear (mm)",
                "max |E_err| (J)",
            ])
        };
        for v in &file.values {
            let Some(x) = get(file, v, s) else {
                t.row([v.clone(), "not run".into()]);
                continue;
            };
            if s.is_active() {
                let passive = get(file, v, Suspension::Passive);
                // A figure the runs did not reach (a short run) has no reduction.
                let red = |f: fn(&Summary) -> f64| {
                    passive.map(|p| reduction(f(p), f(x))).filter(|r| r.is_finite()).map(|r| format!(", {r:.0} %")).unwrap_or_default()
                };
                t.row([
                    v.clone(),
                    num(x.power_peak_w),
                    num(x.power_mean_w),
                    num(x.power_peak_regen_w),
                    num(x.pitch_accel_mean_deg),
                    format!("{}{}", num(x.pitch_brake_mean_deg), red(|r| r.pitch_brake_mean_deg)),
                    format!("{}{}", num(x.pitch_brake_peak_deg), red(|r| r.pitch_brake_peak_deg)),
                    format!("{}{}", num(x.pitch_max_deg), in_phase(&x.pitch_max_phase)),
                    num(x.power_hold_per_actuator_w),
                    num(x.energy_error_max_j),
                ]);
            } else {
                t.row([
                    v.clone(),
                    format!("{}{}", num(x.pitch_max_deg), in_phase(&x.pitch_max_phase)),
                    format!("{}{}", num(x.pitch_min_deg), in_phase(&x.pitch_min_phase)),
                    num(x.pitch_accel_mean_deg),
                    num(x.pitch_brake_mean_deg),
                    format!("{} / {}", num(x.clearance_variation_front_mm), num(x.clearance_variation_rear_mm)),
                    num(x.energy_error_max_j),
                ]);
            }
        }
        md += &t.markdown();
    }
    md += &wall_time_line(file.wall_time_s, file.runs.len(), file.jobs, file.runs_wall_time_sum_s, file.wall_time_ratio);
    md += "Figure: fig-vary (power, pitch extremes and steady pitch against the value). Each value's directory holds its config/ and a case directory per suspension.\n";
    let failed: Vec<String> = file.failed.iter().map(|f| format!("{}={}, {}: failed: {}", file.key, f.value, f.suspension, f.error)).collect();
    md += &incomplete_section("study", &failed, file.not_run);
    md
}

/// fig-vary: against the value, the electric power (peak and mean) of the
/// SAVGS cases, the pitch extremes and the steady pitch of every case.
pub fn fig_vary(dir: &Path, file: &VaryFile) -> Result<Vec<PathBuf>, PlotError> {
    let (xs, numeric) = x_positions(&file.values);
    let x_label = if numeric { file.key.clone() } else { format!("{} (value number, 0 = {}; report.md lists them)", file.key, file.values[0]) };
    let series = |s: Suspension, f: fn(&Summary) -> f64| -> Vec<(f64, f64)> {
        // A figure a run did not reach (NaN: a short run has no braking) is left out.
        let mut pts: Vec<(f64, f64)> =
            file.values.iter().zip(&xs).filter_map(|(v, &x)| get(file, v, s).map(|r| (x, f(r)))).filter(|p| p.1.is_finite()).collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        pts
    };
    // A line and its markers; one legend entry per case and style.
    let push = |lines: &mut Vec<Line>, label: String, pts: Vec<(f64, f64)>, c: Suspension, style: Style| {
        if pts.is_empty() {
            return;
        }
        lines.push(Line::new("", pts.clone(), color(c), Style::Points));
        lines.push(Line::new(label, pts, color(c), style));
    };
    let mut power = Vec::new();
    let mut extremes = Vec::new();
    let mut steady = Vec::new();
    for s in Suspension::ALL {
        if s.is_active() {
            push(&mut power, format!("{} peak", s.label()), series(s, |r| r.power_peak_w), s, Style::Solid);
            push(&mut power, format!("{} mean", s.label()), series(s, |r| r.power_mean_w), s, Style::Dashed);
        }
        push(&mut extremes, format!("{} max", s.label()), series(s, |r| r.pitch_max_deg), s, Style::Solid);
        push(&mut extremes, format!("{} min", s.label()), series(s, |r| r.pitch_min_deg), s, Style::Dashed);
        push(&mut steady, format!("{} accelerating", s.label()), series(s, |r| r.pitch_accel_mean_deg), s, Style::Solid);
        push(&mut steady, format!("{} braking", s.label()), series(s, |r| r.pitch_brake_mean_deg), s, Style::Dashed);
    }
    let panel = |title: &str, y_label: &str, lines: Vec<Line>| Panel {
        title: format!("{title} against {}", file.key),
        x_label: x_label.clone(),
        y_label: y_label.into(),
        lines,
        y_range: None,
        cells: Vec::new(),
    };
    // A panel with nothing to draw is left out; so is the figure.
    let panels: Vec<Panel> =
        [("Electric power", "DC power (W)", power), ("Pitch extremes", "Pitch angle (deg)", extremes), ("Steady pitch", "Mean pitch (deg)", steady)]
            .into_iter()
            .filter(|(_, _, lines)| !lines.is_empty())
            .map(|(t, y, lines)| panel(t, y, lines))
            .collect();
    if panels.is_empty() {
        return Ok(Vec::new());
    }
    plot::save(&dir.join("fig-vary"), &panels, 900, 420)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::{Cli, Command};
    use clap::Parser;

    fn summary(suspension: &str, peak: f64, brake: f64) -> Summary {
        let m = savgs_config::Maneuver::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../config/maneuvers/m1.toml")).unwrap();
        let mut s = crate::analysis::summarize(&m, suspension, &Default::default(), &Default::default(), 97.0);
        s.power_peak_w = peak;
        s.power_mean_w = peak / 20.0;
        s.pitch_max_deg = 0.9;
        s.pitch_min_deg = brake - 0.5;
        s.pitch_accel_mean_deg = 0.01;
        s.pitch_brake_mean_deg = brake;
        s.pitch_brake_peak_deg = brake;
        s
    }

    fn file(values: &[&str]) -> VaryFile {
        let mut runs = Vec::new();
        for (i, v) in values.iter().enumerate() {
            runs.push(VaryEntry { value: v.to_string(), summary: summary("passive", 0.0, -1.6) });
            runs.push(VaryEntry { value: v.to_string(), summary: summary("savgs", 1500.0 + 100.0 * i as f64, -0.4 - 0.2 * i as f64) });
        }
        VaryFile {
            key: "control.theta_max_deg".into(),
            values: values.iter().map(|v| v.to_string()).collect(),
            maneuver: "m1".into(),
            preset: "config/presets/sports-car".into(),
            mode: "in-process".into(),
            jobs: 2,
            wall_time_s: 3.0,
            runs_wall_time_sum_s: 5.5,
            wall_time_ratio: 3.0 / 5.5,
            runs,
            failed: vec![VaryFailure { value: values[0].into(), suspension: "savgs-offset".into(), error: "process savgs-drive FL died".into() }],
            not_run: 0,
        }
    }

    #[test]
    fn the_variation_argument_is_parsed_and_checked() {
        let parse = |arg: &str| Cli::try_parse_from(["savgs", "vary", arg]);
        let Command::Vary(a) = parse("control.theta_max_deg=150, 170").unwrap().command else { panic!("not vary") };
        assert_eq!(a.variation.target, "control.theta_max_deg");
        assert_eq!(a.variation.value_texts(), ["150", "170"]);
        assert_eq!(a.variation.values[1].arg, "control.theta_max_deg=170");
        assert_eq!(a.case.maneuver, "m1");
        assert_eq!(a.case.mode, crate::cli::Mode::InProcess);
        // A bare word is a string value, as for --set.
        let Command::Vary(a) = parse("actuator.generating_limit_mode=commanded-torque,overhauling-load").unwrap().command else { panic!() };
        assert_eq!(a.variation.value_texts(), ["commanded-torque", "overhauling-load"]);
        for (bad, says) in [
            ("control.theta_max_deg", "expected FILE.KEY=V1,V2"),
            ("control.theta_max_deg=150,,170", "an empty value"),
            ("control.theta_max_deg=150,150", "given twice"),
            ("nofile.x=1,2", "nofile"),
        ] {
            let e = parse(bad).unwrap_err().to_string();
            assert!(e.contains(says), "{bad}: {e}");
        }
    }

    #[test]
    fn the_report_has_a_row_per_value_with_reductions_against_the_passive_car() {
        let md = report(&file(&["150", "170"]));
        assert!(md.contains("# SAVGS study: control.theta_max_deg"), "{md}");
        assert!(md.contains("## SAVGS w/o offset (savgs)") && md.contains("## Passive (passive)"), "{md}");
        // -0.4 against -1.6: 75 % lower; -0.6: 62 %.
        assert!(md.contains("| 150 | 1500 |") && md.contains("-0.400, 75 %"), "{md}");
        assert!(md.contains("| 170 | 1600 |") && md.contains("-0.600, 62 %"), "{md}");
        assert!(
            md.contains("## Incomplete study") && md.contains("control.theta_max_deg=150, savgs-offset: failed: process savgs-drive FL died"),
            "{md}"
        );
        assert!(!md.contains("## SAVGS w/ offset"), "no table for a case with no run: {md}");
        assert!(md.contains("add up to 5.5 s (ratio 0.55)"), "{md}");
    }

    #[test]
    fn numeric_values_are_their_own_x_and_words_their_index() {
        assert_eq!(x_positions(&["1.2".into(), "0.8".into()]), (vec![1.2, 0.8], true));
        assert_eq!(x_positions(&["commanded-torque".into(), "overhauling-load".into()]), (vec![0.0, 1.0], false));
        assert_eq!(value_dir_name("maneuver.name", "a b/c"), "maneuver.name=a_b_c");
        let texts = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        assert!(check_value_dirs("k", &texts(&["1.0", "1", "2"])).is_ok());
        let e = check_value_dirs("k", &texts(&["\"a/b\"", "2", "\"a_b\""])).unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert!(e.to_string().contains("`\"a/b\"` and `\"a_b\"` would share the directory k=\"a_b\""), "{e}");
    }

    #[test]
    fn the_figure_is_written_for_numeric_and_word_values() {
        // Removed when the test ends, passed or failed.
        struct Dir(PathBuf);
        impl Drop for Dir {
            fn drop(&mut self) {
                let _ = std::fs::remove_dir_all(&self.0);
            }
        }
        let guard = Dir(std::env::temp_dir().join(format!("savgs-vary-fig-{}", std::process::id())));
        let dir = guard.0.clone();
        std::fs::create_dir_all(&dir).unwrap();
        for values in [&["150", "170"][..], &["commanded-torque", "overhauling-load"][..]] {
            let written = fig_vary(&dir, &file(values)).unwrap();
            assert_eq!(written.len(), 2, "PNG and SVG: {written:?}");
            for p in &written {
                assert!(std::fs::metadata(p).unwrap().len() > 1000, "{}", p.display());
            }
        }
        // Runs too short to reach any figure: no figure, and no error.
        let mut f = file(&["150", "170"]);
        for e in &mut f.runs {
            e.summary = summary(&e.summary.suspension.clone(), f64::NAN, f64::NAN);
            e.summary.power_mean_w = f64::NAN;
            e.summary.pitch_max_deg = f64::NAN;
            e.summary.pitch_min_deg = f64::NAN;
            e.summary.pitch_accel_mean_deg = f64::NAN;
        }
        assert!(fig_vary(&dir, &f).unwrap().is_empty());
    }
}
