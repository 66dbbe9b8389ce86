//! Writers of the files generated from the sample declarations: the C header
//! `ipc-types/include/savgs_samples.h`, the table `docs/samples.md` and the
//! Python module `python/savgs/samples.py`. Each is a pure function of the
//! declarations; the binary `savgs-gen-samples` writes them and a test fails
//! when a committed copy differs.

use crate::declare::{unit_of, ConstGroup, EnumDesc, Field, FieldType, Layout};
use crate::service::{self, Kind};
use crate::{
    event_id, limit, ChassisState, Command, ControlSample, Described, DriveEnergy, DrivePeriod, DriveSample, ErrorCode, Header, HelloSample,
    PlantEnergy, PlantSample, ProcessState, ReferenceSample, SenderId, StatusSample, CORNERS, CORNER_NAMES, LINK_CODES, PROTOCOL,
};
use std::fmt::Write;

/// The command that rewrites every generated file.
pub const REGENERATE: &str = "cargo run --release -p savgs-ipc-types --bin savgs-gen-samples";

/// One generated file.
pub struct Generated {
    /// Path relative to the workspace root.
    pub path: &'static str,
    pub text: String,
}

/// Every declared struct, the header first, each nested struct before the
/// first that holds it.
pub fn layouts() -> [&'static Layout; 11] {
    [
        &Header::LAYOUT,
        &ChassisState::LAYOUT,
        &PlantEnergy::LAYOUT,
        &PlantSample::LAYOUT,
        &DriveEnergy::LAYOUT,
        &DrivePeriod::LAYOUT,
        &DriveSample::LAYOUT,
        &ReferenceSample::LAYOUT,
        &StatusSample::LAYOUT,
        &ControlSample::LAYOUT,
        &HelloSample::LAYOUT,
    ]
}

/// Every enum carried in a u32 field.
pub fn enums() -> [&'static EnumDesc; 4] {
    [&SenderId::DESC, &ProcessState::DESC, &ErrorCode::DESC, &Command::DESC]
}

/// Every group of constants.
pub fn constant_groups() -> [&'static ConstGroup; 5] {
    [&PROTOCOL, &CORNERS, &LINK_CODES, &limit::ALL, &event_id::ALL]
}

/// Every generated file, as the declarations say it must be.
pub fn all() -> Vec<Generated> {
    vec![
        Generated { path: "ipc-types/include/savgs_samples.h", text: c_header() },
        Generated { path: "docs/samples.md", text: markdown() },
        Generated { path: "python/savgs/samples.py", text: python() },
    ]
}

/// `DriveFL` -> `DRIVE_FL`, `PlantSample` -> `PLANT_SAMPLE`.
pub fn upper_snake(name: &str) -> String {
    let chars: Vec<char> = name.chars().collect();
    let mut out = String::new();
    for (i, &c) in chars.iter().enumerate() {
        if i > 0 && c.is_ascii_uppercase() {
            let prev = chars[i - 1];
            let next_lower = chars.get(i + 1).is_some_and(|n| n.is_ascii_lowercase());
            if prev.is_ascii_lowercase() || prev.is_ascii_digit() || (prev.is_ascii_uppercase() && next_lower) {
                out.push('_');
            }
        }
        out.push(c.to_ascii_uppercase());
    }
    out
}

/// The C and Python name of constant `name` of `group`, without `SAVGS_`.
pub fn constant_name(group: &ConstGroup, name: &str) -> String {
    format!("{}{}", group.prefix, name)
}

/// The C and Python name of a variant, without `SAVGS_`: `SENDER_ID_DRIVE_FL`.
pub fn variant_name(e: &EnumDesc, variant: &str) -> String {
    format!("{}_{}", upper_snake(e.name), upper_snake(variant))
}

/// The C struct name of a layout: `SavgsPlantSample`.
pub fn c_struct(l: &Layout) -> String {
    format!("Savgs{}", l.name)
}

/// A service pattern for printf: `{run_id}` and the second placeholder become `%s`.
pub fn c_pattern(pattern: &str) -> String {
    pattern.replace("{run_id}", "%s").replace("{corner}", "%s").replace("{who}", "%s")
}

