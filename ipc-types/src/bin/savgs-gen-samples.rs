//! Writes the files generated from the sample declarations (the C header,
//! docs/samples.md, python/savgs/samples.py) into the workspace.
//!
//! `savgs-gen-samples [--check] [--root DIR]`: DIR is the workspace root
//! (default: the one this binary was built from). `--check` writes nothing
//! and exits 1 if any file differs.

use savgs_ipc_types::generate;
use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let mut check = false;
    let mut root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--check" => check = true,
            "--root" => match args.next() {
                Some(dir) => root = PathBuf::from(dir),
                None => {
                    eprintln!("savgs-gen-samples: --root needs a directory");
                    return ExitCode::from(2);
                }
            },
            "-h" | "--help" => {
                println!("usage: savgs-gen-samples [--check] [--root DIR]");
                return ExitCode::SUCCESS;
            }
            other => {
                eprintln!("savgs-gen-samples: unknown argument `{other}` (usage: savgs-gen-samples [--check] [--root DIR])");
                return ExitCode::from(2);
            }
        }
    }
    let mut stale = false;
    for g in generate::all() {
        let path = root.join(g.path);
        let current = std::fs::read_to_string(&path).ok();
        if current.as_deref() == Some(g.text.as_str()) {
            println!("up to date: {}", g.path);
            continue;
        }
        if check {
            println!("stale: {}", g.path);
            stale = true;
            continue;
        }
        if let Some(dir) = path.parent() {
            if let Err(e) = std::fs::create_dir_all(dir) {
                eprintln!("savgs-gen-samples: cannot create {}: {e}", dir.display());
                return ExitCode::FAILURE;
            }
        }
        if let Err(e) = std::fs::write(&path, &g.text) {
            eprintln!("savgs-gen-samples: cannot write {}: {e}", path.display());
            return ExitCode::FAILURE;
        }
        println!("wrote: {}", g.path);
    }
    if stale {
        eprintln!("savgs-gen-samples: generated files are stale; run `{}`", generate::REGENERATE);
        return ExitCode::FAILURE;
    }
    ExitCode::SUCCESS
}
