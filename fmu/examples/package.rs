//! Builds both FMUs into a folder, for the tests until `cargo xtask dist` does it:
//!
//!     cargo run -p rps3-fmu --example package -- --out DIR [--params FILE.toml] [--lib PATH]
//!
//! `--lib` defaults to the `librps3_fmu.so` next to this example, which it first brings up
//! to date with `cargo build -p rps3-fmu --lib` (cargo builds only the rlib for examples).

use std::path::PathBuf;
use std::process::ExitCode;

use rps3_fmu::{write_fmu, FmuKind};
use rps3_model::Params;

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("package: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), String> {
    let mut out = None;
    let mut params = Params::paper();
    let mut lib = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || args.next().ok_or_else(|| format!("{a} needs a value"));
        match a.as_str() {
            "--out" => out = Some(PathBuf::from(value()?)),
            "--params" => params = Params::load(value()?).map_err(|e| e.to_string())?,
            "--lib" => lib = Some(PathBuf::from(value()?)),
            other => {
                return Err(format!(
                    "unknown argument {other:?} (expected --out DIR, --params FILE, --lib PATH)"
                ))
            }
        }
    }
    let out = out.ok_or("--out DIR is required")?;
    let lib = match lib {
        Some(l) => l,
        None => {
            let exe = std::env::current_exe().map_err(|e| e.to_string())?;
            // target/<profile>/examples/package -> target/<profile>/librps3_fmu.so
            let dir = exe
                .parent()
                .and_then(|p| p.parent())
                .ok_or("cannot locate the target folder")?;
            let mut build = std::process::Command::new(env!("CARGO"));
            build.args(["build", "--quiet", "-p", "rps3-fmu", "--lib"]);
            if dir.file_name().is_some_and(|n| n == "release") {
                build.arg("--release");
            }
            let status = build
                .status()
                .map_err(|e| format!("cannot run cargo: {e}"))?;
            if !status.success() {
                return Err("cargo build -p rps3-fmu --lib failed".into());
            }
            dir.join("librps3_fmu.so")
        }
    };
    std::fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    for kind in FmuKind::ALL {
        let path = out.join(format!("{}.fmu", kind.model_identifier()));
        write_fmu(kind, &lib, &params, &path).map_err(|e| e.to_string())?;
        println!("{}", path.display());
    }
    Ok(())
}
