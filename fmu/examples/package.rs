//! Builds both FMUs into a folder (`cargo xtask dist` makes the distribution's):
//!
//!     cargo run -p rps3-fmu --example package -- --out DIR [--params FILE.toml]
//!         [--binaries-from FMU | --lib PATH]
//!
//! `--binaries-from` takes every platform's binary of an existing archive (e.g. the
//! distribution's, to package another parameter set around the shipped binaries); `--lib`
//! is a linux64 library; by default the linux64 library is the host build of the C runtime
//! (fmu/build.rs).

use std::path::PathBuf;
use std::process::ExitCode;

use rps3_fmu::{read_binary, write_fmu, FmuKind, Platform};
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
    let mut from = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || args.next().ok_or_else(|| format!("{a} needs a value"));
        match a.as_str() {
            "--out" => out = Some(PathBuf::from(value()?)),
            "--params" => params = Params::load(value()?).map_err(|e| e.to_string())?,
            "--lib" => lib = Some(PathBuf::from(value()?)),
            "--binaries-from" => from = Some(PathBuf::from(value()?)),
            other => {
                return Err(format!(
                    "unknown argument {other:?} (expected --out DIR, --params FILE, --binaries-from FMU, --lib PATH)"
                ))
            }
        }
    }
    let out = out.ok_or("--out DIR is required")?;
    let mut binaries: Vec<(Platform, PathBuf)> = Vec::new();
    match (from, lib) {
        (Some(_), Some(_)) => return Err("--binaries-from and --lib exclude each other".into()),
        (Some(fmu), None) => {
            let dir = std::env::temp_dir().join(format!("rps3-package-{}", std::process::id()));
            std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
            for platform in Platform::ALL {
                // The binaries of the inverse archive (both hold the same library).
                let Ok(bytes) = read_binary(&fmu, platform, FmuKind::Inverse) else { continue };
                let path = dir.join(format!("rps3_fmu.{}", platform.extension()));
                std::fs::write(&path, bytes).map_err(|e| format!("{}: {e}", path.display()))?;
                binaries.push((platform, path));
            }
            if binaries.is_empty() {
                return Err(format!("{}: no binaries/ of RPS3InverseDynamics", fmu.display()));
            }
        }
        (None, Some(lib)) => binaries.push((Platform::Linux64, lib)),
        (None, None) => binaries.push((Platform::Linux64, PathBuf::from(env!("RPS3_FMU_C_LIB")))),
    }
    let binaries: Vec<(Platform, &std::path::Path)> = binaries.iter().map(|(p, f)| (*p, f.as_path())).collect();
    std::fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    for kind in FmuKind::ALL {
        let path = out.join(format!("{}.fmu", kind.model_identifier()));
        write_fmu(kind, &binaries, &params, &path).map_err(|e| e.to_string())?;
        println!("{}", path.display());
    }
    Ok(())
}
