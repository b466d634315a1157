//! The C FMU runtime as shipped in every archive's `sources/` folder (FMI 2.0, 2.0.x section
//! 2.2.5 "Source code"): the files an importer compiles for a platform without a binary.

/// The C files an importer compiles, in `sources/` (the `<SourceFiles>` of both interfaces).
pub const C_FILES: &[&str] = &[
    "rps3_fmi2.c",
    "rps3_fmu_model.c",
    "rps3_fmu_params.c",
    "rps3_fmu_motion.c",
    "rps3_fmu_tables.c",
    "rps3_kernels.c",
];

/// The headers beside them in `sources/`.
pub const H_FILES: &[&str] = &["rps3_fmi2.h", "rps3_fmu.h", "rps3_fmu_tables.h", "rps3_kernels.h"];
