//! Typed, validated parameters of the SAVGS simulator.
//!
//! A *preset* is a directory of TOML files, one per domain, so that each file
//! stays short and each error names the file it comes from:
//!
//! | file            | type                     | what                                        |
//! |-----------------|--------------------------|---------------------------------------------|
//! | `vehicle.toml`  | [`vehicle::Vehicle`]     | Table I, hardpoints, tires, powertrain ...  |
//! | `actuator.toml` | [`actuator::Actuator`]   | Table II, drive loops B/C1/C2 (Table III)   |
//! | `control.toml`  | [`control::Supervisor`]  | block A (Table III), f of eq. (21a), Sat A  |
//! | `sim.toml`      | [`sim::Sim`]             | rates, deadlines, process settings          |
//!
//! A manoeuvre is a single TOML file ([`maneuver::Maneuver`]).
//!
//! Every struct rejects unknown keys. Keys whose value is not SI carry their
//! unit in the name (`wheelbase_mm`); the value is converted once, at load
//! time, and the struct field holds SI. After parsing, [`Validate`] checks
//! every value; an error names the file, the key, the value and what is
//! allowed.

pub mod actuator;
pub mod control;
pub mod maneuver;
pub mod overrides;
pub mod sim;
pub mod units;
pub mod vehicle;

use std::fmt;
use std::path::{Path, PathBuf};

pub use maneuver::Maneuver;
pub use overrides::Override;

/// Why a configuration could not be used.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("{file}: cannot read: {source}")]
    Read {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The file is not valid TOML for its type: syntax, a missing key, an
    /// unknown key or a value of the wrong type. The message from the TOML
    /// parser names the key and shows the line.
    #[error("{file}: {message}")]
    Parse { file: PathBuf, message: String },
    /// A value parsed but is outside what the model allows.
    #[error("{file}: key `{key}` = {value}: {allowed}")]
    Invalid { file: PathBuf, key: String, value: String, allowed: String },
    /// A `--set FILE.KEY=VALUE` that cannot be applied.
    #[error("--set {arg}: {message}")]
    Override { arg: String, message: String },
}

/// Where a value being validated lives: the file and the dotted key prefix.
#[derive(Debug, Clone)]
pub struct Ctx {
    file: PathBuf,
    prefix: String,
}

impl Ctx {
    pub fn new(file: impl Into<PathBuf>) -> Self {
        Ctx { file: file.into(), prefix: String::new() }
    }

    /// A context for a nested table: `ctx.sub("front")` names keys `front.x`.
    pub fn sub(&self, table: &str) -> Ctx {
        let prefix = if self.prefix.is_empty() { table.to_string() } else { format!("{}.{}", self.prefix, table) };
        Ctx { file: self.file.clone(), prefix }
    }

    pub fn file(&self) -> &Path {
        &self.file
    }

    pub fn key(&self, key: &str) -> String {
        if self.prefix.is_empty() {
            key.to_string()
        } else {
            format!("{}.{}", self.prefix, key)
        }
    }

    /// An error for `key` whose value (as written in the file) is `value`.
    pub fn invalid(&self, key: &str, value: impl fmt::Display, allowed: impl Into<String>) -> ConfigError {
        ConfigError::Invalid { file: self.file.clone(), key: self.key(key), value: value.to_string(), allowed: allowed.into() }
    }

    /// `value` must be a finite number.
    pub fn finite(&self, key: &str, value: f64) -> Result<(), ConfigError> {
        if value.is_finite() {
            Ok(())
        } else {
            Err(self.invalid(key, num(value), "must be a finite number"))
        }
    }

    /// `value` must be finite and strictly positive.
    pub fn positive(&self, key: &str, value: f64) -> Result<(), ConfigError> {
        self.finite(key, value)?;
        if value > 0.0 {
            Ok(())
        } else {
            Err(self.invalid(key, num(value), "must be > 0"))
        }
    }

    /// `value` must be finite and not negative.
    pub fn non_negative(&self, key: &str, value: f64) -> Result<(), ConfigError> {
        self.finite(key, value)?;
        if value >= 0.0 {
            Ok(())
        } else {
            Err(self.invalid(key, num(value), "must be >= 0"))
        }
    }

