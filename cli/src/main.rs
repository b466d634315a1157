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
    /// Write a design report (one self-contained HTML page): peak loads, margins, plots and a
    /// workspace map.
    Report(rpsgen::report::ReportArgs),
    /// The exact linearization (A, B, Jacobians, eigenvalues) at a state, or the eigenvalues
    /// along a motion (MODEL.md section 13).
    Linearize(rpsgen::linearize::LinearizeArgs),
}

/// The command as typed, for the report's footer (arguments with spaces quoted).
fn command_line() -> String {
    std::env::args()
        .map(|a| if a.contains(' ') || a.is_empty() { format!("'{a}'") } else { a })
        .collect::<Vec<_>>()
        .join(" ")
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Solve(args) => rpsgen::solve::run(args),
        Command::Emit(args) => rpsgen::emit::run(args),
        Command::Report(args) => rpsgen::report::run(args, &command_line()),
        Command::Linearize(args) => rpsgen::linearize::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("rpsgen: error: {message}");
            ExitCode::FAILURE
        }
    }
}
