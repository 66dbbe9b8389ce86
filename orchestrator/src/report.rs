//! report.md: each result of the paper's section V (listed in
//! docs/validation.md) beside this tool's value and the relative difference.

use crate::analysis::Summary;
use crate::paper::{self, m1, m2, Stated};
use crate::table::{self, num, num_if, Table};
use savgs_config::actuator::GeneratingLimitMode;
use savgs_config::Suspension;
use std::fmt::Write;

/// One line of the comparison table.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub result: String,
    /// The paper's value as a number, where it gives one.
    pub paper: Option<f64>,
    /// The paper's statement, as written.
    pub paper_text: String,
    pub tool: f64,
    pub unit: &'static str,
}

impl Row {
    fn new(result: impl Into<String>, paper: Option<f64>, paper_text: impl Into<String>, tool: f64, unit: &'static str) -> Row {
        Row { result: result.into(), paper, paper_text: paper_text.into(), tool, unit }
    }

    fn stated(result: impl Into<String>, paper: Stated, tool: f64, unit: &'static str) -> Row {
        Row::new(result, Some(paper.value), paper.text, tool, unit)
    }

    /// (tool - paper) / |paper|, where the paper gives a non-zero number.
    pub fn relative_difference(&self) -> Option<f64> {
        self.paper.filter(|p| *p != 0.0).map(|p| (self.tool - p) / p.abs())
    }
}

fn find(cases: &[Summary], s: Suspension) -> Option<&Summary> {
    cases.iter().find(|c| c.suspension == s.name())
}

/// Reduction of |active| relative to |passive|, in percent.
pub(crate) fn reduction(passive: f64, active: f64) -> f64 {
    100.0 * (1.0 - active.abs() / passive.abs())
}

/// The manoeuvre-1 rows from the three cases' summaries (those present).
pub fn m1_rows(cases: &[Summary]) -> Vec<Row> {
    let mut rows = Vec::new();
    let passive = find(cases, Suspension::Passive);
    let [low, high] = m1::TRANSIENT_REDUCTION_PCT;
    let transients = format!("{low}-{high} %");
    for s in [Suspension::Savgs, Suspension::SavgsOffset] {
        let Some(c) = find(cases, s) else { continue };
        rows.push(Row::stated(format!("M1 steady acceleration pitch, {}", s.label()), m1::ACCEL_PITCH_DEG, c.pitch_accel_mean_deg, "deg"));
        if let Some(p) = passive {
            rows.push(Row::stated(
                format!("M1 steady braking pitch reduction, {}", s.label()),
                m1::BRAKE_PITCH_REDUCTION_PCT,
                reduction(p.pitch_brake_mean_deg, c.pitch_brake_mean_deg),
                "%",
            ));
            rows.push(Row::new(
                format!("M1 braking peak (transient) reduction, {}", s.label()),
                None,
                format!("{transients} in transients; the offset improves them"),
                reduction(p.pitch_brake_peak_deg, c.pitch_brake_peak_deg),
                "%",
            ));
            rows.push(Row::new(
                format!("M1 acceleration peak (transient) reduction, {}", s.label()),
                None,
                format!("{transients} in transients"),
                reduction(p.pitch_accel_peak_deg, c.pitch_accel_peak_deg),
                "%",
            ));
        }
        let (peak, mean) = m1::power(s.uses_offset());
        rows.push(Row::stated(format!("M1 electric power peak, {}", s.label()), peak, c.power_peak_w, "W"));
        rows.push(Row::stated(format!("M1 electric power mean, {}", s.label()), mean, c.power_mean_w, "W"));
        rows.push(Row::stated(format!("M1 peak regeneration, {}", s.label()), m1::REGEN_PEAK_W, c.power_peak_regen_w, "W"));
        let speed = m1::GENERATING_LINK_SPEED_RAD_S;
        rows.push(Row::new(
            format!("M1 highest link speed while generating (Fig. 16), {}", s.label()),
            Some(speed.value),
            // Fig. 16 plots the offset case only: the figure is the paper's
            // limit, not a measured no-offset value.
            if s.uses_offset() { speed.text.to_string() } else { format!("{} (Fig. 16 shows the offset case only)", speed.text) },
            c.link_speed_generating_max_rad_s,
            "rad/s",
        ));
        if s.uses_offset() {
            rows.push(Row::stated("Power to hold the offset, per actuator", m1::HOLD_OFFSET_W, c.power_hold_per_actuator_w, "W"));
        }
    }
    for c in cases {
        rows.push(Row::stated(format!("M1 energy input, {}", c.suspension), m1::ENERGY_INPUT_KJ, c.energy_input_j / 1e3, "kJ"));
        rows.push(Row::stated(format!("M1 max |E_err|, {}", c.suspension), m1::ENERGY_ERROR_J, c.energy_error_max_j, "J"));
    }
    rows
}

