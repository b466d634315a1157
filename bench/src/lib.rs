//! Support for the benchmarks in benches/ and the instruction counts of callgrind.sh: the
//! inputs every row is timed on, safe wrappers of the C rows, the check that every row
//! computes the reference's numbers before anything is timed, and the interleaved timing.
//!
//! `cargo bench -p rps3-bench`; the CasADi row needs `bash bench/peer/generate.sh` first.

pub mod abi_rows;
pub mod c_rows;
pub mod check;
pub mod inputs;
pub mod interleave;
