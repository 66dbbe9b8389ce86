//! Compares two logs bit for bit (every deterministic column of every
//! stream) and prints the first difference.
//!
//! `cargo run --release -p savgs-logger --example compare -- LOG_A LOG_B`
//! exits 0 when the logs are identical, 1 with the difference, 2 on usage.

use std::path::PathBuf;

fn main() {
    let args: Vec<PathBuf> = std::env::args_os().skip(1).map(PathBuf::from).collect();
    let [a, b] = args.as_slice() else {
        eprintln!("usage: compare LOG_A LOG_B");
        std::process::exit(2);
    };
    match savgs_logger::compare_logs(a, b) {
        Ok(()) => println!("identical: {} and {}", a.display(), b.display()),
        Err(d) => {
            println!("differ: {d}");
            std::process::exit(1);
        }
    }
}
