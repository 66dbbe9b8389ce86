//! The files generated from the sample declarations: they are fresh, and the
//! C compiler and Python's ctypes lay the structs out as Rust does.
//!
//! The C and Python checks need `cc` and `python3` on the PATH; without them
//! the tests fail (they never pass without checking).

use savgs_ipc_types::declare::{ConstGroup, EnumDesc};
use savgs_ipc_types::generate::{self, c_pattern, c_struct, constant_name, upper_snake, variant_name};
use savgs_ipc_types::{service, Layout, CORNER_NAMES};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("ipc-types has a parent directory").to_path_buf()
}

#[test]
fn generated_files_are_fresh() {
    let mut stale = Vec::new();
    for g in generate::all() {
        let path = root().join(g.path);
        match std::fs::read_to_string(&path) {
            Err(e) => stale.push(format!("{}: cannot read it ({e})", g.path)),
            Ok(current) if current != g.text => {
                let line =
                    current.lines().zip(g.text.lines()).position(|(a, b)| a != b).unwrap_or(current.lines().count().min(g.text.lines().count()));
                stale.push(format!("{}: differs from the declarations from line {}", g.path, line + 1));
            }
            Ok(_) => {}
        }
    }
    assert!(stale.is_empty(), "generated files are stale:\n  {}\nregenerate them with `{}`", stale.join("\n  "), generate::REGENERATE);
}

/// Where a check prints constants and services from.
enum Lang {
    C,
    Python,
}

/// The lines a layout program must print, from what the Rust compiler laid
/// out (`Layout` holds `size_of`, `align_of` and `offset_of!`).
fn expected(lang: Lang) -> Vec<String> {
    let mut out = Vec::new();
    for l in generate::layouts() {
        out.push(format!("struct {} size {} align {}", l.name, l.size, l.align));
        out.push(format!("type_name {} {}", l.name, l.type_name));
        for f in l.fields {
            out.push(format!("field {}.{} offset {} size {}", l.name, f.name, f.offset, f.size));
        }
    }
    for g in generate::constant_groups() {
        for c in g.items {
            out.push(format!("const {} {}", constant_name(g, c.name), c.value));
        }
    }
    for e in generate::enums() {
        for v in e.variants {
            out.push(format!("const {} {}", variant_name(e, v.name), v.value));
        }
    }
    for s in service::ALL {
        let pattern = match lang {
            Lang::C => c_pattern(s.pattern),
            Lang::Python => s.pattern.to_string(),
        };
        out.push(format!("service {} {}", s.key, pattern));
    }
    for (i, n) in CORNER_NAMES.iter().enumerate() {
        out.push(format!("corner {i} {n}"));
    }
    out
}

fn compare(what: &str, actual: &str, expected: &[String]) {
    let actual: Vec<&str> = actual.lines().collect();
    let missing: Vec<&String> = expected.iter().filter(|e| !actual.contains(&e.as_str())).collect();
    let extra: Vec<&&str> = actual.iter().filter(|a| !expected.iter().any(|e| e == *a)).collect();
    assert!(
        missing.is_empty() && extra.is_empty() && actual.len() == expected.len(),
        "{what} disagrees with the Rust layout\n  expected but not printed: {missing:?}\n  printed but not expected: {extra:?}\nif the Rust declarations changed, regenerate with `{}`",
        generate::REGENERATE
    );
}

/// A scratch directory removed on drop, even when the test fails.
struct Scratch(PathBuf);

