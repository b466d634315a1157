//! Writing an `.fmu` archive: `modelDescription.xml`, the binaries
//! (`binaries/linux64/<id>.so`, `binaries/win64/<id>.dll`, `binaries/darwin64/<id>.dylib`,
//! each present when given), `model.png` (the icon), `documentation/index.html`, `resources/params.toml`,
//! `resources/params.txt` (the same parameters for the C runtime), `resources/model.txt`,
//! in the inverse FMU the example motion file `resources/lift.toml`,
//! and `sources/` with the C runtime ([`crate::sources`]); and [`universal_macho`], which
//! joins single-architecture Mach-O files into one universal ("fat") file, as `lipo` does.

use std::io::{self, Write};
use std::path::Path;

use rps3_model::Params;
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, ZipWriter};

use crate::resources::{model_record, params_txt, EXAMPLE_MOTION, MODEL_FILE, PARAMS_FILE, PARAMS_TXT_FILE};
use crate::variables::table;
use crate::{documentation, guid, model_description, FmuKind};

/// A platform folder of `binaries/` (FMI 2.0 section 2.2.3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Platform {
    /// x86-64 Linux, a shared object (`.so`).
    Linux64,
    /// x86-64 Windows, a DLL.
    Win64,
    /// macOS, a `.dylib` (the project ships one universal file: x86_64 and arm64).
    Darwin64,
}

impl Platform {
    pub const ALL: [Platform; 3] = [Platform::Linux64, Platform::Win64, Platform::Darwin64];

    /// The folder name under `binaries/`.
    pub fn folder(self) -> &'static str {
        match self {
            Platform::Linux64 => "linux64",
            Platform::Win64 => "win64",
            Platform::Darwin64 => "darwin64",
        }
    }

    /// The shared library's file extension.
    pub fn extension(self) -> &'static str {
        match self {
            Platform::Linux64 => "so",
            Platform::Win64 => "dll",
            Platform::Darwin64 => "dylib",
        }
    }

    /// The archive path of the binary of the model `id`: `binaries/<folder>/<id>.<ext>`.
    pub fn entry(self, id: &str) -> String {
        format!("binaries/{}/{id}.{}", self.folder(), self.extension())
    }
}

/// Writes the FMU of `kind` to `out`, with `binaries` (the runtime's shared library of each
/// platform; one library serves both models) and the start values from `params`.
///
/// The archive is written to a temporary file in the folder of `out` and renamed into
/// place, so `out` is either the old file or the complete new one, never half written.
/// A platform given twice, or a C runtime that was incomplete when this crate was built
/// (`sources/` would lack files), is an error.
pub fn write_fmu(kind: FmuKind, binaries: &[(Platform, &Path)], params: &Params, out: &Path) -> io::Result<()> {
    let invalid = |m: String| io::Error::new(io::ErrorKind::InvalidInput, format!("{}: {m}", out.display()));
    // Start values are finite, except unbounded coordinate limits (-INF, INF).
    let admissible = |v: &crate::variables::Variable, s: f64| match v.role {
        crate::variables::Role::Limit(i) => crate::variables::limit_value_admissible(i, s),
        _ => s.is_finite(),
    };
    if let Some(v) = table(kind, params)
        .iter()
        .find(|v| v.start.is_some_and(|s| !admissible(v, s)))
    {
        return Err(invalid(format!("the start value of {} is not finite: the default start state cannot be evaluated with these parameters", v.name)));
    }
    for (i, (p, _)) in binaries.iter().enumerate() {
        if binaries[..i].iter().any(|(q, _)| q == p) {
            return Err(invalid(format!("two binaries for {}", p.folder())));
        }
    }
    let sources = crate::sources::files().map_err(invalid)?;
    let mut libs = Vec::with_capacity(binaries.len());
    for &(platform, path) in binaries {
        let bytes = std::fs::read(path).map_err(|e| {
            io::Error::new(e.kind(), format!("{}: cannot read the shared library: {e}", path.display()))
        })?;
        libs.push((platform, bytes));
    }
    // The archive (a few MB) is made in memory, then written through rps3_atomic (temporary
    // sibling, fsync, rename), the project's one way of writing an output.
    let mut archive = io::Cursor::new(Vec::new());
    write_archive(kind, &libs, &sources, params, &mut archive)
        .and_then(|()| rps3_atomic::write(out, archive.into_inner()))
        .map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", out.display())))
}

