//! The paper's result figures (12-17) from the runs' time series, labelled
//! like the paper's. Figures 7 and 9 come from `savgs study` and `savgs maps`.

use crate::analysis::{RunData, ALL_TIME};
use crate::plot::{self, Line, Panel, PlotError, Style};
use savgs_config::Suspension;
use std::path::{Path, PathBuf};

/// Reduce a series to at most about `2 * buckets` points without losing its
/// extremes: the samples are cut into `buckets` stretches of equal length and
/// each keeps its smallest and its largest sample, in time order. A 15 s run
/// at 1 kHz has 15 000 points, far more than a figure resolves, but a power
/// peak lasts one period: taking every n-th sample would miss it, and the
/// figure would contradict the summary.
fn decimate(xs: &[f64], ys: &[f64], buckets: usize) -> Vec<(f64, f64)> {
    let n = xs.len().min(ys.len());
    let per = n.div_ceil(buckets.max(1)).max(1);
    if per <= 2 {
        return xs.iter().zip(ys).map(|(&x, &y)| (x, y)).collect();
    }
    let mut out = Vec::with_capacity(2 * n / per + 2);
    let mut start = 0;
    while start < n {
        let end = (start + per).min(n);
        let (mut lo, mut hi) = (start, start);
        for k in start..end {
            // NaN compares false both ways, so a NaN sample is never kept
            // over a finite one (plot.rs drops non-finite points).
            if ys[k] < ys[lo] || !ys[lo].is_finite() {
                lo = k;
            }
            if ys[k] > ys[hi] || !ys[hi].is_finite() {
                hi = k;
            }
        }
        let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push((xs[a], ys[a]));
        if b != a {
            out.push((xs[b], ys[b]));
        }
        start = end;
    }
    out
}

/// Stretches per series: at most 3000 points on the ~780 px wide plotting
/// area of a 900 px figure, a few per pixel column.
const BUCKETS: usize = 1500;

pub(crate) fn color(s: Suspension) -> usize {
    match s {
        Suspension::Passive => 0,
        Suspension::Savgs => 2,
        Suspension::SavgsOffset => 1,
    }
}

/// Fig. 12: forward speed, reference and actual.
pub fn fig12_speed(dir: &Path, d: &RunData) -> Result<Vec<PathBuf>, PlotError> {
    let panel = Panel {
        title: "Fig. 12: forward speed".into(),
        x_label: "Time (s)".into(),
        y_label: "Forward speed (m/s)".into(),
        lines: vec![
            Line::new("Reference", decimate(&d.t, &d.speed_ref, BUCKETS), 2, Style::Dashed),
            Line::new("Actual", decimate(&d.t, &d.speed, BUCKETS), 1, Style::Solid),
        ],
        y_range: None,
        cells: Vec::new(),
    };
    plot::save(&dir.join("fig12-speed"), &[panel], 900, 500)
}

/// Fig. 13: input, output and accumulated energy terms, and |E_err|.
pub fn fig13_energy(dir: &Path, d: &RunData, case: Suspension) -> Result<Vec<PathBuf>, PlotError> {
    let kj = |v: &[f64]| v.iter().map(|x| x * 1e-3).collect::<Vec<_>>();
    let abs_err: Vec<f64> = d.energy_error.iter().map(|e| e.abs()).collect();
    let top = Panel {
        title: format!("Fig. 13: energy terms ({})", case.label()),
        x_label: "Time (s)".into(),
        y_label: "Energy terms (kJ)".into(),
        lines: vec![
            Line::new("E_in", decimate(&d.t, &kj(&d.energy_in), BUCKETS), 1, Style::Solid),
            Line::new("E_out", decimate(&d.t, &kj(&d.energy_out), BUCKETS), 2, Style::Solid),
            Line::new("dE_sys", decimate(&d.t, &kj(&d.energy_sys_delta), BUCKETS), 3, Style::Dashed),
        ],
        y_range: None,
        cells: Vec::new(),
    };
    let bottom = Panel {
        title: "Energy balance error, eq. (26)".into(),
        x_label: "Time (s)".into(),
        y_label: "|E_err| (J)".into(),
        lines: vec![Line::new("|E_err|", decimate(&d.t, &abs_err, BUCKETS), 0, Style::Solid)],
        y_range: None,
        cells: Vec::new(),
    };
    plot::save(&dir.join(format!("fig13-energy-{}", case.name())), &[top, bottom], 900, 400)
}