    /// `value` must lie in the closed interval `[lo, hi]`.
    pub fn range(&self, key: &str, value: f64, lo: f64, hi: f64) -> Result<(), ConfigError> {
        self.finite(key, value)?;
        if (lo..=hi).contains(&value) {
            Ok(())
        } else {
            Err(self.invalid(key, num(value), format!("must be in [{lo}, {hi}]")))
        }
    }
}

/// A value for a message, as written in a file: 12 significant digits, so
/// that a converted unit (500 deg -> rad -> deg) reads 500, not
/// 500.00000000000006.
pub fn num(v: f64) -> String {
    if !v.is_finite() || v == 0.0 {
        return v.to_string();
    }
    let digits = (11 - v.abs().log10().floor() as i32).clamp(0, 30) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Checks every value of a parsed configuration.
pub trait Validate {
    fn validate(&self, ctx: &Ctx) -> Result<(), ConfigError>;
}

/// Parses one TOML file into `T` and validates it.
pub fn load_file<T: serde::de::DeserializeOwned + Validate>(path: &Path) -> Result<T, ConfigError> {
    let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read { file: path.to_path_buf(), source })?;
    parse_str(&text, path)
}

/// Reads `path`, applies the overrides that name `file` (`control`, ...),
/// and parses and validates the result. Returns the value and the text it
/// was parsed from (the original text if no override names `file`). Errors
/// in an overridden file name the overrides beside the file.
pub fn load_file_with<T: serde::de::DeserializeOwned + Validate>(
    path: &Path,
    file: &str,
    overrides: &[Override],
) -> Result<(T, String), ConfigError> {
    let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read { file: path.to_path_buf(), source })?;
    let edited = overrides::apply(&text, path, file, overrides)?;
    let mine: Vec<&str> = overrides.iter().filter(|o| o.file == file).map(|o| o.arg.as_str()).collect();
    let shown =
        if mine.is_empty() { path.to_path_buf() } else { PathBuf::from(format!("{} (with --set {})", path.display(), mine.join(", --set "))) };
    let value = parse_str(&edited, &shown)?;
    Ok((value, edited))
}

/// Parses TOML text (attributed to `path` in errors) into `T` and validates it.
pub fn parse_str<T: serde::de::DeserializeOwned + Validate>(text: &str, path: &Path) -> Result<T, ConfigError> {
    let value: T =
        toml::from_str(text).map_err(|e| ConfigError::Parse { file: path.to_path_buf(), message: e.to_string().trim_end().to_string() })?;
    value.validate(&Ctx::new(path))?;
    Ok(value)
}

/// A complete vehicle + actuator + control + simulation preset.
#[derive(Debug, Clone, PartialEq)]
pub struct Preset {
    /// The directory the preset was loaded from.
    pub dir: PathBuf,
    pub vehicle: vehicle::Vehicle,
    pub actuator: actuator::Actuator,
    pub control: control::Supervisor,
    pub sim: sim::Sim,
}

/// The files of a preset directory, in load order.
pub const PRESET_FILES: [&str; 4] = ["vehicle.toml", "actuator.toml", "control.toml", "sim.toml"];

impl Preset {
    /// Loads and validates every file of the preset directory `dir`, then the
    /// checks that span files.
    pub fn load(dir: &Path) -> Result<Preset, ConfigError> {
        Ok(Preset::load_with(dir, &[])?.0)
    }

    /// [`Preset::load`] with `--set` overrides applied (those that name a
    /// preset file). Also returns the text each file was parsed from, in
    /// [`PRESET_FILES`] order: what a run directory's snapshot holds.
    pub fn load_with(dir: &Path, overrides: &[Override]) -> Result<(Preset, [String; 4]), ConfigError> {
        let (vehicle, t_vehicle) = load_file_with(&dir.join("vehicle.toml"), "vehicle", overrides)?;
        let (actuator, t_actuator) = load_file_with(&dir.join("actuator.toml"), "actuator", overrides)?;
        let (control, t_control) = load_file_with(&dir.join("control.toml"), "control", overrides)?;
        let (sim, t_sim) = load_file_with(&dir.join("sim.toml"), "sim", overrides)?;
        let preset = Preset { dir: dir.to_path_buf(), vehicle, actuator, control, sim };
        preset.cross_check()?;
        Ok((preset, [t_vehicle, t_actuator, t_control, t_sim]))
    }