impl Scratch {
    fn new(tag: &str) -> Scratch {
        let dir = std::env::temp_dir().join(format!("savgs-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("cannot create {}: {e}", dir.display()));
        Scratch(dir)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn run(mut cmd: Command, what: &str, missing_hint: &str) -> String {
    let out = match cmd.output() {
        Ok(out) => out,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => panic!("{what}: {missing_hint} ({e})"),
        Err(e) => panic!("{what}: cannot run it: {e}"),
    };
    assert!(
        out.status.success(),
        "{what} failed ({}):\n--- stdout\n{}\n--- stderr\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap_or_else(|e| panic!("{what}: output is not UTF-8: {e}"))
}

/// A C program that prints, for the committed header, every line of
/// [`expected`]: sizeof, _Alignof and offsetof of every struct and field,
/// every constant and service name.
fn c_program(layouts: &[&Layout], groups: &[&ConstGroup], enums: &[&EnumDesc]) -> String {
    let mut c = String::new();
    let _ = writeln!(c, "#include <stdio.h>\n#include \"savgs_samples.h\"\n\nint main(void) {{");
    let _ = writeln!(c, "    static const char *const corners[] = SAVGS_CORNER_NAMES;");
    for l in layouts {
        let s = c_struct(l);
        let _ = writeln!(c, "    printf(\"struct %s size %zu align %zu\\n\", \"{}\", sizeof({s}), _Alignof({s}));", l.name);
        let _ = writeln!(c, "    printf(\"type_name %s %s\\n\", \"{}\", SAVGS_TYPE_NAME_{});", l.name, upper_snake(l.name));
        for f in l.fields {
            let _ = writeln!(
                c,
                "    printf(\"field %s offset %zu size %zu\\n\", \"{}.{}\", offsetof({s}, {}), sizeof((({s} *)0)->{}));",
                l.name, f.name, f.name, f.name
            );
        }
    }
    for g in groups {
        for k in g.items {
            let n = constant_name(g, k.name);
            let _ = writeln!(c, "    printf(\"const %s %llu\\n\", \"{n}\", (unsigned long long)SAVGS_{n});");
        }
    }
    for e in enums {
        for v in e.variants {
            let n = variant_name(e, v.name);
            let _ = writeln!(c, "    printf(\"const %s %llu\\n\", \"{n}\", (unsigned long long)SAVGS_{n});");
        }
    }
    for s in service::ALL {
        let _ = writeln!(c, "    printf(\"service %s %s\\n\", \"{}\", SAVGS_SERVICE_{});", s.key, s.key.to_ascii_uppercase());
    }
    let _ = writeln!(c, "    for (int i = 0; i < 4; i++) {{\n        printf(\"corner %d %s\\n\", i, corners[i]);\n    }}");
    let _ = writeln!(c, "    return 0;\n}}");
    c
}

#[test]
fn c_header_lays_out_every_sample_as_rust_does() {
    let scratch = Scratch::new("c-layout");
    let src = scratch.0.join("layout.c");
    let exe = scratch.0.join("layout");
    let program = c_program(&generate::layouts(), &generate::constant_groups(), &generate::enums());
    std::fs::write(&src, program).unwrap_or_else(|e| panic!("cannot write {}: {e}", src.display()));
    let mut cc = Command::new("cc");
    cc.args(["-std=c11", "-Wall", "-Wextra", "-Werror", "-pedantic", "-I"]).arg(root().join("ipc-types/include")).arg("-o").arg(&exe).arg(&src);
    run(
        cc,
        "cc (compiling a program that includes ipc-types/include/savgs_samples.h)",
        "the system C compiler `cc` is needed for this test; install one (e.g. gcc)",
    );
    let printed = run(Command::new(&exe), "the C layout program", "it was not built");
    compare("the C header (ipc-types/include/savgs_samples.h)", &printed, &expected(Lang::C));
}

/// A Python script that imports the committed module and prints every line
/// of [`expected`] from ctypes.
fn python_script(groups: &[&ConstGroup], enums: &[&EnumDesc]) -> String {
    let mut p = String::new();
    let _ = writeln!(p, "import ctypes\nfrom savgs import samples as m\n");
    let _ = writeln!(p, "for cls in m.STRUCTURES:");
    let _ = writeln!(p, "    print('struct', cls.__name__, 'size', ctypes.sizeof(cls), 'align', ctypes.alignment(cls))");
    let _ = writeln!(p, "    print('type_name', cls.__name__, cls.type_name())");
    let _ = writeln!(p, "    for name, _ in cls._fields_:");
    let _ = writeln!(p, "        f = getattr(cls, name)");
    let _ = writeln!(p, "        print('field', cls.__name__ + '.' + name, 'offset', f.offset, 'size', f.size)");
    for g in groups {
        for k in g.items {
            let n = constant_name(g, k.name);
            let _ = writeln!(p, "print('const', '{n}', int(m.{n}))");
        }
    }
    for e in enums {
        for v in e.variants {
            let _ = writeln!(p, "print('const', '{}', int(m.{}.{}))", variant_name(e, v.name), e.name, upper_snake(v.name));
        }
    }
    for s in service::ALL {
        let _ = writeln!(p, "print('service', '{}', m.SERVICE_{})", s.key, s.key.to_ascii_uppercase());
    }
    let _ = writeln!(p, "for i, n in enumerate(m.CORNER_NAMES):\n    print('corner', i, n)");
    p
}

#[test]
fn python_module_lays_out_every_sample_as_rust_does() {
    let mut py = Command::new("python3");
    // -B: no __pycache__ in the source tree.
    py.arg("-B").arg("-c").arg(python_script(&generate::constant_groups(), &generate::enums())).env("PYTHONPATH", root().join("python"));
    let printed = run(py, "python3 (importing python/savgs/samples.py)", "python3 is needed for this test; install Python 3.8 or later");
    compare("the Python module (python/savgs/samples.py)", &printed, &expected(Lang::Python));
}