/// The passive car's peak |pitch|: the normaliser of Figs. 14 and 17.
pub fn passive_peak(d: &RunData) -> f64 {
    d.pitch.iter().fold(0.0f64, |a, &b| a.max(b.abs()))
}

/// Fig. 14: pitch normalised by the passive car's peak, three cases.
pub fn fig14_pitch(dir: &Path, cases: &[(Suspension, &RunData)]) -> Result<Vec<PathBuf>, PlotError> {
    let norm = cases.iter().find(|(s, _)| *s == Suspension::Passive).map(|(_, d)| passive_peak(d)).filter(|p| *p > 0.0);
    let (y_label, scale) = match norm {
        Some(p) => ("Normalized pitch angle (-)".to_string(), 1.0 / p),
        None => ("Pitch angle (deg)".to_string(), 180.0 / std::f64::consts::PI),
    };
    let lines = cases
        .iter()
        .map(|(c, d)| {
            let y: Vec<f64> = d.pitch.iter().map(|p| p * scale).collect();
            let style = if *c == Suspension::Savgs { Style::Dashed } else { Style::Solid };
            Line::new(c.label(), decimate(&d.t, &y, BUCKETS), color(*c), style)
        })
        .collect();
    let panel = Panel { title: "Fig. 14: pitch angle (positive nose-up)".into(), x_label: "Time (s)".into(), y_label, lines, ..Default::default() };
    plot::save(&dir.join("fig14-pitch"), &[panel], 900, 500)
}

/// Fig. 15: total DC power [kW] and cumulative energy [kJ] of the four
/// actuators, with and without offset.
pub fn fig15_power(dir: &Path, cases: &[(Suspension, &RunData)]) -> Result<Vec<PathBuf>, PlotError> {
    let mut lines = Vec::new();
    for (c, d) in cases.iter().filter(|(c, d)| c.is_active() && d.has_drives()) {
        let p: Vec<f64> = (0..d.len()).map(|k| d.total_dc_power(k) * 1e-3).collect();
        let mut e = Vec::with_capacity(d.len());
        let mut acc = 0.0;
        for (k, p_k) in p.iter().enumerate() {
            let dt = if k + 1 < d.len() { d.t[k + 1] - d.t[k] } else { 0.0 };
            e.push(acc);
            acc += p_k * dt;
        }
        let tag = if c.uses_offset() { "w/ offset" } else { "w/o offset" };
        lines.push(Line::new(format!("Total power {tag}"), decimate(&d.t, &p, BUCKETS), color(*c), Style::Solid));
        lines.push(Line::new(format!("Total energy {tag}"), decimate(&d.t, &e, BUCKETS), color(*c), Style::Dashed));
    }
    let panel = Panel {
        title: "Fig. 15: electric power and energy of the four actuators".into(),
        x_label: "Time (s)".into(),
        y_label: "DC power (kW) and energy (kJ)".into(),
        lines,
        y_range: None,
        cells: Vec::new(),
    };
    plot::save(&dir.join("fig15-power"), &[panel], 900, 500)
}

/// Half-width of the window around the power peak [s].
const PEAK_WINDOW_S: f64 = 0.3;

