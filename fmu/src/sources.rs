//! The C FMU runtime as shipped in every archive's `sources/` folder (FMI 2.0, 2.0.x section
//! 2.2.5 "Source code"): the files an importer compiles for a platform without a binary.
//!
//! The lists below are the one place that names the runtime's files: `build.rs` reads them
//! (it compiles [`C_FILES`] into the library the ABI tests load and embeds every file's
//! text), `cargo xtask dist` compiles the shipped binaries from [`files`], the packager
//! writes them to `sources/`, and the description's `<SourceFiles>` lists [`C_FILES`].
//! Each file lives in `fmu/c/` (the hand-written runtime) or `generated/c/` (the emitted
//! tables and kernels).

/// The C files an importer compiles, in `sources/` (the `<SourceFiles>` of both interfaces).
pub const C_FILES: &[&str] = &[
    "rps3_fmi2.c",
    "rps3_fmu_model.c",
    "rps3_fmu_inverse.c",
    "rps3_fmu_forward.c",
    "rps3_fmu_params.c",
    "rps3_fmu_motion.c",
    "rps3_fmu_tables.c",
    "rps3_kernels.c",
];

/// The compiler flags of every build of the runtime (the tests' host build in `build.rs`
/// and the shipped zig builds of `cargo xtask dist`, which add `-shared -fPIC` and strip):
/// strict C99 with warnings as errors, no fused multiply-adds (every platform rounds alike),
/// hidden visibility (only the `fmi2*` functions are exported).
pub const C_FLAGS: &[&str] = &[
    "-std=c99",
    "-O2",
    "-ffp-contract=off",
    "-fvisibility=hidden",
    "-pedantic",
    "-Wall",
    "-Wextra",
    "-Werror",
    "-Wshadow",
    "-Wstrict-prototypes",
    "-Wmissing-prototypes",
];

/// The headers beside them in `sources/`.
pub const H_FILES: &[&str] = &["rps3_fmi2.h", "rps3_fmu.h", "rps3_fmu_models.h", "rps3_fmu_tables.h", "rps3_kernels.h"];

// `EMBEDDED: &[(&str, Option<&str>)]`: every file of C_FILES and H_FILES with its text
// (`include_str!`, so the crate is rebuilt when one changes), `None` for a file that did not
// exist when the crate was built (build.rs warns; packaging then fails naming it).
include!(concat!(env!("OUT_DIR"), "/sources_embedded.rs"));

/// Every shipped source, C files first, as (file name, text), in the order of [`C_FILES`]
/// and [`H_FILES`]; an error naming the files that were missing when this crate was built.
pub fn files() -> Result<Vec<(&'static str, &'static str)>, String> {
    let missing: Vec<&str> = EMBEDDED.iter().filter(|(_, t)| t.is_none()).map(|(n, _)| *n).collect();
    if !missing.is_empty() {
        return Err(format!(
            "the C FMU runtime is incomplete: {} missing in fmu/c/ and generated/c/ when rps3-fmu was built",
            missing.join(", ")
        ));
    }
    Ok(EMBEDDED.iter().map(|(n, t)| (*n, t.unwrap_or_default())).collect())
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_listed_file_is_embedded_once_in_order() {
        let names: Vec<&str> = super::EMBEDDED.iter().map(|(n, _)| *n).collect();
        let listed: Vec<&str> = super::C_FILES.iter().chain(super::H_FILES).copied().collect();
        assert_eq!(names, listed);
    }
}
