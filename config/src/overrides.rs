//! `--set FILE.KEY=VALUE`: one value of a preset file or of the manoeuvre,
//! changed for one run without copying the preset.
//!
//! An override edits the TOML text before it is parsed, so the typed loader
//! and its validation see it like any other value: a wrong type or an
//! out-of-range value is reported with the file and the key. The key must
//! already exist in the file (a typo is an error, not a silently ignored
//! new key). The edited text keeps every comment of the original, so the
//! run directory's snapshot documents both the value and its reasoning.

use crate::ConfigError;
use std::path::Path;
use std::str::FromStr;

/// The files an override can name: the four preset files and the manoeuvre.
pub const OVERRIDE_FILES: [&str; 5] = ["vehicle", "actuator", "control", "sim", "maneuver"];

/// One `FILE.KEY=VALUE`.
#[derive(Debug, Clone)]
pub struct Override {
    /// The argument as given, for messages and the run's record.
    pub arg: String,
    /// `vehicle`, `actuator`, `control`, `sim` or `maneuver`.
    pub file: String,
    /// The dotted key inside the file, split: `front.kd` -> [front, kd].
    pub key: Vec<String>,
    /// The new value, as TOML.
    pub value: toml_edit::Value,
}

impl Override {
    /// The key inside the file, dotted.
    pub fn key_path(&self) -> String {
        self.key.join(".")
    }

    fn error(arg: &str, message: impl Into<String>) -> ConfigError {
        ConfigError::Override { arg: arg.to_string(), message: message.into() }
    }
}

impl FromStr for Override {
    type Err = ConfigError;

    /// Parses `FILE.KEY=VALUE`. VALUE is a TOML value (`150.0`, `false`,
    /// `"continuous"`); a bare word that is not one (`continuous`) is taken
    /// as a string, so enum-like values need no shell quoting.
    fn from_str(arg: &str) -> Result<Override, ConfigError> {
        let (lhs, rhs) = arg.split_once('=').ok_or_else(|| Override::error(arg, "expected FILE.KEY=VALUE"))?;
        let mut parts = lhs.trim().split('.');
        let file = parts.next().unwrap_or_default().to_string();
        if !OVERRIDE_FILES.contains(&file.as_str()) {
            return Err(Override::error(arg, format!("unknown file `{file}`; expected one of {}", OVERRIDE_FILES.join(", "))));
        }
        let key: Vec<String> = parts.map(str::to_string).collect();
        if key.is_empty() || key.iter().any(|k| k.is_empty()) {
            return Err(Override::error(arg, format!("expected a key after `{file}.`, e.g. {file}.some_key=VALUE")));
        }
        let text = rhs.trim();
        if text.is_empty() {
            return Err(Override::error(arg, "the value is empty"));
        }
        let value = match text.parse::<toml_edit::Value>() {
            Ok(v) => v,
            Err(_) if text.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_') => toml_edit::Value::from(text),
            Err(e) => return Err(Override::error(arg, format!("`{text}` is not a TOML value: {}", e.to_string().trim_end()))),
        };
        Ok(Override { arg: arg.to_string(), file, key, value })
    }
}

/// Applies the overrides that name `file` (`control`, ...) to `text`, the
/// contents of `path`. Returns the edited text, with a comment at the end
/// that lists what was changed (at the end, so that line numbers in parse
/// errors are the source file's); `text` itself if no override names `file`.
pub fn apply(text: &str, path: &Path, file: &str, overrides: &[Override]) -> Result<String, ConfigError> {
    let mine: Vec<&Override> = overrides.iter().filter(|o| o.file == file).collect();
    if mine.is_empty() {
        return Ok(text.to_string());
    }
    let mut doc: toml_edit::DocumentMut = text
        .parse()
        .map_err(|e: toml_edit::TomlError| ConfigError::Parse { file: path.to_path_buf(), message: e.to_string().trim_end().to_string() })?;
    for o in &mine {
        set(&mut doc, o, path)?;
    }
    let mut out = doc.to_string();
    if !out.ends_with('\n') {
        out.push('\n');
    }
    for o in &mine {
        out += &format!("# savgs: --set {} applied to {}\n", o.arg, path.display());
    }
    Ok(out)
}

