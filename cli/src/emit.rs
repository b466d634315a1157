//! `rpsgen emit c|rust --out DIR [--stats]`: writes the generated kernels.
//!
//! All the work is rps3-codegen's (the same library the proc-macro expands with); this
//! module only maps the arguments and reports. Files are written atomically.

use std::path::PathBuf;
use std::time::Instant;

use rps3_codegen::write::{emit_to_dir, Target};

/// Which back end to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum EmitTarget {
    /// C99 header and source: rps3_kernels.h, rps3_kernels.c.
    C,
    /// Readable Rust: kernels.rs (the items the proc-macro expands to).
    Rust,
}

#[derive(clap::Args, Debug, Clone)]
pub struct EmitArgs {
    /// What to emit.
    #[arg(value_enum)]
    pub target: EmitTarget,
    /// Output folder; created if missing. Its spelling is recorded in each file's first line.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Print the operation counts (after CSE) per kernel and the generator's run time.
    #[arg(long)]
    pub stats: bool,
}

/// Runs `rpsgen emit`; the error names the file or folder that could not be written.
pub fn run(args: &EmitArgs) -> Result<(), String> {
    let start = Instant::now();
    let kernels = rps3_codegen::model::all_kernels();
    let built = start.elapsed();
    let target = match args.target {
        EmitTarget::C => Target::C,
        EmitTarget::Rust => Target::Rust,
    };
    let written = emit_to_dir(target, &kernels, &args.out)?;
    let total = start.elapsed();
    for path in &written {
        println!("wrote {}", path.display());
    }
    if args.stats {
        print!("{}", rps3_codegen::emit::stats(&kernels));
        println!(
            "generator time: {:.1} ms (model, derivatives and passes {:.1} ms; emission and writing {:.1} ms)",
            total.as_secs_f64() * 1e3,
            built.as_secs_f64() * 1e3,
            (total - built).as_secs_f64() * 1e3
        );
    }
    Ok(())
}