/// Companion of Fig. 15: what the four drives do around the instant of a
/// case's power peak, at full resolution: the DC power of each drive and the
/// total (top), and each link's rotation (bottom). The peak is a sum of four
/// drives over a few periods, which Fig. 15's scale cannot show. `None` when
/// the case has no drives.
pub fn fig15_peak(dir: &Path, case: Suspension, d: &RunData) -> Result<Option<Vec<PathBuf>>, PlotError> {
    if !d.has_drives() || d.is_empty() {
        return Ok(None);
    }
    let total: Vec<f64> = (0..d.len()).map(|k| d.total_dc_power(k)).collect();
    let Some(peak) = crate::analysis::extreme_at(&d.t, &total, ALL_TIME, true) else { return Ok(None) };
    let t_peak = d.t[peak];
    let window: Vec<usize> = (0..d.len()).filter(|&k| (d.t[k] - t_peak).abs() <= PEAK_WINDOW_S).collect();
    let series = |v: &[f64], scale: f64| window.iter().map(|&k| (d.t[k], v[k] * scale)).collect::<Vec<_>>();
    let names = ["FL", "FR", "RL", "RR"];
    // Left and right drives of an axle coincide in a straight line: the
    // right one dashed, so both show.
    let style = |c: usize| if c.is_multiple_of(2) { Style::Solid } else { Style::Dashed };
    let axle_color = |c: usize| if c < 2 { 1 } else { 3 };
    let mut power_lines = vec![Line::new("total", series(&total, 1.0), 0, Style::Solid)];
    let mut angle_lines = Vec::new();
    for (c, &name) in names.iter().enumerate() {
        if d.dc_power[c].is_empty() {
            continue;
        }
        power_lines.push(Line::new(name, series(&d.dc_power[c], 1.0), axle_color(c), style(c)));
        angle_lines.push(Line::new(name, series(&d.link_angle[c], 180.0 / std::f64::consts::PI), axle_color(c), style(c)));
    }
    let top = Panel {
        title: format!("{}: DC power around its peak ({:.0} W at t = {:.3} s)", case.label(), total[peak], t_peak),
        x_label: "Time (s)".into(),
        y_label: "DC power (W)".into(),
        lines: power_lines,
        y_range: None,
        cells: Vec::new(),
    };
    let bottom = Panel {
        title: "Link rotation".into(),
        x_label: "Time (s)".into(),
        y_label: "Rotation (deg)".into(),
        lines: angle_lines,
        y_range: None,
        cells: Vec::new(),
    };
    plot::save(&dir.join(format!("fig15-peak-{}", case.name())), &[top, bottom], 900, 400).map(Some)
}

/// One point of Fig. 17: a manoeuvre-2 run's peak squat and dive.
#[derive(Debug, Clone, Copy)]
pub struct SweepPoint {
    pub phase_duration_s: f64,
    pub suspension: Suspension,
    pub pitch_max_rad: f64,
    pub pitch_min_rad: f64,
}

