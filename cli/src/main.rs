//! `rpsgen`: inverse dynamics of the CFETR 3-RPS divertor platform, and the generator of
//! its kernels. See README.md for usage.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "rpsgen", version, about = "Inverse dynamics of the 3-RPS parallel robot (CFETR divertor platform)")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Solve the inverse dynamics along a trajectory and write F, L, Ld, x, y, det JA as CSV.
    Solve(rpsgen::solve::SolveArgs),
    /// Emit the generated kernels as standalone C99 or readable Rust.
    Emit(rpsgen::emit::EmitArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Solve(args) => rpsgen::solve::run(args),
        Command::Emit(args) => rpsgen::emit::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("rpsgen: error: {message}");
            ExitCode::FAILURE
        }
    }
}
