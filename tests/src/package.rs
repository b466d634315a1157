//! The static library as it is shipped: `librps3.a` holding one pre-linked object whose only
//! global symbols are the `rps3_*` functions of the C ABI.
//!
//! rustc's staticlib is an archive of every object of the crate graph (the Rust standard
//! library, its unwinder glue, gimli, ...): 25 MB with about 2,400 global symbols, which a
//! program or a plug-in linked against it would see, re-export and clash with. [`package_static`]
//! turns it into what a C build expects:
//!
//! 1. `ld -r --gc-sections -u rps3_...` links the archive into one relocatable object,
//!    keeping only what the `rps3_*` functions reach (the roots; `-r` keeps the relocations,
//!    so the object is still linked by the user's linker);
//! 2. `objcopy --keep-global-symbols` makes every other defined symbol local (undefined ones,
//!    the C library's and the unwinder's, stay global: the user's link resolves them), and
//!    removes the debug information and the LLVM bitcode rustc embeds for LTO;
//! 3. `ar` puts the object into a deterministic archive.
//!
//! The tools are binutils' (`ld`, `objcopy`, `ar`, `readelf`, or the ones named by `RPS3_LD`,
//! `RPS3_OBJCOPY`, `RPS3_AR`, `RPS3_READELF`). `cargo xtask dist` and the nested build of the
//! C tests (`cbuild`) both call it, so every C test links the archive that is shipped.

use std::path::{Path, PathBuf};
use std::process::Command;

/// What [`package_static`] made.
#[derive(Debug, Clone)]
pub struct PackagedArchive {
    pub path: PathBuf,
    /// The global symbols it defines: the `rps3_*` functions, sorted.
    pub exports: Vec<String>,
    /// Bytes of the input archive and of the shipped one.
    pub input_bytes: u64,
    pub output_bytes: u64,
}

fn tool(var: &str, default: &str) -> Command {
    Command::new(std::env::var_os(var).unwrap_or_else(|| default.into()))
}

