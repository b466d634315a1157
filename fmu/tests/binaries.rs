//! The FMUs' binaries: `universal_macho` (the darwin64 file, joined as lipo joins slices),
//! and, when `RPS3_DIST` names a distribution (as `cargo xtask test` does), the structure of
//! the shipped binaries: the linux64 and win64 libraries export exactly the `fmi2*`
//! functions (the DLL needs nothing but Windows itself), the darwin64 file is universal
//! (x86_64 and arm64 slices), each slice exports the `fmi2*` functions, needs libSystem only
//! and states its minimum macOS version (LC_BUILD_VERSION). The darwin64 binary is built but
//! not run here; the win64 one runs under wine in tests/python/test_fmu_platforms.py.

mod common;

use std::path::{Path, PathBuf};

use rps3_fmu::{universal_macho, FmuKind, Platform};

/// A minimal `mach_header_64` (little-endian) of `cputype`, followed by `body`.
fn fake_macho(cputype: u32, cpusubtype: u32, body: &[u8]) -> Vec<u8> {
    let mut v = Vec::new();
    for word in [0xfeed_facf_u32, cputype, cpusubtype, 6 /* MH_DYLIB */, 0, 0, 0, 0] {
        v.extend(word.to_le_bytes());
    }
    v.extend_from_slice(body);
    v
}

#[test]
fn universal_macho_writes_lipos_layout() {
    use object::macho;
    use object::read::macho::{FatArch, MachOFatFile32};
    let x86 = fake_macho(macho::CPU_TYPE_X86_64.0, 3, &[1; 40_000]);
    let arm = fake_macho(macho::CPU_TYPE_ARM64.0, 0, &[2; 5]);
    let fat = universal_macho(&[&x86, &arm]).unwrap();
    let file = MachOFatFile32::parse(&*fat).unwrap();
    let arches = file.arches();
    assert_eq!(arches.len(), 2);
    assert_eq!(arches[0].cputype(), macho::CPU_TYPE_X86_64);
    assert_eq!(arches[0].cpusubtype().0, 3);
    assert_eq!(arches[1].cputype(), macho::CPU_TYPE_ARM64);
    for (a, slice) in arches.iter().zip([&x86, &arm]) {
        assert_eq!(a.align(), 14);
        assert_eq!(a.offset() % (1 << 14), 0);
        assert_eq!(a.data(&*fat).unwrap(), slice.as_slice());
    }
    assert_eq!(arches[0].offset(), 1 << 14);
    assert_eq!(arches[1].offset(), 4 << 14, "40,032 bytes from 16,384 end in the fourth block");
    assert_eq!(fat.len(), (4 << 14) + arm.len());
    // Not Mach-O, twice the same CPU type, nothing: refused.
    assert!(universal_macho(&[b"\x7fELF............................"]).is_err());
    assert!(universal_macho(&[&x86, &x86]).is_err());
    assert!(universal_macho(&[]).is_err());
}

fn dist() -> Option<PathBuf> {
    std::env::var_os("RPS3_DIST").map(PathBuf::from)
}

/// The binary of `platform` in the distribution's FMU of `kind`; both FMUs hold the same
/// library.
fn shipped(dist: &Path, platform: Platform) -> Vec<u8> {
    let mut first = None;
    for kind in FmuKind::ALL {
        let fmu = dist.join("fmu").join(format!("{}.fmu", kind.model_identifier()));
        let bytes = rps3_fmu::read_binary(&fmu, platform, kind).unwrap_or_else(|e| panic!("{e}"));
        match &first {
            None => first = Some(bytes),
            Some(f) => assert!(*f == bytes, "the two FMUs hold different {} binaries", platform.folder()),
        }
    }
    first.unwrap()
}

/// The FMI 2.0 functions, sorted.
fn fmi2_names() -> Vec<String> {
    let mut names: Vec<String> = common::NAMES.iter().map(|n| n.to_string()).collect();
    names.sort();
    assert_eq!(names.len(), 44);
    names
}