/// The model settings a deviation note refers to.
#[derive(Debug, Clone, Copy)]
pub struct NoteContext {
    /// The end of braking: when the car comes to rest [s].
    pub brake_end_s: f64,
    /// P_max of eq. (25) per actuator [W].
    pub power_limit_w: f64,
    /// control.toml `blend_uses_abs_ax`.
    pub blend_uses_abs_ax: bool,
    /// Sat A's upper bound [deg].
    pub theta_max_deg: f64,
    /// actuator.toml `generating_limit_mode` (eq. 23a).
    pub generating_limit_mode: GeneratingLimitMode,
}

/// For each SAVGS case whose power peak is outside x/÷ 1.5 of the paper's,
/// a note that says when it is drawn and by which drives, from the run's
/// own data, and the model choice behind it where the data show it.
pub fn m1_deviations(cases: &[Summary], ctx: &NoteContext) -> Vec<String> {
    let mut notes = Vec::new();
    let stop = ctx.brake_end_s;
    for s in [Suspension::Savgs, Suspension::SavgsOffset] {
        let Some(c) = find(cases, s) else { continue };
        let peak = m1::power(s.uses_offset()).0.value;
        if paper::within_power_factor(c.power_peak_w, peak) {
            continue;
        }
        let at_stop = (c.power_peak_time_s - stop).abs() <= 0.25;
        // Within 10 % of P_max: a drive on its power limit.
        let on_limit_w = 0.9 * ctx.power_limit_w;
        let on_limit = c.power_peak_corners_w.iter().filter(|&&p| p >= on_limit_w).count();
        let corners: Vec<String> = savgs_config::Corner::ALL
            .iter()
            .map(|k| format!("{k} {:.0} W at {:.0} deg", c.power_peak_corners_w[*k as usize], c.power_peak_link_angles_deg[*k as usize]))
            .collect();
        let mut note = format!(
            "{}: the electric power peak of {:.0} W is outside x/÷ 1.5 of the paper's {peak:.0} W. It is drawn at t = {:.3} s{}, \
             with {on_limit} of the four drives within 10 % of their {:.0} W limit ({}). Away from the stop (leaving out 0.25 s either \
             side of t = {stop:.3} s) the peak is {:.0} W ({:+.0} % of the paper). `fig15-peak-{}` shows each drive around it.",
            s.label(),
            c.power_peak_w,
            c.power_peak_time_s,
            if at_stop { ", as the car comes to rest" } else { "" },
            ctx.power_limit_w,
            corners.join(", "),
            c.power_peak_away_from_stop_w,
            100.0 * (c.power_peak_away_from_stop_w / peak - 1.0),
            s.name()
        );
        // Near a dead centre of the link (0 or 180 deg), where eq. (19)
        // gives the strut little torque on it: within 30 deg of either.
        let near_dead_centre = c.power_peak_link_angles_deg.iter().all(|&a| a <= 30.0 || a >= 150.0);
        let fronts_on_limit = c.power_peak_corners_w[..2].iter().all(|&p| p >= on_limit_w);
        if s == Suspension::Savgs && at_stop && fronts_on_limit && near_dead_centre && ctx.blend_uses_abs_ax {
            let speed_limit = match ctx.generating_limit_mode {
                GeneratingLimitMode::OverhaulingLoad => "the generating speed limit of eq. (23a)",
                GeneratingLimitMode::CommandedTorque => {
                    "the motoring speed limit of eq. (23a) (`generating_limit_mode = \"commanded-torque\"`: they then generate above \
                     the generating one)"
                }
            };
            let rears = if c.power_peak_corners_w[2..].iter().all(|&p| p >= on_limit_w) { "are on theirs too" } else { "climb towards theirs" };
            note += &format!(
                " The cause is a documented model choice: the blend f of eq. (21a) uses |a_x| (control.toml `blend_uses_abs_ax = true`; \
                 docs/model.md, \"The pitch controller\": braking must behave like accelerating). While braking, f follows the measured link angle, so the \
                 front links integrate towards Sat A's {:.0} deg, and without the offset the rear links stay at 0 deg. As the car \
                 stands the chassis pitches back, and block A's derivative gains (Table III) move both axles' references at once: the \
                 front links down from Sat A, the rear links up from 0 deg. Both sit near a dead centre of the link, where the \
                 strut's torque on it is small (eq. 19): the front drives motor on their power limit to bring their links (and the \
                 rotor inertia reflected through the gearbox) up to {speed_limit}, while the rear drives, \
                 lifting the rear, {rears}. The overlap lasts a few milliseconds, and within the ranges of choices \
                 the paper leaves open (the rotor inertia, the anti-dive geometry, the brake's fade band) it falls on either side of \
                 the bound (docs/validation.md, \"The no-offset power peak\"; `savgs vary actuator.rotor_inertia_kg_cm2=0.8,1.2,1.6` or `savgs \
                 vary vehicle.brakes.smoothing_rad_s=0.2,0.3,1.0` measures it). With the paper's signed a_x (`--set control.blend_uses_abs_ax=false`) the front links brake at about \
                 80 deg, where the strut's torque is largest, and regenerate as they come down, so the peak stays near the paper's; \
                 but the integrating action in braking is gone, and with it the braking result. docs/validation.md gives the \
                 measured figures of both.",
                ctx.theta_max_deg
            );
        }
        notes.push(note);
    }
    notes
}