/// A doc comment as one line of plain text: intra-doc links and code marks
/// dropped, lines joined.
fn plain(doc: &str) -> String {
    let joined = doc.lines().map(str::trim).filter(|l| !l.is_empty()).collect::<Vec<_>>().join(" ");
    joined.replace("[`", "").replace("`]", "").replace('`', "")
}

/// The text of a doc comment, wrapped at about `width` columns.
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        if !line.is_empty() && line.len() + 1 + word.len() > width {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

fn c_elem(ty: FieldType) -> String {
    match ty {
        FieldType::U32 => "uint32_t".into(),
        FieldType::U64 => "uint64_t".into(),
        FieldType::F64 => "double".into(),
        FieldType::Struct(l) => c_struct(l),
    }
}

fn py_elem(ty: FieldType) -> String {
    match ty {
        FieldType::U32 => "ctypes.c_uint32".into(),
        FieldType::U64 => "ctypes.c_uint64".into(),
        FieldType::F64 => "ctypes.c_double".into(),
        FieldType::Struct(l) => l.name.into(),
    }
}

/// The Rust type of a field: `f64`, `[f64; 4]`, `Header`.
pub fn rust_type(f: &Field) -> String {
    let elem = match f.ty {
        FieldType::U32 => "u32",
        FieldType::U64 => "u64",
        FieldType::F64 => "f64",
        FieldType::Struct(l) => l.name,
    };
    if f.len == 1 {
        elem.to_string()
    } else {
        format!("[{elem}; {}]", f.len)
    }
}

const GENERATED_BY: &str = "Generated from the declarations in ipc-types/src/lib.rs by";

/// The C header.
pub fn c_header() -> String {
    let mut o = String::new();
    let w = &mut o;
    let _ = writeln!(w, "/* savgs_samples.h: the SAVGS sample types and constants, for C and C++.");
    let _ = writeln!(w, " *");
    let _ = writeln!(w, " * {GENERATED_BY}");
    let _ = writeln!(w, " *   {REGENERATE}");
    let _ = writeln!(w, " * Do not edit: a test fails when this file differs from what that writes.");
    let _ = writeln!(w, " *");
    let _ = writeln!(w, " * Every struct has the layout of the Rust #[repr(C)] type of the same name,");
    let _ = writeln!(w, " * without implicit padding (the assertions at the end check it). Per-corner");
    let _ = writeln!(w, " * arrays are indexed FL FR RL RR (SAVGS_CORNER_FL ...). */");
    let _ = writeln!(w, "#ifndef SAVGS_SAMPLES_H");
    let _ = writeln!(w, "#define SAVGS_SAMPLES_H\n");
    let _ = writeln!(w, "#include <stddef.h>");
    let _ = writeln!(w, "#include <stdint.h>\n");
    let _ = writeln!(w, "#ifdef __cplusplus");
    let _ = writeln!(w, "extern \"C\" {{");
    let _ = writeln!(w, "#endif\n");

    for g in constant_groups() {
        c_comment(w, "", &plain(g.doc));
        for c in g.items {
            c_comment(w, "", &plain(c.doc));
            let _ = writeln!(w, "#define SAVGS_{} {}u", constant_name(g, c.name), c.value);
        }
        let _ = writeln!(w);
    }
    let names: Vec<String> = CORNER_NAMES.iter().map(|n| format!("\"{n}\"")).collect();
    let _ = writeln!(w, "/* The corners' short names by corner index, as in the service names. */");
    let _ = writeln!(w, "#define SAVGS_CORNER_NAMES {{ {} }}\n", names.join(", "));

    for e in enums() {
        c_comment(w, "", &plain(e.doc));
        let _ = writeln!(w, "typedef enum Savgs{} {{", e.name);
        for v in e.variants {
            c_comment(w, "    ", &plain(v.doc));
            let _ = writeln!(w, "    SAVGS_{} = {},", variant_name(e, v.name), v.value);
        }
        let _ = writeln!(w, "}} Savgs{};\n", e.name);
    }

    let _ = writeln!(w, "/* Service and node names: printf formats whose first %s is the run id and");
    let _ = writeln!(w, " * whose second %s, where there is one, a corner's short name (drive_state)");
    let _ = writeln!(w, " * or the process (node). */");
    for s in service::ALL {
        c_comment(w, "", &format!("{} {}", plain(s.doc), kind_text(s.kind)));
        let _ = writeln!(w, "#define SAVGS_SERVICE_{} \"{}\"", s.key.to_ascii_uppercase(), c_pattern(s.pattern));
    }
    let _ = writeln!(w);

    let _ = writeln!(w, "/* iceoryx2 type names: a subscriber's payload must have this name, size and alignment. */");
    for l in layouts() {
        let _ = writeln!(w, "#define SAVGS_TYPE_NAME_{} \"{}\"", upper_snake(l.name), l.type_name);
    }
    let _ = writeln!(w);

    for l in layouts() {
        c_comment(w, "", &format!("{} Size {} bytes, alignment {}.", plain(l.doc), l.size, l.align));
        let _ = writeln!(w, "typedef struct {} {{", c_struct(l));
        for f in l.fields {
            let doc = plain(f.doc);
            if !doc.is_empty() {
                c_comment(w, "    ", &doc);
            }
            let array = if f.len == 1 { String::new() } else { format!("[{}]", f.len) };
            let unit = unit_of(f.name, f.doc);
            let unit = if unit.is_empty() { String::new() } else { format!(" [{unit}]") };
            let _ = writeln!(w, "    {} {}{}; /* offset {}{} */", c_elem(f.ty), f.name, array, f.offset, unit);
        }
        let _ = writeln!(w, "}} {};\n", c_struct(l));
    }

    let _ = writeln!(w, "#ifdef __cplusplus");
    let _ = writeln!(w, "#define SAVGS_STATIC_ASSERT(c, m) static_assert(c, m)");
    let _ = writeln!(w, "#else");
    let _ = writeln!(w, "#define SAVGS_STATIC_ASSERT(c, m) _Static_assert(c, m)");
    let _ = writeln!(w, "#endif");
    for l in layouts() {
        let s = c_struct(l);
        let _ = writeln!(w, "SAVGS_STATIC_ASSERT(sizeof({s}) == {}, \"{s}: size\");", l.size);
        for f in l.fields {
            let _ = writeln!(w, "SAVGS_STATIC_ASSERT(offsetof({s}, {}) == {}, \"{s}.{}: offset\");", f.name, f.offset, f.name);
        }
    }
    let _ = writeln!(w, "#undef SAVGS_STATIC_ASSERT\n");

    let _ = writeln!(w, "#ifdef __cplusplus");
    let _ = writeln!(w, "}}");
    let _ = writeln!(w, "#endif\n");
    let _ = writeln!(w, "#endif /* SAVGS_SAMPLES_H */");
    o
}

fn kind_text(kind: Kind) -> String {
    match kind {
        Kind::PubSub(l) => format!("Publish-subscribe of {}.", l.name),
        Kind::PubSubAndEvent(l) => format!("Publish-subscribe of {}, and an event service.", l.name),
        Kind::Event => "Event service.".to_string(),
        Kind::Node => "Node name.".to_string(),
    }
}

fn c_comment(w: &mut String, indent: &str, text: &str) {
    let lines = wrap(&text.replace("*/", "* /"), 76 - indent.len());
    match lines.len() {
        0 => {}
        1 => {
            let _ = writeln!(w, "{indent}/* {} */", lines[0]);
        }
        _ => {
            for (i, l) in lines.iter().enumerate() {
                let open = if i == 0 { "/* " } else { " * " };
                let close = if i + 1 == lines.len() { " */" } else { "" };
                let _ = writeln!(w, "{indent}{open}{l}{close}");
            }
        }
    }
}

/// What a field becomes in the log, for the table.
fn logged_as(f: &Field) -> String {
    let cols = f.columns;
    let mark = |c: &crate::Column| if c.deterministic { format!("`{}`", c.name) } else { format!("`{}` (not deterministic)", c.name) };
    match (f.ty, cols.len()) {
        (_, 0) => "not logged (padding)".to_string(),
        (FieldType::Struct(l), _) if f.prefix.is_empty() => format!("the {} columns", l.name),
        (FieldType::Struct(l), _) => format!("the {} columns, each after `{}`", l.name, f.prefix),
        (_, 1) => mark(&cols[0]),
        _ if f.len == 4 => format!("{} ... {}", mark(&cols[0]), mark(&cols[3])),
        _ => cols.iter().map(mark).collect::<Vec<_>>().join(", "),
    }
}

/// A doc comment as one line of Markdown: intra-doc links become code.
fn md_text(doc: &str) -> String {
    let joined = doc.lines().map(str::trim).filter(|l| !l.is_empty()).collect::<Vec<_>>().join(" ");
    joined.replace("[`", "`").replace("`]", "`")
}

fn md_cell(text: &str) -> String {
    text.replace('|', "\\|")
}

/// `docs/samples.md`.
pub fn markdown() -> String {
    let mut o = String::new();
    let w = &mut o;
    let _ = writeln!(w, "# Samples\n");
    let _ = writeln!(w, "<!-- {GENERATED_BY} `{REGENERATE}`. Do not edit: a test fails when this file is stale. -->\n");
    let _ = writeln!(w, "The processes of a run exchange these fixed-size samples over iceoryx2, zero-copy. Each is a");
    let _ = writeln!(w, "`#[repr(C)]` struct of `ipc-types/src/lib.rs` without implicit padding; its iceoryx2 type name,");
    let _ = writeln!(w, "size and alignment must match on both sides of a service. The same declarations generate the C");
    let _ = writeln!(w, "header `ipc-types/include/savgs_samples.h` and the Python module `python/savgs/samples.py`, and");
    let _ = writeln!(w, "give the logger its columns. Regenerate all three with `{REGENERATE}`.\n");
    let _ = writeln!(w, "- Offsets and sizes are in bytes. Per-corner arrays (`[T; 4]`) are indexed FL FR RL RR; their");
    let _ = writeln!(w, "  log columns put the corner before the unit (`link_speed_rad_s` is logged as `link_speed_fl_rad_s` ...).");
    let _ = writeln!(w, "- The unit comes from the field name's suffix:");
    let units: Vec<String> = crate::declare::UNIT_SUFFIXES.iter().map(|(s, u)| format!("`{s}` {u}")).collect();
    let _ = writeln!(w, "  {}; `-` is dimensionless; an empty unit is a count, a code or a flag.", units.join(", "));
    let _ = writeln!(w, "- Columns that are not deterministic (wall-clock values, counts of real-time events) differ");
    let _ = writeln!(w, "  between runs of the same simulation and are left out of bit-for-bit comparisons.\n");

    for l in layouts() {
        let _ = writeln!(w, "## {}\n", l.name);
        let _ = writeln!(w, "{}\n", md_text(l.doc));
        let mut facts = vec![format!("iceoryx2 type name `{}`", l.type_name), format!("size {} bytes", l.size), format!("alignment {}", l.align)];
        for s in service::ALL {
            if let Kind::PubSub(p) | Kind::PubSubAndEvent(p) = s.kind {
                if p.name == l.name {
                    facts.push(format!("service `{}`", s.pattern));
                }
            }
        }
        facts.push(format!("{} log columns", l.columns.len()));
        let _ = writeln!(w, "{}.\n", facts.join(", "));
        let _ = writeln!(w, "| offset | field | type | unit | logged as | description |");
        let _ = writeln!(w, "|---:|---|---|---|---|---|");
        for f in l.fields {
            let _ = writeln!(
                w,
                "| {} | `{}` | `{}` | {} | {} | {} |",
                f.offset,
                f.name,
                rust_type(f),
                unit_of(f.name, f.doc),
                logged_as(f),
                md_cell(&md_text(f.doc))
            );
        }
        let _ = writeln!(w);
    }

    let _ = writeln!(w, "## Constants\n");
    let _ = writeln!(w, "C names have the prefix `SAVGS_`; Python names have none.\n");
    let _ = writeln!(w, "| C / Python name | Rust | value | meaning |");
    let _ = writeln!(w, "|---|---|---:|---|");
    for g in constant_groups() {
        for c in g.items {
            let doc = if c.doc.is_empty() { md_text(g.doc) } else { md_text(c.doc) };
            let _ = writeln!(w, "| `{}` | `{}::{}` | {} | {} |", constant_name(g, c.name), g.rust_path, c.name, c.value, md_cell(&doc));
        }
    }
    let _ = writeln!(w);

    let _ = writeln!(w, "## Enums\n");
    let _ = writeln!(w, "Carried as u32. C: `SAVGS_<ENUM>_<VARIANT>`; Python: `enum.IntEnum` classes named as in Rust.\n");
    for e in enums() {
        let _ = writeln!(w, "### {}\n", e.name);
        let _ = writeln!(w, "{}\n", md_text(e.doc));
        let _ = writeln!(w, "| variant | C name | value | meaning |");
        let _ = writeln!(w, "|---|---|---:|---|");
        for v in e.variants {
            let _ = writeln!(w, "| `{}` | `SAVGS_{}` | {} | {} |", v.name, variant_name(e, v.name), v.value, md_cell(&md_text(v.doc)));
        }
        let _ = writeln!(w);
    }

    let _ = writeln!(w, "## Services\n");
    let _ = writeln!(w, "`{{run_id}}` is the run id, `{{corner}}` a corner's short name ({}), `{{who}}` the process.", CORNER_NAMES.join(" "));
    let _ = writeln!(w, "C: `SAVGS_SERVICE_<KEY>` as printf formats; Python: `SERVICE_<KEY>` as `str.format` patterns.\n");
    let _ = writeln!(w, "| key | name | kind | meaning |");
    let _ = writeln!(w, "|---|---|---|---|");
    for s in service::ALL {
        let _ = writeln!(w, "| `{}` | `{}` | {} | {} |", s.key, s.pattern, kind_text(s.kind), md_cell(&md_text(s.doc)));
    }
    o
}

fn py_comment(w: &mut String, indent: &str, text: &str) {
    for l in wrap(text, 76 - indent.len()) {
        let _ = writeln!(w, "{indent}# {l}");
    }
}

fn py_docstring(w: &mut String, indent: &str, text: &str) {
    let text = text.replace('\\', "\\\\").replace("\"\"\"", "\\\"\\\"\\\"");
    let lines = wrap(&text, 76 - indent.len());
    match lines.len() {
        0 => {}
        1 => {
            let _ = writeln!(w, "{indent}\"\"\"{}\"\"\"", lines[0]);
        }
        _ => {
            let _ = writeln!(w, "{indent}\"\"\"{}", lines[0]);
            for l in &lines[1..] {
                let _ = writeln!(w, "{indent}{l}");
            }
            let _ = writeln!(w, "{indent}\"\"\"");
        }
    }
}

/// `python/savgs/samples.py`.
pub fn python() -> String {
    let mut o = String::new();
    let w = &mut o;
    let _ = writeln!(w, "\"\"\"The SAVGS sample types and constants, as ctypes structures.\n");
    let _ = writeln!(w, "{GENERATED_BY}");
    let _ = writeln!(w, "    {REGENERATE}");
    let _ = writeln!(w, "Do not edit: a test fails when this file differs from what that writes.\n");
    let _ = writeln!(w, "Every structure has the layout of the Rust #[repr(C)] type of the same name, and its");
    let _ = writeln!(w, "type_name() is the Rust #[type_name]: iceoryx2 matches a payload by that name, its size");
    let _ = writeln!(w, "and its alignment. Per-corner arrays are indexed FL FR RL RR (CORNER_FL ...).");
    let _ = writeln!(w, "\"\"\"\n");
    let _ = writeln!(w, "import ctypes");
    let _ = writeln!(w, "import enum\n");

    for g in constant_groups() {
        py_comment(w, "", &plain(g.doc));
        for c in g.items {
            let doc = plain(c.doc);
            if !doc.is_empty() {
                py_comment(w, "", &doc);
            }
            let _ = writeln!(w, "{} = {}", constant_name(g, c.name), c.value);
        }
        let _ = writeln!(w);
    }
    let names: Vec<String> = CORNER_NAMES.iter().map(|n| format!("\"{n}\"")).collect();
    let _ = writeln!(w, "# The corners' short names by corner index, as in the service names.");
    let _ = writeln!(w, "CORNER_NAMES = ({})\n", names.join(", "));

    let _ = writeln!(w, "# Service and node names: str.format patterns with {{run_id}} and, where present,");
    let _ = writeln!(w, "# {{corner}} (a name of CORNER_NAMES) or {{who}} (the process).");
    for s in service::ALL {
        py_comment(w, "", &format!("{} {}", plain(s.doc), kind_text(s.kind)));
        let _ = writeln!(w, "SERVICE_{} = \"{}\"", s.key.to_ascii_uppercase(), s.pattern);
    }
    let _ = writeln!(w);

    for e in enums() {
        let _ = writeln!(w, "\nclass {}(enum.IntEnum):", e.name);
        py_docstring(w, "    ", &plain(e.doc));
        let _ = writeln!(w);
        for v in e.variants {
            let doc = plain(v.doc);
            if !doc.is_empty() {
                py_comment(w, "    ", &doc);
            }
            let _ = writeln!(w, "    {} = {}", upper_snake(v.name), v.value);
        }
        let _ = writeln!(w);
    }

    for l in layouts() {
        let _ = writeln!(w, "\nclass {}(ctypes.Structure):", l.name);
        py_docstring(w, "    ", &format!("{} Size {} bytes, alignment {}.", plain(l.doc), l.size, l.align));
        let _ = writeln!(w);
        let _ = writeln!(w, "    _fields_ = [");
        for f in l.fields {
            let doc = plain(f.doc);
            if !doc.is_empty() {
                py_comment(w, "        ", &doc);
            }
            let ty = if f.len == 1 { py_elem(f.ty) } else { format!("{} * {}", py_elem(f.ty), f.len) };
            let unit = unit_of(f.name, f.doc);
            let unit = if unit.is_empty() { String::new() } else { format!(" [{unit}]") };
            let _ = writeln!(w, "        (\"{}\", {}),  # offset {}{}", f.name, ty, f.offset, unit);
        }
        let _ = writeln!(w, "    ]\n");
        let _ = writeln!(w, "    @staticmethod");
        let _ = writeln!(w, "    def type_name() -> str:");
        let _ = writeln!(w, "        return \"{}\"\n", l.type_name);
    }

    let names: Vec<&str> = layouts().iter().map(|l| l.name).collect();
    let _ = writeln!(w, "\n# Every structure, the header first.");
    let _ = writeln!(w, "STRUCTURES = ({})", names.join(", "));
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn upper_snake_splits_words_and_keeps_acronyms() {
        assert_eq!(upper_snake("DriveFL"), "DRIVE_FL");
        assert_eq!(upper_snake("PlantSample"), "PLANT_SAMPLE");
        assert_eq!(upper_snake("SenderId"), "SENDER_ID");
        assert_eq!(upper_snake("IPCError"), "IPC_ERROR");
    }

    #[test]
    fn c_patterns_have_one_placeholder_per_parameter() {
        assert_eq!(c_pattern("savgs/{run_id}/drive/{corner}/state"), "savgs/%s/drive/%s/state");
        for s in service::ALL {
            assert!(!c_pattern(s.pattern).contains('{'), "{}", s.pattern);
        }
    }

    #[test]
    fn wrap_keeps_words_whole() {
        assert_eq!(wrap("a bb ccc dddd", 6), vec!["a bb", "ccc", "dddd"]);
        assert!(wrap("", 10).is_empty());
    }
}
