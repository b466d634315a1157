//! The only IO of the generator: rendering the files of a target and writing them
//! atomically (a temporary file in the same folder, then a rename), so that a reader never
//! sees a half-written file.

use std::fs;
use std::path::{Path, PathBuf};

use crate::emit::{c, rust};
use crate::kernel::Kernel;

/// What `rpsgen emit` can write.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    C,
    Rust,
}

impl Target {
    pub fn as_str(self) -> &'static str {
        match self {
            Target::C => "c",
            Target::Rust => "rust",
        }
    }
}

/// The files of `target` as (file name, contents); `dir` is the `--out` folder as the user
/// spelled it, named in each file's first line.
pub fn render(target: Target, kernels: &[Kernel], dir: &str) -> Vec<(&'static str, String)> {
    let mut files = Vec::new();
    match target {
        Target::C => {
            let mut h = String::new();
            c::write_header(kernels, dir, &mut h).expect("writing to a String cannot fail");
            let mut s = String::new();
            c::write_source(kernels, dir, &mut s).expect("writing to a String cannot fail");
            files.push((c::HEADER_NAME, h));
            files.push((c::SOURCE_NAME, s));
        }
        Target::Rust => {
            let mut r = String::new();
            rust::write_file(kernels, rust::Math::Std, dir, &mut r)
                .expect("writing to a String cannot fail");
            files.push((rust::FILE_NAME, r));
        }
    }
    files
}

/// Writes `contents` to `path` atomically (`rps3_atomic`).
pub fn write_atomic(path: &Path, contents: &str) -> Result<(), String> {
    rps3_atomic::write(path, contents).map_err(|e| format!("{}: cannot write: {e}", path.display()))
}

/// Emits `target` into `dir` (created if missing); returns the paths written.
pub fn emit_to_dir(target: Target, kernels: &[Kernel], dir: &Path) -> Result<Vec<PathBuf>, String> {
    fs::create_dir_all(dir)
        .map_err(|e| format!("{}: cannot create the output folder: {e}", dir.display()))?;
    let shown = dir.to_string_lossy();
    let mut written = Vec::new();
    for (name, contents) in render(target, kernels, &shown) {
        let path = dir.join(name);
        write_atomic(&path, &contents)?;
        written.push(path);
    }
    Ok(written)
}
