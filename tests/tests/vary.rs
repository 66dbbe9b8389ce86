//! `savgs vary`: a parameter study through the command a user runs. Each
//! value's runs see that value (its config snapshot and its results), and
//! a bad study is refused before anything is written.

mod common;

use common::*;
use std::time::Duration;

#[test]
fn a_study_runs_every_case_at_every_value_and_each_value_changes_its_runs() {
    let dir = TempDir::new("vary");
    let out = dir.path().join("study");
    let before = iox_entries();
    let mut child = Guarded::spawn(
        savgs(&[
            "vary",
            "control.theta_offset_deg=60,90",
            "--suspension",
            "passive,savgs-offset",
            "--duration",
            "0.6",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ]),
        "savgs vary",
    );
    let status = child.wait(Duration::from_secs(300));
    assert!(status.success(), "savgs vary: {status}");
    let v = read_json(&out.join("vary.json"));
    assert_eq!(v["key"], "control.theta_offset_deg");
    assert_eq!(v["values"], serde_json::json!(["60", "90"]));
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 4, "two cases at two values: {v}");
    assert!(v["failed"].as_array().unwrap().is_empty() && v["not_run"] == 0, "{v}");
    let get = |value: &str, case: &str| {
        runs.iter().find(|r| r["value"] == value && r["suspension"] == case).unwrap_or_else(|| panic!("no run {value} {case}")).clone()
    };
    // The links move to the offset right after the start, on their power
    // limit (the same peak either way): the energy that takes, and so the
    // mean power, grows with how far they go. The passive car has no links.
    let mean = |value: &str| get(value, "savgs-offset")["power_mean_w"].as_f64().unwrap();
    assert!(mean("60") > 10.0 && mean("90") > 1.2 * mean("60"), "mean power, offset 60 deg: {} W, 90 deg: {} W", mean("60"), mean("90"));
    assert_eq!(get("60", "passive")["power_peak_w"], 0.0);
    // Each value ran from its own snapshot, which records the change.
    for value in ["60", "90"] {
        let control = std::fs::read_to_string(out.join(format!("control.theta_offset_deg={value}/config/preset/control.toml"))).unwrap();
        assert!(control.contains(&format!("theta_offset_deg = {value}")), "{control}");
        assert!(control.contains(&format!("--set control.theta_offset_deg={value} applied")), "{control}");
        assert!(out.join(format!("control.theta_offset_deg={value}/savgs-offset/summary.json")).is_file());
    }
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("# SAVGS study: control.theta_offset_deg") && md.contains("| 60 |") && md.contains("| 90 |"), "{md}");
    assert_eq!(assert_md_tables(&md, "the study's report.md").len(), 2, "a table per suspension: {md}");
    for f in ["fig-vary.png", "fig-vary.svg"] {
        assert!(std::fs::metadata(out.join(f)).map(|m| m.len() > 1000).unwrap_or(false), "{f}");
    }
    assert_clean(&before, "savgs vary");
}

#[test]
fn a_bad_study_is_refused_naming_the_argument_before_anything_is_written() {
    let dir = TempDir::new("vary-bad");
    let out = dir.path().join("study");
    let cases: [(&[&str], &str); 3] = [
        (&["vary", "control.theta_offset_deg=60,ninety"], "control.theta_offset_deg=ninety"),
        (&["vary", "control.no_such_key=1,2"], "no_such_key"),
        (&["vary", "control.theta_offset_deg=60,90", "--set", "control.theta_offset_deg=45"], "--set"),
    ];
    for (args, names) in cases {
        let mut a: Vec<&str> = args.to_vec();
        a.extend(["--out", out.to_str().unwrap()]);
        let o = savgs(&a).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(names), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
}