fn exported(file: &object::File) -> Vec<String> {
    use object::Object;
    let mut names: Vec<String> = file
        .exports()
        .unwrap()
        .map(|e| match e.unwrap().name() {
            object::NameOrOrdinal::Name(n) => String::from_utf8_lossy(n).into_owned(),
            object::NameOrOrdinal::Ordinal(o) => format!("#{o}"),
        })
        .map(|n| n.strip_prefix('_').map(str::to_string).unwrap_or(n))
        .collect();
    names.sort();
    names
}

macro_rules! needs_dist {
    () => {
        match dist() {
            Some(d) => d,
            None => {
                println!("no RPS3_DIST: no shipped binaries to check (cargo xtask test sets it)");
                return;
            }
        }
    };
}

#[test]
fn the_shipped_linux64_library_exports_exactly_the_fmi2_functions() {
    let dist = needs_dist!();
    let bytes = shipped(&dist, Platform::Linux64);
    let file = object::File::parse(&*bytes).unwrap();
    assert_eq!(file.format(), object::BinaryFormat::Elf);
    use object::{Object, ObjectSymbol};
    let mut names: Vec<String> = file
        .dynamic_symbols()
        .filter(|s| s.is_definition() && s.is_global())
        .map(|s| s.name().unwrap().to_string())
        .collect();
    names.sort();
    assert_eq!(names, fmi2_names());
}

#[test]
fn the_shipped_win64_dll_exports_exactly_the_fmi2_functions() {
    let dist = needs_dist!();
    let bytes = shipped(&dist, Platform::Win64);
    let file = object::File::parse(&*bytes).unwrap();
    assert_eq!(file.format(), object::BinaryFormat::Pe);
    assert_eq!(file.architecture(), object::Architecture::X86_64);
    assert_eq!(exported(&file), fmi2_names());
    use object::Object;
    let mut dlls: Vec<String> =
        file.imports().unwrap().map(|i| String::from_utf8_lossy(i.unwrap().library()).to_ascii_lowercase()).collect();
    dlls.sort();
    dlls.dedup();
    println!("win64 DLL imports from {dlls:?}");
    // Windows itself: KERNEL32 and the universal C runtime (api-ms-win-crt-*, Windows 10 and
    // later, installable on 7 and 8), nothing of a compiler's run time (libgcc, winpthread).
    for d in &dlls {
        assert!(d == "kernel32.dll" || d.starts_with("api-ms-win-crt-"), "the DLL needs {d}");
    }
}

