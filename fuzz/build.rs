//! Links the C FMU runtime (fmu/c/ and generated/c/, the files of rps3_fmu::sources) into the
//! fuzz targets as a static library, with the flags of every build of the runtime
//! (rps3_fmu::sources::C_FLAGS, read from fmu/src/sources.rs as fmu/build.rs does).

use std::path::PathBuf;

include!("../fmu/sources_lists.rs");

fn main() {
    let root = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap()).join("..");
    let sources_rs = root.join("fmu/src/sources.rs");
    println!("cargo:rerun-if-changed={}", sources_rs.display());
    let text = std::fs::read_to_string(&sources_rs).expect("read fmu/src/sources.rs");
    let dirs = [root.join("fmu/c"), root.join("generated/c")];
    let mut build = cc::Build::new();
    build.includes(&dirs).warnings(false);
    for flag in sources_list(&text, "C_FLAGS") {
        // -fvisibility=hidden would hide the fmi2* functions from nothing here (static
        // linking), and -O2 is the profile's business; the rest is the shipped build.
        if flag != "-O2" {
            build.flag(&flag);
        }
    }
    for name in sources_list(&text, "C_FILES").iter().chain(&sources_list(&text, "H_FILES")) {
        let path = dirs.iter().map(|d| d.join(name)).find(|p| p.is_file()).unwrap_or_else(|| panic!("{name} is in neither fmu/c/ nor generated/c/"));
        println!("cargo:rerun-if-changed={}", path.display());
        if name.ends_with(".c") {
            build.file(path);
        }
    }
    build.compile("rps3_fmu_c");
}