/// Fig. 17: peak squat (max) and dive (min) pitch against the ramp time,
/// normalised by the passive car's largest peak over the sweep.
pub fn fig17_sweep(dir: &Path, points: &[SweepPoint]) -> Result<Vec<PathBuf>, PlotError> {
    let norm =
        points.iter().filter(|p| p.suspension == Suspension::Passive).fold(0.0f64, |a, p| a.max(p.pitch_max_rad.abs()).max(p.pitch_min_rad.abs()));
    let (y_label, scale) = if norm > 0.0 {
        ("Normalized pitch angle (-)".to_string(), 1.0 / norm)
    } else {
        ("Pitch angle (deg)".to_string(), 180.0 / std::f64::consts::PI)
    };
    let mut lines = Vec::new();
    for c in Suspension::ALL {
        let mut pts: Vec<&SweepPoint> = points.iter().filter(|p| p.suspension == c).collect();
        if pts.is_empty() {
            continue;
        }
        pts.sort_by(|a, b| a.phase_duration_s.total_cmp(&b.phase_duration_s));
        let style = if c == Suspension::Savgs { Style::Dashed } else { Style::Solid };
        lines.push(Line::new(c.label(), pts.iter().map(|p| (p.phase_duration_s, p.pitch_max_rad * scale)).collect(), color(c), style));
        lines.push(Line::new("", pts.iter().map(|p| (p.phase_duration_s, p.pitch_min_rad * scale)).collect(), color(c), style));
        lines.push(Line::new("", pts.iter().map(|p| (p.phase_duration_s, p.pitch_max_rad * scale)).collect(), color(c), Style::Points));
        lines.push(Line::new("", pts.iter().map(|p| (p.phase_duration_s, p.pitch_min_rad * scale)).collect(), color(c), Style::Points));
    }
    let panel = Panel {
        title: "Fig. 17: peak squat and dive, manoeuvre 2".into(),
        x_label: "Time to accelerate/brake from 50/120 to 120/50 km/h (s)".into(),
        y_label,
        lines,
        y_range: None,
        cells: Vec::new(),
    };
    plot::save(&dir.join("fig17-sweep"), &[panel], 900, 500)
}

#[cfg(test)]
mod tests {
    use super::decimate;

    #[test]
    fn decimation_keeps_every_bucket_extreme_in_time_order() {
        // 15 000 samples of a slow wave with one single-sample spike up and
        // one down: taking every n-th sample would miss both.
        let n = 15_000;
        let xs: Vec<f64> = (0..n).map(|k| k as f64 * 1e-3).collect();
        let mut ys: Vec<f64> = xs.iter().map(|t| (t * 0.7).sin()).collect();
        ys[12_094] = 1.855;
        ys[7_511] = -1.372;
        let out = decimate(&xs, &ys, 1500);
        assert!(out.len() <= 2 * 1500 && out.len() >= 1500, "{} points", out.len());
        assert!(out.contains(&(xs[12_094], 1.855)), "the peak is kept");
        assert!(out.contains(&(xs[7_511], -1.372)), "the trough is kept");
        assert!(out.windows(2).all(|w| w[0].0 < w[1].0), "time order");
        // Each kept point is a sample of the series.
        assert!(out.iter().all(|&(x, y)| ys[(x * 1e3).round() as usize] == y));
        // A series shorter than two samples per bucket is kept whole.
        assert_eq!(decimate(&xs[..100], &ys[..100], 1500).len(), 100);
    }

    #[test]
    fn the_peak_figure_names_the_peak_and_skips_a_case_without_drives() {
        use crate::analysis::RunData;
        use savgs_config::Suspension;
        let dir = std::env::temp_dir().join(format!("savgs-fig-peak-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let n = 2000;
        let mut d = RunData { t: (0..n).map(|k| k as f64 * 1e-3).collect(), ..Default::default() };
        for c in 0..4 {
            d.dc_power[c] = vec![10.0; n];
            d.link_angle[c] = vec![0.1 * c as f64; n];
        }
        d.dc_power[0][1234] = 480.0;
        let files = super::fig15_peak(&dir, Suspension::Savgs, &d).unwrap().expect("a case with drives has the figure");
        let svg = std::fs::read_to_string(&files[1]).unwrap();
        assert!(svg.contains("510 W at t = 1.234 s"), "the title names the peak");
        let passive = RunData { t: d.t.clone(), ..Default::default() };
        assert!(super::fig15_peak(&dir, Suspension::Passive, &passive).unwrap().is_none());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn decimation_prefers_finite_samples() {
        let xs: Vec<f64> = (0..40).map(f64::from).collect();
        let mut ys = vec![0.5; 40];
        ys[0] = f64::NAN;
        ys[3] = 2.0;
        let out = decimate(&xs, &ys, 4);
        assert!(out.iter().all(|p| p.1.is_finite()), "{out:?}");
        assert!(out.contains(&(3.0, 2.0)));
    }
}
