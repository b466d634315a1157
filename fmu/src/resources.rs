//! The FMU's `resources/` folder: the parameter file the archive was built with.
//!
//! One shared library serves every parameter set: `write_fmu` stores the parameters as
//! `resources/params.toml` and the model's identity as `resources/model.txt`
//! (`<modelIdentifier> <guid>`), and `fmi2Instantiate` reads both back from the resource
//! location the importer passes (a `file:` URI).
//!
//! The GUID is recorded rather than recomputed at instantiation because the description
//! holds computed start values (the holding forces), which another machine's libm could
//! round differently by an ulp; the archive's own record cannot disagree with itself.

use std::path::PathBuf;

use rps3_model::{Format, Params};

use crate::FmuKind;

/// File name of the parameters inside `resources/`.
pub const PARAMS_FILE: &str = "params.toml";
/// File name of the parameters as the C FMU runtime reads them (fmu/c/rps3_fmu_params.c):
/// [`params_txt`], written beside `params.toml`, which stays in the archive for people.
pub const PARAMS_TXT_FILE: &str = "params.txt";
/// File name of the model's identity inside `resources/`.
pub const MODEL_FILE: &str = "model.txt";
/// The example motion file in the inverse FMU's `resources/` (file name, text): the inverse
/// FMU follows it with `motion_file = "lift.toml"`.
pub const EXAMPLE_MOTION: (&str, &str) = ("lift.toml", include_str!("../motions/lift.toml"));

/// What an instance learns from its resource location.
pub struct Resources {
    pub params: Params,
    /// Where the parameters came from, for messages.
    pub source: String,
    /// The model and GUID the archive was written for, when it says so.
    pub model: Option<(FmuKind, String)>,
    /// The resources folder, when the importer gave one (relative motion files are read
    /// from it).
    pub dir: Option<PathBuf>,
}

/// The text of `resources/params.txt`: a comment header, then one line `<key> <value>` for
/// every flat parameter ([`PARAM_NAMES`](rps3_model::PARAM_NAMES)), every limit
/// ([`LIMIT_NAMES`](rps3_model::LIMIT_NAMES)) and each hydraulic parameter the robot has.
/// Values are Rust's shortest round-trip form (`{:?}`: `inf`/`-inf` for unbounded limits),
/// so that the C reader gets the same doubles back, bit for bit.
pub fn params_txt(p: &Params) -> String {
    use std::fmt::Write;
    let mut out = String::from(
        "# Generated from params.toml for the C FMU runtime (fmu/c/rps3_fmu_params.c); do not edit.\n\
         # One \"<key> <value>\" per line: every parameter and limit exactly once, the hydraulic\n\
         # parameters only when the robot has a [hydraulics] table. params.toml is the same robot.\n",
    );
    let names = rps3_model::PARAM_NAMES.iter().zip(p.to_array());
    let limits = rps3_model::LIMIT_NAMES.iter().zip(p.limits_array());
    for (name, v) in names.chain(limits) {
        writeln!(out, "{name} {v:?}").expect("writing to a String cannot fail");
    }
    if let Some(h) = p.hydraulics() {
        let values = [Some(h.bore_diameter), Some(h.rod_diameter), Some(h.return_pressure), h.supply_pressure];
        for (name, v) in crate::variables::HYDRAULIC_PARAM_NAMES.iter().zip(values) {
            if let Some(v) = v {
                writeln!(out, "{name} {v:?}").expect("writing to a String cannot fail");
            }
        }
    }
    out
}

/// The text of `resources/model.txt`.
pub fn model_record(kind: FmuKind, guid: &str) -> String {
    format!("{} {guid}\n", kind.model_identifier())
}

fn parse_model_record(text: &str, shown: &str) -> Result<(FmuKind, String), String> {
    let mut words = text.split_whitespace();
    let (Some(id), Some(guid), None) = (words.next(), words.next(), words.next()) else {
        return Err(format!(
            "{shown}: expected one line \"<modelIdentifier> <guid>\""
        ));
    };
    let kind = FmuKind::ALL
        .into_iter()
        .find(|k| k.model_identifier() == id)
        .ok_or_else(|| format!("{shown}: unknown modelIdentifier {id:?} (expected RPS3InverseDynamics or RPS3ForwardDynamics)"))?;
    Ok((kind, guid.to_string()))
}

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
            let hex = rest
                .get(i + 1..i + 3)
                .and_then(|h| u8::from_str_radix(h, 16).ok());
            let Some(b) = hex else {
                return Err(format!(
                    "fmuResourceLocation {uri:?}: malformed percent escape at byte {i}"
                ));
            };
            out.push(b);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    let text = String::from_utf8(out)
        .map_err(|_| format!("fmuResourceLocation {uri:?}: not UTF-8 after decoding"))?;
    Ok(PathBuf::from(text))
}

