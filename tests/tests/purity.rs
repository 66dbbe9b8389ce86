//! The actor libraries are pure: savgs-plant, savgs-drive, savgs-supervisor,
//! the logger's library and the exchange core (savgs-exchange) reach neither iceoryx2 (nor any of its
//! `iceoryx2-*` crates), ctrlc nor savgs-shell through their normal
//! dependencies. The process binaries live in savgs-shell, which depends on
//! them; nothing includes the shell's conversion code with `#[path]`.
//! The exchange core names no clock and does no I/O, and no function of the
//! orchestrator, the shell or the core reaches 300 lines.
//!
//! The dependency closure is cargo's own: `cargo tree -p LIB -e normal`
//! resolves features for that library alone, as `cargo build -p LIB` does.
//! (`cargo metadata` unifies features over the whole workspace, so it would
//! show savgs-ipc-types with its `iceoryx2` feature, which only savgs-shell
//! and the orchestrator enable, under the logger's library too.)

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The libraries that must stay free of IPC.
/// The exchange core (savgs-exchange) is held to the same rule: the process
/// loops and the in-process run both drive it.
const ACTOR_LIBRARIES: [&str; 5] = ["savgs-plant", "savgs-drive", "savgs-supervisor", "savgs-logger", "savgs-exchange"];

/// True for a package the actor libraries must not depend on.
fn is_ipc(package: &str) -> bool {
    package == "iceoryx2" || package.starts_with("iceoryx2-") || package == "ctrlc" || package == "savgs-shell"
}

/// The package names in the output of `cargo tree --prefix none --format {p}`
/// (one `name vX.Y.Z [(path)] [(*)]` a line).
fn tree_packages(tree: &str) -> BTreeSet<&str> {
    tree.lines().filter_map(|l| l.split_whitespace().next()).collect()
}

/// The IPC packages in a dependency tree, sorted.
fn ipc_packages(tree: &str) -> Vec<&str> {
    tree_packages(tree).into_iter().filter(|p| is_ipc(p)).collect()
}

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// `cargo tree` of `package`'s normal dependencies (with `features`), on
/// the host, without the network.
fn cargo_tree(package: &str, features: &[&str]) -> String {
    let mut cmd = Command::new(env!("CARGO"));
    cmd.current_dir(workspace_root()).args(["tree", "--offline", "-p", package, "-e", "normal", "--prefix", "none", "--format", "{p}"]);
    if !features.is_empty() {
        cmd.args(["--features", &features.join(",")]);
    }
    let out = cmd.output().unwrap_or_else(|e| panic!("cannot run cargo tree for {package}: {e}"));
    assert!(out.status.success(), "cargo tree -p {package} failed: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).expect("cargo tree prints UTF-8")
}

#[test]
fn actor_libraries_depend_on_no_ipc_crate() {
    for lib in ACTOR_LIBRARIES {
        let tree = cargo_tree(lib, &[]);
        let packages = tree_packages(&tree);
        // The tree was read: it holds the library itself and its config.
        assert!(packages.contains(lib), "{lib} is not in its own tree:\n{tree}");
        let bad = ipc_packages(&tree);
        assert!(
            bad.is_empty(),
            "{lib} depends on {bad:?}; its process entry belongs in savgs-shell (see the path with `cargo tree -p {lib} -e normal -i {}`)",
            bad[0]
        );
    }
}

#[test]
fn the_same_query_sees_the_ipc_where_it_is() {
    // The shell holds the IPC: the check above would see it in a library
    // that depended on the shell.
    let shell = cargo_tree("savgs-shell", &[]);
    let found = ipc_packages(&shell);
    for p in ["iceoryx2", "ctrlc", "savgs-shell"] {
        assert!(found.contains(&p), "{p} not found in savgs-shell's tree: {found:?}");
    }
    for lib in ACTOR_LIBRARIES {
        assert!(tree_packages(&shell).contains(lib), "savgs-shell does not depend on {lib}");
    }
    // The sample types reach iceoryx2 only with their `iceoryx2` feature.
    assert!(ipc_packages(&cargo_tree("savgs-ipc-types", &[])).is_empty());
    assert!(ipc_packages(&cargo_tree("savgs-ipc-types", &["iceoryx2"])).contains(&"iceoryx2"));
}

#[test]
fn ipc_packages_finds_ipc_crates_by_name() {
    let pure = "savgs-plant v0.1.0 (/r/processes/plant)\nnalgebra v0.33.2\nsavgs-config v0.1.0 (/r/config)\nserde v1.0.228\n";
    assert!(ipc_packages(pure).is_empty());
    let through_types = "savgs-logger v0.1.0 (/r/processes/logger)\narrow v55.2.0\nsavgs-ipc-types v0.1.0 (/r/ipc-types)\n\
                         iceoryx2 v0.10.0\niceoryx2-bb-posix v0.10.0\niceoryx2 v0.10.0 (*)\n";
    assert_eq!(ipc_packages(through_types), ["iceoryx2", "iceoryx2-bb-posix"]);
    let through_shell = "savgs-drive v0.1.0 (/r/processes/drive)\nsavgs-shell v0.1.0 (/r/processes/shell)\nctrlc v3.4.7\n";
    assert_eq!(ipc_packages(through_shell), ["ctrlc", "savgs-shell"]);
    // Names that merely contain an IPC crate's name are not IPC crates.
    assert!(ipc_packages("savgs-shell-docs v1.0.0\nmy-ctrlc v1.0.0\niceoryx v0.1.0\n").is_empty());
    assert!(ipc_packages("").is_empty());
}

/// The `#[path = "..."]` targets in Rust source `text`.
fn path_includes(text: &str) -> Vec<&str> {
    text.lines()
        .map(str::trim_start)
        .filter(|l| !l.starts_with("//"))
        .filter_map(|l| l.strip_prefix("#[path")?.trim_start().strip_prefix('=')?.trim_start().strip_prefix('"'))
        .filter_map(|rest| rest.split('"').next())
        .collect()
}

/// Every `.rs` file under `dir`, but build output.
fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())).flatten() {
        let path = e.path();
        let name = e.file_name();
        if path.is_dir() {
            if !matches!(name.to_str(), Some("target" | "runs" | ".git")) {
                rust_files(&path, out);
            }
        } else if path.extension().is_some_and(|x| x == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn no_file_includes_conversion_code_by_path() {
    let root = workspace_root();
    let mut files = Vec::new();
    for dir in ["config", "ipc-types", "processes", "orchestrator", "tests"] {
        rust_files(&root.join(dir), &mut files);
    }
    assert!(files.iter().any(|f| f.ends_with("processes/shell/src/convert/plant.rs")), "the walk missed the conversion code");
    let mut bad = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        bad.extend(path_includes(&text).into_iter().filter(|p| p.contains("convert")).map(|p| format!("{}: {p}", f.display())));
    }
    assert!(bad.is_empty(), "conversion code is a module of savgs-shell (`savgs_shell::convert`), not a #[path] include: {bad:?}");
}

#[test]
fn path_includes_reads_path_attributes() {
    let text = "#[path = \"../../shell/src/convert/plant.rs\"]\nmod convert;\n  #[path=\"x.rs\"] mod x;\n// #[path = \"commented.rs\"]\nlet s = \"#[path = \\\"in a string\\\"]\";\n";
    assert_eq!(path_includes(text), ["../../shell/src/convert/plant.rs", "x.rs"]);
}

/// What sans-I/O code must not name: a clock, a sleep or thread, files,
/// sockets, processes.
const IO_NAMES: [&str; 8] = ["Instant", "SystemTime", "std::thread", "std::fs", "std::net", "std::process", "std::io", "sleep("];

/// The I/O names in Rust source `text`, comments aside.
fn io_names(text: &str) -> Vec<&'static str> {
    let code: String = text.lines().map(|l| l.split("//").next().unwrap_or("")).collect::<Vec<_>>().join("\n");
    IO_NAMES.into_iter().filter(|n| code.contains(n)).collect()
}

