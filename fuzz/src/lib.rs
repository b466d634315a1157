//! Shared input types of the fuzz targets.
//!
//! Raw `f64`s from random bytes are almost never near a pose the robot can take, so a fuzzed
//! number is mostly a perturbation of a meaningful base value (a parameter of the paper's
//! robot, a state of its trajectory), with the special values every boundary must refuse
//! (NaN, infinities, huge and tiny magnitudes) and raw bit patterns mixed in.

use arbitrary::Arbitrary;

/// A number relative to a base value.
#[derive(Arbitrary, Debug, Clone, Copy)]
pub enum Num {
    /// The base value itself.
    Base,
    /// `base * (1 + k / 1024)`: small relative changes, sign flips at k = -2048.
    Scaled(i16),
    /// `base + k / 256`.
    Offset(i16),
    /// One of [`SPECIAL`].
    Special(u8),
    /// Any bit pattern.
    Raw(f64),
}

/// Values at the edges of f64 and of the domain.
pub const SPECIAL: [f64; 12] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    0.0,
    -0.0,
    f64::MAX,
    f64::MIN,
    f64::MIN_POSITIVE,
    5e-324,
    1e-300,
    1e300,
    -1.0,
];

impl Num {
    pub fn value(self, base: f64) -> f64 {
        match self {
            Num::Base => base,
            Num::Scaled(k) => base * (1.0 + f64::from(k) / 1024.0),
            Num::Offset(k) => base + f64::from(k) / 256.0,
            Num::Special(k) => SPECIAL[usize::from(k) % SPECIAL.len()],
            Num::Raw(x) => x,
        }
    }
}

/// `N` numbers relative to `base`.
pub fn values<const N: usize>(nums: &[Num; N], base: &[f64; N]) -> [f64; N] {
    std::array::from_fn(|i| nums[i].value(base[i]))
}

/// Base states along the paper's trajectory (t = k / 8 s over one period and a bit).
pub fn paper_state(k: u8) -> [f64; 9] {
    rps3_model::paper_state(f64::from(k) / 8.0).to_array()
}

/// Bitwise equality of float arrays (NaN-safe, distinguishes -0.0).
pub fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

pub mod fmi2_c;
