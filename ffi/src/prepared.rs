//! The validated parameter set as a caller-owned value, `rps3_prepared`, and the evaluation
//! functions that take it: they skip the per-call parameter check of the `rps3_params`
//! functions (the parameters were fully validated once, by rps3_prepare), and so are the
//! form for a cyclic task.
//!
//! `rps3_prepared` is a fixed-size struct of doubles the caller allocates (on its stack, in
//! static storage, inside its own structs: the library keeps no state and allocates
//! nothing). Its contents are the flat parameters, the limits and det JA(home), behind a tag
//! and a checksum, so that a struct that rps3_prepare did not fill (zeroed, uninitialised,
//! overwritten) is refused with RPS3_ERR_NOT_PREPARED rather than evaluated. Every word is
//! an ordinary double (the tag and checksum are integers below 2^53), so copying the struct
//! by assignment or memcpy keeps it valid, in another thread or process of the same build
//! of the library too.
//!
//! The prepared arrays of the parameter-hoisted kernels (`rps3_generated::Flat::pre`, 30
//! values) are not stored: the struct has 3 words to spare, and a larger struct would break
//! every caller compiled against ABI 0 (they allocate 64 words). `unpack` derives them again
//! from the parameters (40 arithmetic operations), which is about what the hoisting saves in
//! one evaluation (12 to 15 operations per kernel); the batch functions prepare once per
//! batch.

use std::ffi::c_int;

use rps3_generated::Flat;
use rps3_model::{Limits, Workspace, N_LIMITS, N_PARAMS};

use crate::status::RPS3_ERR_NOT_PREPARED;
use crate::types::rps3_params;

/// Number of doubles in rps3_prepared (its size is this times sizeof(double); the unused tail
/// leaves room for later versions of the library without changing the size).
pub const RPS3_PREPARED_WORDS: usize = 64;

/// A validated parameter set (opaque), filled by rps3_prepare. Allocate it yourself (a local
/// variable, static storage, a member of your own struct); it holds no pointers and needs no
/// freeing. Copy it freely (assignment or memcpy), but do not change its contents: the
/// rps3_prepared_* functions refuse a struct that rps3_prepare did not fill, or that was
/// modified since, with RPS3_ERR_NOT_PREPARED. rps3_prepared_params gives the parameters
/// back.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct rps3_prepared {
    /// Opaque: written by rps3_prepare, read by the rps3_prepared_* functions.
    pub opaque: [f64; RPS3_PREPARED_WORDS],
}

impl Default for rps3_prepared {
    fn default() -> rps3_prepared {
        rps3_prepared { opaque: [0.0; RPS3_PREPARED_WORDS] }
    }
}

/// "RPS3" in ASCII, as an integer-valued double: the first word of a filled struct.
const TAG: f64 = 1_381_192_499.0;
/// The layout of the words below (changes with the layout).
const FORMAT: f64 = 1.0;
const CHECKSUM_WORD: usize = 2;
const PARAMS_AT: usize = 3;
const LIMITS_AT: usize = PARAMS_AT + N_PARAMS;
const DET_JA_HOME_AT: usize = LIMITS_AT + N_LIMITS;
const _: () = assert!(DET_JA_HOME_AT < RPS3_PREPARED_WORDS);
const _: () = assert!(std::mem::size_of::<rps3_prepared>() == RPS3_PREPARED_WORDS * 8);

/// A 52-bit digest of every word but the checksum's, as an exact double: any change of one
/// word changes it (each word's bits enter rotated by a distinct amount, then are folded).
fn checksum(w: &[f64; RPS3_PREPARED_WORDS]) -> f64 {
    let mut h = 0u64;
    for (i, x) in w.iter().enumerate() {
        if i != CHECKSUM_WORD {
            h ^= x.to_bits().rotate_left((i as u32 * 13) % 64);
        }
    }
    let h = h ^ (h >> 52);
    (h & ((1u64 << 52) - 1)) as f64
}

/// The struct holding a validated parameter set in the engine's form.
pub(crate) fn pack(p: &Flat) -> rps3_prepared {
    let mut w = [0.0; RPS3_PREPARED_WORDS];
    w[0] = TAG;
    w[1] = FORMAT;
    w[PARAMS_AT..LIMITS_AT].copy_from_slice(p.params());
    w[LIMITS_AT..DET_JA_HOME_AT].copy_from_slice(&p.workspace().limits.to_array());
    w[DET_JA_HOME_AT] = p.workspace().det_ja_home;
    w[CHECKSUM_WORD] = checksum(&w);
    rps3_prepared { opaque: w }
}

/// The engine's form of a struct that rps3_prepare filled, or RPS3_ERR_NOT_PREPARED. Costs
/// a pass over the 64 words (a few nanoseconds), no validation.
pub(crate) fn unpack(p: &rps3_prepared) -> Result<Flat, c_int> {
    let w = &p.opaque;
    // Bit comparisons: a NaN tag, format or checksum fails them too.
    let same = |a: f64, b: f64| a.to_bits() == b.to_bits();
    if !(same(w[0], TAG) && same(w[1], FORMAT) && same(w[CHECKSUM_WORD], checksum(w))) {
        return Err(RPS3_ERR_NOT_PREPARED);
    }
    let params: [f64; N_PARAMS] = w[PARAMS_AT..LIMITS_AT].try_into().expect("45 words");
    let limits: [f64; N_LIMITS] = w[LIMITS_AT..DET_JA_HOME_AT].try_into().expect("12 words");
    let workspace = Workspace { limits: Limits::from_array(&limits), det_ja_home: w[DET_JA_HOME_AT] };
    Ok(Flat::from_parts(params, workspace))
}

/// The rps3_params of a prepared set.
pub(crate) fn params_of(p: &Flat) -> rps3_params {
    rps3_params::from_arrays(p.params(), &p.workspace().limits.to_array())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rps3_model::Params;

    #[test]
    fn pack_unpack_round_trips_and_any_edit_is_refused() {
        for p in [Params::paper(), Params::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../params/h2.toml")).unwrap()] {
            let flat = Flat::new(&p);
            let packed = pack(&flat);
            assert_eq!(unpack(&packed), Ok(flat));
            assert_eq!(params_of(&flat), rps3_params::from_params(&p));
            // Every word, changed in any one bit, is refused (the tail words included).
            for i in 0..RPS3_PREPARED_WORDS {
                for bit in [0, 1, 17, 31, 51, 52, 62, 63] {
                    let mut bad = packed;
                    bad.opaque[i] = f64::from_bits(bad.opaque[i].to_bits() ^ (1u64 << bit));
                    assert_eq!(unpack(&bad), Err(RPS3_ERR_NOT_PREPARED), "word {i} bit {bit}");
                }
            }
            // Every word is an ordinary double: copying through floating-point registers
            // keeps the struct.
            assert!(packed.opaque.iter().all(|w| !w.is_nan()));
        }
        assert_eq!(unpack(&rps3_prepared::default()), Err(RPS3_ERR_NOT_PREPARED));
    }
}
