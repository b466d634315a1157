//! The trajectory CSV reader of `rpsgen solve` on arbitrary bytes, each row it accepts
//! evaluated by the inverse dynamics.
//!
//! Input layout: byte 0 picks the robot (even: the paper's, odd: params/h2.toml; the seeds use
//! "0" and "1"), the rest is the CSV file.
//!
//! What must hold, beyond "no panic": every error names the file and its line
//! (`fuzz:<line>:`), and, like `rpsgen solve`, reading stops at the first one; every
//! accepted row carries finite values and the line it came from; an `Ok` from either engine
//! of `rpsgen solve --engine` (generated, the default, and reference) never contains NaN or
//! an infinity (`rpsgen solve` writes it out as it is).
#![no_main]

use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;
use rps3_model::{Format, Params};
use rpsgen::trajectory::{CsvReader, Origin};

const NAME: &str = "fuzz";

type Engine = fn(&Params, &rps3_model::State) -> Result<rps3_model::InverseOutput, rps3_model::EvalError>;

fn robots() -> &'static [Params; 2] {
    static ROBOTS: OnceLock<[Params; 2]> = OnceLock::new();
    ROBOTS.get_or_init(|| {
        let h2 = Params::parse(include_str!("../../params/h2.toml"), Format::Toml, "params/h2.toml")
            .expect("params/h2.toml is valid");
        [Params::paper(), h2]
    })
}

fn assert_names_line(message: &str, line: usize) {
    let prefix = format!("{NAME}:{line}:");
    assert!(message.starts_with(&prefix), "expected the error to start with {prefix:?}: {message}");
}

fuzz_target!(|data: &[u8]| {
    let Some((&selector, csv)) = data.split_first() else { return };
    let params = &robots()[usize::from(selector % 2)];
    let mut reader = match CsvReader::new(NAME.to_string(), csv) {
        Ok(r) => r,
        Err(message) => return assert_names_line(&message, 1),
    };
    // Line numbers only grow: blank lines are skipped, never re-read.
    let mut last_line = 1;
    while let Some(row) = reader.next_row() {
        let row = match row {
            Ok(row) => row,
            Err(message) => {
                let line: usize = message
                    .strip_prefix(&format!("{NAME}:"))
                    .and_then(|m| m.split(':').next())
                    .and_then(|n| n.parse().ok())
                    .unwrap_or_else(|| panic!("the error names no line: {message}"));
                assert!(line > last_line, "line {line} after line {last_line}: {message}");
                break;
            }
        };
        let Origin::Line(line) = row.origin else { panic!("a CSV row must come from a line") };
        assert!(line > last_line, "line {line} after line {last_line}");
        last_line = line;
        let state = row.state.to_array();
        assert!(row.t.is_finite() && state.iter().all(|v| v.is_finite()), "line {line}: accepted {state:?}");
        let engines: [(&str, Engine); 2] =
            [("generated", rps3_generated::inverse_dynamics), ("reference", rps3_reference::inverse_dynamics)];
        for (name, engine) in engines {
            match engine(params, &row.state) {
                Ok(out) => {
                    let values = out.to_array();
                    assert!(values.iter().all(|v| v.is_finite()), "{name}, line {line}: state {state:?} gave {values:?}");
                }
                Err(e) => {
                    let _ = e.to_string();
                }
            }
        }
    }
});
