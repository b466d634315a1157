//! The parameter-file parser (`Params::parse`) on arbitrary text, TOML or JSON.
//!
//! Input layout: byte 0 picks the format (even: TOML, odd: JSON; the seeds use "0" and "1"),
//! the rest is the file text. Invalid UTF-8 is skipped: `Params::load` reads files with
//! `read_to_string`, which refuses it before the parser sees it.
//!
//! What must hold, beyond "no panic" (libFuzzer aborts on any panic):
//! - an error's message names the source ("fuzz") and formats without panicking;
//! - an accepted file has only finite values, passes validation again from the flat layout
//!   (bit for bit the same set), and survives a round trip through the TOML and JSON writers
//!   unchanged: the FMUs store their parameters that way (resources/params.toml).
#![no_main]

use libfuzzer_sys::fuzz_target;
use rps3_model::{Format, Params};

const SOURCE: &str = "fuzz";

fn bits(p: &Params) -> Vec<u64> {
    p.to_array().iter().map(|v| v.to_bits()).collect()
}

fn reparse(text: &str, format: Format, what: &str, original: &Params) {
    let back = Params::parse(text, format, "round-trip")
        .unwrap_or_else(|e| panic!("{what} of an accepted file is refused: {e}\n{text}"));
    assert_eq!(bits(&back), bits(original), "{what} round trip changed a value:\n{text}");
}

fuzz_target!(|data: &[u8]| {
    let Some((&selector, rest)) = data.split_first() else { return };
    let Ok(text) = std::str::from_utf8(rest) else { return };
    let format = if selector % 2 == 0 { Format::Toml } else { Format::Json };
    match Params::parse(text, format, SOURCE) {
        Err(e) => {
            let message = e.to_string();
            assert!(message.contains(SOURCE), "the message does not name the source: {message}");
        }
        Ok(p) => {
            let flat = p.to_array();
            assert!(flat.iter().all(|v| v.is_finite()), "accepted a non-finite value: {flat:?}");
            let again = Params::from_array(&flat).expect("an accepted set validates from its flat layout");
            assert_eq!(bits(&again), bits(&p));
            reparse(&p.get().to_toml_string(), Format::Toml, "TOML", &p);
            reparse(&p.get().to_json_string(), Format::Json, "JSON", &p);
        }
    }
});