fn write_archive(
    kind: FmuKind,
    libs: &[(Platform, Vec<u8>)],
    sources: &[(&str, &str)],
    params: &Params,
    sink: &mut io::Cursor<Vec<u8>>,
) -> io::Result<()> {
    let mut zip = ZipWriter::new(sink);
    let text = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .unix_permissions(0o644);
    let binary = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .unix_permissions(0o755);
    let id = kind.model_identifier();
    let mut entries: Vec<(String, Vec<u8>, SimpleFileOptions)> = vec![(
        "modelDescription.xml".into(),
        model_description(kind, params).into_bytes(),
        text,
    )];
    for (platform, bytes) in libs {
        entries.push((platform.entry(id), bytes.clone(), binary));
    }
    entries.extend([
        // The icon (FMI 2.0, section 2.2.1).
        ("model.png".into(), crate::description::model_png(), text),
        (
            "documentation/index.html".into(),
            documentation(kind, params).into_bytes(),
            text,
        ),
        (
            format!("resources/{PARAMS_FILE}"),
            params.get().to_toml_string().into_bytes(),
            text,
        ),
        // The parameters as the C runtime reads them (params.toml stays, for people).
        (format!("resources/{PARAMS_TXT_FILE}"), params_txt(params).into_bytes(), text),
        (
            format!("resources/{MODEL_FILE}"),
            model_record(kind, &guid(kind, params)).into_bytes(),
            text,
        ),
    ]);
    if kind == FmuKind::Inverse {
        let (name, body) = EXAMPLE_MOTION;
        entries.push((format!("resources/{name}"), body.as_bytes().to_vec(), text));
    }
    for (name, body) in sources {
        entries.push((format!("sources/{name}"), body.as_bytes().to_vec(), text));
    }
    for (name, bytes, options) in entries {
        zip.start_file(name, options).map_err(io::Error::other)?;
        zip.write_all(&bytes)?;
    }
    zip.finish().map_err(io::Error::other)?.flush()
}

/// The binary of `platform` inside the archive `fmu` of `kind` (`binaries/<folder>/<id>.<ext>`),
/// e.g. to package another parameter set around an archive's binaries.
pub fn read_binary(fmu: &Path, platform: Platform, kind: FmuKind) -> io::Result<Vec<u8>> {
    use std::io::Read;
    let name = platform.entry(kind.model_identifier());
    let file = std::fs::File::open(fmu).map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", fmu.display())))?;
    let mut zip = zip::ZipArchive::new(file).map_err(io::Error::other)?;
    let mut entry = zip.by_name(&name).map_err(|e| io::Error::other(format!("{}: {name}: {e}", fmu.display())))?;
    let mut bytes = Vec::new();
    entry.read_to_end(&mut bytes)?;
    Ok(bytes)
}

/// `MH_MAGIC_64` as it reads little-endian (x86_64 and arm64 Mach-O files are little-endian).
const MH_MAGIC_64: u32 = 0xfeed_facf;
/// `FAT_MAGIC` (the fat header and its `fat_arch` entries are big-endian).
const FAT_MAGIC: u32 = 0xcafe_babe;
/// Each slice starts at a multiple of 2^14 (the arm64 page size), as `lipo` aligns them.
pub const UNIVERSAL_ALIGN_LOG2: u32 = 14;

/// One universal ("fat") Mach-O file holding `slices`, each a 64-bit little-endian Mach-O
/// file of a different CPU type: a `fat_header` (magic, count), one `fat_arch` per slice
/// (cputype and cpusubtype copied from the slice's `mach_header_64`, offset, size, alignment
/// 2^14; all big-endian), then the slices at offsets aligned to 2^14, the gaps zero.
pub fn universal_macho(slices: &[&[u8]]) -> io::Result<Vec<u8>> {
    let bad = |m: String| io::Error::new(io::ErrorKind::InvalidData, m);
    if slices.is_empty() {
        return Err(bad("a universal file needs at least one slice".into()));
    }
    let le = |b: &[u8], at: usize| u32::from_le_bytes(b[at..at + 4].try_into().unwrap());
    let mut archs = Vec::with_capacity(slices.len());
    for (i, s) in slices.iter().enumerate() {
        if s.len() < 32 || le(s, 0) != MH_MAGIC_64 {
            return Err(bad(format!("slice {i} is not a 64-bit little-endian Mach-O file")));
        }
        let (cputype, cpusubtype) = (le(s, 4), le(s, 8));
        if archs.iter().any(|&(c, _)| c == cputype) {
            return Err(bad(format!("slice {i}: a second slice of CPU type {cputype:#x}")));
        }
        archs.push((cputype, cpusubtype));
    }
    let align = 1usize << UNIVERSAL_ALIGN_LOG2;
    let up = |n: usize| n.div_ceil(align) * align;
    let mut offsets = Vec::with_capacity(slices.len());
    let mut end = 8 + 20 * slices.len();
    for s in slices {
        let at = up(end);
        offsets.push(at);
        end = at + s.len();
    }
    let field = |n: usize| u32::try_from(n).map_err(|_| bad("a universal file is limited to 4 GiB".into()));
    let mut out = Vec::with_capacity(end);
    out.extend(FAT_MAGIC.to_be_bytes());
    out.extend(field(slices.len())?.to_be_bytes());
    for ((&(cputype, cpusubtype), s), &at) in archs.iter().zip(slices).zip(&offsets) {
        for v in [cputype, cpusubtype, field(at)?, field(s.len())?, UNIVERSAL_ALIGN_LOG2] {
            out.extend(v.to_be_bytes());
        }
    }
    for (s, &at) in slices.iter().zip(&offsets) {
        out.resize(at, 0);
        out.extend_from_slice(s);
    }
    Ok(out)
}