/// The markdown table of `rows`.
pub fn table(rows: &[Row]) -> String {
    let mut t = Table::new(&["result", "paper", "this tool", "relative difference"]);
    for r in rows {
        let rel = r.relative_difference().map(|d| format!("{:+.1} %", d * 100.0)).unwrap_or_else(|| table::NONE.into());
        t.row([r.result.clone(), r.paper_text.clone(), format!("{} {}", num(r.tool), r.unit), rel]);
    }
    t.markdown()
}

/// The key figures of each case, one column per case, for the terminal and
/// the report. The passive car has no drives: its power cells are `-`.
pub fn key_figures(cases: &[Summary]) -> String {
    type Get = fn(&Summary) -> f64;
    // (label, figure, needs the drives)
    let rows: [(&str, Get, bool); 14] = [
        ("0-cruise time (s)", |s| s.accel_time_s, false),
        ("braking mean decel (g)", |s| s.brake_mean_decel_g, false),
        ("pitch max (deg)", |s| s.pitch_max_deg, false),
        ("pitch min (deg)", |s| s.pitch_min_deg, false),
        ("steady accel pitch (deg)", |s| s.pitch_accel_mean_deg, false),
        ("steady brake pitch (deg)", |s| s.pitch_brake_mean_deg, false),
        ("brake peak pitch (deg)", |s| s.pitch_brake_peak_deg, false),
        ("clearance var. front (mm)", |s| s.clearance_variation_front_mm, false),
        ("clearance var. rear (mm)", |s| s.clearance_variation_rear_mm, false),
        ("power peak (W)", |s| s.power_peak_w, true),
        ("power mean (W)", |s| s.power_mean_w, true),
        ("regen peak (W)", |s| s.power_peak_regen_w, true),
        ("energy input (kJ)", |s| s.energy_input_j / 1e3, false),
        ("max |E_err| (J)", |s| s.energy_error_max_j, false),
    ];
    let mut header = vec![String::new()];
    header.extend(cases.iter().map(|c| c.suspension.clone()));
    let mut t = Table::new(&header);
    for (name, get, needs_drives) in rows {
        let mut cells = vec![name.to_string()];
        for c in cases {
            // The extremes say in which phase they fall: a nose-up peak in
            // the lead-out is the rebound after the stop, not the launch.
            let phase = match name {
                "pitch max (deg)" => in_phase(&c.pitch_max_phase),
                "pitch min (deg)" => in_phase(&c.pitch_min_phase),
                _ => String::new(),
            };
            let figure = num_if(!needs_drives || has_drives(c), get(c));
            cells.push(if figure == table::NONE { figure } else { figure + &phase });
        }
        t.row(cells);
    }
    let mut cells = vec!["samples recorded/expected".to_string()];
    cells.extend(cases.iter().map(|c| format!("{}/{}", c.samples_recorded, c.samples_expected)));
    t.row(cells);
    let mut cells = vec!["wall time (s)".to_string()];
    cells.extend(cases.iter().map(|c| num(c.wall_time_s)));
    t.row(cells);
    t.markdown()
}