fn run(cmd: &mut Command) -> Result<String, String> {
    let out = cmd.output().map_err(|e| format!("cannot run {cmd:?}: {e} (binutils are needed)"))?;
    if !out.status.success() {
        return Err(format!("{cmd:?} failed ({}):\n{}", out.status, String::from_utf8_lossy(&out.stderr)));
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

/// One symbol of `readelf -sW`: binding (GLOBAL, WEAK, LOCAL, ...), section index (UND for
/// undefined) and name.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Symbol {
    pub kind: String,
    pub binding: String,
    pub section: String,
    pub name: String,
}

impl Symbol {
    /// Defined and visible to other objects.
    pub fn is_global_definition(&self) -> bool {
        (self.binding == "GLOBAL" || self.binding == "WEAK" || self.binding == "UNIQUE") && self.section != "UND"
    }
}

/// The symbols of an object, archive or shared library (`readelf -sW`; `dynamic`: the dynamic
/// symbol table, `--dyn-syms`). Version suffixes (`@GLIBC_2.2.5`) are kept in the names.
pub fn symbols(file: &Path, dynamic: bool) -> Result<Vec<Symbol>, String> {
    let mut cmd = tool("RPS3_READELF", "readelf");
    cmd.arg("-W").arg(if dynamic { "--dyn-syms" } else { "--syms" }).arg(file);
    let text = run(&mut cmd)?;
    let mut out = Vec::new();
    for line in text.lines() {
        // "   Num:    Value          Size Type    Bind   Vis      Ndx Name"
        let f: Vec<&str> = line.split_whitespace().collect();
        if f.len() < 8 || !f[0].ends_with(':') || f[0] == "Num:" {
            continue;
        }
        out.push(Symbol {
            kind: f[3].to_string(),
            binding: f[4].to_string(),
            section: f[6].to_string(),
            name: f[7].to_string(),
        });
    }
    Ok(out)
}

/// The global symbols `file` defines, sorted and without duplicates.
pub fn global_definitions(file: &Path, dynamic: bool) -> Result<Vec<String>, String> {
    let mut names: Vec<String> = symbols(file, dynamic)?
        .into_iter()
        .filter(Symbol::is_global_definition)
        .map(|s| s.name.split('@').next().unwrap_or_default().to_string())
        .collect();
    names.sort();
    names.dedup();
    Ok(names)
}

/// Section names of an object or archive (`readelf -SW`).
pub fn section_names(file: &Path) -> Result<Vec<String>, String> {
    let text = run(tool("RPS3_READELF", "readelf").arg("-SW").arg(file))?;
    Ok(text
        .lines()
        .filter_map(|l| {
            let rest = l.trim_start().strip_prefix('[')?;
            let (_, rest) = rest.split_once(']')?;
            rest.split_whitespace().next().map(str::to_string)
        })
        .filter(|n| n.starts_with('.'))
        .collect())
}

/// Writes the shipped form of rustc's staticlib `archive` to `out` (see the module
/// documentation). The roots are the archive's global `rps3_*` functions; the result is
/// checked to define exactly those.
pub fn package_static(archive: &Path, out: &Path) -> Result<PackagedArchive, String> {
    let roots: Vec<String> = global_definitions(archive, false)?
        .into_iter()
        .filter(|n| n.starts_with("rps3_"))
        .collect();
    if roots.is_empty() {
        return Err(format!("{}: no rps3_* function (not librps3?)", archive.display()));
    }
    let dir = out.parent().ok_or_else(|| format!("{}: no parent folder", out.display()))?;
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let stem = out.file_name().and_then(|n| n.to_str()).unwrap_or("librps3.a");
    let tmp = |ext: &str| dir.join(format!(".{stem}.{}.{ext}", std::process::id()));
    let (linked, object, keep, staged) = (tmp("r.o"), tmp("o"), tmp("keep"), tmp("a"));
    let result = (|| {
        std::fs::write(&keep, roots.join("\n") + "\n").map_err(|e| format!("{}: {e}", keep.display()))?;
        let mut ld = tool("RPS3_LD", "ld");
        ld.args(["-r", "--gc-sections"]);
        for r in &roots {
            ld.arg("-u").arg(r);
        }
        run(ld.arg(archive).arg("-o").arg(&linked))?;
        run(tool("RPS3_OBJCOPY", "objcopy")
            .arg(format!("--keep-global-symbols={}", keep.display()))
            .args(["--strip-debug", "--strip-unneeded", "--remove-section=.llvmbc", "--remove-section=.llvmcmd"])
            .arg(&linked)
            .arg(&object))?;
        // The member is named librps3.o inside the archive.
        let member = dir.join(format!(".{stem}.{}.d", std::process::id()));
        std::fs::create_dir_all(&member).map_err(|e| format!("{}: {e}", member.display()))?;
        let named = member.join("librps3.o");
        std::fs::rename(&object, &named).map_err(|e| format!("{}: {e}", named.display()))?;
        let _ = std::fs::remove_file(&staged);
        let archived = run(tool("RPS3_AR", "ar").arg("crsD").arg(&staged).arg("librps3.o").current_dir(&member));
        let _ = std::fs::remove_dir_all(&member);
        archived?;
        let exports = global_definitions(&staged, false)?;
        if exports != roots {
            return Err(format!(
                "{}: the packaged archive defines {:?}, expected only the rps3_* functions",
                staged.display(),
                exports.iter().filter(|e| !roots.contains(e)).take(10).collect::<Vec<_>>()
            ));
        }
        std::fs::rename(&staged, out).map_err(|e| format!("{} -> {}: {e}", staged.display(), out.display()))?;
        let size = |p: &Path| std::fs::metadata(p).map(|m| m.len()).map_err(|e| format!("{}: {e}", p.display()));
        Ok(PackagedArchive { path: out.to_path_buf(), exports, input_bytes: size(archive)?, output_bytes: size(out)? })
    })();
    for f in [&linked, &object, &keep, &staged] {
        let _ = std::fs::remove_file(f);
    }
    result
}
