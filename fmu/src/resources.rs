//! The FMU's `resources/` folder: the parameter file the archive was built with.
//!
//! One shared library serves every parameter set: `write_fmu` stores the parameters as
//! `resources/params.toml`, and `fmi2Instantiate` reads them back from the resource
//! location the importer passes (a `file:` URI), then checks the GUID against them.

use std::path::PathBuf;

use rps3_model::{Format, Params};

/// File name of the parameters inside `resources/`.
pub const PARAMS_FILE: &str = "params.toml";

/// The path of a `file:` URI (`file:///p`, `file://localhost/p`, `file:/p`), percent-decoded.
pub fn path_of_uri(uri: &str) -> Result<PathBuf, String> {
    let rest = uri
        .strip_prefix("file://localhost/")
        .map(|r| format!("/{r}"))
        .or_else(|| uri.strip_prefix("file:///").map(|r| format!("/{r}")))
        .or_else(|| uri.strip_prefix("file:/").map(|r| format!("/{r}")))
        .ok_or_else(|| format!("fmuResourceLocation {uri:?}: expected a file: URI"))?;
    let bytes = rest.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = rest.get(i + 1..i + 3).and_then(|h| u8::from_str_radix(h, 16).ok());
            let Some(b) = hex else {
                return Err(format!("fmuResourceLocation {uri:?}: malformed percent escape at byte {i}"));
            };
            out.push(b);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    let text = String::from_utf8(out).map_err(|_| format!("fmuResourceLocation {uri:?}: not UTF-8 after decoding"))?;
    Ok(PathBuf::from(text))
}

/// The parameters for an instance and where they came from: `resources/params.toml` when
/// the importer gives a resource location that has it, otherwise the embedded paper robot.
pub fn load_params(location: Option<&str>) -> Result<(Params, String), String> {
    let Some(uri) = location.filter(|l| !l.is_empty()) else {
        return Ok((Params::paper(), "the embedded paper robot (no fmuResourceLocation)".into()));
    };
    let file = path_of_uri(uri)?.join(PARAMS_FILE);
    if !file.is_file() {
        return Ok((Params::paper(), format!("the embedded paper robot ({} not found)", file.display())));
    }
    let shown = file.display().to_string();
    let text = std::fs::read_to_string(&file).map_err(|e| format!("{shown}: cannot read: {e}"))?;
    let params = Params::parse(&text, Format::Toml, &shown).map_err(|e| e.to_string())?;
    Ok((params, shown))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_uris_of_the_usual_spellings() {
        let cases = [
            ("file:///tmp/a%20b/resources", "/tmp/a b/resources"),
            ("file://localhost/tmp/x", "/tmp/x"),
            ("file:/tmp/x%25y", "/tmp/x%y"),
        ];
        for (uri, path) in cases {
            assert_eq!(path_of_uri(uri).unwrap(), PathBuf::from(path), "{uri}");
        }
        assert!(path_of_uri("http://example/x").unwrap_err().contains("expected a file: URI"));
        assert!(path_of_uri("file:///x%zz").unwrap_err().contains("malformed percent escape"));
    }

    #[test]
    fn params_round_trip_through_the_resource_file() {
        for text in [rps3_model::PAPER_TOML, include_str!("../../params/h2.toml")] {
            let p = Params::parse(text, Format::Toml, "test").unwrap();
            let back = Params::parse(&p.get().to_toml_string(), Format::Toml, "resource").unwrap();
            let (a, b) = (p.to_array(), back.to_array());
            for i in 0..a.len() {
                assert_eq!(a[i].to_bits(), b[i].to_bits(), "{}", rps3_model::PARAM_NAMES[i]);
            }
        }
    }
}