#[test]
fn the_exchange_core_reads_no_clock_and_does_no_io() {
    let mut files = Vec::new();
    rust_files(&workspace_root().join("processes/exchange/src"), &mut files);
    assert!(files.len() >= 3, "the exchange core's sources were not found: {files:?}");
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        let bad = io_names(&text);
        assert!(bad.is_empty(), "{} names {bad:?}: the exchange core takes its time and its inputs from the caller", f.display());
    }
    assert_eq!(io_names("let t = Instant::now();\n// std::fs in a comment\n"), ["Instant"]);
    assert!(io_names("// Instant, std::thread\nlet x = 1;\n").is_empty());
}

/// Issue 16's bound on a function of the orchestrator or the process shell.
const MAX_FUNCTION_LINES: usize = 300;

/// The functions of rustfmt-formatted Rust source `text` that have a body:
/// (name, first line (1-based), lines from `fn` to its closing brace, which
/// rustfmt puts at the `fn`'s own indentation).
fn function_lengths(text: &str) -> Vec<(String, usize, usize)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        let indent = &l[..l.len() - l.trim_start().len()];
        let mut words = l.split_whitespace().skip_while(|w| ["pub", "pub(crate)", "pub(super)", "const", "unsafe", "async"].contains(w));
        if words.next() != Some("fn") || l.trim_end().ends_with(';') {
            continue;
        }
        let name: String = words.next().unwrap_or("").chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
        let close = format!("{indent}}}");
        if let Some(j) = lines[i + 1..].iter().position(|m| *m == close) {
            out.push((name, i + 1, j + 2));
        }
    }
    out
}

#[test]
fn no_function_of_the_orchestrator_or_the_shell_is_300_lines() {
    let root = workspace_root();
    let mut files = Vec::new();
    for dir in ["orchestrator", "processes/shell", "processes/exchange"] {
        rust_files(&root.join(dir), &mut files);
    }
    let mut longest = (0, String::new());
    let mut bad = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        for (name, line, n) in function_lengths(&text) {
            let at = format!("{}:{line} fn {name}", f.strip_prefix(&root).unwrap_or(f).display());
            if n >= MAX_FUNCTION_LINES {
                bad.push(format!("{at}: {n} lines"));
            }
            if n > longest.0 {
                longest = (n, at);
            }
        }
    }
    // The walk saw the functions: the longest is a command's `run`.
    assert!(longest.0 > 50, "the walk found no long function: {longest:?}");
    assert!(bad.is_empty(), "functions of {MAX_FUNCTION_LINES} lines or more (split them into steps): {bad:?}");
    println!("longest function: {} ({} lines)", longest.1, longest.0);
}

#[test]
fn function_lengths_count_from_fn_to_its_closing_brace() {
    let text = "pub fn a() {\n    1\n}\nfn decl();\nimpl X {\n    pub(crate) fn b(&self) -> u32 {\n        if x {\n        }\n        2\n    }\n}\n// fn c() {\n";
    assert_eq!(function_lengths(text), [("a".to_string(), 1, 3), ("b".to_string(), 6, 5)]);
}