/// Whether the case has drives (an active suspension): the power figures
/// apply to it.
pub(crate) fn has_drives(s: &Summary) -> bool {
    Suspension::parse(&s.suspension).is_some_and(|s| s.is_active())
}

/// " (phase)" for a table cell, or nothing when the phase is unknown.
pub(crate) fn in_phase(phase: &Option<String>) -> String {
    phase.as_deref().map(|p| format!(" ({p})")).unwrap_or_default()
}

/// The largest pitch magnitude of a run [deg].
fn peak_abs(s: &Summary) -> f64 {
    s.pitch_max_deg.abs().max(s.pitch_min_deg.abs())
}

/// report.md of a manoeuvre-2 sweep (paper Fig. 17 and section V-C-2).
pub fn sweep_report(file: &crate::commands::SweepFile) -> String {
    let mut durations: Vec<f64> = file.runs.iter().map(|e| e.phase_duration_s).collect();
    durations.sort_by(f64::total_cmp);
    durations.dedup();
    let get = |d: f64, s: Suspension| file.runs.iter().find(|e| e.phase_duration_s == d && e.summary.suspension == s.name()).map(|e| &e.summary);
    let mut md = format!(
        "# SAVGS sweep: {}\n\nPreset: {}.\nPitch positive nose-up; peak = largest |pitch| of the run. Beside each extreme, the phase it falls in: \
         one in `cruise` is the transient just after the acceleration ramp ends, one in `lead-out` the transient after braking.\n\n",
        file.maneuver, file.preset
    );
    let mut t = Table::new(&["ramp (s)", "passive max/min (deg)", "savgs max/min (deg)", "savgs-offset max/min (deg)", "offset beats no offset"]);
    for &d in &durations {
        let cell = |s: Suspension| {
            get(d, s)
                .map(|x| {
                    format!("{}{} / {}{}", num(x.pitch_max_deg), in_phase(&x.pitch_max_phase), num(x.pitch_min_deg), in_phase(&x.pitch_min_phase))
                })
                .unwrap_or_else(|| table::NONE.into())
        };
        let beats = match (get(d, Suspension::Savgs), get(d, Suspension::SavgsOffset)) {
            (Some(a), Some(b)) => if peak_abs(b) < peak_abs(a) { "yes" } else { "no" }.to_string(),
            _ => table::NONE.into(),
        };
        t.row([d.to_string(), cell(Suspension::Passive), cell(Suspension::Savgs), cell(Suspension::SavgsOffset), beats]);
    }
    md += &t.markdown();
    if let Some(&d) = durations.first() {
        let mut rows = Vec::new();
        if let Some(p) = get(d, Suspension::Passive) {
            for (s, cut) in [(Suspension::Savgs, m2::PEAK_PITCH_CUT_DEG), (Suspension::SavgsOffset, m2::PEAK_PITCH_CUT_OFFSET_DEG)] {
                if let Some(c) = get(d, s) {
                    rows.push(Row::stated(format!("M2 {d} s: peak pitch reduction, {}", s.label()), cut, peak_abs(p) - peak_abs(c), "deg"));
                }
            }
            let (front, rear) = (p.clearance_variation_front_mm, p.clearance_variation_rear_mm);
            rows.push(Row::stated(format!("M2 {d} s: clearance variation front, passive"), m2::CLEARANCE_FRONT_PASSIVE_MM, front, "mm"));
            rows.push(Row::stated(format!("M2 {d} s: clearance variation rear, passive"), m2::CLEARANCE_REAR_PASSIVE_MM, rear, "mm"));
            if let Some(c) = get(d, Suspension::SavgsOffset) {
                let (front_c, rear_c) = (c.clearance_variation_front_mm, c.clearance_variation_rear_mm);
                rows.push(Row::stated(format!("M2 {d} s: clearance variation front, SAVGS w/ offset"), m2::CLEARANCE_FRONT_OFFSET_MM, front_c, "mm"));
                rows.push(Row::stated(format!("M2 {d} s: clearance variation rear, SAVGS w/ offset"), m2::CLEARANCE_REAR_OFFSET_MM, rear_c, "mm"));
                let [front_cut, rear_cut] = m2::clearance_reduction_pct();
                let row = |what: &str, paper: f64, tool: f64| {
                    Row::new(format!("M2 {d} s: {what} clearance variation reduction"), Some(paper), format!("{paper:.0} %"), tool, "%")
                };
                rows.push(row("front", front_cut, reduction(front, front_c)));
                rows.push(row("rear", rear_cut, reduction(rear, rear_c)));
            }
        }
        if !rows.is_empty() {
            let _ = write!(md, "\n## Against the paper ({d} s ramps)\n\n{}", table(&rows));
        }
    }
    md += &wall_time_line(file.wall_time_s, file.runs.len(), file.jobs, file.runs_wall_time_sum_s, file.wall_time_ratio);
    let failed: Vec<String> = file.failed.iter().map(|f| format!("ramp {} s, {}: failed: {}", f.phase_duration_s, f.suspension, f.error)).collect();
    md += &incomplete_section("sweep", &failed, file.not_run);
    md
}

