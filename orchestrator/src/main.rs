//! `savgs`: the orchestrator binary. See `savgs --help`.

use clap::Parser;
use savgs_orchestrator::cli::{Cli, Command};
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = Cli::parse();
    // iceoryx2 warns on every node that it uses its built-in defaults; they
    // are what the run wants, so only its errors reach the terminal.
    iceoryx2::prelude::set_log_level(iceoryx2::prelude::LogLevel::Error);
    let result = match cli.command {
        Command::Run(args) => savgs_orchestrator::commands::run(&args).map(|_| ()),
        Command::Sweep(args) => savgs_orchestrator::commands::sweep(&args),
        Command::Study(args) => savgs_orchestrator::commands::study(&args),
        Command::Maps(args) => savgs_orchestrator::commands::maps(&args),
        Command::Bench(args) => savgs_orchestrator::commands::bench(&args),
        Command::Jitter(args) => savgs_orchestrator::jitter::run(&args),
        Command::Fault(args) => savgs_orchestrator::fault::run(&args),
        Command::Vary(args) => savgs_orchestrator::vary::run(&args),
        Command::RemoteHost(args) => savgs_orchestrator::remote_host::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("savgs: error: {e}");
            let mut source = std::error::Error::source(&e);
            while let Some(s) = source {
                eprintln!("  caused by: {s}");
                source = s.source();
            }
            ExitCode::from(e.exit_code())
        }
    }
}
