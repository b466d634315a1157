//! The FMU's `resources/` folder: the parameter file the archive was built with.
//!
//! One runtime serves every parameter set: `write_fmu` stores the parameters as
//! `resources/params.txt` (read by the C runtime, `fmu/c/rps3_fmu_params.c`) and
//! `resources/params.toml` (the same robot, for people), and the model's identity as
//! `resources/model.txt` (`<modelIdentifier> <guid>`); `fmi2Instantiate` reads them back from
//! the resource location the importer passes (a `file:` URI).
//!
//! The GUID is recorded rather than recomputed at instantiation because the description
//! holds computed start values (the holding forces), which another machine's libm could
//! round differently by an ulp; the archive's own record cannot disagree with itself.

use rps3_model::Params;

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

#[cfg(test)]
mod tests {
    use super::*;
    use rps3_model::Format;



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