#[test]
fn the_shipped_darwin64_library_is_universal_x86_64_and_arm64() {
    use object::macho;
    use object::read::macho::{FatArch, MachHeader, MachOFatFile32};
    use object::Object;
    let dist = needs_dist!();
    let bytes = shipped(&dist, Platform::Darwin64);
    let fat = MachOFatFile32::parse(&*bytes).expect("a universal (fat) Mach-O file");
    let mut arches: Vec<object::Architecture> = fat.arches().iter().map(|a| a.architecture()).collect();
    arches.sort_by_key(|a| format!("{a:?}"));
    assert_eq!(arches, [object::Architecture::Aarch64, object::Architecture::X86_64]);
    for arch in fat.arches() {
        assert_eq!(arch.align(), 14);
        let slice = arch.data(&*bytes).unwrap();
        let file = object::File::parse(slice).unwrap();
        assert_eq!(file.architecture(), arch.architecture());
        // Besides the fmi2* functions, what the linker defines in every dylib (the Mach-O
        // header and the DSO handle: `__mh_dylib_header`, `___dso_handle` with the leading
        // underscore of C names removed).
        let linker = ["__dso_handle", "_mh_dylib_header"];
        let ours: Vec<String> = exported(&file).into_iter().filter(|n| !linker.contains(&n.as_str())).collect();
        assert_eq!(ours, fmi2_names(), "{:?} slice", arch.architecture());
        let header = macho::MachHeader64::<object::Endianness>::parse(slice, 0).unwrap();
        let endian = header.endian().unwrap();
        assert_eq!(header.filetype(endian), macho::MH_DYLIB);
        let mut commands = header.load_commands(endian, slice, 0).unwrap();
        let (mut dylibs, mut minos) = (Vec::new(), Vec::new());
        while let Some(c) = commands.next().unwrap() {
            if c.cmd() == macho::LC_LOAD_DYLIB || c.cmd() == macho::LC_LOAD_WEAK_DYLIB || c.cmd() == macho::LC_REEXPORT_DYLIB {
                let d = c.dylib().unwrap().unwrap();
                dylibs.push(String::from_utf8_lossy(c.string(endian, d.dylib.name).unwrap()).into_owned());
            }
            if let Some((v, _)) = c.build_version(endian).unwrap() {
                let m = v.minos.get(endian).0;
                minos.push((v.platform.get(endian), (m >> 16, (m >> 8) & 0xff)));
            }
        }
        println!("darwin64 {:?}: needs {dylibs:?}, LC_BUILD_VERSION {minos:?}", arch.architecture());
        assert_eq!(dylibs, ["/usr/lib/libSystem.B.dylib"], "{:?} slice", arch.architecture());
        assert_eq!(minos, [(macho::PLATFORM_MACOS, MACOS_MIN)], "{:?} slice", arch.architecture());
    }
}

/// The minimum macOS version of the darwin64 binary (xtask's MACOS_MIN, stated in README.md).
const MACOS_MIN: (u32, u32) = (11, 0);

/// The runtime has no global state: compiled as the shipped builds compile it, no object
/// file has a byte of mutable data (`.data`, `.bss`, thread-local or common symbols). Its
/// constant tables are read-only (`.rodata`, or `.data.rel.ro` where they hold pointers,
/// read-only after relocation).
#[test]
fn the_runtime_has_no_mutable_globals() {
    use object::{Object, ObjectSection, ObjectSymbol, SectionKind};
    let out = std::env::temp_dir().join(format!("rps3-fmu-globals-{}", std::process::id()));
    std::fs::create_dir_all(&out).unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dirs = [root.join("c"), root.join("../generated/c")];
    for name in rps3_fmu::sources::C_FILES {
        let src = dirs.iter().map(|d| d.join(name)).find(|p| p.is_file()).unwrap_or_else(|| panic!("{name} not found"));
        let obj = out.join(format!("{name}.o"));
        let status = std::process::Command::new("cc")
            .args(rps3_fmu::sources::C_FLAGS)
            .args(["-fPIC", "-c"])
            .arg("-I")
            .arg(&dirs[0])
            .arg("-I")
            .arg(&dirs[1])
            .arg(&src)
            .arg("-o")
            .arg(&obj)
            .status()
            .expect("run cc");
        assert!(status.success(), "cc -c {name} failed");
        let bytes = std::fs::read(&obj).unwrap();
        let file = object::File::parse(&*bytes).unwrap();
        for section in file.sections() {
            let mutable = matches!(
                section.kind(),
                SectionKind::Data | SectionKind::UninitializedData | SectionKind::Tls | SectionKind::UninitializedTls
            );
            let name_s = section.name().unwrap_or("?");
            // Constant data with relocations: written once by the loader, then read-only.
            let relro = name_s.starts_with(".data.rel.ro");
            assert!(!mutable || relro || section.size() == 0, "{name}: section {name_s} holds {} bytes of mutable data", section.size());
        }
        for sym in file.symbols() {
            assert!(!sym.is_common(), "{name}: common symbol {}", sym.name().unwrap_or("?"));
        }
    }
    std::fs::remove_dir_all(&out).unwrap();
}