/// A batch's (a sweep's or a study's) wall-time line for its report.md.
pub(crate) fn wall_time_line(wall_time_s: f64, runs: usize, jobs: usize, runs_wall_time_sum_s: f64, ratio: f64) -> String {
    format!(
        "\nWall time: {wall_time_s:.1} s for {runs} runs, {jobs} at a time; the runs' own wall times add up to {runs_wall_time_sum_s:.1} s (ratio {ratio:.2}).\n"
    )
}

/// A batch's "Incomplete" section: one line per failed run, and the runs
/// Ctrl-C left unstarted; nothing when the batch is complete.
pub(crate) fn incomplete_section(what: &str, failed: &[String], not_run: usize) -> String {
    let mut md = String::new();
    if !failed.is_empty() || not_run > 0 {
        let _ = write!(md, "\n## Incomplete {what}\n\n");
        for f in failed {
            let _ = writeln!(md, "- {f}");
        }
        if not_run > 0 {
            let _ = writeln!(md, "- {not_run} runs not run (interrupted)");
        }
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    fn summary(suspension: &str, peak: f64, at: f64, away: f64) -> Summary {
        let d = crate::analysis::RunData::default();
        let m = savgs_config::Maneuver::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../config/maneuvers/m1.toml")).unwrap();
        let mut s = crate::analysis::summarize(&m, suspension, &d, &crate::analysis::RunMeta::default(), 97.0);
        s.power_peak_w = peak;
        s.power_peak_time_s = at;
        s.power_peak_away_from_stop_w = away;
        s
    }

    fn ctx(abs: bool) -> NoteContext {
        NoteContext {
            brake_end_s: 12.075,
            power_limit_w: 500.0,
            blend_uses_abs_ax: abs,
            theta_max_deg: 170.0,
            generating_limit_mode: GeneratingLimitMode::OverhaulingLoad,
        }
    }

    #[test]
    fn the_key_figures_name_the_phase_of_each_pitch_extreme() {
        let mut a = summary("savgs", 1855.0, 12.095, 1039.0);
        a.pitch_max_deg = 0.935;
        a.pitch_max_phase = Some("lead-out".into());
        a.pitch_min_deg = -1.22;
        a.pitch_min_phase = Some("brake".into());
        let t = key_figures(&[a.clone()]);
        assert!(t.contains("| pitch max (deg) | 0.935 (lead-out) |"), "{t}");
        assert!(t.contains("| pitch min (deg) | -1.22 (brake) |"), "{t}");
        assert!(t.contains("| power peak (W) | 1855 |"), "no phase on other rows: {t}");
        // The passive car has no drives: its power figures do not apply.
        let mut p = summary("passive", 0.0, 0.0, 0.0);
        p.energy_input_j = 709_812.0;
        let t = key_figures(&[p, a]);
        for row in [
            "| power peak (W) | - | 1855 |",
            "| power mean (W) | - |",
            "| regen peak (W) | - |",
            "| energy input (kJ) | 710 |",
            "| max \\|E_err\\| (J) |",
        ] {
            assert!(t.contains(row), "{row}: {t}");
        }
    }

    #[test]
    fn a_power_peak_out_of_bounds_is_explained_with_its_time_and_drives() {
        let mut a = summary("savgs", 1855.0, 12.095, 1039.0);
        a.power_peak_corners_w = [491.0, 491.0, 436.0, 436.0];
        a.power_peak_link_angles_deg = [168.0, 168.0, 1.0, 1.0];
        let cases = [a.clone(), summary("savgs-offset", 1990.0, 0.08, 1990.0)];
        let notes = m1_deviations(&cases, &ctx(true));
        assert_eq!(notes.len(), 1, "{notes:?}");
        let n = &notes[0];
        assert!(n.contains("1855 W") && n.contains("t = 12.095 s, as the car comes to rest") && n.contains("1039 W"), "{n}");
        assert!(n.contains("2 of the four drives") && n.contains("FL 491 W at 168 deg") && n.contains("RR 436 W at 1 deg"), "{n}");
        assert!(n.contains("blend_uses_abs_ax = true") && n.contains("Sat A's 170 deg") && n.contains("eq. (23a)"), "{n}");
        assert!(n.contains("`fig15-peak-savgs` shows each drive around it"), "{n}");
        assert!(n.contains("`savgs vary actuator.rotor_inertia_kg_cm2=0.8,1.2,1.6`"), "the study that measures it: {n}");
        // The literal speed-limit mode: the links run to the motoring limit.
        let literal = NoteContext { generating_limit_mode: GeneratingLimitMode::CommandedTorque, ..ctx(true) };
        let l = &m1_deviations(&cases, &literal)[0];
        assert!(l.contains("up to the motoring speed limit") && l.contains("commanded-torque"), "{l}");
        assert!(n.contains("rear drives, lifting the rear, climb towards theirs"), "{n}");
        let mut all4 = a.clone();
        all4.power_peak_corners_w = [496.0, 496.0, 494.0, 494.0];
        let f = &m1_deviations(&[all4], &literal)[0];
        assert!(f.contains("4 of the four drives") && f.contains("lifting the rear, are on theirs too"), "{f}");
        // The cause is named only where the data show it.
        let signed = m1_deviations(&cases, &ctx(false));
        assert!(!signed[0].contains("The cause"), "{}", signed[0]);
        // The front drives not on their limit: another cause.
        a.power_peak_corners_w = [300.0, 300.0, 496.0, 496.0];
        let rears = m1_deviations(&[a.clone()], &ctx(true));
        assert!(rears[0].contains("2 of the four drives") && !rears[0].contains("The cause"), "{}", rears[0]);
        a.power_peak_corners_w = [496.0; 4];
        a.power_peak_link_angles_deg = [90.0, 90.0, 2.0, 2.0];
        let mid = m1_deviations(&[a], &ctx(true));
        assert!(!mid[0].contains("The cause"), "{}", mid[0]);
    }

    #[test]
    fn relative_difference_and_reduction() {
        let r = Row::new("x", Some(200.0), "200", 150.0, "W");
        assert_eq!(r.relative_difference(), Some(-0.25));
        let r = Row::new("x", Some(0.0), "0", 0.01, "deg");
        assert_eq!(r.relative_difference(), None);
        assert!((reduction(-1.0, -0.4) - 60.0).abs() < 1e-12);
        let t = table(&[Row::new("power", Some(100.0), "100 W", 110.0, "W")]);
        assert!(t.contains("| power | 100 W | 110 W | +10.0 % |"), "{t}");
    }
}
