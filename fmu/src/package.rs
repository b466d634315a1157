//! Writing an `.fmu` archive: `modelDescription.xml`, `binaries/linux64/<id>.so`,
//! `documentation/index.html`, `resources/params.toml`, `resources/model.txt` and, in the
//! inverse FMU, the example motion file `resources/lift.toml`.

use std::io::{self, Write};
use std::path::Path;

use rps3_model::Params;
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, ZipWriter};

use crate::resources::{model_record, EXAMPLE_MOTION, MODEL_FILE, PARAMS_FILE};
use crate::variables::table;
use crate::{documentation, guid, model_description, FmuKind};

/// Writes the FMU of `kind` to `out`, with `shared_lib` (the cdylib of this crate) as its
/// binary and the start values from `params`.
///
/// The archive is written to a temporary file in the folder of `out` and renamed into
/// place, so `out` is either the old file or the complete new one, never half written.
pub fn write_fmu(kind: FmuKind, shared_lib: &Path, params: &Params, out: &Path) -> io::Result<()> {
    // Start values are finite, except unbounded coordinate limits (-INF, INF).
    let admissible = |v: &crate::variables::Variable, s: f64| match v.role {
        crate::variables::Role::Limit(i) => crate::variables::limit_value_admissible(i, s),
        _ => s.is_finite(),
    };
    if let Some(v) = table(kind, params)
        .iter()
        .find(|v| v.start.is_some_and(|s| !admissible(v, s)))
    {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("{}: the start value of {} is not finite: the default start state cannot be evaluated with these parameters", out.display(), v.name),
        ));
    }
    let lib = std::fs::read(shared_lib).map_err(|e| {
        io::Error::new(
            e.kind(),
            format!(
                "{}: cannot read the shared library: {e}",
                shared_lib.display()
            ),
        )
    })?;
    // The archive (a few MB) is made in memory, then written through rps3_atomic (temporary
    // sibling, fsync, rename), the project's one way of writing an output.
    let mut archive = io::Cursor::new(Vec::new());
    write_archive(kind, &lib, params, &mut archive)
        .and_then(|()| rps3_atomic::write(out, archive.into_inner()))
        .map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", out.display())))
}

fn write_archive(kind: FmuKind, lib: &[u8], params: &Params, sink: &mut io::Cursor<Vec<u8>>) -> io::Result<()> {
    let mut zip = ZipWriter::new(sink);
    let text = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .unix_permissions(0o644);
    let binary = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .unix_permissions(0o755);
    let id = kind.model_identifier();
    let mut entries: Vec<(String, Vec<u8>, SimpleFileOptions)> = vec![
        (
            "modelDescription.xml".into(),
            model_description(kind, params).into_bytes(),
            text,
        ),
        (format!("binaries/linux64/{id}.so"), lib.to_vec(), binary),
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
        (
            format!("resources/{MODEL_FILE}"),
            model_record(kind, &guid(kind, params)).into_bytes(),
            text,
        ),
    ];
    if kind == FmuKind::Inverse {
        let (name, body) = EXAMPLE_MOTION;
        entries.push((format!("resources/{name}"), body.as_bytes().to_vec(), text));
    }
    for (name, bytes, options) in entries {
        zip.start_file(name, options).map_err(io::Error::other)?;
        zip.write_all(&bytes)?;
    }
    zip.finish().map_err(io::Error::other)?.flush()
}
