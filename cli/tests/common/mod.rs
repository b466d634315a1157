//! What the CLI's end-to-end tests share: running the binary, writing input files.

#![allow(dead_code)]

use std::path::Path;
use std::process::Command;

/// Runs `rpsgen` with `args`: (success, standard output, standard error).
pub fn rpsgen(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_rpsgen")).args(args).output().unwrap();
    (out.status.success(), String::from_utf8(out.stdout).unwrap(), String::from_utf8(out.stderr).unwrap())
}

/// Writes `text` to `dir/name` and returns the path.
pub fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}