fn set(doc: &mut toml_edit::DocumentMut, o: &Override, path: &Path) -> Result<(), ConfigError> {
    let missing = |at: &str, keys: Vec<String>| {
        Override::error(
            &o.arg,
            format!(
                "{} has no key `{at}`{}",
                path.display(),
                if keys.is_empty() { String::new() } else { format!(" (keys here: {})", keys.join(", ")) }
            ),
        )
    };
    let (last, tables) = o.key.split_last().expect("parse() rejects an empty key");
    let mut table: &mut dyn toml_edit::TableLike = doc.as_table_mut();
    let mut walked = Vec::new();
    for k in tables {
        walked.push(k.as_str());
        let keys = table.iter().map(|(k, _)| k.to_string()).collect();
        table = match table.get_mut(k) {
            Some(item) => item
                .as_table_like_mut()
                .ok_or_else(|| Override::error(&o.arg, format!("{}: `{}` is a value, not a table", path.display(), walked.join("."))))?,
            None => return Err(missing(&walked.join("."), keys)),
        };
    }
    let keys: Vec<String> = table.iter().map(|(k, _)| k.to_string()).collect();
    let item = table.get_mut(last).ok_or_else(|| missing(&o.key_path(), keys))?;
    let old =
        item.as_value().ok_or_else(|| Override::error(&o.arg, format!("{}: `{}` is a table; name one of its keys", path.display(), o.key_path())))?;
    let mut value = o.value.clone();
    *value.decor_mut() = old.decor().clone();
    *item = toml_edit::Item::Value(value);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "# top\nname = \"m1\" # inline\nkp = 70.0\n\n[front]\n# gain\nkd = 14.0\n";

    fn o(s: &str) -> Override {
        s.parse().unwrap()
    }

    #[test]
    fn parses_file_key_and_value() {
        let x = o("control.front.kd=20");
        assert_eq!((x.file.as_str(), x.key_path().as_str()), ("control", "front.kd"));
        assert_eq!(x.value.as_integer(), Some(20));
        assert_eq!(o("maneuver.actuator_envelope=continuous").value.as_str(), Some("continuous"));
        assert_eq!(o("control.blend_uses_abs_ax = false").value.as_bool(), Some(false));
    }

    #[test]
    fn bad_arguments_name_themselves() {
        for (arg, says) in [
            ("control.kd", "FILE.KEY=VALUE"),
            ("tyres.mu=1", "unknown file `tyres`"),
            ("control=1", "expected a key"),
            ("control.front..kd=1", "expected a key"),
            ("control.kd=", "empty"),
            ("control.kd=1.0.0", "not a TOML value"),
        ] {
            let e = arg.parse::<Override>().unwrap_err().to_string();
            assert!(e.contains(arg.split('=').next().unwrap()) && e.contains(says), "{arg}: {e}");
        }
    }

    #[test]
    fn edits_keep_comments_and_record_the_change() {
        let p = Path::new("p/control.toml");
        let out = apply(TEXT, p, "control", &[o("control.front.kd=20.5"), o("control.name=m9")]).unwrap();
        assert!(
            out.ends_with(
                "# savgs: --set control.front.kd=20.5 applied to p/control.toml\n# savgs: --set control.name=m9 applied to p/control.toml\n"
            ),
            "{out}"
        );
        assert!(out.starts_with("# top\n"), "{out}");
        assert!(out.contains("# gain\nkd = 20.5\n") && out.contains("name = \"m9\" # inline") && out.contains("# top"), "{out}");
        // Overrides of another file leave the text as it was.
        assert_eq!(apply(TEXT, p, "control", &[o("sim.x=1")]).unwrap(), TEXT);
    }

    #[test]
    fn unknown_keys_are_errors_that_list_the_keys() {
        let p = Path::new("control.toml");
        let e = apply(TEXT, p, "control", &[o("control.front.kp=1")]).unwrap_err().to_string();
        assert!(e.contains("--set control.front.kp=1") && e.contains("no key `front.kp`") && e.contains("keys here: kd"), "{e}");
        let e = apply(TEXT, p, "control", &[o("control.rear.kd=1")]).unwrap_err().to_string();
        assert!(e.contains("no key `rear`"), "{e}");
        let e = apply(TEXT, p, "control", &[o("control.front=1")]).unwrap_err().to_string();
        assert!(e.contains("is a table"), "{e}");
        let e = apply(TEXT, p, "control", &[o("control.kp.x=1")]).unwrap_err().to_string();
        assert!(e.contains("`kp` is a value"), "{e}");
    }
}
