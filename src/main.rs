//! ris-lab command line. No subcommand opens the desktop app.

mod cli;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// A laboratory for importance resampling (SIR / RIS, Talbot, Cline & Egbert, EGSR 2005).
#[derive(Debug, Parser)]
#[command(name = "ris-lab", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Draw SIR outputs and compare their histogram with the exact density and the target.
    Sample(cli::sample::SampleArgs),
    /// List the shipped presets.
    Presets(cli::presets::PresetsArgs),
    /// Measure candidates per second and memory (run with a release build).
    Bench(cli::bench::BenchArgs),
    #[command(hide = true)]
    BenchMemoryChild(cli::bench::MemoryChildArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Some(Command::Sample(a)) => cli::sample::run(a),
        Some(Command::Presets(a)) => cli::presets::run(a),
        Some(Command::Bench(a)) => cli::bench::run(a),
        Some(Command::BenchMemoryChild(a)) => cli::bench::memory_child(a),
        None => {
            use clap::CommandFactory;
            let _ = Cli::command().print_help();
            Ok(())
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if is_broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(cli::exit_code(&e))
        }
    }
}

/// `ris-lab sample | head` closes our stdout early: that is not an error.
fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}
