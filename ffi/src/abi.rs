//! The ABI's version and the lengths of its arrays, as C macros (cbindgen writes each `pub
//! const` here as a `#define`), and the run-time version check.
//!
//! The literals are what the header shows; the compile-time assertions below tie each one to
//! its source of truth (the crate version, the SONAME of build.rs, rps3-model's layouts), so a
//! change there that is not made here fails the build.

use std::ffi::c_int;

use crate::boundary::guard;
use crate::status::RPS3_ERR_VERSION;

/// Major version of librps3, and its ABI version: the N of the SONAME `librps3.so.N`. Changes
/// only with a change that breaks existing callers (see "ABI stability" at the top).
pub const RPS3_VERSION_MAJOR: c_int = 0;
/// Minor version: grows when functions, status codes or macros are added (existing ones
/// unchanged); a program built against MAJOR.MINOR runs with any library MAJOR.MINOR' with
/// MINOR' >= MINOR.
pub const RPS3_VERSION_MINOR: c_int = 1;
/// Patch version: fixes only, no change of the interface.
pub const RPS3_VERSION_PATCH: c_int = 0;

/// Degrees of freedom: q = (z, beta, gamma), and so the length of q, qd, qdd, force.
pub const RPS3_N_DOF: usize = 3;
/// Number of physical parameters in the flat layout (rps3_params without its limits; the
/// standalone kernel's p[45]).
pub const RPS3_N_PARAMS: usize = 45;
/// Number of workspace limit values (rps3_limits, the `[limits]` table).
pub const RPS3_N_LIMITS: usize = 12;
/// Number of doubles in rps3_params: RPS3_N_PARAMS followed by RPS3_N_LIMITS (the length of
/// rps3_params_to_flat's output).
pub const RPS3_N_PARAMS_ALL: usize = 57;
/// Length of one state row of the inverse batch functions: z, beta, gamma, zd, betad,
/// gammad, zdd, betadd, gammadd (the standalone kernel's s[9]).
pub const RPS3_STATE_LEN: usize = 9;
/// Length of one state row of the forward batch functions: z, beta, gamma, zd, betad, gammad.
pub const RPS3_FORWARD_STATE_LEN: usize = 6;
/// Number of doubles in rps3_output (the standalone inverse kernel's out[17]).
pub const RPS3_N_OUTPUTS: usize = 17;
/// Number of doubles in rps3_reactions.
pub const RPS3_N_REACTIONS: usize = 27;
/// Number of doubles in rps3_hydraulic_output.
pub const RPS3_N_HYDRAULIC_OUTPUTS: usize = 15;
/// Number of doubles in rps3_jacobians.
pub const RPS3_N_JACOBIANS: usize = 27;
/// Number of doubles in rps3_linearization.
pub const RPS3_N_LINEARIZATION: usize = 54;

/// A decimal number of `s` at compile time (the parts of `CARGO_PKG_VERSION`).
const fn parse(s: &str) -> c_int {
    let b = s.as_bytes();
    let mut v: c_int = 0;
    let mut i = 0;
    while i < b.len() {
        assert!(b[i].is_ascii_digit(), "a version part is a decimal number");
        v = v * 10 + (b[i] - b'0') as c_int;
        i += 1;
    }
    v
}

const _: () = {
    assert!(RPS3_VERSION_MAJOR == parse(env!("CARGO_PKG_VERSION_MAJOR")));
    assert!(RPS3_VERSION_MINOR == parse(env!("CARGO_PKG_VERSION_MINOR")));
    assert!(RPS3_VERSION_PATCH == parse(env!("CARGO_PKG_VERSION_PATCH")));
    assert!(RPS3_VERSION_MAJOR == parse(env!("RPS3_SONAME_MAJOR")));
    assert!(RPS3_N_PARAMS == rps3_model::N_PARAMS);
    assert!(RPS3_N_LIMITS == rps3_model::N_LIMITS);
    assert!(RPS3_N_PARAMS_ALL == RPS3_N_PARAMS + RPS3_N_LIMITS);
    assert!(RPS3_STATE_LEN == rps3_model::STATE_NAMES.len());
    assert!(RPS3_FORWARD_STATE_LEN == 2 * RPS3_N_DOF);
    assert!(RPS3_N_OUTPUTS == rps3_model::N_INVERSE_OUT);
    assert!(RPS3_N_REACTIONS == rps3_model::N_REACTIONS);
    assert!(RPS3_N_HYDRAULIC_OUTPUTS == rps3_model::N_HYDRAULIC_OUT);
    assert!(RPS3_N_JACOBIANS == rps3_model::N_JACOBIANS);
    assert!(RPS3_N_LINEARIZATION == rps3_model::N_LINEARIZATION);
};

/// Whether this library can serve a program compiled against the header of version
/// `major`.`minor`: call it once at start-up as
/// `rps3_version_check(RPS3_VERSION_MAJOR, RPS3_VERSION_MINOR)`.
///
/// Returns RPS3_OK when `major` is this library's RPS3_VERSION_MAJOR and `minor` is at most
/// its RPS3_VERSION_MINOR (the library has everything that header declares), else
/// RPS3_ERR_VERSION (a library older than the header, or of another ABI; rps3_version()
/// gives its version as text).
#[no_mangle]
pub extern "C" fn rps3_version_check(major: c_int, minor: c_int) -> c_int {
    guard(|| {
        if major == RPS3_VERSION_MAJOR && (0..=RPS3_VERSION_MINOR).contains(&minor) {
            Ok(())
        } else {
            Err(RPS3_ERR_VERSION)
        }
    })
}

/// The ABI version of the loaded library: its RPS3_VERSION_MAJOR, the N of librps3.so.N.
#[no_mangle]
pub extern "C" fn rps3_abi_version() -> c_int {
    let mut v = -1;
    let _ = guard(|| {
        v = RPS3_VERSION_MAJOR;
        Ok(())
    });
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::status::RPS3_OK;

    #[test]
    fn the_version_check_accepts_this_and_older_minors_of_this_major() {
        for minor in 0..=RPS3_VERSION_MINOR {
            assert_eq!(rps3_version_check(RPS3_VERSION_MAJOR, minor), RPS3_OK);
        }
        for (major, minor) in [
            (RPS3_VERSION_MAJOR, RPS3_VERSION_MINOR + 1),
            (RPS3_VERSION_MAJOR, -1),
            (RPS3_VERSION_MAJOR + 1, 0),
            (RPS3_VERSION_MAJOR - 1, RPS3_VERSION_MINOR),
            (c_int::MAX, c_int::MAX),
        ] {
            assert_eq!(rps3_version_check(major, minor), RPS3_ERR_VERSION, "{major}.{minor}");
        }
        assert_eq!(rps3_abi_version(), RPS3_VERSION_MAJOR);
    }
}