    /// Checks that involve more than one file.
    fn cross_check(&self) -> Result<(), ConfigError> {
        let ctx = Ctx::new(self.dir.join("control.toml"));
        let th_max = self.control.theta_max_rad;
        let th_off = self.control.theta_offset_rad;
        if th_off > th_max {
            return Err(ctx.invalid("theta_offset_deg", th_off.to_degrees(), format!("must not exceed theta_max_deg = {}", th_max.to_degrees())));
        }
        Ok(())
    }
}

/// The preset shipped with the tool (relative to the workspace root).
pub const DEFAULT_PRESET_DIR: &str = "config/presets/sports-car";
/// The shipped manoeuvres (relative to the workspace root).
pub const MANEUVER_DIR: &str = "config/maneuvers";

/// One corner of the car. The index (`as usize`) orders every per-corner
/// array in the workspace.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[repr(u8)]
pub enum Corner {
    FrontLeft = 0,
    FrontRight = 1,
    RearLeft = 2,
    RearRight = 3,
}

impl Corner {
    pub const ALL: [Corner; 4] = [Corner::FrontLeft, Corner::FrontRight, Corner::RearLeft, Corner::RearRight];

    /// The short name used in service names, files and messages: FL FR RL RR.
    pub fn name(self) -> &'static str {
        ["FL", "FR", "RL", "RR"][self as usize]
    }

    pub fn is_front(self) -> bool {
        matches!(self, Corner::FrontLeft | Corner::FrontRight)
    }

    pub fn is_left(self) -> bool {
        matches!(self, Corner::FrontLeft | Corner::RearLeft)
    }

    pub fn from_index(i: usize) -> Option<Corner> {
        Corner::ALL.get(i).copied()
    }

    /// Parses FL, FR, RL or RR (any case).
    pub fn parse(s: &str) -> Option<Corner> {
        Corner::ALL.into_iter().find(|c| c.name().eq_ignore_ascii_case(s))
    }
}

impl fmt::Display for Corner {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The three suspensions the paper compares (section V).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Suspension {
    /// The original passive car: conventional strut mounts (links locked).
    Passive,
    /// SAVGS, links operated from link rotation 0 (theta_off = 0).
    Savgs,
    /// SAVGS operated from the offset angle theta_off (~90 deg).
    SavgsOffset,
}

impl Suspension {
    pub const ALL: [Suspension; 3] = [Suspension::Passive, Suspension::Savgs, Suspension::SavgsOffset];

    /// The name used on the command line, in files and reports.
    pub fn name(self) -> &'static str {
        match self {
            Suspension::Passive => "passive",
            Suspension::Savgs => "savgs",
            Suspension::SavgsOffset => "savgs-offset",
        }
    }

    /// A label for figures.
    pub fn label(self) -> &'static str {
        match self {
            Suspension::Passive => "Passive",
            Suspension::Savgs => "SAVGS w/o offset",
            Suspension::SavgsOffset => "SAVGS w/ offset",
        }
    }

    pub fn parse(s: &str) -> Option<Suspension> {
        Suspension::ALL.into_iter().find(|c| c.name() == s)
    }

    /// Whether the actuator drives and the supervisor take part.
    pub fn is_active(self) -> bool {
        self != Suspension::Passive
    }

    pub fn uses_offset(self) -> bool {
        self == Suspension::SavgsOffset
    }
}

impl fmt::Display for Suspension {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::num;

    #[test]
    fn values_in_messages_read_as_written() {
        assert_eq!(num(500.00000000000006), "500");
        assert_eq!(num(0.1 + 0.2), "0.3");
        assert_eq!(num(-2.5e-7), "-0.00000025");
        assert_eq!(num(123456.75), "123456.75");
        assert_eq!(num(f64::NAN), "NaN");
        assert_eq!(num(0.0), "0");
    }
}