/// The parameters for an instance and where they came from: `resources/params.toml` when
/// the importer gives a resource location that has it, otherwise the embedded paper robot.
pub fn load(location: Option<&str>) -> Result<Resources, String> {
    let paper = |why: String| Resources {
        params: Params::paper(),
        source: format!("the embedded paper robot ({why})"),
        model: None,
        dir: None,
    };
    let Some(uri) = location.filter(|l| !l.is_empty()) else {
        return Ok(paper("no fmuResourceLocation".into()));
    };
    let dir = path_of_uri(uri)?;
    let file = dir.join(PARAMS_FILE);
    if !file.is_file() {
        return Ok(Resources { dir: Some(dir), ..paper(format!("{} not found", file.display())) });
    }
    let shown = file.display().to_string();
    let text = std::fs::read_to_string(&file).map_err(|e| format!("{shown}: cannot read: {e}"))?;
    let params = Params::parse(&text, Format::Toml, &shown).map_err(|e| e.to_string())?;
    let record = dir.join(MODEL_FILE);
    let model = if record.is_file() {
        let shown = record.display().to_string();
        let text =
            std::fs::read_to_string(&record).map_err(|e| format!("{shown}: cannot read: {e}"))?;
        Some(parse_model_record(&text, &shown)?)
    } else {
        None
    };
    Ok(Resources {
        params,
        source: shown,
        model,
        dir: Some(dir),
    })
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
        assert!(path_of_uri("http://example/x")
            .unwrap_err()
            .contains("expected a file: URI"));
        assert!(path_of_uri("file:///x%zz")
            .unwrap_err()
            .contains("malformed percent escape"));
    }

    #[test]
    fn model_records_round_trip_and_bad_ones_are_named() {
        let text = model_record(FmuKind::Forward, "{abc}");
        assert_eq!(
            parse_model_record(&text, "m").unwrap(),
            (FmuKind::Forward, "{abc}".to_string())
        );
        assert!(parse_model_record("RPS3Other {x}", "m")
            .unwrap_err()
            .contains("unknown modelIdentifier \"RPS3Other\""));
        assert!(parse_model_record("", "m.txt")
            .unwrap_err()
            .starts_with("m.txt: expected one line"));
    }

    /// `params_txt` read back (every key once, values parsed as the C reader does with
    /// strtod: Rust's `f64::from_str` reads the same shortest forms) gives the same bits.
    #[test]
    fn params_txt_round_trips_bit_for_bit() {
        let hydraulic = include_str!("../../tests/fixtures/paper_hydraulics.toml");
        for text in [rps3_model::PAPER_TOML, include_str!("../../params/h2.toml"), hydraulic] {
            let p = Params::parse(text, Format::Toml, "test").unwrap();
            let txt = params_txt(&p);
            let mut seen = std::collections::HashMap::new();
            for line in txt.lines().filter(|l| !l.starts_with('#')) {
                let (key, value) = line.split_once(' ').unwrap();
                let v: f64 = value.parse().unwrap();
                assert!(seen.insert(key.to_string(), v).is_none(), "{key} twice");
            }
            let expect = rps3_model::PARAM_NAMES.iter().zip(p.to_array()).chain(rps3_model::LIMIT_NAMES.iter().zip(p.limits_array()));
            let mut n = 0;
            for (name, v) in expect {
                assert_eq!(seen[*name].to_bits(), v.to_bits(), "{name}");
                n += 1;
            }
            let h = p.hydraulics().map(|h| [Some(h.bore_diameter), Some(h.rod_diameter), Some(h.return_pressure), h.supply_pressure]);
            for (i, name) in crate::variables::HYDRAULIC_PARAM_NAMES.iter().enumerate() {
                let want = h.and_then(|h| h[i]);
                assert_eq!(seen.get(*name).map(|v| v.to_bits()), want.map(f64::to_bits), "{name}");
                n += usize::from(want.is_some());
            }
            assert_eq!(seen.len(), n, "no other keys");
        }
    }

    #[test]
    fn params_round_trip_through_the_resource_file() {
        for text in [rps3_model::PAPER_TOML, include_str!("../../params/h2.toml")] {
            let p = Params::parse(text, Format::Toml, "test").unwrap();
            let back = Params::parse(&p.get().to_toml_string(), Format::Toml, "resource").unwrap();
            let (a, b) = (p.to_array(), back.to_array());
            for i in 0..a.len() {
                assert_eq!(
                    a[i].to_bits(),
                    b[i].to_bits(),
                    "{}",
                    rps3_model::PARAM_NAMES[i]
                );
            }
        }
    }
}
